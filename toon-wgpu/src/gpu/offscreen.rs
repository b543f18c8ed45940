//! One draw of a naga module into an offscreen texture, read back into an image.
//!
//! The module reaches wgpu as `ShaderSource::Naga`, i.e. as the IR toon built, so what
//! is tested on the GPU is exactly what the exporters write out, with no text round
//! trip in between.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use toon_core::naga;
use wgpu::util::DeviceExt;

use super::device::Gpu;
use super::error::{error_chain, GpuError};
use super::resources::{self, Binding};

/// Everything one draw needs: the module and its entry points, the target, the
/// geometry, the fixed-function state and the data for the module's bindings.
///
/// [`DrawDesc::new`] gives a full-screen draw (three vertices, no buffers, no depth)
/// into an `Rgba8Unorm` target; other fields are set directly or with struct update
/// syntax, bindings with [`DrawDesc::bind`].
#[derive(Clone, Debug)]
pub struct DrawDesc<'a> {
    /// The module; it is cloned into wgpu, which takes ownership of its IR.
    pub module: &'a naga::Module,
    /// Name of the vertex entry point.
    pub vertex_entry: &'a str,
    /// Name of the fragment entry point.
    pub fragment_entry: &'a str,
    /// Target width in pixels.
    pub width: u32,
    /// Target height in pixels.
    pub height: u32,
    /// `Rgba8Unorm` or `Rgba8UnormSrgb`. With the sRGB format the GPU encodes the
    /// shader's linear output, and the image holds the encoded bytes.
    pub format: wgpu::TextureFormat,
    /// What the target holds where nothing is drawn.
    pub clear_color: wgpu::Color,
    /// Vertex buffers, in slot order; empty for a vertex shader that makes its
    /// positions from `vertex_index` (a full-screen triangle).
    pub vertex_buffers: Vec<VertexBuffer<'a>>,
    /// With indices the draw is indexed and `vertex_count` is not used.
    pub indices: Option<Indices<'a>>,
    /// Vertices drawn without indices; 3 for a full-screen triangle.
    pub vertex_count: u32,
    /// Instances drawn.
    pub instance_count: u32,
    /// How vertices form primitives.
    pub topology: wgpu::PrimitiveTopology,
    /// Which winding is the front face.
    pub front_face: wgpu::FrontFace,
    /// Which faces are culled, if any.
    pub cull_mode: Option<wgpu::Face>,
    /// Blending with what is already in the target; `None` replaces it.
    pub blend: Option<wgpu::BlendState>,
    /// A depth-tested draw against a `Depth32Float` buffer, or none.
    pub depth: Option<DepthTest>,
    /// Data for each `(group, binding)` the entry points use.
    pub bindings: BTreeMap<(u32, u32), Binding>,
}

impl<'a> DrawDesc<'a> {
    /// A full-screen draw of three vertices with no vertex buffers, no culling, no
    /// depth and no bindings, into a `width` x `height` `Rgba8Unorm` target cleared to
    /// transparent black (so that undrawn pixels are recognisable).
    pub fn new(
        module: &'a naga::Module,
        vertex_entry: &'a str,
        fragment_entry: &'a str,
        width: u32,
        height: u32,
    ) -> Self {
        DrawDesc {
            module,
            vertex_entry,
            fragment_entry,
            width,
            height,
            format: wgpu::TextureFormat::Rgba8Unorm,
            clear_color: wgpu::Color::TRANSPARENT,
            vertex_buffers: Vec::new(),
            indices: None,
            vertex_count: 3,
            instance_count: 1,
            topology: wgpu::PrimitiveTopology::TriangleList,
            front_face: wgpu::FrontFace::Ccw,
            cull_mode: None,
            blend: None,
            depth: None,
            bindings: BTreeMap::new(),
        }
    }

