//! Rules: extraction from a tree, resize, CGA and JSON round trips, hostile sizes.

mod common;

use common::doc;
use facade_core::rules::{
    Body, ExtractOptions, Extraction, Part, RulesError, Sizing, SizingReason, extract, parse_cga,
    write_cga,
};
use facade_core::{Axis, Facade, Material, Rect, ShapeId};
use proptest::prelude::*;

const WINDOW_M: f64 = -0.25;

/// A regular facade, 1000 x 800 px at 1 cm per pixel: a 60 px ledge on top, three identical
/// 200 px floors, a 140 px ground floor with a door in the middle. Each floor: a 150 px end
/// bay, then window tile, pier, window, pier, window, pier, window (100 px each), then a 150 px
/// end bay; each window tile is wall 50 | glass 100 | wall 50 from the top.
fn regular() -> Facade {
    let mut d = doc(1000, 800);
    let root = d.tree().root();
    let rows = d
        .split(root, Axis::Y, &[60.0, 260.0, 460.0, 660.0])
        .expect("rows");
    d.set_depth(&[rows[0]], 0.3).expect("ledge");
    for &floor in &rows[1..4] {
        let xs = [150.0, 250.0, 350.0, 450.0, 550.0, 650.0, 750.0, 850.0];
        let tiles = d.split(floor, Axis::X, &xs).expect("tiles");
        for &t in tiles[1..8].iter().step_by(2) {
            let y0 = d.tree().get(t).expect("tile").rect.y0;
            let parts = d
                .split(t, Axis::Y, &[y0 + 50.0, y0 + 150.0])
                .expect("window");
            d.set_depth(&[parts[1]], WINDOW_M).expect("depth");
            d.set_material(&[parts[1]], Material::GLASS).expect("glass");
        }
    }
    let ground = d.split(rows[4], Axis::X, &[450.0, 550.0]).expect("door");
    d.set_depth(&[ground[1]], -0.15).expect("door depth");
    d
}

fn rules_of(d: &Facade) -> Extraction {
    extract(
        d,
        "regular.facade",
        "photo.png".into(),
        None,
        &ExtractOptions::default(),
    )
}

/// Leaf rectangles in tree order (top-down, left to right).
fn leaf_rects(d: &Facade) -> Vec<Rect> {
    let t = d.tree();
    t.leaves_under(t.root())
        .into_iter()
        .filter_map(|l| t.get(l).map(|s| s.rect))
        .collect()
}

fn glass_leaves(d: &Facade) -> Vec<Rect> {
    d.tree()
        .leaves()
        .filter(|l| l.leaf().is_some_and(|a| a.material == Material::GLASS))
        .map(|l| l.rect)
        .collect()
}

/// The children of the root, top to bottom, as (height px, symbol of the row).
fn rows(d: &Facade, e: &Extraction) -> Vec<(f64, String)> {
    let root = d.tree().get(d.tree().root()).expect("root");
    root.children()
        .iter()
        .map(|c| {
            let s = d.tree().get(*c).expect("row");
            (
                s.rect.height(),
                e.symbol_of.get(c).cloned().unwrap_or_default(),
            )
        })
        .collect()
}

