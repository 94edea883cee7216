//! A gradient-boosted forest of small regression trees: the second-stage element score.
//!
//! The trees live in `forest_trees.rs`, which `scripts/train_elements.py` writes (fitted on
//! cmp_b0001-0060 only). A logistic model scores a feature linearly; a forest can use a feature
//! whose meaning changes with another (a dark box is a window on a light wall, a light box
//! may be one on a dark wall), which carries better to facades of other styles.

use super::forest_trees::{BASE, FEATURE, LEAF, RIGHT, ROOTS, SHRINK, THRESHOLD};

/// Marks a leaf in [`FEATURE`].
pub(super) const LEAF_MARK: u8 = u8::MAX;

/// The forest's log-odds of `x` (the features in the order the trees were fitted on).
fn raw(x: &[f64]) -> f64 {
    let mut sum = 0.0;
    for &root in ROOTS.iter() {
        let mut node = usize::from(root);
        loop {
            let f = FEATURE[node];
            if f == LEAF_MARK {
                sum += LEAF[node];
                break;
            }
            // The trees were fitted on 32-bit features: compare as they were.
            let v = f64::from(x.get(usize::from(f)).copied().unwrap_or(0.0) as f32);
            node = if v <= THRESHOLD[node] {
                node + 1
            } else {
                usize::from(RIGHT[node])
            };
        }
    }
    BASE + SHRINK * sum
}

/// The forest's probability that `x` is an element, 0..=1.
pub(super) fn probability(x: &[f64]) -> f64 {
    let z = raw(x).clamp(-40.0, 40.0);
    1.0 / (1.0 + (-z).exp())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::elements::score::{N_FEATURES, N_FEATURES2};

    #[test]
    fn trees_are_well_formed() {
        // Every split's features exist, every child index is inside the table and after its
        // parent (so evaluation terminates), every leaf value is finite.
        let n = FEATURE.len();
        assert_eq!(THRESHOLD.len(), n);
        assert_eq!(RIGHT.len(), n);
        assert_eq!(LEAF.len(), n);
        assert!(!ROOTS.is_empty());
        for i in 0..n {
            if FEATURE[i] == LEAF_MARK {
                assert!(LEAF[i].is_finite());
            } else {
                assert!(usize::from(FEATURE[i]) < N_FEATURES + N_FEATURES2);
                assert!(THRESHOLD[i].is_finite());
                assert!(i + 1 < n && usize::from(RIGHT[i]) > i + 1 && usize::from(RIGHT[i]) < n);
            }
        }
    }

    #[test]
    fn probability_is_bounded_on_extreme_features() {
        for v in [f64::NAN, f64::INFINITY, -f64::INFINITY, 1e300, -1e300, 0.0] {
            let x = [v; N_FEATURES + N_FEATURES2];
            let p = probability(&x);
            assert!(p.is_finite() && (0.0..=1.0).contains(&p), "{v}: {p}");
        }
    }

    #[test]
    fn the_forest_separates_a_window_from_plain_wall() {
        // Stage-1 features of a dark, bluish, edged, repeated box against those of a box of
        // plain wall (no contrast, no edges, no twins), both with the repetition features of a
        // box in line with the seeds.
        let mut window = [0.0; N_FEATURES + N_FEATURES2];
        window[..N_FEATURES].copy_from_slice(&[
            0.8, 1.5, 1.0, -0.5, 1.5, 1.1, 0.8, -0.4, 0.0, 2.5, 0.1, -1.0, 0.0, 0.0,
        ]);
        window[N_FEATURES..].copy_from_slice(&[3.0, 2.0, 0.05, 0.05, 0.1]);
        let mut wall = [0.0; N_FEATURES + N_FEATURES2];
        wall[..N_FEATURES].copy_from_slice(&[
            0.0, 0.0, 0.0, 0.0, 0.1, 0.05, 0.1, -0.4, 0.0, 0.0, 0.0, 0.3, 0.0, 0.0,
        ]);
        wall[N_FEATURES..].copy_from_slice(&[-6.0, 0.0, 1.0, 1.0, 1.0]);
        let (pw, pn) = (probability(&window), probability(&wall));
        assert!(pw > 0.5 && pn < 0.1, "window {pw}, wall {pn}");
    }
}
