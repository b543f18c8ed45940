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
//!
//! naga's HLSL namer keeps names off its reserved list, which lacks Direct3D 9's
//! sampler types; those names are written from a copy of the module renamed ([`EXTRA_RESERVED`]).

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

    let renamed = without_extra_reserved(pass.module());
    let (module, info) = match &renamed {
        Some(module) => {
            let info =
                crate::ir::validate(module, naga::valid::Capabilities::default()).map_err(|e| {
                    pass.backend_error("HLSL", crate::ir::describe_validation_error(&e))
                })?;
            (module, std::borrow::Cow::Owned(info))
        }
        None => (pass.module(), std::borrow::Cow::Borrowed(&pass.info)),
    };
    let fragment =
        hlsl::FragmentEntryPoint::new(module, pass.entry_name(naga::ShaderStage::Fragment));
    let pipeline = hlsl::PipelineOptions { entry_point: None };
    let mut body = String::new();
    let info = hlsl::Writer::new(&mut body, &options, &pipeline)
        .write(module, &info, fragment.as_ref())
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

/// Words HLSL reserves that naga 30's HLSL list (`back/hlsl/keywords.rs`) lacks: the
/// Direct3D 9 sampler types, which Microsoft's HLSL keyword list names and glslang's
/// HLSL front end refuses as names (found by compiling each word of the other
/// targets' lists as a struct member and a local; `tests/tests/reserved_names.rs`).
const EXTRA_RESERVED: &[&str] = &["sampler1D", "sampler2D", "sampler3D", "samplerCUBE"];

/// A copy of `module` with `gen_` before every name in [`EXTRA_RESERVED`], as naga's
/// namer does for its reserved prefixes (a `_` after it, as for its reserved words,
/// would not do: the namer drops a trailing `_` before it makes names unique), or
/// `None` where no name needs it.
fn without_extra_reserved(module: &naga::Module) -> Option<naga::Module> {
    fn fix(name: &mut String) -> bool {
        let hit = EXTRA_RESERVED.contains(&name.as_str());
        if hit {
            name.insert_str(0, "gen_");
        }
        hit
    }
    fn fix_opt(name: &mut Option<String>) -> bool {
        name.as_mut().is_some_and(fix)
    }
    fn fix_function(function: &mut naga::Function) -> bool {
        let mut changed = fix_opt(&mut function.name);
        for a in &mut function.arguments {
            changed |= fix_opt(&mut a.name);
        }
        for (_, l) in function.local_variables.iter_mut() {
            changed |= fix_opt(&mut l.name);
        }
        for name in function.named_expressions.values_mut() {
            changed |= fix(name);
        }
        changed
    }
    let mut module = module.clone();
    let mut changed = false;
    let handles: Vec<_> = module.types.iter().map(|(h, _)| h).collect();
    for handle in handles {
        let mut ty = module.types[handle].clone();
        let mut hit = fix_opt(&mut ty.name);
        if let naga::TypeInner::Struct {
            ref mut members, ..
        } = ty.inner
        {
            for member in members {
                hit |= fix_opt(&mut member.name);
            }
        }
        if hit {
            // In place, so that every handle stays.
            module.types.replace(handle, ty);
            changed = true;
        }
    }
    for (_, f) in module.functions.iter_mut() {
        changed |= fix_function(f);
    }
    for ep in &mut module.entry_points {
        changed |= fix_function(&mut ep.function);
    }
    for (_, g) in module.global_variables.iter_mut() {
        changed |= fix_opt(&mut g.name);
    }
    for (_, c) in module.constants.iter_mut() {
        changed |= fix_opt(&mut c.name);
    }
    changed.then_some(module)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn direct3d_9_sampler_types_are_renamed() {
        let module = naga::front::wgsl::parse_str(
            "struct S { sampler2D: f32 }\n@group(0) @binding(0) var<uniform> samplerCUBE: S;\n\
             @fragment fn fs() -> @location(0) vec4<f32> { let sampler1D = samplerCUBE.sampler2D; \
             return vec4<f32>(sampler1D); }",
        )
        .unwrap();
        let renamed = without_extra_reserved(&module).expect("names to change");
        let text = format!("{:?}", renamed);
        for word in EXTRA_RESERVED.iter().filter(|w| **w != "sampler3D") {
            assert!(text.contains(&format!("\"gen_{word}\"")), "{word}: {text}");
        }
    }
}
