//! Selection state. It lives beside the document (it is not saved) and the undo stack restores it.

use std::collections::BTreeSet;

use crate::{ShapeId, ShapeTree};

/// How a shape is shown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShapeState {
    None,
    Hovered,
    Selected,
}

/// Selected shapes and the one under the pointer.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Selection {
    pub selected: BTreeSet<ShapeId>,
    pub hovered: Option<ShapeId>,
}

impl Selection {
    /// Selected wins over hovered.
    pub fn state(&self, id: ShapeId) -> ShapeState {
        if self.selected.contains(&id) {
            ShapeState::Selected
        } else if self.hovered == Some(id) {
            ShapeState::Hovered
        } else {
            ShapeState::None
        }
    }

    /// Selects exactly `id`.
    pub fn select_only(&mut self, id: ShapeId) {
        self.selected.clear();
        self.selected.insert(id);
    }

    /// Adds or removes `id` (Shift/Ctrl click).
    pub fn toggle(&mut self, id: ShapeId) {
        if !self.selected.remove(&id) {
            self.selected.insert(id);
        }
    }

    pub fn clear(&mut self) {
        self.selected.clear();
    }

    /// Drops ids that are not in `tree`.
    pub fn retain_existing(&mut self, tree: &ShapeTree) {
        self.selected.retain(|id| tree.get(*id).is_some());
        self.hovered = self.hovered.filter(|id| tree.get(*id).is_some());
    }
}
