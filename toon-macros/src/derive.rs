//! `#[derive(ShaderIo)]` (stage inputs and outputs) and `#[derive(Uniform)]` (uniform
//! blocks): the struct's naga type, its layout, its lane twin `<Name>Lanes`, and for
//! uniforms the bytes a host uploads.

use crate::ast::IoBinding;
use crate::ctxt::Ctxt;
use proc_macro2::TokenStream;
use quote::{format_ident, quote};

#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Io,
    Uniform,
}

struct Field {
    name: syn::Ident,
    ty: syn::Type,
    binding: Option<IoBinding>,
    flat: bool,
    range: Option<RangeAttr>,
    /// `#[semantic(NAME)]`, as `Semantic` tokens.
    semantic: Option<TokenStream>,
    /// `#[color]`, as `ColorSpace` tokens.
    color: Option<TokenStream>,
}

/// `#[range(LO, HI)]`, `#[range(LO, HI, nan = V)]`, either with `wrap`, on a uniform
/// member.
struct RangeAttr {
    lo: syn::Expr,
    hi: syn::Expr,
    if_nan: Option<syn::Expr>,
    wrap: bool,
}

/// The forms `#[range]` takes, for its error messages.
const RANGE_FORMS: &str =
    "`#[range(LO, HI)]` or `#[range(LO, HI, nan = V)]`, optionally ending in `, wrap`";

impl syn::parse::Parse for RangeAttr {
    fn parse(input: syn::parse::ParseStream) -> syn::Result<Self> {
        let lo: syn::Expr = input.parse()?;
        input.parse::<syn::Token![,]>()?;
        let hi: syn::Expr = input.parse()?;
        let (mut if_nan, mut wrap) = (None, false);
        while input.parse::<Option<syn::Token![,]>>()?.is_some() && !input.is_empty() {
            let key: syn::Ident = input.parse()?;
            if key == "nan" && if_nan.is_none() {
                input.parse::<syn::Token![=]>()?;
                if_nan = Some(input.parse()?);
            } else if key == "wrap" && !wrap {
                wrap = true;
            } else {
                return Err(syn::Error::new(
                    key.span(),
                    "expected `nan = VALUE` or `wrap`, each at most once",
                ));
            }
        }
        if !input.is_empty() {
            return Err(input.error(format!("expected {RANGE_FORMS}")));
        }
        Ok(RangeAttr {
            lo,
            hi,
            if_nan,
            wrap,
        })
    }
}

fn fields(cx: &Ctxt, input: &syn::DeriveInput, kind: Kind) -> Vec<Field> {
    let syn::Data::Struct(data) = &input.data else {
        cx.error_spanned_by(
            &input.ident,
            "only structs with named fields can be declared to the DSL",
        );
        return vec![];
    };
    let syn::Fields::Named(named) = &data.fields else {
        cx.error_spanned_by(
            &input.ident,
            "only structs with named fields can be declared to the DSL",
        );
        return vec![];
    };
    if !input.generics.params.is_empty() {
        cx.error_spanned_by(
            &input.generics,
            "structs declared to the DSL cannot be generic",
        );
    }
    let mut out = Vec::new();
    for f in &named.named {
        let name = f.ident.clone().expect("named field");
        let mut binding = None;
        // A binding attribute that does not parse is reported as such, not again as
        // a missing binding.
        let mut binding_written = false;
        let mut flat = false;
        let mut range = None;
        let (mut semantic, mut color) = (None, None);
        for attr in &f.attrs {
            if attr.path().is_ident("semantic") {
                let place = match kind {
                    Kind::Io => crate::attr::SemanticPlace::Vertex,
                    Kind::Uniform => crate::attr::SemanticPlace::Uniform,
                };
                if semantic.is_some() {
                    cx.error_spanned_by(attr, "a field has at most one `#[semantic]`");
                }
                semantic = crate::attr::semantic(cx, attr, &f.ty, place).or(semantic);
                continue;
            }
            if attr.path().is_ident("color") {
                if kind == Kind::Io {
                    cx.error_spanned_by(
                        attr,
                        "`#[color]` marks a material parameter that is a colour: it goes on \
                         uniform block fields only",
                    );
                }
                color = crate::attr::color(cx, attr, &f.ty).or(color);
                continue;
            }
            if attr.path().is_ident("range") {
                match attr.parse_args::<RangeAttr>() {
                    Ok(r) if kind == Kind::Uniform => range = Some(r),
                    Ok(_) => cx.error_spanned_by(
                        attr,
                        "`#[range]` declares what a host uploads: it goes on uniform block fields only",
                    ),
                    Err(e) => cx.error_at(
                        e.span(),
                        format!("{e}: write {RANGE_FORMS}, with f32 constants"),
                    ),
                }
                continue;
            }
            if crate::attr::is_io_binding(attr) {
                if binding_written {
                    cx.error_spanned_by(
                        attr,
                        "a field takes one `#[location(N)]` or `#[builtin(NAME)]`; remove the others",
                    );
                }
                binding_written = true;
                binding = crate::attr::io_binding(cx, attr).or(binding);
            } else if attr.path().is_ident("flat") {
                flat = true;
            }
        }
        match kind {
            Kind::Io if !binding_written => cx.error_spanned_by(
                &name,
                "every field of a stage input/output struct needs `#[location(N)]` or `#[builtin(NAME)]`",
            ),
            Kind::Uniform if binding_written || flat => cx.error_spanned_by(
                &name,
                "uniform block fields take no `#[location]`/`#[builtin]`/`#[flat]` attributes",
            ),
            _ => {}
        }
        out.push(Field {
            name,
            ty: f.ty.clone(),
            binding,
            flat,
            range,
            semantic,
            color,
        });
    }
    out
}

