//! Gradient-boosted forests of small regression trees: the element scores. Each forest
//! predicts how well a candidate box fits a window: its overlap (intersection over union)
//! with the nearest true window of the training photos, 0 for a box on no window. A box that
//! takes in a band of wall under its window scores lower than the window's own box, so
//! non-maximum suppression keeps the tight one.
//!
//! The trees live in `forest_appearance.rs` (first stage, appearance features) and
//! `forest_repetition.rs` (second stage, appearance and repetition features), which
//! `scripts/train_elements.py` writes (fitted on cmp_b0001-0060 only). A linear model scores
//! each feature one way; a forest can use a feature whose meaning changes with another (a dark
//! box is a window on a light wall, a light box may be one on a dark wall), which carries
//! better to facades of other styles.

/// A forest as tables of complete trees of one depth in heap order: node `i`'s children are
/// `2 i + 1` (left) and `2 i + 2` (right). A leaf above the last level was copied into both
/// subtrees, so every tree is `depth` steps.
pub(super) struct Forest {
    /// The prediction before the first tree.
    pub base: f64,
    /// Each tree's weight (the learning rate).
    pub shrink: f64,
    /// How many features the forest reads.
    pub n_features: usize,
    /// Levels of splits in each tree.
    pub depth: usize,
    /// The feature each split reads, `2^depth - 1` per tree.
    pub feature: &'static [u8],
    /// A split goes left when the feature is at most this.
    pub threshold: &'static [f64],
    /// Leaf values, `2^depth` per tree.
    pub leaf: &'static [f64],
}

impl Forest {
    /// The features as the trees compare them: fitted on 32-bit features, so compared as
    /// such (NaN goes right, as in the Python check); a feature the forest lacks reads 0.
    fn inputs(&self, x: &[f64]) -> [f64; 32] {
        debug_assert_eq!(
            x.len(),
            self.n_features,
            "features the forest was fitted on"
        );
        let mut xs = [0.0f64; 32];
        for (d, &v) in xs.iter_mut().zip(x) {
            *d = f64::from(v as f32);
        }
        xs
    }

    /// The forest's sums for `G` feature vectors at once: each tree descends for all of them
    /// before the next (the descents are independent chains the processor overlaps), and
    /// each sum still adds its trees' leaves in order, as a lone descent would.
    fn raw_group<const G: usize>(&self, xs: &[[f64; 32]; G]) -> [f64; G] {
        let (internal, leaves) = ((1usize << self.depth) - 1, 1usize << self.depth);
        let splits = self.feature.chunks_exact(internal);
        let thresholds = self.threshold.chunks_exact(internal);
        let mut sums = [0.0f64; G];
        for ((f, t), l) in splits.zip(thresholds).zip(self.leaf.chunks_exact(leaves)) {
            let mut at = [0usize; G];
            for _ in 0..self.depth {
                for (i, x) in at.iter_mut().zip(xs) {
                    let v = x[usize::from(f[*i]) & 31];
                    *i = 2 * *i + 1 + usize::from(v > t[*i] || v.is_nan());
                }
            }
            for (s, i) in sums.iter_mut().zip(at) {
                *s += l[i - internal];
            }
        }
        sums.map(|s| self.base + self.shrink * s)
    }

    /// The predicted overlap of `x`'s box with a window, 0..=1.
    pub(super) fn predict(&self, x: &[f64]) -> f64 {
        self.raw_group(&[self.inputs(x)])[0].clamp(0.0, 1.0)
    }

    /// [`predict`](Self::predict) of every vector, four at a time.
    pub(super) fn predict_all<X: AsRef<[f64]>>(&self, rows: &[X]) -> Vec<f64> {
        let mut out = Vec::with_capacity(rows.len());
        let mut groups = rows.chunks_exact(4);
        for g in &mut groups {
            let xs = [0, 1, 2, 3].map(|k| self.inputs(g[k].as_ref()));
            out.extend(self.raw_group(&xs).map(|v| v.clamp(0.0, 1.0)));
        }
        out.extend(groups.remainder().iter().map(|x| self.predict(x.as_ref())));
        out
    }
}

