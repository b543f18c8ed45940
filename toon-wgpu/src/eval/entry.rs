//! The module an evaluation runs: the function as its `ir` builds it, its signature
//! checked, and generated entry points around it that read the arguments from a
//! storage buffer, call it and write the result out.
//!
//! The entry points are plain naga IR appended to the validated module, not DSL code:
//! they need storage buffers, `arrayLength` and bitcasts, which shader functions do not
//! have, and they must call the function exactly as it was built.
//!
//! A DSL entry point is evaluated the same way: [`build_entry`] takes its function out
//! of the module's entry points into its functions (stage-input and result bindings
//! dropped, since the harness passes and reads those values itself) and rebinds its
//! resource globals (uniform blocks, textures, samplers) to the harness's group 0 from
//! [`FIRST_HANDLE_BINDING`] up, remembering the slot each declared. Its body is
//! untouched, so what runs is what the exporters write.

use toon_core::ir::ModuleBuilder;
use toon_core::naga::{
    self, AddressSpace, BinaryOperator as Op, Expression, Handle, Literal, ScalarKind, ShaderStage,
    Span, Statement, StorageAccess, TypeInner,
};

use super::error::EvalError;
use super::values::{signature, ValueType};
use super::ShaderFn;

/// The compute entry point's name.
pub(crate) const COMPUTE_ENTRY: &str = "toon_eval_compute";
/// The vertex entry point's name (a full-screen triangle).
pub(crate) const VERTEX_ENTRY: &str = "toon_eval_vertex";
/// The fragment entry point's name.
pub(crate) const FRAGMENT_ENTRY: &str = "toon_eval_fragment";
/// Invocations per compute workgroup.
pub(crate) const WORKGROUP: u32 = 64;

/// Bindings in group 0: packed arguments (a storage buffer for compute, a texture for
/// the fragment pass), packed results (compute only), then one binding per texture or
/// sampler parameter in parameter order.
pub(crate) const INPUT_BINDING: u32 = 0;
pub(crate) const OUTPUT_BINDING: u32 = 1;
pub(crate) const FIRST_HANDLE_BINDING: u32 = 2;

/// One parameter of the evaluated function.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct Param {
    /// Its name in the Rust source.
    pub(crate) name: String,
    pub(crate) kind: ParamKind,
    /// Its naga type in the module.
    pub(crate) ty: Handle<naga::Type>,
}

/// What a parameter takes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum ParamKind {
    /// A value, packed per invocation.
    Value(ValueType),
    /// A `texture_2d<f32>`, bound once per batch.
    Texture,
    /// A filtering `sampler`, bound once per batch.
    Sampler,
}

/// A resource an entry point binds (a `#[uniform]`, `#[texture]` or `#[sampler]`
/// parameter), at the binding it declares.
#[derive(Clone, Debug)]
pub(crate) struct Resource {
    /// The parameter's name.
    pub(crate) name: String,
    /// The group and binding the source declares.
    pub(crate) group: u32,
    pub(crate) binding: u32,
    pub(crate) kind: ResourceKind,
}

/// What a [`Resource`] is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum ResourceKind {
    /// A `var<uniform>` of this type.
    Uniform(ValueType),
    Texture,
    Sampler,
}

impl ResourceKind {
    pub(crate) fn describe(&self) -> String {
        match self {
            ResourceKind::Uniform(ty) => format!("a uniform block `{}`", ty.wgsl()),
            ResourceKind::Texture => "a texture_2d<f32>".to_owned(),
            ResourceKind::Sampler => "a sampler".to_owned(),
        }
    }
}

/// What the function takes and returns.
#[derive(Clone, Debug)]
pub(crate) struct Signature {
    /// The function's name in the module.
    pub(crate) name: String,
    pub(crate) params: Vec<Param>,
    pub(crate) result: ValueType,
    /// Whether the function can only run in a fragment shader (derivatives, or
    /// sampling with an implicit level).
    pub(crate) fragment_only: bool,
    /// The entry point's resources, in the order their globals are bound from
    /// [`FIRST_HANDLE_BINDING`] up (empty for a function).
    pub(crate) resources: Vec<Resource>,
}

