//! Blur (shaders/blur.wgsl): depth- and normal-aware bilateral blur of the SSAO output (AO,
//! view depth and normal in one texture, so each tap is one load) over 2x2 AO texels (the
//! smallest footprint that averages the SSAO's 2x2 noise tile out). Neighbours across a depth
//! discontinuity or a crease get (almost) no weight, so the AO does not bleed from a window
//! reveal onto the wall in front or from the facade onto the ground behind it. The weights are
//! relative to each frame pixel's own plane: at half resolution that brings the AO to full size
//! without bleeding across edges.
//!
//! The blur is a stage of the plan (its switch, its run condition, its line in the stats) but
//! not a draw of its own: the compose pass evaluates it as it reads the AO, which saves writing
//! a full-size AO target and reading it back (at 1280x720 on lavapipe, compose and blur together
//! 16-17 ms against 27 ms for the two passes). Its time in the stats is therefore about 0; the
//! compose's includes it. Runs only when AO and its blur are on.

use super::{Pass, PassDescriptor, PassInputs, Resource};
use crate::plan::PassKind;
use crate::switch_field;

pub static PASS: PassDescriptor = PassDescriptor {
    kind: PassKind::BLUR,
    summary: "depth- and normal-aware bilateral blur of the AO, to full size (evaluated by the compose pass)",
    shader: include_str!("../../../../shaders/blur.wgsl"),
    includes: &[],
    reads: &[Resource::Ao, Resource::GBuffer],
    writes: &[Resource::BlurredAo],
    settings: &[switch_field!("ssao.blur", "AO blur", "", ssao.blur, needs: super::ssao::NEEDS_AO)],
    skip: |i| super::ssao::PASS_SKIP(i).or((!i.settings.ssao.blur).then_some("AO blur off")),
    create: |_| Box::new(BlurPass),
};

pub struct BlurPass;

impl Pass for BlurPass {
    /// Nothing to draw (the compose pass blurs); an empty compute pass keeps the frame's
    /// timestamps in step when the device has them.
    fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        _inputs: &PassInputs<'_>,
        timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        if let Some(t) = timestamps {
            encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("blur (in compose)"),
                timestamp_writes: Some(wgpu::ComputePassTimestampWrites {
                    query_set: t.query_set,
                    beginning_of_pass_write_index: t.beginning_of_pass_write_index,
                    end_of_pass_write_index: t.end_of_pass_write_index,
                }),
            });
        }
    }
}
