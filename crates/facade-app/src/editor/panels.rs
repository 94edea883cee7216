//! The property panel (the selection's depth, material, opacity, size) and the render settings.

use facade_core::{Edit, EditSession, LeafAttrs, RenderSettings, ShapeId, ranges};

use super::UiCommand;

/// Pushes an `EndGesture` when a drag or text entry on `r` finishes.
fn end_gesture(r: &egui::Response, cmds: &mut Vec<UiCommand>) {
    if r.drag_stopped() || r.lost_focus() {
        cmds.push(UiCommand::EndGesture);
    }
}

pub fn properties(ui: &mut egui::Ui, session: &EditSession, cmds: &mut Vec<UiCommand>) {
    ui.heading("Properties");
    let doc = &session.doc;
    let selected: Vec<ShapeId> = session.selection.selected.iter().copied().collect();
    // Rows wrap instead of widening the panel: a side panel grows to its widest row, and the
    // views beside it would move whenever the selection changed what the panel shows.
    ui.horizontal_wrapped(|ui| {
        let target = if selected.is_empty() { "the whole facade" } else { "the selected shapes" };
        if ui
            .button("Auto model")
            .on_hover_text(format!(
                "find windows and doors and model {target}: recessed glass windows, recessed doors; edited shapes are kept"
            ))
            .clicked()
        {
            cmds.push(UiCommand::AutoModel);
        }
        if ui
            .button("Auto-subdivide")
            .on_hover_text(format!("split {target} into floors and tiles"))
            .clicked()
        {
            cmds.push(UiCommand::AutoSplit(None));
        }
        let any = !selected.is_empty();
        if ui
            .add_enabled(any, egui::Button::new("Auto split X"))
            .clicked()
        {
            cmds.push(UiCommand::AutoSplit(Some(facade_core::Axis::X)));
        }
        if ui
            .add_enabled(any, egui::Button::new("Auto split Y"))
            .clicked()
        {
            cmds.push(UiCommand::AutoSplit(Some(facade_core::Axis::Y)));
        }
    });
    let Some(&first) = selected.first() else {
        ui.label("Nothing selected. Click a shape in the 2D view or the tree.");
        return;
    };
    let tree = doc.tree();
    let Some(shape) = tree.get(first) else { return };
    if selected.len() == 1 {
        let r = shape.rect;
        let s = doc.metres_per_px();
        ui.label(format!("Shape {first}"));
        ui.label(format!(
            "{:.0} x {:.0} px ({:.2} x {:.2} m)",
            r.width(),
            r.height(),
            r.width() * s,
            r.height() * s
        ));
    } else {
        ui.label(format!(
            "{} shapes selected; edits apply to all",
            selected.len()
        ));
    }
    if let Some(g) = doc.group_of(first) {
        ui.horizontal_wrapped(|ui| {
            ui.label(format!(
                "In group \u{201c}{}\u{201d} ({} members)",
                g.name,
                g.members.len()
            ));
            if ui.button("Dissolve group").clicked() {
                cmds.push(UiCommand::DissolveGroup(g.id));
            }
        });
    }
    let leaf = tree
        .leaves_under(first)
        .first()
        .and_then(|l| tree.get(*l))
        .and_then(|l| l.leaf().cloned());
    let mut attrs = leaf.unwrap_or_default();
    let before = attrs.clone();
    let max = LeafAttrs::MAX_ABS_DEPTH_M;
    egui::Grid::new("props").num_columns(2).show(ui, |ui| {
        let label = ui.label("Depth");
        let r = ui
            .add(
                egui::DragValue::new(&mut attrs.depth_m)
                    .speed(0.01)
                    .range(-max..=max)
                    .suffix(" m"),
            )
            .labelled_by(label.id)
            .on_hover_text("negative: recessed (windows); positive: protruding (cornices)");
        end_gesture(&r, cmds);
        ui.end_row();
        let label = ui.label("Material");
        let name = |id| {
            doc.material(id)
                .map_or_else(|| id.to_string(), |m| m.name.clone())
        };
        egui::ComboBox::from_id_salt("material")
            .selected_text(name(attrs.material))
            .show_ui(ui, |ui| {
                for m in doc.materials() {
                    ui.selectable_value(&mut attrs.material, m.id, &m.name);
                }
            })
            .response
            .labelled_by(label.id);
        ui.end_row();
        let label = ui.label("Opacity");
        let r = ui
            .add(egui::Slider::new(
                &mut attrs.opacity,
                ranges::OPACITY.f64s(),
            ))
            .labelled_by(label.id);
        end_gesture(&r, cmds);
        ui.end_row();
    });
    let shapes = selected.clone();
    if attrs.depth_m != before.depth_m {
        cmds.push(UiCommand::Edit(Edit::SetDepth {
            shapes: shapes.clone(),
            depth_m: attrs.depth_m,
        }));
    }
    if attrs.material != before.material {
        cmds.push(UiCommand::Edit(Edit::SetMaterial {
            shapes: shapes.clone(),
            material: attrs.material,
        }));
    }
    if attrs.opacity != before.opacity {
        cmds.push(UiCommand::Edit(Edit::SetOpacity {
            shapes,
            opacity: attrs.opacity,
        }));
    }
    if selected.len() >= 2 && ui.button("Make group").clicked() {
        cmds.push(UiCommand::GroupSelection);
    }
}

