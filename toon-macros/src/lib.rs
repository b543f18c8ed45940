//! `#[shader]`: one Rust function, three forms — the function itself (CPU, scalar), its
//! twin on 2x2 quads (`name::quad`, derivatives as lane differences) and its naga IR
//! builder (`name::ir`, `name::module()`).
//!
//! A small pipeline, one stage per file: `ast` parses syn's tree into the DSL's own and
//! collects every unsupported construct with its span (`ctxt`), `expand` writes the
//! twins, `derive` declares structs to the DSL.

mod ast;
mod ctxt;
mod derive;
mod expand;

use proc_macro::TokenStream;

/// Declares a shader function (`#[shader]`) or an entry point (`#[shader(vertex)]`,
/// `#[shader(fragment)]`). See `docs/dsl.md` for the accepted Rust subset.
#[proc_macro_attribute]
pub fn shader(attr: TokenStream, item: TokenStream) -> TokenStream {
    let attr = proc_macro2::TokenStream::from(attr);
    let stage = match attr.to_string().as_str() {
        "" => None,
        "vertex" => Some(ast::Stage::Vertex),
        "fragment" => Some(ast::Stage::Fragment),
        _ => {
            return syn::Error::new_spanned(
                attr,
                "expected `#[shader]`, `#[shader(vertex)]` or `#[shader(fragment)]`",
            )
            .to_compile_error()
            .into()
        }
    };
    let item = match syn::parse::<syn::ItemFn>(item) {
        Ok(item) => item,
        Err(e) => {
            return syn::Error::new(e.span(), "`#[shader]` goes on a function")
                .to_compile_error()
                .into()
        }
    };
    let cx = ctxt::Ctxt::default();
    let function = ast::parse_function(&cx, item, stage);
    if let Some(errors) = cx.check() {
        return errors.into();
    }
    expand::expand(function).into()
}

/// Declares a stage input/output struct: every field has `#[location(N)]` or
/// `#[builtin(NAME)]` (and optionally `#[flat]`). Generates its lane twin `<Name>Lanes`.
#[proc_macro_derive(ShaderIo, attributes(location, builtin, flat))]
pub fn derive_shader_io(input: TokenStream) -> TokenStream {
    match syn::parse::<syn::DeriveInput>(input) {
        Ok(input) => derive::derive(input, derive::Kind::Io).into(),
        Err(e) => e.to_compile_error().into(),
    }
}

/// Declares a uniform block: laid out by WGSL's uniform rules (std140 for these types),
/// with `to_bytes()` writing exactly what a host uploads. A field may declare the range
/// its host keeps it in, `#[range(LO, HI)]` or `#[range(LO, HI, nan = V)]` (NaN becomes
/// `V`, by default 0 when the range holds it, else `LO`): `to_bytes()` keeps every
/// component in it, and programs leave out the guards such values already satisfy.
#[proc_macro_derive(Uniform, attributes(range))]
pub fn derive_uniform(input: TokenStream) -> TokenStream {
    match syn::parse::<syn::DeriveInput>(input) {
        Ok(input) => derive::derive(input, derive::Kind::Uniform).into(),
        Err(e) => e.to_compile_error().into(),
    }
}
