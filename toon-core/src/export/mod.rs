//! Export: the passes of a program, as naga modules, written out for every target a
//! host may use, plus one `interface.json` that tells the host what to bind.
//!
//! Every pass is validated once, then written by each back end. All back ends run for
//! every pass even when only some targets are asked for, because the manifest records
//! what each of them named things (GLSL block names, MSL entry point names, ...); so
//! `interface.json` is the same whichever targets are emitted.
//!
//! Files per pass `P`:
//!
//! | target    | files                      |
//! |-----------|----------------------------|
//! | `wgsl`    | `P.wgsl`                   |
//! | `glsl-es` | `P.vert`, `P.frag`         |
//! | `spirv`   | `P.vert.spv`, `P.frag.spv` |
//! | `msl`     | `P.metal`                  |
//! | `hlsl`    | `P.hlsl`                   |
//!
//! and `interface.json` for the whole program (schema in `docs/interface.md`).

mod gl_space;
mod glsl;
mod glsl_names;
mod hlsl;
pub mod host;
pub mod interface;
mod io;
mod msl;
mod reflect;
mod resources;
mod spirv;
mod wgsl;

use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use naga::valid::{Capabilities, ModuleInfo};
use naga::ShaderStage;

pub use glsl::{GlslFlavor, GlslOptions, Precision};
pub use host::{BindingSetup, Blend, CullFace, HostSetup, PipelineState};
pub use interface::Interface;

/// The version written into every header and into `interface.json`, so a file found in
/// a project can be traced back to the toon that made it.
pub const GENERATOR: &str = concat!("toon ", env!("CARGO_PKG_VERSION"));

/// The uniform members the passes' blocks hold, by name. A variant's blocks are cut to
/// the members its passes read, so a parameter not among them has nowhere to go: hosts
/// (the glb writer, the CPU renderer) drop it.
pub fn uniform_member_names(passes: &[PassModule]) -> Vec<String> {
    let mut names = Vec::new();
    for pass in passes {
        for (_, var) in pass.module.global_variables.iter() {
            if var.space != naga::AddressSpace::Uniform {
                continue;
            }
            if let naga::TypeInner::Struct { members, .. } = &pass.module.types[var.ty].inner {
                names.extend(members.iter().filter_map(|m| m.name.clone()));
            }
        }
    }
    names
}

/// One render pass of a program: a naga module holding exactly one vertex and one
/// fragment entry point.
#[derive(Debug, Clone, Default)]
pub struct PassModule {
    /// The pass name (`toon`, `outline`, or with a variant key, `toon.<key>`); it names
    /// the files, so it must be a plain file-name stem (letters, digits, `_`, `-`, and
    /// single `.`s inside).
    pub name: String,
    /// The IR of both stages of the pass.
    pub module: naga::Module,
    /// Which feature variant of the program this pass belongs to (e.g. "default").
    pub variant: String,
    /// Rust paths of the `#[shader]` functions the module was built from, listed in the
    /// header of every file so a reader can find the source of generated code.
    pub source_functions: Vec<String>,
    /// Functions of the fragment stage whose arithmetic needs `highp` (by their names in
    /// the GLSL text, which are the Rust names): they stay `highp` when the GLSL is
    /// written with [`Precision::Mediump`].
    pub highp_functions: Vec<String>,
    /// What the host must set up that the IR does not say (texture encodings, sampler
    /// state, pipeline state), written into `interface.json`.
    pub host: HostSetup,
    /// The fragment entry point's quad twin, when the pass was declared from an entry
    /// point that has one (`declare::Entry::fragment_twin`): the CPU renderer of any
    /// program shades with it; without it, the IR is interpreted.
    pub fragment_twin: Option<crate::dsl::twin::FragmentTwin>,
    /// The vertex entry point's Rust form, likewise (`declare::Entry::vertex_twin`).
    pub vertex_twin: Option<crate::dsl::twin::VertexTwin>,
}

impl PassModule {
    /// A pass of one's own module (a vertex and a fragment entry point): variant
    /// `default`, no source paths in the headers, the `#[shader(highp)]` functions
    /// found in the module, and no host set-up, which `interface.json` then gives as
    /// `null`. [`emit`] checks the name and the entry points.
    pub fn new(name: impl Into<String>, module: naga::Module) -> Self {
        PassModule {
            name: name.into(),
            highp_functions: crate::ir::highp_functions(&module),
            module,
            variant: "default".to_owned(),
            source_functions: Vec::new(),
            host: HostSetup::default(),
            fragment_twin: None,
            vertex_twin: None,
        }
    }

