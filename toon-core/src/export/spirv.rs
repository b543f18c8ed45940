//! SPIR-V 1.0 for Vulkan, one binary per stage.
//!
//! Descriptor set and binding are the WGSL `@group` and `@binding`, given to the writer
//! explicitly rather than through `fake_missing_bindings`, so an unbound resource is an
//! error instead of a silent guess. SPIR-V 1.0 is what every Vulkan 1.0 driver accepts.
//!
//! Each stage is written from its own compacted module (`glsl::stage_module`), so its
//! binary holds only the functions that stage reaches; naga's writer would otherwise
//! write every function that touches no other stage's global.

use naga::back::spv;
use naga::ShaderStage;

use super::{stage_word, CheckedPass, ExportError};

pub(super) fn write(pass: &CheckedPass<'_>, stage: ShaderStage) -> Result<Vec<u8>, ExportError> {
    let target = format!("SPIR-V {} stage", stage_word(stage));
    let (module, info) =
        super::glsl::stage_module(pass, stage).map_err(|e| pass.backend_error(&target, e))?;
    let binding_map = module
        .global_variables
        .iter()
        .filter_map(|(_, var)| var.binding)
        .map(|rb| {
            (
                rb,
                spv::BindingInfo {
                    descriptor_set: rb.group,
                    binding: rb.binding,
                    binding_array_size: None,
                },
            )
        })
        .collect();
    let options = spv::Options {
        lang_version: (1, 0),
        // Spelled out rather than taken from `Default`, which adds `DEBUG` only in debug
        // builds and would make the bytes depend on the build profile. `DEBUG` names
        // every id (readable in RenderDoc and `spirv-dis`); `ADJUST_COORDINATE_SPACE`
        // negates clip-space Y in the vertex stage, from WebGPU's convention (y up) to a
        // raw Vulkan host's (y down, positive viewport). wgpu instead flips with a
        // negative viewport, so a wgpu host reads these files back with the same
        // adjustment undone (see toon-wgpu's `render::shaders`).
        flags: spv::WriterFlags::DEBUG
            | spv::WriterFlags::ADJUST_COORDINATE_SPACE
            | spv::WriterFlags::LABEL_VARYINGS
            | spv::WriterFlags::CLAMP_FRAG_DEPTH,
        fake_missing_bindings: false,
        binding_map,
        ..spv::Options::default()
    };
    let pipeline = spv::PipelineOptions {
        shader_stage: stage,
        entry_point: pass.entry_name(stage).to_owned(),
    };
    let words = spv::write_vec(&module, &info, &options, Some(&pipeline))
        .map_err(|e| pass.backend_error(&target, e))?;
    Ok(words.iter().flat_map(|w| w.to_le_bytes()).collect())
}
