//! The render context: instance, adapter, device and queue, usable headless or with a surface.

use std::sync::Mutex;

use crate::{RenderError, RenderResult};

/// Which graphics API to use. `Auto` honours `WGPU_BACKEND` and otherwise tries all.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Backend {
    #[default]
    Auto,
    Vulkan,
    Gl,
    Metal,
    Dx12,
}

impl std::str::FromStr for Backend {
    type Err = RenderError;
    fn from_str(s: &str) -> RenderResult<Self> {
        match s.trim().to_ascii_lowercase().as_str() {
            "auto" | "" => Ok(Self::Auto),
            "vulkan" | "vk" => Ok(Self::Vulkan),
            "gl" | "gles" | "opengl" => Ok(Self::Gl),
            "metal" | "mtl" => Ok(Self::Metal),
            "dx12" | "d3d12" => Ok(Self::Dx12),
            _ => Err(RenderError::UnknownBackend(s.to_owned())),
        }
    }
}

impl Backend {
    /// The wgpu backend set this choice stands for. `Auto` reads `WGPU_BACKEND` when it is set
    /// (a comma-separated list): a value that names no backend is refused, not taken as none.
    pub fn backends(self) -> RenderResult<wgpu::Backends> {
        Ok(match self {
            Self::Auto => match std::env::var("WGPU_BACKEND") {
                Ok(v) if !v.trim().is_empty() => {
                    let b = wgpu::Backends::from_comma_list(&v);
                    if b.is_empty() {
                        return Err(RenderError::UnknownBackendEnv(v));
                    }
                    b
                }
                _ => wgpu::Backends::all(),
            },
            Self::Vulkan => wgpu::Backends::VULKAN,
            Self::Gl => wgpu::Backends::GL,
            Self::Metal => wgpu::Backends::METAL,
            Self::Dx12 => wgpu::Backends::DX12,
        })
    }
}

/// A backend set in words for messages ("Vulkan, GL").
fn backend_names(b: wgpu::Backends) -> String {
    let names: Vec<&str> = [
        (wgpu::Backends::VULKAN, "Vulkan"),
        (wgpu::Backends::GL, "GL"),
        (wgpu::Backends::METAL, "Metal"),
        (wgpu::Backends::DX12, "DX12"),
        (wgpu::Backends::BROWSER_WEBGPU, "WebGPU"),
    ]
    .into_iter()
    .filter(|(f, _)| b.contains(*f))
    .map(|(_, n)| n)
    .collect();
    if names.is_empty() {
        "none".into()
    } else {
        names.join(", ")
    }
}

/// How to choose the adapter.
#[derive(Clone, Debug, Default)]
pub struct ContextOptions {
    pub backend: Backend,
    /// Prefer a software adapter (lavapipe, llvmpipe) even when a GPU exists: reproducible images
    /// for tests.
    pub prefer_software: bool,
}

/// A device and queue on the chosen adapter. Cheap to share by reference; `Device` and `Queue`
/// are thread-safe.
pub struct RenderContext {
    pub instance: wgpu::Instance,
    pub adapter: wgpu::Adapter,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub info: wgpu::AdapterInfo,
    /// Whether render passes can record GPU timestamps.
    pub timestamps: bool,
}

/// Instance and device creation is serialized: some drivers (EGL in particular) are not safe to
/// initialise from several threads at once, and tests run in parallel threads.
static CREATE_LOCK: Mutex<()> = Mutex::new(());

impl RenderContext {
    /// Creates a headless context.
    pub fn new(options: &ContextOptions) -> RenderResult<Self> {
        let _guard = CREATE_LOCK
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        let backends = options.backend.backends()?;
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle().with_env();
        desc.backends = backends;
        let instance = wgpu::Instance::new(desc);
        let adapter = pick_adapter(&instance, backends, options.prefer_software)?;
        Self::from_adapter(instance, adapter)
    }

