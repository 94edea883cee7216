//! Stable identifiers. Ids are allocated from a counter stored in the document, so they survive
//! save/load and undo/redo unchanged.

use serde::{Deserialize, Serialize};

macro_rules! id_type {
    ($(#[$doc:meta])* $name:ident, $prefix:literal) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
        #[serde(transparent)]
        pub struct $name(pub u64);

        impl std::fmt::Display for $name {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, concat!($prefix, "{}"), self.0)
            }
        }
    };
}

id_type!(
    /// Identifies a shape (a node of the shape tree). Displayed as `s12`.
    ShapeId,
    "s"
);
id_type!(
    /// Identifies a group of shapes edited together. Displayed as `g3`.
    GroupId,
    "g"
);
id_type!(
    /// Identifies a material. Displayed as `m1`.
    MaterialId,
    "m"
);
