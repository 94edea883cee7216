//! Element detection: the windows and doors of a rectified facade photo.
//!
//! # Method
//!
//! 1. **Working image** (`work.rs`): the photo box-downsampled so its longer side is at most
//!    [`ElementParams::max_work_px`] (more for elongated photos); black borders left by an
//!    earlier rectification (dark runs touching the image edge) are masked out.
//! 2. **Contrast against the wall** (`contrast.rs`): the wall level of each row is the median
//!    of the rows around it (4 % of the height either side: wall bands and piers outnumber the
//!    openings); a pixel's contrast is its difference from that level in units of the photo's
//!    median luminance, so dark glass on light plaster and bright windows in dark brick both
//!    count. The threshold is Otsu's split of the photo's own contrast histogram, never under
//!    [`ElementParams::min_contrast`].
//! 3. **Tiles** (`segment.rs`): the split lines give floors (the whole photo's horizontal
//!    lines) and tiles (each floor's own vertical lines); a tile holds an element when at least
//!    [`ElementParams::tile_share`] of it is contrast, and its shape is an element's. Tiles of
//!    consecutive floors that stack into one element (a transom line) and touching halves of
//!    one element (a mullion line) are merged; slivers far lower than the typical element
//!    (ledge shadows) are dropped.
//! 4. **Consensus** (`consensus.rs`): facades repeat. A box needs a twin of its size in its row
//!    or its column; boxes are clustered into columns across rows; a box spanning several
//!    columns (a tree, a sign, a shadow joining windows) is cut into the column boxes it covers;
//!    a well-supported column's window missing in one row is restored when its cell still shows
//!    some contrast; a box that agrees in size with its column takes the column's median left
//!    and right, and the row's median top and bottom.
//! 5. **Doors**: a box of the lowest row whose column stays contrast down to the facade's
//!    bottom is extended there (unless most of the row would be: that is a plinth); tall ones
//!    are doors.
//!
//! Every constant is a fraction of the image, of a profile's own statistics, or of the
//! neighbouring elements' sizes; nothing depends on the pixel count.

mod consensus;
mod contrast;
mod segment;
mod work;

use std::time::Instant;

use crate::{LumaRef, SplitError};

/// What an element is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ElementKind {
    Window,
    Door,
}

/// A box in photo pixels, `[left, top, right, bottom]` with `left < right`, `top < bottom`.
pub type BoxPx = [f64; 4];

/// One detected element.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Element {
    pub kind: ElementKind,
    pub rect_px: BoxPx,
    /// Index of the window row (0 at the top) the element belongs to.
    pub row: usize,
    /// Index of the column cluster the element belongs to (shared across rows).
    pub column: usize,
}

/// Everything the detector found in a photo.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Elements {
    /// Elements sorted by row, then by left edge.
    pub elements: Vec<Element>,
    /// The window rows as `(top, bottom)` in photo pixels, top to bottom.
    pub rows_px: Vec<(f64, f64)>,
    /// Median distance between the tops of consecutive window rows, in photo pixels (the
    /// storey pitch), when there are at least two rows.
    pub floor_pitch_px: Option<f64>,
    /// The contrast threshold Otsu chose (dimensionless, relative darkness).
    pub contrast_threshold: f64,
    /// Time spent in each stage.
    pub timings: ElementTimings,
}

/// Milliseconds per stage of [`detect_elements`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ElementTimings {
    /// Downsampling to the working image and masking borders.
    pub work_ms: f64,
    /// Wall levels, contrast and its threshold.
    pub contrast_ms: f64,
    /// Split lines (floors, then each floor's tiles) and the tiles that hold elements.
    pub tiles_ms: f64,
    /// Consensus over rows and columns, and doors.
    pub consensus_ms: f64,
}

impl Elements {
    /// The boxes of one kind.
    pub fn boxes(&self, kind: ElementKind) -> Vec<BoxPx> {
        self.elements
            .iter()
            .filter(|e| e.kind == kind)
            .map(|e| e.rect_px)
            .collect()
    }
}

/// Detector settings; all fractions are of the photo's size unless stated.
#[derive(Clone, Debug, PartialEq)]
pub struct ElementParams {
    /// Longer side of the working image in pixels (default 384, range 32..=4096).
    pub max_work_px: u32,
    /// Smallest contrast against the wall (difference from the row band's wall level, in units
    /// of the photo's median luminance) that counts as an element pixel (default 0.08, range
    /// 0..1), a floor under the photo's own Otsu threshold.
    pub min_contrast: f64,
    /// A tile holds an element when at least this share of its pixels differ from the wall by
    /// the contrast threshold (default 0.5, range 0..=1).
    pub tile_share: f64,
    /// Use the repetition of the facade (default true): see the module docs.
    pub consensus: bool,
}

impl Default for ElementParams {
    fn default() -> Self {
        Self {
            max_work_px: 384,
            min_contrast: 0.08,
            tile_share: 0.5,
            consensus: true,
        }
    }
}

/// Detects the windows and doors of a rectified facade photo.
pub fn detect_elements(image: LumaRef<'_>, params: &ElementParams) -> Result<Elements, SplitError> {
    let work_px = segment::stretched_work_px(
        params.max_work_px.clamp(32, 4096),
        image.width_px(),
        image.height_px(),
    );
    let ms = |t: Instant| t.elapsed().as_secs_f64() * 1e3;
    let t = Instant::now();
    let work = work::WorkImage::new(image, work_px);
    let work_ms = ms(t);
    let t = Instant::now();
    let contrast = contrast::Contrast::new(&work, params.min_contrast);
    let contrast_ms = ms(t);
    let t = Instant::now();
    let mut found = segment::segment_tiles(image, &work, &contrast, params);
    let tiles_ms = ms(t);
    let t = Instant::now();
    if params.consensus {
        consensus::apply(&mut found, &contrast, &work);
    }
    let mut elements = found.into_elements(&work);
    elements.timings = ElementTimings {
        work_ms,
        contrast_ms,
        tiles_ms,
        consensus_ms: ms(t),
    };
    Ok(elements)
}
