//! A module transform that runs one function's float arithmetic in f16: the shader a
//! GPU with half-precision ALUs would run if every `f32` of the function were `f16`,
//! written as real `f16` IR (WGSL `enable f16;`, SPIR-V `Float16`) rather than by
//! precision hints a driver may ignore.
//!
//! The function keeps its interface: its parameters, result, uniform blocks and
//! textures stay `f32` (stage IO and host-shareable memory in `f16` need features
//! toon's targets do not have). Inside, `f32` literals become `f16` literals (finite
//! ones beyond f16's range saturate to its largest finite value), `f32`
//! locals, constructors and zero values `f16` ones, and values crossing the interface
//! are converted (`As`): parameters, uniform loads and texels to `f16` where they are
//! read, texture coordinates and levels back to `f32` for the sampler, derivatives
//! taken in `f32` (WGSL and SPIR-V define them for 32-bit floats only), and the result
//! to `f32` at each `return`. Each function it calls gets an `f16` copy
//! (`<name>_f16`, with `f16` parameters and result); the originals stay for other
//! callers.
//!
//! The result validates with [`CAPABILITIES`]. The IR emulator (`toon_core::emulate`)
//! runs it at `Precision::F32` (every value at its declared width), which is what
//! `Precision::F16` computes for the original, up to the double rounding of a
//! derivative taken in `f32`.

use std::collections::HashMap;

use naga::valid::{Capabilities, FunctionInfo, ModuleInfo};
use naga::{
    AddressSpace, Block, Expression, Function, Handle, Literal, Module, SampleLevel, Scalar,
    ScalarKind, Span, Statement, Type, TypeInner,
};

/// The capabilities a demoted module needs beyond naga's defaults.
pub const CAPABILITIES: Capabilities = Capabilities::SHADER_FLOAT16;

/// Why a function could not be demoted.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum DemoteError {
    /// No entry point or function of that name.
    #[error("the module has no entry point or function named `{name}`")]
    NotFound {
        /// The name asked for.
        name: String,
    },
    /// The module did not validate before the transform.
    #[error("the module does not validate: {message}")]
    Invalid {
        /// naga's message.
        message: String,
    },
    /// A construct the transform does not rewrite.
    #[error("function `{function}`: {construct} cannot be demoted to f16")]
    Unsupported {
        /// The function it is in.
        function: String,
        /// What it is.
        construct: String,
    },
    /// The rewritten module did not validate (a bug in the transform).
    #[error("the demoted module does not validate: {message}")]
    Rewrite {
        /// naga's message.
        message: String,
    },
}

/// A module with one function demoted.
#[derive(Clone, Debug)]
pub struct Demoted {
    /// The rewritten module.
    pub module: Module,
    /// The demoted function's name: the entry point's own, or `<name>_f16` for a
    /// function (added beside the original, which its callers keep calling).
    pub function: String,
}

/// An `f32` literal as an `f16` one: rounded to nearest, except that a finite value
/// beyond f16's range (above 65504) becomes the largest finite f16 of its sign rather
/// than an infinity. Such literals are bounds (the stable helpers' `MAX_CELLS`,
/// `MAX_UV`), and an infinite literal has no spelling in WGSL (naga would write `infh`,
/// which no WGSL front end reads).
fn f16_literal(x: f32) -> half::f16 {
    if x.is_finite() && x.abs() > f32::from(half::f16::MAX) {
        if x > 0.0 {
            half::f16::MAX
        } else {
            half::f16::MIN
        }
    } else {
        half::f16::from_f32(x)
    }
}

fn validate(module: &Module, capabilities: Capabilities) -> Result<ModuleInfo, String> {
    super::validate(module, capabilities).map_err(|e| super::describe_validation_error(&e))
}

/// Demotes `function` (an entry point of that name, or else a function) of `module`.
pub fn demote_f16(module: &Module, function: &str) -> Result<Demoted, DemoteError> {
    let info = validate(module, Capabilities::all())
        .map_err(|message| DemoteError::Invalid { message })?;
    let mut d = Demoter {
        src: module,
        info: &info,
        out: module.clone(),
        clones: HashMap::new(),
    };
    let name = if let Some(i) = module.entry_points.iter().position(|e| e.name == function) {
        let func = d.rewrite(
            &module.entry_points[i].function,
            info.get_entry_point(i),
            true,
        )?;
        d.out.entry_points[i].function = func;
        function.to_owned()
    } else {
        let (h, f) = module
            .functions
            .iter()
            .find(|(_, f)| f.name.as_deref() == Some(function))
            .ok_or_else(|| DemoteError::NotFound {
                name: function.to_owned(),
            })?;
        let mut func = d.rewrite(f, &info[h], true)?;
        let name = d.unique_name(function);
        func.name = Some(name.clone());
        let span = module.functions.get_span(h);
        d.out.functions.append(func, span);
        name
    };
    let out = d.out;
    validate(&out, CAPABILITIES).map_err(|message| DemoteError::Rewrite { message })?;
    Ok(Demoted {
        module: out,
        function: name,
    })
}