#[test]
fn the_regular_facade_gives_repeated_floors_and_window_columns_between_fixed_parts() {
    let d = regular();
    let e = rules_of(&d);
    let g = &e.grammar;
    g.validate().expect("a valid grammar");
    assert_eq!(g.axiom, "Facade");
    let Body::Split { axis, parts } = &g.rule("Facade").expect("axiom").body else {
        panic!("the axiom splits");
    };
    assert_eq!(*axis, Axis::Y);
    assert_eq!(parts.len(), 3, "{parts:?}");
    let Part::Repeat(floors) = &parts[1] else {
        panic!("the floors repeat: {parts:?}");
    };
    assert_eq!(floors.len(), 1);
    assert_eq!(floors[0].sizing, Sizing::Floating);
    assert!((floors[0].size_m - 2.0).abs() < 1e-9);
    for p in [&parts[0], &parts[2]] {
        let Part::One(item) = p else {
            panic!("ledge and ground floor are single parts")
        };
        assert_eq!(
            (item.sizing, item.reason),
            (Sizing::Fixed, SizingReason::BesideRepeat)
        );
    }
    let Part::One(ground) = &parts[2] else {
        unreachable!()
    };
    assert_eq!(ground.symbol, "GroundFloor");
    // Each floor: end bay, (window tile, pier) repeated, the last window tile, end bay.
    let floor = g.rule(&floors[0].symbol).expect("floor rule");
    assert_eq!(floor.instances, 3);
    let Body::Split { axis, parts } = &floor.body else {
        panic!("a floor splits");
    };
    assert_eq!(*axis, Axis::X);
    let shape: Vec<(bool, usize)> = parts
        .iter()
        .map(|p| (matches!(p, Part::Repeat(_)), p.items().len()))
        .collect();
    assert_eq!(
        shape,
        [(false, 1), (true, 2), (false, 1), (false, 1)],
        "{parts:?}"
    );
    // The window inside its tile keeps its height; the wall above and below stretches.
    let tile = g.rule(&parts[1].items()[0].symbol).expect("tile");
    let Body::Split { parts, .. } = &tile.body else {
        panic!("a window tile splits");
    };
    let reasons: Vec<SizingReason> = parts.iter().map(|p| p.items()[0].reason).collect();
    assert_eq!(
        reasons,
        [
            SizingReason::Filler,
            SizingReason::Element,
            SizingReason::Filler
        ]
    );
    assert!(
        g.rule(&parts[1].items()[0].symbol)
            .is_some_and(|r| r.symbol == "Window")
    );
    // Every shape the rules name has a decision where it is a part.
    assert_eq!(e.sizing_of.len(), d.tree().len() - 1);
}

#[test]
fn a_resize_to_the_documents_own_size_reproduces_its_tree() {
    let d = regular();
    let e = rules_of(&d);
    let (w, h) = d.size_m();
    let r = e.resize(w, Some(h), "out.png".into()).expect("own size");
    let (a, b) = (leaf_rects(&d), leaf_rects(&r.doc));
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        let err = [x.x0 - y.x0, x.y0 - y.y0, x.x1 - y.x1, x.y1 - y.y1]
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(err <= 1.0, "{x:?} vs {y:?}");
    }
    assert_eq!(r.doc.groups().len(), d.groups().len());
    // Every leaf copies its own source rectangle.
    for (id, src) in &r.sources {
        assert_eq!(r.doc.tree().get(*id).map(|s| s.rect), Some(*src));
    }
    // And from the grammar alone (mean sizes, which are exact here).
    let g = e
        .grammar
        .resize(w, None, "out.png".into())
        .expect("rules alone");
    // Rules alone do not record the source's copy counts: reported as 0.
    assert!(!g.repeat_counts.is_empty());
    assert!(g.repeat_counts.iter().all(|(_, from, _)| *from == 0));
    assert_eq!(leaf_rects(&g.doc).len(), a.len());
    for (x, y) in a.iter().zip(&leaf_rects(&g.doc)) {
        assert!(
            (x.x0 - y.x0).abs() <= 1.0 && (x.y1 - y.y1).abs() <= 1.0,
            "{x:?} vs {y:?}"
        );
    }
}

