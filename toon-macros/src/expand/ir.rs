//! The IR builder twin: the same body as calls on `toon_core::ir::FnBuilder`.
//!
//! Locals of the body become Rust locals of type `Val` with the same names, so name
//! resolution (locals, `const` items, glam constants) is rustc's own. Each call gets the
//! Rust location of its token.

use crate::ast::*;
use proc_macro2::{Span, TokenStream};
use quote::{quote, quote_spanned};

fn loc(span: Span) -> TokenStream {
    quote_spanned! {span=> ::toon_core::ir::Loc::new(file!(), line!(), column!()) }
}

pub fn ty_fn(t: &syn::Type) -> TokenStream {
    quote! { <#t as ::toon_core::ir::ShaderType>::ir_type }
}

pub fn body(block: &Block) -> TokenStream {
    let stmts = stmts(&block.stmts);
    let tail = block.tail.as_ref().map(|t| {
        let l = loc(t.span());
        let v = expr(t);
        quote! { { let __v = #v; __f.ret(::core::option::Option::Some(__v), #l); } }
    });
    quote! { #stmts #tail }
}

fn stmts(list: &[Stmt]) -> TokenStream {
    list.iter().map(stmt).collect()
}

fn block_stmts(b: &Block) -> TokenStream {
    let s = stmts(&b.stmts);
    match &b.tail {
        Some(t) => {
            let v = expr(t);
            quote! { { #s let _ = #v; } }
        }
        None => quote! { { #s } },
    }
}

fn block_value(b: &Block) -> TokenStream {
    let s = stmts(&b.stmts);
    let v = match &b.tail {
        Some(t) => expr(t),
        None => quote! { ::toon_core::ir::Val::Unit },
    };
    quote! { { #s #v } }
}

fn stmt(s: &Stmt) -> TokenStream {
    match s {
        Stmt::Let {
            name,
            mutable,
            ty,
            init,
        } => {
            let l = loc(name.span());
            let v = expr(init);
            let ty = match ty {
                Some(t) => {
                    let f = ty_fn(t);
                    quote! { ::core::option::Option::Some(#f) }
                }
                None => quote! { ::core::option::Option::None },
            };
            let n = syn::ext::IdentExt::unraw(name).to_string();
            let method = if *mutable {
                quote!(let_mut)
            } else {
                quote!(let_)
            };
            quote! { let #name = { let __v = #v; __f.#method(#n, __v, #ty, #l) }; }
        }
        Stmt::Assign {
            place,
            op,
            value,
            span,
        } => {
            let l = loc(*span);
            let p = expr(place);
            let v = expr(value);
            match op {
                None => quote! { { let __v = #v; let __p = #p; __f.assign(__p, __v, #l); } },
                Some(op) => {
                    let op = binop(*op);
                    quote! { {
                        let __v = #v; let __p = #p;
                        let __n = __f.binary(#op, __p, __v, #l);
                        __f.assign(__p, __n, #l);
                    } }
                }
            }
        }
        Stmt::If(i) => if_stmt(i),
        Stmt::For {
            var,
            start,
            end,
            inclusive,
            body,
            span,
        } => {
            let l = loc(*span);
            let s = expr(start);
            let e = expr(end);
            let n = syn::ext::IdentExt::unraw(var).to_string();
            let b = block_stmts(body);
            quote! { {
                let __s = #s; let __e = #e;
                let #var = __f.begin_for(#n, __s, __e, #inclusive, #l);
                #b
                __f.end_for(#l);
            } }
        }
        Stmt::Return { value, span } => {
            let l = loc(*span);
            match value {
                Some(v) => {
                    let v = expr(v);
                    quote! { { let __v = #v; __f.ret(::core::option::Option::Some(__v), #l); } }
                }
                None => quote! { __f.ret(::core::option::Option::None, #l); },
            }
        }
        Stmt::Expr(e) => {
            let e = expr(e);
            quote! { let _ = #e; }
        }
    }
}

fn if_stmt(i: &If) -> TokenStream {
    if let Some(cond) = &i.static_cond {
        // Decided now: only the taken branch is lowered.
        let then = block_stmts(&i.then);
        let otherwise = match &i.otherwise {
            None => quote!(),
            Some(Else::Block(b)) => {
                let b = block_stmts(b);
                quote! { else #b }
            }
            Some(Else::If(nested)) => {
                let n = if_stmt(nested);
                quote! { else { #n } }
            }
        };
        return quote! { if #cond #then #otherwise };
    }
    let l = loc(i.span);
    let c = expr(&i.cond);
    let then = block_stmts(&i.then);
    let otherwise = match &i.otherwise {
        None => quote!(),
        Some(Else::Block(b)) => {
            let b = block_stmts(b);
            quote! { __f.begin_else(); #b }
        }
        Some(Else::If(nested)) => {
            let n = if_stmt(nested);
            quote! { __f.begin_else(); #n }
        }
    };
    quote! { {
        let __c = #c;
        __f.begin_if(__c, #l);
        #then
        #otherwise
        __f.end_if();
    } }
}

fn if_value(i: &If, slot: &TokenStream) -> TokenStream {
    let l = loc(i.span);
    let c = expr(&i.cond);
    let then = block_value(&i.then);
    let otherwise = match &i.otherwise {
        None => quote!(),
        Some(Else::Block(b)) => {
            let b = block_value(b);
            quote! { __f.begin_else(); { let __v = #b; __f.set_slot(&mut #slot, __v, #l); } }
        }
        Some(Else::If(nested)) => {
            let n = if_value(nested, slot);
            quote! { __f.begin_else(); #n }
        }
    };
    quote! { {
        let __c = #c;
        __f.begin_if(__c, #l);
        { let __v = #then; __f.set_slot(&mut #slot, __v, #l); }
        #otherwise
        __f.end_if();
    } }
}

/// An `if` value decided per invocation: both branches lowered, each storing its value
/// into a slot read after the `if`.
fn dynamic_if_value(i: &If) -> TokenStream {
    let slot = quote!(__slot);
    let body = if_value(i, &slot);
    let l = loc(i.span);
    quote! { {
        let mut __slot = __f.new_slot();
        #body
        __f.read_slot(&__slot, #l)
    } }
}

/// An `if` value decided now: the taken branch's value, lowered alone.
fn static_if_value(i: &If) -> TokenStream {
    let cond = i.static_cond.as_ref().expect("a static if");
    let then = block_value(&i.then);
    let otherwise = match &i.otherwise {
        Some(Else::Block(b)) => block_value(b),
        Some(Else::If(nested)) if nested.static_cond.is_some() => static_if_value(nested),
        Some(Else::If(nested)) => dynamic_if_value(nested),
        None => quote! { ::toon_core::ir::Val::Unit },
    };
    quote! { if #cond { #then } else { #otherwise } }
}

pub fn binop(op: BinOp) -> TokenStream {
    let name = match op {
        BinOp::Add => quote!(Add),
        BinOp::Sub => quote!(Sub),
        BinOp::Mul => quote!(Mul),
        BinOp::Div => quote!(Div),
        BinOp::Rem => quote!(Rem),
        BinOp::Lt => quote!(Lt),
        BinOp::Le => quote!(Le),
        BinOp::Gt => quote!(Gt),
        BinOp::Ge => quote!(Ge),
        BinOp::Eq => quote!(Eq),
        BinOp::Ne => quote!(Ne),
        BinOp::And => quote!(And),
        BinOp::Or => quote!(Or),
        BinOp::BitAnd => quote!(BitAnd),
        BinOp::BitOr => quote!(BitOr),
        BinOp::BitXor => quote!(BitXor),
        BinOp::Shl => quote!(Shl),
        BinOp::Shr => quote!(Shr),
    };
    quote! { ::toon_core::ir::BinOp::#name }
}

fn args_array(args: &[Expr]) -> TokenStream {
    let names: Vec<_> = (0..args.len())
        .map(|i| quote::format_ident!("__a{}", i))
        .collect();
    let values = args.iter().map(expr);
    quote! { #(let #names = #values;)* let __args = [#(#names),*]; }
}

fn expr(e: &Expr) -> TokenStream {
    match e {
        Expr::Lit(lit, span) => {
            let l = loc(*span);
            match lit {
                Lit::Float(v, None) => quote! { ::toon_core::ir::Val::AbstractFloat(#v) },
                Lit::Int(v, None) => quote! { ::toon_core::ir::Val::AbstractInt(#v) },
                Lit::Float(v, Some(_)) => {
                    let v = *v as f32;
                    quote! { __f.val(#v, #l) }
                }
                Lit::Int(v, Some(s)) => {
                    let lit = super::quad::literal_int(*v, Some(s), *span);
                    quote! { __f.val(#lit, #l) }
                }
                Lit::Bool(b) => quote! { __f.val(#b, #l) },
            }
        }
        Expr::Path(p) => {
            let l = loc(p
                .segments
                .last()
                .map(|s| s.ident.span())
                .unwrap_or_else(Span::call_site));
            quote! { __f.val(#p, #l) }
        }
        Expr::Paren(inner) => expr(inner),
        Expr::Binary(op, a, b, span) => {
            let l = loc(*span);
            let a = expr(a);
            let b = expr(b);
            let op = binop(*op);
            quote! { { let __x = #a; let __y = #b; __f.binary(#op, __x, __y, #l) } }
        }
        Expr::Unary(op, a, span) => {
            let l = loc(*span);
            let a = expr(a);
            let op = match op {
                UnOp::Neg => quote!(::toon_core::ir::UnOp::Neg),
                UnOp::Not => quote!(::toon_core::ir::UnOp::Not),
            };
            quote! { { let __x = #a; __f.unary(#op, __x, #l) } }
        }
        Expr::Cast(a, ty, span) => {
            let l = loc(*span);
            let a = expr(a);
            quote! { { let __x = #a; __f.cast(__x, <#ty as ::toon_core::ir::ShaderType>::ir_type, #l) } }
        }
        Expr::Field(base, name) => {
            let l = loc(name.span());
            let b = expr(base);
            let n = syn::ext::IdentExt::unraw(name).to_string();
            quote! { { let __x = #b; __f.field(__x, #n, #l) } }
        }
        Expr::Swizzle(base, name) => {
            let l = loc(name.span());
            let b = expr(base);
            let n = syn::ext::IdentExt::unraw(name).to_string();
            quote! { { let __x = #b; __f.swizzle(__x, #n, #l) } }
        }
        Expr::Call(path, args, span) => {
            let l = loc(*span);
            let a = args_array(args);
            quote_spanned! {*span=> { #a #path::ir_call(__f, &__args, #l) } }
        }
        Expr::Ctor(width, splat, args, span) => {
            let l = loc(*span);
            let a = args_array(args);
            let f = if *splat {
                quote::format_ident!("vec{}_splat", width)
            } else {
                quote::format_ident!("vec{}", width)
            };
            quote! { { #a ::toon_core::dsl::#f::ir_call(__f, &__args, #l) } }
        }
        Expr::Struct(path, fields, span) => {
            let l = loc(*span);
            let names: Vec<String> = fields
                .iter()
                .map(|(n, _)| syn::ext::IdentExt::unraw(n).to_string())
                .collect();
            let vars: Vec<_> = (0..fields.len())
                .map(|i| quote::format_ident!("__s{}", i))
                .collect();
            let values = fields.iter().map(|(_, v)| expr(v));
            quote! { {
                #(let #vars = #values;)*
                __f.compose_struct::<#path>(&[#((#names, #vars)),*], #l)
            } }
        }
        Expr::If(i) if i.static_cond.is_some() => static_if_value(i),
        Expr::If(i) => dynamic_if_value(i),
        Expr::Block(b) => block_value(b),
        Expr::Index(base, index, span) => {
            let l = loc(*span);
            let (b, i) = (expr(base), expr(index));
            quote! { { let __b = #b; let __i = #i; __f.index(__b, __i, #l) } }
        }
    }
}