struct Demoter<'m> {
    src: &'m Module,
    info: &'m ModuleInfo,
    out: Module,
    /// Original function → its `f16` copy in `out`.
    clones: HashMap<Handle<Function>, Handle<Function>>,
}

fn is_f32(inner: &TypeInner) -> bool {
    matches!(
        *inner,
        TypeInner::Scalar(Scalar::F32)
            | TypeInner::Vector {
                scalar: Scalar::F32,
                ..
            }
            | TypeInner::Matrix {
                scalar: Scalar::F32,
                ..
            }
    )
}

/// Whether a type holds an f32 anywhere.
fn holds_f32(module: &Module, inner: &TypeInner) -> bool {
    match *inner {
        TypeInner::Struct { ref members, .. } => members
            .iter()
            .any(|m| holds_f32(module, &module.types[m.ty].inner)),
        TypeInner::Array { base, .. } => holds_f32(module, &module.types[base].inner),
        ref other => is_f32(other),
    }
}

fn convert(expr: Handle<Expression>, width: u8) -> Expression {
    Expression::As {
        expr,
        kind: ScalarKind::Float,
        convert: Some(width),
    }
}

impl Demoter<'_> {
    fn unique_name(&self, base: &str) -> String {
        let taken = |n: &str| {
            self.out
                .functions
                .iter()
                .any(|(_, f)| f.name.as_deref() == Some(n))
                || self.out.entry_points.iter().any(|e| e.name == n)
        };
        let mut name = format!("{base}_f16");
        while taken(&name) {
            name.push('_');
        }
        name
    }

    /// The f16 form of a value type (f32 scalars, vectors and matrices; others as they
    /// are). Structs and arrays of floats are refused: their f16 layout would be a new
    /// type the interface cannot carry.
    fn demote_type(
        &mut self,
        ty: Handle<Type>,
        function: &str,
    ) -> Result<Handle<Type>, DemoteError> {
        let inner = self.src.types[ty].inner.clone();
        let new = match inner {
            TypeInner::Scalar(Scalar::F32) => TypeInner::Scalar(Scalar::F16),
            TypeInner::Vector {
                size,
                scalar: Scalar::F32,
            } => TypeInner::Vector {
                size,
                scalar: Scalar::F16,
            },
            TypeInner::Matrix {
                columns,
                rows,
                scalar: Scalar::F32,
            } => TypeInner::Matrix {
                columns,
                rows,
                scalar: Scalar::F16,
            },
            ref other if holds_f32(self.src, other) => {
                return Err(DemoteError::Unsupported {
                    function: function.to_owned(),
                    construct: "a struct or array value holding floats".to_owned(),
                })
            }
            _ => return Ok(ty),
        };
        Ok(self.out.types.insert(
            Type {
                name: None,
                inner: new,
            },
            Span::UNDEFINED,
        ))
    }

    /// The f16 copy of a called function, made (with its own callees) on first call.
    fn clone_callee(&mut self, f: Handle<Function>) -> Result<Handle<Function>, DemoteError> {
        if let Some(&h) = self.clones.get(&f) {
            return Ok(h);
        }
        let src = self.src;
        let info = self.info;
        let mut func = self.rewrite(&src.functions[f], &info[f], false)?;
        let base = src.functions[f]
            .name
            .clone()
            .unwrap_or_else(|| format!("function{}", f.index()));
        func.name = Some(self.unique_name(&base));
        let h = self.out.functions.append(func, src.functions.get_span(f));
        self.clones.insert(f, h);
        Ok(h)
    }

    /// `func` rewritten; `interface` keeps its parameters and result f32 (the function
    /// demoted itself) rather than f16 (a callee's copy).
    fn rewrite(
        &mut self,
        func: &Function,
        info: &FunctionInfo,
        interface: bool,
    ) -> Result<Function, DemoteError> {
        let name = func.name.clone().unwrap_or_default();
        let unsupported = |construct: &str| DemoteError::Unsupported {
            function: name.clone(),
            construct: construct.to_owned(),
        };
        let mut new = Function {
            name: func.name.clone(),
            arguments: func.arguments.clone(),
            result: func.result.clone(),
            local_variables: Default::default(),
            expressions: Default::default(),
            named_expressions: Default::default(),
            body: Block::new(),
            diagnostic_filter_leaf: func.diagnostic_filter_leaf,
        };
        if !interface {
            for arg in &mut new.arguments {
                arg.ty = self.demote_type(arg.ty, &name)?;
            }
            if let Some(r) = &mut new.result {
                r.ty = self.demote_type(r.ty, &name)?;
            }
        }
        let src = self.src;
        let types = &src.types;
        let ty_of = |h: Handle<Expression>| info[h].ty.inner_with(types).clone();
        // Old handle → the new handle consumers use, and the new handles appended for it.
        let mut map: Vec<Handle<Expression>> = Vec::with_capacity(func.expressions.len());
        let mut ranges: Vec<(Handle<Expression>, Handle<Expression>)> =
            Vec::with_capacity(func.expressions.len());
        // Conversions of expressions that need no `Emit` (parameters, constants): emitted
        // at the top of the body.
        let mut prologue = Vec::new();
        // Old expressions that are pointers into (or values of) the f32 interface.
        let mut outside = vec![false; func.expressions.len()];
        for (h, expr) in func.expressions.iter() {
            let span = func.expressions.get_span(h);
            let m = |x: Handle<Expression>| map[x.index()];
            let first = new.expressions.len();
            let push = |e: Expression, arena: &mut naga::Arena<Expression>| arena.append(e, span);
            let result = match *expr {
                Expression::Literal(Literal::F32(x)) => push(
                    Expression::Literal(Literal::F16(f16_literal(x))),
                    &mut new.expressions,
                ),
                Expression::Literal(l) => push(Expression::Literal(l), &mut new.expressions),
                Expression::Constant(c) => {
                    let v = push(Expression::Constant(c), &mut new.expressions);
                    if is_f32(&ty_of(h)) {
                        let c = push(convert(v, 2), &mut new.expressions);
                        prologue.push(c);
                        c
                    } else if holds_f32(self.src, &ty_of(h)) {
                        return Err(unsupported("a struct constant holding floats"));
                    } else {
                        v
                    }
                }
                Expression::ZeroValue(ty) => {
                    let ty = self.demote_type(ty, &name)?;
                    push(Expression::ZeroValue(ty), &mut new.expressions)
                }
                Expression::Compose { ty, ref components } => {
                    let ty = self.demote_type(ty, &name)?;
                    push(
                        Expression::Compose {
                            ty,
                            components: components.iter().map(|&c| m(c)).collect(),
                        },
                        &mut new.expressions,
                    )
                }
                Expression::Access { base, index } => {
                    outside[h.index()] = outside[base.index()];
                    let a = push(
                        Expression::Access {
                            base: m(base),
                            index: m(index),
                        },
                        &mut new.expressions,
                    );
                    self.enter(h, a, &ty_of, &mut outside, &mut new.expressions, span)
                }
                Expression::AccessIndex { base, index } => {
                    outside[h.index()] = outside[base.index()];
                    let a = push(
                        Expression::AccessIndex {
                            base: m(base),
                            index,
                        },
                        &mut new.expressions,
                    );
                    self.enter(h, a, &ty_of, &mut outside, &mut new.expressions, span)
                }
                Expression::Splat { size, value } => push(
                    Expression::Splat {
                        size,
                        value: m(value),
                    },
                    &mut new.expressions,
                ),
                Expression::Swizzle {
                    size,
                    vector,
                    pattern,
                } => push(
                    Expression::Swizzle {
                        size,
                        vector: m(vector),
                        pattern,
                    },
                    &mut new.expressions,
                ),
                Expression::FunctionArgument(i) => {
                    let a = push(Expression::FunctionArgument(i), &mut new.expressions);
                    let inner = ty_of(h);
                    if interface && is_f32(&inner) {
                        let c = push(convert(a, 2), &mut new.expressions);
                        prologue.push(c);
                        c
                    } else {
                        // A struct parameter stays f32; its members convert when read.
                        outside[h.index()] = interface && holds_f32(self.src, &inner);
                        a
                    }
                }
                Expression::GlobalVariable(g) => {
                    outside[h.index()] = self.src.global_variables[g].space != AddressSpace::Handle;
                    push(Expression::GlobalVariable(g), &mut new.expressions)
                }
                Expression::LocalVariable(l) => {
                    push(Expression::LocalVariable(l), &mut new.expressions)
                }
                Expression::Load { pointer } => {
                    let l = push(
                        Expression::Load {
                            pointer: m(pointer),
                        },
                        &mut new.expressions,
                    );
                    if outside[pointer.index()] && is_f32(&ty_of(h)) {
                        push(convert(l, 2), &mut new.expressions)
                    } else if outside[pointer.index()] && holds_f32(self.src, &ty_of(h)) {
                        return Err(unsupported("a whole uniform struct loaded as a value"));
                    } else {
                        l
                    }
                }
                Expression::ImageSample {
                    image,
                    sampler,
                    gather,
                    coordinate,
                    array_index,
                    offset,
                    level,
                    depth_ref,
                    clamp_to_edge,
                } => {
                    let to_f32 = |x: Handle<Expression>, arena: &mut naga::Arena<Expression>| {
                        if is_f32(&ty_of(x)) {
                            arena.append(convert(m(x), 4), span)
                        } else {
                            m(x)
                        }
                    };
                    let coordinate = to_f32(coordinate, &mut new.expressions);
                    let level = match level {
                        SampleLevel::Exact(l) => {
                            SampleLevel::Exact(to_f32(l, &mut new.expressions))
                        }
                        SampleLevel::Bias(l) => SampleLevel::Bias(to_f32(l, &mut new.expressions)),
                        SampleLevel::Gradient { x, y } => SampleLevel::Gradient {
                            x: to_f32(x, &mut new.expressions),
                            y: to_f32(y, &mut new.expressions),
                        },
                        other => other,
                    };
                    let depth_ref = depth_ref.map(|d| to_f32(d, &mut new.expressions));
                    let s = push(
                        Expression::ImageSample {
                            image: m(image),
                            sampler: m(sampler),
                            gather,
                            coordinate,
                            array_index: array_index.map(m),
                            offset,
                            level,
                            depth_ref,
                            clamp_to_edge,
                        },
                        &mut new.expressions,
                    );
                    if is_f32(&ty_of(h)) {
                        push(convert(s, 2), &mut new.expressions)
                    } else {
                        s
                    }
                }
                Expression::Unary { op, expr } => push(
                    Expression::Unary { op, expr: m(expr) },
                    &mut new.expressions,
                ),
                Expression::Binary { op, left, right } => push(
                    Expression::Binary {
                        op,
                        left: m(left),
                        right: m(right),
                    },
                    &mut new.expressions,
                ),
                Expression::Select {
                    condition,
                    accept,
                    reject,
                } => push(
                    Expression::Select {
                        condition: m(condition),
                        accept: m(accept),
                        reject: m(reject),
                    },
                    &mut new.expressions,
                ),
                Expression::Derivative { axis, ctrl, expr } => {
                    let wide = push(convert(m(expr), 4), &mut new.expressions);
                    let d = push(
                        Expression::Derivative {
                            axis,
                            ctrl,
                            expr: wide,
                        },
                        &mut new.expressions,
                    );
                    push(convert(d, 2), &mut new.expressions)
                }
                Expression::Relational { fun, argument } => push(
                    Expression::Relational {
                        fun,
                        argument: m(argument),
                    },
                    &mut new.expressions,
                ),
                Expression::Math {
                    fun,
                    arg,
                    arg1,
                    arg2,
                    arg3,
                } => push(
                    Expression::Math {
                        fun,
                        arg: m(arg),
                        arg1: arg1.map(m),
                        arg2: arg2.map(m),
                        arg3: arg3.map(m),
                    },
                    &mut new.expressions,
                ),
                Expression::As {
                    expr,
                    kind: ScalarKind::Float,
                    convert: Some(4),
                } => push(convert(m(expr), 2), &mut new.expressions),
                Expression::As {
                    kind: ScalarKind::Float,
                    convert: None,
                    ..
                } => {
                    return Err(unsupported(
                        "a bitcast to f32 (f16 has no 32-bit bit pattern)",
                    ))
                }
                Expression::As {
                    expr,
                    kind,
                    convert,
                } => push(
                    Expression::As {
                        expr: m(expr),
                        kind,
                        convert,
                    },
                    &mut new.expressions,
                ),
                Expression::CallResult(f) => {
                    let clone = self.clone_callee(f)?;
                    push(Expression::CallResult(clone), &mut new.expressions)
                }
                _ => {
                    let text = format!("{expr:?}");
                    let kind = text.split([' ', '(', '{']).next().unwrap_or("this");
                    return Err(unsupported(&format!("the `{kind}` expression")));
                }
            };
            let (first, last) = new
                .expressions
                .range_from(first)
                .first_and_last()
                .unwrap_or((result, result));
            map.push(result);
            ranges.push((first, last));
        }
        for (&old, name) in &func.named_expressions {
            new.named_expressions.insert(map[old.index()], name.clone());
        }
        for (h, local) in func.local_variables.iter() {
            let mut local = local.clone();
            local.ty = self.demote_type(local.ty, &name)?;
            local.init = local.init.map(|i| map[i.index()]);
            new.local_variables
                .append(local, func.local_variables.get_span(h));
        }
        let mut body = Block::new();
        for c in prologue {
            body.push(
                Statement::Emit(naga::Range::new_from_bounds(c, c)),
                Span::UNDEFINED,
            );
        }
        let mut cx = Body {
            map: &map,
            ranges: &ranges,
            interface_result: interface
                && func
                    .result
                    .as_ref()
                    .is_some_and(|r| is_f32(&self.src.types[r.ty].inner)),
            name: &name,
        };
        let rest = cx.block(self, &func.body, &mut new.expressions)?;
        body.extend_block(rest);
        new.body = body;
        Ok(new)
    }

    /// After an access `a` (new) for old expression `h`: a value read out of an f32
    /// struct parameter is converted to f16 here.
    fn enter(
        &self,
        h: Handle<Expression>,
        a: Handle<Expression>,
        ty_of: &impl Fn(Handle<Expression>) -> TypeInner,
        outside: &mut [bool],
        arena: &mut naga::Arena<Expression>,
        span: Span,
    ) -> Handle<Expression> {
        let inner = ty_of(h);
        let pointer = matches!(
            inner,
            TypeInner::Pointer { .. } | TypeInner::ValuePointer { .. }
        );
        if outside[h.index()] && !pointer && is_f32(&inner) {
            outside[h.index()] = false;
            arena.append(convert(a, 2), span)
        } else {
            a
        }
    }
}