#[test]
fn a_wider_facade_gains_window_columns_and_keeps_its_end_bays() {
    let d = regular();
    let e = rules_of(&d);
    // The fixed parts of a floor are 400 px (two end bays and the last window tile), the
    // repeated ones 600 px: at 1600 px the repeat fits exactly twice as many copies.
    let r = e.resize(16.0, None, "out.png".into()).expect("wider");
    let windows = |d: &Facade| glass_leaves(d).len();
    assert_eq!(windows(&d), 12);
    assert_eq!(
        windows(&r.doc),
        3 * (2 * 3 + 1),
        "3 floors of 6 repeated + 1 fixed window"
    );
    // Every window keeps its size: the repeat fits exactly, nothing stretched.
    for w in glass_leaves(&r.doc) {
        assert!(
            (w.width() - 100.0).abs() < 1e-9 && (w.height() - 100.0).abs() < 1e-9,
            "{w:?}"
        );
    }
    // End bays unchanged: the first and last tile of every floor are 150 px wide.
    let root = r.doc.tree().get(r.doc.tree().root()).expect("root");
    for &floor in &root.children()[1..root.children().len() - 1] {
        let tiles = r.doc.tree().get(floor).expect("floor").children().to_vec();
        for t in [tiles[0], tiles[tiles.len() - 1]] {
            let width = r.doc.tree().get(t).expect("tile").rect.width();
            assert!((width - 150.0).abs() < 1e-9, "end bay {width}");
        }
    }
    // Twice the width: more than twice the repeated columns (the end bays do not double),
    // windows stretched by less than half a column.
    let r2 = e.resize(20.0, None, "out.png".into()).expect("twice");
    let n = glass_leaves(&r2.doc).len() / 3 - 1;
    assert!(n >= 2 * 3, "{n} repeated windows per floor");
    for w in glass_leaves(&r2.doc) {
        assert!(
            (w.width() / 100.0 - 1.0).abs() < 0.5 / n as f64 + 1e-9,
            "{w:?}"
        );
    }
    assert!(
        r2.repeat_counts
            .iter()
            .any(|(_, from, to)| *from == 3 && *to == n)
    );
}

#[test]
fn half_the_height_drops_whole_floors_never_the_ground_floor_or_the_ledge() {
    let d = regular();
    let e = rules_of(&d);
    let before = rows(&d, &e);
    for height_m in [4.0, 5.1, 3.4] {
        let r = e
            .resize(10.0, Some(height_m), "out.png".into())
            .expect("lower");
        let re = rules_of(&r.doc);
        let after = rows(&r.doc, &re);
        assert_eq!(
            after.first().map(|r| r.0),
            Some(60.0),
            "the ledge keeps its height"
        );
        assert_eq!(
            after.last().map(|r| r.0),
            Some(140.0),
            "the ground floor keeps its height"
        );
        let floors = &after[1..after.len() - 1];
        assert!(!floors.is_empty() && floors.len() < 3, "{after:?}");
        // Whole floors: their height stays within half a floor of the original pitch.
        for (h, _) in floors {
            assert!(
                (h / 200.0 - 1.0).abs() <= 0.5 / floors.len() as f64 + 1e-9,
                "{h}"
            );
        }
        assert!((r.doc.size_m().1 - height_m).abs() < 1e-9);
    }
    assert_eq!(before.len(), 5);
}

#[test]
fn the_cga_text_parses_back_into_the_same_grammar_and_json_round_trips() {
    for d in [regular(), doc(300, 200)] {
        let g = rules_of(&d).grammar;
        let text = write_cga(&g);
        assert!(text.contains("split(y)") || d.tree().len() == 1, "{text}");
        let back = parse_cga(&text).unwrap_or_else(|e| panic!("{e}\n{text}"));
        assert_eq!(g.difference(&back, 1e-4), None, "{text}");
        let json = serde_json::to_string(&g).expect("json");
        let again: facade_core::rules::Grammar = serde_json::from_str(&json).expect("read back");
        assert_eq!(again, g);
    }
    let text = write_cga(&rules_of(&regular()).grammar);
    // CGA's y axis points up: the ground floor is written first, the ledge last.
    let facade = text
        .lines()
        .skip_while(|l| *l != "Facade -->")
        .nth(1)
        .expect("the axiom's split");
    assert!(
        facade
            .trim_start()
            .starts_with("split(y) { 1.4 : GroundFloor | { ~2 : Floor }* | 0.6 : Ledge }"),
        "{facade}"
    );
    assert!(
        text.contains("t(0, 0, -0.25)") && text.contains("extrude(0.3)"),
        "{text}"
    );
    // A broken text names its line.
    let broken = text.replace("~2 : Floor }*", "~2 : Floor }");
    let err = parse_cga(&broken).expect_err("a repeat without *");
    assert!(err.line > 20 && err.message.contains("'*'"), "{err}");
}