    /// Gives the data for `@group(group) @binding(binding)`, replacing any given before.
    pub fn bind(mut self, group: u32, binding: u32, data: Binding) -> Self {
        self.bindings.insert((group, binding), data);
        self
    }
}

/// One vertex buffer: its layout, as the vertex entry point's `@location` inputs
/// expect it, and its bytes.
#[derive(Clone, Debug)]
pub struct VertexBuffer<'a> {
    /// Stride, step mode and attributes.
    pub layout: wgpu::VertexBufferLayout<'a>,
    /// The vertex (or instance) data.
    pub data: &'a [u8],
}

/// The index buffer of an indexed draw.
#[derive(Clone, Copy, Debug)]
pub enum Indices<'a> {
    /// 16-bit indices.
    U16(&'a [u16]),
    /// 32-bit indices.
    U32(&'a [u32]),
}

impl Indices<'_> {
    fn count(&self) -> usize {
        match self {
            Indices::U16(indices) => indices.len(),
            Indices::U32(indices) => indices.len(),
        }
    }

    fn format(&self) -> wgpu::IndexFormat {
        match self {
            Indices::U16(_) => wgpu::IndexFormat::Uint16,
            Indices::U32(_) => wgpu::IndexFormat::Uint32,
        }
    }

    fn bytes(&self) -> &[u8] {
        match self {
            Indices::U16(indices) => bytemuck::cast_slice(indices),
            Indices::U32(indices) => bytemuck::cast_slice(indices),
        }
    }
}

/// A depth test against a `Depth32Float` buffer cleared before the draw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DepthTest {
    /// Whether fragments that pass write their depth.
    pub write: bool,
    /// How a fragment's depth is compared with the stored one.
    pub compare: wgpu::CompareFunction,
    /// The depth the buffer is cleared to.
    pub clear: f32,
}

impl Default for DepthTest {
    /// The usual opaque pass: nearer fragments win (`Less`), write on, cleared to 1.
    fn default() -> Self {
        DepthTest {
            write: true,
            compare: wgpu::CompareFunction::Less,
            clear: 1.0,
        }
    }
}

/// What a draw produced.
#[derive(Clone, Debug)]
pub struct DrawOutput {
    /// The target, rows top to bottom (row 0 is framebuffer y = 0).
    pub image: image::RgbaImage,
    /// Wall time from queue submit until the read-back buffer was mapped: the GPU's
    /// work plus the copy and the wait, without pipeline creation.
    pub elapsed: Duration,
}

pub(crate) const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

