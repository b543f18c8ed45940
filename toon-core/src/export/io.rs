//! The location-bound inputs and outputs of an entry point (vertex attributes,
//! varyings, fragment outputs), in the order naga's writers declare them: what the GLSL
//! writer names and the manifest lists.

use naga::{Binding, Handle, Interpolation, Sampling, Type, TypeInner};

/// A location-bound input or output of an entry point, in the order naga's writers
/// declare them: arguments (or result) first, struct members in member order.
#[derive(Debug, Clone)]
pub(crate) struct IoSlot {
    pub name: Option<String>,
    pub location: u32,
    pub ty: Handle<Type>,
    pub interpolation: Option<Interpolation>,
    pub sampling: Option<Sampling>,
}

/// The location-bound inputs (`output == false`) or outputs of `ep`.
pub(crate) fn stage_io(module: &naga::Module, ep: &naga::EntryPoint, output: bool) -> Vec<IoSlot> {
    let mut slots = Vec::new();
    let mut visit = |name: Option<&String>, binding: Option<&Binding>, ty: Handle<Type>| {
        let mut add = |name: Option<&String>, binding: Option<&Binding>, ty| {
            if let Some(&Binding::Location {
                location,
                interpolation,
                sampling,
                ..
            }) = binding
            {
                slots.push(IoSlot {
                    name: name.cloned(),
                    location,
                    ty,
                    interpolation,
                    sampling,
                });
            }
        };
        match module.types[ty].inner {
            TypeInner::Struct { ref members, .. } if binding.is_none() => {
                for member in members {
                    add(member.name.as_ref(), member.binding.as_ref(), member.ty);
                }
            }
            _ => add(name, binding, ty),
        }
    };
    if output {
        if let Some(result) = &ep.function.result {
            visit(None, result.binding.as_ref(), result.ty);
        }
    } else {
        for arg in &ep.function.arguments {
            visit(arg.name.as_ref(), arg.binding.as_ref(), arg.ty);
        }
    }
    slots
}