impl Signature {
    /// The value parameters, in order.
    pub(crate) fn values(&self) -> Vec<ValueType> {
        self.params
            .iter()
            .filter_map(|p| match &p.kind {
                ParamKind::Value(t) => Some(t.clone()),
                _ => None,
            })
            .collect()
    }

    /// The value parameters' names, in order.
    pub(crate) fn value_names(&self) -> Vec<&str> {
        self.params
            .iter()
            .filter(|p| matches!(p.kind, ParamKind::Value(_)))
            .map(|p| p.name.as_str())
            .collect()
    }

    /// The texture and sampler parameters, in order.
    pub(crate) fn handles(&self) -> Vec<ParamKind> {
        self.params
            .iter()
            .filter(|p| !matches!(p.kind, ParamKind::Value(_)))
            .map(|p| p.kind.clone())
            .collect()
    }

    /// Words per packed argument record: at least one, because a storage binding
    /// cannot be empty.
    pub(crate) fn input_stride(&self) -> u32 {
        (self.values().iter().map(|t| t.words()).sum::<usize>() as u32).max(1)
    }

    /// The value part of the signature, as messages show it.
    pub(crate) fn describe(&self) -> String {
        let params: Vec<String> = self.values().iter().map(|t| t.wgsl()).collect();
        signature(&params, &self.result.wgsl())
    }
}

/// The validated module holding the function, and where it is.
pub(crate) struct Built {
    pub(crate) module: naga::Module,
    pub(crate) function: Handle<naga::Function>,
    pub(crate) signature: Signature,
}

/// Builds `function` into a module of its own and reads its signature.
pub(crate) fn build(function: ShaderFn) -> Result<Built, EvalError> {
    let mut mb = ModuleBuilder::new();
    let handle = function(&mut mb);
    let module = mb.finish()?;
    let name = function_name(&module, handle);
    if let Some((_, var)) = module.global_variables.iter().next() {
        let binding = var.binding.unwrap_or(naga::ResourceBinding {
            group: 0,
            binding: 0,
        });
        return Err(EvalError::UsesGlobal {
            function: name,
            global: var.name.clone().unwrap_or_default(),
            group: binding.group,
            binding: binding.binding,
        });
    }
    finish(module, handle, Vec::new())
}

