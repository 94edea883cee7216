//! The menu bar and the keyboard shortcuts.

use egui::{Key, KeyboardShortcut, Modifiers};

use super::{EditorApp, PathAction, Tool, UiCommand};

const OPEN: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::O);
const SAVE: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::S);
const SAVE_AS: KeyboardShortcut =
    KeyboardShortcut::new(Modifiers::COMMAND.plus(Modifiers::SHIFT), Key::S);
const UNDO: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::Z);
const REDO: KeyboardShortcut =
    KeyboardShortcut::new(Modifiers::COMMAND.plus(Modifiers::SHIFT), Key::Z);
const REDO_Y: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::Y);

/// Reads the shortcuts: none while a text field has the keyboard (its own undo and keys come
/// first), and only the command ones (undo, redo, open, save) while another widget has it (a
/// slider keeps its arrow keys and Escape, and Ctrl+Z still undoes what it did).
pub fn shortcuts(ctx: &egui::Context, app: &mut EditorApp, cmds: &mut Vec<UiCommand>) {
    if ctx.text_edit_focused() || app.prompt.is_some() {
        return;
    }
    let widget_has_keys = ctx.egui_wants_keyboard_input();
    ctx.input_mut(|i| {
        // Shift variants first: consume_shortcut ignores extra Shift.
        if i.consume_shortcut(&SAVE_AS) {
            cmds.push(UiCommand::Prompt(PathAction::SaveAs));
        } else if i.consume_shortcut(&SAVE) {
            cmds.push(UiCommand::Save);
        }
        if i.consume_shortcut(&OPEN) {
            cmds.push(UiCommand::Prompt(PathAction::Open));
        }
        if i.consume_shortcut(&REDO) || i.consume_shortcut(&REDO_Y) {
            cmds.push(UiCommand::Redo);
        } else if i.consume_shortcut(&UNDO) {
            cmds.push(UiCommand::Undo);
        }
        if widget_has_keys {
            return;
        }
        if (i.key_pressed(Key::Delete) || i.key_pressed(Key::Backspace))
            && let Some((shape, line)) = app.view2d.selected_line
        {
            cmds.push(UiCommand::Edit(facade_core::Edit::RemoveSplit {
                shape,
                line,
            }));
            app.view2d.selected_line = None;
        }
        if i.modifiers.is_none() {
            if i.key_pressed(Key::X) {
                app.view2d.tool = Tool::SplitX;
            }
            if i.key_pressed(Key::Y) {
                app.view2d.tool = Tool::SplitY;
            }
            if i.key_pressed(Key::V) {
                app.view2d.tool = Tool::Select;
            }
            if i.key_pressed(Key::F) {
                cmds.push(UiCommand::Focus);
            }
            if i.key_pressed(Key::Escape) {
                app.view2d.tool = Tool::Select;
                if app.view3d.focus.is_some() {
                    cmds.push(UiCommand::LeaveFocus);
                } else {
                    cmds.push(UiCommand::ClearSelection);
                }
            }
        }
    });
}

fn item(ui: &mut egui::Ui, text: &str, shortcut: Option<&KeyboardShortcut>, enabled: bool) -> bool {
    let mut b = egui::Button::new(text);
    if let Some(s) = shortcut {
        b = b.shortcut_text(ui.ctx().format_shortcut(s));
    }
    let clicked = ui.add_enabled(enabled, b).clicked();
    if clicked {
        ui.close();
    }
    clicked
}

pub fn menu_bar(ui: &mut egui::Ui, app: &EditorApp, cmds: &mut Vec<UiCommand>) {
    egui::MenuBar::new().ui(ui, |ui| {
        ui.menu_button("File", |ui| {
            if item(ui, "New from photo\u{2026}", None, true) {
                cmds.push(UiCommand::Prompt(PathAction::NewFromPhoto));
            }
            if item(ui, "Open\u{2026}", Some(&OPEN), true) {
                cmds.push(UiCommand::Prompt(PathAction::Open));
            }
            ui.menu_button("Open recent", |ui| {
                if app.recent.is_empty() {
                    ui.label("No recent documents");
                }
                for p in &app.recent {
                    if item(ui, &p.display().to_string(), None, true) {
                        cmds.push(UiCommand::File(PathAction::Open, p.clone()));
                    }
                }
            });
            ui.separator();
            if item(ui, "Save", Some(&SAVE), true) {
                cmds.push(UiCommand::Save);
            }
            if item(ui, "Save as\u{2026}", Some(&SAVE_AS), true) {
                cmds.push(UiCommand::Prompt(PathAction::SaveAs));
            }
            ui.separator();
            ui.menu_button("Export", |ui| {
                for (text, action) in [
                    ("PNG frame\u{2026}", PathAction::ExportPng),
                    ("EXR layers\u{2026}", PathAction::ExportExr),
                    ("glTF (.glb)\u{2026}", PathAction::ExportGltf),
                ] {
                    if item(ui, text, None, app.export.is_none()) {
                        cmds.push(UiCommand::Prompt(action));
                    }
                }
            });
            ui.separator();
            if item(ui, "Quit", None, true) {
                cmds.push(UiCommand::Quit);
            }
        });
        ui.menu_button("Edit", |ui| {
            let h = &app.session.history();
            let undo = h
                .undo_label()
                .map_or_else(|| "Undo".to_owned(), |l| format!("Undo {l}"));
            if item(ui, &undo, Some(&UNDO), h.can_undo()) {
                cmds.push(UiCommand::Undo);
            }
            let redo = h
                .redo_label()
                .map_or_else(|| "Redo".to_owned(), |l| format!("Redo {l}"));
            if item(ui, &redo, Some(&REDO), h.can_redo()) {
                cmds.push(UiCommand::Redo);
            }
            ui.separator();
            let two = app.session.selection.selected.len() >= 2;
            if item(ui, "Group selection", None, two) {
                cmds.push(UiCommand::GroupSelection);
            }
            ui.separator();
            if item(ui, "Rectify photo\u{2026}", None, app.rectify.is_none()) {
                cmds.push(UiCommand::OpenRectify);
            }
            if item(ui, "Rules and resize\u{2026}", None, app.rules.is_none()) {
                cmds.push(UiCommand::OpenRules);
            }
            let label = if app.session.selection.selected.is_empty() {
                "Auto model facade"
            } else {
                "Auto model selection"
            };
            if item(ui, label, None, true) {
                cmds.push(UiCommand::AutoModel);
            }
        });
    });
}
