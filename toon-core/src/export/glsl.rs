//! GLSL ES 3.00, one file per stage (GLSL has one `main` per shader object).
//!
//! By default the vertex stage ends with naga's `ADJUST_COORDINATE_SPACE` line,
//! `gl_Position.yz = vec2(-gl_Position.y, gl_Position.z * 2.0 - gl_Position.w)`. The IR
//! uses WebGPU's clip space (depth 0..1, and a framebuffer whose first row is the top);
//! the line turns it into GL's (depth -1..1) so a GL host needs no projection change for
//! depth. The Y flip means a GL host that renders to a texture and reads it back gets
//! rows top-first like the other targets, and must set `glFrontFace(GL_CW)` for the same
//! culling, since flipping Y reverses winding. A host that draws straight to the screen
//! (the default framebuffer, a WebGL canvas) asks for [`GlslOptions::y_flip`] `false`:
//! the depth remap stays, the picture is upright and front faces are GL's default
//! counter-clockwise. That file is written from a copy of the IR changed for GL's window
//! conventions (`gl_space`: the depth remap in the vertex stage, every y derivative
//! negated in the fragment stage), without `ADJUST_COORDINATE_SPACE`.
//!
//! The one change made on the text is the `mediump` default precision, since naga's GLSL
//! writer always declares `highp`.
//!
//! [`GlslOptions`] also chooses the fragment stage's default precision and the WebGL 2
//! flavour; `docs/interface.md` says what each choice guarantees.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use std::str::FromStr;

use naga::back::glsl;
use naga::{GlobalVariable, Handle, ShaderStage};

use super::glsl_names::{self, Renames, Slot};
use super::io::{stage_io, IoSlot};
use super::{header, stage_word, CheckedPass, ExportError};

/// How the GLSL ES files are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GlslOptions {
    /// The fragment stage's default float precision.
    pub precision: Precision,
    /// Plain OpenGL ES 3.0, or WebGL 2 with its extra rules checked.
    pub flavor: GlslFlavor,
    /// Whether the vertex stage flips Y (see the module docs).
    pub y_flip: bool,
}

impl Default for GlslOptions {
    /// `highp`, OpenGL ES, Y flipped: what wgpu's GL back end and render-to-texture
    /// hosts expect.
    fn default() -> Self {
        GlslOptions {
            precision: Precision::Highp,
            flavor: GlslFlavor::Gles,
            y_flip: true,
        }
    }
}

/// The default float precision of the fragment stage. The vertex stage is always
/// `highp` (positions need it), and so are the declarations both stages share (structs,
/// uniform blocks, varyings), because GLSL ES requires a uniform's precision to match
/// across the stages that declare it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Precision {
    /// `precision highp float;` everywhere.
    #[default]
    Highp,
    /// The fragment stage's functions and `main` default to `mediump`, except the
    /// functions the pass lists in [`PassModule::highp_functions`](super::PassModule::highp_functions)
    /// (toon: the screen-space halftone phase), which are bracketed by
    /// `precision highp float;`.
    Mediump,
}

/// Which GLSL ES 3.00 dialect.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GlslFlavor {
    /// OpenGL ES 3.0.
    #[default]
    Gles,
    /// WebGL 2: the same language, with WebGL's additional rules (no `webgl_`-prefixed
    /// identifiers, identifiers of at most 1024 characters, no extensions) checked on
    /// the written text, and naga told it targets WebGL.
    Webgl2,
}

macro_rules! option_names {
    ($ty:ident, $what:literal, $($variant:ident => $name:literal),+) => {
        impl $ty {
            /// The name used on the command line and in `interface.json`.
            pub const fn name(self) -> &'static str {
                match self { $($ty::$variant => $name),+ }
            }
        }

        impl fmt::Display for $ty {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.name())
            }
        }

        impl FromStr for $ty {
            type Err = String;

            fn from_str(s: &str) -> Result<Self, String> {
                match s {
                    $($name => Ok($ty::$variant),)+
                    _ => Err(format!(
                        concat!("unknown ", $what, " `{}`; use one of: {}"),
                        s,
                        [$($name),+].join(", ")
                    )),
                }
            }
        }
    };
}

option_names!(Precision, "GLSL precision", Highp => "highp", Mediump => "mediump");
option_names!(GlslFlavor, "GLSL flavour", Gles => "gles", Webgl2 => "webgl2");

