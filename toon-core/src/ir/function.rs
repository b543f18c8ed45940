//! Lowering one function body: expressions, emission, scopes and control flow.

use crate::ir::facts::{self, Fact};
use crate::ir::{IrError, Loc, ModuleBuilder, ShaderStruct, TypeFn, Val};
use naga::proc::{ResolveContext, TypeResolution};
use naga::{
    Block, Expression, Handle, Literal, Scalar, ScalarKind, ShaderStage, Span, Statement, TypeInner,
};

/// Builds one naga function (or entry point) as the macro's generated code walks the
/// Rust body: each method lowers one construct at the Rust location it is given.
pub struct FnBuilder<'m> {
    pub(crate) mb: &'m mut ModuleBuilder,
    pub(crate) func: naga::Function,
    pub(crate) types: Vec<TypeResolution>,
    frames: Vec<Frame>,
    pub(crate) stage: Option<ShaderStage>,
    /// What is known of each expression, by index (`ir::facts`).
    pub(crate) facts: Vec<Fact>,
    /// What the caller's arguments are known to be, by parameter index.
    pub(crate) arg_facts: Vec<Fact>,
    /// Whether a fact left out a guard here or picked a callee built for its facts.
    pub(crate) folded: bool,
    /// What every `return` of the function is known to give.
    pub(crate) result_fact: Option<Fact>,
}

struct Frame {
    statements: Vec<(Statement, Span)>,
    kind: FrameKind,
}

enum FrameKind {
    Body,
    Accept {
        condition: Handle<Expression>,
        span: Span,
    },
    Reject {
        condition: Handle<Expression>,
        accept: Block,
        span: Span,
    },
    Loop {
        counter: Handle<Expression>,
        span: Span,
    },
}

/// Where an `if` used as a value collects its result: a local variable created when
/// the first branch stores into it.
#[derive(Debug, Default)]
pub struct Slot {
    var: Option<Handle<Expression>>,
}

fn into_block(statements: Vec<(Statement, Span)>) -> Block {
    let mut block = Block::with_capacity(statements.len());
    for (statement, span) in statements {
        block.push(statement, span);
    }
    block
}

impl<'m> FnBuilder<'m> {
    pub(crate) fn new(mb: &'m mut ModuleBuilder, name: &str, stage: Option<ShaderStage>) -> Self {
        FnBuilder {
            mb,
            func: naga::Function {
                name: Some(name.to_owned()),
                ..Default::default()
            },
            types: Vec::new(),
            frames: vec![Frame {
                statements: Vec::new(),
                kind: FrameKind::Body,
            }],
            stage,
            facts: Vec::new(),
            arg_facts: Vec::new(),
            folded: false,
            result_fact: None,
        }
    }

    pub(crate) fn finish(mut self) -> naga::Function {
        while self.frames.len() > 1 {
            // Unbalanced scopes can only come from a macro bug; close them so the
            // module stays well-formed and the error is reported, not a panic.
            let frame = self.frames.pop().expect("frame");
            self.current().extend(frame.statements);
        }
        let frame = self.frames.pop().expect("body frame");
        let mut body = into_block(frame.statements);
        if self.func.result.is_none() {
            naga::proc::ensure_block_returns(&mut body);
        }
        self.func.body = body;
        self.func
    }

    /// The module builder, for adding callees before this function.
    pub fn module_builder(&mut self) -> &mut ModuleBuilder {
        self.mb
    }

    /// The stage of the entry point being built, or `None` for a helper function.
    pub fn stage(&self) -> Option<ShaderStage> {
        self.stage
    }

    fn current(&mut self) -> &mut Vec<(Statement, Span)> {
        &mut self.frames.last_mut().expect("frame").statements
    }

    /// Records a lowering error at `loc`; lowering goes on so every error is reported.
    pub fn error(&mut self, loc: Loc, message: impl Into<String>) {
        let function = self.func.name.clone().unwrap_or_default();
        self.mb.errors.push(IrError::Lowering {
            function,
            loc,
            message: message.into(),
        });
    }

    // ----- expressions -----------------------------------------------------------------

