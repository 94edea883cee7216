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
    /// X profile sums of the rows of the current band, per column, since the last flush.
    col_energy: Vec<u32>,
    /// Y-oriented energy per column (the X axis's cross profile), since the last flush into
    /// `cross_total`.
    col_cross: Vec<u32>,
    /// Y-oriented energy per column over all rows flushed so far.
    cross_total: Vec<u64>,
    /// The Y-oriented energy of each column of the last row (the Y profile's, summed per band).
    row_energy: Vec<u32>,
    /// Rows summed into `col_energy` and into `col_cross` since each was last flushed.
    energy_rows: usize,
    cross_rows: usize,
    x_bands: usize,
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
            cross_total: vec![0; width + 1],
            row_energy: vec![0; width],
            energy_rows: 0,
            cross_rows: 0,
            x_bands,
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
        if y > 0 && !cur.is_empty() {
            let cross = row_kernel(
                cur,
                &self.prev,
                &mut self.col_energy,
                &mut self.col_cross,
                &mut self.row_energy,
            );
            // Integer band sums, exact in f64 (as the per-band sums of the cross energy were).
            for (s, &(c0, c1)) in self.y_band_cols.iter().enumerate() {
                let e: u64 = self.row_energy[c0..c1].iter().map(|&e| u64::from(e)).sum();
                self.y.energy[s][y] += e as f64;
            }
            self.y.cross[y] += cross as f64;
            self.energy_rows += 1;
            self.cross_rows += 1;
        }
        if self.cross_rows == U32_TERMS {
            self.flush_cross();
        }
        self.prev.copy_from_slice(cur);
        self.row += 1;
        let band = y * self.x_bands / self.height;
        let next_band = (y + 1) * self.x_bands / self.height;
        if next_band != band || self.row == self.height || self.energy_rows == U32_TERMS {
            self.flush_columns(band);
        }
        if self.row == self.height {
            self.flush_cross();
            for (c, &v) in self.x.cross.iter_mut().zip(&self.cross_total) {
                *c = v as f64;
            }
        }
    }

    /// Adds the current band's column sums to its X profile (a band may be flushed in parts:
    /// integer-valued partial sums add exactly).
    fn flush_columns(&mut self, band: usize) {
        for (e, c) in self.x.energy[band]
            .iter_mut()
            .zip(self.col_energy.iter_mut())
        {
            *e += f64::from(*c);
            *c = 0;
        }
        self.energy_rows = 0;
    }

    fn flush_cross(&mut self) {
        for (t, c) in self.cross_total.iter_mut().zip(self.col_cross.iter_mut()) {
            *t += u64::from(*c);
            *c = 0;
        }
        self.cross_rows = 0;
    }
}

/// Oriented energies a 32-bit sum holds: one is at most `4 * 65535` (on the 16-bit scale, in
/// quarters), and `2^14` of them fit 32 bits. Per-column sums are moved to wider ones after
/// this many rows, and a row is summed in runs of this many columns.
const U32_TERMS: usize = 1 << 14;

/// Index ranges of `bands` bands over `0..n`: index `t` is in band `t * bands / n`, the same
/// rule that assigns rows to the X profile's bands (so transposing an image transposes its
/// profiles exactly).
fn band_ranges(n: usize, bands: usize) -> Vec<(usize, usize)> {
    (0..bands)
        .map(|s| ((s * n).div_ceil(bands), ((s + 1) * n).div_ceil(bands)))
        .collect()
}

