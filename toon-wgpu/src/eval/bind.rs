//! The evaluation's GPU resources: the packed argument and result buffers, the
//! textures and samplers bound to handle parameters (or an entry point's uniform
//! blocks, textures and samplers), one bind group holding them, and reading a buffer
//! back.

use toon_core::dsl::{AddressMode, ColorSpace, Filter, Sampler, Texture2d};
use wgpu::util::DeviceExt;

use super::entry::{FIRST_HANDLE_BINDING, INPUT_BINDING, OUTPUT_BINDING};
use crate::gpu::error::{error_chain, GpuError};
use crate::gpu::offscreen::Mapping;
use crate::gpu::resources::{Binding, Resource};
use crate::gpu::Gpu;

/// A texture or sampler for a handle parameter, or a uniform block's bytes for an
/// entry point's `#[uniform]` binding, as the caller gave it.
#[derive(Clone, Debug)]
pub(crate) enum HandleArg<'a> {
    Texture(&'a Texture2d),
    Sampler(Sampler),
    Uniform(Vec<u8>),
}

/// The handle arguments created on the device, in binding order.
pub(crate) struct Handles {
    resources: Vec<Resource>,
    kinds: Vec<wgpu::BindingType>,
}

impl Handles {
    /// Uploads each texture (`Rgba8UnormSrgb` for sRGB textures, `Rgba8Unorm`
    /// otherwise, the bytes [`Texture2d::to_rgba8`] gives, as the renderer uploads
    /// maps) and creates each sampler with the same filter for magnification and
    /// minification and the sampler's own address mode per axis.
    pub(crate) fn create(gpu: &Gpu, args: &[HandleArg<'_>]) -> Handles {
        let device = gpu.device();
        let mut resources = Vec::new();
        let mut kinds = Vec::new();
        for arg in args {
            match arg {
                HandleArg::Uniform(bytes) => {
                    let data = Binding::Uniform(bytes.clone());
                    resources.push(Resource::create(device, gpu.queue(), &data));
                    kinds.push(wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    });
                }
                HandleArg::Texture(texture) => {
                    let data = Binding::Texture {
                        width: texture.width(),
                        height: texture.height(),
                        rgba8: texture.to_rgba8().into_raw(),
                        srgb: texture.color_space() == ColorSpace::Srgb,
                    };
                    resources.push(Resource::create(device, gpu.queue(), &data));
                    kinds.push(wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    });
                }
                HandleArg::Sampler(sampler) => {
                    resources.push(Resource::Sampler(create_sampler(device, sampler)));
                    kinds.push(wgpu::BindingType::Sampler(
                        wgpu::SamplerBindingType::Filtering,
                    ));
                }
            }
        }
        Handles { resources, kinds }
    }
}

fn create_sampler(device: &wgpu::Device, sampler: &Sampler) -> wgpu::Sampler {
    let (filter, mipmap_filter) = match sampler.filter {
        Filter::Nearest => (wgpu::FilterMode::Nearest, wgpu::MipmapFilterMode::Nearest),
        Filter::Linear => (wgpu::FilterMode::Linear, wgpu::MipmapFilterMode::Linear),
    };
    let address = |mode| match mode {
        AddressMode::Repeat => wgpu::AddressMode::Repeat,
        AddressMode::ClampToEdge => wgpu::AddressMode::ClampToEdge,
    };
    device.create_sampler(&wgpu::SamplerDescriptor {
        label: Some("toon eval sampler"),
        address_mode_u: address(sampler.address_u),
        address_mode_v: address(sampler.address_v),
        address_mode_w: wgpu::AddressMode::ClampToEdge,
        mag_filter: filter,
        min_filter: filter,
        mipmap_filter,
        ..Default::default()
    })
}

/// How the compute pass takes its arguments: a read-only storage buffer of words.
pub(crate) const STORAGE_INPUT: wgpu::BindingType = wgpu::BindingType::Buffer {
    ty: wgpu::BufferBindingType::Storage { read_only: true },
    has_dynamic_offset: false,
    min_binding_size: None,
};

/// How the fragment pass takes its arguments: an `R32Uint` texture.
pub(crate) const TEXTURE_INPUT: wgpu::BindingType = wgpu::BindingType::Texture {
    sample_type: wgpu::TextureSampleType::Uint,
    view_dimension: wgpu::TextureViewDimension::D2,
    multisampled: false,
};

/// The layout of group 0: the arguments (`input`), the result buffer, then the
/// handles.
pub(crate) fn layout(
    device: &wgpu::Device,
    visibility: wgpu::ShaderStages,
    input: wgpu::BindingType,
    handles: &Handles,
) -> wgpu::BindGroupLayout {
    let entry = |binding, ty| wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty,
        count: None,
    };
    let output = wgpu::BindingType::Buffer {
        ty: wgpu::BufferBindingType::Storage { read_only: false },
        has_dynamic_offset: false,
        min_binding_size: None,
    };
    let mut entries = vec![entry(INPUT_BINDING, input), entry(OUTPUT_BINDING, output)];
    for (i, ty) in handles.kinds.iter().enumerate() {
        entries.push(entry(FIRST_HANDLE_BINDING + i as u32, *ty));
    }
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("toon eval layout"),
        entries: &entries,
    })
}

/// The bind group for one batch.
pub(crate) fn bind_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    input: wgpu::BindingResource<'_>,
    output: &wgpu::Buffer,
    handles: &Handles,
) -> wgpu::BindGroup {
    let mut entries = vec![
        wgpu::BindGroupEntry {
            binding: INPUT_BINDING,
            resource: input,
        },
        wgpu::BindGroupEntry {
            binding: OUTPUT_BINDING,
            resource: output.as_entire_binding(),
        },
    ];
    for (i, resource) in handles.resources.iter().enumerate() {
        entries.push(wgpu::BindGroupEntry {
            binding: FIRST_HANDLE_BINDING + i as u32,
            resource: resource.as_binding(),
        });
    }
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("toon eval bindings"),
        layout,
        entries: &entries,
    })
}

/// A read-only storage buffer holding `words`.
pub(crate) fn input_buffer(device: &wgpu::Device, words: &[u32]) -> wgpu::Buffer {
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("toon eval arguments"),
        contents: bytemuck::cast_slice(words),
        usage: wgpu::BufferUsages::STORAGE,
    })
}

/// A storage buffer of `bytes` for the results, copied out after the pass.
pub(crate) fn output_buffer(device: &wgpu::Device, bytes: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("toon eval results"),
        size: bytes,
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    })
}

/// A buffer of `bytes` that can be mapped for reading once a copy has filled it.
pub(crate) fn readback_buffer(device: &wgpu::Device, bytes: u64) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("toon eval readback"),
        size: bytes,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    })
}

/// Waits for `submission`, maps `readback` and returns its contents as words.
pub(crate) fn read_words(
    device: &wgpu::Device,
    readback: &wgpu::Buffer,
    mapping: Mapping,
    submission: wgpu::SubmissionIndex,
) -> Result<Vec<u32>, GpuError> {
    mapping.wait(device, submission)?;
    let words = {
        let mapped = readback
            .slice(..)
            .get_mapped_range()
            .map_err(|e| GpuError::Readback(error_chain(&e)))?;
        mapped
            .chunks_exact(4)
            .map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]]))
            .collect()
    };
    readback.unmap();
    Ok(words)
}