    /// Appends an expression, resolves its type and emits it where naga requires.
    pub(crate) fn append(&mut self, expr: Expression, loc: Loc) -> Handle<Expression> {
        let needs_emit = !expr.needs_pre_emit() && !matches!(expr, Expression::CallResult(_));
        let span = self.mb.span(loc);
        let handle = self.func.expressions.append(expr, span);
        let ctx = ResolveContext::with_locals(
            &self.mb.module,
            &self.func.local_variables,
            &self.func.arguments,
        );
        let types = &self.types;
        let resolution = ctx
            .resolve(&self.func.expressions[handle], |h| Ok(&types[h.index()]))
            .map_err(|e| e.to_string());
        match resolution {
            Ok(resolution) => self.types.push(resolution),
            Err(message) => {
                self.types
                    .push(TypeResolution::Value(TypeInner::Scalar(Scalar::F32)));
                self.error(loc, format!("cannot type this expression: {message}"));
            }
        }
        let fact = self.fact_of_new(handle);
        self.facts.push(fact);
        if needs_emit {
            let statements = self.current();
            if let Some((Statement::Emit(range), _)) = statements.last_mut() {
                if let Some((first, last)) = range.first_and_last() {
                    if last.index() + 1 == handle.index() {
                        *range = naga::Range::new_from_bounds(first, handle);
                        return handle;
                    }
                }
            }
            statements.push((
                Statement::Emit(naga::Range::new_from_bounds(handle, handle)),
                span,
            ));
        }
        handle
    }

    /// The fact of the expression just appended at `handle`.
    fn fact_of_new(&self, handle: Handle<Expression>) -> Fact {
        match self.func.expressions[handle] {
            Expression::FunctionArgument(i) => self
                .arg_facts
                .get(i as usize)
                .copied()
                .unwrap_or(Fact::Unknown),
            Expression::Load { pointer } => self.uniform_fact(pointer),
            Expression::CallResult(_) => Fact::Unknown,
            Expression::Select {
                condition,
                accept,
                reject,
            } => {
                // Where the select takes `accept`, its condition held: a comparison of
                // `accept` with a bound narrows what `accept` can be there.
                let taken = match self.func.expressions[condition] {
                    Expression::Binary { op, left, right } if left == accept => {
                        facts::narrowed(op, self.fact(accept).range(), self.fact(right).range())
                    }
                    _ => self.fact(accept).range(),
                };
                match self.fact(reject) {
                    Fact::Float(r) => Fact::float(facts::join(taken, r)),
                    _ => Fact::Unknown,
                }
            }
            ref expr => facts::transfer(expr, |h| self.fact(h)),
        }
    }

    /// What is known of an expression.
    pub(crate) fn fact(&self, handle: Handle<Expression>) -> Fact {
        self.facts
            .get(handle.index())
            .copied()
            .unwrap_or(Fact::Unknown)
    }

    /// What is known of a value: a literal is itself, a place is what loading it gives.
    pub fn fact_of_val(&self, value: Val) -> Fact {
        match value {
            Val::Expr(h) => self.fact(h),
            Val::Place(h) => self.uniform_fact(h),
            Val::AbstractFloat(x) => Fact::Float(facts::Range::exact(x as f32)),
            _ => Fact::Unknown,
        }
    }

    /// The facts of a call's arguments, for building the callee for them.
    pub fn facts_of(&self, args: &[Val]) -> Vec<Fact> {
        args.iter().map(|&a| self.fact_of_val(a)).collect()
    }

    /// The declared range of the uniform member a pointer reaches, if it has one.
    fn uniform_fact(&self, pointer: Handle<Expression>) -> Fact {
        let mut at = pointer;
        loop {
            match self.func.expressions[at] {
                Expression::AccessIndex { base, index } => {
                    if let Expression::GlobalVariable(global) = self.func.expressions[base] {
                        let ty = self.mb.module.global_variables[global].ty;
                        return self
                            .mb
                            .contracts
                            .get(&(ty, index))
                            .map_or(Fact::Unknown, |&r| Fact::Float(r));
                    }
                    at = base;
                }
                Expression::Access { base, .. } => at = base,
                _ => return Fact::Unknown,
            }
        }
    }

    /// Records that a fact made this function differ from its build without facts.
    pub(crate) fn note_fold(&mut self) {
        self.folded = true;
    }

    pub(crate) fn push_statement(&mut self, statement: Statement, loc: Loc) {
        let span = self.mb.span(loc);
        self.current().push((statement, span));
    }

    pub(crate) fn literal(&mut self, literal: Literal, loc: Loc) -> Handle<Expression> {
        self.append(Expression::Literal(literal), loc)
    }

