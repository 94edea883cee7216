//! Accuracy and cost of automatic rectification on photos warped by known homographies.
//!
//! `cargo run --release -p facade-split --example rectify_bench -- DATASET_DIR [--out DIR]
//!  [--seed N] [--first K] [--last K] [--oracle-focal] [--work-px PX]
//!  [--angle-scale K] [--crop-inscribed]`
//!
//! `DATASET_DIR` = `cost`: the cost table by photo size only (generated facades, one core).
//! `DATASET_DIR` = `synthetic`: 40 generated facades (exactly fronto-parallel) instead.
//!
//! Each photo (`cmp_*.jpg` with its `.xml`, sorted; `--first`/`--last` pick a 1-based range) is
//! seen by a virtual camera turned by a random yaw (|yaw| <= 35 degrees), pitch (|pitch| <=
//! 20) and roll (|roll| <= 5), with a random focal length of 0.7 to 1.5 times the longer side,
//! and the warped photo is cropped to its valid area (the largest axis-aligned rectangle of
//! valid pixels centred on the principal point, as a camera's sensor is). Rectification then sees only that crop. The composed map (the known warp,
//! then ours) must be a similarity: its error is the largest distance at the original photo's
//! corners from the best-fitting similarity, in % of the original diagonal (target <= 1 %).
//!
//! `--angle-scale K` multiplies the random angles (0: the photos as they are, which must come
//! back unchanged). `--oracle-focal` gives rectification the true focal length (to separate focal errors from
//! vanishing-point errors).
//!
//! With `--out DIR` it writes `DIR/rectified/NAME.png` with `NAME.xml` (the photo's window
//! annotations mapped through the composed map), for `shared/eval/split_eval.py` after
//! `facade split DIR/rectified --json`, `DIR/warped/NAME.png` (the warped inputs) and
//! `DIR/oracle/NAME.png` with `NAME.xml`: a perfect rectification onto the same output frame
//! (the similarity nearest to the composed map), so that split F1 on `rectified` against
//! `oracle` is what the rectification costs on the same part of the facade.
//!
//! Timings are one core: deciding the map (segments, vanishing points, crop) and resampling,
//! in ms per megapixel of the warped input, medians over the photos.

#![expect(
    clippy::print_stdout,
    reason = "a benchmark whose output is its Markdown table"
)]

use std::path::{Path, PathBuf};
use std::time::Instant;

use facade_split::LumaRef;
use facade_split::rectify::{
    self, Homography, Image8, RectifyOptions, camera_turn, similarity_residual,
};
use facade_split::synth::{SynthSpec, generate};

struct Args {
    dir: PathBuf,
    out: Option<PathBuf>,
    seed: u64,
    first: usize,
    last: usize,
    oracle_focal: bool,
    work_px: u32,
    angle_scale: f64,
    crop_inscribed: bool,
}

fn parse() -> Args {
    let mut it = std::env::args().skip(1);
    let mut a = Args {
        dir: PathBuf::new(),
        out: None,
        seed: 1,
        first: 1,
        last: usize::MAX,
        oracle_focal: false,
        work_px: rectify::segments::WORK_PX,
        angle_scale: 1.0,
        crop_inscribed: false,
    };
    while let Some(s) = it.next() {
        let mut val = || it.next().expect("a value after the flag");
        match s.as_str() {
            "--out" => a.out = Some(val().into()),
            "--seed" => a.seed = val().parse().expect("a number"),
            "--first" => a.first = val().parse().expect("a number"),
            "--last" => a.last = val().parse().expect("a number"),
            "--oracle-focal" => a.oracle_focal = true,
            "--crop-inscribed" => a.crop_inscribed = true,
            "--work-px" => a.work_px = val().parse().expect("a number"),
            "--angle-scale" => a.angle_scale = val().parse().expect("a number"),
            _ => a.dir = s.into(),
        }
    }
    a
}

/// splitmix64: a seeded stream of uniform numbers.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        lo + (hi - lo) * ((z >> 11) as f64 / (1u64 << 53) as f64)
    }
}

fn luma(img: &Image8) -> Vec<u8> {
    img.data
        .chunks(usize::from(img.channels))
        .map(|p| {
            if p.len() >= 3 {
                ((2126 * u32::from(p[0]) + 7152 * u32::from(p[1]) + 722 * u32::from(p[2]) + 5000)
                    / 10_000) as u8
            } else {
                p[0]
            }
        })
        .collect()
}

