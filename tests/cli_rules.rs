//! End-to-end: `facade rules` and `facade resize` on built facades: CGA with repeats that
//! parses back, a resize to the own size that keeps every leaf, wider and lower documents that
//! check and export, hostile sizes and inputs refused with exit 2 and nothing written; and on
//! every photo of the dataset, build -> rules -> resize keeps the windows.

#[path = "support/cli.rs"]
mod cli;
#[path = "support/photos.rs"]
mod photos;
#[path = "support/rules_check.rs"]
mod rules_check;

use std::path::{Path, PathBuf};

use cli::{facade, stderr};
use facade_core::Facade;
use facade_core::rules::{Grammar, parse_cga};
use photos::write_facade_photo;

/// A built document `b.facade` over `front.png` in a new folder.
fn built() -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("temp dir");
    write_facade_photo(&dir.path().join("front.png"), 3);
    let o = facade(&["build", "front.png", "--out", "b.facade"], dir.path());
    assert!(o.status.success(), "{}", stderr(&o));
    dir
}

fn ok(args: &[&str], dir: &Path) -> std::process::Output {
    let o = facade(args, dir);
    assert!(o.status.success(), "facade {args:?}: {}", stderr(&o));
    o
}

#[test]
fn rules_write_cga_with_repeats_that_parses_back_into_the_json_grammar() {
    let dir = built();
    let d = dir.path();
    let o = ok(&["rules", "b.facade"], d);
    assert!(stderr(&o).contains("repeats"), "{}", stderr(&o));
    let text = std::fs::read_to_string(d.join("b.cga")).expect("b.cga beside the document");
    assert!(text.contains("}*"), "a repeat:\n{text}");
    assert!(
        text.contains("split(y)") && text.contains("PhotoTile("),
        "{text}"
    );
    let o = ok(&["rules", "b.facade", "--out", "b2.cga", "--json"], d);
    let from_json: Grammar = serde_json::from_slice(&o.stdout).expect("one JSON line");
    let cga = parse_cga(&std::fs::read_to_string(d.join("b2.cga")).expect("b2.cga"))
        .expect("our CGA parses");
    // The stdout form records the photo's absolute path; the file form, relative to itself.
    let mut from_json = from_json;
    from_json.source.photo = "front.png".into();
    assert_eq!(from_json.difference(&cga, 1e-4), None);
    assert!(from_json.repeats() > 0);
    // An unknown extension and an existing output are refused before any work.
    let o = facade(&["rules", "b.facade", "--out", "b.txt"], d);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let o = facade(&["rules", "b.facade"], d);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("b.cga"), "{}", stderr(&o));
    let o = facade(
        &["rules", "b.facade", "--out", "front.png.cga", "--force"],
        d,
    );
    assert!(o.status.success(), "{}", stderr(&o));
}