    /// The type of an expression.
    pub(crate) fn inner(&self, handle: Handle<Expression>) -> TypeInner {
        self.types[handle.index()]
            .inner_with(&self.mb.module.types)
            .clone()
    }

    /// The scalar a value has (or points to), if it has one yet.
    pub(crate) fn scalar_of(&self, value: Val) -> Option<Scalar> {
        match value {
            Val::Expr(h) | Val::Place(h) => match self.inner(h) {
                TypeInner::Pointer { base, .. } => self.mb.module.types[base].inner.scalar(),
                inner => inner.scalar(),
            },
            _ => None,
        }
    }

    pub(crate) fn type_handle(&mut self, handle: Handle<Expression>) -> Handle<naga::Type> {
        match self.types[handle.index()].clone() {
            TypeResolution::Handle(h) => h,
            TypeResolution::Value(inner) => self.mb.insert_type(None, inner),
        }
    }

    /// Reads a value: loads places, fixes abstract literals to `want` (or to i32/f32,
    /// Rust's defaults).
    pub fn concrete(&mut self, value: Val, want: Option<Scalar>, loc: Loc) -> Handle<Expression> {
        match value {
            Val::Expr(h) => h,
            Val::Place(pointer) => self.append(Expression::Load { pointer }, loc),
            Val::AbstractFloat(x) => {
                let literal = match want {
                    Some(Scalar {
                        kind: ScalarKind::Float,
                        width: 8,
                    }) => Literal::F64(x),
                    _ => Literal::F32(x as f32),
                };
                self.literal(literal, loc)
            }
            Val::AbstractInt(n) => {
                let literal = match want.map(|s| s.kind) {
                    Some(ScalarKind::Float) => Literal::F32(n as f32),
                    Some(ScalarKind::Uint) => Literal::U32(n as u32),
                    _ => Literal::I32(n as i32),
                };
                self.literal(literal, loc)
            }
            Val::Unit => {
                self.error(loc, "this call has no result to use");
                self.literal(Literal::F32(0.0), loc)
            }
        }
    }

    /// Lowers a DSL constant (a `const` item, `Vec3::ZERO`, a suffixed literal).
    pub fn val<T: crate::ir::IntoVal>(&mut self, value: T, loc: Loc) -> Val {
        value.into_val(self, loc)
    }

    /// `T { a, b, .. }` or `vec3(..)`: a value of type `ty` from its components.
    pub fn compose(&mut self, ty: TypeFn, components: &[Val], loc: Loc) -> Val {
        let ty = ty(self.mb);
        let inner = self.mb.module.types[ty].inner.clone();
        let components = components
            .iter()
            .enumerate()
            .map(|(i, &c)| {
                let want = match &inner {
                    TypeInner::Struct { members, .. } => members
                        .get(i)
                        .and_then(|m| self.mb.module.types[m.ty].inner.scalar()),
                    other => other.scalar(),
                };
                self.concrete(c, want, loc)
            })
            .collect();
        Val::Expr(self.append(Expression::Compose { ty, components }, loc))
    }

    /// The components of a vector constructor with a leading run `v.x, v.y, ..` that
    /// takes every component of one vector `v` in order replaced by `v` itself:
    /// `vec4(c.x, c.y, c.z, 1.0)` becomes `vec4(c, 1.0)`, one instruction where the
    /// targets would otherwise extract each component and put them back.
    pub(crate) fn whole_vector_prefix(
        &self,
        components: Vec<Handle<Expression>>,
    ) -> Vec<Handle<Expression>> {
        let Some(&first) = components.first() else {
            return components;
        };
        let Expression::AccessIndex { base, index: 0 } = self.func.expressions[first] else {
            return components;
        };
        let TypeInner::Vector { size, .. } = self.inner(base) else {
            return components;
        };
        let n = size as usize;
        let takes_all = n < components.len()
            && components[..n].iter().enumerate().all(|(i, &c)| {
                matches!(self.func.expressions[c],
                    Expression::AccessIndex { base: b, index } if b == base && index as usize == i)
            });
        if !takes_all {
            return components;
        }
        std::iter::once(base)
            .chain(components[n..].iter().copied())
            .collect()
    }

