//! The wgpu side of drawing: one pipeline that fills pre-projected triangles.
//!
//! The backend is chosen once (architecture guide, house style 7): WebGPU
//! when the browser really offers an adapter, else WebGL2; a caller can force
//! either for tests. The surface format prefers a non-sRGB one so the canvas
//! holds the palette's sRGB bytes exactly (the e2e pixel check relies on
//! it); when only sRGB formats exist the colours are linearised first.

use super::geometry::{Vertex, PALETTE};
use super::scene::{Pane, PaneRect};
use std::fmt;

/// Which backends the caller allows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BackendChoice {
    /// WebGPU when usable, else WebGL2.
    Auto,
    WebGpu,
    WebGl2,
}

impl BackendChoice {
    /// `"auto"`, `"webgpu"` or `"webgl2"` (the page's `?backend=`).
    pub fn parse(text: &str) -> Option<BackendChoice> {
        match text {
            "" | "auto" => Some(BackendChoice::Auto),
            "webgpu" => Some(BackendChoice::WebGpu),
            "webgl2" | "webgl" => Some(BackendChoice::WebGl2),
            _ => None,
        }
    }
}

/// Why the GPU could not start; `code()` is stable for JS.
#[derive(Debug)]
pub enum GpuError {
    Surface(String),
    Adapter(String),
    Device(String),
    NoSurfaceFormat,
}

impl GpuError {
    pub fn code(&self) -> &'static str {
        match self {
            GpuError::Surface(_) => "gpu.surface",
            GpuError::Adapter(_) => "gpu.adapter",
            GpuError::Device(_) => "gpu.device",
            GpuError::NoSurfaceFormat => "gpu.surface_format",
        }
    }
}

impl fmt::Display for GpuError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GpuError::Surface(e) => write!(f, "cannot create a canvas surface: {e}"),
            GpuError::Adapter(e) => write!(f, "no GPU adapter for the requested backend: {e}"),
            GpuError::Device(e) => write!(f, "cannot open the GPU device: {e}"),
            GpuError::NoSurfaceFormat => write!(f, "the canvas offers no usable format"),
        }
    }
}

impl std::error::Error for GpuError {}

// SAFETY: `Vertex` is `#[repr(C)]` of `f32` arrays only: no padding, every
// bit pattern valid.
unsafe impl bytemuck::Zeroable for Vertex {}
unsafe impl bytemuck::Pod for Vertex {}

const VERTEX_ATTRIBUTES: [wgpu::VertexAttribute; 2] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4];

pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    pipeline: wgpu::RenderPipeline,
    vertex_buffer: wgpu::Buffer,
    vertex_capacity: usize,
    backend: wgpu::Backend,
}

fn instance_backends(choice: BackendChoice) -> wgpu::Backends {
    match choice {
        BackendChoice::Auto => wgpu::Backends::BROWSER_WEBGPU | wgpu::Backends::GL,
        BackendChoice::WebGpu => wgpu::Backends::BROWSER_WEBGPU,
        BackendChoice::WebGl2 => wgpu::Backends::GL,
    }
}

/// sRGB to linear, for surfaces that re-encode on store.
fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