/// One row: adds the X profile's energy and the X axis's cross energy per column into
/// `col_energy` and `col_cross`, sets `row_energy` to each column's Y-oriented energy (the Y
/// profile's) and returns the row's cross energy (the Y axis's). The image's first column has
/// no horizontal difference.
fn row_kernel(
    cur: &[u16],
    prev: &[u16],
    col_energy: &mut [u32],
    col_cross: &mut [u32],
    row_energy: &mut [u32],
) -> u64 {
    let w = CROSS_WEIGHT_QUARTERS;
    let mut cross = 0u64;
    // The image's first column has no horizontal difference, so its orientation is unknown:
    // it is left out rather than counted as purely vertical-gradient.
    row_energy[0] = 0;
    let mut l = i32::from(cur[0]);
    let (cur, prev) = (&cur[1..], &prev[1..]);
    let (col_energy, col_cross) = (&mut col_energy[1..], &mut col_cross[1..]);
    let row_energy = &mut row_energy[1..];
    // 32-bit lanes (four to a vector, where 64-bit sums took two): the row's sum in runs of
    // `U32_TERMS` columns.
    let runs = cur
        .chunks(U32_TERMS)
        .zip(prev.chunks(U32_TERMS))
        .zip(col_energy.chunks_mut(U32_TERMS))
        .zip(col_cross.chunks_mut(U32_TERMS))
        .zip(row_energy.chunks_mut(U32_TERMS));
    for ((((cur, prev), col_energy), col_cross), row_energy) in runs {
        let mut run_cross = 0u32;
        let cols = col_energy.iter_mut().zip(col_cross.iter_mut());
        for (((&c, &p), (ce, cc)), re) in cur.iter().zip(prev).zip(cols).zip(row_energy) {
            let c = i32::from(c);
            let (ay, ax) = ((c - i32::from(p)).abs(), (c - l).abs());
            l = c;
            let ey = (4 * ay - w * ax).max(0) as u32;
            let ex = (4 * ax - w * ay).max(0) as u32;
            run_cross += ex;
            *re = ey;
            *cc += ey;
            *ce += ex;
        }
        cross += u64::from(run_cross);
    }
    cross
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The definition, one pixel at a time in 64-bit sums: both axes' band profiles.
    fn naive(rows: &[Vec<u16>]) -> (BandProfiles, BandProfiles) {
        let (h, w) = (rows.len(), rows[0].len());
        let (x_bands, y_bands) = (STRIPS.min(h), STRIPS.min(w));
        let band_of_col: Vec<usize> = {
            let ranges = band_ranges(w, y_bands);
            (0..w)
                .map(|c| ranges.iter().position(|&(a, b)| a <= c && c < b).unwrap())
                .collect()
        };
        let mut x_energy = vec![vec![0u64; w + 1]; x_bands];
        let mut x_cross = vec![0u64; w + 1];
        let mut y_energy = vec![vec![0u64; h + 1]; y_bands];
        let mut y_cross = vec![0u64; h + 1];
        let q = CROSS_WEIGHT_QUARTERS;
        for y in 1..h {
            for x in 1..w {
                let c = i32::from(rows[y][x]);
                let ay = (c - i32::from(rows[y - 1][x])).abs();
                let ax = (c - i32::from(rows[y][x - 1])).abs();
                let ey = (4 * ay - q * ax).max(0) as u64;
                let ex = (4 * ax - q * ay).max(0) as u64;
                y_energy[band_of_col[x]][y] += ey;
                y_cross[y] += ex;
                x_energy[y * x_bands / h][x] += ex;
                x_cross[x] += ey;
            }
        }
        let f = |v: Vec<u64>| v.into_iter().map(|e| e as f64).collect::<Vec<f64>>();
        let x = BandProfiles {
            energy: x_energy.into_iter().map(f).collect(),
            cross: f(x_cross),
        };
        let y = BandProfiles {
            energy: y_energy.into_iter().map(f).collect(),
            cross: f(y_cross),
        };
        (x, y)
    }

    fn accumulate(rows: &[Vec<u16>]) -> (BandProfiles, BandProfiles) {
        let mut acc = ProfileAccumulator::new(rows[0].len(), rows.len());
        for row in rows {
            acc.push_row(row);
        }
        (acc.x, acc.y)
    }

    #[test]
    fn profiles_are_the_per_pixel_sums_past_the_32_bit_runs() {
        let mut rng = crate::synth::Rng::new(5);
        let random: Vec<Vec<u16>> = (0..29)
            .map(|_| (0..37).map(|_| (rng.unit() * 65_535.0) as u16).collect())
            .collect();
        // Rows alternating black and white: the largest vertical-edge energy at every pixel,
        // in more rows than a 32-bit column sum holds (the cross sums of the X axis).
        let tall: Vec<Vec<u16>> = (0..U32_TERMS + 40)
            .map(|y| vec![if y % 2 == 0 { 0 } else { 65_535 }; 3])
            .collect();
        // Columns alternating: the largest horizontal-edge energy, in a row segment longer
        // than a 32-bit run and in bands of more rows than a 32-bit column sum holds.
        let wide: Vec<Vec<u16>> = (0..3)
            .map(|_| {
                (0..8 * U32_TERMS + 24)
                    .map(|x| if x % 2 == 0 { 0 } else { 65_535 })
                    .collect()
            })
            .collect();
        let tall_stripes: Vec<Vec<u16>> =
            (0..8 * U32_TERMS + 80).map(|_| vec![0, 65_535]).collect();
        for (name, rows) in [
            ("random", &random),
            ("tall", &tall),
            ("wide", &wide),
            ("tall stripes", &tall_stripes),
        ] {
            assert_eq!(accumulate(rows), naive(rows), "{name}");
        }
        // The sums would have wrapped in 32 bits.
        let (x, _) = accumulate(&tall);
        assert!(x.cross[1] > f64::from(u32::MAX));
        let (x, _) = accumulate(&tall_stripes);
        assert!(x.energy[0][1] > f64::from(u32::MAX));
    }
}