    /// A struct literal `S { field: value, .. }`, fields in any order.
    pub fn compose_struct<S: ShaderStruct>(&mut self, fields: &[(&str, Val)], loc: Loc) -> Val {
        let mut ordered = Vec::with_capacity(S::MEMBERS.len());
        for member in S::MEMBERS {
            match fields.iter().find(|(name, _)| *name == member.name) {
                Some(&(_, value)) => ordered.push(value),
                None => {
                    self.error(
                        loc,
                        format!("struct `{}` needs field `{}`", S::NAME, member.name),
                    );
                    return Val::Unit;
                }
            }
        }
        self.compose(S::ir_type, &ordered, loc)
    }

    // ----- parameters and resources -----------------------------------------------------

    /// A parameter of type `ty`, with a stage binding for entry-point inputs.
    pub fn param(
        &mut self,
        name: &str,
        ty: TypeFn,
        binding: Option<naga::Binding>,
        loc: Loc,
    ) -> Val {
        let ty = ty(self.mb);
        let index = self.func.arguments.len() as u32;
        self.func.arguments.push(naga::FunctionArgument {
            name: Some(name.to_owned()),
            ty,
            binding,
        });
        Val::Expr(self.append(Expression::FunctionArgument(index), loc))
    }

    /// A `mut` parameter: the argument copied into a local variable that can be assigned.
    pub fn param_mut(
        &mut self,
        name: &str,
        ty: TypeFn,
        binding: Option<naga::Binding>,
        loc: Loc,
    ) -> Val {
        let value = self.param(name, ty, binding, loc);
        self.let_mut(name, value, Some(ty), loc)
    }

    /// The function's result type (and, for entry points, its binding).
    pub fn result(&mut self, ty: TypeFn, binding: Option<naga::Binding>) {
        let ty = ty(self.mb);
        self.func.result = Some(naga::FunctionResult { ty, binding });
    }

    /// A uniform block at (`group`, `binding`), named `name`: a place whose members load
    /// one at a time.
    pub fn uniform(&mut self, name: &str, ty: TypeFn, group: u32, binding: u32, loc: Loc) -> Val {
        let ty = ty(self.mb);
        let function = self.func.name.clone().unwrap_or_default();
        let global = self.mb.global(
            name,
            naga::AddressSpace::Uniform,
            ty,
            group,
            binding,
            &function,
            loc,
        );
        Val::Place(self.append(Expression::GlobalVariable(global), loc))
    }

    /// Records the host set-up of the texture or sampler at `(group, binding)` that the
    /// parameter's attribute declares ([`ModuleBuilder::declare_binding`]).
    pub fn declare_binding(
        &mut self,
        group: u32,
        binding: u32,
        setup: super::declare::BindingSetup,
        loc: Loc,
    ) {
        let function = self.func.name.clone().unwrap_or_default();
        self.mb
            .declare_binding(group, binding, setup, &function, loc);
    }

    /// Records the meaning of this entry point's location-bound parameter `argument`.
    pub fn declare_input(&mut self, argument: &str, semantic: super::declare::Semantic) {
        let function = self.func.name.clone().unwrap_or_default();
        self.mb.declare_input(&function, argument, semantic);
    }

    /// Records the default bytes of the uniform block bound at `(group, binding)`.
    pub fn declare_uniform_default(&mut self, group: u32, binding: u32, bytes: Option<Vec<u8>>) {
        self.mb.declare_uniform_default(group, binding, bytes);
    }

    /// A texture or sampler handle at (`group`, `binding`).
    pub fn handle(&mut self, name: &str, ty: TypeFn, group: u32, binding: u32, loc: Loc) -> Val {
        let ty = ty(self.mb);
        let function = self.func.name.clone().unwrap_or_default();
        let global = self.mb.global(
            name,
            naga::AddressSpace::Handle,
            ty,
            group,
            binding,
            &function,
            loc,
        );
        Val::Expr(self.append(Expression::GlobalVariable(global), loc))
    }

    // ----- bindings ------------------------------------------------------------------------

    /// `let name = value;` (with an optional declared type): the value keeps the Rust
    /// name in every target.
    pub fn let_(&mut self, name: &str, value: Val, ty: Option<TypeFn>, loc: Loc) -> Val {
        let want = ty.and_then(|t| {
            let t = t(self.mb);
            self.mb.module.types[t].inner.scalar()
        });
        let handle = self.concrete(value, want.or(self.scalar_of(value)), loc);
        let expr = &self.func.expressions[handle];
        if !expr.needs_pre_emit() && !self.func.named_expressions.contains_key(&handle) {
            self.func.named_expressions.insert(handle, name.to_owned());
        }
        Val::Expr(handle)
    }