impl Gpu {
    /// Draws `desc` offscreen and reads the target back.
    ///
    /// The module is validated and its bindings reflected before anything is created
    /// on the device, so mistakes in the description come back as specific errors;
    /// anything wgpu itself rejects comes back as [`GpuError::Wgpu`].
    pub fn draw(&self, desc: &DrawDesc<'_>) -> Result<DrawOutput, GpuError> {
        check_target(desc)?;
        let module = desc.module;
        let info = toon_core::ir::validate(module, naga::valid::Capabilities::all())
            .map_err(|e| GpuError::InvalidModule(error_chain(e.as_inner())))?;
        let vs = entry_point(module, naga::ShaderStage::Vertex, desc.vertex_entry)?;
        let fs = entry_point(module, naga::ShaderStage::Fragment, desc.fragment_entry)?;
        let slots = resources::match_bindings(module, &info, &[vs, fs], &desc.bindings)?;

        let device = self.device();
        let queue = self.queue();
        let scope = ErrorScope::push(device);
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("toon module"),
            source: wgpu::ShaderSource::Naga(Cow::Owned(module.clone())),
        });
        let bound = resources::bind(device, queue, &slots);
        let pipeline = create_pipeline(device, desc, &shader, &shader, &bound.layouts);
        scope.pop("pipeline")?;

        let scope = ErrorScope::push(device);
        let target = Target::new(
            device,
            desc.width,
            desc.height,
            desc.format,
            desc.depth.is_some(),
        );
        let vertex_buffers: Vec<wgpu::Buffer> = desc
            .vertex_buffers
            .iter()
            .map(|vb| {
                device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("toon vertices"),
                    contents: vb.data,
                    usage: wgpu::BufferUsages::VERTEX,
                })
            })
            .collect();
        let index_buffer = desc.indices.map(|indices| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("toon indices"),
                contents: indices.bytes(),
                usage: wgpu::BufferUsages::INDEX,
            })
        });

        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("toon draw"),
        });
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("toon pass"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &target.color_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(desc.clear_color),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: target.depth_view.as_ref().zip(desc.depth).map(
                    |(view, depth)| wgpu::RenderPassDepthStencilAttachment {
                        view,
                        depth_ops: Some(wgpu::Operations {
                            load: wgpu::LoadOp::Clear(depth.clear),
                            store: wgpu::StoreOp::Discard,
                        }),
                        stencil_ops: None,
                    },
                ),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&pipeline);
            for (index, group) in bound.groups.iter().enumerate() {
                pass.set_bind_group(index as u32, group, &[]);
            }
            for (slot, buffer) in vertex_buffers.iter().enumerate() {
                pass.set_vertex_buffer(slot as u32, buffer.slice(..));
            }
            let instances = 0..desc.instance_count;
            match (&index_buffer, desc.indices) {
                (Some(buffer), Some(indices)) => {
                    pass.set_index_buffer(buffer.slice(..), indices.format());
                    pass.draw_indexed(0..indices.count() as u32, 0, instances);
                }
                _ => pass.draw(0..desc.vertex_count, instances),
            }
        }
        target.copy_to_readback(&mut encoder);

        let start = Instant::now();
        let submission = queue.submit([encoder.finish()]);
        let mapping = target.request_map();
        scope.pop("draw")?;
        mapping.wait(device, submission)?;
        let elapsed = start.elapsed();
        let image = target.read_image()?;
        Ok(DrawOutput { image, elapsed })
    }
}

fn check_target(desc: &DrawDesc<'_>) -> Result<(), GpuError> {
    if !matches!(
        desc.format,
        wgpu::TextureFormat::Rgba8Unorm | wgpu::TextureFormat::Rgba8UnormSrgb
    ) {
        return Err(GpuError::InvalidDraw(format!(
            "the target format {:?} cannot be read back into an RGBA8 image; use \
             Rgba8Unorm or Rgba8UnormSrgb",
            desc.format
        )));
    }
    if desc.width == 0 || desc.height == 0 {
        return Err(GpuError::InvalidDraw(format!(
            "the target is {}x{}; both sides must be at least 1",
            desc.width, desc.height
        )));
    }
    Ok(())
}

/// The index of the entry point named `name` for `stage`.
pub(crate) fn entry_point(
    module: &naga::Module,
    stage: naga::ShaderStage,
    name: &str,
) -> Result<usize, GpuError> {
    module
        .entry_points
        .iter()
        .position(|ep| ep.stage == stage && ep.name == name)
        .ok_or_else(|| GpuError::MissingEntryPoint {
            stage,
            name: name.to_string(),
            available: if module.entry_points.is_empty() {
                "none".to_string()
            } else {
                module
                    .entry_points
                    .iter()
                    .map(|ep| format!("{} ({:?})", ep.name, ep.stage))
                    .collect::<Vec<_>>()
                    .join(", ")
            },
        })
}

