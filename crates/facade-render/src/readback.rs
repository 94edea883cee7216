//! Copying textures back to the CPU.

use crate::{RenderContext, RenderError, RenderResult};

/// Maps `size` bytes of a MAP_READ buffer, copies them out and unmaps it.
pub fn map_read(ctx: &RenderContext, buffer: &wgpu::Buffer, size: u64) -> Vec<u8> {
    let slice = buffer.slice(..size);
    slice.map_async(wgpu::MapMode::Read, |_| {});
    // Waiting also runs the map callback.
    let _ = ctx.device.poll(wgpu::PollType::wait_indefinitely());
    let bytes = slice
        .get_mapped_range()
        .map(|view| view.to_vec())
        .unwrap_or_default();
    buffer.unmap();
    bytes
}

/// Reads a whole 2D texture of `bytes_per_pixel` bytes per texel, rows tightly packed.
pub fn read_texture(
    ctx: &RenderContext,
    texture: &wgpu::Texture,
    bytes_per_pixel: u32,
) -> RenderResult<Vec<u8>> {
    let (width, height) = (texture.width(), texture.height());
    let row = width * bytes_per_pixel;
    let padded =
        row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let size = u64::from(padded) * u64::from(height);
    let buffer = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size,
        usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut encoder = ctx
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("readback"),
        });
    encoder.copy_texture_to_buffer(
        texture.as_image_copy(),
        wgpu::TexelCopyBufferInfo {
            buffer: &buffer,
            layout: wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(padded),
                rows_per_image: Some(height),
            },
        },
        wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
    );
    ctx.queue.submit([encoder.finish()]);
    let bytes = map_read(ctx, &buffer, size);
    if bytes.len() as u64 != size {
        return Err(RenderError::Gpu {
            during: "reading an image back",
            detail: "the buffer could not be mapped".into(),
        });
    }
    let mut out = Vec::with_capacity((row * height) as usize);
    for y in 0..height as usize {
        let start = y * padded as usize;
        out.extend_from_slice(&bytes[start..start + row as usize]);
    }
    Ok(out)
}
