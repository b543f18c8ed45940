//! Any declared program on the GPU: each pass's pipeline made from its IR and its
//! manifest's pipeline state, each object's vertex buffer filled by semantic from its
//! mesh and its uniform blocks by `toon_core::bind`, as the CPU simulator's
//! `sim::program` binds them, so the two pictures compare pixel by pixel. Nothing here
//! names a program's types or members.
//!
//! One render pass, cleared to the background and a depth of 1.0, draws every object's
//! passes in their `pipeline.order`, object after object, into an `Rgba8Unorm` target.

use std::borrow::Cow;

use image::RgbaImage;
use toon_core::bind::{uniform_bytes, vertex_bytes, Frame};
use toon_core::export::interface::{Interface, PassInterface};
use toon_core::export::{CullFace, PassModule};
use toon_core::naga;
use toon_core::sim::program::ProgramObject;
use wgpu::util::DeviceExt;

use crate::gpu::offscreen::{
    create_pipeline, DepthTest, DrawDesc, ErrorScope, Target, VertexBuffer,
};
use crate::gpu::resources::{bind, match_bindings, Binding};
use crate::gpu::{Gpu, GpuError};

/// One pass ready to draw: its module, validated, and what its manifest says.
struct GpuPass {
    pass: PassModule,
    info: naga::valid::ModuleInfo,
    interface: PassInterface,
    vertex: usize,
    fragment: usize,
    order: u32,
    /// The pass's pipeline, made at its first draw and kept for every later one: it
    /// depends on the pass alone (its stages, vertex layout, state and binding
    /// layouts), and wgpu takes bind groups of equal layouts made later as compatible.
    pipeline: std::sync::OnceLock<wgpu::RenderPipeline>,
}

/// Declared programs on the GPU, frame after frame; each object names its program by
/// index (`ProgramObject::drawn_by`).
pub struct ProgramGpuRenderer {
    /// The device (a clone shares it).
    gpu: Gpu,
    /// Each program's passes, in their order.
    programs: Vec<Vec<GpuPass>>,
}

impl ProgramGpuRenderer {
    /// Prepares every pass of `passes` (a declared program's) for `gpu`. The error names
    /// a pass that does not validate or has no pipeline state.
    pub fn new(gpu: &Gpu, passes: &[PassModule]) -> Result<Self, GpuError> {
        Self::with_programs(gpu, &[passes])
    }

    /// Prepares several programs (each a list of passes) to draw in one frame.
    pub fn with_programs(gpu: &Gpu, programs: &[&[PassModule]]) -> Result<Self, GpuError> {
        let mut all = Vec::new();
        for passes in programs {
            all.push(Self::prepare_program(passes)?);
        }
        Ok(ProgramGpuRenderer {
            gpu: gpu.clone(),
            programs: all,
        })
    }

    fn prepare_program(passes: &[PassModule]) -> Result<Vec<GpuPass>, GpuError> {
        let files = toon_core::export::emit(passes, &[])
            .map_err(|e| GpuError::InvalidModule(e.to_string()))?;
        let manifest: Interface = serde_json::from_slice(
            &files
                .last()
                .expect("emit writes interface.json last")
                .contents,
        )
        .map_err(|e| GpuError::InvalidModule(e.to_string()))?;
        let mut prepared = Vec::new();
        for pass in passes {
            let info = toon_core::ir::validate(&pass.module, naga::valid::Capabilities::all())
                .map_err(|e| {
                    GpuError::InvalidModule(toon_core::ir::describe_validation_error(&e))
                })?;
            let find = |stage| {
                pass.module
                    .entry_points
                    .iter()
                    .position(|e| e.stage == stage)
                    .ok_or_else(|| {
                        GpuError::InvalidDraw(format!(
                            "pass `{}` has no {stage:?} stage",
                            pass.name
                        ))
                    })
            };
            let order = pass
                .host
                .pipeline
                .as_ref()
                .ok_or_else(|| {
                    GpuError::InvalidDraw(format!(
                        "pass `{}` has no pipeline state; declare it with `toon_core::declare::Pass`",
                        pass.name
                    ))
                })?
                .order;
            prepared.push(GpuPass {
                vertex: find(naga::ShaderStage::Vertex)?,
                fragment: find(naga::ShaderStage::Fragment)?,
                interface: manifest.passes[&pass.name].clone(),
                info,
                pass: pass.clone(),
                order,
                pipeline: std::sync::OnceLock::new(),
            });
        }
        prepared.sort_by_key(|p| p.order);
        Ok(prepared)
    }