/// The largest axis-aligned rectangle of valid pixels centred on the principal point (the photo's
/// centre, which the camera turn keeps): a camera's sensor is centred on its axis.
fn centred_valid_area(turn: &Homography, w: u32, h: u32) -> [f64; 4] {
    let inv = turn.inverse().expect("an invertible turn");
    let inside = |x: f64, y: f64| {
        inv.apply(x, y).is_some_and(|(u, v)| {
            turn.w(u, v) > 0.0
                && (0.0..=f64::from(w)).contains(&u)
                && (0.0..=f64::from(h)).contains(&v)
        })
    };
    let (cx, cy) = (0.5 * f64::from(w), 0.5 * f64::from(h));
    let mut best = (0.0, [cx, cy, cx, cy]);
    for k in 1..90 {
        let theta = f64::from(k) / 90.0 * std::f64::consts::FRAC_PI_2;
        let (dx, dy) = (theta.cos(), theta.sin());
        let fits = |t: f64| {
            [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                .iter()
                .all(|&(sx, sy)| inside(cx + sx * t * dx, cy + sy * t * dy))
        };
        let (mut lo, mut hi) = (0.0, f64::from(w.max(h)));
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if fits(mid) { lo = mid } else { hi = mid }
        }
        let area = 4.0 * lo * lo * dx * dy;
        if area > best.0 {
            best = (
                area,
                [cx - lo * dx, cy - lo * dy, cx + lo * dx, cy + lo * dy],
            );
        }
    }
    best.1
}

/// PSNR between `a` and `b` over the pixels whose image under `known` lies inside the
/// `cw x ch` warped photo (2 px margin), RGB.
fn psnr_inside(a: &Image8, b: &Image8, known: &Homography, cw: u32, ch: u32) -> f64 {
    let (mut se, mut n) = (0.0f64, 0usize);
    let c = usize::from(a.channels);
    for y in 0..a.height_px {
        for x in 0..a.width_px {
            let Some((u, v)) = known.apply(f64::from(x) + 0.5, f64::from(y) + 0.5) else {
                continue;
            };
            if u < 2.0 || v < 2.0 || u > f64::from(cw) - 2.0 || v > f64::from(ch) - 2.0 {
                continue;
            }
            let i = (y as usize * a.width_px as usize + x as usize) * c;
            for k in 0..c {
                let d = f64::from(a.data[i + k]) - f64::from(b.data[i + k]);
                se += d * d;
            }
            n += c;
        }
    }
    if n == 0 {
        return f64::NAN;
    }
    10.0 * (255.0f64 * 255.0 / (se / n as f64).max(1e-12)).log10()
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return f64::NAN;
    }
    v[v.len() / 2]
}

/// CMP windows `(left, top, right, bottom)` in pixels.
fn windows(xml: &Path, w: f64, h: f64) -> Vec<[f64; 4]> {
    let text = String::from_utf8_lossy(&std::fs::read(xml).unwrap_or_default()).into_owned();
    let mut out = Vec::new();
    for obj in text.split("<object>").skip(1) {
        let texts = |tag: &str| -> Vec<String> {
            obj.split(&format!("<{tag}>"))
                .skip(1)
                .filter_map(|s| Some(s.split(&format!("</{tag}>")).next()?.trim().to_owned()))
                .collect()
        };
        if texts("labelname").first().map(String::as_str) != Some("window") {
            continue;
        }
        let vals =
            |tag: &str| -> Vec<f64> { texts(tag).iter().filter_map(|s| s.parse().ok()).collect() };
        let (xs, ys) = (vals("x"), vals("y"));
        if xs.len() == 2 && ys.len() == 2 {
            // CMP stores <x> as the normalised row and <y> as the normalised column.
            out.push([
                ys[0].min(ys[1]) * w,
                xs[0].min(xs[1]) * h,
                ys[0].max(ys[1]) * w,
                xs[0].max(xs[1]) * h,
            ]);
        }
    }
    out
}

