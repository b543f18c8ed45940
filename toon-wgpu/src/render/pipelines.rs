//! The bind group layout of the program's interface, its two samplers, and the outline
//! and toon pipelines built on it.
//!
//! The pipelines are made from four compiled stages ([`PassStages`]), whatever they
//! were compiled from: the naga IR here ([`Pipelines::new`]) or the emitted files
//! (`super::shaders`). The layout is fixed ([`interface_slots`]), so every source of
//! shaders is checked against one description of what the renderer binds.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::num::NonZeroU64;

use toon_core::dsl::texture::{AddressMode, Filter, Sampler};
use toon_core::ir::prune::Repack;
use toon_core::ir::{ShaderType, UniformBlock};
use toon_core::naga;
use toon_core::program::effects::Effects;
use toon_core::program::interface::{bindings, Material, SceneUniforms};
use toon_core::program::numerics::Numerics;

use crate::gpu::error::error_chain;
use crate::gpu::offscreen::{entry_point, ErrorScope, DEPTH_FORMAT};
use crate::gpu::resources::match_bindings;
use crate::gpu::{Binding, Gpu, GpuError};

use super::{
    COLOR_FORMAT, OUTLINE_FRAGMENT_ENTRY, OUTLINE_VERTEX_ENTRY, TOON_FRAGMENT_ENTRY,
    TOON_VERTEX_ENTRY,
};

/// Bytes of one `ToonVertex` in the vertex buffer: position, normal, uv, smooth_normal, all
/// `f32`, tightly packed.
pub(super) const VERTEX_STRIDE: u64 = toon_core::mesh::VERTEX_STRIDE as u64;

pub(super) const VERTEX_ATTRIBUTES: [wgpu::VertexAttribute; 4] = wgpu::vertex_attr_array![
    0 => Float32x3,
    1 => Float32x3,
    2 => Float32x2,
    3 => Float32x3,
];

/// What the renderer binds at one binding of group 0.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Slot {
    /// A uniform buffer of `size` bytes (the block's `to_bytes()`).
    Uniform {
        /// The block's size without the renderer's rounding to 16 bytes.
        size: u32,
    },
    /// A filterable 2D float texture, single-sampled.
    Texture,
    /// A filtering, non-comparison sampler.
    Sampler,
}

/// Group 0 as the renderer fills it, binding by binding: the one description both the
/// bind group layout and the checks of emitted interfaces are made from.
pub(super) fn interface_slots() -> [(u32, Slot); 8] {
    [
        (
            bindings::SCENE,
            Slot::Uniform {
                size: SceneUniforms::LAYOUT.size,
            },
        ),
        (
            bindings::MATERIAL,
            Slot::Uniform {
                size: Material::LAYOUT.size,
            },
        ),
        (bindings::DIFFUSE_MAP, Slot::Texture),
        (bindings::LIGHT_RAMP, Slot::Texture),
        (bindings::EMISSION_MAP, Slot::Texture),
        (bindings::OUTLINE_THICKNESS_MAP, Slot::Texture),
        (bindings::LINEAR_SAMPLER, Slot::Sampler),
        (bindings::RAMP_SAMPLER, Slot::Sampler),
    ]
}

/// One compiled stage: its module on the device and the entry point to run.
pub(super) struct StageModule {
    pub(super) module: wgpu::ShaderModule,
    pub(super) entry: String,
}

/// The four stages of the two passes.
pub(super) struct PassStages {
    pub(super) outline_vertex: StageModule,
    pub(super) outline_fragment: StageModule,
    pub(super) toon_vertex: StageModule,
    pub(super) toon_fragment: StageModule,
}

/// Everything that does not depend on the scene.
pub(super) struct Pipelines {
    pub(super) layout: wgpu::BindGroupLayout,
    /// The layout every pipeline is made with: the program's full interface, of which a
    /// variant's shaders may use fewer bindings.
    pipeline_layout: wgpu::PipelineLayout,
    /// The outline pipeline of a fixed program (`None` where each variant has its own).
    pub(super) outline: Option<wgpu::RenderPipeline>,
    /// The toon pipeline of a fixed program (`None` where each variant has its own).
    pub(super) toon: Option<wgpu::RenderPipeline>,
    /// Linear filtering, repeat (binding 6).
    pub(super) linear_sampler: wgpu::Sampler,
    /// Nearest filtering, clamp to edge (binding 7).
    pub(super) ramp_sampler: wgpu::Sampler,
    pub(super) toon_fragment_entry: String,
}