#[test]
fn resize_keeps_the_facade_at_its_own_size_and_grows_it_by_its_rules() {
    let dir = built();
    let d = dir.path();
    let doc = Facade::load(d.join("b.facade")).expect("built");
    let (w, h) = doc.size_m();
    let (ws, hs) = (w.to_string(), h.to_string());
    ok(
        &[
            "resize",
            "b.facade",
            "--width-m",
            &ws,
            "--height-m",
            &hs,
            "--out",
            "same.facade",
        ],
        d,
    );
    ok(&["check", "same.facade"], d);
    let same = Facade::load(d.join("same.facade")).expect("same");
    let (a, b) = (
        rules_check::leaf_rects(&doc),
        rules_check::leaf_rects(&same),
    );
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert!(
            (x.x0 - y.x0).abs() <= 1.0 && (x.y1 - y.y1).abs() <= 1.0,
            "{x:?} vs {y:?}"
        );
    }
    assert_eq!(
        rules_check::window_f1(&rules_check::windows(&doc), &rules_check::windows(&same)),
        1.0
    );
    // The photo of the same size is the source photo, pixel for pixel.
    let src = image::open(d.join("front.png")).expect("photo").to_rgb8();
    let copy = image::open(d.join("same.png"))
        .expect("resized photo")
        .to_rgb8();
    assert_eq!(src.dimensions(), copy.dimensions());
    let differ = src
        .pixels()
        .zip(copy.pixels())
        .filter(|(p, q)| p != q)
        .count();
    assert_eq!(differ, 0, "{differ} pixels differ");

    // Twice as wide: more windows, a valid document that checks and exports.
    let wide = (2.0 * w).to_string();
    let o = ok(
        &[
            "resize",
            "b.facade",
            "--width-m",
            &wide,
            "--out",
            "wide.facade",
            "--json",
        ],
        d,
    );
    let line: serde_json::Value = serde_json::from_slice(&o.stdout).expect("one JSON line");
    assert_eq!(
        line["width_px"].as_u64(),
        Some(2 * u64::from(doc.photo().width_px))
    );
    assert!(
        line["repeats"]
            .as_array()
            .is_some_and(|r| r.iter().any(|x| x["to"].as_u64() > x["from"].as_u64())),
        "{line}"
    );
    ok(&["check", "wide.facade"], d);
    ok(&["export", "wide.facade", "--gltf", "wide.glb"], d);
    ok(
        &[
            "render",
            "wide.facade",
            "--out",
            "wide-frame.png",
            "--size",
            "160x90",
        ],
        d,
    );
    let frame = image::open(d.join("wide-frame.png")).expect("a rendered frame");
    assert_eq!((frame.width(), frame.height()), (160, 90));
    let wide_doc = Facade::load(d.join("wide.facade")).expect("wide");
    let n = |f: &Facade| rules_check::windows(f).len();
    assert!(
        n(&wide_doc) > n(&doc) * 3 / 2,
        "{} windows from {}",
        n(&wide_doc),
        n(&doc)
    );

    // From the grammar file alone, lower: fewer windows, still valid.
    ok(&["rules", "b.facade", "--out", "rules.json"], d);
    let low = (0.6 * h).to_string();
    ok(
        &[
            "resize",
            "rules.json",
            "--width-m",
            &ws,
            "--height-m",
            &low,
            "--out",
            "low.facade",
        ],
        d,
    );
    ok(&["check", "low.facade"], d);
    let low_doc = Facade::load(d.join("low.facade")).expect("low");
    assert!(
        n(&low_doc) < n(&doc) && n(&low_doc) > 0,
        "{} from {}",
        n(&low_doc),
        n(&doc)
    );
    // And from the CGA, the height alone (the width stays the source's).
    ok(&["rules", "b.facade", "--out", "rules.cga"], d);
    ok(
        &[
            "resize",
            "rules.cga",
            "--height-m",
            &low,
            "--out",
            "low2.facade",
        ],
        d,
    );
    ok(&["check", "low2.facade"], d);
    let low2 = Facade::load(d.join("low2.facade")).expect("low2");
    assert_eq!(low2.photo().width_px, doc.photo().width_px);
    assert_eq!(
        n(&low2),
        n(&low_doc),
        "the CGA and the JSON give the same facade"
    );
}