pub fn render_settings(ui: &mut egui::Ui, current: &RenderSettings, cmds: &mut Vec<UiCommand>) {
    ui.heading("Render settings");
    let mut r = current.clone();
    ui.horizontal_wrapped(|ui| {
        ui.label("Preset");
        for (name, preset) in RenderSettings::PRESETS {
            if ui.selectable_label(r == preset, name).clicked() {
                r = preset;
            }
        }
    });
    ui.checkbox(&mut r.shadows.enabled, "Shadows");
    ui.add_enabled_ui(r.shadows.enabled, |ui| {
        egui::ComboBox::from_label("Shadow map size")
            .selected_text(format!("{} px", r.shadows.map_size_px))
            .show_ui(ui, |ui| {
                let sizes = ranges::SHADOW_MAP_PX.u32s();
                for size in (0..14).map(|k| 1u32 << k).filter(|s| sizes.contains(s)) {
                    ui.selectable_value(&mut r.shadows.map_size_px, size, format!("{size} px"));
                }
            });
        egui::ComboBox::from_label("PCF kernel")
            .selected_text(format!("{0}x{0}", r.shadows.pcf_kernel))
            .show_ui(ui, |ui| {
                for k in ranges::PCF_KERNEL.u32s().step_by(2) {
                    ui.selectable_value(&mut r.shadows.pcf_kernel, k, format!("{k}x{k}"));
                }
            });
        let s = ui
            .add(
                egui::Slider::new(
                    &mut r.shadows.slope_bias_texels,
                    ranges::SHADOW_SLOPE_BIAS.f64s(),
                )
                .text("Slope bias (texels)"),
            )
            .on_hover_text("How far a sloped receiver is pushed out of its own shadow");
        end_gesture(&s, cmds);
    });
    ui.checkbox(&mut r.ssao.enabled, "Ambient occlusion");
    ui.add_enabled_ui(r.ssao.enabled, |ui| {
        let s = ui.add(
            egui::Slider::new(&mut r.ssao.samples, ranges::SSAO_SAMPLES.u32s()).text("AO samples"),
        );
        end_gesture(&s, cmds);
        let s = ui.add(
            egui::Slider::new(&mut r.ssao.radius_m, ranges::SSAO_RADIUS_M.f64s())
                .logarithmic(true)
                .text("AO radius (m)"),
        );
        end_gesture(&s, cmds);
        let s = ui.add(
            egui::Slider::new(&mut r.ssao.strength, ranges::SSAO_STRENGTH.f64s())
                .text("AO strength"),
        );
        end_gesture(&s, cmds);
        ui.checkbox(&mut r.ssao.blur, "AO blur");
        ui.checkbox(&mut r.ssao.half_resolution, "AO at half resolution")
            .on_hover_text(
                "A quarter of the AO's cost; the blur brings it to full size (without the blur \
                 each AO value covers 2x2 pixels)",
            );
    });
    ui.checkbox(&mut r.reflections, "Reflections");
    ui.checkbox(&mut r.wireframe, "Wireframe");
    ui.checkbox(&mut r.sky, "Sky");
    ui.checkbox(&mut r.ground, "Ground");
    let s = ui
        .add(
            egui::Slider::new(&mut r.exposure_ev, ranges::EXPOSURE_EV.f64s()).text("Exposure (EV)"),
        )
        .on_hover_text("On top of the calibration that shows a sunlit wall in its photo's colour");
    end_gesture(&s, cmds);
    egui::ComboBox::from_label("Tone curve")
        .selected_text(r.tone_map.label())
        .show_ui(ui, |ui| {
            for t in facade_core::ToneMap::ALL {
                ui.selectable_value(&mut r.tone_map, t, t.label());
            }
        });
    if r != *current {
        // Slider drags coalesce into one undo step; any other change is a step of its own.
        let mut sliders_only = current.clone();
        sliders_only.ssao.samples = r.ssao.samples;
        sliders_only.ssao.radius_m = r.ssao.radius_m;
        sliders_only.ssao.strength = r.ssao.strength;
        sliders_only.exposure_ev = r.exposure_ev;
        sliders_only.shadows.slope_bias_texels = r.shadows.slope_bias_texels;
        if r != sliders_only {
            cmds.push(UiCommand::EndGesture);
        }
        cmds.push(UiCommand::Edit(Edit::SetRenderSettings(r)));
    }
}

