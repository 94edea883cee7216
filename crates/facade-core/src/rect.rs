//! Axis-aligned rectangles in photo space (pixels, x to the right, y down).

use serde::{Deserialize, Serialize};

/// A split axis. A split along [`Axis::X`] cuts with vertical lines at x positions and gives
/// children side by side; along [`Axis::Y`] it cuts with horizontal lines at y positions and gives
/// children stacked top to bottom.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    X,
    Y,
}

impl Axis {
    /// The other axis.
    pub fn other(self) -> Self {
        match self {
            Self::X => Self::Y,
            Self::Y => Self::X,
        }
    }
}

impl std::fmt::Display for Axis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::X => "x",
            Self::Y => "y",
        })
    }
}

/// A rectangle `[x0, x1) x [y0, y1)` in photo pixels. Serialized as `[x0, y0, x1, y1]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "Vec<f64>", into = "[f64; 4]")]
pub struct Rect {
    pub x0: f64,
    pub y0: f64,
    pub x1: f64,
    pub y1: f64,
}

impl TryFrom<Vec<f64>> for Rect {
    type Error = String;

    fn try_from(v: Vec<f64>) -> Result<Self, String> {
        match v.as_slice() {
            &[x0, y0, x1, y1] => Ok(Self { x0, y0, x1, y1 }),
            other => Err(format!(
                "a rectangle is 4 numbers [x0, y0, x1, y1], found {}",
                other.len()
            )),
        }
    }
}

impl From<[f64; 4]> for Rect {
    fn from([x0, y0, x1, y1]: [f64; 4]) -> Self {
        Self { x0, y0, x1, y1 }
    }
}

impl From<Rect> for [f64; 4] {
    fn from(r: Rect) -> Self {
        [r.x0, r.y0, r.x1, r.y1]
    }
}

impl Rect {
    pub fn new(x0: f64, y0: f64, x1: f64, y1: f64) -> Self {
        Self { x0, y0, x1, y1 }
    }

    /// The interval `(start, end)` of the rectangle along `axis`.
    pub fn range(&self, axis: Axis) -> (f64, f64) {
        match axis {
            Axis::X => (self.x0, self.x1),
            Axis::Y => (self.y0, self.y1),
        }
    }

    /// A copy with the interval along `axis` replaced.
    pub fn with_range(&self, axis: Axis, start: f64, end: f64) -> Self {
        let mut r = *self;
        match axis {
            Axis::X => (r.x0, r.x1) = (start, end),
            Axis::Y => (r.y0, r.y1) = (start, end),
        }
        r
    }

    pub fn width(&self) -> f64 {
        self.x1 - self.x0
    }

    pub fn height(&self) -> f64 {
        self.y1 - self.y0
    }

    /// Extent along `axis`.
    pub fn size(&self, axis: Axis) -> f64 {
        let (a, b) = self.range(axis);
        b - a
    }

    pub fn area(&self) -> f64 {
        self.width() * self.height()
    }

    pub fn is_finite(&self) -> bool {
        [self.x0, self.y0, self.x1, self.y1]
            .iter()
            .all(|v| v.is_finite())
    }

    /// Whether the point lies inside (left/top edges inclusive, right/bottom exclusive).
    pub fn contains(&self, x: f64, y: f64) -> bool {
        x >= self.x0 && x < self.x1 && y >= self.y0 && y < self.y1
    }
}

/// Maps `v` from `[old0, old1]` to `[new0, new1]` linearly. The end points map exactly onto the
/// new end points, so shapes that shared a boundary before a remap still share it afterwards.
pub(crate) fn remap(v: f64, old0: f64, old1: f64, new0: f64, new1: f64) -> f64 {
    if v == old0 {
        new0
    } else if v == old1 {
        new1
    } else {
        new0 + (v - old0) * (new1 - new0) / (old1 - old0)
    }
}
