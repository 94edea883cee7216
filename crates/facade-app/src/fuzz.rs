//! A fuzzing harness on stable Rust: structure-aware mutations of documents and of photo
//! bytes, fed through the entry points the CLI uses (`Facade::from_json` as `check`, `render`
//! and `export` read documents; the service's photo decoding, rectification and `build_rgb` as
//! `build` and `rectify` read photos). Every case ends in one outcome class; a panic is caught, counted and reported with
//! its message, never hidden. A short fixed-seed run is in the test suite
//! (`tests/fuzz.rs`); `cargo run --release -p facade-app --example fuzz -- --minutes 10` runs
//! the long one and prints its summary.

use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::time::{Duration, Instant};

use facade_core::{Facade, PhotoRef};
use facade_split::synth::{Rng, SynthSpec, generate};
use facade_split::{BuildOptions, LoadLimits};
use serde_json::Value;

/// Decode limits of the fuzzed photos: small, so a mutated header that claims a huge image is
/// refused at once (the limits' own logic is what runs).
const FUZZ_LIMITS: LoadLimits = LoadLimits {
    max_side_px: 2048,
    max_alloc_bytes: 64 << 20,
};

/// What a run found.
#[derive(Clone, Debug, Default)]
pub struct FuzzReport {
    pub cases: usize,
    /// Cases by outcome class (`document accepted`, `photo refused`, `panic`, ...).
    pub outcomes: BTreeMap<&'static str, usize>,
    /// The message of every panic (at most 20 kept).
    pub panics: Vec<String>,
    /// The slowest case, milliseconds, and its class.
    pub slowest_ms: f64,
    pub slowest: &'static str,
}

impl FuzzReport {
    /// Runs one case, catching a panic, and counts its outcome class.
    fn record(&mut self, case: impl FnOnce() -> &'static str) {
        let t = Instant::now();
        let class = match catch_unwind(AssertUnwindSafe(case)) {
            Ok(class) => class,
            Err(p) => {
                let msg = p
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| p.downcast_ref::<&str>().map(|s| (*s).to_owned()))
                    .unwrap_or_else(|| "a panic without a message".into());
                if self.panics.len() < 20 {
                    self.panics.push(msg);
                }
                "panic"
            }
        };
        let ms = t.elapsed().as_secs_f64() * 1e3;
        if ms > self.slowest_ms {
            self.slowest_ms = ms;
            self.slowest = class;
        }
        *self.outcomes.entry(class).or_default() += 1;
        self.cases += 1;
    }

    /// Cases that panicked.
    pub fn panic_count(&self) -> usize {
        self.outcomes.get("panic").copied().unwrap_or(0)
    }

    /// The summary as Markdown table rows.
    pub fn table(&self) -> String {
        let mut s = String::from("| outcome | cases |\n|---|---|\n");
        for (k, v) in &self.outcomes {
            s += &format!("| {k} | {v} |\n");
        }
        s += &format!(
            "| **all** | **{}** |\n\nslowest case {:.1} ms ({}); panics: {}\n",
            self.cases,
            self.slowest_ms,
            self.slowest,
            self.panic_count()
        );
        s
    }
}

/// The seeds the mutations start from: a built document (floors, windows, doors, groups,
/// depths, glass) and its photo as PNG and as JPEG.
struct Seeds {
    document: Value,
    png: Vec<u8>,
    jpeg: Vec<u8>,
}

fn seeds() -> Seeds {
    let spec = SynthSpec {
        width_px: 160,
        height_px: 128,
        seed: 3,
        ..SynthSpec::default()
    };
    let f = generate(&spec);
    let mut png = Vec::new();
    f.rgb
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .expect("a generated photo encodes as PNG");
    let mut jpeg = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpeg, 85)
        .encode_image(&f.rgb)
        .expect("a generated photo encodes as JPEG");
    let luma = f.luma();
    let photo = PhotoRef {
        path: "photo.png".into(),
        width_px: spec.width_px,
        height_px: spec.height_px,
        content_hash: facade_core::content_hash_of(&png),
    };
    let built = facade_split::build_rgb(
        luma.view(),
        Some(f.rgb.as_raw()),
        photo,
        &BuildOptions::default(),
    )
    .expect("the generated facade builds");
    let document =
        serde_json::from_str(&built.doc.to_json_pretty()).expect("a document serializes as JSON");
    Seeds {
        document,
        png,
        jpeg,
    }
}

