//! Building naga modules from DSL functions.
//!
//! The `#[shader]` macro turns each function body into calls on a [`FnBuilder`]; types
//! are resolved here, where callees already exist (splats for scalar–vector arithmetic,
//! literal types, swizzle widths). Every call carries the Rust [`Loc`] it came from, and
//! each location becomes a naga span, so validation errors name Rust lines.

mod calls;
pub mod declare;
pub mod demote_f16;
mod error;
pub mod facts;
mod function;
mod lower;
pub mod prune;
pub mod rewrite;
mod types;
mod uniformity;
mod value;

pub use calls::{highp_functions, reachable_functions};
pub use error::{describe_validation_error, error_chain, on_a_deep_stack, validate, IrError, Loc};
pub use function::{FnBuilder, Slot};
pub use lower::{BinOp, Lowering, UnOp};
pub use types::{
    align_to, member_offset, struct_layout, struct_type, Layout, MemberInfo, MemberRange,
    ReadUniform, ShaderType, UniformBlock, UniformMember,
};
pub use value::{IntoVal, Val};

use facts::{Fact, FactKey};
use naga::{Handle, ShaderStage, Span, Type, TypeInner};
use std::collections::HashMap;

/// Adds a DSL type's naga type to a module: what the macro passes for declared types.
pub type TypeFn = fn(&mut ModuleBuilder) -> Handle<Type>;

/// A naga module under construction, with each DSL function added once.
pub struct ModuleBuilder {
    pub(crate) module: naga::Module,
    functions: HashMap<&'static str, Handle<naga::Function>>,
    /// Functions built again for the facts of their arguments, with what they return.
    specialized: HashMap<(&'static str, Vec<FactKey>), Callee>,
    in_progress: Vec<&'static str>,
    /// The declared ranges of uniform members, by (struct type, member index).
    pub(crate) contracts: HashMap<(Handle<Type>, u32), facts::Range>,
    /// What each function built without argument facts returns, for any arguments.
    result_facts: HashMap<Handle<naga::Function>, Fact>,
    globals: HashMap<(u32, u32), Handle<naga::GlobalVariable>>,
    locations: Vec<Loc>,
    pub(crate) errors: Vec<IrError>,
    /// What the Rust source declared besides the IR (semantics, ranges, colour spaces,
    /// sampler state, defaults).
    pub(crate) declarations: declare::Declarations,
}

impl Default for ModuleBuilder {
    fn default() -> Self {
        Self::new()
    }
}

impl ModuleBuilder {
    /// An empty module.
    pub fn new() -> Self {
        ModuleBuilder {
            module: naga::Module::default(),
            functions: HashMap::new(),
            specialized: HashMap::new(),
            in_progress: Vec::new(),
            contracts: HashMap::new(),
            result_facts: HashMap::new(),
            globals: HashMap::new(),
            locations: Vec::new(),
            errors: Vec::new(),
            declarations: declare::Declarations::default(),
        }
    }

    /// What the Rust source of the functions built so far declared besides their IR:
    /// what the manifest, the renderers and the engines read.
    pub fn declarations(&self) -> &declare::Declarations {
        &self.declarations
    }

    /// Records how the host sets up the texture or sampler at `(group, binding)`, as its
    /// parameter's attribute declares it. Two entry points of one module that declare
    /// the same binding differently are an error at the second.
    pub fn declare_binding(
        &mut self,
        group: u32,
        binding: u32,
        setup: declare::BindingSetup,
        function: &str,
        loc: Loc,
    ) {
        match self.declarations.bindings.get(&(group, binding)) {
            Some(known) if *known != setup => self.errors.push(IrError::Lowering {
                function: function.to_owned(),
                loc,
                message: format!(
                    "@group({group}) @binding({binding}) is declared as {setup:?} here but as \
                     {known:?} by another entry point of the pass; declare it the same way \
                     in both"
                ),
            }),
            Some(_) => {}
            None => {
                self.declarations.bindings.insert((group, binding), setup);
            }
        }
    }

    /// Records the meaning of the location-bound parameter `argument` of `entry`.
    pub fn declare_input(&mut self, entry: &str, argument: &str, semantic: declare::Semantic) {
        self.declarations
            .inputs
            .insert((entry.to_owned(), argument.to_owned()), semantic);
    }