    /// Draws `objects` (each with every pass, in order) over a `frame.viewport`-sized
    /// target cleared to `background` (display-encoded RGBA), `frame`'s `model`
    /// replaced by each object's, and reads it back.
    pub fn render(
        &self,
        frame: &Frame,
        background: [f32; 4],
        objects: &[ProgramObject<'_>],
    ) -> Result<RgbaImage, GpuError> {
        let (width, height) = frame.viewport;
        let device = self.gpu.device();
        let queue = self.gpu.queue();
        let scope = ErrorScope::push(device);
        let target = Target::new(device, width, height, wgpu::TextureFormat::Rgba8Unorm, true);
        // Everything each draw needs, made before the render pass borrows it.
        let mut draws = Vec::new();
        for (index, object) in objects.iter().enumerate() {
            let passes = self.programs.get(object.program).ok_or_else(|| {
                GpuError::InvalidDraw(format!(
                    "object {index} names program {} of a renderer of {}",
                    object.program,
                    self.programs.len()
                ))
            })?;
            toon_core::bind::check_parameters(
                passes.iter().map(|p| &p.interface),
                &object.parameters,
            )
            .map_err(|e| GpuError::InvalidDraw(format!("object {index}: {e}")))?;
            let frame = Frame {
                model: object.model,
                ..*frame
            };
            for pass in passes {
                draws.push(self.prepare(pass, index, object, &frame)?);
            }
        }
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("toon program frame"),
        });
        {
            let [r, g, b, a] = background.map(f64::from);
            let mut render = target.begin_frame(
                &mut encoder,
                "toon program passes",
                wgpu::Color { r, g, b, a },
            );
            for draw in &draws {
                render.set_pipeline(&draw.pipeline);
                for (group, bind_group) in draw.groups.iter().enumerate() {
                    render.set_bind_group(group as u32, bind_group, &[]);
                }
                render.set_vertex_buffer(0, draw.vertices.slice(..));
                render.set_index_buffer(draw.indices.slice(..), wgpu::IndexFormat::Uint32);
                render.draw_indexed(0..draw.index_count, 0, 0..1);
            }
        }
        target.copy_to_readback(&mut encoder);
        let submission = queue.submit([encoder.finish()]);
        let mapping = target.request_map();
        scope.pop("program frame")?;
        mapping.wait(device, submission)?;
        target.read_image()
    }

    /// The pipeline, bind groups and buffers of one pass of one object.
    fn prepare(
        &self,
        pass: &GpuPass,
        index: usize,
        object: &ProgramObject<'_>,
        frame: &Frame,
    ) -> Result<PreparedDraw, GpuError> {
        let device = self.gpu.device();
        let queue = self.gpu.queue();
        let name = &pass.pass.name;
        let error = |message: String| {
            GpuError::InvalidDraw(format!("object {index}, pass `{name}`: {message}"))
        };
        let iface = &pass.interface;
        let mut bindings = std::collections::BTreeMap::new();
        for block in &iface.uniform_blocks {
            let bytes = uniform_bytes(block, frame, &object.parameters)
                .map_err(|e| error(e.to_string()))?;
            bindings.insert((block.group, block.binding), Binding::Uniform(bytes));
        }
        for texture in &iface.textures {
            let map = object
                .textures
                .get(&texture.name)
                .ok_or_else(|| error(format!("no texture `{}` given", texture.name)))?;
            let srgb = texture.color_space.as_deref() == Some("srgb");
            let image = map.to_rgba8();
            bindings.insert(
                (texture.group, texture.binding),
                Binding::Texture {
                    width: image.width(),
                    height: image.height(),
                    rgba8: image.into_raw(),
                    srgb,
                },
            );
        }
        for sampler in &iface.samplers {
            let state = sampler.state.as_ref().ok_or_else(|| {
                error(format!("the sampler `{}` declares no state", sampler.name))
            })?;
            if state.address_u != state.address_v {
                return Err(error(format!(
                    "the sampler `{}` addresses u and v differently, which this renderer does not bind yet",
                    sampler.name
                )));
            }
            let address = if state.address_u == "repeat" {
                wgpu::AddressMode::Repeat
            } else {
                wgpu::AddressMode::ClampToEdge
            };
            let filter = if state.filter == "linear" {
                wgpu::FilterMode::Linear
            } else {
                wgpu::FilterMode::Nearest
            };
            bindings.insert(
                (sampler.group, sampler.binding),
                Binding::Sampler { filter, address },
            );
        }
        let (vertex_data, stride, offsets) = vertex_bytes(object.mesh, &iface.vertex_attributes)
            .map_err(|e| error(e.to_string()))?;
        let attributes: Vec<wgpu::VertexAttribute> = iface
            .vertex_attributes
            .iter()
            .zip(&offsets)
            .map(|(a, &offset)| wgpu::VertexAttribute {
                format: match a.format.as_str() {
                    "float32" => wgpu::VertexFormat::Float32,
                    "float32x2" => wgpu::VertexFormat::Float32x2,
                    "float32x3" => wgpu::VertexFormat::Float32x3,
                    _ => wgpu::VertexFormat::Float32x4,
                },
                offset: u64::from(offset),
                shader_location: a.location,
            })
            .collect();
        let pipeline_state = pass.pass.host.pipeline.as_ref().expect("checked in `new`");
        let depth_compare = match pipeline_state.depth_compare.as_deref() {
            None => None,
            Some(name) => Some(
                compare_function(name).ok_or_else(|| error(format!("the depth test `{name}`")))?,
            ),
        };
        let entry = |i: usize| pass.pass.module.entry_points[i].name.as_str();
        let desc = DrawDesc {
            vertex_buffers: vec![VertexBuffer {
                layout: wgpu::VertexBufferLayout {
                    array_stride: u64::from(stride.max(4)),
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &attributes,
                },
                data: &vertex_data,
            }],
            cull_mode: match pipeline_state.cull {
                CullFace::None => None,
                CullFace::Front => Some(wgpu::Face::Front),
                CullFace::Back => Some(wgpu::Face::Back),
            },
            blend: super::pipelines::blend_state(pipeline_state.blend),
            depth: Some(DepthTest {
                write: pipeline_state.depth_write,
                compare: depth_compare.unwrap_or(wgpu::CompareFunction::Always),
                clear: 1.0,
            }),
            ..DrawDesc::new(
                &pass.pass.module,
                entry(pass.vertex),
                entry(pass.fragment),
                frame.viewport.0,
                frame.viewport.1,
            )
        };
        let slots = match_bindings(
            &pass.pass.module,
            &pass.info,
            &[pass.vertex, pass.fragment],
            &bindings,
        )?;
        let bound = bind(device, queue, &slots);
        let pipeline = pass
            .pipeline
            .get_or_init(|| {
                let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                    label: Some("toon program pass"),
                    source: wgpu::ShaderSource::Naga(Cow::Owned(pass.pass.module.clone())),
                });
                create_pipeline(device, &desc, &shader, &shader, &bound.layouts)
            })
            .clone();
        let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("toon program vertices"),
            contents: if vertex_data.is_empty() {
                &[0; 16]
            } else {
                &vertex_data
            },
            usage: wgpu::BufferUsages::VERTEX,
        });
        let indices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("toon program indices"),
            contents: bytemuck::cast_slice(if object.mesh.indices.is_empty() {
                &[0u32]
            } else {
                &object.mesh.indices
            }),
            usage: wgpu::BufferUsages::INDEX,
        });
        Ok(PreparedDraw {
            pipeline,
            groups: bound.groups,
            vertices,
            indices,
            index_count: object.mesh.indices.len() as u32,
        })
    }
}

