//! Copying textures back to the CPU.

use crate::{RenderContext, RenderError, RenderResult};

/// How long a buffer's map callback may take to arrive after the GPU finished.
const MAP_CALLBACK_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(10);

/// Waits until the GPU has finished the submitted work; a lost device or a failed wait is an
/// error naming what was being done.
pub fn wait(ctx: &RenderContext, during: &'static str) -> RenderResult<()> {
    ctx.device
        .poll(wgpu::PollType::wait_indefinitely())
        .map(|_| ())
        .map_err(|e| RenderError::Gpu {
            during,
            detail: format!("waiting for the GPU failed: {e}"),
        })
}

/// Maps `size` bytes of a MAP_READ buffer, copies them out and unmaps it; an error unless all
/// `size` bytes came back.
pub fn map_read(
    ctx: &RenderContext,
    buffer: &wgpu::Buffer,
    size: u64,
    during: &'static str,
) -> RenderResult<Vec<u8>> {
    let slice = buffer.slice(..size);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    wait(ctx, during)?;
    // The callback runs in whichever thread's poll saw the mapping finish (tests share a
    // device across threads), possibly just after this thread's wait returned: wait for it.
    match rx.recv_timeout(MAP_CALLBACK_TIMEOUT) {
        Ok(Ok(())) => {}
        Ok(Err(e)) => {
            return Err(RenderError::Gpu {
                during,
                detail: format!("the buffer could not be mapped: {e}"),
            });
        }
        Err(_) => {
            return Err(RenderError::Gpu {
                during,
                detail: format!(
                    "the buffer was not mapped {} s after the GPU finished",
                    MAP_CALLBACK_TIMEOUT.as_secs()
                ),
            });
        }
    }
    let bytes = slice
        .get_mapped_range()
        .map(|view| view.to_vec())
        .unwrap_or_default();
    buffer.unmap();
    if bytes.len() as u64 != size {
        return Err(RenderError::Gpu {
            during,
            detail: "the buffer could not be mapped".into(),
        });
    }
    Ok(bytes)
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
    let bytes = map_read(ctx, &buffer, size, "reading an image back")?;
    let mut out = Vec::with_capacity((row * height) as usize);
    for y in 0..height as usize {
        let start = y * padded as usize;
        out.extend_from_slice(&bytes[start..start + row as usize]);
    }
    Ok(out)
}

/// Reads an RGBA16F texture back as f32 texels, row-major.
fn read_rgba16f(ctx: &RenderContext, texture: &wgpu::Texture) -> RenderResult<Vec<[f32; 4]>> {
    let halves: Vec<u16> = bytemuck::pod_collect_to_vec(&read_texture(ctx, texture, 8)?);
    Ok(halves
        .chunks_exact(4)
        .map(|c| std::array::from_fn(|i| half::f16::from_bits(c[i]).to_f32()))
        .collect())
}

/// Reading a frame's results back to the CPU.
impl crate::Renderer {
    /// Reads the ambient occlusion the last frame composed (blurred when the blur ran), one value
    /// per pixel row-major, 0 occluded to 1 open; none when AO was off. The blurred AO is kept
    /// only by a frame rendered with layers ([`crate::FrameInput::layers`]; the compose pass
    /// blurs it as it reads it): for another it is an error.
    pub fn read_ao(&self, ctx: &RenderContext) -> RenderResult<Option<Vec<f32>>> {
        let Some((t, ao)) = self
            .targets
            .as_ref()
            .and_then(|t| Some((t, t.ao.as_ref()?)))
        else {
            return Ok(None);
        };
        if self.last_ao == crate::ComposedAo::None {
            return Ok(None);
        }
        if self.last_ao == crate::ComposedAo::Blurred && !self.last_ao_layer {
            return Err(RenderError::AoNotKept);
        }
        Ok(Some(if self.last_ao == crate::ComposedAo::Blurred {
            read_texture(ctx, &ao.ao_blurred.texture, 1)?
                .into_iter()
                .map(|b| f32::from(b) / 255.0)
                .collect()
        } else {
            // The raw SSAO output, brought to the frame's size as the compose reads it.
            let raw = read_rgba16f(ctx, &ao.ao.texture)?;
            let (w, h, s) = (t.width as usize, t.height as usize, ao.scale as usize);
            let aw = w.div_ceil(s);
            (0..w * h)
                .map(|i| {
                    let (x, y) = (i % w / s, i / w / s);
                    raw.get(y * aw + x).map_or(1.0, |texel| texel[0])
                })
                .collect()
        }))
    }

    /// Reads the last frame's image back (sRGB-encoded RGBA8).
    pub fn read_output(&self, ctx: &RenderContext) -> RenderResult<image::RgbaImage> {
        let t = self.targets.as_ref().ok_or(RenderError::Gpu {
            during: "reading the image",
            detail: "no frame was rendered".into(),
        })?;
        let bytes = read_texture(ctx, &t.output.texture, 4)?;
        image::RgbaImage::from_raw(t.width, t.height, bytes).ok_or(RenderError::Gpu {
            during: "reading the image",
            detail: "short read".into(),
        })
    }

    /// Reads the last frame's data layers, if it made them: per pixel the view-space normal and
    /// the view depth in metres (0 where nothing was drawn).
    pub fn read_layers(&self, ctx: &RenderContext) -> RenderResult<Option<crate::Layers>> {
        let Some(t) = self.targets.as_ref() else {
            return Ok(None);
        };
        let Some(layers) = &t.layers else {
            return Ok(None);
        };
        let full_precision = layers.data.texture.format() == wgpu::TextureFormat::Rgba32Float;
        let texels: Vec<[f32; 4]> = if full_precision {
            bytemuck::pod_collect_to_vec(&read_texture(
                ctx,
                &layers.data.texture,
                crate::context::LAYER_BYTES_PER_PX,
            )?)
        } else {
            read_rgba16f(ctx, &layers.data.texture)?
        };
        let color = read_rgba16f(ctx, &layers.color.texture)?;
        let shape_id: Vec<u32> =
            bytemuck::pod_collect_to_vec(&read_texture(ctx, &layers.id.texture, 4)?);
        Ok(Some(crate::Layers {
            width_px: t.width,
            height_px: t.height,
            ao: vec![1.0; texels.len()],
            normal_depth: texels,
            full_precision,
            color,
            shape_id,
        }))
    }
}