/// Numbers that break careless code.
const HOSTILE_NUMBERS: [f64; 10] = [
    0.0,
    -1.0,
    1e308,
    -1e308,
    1e-308,
    4294967296.0,
    1.8446744073709552e19,
    0.5,
    -0.0,
    1e15,
];

/// A random path to a value inside `v`: the object keys and array indices to follow.
fn random_path(v: &Value, rng: &mut Rng) -> Vec<PathStep> {
    let mut path = Vec::new();
    let mut cur = v;
    loop {
        // Stop here with some chance, or when there is nowhere to go.
        let children: Vec<PathStep> = match cur {
            Value::Object(m) => m.keys().cloned().map(PathStep::Key).collect(),
            Value::Array(a) => (0..a.len()).map(PathStep::Index).collect(),
            _ => Vec::new(),
        };
        if children.is_empty() || (!path.is_empty() && rng.unit() < 0.25) {
            return path;
        }
        let step = children[(rng.unit() * children.len() as f64) as usize % children.len()].clone();
        cur = match (&step, cur) {
            (PathStep::Key(k), Value::Object(m)) => &m[k],
            (PathStep::Index(i), Value::Array(a)) => &a[*i],
            _ => return path,
        };
        path.push(step);
    }
}

#[derive(Clone, Debug)]
enum PathStep {
    Key(String),
    Index(usize),
}

fn get_mut<'a>(v: &'a mut Value, path: &[PathStep]) -> Option<&'a mut Value> {
    let mut cur = v;
    for step in path {
        cur = match (step, cur) {
            (PathStep::Key(k), Value::Object(m)) => m.get_mut(k)?,
            (PathStep::Index(i), Value::Array(a)) => a.get_mut(*i)?,
            _ => return None,
        };
    }
    Some(cur)
}

/// One structure-aware mutation of a document, as bytes.
fn mutate_document(seed: &Value, rng: &mut Rng) -> Vec<u8> {
    let mut doc = seed.clone();
    let mutations = 1 + (rng.unit() * 3.0) as usize;
    for _ in 0..mutations {
        let path = random_path(&doc, rng);
        let pick = (rng.unit() * 8.0) as usize;
        if pick == 0 && !path.is_empty() {
            // Delete the field or element.
            let (last, parent) = path.split_last().expect("non-empty");
            if let Some(p) = get_mut(&mut doc, parent) {
                match (p, last) {
                    (Value::Object(m), PathStep::Key(k)) => {
                        m.remove(k);
                    }
                    (Value::Array(a), PathStep::Index(i)) if *i < a.len() => {
                        a.remove(*i);
                    }
                    _ => {}
                }
            }
            continue;
        }
        let Some(target) = get_mut(&mut doc, &path) else {
            continue;
        };
        match pick {
            1 | 2 => {
                let n = HOSTILE_NUMBERS
                    [(rng.unit() * HOSTILE_NUMBERS.len() as f64) as usize % HOSTILE_NUMBERS.len()];
                *target = serde_json::Number::from_f64(n).map_or(Value::Null, Value::Number);
            }
            3 => {
                // A number nudged, or a neighbour's value swapped in.
                if let Some(x) = target.as_f64() {
                    let y = x * (1.0 + rng.normal() * 0.5) + rng.normal();
                    *target = serde_json::Number::from_f64(y).map_or(Value::Null, Value::Number);
                } else {
                    *target = Value::from(rng.unit());
                }
            }
            4 => {
                *target = match rng.unit() {
                    u if u < 0.25 => Value::Null,
                    u if u < 0.5 => Value::from("x"),
                    u if u < 0.75 => Value::Array(vec![]),
                    _ => Value::Object(serde_json::Map::new()),
                };
            }
            5 => {
                // Deep nesting.
                let depth = 1 + (rng.unit() * 2000.0) as usize;
                let mut v = target.take();
                for _ in 0..depth {
                    v = Value::Array(vec![v]);
                }
                *target = v;
            }
            6 => {
                // An array element duplicated (duplicate ids, children, members).
                if let Value::Array(a) = target
                    && let Some(first) = a.first().cloned()
                {
                    a.push(first);
                }
            }
            _ => {
                if let Some(x) = target.as_u64() {
                    *target = Value::from(x.wrapping_add(1 + (rng.unit() * 5.0) as u64));
                } else if let Some(s) = target.as_str() {
                    *target = Value::from(format!("{s}\u{0}\u{ffff}"));
                }
            }
        }
    }
    let mut bytes = serde_json::to_vec_pretty(&doc).expect("a JSON value serializes");
    if rng.unit() < 0.1 {
        // Cut short, or a byte flipped.
        let at = (rng.unit() * bytes.len() as f64) as usize;
        if rng.unit() < 0.5 {
            bytes.truncate(at);
        } else if at < bytes.len() {
            bytes[at] ^= 1 << ((rng.unit() * 8.0) as u32 % 8);
        }
    }
    bytes
}

