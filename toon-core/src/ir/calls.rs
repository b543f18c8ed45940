//! Who calls whom in a module, and the functions kept at `highp` because of it.

use naga::{Block, Function, Handle, Module, Statement};

/// The functions a function reaches through its calls, itself included, and those of
/// each of `roots`: a set, in module order.
pub fn reachable_functions(
    module: &Module,
    roots: impl IntoIterator<Item = Handle<Function>>,
) -> Vec<Handle<Function>> {
    let mut reached = vec![false; module.functions.len()];
    let mut pending: Vec<Handle<Function>> = roots.into_iter().collect();
    while let Some(handle) = pending.pop() {
        if std::mem::replace(&mut reached[handle.index()], true) {
            continue;
        }
        calls_in(&module.functions[handle].body, &mut pending);
    }
    module
        .functions
        .iter()
        .map(|(handle, _)| handle)
        .filter(|h| reached[h.index()])
        .collect()
}

/// Pushes every function `block` calls, nested blocks included.
fn calls_in(block: &Block, out: &mut Vec<Handle<Function>>) {
    for statement in block.iter() {
        match statement {
            Statement::Call { function, .. } => out.push(*function),
            Statement::Block(inner) => calls_in(inner, out),
            Statement::If { accept, reject, .. } => {
                calls_in(accept, out);
                calls_in(reject, out);
            }
            Statement::Switch { cases, .. } => {
                for case in cases {
                    calls_in(&case.body, out);
                }
            }
            Statement::Loop {
                body, continuing, ..
            } => {
                calls_in(body, out);
                calls_in(continuing, out);
            }
            _ => {}
        }
    }
}

/// The names of the functions of `module` that GLSL ES written with a `mediump`
/// default keeps at `highp` (`PassModule::highp_functions`): every function declared
/// `#[shader(highp)]` that the module holds, and every function those call. A function
/// is matched by its name, as the GLSL writer matches it.
pub fn highp_functions(module: &Module) -> Vec<String> {
    let marked: Vec<&str> = super::registered_shaders()
        .iter()
        .filter(|s| s.highp)
        .map(|s| s.name)
        .collect();
    let roots = module
        .functions
        .iter()
        .filter(|(_, f)| f.name.as_deref().is_some_and(|n| marked.contains(&n)))
        .map(|(handle, _)| handle);
    let mut names: Vec<String> = reachable_functions(module, roots)
        .into_iter()
        .filter_map(|h| module.functions[h].name.clone())
        .collect();
    names.sort_unstable();
    names.dedup();
    names
}