/// The render pipeline `desc` describes, its vertex entry point taken from
/// `vertex_shader` and its fragment entry point from `fragment_shader` (which may be
/// the same module), with `layouts` as its bind group layouts.
pub(crate) fn create_pipeline(
    device: &wgpu::Device,
    desc: &DrawDesc<'_>,
    vertex_shader: &wgpu::ShaderModule,
    fragment_shader: &wgpu::ShaderModule,
    layouts: &[wgpu::BindGroupLayout],
) -> wgpu::RenderPipeline {
    let layout_refs: Vec<Option<&wgpu::BindGroupLayout>> = layouts.iter().map(Some).collect();
    let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("toon reflected pipeline layout"),
        bind_group_layouts: &layout_refs,
        immediate_size: 0,
    });
    let buffers: Vec<Option<wgpu::VertexBufferLayout>> = desc
        .vertex_buffers
        .iter()
        .map(|vb| Some(vb.layout.clone()))
        .collect();
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("toon pipeline"),
        layout: Some(&layout),
        vertex: wgpu::VertexState {
            module: vertex_shader,
            entry_point: Some(desc.vertex_entry),
            compilation_options: Default::default(),
            buffers: &buffers,
        },
        primitive: wgpu::PrimitiveState {
            topology: desc.topology,
            front_face: desc.front_face,
            cull_mode: desc.cull_mode,
            ..Default::default()
        },
        depth_stencil: desc.depth.map(|depth| wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(depth.write),
            depth_compare: Some(depth.compare),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: fragment_shader,
            entry_point: Some(desc.fragment_entry),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: desc.format,
                blend: desc.blend,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// The colour target, the optional depth buffer, and the buffer the colour target is
/// copied into for reading.
pub(crate) struct Target {
    color: wgpu::Texture,
    pub(crate) color_view: wgpu::TextureView,
    pub(crate) depth_view: Option<wgpu::TextureView>,
    readback: wgpu::Buffer,
    width: u32,
    height: u32,
    /// Bytes per row in `readback`: a texture-to-buffer copy needs rows aligned to
    /// `COPY_BYTES_PER_ROW_ALIGNMENT`, so each row carries padding after its pixels.
    padded_row: u32,
}

/// Bytes per row of a read-back buffer for an RGBA8 target `width` pixels wide.
pub(crate) fn padded_row_bytes(width: u32) -> u64 {
    (u64::from(width) * 4).next_multiple_of(u64::from(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT))
}

impl Target {
    /// A `width` x `height` colour target of `format` (RGBA8), with a `Depth32Float`
    /// buffer of the same size when `depth` is set, and its read-back buffer.
    pub(crate) fn new(
        device: &wgpu::Device,
        width: u32,
        height: u32,
        format: wgpu::TextureFormat,
        depth: bool,
    ) -> Target {
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let texture = |label, format, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size,
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let color = texture(
            "toon target",
            format,
            wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
        );
        let color_view = color.create_view(&wgpu::TextureViewDescriptor::default());
        let depth_view = depth.then(|| {
            texture(
                "toon depth",
                DEPTH_FORMAT,
                wgpu::TextureUsages::RENDER_ATTACHMENT,
            )
            .create_view(&wgpu::TextureViewDescriptor::default())
        });
        let padded_row = padded_row_bytes(width) as u32;
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("toon readback"),
            size: u64::from(padded_row) * u64::from(height),
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Target {
            color,
            color_view,
            depth_view,
            readback,
            width,
            height,
            padded_row,
        }
    }

    /// The target's size in pixels.
    pub(crate) fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// A render pass into this target, its colour cleared to `clear` and its depth
    /// buffer (if it has one) to 1.0 and not kept after the pass: how a frame of a
    /// scene starts.
    pub(crate) fn begin_frame<'e>(
        &self,
        encoder: &'e mut wgpu::CommandEncoder,
        label: &str,
        clear: wgpu::Color,
    ) -> wgpu::RenderPass<'e> {
        encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(label),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &self.color_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(clear),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: self.depth_view.as_ref().map(|view| {
                wgpu::RenderPassDepthStencilAttachment {
                    view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        })
    }

    pub(crate) fn copy_to_readback(&self, encoder: &mut wgpu::CommandEncoder) {
        encoder.copy_texture_to_buffer(
            self.color.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(self.height),
                },
            },
            self.color.size(),
        );
    }

    /// Asks for the read-back buffer to be mapped once the submitted copy is done;
    /// call right after the submit, then [`Mapping::wait`].
    pub(crate) fn request_map(&self) -> Mapping {
        Mapping::request(&self.readback)
    }

    /// The mapped read-back buffer without its row padding; unmaps it again, so the
    /// target can be drawn into and read back once more.
    pub(crate) fn read_image(&self) -> Result<image::RgbaImage, GpuError> {
        let row = (self.width * 4) as usize;
        let pixels: Vec<u8> = {
            let mapped = self
                .readback
                .slice(..)
                .get_mapped_range()
                .map_err(|e| GpuError::Readback(error_chain(&e)))?;
            mapped
                .chunks_exact(self.padded_row as usize)
                .flat_map(|padded| &padded[..row])
                .copied()
                .collect()
        };
        self.readback.unmap();
        image::RgbaImage::from_raw(self.width, self.height, pixels).ok_or_else(|| {
            GpuError::Readback("the read-back buffer is smaller than the image".to_string())
        })
    }
}

