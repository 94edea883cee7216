//! The accuracy sweep end to end at a tiny size: every knob has rows, errors and times are sane,
//! and the CSV and the plot come out (GPU; the first of the test backends).

use facade_render::accuracy::{AccuracyOptions, ao_comparison_png, plot_png, sweep, to_csv};

use crate::common;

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
    let (doc, _) = common::window_grid(-0.4);
    let backend = common::test_backends()[0];
    common::context(backend); // fails with the driver hint when the backend is missing
    let opts = AccuracyOptions {
        size: (48, 27),
        rays: 16,
        frames: 2,
        yaw_deg: Some(-30.0),
        backend,
    };
    let mut last = (0, 0);
    let report = sweep(&doc, &common::photo_image(), &opts, &mut |d, t| {
        last = (d, t)
    })
    .expect("sweep");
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
    let json = facade_render::accuracy::to_json(rows);
    assert_eq!(json.as_array().map(Vec::len), Some(rows.len()));
    assert!(json[0]["occluded_rmse"].is_number() || json[0]["shadow_iou"].is_number());
    let plot = plot_png(rows);
    assert_eq!(plot.width(), 2 * 520, "one panel per metric");
    // Every knob's colour appears in the plot.
    for (i, _) in KNOBS.iter().enumerate() {
        let colour = facade_render::accuracy::PLOT_COLOURS[i].1;
        assert!(
            plot.pixels().any(|p| p.0 == colour),
            "knob {i} is not drawn"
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
