//! A program declared once in Rust: its passes, each pass's two entry points and the
//! fixed-function state it is drawn with. Everything else a host needs is declared in
//! the shader source, next to what it describes, and collected while the passes are
//! built: each vertex input's and uniform member's `#[semantic]`, each member's
//! `#[range]` and `#[color]`, a block type's `Default`, each texture's `color_space` and
//! each sampler's `filter` and `address` (see `docs/dsl.md`). [`Program::build`] gives
//! the [`PassModule`]s that [`crate::export::emit`], both renderers and the engine
//! packages take, with nothing left to fill in by hand.
//!
//! ```
//! use toon_core::declare::{Pass, Program};
//! use toon_core::dsl::*;
//! use toon_core::export::{CullFace, Target};
//!
//! #[derive(ShaderIo, Clone, Copy, Debug, Default, PartialEq)]
//! pub struct Vertex {
//!     #[location(0)]
//!     #[semantic(POSITION)]
//!     pub position: Vec3,
//! }
//!
//! #[derive(Uniform, Clone, Copy, Debug, PartialEq)]
//! pub struct Transforms {
//!     #[semantic(MODELVIEWPROJECTION)]
//!     pub mvp: Mat4,
//! }
//!
//! #[derive(Uniform, Clone, Copy, Debug, PartialEq)]
//! pub struct Paint {
//!     #[color]
//!     #[range(0.0, 1.0)]
//!     pub tint: Vec4,
//! }
//!
//! impl Default for Paint {
//!     fn default() -> Self {
//!         Paint { tint: Vec4::new(1.0, 0.5, 0.2, 1.0) }
//!     }
//! }
//!
//! #[shader(vertex)]
//! pub fn paint_vs(v: Vertex, #[uniform(binding = 0)] xf: Transforms) -> Vec4 {
//!     xf.mvp * vec4(v.position.x, v.position.y, v.position.z, 1.0)
//! }
//!
//! #[shader(fragment)]
//! pub fn paint_fs(#[uniform(binding = 1)] paint: Paint) -> Vec4 {
//!     paint.tint
//! }
//!
//! let program = Program::new("paint")
//!     .pass(Pass::new("main", paint_vs::entry(), paint_fs::entry()).cull(CullFace::None));
//! let files = program.emit(&Target::all()).expect("emits");
//! let manifest = files.iter().find(|f| f.name == "interface.json").unwrap();
//! let json = String::from_utf8(manifest.contents.clone()).unwrap();
//! assert!(json.contains("\"MODELVIEWPROJECTION\""));
//! ```

use std::collections::{BTreeMap, HashMap};
use std::fmt;
use std::sync::Arc;

use naga::ShaderStage;

use crate::dsl::texture::Sampler;
use crate::dsl::twin::{FragmentTwin, VertexTwin};
use crate::export::{
    emit_with, Blend, CullFace, EmitOptions, EmittedFile, ExportError, HostSetup, PassModule,
    PipelineState, Target,
};
use crate::ir::declare::BindingSetup;
use crate::ir::{IrError, ModuleBuilder};

/// One entry point of a pass: its Rust path and stage, and how to add it to a module.
///
/// `#[shader(vertex)]` and `#[shader(fragment)]` give every entry point without
/// `#[specialize]` parameters an `entry()`; one with them is made with [`Entry::new`]
/// and a closure that passes the choices, `Entry::new(toon_fs::PATH,
/// ShaderStage::Fragment, move |mb| toon_fs::ir(mb, effects))`.
#[derive(Clone)]
pub struct Entry {
    path: &'static str,
    stage: ShaderStage,
    build: Arc<dyn Fn(&mut ModuleBuilder) + Send + Sync>,
    twin: Option<FragmentTwin>,
    vertex_twin: Option<VertexTwin>,
}

impl Entry {
    /// The entry point at Rust path `path` (its `PATH`), of stage `stage`, added to a
    /// module by `build` (its `ir`).
    pub fn new(
        path: &'static str,
        stage: ShaderStage,
        build: impl Fn(&mut ModuleBuilder) + Send + Sync + 'static,
    ) -> Self {
        Entry {
            path,
            stage,
            build: Arc::new(build),
            twin: None,
            vertex_twin: None,
        }
    }

    /// The entry point with its Rust form as a [`VertexTwin`], which renderers of any
    /// program (`sim::program`) run per vertex instead of interpreting the IR.
    /// `entry()` adds it for the vertex entry points it can; it must be the same
    /// function.
    pub fn with_vertex_twin(mut self, twin: VertexTwin) -> Self {
        self.vertex_twin = Some(twin);
        self
    }

    /// Its Rust form bound per draw, for a vertex entry point that has one.
    pub fn vertex_twin(&self) -> Option<VertexTwin> {
        self.vertex_twin
    }