impl Pipelines {
    /// The passes from naga IR: the default outline pass, and `fs_entry` of `toon` (with
    /// `toon`'s vertex stage where it has one, else the default toon pass's).
    pub(super) fn new(
        gpu: &Gpu,
        toon: naga::Module,
        fs_entry: &str,
    ) -> Result<Pipelines, GpuError> {
        let outline = toon_core::program::outline_module()
            .map_err(|e| GpuError::InvalidModule(format!("the outline pass: {e}")))?;
        check_module(
            &outline,
            &[
                (naga::ShaderStage::Vertex, OUTLINE_VERTEX_ENTRY),
                (naga::ShaderStage::Fragment, OUTLINE_FRAGMENT_ENTRY),
            ],
        )?;
        let has_own_vertex = toon
            .entry_points
            .iter()
            .any(|ep| ep.stage == naga::ShaderStage::Vertex && ep.name == TOON_VERTEX_ENTRY);
        let toon_vertex = if has_own_vertex {
            None
        } else {
            let default = toon_core::program::toon_module()
                .map_err(|e| GpuError::InvalidModule(format!("the toon pass: {e}")))?;
            check_module(&default, &[(naga::ShaderStage::Vertex, TOON_VERTEX_ENTRY)])?;
            Some(default)
        };
        let mut toon_entries = vec![(naga::ShaderStage::Fragment, fs_entry)];
        if has_own_vertex {
            toon_entries.push((naga::ShaderStage::Vertex, TOON_VERTEX_ENTRY));
        }
        check_module(&toon, &toon_entries)?;

        let device = gpu.device();
        let scope = ErrorScope::push(device);
        let shader = |label, module: naga::Module| {
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Naga(Cow::Owned(module)),
            })
        };
        let outline_shader = shader("toon outline pass", outline);
        let toon_shader = shader("toon toon pass", toon);
        let toon_vertex_shader = toon_vertex.map(|module| shader("toon toon pass vertex", module));
        scope.pop("shader modules")?;
        let stage = |module: &wgpu::ShaderModule, entry: &str| StageModule {
            module: module.clone(),
            entry: entry.to_string(),
        };
        Pipelines::build(
            gpu,
            PassStages {
                outline_vertex: stage(&outline_shader, OUTLINE_VERTEX_ENTRY),
                outline_fragment: stage(&outline_shader, OUTLINE_FRAGMENT_ENTRY),
                toon_vertex: stage(
                    toon_vertex_shader.as_ref().unwrap_or(&toon_shader),
                    TOON_VERTEX_ENTRY,
                ),
                toon_fragment: stage(&toon_shader, fs_entry),
            },
        )
    }

    /// The layout, both pipelines and the samplers, from compiled stages. wgpu checks
    /// each stage's resources against the layout here, whatever the stages came from.
    pub(super) fn build(gpu: &Gpu, stages: PassStages) -> Result<Pipelines, GpuError> {
        let mut pipelines = Pipelines::bare(gpu)?;
        let device = gpu.device();
        let scope = ErrorScope::push(device);
        let pipeline = |label, vertex: &StageModule, fragment: &StageModule, cull, write| {
            scene_pipeline(
                device,
                &pipelines.pipeline_layout,
                label,
                (vertex, fragment),
                cull,
                write,
                toon_core::export::Blend::Replace,
            )
        };
        // The outline is the inverted hull: its front faces are culled and it does not
        // write depth, so the toon pass drawn after it covers it wherever both are.
        let outline = pipeline(
            "toon outline pipeline",
            &stages.outline_vertex,
            &stages.outline_fragment,
            Some(wgpu::Face::Front),
            false,
        );
        let toon = pipeline(
            "toon toon pipeline",
            &stages.toon_vertex,
            &stages.toon_fragment,
            Some(wgpu::Face::Back),
            true,
        );
        scope.pop("pipelines")?;
        pipelines.outline = Some(outline);
        pipelines.toon = Some(toon);
        pipelines.toon_fragment_entry = stages.toon_fragment.entry;
        Ok(pipelines)
    }

    /// The layout and the samplers, without pipelines: for a renderer that builds the
    /// pipelines of each program variant only when an object needs them.
    pub(super) fn bare(gpu: &Gpu) -> Result<Pipelines, GpuError> {
        Pipelines::bare_with(gpu, &bindings::RAMP_SAMPLER_STATE)
    }

    /// [`Pipelines::bare`] with `ramp_state` for the ramp's sampler (binding 7).
    pub(super) fn bare_with(gpu: &Gpu, ramp_state: &Sampler) -> Result<Pipelines, GpuError> {
        let device = gpu.device();
        let scope = ErrorScope::push(device);
        let layout = bind_group_layout(device);
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("toon scene pipeline layout"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let linear_sampler = create_sampler(
            device,
            "toon linear sampler",
            &bindings::LINEAR_SAMPLER_STATE,
        );
        let ramp_sampler = create_sampler(device, "toon ramp sampler", ramp_state);
        scope.pop("pipeline layout and samplers")?;
        Ok(Pipelines {
            layout,
            pipeline_layout,
            outline: None,
            toon: None,
            linear_sampler,
            ramp_sampler,
            toon_fragment_entry: TOON_FRAGMENT_ENTRY.to_owned(),
        })
    }
}