impl Renderer {
    /// Opens the GPU on `target` (a canvas) at `width` x `height` device pixels.
    pub async fn new(
        target: wgpu::SurfaceTarget<'static>,
        width: u32,
        height: u32,
        choice: BackendChoice,
    ) -> Result<Renderer, GpuError> {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = instance_backends(choice);
        let instance = match choice {
            // `navigator.gpu` can exist without a usable adapter; this asks
            // for one (a round trip to the GPU process).
            BackendChoice::Auto => wgpu::util::new_instance_with_webgpu_detection(desc).await,
            // The caller already knows: the page asks for an adapter as it
            // starts (index.html) and names the backend, which saves the
            // detection's extra adapter request (up to seconds under
            // swiftshader, measured with a fresh profile).
            BackendChoice::WebGpu | BackendChoice::WebGl2 => wgpu::Instance::new(desc),
        };
        let surface = instance
            .create_surface(target)
            .map_err(|e| GpuError::Surface(e.to_string()))?;
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                compatible_surface: Some(&surface),
                ..Default::default()
            })
            .await
            .map_err(|e| GpuError::Adapter(e.to_string()))?;
        let backend = adapter.get_info().backend;
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("stylefilter"),
                required_limits: wgpu::Limits::downlevel_webgl2_defaults()
                    .using_resolution(adapter.limits()),
                ..Default::default()
            })
            .await
            .map_err(|e| GpuError::Device(e.to_string()))?;
        let caps = surface.get_capabilities(&adapter);
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| !f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .ok_or(GpuError::NoSurfaceFormat)?;
        let mut config = surface
            .get_default_config(&adapter, width.max(1), height.max(1))
            .ok_or(GpuError::NoSurfaceFormat)?;
        config.format = format;
        config.view_formats = vec![];
        surface.configure(&device, &config);

        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("skeleton"),
            // Naga IR, not WGSL text: see render/shader.rs.
            source: wgpu::ShaderSource::Naga(std::borrow::Cow::Owned(
                super::shader::skeleton_module(),
            )),
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("skeleton"),
            bind_group_layouts: &[],
            immediate_size: 0,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("skeleton"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<Vertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &VERTEX_ATTRIBUTES,
                })],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    // Opaque colours draw as before; the ghost's alpha
                    // lets the floor show through it.
                    blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let vertex_capacity = 4096;
        let vertex_buffer = Self::vertex_buffer(&device, vertex_capacity);
        Ok(Renderer {
            device,
            queue,
            surface,
            config,
            pipeline,
            vertex_buffer,
            vertex_capacity,
            backend,
        })
    }

    fn vertex_buffer(device: &wgpu::Device, capacity: usize) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("skeleton vertices"),
            size: (capacity * std::mem::size_of::<Vertex>()) as u64,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    /// `"webgpu"` or `"webgl2"`: what the page reports.
    pub fn backend_name(&self) -> &'static str {
        match self.backend {
            wgpu::Backend::BrowserWebGpu => "webgpu",
            wgpu::Backend::Gl => "webgl2",
            _ => "other",
        }
    }

    pub fn size(&self) -> (u32, u32) {
        (self.config.width, self.config.height)
    }

    pub fn resize(&mut self, width: u32, height: u32) {
        if width > 0 && height > 0 && (width, height) != self.size() {
            self.config.width = width;
            self.config.height = height;
            self.surface.configure(&self.device, &self.config);
        }
    }

    fn encode_colors(&self, color: [f32; 4]) -> [f32; 4] {
        if self.config.format.is_srgb() {
            [
                srgb_to_linear(color[0]),
                srgb_to_linear(color[1]),
                srgb_to_linear(color[2]),
                color[3],
            ]
        } else {
            color
        }
    }

    /// Clears to the palette background and draws `vertices` over the
    /// whole canvas. Returns false when the surface had no texture this
    /// frame (the caller just retries).
    pub fn draw(&mut self, vertices: &[Vertex]) -> bool {
        let (w, h) = self.size();
        let full = PaneRect {
            x_px: 0.0,
            y_px: 0.0,
            width_px: w as f64,
            height_px: h as f64,
        };
        self.draw_panes(&[Pane {
            rect: full,
            vertices: vertices.to_vec(),
        }])
    }

    /// Clears, then draws each pane's triangles in its own viewport: one
    /// buffer upload, one draw call per pane. The rasteriser clips each
    /// pane's triangles to its viewport, so side-by-side panes never bleed.
    pub fn draw_panes(&mut self, panes: &[Pane]) -> bool {
        let frame = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&self.device, &self.config);
                return false;
            }
            _ => return false,
        };
        let total: usize = panes.iter().map(|p| p.vertices.len()).sum();
        if total > self.vertex_capacity {
            self.vertex_capacity = total.next_power_of_two();
            self.vertex_buffer = Self::vertex_buffer(&self.device, self.vertex_capacity);
        }
        let mut encoded: Vec<Vertex> = Vec::with_capacity(total);
        let mut ranges = Vec::with_capacity(panes.len());
        for pane in panes {
            let start = encoded.len() as u32;
            encoded.extend(pane.vertices.iter().map(|v| Vertex {
                color_srgb: self.encode_colors(v.color_srgb),
                ..*v
            }));
            ranges.push((pane.rect, start..encoded.len() as u32));
        }
        if !encoded.is_empty() {
            self.queue
                .write_buffer(&self.vertex_buffer, 0, bytemuck::cast_slice(&encoded));
        }
        let view = frame
            .texture
            .create_view(&wgpu::TextureViewDescriptor::default());
        let [r, g, b, a] = self.encode_colors(PALETTE.background);
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("frame"),
            });
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("skeleton"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color {
                            r: r as f64,
                            g: g as f64,
                            b: b as f64,
                            a: a as f64,
                        }),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            if !encoded.is_empty() {
                pass.set_pipeline(&self.pipeline);
                pass.set_vertex_buffer(0, self.vertex_buffer.slice(..));
                let (w, h) = (self.config.width as f32, self.config.height as f32);
                for (rect, range) in ranges.into_iter().filter(|(_, r)| !r.is_empty()) {
                    // wgpu rejects a viewport outside the target.
                    let x = (rect.x_px as f32).clamp(0.0, w - 1.0);
                    let y = (rect.y_px as f32).clamp(0.0, h - 1.0);
                    let vw = (rect.width_px as f32).clamp(1.0, w - x);
                    let vh = (rect.height_px as f32).clamp(1.0, h - y);
                    pass.set_viewport(x, y, vw, vh, 0.0, 1.0);
                    pass.draw(range, 0..1);
                }
            }
        }
        self.queue.submit([encoder.finish()]);
        self.queue.present(frame);
        true
    }
}