    /// Records the default bytes of the uniform block type bound at `(group, binding)`
    /// (`None` where the type has no `Default`).
    pub fn declare_uniform_default(&mut self, group: u32, binding: u32, bytes: Option<Vec<u8>>) {
        let Some(bytes) = bytes else { return };
        let Some(&global) = self.globals.get(&(group, binding)) else {
            return;
        };
        let ty = self.module.global_variables[global].ty;
        if let Some(name) = self.module.types[ty].name.clone() {
            if let Some(decl) = self.declarations.structs.get_mut(&name) {
                decl.default_bytes.get_or_insert(bytes);
            }
        }
    }

    /// The module as built so far.
    pub fn module(&self) -> &naga::Module {
        &self.module
    }

    /// Adds (or finds) a type.
    pub fn insert_type(&mut self, name: Option<&str>, inner: TypeInner) -> Handle<Type> {
        self.module.types.insert(
            Type {
                name: name.map(str::to_owned),
                inner,
            },
            Span::UNDEFINED,
        )
    }

    /// The naga span standing for a Rust location (an index into this builder's table).
    pub(crate) fn span(&mut self, loc: Loc) -> Span {
        if self.locations.last() != Some(&loc) {
            self.locations.push(loc);
        }
        let index = self.locations.len() as u32;
        Span::new(index, index + 1)
    }

    fn loc_of(&self, span: Span) -> Option<Loc> {
        let range = span.to_range()?;
        self.locations.get(range.start.checked_sub(1)?).copied()
    }

