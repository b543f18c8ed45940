//! The function's own Rust form, with WGSL's operator meaning: its `+ - * / % << >>`,
//! their compound assignments and unary `-` become calls of
//! `toon_core::dsl::scalar_ops`, so integer overflow, division by zero and shifts past
//! the width give WGSL's result on the CPU instead of Rust's panic. Everything else of
//! the body is left as written.

use proc_macro2::{Span, TokenStream};
use quote::{quote_spanned, ToTokens};
use syn::spanned::Spanned;
use syn::visit_mut::{self, VisitMut};

/// Rewrites `item`'s body in place.
pub fn with_wgsl_operators(item: &mut syn::ItemFn) {
    WgslOperators.visit_block_mut(&mut item.block);
}

struct WgslOperators;

impl VisitMut for WgslOperators {
    // Items inside the body (`const` tables, helper `fn`s) and types (array lengths)
    // are Rust's own constant evaluation, where these calls are not allowed.
    fn visit_item_mut(&mut self, _: &mut syn::Item) {}
    fn visit_type_mut(&mut self, _: &mut syn::Type) {}
    fn visit_expr_const_mut(&mut self, _: &mut syn::ExprConst) {}

    fn visit_expr_mut(&mut self, e: &mut syn::Expr) {
        // Deep expressions recurse here as in the parse; the macro runs on its own stack.
        visit_mut::visit_expr_mut(self, e);
        let rewritten = match e {
            syn::Expr::Binary(b) => operator(&b.op)
                .map(|(name, assign)| call(name, assign, b.op.span(), &b.left, &b.right)),
            syn::Expr::Unary(u) if matches!(u.op, syn::UnOp::Neg(_)) && !is_literal(&u.expr) => {
                let span = u.op.span();
                let a = unparen(&u.expr);
                Some(quote_spanned! {span=> ::toon_core::dsl::scalar_ops::neg(#a) })
            }
            // `TABLE[i]`: clamped like the IR, with an i32 or u32 index.
            syn::Expr::Index(ix) => {
                let span = ix.bracket_token.span.join();
                let table = &ix.expr;
                let index = unparen(crate::ast::table_index(&ix.index));
                let index = match index {
                    syn::Expr::Lit(syn::ExprLit {
                        lit: syn::Lit::Int(n),
                        ..
                    }) if n.suffix().is_empty() => {
                        let n = syn::LitInt::new(&format!("{}u32", n.base10_digits()), n.span());
                        quote_spanned! {span=> #n }
                    }
                    other => other.to_token_stream(),
                };
                Some(quote_spanned! {span=> ::toon_core::dsl::index_array(&#table, #index) })
            }
            // `(a + b)` whose sum became a call needs no parentheses (rustc would warn).
            syn::Expr::Paren(p) if matches!(*p.expr, syn::Expr::Verbatim(_)) => {
                *e = (*p.expr).clone();
                None
            }
            _ => None,
        };
        if let Some(tokens) = rewritten {
            *e = syn::Expr::Verbatim(tokens);
        }
    }
}

/// The `scalar_ops` function for an operator, and whether it assigns.
fn operator(op: &syn::BinOp) -> Option<(&'static str, bool)> {
    use syn::BinOp as B;
    Some(match op {
        B::Add(_) => ("add", false),
        B::Sub(_) => ("sub", false),
        B::Mul(_) => ("mul", false),
        B::Div(_) => ("div", false),
        B::Rem(_) => ("rem", false),
        B::Shl(_) => ("shl", false),
        B::Shr(_) => ("shr", false),
        B::AddAssign(_) => ("add_assign", true),
        B::SubAssign(_) => ("sub_assign", true),
        B::MulAssign(_) => ("mul_assign", true),
        B::DivAssign(_) => ("div_assign", true),
        B::RemAssign(_) => ("rem_assign", true),
        B::ShlAssign(_) => ("shl_assign", true),
        B::ShrAssign(_) => ("shr_assign", true),
        _ => return None,
    })
}

fn call(name: &str, assign: bool, span: Span, left: &syn::Expr, right: &syn::Expr) -> TokenStream {
    let f = syn::Ident::new(name, span);
    let (left, right) = (unparen(left).to_token_stream(), unparen(right));
    if assign {
        quote_spanned! {span=> ::toon_core::dsl::scalar_ops::#f(&mut #left, #right) }
    } else {
        quote_spanned! {span=> ::toon_core::dsl::scalar_ops::#f(#left, #right) }
    }
}

/// An operand without its parentheses, which a call's argument list makes unneeded.
fn unparen(e: &syn::Expr) -> &syn::Expr {
    match e {
        syn::Expr::Paren(p) => unparen(&p.expr),
        other => other,
    }
}

/// `-1.0` and `-2147483648i32` stay literals (the second has no positive form).
fn is_literal(e: &syn::Expr) -> bool {
    match e {
        syn::Expr::Lit(_) => true,
        syn::Expr::Group(g) => is_literal(&g.expr),
        _ => false,
    }
}