/// A requested mapping of a read-back buffer.
pub(crate) struct Mapping {
    receiver: mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>,
}

impl Mapping {
    /// Asks for `buffer` (a `MAP_READ` buffer) to be mapped once the work submitted
    /// before is done; call right after the submit, then [`Mapping::wait`].
    pub(crate) fn request(buffer: &wgpu::Buffer) -> Mapping {
        let (sender, receiver) = mpsc::channel();
        buffer
            .slice(..)
            .map_async(wgpu::MapMode::Read, move |result| {
                // The receiver only goes away when the caller has already returned an
                // error.
                let _ = sender.send(result);
            });
        Mapping { receiver }
    }

    /// Waits until `submission` has finished and the buffer is mapped.
    pub(crate) fn wait(
        self,
        device: &wgpu::Device,
        submission: wgpu::SubmissionIndex,
    ) -> Result<(), GpuError> {
        let mut wait = wgpu::PollType::Wait {
            submission_index: Some(submission),
            timeout: None,
        };
        let mapped = loop {
            device
                .poll(wait)
                .map_err(|e| GpuError::Readback(error_chain(&e)))?;
            match self.receiver.try_recv() {
                Ok(result) => break result,
                Err(mpsc::TryRecvError::Empty) => wait = wgpu::PollType::wait_indefinitely(),
                Err(mpsc::TryRecvError::Disconnected) => {
                    return Err(GpuError::Readback(
                        "wgpu dropped the mapping request".to_string(),
                    ))
                }
            }
        };
        mapped.map_err(|e| GpuError::Readback(error_chain(&e)))
    }
}

/// Validation, internal and out-of-memory error scopes around a stretch of device
/// work, so that wgpu's errors come back as [`GpuError`] instead of reaching the
/// default handler, which panics.
pub(crate) struct ErrorScope {
    // Dropped (popped) in declaration order, the reverse of pushing, on early return.
    validation: wgpu::ErrorScopeGuard,
    internal: wgpu::ErrorScopeGuard,
    out_of_memory: wgpu::ErrorScopeGuard,
}

impl ErrorScope {
    pub(crate) fn push(device: &wgpu::Device) -> ErrorScope {
        let out_of_memory = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let internal = device.push_error_scope(wgpu::ErrorFilter::Internal);
        let validation = device.push_error_scope(wgpu::ErrorFilter::Validation);
        ErrorScope {
            validation,
            internal,
            out_of_memory,
        }
    }

    pub(crate) fn pop(self, during: &'static str) -> Result<(), GpuError> {
        let validation = pollster::block_on(self.validation.pop());
        let internal = pollster::block_on(self.internal.pop());
        let out_of_memory = pollster::block_on(self.out_of_memory.pop());
        match validation.or(internal).or(out_of_memory) {
            Some(error) => Err(GpuError::from_wgpu(during, &error)),
            None => Ok(()),
        }
    }
}