    /// The entry point with its quad twin, which renderers of any program
    /// (`sim::program`) shade with instead of interpreting the IR. `entry()` adds it for
    /// the fragment entry points it can; it must be the same function's `quad` twin.
    pub fn with_fragment_twin(mut self, twin: FragmentTwin) -> Self {
        self.twin = Some(twin);
        self
    }

    /// Its quad twin, for a fragment entry point that has one.
    pub fn fragment_twin(&self) -> Option<FragmentTwin> {
        self.twin
    }

    /// The Rust path of the `#[shader]` function.
    pub fn path(&self) -> &'static str {
        self.path
    }

    /// Its name in the IR and every target: the last segment of its path.
    pub fn name(&self) -> &'static str {
        self.path.rsplit("::").next().unwrap_or(self.path)
    }

    /// The stage it was declared for.
    pub fn stage(&self) -> ShaderStage {
        self.stage
    }
}

impl fmt::Debug for Entry {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Entry")
            .field("path", &self.path)
            .field("stage", &self.stage)
            .field("twin", &(self.twin.is_some() || self.vertex_twin.is_some()))
            .finish_non_exhaustive()
    }
}

/// The depth comparison a pass is drawn with, in WebGPU's terms.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DepthCompare {
    /// Never passes.
    Never,
    /// Nearer than what is there.
    Less,
    /// At the same depth.
    Equal,
    /// Nearer or at the same depth.
    LessEqual,
    /// Farther.
    Greater,
    /// At another depth.
    NotEqual,
    /// Farther or at the same depth.
    GreaterEqual,
    /// Always passes (the depth is still written when the pass writes depth).
    Always,
}

impl DepthCompare {
    /// wgpu's spelling, as `interface.json` writes it (`less-equal`).
    pub const fn name(self) -> &'static str {
        match self {
            DepthCompare::Never => "never",
            DepthCompare::Less => "less",
            DepthCompare::Equal => "equal",
            DepthCompare::LessEqual => "less-equal",
            DepthCompare::Greater => "greater",
            DepthCompare::NotEqual => "not-equal",
            DepthCompare::GreaterEqual => "greater-equal",
            DepthCompare::Always => "always",
        }
    }
}

/// What the fragment stage's colour is, for the colour target it is drawn into.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColorEncoding {
    /// Already encoded for display (the shader applies the curve): the target must not
    /// be an sRGB format, or the curve is applied twice.
    Display,
    /// Linear: an sRGB target encodes it.
    Linear,
}

impl ColorEncoding {
    /// The manifest's spelling.
    pub const fn name(self) -> &'static str {
        match self {
            ColorEncoding::Display => "display",
            ColorEncoding::Linear => "linear",
        }
    }
}

/// One render pass of a program: a vertex and a fragment entry point and how they are
/// drawn. The defaults are WebGPU's and an opaque material's: back faces culled, depth
/// tested `less` and written, colour replaced, drawn in its place in the program, into
/// an `rgba8unorm` target that receives the fragment colour as it is (`display`).
#[derive(Debug, Clone)]
pub struct Pass {
    name: String,
    vertex: Entry,
    fragment: Entry,
    order: Option<u32>,
    cull: CullFace,
    depth_compare: Option<DepthCompare>,
    depth_write: bool,
    blend: Blend,
    color_format: String,
    color_encoding: ColorEncoding,
    samplers: BTreeMap<(u32, u32), Sampler>,
}

impl Pass {
    /// A pass named `name` (the stem of its files: letters, digits, `_`, `-`) drawing
    /// `vertex` then `fragment`, with the default state.
    pub fn new(name: impl Into<String>, vertex: Entry, fragment: Entry) -> Self {
        Pass {
            name: name.into(),
            vertex,
            fragment,
            order: None,
            cull: CullFace::Back,
            depth_compare: Some(DepthCompare::Less),
            depth_write: true,
            blend: Blend::Replace,
            color_format: "rgba8unorm".to_owned(),
            color_encoding: ColorEncoding::Display,
            samplers: BTreeMap::new(),
        }
    }

    /// The pass's place among the program's passes for each object (drawn in
    /// increasing order); by default its position in [`Program::pass`] calls.
    pub fn order(mut self, order: u32) -> Self {
        self.order = Some(order);
        self
    }

    /// Which faces are culled (front faces are counter-clockwise on screen).
    pub fn cull(mut self, cull: CullFace) -> Self {
        self.cull = cull;
        self
    }

    /// The depth test, or `None` for none.
    pub fn depth_test(mut self, compare: Option<DepthCompare>) -> Self {
        self.depth_compare = compare;
        self
    }

    /// Whether the pass writes depth.
    pub fn depth_write(mut self, write: bool) -> Self {
        self.depth_write = write;
        self
    }

