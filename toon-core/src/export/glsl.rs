//! GLSL ES 3.00, one file per stage (GLSL has one `main` per shader object).
//!
//! naga's default `WriterFlags::ADJUST_COORDINATE_SPACE` is kept: the vertex stage ends
//! with `gl_Position.yz = vec2(-gl_Position.y, gl_Position.z * 2.0 - gl_Position.w)`.
//! The IR uses WebGPU's clip space (depth 0..1, and a framebuffer whose first row is the
//! top); the flag turns it into GL's (depth -1..1) so a GL host needs no projection
//! change for depth. The Y flip means a GL host that renders to a texture and reads it
//! back gets rows top-first like the other targets; one that draws straight to the
//! default framebuffer sees the image upside down and should flip it when presenting
//! (or render to a texture and blit), and must set `glFrontFace(GL_CW)` for the same
//! culling as the other targets, since flipping Y reverses winding.

use naga::back::glsl;
use naga::{GlobalVariable, Handle, ShaderStage};

use super::interface::stage_io;
use super::{header, stage_word, CheckedPass, ExportError};

/// One stage written as GLSL ES 3.00, with the names naga gave to what the host binds.
pub(crate) struct GlslStage {
    /// The file's text.
    pub text: String,
    /// Uniform block name per uniform global used by this stage (from naga's reflection).
    pub blocks: Vec<(Handle<GlobalVariable>, String)>,
    /// Combined sampler name per texture global used by this stage, with the sampler it
    /// is combined with (from naga's reflection).
    pub textures: Vec<(
        Handle<GlobalVariable>,
        Option<Handle<GlobalVariable>>,
        String,
    )>,
    /// The declared `in` variables, by location.
    pub inputs: Vec<(u32, String)>,
    /// The declared `out` variables, by location.
    pub outputs: Vec<(u32, String)>,
}

pub(super) fn write(pass: &CheckedPass<'_>, stage: ShaderStage) -> Result<GlslStage, ExportError> {
    let target = format!("GLSL ES 3.00 {} stage", stage_word(stage));
    let options = glsl::Options {
        version: glsl::Version::Embedded {
            version: 300,
            is_webgl: false,
        },
        writer_flags: glsl::WriterFlags::ADJUST_COORDINATE_SPACE,
        binding_map: Default::default(),
        zero_initialize_workgroup_memory: true,
    };
    let pipeline = glsl::PipelineOptions {
        shader_stage: stage,
        entry_point: pass.entry_name(stage).to_owned(),
        multiview: None,
    };
    let mut body = String::new();
    let reflection = glsl::Writer::new(
        &mut body,
        pass.module(),
        &pass.info,
        &options,
        &pipeline,
        naga::proc::BoundsCheckPolicies::default(),
    )
    .and_then(|mut writer| writer.write())
    .map_err(|e| pass.backend_error(&target, e))?;

    // `#version` must stay the first line, so the header goes right after it.
    let (version_line, rest) = body.split_once('\n').unwrap_or((body.as_str(), ""));
    let text = format!("{version_line}\n{}{rest}", header(pass.pass, &target));

    let mut blocks: Vec<_> = reflection.uniforms.into_iter().collect();
    blocks.sort();
    let mut textures: Vec<_> = reflection
        .texture_mapping
        .into_iter()
        .map(|(name, mapping)| (mapping.texture, mapping.sampler, name))
        .collect();
    textures.sort();

    let ep = &pass.module().entry_points[pass.entry_index(stage)];
    let declared = Declarations::parse(&text);
    let interface_error = |message: String| ExportError::Interface {
        pass: pass.name().to_owned(),
        message: format!("{target}: {message}"),
    };
    let inputs = match_locations(&stage_io(pass.module(), ep, false), &declared.inputs)
        .map_err(|m| interface_error(format!("inputs: {m}")))?;
    let outputs = match_locations(&stage_io(pass.module(), ep, true), &declared.outputs)
        .map_err(|m| interface_error(format!("outputs: {m}")))?;

    Ok(GlslStage {
        text,
        blocks,
        textures,
        inputs,
        outputs,
    })
}

/// The global `in` and `out` variables of a GLSL file, in declaration order.
///
/// naga's reflection lists attribute and varying names only for GLSL versions without
/// `layout(location)`; GLSL ES 3.00 has locations for vertex inputs and fragment
/// outputs and links varyings by name, so the names are read from the text naga wrote.
struct Declarations {
    inputs: Vec<String>,
    outputs: Vec<String>,
}

impl Declarations {
    fn parse(text: &str) -> Self {
        let mut inputs = Vec::new();
        let mut outputs = Vec::new();
        // Global declarations start in column 0; function bodies and struct members
        // are indented.
        for line in text.lines() {
            let Some(decl) = line.strip_suffix(';') else {
                continue;
            };
            if decl.starts_with(char::is_whitespace) {
                continue;
            }
            let decl = match decl.strip_prefix("layout(") {
                Some(rest) => match rest.split_once(") ") {
                    Some((_, rest)) => rest,
                    None => continue,
                },
                None => decl,
            };
            let words: Vec<&str> = decl.split_whitespace().collect();
            // [qualifiers..] in|out type name
            if words.len() < 3 {
                continue;
            }
            let name = words[words.len() - 1];
            match words[words.len() - 3] {
                "in" => inputs.push(name.to_owned()),
                "out" => outputs.push(name.to_owned()),
                _ => {}
            }
        }
        Declarations { inputs, outputs }
    }
}

/// Pairs the IR's location-bound inputs or outputs with the declarations naga wrote for
/// them; naga declares them in the IR's order (arguments, then struct members).
fn match_locations(
    io: &[super::interface::IoSlot],
    declared: &[String],
) -> Result<Vec<(u32, String)>, String> {
    if io.len() != declared.len() {
        return Err(format!(
            "the IR has {} location-bound variables but the GLSL declares {} ({})",
            io.len(),
            declared.len(),
            declared.join(", ")
        ));
    }
    Ok(io
        .iter()
        .zip(declared)
        .map(|(slot, name)| (slot.location, name.clone()))
        .collect())
}