/// One stage written as GLSL ES 3.00, with the names of what the host binds.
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

/// Both stages of a pass as GLSL ES 3.00, with the names of what the host binds.
///
/// Each stage is written from its own module ([`stage_module`]), so its file holds
/// only what that stage reaches. The host-visible names (`glsl_names`) are chosen once
/// for the pass, from both stages' files, so that the stages link.
pub(super) fn write_pass(
    pass: &CheckedPass<'_>,
    glsl_options: &GlslOptions,
) -> Result<(GlslStage, GlslStage), ExportError> {
    let vertex = write_naga(pass, ShaderStage::Vertex, glsl_options)?;
    let fragment = write_naga(pass, ShaderStage::Fragment, glsl_options)?;
    let vertex_wanted = wanted_names(pass, &vertex).map_err(|m| vertex.error(pass, m))?;
    let fragment_wanted = wanted_names(pass, &fragment).map_err(|m| fragment.error(pass, m))?;
    let mut wanted = BTreeMap::new();
    let mut replaced = BTreeSet::new();
    for want in vertex_wanted.iter().chain(&fragment_wanted) {
        wanted.entry(want.slot).or_insert_with(|| want.name.clone());
        replaced.insert(want.old.as_str());
    }
    let table = glsl_names::NameTable::new(&wanted, &[&vertex.text, &fragment.text], &replaced);
    let vertex_renames = renames(&vertex_wanted, &table);
    let fragment_renames = renames(&fragment_wanted, &table);
    Ok((
        finish(pass, vertex, &vertex_renames, glsl_options)?,
        finish(pass, fragment, &fragment_renames, glsl_options)?,
    ))
}

/// One stage as naga wrote it, before the names are changed.
struct NagaStage {
    stage: ShaderStage,
    /// What the header and errors call the file.
    target: String,
    /// The module the file was written from ([`stage_module`], in GL's conventions
    /// without the Y flip).
    module: naga::Module,
    text: String,
    reflection: glsl::ReflectionInfo,
}

impl NagaStage {
    fn error(&self, pass: &CheckedPass<'_>, message: String) -> ExportError {
        pass.backend_error(&self.target, message)
    }

    /// The entry point, the only one of [`NagaStage::module`].
    fn entry_point(&self) -> &naga::EntryPoint {
        &self.module.entry_points[0]
    }
}

/// A copy of the pass's module with only `stage`'s entry point, compacted (naga's
/// `compact`), so that what the stage does not reach (functions, globals, types,
/// constants) is not written: naga's GLSL and SPIR-V writers otherwise write every
/// function that touches no other stage's global. Handles differ from the pass's
/// module; globals are matched back by their binding. Validated, with the module's
/// info.
pub(super) fn stage_module(
    pass: &CheckedPass<'_>,
    stage: ShaderStage,
) -> Result<(naga::Module, naga::valid::ModuleInfo), String> {
    let mut module = pass.module().clone();
    let entry = module.entry_points.swap_remove(pass.entry_index(stage));
    module.entry_points = vec![entry];
    naga::compact::compact(&mut module, naga::compact::KeepUnused::No);
    let info = validate_copy(&module, "compacting the module for one stage")?;
    Ok((module, info))
}

fn validate_copy(module: &naga::Module, step: &str) -> Result<naga::valid::ModuleInfo, String> {
    crate::ir::validate(module, naga::valid::Capabilities::default()).map_err(|e| {
        format!(
            "{step} gave a module that does not validate: {}",
            crate::ir::describe_validation_error(&e)
        )
    })
}

/// The handle in the pass's module of the global at `handle` in a stage's module.
fn pass_global(
    pass: &CheckedPass<'_>,
    stage_module: &naga::Module,
    handle: Handle<GlobalVariable>,
) -> Result<Handle<GlobalVariable>, String> {
    let binding = stage_module.global_variables[handle].binding;
    pass.module()
        .global_variables
        .iter()
        .find(|(_, g)| binding.is_some() && g.binding == binding)
        .map(|(h, _)| h)
        .ok_or_else(|| {
            format!(
                "the stage's global `{}` has no binding shared with the pass's module",
                stage_module.global_variables[handle]
                    .name
                    .as_deref()
                    .unwrap_or("(unnamed)")
            )
        })
}