    /// The pass's name without its variant key: `toon` for both `toon` and `toon.<key>`.
    pub fn pass_name(&self) -> &str {
        self.name.split('.').next().unwrap_or(&self.name)
    }
}

/// Choices about how the files are written that the IR leaves open.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct EmitOptions {
    /// The GLSL ES files' precision, flavour and Y convention.
    pub glsl: GlslOptions,
}

/// A shading language (or binary format) the passes can be written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Target {
    /// WGSL, for WebGPU and wgpu.
    Wgsl,
    /// GLSL ES 3.00 (OpenGL ES 3.0 / WebGL 2), one file per stage.
    GlslEs,
    /// SPIR-V 1.0 binaries for Vulkan, one file per stage.
    Spirv,
    /// Metal Shading Language 2.0.
    Msl,
    /// HLSL shader model 5.1 (Direct3D 12).
    Hlsl,
}

impl Target {
    /// Every target, in the order files are emitted.
    pub const fn all() -> [Target; 5] {
        [
            Target::Wgsl,
            Target::GlslEs,
            Target::Spirv,
            Target::Msl,
            Target::Hlsl,
        ]
    }

    /// The name used on the command line and in messages (`FromStr` reads it back).
    pub const fn name(self) -> &'static str {
        match self {
            Target::Wgsl => "wgsl",
            Target::GlslEs => "glsl-es",
            Target::Spirv => "spirv",
            Target::Msl => "msl",
            Target::Hlsl => "hlsl",
        }
    }
}

impl fmt::Display for Target {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A target name that is not one of [`Target::all`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown target `{given}`; the targets are: {}", target_names())]
pub struct UnknownTarget {
    /// The name that was given.
    pub given: String,
}

fn target_names() -> String {
    Target::all().map(Target::name).join(", ")
}

impl FromStr for Target {
    type Err = UnknownTarget;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Target::all()
            .into_iter()
            .find(|t| t.name() == s)
            .ok_or_else(|| UnknownTarget {
                given: s.to_owned(),
            })
    }
}

/// One output file: its name inside the output folder and its bytes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EmittedFile {
    /// A bare file name (no folders), e.g. `toon.frag`.
    pub name: String,
    /// The file's contents: UTF-8 text, or SPIR-V words in little-endian order.
    pub contents: Vec<u8>,
}

/// Why a program could not be exported or written.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// The IR of a pass is invalid; the message is naga's, with its error chain.
    #[error("pass `{pass}` does not validate: {message}")]
    Validation {
        /// The pass name.
        pass: String,
        /// naga's validation message.
        message: String,
    },
    /// A pass does not have exactly one vertex and one fragment entry point.
    #[error(
        "pass `{pass}` must hold exactly one vertex and one fragment entry point, but holds {found}"
    )]
    EntryPoints {
        /// The pass name.
        pass: String,
        /// The entry points it holds, as `stage name` pairs.
        found: String,
    },
    /// A pass name that cannot be used as a file-name stem.
    #[error("pass name `{0}` is not usable in file names (use letters, digits, `_`, `-`, and `.` inside)")]
    PassName(String),
    /// Two passes share a name, so their files would overwrite each other.
    #[error("two passes are named `{0}`")]
    DuplicatePass(String),
    /// A naga back end refused the module.
    #[error("pass `{pass}`: the {target} writer failed: {message}")]
    Backend {
        /// The pass name.
        pass: String,
        /// The target (and stage, where one file per stage is written).
        target: String,
        /// The back end's message.
        message: String,
    },
    /// The WGSL written for a pass does not parse or validate again, which means the IR
    /// holds something WGSL cannot say (often an expression that was never emitted).
    #[error("pass `{pass}`: the WGSL written for it does not read back: {message}")]
    WgslRoundTrip {
        /// The pass name.
        pass: String,
        /// The front end's or validator's message.
        message: String,
    },
    /// The pass uses something the interface manifest cannot describe, or its two
    /// stages do not fit together.
    #[error("pass `{pass}`: {message}")]
    Interface {
        /// The pass name.
        pass: String,
        /// What is wrong.
        message: String,
    },
    /// The output folder could not be created.
    #[error("cannot create the output folder `{}`", path.display())]
    CreateDir {
        /// The folder.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A file could not be written.
    #[error("cannot write `{}`", path.display())]
    WriteFile {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
}

/// A validated pass with its two entry points located; what every back end starts from.
pub(crate) struct CheckedPass<'a> {
    pub pass: &'a PassModule,
    pub info: ModuleInfo,
    pub vertex: usize,
    pub fragment: usize,
}