/// Builds the entry point `build` adds into a module of its own, as a function: its
/// stage-input bindings dropped (the harness passes those values as arguments) and its
/// resources rebound to the harness's bindings from [`FIRST_HANDLE_BINDING`] up.
pub(crate) fn build_entry(
    build: impl FnOnce(&mut ModuleBuilder),
    stage: ShaderStage,
) -> Result<Built, EvalError> {
    let mut mb = ModuleBuilder::new();
    build(&mut mb);
    let mut module = mb.finish()?;
    let names: Vec<String> = module.entry_points.iter().map(|e| e.name.clone()).collect();
    if names.len() != 1 {
        return Err(EvalError::NotAnEntryPoint {
            stage: stage_name(stage),
            found: if names.is_empty() {
                "no entry point".to_owned()
            } else {
                format!("the entry points `{}`", names.join("`, `"))
            },
        });
    }
    let entry = module.entry_points.remove(0);
    if entry.stage != stage {
        return Err(EvalError::WrongStage {
            function: entry.name,
            expected: stage_name(stage),
            actual: stage_name(entry.stage),
        });
    }
    let mut function = entry.function;
    function.name = Some(entry.name.clone());
    for argument in &mut function.arguments {
        argument.binding = None;
    }
    if let Some(result) = &mut function.result {
        result.binding = None;
    }
    let handle = module.functions.append(function, Span::UNDEFINED);
    let mut resources = Vec::new();
    for (global, var) in module.global_variables.iter() {
        let name = var.name.clone().unwrap_or_default();
        let declared = var.binding.unwrap_or(naga::ResourceBinding {
            group: 0,
            binding: 0,
        });
        let inner = &module.types[var.ty].inner;
        let kind = match var.space {
            AddressSpace::Uniform => match ValueType::of(&module, var.ty) {
                Some(ty) => ResourceKind::Uniform(ty),
                None => return Err(unsupported(&entry.name, &name, inner)),
            },
            AddressSpace::Handle if is_texture(inner) => ResourceKind::Texture,
            AddressSpace::Handle if matches!(inner, TypeInner::Sampler { comparison: false }) => {
                ResourceKind::Sampler
            }
            _ => return Err(unsupported(&entry.name, &name, inner)),
        };
        resources.push((
            global,
            Resource {
                name,
                group: declared.group,
                binding: declared.binding,
                kind,
            },
        ));
    }
    for (i, (global, _)) in resources.iter().enumerate() {
        module.global_variables[*global].binding = Some(naga::ResourceBinding {
            group: 0,
            binding: FIRST_HANDLE_BINDING + i as u32,
        });
    }
    let resources = resources.into_iter().map(|(_, r)| r).collect();
    finish(module, handle, resources)
}
/// Validates `module` and reads the signature of `handle`.
fn finish(
    module: naga::Module,
    handle: Handle<naga::Function>,
    resources: Vec<Resource>,
) -> Result<Built, EvalError> {
    let name = function_name(&module, handle);
    let info = validate(&module).map_err(|message| {
        // The module validated in `finish`; a second validation with every capability
        // (and, for an entry point, its body as a function) is not expected to fail,
        // but report it rather than panic.
        EvalError::Gpu {
            function: name.clone(),
            source: crate::gpu::GpuError::InvalidModule(message),
        }
    })?;
    let f = &module.functions[handle];
    let mut params = Vec::new();
    for arg in &f.arguments {
        let inner = &module.types[arg.ty].inner;
        let param_name = arg.name.clone().unwrap_or_default();
        let kind = match inner {
            inner if is_texture(inner) => ParamKind::Texture,
            TypeInner::Sampler { comparison: false } => ParamKind::Sampler,
            other => ParamKind::Value(
                ValueType::of(&module, arg.ty)
                    .ok_or_else(|| unsupported(&name, &param_name, other))?,
            ),
        };
        params.push(Param {
            name: param_name,
            kind,
            ty: arg.ty,
        });
    }
    let result = match &f.result {
        Some(result) => {
            let inner = &module.types[result.ty].inner;
            ValueType::of(&module, result.ty).ok_or_else(|| EvalError::UnsupportedType {
                function: name.clone(),
                what: "result".to_owned(),
                ty: format!("{inner:?}"),
            })?
        }
        None => {
            return Err(EvalError::UnsupportedType {
                function: name,
                what: "result".to_owned(),
                ty: "none (the function returns nothing)".to_owned(),
            })
        }
    };
    let fragment_only = !info[handle]
        .available_stages
        .contains(naga::valid::ShaderStages::COMPUTE);
    Ok(Built {
        module,
        function: handle,
        signature: Signature {
            name,
            params,
            result,
            fragment_only,
            resources,
        },
    })
}

fn is_texture(inner: &TypeInner) -> bool {
    matches!(
        inner,
        TypeInner::Image {
            dim: naga::ImageDimension::D2,
            arrayed: false,
            class: naga::ImageClass::Sampled {
                kind: ScalarKind::Float,
                multi: false,
            },
        }
    )
}

fn unsupported(function: &str, parameter: &str, inner: &TypeInner) -> EvalError {
    EvalError::UnsupportedType {
        function: function.to_owned(),
        what: format!("parameter `{parameter}`"),
        ty: format!("{inner:?}"),
    }
}

/// `vertex`, `fragment`, `compute`, as messages name stages.
pub(crate) fn stage_name(stage: ShaderStage) -> &'static str {
    match stage {
        ShaderStage::Vertex => "vertex",
        ShaderStage::Fragment => "fragment",
        ShaderStage::Compute => "compute",
        _ => "other",
    }
}

fn function_name(module: &naga::Module, handle: Handle<naga::Function>) -> String {
    module.functions[handle].name.clone().unwrap_or_default()
}

/// Validates with every capability: what the device accepts is wgpu's to decide.
pub(crate) fn validate(module: &naga::Module) -> Result<naga::valid::ModuleInfo, String> {
    toon_core::ir::validate(module, naga::valid::Capabilities::all())
        .map_err(|e| crate::gpu::error::error_chain(e.as_inner()))
}