fn write_naga(
    pass: &CheckedPass<'_>,
    stage: ShaderStage,
    glsl_options: &GlslOptions,
) -> Result<NagaStage, ExportError> {
    let target = target_name(stage, glsl_options);
    let error = |m: String| pass.backend_error(&target, m);
    let (mut module, mut info) = stage_module(pass, stage).map_err(error)?;
    // Without the Y flip the file is written from the module in GL's window
    // conventions, and naga adjusts nothing.
    if !glsl_options.y_flip {
        gl_conventions(&mut module, stage).map_err(error)?;
        info = validate_copy(&module, "toon's GL-convention rewrite").map_err(error)?;
    }
    let writer_flags = match glsl_options.y_flip {
        true => glsl::WriterFlags::ADJUST_COORDINATE_SPACE,
        false => glsl::WriterFlags::empty(),
    };
    let options = glsl::Options {
        version: glsl::Version::Embedded {
            version: 300,
            is_webgl: glsl_options.flavor == GlslFlavor::Webgl2,
        },
        writer_flags,
        binding_map: Default::default(),
        zero_initialize_workgroup_memory: true,
    };
    let pipeline = glsl::PipelineOptions {
        shader_stage: stage,
        entry_point: pass.entry_name(stage).to_owned(),
        multiview: None,
    };
    let mut text = String::new();
    let reflection = glsl::Writer::new(
        &mut text,
        &module,
        &info,
        &options,
        &pipeline,
        naga::proc::BoundsCheckPolicies::default(),
    )
    .and_then(|mut writer| writer.write())
    .map_err(|e| pass.backend_error(&target, e))?;
    Ok(NagaStage {
        stage,
        target,
        module,
        text,
        reflection,
    })
}

/// The readable names applied to one stage's file, the rest as naga wrote it.
fn finish(
    pass: &CheckedPass<'_>,
    naga_stage: NagaStage,
    renames: &Renames,
    glsl_options: &GlslOptions,
) -> Result<GlslStage, ExportError> {
    let stage = naga_stage.stage;
    let body_error = |message: String| naga_stage.error(pass, message);
    let mut body = glsl_names::rename(&naga_stage.text, renames).map_err(body_error)?;
    let renamed = |name: String| {
        renames
            .iter()
            .find(|(old, _, _)| *old == name)
            .map_or(name, |(_, new, _)| new.clone())
    };
    if stage == ShaderStage::Fragment && glsl_options.precision == Precision::Mediump {
        let highp = written_highp_functions(pass, &naga_stage.module).map_err(body_error)?;
        body = mediump_fragment(&body, &highp).map_err(body_error)?;
    }
    if glsl_options.flavor == GlslFlavor::Webgl2 {
        check_webgl2(&body).map_err(body_error)?;
    }

    // `#version` must stay the first line, so the header goes right after it.
    let (version_line, rest) = body.split_once('\n').unwrap_or((body.as_str(), ""));
    let text = format!(
        "{version_line}\n{}{rest}",
        header(pass.pass, &naga_stage.target)
    );

    let module = &naga_stage.module;
    let global = |handle| pass_global(pass, module, handle).map_err(body_error);
    let mut blocks = Vec::new();
    for (handle, name) in &naga_stage.reflection.uniforms {
        blocks.push((global(*handle)?, renamed(name.clone())));
    }
    blocks.sort();
    let mut textures = Vec::new();
    for (name, mapping) in &naga_stage.reflection.texture_mapping {
        let sampler = match mapping.sampler {
            Some(sampler) => Some(global(sampler)?),
            None => None,
        };
        textures.push((global(mapping.texture)?, sampler, renamed(name.clone())));
    }
    textures.sort();

    let ep = naga_stage.entry_point();
    let declared = Declarations::parse(&text);
    let interface_error = |message: String| ExportError::Interface {
        pass: pass.name().to_owned(),
        message: format!("{}: {message}", naga_stage.target),
    };
    let inputs = match_locations(&stage_io(module, ep, false), &declared.inputs)
        .map_err(|m| interface_error(format!("inputs: {m}")))?;
    let outputs = match_locations(&stage_io(module, ep, true), &declared.outputs)
        .map_err(|m| interface_error(format!("outputs: {m}")))?;

    Ok(GlslStage {
        text,
        blocks,
        textures,
        inputs,
        outputs,
    })
}

