//! WGSL's uniformity rule for derivatives and implicit-level sampling, checked on a
//! module toon built: `dpdx`, `fwidth`, `sample` without a level (and any call to a
//! function that does one of them) must run in uniform control flow. naga's validator
//! does not enforce the rule in fragment stages, but WGSL's does (Chrome's, for one),
//! so a module that breaks it would emit WGSL that does not compile there.
//!
//! The analysis follows WGSL's rules as far as the DSL's control flow reaches: a branch
//! (`if`, `switch`) on a value naga's analyzer finds non-uniform (one that depends on a
//! fragment input or a texture read) makes its arms non-uniform; a loop whose body can
//! leave it under such a branch is non-uniform as a whole; a `return` under one makes
//! the rest of the function non-uniform. `discard` does not (WGSL demotes the
//! invocation to a helper).

use naga::valid::{FunctionInfo, ModuleInfo};
use naga::{Block, Expression, Function, Handle, SampleLevel, Span, Statement};

use super::error::Loc;

/// One place that breaks the rule.
pub(crate) struct Breach {
    /// The function it is in.
    pub function: String,
    /// What needs uniform control flow there.
    pub what: String,
    /// Where it is (a span of the module).
    pub span: Span,
    /// The branch's condition that makes it non-uniform.
    pub condition: Span,
}

/// Every place of `module` that needs uniform control flow and is not in it.
pub(crate) fn breaches(module: &naga::Module, info: &ModuleInfo) -> Vec<Breach> {
    // Whether each function (callees come first in the arena) needs uniform control
    // flow at its call sites.
    let mut needs = Vec::with_capacity(module.functions.len());
    for (_, function) in module.functions.iter() {
        let own = function
            .expressions
            .iter()
            .any(|(_, e)| needing(e).is_some());
        let calls = calls_needing(&function.body, &needs);
        needs.push(own || calls);
    }
    let mut out = Vec::new();
    for (handle, function) in module.functions.iter() {
        Walk::new(module, function, &info[handle], &needs, &mut out).block(&function.body, None);
    }
    for (i, entry) in module.entry_points.iter().enumerate() {
        let function = &entry.function;
        Walk::new(module, function, info.get_entry_point(i), &needs, &mut out)
            .block(&function.body, None);
    }
    out
}

/// What of `expression` needs uniform control flow.
fn needing(expression: &Expression) -> Option<&'static str> {
    match expression {
        Expression::ImageSample {
            level: SampleLevel::Auto | SampleLevel::Bias(_),
            gather: None,
            ..
        } => Some("implicit-level `sample` (it takes the derivatives of the coordinates)"),
        Expression::Derivative { .. } => Some("a derivative (`dpdx`, `dpdy`, `fwidth`)"),
        _ => None,
    }
}

/// Whether `block` calls a function that needs uniform control flow.
fn calls_needing(block: &Block, needs: &[bool]) -> bool {
    block.iter().any(|statement| match statement {
        Statement::Call { function, .. } => needs.get(function.index()).copied().unwrap_or(false),
        Statement::Block(b) => calls_needing(b, needs),
        Statement::If { accept, reject, .. } => {
            calls_needing(accept, needs) || calls_needing(reject, needs)
        }
        Statement::Switch { cases, .. } => cases.iter().any(|c| calls_needing(&c.body, needs)),
        Statement::Loop {
            body, continuing, ..
        } => calls_needing(body, needs) || calls_needing(continuing, needs),
        _ => false,
    })
}

struct Walk<'a> {
    module: &'a naga::Module,
    function: &'a Function,
    info: &'a FunctionInfo,
    needs: &'a [bool],
    out: &'a mut Vec<Breach>,
    /// Set once a `return` under a non-uniform branch has been passed: everything after
    /// it in the function runs non-uniformly.
    returned: Option<Handle<Expression>>,
}

impl<'a> Walk<'a> {
    fn new(
        module: &'a naga::Module,
        function: &'a Function,
        info: &'a FunctionInfo,
        needs: &'a [bool],
        out: &'a mut Vec<Breach>,
    ) -> Self {
        Walk {
            module,
            function,
            info,
            needs,
            out,
            returned: None,
        }
    }

    fn non_uniform(&self, condition: Handle<Expression>) -> bool {
        self.info[condition].uniformity.non_uniform_result.is_some()
    }

    fn span(&self, expression: Handle<Expression>) -> Span {
        self.function.expressions.get_span(expression)
    }