/// Adds the compute entry point: invocation `i` reads argument record `i`, calls the
/// function and writes result record `i`; invocations past the last record do nothing
/// (the record count is the result buffer's length over the result's words).
pub(crate) fn add_compute(built: &mut Built) {
    let sig = built.signature.clone();
    let stride_in = sig.input_stride();
    let stride_out = sig.result.words() as u32;
    let result_ty = result_type(built);
    let module = &mut built.module;
    let input = storage_global(
        module,
        "toon_eval_input",
        INPUT_BINDING,
        StorageAccess::LOAD,
    );
    let output = storage_global(
        module,
        "toon_eval_output",
        OUTPUT_BINDING,
        StorageAccess::LOAD | StorageAccess::STORE,
    );
    let handles = handle_globals(module, built.function);
    let uvec3 = vector_type(module, naga::VectorSize::Tri, naga::Scalar::U32);

    let mut b = Body::new(module, COMPUTE_ENTRY);
    b.func.arguments.push(naga::FunctionArgument {
        name: Some("id".to_owned()),
        ty: uvec3,
        binding: Some(naga::Binding::BuiltIn(naga::BuiltIn::GlobalInvocationId)),
    });
    let id = b.expr(Expression::FunctionArgument(0));
    let index = b.expr(Expression::AccessIndex { base: id, index: 0 });
    let output_ptr = b.expr(Expression::GlobalVariable(output));
    let length = b.expr(Expression::ArrayLength(output_ptr));
    let count = b.binary(Op::Divide, length, lit(stride_out));
    let past_end = b.binary(Op::GreaterEqual, index, count);
    let mut exit = naga::Block::new();
    exit.push(Statement::Return { value: None }, Span::UNDEFINED);
    b.push(Statement::If {
        condition: past_end,
        accept: exit,
        reject: naga::Block::new(),
    });
    let input_ptr = b.expr(Expression::GlobalVariable(input));
    let record = b.binary(Op::Multiply, index, lit(stride_in));
    let mut load_word = |b: &mut Body, k: u32| {
        let at = b.binary(Op::Add, record, lit(k));
        let pointer = b.expr(Expression::Access {
            base: input_ptr,
            index: at,
        });
        b.expr(Expression::Load { pointer })
    };
    let result = call(&mut b, built.function, &sig, &handles, &mut load_word);
    let base = b.binary(Op::Multiply, index, lit(stride_out));
    for (k, word) in to_words(&mut b, result, result_ty).into_iter().enumerate() {
        let at = b.binary(Op::Add, base, lit(k as u32));
        let pointer = b.expr(Expression::Access {
            base: output_ptr,
            index: at,
        });
        b.push(Statement::Store {
            pointer,
            value: word,
        });
    }
    let function = b.finish();
    push_entry(module, COMPUTE_ENTRY, ShaderStage::Compute, function);
}

