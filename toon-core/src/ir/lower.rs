//! Lowering operators, casts, field access, swizzles and intrinsics, with the implicit
//! conversions Rust and glam allow (scalar–vector broadcasting, literal typing).

use crate::ir::facts::{self, Fact};
use crate::ir::{FnBuilder, Loc, TypeFn, Val};
use naga::{
    BinaryOperator, DerivativeAxis, DerivativeControl, Expression, Handle, MathFunction,
    RelationalFunction, SampleLevel, Scalar, ScalarKind, SwizzleComponent, TypeInner,
    UnaryOperator, VectorSize,
};

/// Rust's binary operators as the DSL accepts them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BinOp {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
    /// `%`: the truncated remainder, like Rust, WGSL `%` and HLSL `fmod`.
    Rem,
    /// `<`
    Lt,
    /// `<=`
    Le,
    /// `>`
    Gt,
    /// `>=`
    Ge,
    /// `==` (on vectors: all components equal, as glam's `PartialEq`)
    Eq,
    /// `!=` (on vectors: any component differs)
    Ne,
    /// `&&`
    And,
    /// `||`
    Or,
    /// `&`: bitwise on integers, logical without short-circuit on `bool`.
    BitAnd,
    /// `|`: bitwise on integers, logical without short-circuit on `bool`.
    BitOr,
    /// `^`: bitwise on integers, inequality on `bool`.
    BitXor,
    /// `<<`: the amount is a `u32` taken modulo 32, as WGSL defines a shift.
    Shl,
    /// `>>`: arithmetic on `i32`, logical on `u32`; the amount as for `<<`.
    Shr,
}

/// Rust's unary operators as the DSL accepts them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnOp {
    /// `-x`
    Neg,
    /// `!x`: logical on `bool`, bitwise on integers (as in Rust).
    Not,
}

/// How an intrinsic lowers to naga IR; each row of the intrinsic table names one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Lowering {
    /// A `MathFunction` whose arguments are broadcast to one shape.
    Math(MathFunction),
    /// A `MathFunction` on vectors (dot, cross, length, ..): arguments as given.
    Geometric(MathFunction),
    /// A binary operator (e.g. `fmod` is the truncated `%`).
    Binary(BinOp),
    /// A screen-space derivative (fragment stage only).
    Derivative(DerivativeAxis, DerivativeControl),
    /// WGSL's `select(false_value, true_value, condition)`.
    Select,
    /// A float vector of the given width from scalar components.
    Compose(VectorSize),
    /// A float vector of the given width with every component the argument.
    Splat(VectorSize),
    /// Texture sampling at the implicit level (fragment stage only).
    Sample,
    /// Texture sampling at an explicit level.
    SampleLevel,
}

fn vector_size(inner: &TypeInner) -> Option<VectorSize> {
    match *inner {
        TypeInner::Vector { size, .. } => Some(size),
        _ => None,
    }
}