/// The sun (azimuth, elevation, strength), the sky's light and the document's scale.
pub fn light_and_scale(ui: &mut egui::Ui, doc: &facade_core::Facade, cmds: &mut Vec<UiCommand>) {
    ui.heading("Light and scale");
    let light = doc.light();
    let angles = light.sun_angles_deg();
    let (mut az, mut el) = angles;
    let mut l = light.clone();
    let s = ui
        .add(egui::Slider::new(&mut az, -180.0..=180.0).text("Sun azimuth (deg)"))
        .on_hover_text("0 in front of the wall, 90 to its right");
    end_gesture(&s, cmds);
    let s = ui.add(egui::Slider::new(&mut el, -10.0..=90.0).text("Sun elevation (deg)"));
    end_gesture(&s, cmds);
    if (az, el) != angles {
        l = l.with_sun_angles_deg((az, el));
    }
    let s = ui.add(
        egui::Slider::new(
            &mut l.intensity,
            0.0..=ranges::LIGHT_INTENSITY.max.min(10.0),
        )
        .text("Sun strength"),
    );
    end_gesture(&s, cmds);
    let s = ui.add(egui::Slider::new(&mut l.ambient, ranges::AMBIENT.f64s()).text("Sky light"));
    end_gesture(&s, cmds);
    if l != *light {
        cmds.push(UiCommand::Edit(Edit::SetLight(l)));
    }
    let mut mpp = doc.metres_per_px();
    let width_m = f64::from(doc.photo().width_px) * mpp;
    let s = ui
        .add(
            egui::Slider::new(&mut mpp, 1e-4..=1.0)
                .logarithmic(true)
                .text("Metres per pixel"),
        )
        .on_hover_text(format!("the facade is {width_m:.2} m wide"));
    end_gesture(&s, cmds);
    if mpp != doc.metres_per_px() && ranges::METRES_PER_PX.check(mpp).is_ok() {
        cmds.push(UiCommand::Edit(Edit::SetMetresPerPx(mpp)));
    }
}
