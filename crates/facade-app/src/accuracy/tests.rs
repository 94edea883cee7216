//! The accuracy sweep end to end at a tiny size: every knob has rows, errors and times are sane,
//! and the CSV and the plot come out (GPU: Vulkan, lavapipe on a machine without a GPU).

use facade_core::{Axis, Facade, PhotoRef};
use facade_render::{Backend, PhotoImage};

use super::{AccuracyOptions, PLOT_COLOURS, ao_comparison_png, plot_svg, sweep, to_csv, to_json};

/// A 64x48 wall with two windows 0.4 m deep, 10 cm per pixel.
fn window_grid() -> (Facade, PhotoImage) {
    let photo = image::RgbaImage::from_fn(64, 48, |x, y| {
        let window = ((8..24).contains(&x) || (40..56).contains(&x)) && (12..36).contains(&y);
        if window {
            image::Rgba([40, 55, 80, 255])
        } else {
            image::Rgba([175, 95, 70, 255])
        }
    });
    let mut doc = Facade::new(
        PhotoRef {
            path: "photo.png".into(),
            width_px: 64,
            height_px: 48,
            content_hash: format!("sha256:{}", "0".repeat(64)),
        },
        0.1,
    )
    .expect("document");
    let rows = doc
        .split(doc.tree().root(), Axis::Y, &[12.0, 36.0])
        .expect("rows");
    let cols = doc
        .split(rows[1], Axis::X, &[8.0, 24.0, 40.0, 56.0])
        .expect("columns");
    doc.set_depth(&[cols[1], cols[3]], -0.4).expect("depth");
    (doc, PhotoImage::from_rgba(photo))
}

const KNOBS: [&str; 7] = [
    "ssao_samples",
    "ssao_radius_m",
    "ssao_blur",
    "ssao_samples_unblurred",
    "ssao_resolution",
    "shadow_map_px",
    "pcf_kernel",
];

#[test]
fn sweep_covers_every_knob_with_finite_errors_and_positive_times() {
    let (doc, photo) = window_grid();
    let backend = Backend::Vulkan;
    let opts = AccuracyOptions {
        size: (48, 27),
        rays: 16,
        frames: 2,
        yaw_deg: Some(-30.0),
        backend,
    };
    let mut last = (0, 0);
    let report = sweep(&doc, &photo, &opts, &mut |d, t| last = (d, t)).expect("sweep");
    let rows = &report.rows;
    assert!(last.0 > 0 && last.0 == last.1, "progress ended at {last:?}");
    for knob in KNOBS {
        assert!(rows.iter().any(|r| r.knob == knob), "no rows for {knob}");
    }
    for r in rows {
        assert!((0.0..=1.0).contains(&r.error), "{r:?}");
        assert!(r.p95.is_none_or(|p| (0.0..=1.0).contains(&p)), "{r:?}");
        assert!((0.0..=1.0).contains(&r.mean_abs), "{r:?}");
        assert!(r.ms.is_finite() && r.ms > 0.0, "{r:?}");
        // Every AO row measures the occluded pixels, every shadow row the overlap.
        match r.metric {
            "ao_rmse" => {
                let o = r.occluded.expect("occluded-pixel AO");
                assert!(o.pixels > 0 && (0.0..=1.0).contains(&o.rmse), "{r:?}");
                assert!(o.bias.abs() <= 1.0 && o.recovered.is_finite() && o.recovered >= 0.0);
                assert!(r.overlap.is_none());
            }
            _ => {
                let s = r.overlap.expect("shadow overlap");
                for v in [s.precision, s.recall, s.iou] {
                    assert!((0.0..=1.0).contains(&v), "{r:?}");
                }
                assert!(s.iou <= s.precision.min(s.recall) + 1e-12, "{r:?}");
            }
        }
    }
    let csv = to_csv(rows);
    assert_eq!(csv.lines().count(), rows.len() + 1, "{csv}");
    assert!(csv.starts_with("knob,setting,metric,error,p95,mean_abs,ms,occluded_rmse,"));
    let json = to_json(rows);
    assert_eq!(json.as_array().map(Vec::len), Some(rows.len()));
    assert!(json[0]["occluded_rmse"].is_number() || json[0]["shadow_iou"].is_number());
    let plot = plot_svg(rows);
    assert!(plot.starts_with("<svg") && plot.trim_end().ends_with("</svg>"));
    assert!(plot.contains("occluded-pixel AO RMSE against SSAO + blur ms"));
    assert!(plot.contains("shadow 1 - IoU against shadow + gbuffer ms"));
    // Every knob is drawn in its colour and named in the legend.
    for (i, knob) in KNOBS.iter().enumerate() {
        let [r, g, b] = PLOT_COLOURS[i].1;
        let colour = format!("#{r:02X}{g:02X}{b:02X}");
        assert!(
            plot.to_uppercase().contains(&colour),
            "knob {knob} is not drawn in {colour}"
        );
        assert!(
            plot.contains(&knob.replace('_', " ")),
            "{knob} is not in the legend"
        );
    }
    let n = (opts.size.0 * opts.size.1) as usize;
    assert_eq!((report.ao_gpu.len(), report.ao_reference.len()), (n, n));
    assert!(
        report.ao_gpu.iter().any(|v| v.is_finite() && *v < 0.9),
        "no occlusion"
    );
    assert!(
        (0.0..0.2).contains(&report.reference_noise),
        "{}",
        report.reference_noise
    );
    let ao = ao_comparison_png(&report);
    assert!(ao.width() >= 3 * opts.size.0 && ao.height() > opts.size.1);
}