    /// How the colour meets what is in the target.
    pub fn blend(mut self, blend: Blend) -> Self {
        self.blend = blend;
        self
    }

    /// The colour target's format (wgpu's spelling, e.g. `rgba8unorm-srgb`) and what
    /// the fragment colour is for it.
    pub fn color_target(mut self, format: impl Into<String>, encoding: ColorEncoding) -> Self {
        self.color_format = format.into();
        self.color_encoding = encoding;
        self
    }

    /// The state of the sampler at `(group, binding)` for this pass, in place of what
    /// its `#[sampler]` attribute declares: for a program variant that samples the same
    /// binding another way.
    pub fn sampler_state(mut self, group: u32, binding: u32, state: Sampler) -> Self {
        self.samplers.insert((group, binding), state);
        self
    }

    /// The pass's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The vertex and fragment entry points.
    pub fn entries(&self) -> [&Entry; 2] {
        [&self.vertex, &self.fragment]
    }

    /// The fixed-function state, with the pass drawn `order_by_default` where no order
    /// was given.
    pub fn pipeline_state(&self, order_by_default: u32) -> PipelineState {
        PipelineState {
            order: self.order.unwrap_or(order_by_default),
            cull: self.cull,
            depth_compare: self.depth_compare.map(|c| c.name().to_owned()),
            depth_write: self.depth_write,
            color_format: self.color_format.clone(),
            color_encoding: self.color_encoding.name().to_owned(),
            blend: self.blend,
        }
    }

    /// The pass as a module ready for export, for program variant `variant`, drawn
    /// `order_by_default` where no order was given. The error names the pass and what
    /// is wrong: an entry point given for the other stage, two entry points of one
    /// name, or the IR's own error with its Rust location.
    pub fn build(&self, variant: &str, order_by_default: u32) -> Result<PassModule, DeclareError> {
        for (entry, expected) in [
            (&self.vertex, ShaderStage::Vertex),
            (&self.fragment, ShaderStage::Fragment),
        ] {
            if entry.stage != expected {
                return Err(DeclareError::Stage {
                    pass: self.name.clone(),
                    entry: entry.path,
                    declared: entry.stage,
                    expected,
                });
            }
        }
        if self.vertex.name() == self.fragment.name() {
            return Err(DeclareError::SameName {
                pass: self.name.clone(),
                vertex: self.vertex.path,
                fragment: self.fragment.path,
            });
        }
        let mut mb = ModuleBuilder::new();
        (self.vertex.build)(&mut mb);
        (self.fragment.build)(&mut mb);
        let paths = mb.source_paths();
        let (mut module, declarations) =
            mb.finish_declared().map_err(|source| DeclareError::Ir {
                pass: self.name.clone(),
                source,
            })?;
        // What the entry points do not use is not declared, so hosts need not bind it.
        naga::compact::compact(&mut module, naga::compact::KeepUnused::No);
        let mut host =
            HostSetup::declared(declarations, Some(self.pipeline_state(order_by_default)));
        for (&slot, &state) in &self.samplers {
            host.bindings.insert(slot, BindingSetup::Sampler(state));
        }
        Ok(PassModule {
            name: self.name.clone(),
            source_functions: sources(&[self.vertex.path, self.fragment.path], &module, &paths),
            highp_functions: crate::ir::highp_functions(&module),
            module,
            variant: variant.to_owned(),
            host,
            fragment_twin: self.fragment.twin,
            vertex_twin: self.vertex.vertex_twin,
        })
    }
}

/// A program: its passes, drawn per object in their order.
#[derive(Debug, Clone)]
pub struct Program {
    name: String,
    passes: Vec<Pass>,
}

impl Program {
    /// A program named `name` with no passes yet.
    pub fn new(name: impl Into<String>) -> Self {
        Program {
            name: name.into(),
            passes: Vec::new(),
        }
    }

    /// The program with `pass` after its other passes.
    pub fn pass(mut self, pass: Pass) -> Self {
        self.passes.push(pass);
        self
    }

    /// The program's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Its passes, in order.
    pub fn passes(&self) -> &[Pass] {
        &self.passes
    }

    /// Every pass as a module ready for export (variant `default`).
    pub fn build(&self) -> Result<Vec<PassModule>, DeclareError> {
        self.build_variant("default")
    }

    /// [`Self::build`], naming the program variant `variant` in the files' headers and
    /// the manifest. A program without passes is an error.
    pub fn build_variant(&self, variant: &str) -> Result<Vec<PassModule>, DeclareError> {
        if self.passes.is_empty() {
            return Err(DeclareError::NoPasses(self.name.clone()));
        }
        self.passes
            .iter()
            .zip(0..)
            .map(|(pass, order)| pass.build(variant, order))
            .collect()
    }

