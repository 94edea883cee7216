//! The shape tree and the groups.

use facade_core::{EditSession, ShapeId};

use super::UiCommand;

/// The panel; returns the suggestion under the pointer, whose tiles the 2D view outlines.
pub fn ui(
    ui: &mut egui::Ui,
    session: &EditSession,
    suggested: &[Vec<ShapeId>],
    cmds: &mut Vec<UiCommand>,
) -> Option<usize> {
    ui.heading("Shapes");
    egui::ScrollArea::vertical()
        .id_salt("tree_scroll")
        .max_height(ui.available_height() * 0.55)
        .show(ui, |ui| {
            node(ui, session, session.doc().tree().root(), cmds);
        });
    ui.separator();
    ui.heading("Groups");
    let two = session.selection.selected.len() >= 2;
    ui.horizontal_wrapped(|ui| {
        if ui
            .add_enabled(two, egui::Button::new("Group selection"))
            .clicked()
        {
            cmds.push(UiCommand::GroupSelection);
        }
        if ui
            .button("Suggest groups")
            .on_hover_text("find tiles of the same size and look")
            .clicked()
        {
            cmds.push(UiCommand::SuggestGroups);
        }
    });
    let mut hovered = None;
    // Accepted groups first, then the suggestions, in one scrolling list: many suggestions
    // never push the groups out of reach.
    egui::ScrollArea::vertical()
        .id_salt("groups_scroll")
        .auto_shrink([false, true])
        .show(ui, |ui| {
            if session.doc().groups().is_empty() {
                ui.label("No groups. Select shapes (Shift-click) and group them.");
            }
            for g in session.doc().groups() {
                ui.horizontal_wrapped(|ui| {
                    if ui
                        .selectable_label(false, format!("{} ({})", g.name, g.members.len()))
                        .clicked()
                    {
                        cmds.push(UiCommand::SelectGroup(g.id));
                    }
                    if ui
                        .small_button("Dissolve")
                        .on_hover_text("Dissolve the group; its shapes stay")
                        .clicked()
                    {
                        cmds.push(UiCommand::DissolveGroup(g.id));
                    }
                });
            }
            if !suggested.is_empty() {
                ui.separator();
                ui.label(format!(
                    "{} suggestions (point at one to see its tiles)",
                    suggested.len()
                ));
            }
            for (i, members) in suggested.iter().enumerate() {
                let row = ui.horizontal_wrapped(|ui| {
                    ui.label(format!("Suggested: {} similar tiles", members.len()));
                    if ui.small_button("Accept").clicked() {
                        cmds.push(UiCommand::Suggestion {
                            index: i,
                            accept: true,
                        });
                    }
                    if ui.small_button("Reject").clicked() {
                        cmds.push(UiCommand::Suggestion {
                            index: i,
                            accept: false,
                        });
                    }
                });
                if row.response.contains_pointer() {
                    hovered = Some(i);
                }
            }
        });
    hovered
}

fn node(ui: &mut egui::Ui, session: &EditSession, id: ShapeId, cmds: &mut Vec<UiCommand>) {
    let tree = session.doc().tree();
    let Some(shape) = tree.get(id) else { return };
    let selected = session.selection.selected.contains(&id);
    let label = match shape.split_axis() {
        Some(axis) => format!("{id} split {axis} ({})", shape.children().len()),
        None => {
            let a = shape.leaf().expect("leaf");
            let glass = session
                .doc()
                .material(a.material)
                .is_some_and(facade_core::Material::is_glass);
            format!(
                "{id} {:+.2} m{}",
                a.depth_m,
                if glass { " glass" } else { "" }
            )
        }
    };
    let clicked = |r: egui::Response, cmds: &mut Vec<UiCommand>| {
        if r.clicked() {
            let extend = r.ctx.input(|i| i.modifiers.shift || i.modifiers.command);
            cmds.push(UiCommand::Select { shape: id, extend });
        }
    };
    if shape.is_leaf() {
        clicked(ui.selectable_label(selected, label), cmds);
    } else {
        // The triangle folds the node; its label selects it, like a leaf's (a split shape
        // is selected to auto-subdivide or model it as a whole).
        egui::collapsing_header::CollapsingState::load_with_default_open(
            ui.ctx(),
            ui.make_persistent_id(("shape node", id)),
            shape.parent.is_none(),
        )
        .show_header(ui, |ui| clicked(ui.selectable_label(selected, label), cmds))
        .body(|ui| {
            for c in shape.children() {
                node(ui, session, *c, cmds);
            }
        });
    }
}
