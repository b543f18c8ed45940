//! HLSL shader model 5.1 (Direct3D 12), both stages in one file.
//!
//! Register rule, with `space` = the WGSL `@group`: a uniform block is `register(bN)`, a
//! texture `register(tN)`, where N is its index among the group's resources of the same
//! kind in binding order. naga reaches samplers through a heap, the way wgpu's D3D12
//! back end binds them: `nagaSamplerHeap` at `register(s0, space0)` (comparison
//! samplers: `s0, space1`), and per group a `StructuredBuffer<uint>` of heap indices at
//! `register(t<group>, space255)`; a sampler's register is its position in that buffer
//! (its index among the group's samplers). Shader model 5.1 is the first with register
//! spaces, which the heap needs. The map is complete, so naga's `fake_missing_bindings`
//! is off and never guesses.

use naga::back::hlsl;

use super::resources::Resources;
use super::{header, CheckedPass, ExportError};

/// The space of the per-group sampler index buffers.
pub(crate) const SAMPLER_INDEX_SPACE: u8 = 255;

/// The HLSL file and the entry point names naga wrote (its namer may rename one that
/// collides with an HLSL keyword).
pub(crate) struct HlslOutput {
    pub text: String,
    pub vertex_name: String,
    pub fragment_name: String,
}

fn target(space: u32, register: u32) -> Result<hlsl::BindTarget, String> {
    Ok(hlsl::BindTarget {
        space: u8::try_from(space)
            .map_err(|_| format!("group {space} is past HLSL's register spaces"))?,
        register,
        binding_array_size: None,
        dynamic_storage_buffer_offsets_index: None,
        restrict_indexing: false,
    })
}

pub(super) fn write(
    pass: &CheckedPass<'_>,
    resources: &Resources,
) -> Result<HlslOutput, ExportError> {
    let mut options = hlsl::Options {
        shader_model: hlsl::ShaderModel::V5_1,
        fake_missing_bindings: false,
        ..hlsl::Options::default()
    };
    for resource in &resources.list {
        let bind = target(resource.hlsl_space, resource.hlsl_register)
            .map_err(|e| pass.backend_error("HLSL", e))?;
        options.binding_map.insert(resource.binding, bind);
        let group = resource.binding.group;
        let buffer = hlsl::BindTarget {
            space: SAMPLER_INDEX_SPACE,
            ..target(0, group).map_err(|e| pass.backend_error("HLSL", e))?
        };
        options
            .sampler_buffer_binding_map
            .insert(hlsl::SamplerIndexBufferKey { group }, buffer);
    }

    let fragment =
        hlsl::FragmentEntryPoint::new(pass.module(), pass.entry_name(naga::ShaderStage::Fragment));
    let pipeline = hlsl::PipelineOptions { entry_point: None };
    let mut body = String::new();
    let info = hlsl::Writer::new(&mut body, &options, &pipeline)
        .write(pass.module(), &pass.info, fragment.as_ref())
        .map_err(|e| pass.backend_error("HLSL", e))?;

    let name = |index: usize| {
        info.entry_point_names[index]
            .clone()
            .map_err(|e| pass.backend_error("HLSL", e))
    };
    Ok(HlslOutput {
        text: format!("{}{body}", header(pass.pass, "HLSL shader model 5.1")),
        vertex_name: name(pass.vertex)?,
        fragment_name: name(pass.fragment)?,
    })
}