pub fn derive(input: syn::DeriveInput, kind: Kind) -> TokenStream {
    let cx = Ctxt::default();
    let fields = fields(&cx, &input, kind);
    let mut binding_tokens = Vec::new();
    for f in &fields {
        let tokens = match f.binding {
            None => quote! { ::core::option::Option::None },
            Some(b) => {
                let t = b.tokens(f.flat);
                quote! { ::core::option::Option::Some(#t) }
            }
        };
        binding_tokens.push(tokens);
    }
    if let Some(errors) = cx.check() {
        return errors;
    }
    let name = &input.ident;
    let name_str = syn::ext::IdentExt::unraw(name).to_string();
    let vis = &input.vis;
    let lanes = format_ident!("{}Lanes", name);
    let names: Vec<_> = fields.iter().map(|f| &f.name).collect();
    let locals: Vec<_> = fields
        .iter()
        .map(|f| format_ident!("__field_{}", f.name))
        .collect();
    let name_strs: Vec<String> = names
        .iter()
        .map(|n| syn::ext::IdentExt::unraw(*n).to_string())
        .collect();
    let tys: Vec<_> = fields.iter().map(|f| &f.ty).collect();
    let indices: Vec<usize> = (0..fields.len()).collect();
    let st = quote!(::toon_core::ir::ShaderType);
    let range_tokens: Vec<TokenStream> = fields
        .iter()
        .map(|f| match &f.range {
            None => quote! { ::core::option::Option::None },
            Some(RangeAttr {
                lo,
                hi,
                if_nan,
                wrap,
            }) => {
                let if_nan = match if_nan {
                    Some(v) => quote! { #v },
                    None => quote! { if (#lo) <= 0.0 && 0.0 <= (#hi) { 0.0 } else { #lo } },
                };
                quote! {
                    ::core::option::Option::Some(::toon_core::ir::MemberRange { lo: #lo, hi: #hi, if_nan: #if_nan, wrap: #wrap })
                }
            }
        })
        .collect();
    let kept: Vec<TokenStream> = fields
        .iter()
        .zip(&range_tokens)
        .map(|(f, range)| {
            let name = &f.name;
            match &f.range {
                None => quote! { self.#name },
                Some(_) => quote! {
                    match #range {
                        ::core::option::Option::Some(__range) => ::toon_core::dsl::contracts::KeepInRange::kept(self.#name, &__range),
                        ::core::option::Option::None => self.#name,
                    }
                },
            }
        })
        .collect();
    // A range's bounds and NaN value are f32 constants, checked where they are written:
    // reversed bounds, an empty wrapped range and a NaN value outside the range would
    // make `to_bytes` upload values the shaders were not built for.
    let range_checks: Vec<TokenStream> = fields
        .iter()
        .filter_map(|f| {
            let RangeAttr {
                lo,
                hi,
                if_nan,
                wrap,
            } = f.range.as_ref()?;
            let span = syn::spanned::Spanned::span(lo);
            let text = |e: &syn::Expr| quote!(#e).to_string();
            let (lo_text, hi_text) = (text(lo), text(hi));
            let reversed = format!(
                "`#[range({lo_text}, {hi_text})]`: the lower bound is above the upper; write the lower bound first"
            );
            let order = if *wrap {
                let empty = format!(
                    "`#[range({lo_text}, {hi_text}, wrap)]`: a wrapped range needs its lower bound below its upper (the period is their difference)"
                );
                quote::quote_spanned! {span=> assert!(__lo <= __hi, #reversed); assert!(__lo < __hi, #empty); }
            } else {
                quote::quote_spanned! {span=> assert!(__lo <= __hi, #reversed); }
            };
            let nan = if_nan.as_ref().map(|v| {
                let message = format!(
                    "`nan = {}` is outside `#[range({lo_text}, {hi_text})]`: a NaN uploads as this value, so give one in the range",
                    text(v)
                );
                let span = syn::spanned::Spanned::span(v);
                quote::quote_spanned! {span=> let __nan: f32 = #v; assert!(__lo <= __nan && __nan <= __hi, #message); }
            });
            Some(quote::quote_spanned! {span=>
                const _: () = {
                    let __lo: f32 = #lo;
                    let __hi: f32 = #hi;
                    #order
                    #nan
                };
            })
        })
        .collect();
    let option = |t: &Option<TokenStream>| match t {
        Some(t) => quote! { ::core::option::Option::Some(#t) },
        None => quote! { ::core::option::Option::None },
    };
    let semantic_tokens: Vec<TokenStream> = fields.iter().map(|f| option(&f.semantic)).collect();
    let color_tokens: Vec<TokenStream> = fields.iter().map(|f| option(&f.color)).collect();
    let layouts = quote! { &[#(<#tys as #st>::LAYOUT),*] };
    // Where a fragment twin finds each field in a quad (`dsl::twin::FragmentInput`): a
    // location among the packed varyings, the position builtin, or (any other builtin)
    // nowhere, which leaves the stage to the interpreter.
    let twin_layout: Vec<TokenStream> = fields
        .iter()
        .map(|f| match f.binding {
            Some(IoBinding::Location(l)) => quote! { __b.varying(#l)? },
            Some(IoBinding::Builtin(crate::attr::Builtin::Position)) => {
                quote! { ::toon_core::dsl::twin::POSITION_FIELD }
            }
            _ => quote! { return ::core::option::Option::None },
        })
        .collect();
    // What a vertex twin reads each field from, and where it writes it
    // (`dsl::twin::VertexInput`, `VertexOutput`).
    let vertex_reads: Vec<TokenStream> = fields
        .iter()
        .map(|f| {
            let ty = &f.ty;
            let value = quote!(<#ty as ::toon_core::dsl::twin::VertexValue>);
            match f.binding {
                Some(IoBinding::Location(l)) => quote! { #value::from_attribute(__attr(#l)) },
                Some(IoBinding::Builtin(crate::attr::Builtin::VertexIndex)) => {
                    quote! { #value::from_index(__index) }
                }
                Some(IoBinding::Builtin(crate::attr::Builtin::InstanceIndex)) => {
                    quote! { #value::from_index(0) }
                }
                _ => quote! { return ::core::option::Option::None },
            }
        })
        .collect();
    let vertex_writes: Vec<TokenStream> = fields
        .iter()
        .map(|f| {
            let name = &f.name;
            let ty = &f.ty;
            let value = quote!(<#ty as ::toon_core::dsl::twin::VertexValue>);
            match f.binding {
                Some(IoBinding::Location(l)) => quote! {
                    __out(::core::option::Option::Some(#l), #value::to_components(&self.#name));
                },
                Some(IoBinding::Builtin(crate::attr::Builtin::Position)) => quote! {
                    __out(::core::option::Option::None, #value::to_components(&self.#name));
                },
                _ => quote! {},
            }
        })
        .collect();
    let lane_twin = match kind {
        Kind::Io => quote! {
            impl ::toon_core::dsl::twin::VertexInput for #name {
                #[allow(unreachable_code)]
                fn read(__attr: &mut dyn FnMut(u32) -> [f32; 4], __index: u32) -> ::core::option::Option<Self> {
                    ::core::option::Option::Some(#name { #(#names: #vertex_reads,)* })
                }
            }
            impl ::toon_core::dsl::twin::VertexOutput for #name {
                fn write(&self, __out: &mut dyn FnMut(::core::option::Option<u32>, [f32; 4])) {
                    #(#vertex_writes)*
                }
            }
            impl ::toon_core::dsl::twin::FragmentInput for #name {
                #[allow(unreachable_code)]
                fn layout(__b: &::toon_core::dsl::twin::TwinBindings<'_>) -> ::core::option::Option<::std::vec::Vec<usize>> {
                    ::core::option::Option::Some(::std::vec![#(#twin_layout),*])
                }
                #[inline]
                fn read(__q: &::toon_core::dsl::twin::TwinQuad<'_>, __layout: &[usize]) -> #lanes<4> {
                    #lanes { #(#names: ::toon_core::dsl::twin::field(__q, __layout[#indices]),)* }
                }
            }
            #[doc = ::core::concat!("[`", #name_str, "`] on `W` lanes: a 2x2 quad (`W` = 4, the default) or two (`W` = 8).")]
            #[derive(Clone, Copy, Debug, Default, PartialEq)]
            #vis struct #lanes<const W: usize = 4> {
                #(
                    #[doc = ::core::concat!("`", #name_strs, "` in each lane.")]
                    pub #names: ::toon_core::dsl::Lanes<#tys, W>,
                )*
            }
            impl<const W: usize> ::toon_core::dsl::HasLanes<W> for #name { type Lanes = #lanes<W>; }
            impl<const W: usize> ::toon_core::dsl::HasLanes<W> for #lanes<W> { type Lanes = #lanes<W>; }
            impl<const W: usize> ::toon_core::dsl::lanes::Lift<W> for #lanes<W> {
                type Out = #lanes<W>;
                #[inline]
                fn lift(self) -> #lanes<W> { self }
            }
            impl<const W: usize> ::toon_core::dsl::lanes::Lift<W> for #name {
                type Out = #lanes<W>;
                #[inline]
                fn lift(self) -> #lanes<W> { ::core::convert::From::from(self) }
            }
            impl<const W: usize> ::core::convert::From<#name> for #lanes<W> {
                #[inline]
                fn from(__v: #name) -> Self { #lanes { #(#names: ::core::convert::From::from(__v.#names)),* } }
            }
            impl<const W: usize> ::core::convert::From<[#name; W]> for #lanes<W> {
                #[inline]
                fn from(__v: [#name; W]) -> Self {
                    #lanes { #(#names: ::core::convert::From::from(__v.map(|__e| __e.#names))),* }
                }
            }
            ::toon_core::lane_struct_impls!(#name, #lanes { #(#names),* });
            impl<const W: usize> ::core::convert::From<#lanes<W>> for [#name; W] {
                #[inline]
                fn from(__lanes: #lanes<W>) -> Self {
                    #(let #locals: [#tys; W] = ::core::convert::From::from(__lanes.#names);)*
                    ::core::array::from_fn(|__i| #name { #(#names: #locals[__i]),* })
                }
            }
        },
        Kind::Uniform => quote! {
            impl<const W: usize> ::toon_core::dsl::HasLanes<W> for #name { type Lanes = #name; }
            impl<const W: usize> ::toon_core::dsl::lanes::Lift<W> for #name {
                type Out = #name;
                #[inline]
                fn lift(self) -> #name { self }
            }
            impl ::toon_core::ir::UniformBlock for #name {
                fn kept_in_range(&self) -> Self {
                    #name {
                        #(#names: #kept,)*
                    }
                }
            }
        },
    };
    let io = kind == Kind::Io;
    quote! {
        impl #st for #name {
            fn ir_type(mb: &mut ::toon_core::ir::ModuleBuilder) -> ::toon_core::naga::Handle<::toon_core::naga::Type> {
                ::toon_core::ir::struct_type(mb, #name_str, <Self as ::toon_core::ir::ShaderStruct>::MEMBERS, #io)
            }
            const LAYOUT: ::toon_core::ir::Layout = ::toon_core::ir::struct_layout(#layouts);
            fn write_uniform(&self, out: &mut [u8]) {
                #(
                    let offset = ::toon_core::ir::member_offset(#layouts, #indices) as usize;
                    #st::write_uniform(&self.#names, &mut out[offset..]);
                )*
            }
        }
        impl ::toon_core::ir::ReadUniform for #name {
            fn read_uniform(__bytes: &[u8]) -> Self {
                #name {
                    #(#names: <#tys as ::toon_core::ir::ReadUniform>::read_uniform(
                        &__bytes[::toon_core::ir::member_offset(#layouts, #indices) as usize..]
                    ),)*
                }
            }
        }
        impl ::toon_core::ir::ShaderStruct for #name {
            const MEMBERS: &'static [::toon_core::ir::MemberInfo] = &[
                #(::toon_core::ir::MemberInfo {
                    name: #name_strs,
                    ir_type: <#tys as #st>::ir_type,
                    layout: <#tys as #st>::LAYOUT,
                    wgsl: <#tys as ::toon_core::ir::UniformMember>::WGSL,
                    binding: #binding_tokens,
                    range: #range_tokens,
                    semantic: #semantic_tokens,
                    color: #color_tokens,
                }),*
            ];
            const NAME: &'static str = #name_str;
        }
        #(#range_checks)*
        #lane_twin
    }
}