/// One mutation of photo bytes: truncation, flipped bytes, or header fields (PNG width and
/// height in IHDR; the JPEG frame header's size) overwritten.
fn mutate_photo(seed: &[u8], png: bool, rng: &mut Rng) -> Vec<u8> {
    let mut b = seed.to_vec();
    match (rng.unit() * 4.0) as usize {
        0 => {
            let at = (rng.unit() * b.len() as f64) as usize;
            b.truncate(at);
        }
        1 => {
            for _ in 0..1 + (rng.unit() * 8.0) as usize {
                let at = (rng.unit() * b.len() as f64) as usize % b.len();
                b[at] = (rng.unit() * 256.0) as u8;
            }
        }
        _ => {
            let field = [0u8, 0, 0, 1, 0xff, 0x7f, 0x10, 0x00];
            let v = field[(rng.unit() * field.len() as f64) as usize % field.len()];
            let at = if png {
                // IHDR data: width 16..20, height 20..24, depth, colour type, ... 24..29.
                16 + (rng.unit() * 13.0) as usize
            } else {
                // The baseline frame header (FFC0): length, precision, height, width.
                match b.windows(2).position(|w| w == [0xff, 0xc0]) {
                    Some(p) => p + 2 + (rng.unit() * 8.0) as usize,
                    None => (rng.unit() * b.len() as f64) as usize,
                }
            };
            if at < b.len() {
                b[at] = v;
            }
        }
    }
    b
}

/// Runs the pipeline on one case; the outcome class.
fn document_case(bytes: &[u8]) -> &'static str {
    match Facade::from_json(bytes) {
        Err(_) => "document refused",
        Ok(doc) => {
            // What a command does next with an accepted document: it must survive the same.
            let again = Facade::from_json(doc.to_json_pretty().as_bytes());
            assert!(
                again.is_ok(),
                "an accepted document does not reload: {again:?}"
            );
            let leaves = doc.tree().leaves().count();
            assert!(leaves >= 1, "an accepted document has no leaf");
            for l in doc.tree().leaves() {
                let r = l.rect;
                assert!(
                    [r.x0, r.y0, r.x1, r.y1].iter().all(|v| v.is_finite()) && r.x0 < r.x1,
                    "an accepted document has a bad rectangle {r:?}"
                );
            }
            "document accepted"
        }
    }
}

