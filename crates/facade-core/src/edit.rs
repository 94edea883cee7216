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

/// Counters that move when a part of a session's document changes, so a viewer re-uploads
/// only what changed instead of comparing copies of the document every frame. Each value is
/// unique across sessions (one counter for the process): a new document never reuses the
/// revisions of an old one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Revisions {
    /// The shape tree and the scale (what the boxes are).
    pub geometry: u64,
    pub materials: u64,
    /// The photo reference (path, size, hash).
    pub photo: u64,
    pub light: u64,
    pub render: u64,
    pub camera: u64,
    /// Groups, rules and everything else that is not drawn.
    pub other: u64,
}

static NEXT_REVISION: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(1);

fn next_revision() -> u64 {
    NEXT_REVISION.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
}

impl Revisions {
    /// Every part new: the revisions of a document that is not edited through a session (a
    /// preview), unique like any other.
    pub fn fresh() -> Self {
        let r = next_revision();
        Self {
            geometry: r,
            materials: r,
            photo: r,
            light: r,
            render: r,
            camera: r,
            other: r,
        }
    }

    /// Moves the counters of the parts in which `after` differs from `before` (run once per
    /// change, not per frame).
    fn note(&mut self, before: &Facade, after: &Facade) {
        let r = next_revision();
        let bump = |changed: bool, counter: &mut u64| {
            if changed {
                *counter = r;
            }
        };
        bump(
            before.tree() != after.tree() || before.metres_per_px() != after.metres_per_px(),
            &mut self.geometry,
        );
        bump(before.materials() != after.materials(), &mut self.materials);
        bump(before.photo() != after.photo(), &mut self.photo);
        bump(before.light() != after.light(), &mut self.light);
        bump(
            before.render_settings() != after.render_settings(),
            &mut self.render,
        );
        bump(before.camera() != after.camera(), &mut self.camera);
        bump(before != after, &mut self.other);
    }
}

/// A document with its undo history and selection. The document changes only through
/// [`Self::apply`], [`Self::replace_document`], undo and redo (and [`Self::rebase`] for a
/// save under another name), each of which records the step and moves the [`Revisions`] of
/// the parts it changed.
#[derive(Clone, Debug)]
pub struct EditSession {
    doc: Facade,
    history: History,
    pub selection: Selection,
    /// Edits since the last save (or load).
    dirty: bool,
    /// The document as last saved (or loaded): undo or redo back to it is not a change.
    saved: Option<Facade>,
    revisions: Revisions,
}

impl EditSession {
    pub fn new(doc: Facade) -> Self {
        Self {
            saved: Some(doc.clone()),
            doc,
            history: History::default(),
            selection: Selection::default(),
            dirty: false,
            revisions: Revisions::fresh(),
        }
    }

    /// A session whose history keeps to `history`'s limits.
    pub fn with_history(doc: Facade, history: History) -> Self {
        Self {
            history,
            ..Self::new(doc)
        }
    }

    /// The document.
    pub fn doc(&self) -> &Facade {
        &self.doc
    }

    /// The undo history.
    pub fn history(&self) -> &History {
        &self.history
    }

    /// The revisions of the document's parts.
    pub fn revisions(&self) -> Revisions {
        self.revisions
    }

    /// Applies an edit and records it for undo. A failed edit changes nothing and records nothing.
    pub fn apply(&mut self, edit: &Edit) -> EditResult<()> {
        let before = self.doc.clone();
        edit.apply(&mut self.doc)?;
        self.history
            .record(&before, &self.selection, edit.label(), edit.coalesce_key());
        self.selection.retain_existing(self.doc.tree());
        self.dirty = true;
        self.revisions.note(&before, &self.doc);
        Ok(())
    }

    /// Ends the current coalescing gesture: the next edit starts an undo step of its own.
    pub fn end_gesture(&mut self) {
        self.history.end_gesture();
    }

    /// Replaces the document by `doc`, the same document saved under another name (its photo
    /// path rebased), without an undo step; the document is marked saved.
    pub fn rebase(&mut self, doc: Facade) {
        self.revisions.note(&self.doc, &doc);
        self.saved = Some(doc.clone());
        self.doc = doc;
        self.dirty = false;
    }

    /// Replaces the whole document as one undoable step (for example with the result of an
    /// automatic subdivision computed elsewhere). An invalid document is refused and nothing
    /// changes.
    pub fn replace_document(&mut self, doc: Facade, label: &str) -> EditResult<()> {
        crate::validate::check(&doc)?;
        self.history.record(&self.doc, &self.selection, label, None);
        self.revisions.note(&self.doc, &doc);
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
        let Some((mut doc, mut selection)) = f(&mut self.history, &self.doc, &self.selection)
        else {
            return false;
        };
        // A step saved before a save under another name holds the photo's path as it was
        // then, relative to the old place; the same photo (size and hash) keeps today's path.
        let (old, now) = (&doc.photo, &self.doc.photo);
        if old != now
            && (old.width_px, old.height_px, &old.content_hash)
                == (now.width_px, now.height_px, &now.content_hash)
        {
            doc.photo = now.clone();
        }
        self.revisions.note(&self.doc, &doc);
        self.doc = doc;
        selection.retain_existing(self.doc.tree());
        self.selection = selection;
        // Back at the saved document (undo of every edit since the save): no change to save.
        self.dirty = self.saved.as_ref() != Some(&self.doc);
        true
    }

    /// Whether there are changes since the last save.
    pub fn is_dirty(&self) -> bool {
        self.dirty
    }

    /// Marks the document as having unsaved changes (for example after recovering an autosave:
    /// it is not the file at the document's path).
    pub fn mark_dirty(&mut self) {
        self.dirty = true;
        self.saved = None;
    }

    /// Marks the document saved.
    pub fn mark_saved(&mut self) {
        self.dirty = false;
        self.saved = Some(self.doc.clone());
    }
}