/// The names naga's GLSL writer gives the fragment stage's copies of the pass's
/// `highp_functions` (naga's namer, run on the module the file is written from with
/// the writer's keywords and prefixes: a function built again for its arguments'
/// facts, `ir::facts`, keeps its Rust name in the IR and is written `name_1`, a
/// reserved or non-ASCII name as naga makes it safe). A listed name that no function of
/// the pass has is an error (a misspelt list); one the fragment stage does not reach
/// has nothing to keep `highp`.
fn written_highp_functions(
    pass: &CheckedPass<'_>,
    module: &naga::Module,
) -> Result<Vec<String>, String> {
    let listed = &pass.pass.highp_functions;
    let missing: Vec<String> = listed
        .iter()
        .filter(|h| {
            !pass
                .module()
                .functions
                .iter()
                .any(|(_, f)| f.name.as_deref() == Some(h.as_str()))
        })
        .map(|m| format!("`{m}`"))
        .collect();
    if !missing.is_empty() {
        return Err(format!(
            "the functions to keep highp are not functions of the pass: {}; list their \
             Rust names, or leave them out of `highp_functions`",
            missing.join(", ")
        ));
    }
    let mut names = naga::FastHashMap::default();
    naga::proc::Namer::default().reset(
        module,
        glsl_names::naga_keyword_set(),
        naga::proc::KeywordSet::empty(),
        naga::proc::CaseInsensitiveKeywordSet::empty(),
        glsl_names::NAGA_GLSL_PREFIXES,
        &mut names,
    );
    Ok(module
        .functions
        .iter()
        .filter(|(_, f)| f.name.as_ref().is_some_and(|n| listed.contains(n)))
        .map(|(h, _)| names[&naga::proc::NameKey::Function(h)].clone())
        .collect())
}

/// A host-visible name naga wrote in one stage's file (`old`), the slot it is for, and
/// the name the Rust source gives it (before `glsl_names` makes it safe).
struct Wanted {
    slot: Slot,
    old: String,
    name: String,
    what: String,
}

/// One stage's renames, with the pass's names.
fn renames(wanted: &[Wanted], table: &glsl_names::NameTable) -> Renames {
    wanted
        .iter()
        .filter_map(|w| {
            let new = table.get(w.slot)?;
            Some((w.old.clone(), new.to_owned(), w.what.clone()))
        })
        .collect()
}

