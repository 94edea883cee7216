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

/// Marks a leaf in [`Forest::feature`].
pub(super) const LEAF_MARK: u8 = u8::MAX;

/// A forest as tables: nodes in pre-order, a split's left child follows it.
pub(super) struct Forest {
    /// The prediction before the first tree.
    pub base: f64,
    /// Each tree's weight (the learning rate).
    pub shrink: f64,
    /// The first node of each tree.
    pub roots: &'static [u16],
    /// The feature a split reads, [`LEAF_MARK`] at a leaf.
    pub feature: &'static [u8],
    /// A split goes left when the feature is at most this.
    pub threshold: &'static [f64],
    /// A split's right child.
    pub right: &'static [u16],
    /// A leaf's value.
    pub leaf: &'static [f64],
    /// How many features the forest reads.
    pub n_features: usize,
}

impl Forest {
    /// The forest's sum for `x` (the features in the order the trees were fitted on).
    fn raw(&self, x: &[f64]) -> f64 {
        debug_assert_eq!(
            x.len(),
            self.n_features,
            "features the forest was fitted on"
        );
        let mut sum = 0.0;
        for &root in self.roots {
            let mut node = usize::from(root);
            loop {
                let f = self.feature[node];
                if f == LEAF_MARK {
                    sum += self.leaf[node];
                    break;
                }
                // The trees were fitted on 32-bit features: compare as they were.
                let v = f64::from(x.get(usize::from(f)).copied().unwrap_or(0.0) as f32);
                node = if v <= self.threshold[node] {
                    node + 1
                } else {
                    usize::from(self.right[node])
                };
            }
        }
        self.base + self.shrink * sum
    }

    /// The predicted overlap of `x`'s box with a window, 0..=1.
    pub(super) fn predict(&self, x: &[f64]) -> f64 {
        self.raw(x).clamp(0.0, 1.0)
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
        // Every split's feature exists, every child index is inside the table and after its
        // parent (so evaluation terminates), every leaf value is finite.
        for (forest, n_features) in [
            (&APPEARANCE, N_FEATURES),
            (&REPETITION, N_FEATURES + N_FEATURES2),
        ] {
            assert_eq!(forest.n_features, n_features);
            let n = forest.feature.len();
            assert_eq!(forest.threshold.len(), n);
            assert_eq!(forest.right.len(), n);
            assert_eq!(forest.leaf.len(), n);
            assert!(!forest.roots.is_empty());
            for i in 0..n {
                if forest.feature[i] == LEAF_MARK {
                    assert!(forest.leaf[i].is_finite());
                } else {
                    assert!(usize::from(forest.feature[i]) < n_features);
                    assert!(forest.threshold[i].is_finite());
                    let r = usize::from(forest.right[i]);
                    assert!(i + 1 < n && r > i + 1 && r < n);
                }
            }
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
        // The features of a dark, bluish, edged, repeated box in line with the seeds against
        // those of a box of plain wall (no contrast, no edges, no twins, wall from edge to
        // edge) away from them.
        let mut window = [0.0; N_FEATURES + N_FEATURES2];
        window[..N_FEATURES].copy_from_slice(&[
            0.8, 1.5, 1.0, -0.5, 1.5, 1.1, 0.8, -0.4, 0.0, 2.5, 0.1, -1.0, 0.0, 0.0, 0.0, 0.0,
        ]);
        window[N_FEATURES..].copy_from_slice(&[3.0, 2.0, 0.05, 0.05, 0.1]);
        let mut wall = [0.0; N_FEATURES + N_FEATURES2];
        wall[..N_FEATURES].copy_from_slice(&[
            0.0, 0.0, 0.0, 0.0, 0.1, 0.05, 0.1, -0.4, 0.0, 0.0, 0.0, 0.3, 0.0, 0.0, 1.0, 1.0,
        ]);
        wall[N_FEATURES..].copy_from_slice(&[-6.0, 0.0, 1.0, 1.0, 1.0]);
        let (pw, pn) = (REPETITION.predict(&window), REPETITION.predict(&wall));
        assert!(pw > 0.5 && pn < 0.15, "window {pw}, wall {pn}");
        let (aw, an) = (
            APPEARANCE.predict(&window[..N_FEATURES]),
            APPEARANCE.predict(&wall[..N_FEATURES]),
        );
        assert!(aw > 0.5 && an < 0.15, "appearance: window {aw}, wall {an}");
    }
}