#[test]
fn hostile_sizes_are_refused_with_typed_errors() {
    let d = regular();
    let e = rules_of(&d);
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let r = e.resize(bad, None, "o.png".into());
        assert!(matches!(r, Err(RulesError::BadSize { .. })), "{bad}: {r:?}");
        let r = e.resize(10.0, Some(bad), "o.png".into());
        assert!(matches!(r, Err(RulesError::BadSize { .. })), "{bad}: {r:?}");
    }
    let r = e.resize(1e6, None, "o.png".into());
    assert!(matches!(r, Err(RulesError::TooManyPixels { .. })), "{r:?}");
    // Narrower than the fixed parts of a floor (4 m): refused, naming the floor and the need.
    let r = e.resize(3.0, None, "o.png".into());
    match r {
        Err(RulesError::TooSmall { need_m, got_m, .. }) => {
            assert!(
                need_m > 3.0 && (got_m - 3.0).abs() < 1e-9,
                "{need_m} {got_m}"
            );
        }
        other => panic!("{other:?}"),
    }
    let msg = e
        .resize(3.0, None, "o.png".into())
        .expect_err("small")
        .to_string();
    assert!(
        msg.contains("needs at least") && msg.contains("floating"),
        "{msg}"
    );
    let r = e.resize(1e-4, None, "o.png".into());
    assert!(r.is_err());
}

#[test]
fn a_single_leaf_and_a_tree_without_repetition_resize_by_stretching() {
    let single = doc(300, 200);
    let e = rules_of(&single);
    assert_eq!(e.grammar.rules.len(), 1);
    assert!(matches!(e.grammar.rules[0].body, Body::Terminal(_)));
    let r = e.resize(6.0, Some(1.0), "o.png".into()).expect("stretched");
    assert_eq!(r.doc.tree().len(), 1);
    assert_eq!(
        (r.doc.photo().width_px, r.doc.photo().height_px),
        (600, 100)
    );
    assert_eq!(
        r.sources,
        vec![(r.doc.tree().root(), Rect::new(0.0, 0.0, 300.0, 200.0))]
    );

    let mut d = doc(500, 300);
    let root = d.tree().root();
    let kids = d.split(root, Axis::X, &[40.0, 210.0]).expect("x");
    d.set_depth(&[kids[1]], -0.2).expect("depth");
    d.split(kids[2], Axis::Y, &[75.0]).expect("y");
    let e = rules_of(&d);
    assert_eq!(e.grammar.repeats(), 0);
    let r = e.resize(7.0, None, "o.png".into()).expect("wider");
    // The recessed part is an element and keeps its width; the walls stretch.
    let w = r
        .doc
        .tree()
        .leaves()
        .find(|l| l.leaf().is_some_and(|a| a.depth_m < 0.0));
    assert_eq!(w.map(|l| l.rect.width()), Some(170.0));
}

#[test]
fn the_users_decision_overrides_and_is_saved_and_undone() {
    let mut d = regular();
    let root = d.tree().root();
    let floor: ShapeId = d.tree().get(root).expect("root").children()[1];
    let mut s = facade_core::EditSession::new(d.clone());
    s.apply(&facade_core::Edit::SetSizing {
        shapes: vec![floor],
        sizing: Some(Sizing::Fixed),
    })
    .expect("override");
    assert_eq!(s.doc().sizing_override(floor), Some(Sizing::Fixed));
    let json = s.doc().to_json_pretty();
    assert_eq!(Facade::from_json(json.as_bytes()).expect("loads"), *s.doc());
    let e = rules_of(s.doc());
    assert_eq!(e.sizing_of[&floor], (Sizing::Fixed, SizingReason::Override));
    let Body::Split { parts, .. } = &e.grammar.rule("Facade").expect("axiom").body else {
        panic!()
    };
    assert!(
        parts
            .iter()
            .flat_map(Part::items)
            .any(|i| i.reason == SizingReason::Override)
    );
    // Now nothing of the facade's height floats: whole fixed floors still come and go (6 m
    // is two of them), but a height they cannot fill is refused, saying why.
    assert!(e.resize(10.0, Some(6.0), "o.png".into()).is_ok());
    let r = e.resize(10.0, Some(6.5), "o.png".into());
    assert!(matches!(r, Err(RulesError::NothingFloats { .. })), "{r:?}");
    assert!(s.undo());
    assert_eq!(s.doc().sizing_override(floor), None);
    d = s.doc().clone();
    assert!(rules_of(&d).resize(10.0, Some(6.5), "o.png".into()).is_ok());
    // Removing the shape drops its decision.
    assert!(s.redo());
    s.apply(&facade_core::Edit::RemoveSplit {
        shape: root,
        line: 0,
    })
    .expect("merge the ledge into the first floor");
    assert!(
        s.doc()
            .sizing_overrides()
            .iter()
            .all(|o| s.doc().tree().get(o.shape).is_some())
    );
}