    fn report(&mut self, what: String, span: Span, condition: Handle<Expression>) {
        let condition = self.span(condition);
        self.out.push(Breach {
            function: self.function.name.clone().unwrap_or_default(),
            what,
            span,
            condition,
        });
    }

    /// Walks `block`, under the non-uniform condition `under` if any.
    fn block(&mut self, block: &Block, under: Option<Handle<Expression>>) {
        for (statement, span) in block.span_iter() {
            let under = under.or(self.returned);
            match statement {
                Statement::Emit(range) => {
                    if let Some(condition) = under {
                        for handle in range.clone() {
                            if let Some(what) = needing(&self.function.expressions[handle]) {
                                self.report(what.to_owned(), self.span(handle), condition);
                            }
                        }
                    }
                }
                Statement::Call { function, .. } => {
                    if let Some(condition) = under {
                        if self.needs.get(function.index()).copied().unwrap_or(false) {
                            let name = self.module.functions[*function]
                                .name
                                .clone()
                                .unwrap_or_default();
                            self.report(
                                format!("a call to `{name}`, which samples or takes a derivative"),
                                *span,
                                condition,
                            );
                        }
                    }
                }
                Statement::Block(b) => self.block(b, under),
                Statement::If {
                    condition,
                    accept,
                    reject,
                } => {
                    let inner = under.or(self.non_uniform(*condition).then_some(*condition));
                    self.block(accept, inner);
                    self.block(reject, inner);
                    if inner.is_some() && (returns(accept) || returns(reject)) {
                        self.returned = self.returned.or(inner);
                    }
                }
                Statement::Switch { selector, cases } => {
                    let inner = under.or(self.non_uniform(*selector).then_some(*selector));
                    for case in cases {
                        self.block(&case.body, inner);
                    }
                    if inner.is_some() && cases.iter().any(|c| returns(&c.body)) {
                        self.returned = self.returned.or(inner);
                    }
                }
                Statement::Loop {
                    body,
                    continuing,
                    break_if,
                } => {
                    let exit = break_if
                        .filter(|c| self.non_uniform(*c))
                        .or_else(|| self.leaves_non_uniformly(body));
                    let inner = under.or(exit);
                    self.block(body, inner);
                    self.block(continuing, inner);
                }
                _ => {}
            }
        }
    }

    /// The non-uniform condition under which `body` can `break` out of its loop (or
    /// `continue` past the rest), if any.
    fn leaves_non_uniformly(&self, body: &Block) -> Option<Handle<Expression>> {
        body.iter().find_map(|statement| match statement {
            Statement::If {
                condition,
                accept,
                reject,
            } if self.non_uniform(*condition)
                && (leaves(accept) || leaves(reject) || returns(accept) || returns(reject)) =>
            {
                Some(*condition)
            }
            Statement::If { accept, reject, .. } => self
                .leaves_non_uniformly(accept)
                .or_else(|| self.leaves_non_uniformly(reject)),
            Statement::Block(b) => self.leaves_non_uniformly(b),
            _ => None,
        })
    }
}

/// Whether `block` can `return` (at any depth outside nested loops it would only leave
/// too).
fn returns(block: &Block) -> bool {
    block.iter().any(|statement| match statement {
        Statement::Return { .. } => true,
        Statement::Block(b) => returns(b),
        Statement::If { accept, reject, .. } => returns(accept) || returns(reject),
        Statement::Switch { cases, .. } => cases.iter().any(|c| returns(&c.body)),
        Statement::Loop { body, .. } => returns(body),
        _ => false,
    })
}

/// Whether `block` can `break` or `continue` its own loop.
fn leaves(block: &Block) -> bool {
    block.iter().any(|statement| match statement {
        Statement::Break | Statement::Continue => true,
        Statement::Block(b) => leaves(b),
        Statement::If { accept, reject, .. } => leaves(accept) || leaves(reject),
        _ => false,
    })
}

/// The message for one breach, with the Rust locations `loc_of` finds.
pub(crate) fn describe(
    breach: &Breach,
    loc_of: impl Fn(Span) -> Option<Loc>,
) -> (Option<Loc>, String) {
    let branch = match loc_of(breach.condition) {
        Some(loc) => format!("the branch at {loc}"),
        None => "a branch".to_owned(),
    };
    (
        loc_of(breach.span),
        format!(
            "{} under {branch}, whose condition differs from pixel to pixel: WGSL requires it \
             in uniform control flow, so the WGSL would not compile; compute it before the \
             branch and pick the result with `select`, or sample with `sample_level`",
            breach.what
        ),
    )
}