/// Adds the vertex entry point (a triangle covering the target, from the vertex index)
/// and the fragment entry point, which runs the function on the arguments of its own
/// pixel and stores the result's words in a storage buffer, at the pixel's record
/// (quad `(y / 2) * per_row + x / 2`, lane `(y % 2) * 2 + x % 2`), so they come back bit
/// for bit whatever their size. Pixels past the last record run the function on zero
/// words and store nothing; they are whole quads, and the call is outside the store's
/// condition, so every quad that stores runs in uniform control flow.
///
/// The arguments of the pixel at (x, y) are the texels (x * stride + k, y) of an
/// `R32Uint` texture, k counting the record's words. They come from a texture rather
/// than a storage buffer because of helper invocations: the driver splits the
/// full-screen triangle at the viewport (llvmpipe clips it into two), and the lanes of
/// a quad on the seam that belong to the other triangle run as helpers, which must
/// still read their own arguments for the derivatives to be right. llvmpipe returns 0
/// for storage-buffer loads in helper lanes; texel loads run in every lane, as
/// implicit-level sampling needs them to.
pub(crate) fn add_quads(built: &mut Built, per_row: u32) {
    let sig = built.signature.clone();
    let stride = sig.input_stride() as i32;
    let stride_out = sig.result.words() as u32;
    let result_ty = result_type(built);
    let module = &mut built.module;
    add_vertex(module);
    let output = storage_global(
        module,
        "toon_eval_output",
        OUTPUT_BINDING,
        StorageAccess::LOAD | StorageAccess::STORE,
    );
    let texel_words = module.types.insert(
        naga::Type {
            name: None,
            inner: TypeInner::Image {
                dim: naga::ImageDimension::D2,
                arrayed: false,
                class: naga::ImageClass::Sampled {
                    kind: ScalarKind::Uint,
                    multi: false,
                },
            },
        },
        Span::UNDEFINED,
    );
    let input = module.global_variables.append(
        naga::GlobalVariable {
            name: Some("toon_eval_input".to_owned()),
            space: AddressSpace::Handle,
            binding: Some(naga::ResourceBinding {
                group: 0,
                binding: INPUT_BINDING,
            }),
            ty: texel_words,
            init: None,
            memory_decorations: naga::MemoryDecorations::empty(),
        },
        Span::UNDEFINED,
    );
    let handles = handle_globals(module, built.function);
    let vec4 = vector_type(module, naga::VectorSize::Quad, naga::Scalar::F32);
    let ivec2 = vector_type(module, naga::VectorSize::Bi, naga::Scalar::I32);

    let mut b = Body::new(module, FRAGMENT_ENTRY);
    b.func.arguments.push(naga::FunctionArgument {
        name: Some("position".to_owned()),
        ty: vec4,
        binding: Some(naga::Binding::BuiltIn(naga::BuiltIn::Position {
            invariant: false,
        })),
    });
    let position = b.expr(Expression::FunctionArgument(0));
    let pixel = |b: &mut Body, axis| {
        let coordinate = b.expr(Expression::AccessIndex {
            base: position,
            index: axis,
        });
        b.expr(Expression::As {
            expr: coordinate,
            kind: ScalarKind::Sint,
            convert: Some(4),
        })
    };
    let x = pixel(&mut b, 0);
    let y = pixel(&mut b, 1);
    let first = b.binary(Op::Multiply, x, Literal::I32(stride));
    let image = b.expr(Expression::GlobalVariable(input));
    let level = b.expr(Expression::Literal(Literal::I32(0)));
    let mut load_word = |b: &mut Body, k: u32| {
        let column = b.binary(Op::Add, first, Literal::I32(k as i32));
        let coordinate = b.expr(Expression::Compose {
            ty: ivec2,
            components: vec![column, y],
        });
        let texel = b.expr(Expression::ImageLoad {
            image,
            coordinate,
            array_index: None,
            sample: None,
            level: Some(level),
        });
        b.expr(Expression::AccessIndex {
            base: texel,
            index: 0,
        })
    };
    let result = call(&mut b, built.function, &sig, &handles, &mut load_word);
    let words = to_words(&mut b, result, result_ty);
    // The record: ((y / 2) * per_row + x / 2) * 4 + (y % 2) * 2 + x % 2.
    let ux = b.expr(Expression::As {
        expr: x,
        kind: ScalarKind::Uint,
        convert: Some(4),
    });
    let uy = b.expr(Expression::As {
        expr: y,
        kind: ScalarKind::Uint,
        convert: Some(4),
    });
    let qx = b.binary(Op::Divide, ux, lit(2));
    let qy = b.binary(Op::Divide, uy, lit(2));
    let row = b.binary(Op::Multiply, qy, lit(per_row));
    let quad = b.binary(Op::Add, row, qx);
    let quad_first = b.binary(Op::Multiply, quad, lit(4));
    let lx = b.binary(Op::Modulo, ux, lit(2));
    let ly = b.binary(Op::Modulo, uy, lit(2));
    let ly2 = b.binary(Op::Multiply, ly, lit(2));
    let lane = b.binary(Op::Add, ly2, lx);
    let record = b.binary(Op::Add, quad_first, lane);
    let output_ptr = b.expr(Expression::GlobalVariable(output));
    let length = b.expr(Expression::ArrayLength(output_ptr));
    let count = b.binary(Op::Divide, length, lit(stride_out));
    let inside = b.binary(Op::Less, record, count);
    let base = b.binary(Op::Multiply, record, lit(stride_out));
    let accept = b.nested(|b| {
        for (k, word) in words.into_iter().enumerate() {
            let at = b.binary(Op::Add, base, lit(k as u32));
            let pointer = b.expr(Expression::Access {
                base: output_ptr,
                index: at,
            });
            b.push(Statement::Store {
                pointer,
                value: word,
            });
        }
    });
    b.push(Statement::If {
        condition: inside,
        accept,
        reject: naga::Block::new(),
    });
    let function = b.finish();
    push_entry(module, FRAGMENT_ENTRY, ShaderStage::Fragment, function);
}