    /// `let mut name = value;`: a local variable.
    pub fn let_mut(&mut self, name: &str, value: Val, ty: Option<TypeFn>, loc: Loc) -> Val {
        let declared = ty.map(|t| t(self.mb));
        let want = declared.and_then(|t| self.mb.module.types[t].inner.scalar());
        let handle = self.concrete(value, want, loc);
        let ty = declared.unwrap_or_else(|| self.type_handle(handle));
        let span = self.mb.span(loc);
        let var = self.func.local_variables.append(
            naga::LocalVariable {
                name: Some(name.to_owned()),
                ty,
                init: None,
            },
            span,
        );
        let pointer = self.append(Expression::LocalVariable(var), loc);
        self.push_statement(
            Statement::Store {
                pointer,
                value: handle,
            },
            loc,
        );
        Val::Place(pointer)
    }

    /// `place = value;`
    pub fn assign(&mut self, place: Val, value: Val, loc: Loc) {
        let Val::Place(pointer) = place else {
            self.error(
                loc,
                "only `let mut` variables and their fields can be assigned",
            );
            return;
        };
        let want = self.scalar_of(place);
        let value = self.concrete(value, want, loc);
        self.push_statement(Statement::Store { pointer, value }, loc);
    }

    // ----- control flow --------------------------------------------------------------------

    /// Starts `if condition { .. }`.
    pub fn begin_if(&mut self, condition: Val, loc: Loc) {
        let condition = self.concrete(condition, Some(Scalar::BOOL), loc);
        let span = self.mb.span(loc);
        self.frames.push(Frame {
            statements: Vec::new(),
            kind: FrameKind::Accept { condition, span },
        });
    }

    /// Moves from the `if` branch to the `else` branch.
    pub fn begin_else(&mut self) {
        let frame = self.frames.pop().expect("if frame");
        let FrameKind::Accept { condition, span } = frame.kind else {
            unreachable!("begin_else without begin_if");
        };
        self.frames.push(Frame {
            statements: Vec::new(),
            kind: FrameKind::Reject {
                condition,
                accept: into_block(frame.statements),
                span,
            },
        });
    }

    /// Closes the `if` (with or without an `else` branch).
    pub fn end_if(&mut self) {
        let frame = self.frames.pop().expect("if frame");
        let (condition, accept, reject, span) = match frame.kind {
            FrameKind::Accept { condition, span } => {
                (condition, into_block(frame.statements), Block::new(), span)
            }
            FrameKind::Reject {
                condition,
                accept,
                span,
            } => (condition, accept, into_block(frame.statements), span),
            _ => unreachable!("end_if without begin_if"),
        };
        self.current().push((
            Statement::If {
                condition,
                accept,
                reject,
            },
            span,
        ));
    }

    /// A slot for the value of an `if` expression.
    pub fn new_slot(&mut self) -> Slot {
        Slot::default()
    }

    /// Stores a branch's value into the slot.
    pub fn set_slot(&mut self, slot: &mut Slot, value: Val, loc: Loc) {
        let pointer = match slot.var {
            Some(pointer) => pointer,
            None => {
                let handle = self.concrete(value, self.scalar_of(value), loc);
                let ty = self.type_handle(handle);
                let span = self.mb.span(loc);
                let var = self.func.local_variables.append(
                    naga::LocalVariable {
                        name: Some("branch_value".to_owned()),
                        ty,
                        init: None,
                    },
                    span,
                );
                // The variable expression is pre-emitted, so it may be used in every branch.
                let pointer = self.append(Expression::LocalVariable(var), loc);
                slot.var = Some(pointer);
                self.push_statement(
                    Statement::Store {
                        pointer,
                        value: handle,
                    },
                    loc,
                );
                return;
            }
        };
        self.assign(Val::Place(pointer), value, loc);
    }

    /// Reads the value an `if` expression produced.
    pub fn read_slot(&mut self, slot: &Slot, loc: Loc) -> Val {
        match slot.var {
            Some(pointer) => Val::Expr(self.append(Expression::Load { pointer }, loc)),
            None => Val::Unit,
        }
    }

