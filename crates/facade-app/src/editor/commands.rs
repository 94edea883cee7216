//! Everything the panels can ask for, applied in one place.

use std::path::PathBuf;

use facade_core::{Edit, GroupId, ShapeId};

use super::{EditorApp, PathPrompt};

/// What a file prompt is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PathAction {
    NewFromPhoto,
    Open,
    SaveAs,
    ExportPng,
    ExportExr,
    ExportGltf,
}

impl PathAction {
    pub fn title(self) -> &'static str {
        match self {
            Self::NewFromPhoto => "New from photo",
            Self::Open => "Open document",
            Self::SaveAs => "Save as",
            Self::ExportPng => "Export PNG frame",
            Self::ExportExr => "Export EXR layers",
            Self::ExportGltf => "Export glTF",
        }
    }
}

/// A request from a panel, a menu, a shortcut or a view.
#[derive(Clone, Debug, PartialEq)]
pub enum UiCommand {
    /// An undoable document edit.
    Edit(Edit),
    /// A drag or slider gesture ended: the next edit is a new undo step.
    EndGesture,
    Undo,
    Redo,
    /// Select a shape; `extend` adds or removes it (Shift/Ctrl click).
    Select {
        shape: ShapeId,
        extend: bool,
    },
    ClearSelection,
    Hover(Option<ShapeId>),
    /// Split the selected leaves along an axis at detected lines; `None`: auto-subdivide the
    /// whole photo into floors and tiles.
    AutoSplit(Option<facade_core::Axis>),
    /// Auto-subdivide the whole photo, replacing the document, after the user confirmed it.
    ReplaceBySubdivide,
    /// Detect windows and doors and model the selected shapes (the whole facade when nothing is
    /// selected) around them, as one undo step; edited leaves are kept.
    AutoModel,
    /// Open the Rectify tool on the document's source photo.
    OpenRectify,
    /// Rectify from the tool's corners and replace the document (one undo step).
    ApplyRectify,
    CloseRectify,
    /// Open the Rules and resize tool.
    OpenRules,
    /// Replace the document by the tool's resized one (one undo step).
    ApplyResize,
    /// Save the tool's resized document (and its photo beside it) as a new file.
    SaveResized(PathBuf),
    CloseRules,
    /// Focus the 3D view on the selection (F).
    Focus,
    /// Leave focus (Esc).
    LeaveFocus,
    /// Ask facade-split for groups of similar tiles.
    SuggestGroups,
    /// Accept (make a group of) or reject suggestion `index`.
    Suggestion {
        index: usize,
        accept: bool,
    },
    /// Make a group of the selected shapes.
    GroupSelection,
    DissolveGroup(GroupId),
    /// Select every member of a group.
    SelectGroup(GroupId),
    /// Open the file prompt for an action.
    Prompt(PathAction),
    /// Carry out a file action on a path (asking first when it would lose unsaved changes or
    /// replace a file).
    File(PathAction, PathBuf),
    /// Carry out a file action the user confirmed.
    FileConfirmed(PathAction, PathBuf),
    Save,
    /// Replace the document with the autosave it was offered.
    Recover(PathBuf),
    /// Save, then close (asks for a path first when untitled).
    SaveAndQuit,
    /// Close the window even with unsaved changes.
    QuitDiscarding,
    Quit,
}