    /// Adds the DSL function identified by `key` (its Rust path) unless it is already
    /// in the module, building it with `build`; returns its handle. Callees that `build`
    /// adds land before it, as naga requires.
    pub fn function(
        &mut self,
        key: &'static str,
        name: &str,
        loc: Loc,
        build: impl FnOnce(&mut FnBuilder<'_>),
    ) -> Handle<naga::Function> {
        if let Some(&handle) = self.functions.get(key) {
            return handle;
        }
        if self.in_progress.contains(&key) {
            let chain = self.in_progress.join(" → ");
            self.errors.push(IrError::Lowering {
                function: name.to_owned(),
                loc,
                message: format!(
                    "recursion ({chain} → {key}): shader functions cannot call themselves, \
                     directly or through others; rewrite it as a `for` loop with a constant bound"
                ),
            });
            let span = self.span(loc);
            return self.module.functions.append(
                naga::Function {
                    name: Some(name.to_owned()),
                    ..Default::default()
                },
                span,
            );
        }
        self.in_progress.push(key);
        let mut builder = FnBuilder::new(self, name, None);
        build(&mut builder);
        let result = builder.result_fact.unwrap_or(Fact::Unknown);
        let function = builder.finish();
        self.in_progress.pop();
        let span = self.span(loc);
        let handle = self.module.functions.append(function, span);
        self.functions.insert(key, handle);
        self.result_facts.insert(handle, result);
        handle
    }

    /// The function `key` built for arguments known to be `arg_facts`: with the guards
    /// those facts already satisfy left out (`ir::facts`). Built once per distinct set
    /// of facts; where the facts change nothing, this is the function [`Self::function`]
    /// builds.
    pub fn function_for(
        &mut self,
        key: &'static str,
        name: &str,
        loc: Loc,
        arg_facts: Vec<Fact>,
        build: impl FnOnce(&mut FnBuilder<'_>),
    ) -> Callee {
        let generic = |mb: &Self, handle| Callee {
            handle,
            result: mb
                .result_facts
                .get(&handle)
                .copied()
                .unwrap_or(Fact::Unknown),
            specialized: false,
        };
        if arg_facts.iter().all(|f| *f == Fact::Unknown) {
            let handle = self.function(key, name, loc, build);
            return generic(self, handle);
        }
        let fact_key = (key, arg_facts.iter().map(|f| f.key()).collect::<Vec<_>>());
        if let Some(&callee) = self.specialized.get(&fact_key) {
            return callee;
        }
        if self.in_progress.contains(&key) {
            // Recursion: the plain build reports it.
            let handle = self.function(key, name, loc, build);
            return generic(self, handle);
        }
        self.in_progress.push(key);
        let mut builder = FnBuilder::new(self, name, None);
        builder.arg_facts = arg_facts;
        build(&mut builder);
        let (folded, result) = (builder.folded, builder.result_fact.unwrap_or(Fact::Unknown));
        let function = builder.finish();
        self.in_progress.pop();
        let existing = self.functions.get(key).copied();
        let callee = match (folded, existing) {
            // The facts changed nothing: the plain function serves.
            (false, Some(handle)) => Callee {
                handle,
                result,
                specialized: false,
            },
            (false, None) => {
                let span = self.span(loc);
                let handle = self.module.functions.append(function, span);
                self.functions.insert(key, handle);
                Callee {
                    handle,
                    result,
                    specialized: false,
                }
            }
            (true, _) => {
                let span = self.span(loc);
                Callee {
                    handle: self.module.functions.append(function, span),
                    result,
                    specialized: true,
                }
            }
        };
        self.specialized.insert(fact_key, callee);
        callee
    }

    /// Adds an entry point for `stage` named `name`, built by `build`.
    pub fn entry_point(
        &mut self,
        name: &str,
        stage: ShaderStage,
        build: impl FnOnce(&mut FnBuilder<'_>),
    ) {
        let known = self
            .module
            .entry_points
            .iter()
            .find(|e| e.name == name)
            .map(|e| e.stage);
        if known == Some(stage) {
            // The same entry point added again: the one there.
            return;
        }
        let mut builder = FnBuilder::new(self, name, Some(stage));
        build(&mut builder);
        let function = builder.finish();
        if let Some(known) = known {
            // Another stage's entry point of the same name: targets name entry points
            // without their stage, so one of the two would be lost.
            let loc =
                self.first_location(&function)
                    .unwrap_or(Loc::new(file!(), line!(), column!()));
            self.errors.push(IrError::Lowering {
                function: name.to_owned(),
                loc,
                message: format!(
                    "a {known:?} entry point `{name}` is already in the module, and targets name entry points without their stage; rename one of them"
                ),
            });
            return;
        }
        self.module.entry_points.push(naga::EntryPoint {
            name: name.to_owned(),
            stage,
            early_depth_test: None,
            workgroup_size: [0; 3],
            workgroup_size_overrides: None,
            function,
            mesh_info: None,
            task_payload: None,
            incoming_ray_payload: None,
        });
    }

    /// A resource global at (`group`, `binding`), shared by every function that names it.
    #[allow(
        clippy::too_many_arguments,
        reason = "a global is all of these; the call sites name each"
    )]
    pub(crate) fn global(
        &mut self,
        name: &str,
        space: naga::AddressSpace,
        ty: Handle<Type>,
        group: u32,
        binding: u32,
        function: &str,
        loc: Loc,
    ) -> Handle<naga::GlobalVariable> {
        if let Some(&handle) = self.globals.get(&(group, binding)) {
            // Two parameters of a pass's entry points at one slot are one resource: the
            // same kind of binding, of the same type.
            let known = &self.module.global_variables[handle];
            if known.ty != ty || known.space != space {
                let type_name = |t: Handle<Type>| {
                    self.module.types[t]
                        .name
                        .clone()
                        .unwrap_or_else(|| format!("{:?}", self.module.types[t].inner))
                };
                let message = format!(
                    "`{name}` at @group({group}) @binding({binding}) is a `{}`, but `{}` of another entry point of the pass is bound there as a `{}`; give one of them another binding, or the same type",
                    type_name(ty),
                    known.name.as_deref().unwrap_or("?"),
                    type_name(known.ty),
                );
                self.errors.push(IrError::Lowering {
                    function: function.to_owned(),
                    loc,
                    message,
                });
            }
            return handle;
        }
        let span = self.span(loc);
        let handle = self.module.global_variables.append(
            naga::GlobalVariable {
                name: Some(name.to_owned()),
                space,
                binding: Some(naga::ResourceBinding { group, binding }),
                ty,
                init: None,
                memory_decorations: naga::MemoryDecorations::empty(),
            },
            span,
        );
        self.globals.insert((group, binding), handle);
        handle
    }

    /// The Rust path of every function built so far (`toon_core::shading::halftone`), by
    /// its name in the module: what file headers name as a pass's sources. A function
    /// built again for its arguments' facts has the path of the one it copies.
    pub fn source_paths(&self) -> HashMap<String, &'static str> {
        let named = |handle: Handle<naga::Function>| self.module.functions[handle].name.clone();
        let generic = self.functions.iter().map(|(&path, &h)| (path, h));
        let copies = self
            .specialized
            .iter()
            .map(|((path, _), c)| (*path, c.handle));
        generic
            .chain(copies)
            .filter_map(|(path, h)| Some((named(h)?, path)))
            .collect()
    }