#[test]
fn hostile_sizes_and_inputs_exit_2_and_write_nothing() {
    let dir = built();
    let d = dir.path();
    for bad in ["0", "-3", "nan", "inf", "1e6", "0.001"] {
        let o = facade(
            &["resize", "b.facade", "--width-m", bad, "--out", "x.facade"],
            d,
        );
        assert_eq!(o.status.code(), Some(2), "{bad}: {}", stderr(&o));
        assert!(
            !d.join("x.facade").exists() && !d.join("x.png").exists(),
            "{bad}"
        );
        let msg = stderr(&o);
        assert!(msg.matches("error").count() == 1, "reported once: {msg}");
    }
    let o = facade(
        &[
            "resize",
            "b.facade",
            "--width-m",
            "0.001",
            "--out",
            "x.facade",
        ],
        d,
    );
    assert!(stderr(&o).contains("needs at least"), "{}", stderr(&o));
    let o = facade(
        &[
            "resize",
            "b.facade",
            "--width-m",
            "1e6",
            "--out",
            "x.facade",
        ],
        d,
    );
    assert!(
        stderr(&o).contains("px per side") && stderr(&o).contains("m per side"),
        "{}",
        stderr(&o)
    );
    assert!(
        stderr(&o).contains("cannot resize b.facade"),
        "names the source: {}",
        stderr(&o)
    );
    // Something resize does not read: refused, saying what it reads.
    let o = facade(
        &["resize", "front.png", "--width-m", "9", "--out", "x.facade"],
        d,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(".facade") && stderr(&o).contains(".cga"),
        "{}",
        stderr(&o)
    );
    // Never over an input: the document or its photo.
    let o = facade(
        &[
            "resize",
            "b.facade",
            "--width-m",
            "9",
            "--out",
            "b.facade",
            "--force",
        ],
        d,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let o = facade(
        &[
            "resize",
            "b.facade",
            "--width-m",
            "9",
            "--out",
            "front.facade",
            "--force",
        ],
        d,
    );
    assert_eq!(
        o.status.code(),
        Some(2),
        "the photo would be front.png: {}",
        stderr(&o)
    );
    // A grammar that reaches itself, or names a missing rule, is refused naming the file.
    ok(&["rules", "b.facade", "--out", "r.json"], d);
    let mut g: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("r.json")).expect("r.json")).expect("json");
    let axiom = g["axiom"].as_str().expect("axiom").to_owned();
    let rules = g["rules"].as_array_mut().expect("rules");
    let split = rules
        .iter_mut()
        .find(|r| r["body"].get("split").is_some() && r["symbol"] != axiom.as_str())
        .expect("a split rule");
    split["body"]["split"]["parts"][0] = serde_json::json!({"one": {"symbol": axiom, "size_m": 1.0, "sizing": "floating", "reason": "filler"}});
    std::fs::write(d.join("cycle.json"), g.to_string()).expect("write");
    let o = facade(
        &[
            "resize",
            "cycle.json",
            "--width-m",
            "9",
            "--out",
            "c.facade",
        ],
        d,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("cycle.json") && stderr(&o).contains("reaches itself"),
        "{}",
        stderr(&o)
    );
    std::fs::write(d.join("junk.json"), "{\"format\": 1}").expect("write");
    let o = facade(
        &["resize", "junk.json", "--width-m", "9", "--out", "c.facade"],
        d,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(!d.join("c.facade").exists());
    // A changed photo is refused.
    write_facade_photo(&d.join("front.png"), 4);
    let o = facade(
        &["resize", "b.facade", "--width-m", "9", "--out", "y.facade"],
        d,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("front.png"), "{}", stderr(&o));
}

/// With neither size, resize writes the facade at its own size (the help says both default to
/// the source's; it used to demand --width-m).
#[test]
fn resize_with_no_size_gives_the_facade_back() {
    let dir = built();
    let d = dir.path();
    ok(&["resize", "b.facade", "-o", "same.facade"], d);
    let (a, b) = (
        Facade::load(d.join("b.facade")).unwrap(),
        Facade::load(d.join("same.facade")).unwrap(),
    );
    assert_eq!(a.size_m(), b.size_m());
    assert_eq!(a.tree().leaves().count(), b.tree().leaves().count());
}

/// A changed photo: rules and resize refuse it naming --allow-changed-photo, and take that
/// flag (they used to advise it and then refuse it as an unknown argument); one of another
/// size stays refused, in the sentence check and render use.
#[test]
fn rules_and_resize_take_the_changed_photo_flag_they_advise() {
    let dir = built();
    let d = dir.path();
    let mut img = image::open(d.join("front.png")).unwrap().to_rgb8();
    img.put_pixel(0, 0, image::Rgb([1, 2, 3]));
    img.save(d.join("front.png")).unwrap();
    for args in [
        &["rules", "b.facade"][..],
        &["resize", "b.facade", "--width-m", "30", "-o", "w.facade"],
    ] {
        let o = facade(args, d);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(
            stderr(&o).contains("--allow-changed-photo"),
            "{}",
            stderr(&o)
        );
        let mut allowed = args.to_vec();
        allowed.push("--allow-changed-photo");
        let o = ok(&allowed, d);
        assert!(stderr(&o).contains("using it anyway"), "{}", stderr(&o));
    }
    let (w, h) = img.dimensions();
    image::RgbImage::new(w, h - 1)
        .save(d.join("front.png"))
        .unwrap();
    let o = facade(
        &["rules", "b.facade", "--force", "--allow-changed-photo"],
        d,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains(&format!(
            "is {w} x {} px, but the document records {w} x {h} px",
            h - 1
        )),
        "{}",
        stderr(&o)
    );
}

