//! Property test: random edit sequences keep every invariant; undoing everything returns the
//! initial document; redoing everything returns the final one; save -> load is the identity.

mod common;

use common::doc;
use facade_core::{Axis, Edit, EditSession, Facade, Material, Node, ShapeId, validate};
use proptest::prelude::*;

#[derive(Clone, Debug)]
enum Op {
    Split {
        pick: usize,
        y: bool,
        fractions: Vec<f64>,
    },
    Move {
        pick: usize,
        line: usize,
        fraction: f64,
    },
    Remove {
        pick: usize,
        line: usize,
    },
    Depth {
        pick: usize,
        depth_m: f64,
    },
    Opacity {
        pick: usize,
        opacity: f64,
    },
    Glass {
        pick: usize,
        glass: bool,
    },
    Group {
        picks: Vec<usize>,
    },
    Dissolve {
        pick: usize,
    },
    Undo,
    Redo,
}

fn op() -> impl Strategy<Value = Op> {
    let pick = 0usize..64;
    prop_oneof![
        4 => (pick.clone(), any::<bool>(), prop::collection::vec(0.0f64..1.0, 1..4))
            .prop_map(|(pick, y, fractions)| Op::Split { pick, y, fractions }),
        2 => (pick.clone(), 0usize..4, 0.0f64..1.0).prop_map(|(pick, line, fraction)| Op::Move { pick, line, fraction }),
        1 => (pick.clone(), 0usize..4).prop_map(|(pick, line)| Op::Remove { pick, line }),
        1 => (pick.clone(), -1.0f64..1.0).prop_map(|(pick, depth_m)| Op::Depth { pick, depth_m }),
        1 => (pick.clone(), 0.0f64..=1.0).prop_map(|(pick, opacity)| Op::Opacity { pick, opacity }),
        1 => (pick.clone(), any::<bool>()).prop_map(|(pick, glass)| Op::Glass { pick, glass }),
        1 => prop::collection::vec(pick.clone(), 1..4).prop_map(|picks| Op::Group { picks }),
        1 => pick.prop_map(|pick| Op::Dissolve { pick }),
        1 => Just(Op::Undo),
        1 => Just(Op::Redo),
    ]
}

fn nth_shape(d: &Facade, pick: usize) -> ShapeId {
    let ids: Vec<ShapeId> = d.tree().shapes().map(|s| s.id).collect();
    ids[pick % ids.len()]
}

/// Turns an abstract op into an edit on the current document (None for undo/redo).
fn to_edit(d: &Facade, op: &Op) -> Option<Edit> {
    let shape_of = |pick| nth_shape(d, pick);
    Some(match op {
        Op::Split { pick, y, fractions } => {
            let shape = shape_of(*pick);
            let axis = if *y { Axis::Y } else { Axis::X };
            let r = d.tree().get(shape).unwrap().rect;
            let (s0, size) = (r.range(axis).0, r.size(axis));
            Edit::Split {
                shape,
                axis,
                positions: fractions.iter().map(|f| s0 + f * size).collect(),
            }
        }
        Op::Move {
            pick,
            line,
            fraction,
        } => {
            let shape = shape_of(*pick);
            let s = d.tree().get(shape).unwrap();
            let axis = s.split_axis().unwrap_or(Axis::X);
            let position = s.rect.range(axis).0 + fraction * s.rect.size(axis);
            Edit::MoveSplit {
                shape,
                line: *line,
                position,
            }
        }
        Op::Remove { pick, line } => Edit::RemoveSplit {
            shape: shape_of(*pick),
            line: *line,
        },
        Op::Depth { pick, depth_m } => Edit::SetDepth {
            shapes: vec![shape_of(*pick)],
            depth_m: *depth_m,
        },
        Op::Opacity { pick, opacity } => Edit::SetOpacity {
            shapes: vec![shape_of(*pick)],
            opacity: *opacity,
        },
        Op::Glass { pick, glass } => Edit::SetMaterial {
            shapes: vec![shape_of(*pick)],
            material: if *glass {
                Material::GLASS
            } else {
                Material::PLAIN
            },
        },
        Op::Group { picks } => Edit::CreateGroup {
            members: picks.iter().map(|p| shape_of(*p)).collect(),
            name: String::new(),
        },
        Op::Dissolve { pick } => {
            let g = d.groups().get(pick % d.groups().len().max(1))?;
            Edit::DissolveGroup { group: g.id }
        }
        Op::Undo | Op::Redo => return None,
    })
}

/// Invariants beyond `validate::check`: children's areas sum to the parent's, sizes >= minimum.
fn check_invariants(d: &Facade) -> Result<(), TestCaseError> {
    validate::check(d).map_err(|p| TestCaseError::fail(p.to_string()))?;
    for s in d.tree().shapes() {
        prop_assert!(s.rect.width() >= d.min_shape_px() && s.rect.height() >= d.min_shape_px());
        if let Node::Split { children, .. } = &s.node {
            let sum: f64 = children
                .iter()
                .map(|c| d.tree().get(*c).unwrap().rect.area())
                .sum();
            prop_assert!(
                (sum - s.rect.area()).abs() <= 1e-9 * s.rect.area(),
                "areas {sum} vs {}",
                s.rect.area()
            );
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 10_000, ..ProptestConfig::default() })]

    #[test]
    fn random_edit_sequences_keep_invariants(ops in prop::collection::vec(op(), 1..14)) {
        let initial = doc(240, 160);
        let mut s = EditSession::new(initial.clone());
        let mut steps = 0;
        for op in &ops {
            match op {
                Op::Undo => { s.undo(); }
                Op::Redo => { s.redo(); }
                _ => {
                    let Some(edit) = to_edit(s.doc(), op) else { continue };
                    let before = s.doc().clone();
                    if s.apply(&edit).is_err() {
                        prop_assert_eq!(s.doc(), &before, "failed edit {:?} changed the document", edit);
                    } else {
                        steps += 1;
                    }
                }
            }
            check_invariants(s.doc())?;
        }
        let fin = s.doc().clone();
        let back = Facade::from_json(fin.to_json_pretty().as_bytes()).map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_eq!(&back, &fin, "save -> load changed the document");
        while s.redo() {}
        let tip = s.doc().clone();
        while s.undo() {}
        prop_assert_eq!(s.doc(), &initial, "undoing everything after {} edits", steps);
        while s.redo() {}
        prop_assert_eq!(s.doc(), &tip, "redoing everything returns the newest state");
    }
}