    /// The finished module, after naga's validator accepted it. Errors name the Rust
    /// lines of the constructs involved.
    pub fn finish(self) -> Result<naga::Module, IrError> {
        self.finish_declared().map(|(module, _)| module)
    }

    /// [`Self::finish`], with what the source declared besides the IR.
    pub fn finish_declared(self) -> Result<(naga::Module, declare::Declarations), IrError> {
        if let Some(error) = self.errors.first() {
            return Err(error.clone());
        }
        self.validate()?;
        Ok((self.module, self.declarations))
    }

    /// Runs naga's validator over the module as built so far.
    pub fn validate(&self) -> Result<naga::valid::ModuleInfo, IrError> {
        validate(&self.module, naga::valid::Capabilities::default())
            .map_err(|error| {
                let mut locations: Vec<(Loc, String)> = error
                    .spans()
                    .filter_map(|(span, label)| Some((self.loc_of(*span)?, label.clone())))
                    .collect();
                if locations.is_empty() {
                    // naga gives an entry point's interface errors (a missing position, a
                    // location used twice, a builtin of the wrong type) no span: name the
                    // function by where its first parameter or statement was written.
                    locations.extend(self.fallback_location(error.as_inner()));
                }
                let message = error_chain(error.as_inner());
                IrError::Validation { message, locations }
            })
            .and_then(
                |info| match uniformity::breaches(&self.module, &info).first() {
                    None => Ok(info),
                    Some(breach) => {
                        let (loc, message) = uniformity::describe(breach, |span| self.loc_of(span));
                        Err(IrError::Lowering {
                            function: breach.function.clone(),
                            loc: loc.unwrap_or(Loc::new(file!(), line!(), column!())),
                            message,
                        })
                    }
                },
            )
    }

    /// The Rust location of the function or entry point a validation error is about:
    /// the first of its expressions that has one.
    fn fallback_location(&self, error: &naga::valid::ValidationError) -> Option<(Loc, String)> {
        use naga::valid::ValidationError;
        let (function, what) = match error {
            ValidationError::EntryPoint { name, .. } => (
                &self
                    .module
                    .entry_points
                    .iter()
                    .find(|e| &e.name == name)?
                    .function,
                format!("the entry point `{name}`"),
            ),
            ValidationError::Function { handle, name, .. } => (
                self.module.functions.try_get(*handle).ok()?,
                format!("the function `{name}`"),
            ),
            _ => return None,
        };
        self.first_location(function).map(|loc| (loc, what))
    }

    /// Where the first of `function`'s expressions that has a Rust location was written.
    fn first_location(&self, function: &naga::Function) -> Option<Loc> {
        function
            .expressions
            .iter()
            .find_map(|(handle, _)| self.loc_of(function.expressions.get_span(handle)))
    }
}

/// A function as a call site gets it from [`ModuleBuilder::function_for`].
#[derive(Clone, Copy, Debug)]
pub struct Callee {
    /// The function to call.
    pub handle: Handle<naga::Function>,
    /// What its result is known to be.
    pub result: Fact,
    /// Whether it was built for the call's facts (and so differs from the plain one).
    pub specialized: bool,
}

/// A struct declared to the DSL (`#[derive(ShaderIo)]` or `#[derive(Uniform)]`).
pub trait ShaderStruct: ShaderType {
    /// The struct's members in declaration order.
    const MEMBERS: &'static [MemberInfo];
    /// The struct's Rust name (kept in every target).
    const NAME: &'static str;
}

/// A `#[shader]` function as the macro registers it, so tools and tests can reach every
/// shader function linked into a program.
pub struct RegisteredShader {
    /// The function's Rust path.
    pub path: &'static str,
    /// Its name in the IR (the last segment of `path`).
    pub name: &'static str,
    /// Whether it is declared `#[shader(highp)]`: kept at `highp`, with everything it
    /// calls, where GLSL ES is written with a `mediump` default.
    pub highp: bool,
    /// Builds its standalone module.
    pub try_module: fn() -> Result<naga::Module, IrError>,
}

inventory::collect!(RegisteredShader);

/// Every `#[shader]` function linked into this program, sorted by path.
pub fn registered_shaders() -> Vec<&'static RegisteredShader> {
    let mut all: Vec<_> = inventory::iter::<RegisteredShader>.into_iter().collect();
    all.sort_by_key(|s| s.path);
    all
}