impl CheckedPass<'_> {
    pub fn module(&self) -> &naga::Module {
        &self.pass.module
    }

    pub fn name(&self) -> &str {
        &self.pass.name
    }

    pub fn entry_index(&self, stage: ShaderStage) -> usize {
        match stage {
            ShaderStage::Vertex => self.vertex,
            _ => self.fragment,
        }
    }

    pub fn entry_name(&self, stage: ShaderStage) -> &str {
        &self.module().entry_points[self.entry_index(stage)].name
    }

    pub fn backend_error(&self, target: &str, err: impl fmt::Display) -> ExportError {
        ExportError::Backend {
            pass: self.pass.name.clone(),
            target: target.to_owned(),
            message: err.to_string(),
        }
    }
}

/// Writes `passes` for `targets` (each once, in [`Target::all`] order, whatever order
/// or repetition they are given in), followed by `interface.json`.
///
/// The result depends only on the input: the same passes give byte-identical files.
pub fn emit(passes: &[PassModule], targets: &[Target]) -> Result<Vec<EmittedFile>, ExportError> {
    emit_with(passes, targets, &EmitOptions::default())
}

/// [`emit`] with the choices in `options`.
pub fn emit_with(
    passes: &[PassModule],
    targets: &[Target],
    options: &EmitOptions,
) -> Result<Vec<EmittedFile>, ExportError> {
    // naga's back ends recurse once per nested block, as the validator does.
    crate::ir::on_a_deep_stack(|| emit_on_this_stack(passes, targets, options))
}

fn emit_on_this_stack(
    passes: &[PassModule],
    targets: &[Target],
    options: &EmitOptions,
) -> Result<Vec<EmittedFile>, ExportError> {
    let mut seen = std::collections::BTreeSet::new();
    for pass in passes {
        check_pass_name(&pass.name)?;
        if !seen.insert(pass.name.as_str()) {
            return Err(ExportError::DuplicatePass(pass.name.clone()));
        }
    }

    let mut files = Vec::new();
    let mut manifest = interface::Interface::new(&options.glsl);
    for pass in passes {
        let checked = check(pass)?;
        let outputs = write_all(&checked, options)?;
        manifest
            .passes
            .insert(pass.name.clone(), reflect::reflect(&checked, &outputs)?);
        for target in Target::all() {
            if targets.contains(&target) {
                outputs.push_files(&pass.name, target, &mut files);
            }
        }
    }
    files.push(EmittedFile {
        name: "interface.json".to_owned(),
        contents: manifest.to_json().into_bytes(),
    });
    Ok(files)
}

/// Writes `files` into `dir`, creating it (and its parents) if needed. Files already in
/// `dir` with other names are left alone.
pub fn write_files(files: &[EmittedFile], dir: &Path) -> Result<(), ExportError> {
    std::fs::create_dir_all(dir).map_err(|source| ExportError::CreateDir {
        path: dir.to_owned(),
        source,
    })?;
    for file in files {
        let path = dir.join(&file.name);
        std::fs::write(&path, &file.contents)
            .map_err(|source| ExportError::WriteFile { path, source })?;
    }
    Ok(())
}

fn check_pass_name(name: &str) -> Result<(), ExportError> {
    let usable = !name.is_empty()
        && !name.starts_with('-')
        && !name.starts_with('.')
        && !name.contains("..")
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-' || c == '.');
    if usable {
        Ok(())
    } else {
        Err(ExportError::PassName(name.to_owned()))
    }
}