/// What one draw of the frame binds.
struct PreparedDraw {
    pipeline: wgpu::RenderPipeline,
    groups: Vec<wgpu::BindGroup>,
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
}

/// wgpu's comparison of the manifest's spelling.
fn compare_function(name: &str) -> Option<wgpu::CompareFunction> {
    Some(match name {
        "never" => wgpu::CompareFunction::Never,
        "less" => wgpu::CompareFunction::Less,
        "equal" => wgpu::CompareFunction::Equal,
        "less-equal" => wgpu::CompareFunction::LessEqual,
        "greater" => wgpu::CompareFunction::Greater,
        "not-equal" => wgpu::CompareFunction::NotEqual,
        "greater-equal" => wgpu::CompareFunction::GreaterEqual,
        "always" => wgpu::CompareFunction::Always,
        _ => return None,
    })
}

/// Renders `scene` on `gpu` through the generic path, every object by its program
/// (toon's materials as their variants), as `sim::program::render_scene` does on the
/// CPU.
pub fn render_scene(
    gpu: &Gpu,
    scene: &toon_core::scene::Scene,
    outline: bool,
) -> Result<RgbaImage, GpuError> {
    SceneGpuRenderer::new(gpu).render(scene, outline)
}

/// Draws scenes through the generic path frame after frame, building each program and
/// making each pass's pipeline once: what `GpuRenderer` keeps for scenes with
/// `[object.program]` objects, so that `toon animate` and `toon bench` time the frames.
pub struct SceneGpuRenderer {
    gpu: Gpu,
    built: toon_core::sim::program::BuiltPrograms,
    prepared: Option<(Vec<String>, ProgramGpuRenderer)>,
}

impl SceneGpuRenderer {
    /// A renderer on `gpu` (a clone shares its device) that has built nothing yet.
    pub fn new(gpu: &Gpu) -> Self {
        SceneGpuRenderer {
            gpu: gpu.clone(),
            built: Default::default(),
            prepared: None,
        }
    }

    /// [`render_scene`], with the programs and pipelines of earlier calls reused where
    /// the scene's objects are drawn by the same programs.
    pub fn render(
        &mut self,
        scene: &toon_core::scene::Scene,
        outline: bool,
    ) -> Result<RgbaImage, GpuError> {
        let set = toon_core::sim::program::ScenePrograms::of_cached(
            scene,
            toon_core::program::numerics::Numerics::default(),
            outline,
            &mut self.built,
        )
        .map_err(|e| GpuError::InvalidDraw(e.to_string()))?;
        let renderer = match &mut self.prepared {
            Some((keys, renderer)) if *keys == set.keys => renderer,
            prepared => {
                let programs: Vec<&[PassModule]> = set.programs.iter().map(Vec::as_slice).collect();
                let renderer = ProgramGpuRenderer::with_programs(&self.gpu, &programs)?;
                &mut prepared.insert((set.keys.clone(), renderer)).1
            }
        };
        let frame = toon_core::sim::program::scene_frame(scene);
        renderer.render(&frame, scene.background.to_array(), &set.objects)
    }
}
