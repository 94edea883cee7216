//! Materials and per-leaf attributes.

use serde::{Deserialize, Serialize};

use crate::MaterialId;

/// How a surface is shaded.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum MaterialKind {
    /// The photo texture, lit diffusely.
    Plain,
    /// Glass: a dielectric that reflects the sky (and the ground below the horizon) by its
    /// Fresnel reflectance over the photo's window, about 4 % head-on and most of the light at
    /// grazing angles.
    Glass {
        /// Index of refraction, 1..=3 (default 1.5, window glass).
        ior: f64,
        /// Roughness of the surface, 0 (a mirror) ..=1 (default 0.05: float glass with a slight
        /// ripple); blurs the reflection and widens the sun's highlight.
        roughness: f64,
    },
}

impl MaterialKind {
    /// Glass with the default index of refraction and roughness.
    pub const GLASS: Self = Self::Glass {
        ior: 1.5,
        roughness: 0.05,
    };
}

/// A named material that leaves refer to by id.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    pub id: MaterialId,
    pub name: String,
    pub kind: MaterialKind,
}

impl Material {
    /// Id of the default plain material every new document has.
    pub const PLAIN: MaterialId = MaterialId(0);
    /// Id of the default glass material every new document has.
    pub const GLASS: MaterialId = MaterialId(1);

    /// The two materials of a new document: plain (`m0`) and glass (`m1`).
    pub fn defaults() -> Vec<Self> {
        vec![
            Self {
                id: Self::PLAIN,
                name: "plain".into(),
                kind: MaterialKind::Plain,
            },
            Self {
                id: Self::GLASS,
                name: "glass".into(),
                kind: MaterialKind::GLASS,
            },
        ]
    }

    pub fn is_glass(&self) -> bool {
        matches!(self.kind, MaterialKind::Glass { .. })
    }
}

/// Attributes of a leaf shape.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LeafAttrs {
    /// Offset of the front face from the wall in metres: negative is recessed (windows),
    /// positive protrudes (cornices). Range -100..=100, default 0.
    pub depth_m: f64,
    /// The material; must exist in the document. Default `m0` (plain).
    pub material: MaterialId,
    /// Opacity 0..=1, default 1.
    pub opacity: f64,
}

impl LeafAttrs {
    /// Largest |depth| accepted, in metres.
    pub const MAX_ABS_DEPTH_M: f64 = 100.0;

    /// The leaf was given a depth or a material other than plain (by hand or by an automatic
    /// step): automatic modeling keeps such leaves, and replacing them needs asking.
    pub fn is_edited(&self) -> bool {
        self.depth_m != 0.0 || self.material != Material::PLAIN
    }
}

impl Default for LeafAttrs {
    fn default() -> Self {
        Self {
            depth_m: 0.0,
            material: Material::PLAIN,
            opacity: 1.0,
        }
    }
}
