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
    let doc = &session.doc();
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
            .on_hover_text(format!(
                "negative: recessed (windows); positive: protruding (cornices); \
                 -{max}..={max} m (a typed value beyond is set to the nearest end)"
            ));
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

/// The render settings, one widget per setting that a pass declares (its descriptor in
/// facade-render's registry gives the label, the kind of widget, the range and the switches it
/// needs on), in frame order.
pub fn render_settings(ui: &mut egui::Ui, current: &RenderSettings, cmds: &mut Vec<UiCommand>) {
    ui.heading("Render settings");
    let mut r = current.clone();
    // A preset, a switch or a choice is an undo step of its own; slider drags coalesce.
    let mut discrete = false;
    ui.horizontal_wrapped(|ui| {
        ui.label("Preset");
        for (name, preset) in RenderSettings::PRESETS {
            // A preset sets the quality knobs it names; the passes' own settings stay.
            let preset = RenderSettings {
                effects: r.effects.clone(),
                ..preset
            };
            if ui.selectable_label(r == preset, name).clicked() {
                r = preset;
                discrete = true;
            }
        }
    });
    for d in facade_render::REGISTRY {
        for spec in d.settings {
            let needed = spec
                .needs
                .iter()
                .all(|&(pass, key)| facade_render::switch_on(&r, pass, key));
            ui.add_enabled_ui(needed, |ui| {
                discrete |= setting_widget(ui, d.kind, spec, &mut r, cmds);
            });
        }
    }
    if r != *current {
        // A discrete change is sealed on both sides, so neither the drag before it nor the
        // one after it joins its step.
        if discrete {
            cmds.push(UiCommand::EndGesture);
        }
        cmds.push(UiCommand::Edit(Edit::SetRenderSettings(r)));
        if discrete {
            cmds.push(UiCommand::EndGesture);
        }
    }
}

/// The widget of one pass setting; returns whether a switch or a choice changed (a slider's
/// change is not discrete: its drag coalesces into one undo step).
fn setting_widget(
    ui: &mut egui::Ui,
    pass: facade_render::PassKind,
    spec: &facade_render::SettingSpec,
    r: &mut RenderSettings,
    cmds: &mut Vec<UiCommand>,
) -> bool {
    use facade_render::SettingKind;
    let value = spec.get(pass, r);
    let mut changed_to = None;
    let response = match spec.kind {
        SettingKind::Switch => {
            let mut on = value != 0.0;
            let response = ui.checkbox(&mut on, spec.label);
            if response.changed() {
                changed_to = Some(f64::from(u8::from(on)));
            }
            response
        }
        SettingKind::Number {
            bounds,
            logarithmic,
        } => {
            let mut v = value;
            let response = ui.add(
                egui::Slider::new(&mut v, bounds.f64s())
                    .logarithmic(logarithmic)
                    .text(spec.label),
            );
            end_gesture(&response, cmds);
            if v != value {
                changed_to = Some(v);
            }
            response
        }
        SettingKind::Whole { bounds } => {
            let mut v = value as u32;
            let response = ui.add(egui::Slider::new(&mut v, bounds.u32s()).text(spec.label));
            end_gesture(&response, cmds);
            if f64::from(v) != value {
                changed_to = Some(f64::from(v));
            }
            response
        }
        SettingKind::Choice { options } => {
            let shown = options
                .iter()
                .find(|&&(v, _)| v == value)
                .map_or("", |&(_, label)| label);
            let mut v = value;
            let response = egui::ComboBox::from_label(spec.label)
                .selected_text(shown)
                .show_ui(ui, |ui| {
                    for &(option, label) in options {
                        ui.selectable_value(&mut v, option, label);
                    }
                })
                .response;
            if v != value {
                changed_to = Some(v);
            }
            response
        }
    };
    if !spec.help.is_empty() {
        response.on_hover_text(spec.help);
    }
    match changed_to {
        Some(v) => {
            spec.set(pass, r, v);
            !spec.is_slider()
        }
        None => false,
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

/// What the last 3D frame ran and what it left out, and why (the frame plan decides from the
/// scene as well as the switches: a flat facade runs no shadow map or SSAO, a reused shadow
/// map is not drawn again). The passes' times are in the status line.
pub fn last_frame(ui: &mut egui::Ui, stats: Option<&facade_render::FrameStats>) {
    egui::CollapsingHeader::new("Passes of the last frame")
        .default_open(true)
        .show(ui, |ui| {
            let Some(st) = stats else {
                ui.label("no frame drawn yet");
                return;
            };
            let ran: Vec<&str> = st.passes.iter().map(|p| p.pass.label()).collect();
            ui.label(format!("ran: {}", ran.join(", ")));
            for (pass, reason) in &st.skipped {
                ui.label(format!("{}: skipped: {reason}", pass.label()));
            }
        });
}