impl EditorApp {
    /// Applies one command. Errors are logged and shown in the status line; the document is
    /// unchanged when an edit fails.
    pub fn apply(&mut self, ctx: &egui::Context, cmd: UiCommand) {
        let s = &mut self.session;
        match cmd {
            UiCommand::Edit(edit) => {
                if let Err(e) = s.apply(&edit) {
                    self.report(format!("cannot {}: {e}", edit.label()));
                }
            }
            UiCommand::EndGesture => s.end_gesture(),
            UiCommand::Undo => {
                let label = s.history().undo_label().map(str::to_owned);
                self.status = match (s.undo(), label) {
                    (true, Some(l)) => format!("undid {l}"),
                    _ => "nothing to undo".into(),
                };
                // In the log too, so the panel's history of what happened stays whole.
                tracing::info!(target: "facade_app::editor", "{}", self.status);
            }
            UiCommand::Redo => {
                let label = s.history().redo_label().map(str::to_owned);
                self.status = match (s.redo(), label) {
                    (true, Some(l)) => format!("redid {l}"),
                    _ => "nothing to redo".into(),
                };
                tracing::info!(target: "facade_app::editor", "{}", self.status);
            }
            UiCommand::Select { shape, extend } => {
                if extend {
                    s.selection.toggle(shape);
                } else {
                    s.selection.select_only(shape);
                }
            }
            UiCommand::ClearSelection => s.selection.clear(),
            UiCommand::Hover(h) => s.selection.hovered = h,
            UiCommand::AutoSplit(axis) => {
                let kind = match axis {
                    Some(a) => super::autosplit::AutoSplitKind::Leaves(
                        a,
                        s.selection.selected.iter().copied().collect(),
                    ),
                    // The same selection rule as Auto model: the selected shapes, or the whole
                    // facade when nothing is selected.
                    // Edits on those leaves, or on the other members of their groups (a
                    // split applies to every member), are replaced: ask first.
                    None if !s.selection.selected.is_empty() => {
                        let leaves: Vec<_> = s
                            .selection
                            .selected
                            .iter()
                            .flat_map(|&id| s.doc().tree().leaves_under(id))
                            .collect();
                        let warning = subdivide_warning(s, &leaves);
                        let kind = super::autosplit::AutoSplitKind::SubdivideLeaves(leaves);
                        if let Some(warning) = warning {
                            self.confirm_replace = Some(warning);
                            self.confirm_kind = Some(kind);
                            return;
                        }
                        kind
                    }
                    // Nothing selected: the whole document is replaced, so ask first when
                    // there is anything to lose.
                    None => match replace_warning(s) {
                        Some(warning) => {
                            self.confirm_replace = Some(warning);
                            self.confirm_kind = Some(super::autosplit::AutoSplitKind::Subdivide);
                            return;
                        }
                        None => super::autosplit::AutoSplitKind::Subdivide,
                    },
                };
                self.start_job(kind);
            }
            UiCommand::ReplaceBySubdivide => {
                self.confirm_replace = None;
                let kind = self
                    .confirm_kind
                    .take()
                    .unwrap_or(super::autosplit::AutoSplitKind::Subdivide);
                self.start_job(kind);
            }
            UiCommand::AutoModel => {
                let selected = s.selection.selected.iter().copied().collect();
                self.start_job(super::autosplit::AutoSplitKind::Model(selected));
            }
            UiCommand::OpenRectify => {
                match super::rectify_tool::open(s.doc(), self.doc_path.as_deref(), &self.photo_path)
                {
                    Ok(tool) => {
                        self.status = format!("rectify {}", tool.source_path.display());
                        self.rectify = Some(tool);
                    }
                    Err(e) => self.report(format!("cannot rectify: {e:#}")),
                }
            }
            UiCommand::ApplyRectify => {
                let Some(tool) = &self.rectify else { return };
                match tool.apply(
                    self.session.doc(),
                    self.doc_path.as_deref(),
                    &self.state_dir,
                ) {
                    Ok((doc, png)) => match self.session.replace_document(doc, "rectify photo") {
                        Ok(()) => {
                            self.rectify = None;
                            self.status = format!("rectified into {}", png.display());
                            tracing::info!(target: "facade_app::editor", "{}", self.status);
                        }
                        Err(e) => self.report(format!("cannot rectify: {e}")),
                    },
                    Err(e) => self.report(format!("cannot rectify: {e:#}")),
                }
            }
            UiCommand::CloseRectify => self.rectify = None,
            UiCommand::OpenRules => {
                match super::rules_tool::open(s.doc(), self.doc_path.as_deref(), &self.photo_path) {
                    Ok(tool) => {
                        self.status = crate::rules_service::summary(&tool.extraction.grammar);
                        self.rules = Some(tool);
                    }
                    Err(e) => self.report(format!("cannot extract the rules: {e:#}")),
                }
            }
            UiCommand::ApplyResize => {
                let Some(tool) = &mut self.rules else { return };
                let target = self
                    .doc_path
                    .clone()
                    .unwrap_or_else(|| self.state_dir.join("untitled.facade"));
                match tool.write_result(&target) {
                    Ok((doc, png)) => match self.session.replace_document(doc, "resize") {
                        Ok(()) => {
                            self.rules = None;
                            self.view3d.set_preview(None);
                            self.status = format!("resized; the photo is {}", png.display());
                            tracing::info!(target: "facade_app::editor", "{}", self.status);
                        }
                        Err(e) => self.report(format!("cannot resize: {e}")),
                    },
                    Err(e) => self.report(format!("cannot resize: {e:#}")),
                }
            }
            UiCommand::SaveResized(path) => {
                let Some(tool) = &mut self.rules else { return };
                let inputs: Vec<&std::path::Path> = self
                    .doc_path
                    .iter()
                    .map(|p| p.as_path())
                    .chain([self.photo_path.as_path()])
                    .collect();
                let saved = crate::service::check_outputs_with_extensions(
                    &[(Some(path.as_path()), facade_core::DOCUMENT_EXTENSION)],
                    &inputs,
                    false,
                )
                .and_then(|()| tool.write_result(&path))
                .and_then(|(doc, _)| Ok(doc.save(&path)?));
                match saved {
                    Ok(()) => {
                        self.status = format!("saved the resized facade as {}", path.display());
                        tracing::info!(target: "facade_app::editor", "{}", self.status);
                    }
                    Err(e) => self.report(format!("cannot save the resized facade: {e:#}")),
                }
            }
            UiCommand::CloseRules => {
                self.rules = None;
                self.view3d.set_preview(None);
            }
            UiCommand::Focus => {
                let sel = s.selection.selected.clone();
                if sel.is_empty() {
                    self.status = "select shapes to focus on".into();
                } else {
                    self.view3d.focus_on(self.session.doc(), &sel, 16.0 / 9.0);
                }
            }
            UiCommand::LeaveFocus => self.view3d.leave_focus(),
            UiCommand::SuggestGroups => {
                let kind = super::autosplit::AutoSplitKind::SuggestGroups;
                self.start_job(kind);
            }
            UiCommand::Suggestion { index, accept } => {
                if index < self.suggested_groups.len() {
                    let members = self.suggested_groups.remove(index);
                    if accept
                        && let Err(e) = self.session.apply(&Edit::CreateGroup {
                            members,
                            name: String::new(),
                        })
                    {
                        self.report(format!("cannot make the suggested group: {e}"));
                    }
                }
            }
            UiCommand::GroupSelection => {
                let members: Vec<ShapeId> = s.selection.selected.iter().copied().collect();
                let edit = Edit::CreateGroup {
                    members,
                    name: String::new(),
                };
                if let Err(e) = s.apply(&edit) {
                    self.report(format!("cannot make a group: {e}"));
                }
            }
            UiCommand::DissolveGroup(g) => {
                if let Err(e) = s.apply(&Edit::DissolveGroup { group: g }) {
                    self.report(format!("cannot dissolve the group: {e}"));
                }
            }
            UiCommand::SelectGroup(g) => {
                if let Some(group) = s.doc().group(g) {
                    s.selection.selected = group.members.iter().copied().collect();
                }
            }
            UiCommand::Prompt(action) => {
                self.prompt = Some(PathPrompt::new(action, self.prompt_default(action)));
            }
            UiCommand::File(action, path) => match self.file_question(action, &path) {
                Some(question) => self.confirm_file = Some((action, path, question)),
                None => self.file_action(ctx, action, path),
            },
            UiCommand::FileConfirmed(action, path) => self.file_action(ctx, action, path),
            UiCommand::Save => match self.doc_path.clone() {
                Some(p) => self.file_action(ctx, PathAction::SaveAs, p),
                None => {
                    self.prompt = Some(PathPrompt::new(
                        PathAction::SaveAs,
                        self.save_as_default().display().to_string(),
                    ))
                }
            },
            UiCommand::Recover(path) => self.recover(&path),
            UiCommand::SaveAndQuit => self.save_and_quit(ctx),
            UiCommand::QuitDiscarding => {
                // The changes are thrown away on purpose: so is their autosave, or the next
                // start would offer them again.
                let autosave =
                    super::files::autosave_path(self.doc_path.as_deref(), &self.state_dir);
                let _ = std::fs::remove_file(autosave);
                self.closing = true;
                ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            }
            UiCommand::Quit => ctx.send_viewport_cmd(egui::ViewportCommand::Close),
        }
    }