/// The function's result type (the signature check found it has one).
fn result_type(built: &Built) -> Handle<naga::Type> {
    built.module.functions[built.function]
        .result
        .as_ref()
        .expect("the signature has a result")
        .ty
}

fn vector_type(
    module: &mut naga::Module,
    size: naga::VectorSize,
    scalar: naga::Scalar,
) -> Handle<naga::Type> {
    module.types.insert(
        naga::Type {
            name: None,
            inner: TypeInner::Vector { size, scalar },
        },
        Span::UNDEFINED,
    )
}

/// `@vertex fn(@builtin(vertex_index) i) -> @builtin(position)`: (-1, -1), (3, -1),
/// (-1, 3) for i = 0, 1, 2, one triangle over the whole target.
fn add_vertex(module: &mut naga::Module) {
    let u32_ty = scalar_type(module, naga::Scalar::U32);
    let vec4 = vector_type(module, naga::VectorSize::Quad, naga::Scalar::F32);
    let mut b = Body::new(module, VERTEX_ENTRY);
    b.func.arguments.push(naga::FunctionArgument {
        name: Some("index".to_owned()),
        ty: u32_ty,
        binding: Some(naga::Binding::BuiltIn(naga::BuiltIn::VertexIndex)),
    });
    b.func.result = Some(naga::FunctionResult {
        ty: vec4,
        binding: Some(naga::Binding::BuiltIn(naga::BuiltIn::Position {
            invariant: false,
        })),
    });
    let index = b.expr(Expression::FunctionArgument(0));
    let far = b.expr(Expression::Literal(Literal::F32(3.0)));
    let near = b.expr(Expression::Literal(Literal::F32(-1.0)));
    let corner = |b: &mut Body, which| {
        let is = b.binary(Op::Equal, index, lit(which));
        b.expr(Expression::Select {
            condition: is,
            accept: far,
            reject: near,
        })
    };
    let x = corner(&mut b, 1);
    let y = corner(&mut b, 2);
    let z = b.expr(Expression::Literal(Literal::F32(0.0)));
    let w = b.expr(Expression::Literal(Literal::F32(1.0)));
    let position = b.expr(Expression::Compose {
        ty: vec4,
        components: vec![x, y, z, w],
    });
    b.push(Statement::Return {
        value: Some(position),
    });
    let function = b.finish();
    push_entry(module, VERTEX_ENTRY, ShaderStage::Vertex, function);
}

/// Calls the function on the argument words `load_word` gives (word `k` of this
/// invocation's record), with the handle globals in parameter order; returns its
/// result.
fn call(
    b: &mut Body,
    function: Handle<naga::Function>,
    sig: &Signature,
    handles: &[Handle<naga::GlobalVariable>],
    load_word: &mut dyn FnMut(&mut Body, u32) -> Handle<Expression>,
) -> Handle<Expression> {
    let mut offset = 0u32;
    let mut handles = handles.iter();
    let mut arguments = Vec::new();
    for param in &sig.params {
        let argument = match &param.kind {
            ParamKind::Value(_) => {
                let mut next = |b: &mut Body| {
                    let word = load_word(b, offset);
                    offset += 1;
                    word
                };
                from_words(b, param.ty, &mut next)
            }
            ParamKind::Texture | ParamKind::Sampler => {
                let global = *handles.next().expect("one global per handle parameter");
                b.expr(Expression::GlobalVariable(global))
            }
        };
        arguments.push(argument);
    }
    let result = b.expr(Expression::CallResult(function));
    b.push(Statement::Call {
        function,
        arguments,
        result: Some(result),
    });
    result
}