impl FnBuilder<'_> {
    /// Broadcasts a scalar expression to a vector of `size`.
    fn splat(
        &mut self,
        value: Handle<Expression>,
        size: VectorSize,
        loc: Loc,
    ) -> Handle<Expression> {
        self.append(Expression::Splat { size, value }, loc)
    }

    /// Concretises `values` to one scalar type and, when `broadcast`, splats scalars to
    /// the widest vector among them.
    fn unify(&mut self, values: &[Val], broadcast: bool, loc: Loc) -> Vec<Handle<Expression>> {
        let want = values.iter().find_map(|&v| self.scalar_of(v));
        let handles: Vec<_> = values
            .iter()
            .map(|&v| self.concrete(v, want, loc))
            .collect();
        if !broadcast {
            return handles;
        }
        let size = handles
            .iter()
            .filter_map(|&h| vector_size(&self.inner(h)))
            .max_by_key(|s| *s as u8);
        match size {
            Some(size) => handles
                .into_iter()
                .map(|h| {
                    if matches!(self.inner(h), TypeInner::Scalar(_)) {
                        self.splat(h, size, loc)
                    } else {
                        h
                    }
                })
                .collect(),
            None => handles,
        }
    }

    /// `a op b`.
    pub fn binary(&mut self, op: BinOp, a: Val, b: Val, loc: Loc) -> Val {
        if matches!(op, BinOp::Shl | BinOp::Shr) {
            return self.shift(op, a, b, loc);
        }
        let naga_op = match op {
            BinOp::Add => BinaryOperator::Add,
            BinOp::Sub => BinaryOperator::Subtract,
            BinOp::Mul => BinaryOperator::Multiply,
            BinOp::Div => BinaryOperator::Divide,
            BinOp::Rem => BinaryOperator::Modulo,
            BinOp::Lt => BinaryOperator::Less,
            BinOp::Le => BinaryOperator::LessEqual,
            BinOp::Gt => BinaryOperator::Greater,
            BinOp::Ge => BinaryOperator::GreaterEqual,
            BinOp::Eq => BinaryOperator::Equal,
            BinOp::Ne => BinaryOperator::NotEqual,
            BinOp::And => BinaryOperator::LogicalAnd,
            BinOp::Or => BinaryOperator::LogicalOr,
            BinOp::BitAnd => BinaryOperator::And,
            BinOp::BitOr => BinaryOperator::InclusiveOr,
            BinOp::BitXor => BinaryOperator::ExclusiveOr,
            BinOp::Shl | BinOp::Shr => unreachable!("shifts are lowered by `shift`"),
        };
        // naga multiplies vectors and matrices by scalars natively; every other mix
        // of a vector and a scalar is a componentwise operation on a splatted scalar.
        let mixed_multiply = op == BinOp::Mul && {
            let (sa, sb) = (self.shape(a), self.shape(b));
            sa != sb
                && (sa == Shape::Matrix
                    || sb == Shape::Matrix
                    || sa == Shape::Scalar
                    || sb == Shape::Scalar)
        };
        let handles = self.unify(&[a, b], !mixed_multiply, loc);
        let (left, right) = (handles[0], handles[1]);
        if matches!(op, BinOp::BitAnd | BinOp::BitOr | BinOp::BitXor)
            && matches!(
                self.inner(left).scalar_kind(),
                Some(ScalarKind::Float) | None
            )
        {
            self.error(
                loc,
                "`&`, `|` and `^` work on i32, u32 and bool values (and their vectors), not on floats",
            );
        }
        if op == BinOp::Rem
            && matches!(
                self.inner(left),
                TypeInner::Vector {
                    size: VectorSize::Quad,
                    ..
                }
            )
        {
            self.error(
                loc,
                "`%` on Vec4 is floored in glam's SIMD Vec4 but truncated in WGSL and on every \
                 other DSL path, so the CPU function would disagree with the GPU; write \
                 `fmod(a, b)`",
            );
        }
        let vector = vector_size(&self.inner(left)).is_some();
        // naga has no `^` on bool: it is inequality there, componentwise on vectors.
        let naga_op = match naga_op {
            BinaryOperator::ExclusiveOr
                if self.inner(left).scalar_kind() == Some(ScalarKind::Bool) =>
            {
                BinaryOperator::NotEqual
            }
            op => op,
        };
        let expr = Expression::Binary {
            op: naga_op,
            left,
            right,
        };
        // A comparison or logic the facts decide is its answer (`ir::facts`).
        if !vector {
            if let Fact::Bool(b) = facts::transfer(&expr, |h| self.fact(h)) {
                self.note_fold();
                return Val::Expr(self.literal(naga::Literal::Bool(b), loc));
            }
        }
        let result = self.append(expr, loc);
        match op {
            BinOp::Eq if vector => Val::Expr(self.append(
                Expression::Relational {
                    fun: RelationalFunction::All,
                    argument: result,
                },
                loc,
            )),
            BinOp::Ne if vector => Val::Expr(self.append(
                Expression::Relational {
                    fun: RelationalFunction::Any,
                    argument: result,
                },
                loc,
            )),
            _ => Val::Expr(result),
        }
    }

    /// `a << b` or `a >> b` with WGSL's meaning: `a` an integer scalar or vector, `b` a
    /// `u32` of its shape (a scalar amount is splatted), taken modulo 32. A constant
    /// amount of 32 or more is an error, as WGSL makes it one; any other constant is
    /// used as it is, and a run-time amount is masked with `& 31u`, since SPIR-V, MSL and
    /// GLSL leave wider shifts undefined.
    fn shift(&mut self, op: BinOp, a: Val, b: Val, loc: Loc) -> Val {
        let symbol = if op == BinOp::Shl { "<<" } else { ">>" };
        let left = self.concrete(a, None, loc);
        let left_inner = self.inner(left);
        if !matches!(
            left_inner.scalar_kind(),
            Some(ScalarKind::Sint | ScalarKind::Uint)
        ) {
            self.error(
                loc,
                format!("`{symbol}` shifts i32 and u32 values (and their vectors)"),
            );
            return Val::Expr(left);
        }
        let constant = self.integer_constant(b);
        if let Some(n) = constant {
            if !(0..32).contains(&n) {
                self.error(
                    loc,
                    format!(
                        "a constant shift by {n} is outside 0 to 31, which WGSL rejects for a 32-bit value; shift by 0 to 31"
                    ),
                );
            }
        }
        let mut amount = match constant {
            Some(n) => self.literal(naga::Literal::U32((n & 31) as u32), loc),
            None => self.concrete(b, Some(Scalar::U32), loc),
        };
        if self.inner(amount).scalar_kind() != Some(ScalarKind::Uint) {
            self.error(
                loc,
                format!("the amount of `{symbol}` is a u32 in WGSL; write `n as u32`"),
            );
            return Val::Expr(left);
        }
        if constant.is_none() {
            let mask = self.literal(naga::Literal::U32(31), loc);
            let mask = match vector_size(&self.inner(amount)) {
                Some(size) => self.splat(mask, size, loc),
                None => mask,
            };
            amount = self.append(
                Expression::Binary {
                    op: BinaryOperator::And,
                    left: amount,
                    right: mask,
                },
                loc,
            );
        }
        match (vector_size(&left_inner), vector_size(&self.inner(amount))) {
            (Some(size), None) => amount = self.splat(amount, size, loc),
            (None, Some(_)) => {
                self.error(
                    loc,
                    format!("`{symbol}` by a vector shifts a vector of the same width"),
                );
                return Val::Expr(left);
            }
            _ => {}
        }
        let op = if op == BinOp::Shl {
            BinaryOperator::ShiftLeft
        } else {
            BinaryOperator::ShiftRight
        };
        Val::Expr(self.append(
            Expression::Binary {
                op,
                left,
                right: amount,
            },
            loc,
        ))
    }

    /// The value of an integer literal (`3`, `3u32`, `-1i32` once negated is not one).
    fn integer_constant(&self, value: Val) -> Option<i64> {
        match value {
            Val::AbstractInt(n) => Some(n),
            Val::Expr(h) => match self.func.expressions[h] {
                Expression::Literal(naga::Literal::U32(n)) => Some(i64::from(n)),
                Expression::Literal(naga::Literal::I32(n)) => Some(i64::from(n)),
                _ => None,
            },
            _ => None,
        }
    }

    fn shape(&self, value: Val) -> Shape {
        let inner = match value {
            Val::Expr(h) => self.inner(h),
            Val::Place(h) => match self.inner(h) {
                TypeInner::Pointer { base, .. } => self.mb.module.types[base].inner.clone(),
                TypeInner::ValuePointer { size: None, .. } => return Shape::Scalar,
                TypeInner::ValuePointer { size: Some(_), .. } => return Shape::Vector,
                other => other,
            },
            _ => return Shape::Scalar,
        };
        match inner {
            TypeInner::Vector { .. } => Shape::Vector,
            TypeInner::Matrix { .. } => Shape::Matrix,
            _ => Shape::Scalar,
        }
    }

    /// `op a`.
    pub fn unary(&mut self, op: UnOp, a: Val, loc: Loc) -> Val {
        let expr = self.concrete(a, None, loc);
        let op = match (op, self.inner(expr).scalar()) {
            (UnOp::Neg, _) => UnaryOperator::Negate,
            (UnOp::Not, Some(Scalar::BOOL)) => UnaryOperator::LogicalNot,
            (UnOp::Not, _) => UnaryOperator::BitwiseNot,
        };
        Val::Expr(self.append(Expression::Unary { op, expr }, loc))
    }

    /// `a as T` between f32, i32 and u32 (and from bool).
    pub fn cast(&mut self, a: Val, to: TypeFn, loc: Loc) -> Val {
        let to = to(self.mb);
        let Some(scalar) = self.mb.module.types[to].inner.scalar() else {
            self.error(loc, "`as` converts between f32, i32 and u32 only");
            return a;
        };
        let expr = self.concrete(a, None, loc);
        if self.inner(expr).scalar() == Some(scalar) {
            return Val::Expr(expr);
        }
        Val::Expr(self.append(
            Expression::As {
                expr,
                kind: scalar.kind,
                convert: Some(scalar.width),
            },
            loc,
        ))
    }

    /// `base.name`: a vector component, a matrix column (`x_axis`..), or a struct
    /// member. Reading through a place keeps a place, so only the member is loaded.
    pub fn field(&mut self, base: Val, name: &str, loc: Loc) -> Val {
        let (handle, place) = match base {
            Val::Place(h) => (h, true),
            other => (self.concrete(other, None, loc), false),
        };
        let mut inner = self.inner(handle);
        if let TypeInner::Pointer { base, .. } = inner {
            inner = self.mb.module.types[base].inner.clone();
        }
        let index = match &inner {
            TypeInner::Vector { size, .. } => {
                let index = "xyzw".find(name).filter(|_| name.len() == 1);
                index.filter(|&i| i < *size as usize).map(|i| i as u32)
            }
            TypeInner::Matrix { columns, .. } => ["x_axis", "y_axis", "z_axis", "w_axis"]
                .iter()
                .position(|&c| c == name)
                .filter(|&i| i < *columns as usize)
                .map(|i| i as u32),
            TypeInner::Struct { members, .. } => members
                .iter()
                .position(|m| m.name.as_deref() == Some(name))
                .map(|i| i as u32),
            _ => None,
        };
        let Some(index) = index else {
            self.error(loc, format!("no field `{name}` on this value"));
            return Val::Unit;
        };
        let access = self.append(
            Expression::AccessIndex {
                base: handle,
                index,
            },
            loc,
        );
        if place {
            Val::Place(access)
        } else {
            Val::Expr(access)
        }
    }

    /// `v.xzy()` and the other swizzles glam has.
    pub fn swizzle(&mut self, base: Val, pattern: &str, loc: Loc) -> Val {
        let vector = self.concrete(base, None, loc);
        let components: Option<Vec<SwizzleComponent>> = pattern
            .chars()
            .map(|c| match c {
                'x' => Some(SwizzleComponent::X),
                'y' => Some(SwizzleComponent::Y),
                'z' => Some(SwizzleComponent::Z),
                'w' => Some(SwizzleComponent::W),
                _ => None,
            })
            .collect();
        let size = match pattern.len() {
            2 => VectorSize::Bi,
            3 => VectorSize::Tri,
            4 => VectorSize::Quad,
            _ => {
                self.error(loc, format!("`{pattern}` is not a swizzle"));
                return Val::Unit;
            }
        };
        let Some(components) = components else {
            self.error(loc, format!("`{pattern}` is not a swizzle"));
            return Val::Unit;
        };
        let mut swizzle = [SwizzleComponent::X; 4];
        swizzle[..components.len()].copy_from_slice(&components);
        Val::Expr(self.append(
            Expression::Swizzle {
                size,
                vector,
                pattern: swizzle,
            },
            loc,
        ))
    }

    /// `table[i]` on a `const` array: the element at `i` (an `i32` or `u32`), the index
    /// clamped to the last element as on the CPU (`dsl::index_array`), so that every
    /// target gives the same value where WGSL leaves an out-of-bounds index to the
    /// implementation. A constant index past the end is an error here.
    pub fn index(&mut self, base: Val, index: Val, loc: Loc) -> Val {
        let array = self.concrete(base, None, loc);
        let len = match self.inner(array) {
            TypeInner::Array {
                size: naga::ArraySize::Constant(n),
                ..
            } => n.get(),
            _ => {
                self.error(
                    loc,
                    "indexing works on `const` arrays (`TABLE[i]`); read a vector with `.x`.. or a swizzle",
                );
                return Val::Expr(array);
            }
        };
        let constant = self.integer_constant(index);
        if let Some(n) = constant {
            if !(0..i64::from(len)).contains(&n) {
                self.error(
                    loc,
                    format!(
                        "index {n} is outside this array of {len}: use 0 to {}",
                        len - 1
                    ),
                );
                return Val::Expr(array);
            }
            return Val::Expr(self.append(
                Expression::AccessIndex {
                    base: array,
                    index: n as u32,
                },
                loc,
            ));
        }
        let mut i = self.concrete(index, Some(Scalar::U32), loc);
        match self.inner(i).scalar_kind() {
            Some(ScalarKind::Uint) => {}
            Some(ScalarKind::Sint) => {
                i = self.append(
                    Expression::As {
                        expr: i,
                        kind: ScalarKind::Uint,
                        convert: Some(4),
                    },
                    loc,
                );
            }
            _ => {
                self.error(loc, "an array index is an i32 or a u32");
                return Val::Expr(array);
            }
        }
        let last = self.literal(naga::Literal::U32(len - 1), loc);
        let clamped = self.append(
            Expression::Math {
                fun: naga::MathFunction::Min,
                arg: i,
                arg1: Some(last),
                arg2: None,
                arg3: None,
            },
            loc,
        );
        Val::Expr(self.append(
            Expression::Access {
                base: array,
                index: clamped,
            },
            loc,
        ))
    }

    /// glam's `v.extend(s)`: the float vector `v` with the scalar `s` after its last
    /// component (`Vec2` → `Vec3`, `Vec3` → `Vec4`).
    pub fn extend_vector(&mut self, v: Val, s: Val, loc: Loc) -> Val {
        let vector = self.concrete(v, None, loc);
        let size = match self.inner(vector) {
            TypeInner::Vector {
                size: VectorSize::Bi,
                scalar: Scalar::F32,
            } => VectorSize::Tri,
            TypeInner::Vector {
                size: VectorSize::Tri,
                scalar: Scalar::F32,
            } => VectorSize::Quad,
            _ => {
                self.error(loc, "`.extend(s)` extends a Vec2 or a Vec3 by one f32");
                return Val::Expr(vector);
            }
        };
        let scalar = self.concrete(s, Some(Scalar::F32), loc);
        let ty = self.mb.insert_type(
            None,
            TypeInner::Vector {
                size,
                scalar: Scalar::F32,
            },
        );
        Val::Expr(self.append(
            Expression::Compose {
                ty,
                components: vec![vector, scalar],
            },
            loc,
        ))
    }

    /// glam's `v.truncate()`: the vector without its last component (`Vec3` → `Vec2`,
    /// `Vec4` → `Vec3`).
    pub fn truncate_vector(&mut self, v: Val, loc: Loc) -> Val {
        let vector = self.concrete(v, None, loc);
        match vector_size(&self.inner(vector)) {
            Some(VectorSize::Tri) => self.swizzle(Val::Expr(vector), "xy", loc),
            Some(VectorSize::Quad) => self.swizzle(Val::Expr(vector), "xyz", loc),
            _ => {
                self.error(
                    loc,
                    "`.truncate()` drops the last component of a Vec3 or a Vec4",
                );
                Val::Expr(vector)
            }
        }
    }

    /// `smoothstep`'s edges, where both are constants: WGSL makes `low >= high` a
    /// const-expression error (the emitted WGSL would not compile), so it is one here,
    /// at the call.
    fn check_constant_edges(&mut self, edges: &[Handle<Expression>], loc: Loc) {
        let constant = |f: &Self, h: Handle<Expression>| -> Option<Vec<f32>> {
            let scalar = |h| match f.func.expressions[h] {
                Expression::Literal(naga::Literal::F32(v)) => Some(v),
                _ => None,
            };
            match &f.func.expressions[h] {
                Expression::Splat { value, .. } => scalar(*value).map(|v| vec![v]),
                Expression::Compose { components, .. } => {
                    components.iter().map(|&c| scalar(c)).collect()
                }
                _ => scalar(h).map(|v| vec![v]),
            }
        };
        let (Some(low), Some(high)) = (constant(self, edges[0]), constant(self, edges[1])) else {
            return;
        };
        let n = low.len().max(high.len());
        let at = |v: &[f32], i: usize| v[i.min(v.len() - 1)];
        if (0..n).any(|i| at(&low, i) >= at(&high, i)) {
            self.error(
                loc,
                "`smoothstep` with constant edges needs the first below the second: WGSL rejects `low >= high` when both are constants; order the edges, or write `smoothstep_stable(low, high, x)`, which gives the mirrored curve for reversed edges on every target"
                    .to_owned(),
            );
        }
    }

    /// An intrinsic call, lowered as its table row says.
    pub fn intrinsic(&mut self, name: &str, lowering: Lowering, args: &[Val], loc: Loc) -> Val {
        let stage_ok = !matches!(lowering, Lowering::Derivative(..) | Lowering::Sample)
            || matches!(self.stage, None | Some(naga::ShaderStage::Fragment));
        if !stage_ok {
            let advice = if lowering == Lowering::Sample {
                "implicit-level sampling needs the derivatives of neighbouring pixels; in this \
                 stage write `sample_level(texture, sampler, uv, 0.0)`"
            } else {
                "derivatives are differences between the pixels of a 2x2 quad; compute this \
                 value in the fragment stage"
            };
            self.error(
                loc,
                format!("`{name}` works in the fragment stage only: {advice}"),
            );
        }
        match lowering {
            Lowering::Math(fun) | Lowering::Geometric(fun) => {
                let broadcast = matches!(lowering, Lowering::Math(_));
                let handles = self.unify(args, broadcast, loc);
                if fun == naga::MathFunction::SmoothStep {
                    self.check_constant_edges(&handles[..2], loc);
                }
                if let Some(kept) = self.bound_already_met(fun, &handles) {
                    self.note_fold();
                    return Val::Expr(kept);
                }
                Val::Expr(self.append(
                    Expression::Math {
                        fun,
                        arg: handles[0],
                        arg1: handles.get(1).copied(),
                        arg2: handles.get(2).copied(),
                        arg3: handles.get(3).copied(),
                    },
                    loc,
                ))
            }
            Lowering::Binary(op) => self.binary(op, args[0], args[1], loc),
            Lowering::Derivative(axis, ctrl) => {
                let expr = self.concrete(args[0], Some(Scalar::F32), loc);
                Val::Expr(self.append(Expression::Derivative { axis, ctrl, expr }, loc))
            }
            Lowering::Select => {
                let handles = self.unify(&args[..2], true, loc);
                let condition = self.concrete(args[2], Some(Scalar::BOOL), loc);
                if let Some(kept) = self.select_decided(condition, handles[1], handles[0]) {
                    self.note_fold();
                    return Val::Expr(kept);
                }
                Val::Expr(self.append(
                    Expression::Select {
                        condition,
                        accept: handles[1],
                        reject: handles[0],
                    },
                    loc,
                ))
            }
            Lowering::Compose(size) => {
                let ty = self.mb.insert_type(
                    None,
                    TypeInner::Vector {
                        size,
                        scalar: Scalar::F32,
                    },
                );
                let components: Vec<_> = args
                    .iter()
                    .map(|&a| self.concrete(a, Some(Scalar::F32), loc))
                    .collect();
                let components = self.whole_vector_prefix(components);
                Val::Expr(self.append(Expression::Compose { ty, components }, loc))
            }
            Lowering::Splat(size) => {
                let value = self.concrete(args[0], Some(Scalar::F32), loc);
                Val::Expr(self.splat(value, size, loc))
            }
            Lowering::Sample | Lowering::SampleLevel => {
                let image = self.concrete(args[0], None, loc);
                let sampler = self.concrete(args[1], None, loc);
                let coordinate = self.concrete(args[2], Some(Scalar::F32), loc);
                let level = if lowering == Lowering::Sample {
                    SampleLevel::Auto
                } else {
                    SampleLevel::Exact(self.concrete(args[3], Some(Scalar::F32), loc))
                };
                Val::Expr(self.append(
                    Expression::ImageSample {
                        image,
                        sampler,
                        gather: None,
                        coordinate,
                        array_index: None,
                        offset: None,
                        level,
                        depth_ref: None,
                        clamp_to_edge: false,
                    },
                    loc,
                ))
            }
        }
    }
}

