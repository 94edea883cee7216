//! GPU timestamp queries around each render pass.

use crate::RenderContext;

/// Query set and buffers for up to `capacity` passes.
pub struct GpuTimer {
    query_set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    readback: wgpu::Buffer,
    capacity: u32,
}

impl GpuTimer {
    /// A timer, or none when the device has no timestamp queries.
    pub fn new(ctx: &RenderContext, capacity: u32) -> Option<Self> {
        if !ctx.timestamps {
            return None;
        }
        let count = capacity * 2;
        let query_set = ctx.device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("pass timestamps"),
            ty: wgpu::QueryType::Timestamp,
            count,
        });
        let size = u64::from(count) * 8;
        let resolve = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("timestamp resolve"),
            size,
            usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let readback = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("timestamp readback"),
            size,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Some(Self {
            query_set,
            resolve,
            readback,
            capacity,
        })
    }

    /// The timestamp writes of pass number `index` of the frame.
    pub fn writes(&self, index: u32) -> Option<wgpu::RenderPassTimestampWrites<'_>> {
        (index < self.capacity).then(|| wgpu::RenderPassTimestampWrites {
            query_set: &self.query_set,
            beginning_of_pass_write_index: Some(index * 2),
            end_of_pass_write_index: Some(index * 2 + 1),
        })
    }

    /// Resolves the first `passes` pairs into the readback buffer.
    pub fn resolve(&self, encoder: &mut wgpu::CommandEncoder, passes: u32) {
        let n = passes.min(self.capacity) * 2;
        encoder.resolve_query_set(&self.query_set, 0..n, &self.resolve, 0);
        encoder.copy_buffer_to_buffer(&self.resolve, 0, &self.readback, 0, u64::from(n) * 8);
    }

    /// Reads the pass durations in milliseconds after the frame's submission finished.
    pub fn read_ms(&self, ctx: &RenderContext, passes: u32) -> crate::RenderResult<Vec<f64>> {
        let n = u64::from(passes.min(self.capacity) * 2);
        let bytes =
            crate::readback::map_read(ctx, &self.readback, n * 8, "reading the pass timings")?;
        let ticks: &[u64] = bytemuck::cast_slice(&bytes);
        let period_ns = f64::from(ctx.queue.get_timestamp_period());
        Ok(ticks
            .chunks_exact(2)
            .map(|t| t[1].saturating_sub(t[0]) as f64 * period_ns / 1e6)
            .collect())
    }
}