fn photo_case(bytes: &[u8]) -> &'static str {
    let name = Path::new("fuzzed photo");
    match crate::service::decode_photo_bytes(name, bytes, FUZZ_LIMITS) {
        Err(_) => "photo refused",
        Ok((luma, rgb, hash)) => {
            rectify_case(&luma);
            let photo = PhotoRef {
                path: "photo.png".into(),
                width_px: luma.width_px(),
                height_px: luma.height_px(),
                content_hash: hash,
            };
            match facade_split::build_rgb(
                luma.view(),
                rgb.as_deref(),
                photo,
                &BuildOptions::default(),
            ) {
                Err(_) => "photo decoded, build refused",
                Ok(built) => {
                    for b in built.windows.iter().chain(&built.doors) {
                        assert!(
                            b.iter().all(|v| v.is_finite()) && b[0] < b[2] && b[1] < b[3],
                            "a built element has a bad box {b:?}"
                        );
                    }
                    let json = built.doc.to_json_pretty();
                    assert!(
                        Facade::from_json(json.as_bytes()).is_ok(),
                        "a built document does not reload"
                    );
                    "photo built"
                }
            }
        }
    }
}

/// Rectification of a decoded photo (what `facade rectify` does after decoding): an error or a
/// finite, invertible map to an output within the limits, which resamples without a panic.
fn rectify_case(luma: &facade_split::Luma) {
    use facade_split::rectify::{self, Image8, OutputLimits, RectifyOptions};
    let options = RectifyOptions {
        limits: OutputLimits {
            max_side_px: 4096,
            max_pixels: 1 << 20,
        },
        ..RectifyOptions::default()
    };
    let Ok(r) = rectify::estimate(luma.view(), &options) else {
        return;
    };
    assert!(
        r.homography.is_finite() && r.homography.inverse().is_some(),
        "rectification gave a bad map {:?}",
        r.homography
    );
    assert!(
        (2..=4096).contains(&r.out_width_px) && (2..=4096).contains(&r.out_height_px),
        "rectification gave a bad size {} x {}",
        r.out_width_px,
        r.out_height_px
    );
    let (w, h) = (luma.width_px(), luma.height_px());
    let grey = Image8 {
        width_px: w,
        height_px: h,
        channels: 1,
        data: vec![128; w as usize * h as usize],
    };
    let out = rectify::warp(&grey, &r.homography, r.out_width_px, r.out_height_px);
    assert_eq!(
        out.data.len(),
        r.out_width_px as usize * r.out_height_px as usize
    );
}

/// Runs cases from `seed` until `cases` are done or `budget` has passed, whichever comes first.
pub fn run(seed: u64, cases: usize, budget: Duration) -> FuzzReport {
    let seeds = seeds();
    let mut rng = Rng::new(seed);
    let mut report = FuzzReport::default();
    let start = Instant::now();
    // Panics are caught and reported here; the default hook would print each one.
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    while report.cases < cases && start.elapsed() < budget {
        let which = rng.unit();
        if which < 0.6 {
            let bytes = mutate_document(&seeds.document, &mut rng);
            report.record(|| document_case(&bytes));
        } else {
            let png = which < 0.8;
            let bytes = mutate_photo(if png { &seeds.png } else { &seeds.jpeg }, png, &mut rng);
            report.record(|| photo_case(&bytes));
        }
    }
    std::panic::set_hook(hook);
    report
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panicking_case_is_caught_counted_and_reported() {
        let mut report = FuzzReport::default();
        report.record(|| "document refused");
        // (The default hook prints this panic's message; the harness's run silences it.)
        report.record(|| panic!("boom {}", 42));
        assert_eq!(report.cases, 2);
        assert_eq!(report.panic_count(), 1);
        assert_eq!(report.panics, vec!["boom 42".to_owned()]);
        assert!(report.table().contains("| panic | 1 |"));
    }

    #[test]
    fn mutations_change_the_seeds() {
        let seeds = seeds();
        let mut rng = Rng::new(1);
        let original = serde_json::to_vec_pretty(&seeds.document).unwrap();
        let changed = (0..50)
            .filter(|_| mutate_document(&seeds.document, &mut rng) != original)
            .count();
        assert!(changed >= 45, "only {changed} of 50 documents changed");
        let changed = (0..50)
            .filter(|_| mutate_photo(&seeds.png, true, &mut rng) != seeds.png)
            .count();
        assert!(changed >= 40, "only {changed} of 50 photos changed");
    }
}
