//! Wrapping chosen expressions of a function in new ones, in naga's append-only arenas.
//!
//! naga requires every expression to refer only to expressions before it, so a pass that
//! puts, say, a negation around an expression cannot append the negation at the end of
//! the arena and point the users at it. [`wrap_expressions`] rebuilds the arena in order
//! instead, placing each wrapper right after the expression it wraps, and renumbers every
//! reference (operands, `Emit` ranges, statements, named expressions, local
//! initialisers) so that the users see the wrapper.

use naga::{Block, Expression, Function, Handle, Statement};

/// A construct [`wrap_expressions`] does not rewrite (ray queries, cooperative matrices,
/// subgroup operations, mesh shaders): toon's shaders have none.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("cannot rewrite the function `{function}`: it uses {construct}, which toon's IR passes do not handle")]
pub struct Unsupported {
    /// The function's name.
    pub function: String,
    /// What it uses, e.g. "the `RayQuery` statement".
    pub construct: String,
}

/// Rebuilds `function` so that each expression for which `wrap` returns a wrapper is
/// followed by it, and every user of the expression uses the wrapper instead.
///
/// `wrap` gets the expression (with its operands already renumbered) and its new handle,
/// which the wrapper refers to. The wrapped expression must be one that an `Emit`
/// covers (not a literal, constant, argument or variable), so that the wrapper is
/// emitted with it. Returns how many expressions were wrapped; the error names what the
/// function uses that cannot be renumbered.
pub fn wrap_expressions(
    function: &mut Function,
    mut wrap: impl FnMut(&Expression, Handle<Expression>) -> Option<Expression>,
) -> Result<usize, Unsupported> {
    let name = function.name.clone().unwrap_or_default();
    let unsupported = |construct: String| Unsupported {
        function: name.clone(),
        construct,
    };
    let old = std::mem::take(&mut function.expressions);
    // Old handle → the handle its users see (the wrapper, where there is one), and the
    // first and last new handles it became (for `Emit` ranges and result slots).
    let mut users = Vec::with_capacity(old.len());
    let mut spans = Vec::with_capacity(old.len());
    let mut wrapped = 0;
    for (h, expression) in old.iter() {
        let span = old.get_span(h);
        let mut expression = expression.clone();
        operands_mut(&mut expression, &mut |x| *x = users[x.index()])
            .map_err(|kind| unsupported(format!("the `{kind}` expression")))?;
        let first = function.expressions.append(expression, span);
        let last = match wrap(&function.expressions[first], first) {
            Some(wrapper) => {
                wrapped += 1;
                function.expressions.append(wrapper, span)
            }
            None => first,
        };
        users.push(last);
        spans.push((first, last));
    }
    let renumber = Renumber {
        users: &users,
        spans: &spans,
    };
    function.named_expressions = std::mem::take(&mut function.named_expressions)
        .into_iter()
        .map(|(h, n)| (users[h.index()], n))
        .collect();
    for (_, local) in function.local_variables.iter_mut() {
        if let Some(init) = &mut local.init {
            *init = spans[init.index()].0;
        }
    }
    renumber
        .block(&mut function.body)
        .map_err(|kind| unsupported(format!("the `{kind}` statement")))?;
    Ok(wrapped)
}

/// Applies `f` to every expression handle `expression` refers to. The error is the
/// variant's name where it is not handled.
fn operands_mut(
    expression: &mut Expression,
    f: &mut impl FnMut(&mut Handle<Expression>),
) -> Result<(), &'static str> {
    match expression {
        Expression::Literal(_)
        | Expression::Constant(_)
        | Expression::Override(_)
        | Expression::ZeroValue(_)
        | Expression::FunctionArgument(_)
        | Expression::GlobalVariable(_)
        | Expression::LocalVariable(_)
        | Expression::CallResult(_)
        | Expression::AtomicResult { .. }
        | Expression::WorkGroupUniformLoadResult { .. } => {}
        Expression::Compose { components, .. } => components.iter_mut().for_each(f),
        Expression::Access { base, index } => {
            f(base);
            f(index);
        }
        Expression::AccessIndex { base, .. } => f(base),
        Expression::Splat { value, .. } => f(value),
        Expression::Swizzle { vector, .. } => f(vector),
        Expression::Load { pointer } => f(pointer),
        Expression::ImageSample {
            image,
            sampler,
            coordinate,
            array_index,
            offset,
            level,
            depth_ref,
            ..
        } => {
            f(image);
            f(sampler);
            f(coordinate);
            array_index.iter_mut().for_each(&mut *f);
            offset.iter_mut().for_each(&mut *f);
            match level {
                naga::SampleLevel::Exact(l) | naga::SampleLevel::Bias(l) => f(l),
                naga::SampleLevel::Gradient { x, y } => {
                    f(x);
                    f(y);
                }
                naga::SampleLevel::Auto | naga::SampleLevel::Zero => {}
            }
            depth_ref.iter_mut().for_each(f);
        }
        Expression::ImageLoad {
            image,
            coordinate,
            array_index,
            sample,
            level,
        } => {
            f(image);
            f(coordinate);
            for x in [array_index, sample, level] {
                x.iter_mut().for_each(&mut *f);
            }
        }
        Expression::ImageQuery { image, query } => {
            f(image);
            if let naga::ImageQuery::Size { level: Some(l) } = query {
                f(l);
            }
        }
        Expression::Unary { expr, .. } => f(expr),
        Expression::Binary { left, right, .. } => {
            f(left);
            f(right);
        }
        Expression::Select {
            condition,
            accept,
            reject,
        } => {
            f(condition);
            f(accept);
            f(reject);
        }
        Expression::Derivative { expr, .. } => f(expr),
        Expression::Relational { argument, .. } => f(argument),
        Expression::Math {
            arg,
            arg1,
            arg2,
            arg3,
            ..
        } => {
            f(arg);
            for x in [arg1, arg2, arg3] {
                x.iter_mut().for_each(&mut *f);
            }
        }
        Expression::As { expr, .. } => f(expr),
        Expression::ArrayLength(array) => f(array),
        Expression::RayQueryVertexPositions { .. } => return Err("RayQueryVertexPositions"),
        Expression::RayQueryProceedResult => return Err("RayQueryProceedResult"),
        Expression::RayQueryGetIntersection { .. } => return Err("RayQueryGetIntersection"),
        Expression::SubgroupBallotResult => return Err("SubgroupBallotResult"),
        Expression::SubgroupOperationResult { .. } => return Err("SubgroupOperationResult"),
        Expression::CooperativeLoad { .. } => return Err("CooperativeLoad"),
        Expression::CooperativeMultiplyAdd { .. } => return Err("CooperativeMultiplyAdd"),
    }
    Ok(())
}

