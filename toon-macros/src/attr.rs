//! The stage-binding attributes of parameters and struct fields, `#[location(N)]` and
//! `#[builtin(NAME)]`, parsed in one place for `#[shader]` and the derives. A builtin's
//! name is resolved to [`Builtin`] here, so a misspelt one is an error at its token
//! during the parse, collected with the others.

use proc_macro2::TokenStream;
use quote::quote;

use crate::ctxt::Ctxt;

/// A stage input or output's binding.
#[derive(Clone, Copy)]
pub enum IoBinding {
    /// `#[location(N)]`.
    Location(u32),
    /// `#[builtin(NAME)]`.
    Builtin(Builtin),
}

/// The builtins the DSL accepts.
#[derive(Clone, Copy)]
pub enum Builtin {
    Position,
    FrontFacing,
    VertexIndex,
    InstanceIndex,
    FragDepth,
    SampleIndex,
}

impl Builtin {
    const ALL: [(&'static str, Builtin); 6] = [
        ("position", Builtin::Position),
        ("front_facing", Builtin::FrontFacing),
        ("vertex_index", Builtin::VertexIndex),
        ("instance_index", Builtin::InstanceIndex),
        ("frag_depth", Builtin::FragDepth),
        ("sample_index", Builtin::SampleIndex),
    ];

    fn named(name: &str) -> Option<Builtin> {
        Self::ALL.iter().find(|(n, _)| *n == name).map(|&(_, b)| b)
    }

    /// naga's `BuiltIn`.
    pub fn tokens(self) -> TokenStream {
        let b = quote!(::toon_core::naga::BuiltIn);
        match self {
            Builtin::Position => quote!(#b::Position { invariant: false }),
            Builtin::FrontFacing => quote!(#b::FrontFacing),
            Builtin::VertexIndex => quote!(#b::VertexIndex),
            Builtin::InstanceIndex => quote!(#b::InstanceIndex),
            Builtin::FragDepth => quote!(#b::FragDepth),
            Builtin::SampleIndex => quote!(#b::SampleIndex),
        }
    }
}

impl IoBinding {
    /// naga's `Binding`: a location is interpolated perspective-correct at the pixel
    /// centre, or flat when `flat` (integers must be, and `#[flat]` asks for it).
    pub fn tokens(self, flat: bool) -> TokenStream {
        match self {
            IoBinding::Location(n) if flat => quote! {
                ::toon_core::naga::Binding::Location {
                    location: #n,
                    interpolation: ::core::option::Option::Some(::toon_core::naga::Interpolation::Flat),
                    sampling: ::core::option::Option::None,
                    blend_src: ::core::option::Option::None,
                    per_primitive: false,
                }
            },
            IoBinding::Location(n) => quote! {
                ::toon_core::naga::Binding::Location {
                    location: #n,
                    interpolation: ::core::option::Option::Some(::toon_core::naga::Interpolation::Perspective),
                    sampling: ::core::option::Option::Some(::toon_core::naga::Sampling::Center),
                    blend_src: ::core::option::Option::None,
                    per_primitive: false,
                }
            },
            IoBinding::Builtin(b) => {
                let b = b.tokens();
                quote! { ::toon_core::naga::Binding::BuiltIn(#b) }
            }
        }
    }
}

/// `#[location(N)]` or `#[builtin(NAME)]` as a binding: `None` for any other attribute
/// (the caller's to read) and for one that does not parse, which is recorded in `cx`.
pub fn io_binding(cx: &Ctxt, attr: &syn::Attribute) -> Option<IoBinding> {
    if attr.path().is_ident("location") {
        match attr
            .parse_args::<syn::LitInt>()
            .and_then(|l| l.base10_parse())
        {
            Ok(n) => Some(IoBinding::Location(n)),
            Err(e) => {
                cx.error_at(e.span(), "expected `#[location(N)]`");
                None
            }
        }
    } else if attr.path().is_ident("builtin") {
        match attr.parse_args::<syn::Ident>() {
            Ok(ident) => match Builtin::named(&ident.to_string()) {
                Some(b) => Some(IoBinding::Builtin(b)),
                None => {
                    let names: Vec<&str> = Builtin::ALL.iter().map(|(n, _)| *n).collect();
                    cx.error_spanned_by(
                        &ident,
                        format!("unknown builtin: use {}", names.join(", ")),
                    );
                    None
                }
            },
            Err(e) => {
                cx.error_at(
                    e.span(),
                    "expected `#[builtin(position)]` or another builtin name",
                );
                None
            }
        }
    } else {
        None
    }
}

/// Whether `attr` is `#[location]` or `#[builtin]` (however well formed).
pub fn is_io_binding(attr: &syn::Attribute) -> bool {
    attr.path().is_ident("location") || attr.path().is_ident("builtin")
}
