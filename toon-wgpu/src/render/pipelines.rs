//! The bind group layout of the program's interface, its two samplers, and the outline
//! and toon pipelines built on it.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::num::NonZeroU64;

use toon_core::ir::{ShaderType, UniformBlock};
use toon_core::naga;
use toon_core::program::interface::{bindings, Material, SceneUniforms};

use crate::gpu::error::error_chain;
use crate::gpu::offscreen::{create_pipeline, entry_point, ErrorScope};
use crate::gpu::resources::match_bindings;
use crate::gpu::{Binding, DepthTest, DrawDesc, Gpu, GpuError, VertexBuffer};

use super::{COLOR_FORMAT, OUTLINE_FRAGMENT_ENTRY, OUTLINE_VERTEX_ENTRY, TOON_VERTEX_ENTRY};

/// Bytes of one `ToonVertex` in the vertex buffer: position, normal, uv, tangent, all
/// `f32`, tightly packed.
pub(super) const VERTEX_STRIDE: u64 = (3 + 3 + 2 + 3) * 4;

const VERTEX_ATTRIBUTES: [wgpu::VertexAttribute; 4] = wgpu::vertex_attr_array![
    0 => Float32x3,
    1 => Float32x3,
    2 => Float32x2,
    3 => Float32x3,
];

/// Everything that does not depend on the scene.
pub(super) struct Pipelines {
    pub(super) layout: wgpu::BindGroupLayout,
    pub(super) outline: wgpu::RenderPipeline,
    pub(super) toon: wgpu::RenderPipeline,
    /// Linear filtering, repeat (binding 6).
    pub(super) linear_sampler: wgpu::Sampler,
    /// Nearest filtering, clamp to edge (binding 7).
    pub(super) ramp_sampler: wgpu::Sampler,
    pub(super) toon_fragment_entry: String,
}

impl Pipelines {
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
        let layout = bind_group_layout(device);
        let shader = |label, module: naga::Module| {
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some(label),
                source: wgpu::ShaderSource::Naga(Cow::Owned(module)),
            })
        };
        let outline_shader = shader("toon outline pass", outline.clone());
        let toon_shader = shader("toon toon pass", toon.clone());
        let toon_vertex_shader = toon_vertex.map(|module| shader("toon toon pass vertex", module));

        let vertex_buffer = || VertexBuffer {
            layout: wgpu::VertexBufferLayout {
                array_stride: VERTEX_STRIDE,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &VERTEX_ATTRIBUTES,
            },
            data: &[],
        };
        let outline_desc = DrawDesc {
            vertex_buffers: vec![vertex_buffer()],
            cull_mode: Some(wgpu::Face::Front),
            depth: Some(DepthTest {
                write: false,
                ..DepthTest::default()
            }),
            ..DrawDesc::new(&outline, OUTLINE_VERTEX_ENTRY, OUTLINE_FRAGMENT_ENTRY, 1, 1)
        };
        let toon_desc = DrawDesc {
            vertex_buffers: vec![vertex_buffer()],
            cull_mode: Some(wgpu::Face::Back),
            depth: Some(DepthTest::default()),
            ..DrawDesc::new(&toon, TOON_VERTEX_ENTRY, fs_entry, 1, 1)
        };
        debug_assert_eq!(outline_desc.format, COLOR_FORMAT);
        debug_assert_eq!(outline_desc.front_face, wgpu::FrontFace::Ccw);
        let layouts = [layout.clone()];
        let outline_pipeline = create_pipeline(
            device,
            &outline_desc,
            &outline_shader,
            &outline_shader,
            &layouts,
        );
        let toon_pipeline = create_pipeline(
            device,
            &toon_desc,
            toon_vertex_shader.as_ref().unwrap_or(&toon_shader),
            &toon_shader,
            &layouts,
        );
        let linear_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("toon linear repeat"),
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::Repeat,
            address_mode_w: wgpu::AddressMode::Repeat,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Nearest,
            ..Default::default()
        });
        let ramp_sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("toon nearest clamp"),
            address_mode_u: wgpu::AddressMode::ClampToEdge,
            address_mode_v: wgpu::AddressMode::ClampToEdge,
            address_mode_w: wgpu::AddressMode::ClampToEdge,
            mag_filter: wgpu::FilterMode::Nearest,
            min_filter: wgpu::FilterMode::Nearest,
            mipmap_filter: wgpu::MipmapFilterMode::Nearest,
            ..Default::default()
        });
        scope.pop("pipelines")?;
        Ok(Pipelines {
            layout,
            outline: outline_pipeline,
            toon: toon_pipeline,
            linear_sampler,
            ramp_sampler,
            toon_fragment_entry: fs_entry.to_string(),
        })
    }
}

/// Validates `module`, finds `entries` in it and checks their resources against the
/// program's bindings, so a module that does not fit the interface is reported by
/// name rather than as a wgpu pipeline error.
fn check_module(
    module: &naga::Module,
    entries: &[(naga::ShaderStage, &str)],
) -> Result<(), GpuError> {
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(module)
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
    u64::from(T::LAYOUT.size).div_ceil(16).max(1) * 16
}

/// The one bind group layout of both passes: group 0 of the program's interface,
/// every binding visible to both stages.
fn bind_group_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    let uniform = |binding, size: u64| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: NonZeroU64::new(size),
        },
        count: None,
    };
    let texture = |binding| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable: true },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    };
    let sampler = |binding| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
        count: None,
    };
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("toon program interface"),
        entries: &[
            uniform(bindings::SCENE, uniform_size::<SceneUniforms>()),
            uniform(bindings::MATERIAL, uniform_size::<Material>()),
            texture(bindings::DIFFUSE_MAP),
            texture(bindings::LIGHT_RAMP),
            texture(bindings::EMISSION_MAP),
            texture(bindings::OUTLINE_THICKNESS_MAP),
            sampler(bindings::LINEAR_SAMPLER),
            sampler(bindings::RAMP_SAMPLER),
        ],
    })
}

#[cfg(test)]
mod tests {
    use super::super::TOON_FRAGMENT_ENTRY;
    use super::*;

    #[test]
    fn the_vertex_layout_matches_toon_vertex() {
        // position (12) normal (12) uv (8) tangent (12)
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
