//! Expansion: the untouched function plus a module of the same name holding its
//! `quad` twin, its IR builder (`ir`, `ir_call`) and `module()`.

mod ir;
pub mod quad;
mod scalar;

use crate::ast::{Function, IoBinding, Param, ParamType, Resource, Stage};
use proc_macro2::TokenStream;
use quote::{quote, quote_spanned};

fn strip_param_attrs(item: &mut syn::ItemFn) {
    for input in &mut item.sig.inputs {
        if let syn::FnArg::Typed(pt) = input {
            pt.attrs.clear();
        }
    }
}

fn twin_param(p: &Param, twin: quad::Twin) -> (TokenStream, TokenStream) {
    let w = twin.width_lit();
    let name = &p.name;
    if p.specialize {
        let ParamType::Value(t) = &p.ty else {
            unreachable!("specialize parameters are values")
        };
        return (quote! { #name: #t }, quote!());
    }
    match &p.ty {
        ParamType::Handle(t) => (quote! { #name: &#t }, quote!()),
        ParamType::Value(t) => {
            let m = p.mutable.then(|| quote!(mut));
            (
                quote! { #name: impl ::core::convert::Into<::toon_core::dsl::Lanes<#t, #w>> },
                quote! { let #m #name: ::toon_core::dsl::Lanes<#t, #w> = #name.into(); },
            )
        }
    }
}

fn ir_param(p: &Param) -> TokenStream {
    let name = &p.name;
    let n = syn::ext::IdentExt::unraw(name).to_string();
    let span = name.span();
    let l = quote_spanned! {span=> ::toon_core::ir::Loc::new(file!(), line!(), column!()) };
    let ty = match &p.ty {
        ParamType::Handle(t) | ParamType::Value(t) => ir::ty_fn(t),
    };
    match &p.resource {
        Some(Resource::Uniform {
            group,
            binding,
            ty: block,
        }) => {
            // The block type's default, where it has one (`ir::declare::DefaultsProbe`).
            quote! {
                let #name = __f.uniform(#n, #ty, #group, #binding, #l);
                __f.declare_uniform_default(#group, #binding, {
                    #[allow(unused_imports)]
                    use ::toon_core::ir::declare::{DefaultBytes as _, NoDefaultBytes as _};
                    (&&::toon_core::ir::declare::DefaultsProbe::<#block>::new()).default_bytes()
                });
            }
        }
        Some(Resource::Handle {
            group,
            binding,
            setup,
        }) => {
            let declare = setup
                .as_ref()
                .map(|setup| quote! { __f.declare_binding(#group, #binding, #setup, #l); });
            quote! {
                let #name = __f.handle(#n, #ty, #group, #binding, #l);
                #declare
            }
        }
        None => {
            let binding = match p.binding {
                Some(b) => {
                    let b = b.tokens(false);
                    quote! { ::core::option::Option::Some(#b) }
                }
                None => quote! { ::core::option::Option::None },
            };
            let method = if p.mutable {
                quote!(param_mut)
            } else {
                quote!(param)
            };
            let semantic = p
                .semantic
                .as_ref()
                .map(|s| quote! { __f.declare_input(#n, #s); });
            quote! { let #name = __f.#method(#n, #ty, #binding, #l); #semantic }
        }
    }
}

/// What a twin binder does for a uniform block, texture or sampler parameter `p` (the
/// `i`th): the statement that binds it once per draw from `__b`, and the one that hands
/// it to each invocation as `__p{i}` (none for a handle, bound as `__p{i}` already).
/// `None` for any other parameter.
fn twin_resource(
    p: &Param,
    i: usize,
    twin: &TokenStream,
) -> Option<(TokenStream, Option<TokenStream>)> {
    let local = quote::format_ident!("__p{}", i);
    let held = quote::format_ident!("__held{}", i);
    let bytes = quote::format_ident!("__bytes{}", i);
    match (&p.resource, &p.ty) {
        (Some(Resource::Uniform { group, binding, ty }), _) => Some((
            quote! {
                let #bytes = __b.uniform_bytes::<#ty>(#group, #binding)?;
                let #held: #ty = <#ty as ::toon_core::ir::ReadUniform>::read_uniform(#bytes);
            },
            Some(quote! {
                let #local: #ty = (&&#twin::UniformProbe::<#ty>::new()).take(&#held, #bytes);
            }),
        )),
        (Some(Resource::Handle { group, binding, .. }), ParamType::Handle(t)) => Some((
            quote! {
                let #local: &'a #t = <#t as #twin::TwinHandle>::bound(__b, #group, #binding)?;
            },
            None,
        )),
        _ => None,
    }
}

/// A fragment entry point's `dsl::twin::FragmentTwin` binder, for renderers that draw
/// any program: its `quad` twin fed from a draw's bindings and a quad's varyings. Only
/// for the signatures a quad carries everything of (input structs, uniform blocks,
/// textures, samplers; a `Vec4` colour); other entry points are interpreted.
fn fragment_twin(f: &Function) -> Option<TokenStream> {
    if !matches!(f.stage, Some(Stage::Fragment)) {
        return None;
    }
    let returns_vec4 = matches!(
        f.result.as_ref(),
        Some(syn::Type::Path(p)) if p.qself.is_none()
            && p.path.segments.last().is_some_and(|s| s.ident == "Vec4" && s.arguments.is_none())
    );
    if !returns_vec4 {
        return None;
    }
    let twin = quote!(::toon_core::dsl::twin);
    let (mut bind, mut per_quad, mut args) = (Vec::new(), Vec::new(), Vec::new());
    for (i, p) in f.params.iter().enumerate() {
        let local = quote::format_ident!("__p{}", i);
        if let Some((bound, each)) = twin_resource(p, i, &twin) {
            bind.push(bound);
            per_quad.extend(each);
            args.push(local);
            continue;
        }
        let held = quote::format_ident!("__held{}", i);
        match (&p.resource, &p.ty, &p.binding) {
            (None, ParamType::Value(t), None) => {
                bind.push(quote! {
                    let #held = <#t as #twin::FragmentInput>::layout(__b)?;
                });
                per_quad.push(quote! {
                    let #local = <#t as #twin::FragmentInput>::read(__q, &#held);
                });
            }
            _ => return None,
        }
        args.push(local);
    }
    Some(quote! {
        /// This fragment entry point's quad twin bound to a draw (see
        /// `toon_core::dsl::twin`).
        #[doc(hidden)]
        pub fn __fragment_twin<'a>(__b: &#twin::TwinBindings<'a>) -> ::core::option::Option<#twin::QuadShader<'a>> {
            #[allow(unused_imports)]
            use #twin::{TakeCopy as _, TakeRead as _};
            #(#bind)*
            ::core::option::Option::Some(::std::boxed::Box::new(move |__q: &#twin::TwinQuad<'_>| -> ::toon_core::dsl::lanes::Vec4x4 {
                #(#per_quad)*
                Self::quad(#(#args),*)
            }))
        }
    })
}

/// A vertex entry point's `dsl::twin::VertexTwin` binder: the Rust function itself run
/// per vertex, its inputs from the attributes by location, its output written by
/// location. Only for input structs, location-bound values, the index builtins, uniform
/// blocks, textures and samplers, returning a stage output struct or a `Vec4`.
fn vertex_twin(f: &Function) -> Option<TokenStream> {
    if !matches!(f.stage, Some(Stage::Vertex)) {
        return None;
    }
    let twin = quote!(::toon_core::dsl::twin);
    let name = &f.name;
    let (mut bind, mut per_vertex, mut args) = (Vec::new(), Vec::new(), Vec::new());
    for (i, p) in f.params.iter().enumerate() {
        let local = quote::format_ident!("__p{}", i);
        if let Some((bound, each)) = twin_resource(p, i, &twin) {
            bind.push(bound);
            per_vertex.extend(each);
            args.push(local);
            continue;
        }
        match (&p.resource, &p.ty, &p.binding) {
            (None, ParamType::Value(t), None) => per_vertex.push(quote! {
                let ::core::option::Option::Some(#local) = <#t as #twin::VertexInput>::read(__attr, __index) else {
                    return false;
                };
            }),
            (None, ParamType::Value(t), Some(IoBinding::Location(l))) => per_vertex.push(quote! {
                let #local = <#t as #twin::VertexValue>::from_attribute(__attr(#l));
            }),
            (None, ParamType::Value(t), Some(IoBinding::Builtin(b))) => {
                let index = match b {
                    crate::attr::Builtin::VertexIndex => quote!(__index),
                    crate::attr::Builtin::InstanceIndex => quote!(0),
                    _ => return None,
                };
                per_vertex.push(quote! {
                    let #local = <#t as #twin::VertexValue>::from_index(#index);
                });
            }
            _ => return None,
        }
        args.push(local);
    }
    let write = match f.result.as_ref() {
        Some(syn::Type::Path(p))
            if p.qself.is_none()
                && p.path
                    .segments
                    .last()
                    .is_some_and(|s| s.ident == "Vec4" && s.arguments.is_none()) =>
        {
            quote! { __out(::core::option::Option::None, #twin::VertexValue::to_components(&__result)); }
        }
        Some(_) => quote! { #twin::VertexOutput::write(&__result, __out); },
        None => return None,
    };
    Some(quote! {
        /// This vertex entry point's Rust form bound to a draw (see `toon_core::dsl::twin`).
        #[doc(hidden)]
        pub fn __vertex_twin<'a>(__b: &#twin::TwinBindings<'a>) -> ::core::option::Option<#twin::VertexShader<'a>> {
            #[allow(unused_imports)]
            use #twin::{TakeCopy as _, TakeRead as _};
            #(#bind)*
            ::core::option::Option::Some(::std::boxed::Box::new(
                move |__attr: &mut dyn FnMut(u32) -> [f32; 4], __index: u32, __out: &mut #twin::VertexSink<'_>| -> bool {
                    #(#per_vertex)*
                    let __result = #name(#(#args),*);
                    #write
                    true
                },
            ))
        }
    })
}

/// Which bodies the forms get.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Bodies {
    /// The function's own, lowered: the normal case.
    Written,
    /// `unreachable!()`: the function has errors, and its forms exist only so callers
    /// compile (see [`fallback`]).
    Unreachable,
}

/// What a function with errors expands to besides them: where its signature parsed,
/// every form with an unreachable body (callers in shader code and on the CPU compile
/// against them); otherwise the function as written, so at least its CPU callers do.
pub fn fallback(f: Function) -> TokenStream {
    if f.signature_ok {
        expand(f, Bodies::Unreachable)
    } else {
        let mut item = f.item;
        strip_param_attrs(&mut item);
        quote!(#[allow(unused, unreachable_code)] #item)
    }
}

pub fn expand(f: Function, bodies: Bodies) -> TokenStream {
    let mut item = f.item.clone();
    strip_param_attrs(&mut item);
    if bodies == Bodies::Written {
        scalar::with_wgsl_operators(&mut item);
    }
    let vis = &item.vis;
    let name = &f.name;
    let name_str = syn::ext::IdentExt::unraw(name).to_string();
    let highp = f.highp;

    // The lane twins.
    let twin = |twin: quad::Twin| {
        let (params, converts): (Vec<_>, Vec<_>) =
            f.params.iter().map(|p| twin_param(p, twin)).unzip();
        let w = twin.width_lit();
        let result = f
            .result
            .as_ref()
            .map(|t| quote! { -> ::toon_core::dsl::Lanes<#t, #w> });
        let body = match bodies {
            Bodies::Written => quad::body(&f.body, f.result.is_some(), twin),
            Bodies::Unreachable => unreachable_body(&name_str),
        };
        let name = twin.ident();
        quote! {
            pub fn #name(#(#params),*) #result {
                #(#converts)*
                #body
            }
        }
    };
    let quad_twin = twin(quad::QUAD);
    let pair_twin = twin(quad::PAIR);

    // The IR builder. `#[specialize]` parameters are arguments of `ir` itself.
    let ir_params: Vec<_> = f
        .params
        .iter()
        .filter(|p| !p.specialize)
        .map(ir_param)
        .collect();
    let spec: Vec<_> = f.params.iter().filter(|p| p.specialize).collect();
    let spec_names: Vec<_> = spec.iter().map(|p| &p.name).collect();
    let spec_decls: Vec<_> = spec
        .iter()
        .map(|p| {
            let name = &p.name;
            let ParamType::Value(t) = &p.ty else {
                unreachable!("specialize parameters are values")
            };
            quote! { #name: #t }
        })
        .collect();
    let spec_defaults: Vec<_> = spec
        .iter()
        .map(|_| quote! { ::core::default::Default::default() })
        .collect();
    let result = f.result.as_ref().map(|t| {
        let ty = ir::ty_fn(t);
        let binding = match (f.stage, is_vec4(t)) {
            (Some(Stage::Vertex), true) => quote! {
                ::core::option::Option::Some(::toon_core::naga::Binding::BuiltIn(::toon_core::naga::BuiltIn::Position { invariant: false }))
            },
            (Some(Stage::Fragment), true) => {
                let b = IoBinding::Location(0).tokens(false);
                quote! { ::core::option::Option::Some(#b) }
            }
            _ => quote! { ::core::option::Option::None },
        };
        quote! { __f.result(#ty, #binding); }
    });
    let ir_body = match bodies {
        Bodies::Written => ir::body(&f.body),
        Bodies::Unreachable => unreachable_body(&name_str),
    };
    let fn_loc =
        quote_spanned! {name.span()=> ::toon_core::ir::Loc::new(file!(), line!(), column!()) };
    let build = quote! {
        |__f: &mut ::toon_core::ir::FnBuilder<'_>| {
            #(#ir_params)*
            #result
            #ir_body
        }
    };
    let (ir_fn, ir_call) = match f.stage {
        None => (
            quote! {
                /// Adds this function, and every function it calls (once each, callees
                /// first), to the module being built.
                pub fn ir(__mb: &mut ::toon_core::ir::ModuleBuilder) -> ::toon_core::naga::Handle<::toon_core::naga::Function> {
                    __mb.function(::core::concat!(::core::module_path!(), "::", #name_str), #name_str, #fn_loc, #build)
                }
            },
            quote! {
                /// Lowers a call to this function inside another shader function.
                /// The callee is built for what is known of `args` (`toon_core::ir::facts`),
                /// so guards the arguments already satisfy are left out.
                pub fn ir_call(__f: &mut ::toon_core::ir::FnBuilder<'_>, args: &[::toon_core::ir::Val], loc: ::toon_core::ir::Loc) -> ::toon_core::ir::Val {
                    let __facts = __f.facts_of(args);
                    let callee = __f.module_builder().function_for(::core::concat!(::core::module_path!(), "::", #name_str), #name_str, #fn_loc, __facts, #build);
                    __f.call_for(callee, args, loc)
                }
            },
        ),
        Some(stage) => {
            let stage = match stage {
                Stage::Vertex => quote!(::toon_core::naga::ShaderStage::Vertex),
                Stage::Fragment => quote!(::toon_core::naga::ShaderStage::Fragment),
            };
            let twin = (spec.is_empty() && bodies == Bodies::Written)
                .then(|| match f.stage {
                    Some(Stage::Fragment) => fragment_twin(&f),
                    _ => vertex_twin(&f),
                })
                .flatten();
            let with_twin = twin.as_ref().map(|_| match f.stage {
                Some(Stage::Fragment) => quote! {
                    .with_fragment_twin(::toon_core::dsl::twin::FragmentTwin::new(Self::__fragment_twin))
                },
                _ => quote! {
                    .with_vertex_twin(::toon_core::dsl::twin::VertexTwin::new(Self::__vertex_twin))
                },
            });
            let entry = spec.is_empty().then(|| {
                quote! {
                    /// This entry point as a part of a program declaration
                    /// (`toon_core::declare::Pass`).
                    pub fn entry() -> ::toon_core::declare::Entry {
                        ::toon_core::declare::Entry::new(Self::PATH, #stage, |__mb| Self::ir(__mb))
                            #with_twin
                    }

                    #twin
                }
            });
            let specialized = (!spec.is_empty()).then(|| {
                quote! {
                    /// A standalone module of this entry point built for the given
                    /// `#[specialize]` choices, or the error that stops it validating.
                    pub fn try_module_for(#(#spec_decls),*) -> ::core::result::Result<::toon_core::naga::Module, ::toon_core::ir::IrError> {
                        let mut __mb = ::toon_core::ir::ModuleBuilder::new();
                        Self::ir(&mut __mb, #(#spec_names),*);
                        __mb.finish()
                    }
                }
            });
            (
                quote! {
                    /// Adds this entry point, and every function it calls, to the module
                    /// being built (for the given `#[specialize]` choices, if it has any).
                    pub fn ir(__mb: &mut ::toon_core::ir::ModuleBuilder, #(#spec_decls),*) {
                        __mb.entry_point(#name_str, #stage, #build)
                    }

                    #entry
                    #specialized
                },
                quote!(),
            )
        }
    };
    // With errors reported, the function as written still compiles for its callers;
    // rustc's warnings about its body would only repeat them.
    let quiet = (bodies == Bodies::Unreachable).then(|| quote!(#[allow(unused, unreachable_code)]));
    quote! {
        #quiet
        #item

        // A braced struct lives in the type namespace only, so it shares the function's
        // name: `name::quad`, `name::ir`.. resolve wherever `name` does (imports, paths,
        // function bodies), and the associated functions see the same scope as the body.
        #[doc = ::core::concat!(
            "The other forms of the `#[shader]` function [`", #name_str, "()`](fn@", #name_str, "): ",
            "`quad` (the same body on a 2x2 quad of lanes), `pair` (on two quads), `ir` and ",
            "`module` (its naga IR), and its `NAME` and `PATH`. Generated by `#[shader]`; it ",
            "shares the function's name so that `", #name_str, "::quad` resolves wherever `",
            #name_str, "` does."
        )]
        #[allow(non_camel_case_types)]
        #vis struct #name {}

        ::toon_core::inventory::submit! {
            ::toon_core::ir::RegisteredShader {
                path: #name::PATH,
                name: #name::NAME,
                highp: #highp,
                try_module: #name::try_module,
            }
        }

        #[allow(unused_variables, unused_mut, unused_braces, unused_parens, non_snake_case, clippy::all)]
        impl #name {
            /// The function's name in the IR and in every emitted file.
            pub const NAME: &'static str = #name_str;

            /// The function's Rust path (`crate::module::name`), as file headers list it.
            pub const PATH: &'static str = ::core::concat!(::core::module_path!(), "::", #name_str);

            /// The same function on a 2x2 quad of lanes; derivatives are lane differences.
            // Always inlined, so that a caller compiled for a wider instruction set (the
            // CPU simulator's fragment stage, see `toon_core::sim`) compiles the whole
            // twin, callees included, that way.
            #[inline(always)]
            #quad_twin

            /// The same function on two 2x2 quads at once, eight lanes: lanes 0 to 3 are
            /// the first quad and 4 to 7 the second, each in quad order. Each lane gets
            /// the bits `quad` gives it; derivatives stay within each quad.
            // Always inlined, as `quad` is.
            #[inline(always)]
            #pair_twin

            #ir_fn
            #ir_call

            /// A standalone module with this function and its callees (with the default of
            /// each `#[specialize]` parameter), or the error (with Rust locations) that
            /// stops it from validating.
            pub fn try_module() -> ::core::result::Result<::toon_core::naga::Module, ::toon_core::ir::IrError> {
                let mut __mb = ::toon_core::ir::ModuleBuilder::new();
                Self::ir(&mut __mb, #(#spec_defaults),*);
                __mb.finish()
            }

            /// A standalone module with this function and its callees, validated.
            ///
            /// # Panics
            /// If the module does not validate; `try_module` returns the error instead.
            pub fn module() -> ::toon_core::naga::Module {
                match Self::try_module() {
                    ::core::result::Result::Ok(m) => m,
                    ::core::result::Result::Err(e) => ::core::panic!("{}", e),
                }
            }
        }
    }
}

/// The body of a form of a function that did not compile.
fn unreachable_body(name: &str) -> TokenStream {
    let message = format!("`{name}` has errors, reported where it is declared");
    quote!(::core::unreachable!(#message))
}

fn is_vec4(t: &syn::Type) -> bool {
    matches!(t, syn::Type::Path(p) if p.path.segments.last().is_some_and(|s| s.ident == "Vec4"))
}
