//! Typed errors for edits. Every failing edit leaves the document exactly as it was.

use crate::{Axis, GroupId, MaterialId, ShapeId};

/// A number a user gave, shown in a message: as Rust writes it, except that a very large or
/// very small one is written with an exponent (`1e308`, not 309 digits).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = self.0;
        if v.is_finite() && v != 0.0 && !(1e-4..1e15).contains(&v.abs()) {
            write!(f, "{v:e}")
        } else {
            write!(f, "{v}")
        }
    }
}

/// Why an edit was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EditError {
    #[error("shape {0} does not exist")]
    UnknownShape(ShapeId),
    #[error("group {0} does not exist")]
    UnknownGroup(GroupId),
    #[error("material {0} does not exist")]
    UnknownMaterial(MaterialId),
    #[error("{what} must be a finite number, got {}", Num(*value))]
    NotFinite { what: &'static str, value: f64 },
    #[error("{what} must lie in {min}..={max}, got {}", Num(*value))]
    OutOfRange {
        what: &'static str,
        value: f64,
        min: f64,
        max: f64,
    },
    #[error(
        "render setting {pass:?}.{key:?}: pass and setting names are lowercase identifiers (a-z, 0-9, _)"
    )]
    BadSettingName { pass: String, key: String },
    #[error("shape {0} is already split; only leaves can be split (remove its split lines first)")]
    NotALeaf(ShapeId),
    #[error("shape {0} is a leaf and has no split lines")]
    NotSplit(ShapeId),
    #[error("split position {position} is outside shape {shape} along {axis} ({start}..{end})")]
    PositionOutside {
        shape: ShapeId,
        axis: Axis,
        position: f64,
        start: f64,
        end: f64,
    },
    #[error(
        "a split of {shape} would create a part {size} px wide along {axis}; the minimum is {min} px"
    )]
    TooThin {
        shape: ShapeId,
        axis: Axis,
        size: f64,
        min: f64,
    },
    #[error("give at least one split position")]
    NoPositions,
    #[error("shape {shape} has {lines} split lines; there is no line {index}")]
    NoSuchLine {
        shape: ShapeId,
        index: usize,
        lines: usize,
    },
    #[error("shape {0} is already in group {1}; a shape belongs to at most one group")]
    AlreadyGrouped(ShapeId, GroupId),
    #[error("a group needs at least two distinct shapes, got {0}")]
    GroupTooSmall(usize),
    #[error("shapes {0} and {1} are nested; a group cannot hold a shape and its ancestor")]
    NestedGroupMembers(ShapeId, ShapeId),
    #[error("group member {member} of {group} does not match {shape}: {why}")]
    GroupMismatch {
        group: GroupId,
        shape: ShapeId,
        member: ShapeId,
        why: &'static str,
    },
    /// The edit's result breaks a document invariant; nothing was changed.
    #[error("the result would be an invalid document ({place}: {message}); nothing was changed")]
    Invalid { place: String, message: String },
}

pub type EditResult<T> = Result<T, EditError>;

/// Checks that a value is finite, naming it in the error.
pub(crate) fn finite(what: &'static str, value: f64) -> EditResult<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(EditError::NotFinite { what, value })
    }
}

/// Checks that a value is finite and within `min..=max`.
pub(crate) fn in_range(what: &'static str, value: f64, min: f64, max: f64) -> EditResult<f64> {
    finite(what, value)?;
    if (min..=max).contains(&value) {
        Ok(value)
    } else {
        Err(EditError::OutOfRange {
            what,
            value,
            min,
            max,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::Num;

    #[test]
    fn user_numbers_are_shown_short() {
        let shown = |v: f64| Num(v).to_string();
        assert_eq!(shown(1e308), "1e308");
        assert_eq!(shown(-2.5e-300), "-2.5e-300");
        assert_eq!(shown(5e-8), "5e-8");
        assert_eq!(shown(0.35), "0.35");
        assert_eq!(shown(10000.0), "10000");
        assert_eq!(shown(0.0), "0");
        assert_eq!(shown(f64::NAN), "NaN");
        assert_eq!(shown(f64::INFINITY), "inf");
        assert!(shown(f64::MAX).len() < 30);
        assert_eq!(shown(4294967295.0), "4294967295");
    }
}
