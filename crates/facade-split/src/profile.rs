//! Gradient projection profiles, accumulated one working row at a time.
//!
//! For each working pixel the forward differences `dy = I(x, y) - I(x, y - 1)` (located on the
//! boundary between rows `y - 1` and `y`, i.e. at split position `y`) and `dx = I(x, y) -
//! I(x - 1, y)` (at split position `x`) are taken. A horizontal split line is where horizontal
//! edges line up, so the Y profile at `y` sums the *oriented* edge energy
//! `max(0, |dy| - CROSS_WEIGHT * |dx|)`: vertical edges and isotropic texture count against it
//! (Müller et al. 2007, "Image-based procedural modeling of facades", and Lee & Nevatia 2004 use
//! the same idea). The X profile is the mirror image. Nothing of size `width x height` is stored:
//! each row updates per-column and per-row sums.
//!
//! Two additions to a single sum:
//! * Bands: the region is cut into [`STRIPS`] bands across the line direction and each band
//!   has its own profile, so each can be normalised by its own contrast (a shadowed half of the
//!   facade counts as much as the sunlit half).
//! * Cross energy: per position, the other axis's oriented energy summed along the line (for a
//!   horizontal line at row `y`: the vertical-edge energy of row `y`). It is high inside window
//!   rows (frames, mullions, reveals) and low across plain wall, so its steps mark where a row of
//!   windows starts and ends; see [`crate::evidence`].

/// Bands a region is cut into across each line direction. Eight keeps every band at least an
/// eighth of the region wide, enough to hold a window, while a line crossing 5 of 8 bands is
/// clearly "across the region".
pub const STRIPS: usize = 8;

/// Weight of the cross-direction gradient that counts against an edge, in quarters (4 = 1.0).
/// 1.0 cancels isotropic texture and 45-degree edges exactly; Müller et al. use 0.9.
pub const CROSS_WEIGHT_QUARTERS: i32 = 4;

/// Banded edge-energy profiles of one axis. `energy[s][i]` is the oriented edge energy at split
/// position `i` (0..=len) in band `s`.
#[derive(Clone, Debug, PartialEq)]
pub struct BandProfiles {
    pub energy: Vec<Vec<f64>>,
    /// Cross energy per position: the *other* axis's oriented energy summed along the same
    /// lines (for the Y axis, row `y`'s vertical-edge energy). High inside window rows and
    /// columns, low on plain wall: its steps mark where windows start and end.
    pub cross: Vec<f64>,
}

impl BandProfiles {
    fn new(bands: usize, len: usize) -> Self {
        Self {
            energy: vec![vec![0.0; len + 1]; bands],
            cross: vec![0.0; len + 1],
        }
    }

    /// Number of split positions (`len + 1`: position 0 and `len` are the region's borders).
    pub fn positions(&self) -> usize {
        self.energy.first().map_or(0, Vec::len)
    }

    pub fn bands(&self) -> usize {
        self.energy.len()
    }
}

/// Accumulates both axes' profiles from working rows pushed in order.
pub struct ProfileAccumulator {
    width: usize,
    height: usize,
    prev: Vec<u16>,
    row: usize,
    /// X profile sums of the rows of the current band, per column.
    col_energy: Vec<u64>,
    /// Y-oriented energy per column (the X axis's cross profile), over all rows so far.
    col_cross: Vec<u64>,
    x_bands: usize,
    y_bands: usize,
    /// Column ranges of the Y profile's bands.
    y_band_cols: Vec<(usize, usize)>,
    pub x: BandProfiles,
    pub y: BandProfiles,
}

impl ProfileAccumulator {
    pub fn new(width: usize, height: usize) -> Self {
        let x_bands = STRIPS.min(height.max(1));
        let y_bands = STRIPS.min(width.max(1));
        let y_band_cols = band_ranges(width, y_bands);
        Self {
            width,
            height,
            prev: vec![0; width],
            row: 0,
            col_energy: vec![0; width + 1],
            col_cross: vec![0; width + 1],
            x_bands,
            y_bands,
            y_band_cols,
            x: BandProfiles::new(x_bands, width),
            y: BandProfiles::new(y_bands, height),
        }
    }

    /// Adds working row `self.row` (rows must come in order, `width` samples each).
    pub fn push_row(&mut self, cur: &[u16]) {
        debug_assert_eq!(cur.len(), self.width);
        let y = self.row;
        // Row 0 has no vertical difference (see the first column in `row_kernel`).
        for s in (0..self.y_bands).filter(|_| y > 0) {
            let (c0, c1) = self.y_band_cols[s];
            if c0 == c1 {
                continue;
            }
            let sums = row_kernel(
                &cur[c0..c1],
                &self.prev[c0..c1],
                c0.checked_sub(1).map(|c| cur[c]),
                &mut self.col_energy[c0..c1],
                &mut self.col_cross[c0..c1],
            );
            self.y.energy[s][y] += sums.energy as f64;
            self.y.cross[y] += sums.cross as f64;
        }
        self.prev.copy_from_slice(cur);
        self.row += 1;
        let band = y * self.x_bands / self.height;
        let next_band = (y + 1) * self.x_bands / self.height;
        if next_band != band || self.row == self.height {
            self.flush_columns(band);
        }
        if self.row == self.height {
            for (c, &v) in self.x.cross.iter_mut().zip(&self.col_cross) {
                *c = v as f64;
            }
        }
    }

    fn flush_columns(&mut self, band: usize) {
        for (e, c) in self.x.energy[band]
            .iter_mut()
            .zip(self.col_energy.iter_mut())
        {
            *e += *c as f64;
            *c = 0;
        }
    }
}

/// Index ranges of `bands` bands over `0..n`: index `t` is in band `t * bands / n`, the same
/// rule that assigns rows to the X profile's bands (so transposing an image transposes its
/// profiles exactly).
fn band_ranges(n: usize, bands: usize) -> Vec<(usize, usize)> {
    (0..bands)
        .map(|s| ((s * n).div_ceil(bands), ((s + 1) * n).div_ceil(bands)))
        .collect()
}

/// Row sums of one row segment.
struct RowSums {
    energy: u64,
    cross: u64,
}

/// One row segment: returns the Y profile's energy and cross energy of the segment and adds the
/// X profile's energy and cross energy per column into `col_energy` and `col_cross`. `left` is
/// the sample left of the segment, if any (the image's first column has no horizontal
/// difference).
fn row_kernel(
    cur: &[u16],
    prev: &[u16],
    left: Option<u16>,
    col_energy: &mut [u64],
    col_cross: &mut [u64],
) -> RowSums {
    let w = CROSS_WEIGHT_QUARTERS;
    let (mut energy, mut cross) = (0u64, 0u64);
    // The image's first column has no horizontal difference, so its orientation is unknown:
    // it is left out rather than counted as purely vertical-gradient.
    let skip = usize::from(left.is_none());
    let mut l = i32::from(left.unwrap_or(cur[0]));
    let cols = col_energy.iter_mut().zip(col_cross.iter_mut()).skip(skip);
    for ((&c, &p), (ce, cc)) in cur.iter().zip(prev).skip(skip).zip(cols) {
        let c = i32::from(c);
        let (ay, ax) = ((c - i32::from(p)).abs(), (c - l).abs());
        l = c;
        let ey = (4 * ay - w * ax).max(0) as u64;
        let ex = (4 * ax - w * ay).max(0) as u64;
        energy += ey;
        cross += ex;
        *cc += ey;
        *ce += ex;
    }
    RowSums { energy, cross }
}