    /// Builds the program and writes it for `targets` with the default options
    /// ([`crate::export::emit`]).
    pub fn emit(&self, targets: &[Target]) -> Result<Vec<EmittedFile>, DeclareError> {
        self.emit_with(targets, &EmitOptions::default())
    }

    /// [`Self::emit`] with the choices in `options`.
    pub fn emit_with(
        &self,
        targets: &[Target],
        options: &EmitOptions,
    ) -> Result<Vec<EmittedFile>, DeclareError> {
        Ok(emit_with(&self.build()?, targets, options)?)
    }
}

/// Programs by name: what a scene file's `[object.program] name = ".."` and the `toon`
/// command's `--program NAME` choose from. The names are the programs' own
/// ([`Program::name`]); a later program of a name already there replaces it.
#[derive(Debug, Clone, Default)]
pub struct Library {
    programs: Vec<Program>,
}

impl Library {
    /// No programs.
    pub fn new() -> Self {
        Library::default()
    }

    /// The library with `program` added under its name.
    pub fn with(mut self, program: Program) -> Self {
        self.programs.retain(|p| p.name != program.name);
        self.programs.push(program);
        self
    }

    /// The program of that name.
    pub fn get(&self, name: &str) -> Option<&Program> {
        self.programs.iter().find(|p| p.name == name)
    }

    /// The programs' names, in the order they were added.
    pub fn names(&self) -> Vec<&str> {
        self.programs.iter().map(|p| p.name.as_str()).collect()
    }

    /// Every program, in the order they were added.
    pub fn programs(&self) -> &[Program] {
        &self.programs
    }
}

/// Why a declared program could not be built or written.
#[derive(Debug, thiserror::Error)]
pub enum DeclareError {
    /// An entry point given for a stage it was not declared for.
    #[error(
        "pass `{pass}`: `{entry}` is a {} entry point, but is given as the pass's {} stage",
        stage_word(*declared),
        stage_word(*expected)
    )]
    Stage {
        /// The pass.
        pass: String,
        /// The entry point's Rust path.
        entry: &'static str,
        /// Its stage.
        declared: ShaderStage,
        /// The stage it was given for.
        expected: ShaderStage,
    },
    /// Both entry points have one name (from two Rust modules), which one module cannot
    /// hold.
    #[error("pass `{pass}`: `{vertex}` and `{fragment}` have the same name; rename one of them")]
    SameName {
        /// The pass.
        pass: String,
        /// The vertex entry point's path.
        vertex: &'static str,
        /// The fragment entry point's path.
        fragment: &'static str,
    },
    /// The IR of a pass did not build or validate; the message names the Rust line.
    #[error("pass `{pass}`: {source}")]
    Ir {
        /// The pass.
        pass: String,
        /// What went wrong.
        source: IrError,
    },
    /// The program has no pass.
    #[error("program `{0}` has no pass; add one with `.pass(Pass::new(..))`")]
    NoPasses(String),
    /// The passes did not export.
    #[error(transparent)]
    Export(#[from] ExportError),
}

fn stage_word(stage: ShaderStage) -> &'static str {
    match stage {
        ShaderStage::Vertex => "vertex",
        ShaderStage::Fragment => "fragment",
        _ => "compute",
    }
}

/// The Rust paths of the shader functions a pass is built from, for file headers: its
/// entry points, then its helper functions grouped by the Rust module that defines them
/// (`paths`, from [`ModuleBuilder::source_paths`]), each group's names in module order.
/// Groups closer to the entry points come first: a module lists callees before their
/// callers, so a group whose last function comes later is called from nearer the top.
pub(crate) fn sources(
    entries: &[&str],
    module: &naga::Module,
    paths: &HashMap<String, &'static str>,
) -> Vec<String> {
    let mut sources: Vec<String> = entries.iter().map(|s| s.to_string()).collect();
    // (the defining module, its functions' names, the index of its last function)
    let mut groups: Vec<(&str, Vec<&str>, usize)> = Vec::new();
    let names = module
        .functions
        .iter()
        .filter_map(|(_, f)| f.name.as_deref());
    for (at, name) in names.enumerate() {
        let Some(home) = paths
            .get(name)
            .and_then(|p| p.rsplit_once("::"))
            .map(|(m, _)| m)
        else {
            sources.push(name.to_owned());
            continue;
        };
        match groups.iter_mut().find(|g| g.0 == home) {
            Some(group) => {
                group.1.push(name);
                group.2 = at;
            }
            None => groups.push((home, vec![name], at)),
        }
    }
    groups.sort_by_key(|g| std::cmp::Reverse(g.2));
    for (module_path, names, _) in groups {
        match names.as_slice() {
            [one] => sources.push(format!("{module_path}::{one}")),
            many => sources.push(format!("{module_path}::{{{}}}", many.join(", "))),
        }
    }
    sources
}
