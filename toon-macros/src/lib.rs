//! `#[shader]`: one Rust function, three forms — the function itself (CPU, scalar), its
//! twin on 2x2 quads (`name::quad`, derivatives as lane differences) and its naga IR
//! builder (`name::ir`, `name::module()`).
//!
//! A small pipeline, one stage per file: `attr` parses the binding attributes, `ast`
//! parses syn's tree into the DSL's own and collects every unsupported construct with
//! its span (`ctxt`), `expand` writes the twins, `derive` declares structs to the DSL.

mod ast;
mod attr;
mod ctxt;
mod derive;
mod expand;

use proc_macro::TokenStream;

/// Declares a shader function (`#[shader]`) or an entry point (`#[shader(vertex)]`,
/// `#[shader(fragment)]`). `#[shader(highp)]` marks a function whose work needs full
/// precision: GLSL ES files written with a `mediump` default keep it, and every function
/// it calls, at `highp`. See `docs/dsl.md` for the accepted Rust subset.
#[proc_macro_attribute]
pub fn shader(attr: TokenStream, item: TokenStream) -> TokenStream {
    on_a_large_stack(|| shader_on_this_stack(attr, item))
}

/// The stack the macros run on: syn's parser and tree, the DSL's passes over it and
/// `quote` all recurse once per nesting level of an expression (a 10,000-term sum is
/// 10,000 levels of `a + b`), far beyond rustc's proc-macro thread stack in a debug
/// build. The memory is reserved, not used, until a deep function needs it.
const MACRO_STACK: usize = 256 << 20;

fn on_a_large_stack(f: impl FnOnce() -> TokenStream) -> TokenStream {
    stacker::grow(MACRO_STACK, f)
}

fn shader_on_this_stack(attr: TokenStream, item: TokenStream) -> TokenStream {
    let attr = proc_macro2::TokenStream::from(attr);
    let (stage, highp) = match parse_shader_attr(attr) {
        Ok(parsed) => parsed,
        Err(e) => return e.to_compile_error().into(),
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
    let function = ast::parse_function(&cx, item, stage, highp);
    if let Some(errors) = cx.check() {
        // As thiserror's fallback: besides the errors, the function and its forms with
        // bodies that never run, so its callers compile and the user sees only the
        // errors at the tokens, not "cannot find `name`" wherever it is used.
        let fallback = expand::fallback(function);
        return quote::quote!(#errors #fallback).into();
    }
    expand::expand(function, expand::Bodies::Written).into()
}

/// `#[shader(..)]`'s arguments: at most one stage (`vertex`, `fragment`) and `highp`, in
/// any order, separated by commas.
fn parse_shader_attr(attr: proc_macro2::TokenStream) -> syn::Result<(Option<ast::Stage>, bool)> {
    const EXPECTED: &str =
        "expected `#[shader]`, `#[shader(vertex)]`, `#[shader(fragment)]` or `#[shader(highp)]`";
    let words = syn::parse::Parser::parse2(
        syn::punctuated::Punctuated::<syn::Ident, syn::Token![,]>::parse_terminated,
        attr.clone(),
    )
    .map_err(|_| syn::Error::new_spanned(&attr, EXPECTED))?;
    let (mut stage, mut highp) = (None, false);
    for word in &words {
        let this = match word.to_string().as_str() {
            "vertex" => Some(ast::Stage::Vertex),
            "fragment" => Some(ast::Stage::Fragment),
            "highp" if !highp => {
                highp = true;
                continue;
            }
            "highp" => return Err(syn::Error::new_spanned(word, "`highp` is given twice")),
            _ => return Err(syn::Error::new_spanned(word, EXPECTED)),
        };
        if stage.is_some() {
            return Err(syn::Error::new_spanned(
                word,
                "a shader function has at most one stage: `vertex` or `fragment`",
            ));
        }
        stage = this;
    }
    Ok((stage, highp))
}

/// Declares a stage input/output struct: every field has `#[location(N)]` or
/// `#[builtin(NAME)]` (and optionally `#[flat]`). A vertex input field may say what it
/// means, `#[semantic(POSITION)]` (glTF's attribute names, or a custom `_NAME`), so a
/// host binds it without reading the shader. Generates its lane twin `<Name>Lanes`.
// `range` is accepted here only to be refused with the derive's own message (it belongs
// on uniform members), rather than with rustc's second "cannot find attribute".
#[proc_macro_derive(ShaderIo, attributes(location, builtin, flat, range, semantic, color))]
pub fn derive_shader_io(input: TokenStream) -> TokenStream {
    on_a_large_stack(|| match syn::parse::<syn::DeriveInput>(input) {
        Ok(input) => derive::derive(input, derive::Kind::Io).into(),
        Err(e) => e.to_compile_error().into(),
    })
}

/// Declares a uniform block: laid out by WGSL's uniform rules (std140 for these types),
/// with `to_bytes()` writing exactly what a host uploads. A field may declare the range
/// its host keeps it in, `#[range(LO, HI)]` or `#[range(LO, HI, nan = V)]` (NaN becomes
/// `V`, by default 0 when the range holds it, else `LO`), either ending in `, wrap` for
/// an angle (values outside move by whole periods into the range): `to_bytes()` keeps
/// every component in it, and programs leave out the guards such values already satisfy.
/// A field the host fills from its object, camera, light or clock says which with
/// `#[semantic(NAME)]` (`MODEL`, `VIEWPROJECTION`, `LIGHT_DIRECTION`, ...; the list is in
/// `docs/interface.md`); every other field is a material parameter, and `#[color]` (or
/// `#[color(srgb)]`) marks one that is a colour.
#[proc_macro_derive(Uniform, attributes(range, semantic, color))]
pub fn derive_uniform(input: TokenStream) -> TokenStream {
    on_a_large_stack(|| match syn::parse::<syn::DeriveInput>(input) {
        Ok(input) => derive::derive(input, derive::Kind::Uniform).into(),
        Err(e) => e.to_compile_error().into(),
    })
}
