//! The lane twins: the same body over lane types, on one 2x2 quad (`quad`, four lanes)
//! or two (`pair`, eight lanes).
//!
//! Every local becomes a lane value (`lift`), comparisons and logic go through the lane
//! functions, calls go to the callees' twins of the same width, and control flow that may diverge
//! between lanes runs under an execution mask `__m`: both branches run, assignments
//! merge into the active lanes only, and a `return` retires its lanes into `__ret`.

use crate::ast::*;
use proc_macro2::TokenStream;
use quote::{format_ident, quote, quote_spanned};

const LANES: &str = "::toon_core::dsl::lanes";

fn lanes() -> TokenStream {
    LANES.parse().unwrap()
}

/// Whether the function needs the masked form (it has `if` statements with effects or
/// early returns); pure functions keep straight-line code.
pub fn needs_mask(block: &Block) -> bool {
    block.stmts.iter().any(|s| match s {
        Stmt::If(_) | Stmt::Return { .. } => true,
        Stmt::For { body, .. } => needs_mask(body),
        // A `match` statement is a block holding its `if` chain.
        Stmt::Expr(e) => expr_needs_mask(e),
        _ => false,
    }) || block.tail.as_deref().is_some_and(expr_needs_mask)
}

fn expr_needs_mask(e: &Expr) -> bool {
    match e {
        Expr::Block(b) => needs_mask(b),
        Expr::If(i) => if_needs_mask(i),
        _ => false,
    }
}

fn if_needs_mask(i: &If) -> bool {
    needs_mask(&i.then)
        || match &i.otherwise {
            Some(Else::Block(b)) => needs_mask(b),
            Some(Else::If(inner)) => if_needs_mask(inner),
            None => false,
        }
}

fn has_return(block: &Block) -> bool {
    block.stmts.iter().any(stmt_has_return)
}

fn stmt_has_return(s: &Stmt) -> bool {
    match s {
        Stmt::Return { .. } => true,
        Stmt::If(i) => if_has_return(i),
        Stmt::For { body, .. } => has_return(body),
        Stmt::Expr(Expr::Block(b)) => has_return(b),
        _ => false,
    }
}

fn if_has_return(i: &If) -> bool {
    has_return(&i.then)
        || match &i.otherwise {
            Some(Else::Block(b)) => has_return(b),
            Some(Else::If(inner)) => if_has_return(inner),
            None => false,
        }
}

/// One lane twin of a function: its name and how many lanes it runs on.
#[derive(Clone, Copy)]
pub struct Twin {
    /// The associated function's name (`quad`, `pair`), also the callees' twin it calls.
    pub name: &'static str,
    /// Lanes per value: 4 (one quad) or 8 (two quads).
    pub width: usize,
}

/// One 2x2 quad.
pub const QUAD: Twin = Twin {
    name: "quad",
    width: 4,
};

/// Two 2x2 quads side by side, so that one 8-lane register holds a value of both.
pub const PAIR: Twin = Twin {
    name: "pair",
    width: 8,
};