impl FnBuilder<'_> {
    /// `min`, `max`, `clamp` or `saturate` of a value the facts already put inside the
    /// bounds: the value itself. Equal zeros of either sign are not taken as inside, so
    /// the sign of a zero result stays what the intrinsic gives.
    fn bound_already_met(
        &self,
        fun: MathFunction,
        handles: &[Handle<Expression>],
    ) -> Option<Handle<Expression>> {
        let x = *handles.first()?;
        let r = self.fact(x).range();
        if r.nan {
            return None;
        }
        let at_or_below = |bound: facts::Range| {
            !bound.nan && (r.hi < bound.lo || (r.hi == bound.lo && bound.lo != 0.0))
        };
        let at_or_above = |bound: facts::Range| {
            !bound.nan && (r.lo > bound.hi || (r.lo == bound.hi && bound.hi != 0.0))
        };
        let arg = |i: usize| handles.get(i).map(|&h| self.fact(h).range());
        let met = match fun {
            MathFunction::Min => at_or_below(arg(1)?),
            MathFunction::Max => at_or_above(arg(1)?),
            MathFunction::Clamp => {
                (at_or_above(arg(1)?)
                    || (r.lo >= 0.0 && !r.neg_zero && arg(1)? == facts::Range::exact(0.0)))
                    && at_or_below(arg(2)?)
            }
            MathFunction::Saturate => r.lo >= 0.0 && !r.neg_zero && r.hi <= 1.0,
            _ => false,
        };
        met.then_some(x)
    }

    /// `select(reject, accept, condition)` that the facts decide: the branch taken when
    /// the condition is known, or `accept` where the only values that fail the
    /// condition are `reject` itself (`facts::select_keeps`: the lower bound of a clamp
    /// that the value already meets).
    fn select_decided(
        &self,
        condition: Handle<Expression>,
        accept: Handle<Expression>,
        reject: Handle<Expression>,
    ) -> Option<Handle<Expression>> {
        match self.fact(condition) {
            Fact::Bool(true) => return Some(accept),
            Fact::Bool(false) => return Some(reject),
            _ => {}
        }
        let Expression::Binary { op, left, right } = self.func.expressions[condition] else {
            return None;
        };
        if left != accept {
            return None;
        }
        let bound = self.fact(right).range();
        let reject_value = facts::exact_value(self.fact(reject).range())?;
        facts::select_keeps(op, self.fact(accept).range(), bound, reject_value).then_some(accept)
    }
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Shape {
    Scalar,
    Vector,
    Matrix,
}
