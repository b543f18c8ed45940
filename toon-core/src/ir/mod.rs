//! Building naga modules from DSL functions.
//!
//! The `#[shader]` macro turns each function body into calls on a [`FnBuilder`]; types
//! are resolved here, where callees already exist (splats for scalar–vector arithmetic,
//! literal types, swizzle widths). Every call carries the Rust [`Loc`] it came from, and
//! each location becomes a naga span, so validation errors name Rust lines.

pub mod demote_f16;
pub mod emulate;
mod error;
mod function;
mod lower;
pub mod prune;
mod types;
mod value;

pub use error::{IrError, Loc};
pub use function::{FnBuilder, Slot};
pub use lower::{BinOp, Lowering, UnOp};
pub use types::{
    align_to, member_offset, struct_layout, struct_type, Layout, MemberInfo, ShaderType,
    UniformBlock, UniformMember,
};
pub use value::{IntoVal, Val};

use naga::valid::{Capabilities, ValidationFlags, Validator};
use naga::{Handle, ShaderStage, Span, Type, TypeInner};
use std::collections::HashMap;

/// Adds a DSL type's naga type to a module: what the macro passes for declared types.
pub type TypeFn = fn(&mut ModuleBuilder) -> Handle<Type>;

/// A naga module under construction, with each DSL function added once.
pub struct ModuleBuilder {
    pub(crate) module: naga::Module,
    functions: HashMap<&'static str, Handle<naga::Function>>,
    in_progress: Vec<&'static str>,
    globals: HashMap<(u32, u32), Handle<naga::GlobalVariable>>,
    locations: Vec<Loc>,
    pub(crate) errors: Vec<IrError>,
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
            in_progress: Vec::new(),
            globals: HashMap::new(),
            locations: Vec::new(),
            errors: Vec::new(),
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
        let function = builder.finish();
        self.in_progress.pop();
        let span = self.span(loc);
        let handle = self.module.functions.append(function, span);
        self.functions.insert(key, handle);
        handle
    }

    /// Adds an entry point for `stage` named `name`, built by `build`.
    pub fn entry_point(
        &mut self,
        name: &str,
        stage: ShaderStage,
        build: impl FnOnce(&mut FnBuilder<'_>),
    ) {
        if self.module.entry_points.iter().any(|e| e.name == name) {
            return;
        }
        let mut builder = FnBuilder::new(self, name, Some(stage));
        build(&mut builder);
        let function = builder.finish();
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
    pub(crate) fn global(
        &mut self,
        name: &str,
        space: naga::AddressSpace,
        ty: Handle<Type>,
        group: u32,
        binding: u32,
        loc: Loc,
    ) -> Handle<naga::GlobalVariable> {
        if let Some(&handle) = self.globals.get(&(group, binding)) {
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

    /// The finished module, after naga's validator accepted it. Errors name the Rust
    /// lines of the constructs involved.
    pub fn finish(self) -> Result<naga::Module, IrError> {
        if let Some(error) = self.errors.first() {
            return Err(error.clone());
        }
        self.validate()?;
        Ok(self.module)
    }

    /// Runs naga's validator over the module as built so far.
    pub fn validate(&self) -> Result<naga::valid::ModuleInfo, IrError> {
        Validator::new(ValidationFlags::all(), Capabilities::default())
            .validate(&self.module)
            .map_err(|error| {
                let locations = error
                    .spans()
                    .filter_map(|(span, label)| Some((self.loc_of(*span)?, label.clone())))
                    .collect();
                let mut message = error.as_inner().to_string();
                let mut source = std::error::Error::source(error.as_inner());
                while let Some(inner) = source {
                    message.push_str(": ");
                    message.push_str(&inner.to_string());
                    source = inner.source();
                }
                IrError::Validation { message, locations }
            })
    }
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
