//! Undo and redo as a stack of serialized document snapshots, bounded by a memory budget and a
//! step count.

use std::collections::VecDeque;

use crate::{Facade, Selection};

/// One step that can be undone: the document before the edit, and the selection then.
#[derive(Clone, Debug)]
struct Entry {
    snapshot: Vec<u8>,
    selection: Selection,
    label: String,
}

/// Identifies edits that merge into the previous step when repeated: dragging one split line, or
/// dragging a slider of the same attribute of the same shapes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum CoalesceKey {
    MoveSplit { shape: crate::ShapeId, line: usize },
    Depth(Vec<crate::ShapeId>),
    Opacity(Vec<crate::ShapeId>),
    RenderSettings,
    Light,
    MetresPerPx,
}

/// The undo and redo stacks.
#[derive(Clone, Debug)]
pub struct History {
    undo: VecDeque<Entry>,
    redo: Vec<Entry>,
    bytes: usize,
    budget_bytes: usize,
    max_steps: usize,
    last_key: Option<CoalesceKey>,
}

impl Default for History {
    fn default() -> Self {
        Self::new(Self::DEFAULT_BUDGET_BYTES, Self::DEFAULT_MAX_STEPS)
    }
}

impl History {
    /// Default memory budget for all snapshots together: 64 MiB.
    pub const DEFAULT_BUDGET_BYTES: usize = 64 << 20;
    /// Default maximum number of undo steps.
    pub const DEFAULT_MAX_STEPS: usize = 1000;

    /// A history keeping at most `max_steps` undo steps and `budget_bytes` of snapshots.
    pub fn new(budget_bytes: usize, max_steps: usize) -> Self {
        Self {
            undo: VecDeque::new(),
            redo: Vec::new(),
            bytes: 0,
            budget_bytes,
            max_steps: max_steps.max(1),
            last_key: None,
        }
    }

    /// Records the state before an edit. An edit with the same coalesce key as the previous one
    /// merges into it (the older "before" state is kept). Clears redo.
    pub fn record(
        &mut self,
        before: &Facade,
        selection: &Selection,
        label: &str,
        key: Option<CoalesceKey>,
    ) {
        let merge =
            key.is_some() && key == self.last_key && self.redo.is_empty() && !self.undo.is_empty();
        self.last_key = key;
        self.clear_redo();
        if merge {
            return;
        }
        let entry = Entry {
            snapshot: before.to_snapshot(),
            selection: selection.clone(),
            label: label.to_owned(),
        };
        self.bytes += entry.snapshot.len();
        self.undo.push_back(entry);
        self.enforce_bounds();
    }

    /// Ends a gesture: the next edit starts a new step even if it has the same key.
    pub fn end_gesture(&mut self) {
        self.last_key = None;
    }

    /// Undoes one step: returns the earlier document and selection, storing `current` for redo.
    pub fn undo(&mut self, current: &Facade, selection: &Selection) -> Option<(Facade, Selection)> {
        let entry = self.undo.pop_back()?;
        self.bytes -= entry.snapshot.len();
        self.last_key = None;
        let redo = Entry {
            snapshot: current.to_snapshot(),
            selection: selection.clone(),
            label: entry.label.clone(),
        };
        self.bytes += redo.snapshot.len();
        self.redo.push(redo);
        let doc = Facade::from_snapshot(&entry.snapshot);
        self.enforce_bounds();
        Some((doc, entry.selection))
    }

    /// Redoes one undone step.
    pub fn redo(&mut self, current: &Facade, selection: &Selection) -> Option<(Facade, Selection)> {
        let entry = self.redo.pop()?;
        self.bytes -= entry.snapshot.len();
        self.last_key = None;
        let undo = Entry {
            snapshot: current.to_snapshot(),
            selection: selection.clone(),
            label: entry.label.clone(),
        };
        self.bytes += undo.snapshot.len();
        self.undo.push_back(undo);
        let doc = Facade::from_snapshot(&entry.snapshot);
        self.enforce_bounds();
        Some((doc, entry.selection))
    }

    fn clear_redo(&mut self) {
        for e in self.redo.drain(..) {
            self.bytes -= e.snapshot.len();
        }
    }

    /// Drops the oldest undo steps until both bounds hold.
    fn enforce_bounds(&mut self) {
        while self.undo.len() > self.max_steps
            || (self.bytes > self.budget_bytes && !self.undo.is_empty())
        {
            let old = self.undo.pop_front().expect("not empty");
            self.bytes -= old.snapshot.len();
        }
    }

    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }
    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }
    pub fn undo_len(&self) -> usize {
        self.undo.len()
    }
    pub fn redo_len(&self) -> usize {
        self.redo.len()
    }
    /// Bytes held by all snapshots.
    pub fn memory_bytes(&self) -> usize {
        self.bytes
    }
    /// Label of the step [`Self::undo`] would undo.
    pub fn undo_label(&self) -> Option<&str> {
        self.undo.back().map(|e| e.label.as_str())
    }
    /// Label of the step [`Self::redo`] would redo.
    pub fn redo_label(&self) -> Option<&str> {
        self.redo.last().map(|e| e.label.as_str())
    }
}