    /// Starts a background split job on the current document.
    fn start_job(&mut self, kind: super::autosplit::AutoSplitKind) {
        match self
            .splitter
            .start(self.session.doc(), self.photo_path.clone(), kind)
        {
            Ok(()) => self.splitter_label = self.splitter.job.as_ref().map(|j| j.label.clone()),
            Err(e) => self.report(e),
        }
    }

    /// Logs an error once and shows it in the status line.
    pub(super) fn report(&mut self, message: String) {
        tracing::warn!(target: "facade_app::editor", "{message}");
        self.status = message;
    }
}

/// What auto-subdividing these selected leaves would replace, when there is anything: leaves
/// with edits (a depth, a material, an opacity) among them or among the other members of their
/// groups, which the split reaches too.
fn subdivide_warning(s: &facade_core::EditSession, leaves: &[ShapeId]) -> Option<String> {
    let doc = s.doc();
    let tree = doc.tree();
    let mut reached: std::collections::BTreeSet<ShapeId> = leaves.iter().copied().collect();
    for g in leaves.iter().filter_map(|&leaf| doc.group_of(leaf)) {
        reached.extend(g.members.iter().flat_map(|&m| tree.leaves_under(m)));
    }
    let edited = reached
        .iter()
        .filter(|&&id| {
            tree.get(id)
                .and_then(|sh| sh.leaf())
                .is_some_and(facade_core::LeafAttrs::is_edited)
        })
        .count();
    let more = reached.len() - leaves.len();
    if edited == 0 && more == 0 {
        return None;
    }
    let groups = if more > 0 {
        format!(", and {more} more leaf/leaves of their groups (a split applies to every member)")
    } else {
        String::new()
    };
    Some(format!(
        "Auto-subdivide splits the {} selected leaf/leaves{groups}; {edited} of them have edits \
         (a depth, a material), which the new tiles replace. Undo (Ctrl+Z) brings them back.",
        leaves.len()
    ))
}

