//! Frame statistics: which passes ran and how long each took.

use crate::plan::PassKind;

/// How pass times were measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TimingSource {
    /// GPU timestamps written at the start and end of each render pass.
    GpuTimestamps,
    /// No timestamp support: each pass was submitted alone and the CPU waited for it, so the
    /// times include submission and synchronisation overhead.
    CpuWait,
    /// No timestamp support and the caller does not wait ([`crate::Renderer::set_blocking`]):
    /// the frame was submitted whole and not timed; pass times are NaN (null in JSON) and
    /// the wall time is the CPU's recording and submission.
    NotWaited,
}

/// The time of one pass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PassTime {
    pub pass: PassKind,
    pub ms: f64,
}

/// What one frame did.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameStats {
    pub width_px: u32,
    pub height_px: u32,
    pub timing: TimingSource,
    /// The passes that ran, in order, with their times.
    pub passes: Vec<PassTime>,
    /// The passes left out, with the reason.
    pub skipped: Vec<(PassKind, &'static str)>,
    /// Wall-clock time of the whole frame on the CPU, from recording to the GPU finishing.
    pub wall_ms: f64,
}

impl FrameStats {
    /// The passes that ran, in order.
    pub fn ran(&self) -> Vec<PassKind> {
        self.passes.iter().map(|p| p.pass).collect()
    }

    /// Sum of the pass times.
    pub fn passes_ms(&self) -> f64 {
        self.passes.iter().map(|p| p.ms).sum()
    }

    /// The stats as a JSON value.
    pub fn to_json(&self) -> serde_json::Value {
        let passes: Vec<_> = self
            .passes
            .iter()
            .map(|p| serde_json::json!({ "pass": p.pass.label(), "ms": p.ms }))
            .collect();
        serde_json::json!({
            "width": self.width_px,
            "height": self.height_px,
            "timing": match self.timing {
                TimingSource::GpuTimestamps => "gpu_timestamps",
                TimingSource::CpuWait => "cpu_wait",
                TimingSource::NotWaited => "not_waited",
            },
            "passes": passes,
            "skipped": self
                .skipped
                .iter()
                .map(|(p, why)| serde_json::json!({ "pass": p.label(), "reason": why }))
                .collect::<Vec<_>>(),
            "wall_ms": self.wall_ms,
        })
    }
}