impl Twin {
    /// The width as a literal (`4`, `8`), for `Lanes<T, W>` and the lane functions.
    pub fn width_lit(self) -> TokenStream {
        let w = proc_macro2::Literal::usize_unsuffixed(self.width);
        quote! { #w }
    }

    /// The twin's name as an identifier.
    pub fn ident(self) -> syn::Ident {
        format_ident!("{}", self.name)
    }
}

pub struct QuadCx {
    /// Whether `__m` (the execution mask) is in scope.
    masked: bool,
    /// Whether the function returns early (so `__ret`/`__done` exist).
    returns: bool,
    /// The twin being written.
    twin: Twin,
}

/// The body of a lane twin; `result` is the lane type of the result, if any.
pub fn body(block: &Block, has_result: bool, twin: Twin) -> TokenStream {
    let l = lanes();
    let w = twin.width_lit();
    let masked = needs_mask(block);
    let returns = has_return(block);
    let cx = QuadCx {
        masked,
        returns,
        twin,
    };
    let mut out = TokenStream::new();
    if masked {
        out.extend(quote! { let __m = #l::mask_all::<#w>(); });
    }
    if returns {
        out.extend(quote! {
            let mut __ret = ::core::default::Default::default();
            let mut __done = #l::BoolxN::<#w>::splat(false);
        });
    }
    out.extend(stmts(&block.stmts, &cx));
    match (&block.tail, returns, has_result) {
        (Some(tail), true, _) => {
            let t = expr(tail, &cx);
            out.extend(quote! { #l::merge(__m, #t, __ret) });
        }
        (Some(tail), false, true) => {
            let t = expr(tail, &cx);
            out.extend(quote! { #l::lift::<#w, _>(#t) });
        }
        (Some(tail), false, false) => {
            let t = expr(tail, &cx);
            out.extend(quote! { #t; });
        }
        (None, true, true) => out.extend(quote! { __ret }),
        (None, _, _) => {}
    }
    out
}

fn stmts(list: &[Stmt], cx: &QuadCx) -> TokenStream {
    let l = lanes();
    let mut out = TokenStream::new();
    for s in list {
        out.extend(stmt(s, cx));
        if cx.returns && stmt_has_return(s) {
            // Lanes that returned take no part in what follows.
            out.extend(quote! { let __m = #l::mask_and(__m, !__done); });
        }
    }
    out
}

fn block(b: &Block, cx: &QuadCx) -> TokenStream {
    let body = stmts(&b.stmts, cx);
    let tail = b.tail.as_ref().map(|t| expr(t, cx));
    quote! { { #body #tail } }
}

fn stmt(s: &Stmt, cx: &QuadCx) -> TokenStream {
    let l = lanes();
    match s {
        Stmt::Let {
            name,
            mutable,
            ty,
            init,
        } => {
            let init = expr(init, cx);
            let m = mutable.then(|| quote!(mut));
            let w = cx.twin.width_lit();
            let ty = ty
                .as_ref()
                .map(|t| quote! { : ::toon_core::dsl::Lanes<#t, #w> });
            quote! { let #m #name #ty = #l::lift::<#w, _>(#init); }
        }
        Stmt::Assign {
            place,
            op,
            value,
            span,
        } => {
            let p = expr(place, cx);
            let v = expr(value, cx);
            let new = match op {
                None => v,
                Some(op) => binary(*op, &p, &v, *span),
            };
            if cx.masked {
                quote_spanned! {*span=> #p = #l::merge(__m, #new, #p); }
            } else {
                quote_spanned! {*span=> #p = #l::merge(true, #new, #p); }
            }
        }
        Stmt::If(i) => if_stmt(i, cx),
        Stmt::For {
            var,
            start,
            end,
            inclusive,
            body,
            ..
        } => {
            // Two untyped literal bounds make an `i32` counter, as in the IR; typing them
            // here keeps a float literal next to `i as f32` from falling back to f64.
            let both_literals = matches!(start, Expr::Lit(Lit::Int(_, None), _))
                && matches!(end, Expr::Lit(Lit::Int(_, None), _));
            let bound = |e: &Expr| match e {
                Expr::Lit(Lit::Int(v, None), span) if both_literals => {
                    literal_int(*v, Some("i32"), *span)
                }
                other => expr(other, cx),
            };
            let s = bound(start);
            let e = bound(end);
            let range = if *inclusive {
                quote!(#s..=#e)
            } else {
                quote!(#s..#e)
            };
            let reset = cx
                .returns
                .then(|| quote! { let __m = #l::mask_and(__m, !__done); });
            let b = block(body, cx);
            quote! { for #var in #range { #reset #b } }
        }
        Stmt::Return { value, span } => {
            let v = match value {
                Some(v) => expr(v, cx),
                None => quote!(()),
            };
            quote_spanned! {*span=>
                __ret = #l::merge(__m, #v, __ret);
                __done = #l::or(__done, __m);
            }
        }
        Stmt::Expr(e) => {
            let e = expr(e, cx);
            quote! { let _ = #e; }
        }
    }
}

fn if_stmt(i: &If, cx: &QuadCx) -> TokenStream {
    if let Some(cond) = &i.static_cond {
        // The same choice for every lane: plain Rust, no mask.
        let then = block(&i.then, cx);
        let otherwise = match &i.otherwise {
            None => quote!(),
            Some(Else::Block(b)) => {
                let b = block(b, cx);
                quote! { else #b }
            }
            Some(Else::If(nested)) => {
                let nested = if_stmt(nested, cx);
                quote! { else { #nested } }
            }
        };
        return quote_spanned! {i.span=> if #cond #then #otherwise };
    }
    let l = lanes();
    let c = expr(&i.cond, cx);
    let inner = QuadCx {
        masked: true,
        returns: cx.returns,
        twin: cx.twin,
    };
    let then = block(&i.then, &inner);
    let otherwise = match &i.otherwise {
        None => quote!(),
        Some(Else::Block(b)) => {
            let b = block(b, &inner);
            quote! {{ let __m = __else; if __m.any() { #b } }}
        }
        Some(Else::If(nested)) => {
            let nested = if_stmt(nested, &inner);
            quote! {{ let __m = __else; if __m.any() { #nested } }}
        }
    };
    quote_spanned! {i.span=>
        {
            let __cond = #l::mask_and(__m, #c);
            let __else = #l::mask_and(__m, !__cond);
            { let __m = __cond; if __m.any() { #then } }
            #otherwise
        }
    }
}

fn binary(op: BinOp, a: &TokenStream, b: &TokenStream, span: proc_macro2::Span) -> TokenStream {
    let l = lanes();
    let call = |name: &str| {
        let f = format_ident!("{}", name);
        quote_spanned! {span=> #l::#f(#a, #b) }
    };
    let arithmetic = |name: &str| {
        let f = format_ident!("{}", name);
        quote_spanned! {span=> ::toon_core::dsl::scalar_ops::#f(#a, #b) }
    };
    match op {
        // WGSL's meaning for values that stay uniform (plain `i32`s, `u32`s) as well as
        // for lanes, which implement it themselves (`dsl::scalar_ops`).
        BinOp::Add => arithmetic("add"),
        BinOp::Sub => arithmetic("sub"),
        BinOp::Mul => arithmetic("mul"),
        BinOp::Div => arithmetic("div"),
        BinOp::Rem => arithmetic("rem"),
        BinOp::Shl => arithmetic("shl"),
        BinOp::Shr => arithmetic("shr"),
        BinOp::BitAnd => quote_spanned! {span=> (#a & #b) },
        BinOp::BitOr => quote_spanned! {span=> (#a | #b) },
        BinOp::BitXor => quote_spanned! {span=> (#a ^ #b) },
        BinOp::Lt => call("lt"),
        BinOp::Le => call("le"),
        BinOp::Gt => call("gt"),
        BinOp::Ge => call("ge"),
        BinOp::Eq => call("eq"),
        BinOp::Ne => call("ne"),
        BinOp::And => call("and"),
        BinOp::Or => call("or"),
    }
}

/// The lane twin of a struct declared to the DSL: `S` → `SLanes`, same path.
pub fn lanes_path(path: &syn::Path) -> syn::Path {
    let mut p = path.clone();
    if let Some(last) = p.segments.last_mut() {
        last.ident = format_ident!("{}Lanes", last.ident);
    }
    p
}

fn expr(e: &Expr, cx: &QuadCx) -> TokenStream {
    let l = lanes();
    match e {
        Expr::Lit(lit, span) => match lit {
            Lit::Float(v, suffix) => literal_float(*v, suffix.as_deref(), *span),
            Lit::Int(v, suffix) => literal_int(*v, suffix.as_deref(), *span),
            Lit::Bool(b) => quote_spanned! {*span=> #b },
        },
        Expr::Path(p) => quote! { #p },
        Expr::Paren(inner) => {
            let i = expr(inner, cx);
            quote! { (#i) }
        }
        Expr::Binary(op, a, b, span) => binary(*op, &expr(a, cx), &expr(b, cx), *span),
        Expr::Unary(op, a, span) => {
            let literal = matches!(**a, Expr::Lit(..));
            let a = expr(a, cx);
            match op {
                // `-2147483648i32` has no positive form to negate.
                UnOp::Neg if literal => quote_spanned! {*span=> (-#a) },
                UnOp::Neg => quote_spanned! {*span=> ::toon_core::dsl::scalar_ops::neg(#a) },
                UnOp::Not => quote_spanned! {*span=> (!#a) },
            }
        }
        Expr::Cast(a, ty, span) => {
            let a = expr(a, cx);
            quote_spanned! {*span=> #l::cast::<#ty, _>(#a) }
        }
        Expr::Field(base, name) => {
            let b = expr(base, cx);
            quote! { #b.#name }
        }
        Expr::Swizzle(base, name) => {
            let b = expr(base, cx);
            quote! { #b.#name() }
        }
        Expr::Call(path, args, span) => {
            let args = args.iter().map(|a| expr(a, cx));
            let twin = cx.twin.ident();
            quote_spanned! {*span=> #path::#twin(#(#args),*) }
        }
        Expr::Ctor(width, splat, args, span) => {
            let f = if *splat {
                format_ident!("vec{}_splat", width)
            } else {
                format_ident!("vec{}", width)
            };
            let args = args.iter().map(|a| expr(a, cx));
            quote_spanned! {*span=> ::toon_core::dsl::#f(#(#args),*) }
        }
        Expr::Struct(path, fields, span) => {
            let lp = lanes_path(path);
            let w = cx.twin.width_lit();
            let fields = fields.iter().map(|(n, v)| {
                let v = expr(v, cx);
                quote! { #n: #l::lift::<#w, _>(#v) }
            });
            quote_spanned! {*span=> #lp { #(#fields),* } }
        }
        Expr::If(i) => if_value(i, cx),
        Expr::Block(b) => block(b, cx),
        Expr::Index(base, index, span) => {
            let (b, i) = (expr(base, cx), expr(index, cx));
            quote_spanned! {*span=> ::toon_core::dsl::index_array(&#b, #i) }
        }
    }
}

fn if_value(i: &If, cx: &QuadCx) -> TokenStream {
    if let Some(cond) = &i.static_cond {
        let l = lanes();
        let then = block(&i.then, cx);
        let otherwise = match &i.otherwise {
            Some(Else::Block(b)) => block(b, cx),
            Some(Else::If(nested)) => if_value(nested, cx),
            None => quote! { () },
        };
        return quote_spanned! {i.span=> {
            let __pick: bool = #cond;
            #l::choose(
                __pick,
                if __pick { ::core::option::Option::Some(#then) } else { ::core::option::Option::None },
                if __pick { ::core::option::Option::None } else { ::core::option::Option::Some(#otherwise) },
            )
        } };
    }
    let l = lanes();
    let c = expr(&i.cond, cx);
    let then = block(&i.then, cx);
    let otherwise = match &i.otherwise {
        Some(Else::Block(b)) => block(b, cx),
        Some(Else::If(nested)) => if_value(nested, cx),
        None => quote! { () },
    };
    quote_spanned! {i.span=> #l::select_if(#c, #then, #otherwise) }
}

pub fn literal_float(v: f64, suffix: Option<&str>, span: proc_macro2::Span) -> TokenStream {
    let _ = suffix;
    let lit = proc_macro2::Literal::f32_suffixed(v as f32);
    let unsuffixed = proc_macro2::Literal::f64_unsuffixed(v);
    let mut lit = if suffix.is_some() { lit } else { unsuffixed };
    lit.set_span(span);
    quote! { #lit }
}

pub fn literal_int(v: i64, suffix: Option<&str>, span: proc_macro2::Span) -> TokenStream {
    let mut lit = match suffix {
        Some("u32") => proc_macro2::Literal::u32_suffixed(v as u32),
        Some("i32") => proc_macro2::Literal::i32_suffixed(v as i32),
        Some("f32") => proc_macro2::Literal::f32_suffixed(v as f32),
        _ => proc_macro2::Literal::i64_unsuffixed(v),
    };
    lit.set_span(span);
    quote! { #lit }
}