/// The photos of the dataset when it is here (`FACADE_CMP_DEV`, else
/// `../shared/datasets/cmp-dev` beside the repository), else generated facades, saying so.
fn dataset_photos(tmp: &Path) -> Vec<PathBuf> {
    let dir = std::env::var_os("FACADE_CMP_DEV").map_or_else(
        || Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/datasets/cmp-dev"),
        PathBuf::from,
    );
    let mut photos: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map(|r| {
            r.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|e| e == "jpg"))
                .collect()
        })
        .unwrap_or_default();
    photos.sort();
    if photos.is_empty() {
        eprintln!(
            "NOTE: no dataset at {}; checking 12 generated facades instead",
            dir.display()
        );
        for seed in 0..12 {
            let p = tmp.join(format!("gen{seed}.png"));
            write_facade_photo(&p, 100 + seed);
            photos.push(p);
        }
    }
    photos
}

#[test]
fn on_every_dataset_photo_build_rules_resize_keeps_the_windows() {
    let tmp = tempfile::tempdir().expect("temp dir");
    let photos = dataset_photos(tmp.path());
    let mut with_repeats = 0;
    let (mut leaves, mut windows, mut rules, mut f1_rules, mut ms) = (0, 0, 0, 0.0, 0.0);
    for p in &photos {
        let c = rules_check::check_photo(p).unwrap_or_else(|e| panic!("{}: {e:#}", p.display()));
        (leaves, windows, rules) = (leaves + c.leaves, windows + c.windows, rules + c.rules);
        f1_rules += c.f1_rules;
        ms += c.extract_ms + c.resize_ms;
        assert!(
            c.f1_document >= 0.95,
            "{}: window F1 {}",
            p.display(),
            c.f1_document
        );
        assert!(
            c.max_error_px <= 1.0,
            "{}: leaf error {} px",
            p.display(),
            c.max_error_px
        );
        assert!(c.wider_ok, "{}: a 1.5x wider resize failed", p.display());
        with_repeats += usize::from(c.repeats > 0);
    }
    let n = photos.len() as f64;
    eprintln!(
        "{n} photos: {leaves} leaves, {windows} windows, {rules} rules; mean window F1 of the \
         grammar alone {:.3}; rules and resize {:.1} ms per photo",
        f1_rules / n,
        ms / n
    );
    assert!(
        rules <= leaves + photos.len(),
        "more rules than shapes to name"
    );
    // Most built facades repeat something (90 % of the dataset at the defaults).
    assert!(
        with_repeats * 4 >= photos.len() * 3,
        "{with_repeats} of {} with repeats",
        photos.len()
    );
}

/// A resize too small is refused with the facade's real minimum (its fixed parts and room for
/// its smallest shapes, all the way down): a little above it resizes, a little below does not.
/// It used to give two smallest shapes, about 150 times too little.
#[test]
fn a_resize_too_small_names_the_size_that_fits() {
    let dir = built();
    let d = dir.path();
    let o = facade(
        &["resize", "b.facade", "--width-m", "0.001", "-o", "w.facade"],
        d,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    let need: f64 = e
        .split("needs at least ")
        .nth(1)
        .and_then(|r| r.split(" m").next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no size in: {e}"));
    let above = format!("{}", need * 1.02);
    ok(
        &[
            "resize",
            "b.facade",
            "--width-m",
            &above,
            "-o",
            "w.facade",
            "--force",
        ],
        d,
    );
    let below = format!("{}", need * 0.98);
    let o = facade(
        &[
            "resize",
            "b.facade",
            "--width-m",
            &below,
            "-o",
            "w.facade",
            "--force",
        ],
        d,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}