/// The first-stage forest (appearance features).
pub(super) const APPEARANCE: Forest = super::forest_appearance::FOREST;
/// The second-stage forest (appearance, then repetition features).
pub(super) const REPETITION: Forest = super::forest_repetition::FOREST;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::score::{N_FEATURES, N_FEATURES2};

    #[test]
    fn trees_are_well_formed() {
        // Whole trees, every split's feature exists, no threshold is NaN, every leaf value is
        // finite, and the forest has the trees it was written with.
        for (forest, n_features) in [
            (&APPEARANCE, N_FEATURES),
            (&REPETITION, N_FEATURES + N_FEATURES2),
        ] {
            assert_eq!(forest.n_features, n_features);
            // `inputs` keeps the features in a fixed array of 32.
            assert!(n_features <= 32);
            assert!((1..=8).contains(&forest.depth));
            let (internal, leaves) = ((1 << forest.depth) - 1, 1 << forest.depth);
            let trees = forest.leaf.len() / leaves;
            assert!(trees >= 1);
            assert_eq!(forest.leaf.len(), trees * leaves);
            assert_eq!(forest.feature.len(), trees * internal);
            assert_eq!(forest.threshold.len(), trees * internal);
            assert!(forest.feature.iter().all(|&f| usize::from(f) < n_features));
            assert!(forest.threshold.iter().all(|t| !t.is_nan()));
            assert!(forest.leaf.iter().all(|v| v.is_finite()));
        }
    }

    #[test]
    fn probability_is_bounded_on_extreme_features() {
        for v in [f64::NAN, f64::INFINITY, -f64::INFINITY, 1e300, -1e300, 0.0] {
            let x = [v; N_FEATURES + N_FEATURES2];
            for p in [APPEARANCE.predict(&x[..N_FEATURES]), REPETITION.predict(&x)] {
                assert!(p.is_finite() && (0.0..=1.0).contains(&p), "{v}: {p}");
            }
        }
    }

    #[test]
    fn the_forest_separates_a_window_from_plain_wall() {
        // The features of a dark, bluish, edged, repeated box in line with the seeds and like
        // them against those of a box of plain wall (no contrast, no edges, no twins, wall
        // from edge to edge) away from them and unlike them.
        let mut window = [0.0; N_FEATURES + N_FEATURES2];
        window[..N_FEATURES].copy_from_slice(&[
            0.8, 1.5, 1.0, -0.5, 1.5, 1.1, 0.8, -0.4, 0.0, 2.5, 0.1, -1.0, 0.0, 0.0, 0.0, 0.0, 0.8,
            0.1,
        ]);
        window[N_FEATURES..].copy_from_slice(&[3.0, 2.0, 0.05, 0.05, 0.1, 0.8]);
        let mut wall = [0.0; N_FEATURES + N_FEATURES2];
        wall[..N_FEATURES].copy_from_slice(&[
            0.0, 0.0, 0.0, 0.0, 0.1, 0.05, 0.1, -0.4, 0.0, 0.0, 0.0, 0.3, 0.0, 0.0, 1.0, 1.0, 0.0,
            0.0,
        ]);
        wall[N_FEATURES..].copy_from_slice(&[-6.0, 0.0, 1.0, 1.0, 1.0, 0.0]);
        let (pw, pn) = (REPETITION.predict(&window), REPETITION.predict(&wall));
        assert!(pw > 0.5 && pn < 0.15, "window {pw}, wall {pn}");
        let (aw, an) = (
            APPEARANCE.predict(&window[..N_FEATURES]),
            APPEARANCE.predict(&wall[..N_FEATURES]),
        );
        assert!(aw > 0.5 && an < 0.15, "appearance: window {aw}, wall {an}");
    }

    #[test]
    fn grouped_predictions_are_the_lone_ones() {
        let mut rng = crate::synth::Rng::new(3);
        for n in [0usize, 1, 3, 4, 5, 9, 64] {
            let rows: Vec<[f64; N_FEATURES + N_FEATURES2]> = (0..n)
                .map(|_| std::array::from_fn(|_| rng.unit() * 6.0 - 3.0))
                .collect();
            let all = REPETITION.predict_all(&rows);
            let lone: Vec<f64> = rows.iter().map(|x| REPETITION.predict(x)).collect();
            assert_eq!(all, lone, "{n} rows");
            let firsts: Vec<&[f64]> = rows.iter().map(|x| &x[..N_FEATURES]).collect();
            let lone: Vec<f64> = firsts.iter().map(|x| APPEARANCE.predict(x)).collect();
            assert_eq!(APPEARANCE.predict_all(&firsts), lone, "{n} rows");
            // The test needs scores that differ.
            if n >= 9 {
                assert!(lone.iter().any(|&p| (p - lone[0]).abs() > 1e-3), "{lone:?}");
            }
        }
    }
}