/// A random tree: a few rounds of splits on random leaves, some recessed or glazed.
fn random_doc(ops: &[(usize, bool, Vec<f64>, u8)]) -> Facade {
    let mut d = doc(640, 480);
    for (pick, y, fractions, attr) in ops {
        let leaves: Vec<ShapeId> = d.tree().leaves().map(|l| l.id).collect();
        let leaf = leaves[pick % leaves.len()];
        let axis = if *y { Axis::Y } else { Axis::X };
        if let Ok(kids) = d.split_relative(leaf, axis, fractions) {
            match attr % 3 {
                0 => {}
                1 => {
                    let _ = d.set_depth(&[kids[0]], -0.25);
                    let _ = d.set_material(&[kids[0]], Material::GLASS);
                }
                _ => {
                    let _ = d.set_depth(&kids[kids.len() - 1..], 0.1);
                }
            }
        }
    }
    d
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn any_tree_reproduces_at_its_own_size_and_any_size_is_a_valid_document_or_a_typed_error(
        ops in prop::collection::vec(
            (0usize..64, any::<bool>(), prop::collection::vec(0.05f64..0.95, 1..5), 0u8..3),
            0..12,
        ),
        width_m in 0.01f64..40.0,
        height_m in 0.01f64..30.0,
    ) {
        let d = random_doc(&ops);
        let e = rules_of(&d);
        prop_assert!(e.grammar.validate().is_ok());
        let back = parse_cga(&write_cga(&e.grammar)).expect("parses");
        prop_assert_eq!(e.grammar.difference(&back, 1e-4), None);
        let (w, h) = d.size_m();
        let same = e.resize(w, Some(h), "o.png".into()).expect("own size");
        prop_assert_eq!(leaf_rects(&same.doc), leaf_rects(&d));
        match e.resize(width_m, Some(height_m), "o.png".into()) {
            Ok(r) => {
                prop_assert!(facade_core::validate::check(&r.doc).is_ok());
                prop_assert_eq!(r.sources.len(), r.doc.tree().leaves().count());
                for (_, src) in &r.sources {
                    prop_assert!(src.x0 >= 0.0 && src.x1 <= 640.0 && src.y0 >= 0.0 && src.y1 <= 480.0);
                }
            }
            Err(RulesError::TooSmall { .. } | RulesError::NothingFloats { .. }) => {}
            Err(other) => prop_assert!(false, "unexpected error {other}"),
        }
        if let Err(err) = e.grammar.resize(width_m, Some(height_m), "o.png".into()) {
            prop_assert!(matches!(err, RulesError::TooSmall { .. } | RulesError::NothingFloats { .. }), "{}", err);
        }
    }
}

/// A grammar over the regular facade's source with the given rules (the first is the axiom).
fn grammar_with(rules: Vec<facade_core::rules::Rule>) -> facade_core::rules::Grammar {
    let mut g = rules_of(&regular()).grammar;
    g.axiom = rules[0].symbol.clone();
    g.rules = rules;
    g
}

fn split_rule(symbol: &str, axis: Axis, parts: Vec<Part>) -> facade_core::rules::Rule {
    facade_core::rules::Rule {
        symbol: symbol.into(),
        body: Body::Split { axis, parts },
        instances: 1,
    }
}

fn item(symbol: &str, size_m: f64) -> facade_core::rules::Item {
    facade_core::rules::Item {
        symbol: symbol.into(),
        size_m,
        sizing: Sizing::Floating,
        reason: SizingReason::Filler,
    }
}

