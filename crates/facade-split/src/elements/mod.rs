//! Element detection: the windows and doors of a rectified facade photo.
//!
//! # Method
//!
//! 1. **Working image** (`work.rs`): the photo box-downsampled so its longer side is at most
//!    [`ElementParams::max_work_px`] (more for elongated photos), with its colour (blue minus
//!    red, saturation) when the photo has colour; black borders left by an earlier
//!    rectification (dark runs touching the image edge) are masked out.
//! 2. **Contrast against the wall** (`contrast.rs`): the wall level of each row is the median
//!    of the rows around it (4 % of the height either side); a pixel's contrast is its
//!    difference from that level in units of the photo's median luminance. The threshold is
//!    Otsu's split of the photo's own contrast histogram, never under
//!    [`ElementParams::min_contrast`].
//! 3. **Window network** (`cnn.rs`): a small U-Net, fitted on cmp_b0001-0060, maps the
//!    working image to a window probability per pixel (at a quarter of the working size,
//!    interpolated back onto it).
//! 4. **Candidates** (`candidates.rs`, `blobs.rs`): the tiles of the split-line subdivision
//!    (floors from the whole photo's horizontal lines, tiles from each floor's own vertical
//!    lines), each also trimmed to its contrast; unions of up to three tiles that one element
//!    spans (stacked across a transom line, side by side across a mullion line); and the blobs
//!    of four contrast masks (either way at the threshold, darker at 0.7, 1 and 1.4 times it),
//!    closed across mullions, opened against wires, kept when they fill an element-shaped box,
//!    each also grown by its frame; and the regions where the network's probability is over
//!    one half.
//! 5. **Scoring** (`score.rs`, `forest.rs`): eighteen features of a box against the ring of
//!    wall around it (contrast share, darkness, colour and saturation difference, edge
//!    strength on its four sides, texture, shape, size, twins among the candidates, the
//!    longest band of wall rows or columns inside it, the network's mean probability inside
//!    it and in the ring), every one relative to the photo's own statistics. A
//!    gradient-boosted forest of 100 depth-3 trees predicts from them each box's overlap with
//!    a window and picks the confident boxes (seeds: 0.5, or within 0.8 of the
//!    photo's best when none reaches it). Copies of the seeds (`repeat.rs`: a seed's patch
//!    with a margin of wall, found again over the whole image by normalised cross-correlation)
//!    join the candidates, so a window column or a floor the split lines missed still gets
//!    boxes. A second forest predicts the overlap again from the appearance features together
//!    with the agreement with the facade's repetition as the seeds show it (twins, distance to
//!    the nearest row's top and bottom and column's left and right, size against the median,
//!    and the likeness of the box's patch to a seed's elsewhere). Greedy non-maximum
//!    suppression keeps the best boxes (as they are: moving their edges to the strongest
//!    gradient nearby lowered F1 once the forests scored tight boxes highest). The forests were fitted on cmp_b0001-0060 only.
//! 6. **Consensus** (`score.rs`, `consensus.rs`): facades repeat. Each empty cell of the grid
//!    the kept boxes form (rows and columns of two or more) is scored as a candidate of its own,
//!    so a window that a tree, a sign or a reflection spoiled is restored by its twins; boxes
//!    that agree in size with their column take its median left and right, and their row's
//!    median top and bottom.
//! 7. **Doors**: a box of the lowest row whose column stays contrast down to the facade's
//!    bottom is extended there (unless most of the row would be: that is a plinth); tall ones
//!    are doors.
//!
//! Every constant is a fraction of the image, of a profile's own statistics, or of the
//! neighbouring elements' sizes; nothing depends on the pixel count.

mod blobs;
mod candidates;
mod cnn;
mod consensus;
mod contrast;
mod forest;
#[rustfmt::skip]
mod forest_appearance;
#[rustfmt::skip]
mod forest_repetition;
mod repeat;
mod score;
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
    /// The best second-stage score of the photo's candidates (0..=1; 0 without candidates).
    pub best_score: f64,
    /// The second-stage score a box needed on this photo: [`ElementParams::min_score`], or
    /// less on a photo whose best box scores under 0.814 (see there).
    pub score_threshold: f64,
    /// Whether the photo was seen in colour (its mean saturation at least 0.01; the least
    /// colourful photo of cmp-dev has 0.023). The detector uses colour: grey copies of
    /// cmp-dev score window F1 0.779 / 0.638 (tuned / held-out half) against 0.827 / 0.682 in
    /// colour (before the window network, which was fitted with grey copies among its
    /// training crops, 0.540 / 0.397 against 0.741 / 0.605).
    pub in_colour: bool,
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
    /// The window-probability network's map.
    pub network_ms: f64,
    /// Candidates (split lines, tiles, blobs) and their scoring.
    pub candidates_ms: f64,
    /// Consensus over rows and columns, and doors.
    pub consensus_ms: f64,
}