/// The statements' side of [`wrap_expressions`].
struct Renumber<'a> {
    users: &'a [Handle<Expression>],
    spans: &'a [(Handle<Expression>, Handle<Expression>)],
}

impl Renumber<'_> {
    fn user(&self, h: &mut Handle<Expression>) {
        *h = self.users[h.index()];
    }

    /// A statement's result slot names the expression itself, never its wrapper.
    fn result(&self, h: &mut Handle<Expression>) {
        *h = self.spans[h.index()].0;
    }

    fn block(&self, block: &mut Block) -> Result<(), &'static str> {
        for statement in block.iter_mut() {
            self.statement(statement)?;
        }
        Ok(())
    }

    fn statement(&self, statement: &mut Statement) -> Result<(), &'static str> {
        match statement {
            Statement::Emit(range) => {
                if let Some((first, last)) = range.first_and_last() {
                    *range = naga::Range::new_from_bounds(
                        self.spans[first.index()].0,
                        self.spans[last.index()].1,
                    );
                }
            }
            Statement::Block(block) => self.block(block)?,
            Statement::If {
                condition,
                accept,
                reject,
            } => {
                self.user(condition);
                self.block(accept)?;
                self.block(reject)?;
            }
            Statement::Switch { selector, cases } => {
                self.user(selector);
                for case in cases {
                    self.block(&mut case.body)?;
                }
            }
            Statement::Loop {
                body,
                continuing,
                break_if,
            } => {
                self.block(body)?;
                self.block(continuing)?;
                if let Some(b) = break_if {
                    self.user(b);
                }
            }
            Statement::Break
            | Statement::Continue
            | Statement::Kill
            | Statement::ControlBarrier(_)
            | Statement::MemoryBarrier(_) => {}
            Statement::Return { value } => {
                if let Some(v) = value {
                    self.user(v);
                }
            }
            Statement::Store { pointer, value } => {
                self.user(pointer);
                self.user(value);
            }
            Statement::ImageStore {
                image,
                coordinate,
                array_index,
                value,
            } => {
                self.user(image);
                self.user(coordinate);
                if let Some(a) = array_index {
                    self.user(a);
                }
                self.user(value);
            }
            Statement::Atomic {
                pointer,
                value,
                result,
                ..
            } => {
                self.user(pointer);
                self.user(value);
                if let Some(r) = result {
                    self.result(r);
                }
            }
            Statement::WorkGroupUniformLoad { pointer, result } => {
                self.user(pointer);
                self.result(result);
            }
            Statement::Call {
                arguments, result, ..
            } => {
                arguments.iter_mut().for_each(|a| self.user(a));
                if let Some(r) = result {
                    self.result(r);
                }
            }
            other => {
                return Err(match other {
                    Statement::ImageAtomic { .. } => "ImageAtomic",
                    Statement::RayQuery { .. } => "RayQuery",
                    Statement::RayPipelineFunction(_) => "RayPipelineFunction",
                    _ => "subgroup or cooperative",
                })
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_wrapped_expression_is_followed_by_its_wrapper_and_its_users_see_the_wrapper() {
        let source = "@fragment fn main(@location(0) v: vec2<f32>) -> @location(0) vec4<f32> {
            let d = dpdy(v);
            let e = d * 2.0;
            return vec4<f32>(e, d.x, 1.0);
        }";
        let mut module = naga::front::wgsl::parse_str(source).unwrap();
        let function = &mut module.entry_points[0].function;
        let wrapped = wrap_expressions(function, |expression, h| {
            matches!(expression, Expression::Derivative { .. }).then_some(Expression::Unary {
                op: naga::UnaryOperator::Negate,
                expr: h,
            })
        })
        .unwrap();
        assert_eq!(wrapped, 1);
        crate::ir::validate(&module, naga::valid::Capabilities::default()).unwrap();
        // Every user of the derivative now reads its negation.
        let function = &module.entry_points[0].function;
        let (derivative, _) = function
            .expressions
            .iter()
            .find(|(_, e)| matches!(e, Expression::Derivative { .. }))
            .unwrap();
        let users: Vec<_> = function
            .expressions
            .iter()
            .filter(|(_, e)| {
                let mut e = (*e).clone();
                let mut found = false;
                operands_mut(&mut e, &mut |x| found |= *x == derivative).unwrap();
                found
            })
            .map(|(_, e)| e.clone())
            .collect();
        assert_eq!(users.len(), 1, "{users:?}");
        assert!(matches!(
            users[0],
            Expression::Unary {
                op: naga::UnaryOperator::Negate,
                ..
            }
        ));
    }
}