    /// Creates a context whose adapter can present to `surface` (made from `instance`, e.g. with
    /// `instance.create_surface(window)`), for the editor's window.
    pub fn for_surface(
        instance: wgpu::Instance,
        surface: &wgpu::Surface<'_>,
        options: &ContextOptions,
    ) -> RenderResult<Self> {
        let backends = options.backend.backends()?;
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: options.prefer_software,
            compatible_surface: Some(surface),
            apply_limit_buckets: false,
        }))
        .map_err(|e| RenderError::NoAdapter {
            backends: backend_names(backends),
            detail: e.to_string(),
        })?;
        Self::from_adapter(instance, adapter)
    }

    /// Creates the device on a chosen adapter (for callers that picked one for a surface).
    pub fn from_adapter(instance: wgpu::Instance, adapter: wgpu::Adapter) -> RenderResult<Self> {
        let info = adapter.get_info();
        let timestamps = adapter.features().contains(wgpu::Features::TIMESTAMP_QUERY);
        let required_features = if timestamps {
            wgpu::Features::TIMESTAMP_QUERY
        } else {
            wgpu::Features::empty()
        };
        let desc = wgpu::DeviceDescriptor {
            label: Some("facade device"),
            required_features,
            required_limits: adapter.limits(),
            ..Default::default()
        };
        let (device, queue) =
            pollster::block_on(adapter.request_device(&desc)).map_err(|e| RenderError::Device {
                adapter: info.name.clone(),
                detail: e.to_string(),
            })?;
        Ok(Self {
            instance,
            adapter,
            device,
            queue,
            info,
            timestamps,
        })
    }

    /// Largest width or height of a 2D texture on this device, in pixels.
    pub fn max_texture_side_px(&self) -> u32 {
        self.device.limits().max_texture_dimension_2d
    }

    /// Checks an output size against the device limit.
    pub fn check_size(&self, width: u32, height: u32) -> RenderResult<()> {
        let max = self.max_texture_side_px();
        if width == 0 || height == 0 || width > max || height > max {
            return Err(RenderError::InvalidSize { width, height, max });
        }
        Ok(())
    }

    /// Checks that the EXR layers of a `width x height` frame fit one buffer of the device:
    /// the widest layer is read back at [`LAYER_BYTES_PER_PX`] per pixel, rows padded as a
    /// copy needs them.
    pub fn check_layers_size(&self, width: u32, height: u32) -> RenderResult<()> {
        let row = u64::from(width) * u64::from(LAYER_BYTES_PER_PX);
        let align = u64::from(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT);
        let bytes = row.div_ceil(align) * align * u64::from(height);
        let max = self.device.limits().max_buffer_size;
        if bytes > max {
            return Err(RenderError::LayersTooLarge {
                width,
                height,
                bytes,
                max,
            });
        }
        Ok(())
    }

    /// One line naming the adapter and backend, for logs and reports.
    pub fn describe(&self) -> String {
        format!(
            "{} ({:?}, {:?})",
            self.info.name, self.info.backend, self.info.device_type
        )
    }
}

/// Bytes per pixel of the widest EXR layer as it is read back (four 32-bit floats).
pub const LAYER_BYTES_PER_PX: u32 = 16;

/// Chooses the best adapter: a real GPU over a software one (or the reverse when asked), and
/// Vulkan/Metal/DX12 over GL.
fn pick_adapter(
    instance: &wgpu::Instance,
    backends: wgpu::Backends,
    prefer_software: bool,
) -> RenderResult<wgpu::Adapter> {
    let adapters = pollster::block_on(instance.enumerate_adapters(backends));
    let score = |a: &wgpu::Adapter| {
        let info = a.get_info();
        let software = info.device_type == wgpu::DeviceType::Cpu;
        let kind = match info.device_type {
            wgpu::DeviceType::DiscreteGpu => 4,
            wgpu::DeviceType::IntegratedGpu => 3,
            wgpu::DeviceType::VirtualGpu => 2,
            wgpu::DeviceType::Cpu => 1,
            wgpu::DeviceType::Other => 0,
        };
        let kind = if prefer_software && software {
            10
        } else {
            kind
        };
        let api = if info.backend == wgpu::Backend::Gl {
            0
        } else {
            1
        };
        (kind, api)
    };
    let names: Vec<String> = adapters.iter().map(|a| a.get_info().name).collect();
    adapters
        .into_iter()
        .max_by_key(score)
        .ok_or_else(|| RenderError::NoAdapter {
            backends: backend_names(backends),
            detail: if names.is_empty() {
                "none is installed".into()
            } else {
                names.join(", ")
            },
        })
}