/// Everything naga named after its slot in one stage's file (see `glsl_names`), with
/// the name the Rust source gives it: attributes, varyings, fragment outputs, uniform
/// blocks and their instances, and combined samplers. The error says what could not
/// be matched.
fn wanted_names(pass: &CheckedPass<'_>, naga_stage: &NagaStage) -> Result<Vec<Wanted>, String> {
    let stage = naga_stage.stage;
    let module = &naga_stage.module;
    let pass_module = pass.module();
    let ep = naga_stage.entry_point();
    let vertex_outputs = stage_io(pass_module, &pass_module.entry_points[pass.vertex], true);
    let io_name = |slot: &IoSlot| slot.name.clone();
    let declared = Declarations::parse(&naga_stage.text);
    let mut wanted = Vec::new();
    let mut want = |slot, old: String, name: String, what: String| {
        wanted.push(Wanted {
            slot,
            old,
            name,
            what,
        })
    };
    let inputs = stage_io(module, ep, false);
    for (location, old) in match_locations(&inputs, &declared.inputs)? {
        let slot = inputs.iter().find(|s| s.location == location);
        match stage {
            ShaderStage::Vertex => {
                if let Some(name) = slot.and_then(io_name) {
                    let what = format!("the vertex input `{name}`");
                    want(Slot::Attribute(location), old, name, what);
                }
            }
            _ => {
                let vertex_output = vertex_outputs.iter().find(|s| s.location == location);
                if let Some(name) = vertex_output.and_then(io_name) {
                    let what = format!("the varying `{name}`");
                    want(Slot::Varying(location), old, format!("v_{name}"), what);
                }
            }
        }
    }
    let outputs = stage_io(module, ep, true);
    for (location, old) in match_locations(&outputs, &declared.outputs)? {
        let slot = outputs.iter().find(|s| s.location == location);
        match (stage, slot.and_then(io_name)) {
            (ShaderStage::Vertex, Some(name)) => {
                let what = format!("the varying `{name}`");
                want(Slot::Varying(location), old, format!("v_{name}"), what);
            }
            (ShaderStage::Vertex, None) => {}
            (_, Some(name)) => {
                let what = format!("the fragment output `{name}`");
                want(
                    Slot::FragmentOutput(location),
                    old,
                    format!("frag_{name}"),
                    what,
                );
            }
            (_, None) => {
                let name = match location {
                    0 => "frag_color".to_owned(),
                    _ => format!("frag_color{location}"),
                };
                let what = format!("fragment output {location}");
                want(Slot::FragmentOutput(location), old, name, what);
            }
        }
    }
    // naga names a bound global `_group_G_binding_B_{vs,fs}` in each stage's file.
    let suffix = match stage {
        ShaderStage::Vertex => "vs",
        _ => "fs",
    };
    let global_name = |handle: Handle<GlobalVariable>| {
        let global = &module.global_variables[handle];
        let binding = global.binding.as_ref()?;
        let name = global.name.clone()?;
        Some((
            format!(
                "_group_{}_binding_{}_{suffix}",
                binding.group, binding.binding
            ),
            (binding.group, binding.binding),
            name,
        ))
    };
    // Sorted by binding, so that the names do not depend on the order of naga's maps.
    let mut uniforms: Vec<_> = naga_stage.reflection.uniforms.iter().collect();
    uniforms.sort_by_key(|(&handle, _)| {
        module.global_variables[handle]
            .binding
            .map(|b| (b.group, b.binding))
    });
    for (&handle, block) in uniforms {
        let Some((old, (group, binding), name)) = global_name(handle) else {
            continue;
        };
        let what = format!("the uniform `{name}`");
        want(Slot::Resource(group, binding), old, name, what);
        // `<Type>_block_<n><Stage>`: the block is named after its struct, once for both
        // stages.
        if let Some((ty, _)) = block.rsplit_once("_block_") {
            let what = format!("the uniform block of `{ty}`");
            want(
                Slot::Block(group, binding),
                block.clone(),
                format!("{ty}Block"),
                what,
            );
        }
    }
    let mut textures: Vec<_> = naga_stage.reflection.texture_mapping.iter().collect();
    textures.sort_by(|a, b| a.0.cmp(b.0));
    for (combined, mapping) in textures {
        if let Some((old, (group, binding), name)) = global_name(mapping.texture) {
            if old == *combined {
                let what = format!("the texture `{name}`");
                want(Slot::Resource(group, binding), old, name, what);
            }
        }
    }
    Ok(wanted)
}

/// What the header says the file is, e.g. `GLSL ES 3.00 fragment stage (mediump)`.
fn target_name(stage: ShaderStage, options: &GlslOptions) -> String {
    let mut notes = Vec::new();
    if options.flavor == GlslFlavor::Webgl2 {
        notes.push("WebGL 2".to_owned());
    }
    if stage == ShaderStage::Fragment && options.precision == Precision::Mediump {
        notes.push("mediump by default".to_owned());
    }
    if stage == ShaderStage::Vertex && !options.y_flip {
        notes.push("no Y flip".to_owned());
    }
    let mut name = format!("GLSL ES 3.00 {} stage", stage_word(stage));
    if !notes.is_empty() {
        name.push_str(&format!(" ({})", notes.join(", ")));
    }
    name
}

/// `module` (a stage's, with its one entry point) changed to GL's window conventions for
/// `stage` (see the module docs). The error says which step failed.
fn gl_conventions(module: &mut naga::Module, stage: ShaderStage) -> Result<(), String> {
    match stage {
        ShaderStage::Vertex => super::gl_space::gl_depth_range(module, 0),
        _ => super::gl_space::negate_y_derivatives(module)
            .map(|_| ())
            .map_err(|e| e.to_string()),
    }
}

/// The function definition that starts on `line`, if one does: naga writes each at
/// column 0 as `type name(params) {`.
fn defined_function(line: &str) -> Option<&str> {
    if line.starts_with(char::is_whitespace) || !line.ends_with(") {") {
        return None;
    }
    let (head, _) = line.split_once('(')?;
    let mut words = head.split_whitespace();
    let (_ty, name) = (words.next()?, words.next()?);
    (words.next().is_none() && name != "struct").then_some(name)
}