    /// Starts `for name in start..end` (`inclusive` for `..=`); returns the counter.
    pub fn begin_for(
        &mut self,
        name: &str,
        start: Val,
        end: Val,
        inclusive: bool,
        loc: Loc,
    ) -> Val {
        let want = self
            .scalar_of(start)
            .or(self.scalar_of(end))
            .unwrap_or(Scalar::I32);
        let start = self.concrete(start, Some(want), loc);
        let end = self.concrete(end, Some(want), loc);
        let counter = self.let_mut(name, Val::Expr(start), None, loc);
        let Val::Place(counter) = counter else {
            unreachable!()
        };
        let span = self.mb.span(loc);
        self.frames.push(Frame {
            statements: Vec::new(),
            kind: FrameKind::Loop { counter, span },
        });
        let current = self.append(Expression::Load { pointer: counter }, loc);
        let op = if inclusive {
            naga::BinaryOperator::LessEqual
        } else {
            naga::BinaryOperator::Less
        };
        let keep_going = self.append(
            Expression::Binary {
                op,
                left: current,
                right: end,
            },
            loc,
        );
        let mut reject = Block::new();
        reject.push(Statement::Break, span);
        self.current().push((
            Statement::If {
                condition: keep_going,
                accept: Block::new(),
                reject,
            },
            span,
        ));
        Val::Place(counter)
    }

    /// Closes the innermost `for` loop.
    pub fn end_for(&mut self, loc: Loc) {
        let frame = self.frames.pop().expect("loop frame");
        let FrameKind::Loop { counter, span } = frame.kind else {
            unreachable!("end_for without begin_for");
        };
        let body = into_block(frame.statements);
        self.frames.push(Frame {
            statements: Vec::new(),
            kind: FrameKind::Body,
        });
        let one = Val::AbstractInt(1);
        let next = self.binary(crate::ir::BinOp::Add, Val::Place(counter), one, loc);
        self.assign(Val::Place(counter), next, loc);
        let continuing = into_block(self.frames.pop().expect("continuing").statements);
        self.current().push((
            Statement::Loop {
                body,
                continuing,
                break_if: None,
            },
            span,
        ));
    }

    /// `return value` (or the tail expression).
    pub fn ret(&mut self, value: Option<Val>, loc: Loc) {
        let value = match (value, self.func.result.as_ref()) {
            (Some(Val::Unit) | None, _) => None,
            (Some(v), result) => {
                let want = result.and_then(|r| self.mb.module.types[r.ty].inner.scalar());
                Some(self.concrete(v, want, loc))
            }
        };
        let fact = value.map_or(Fact::Unknown, |v| self.fact(v));
        self.result_fact = Some(match (self.result_fact, fact) {
            (None, f) => f,
            (Some(Fact::Float(a)), Fact::Float(b)) => Fact::float(facts::join(a, b)),
            (Some(a), b) if a == b => a,
            _ => Fact::Unknown,
        });
        self.push_statement(Statement::Return { value }, loc);
    }

    /// A call to a DSL function already in the module.
    pub fn call(&mut self, function: Handle<naga::Function>, args: &[Val], loc: Loc) -> Val {
        self.call_known(function, args, loc, Fact::Unknown)
    }

    /// A call to a shader function built for the facts of `args`
    /// ([`ModuleBuilder::function_for`]), whose result is known to be `result`.
    pub fn call_for(&mut self, callee: crate::ir::Callee, args: &[Val], loc: Loc) -> Val {
        if callee.specialized {
            self.note_fold();
        }
        self.call_known(callee.handle, args, loc, callee.result)
    }

    fn call_known(
        &mut self,
        function: Handle<naga::Function>,
        args: &[Val],
        loc: Loc,
        result_fact: Fact,
    ) -> Val {
        let params: Vec<_> = self.mb.module.functions[function]
            .arguments
            .iter()
            .map(|a| self.mb.module.types[a.ty].inner.scalar())
            .collect();
        let arguments = args
            .iter()
            .enumerate()
            .map(|(i, &a)| self.concrete(a, params.get(i).copied().flatten(), loc))
            .collect();
        let has_result = self.mb.module.functions[function].result.is_some();
        let result = has_result.then(|| self.append(Expression::CallResult(function), loc));
        if let Some(handle) = result {
            self.facts[handle.index()] = result_fact;
        }
        self.push_statement(
            Statement::Call {
                function,
                arguments,
                result,
            },
            loc,
        );
        result.map_or(Val::Unit, Val::Expr)
    }
}