/// What applying a rectification would replace (a new document over the rectified photo),
/// when there is anything to lose.
pub(super) fn replace_note(s: &facade_core::EditSession) -> Option<String> {
    let (shapes, groups, edited) = replaced_work(s)?;
    Some(format!(
        "Applying replaces the document made for the old photo: its {shapes} shape(s), \
         {groups} group(s) and {edited} edited leaf/leaves. Undo (Ctrl+Z) brings them back."
    ))
}

/// The shapes, groups and edited leaves a new document would replace, when there is any
/// work (also undo steps of this session).
fn replaced_work(s: &facade_core::EditSession) -> Option<(usize, usize, usize)> {
    let tree = s.doc().tree();
    let shapes = tree.len();
    let groups = s.doc().groups().len();
    let edited = tree
        .leaves()
        .filter(|l| l.leaf().is_some_and(facade_core::LeafAttrs::is_edited))
        .count();
    if shapes <= 1 && groups == 0 && edited == 0 && !s.history().can_undo() {
        return None;
    }
    Some((shapes, groups, edited))
}

/// What auto-subdividing the whole photo would replace, when there is anything: splits (made by
/// hand or earlier), groups, edited leaves, or undo steps of this session.
fn replace_warning(s: &facade_core::EditSession) -> Option<String> {
    let (shapes, groups, edited) = replaced_work(s)?;
    Some(format!(
        "Auto-subdivide replaces the whole document: its {shapes} shape(s), {groups} group(s) \
         and {edited} edited leaf/leaves are replaced by the detected floors and tiles. Undo \
         (Ctrl+Z) brings them back. Select shapes first to subdivide only those."
    ))
}