fn wall_rule(symbol: &str) -> facade_core::rules::Rule {
    facade_core::rules::Rule {
        symbol: symbol.into(),
        body: Body::Terminal(facade_core::rules::Terminal {
            depth_m: 0.0,
            material: Material::PLAIN,
            opacity: 1.0,
            texture_px: Rect::new(0.0, 0.0, 10.0, 10.0),
        }),
        instances: 1,
    }
}

#[test]
fn hostile_grammars_are_refused_or_evaluated_within_bounds() {
    // Shared rules 40 levels deep: 2^40 paths, validated once per rule.
    let mut rules = Vec::new();
    for i in 0..40 {
        let next = |k: &str| format!("{k}{}", i + 1);
        for k in ["A", "B"] {
            rules.push(split_rule(
                &format!("{k}{i}"),
                if i % 2 == 0 { Axis::X } else { Axis::Y },
                vec![
                    Part::One(item(&next("A"), 1.0)),
                    Part::One(item(&next("B"), 1.0)),
                ],
            ));
        }
    }
    rules.push(wall_rule("A40"));
    rules.push(wall_rule("B40"));
    let start = std::time::Instant::now();
    grammar_with(rules).validate().expect("deep but finite");
    assert!(start.elapsed().as_secs_f64() < 5.0, "{:?}", start.elapsed());
    // A repeat of 0.1 um parts would make 10^8 shapes: refused, quickly.
    let tiny = |size_m: f64| {
        grammar_with(vec![
            split_rule("F", Axis::X, vec![Part::Repeat(vec![item("W", size_m)])]),
            wall_rule("W"),
        ])
    };
    let start = std::time::Instant::now();
    let r = tiny(1e-7).resize(10.0, None, "o.png".into());
    assert!(matches!(r, Err(RulesError::TooManyLeaves)), "{:?}", r.err());
    // 0.1 mm parts: 100,000 copies would be below the 2 px minimum, so the most that fit
    // (500 of 2 px) are found by bisection, not one copy at a time.
    let r = tiny(1e-4)
        .resize(10.0, None, "o.png".into())
        .expect("fewer copies");
    assert_eq!(r.doc.tree().leaves().count(), 500);
    assert!(start.elapsed().as_secs_f64() < 5.0, "{:?}", start.elapsed());
    // A parts list that cannot fit its copies drops them by bisection, not one by one.
    let g = grammar_with(vec![
        split_rule(
            "F",
            Axis::X,
            vec![
                Part::Repeat(vec![item("W", 0.025)]),
                Part::One(facade_core::rules::Item {
                    sizing: Sizing::Fixed,
                    ..item("W", 9.9)
                }),
            ],
        ),
        wall_rule("W"),
    ]);
    let r = g
        .resize(10.0, None, "o.png".into())
        .expect("fits with fewer copies");
    assert!(facade_core::validate::check(&r.doc).is_ok());
    // Material ids beyond 2^53 and textures outside the photo are refused.
    let mut g = rules_of(&regular()).grammar;
    g.materials[1].id = facade_core::MaterialId(u64::MAX);
    assert!(matches!(g.validate(), Err(RulesError::Invalid(_))));
    let mut g = rules_of(&regular()).grammar;
    if let Some(Body::Terminal(t)) = g
        .rules
        .iter_mut()
        .map(|r| &mut r.body)
        .find(|b| matches!(b, Body::Terminal(_)))
    {
        t.texture_px = Rect::new(0.0, 0.0, 5000.0, 10.0);
    }
    assert!(
        matches!(g.validate(), Err(RulesError::Invalid(_))),
        "{:?}",
        g.validate()
    );
}

#[test]
fn a_split_left_with_one_copy_becomes_that_copy() {
    // Two identical bays (wall | glass | wall): a narrower facade keeps one, as the root.
    let mut d = doc(600, 300);
    let root = d.tree().root();
    let bays = d.split(root, Axis::X, &[300.0]).expect("bays");
    for b in bays {
        let x0 = d.tree().get(b).expect("bay").rect.x0;
        let parts = d
            .split(b, Axis::X, &[x0 + 100.0, x0 + 200.0])
            .expect("parts");
        d.set_material(&[parts[1]], Material::GLASS).expect("glass");
    }
    let e = rules_of(&d);
    assert_eq!(e.grammar.repeats(), 1);
    let r = e.resize(6.0 * 0.7, None, "o.png".into()).expect("one bay");
    assert!(facade_core::validate::check(&r.doc).is_ok());
    assert_eq!(glass_leaves(&r.doc).len(), 1);
    // And from the grammar alone.
    let r = e
        .grammar
        .resize(6.0 * 0.7, None, "o.png".into())
        .expect("one bay");
    assert_eq!(glass_leaves(&r.doc).len(), 1);
}