impl Elements {
    /// A sentence for the log when this photo's threshold was lowered below `min_score` (the
    /// one asked for; see [`ElementParams::min_score`]), naming both and the best score.
    /// A lowering too small to show at two decimals is not noted ("0.35 instead of 0.35").
    pub fn threshold_note(&self, min_score: f64) -> Option<String> {
        let shown = |v: f64| format!("{v:.2}");
        (self.score_threshold < min_score && shown(self.score_threshold) != shown(min_score)).then(
            || {
                format!(
                    "element threshold {:.2} instead of {:.2}: the best box scores {:.2}, a style \
                 the detector doubts",
                    self.score_threshold, min_score, self.best_score
                )
            },
        )
    }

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
    /// A candidate is an element when its second-stage score (the overlap with a window the
    /// forest predicts for its box) reaches this (default 0.35, chosen on cmp_b0001-0060 for
    /// window F1; range 0..=1): lower finds more windows and more false ones. On a photo
    /// whose best box scores below 0.814 (a style the forests doubt), the threshold is scaled
    /// by that best score over 0.814 (0.43 of it at the default), when that best is at least
    /// 0.5 (a box the forests believe; below, `min_score` holds).
    pub min_score: f64,
    /// Use the repetition of the facade (default true): see the module docs.
    pub consensus: bool,
    /// Write every candidate's box, features and second-stage score to this file as JSON
    /// lines (for `scripts/train_elements.py`; default none).
    pub dump_candidates: Option<std::path::PathBuf>,
    /// Window-probability network weights to use in place of the embedded ones (an export of
    /// `scripts/train_cnn.py`; for `scripts/train_elements.py`, which scores each training
    /// photo with a network that did not see it; default none).
    pub network: Option<std::path::PathBuf>,
}

impl ElementParams {
    /// The default [`ElementParams::min_score`].
    pub const DEFAULT_MIN_SCORE: f64 = 0.35;
}

impl Default for ElementParams {
    fn default() -> Self {
        Self {
            max_work_px: 384,
            min_contrast: 0.08,
            min_score: Self::DEFAULT_MIN_SCORE,
            consensus: true,
            dump_candidates: None,
            network: None,
        }
    }
}

/// Detects the windows and doors of a rectified facade photo.
pub fn detect_elements(image: LumaRef<'_>, params: &ElementParams) -> Result<Elements, SplitError> {
    detect_elements_rgb(image, None, params)
}

/// [`detect_elements`] with the photo's colour: `rgb` holds its 8-bit RGB samples (row-major,
/// `3 * width * height`), which add the colour features (glass is bluer and greyer than most
/// walls). A buffer of the wrong size is ignored.
pub fn detect_elements_rgb(
    image: LumaRef<'_>,
    rgb: Option<&[u8]>,
    params: &ElementParams,
) -> Result<Elements, SplitError> {
    let work_px = segment::stretched_work_px(
        params.max_work_px.clamp(32, 4096),
        image.width_px(),
        image.height_px(),
    );
    let ms = |t: Instant| t.elapsed().as_secs_f64() * 1e3;
    let t = Instant::now();
    let work = work::WorkImage::new(image, rgb, work_px);
    let work_ms = ms(t);
    let t = Instant::now();
    let contrast = contrast::Contrast::new(&work, params.min_contrast);
    let contrast_ms = ms(t);
    let t = Instant::now();
    let loaded;
    let net = match &params.network {
        None => cnn::Net::embedded(),
        Some(path) => {
            loaded = cnn::Net::load(path)?;
            &loaded
        }
    };
    let window_map = net.window_map(&work).upsampled(work.width, work.height);
    let network_ms = ms(t);
    let t = Instant::now();
    let cands = candidates::candidates(image, &work, &contrast, &window_map);
    let selected = score::select(&work, &contrast, &window_map, &cands, params.min_score);
    if let Some(path) = &params.dump_candidates {
        dump(path, &work, &selected.dumped);
    }
    let mut found = segment::Found {
        rows: blobs::rows_of(selected.kept),
        threshold: contrast.threshold,
    };
    let candidates_ms = ms(t);
    let t = Instant::now();
    if params.consensus {
        consensus::apply(&mut found, &contrast, &work);
    }
    let mut elements = found.into_elements(&work);
    elements.best_score = selected.best_score;
    elements.score_threshold = selected.score_threshold;
    elements.timings = ElementTimings {
        work_ms,
        contrast_ms,
        network_ms,
        candidates_ms,
        consensus_ms: ms(t),
    };
    Ok(elements)
}

fn dump(path: &std::path::Path, work: &work::WorkImage, all: &[score::Dumped]) {
    use std::io::Write as _;
    let Ok(mut f) = std::fs::File::create(path) else {
        return;
    };
    for (b, feats, feats2, s2) in all {
        let line = format!(
            "{{\"box\": [{}, {}, {}, {}], \"f\": {:?}, \"f2\": {:?}, \"score\": {s2:?}}}",
            work.px_x(b.x0),
            work.px_y(b.y0),
            work.px_x(b.x1),
            work.px_y(b.y1),
            feats,
            feats2
        );
        let _ = writeln!(f, "{line}");
    }
}
