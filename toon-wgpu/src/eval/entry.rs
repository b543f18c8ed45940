//! The module an evaluation runs: the function as its `ir` builds it, its signature
//! checked, and generated entry points around it that read the arguments from a
//! storage buffer, call it and write the result out.
//!
//! The entry points are plain naga IR appended to the validated module, not DSL code:
//! they need storage buffers, `arrayLength` and bitcasts, which shader functions do not
//! have, and they must call the function exactly as it was built.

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
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Param {
    /// A value, packed per invocation.
    Value(ValueType),
    /// A `texture_2d<f32>`, bound once per batch.
    Texture,
    /// A filtering `sampler`, bound once per batch.
    Sampler,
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
}

impl Signature {
    /// The value parameters, in order.
    pub(crate) fn values(&self) -> Vec<ValueType> {
        self.params
            .iter()
            .filter_map(|p| match p {
                Param::Value(t) => Some(*t),
                _ => None,
            })
            .collect()
    }

    /// The texture and sampler parameters, in order.
    pub(crate) fn handles(&self) -> Vec<Param> {
        self.params
            .iter()
            .filter(|p| !matches!(p, Param::Value(_)))
            .copied()
            .collect()
    }

    /// Words per packed argument record: at least one, because a storage binding
    /// cannot be empty.
    pub(crate) fn input_stride(&self) -> u32 {
        (self.values().iter().map(|t| t.words()).sum::<usize>() as u32).max(1)
    }

    /// The value part of the signature, as messages show it.
    pub(crate) fn describe(&self) -> String {
        let params: Vec<String> = self.values().iter().map(|t| t.wgsl().to_owned()).collect();
        signature(&params, self.result.wgsl())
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
    let info = validate(&module).map_err(|message| {
        // The module validated in `finish`; a second validation with every capability
        // cannot fail, but report it rather than panic.
        EvalError::Gpu {
            function: function_name(&module, handle),
            source: crate::gpu::GpuError::InvalidModule(message),
        }
    })?;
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
    let f = &module.functions[handle];
    let mut params = Vec::new();
    for arg in &f.arguments {
        let inner = &module.types[arg.ty].inner;
        let param = match inner {
            TypeInner::Image {
                dim: naga::ImageDimension::D2,
                arrayed: false,
                class:
                    naga::ImageClass::Sampled {
                        kind: ScalarKind::Float,
                        multi: false,
                    },
            } => Param::Texture,
            TypeInner::Sampler { comparison: false } => Param::Sampler,
            other => Param::Value(ValueType::from_naga(other).ok_or_else(|| {
                EvalError::UnsupportedType {
                    function: name.clone(),
                    what: format!("parameter `{}`", arg.name.clone().unwrap_or_default()),
                    ty: format!("{other:?}"),
                }
            })?),
        };
        params.push(param);
    }
    let result = match &f.result {
        Some(result) => {
            let inner = &module.types[result.ty].inner;
            ValueType::from_naga(inner).ok_or_else(|| EvalError::UnsupportedType {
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
        },
    })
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
    for (k, word) in to_words(&mut b, result, sig.result).into_iter().enumerate() {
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
/// pixel and writes the result's words to an `Rgba32Uint` target, so they come back bit
/// for bit.
///
/// The arguments of the pixel at (x, y) are the texels (x * stride + k, y) of an
/// `R32Uint` texture, k counting the record's words. They come from a texture rather
/// than a storage buffer because of helper invocations: the driver splits the
/// full-screen triangle at the viewport (llvmpipe clips it into two), and the lanes of
/// a quad on the seam that belong to the other triangle run as helpers, which must
/// still read their own arguments for the derivatives to be right. llvmpipe returns 0
/// for storage-buffer loads in helper lanes; texel loads run in every lane, as
/// implicit-level sampling needs them to.
pub(crate) fn add_quads(built: &mut Built) {
    let sig = built.signature.clone();
    let stride = sig.input_stride() as i32;
    let module = &mut built.module;
    add_vertex(module);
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
    let uvec4 = vector_type(module, naga::VectorSize::Quad, naga::Scalar::U32);
    let ivec2 = vector_type(module, naga::VectorSize::Bi, naga::Scalar::I32);

    let mut b = Body::new(module, FRAGMENT_ENTRY);
    b.func.arguments.push(naga::FunctionArgument {
        name: Some("position".to_owned()),
        ty: vec4,
        binding: Some(naga::Binding::BuiltIn(naga::BuiltIn::Position {
            invariant: false,
        })),
    });
    b.func.result = Some(naga::FunctionResult {
        ty: uvec4,
        binding: Some(naga::Binding::Location {
            location: 0,
            interpolation: None,
            sampling: None,
            blend_src: None,
            per_primitive: false,
        }),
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
    let mut words = to_words(&mut b, result, sig.result);
    while words.len() < 4 {
        words.push(u32_expr(&mut b, 0));
    }
    let out = b.expr(Expression::Compose {
        ty: uvec4,
        components: words,
    });
    b.push(Statement::Return { value: Some(out) });
    let function = b.finish();
    push_entry(module, FRAGMENT_ENTRY, ShaderStage::Fragment, function);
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
        let argument = match param {
            Param::Value(ty) => {
                let words: Vec<_> = (0..ty.words() as u32)
                    .map(|k| load_word(b, offset + k))
                    .collect();
                offset += ty.words() as u32;
                from_words(b, &words, *ty)
            }
            Param::Texture | Param::Sampler => {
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

/// A value of type `ty` from its `u32` words (bitcasts; `bool` is `word != 0`).
fn from_words(b: &mut Body, words: &[Handle<Expression>], ty: ValueType) -> Handle<Expression> {
    let float = |b: &mut Body, word| {
        b.expr(Expression::As {
            expr: word,
            kind: ScalarKind::Float,
            convert: None,
        })
    };
    match ty {
        ValueType::U32 => words[0],
        ValueType::I32 => b.expr(Expression::As {
            expr: words[0],
            kind: ScalarKind::Sint,
            convert: None,
        }),
        ValueType::Bool => b.binary(Op::NotEqual, words[0], lit(0)),
        ValueType::F32 => float(b, words[0]),
        ValueType::Vec2 | ValueType::Vec3 | ValueType::Vec4 => {
            let components = words.iter().map(|&w| float(b, w)).collect();
            let ty = b.module.types.insert(
                naga::Type {
                    name: None,
                    inner: ty.naga(),
                },
                Span::UNDEFINED,
            );
            b.expr(Expression::Compose { ty, components })
        }
    }
}

/// The `u32` words of `value` (bitcasts; `bool` is 1 or 0).
fn to_words(b: &mut Body, value: Handle<Expression>, ty: ValueType) -> Vec<Handle<Expression>> {
    let bits = |b: &mut Body, scalar| {
        b.expr(Expression::As {
            expr: scalar,
            kind: ScalarKind::Uint,
            convert: None,
        })
    };
    match ty {
        ValueType::U32 => vec![value],
        ValueType::I32 | ValueType::F32 => vec![bits(b, value)],
        ValueType::Bool => {
            let accept = u32_expr(b, 1);
            let reject = u32_expr(b, 0);
            vec![b.expr(Expression::Select {
                condition: value,
                accept,
                reject,
            })]
        }
        ValueType::Vec2 | ValueType::Vec3 | ValueType::Vec4 => (0..ty.words() as u32)
            .map(|k| {
                let component = b.expr(Expression::AccessIndex {
                    base: value,
                    index: k,
                });
                bits(b, component)
            })
            .collect(),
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