/// Window boxes mapped by `map` (bounding boxes of the mapped corners), kept when wholly inside
/// a `w x h` image.
fn mapped_windows(boxes: &[[f64; 4]], map: &Homography, w: f64, h: f64) -> Vec<[f64; 4]> {
    boxes
        .iter()
        .filter_map(|b| {
            let pts = [(b[0], b[1]), (b[2], b[1]), (b[2], b[3]), (b[0], b[3])];
            let q: Vec<(f64, f64)> = pts
                .iter()
                .map(|p| map.apply(p.0, p.1))
                .collect::<Option<_>>()?;
            let x0 = q.iter().map(|p| p.0).fold(f64::MAX, f64::min);
            let x1 = q.iter().map(|p| p.0).fold(f64::MIN, f64::max);
            let y0 = q.iter().map(|p| p.1).fold(f64::MAX, f64::min);
            let y1 = q.iter().map(|p| p.1).fold(f64::MIN, f64::max);
            (x0 >= 0.0 && y0 >= 0.0 && x1 <= w && y1 <= h).then_some([x0, y0, x1, y1])
        })
        .collect()
}

fn write_xml(path: &Path, boxes: &[[f64; 4]], w: f64, h: f64) {
    let mut s = String::new();
    for b in boxes {
        s.push_str(&format!(
            "<object><points><x>{}</x><x>{}</x><y>{}</y><y>{}</y></points><label>3</label><labelname>window</labelname><flag>1</flag></object>",
            b[1] / h,
            b[3] / h,
            b[0] / w,
            b[2] / w
        ));
    }
    std::fs::write(path, s).expect("writes the annotation");
}

fn save_png(path: &Path, img: &Image8) {
    let color = match img.channels {
        1 => image::ExtendedColorType::L8,
        _ => image::ExtendedColorType::Rgb8,
    };
    image::save_buffer(path, &img.data, img.width_px, img.height_px, color)
        .expect("writes the PNG");
}

/// Cost by photo size: a generated facade at each size, turned (yaw 25, pitch 12, roll 2),
/// rectified 5 times; medians of deciding and of resampling, in ms and ms per megapixel.
fn cost_table() {
    println!("| photo | MP | decide ms | resample ms | total ms/MP |");
    println!("|---|---|---|---|---|");
    for (w, h) in [(800u32, 600u32), (1600, 1200), (2828, 2121), (4000, 3000)] {
        let f = generate(&SynthSpec {
            width_px: w,
            height_px: h,
            seed: 7,
            floors: 6,
            columns: 8,
            ..SynthSpec::default()
        });
        let turn = camera_turn(w, h, f64::from(w), 25.0, 12.0, 2.0);
        let (warped, _) =
            rectify::warp_to_crop(&Image8::from(f.rgb), &turn, centred_valid_area(&turn, w, h));
        let (cw, ch) = (warped.width_px, warped.height_px);
        let grey = luma(&warped);
        let view = LumaRef::from_u8(cw, ch, &grey).expect("a luma view");
        let (mut decide, mut resample) = (Vec::new(), Vec::new());
        for _ in 0..5 {
            let start = Instant::now();
            let r = rectify::estimate(view, &RectifyOptions::default()).expect("rectifies");
            decide.push(start.elapsed().as_secs_f64() * 1e3);
            let start = Instant::now();
            let out = rectify::warp(&warped, &r.homography, r.out_width_px, r.out_height_px);
            resample.push(start.elapsed().as_secs_f64() * 1e3);
            assert_eq!(out.width_px, r.out_width_px);
        }
        let mp = f64::from(cw) * f64::from(ch) / 1e6;
        let (d, r) = (median(&mut decide), median(&mut resample));
        println!(
            "| {cw} x {ch} | {mp:.2} | {d:.1} | {r:.1} | {:.1} |",
            (d + r) / mp
        );
    }
}