/// The pipelines of one program variant, and how to lay out its uniform blocks.
pub(super) struct VariantPipelines {
    /// The outline pass, when the variant has one.
    pub(super) outline: Option<wgpu::RenderPipeline>,
    /// The toon pass.
    pub(super) toon: wgpu::RenderPipeline,
    /// How to turn `SceneUniforms::to_bytes()` into the variant's block, where its
    /// passes read fewer members than the full program.
    pub(super) scene_block: Option<Repack>,
    /// The same for `Material::to_bytes()`.
    pub(super) material_block: Option<Repack>,
}

impl Pipelines {
    /// The pipelines of the program variant for `effects` with `numerics`
    /// (`toon_core::program`'s passes built for them), with the layout and vertex
    /// buffer of every other pipeline here.
    pub(super) fn variant(
        &self,
        gpu: &Gpu,
        effects: Effects,
        numerics: Numerics,
    ) -> Result<VariantPipelines, GpuError> {
        let passes =
            toon_core::program::program_with(effects, numerics, &effects.key()).map_err(|e| {
                GpuError::InvalidModule(format!(
                    "the program for effects `{effects}` ({numerics}): {e}"
                ))
            })?;
        let full = toon_core::program::default_program()
            .map_err(|e| GpuError::InvalidModule(format!("the full program: {e}")))?;
        let full_toon = &full
            .last()
            .expect("the full program has a toon pass")
            .module;
        let device = gpu.device();
        let scope = ErrorScope::push(device);
        let mut outline = None;
        let mut toon = None;
        let mut scene_block = None;
        let mut material_block = None;
        for pass in passes {
            // The pass says how it is drawn (`HostSetup::pipeline`): the outline is the
            // hull drawn with its front faces culled.
            let state = pass.host.pipeline.as_ref().ok_or_else(|| {
                GpuError::InvalidModule(format!("pass `{}` has no pipeline state", pass.name))
            })?;
            let is_outline = state.cull == toon_core::export::CullFace::Front;
            let (cull, depth_write) = (cull_face(state.cull), state.depth_write);
            let entry = |stage| {
                pass.module
                    .entry_points
                    .iter()
                    .find(|e| e.stage == stage)
                    .map(|e| e.name.clone())
                    .ok_or_else(|| GpuError::MissingEntryPoint {
                        stage,
                        name: format!("any, in pass `{}`", pass.name),
                        available: pass
                            .module
                            .entry_points
                            .iter()
                            .map(|e| format!("{} ({:?})", e.name, e.stage))
                            .collect::<Vec<_>>()
                            .join(", "),
                    })
            };
            let (vertex_entry, fragment_entry) = (
                entry(naga::ShaderStage::Vertex)?,
                entry(naga::ShaderStage::Fragment)?,
            );
            let (vertex_entry, fragment_entry) = (vertex_entry.as_str(), fragment_entry.as_str());
            check_module(
                &pass.module,
                &[
                    (naga::ShaderStage::Vertex, vertex_entry),
                    (naga::ShaderStage::Fragment, fragment_entry),
                ],
            )?;
            // Both passes share the bind group, so they cut each block alike; the plans
            // of either pass are the variant's.
            let full_module = if is_outline {
                &full[0].module
            } else {
                full_toon
            };
            let plan = |binding| Repack::plan(full_module, &pass.module, 0, binding);
            scene_block = scene_block.or_else(|| plan(bindings::SCENE));
            material_block = material_block.or_else(|| plan(bindings::MATERIAL));
            let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("toon pass of a program variant"),
                source: wgpu::ShaderSource::Naga(Cow::Owned(pass.module)),
            });
            let stage = |entry: &str| StageModule {
                module: shader.clone(),
                entry: entry.to_owned(),
            };
            let pipeline = scene_pipeline(
                device,
                &self.pipeline_layout,
                "toon pipeline of a program variant",
                (&stage(vertex_entry), &stage(fragment_entry)),
                cull,
                depth_write,
                state.blend,
            );
            if is_outline {
                outline = Some(pipeline);
            } else {
                toon = Some(pipeline);
            }
        }
        scope.pop("the pipelines of a program variant")?;
        Ok(VariantPipelines {
            outline,
            toon: toon.expect("every variant has a toon pass"),
            scene_block,
            material_block,
        })
    }
}