/// A value of the naga type `ty` from the `u32` words `next` gives in order
/// (bitcasts; `bool` is `word != 0`; vectors by component, matrices by column, structs
/// by member), the order [`ValueType::word_offsets`] lists them in.
fn from_words(
    b: &mut Body,
    ty: Handle<naga::Type>,
    next: &mut dyn FnMut(&mut Body) -> Handle<Expression>,
) -> Handle<Expression> {
    let scalar = |b: &mut Body, scalar: naga::Scalar, next: &mut dyn FnMut(&mut Body) -> _| {
        let word = next(b);
        match scalar.kind {
            ScalarKind::Uint => word,
            ScalarKind::Bool => b.binary(Op::NotEqual, word, lit(0)),
            kind => b.expr(Expression::As {
                expr: word,
                kind,
                convert: None,
            }),
        }
    };
    match b.module.types[ty].inner.clone() {
        TypeInner::Scalar(s) => scalar(b, s, next),
        TypeInner::Vector { size, scalar: s } => {
            let components = (0..size as u32).map(|_| scalar(b, s, next)).collect();
            b.expr(Expression::Compose { ty, components })
        }
        TypeInner::Matrix {
            columns,
            rows,
            scalar: s,
        } => {
            let column_ty = vector_type(b.module, rows, s);
            let components = (0..columns as u32)
                .map(|_| {
                    let components = (0..rows as u32).map(|_| scalar(b, s, next)).collect();
                    b.expr(Expression::Compose {
                        ty: column_ty,
                        components,
                    })
                })
                .collect();
            b.expr(Expression::Compose { ty, components })
        }
        TypeInner::Struct { members, .. } => {
            let components = members.iter().map(|m| from_words(b, m.ty, next)).collect();
            b.expr(Expression::Compose { ty, components })
        }
        other => unreachable!("the signature check admits no {other:?}"),
    }
}

/// The `u32` words of `value`, of the naga type `ty`, in [`from_words`]'s order
/// (bitcasts; `bool` is 1 or 0).
fn to_words(
    b: &mut Body,
    value: Handle<Expression>,
    ty: Handle<naga::Type>,
) -> Vec<Handle<Expression>> {
    let scalar = |b: &mut Body, value, scalar: naga::Scalar| match scalar.kind {
        ScalarKind::Uint => value,
        ScalarKind::Bool => {
            let accept = u32_expr(b, 1);
            let reject = u32_expr(b, 0);
            b.expr(Expression::Select {
                condition: value,
                accept,
                reject,
            })
        }
        _ => b.expr(Expression::As {
            expr: value,
            kind: ScalarKind::Uint,
            convert: None,
        }),
    };
    let access = |b: &mut Body, base, index| b.expr(Expression::AccessIndex { base, index });
    match b.module.types[ty].inner.clone() {
        TypeInner::Scalar(s) => vec![scalar(b, value, s)],
        TypeInner::Vector { size, scalar: s } => (0..size as u32)
            .map(|k| {
                let component = access(b, value, k);
                scalar(b, component, s)
            })
            .collect(),
        TypeInner::Matrix {
            columns,
            rows,
            scalar: s,
        } => {
            let mut words = Vec::new();
            for c in 0..columns as u32 {
                let column = access(b, value, c);
                for r in 0..rows as u32 {
                    let component = access(b, column, r);
                    words.push(scalar(b, component, s));
                }
            }
            words
        }
        TypeInner::Struct { members, .. } => {
            let mut words = Vec::new();
            for (i, m) in members.iter().enumerate() {
                let member = access(b, value, i as u32);
                words.extend(to_words(b, member, m.ty));
            }
            words
        }
        other => unreachable!("the signature check admits no {other:?}"),
    }
}

fn scalar_type(module: &mut naga::Module, scalar: naga::Scalar) -> Handle<naga::Type> {
    module.types.insert(
        naga::Type {
            name: None,
            inner: TypeInner::Scalar(scalar),
        },
        Span::UNDEFINED,
    )
}

/// `var<storage, access> name: array<u32>` at group 0.
fn storage_global(
    module: &mut naga::Module,
    name: &str,
    binding: u32,
    access: StorageAccess,
) -> Handle<naga::GlobalVariable> {
    let word = scalar_type(module, naga::Scalar::U32);
    let array = module.types.insert(
        naga::Type {
            name: None,
            inner: TypeInner::Array {
                base: word,
                size: naga::ArraySize::Dynamic,
                stride: 4,
            },
        },
        Span::UNDEFINED,
    );
    module.global_variables.append(
        naga::GlobalVariable {
            name: Some(name.to_owned()),
            space: AddressSpace::Storage { access },
            binding: Some(naga::ResourceBinding { group: 0, binding }),
            ty: array,
            init: None,
            memory_decorations: naga::MemoryDecorations::empty(),
        },
        Span::UNDEFINED,
    )
}