/// Makes `mediump` the default precision of every function of a fragment stage, except
/// those named in `highp` (as written in the file), which are bracketed by
/// `precision highp float;`.
///
/// Declarations before the first function (structs, uniform blocks, samplers, varyings)
/// keep `highp`: GLSL ES requires uniforms to have the same precision in both stages,
/// and the varyings carry the screen position the halftone phase is computed from.
/// Inside a function, GLSL ES evaluates an operation at the highest precision of its
/// operands, so a `highp` function fed `highp` varyings computes in `highp` throughout.
fn mediump_fragment(text: &str, highp: &[String]) -> Result<String, String> {
    let names_function = |written: &str, name: &str| written == name;
    let mut out = String::with_capacity(text.len() + 256);
    let mut seen_function = false;
    let mut in_highp = false;
    let mut found = Vec::new();
    for line in text.lines() {
        if let Some(name) = defined_function(line) {
            if !seen_function {
                out.push_str("precision mediump float;\n\n");
                seen_function = true;
            }
            if let Some(h) = highp.iter().find(|h| names_function(name, h)) {
                out.push_str("precision highp float;\n");
                in_highp = true;
                found.push(h.clone());
            }
        }
        out.push_str(line);
        out.push('\n');
        if in_highp && line == "}" {
            out.push_str("precision mediump float;\n");
            in_highp = false;
        }
    }
    if !seen_function {
        return Err("the fragment stage defines no function to make mediump".to_owned());
    }
    let missing: Vec<&String> = highp.iter().filter(|h| !found.contains(h)).collect();
    if !missing.is_empty() {
        return Err(format!(
            "the functions to keep highp are not defined in the fragment stage under \
             these names: {}",
            missing
                .iter()
                .map(|m| format!("`{m}`"))
                .collect::<Vec<_>>()
                .join(", ")
        ));
    }
    Ok(out)
}

/// The rules WebGL 2 adds to GLSL ES 3.00 that naga's output could break (WebGL 2.0
/// specification, section 5 "Differences between WebGL and OpenGL ES 3.0").
fn check_webgl2(text: &str) -> Result<(), String> {
    if let Some(line) = text
        .lines()
        .find(|l| l.trim_start().starts_with("#extension"))
    {
        return Err(format!(
            "WebGL 2 enables extensions only at run time, but the file requires `{}`",
            line.trim()
        ));
    }
    for word in text.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_')) {
        if word.starts_with("webgl_") || word.starts_with("_webgl_") {
            return Err(format!(
                "`{word}`: WebGL 2 reserves identifiers starting with `webgl_` and `_webgl_`; \
                 rename the Rust item it comes from"
            ));
        }
        if word.len() > 1024 {
            return Err(format!(
                "an identifier of {} characters (`{}...`): WebGL 2 allows at most 1024",
                word.len(),
                &word[..40]
            ));
        }
    }
    Ok(())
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
fn match_locations(io: &[IoSlot], declared: &[String]) -> Result<Vec<(u32, String)>, String> {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mediump_brackets_only_the_listed_functions() {
        let text = "precision highp float;\nstruct S {\n    float a;\n};\n\
                    float keep(float x) {\n    return x;\n}\n\
                    float fast(float x) {\n    return x;\n}\n\
                    void main() {\n    return;\n}\n";
        let out = mediump_fragment(text, &["keep".to_owned()]).unwrap();
        let expected = "precision highp float;\nstruct S {\n    float a;\n};\n\
                        precision mediump float;\n\n\
                        precision highp float;\nfloat keep(float x) {\n    return x;\n}\n\
                        precision mediump float;\n\
                        float fast(float x) {\n    return x;\n}\n\
                        void main() {\n    return;\n}\n";
        assert_eq!(out, expected);
        let missing = mediump_fragment(text, &["absent".to_owned()]).unwrap_err();
        assert!(missing.contains("`absent`"), "{missing}");
    }

    #[test]
    fn webgl2_rules_are_checked() {
        assert!(check_webgl2("float x;\n").is_ok());
        assert!(check_webgl2("#extension GL_OES_foo : require\n").is_err());
        assert!(check_webgl2("float webgl_x;\n")
            .unwrap_err()
            .contains("webgl_"));
        let long = format!("float {};\n", "a".repeat(1025));
        assert!(check_webgl2(&long).unwrap_err().contains("1024"));
    }
}