/// Validates the module and finds its two entry points.
fn check(pass: &PassModule) -> Result<CheckedPass<'_>, ExportError> {
    let info = crate::ir::validate(&pass.module, Capabilities::default()).map_err(|err| {
        ExportError::Validation {
            pass: pass.name.clone(),
            message: crate::ir::describe_validation_error(&err),
        }
    })?;

    let entry_points = &pass.module.entry_points;
    let find = |stage| {
        let mut it = entry_points
            .iter()
            .enumerate()
            .filter(|(_, ep)| ep.stage == stage);
        match (it.next(), it.next()) {
            (Some((i, _)), None) => Some(i),
            _ => None,
        }
    };
    match (find(ShaderStage::Vertex), find(ShaderStage::Fragment)) {
        (Some(vertex), Some(fragment)) if entry_points.len() == 2 => Ok(CheckedPass {
            pass,
            info,
            vertex,
            fragment,
        }),
        _ => {
            let found: Vec<String> = entry_points
                .iter()
                .map(|ep| format!("{:?} `{}`", ep.stage, ep.name))
                .collect();
            Err(ExportError::EntryPoints {
                pass: pass.name.clone(),
                found: if found.is_empty() {
                    "none".to_owned()
                } else {
                    found.join(", ")
                },
            })
        }
    }
}

/// Everything the back ends wrote for one pass.
pub(crate) struct PassOutputs {
    pub resources: resources::Resources,
    pub wgsl: String,
    pub glsl_vertex: glsl::GlslStage,
    pub glsl_fragment: glsl::GlslStage,
    pub spirv_vertex: Vec<u8>,
    pub spirv_fragment: Vec<u8>,
    pub msl: msl::MslOutput,
    pub hlsl: hlsl::HlslOutput,
}

impl PassOutputs {
    fn push_files(&self, pass: &str, target: Target, files: &mut Vec<EmittedFile>) {
        let mut push = |ext: &str, contents: &[u8]| {
            files.push(EmittedFile {
                name: format!("{pass}.{ext}"),
                contents: contents.to_vec(),
            })
        };
        match target {
            Target::Wgsl => push("wgsl", self.wgsl.as_bytes()),
            Target::GlslEs => {
                push("vert", self.glsl_vertex.text.as_bytes());
                push("frag", self.glsl_fragment.text.as_bytes());
            }
            Target::Spirv => {
                push("vert.spv", &self.spirv_vertex);
                push("frag.spv", &self.spirv_fragment);
            }
            Target::Msl => push("metal", self.msl.text.as_bytes()),
            Target::Hlsl => push("hlsl", self.hlsl.text.as_bytes()),
        }
    }
}

fn write_all(pass: &CheckedPass<'_>, options: &EmitOptions) -> Result<PassOutputs, ExportError> {
    let resources = resources::Resources::collect(pass)?;
    let (glsl_vertex, glsl_fragment) = glsl::write_pass(pass, &options.glsl)?;
    Ok(PassOutputs {
        msl: msl::write(pass, &resources)?,
        hlsl: hlsl::write(pass, &resources)?,
        resources,
        wgsl: wgsl::write(pass)?,
        glsl_vertex,
        glsl_fragment,
        spirv_vertex: spirv::write(pass, ShaderStage::Vertex)?,
        spirv_fragment: spirv::write(pass, ShaderStage::Fragment)?,
    })
}

/// The comment block every text file starts with: what made the file, from what, for
/// which pass, so generated code found in a project can be traced and regenerated.
/// `target` says which language and stage the file holds.
pub(crate) fn header(pass: &PassModule, target: &str) -> String {
    let clean = |s: &str| {
        s.chars()
            .map(|c| if c.is_control() { ' ' } else { c })
            .collect::<String>()
    };
    let mut out = String::new();
    out.push_str(&format!(
        "// Generated by {GENERATOR}. Do not edit: regenerate with `toon emit`.\n"
    ));
    out.push_str(&format!("// pass: {}\n", clean(&pass.name)));
    out.push_str(&format!("// variant: {}\n", clean(&pass.variant)));
    out.push_str(&format!("// target: {target}\n"));
    if pass.source_functions.is_empty() {
        out.push_str("// source functions: (none recorded)\n");
    } else {
        out.push_str("// source functions:\n");
        for function in &pass.source_functions {
            out.push_str(&format!("//   {}\n", clean(function)));
        }
    }
    out.push('\n');
    out
}

pub(crate) fn stage_word(stage: ShaderStage) -> &'static str {
    match stage {
        ShaderStage::Vertex => "vertex",
        _ => "fragment",
    }
}
