//! Edits as plain data, so the editor's panels can return them and apply them in one place, and
//! an edit session that records each one for undo.

use serde::{Deserialize, Serialize};

use crate::history::CoalesceKey;
use crate::{
    Axis, DirectionalLight, EditResult, Facade, GroupId, History, MaterialId, RenderSettings,
    Selection, ShapeId,
};

/// One undoable edit of a document.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Edit {
    Split {
        shape: ShapeId,
        axis: Axis,
        positions: Vec<f64>,
    },
    MoveSplit {
        shape: ShapeId,
        line: usize,
        position: f64,
    },
    RemoveSplit {
        shape: ShapeId,
        line: usize,
    },
    SetDepth {
        shapes: Vec<ShapeId>,
        depth_m: f64,
    },
    SetMaterial {
        shapes: Vec<ShapeId>,
        material: MaterialId,
    },
    SetOpacity {
        shapes: Vec<ShapeId>,
        opacity: f64,
    },
    CreateGroup {
        members: Vec<ShapeId>,
        name: String,
    },
    DissolveGroup {
        group: GroupId,
    },
    SetLight(DirectionalLight),
    SetRenderSettings(RenderSettings),
    SetMetresPerPx(f64),
    /// Fixed or floating for the rules; `None` is the automatic decision.
    SetSizing {
        shapes: Vec<ShapeId>,
        sizing: Option<crate::rules::Sizing>,
    },
}

impl Edit {
    /// A short description for menus ("Undo split").
    pub fn label(&self) -> &'static str {
        match self {
            Self::Split { .. } => "split",
            Self::MoveSplit { .. } => "move split line",
            Self::RemoveSplit { .. } => "remove split line",
            Self::SetDepth { .. } => "set depth",
            Self::SetMaterial { .. } => "set material",
            Self::SetOpacity { .. } => "set opacity",
            Self::CreateGroup { .. } => "make group",
            Self::DissolveGroup { .. } => "dissolve group",
            Self::SetLight(_) => "change light",
            Self::SetRenderSettings(_) => "change render settings",
            Self::SetMetresPerPx(_) => "change scale",
            Self::SetSizing { .. } => "set fixed or floating",
        }
    }

    fn coalesce_key(&self) -> Option<CoalesceKey> {
        match self {
            Self::MoveSplit { shape, line, .. } => Some(CoalesceKey::MoveSplit {
                shape: *shape,
                line: *line,
            }),
            Self::SetDepth { shapes, .. } => Some(CoalesceKey::Depth(shapes.clone())),
            Self::SetOpacity { shapes, .. } => Some(CoalesceKey::Opacity(shapes.clone())),
            Self::SetRenderSettings(_) => Some(CoalesceKey::RenderSettings),
            Self::SetLight(_) => Some(CoalesceKey::Light),
            Self::SetMetresPerPx(_) => Some(CoalesceKey::MetresPerPx),
            _ => None,
        }
    }

    /// Applies the edit to `doc`; on error `doc` is unchanged.
    pub fn apply(&self, doc: &mut Facade) -> EditResult<()> {
        match self {
            Self::Split {
                shape,
                axis,
                positions,
            } => doc.split(*shape, *axis, positions).map(drop),
            Self::MoveSplit {
                shape,
                line,
                position,
            } => doc.move_split(*shape, *line, *position),
            Self::RemoveSplit { shape, line } => doc.remove_split(*shape, *line).map(drop),
            Self::SetDepth { shapes, depth_m } => doc.set_depth(shapes, *depth_m),
            Self::SetMaterial { shapes, material } => doc.set_material(shapes, *material),
            Self::SetOpacity { shapes, opacity } => doc.set_opacity(shapes, *opacity),
            Self::CreateGroup { members, name } => doc.create_group(members, name).map(drop),
            Self::DissolveGroup { group } => doc.dissolve_group(*group),
            Self::SetLight(light) => doc.set_light(light.clone()),
            Self::SetRenderSettings(r) => doc.set_render_settings(r.clone()),
            Self::SetMetresPerPx(s) => doc.set_metres_per_px(*s),
            Self::SetSizing { shapes, sizing } => doc.set_sizing(shapes, *sizing),
        }
    }
}

/// A document with its undo history and selection.
#[derive(Clone, Debug)]
pub struct EditSession {
    pub doc: Facade,
    pub history: History,
    pub selection: Selection,
    /// Edits since the last save (or load).
    dirty: bool,
}

impl EditSession {
    pub fn new(doc: Facade) -> Self {
        Self {
            doc,
            history: History::default(),
            selection: Selection::default(),
            dirty: false,
        }
    }

    /// Applies an edit and records it for undo. A failed edit changes nothing and records nothing.
    pub fn apply(&mut self, edit: &Edit) -> EditResult<()> {
        let before = self.doc.clone();
        edit.apply(&mut self.doc)?;
        self.history
            .record(&before, &self.selection, edit.label(), edit.coalesce_key());
        self.selection.retain_existing(self.doc.tree());
        self.dirty = true;
        Ok(())
    }

    /// Replaces the whole document as one undoable step (for example with the result of an
    /// automatic subdivision computed elsewhere). An invalid document is refused and nothing
    /// changes.
    pub fn replace_document(&mut self, doc: Facade, label: &str) -> EditResult<()> {
        crate::validate::check(&doc)?;
        self.history.record(&self.doc, &self.selection, label, None);
        self.doc = doc;
        self.selection.retain_existing(self.doc.tree());
        self.dirty = true;
        Ok(())
    }

    /// Undoes the last step; returns false when there is nothing to undo.
    pub fn undo(&mut self) -> bool {
        self.step(History::undo)
    }

    /// Redoes the last undone step; returns false when there is nothing to redo.
    pub fn redo(&mut self) -> bool {
        self.step(History::redo)
    }

    fn step(
        &mut self,
        f: fn(&mut History, &Facade, &Selection) -> Option<(Facade, Selection)>,
    ) -> bool {
        let Some((doc, mut selection)) = f(&mut self.history, &self.doc, &self.selection) else {
            return false;
        };
        self.doc = doc;
        selection.retain_existing(self.doc.tree());
        self.selection = selection;
        self.dirty = true;
        true
    }

    /// Whether there are changes since the last save.
    pub fn is_dirty(&self) -> bool {
        self.dirty
    }

    /// Marks the document as having unsaved changes (for example after recovering an autosave).
    pub fn mark_dirty(&mut self) {
        self.dirty = true;
    }

    /// Marks the document saved.
    pub fn mark_saved(&mut self) {
        self.dirty = false;
    }
}