/// A wgpu sampler with the program's state for a sampler binding (the textures have one
/// level, so the mipmap filter never applies).
fn create_sampler(device: &wgpu::Device, label: &str, state: &Sampler) -> wgpu::Sampler {
    let address = |mode| match mode {
        AddressMode::Repeat => wgpu::AddressMode::Repeat,
        AddressMode::ClampToEdge => wgpu::AddressMode::ClampToEdge,
    };
    let filter = match state.filter {
        Filter::Nearest => wgpu::FilterMode::Nearest,
        Filter::Linear => wgpu::FilterMode::Linear,
    };
    device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some(label),
        address_mode_u: address(state.address_u),
        address_mode_v: address(state.address_v),
        address_mode_w: address(state.address_v),
        mag_filter: filter,
        min_filter: filter,
        mipmap_filter: wgpu::MipmapFilterMode::Nearest,
        ..Default::default()
    })
}

/// One pass's pipeline: the scene's vertex buffer, counter-clockwise triangles as front
/// faces, depth tested (`Less`) against a `Depth32Float` buffer, written into
/// [`COLOR_FORMAT`], blended as the pass says.
fn scene_pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    label: &str,
    (vertex, fragment): (&StageModule, &StageModule),
    cull_mode: Option<wgpu::Face>,
    depth_write: bool,
    blend: toon_core::export::Blend,
) -> wgpu::RenderPipeline {
    let blend = blend_state(blend);
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module: &vertex.module,
            entry_point: Some(&vertex.entry),
            compilation_options: Default::default(),
            buffers: &[Some(wgpu::VertexBufferLayout {
                array_stride: VERTEX_STRIDE,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &VERTEX_ATTRIBUTES,
            })],
        },
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            front_face: wgpu::FrontFace::Ccw,
            cull_mode,
            ..Default::default()
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(depth_write),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: &fragment.module,
            entry_point: Some(&fragment.entry),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: COLOR_FORMAT,
                blend,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// Validates `module`, finds `entries` in it and checks their resources against the
/// program's bindings, so a module that does not fit the interface is reported by
/// name rather than as a wgpu pipeline error.
fn check_module(
    module: &naga::Module,
    entries: &[(naga::ShaderStage, &str)],
) -> Result<(), GpuError> {
    let info = toon_core::ir::validate(module, naga::valid::Capabilities::all())
        .map_err(|e| GpuError::InvalidModule(error_chain(e.as_inner())))?;
    let indices = entries
        .iter()
        .map(|&(stage, name)| entry_point(module, stage, name))
        .collect::<Result<Vec<_>, _>>()?;
    // The program's interface, with data of the right kind and size; globals the
    // module declares elsewhere are not part of it and are rejected.
    let texture = |srgb| Binding::Texture {
        width: 1,
        height: 1,
        rgba8: vec![0; 4],
        srgb,
    };
    let interface: BTreeMap<(u32, u32), Binding> = BTreeMap::from([
        ((0, bindings::SCENE), Binding::Uniform(interface_scene())),
        (
            (0, bindings::MATERIAL),
            Binding::Uniform(Material::default().to_bytes()),
        ),
        ((0, bindings::DIFFUSE_MAP), texture(true)),
        ((0, bindings::LIGHT_RAMP), texture(false)),
        ((0, bindings::EMISSION_MAP), texture(true)),
        ((0, bindings::OUTLINE_THICKNESS_MAP), texture(false)),
        (
            (0, bindings::LINEAR_SAMPLER),
            Binding::Sampler {
                filter: wgpu::FilterMode::Linear,
                address: wgpu::AddressMode::Repeat,
            },
        ),
        (
            (0, bindings::RAMP_SAMPLER),
            Binding::Sampler {
                filter: wgpu::FilterMode::Nearest,
                address: wgpu::AddressMode::ClampToEdge,
            },
        ),
    ]);
    let declared: Vec<(u32, u32)> = module
        .global_variables
        .iter()
        .filter_map(|(_, var)| var.binding.as_ref().map(|rb| (rb.group, rb.binding)))
        .collect();
    let relevant: BTreeMap<(u32, u32), Binding> = interface
        .into_iter()
        .filter(|(key, _)| declared.contains(key))
        .collect();
    match_bindings(module, &info, &indices, &relevant).map(|_| ())
}