fn main() {
    let args = parse();
    if args.dir.as_os_str() == "cost" {
        cost_table();
        return;
    }
    let synthetic = args.dir.as_os_str() == "synthetic";
    let mut photos: Vec<PathBuf> = if synthetic {
        (1..=40)
            .map(|i| PathBuf::from(format!("synth_{i:04}.png")))
            .collect()
    } else {
        std::fs::read_dir(&args.dir)
            .expect("a dataset folder")
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "jpg" || e == "png"))
            .collect()
    };
    photos.sort();
    let photos: Vec<PathBuf> = photos
        .into_iter()
        .enumerate()
        .filter(|(i, _)| *i + 1 >= args.first && *i < args.last)
        .map(|(_, p)| p)
        .collect();
    if let Some(out) = &args.out {
        for sub in ["rectified", "warped", "oracle"] {
            std::fs::create_dir_all(out.join(sub)).expect("makes the output folder");
        }
    }
    let mut errors = Vec::new();
    let (mut decide_ms, mut warp_ms) = (Vec::new(), Vec::new());
    let mut failures = Vec::new();
    let mut estimated = 0usize;
    let mut consistency = Vec::new();
    let mut filter_ms = [Vec::new(), Vec::new()];
    let mut filter_psnr = [Vec::new(), Vec::new()];
    println!("| photo | yaw | pitch | roll | focal/side | error % diag | focal | notes |");
    println!("|---|---|---|---|---|---|---|---|");
    for (i, path) in photos.iter().enumerate() {
        let i = i + args.first - 1;
        let mut rng = Rng(args.seed.wrapping_mul(1_000_003).wrapping_add(i as u64 + 1));
        let rgb = if synthetic {
            let seed = i as u64 + 1;
            generate(&SynthSpec {
                width_px: 640 + 40 * (seed % 5) as u32,
                height_px: 480 + 60 * (seed % 3) as u32,
                seed,
                floors: 3 + (seed % 4) as u32,
                columns: 4 + (seed % 5) as u32,
                brick: seed.is_multiple_of(3),
                ..SynthSpec::default()
            })
            .rgb
        } else {
            image::open(path).expect("decodes").to_rgb8()
        };
        let (w, h) = rgb.dimensions();
        let src = Image8::from(rgb);
        let k = args.angle_scale;
        let (yaw, pitch, roll) = (
            k * rng.uniform(-35.0, 35.0),
            k * rng.uniform(-20.0, 20.0),
            k * rng.uniform(-5.0, 5.0),
        );
        let focal = rng.uniform(0.7, 1.5);
        let turn = camera_turn(w, h, focal * f64::from(w.max(h)), yaw, pitch, roll);
        let (warped, known) = rectify::warp_to_crop(&src, &turn, centred_valid_area(&turn, w, h));
        let (cw, ch) = (warped.width_px, warped.height_px);
        let grey = luma(&warped);
        let view = LumaRef::from_u8(cw, ch, &grey).expect("a luma view");
        let name = path.file_stem().and_then(|s| s.to_str()).unwrap_or("photo");
        let start = Instant::now();
        let true_focal = focal * f64::from(w.max(h));
        let options = RectifyOptions {
            focal_px: args.oracle_focal.then_some(true_focal),
            work_px: args.work_px,
            crop: if args.crop_inscribed {
                rectify::Crop::Inscribed
            } else {
                rectify::Crop::Facade
            },
            ..RectifyOptions::default()
        };
        let result = rectify::estimate(view, &options);
        let ms = start.elapsed().as_secs_f64() * 1e3;
        let mp = f64::from(cw) * f64::from(ch) / 1e6;
        decide_ms.push(ms / mp);
        let diag = f64::from(w).hypot(f64::from(h));
        let corners = [
            (0.0, 0.0),
            (f64::from(w), 0.0),
            (f64::from(w), f64::from(h)),
            (0.0, f64::from(h)),
        ];
        // Our own rectification of the unwarped photo: the composed map should agree with it
        // (consistency; free of the dataset photo's own residual perspective).
        let own = {
            let g = luma(&src);
            rectify::estimate(LumaRef::from_u8(w, h, &g).expect("a luma view"), &options)
                .map(|r| r.homography)
                .unwrap_or(Homography::IDENTITY)
        };
        let own_corners: Vec<(f64, f64)> =
            corners.iter().filter_map(|p| own.apply(p.0, p.1)).collect();
        let (err, notes, focal_note, rect) = match result {
            Ok(r) => {
                let composed = known.then(&r.homography);
                let e = similarity_residual(&composed, &corners)
                    .map_or(f64::INFINITY, |d| 100.0 * d / diag);
                // The composed map against `own`, as a map from own's output.
                let agree = own.inverse().and_then(|inv| {
                    let m = inv.then(&composed);
                    similarity_residual(&m, &own_corners)
                });
                consistency.push(agree.map_or(f64::INFINITY, |d| 100.0 * d / diag));
                if r.focal_source == rectify::FocalSource::Estimated {
                    estimated += 1;
                }
                let f = format!(
                    "{:.2} of {:.2} ({:?})",
                    r.focal_px / f64::from(cw.max(ch)),
                    true_focal / f64::from(cw.max(ch)),
                    r.focal_source
                );
                (e, r.notes.join("; "), f, Some((r, composed)))
            }
            Err(e) => (f64::INFINITY, e.to_string(), "-".into(), None),
        };
        errors.push(err);
        if err > 1.0 {
            failures.push(name.to_owned());
        }
        println!(
            "| {name} | {yaw:.1} | {pitch:.1} | {roll:.1} | {focal:.2} | {err:.2} | {focal_note} | {notes} |"
        );
        // Resampling cost and error per filter: the warped photo taken back through the exact
        // inverse of the known warp, against the original (PSNR inside the valid area).
        if let Some(back) = known.inverse() {
            for (k, filter) in [rectify::Filter::Bilinear, rectify::Filter::Bicubic]
                .iter()
                .enumerate()
            {
                let start = Instant::now();
                let restored = rectify::warp_with(&warped, &back, w, h, *filter);
                filter_ms[k].push(
                    start.elapsed().as_secs_f64() * 1e3 / (f64::from(w) * f64::from(h) / 1e6),
                );
                filter_psnr[k].push(psnr_inside(&src, &restored, &known, cw, ch));
            }
        }
        if let (Some(out), Some((r, composed))) = (&args.out, rect) {
            let start = Instant::now();
            let rectified = rectify::warp(&warped, &r.homography, r.out_width_px, r.out_height_px);
            warp_ms.push(start.elapsed().as_secs_f64() * 1e3 / mp);
            save_png(&out.join("warped").join(format!("{name}.png")), &warped);
            save_png(
                &out.join("rectified").join(format!("{name}.png")),
                &rectified,
            );
            let (ow, oh) = (f64::from(r.out_width_px), f64::from(r.out_height_px));
            let originals = windows(&path.with_extension("xml"), f64::from(w), f64::from(h));
            let mapped = mapped_windows(&originals, &composed, ow, oh);
            write_xml(
                &out.join("rectified").join(format!("{name}.xml")),
                &mapped,
                ow,
                oh,
            );
            // The oracle: a perfect rectification onto the same output frame (the similarity
            // nearest to the composed map), for the split F1 the rectification itself costs.
            let mapped_corners: Vec<(f64, f64)> = corners
                .iter()
                .filter_map(|p| composed.apply(p.0, p.1))
                .collect();
            if mapped_corners.len() == 4 {
                let s = rectify::fit_similarity(&corners, &mapped_corners);
                if let Some(back) = known.inverse() {
                    let perfect = back.then(&s);
                    let oracle = rectify::warp(&warped, &perfect, r.out_width_px, r.out_height_px);
                    save_png(&out.join("oracle").join(format!("{name}.png")), &oracle);
                    let boxes = mapped_windows(&originals, &s, ow, oh);
                    write_xml(
                        &out.join("oracle").join(format!("{name}.xml")),
                        &boxes,
                        ow,
                        oh,
                    );
                }
            }
        }
    }
    let n = errors.len();
    let pass = errors.iter().filter(|&&e| e <= 1.0).count();
    let mut sorted = errors.clone();
    let med = median(&mut sorted);
    let p90 = sorted.get((n * 9) / 10).copied().unwrap_or(f64::NAN);
    println!();
    let agree_pass = consistency.iter().filter(|&&e| e <= 1.0).count();
    let agree_med = median(&mut consistency);
    println!(
        "| photos | within 1 % | median error % | 90th percentile % | within 1 % of own unwarped rectification | its median % | focal estimated | decide ms/MP (median) | resample ms/MP (median) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    println!(
        "| {n} | {pass} ({:.0} %) | {med:.3} | {p90:.3} | {agree_pass} ({:.0} %) | {agree_med:.3} | {estimated} | {:.1} | {} |",
        100.0 * pass as f64 / n.max(1) as f64,
        100.0 * agree_pass as f64 / consistency.len().max(1) as f64,
        median(&mut decide_ms),
        if warp_ms.is_empty() {
            "-".to_owned()
        } else {
            format!("{:.1}", median(&mut warp_ms))
        }
    );
    println!();
    println!("| filter | round-trip PSNR dB (median) | ms/MP (median) |");
    println!("|---|---|---|");
    for (k, name) in ["bilinear", "bicubic (default)"].iter().enumerate() {
        println!(
            "| {name} | {:.2} | {:.1} |",
            median(&mut filter_psnr[k]),
            median(&mut filter_ms[k])
        );
    }
    if !failures.is_empty() {
        println!("\nover 1 %: {}", failures.join(", "));
    }
}
