//! GL's window conventions as changes to the IR, for GLSL ES written without the Y flip
//! ([`GlslOptions::y_flip`](super::glsl::GlslOptions::y_flip) `false`).
//!
//! The IR uses WebGPU's conventions: clip depth 0..1, and a framebuffer whose y grows
//! downwards. naga's `ADJUST_COORDINATE_SPACE` converts both at once (Y flip and depth
//! remap); a host drawing straight to the screen wants the depth remap alone, and then
//! GL's window y grows upwards, so every y derivative changes sign. Both changes are made
//! here on a copy of the module, before naga writes it.

use naga::{Binding, BuiltIn, Expression, Handle, Literal, Module, Span, Statement, TypeInner};

use crate::ir::rewrite::{wrap_expressions, Unsupported};

/// Negates every y derivative (`dpdy`, `dpdyCoarse`, `dpdyFine`) in every function of
/// `module`, for a fragment stage whose window y grows upwards. Returns how many were
/// negated; the error names a construct the rewrite cannot renumber.
///
/// Most uses do not care (`fwidth` and `abs` drop the sign), but the chapter's halftone
/// width `length(ddx - ddy)` does: unnegated it becomes `length(ddx + ddy)`, which blurs
/// dots along the other diagonal.
pub(super) fn negate_y_derivatives(module: &mut Module) -> Result<usize, Unsupported> {
    let negate = |expression: &Expression, h: Handle<Expression>| match expression {
        Expression::Derivative {
            axis: naga::DerivativeAxis::Y,
            ..
        } => Some(Expression::Unary {
            op: naga::UnaryOperator::Negate,
            expr: h,
        }),
        _ => None,
    };
    let mut negated = 0;
    for (_, function) in module.functions.iter_mut() {
        negated += wrap_expressions(function, negate)?;
    }
    for entry in &mut module.entry_points {
        negated += wrap_expressions(&mut entry.function, negate)?;
    }
    Ok(negated)
}

/// Remaps the clip-space depth of the vertex entry point `entry` of `module` from
/// WebGPU's 0..1 to GL's -1..1 (`z' = 2z - w`, what `ADJUST_COORDINATE_SPACE` computes),
/// at every `return`, leaving y as it is. The error says why the entry point's result
/// has no position to remap.
pub(super) fn gl_depth_range(module: &mut Module, entry: usize) -> Result<(), String> {
    let result = module.entry_points[entry]
        .function
        .result
        .clone()
        .ok_or("the vertex entry point returns nothing")?;
    let is_position = |binding: &Option<Binding>| {
        matches!(binding, Some(Binding::BuiltIn(BuiltIn::Position { .. })))
    };
    // Where the position is: the result itself, or one member of the result struct.
    let member = if is_position(&result.binding) {
        None
    } else {
        match &module.types[result.ty].inner {
            TypeInner::Struct { members, .. } => Some((
                members
                    .iter()
                    .position(|m| is_position(&m.binding))
                    .ok_or("the vertex entry point's result has no @builtin(position)")?,
                members.len(),
            )),
            _ => return Err("the vertex entry point's result is not its position".to_owned()),
        }
    };
    let vec4 = match member {
        None => result.ty,
        Some((i, _)) => match &module.types[result.ty].inner {
            TypeInner::Struct { members, .. } => members[i].ty,
            _ => unreachable!("checked above"),
        },
    };
    let function = &mut module.entry_points[entry].function;
    remap_returns(
        &mut function.body,
        &mut function.expressions,
        &mut |arena: &mut naga::Arena<Expression>, value| {
            let span = Span::UNDEFINED;
            // The literal needs no `Emit`, so it goes before the emitted range.
            let two = arena.append(Expression::Literal(Literal::F32(2.0)), span);
            let mut append = |e: Expression| arena.append(e, span);
            let (position, members) = match member {
                None => (value, Vec::new()),
                Some((i, count)) => {
                    let members: Vec<_> = (0..count as u32)
                        .map(|index| append(Expression::AccessIndex { base: value, index }))
                        .collect();
                    (members[i], members)
                }
            };
            let first = if members.is_empty() {
                None
            } else {
                Some(members[0])
            };
            let component = |arena: &mut naga::Arena<Expression>, index| {
                arena.append(
                    Expression::AccessIndex {
                        base: position,
                        index,
                    },
                    span,
                )
            };
            let [x, y, z, w] = [0, 1, 2, 3].map(|i| component(arena, i));
            let doubled = arena.append(
                Expression::Binary {
                    op: naga::BinaryOperator::Multiply,
                    left: z,
                    right: two,
                },
                span,
            );
            let depth = arena.append(
                Expression::Binary {
                    op: naga::BinaryOperator::Subtract,
                    left: doubled,
                    right: w,
                },
                span,
            );
            let remapped = arena.append(
                Expression::Compose {
                    ty: vec4,
                    components: vec![x, y, depth, w],
                },
                span,
            );
            let out = match member {
                None => remapped,
                Some((i, _)) => {
                    let mut components = members;
                    components[i] = remapped;
                    arena.append(
                        Expression::Compose {
                            ty: result.ty,
                            components,
                        },
                        span,
                    )
                }
            };
            (first.unwrap_or(x), out)
        },
    );
    Ok(())
}

/// What [`remap_returns`] asks for each returned value: appends the new value's
/// expressions, and gives the first of them to emit and the new value.
type Remap<'a> = dyn FnMut(
        &mut naga::Arena<Expression>,
        Handle<Expression>,
    ) -> (Handle<Expression>, Handle<Expression>)
    + 'a;

/// Replaces the value of every `return` in `block` (and the blocks inside it) by what
/// `remap` appends for it, with an `Emit` of the new expressions right before the
/// `return`.
fn remap_returns(
    block: &mut naga::Block,
    arena: &mut naga::Arena<Expression>,
    remap: &mut Remap<'_>,
) {
    let mut out = naga::Block::with_capacity(block.len() + 1);
    for (statement, span) in std::mem::take(block).span_into_iter() {
        let statement = match statement {
            Statement::Return { value: Some(value) } => {
                let (first, last) = remap(arena, value);
                out.push(
                    Statement::Emit(naga::Range::new_from_bounds(first, last)),
                    span,
                );
                Statement::Return { value: Some(last) }
            }
            Statement::Block(mut inner) => {
                remap_returns(&mut inner, arena, remap);
                Statement::Block(inner)
            }
            Statement::If {
                condition,
                mut accept,
                mut reject,
            } => {
                remap_returns(&mut accept, arena, remap);
                remap_returns(&mut reject, arena, remap);
                Statement::If {
                    condition,
                    accept,
                    reject,
                }
            }
            Statement::Switch {
                selector,
                mut cases,
            } => {
                for case in &mut cases {
                    remap_returns(&mut case.body, arena, remap);
                }
                Statement::Switch { selector, cases }
            }
            Statement::Loop {
                mut body,
                mut continuing,
                break_if,
            } => {
                remap_returns(&mut body, arena, remap);
                remap_returns(&mut continuing, arena, remap);
                Statement::Loop {
                    body,
                    continuing,
                    break_if,
                }
            }
            other => other,
        };
        out.push(statement, span);
    }
    *block = out;
}