/// The bytes of a `SceneUniforms` block (any values; only the size matters here).
fn interface_scene() -> Vec<u8> {
    vec![0; SceneUniforms::LAYOUT.size as usize]
}

/// Size of a uniform buffer holding `T`, rounded up to 16 bytes as some backends need.
pub(super) fn uniform_size<T: ShaderType>() -> u64 {
    buffer_size(T::LAYOUT.size)
}

/// A uniform block of `size` bytes as the renderer allocates it: rounded up to 16.
fn buffer_size(size: u32) -> u64 {
    u64::from(size).div_ceil(16).max(1) * 16
}

/// The one bind group layout of both passes: group 0 of the program's interface
/// ([`interface_slots`]), every binding visible to both stages.
fn bind_group_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    let entries = interface_slots().map(|(binding, slot)| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: match slot {
            Slot::Uniform { size } => wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: NonZeroU64::new(buffer_size(size)),
            },
            Slot::Texture => wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: true },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            },
            Slot::Sampler => wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
        },
        count: None,
    });
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("toon program interface"),
        entries: &entries,
    })
}

/// wgpu's culled face for the manifest's.
fn cull_face(cull: toon_core::export::CullFace) -> Option<wgpu::Face> {
    match cull {
        toon_core::export::CullFace::Front => Some(wgpu::Face::Front),
        toon_core::export::CullFace::Back => Some(wgpu::Face::Back),
        toon_core::export::CullFace::None => None,
    }
}

/// wgpu's blending for a pass's `export::Blend`: none for `Replace`; for `Alpha`, colour
/// by the source alpha and alpha kept opaque over an opaque target.
pub(crate) fn blend_state(blend: toon_core::export::Blend) -> Option<wgpu::BlendState> {
    match blend {
        toon_core::export::Blend::Replace => None,
        toon_core::export::Blend::Alpha => Some(wgpu::BlendState {
            color: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::SrcAlpha,
                dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
                operation: wgpu::BlendOperation::Add,
            },
            alpha: wgpu::BlendComponent {
                src_factor: wgpu::BlendFactor::One,
                dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
                operation: wgpu::BlendOperation::Add,
            },
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::super::TOON_FRAGMENT_ENTRY;
    use super::*;

    #[test]
    fn the_vertex_layout_matches_toon_vertex() {
        // position (12) normal (12) uv (8) smooth_normal (12)
        let offsets: Vec<u64> = VERTEX_ATTRIBUTES.iter().map(|a| a.offset).collect();
        assert_eq!(offsets, [0, 12, 24, 32]);
        assert_eq!(VERTEX_STRIDE, 44);
        let locations: Vec<u32> = VERTEX_ATTRIBUTES
            .iter()
            .map(|a| a.shader_location)
            .collect();
        assert_eq!(locations, [0, 1, 2, 3]);
    }

    #[test]
    fn both_passes_fit_the_interface() {
        let outline = toon_core::program::outline_module().unwrap();
        check_module(
            &outline,
            &[
                (naga::ShaderStage::Vertex, OUTLINE_VERTEX_ENTRY),
                (naga::ShaderStage::Fragment, OUTLINE_FRAGMENT_ENTRY),
            ],
        )
        .unwrap();
        let toon = toon_core::program::toon_module().unwrap();
        check_module(
            &toon,
            &[
                (naga::ShaderStage::Vertex, TOON_VERTEX_ENTRY),
                (naga::ShaderStage::Fragment, TOON_FRAGMENT_ENTRY),
            ],
        )
        .unwrap();
    }

    #[test]
    fn a_missing_fragment_entry_is_named() {
        let toon = toon_core::program::toon_module().unwrap();
        let err = check_module(&toon, &[(naga::ShaderStage::Fragment, "nope")]).unwrap_err();
        let text = err.to_string();
        assert!(
            text.contains("`nope`") && text.contains("toon_fs"),
            "{text}"
        );
    }
}