#[test]
fn cga_survives_comment_markers_in_paths_and_tiny_sizes() {
    let mut g = rules_of(&regular()).grammar;
    g.source.photo = "ph*/oto.png".into();
    g.source.document = "a*/b.facade".into();
    let back = parse_cga(&write_cga(&g)).expect("the header comment stays closed");
    assert_eq!(g.difference(&back, 1e-4), None);
    let g = grammar_with(vec![
        split_rule(
            "F",
            Axis::X,
            vec![Part::One(item("W", 0.00002)), Part::One(item("V", 9.0))],
        ),
        wall_rule("W"),
        wall_rule("V"),
    ]);
    let back = parse_cga(&write_cga(&g)).expect("parses");
    back.validate().expect("no size written as 0");
    assert_eq!(g.difference(&back, 1e-4), None);
}

#[test]
fn floors_that_do_not_repeat_stretch_between_a_fixed_ground_floor_and_top() {
    // Four unlike rows: a 60 px top, floors of 200 and 150 px (one glazed, one not), a
    // 140 px ground floor with a door.
    let mut d = doc(1000, 550);
    let root = d.tree().root();
    let rows = d.split(root, Axis::Y, &[60.0, 260.0, 410.0]).expect("rows");
    let a = d.split(rows[1], Axis::X, &[400.0, 600.0]).expect("floor a");
    d.set_material(&[a[1]], Material::GLASS).expect("glass");
    d.split(rows[2], Axis::X, &[500.0]).expect("floor b");
    let g = d.split(rows[3], Axis::X, &[450.0, 550.0]).expect("ground");
    d.set_depth(&[g[1]], -0.15).expect("door");
    let e = rules_of(&d);
    assert_eq!(e.grammar.repeats(), 0, "{}", write_cga(&e.grammar));
    let decided: Vec<_> = rows.iter().map(|r| e.sizing_of[r]).collect();
    assert_eq!(decided[0], (Sizing::Fixed, SizingReason::FacadeEdge));
    assert_eq!(decided[3], (Sizing::Fixed, SizingReason::FacadeEdge));
    assert_eq!(decided[1].0, Sizing::Floating);
    let r = e.resize(10.0, Some(4.0), "o.png".into()).expect("lower");
    let heights = rows_heights(&r.doc);
    assert_eq!((heights[0], heights[3]), (60.0, 140.0), "{heights:?}");
    assert!(
        (heights[1] / heights[2] - 200.0 / 150.0).abs() < 1e-9,
        "{heights:?}"
    );
}

fn rows_heights(d: &Facade) -> Vec<f64> {
    let root = d.tree().get(d.tree().root()).expect("root");
    root.children()
        .iter()
        .filter_map(|c| d.tree().get(*c).map(|s| s.rect.height()))
        .collect()
}

/// A grammar whose recorded size is under two pixels, or beyond what a camera frames, still
/// resizes to a valid size: the template it lends its settings from is kept within a
/// document's limits (making it used to fail where the asked size was fine).
#[test]
fn a_grammar_recorded_at_an_extreme_size_still_resizes() {
    let single = doc(300, 200);
    let mut g = rules_of(&single).grammar.clone();
    let mpp = g.metres_per_px;
    for recorded in [[0.5 * mpp, 0.5 * mpp], [1e7, 1e7]] {
        g.size_m = recorded;
        let r = g
            .resize(300.0 * mpp, Some(200.0 * mpp), "o.png".into())
            .unwrap_or_else(|e| panic!("recorded at {recorded:?}: {e}"));
        assert_eq!(
            (r.doc.photo().width_px, r.doc.photo().height_px),
            (300, 200)
        );
    }
}