/// Rewriting a function's statements.
struct Body<'a> {
    map: &'a [Handle<Expression>],
    ranges: &'a [(Handle<Expression>, Handle<Expression>)],
    /// Returns convert the (f16) value back to the f32 result.
    interface_result: bool,
    name: &'a str,
}

impl Body<'_> {
    fn m(&self, h: Handle<Expression>) -> Handle<Expression> {
        self.map[h.index()]
    }

    fn block(
        &mut self,
        d: &mut Demoter<'_>,
        block: &Block,
        arena: &mut naga::Arena<Expression>,
    ) -> Result<Block, DemoteError> {
        let mut out = Block::with_capacity(block.len());
        for (statement, &span) in block.span_iter() {
            let s = match *statement {
                Statement::Emit(ref range) => {
                    let Some((first, last)) = range.first_and_last() else {
                        continue;
                    };
                    let (a, b) = (self.ranges[first.index()].0, self.ranges[last.index()].1);
                    Statement::Emit(naga::Range::new_from_bounds(a, b))
                }
                Statement::Block(ref b) => Statement::Block(self.block(d, b, arena)?),
                Statement::If {
                    condition,
                    ref accept,
                    ref reject,
                } => Statement::If {
                    condition: self.m(condition),
                    accept: self.block(d, accept, arena)?,
                    reject: self.block(d, reject, arena)?,
                },
                Statement::Loop {
                    ref body,
                    ref continuing,
                    break_if,
                } => Statement::Loop {
                    body: self.block(d, body, arena)?,
                    continuing: self.block(d, continuing, arena)?,
                    break_if: break_if.map(|b| self.m(b)),
                },
                Statement::Break => Statement::Break,
                Statement::Continue => Statement::Continue,
                Statement::Kill => Statement::Kill,
                Statement::Return { value } => {
                    let value = value.map(|v| self.m(v));
                    match value {
                        Some(v) if self.interface_result => {
                            let c = arena.append(convert(v, 4), span);
                            out.push(Statement::Emit(naga::Range::new_from_bounds(c, c)), span);
                            Statement::Return { value: Some(c) }
                        }
                        value => Statement::Return { value },
                    }
                }
                Statement::Store { pointer, value } => Statement::Store {
                    pointer: self.m(pointer),
                    value: self.m(value),
                },
                Statement::Call {
                    function,
                    ref arguments,
                    result,
                } => Statement::Call {
                    function: d.clone_callee(function)?,
                    arguments: arguments.iter().map(|&a| self.m(a)).collect(),
                    result: result.map(|r| self.m(r)),
                },
                ref other => {
                    let text = format!("{other:?}");
                    let kind = text.split([' ', '(', '{']).next().unwrap_or("this");
                    return Err(DemoteError::Unsupported {
                        function: self.name.to_owned(),
                        construct: format!("the `{kind}` statement"),
                    });
                }
            };
            out.push(s, span);
        }
        Ok(out)
    }
}