/// One handle global per texture or sampler parameter of `function`, in order, at
/// bindings from [`FIRST_HANDLE_BINDING`] up.
fn handle_globals(
    module: &mut naga::Module,
    function: Handle<naga::Function>,
) -> Vec<Handle<naga::GlobalVariable>> {
    let handle_args: Vec<(String, Handle<naga::Type>)> = module.functions[function]
        .arguments
        .iter()
        .filter(|a| {
            matches!(
                module.types[a.ty].inner,
                TypeInner::Image { .. } | TypeInner::Sampler { .. }
            )
        })
        .map(|a| (a.name.clone().unwrap_or_default(), a.ty))
        .collect();
    handle_args
        .into_iter()
        .enumerate()
        .map(|(i, (name, ty))| {
            module.global_variables.append(
                naga::GlobalVariable {
                    name: Some(format!("toon_eval_{name}")),
                    space: AddressSpace::Handle,
                    binding: Some(naga::ResourceBinding {
                        group: 0,
                        binding: FIRST_HANDLE_BINDING + i as u32,
                    }),
                    ty,
                    init: None,
                    memory_decorations: naga::MemoryDecorations::empty(),
                },
                Span::UNDEFINED,
            )
        })
        .collect()
}

fn push_entry(module: &mut naga::Module, name: &str, stage: ShaderStage, function: naga::Function) {
    module.entry_points.push(naga::EntryPoint {
        name: name.to_owned(),
        stage,
        early_depth_test: None,
        workgroup_size: if stage == ShaderStage::Compute {
            [WORKGROUP, 1, 1]
        } else {
            [0; 3]
        },
        workgroup_size_overrides: None,
        function,
        mesh_info: None,
        task_payload: None,
        incoming_ray_payload: None,
    });
}

/// A `u32` literal, as the right operand of [`Body::binary`].
fn lit(value: u32) -> Literal {
    Literal::U32(value)
}

fn u32_expr(b: &mut Body, value: u32) -> Handle<Expression> {
    b.expr(Expression::Literal(Literal::U32(value)))
}

/// An entry point's body under construction: each expression that naga wants emitted
/// gets its own `Emit` right where it is appended, so it is in scope from there on.
struct Body<'m> {
    module: &'m mut naga::Module,
    func: naga::Function,
    block: naga::Block,
}

impl<'m> Body<'m> {
    fn new(module: &'m mut naga::Module, name: &str) -> Self {
        Body {
            module,
            func: naga::Function {
                name: Some(name.to_owned()),
                ..Default::default()
            },
            block: naga::Block::new(),
        }
    }

    fn expr(&mut self, expression: Expression) -> Handle<Expression> {
        let emit = !expression.needs_pre_emit() && !matches!(expression, Expression::CallResult(_));
        let handle = self.func.expressions.append(expression, Span::UNDEFINED);
        if emit {
            self.push(Statement::Emit(naga::Range::new_from_bounds(
                handle, handle,
            )));
        }
        handle
    }

    /// `left op literal` or `left op right`.
    fn binary(
        &mut self,
        op: Op,
        left: Handle<Expression>,
        right: impl IntoOperand,
    ) -> Handle<Expression> {
        let right = right.operand(self);
        self.expr(Expression::Binary { op, left, right })
    }

    fn push(&mut self, statement: Statement) {
        self.block.push(statement, Span::UNDEFINED);
    }

    /// The statements `f` pushes, as a block of their own (the body of an `if`).
    fn nested(&mut self, f: impl FnOnce(&mut Self)) -> naga::Block {
        let outer = std::mem::take(&mut self.block);
        f(self);
        std::mem::replace(&mut self.block, outer)
    }

    fn finish(mut self) -> naga::Function {
        if self.func.result.is_none() {
            naga::proc::ensure_block_returns(&mut self.block);
        }
        self.func.body = self.block;
        self.func
    }
}

/// The right operand of [`Body::binary`]: an expression or a literal.
trait IntoOperand {
    fn operand(self, b: &mut Body) -> Handle<Expression>;
}

impl IntoOperand for Handle<Expression> {
    fn operand(self, _: &mut Body) -> Handle<Expression> {
        self
    }
}

impl IntoOperand for Literal {
    fn operand(self, b: &mut Body) -> Handle<Expression> {
        b.expr(Expression::Literal(self))
    }
}
