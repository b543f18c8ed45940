//! The DSL's own syntax tree, parsed from syn's, with every unsupported construct
//! reported at its token (the parse is the check: what cannot be represented here is
//! outside the DSL).

use crate::ctxt::Ctxt;
use proc_macro2::Span;
use syn::spanned::Spanned;
use syn::{Ident, Path, Type};

/// A `#[shader]` function.
pub struct Function {
    pub item: syn::ItemFn,
    pub name: Ident,
    pub stage: Option<Stage>,
    /// `#[shader(highp)]`: kept at `highp`, with its callees, in `mediump` GLSL.
    pub highp: bool,
    /// Whether the signature parsed without errors (the body may still have some): then
    /// a fallback with every form can be emitted, so callers compile against it.
    pub signature_ok: bool,
    pub params: Vec<Param>,
    pub result: Option<Type>,
    pub body: Block,
}

#[derive(Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    Vertex,
    Fragment,
}

pub struct Param {
    pub name: Ident,
    pub mutable: bool,
    /// `#[specialize]`: a Rust value the shader is built for, not a shader value. The
    /// body may only branch on it (`if fx.halftone { .. }`); each value builds its own
    /// module, and the CPU twins branch on it like ordinary Rust.
    pub specialize: bool,
    pub ty: ParamType,
    pub resource: Option<Resource>,
    pub binding: Option<IoBinding>,
    /// `#[semantic(NAME)]` on a location-bound parameter, as `Semantic` tokens.
    pub semantic: Option<proc_macro2::TokenStream>,
}

pub enum ParamType {
    /// A value type (scalar, vector, matrix, DSL struct).
    Value(Type),
    /// `&Texture2d` or `&Sampler`: the referenced type.
    Handle(Type),
}

pub enum Resource {
    /// `#[uniform(binding = N)]`; `ty` is the block's type.
    Uniform { group: u32, binding: u32, ty: Type },
    /// `#[texture(binding = N)]` or `#[sampler(binding = N)]`, with the host set-up the
    /// attribute declares (`color_space = ..`; `filter = .., address = ..`) as
    /// `BindingSetup` tokens.
    Handle {
        group: u32,
        binding: u32,
        setup: Option<proc_macro2::TokenStream>,
    },
}

pub use crate::attr::IoBinding;

pub struct Block {
    pub stmts: Vec<Stmt>,
    pub tail: Option<Box<Expr>>,
}

pub enum Stmt {
    Let {
        name: Ident,
        mutable: bool,
        ty: Option<Type>,
        init: Expr,
    },
    Assign {
        place: Expr,
        op: Option<BinOp>,
        value: Expr,
        span: Span,
    },
    If(If),
    For {
        var: Ident,
        start: Expr,
        end: Expr,
        inclusive: bool,
        body: Block,
        span: Span,
    },
    Return {
        value: Option<Expr>,
        span: Span,
    },
    Expr(Expr),
}

pub struct If {
    /// For an `if` on `#[specialize]` parameters only: the condition as written, decided
    /// in Rust when the shader is built (and when the CPU twins run), so only the taken
    /// branch is lowered. `cond` is then a placeholder.
    pub static_cond: Option<syn::Expr>,
    pub cond: Box<Expr>,
    pub then: Block,
    pub otherwise: Option<Else>,
    pub span: Span,
}

pub enum Else {
    Block(Block),
    If(Box<If>),
}

#[derive(Clone, Copy, PartialEq, Eq)]
pub enum BinOp {
    Add,
    Sub,
    Mul,
    Div,
    Rem,
    Lt,
    Le,
    Gt,
    Ge,
    Eq,
    Ne,
    And,
    Or,
    /// `&`, `|`, `^`: bitwise on integers, without short-circuit on `bool`.
    BitAnd,
    BitOr,
    BitXor,
    /// `<<`, `>>`: the amount is a `u32`, taken modulo 32; `>>` is arithmetic on `i32`.
    Shl,
    Shr,
}

#[derive(Clone, Copy, PartialEq, Eq)]
pub enum UnOp {
    Neg,
    Not,
}

pub enum Lit {
    Float(f64, Option<String>),
    Int(i64, Option<String>),
    Bool(bool),
}

pub enum Expr {
    Lit(Lit, Span),
    Path(Path),
    Binary(BinOp, Box<Expr>, Box<Expr>, Span),
    Unary(UnOp, Box<Expr>, Span),
    Cast(Box<Expr>, Ident, Span),
    Field(Box<Expr>, Ident),
    Swizzle(Box<Expr>, Ident),
    /// A call to an intrinsic or another `#[shader]` function.
    Call(Path, Vec<Expr>, Span),
    /// `VecN::new(..)` / `VecN::splat(x)`: (vector width, splat?)
    Ctor(u8, bool, Vec<Expr>, Span),
    Struct(Path, Vec<(Ident, Expr)>, Span),
    If(Box<If>),
    Block(Block),
    Paren(Box<Expr>),
    /// `TABLE[i]` on a `const` array (the index as written, `as usize` dropped).
    Index(Box<Expr>, Box<Expr>, Span),
}

impl Expr {
    pub fn span(&self) -> Span {
        match self {
            Expr::Lit(_, s)
            | Expr::Binary(.., s)
            | Expr::Unary(_, _, s)
            | Expr::Cast(_, _, s)
            | Expr::Call(_, _, s)
            | Expr::Ctor(_, _, _, s)
            | Expr::Struct(_, _, s)
            | Expr::Index(_, _, s) => *s,
            Expr::Path(p) => p.span(),
            Expr::Field(_, i) | Expr::Swizzle(_, i) => i.span(),
            Expr::If(i) => i.span,
            Expr::Block(_) => Span::call_site(),
            Expr::Paren(e) => e.span(),
        }
    }
}

fn is_swizzle(name: &str) -> bool {
    (2..=4).contains(&name.len()) && name.chars().all(|c| "xyzw".contains(c))
}

/// Method names that are intrinsics in glam or std, with what to write instead.
fn method_advice(name: &str) -> Option<&'static str> {
    Some(match name {
        "abs" | "floor" | "ceil" | "trunc" | "sqrt" | "exp" | "exp2" | "ln" | "log2" | "sin"
        | "cos" | "tan" | "length" | "normalize" | "dot" | "cross" | "min" | "max" | "clamp"
        | "powf" | "distance" | "signum" | "atan2" | "mul_add" => {
            "intrinsics are free functions in the DSL: write `name(x, ..)` (e.g. `length(v)`, \
             `pow(x, y)`, `sign(x)`, `log(x)`) so the CPU and every GPU target use one definition"
        }
        "round" => "write `round(x)`: the DSL rounds ties to even like WGSL, unlike `f32::round`",
        "fract" => "write `fract(x)`: the DSL's is `x - floor(x)` like WGSL, unlike glam's `x - trunc(x)`",
        "rem_euclid" | "div_euclid" => {
            "Euclidean remainder has no portable lowering; write `fmod(x, y)` (truncated, like `%`) \
             or `x - y * floor(x / y)` for the floored form"
        }
        _ => return None,
    })
}

/// What parsing a function's body needs besides the error collector: the function's
/// `#[specialize]` parameters, whose conditions are decided when the IR is built.
/// Derefs to the [`Ctxt`] errors go to.
pub struct Scope<'a> {
    cx: &'a Ctxt,
    specialized: Vec<String>,
}

impl Scope<'_> {
    /// Whether `name` is a `#[specialize]` parameter of the function.
    fn is_specialized(&self, name: &str) -> bool {
        self.specialized.iter().any(|n| n == name)
    }
}

impl std::ops::Deref for Scope<'_> {
    type Target = Ctxt;

    fn deref(&self) -> &Ctxt {
        self.cx
    }
}

pub fn parse_function(cx: &Ctxt, item: syn::ItemFn, stage: Option<Stage>, highp: bool) -> Function {
    let sig = &item.sig;
    if !sig.generics.params.is_empty() {
        cx.error_spanned_by(
            &sig.generics,
            "generics are not supported in shader functions; write one function per type",
        );
    }
    if let Some(w) = &sig.generics.where_clause {
        cx.error_spanned_by(w, "where clauses are not supported in shader functions");
    }
    if let Some(t) = &sig.asyncness {
        cx.error_spanned_by(t, "shader functions cannot be async");
    }
    if let Some(t) = &sig.unsafety {
        cx.error_spanned_by(t, "shader functions cannot be unsafe");
    }
    if let Some(v) = &sig.variadic {
        cx.error_spanned_by(v, "variadic parameters are not supported");
    }
    let mut params = Vec::new();
    for input in &sig.inputs {
        match input {
            syn::FnArg::Receiver(r) => cx.error_spanned_by(
                r,
                "methods are not shader functions; write a free function taking the value as a parameter",
            ),
            syn::FnArg::Typed(pt) => {
                if let Some(p) = parse_param(cx, pt, stage) {
                    params.push(p);
                }
            }
        }
    }
    let result = match &sig.output {
        syn::ReturnType::Default => None,
        syn::ReturnType::Type(_, t) => {
            check_value_type(cx, t);
            Some((**t).clone())
        }
    };
    let signature_ok = cx.error_count() == 0;
    let scope = Scope {
        cx,
        specialized: params
            .iter()
            .filter(|p| p.specialize)
            .map(|p| p.name.to_string())
            .collect(),
    };
    let body = parse_block(&scope, &item.block, &sig.ident);
    Function {
        name: sig.ident.clone(),
        stage,
        highp,
        signature_ok,
        params,
        result,
        body,
        item,
    }
}

/// `#[uniform(..)]`, `#[texture(..)]` or `#[sampler(..)]`: `group = N` (default 0),
/// `binding = N`, and the host set-up a handle's attribute may declare: `color_space =
/// srgb | linear` on a texture; `filter = nearest | linear`, `address = repeat |
/// clamp_to_edge` (or `address_u`, `address_v` apart) on a sampler, whose unnamed parts
/// are WebGPU's defaults (nearest, clamp to edge). Returns the group, the binding and the
/// set-up as `BindingSetup` tokens, recording errors in `cx`.
fn parse_resource_attr(
    cx: &Ctxt,
    attr: &syn::Attribute,
    key: &str,
) -> (u32, u32, Option<proc_macro2::TokenStream>) {
    let mut group = 0;
    let mut binding = None;
    let mut color_space: Option<proc_macro2::TokenStream> = None;
    let (mut filter, mut address_u, mut address_v) = (None, None, None);
    let d = quote::quote!(::toon_core::ir::declare);
    let result = attr.parse_nested_meta(|meta| {
        let word = |meta: &syn::meta::ParseNestedMeta| -> syn::Result<syn::Ident> {
            meta.value()?.parse::<syn::Ident>()
        };
        if meta.path.is_ident("group") || meta.path.is_ident("binding") {
            let literal: syn::LitInt = meta.value()?.parse()?;
            let value = literal.base10_parse::<u32>()?;
            // WebGPU's default limits, which every target toon writes for meets:
            // `maxBindGroups` 4 and `maxBindingsPerBindGroup` 1000.
            if meta.path.is_ident("group") {
                if value >= crate::attr::MAX_BIND_GROUPS {
                    cx.error_at(
                        literal.span(),
                        format!(
                            "`group = {value}`: a WebGPU pipeline has {} bind groups, 0 to {}; use one of those",
                            crate::attr::MAX_BIND_GROUPS,
                            crate::attr::MAX_BIND_GROUPS - 1
                        ),
                    );
                }
                group = value;
            } else {
                if value >= crate::attr::MAX_BINDINGS {
                    cx.error_at(
                        literal.span(),
                        format!(
                            "`binding = {value}`: WebGPU numbers a group's bindings 0 to {}; use one of those",
                            crate::attr::MAX_BINDINGS - 1
                        ),
                    );
                }
                if binding.is_some() {
                    cx.error_at(literal.span(), "`binding` is given twice; give it once");
                }
                binding = Some(value);
            }
        } else if key == "texture" && meta.path.is_ident("color_space") {
            let space = word(&meta)?;
            color_space = Some(match space.to_string().as_str() {
                "srgb" => quote::quote!(#d::ColorSpace::Srgb),
                "linear" => quote::quote!(#d::ColorSpace::Linear),
                _ => return Err(syn::Error::new(space.span(), "expected `color_space = srgb` (colour maps, decoded to linear when sampled) or `color_space = linear` (data)")),
            });
        } else if key == "sampler" && meta.path.is_ident("filter") {
            let f = word(&meta)?;
            filter = Some(match f.to_string().as_str() {
                "nearest" => quote::quote!(#d::Filter::Nearest),
                "linear" => quote::quote!(#d::Filter::Linear),
                _ => return Err(syn::Error::new(f.span(), "expected `filter = nearest` or `filter = linear`")),
            });
        } else if key == "sampler"
            && (meta.path.is_ident("address") || meta.path.is_ident("address_u") || meta.path.is_ident("address_v"))
        {
            let which = meta.path.get_ident().map(|i| i.to_string()).unwrap_or_default();
            let a = word(&meta)?;
            let mode = match a.to_string().as_str() {
                "repeat" => quote::quote!(#d::AddressMode::Repeat),
                "clamp_to_edge" => quote::quote!(#d::AddressMode::ClampToEdge),
                _ => return Err(syn::Error::new(a.span(), format!("expected `{which} = repeat` or `{which} = clamp_to_edge`"))),
            };
            if which != "address_v" {
                address_u = Some(mode.clone());
            }
            if which != "address_u" {
                address_v = Some(mode);
            }
        } else {
            return Err(meta.error(match key {
                "texture" => "expected `group = N`, `binding = N` or `color_space = srgb | linear`",
                "sampler" => "expected `group = N`, `binding = N`, `filter = nearest | linear` or `address = repeat | clamp_to_edge` (or `address_u`, `address_v`)",
                _ => "expected `group = N` or `binding = N`",
            }));
        }
        Ok(())
    });
    if let Err(e) = result {
        cx.error_at(e.span(), e);
    }
    let setup = match key {
        "texture" => {
            color_space.map(|c| quote::quote!(#d::BindingSetup::Texture { color_space: #c }))
        }
        "sampler" if filter.is_some() || address_u.is_some() || address_v.is_some() => {
            let f = filter.unwrap_or(quote::quote!(#d::Filter::Nearest));
            let u = address_u.unwrap_or(quote::quote!(#d::AddressMode::ClampToEdge));
            let v = address_v.unwrap_or(quote::quote!(#d::AddressMode::ClampToEdge));
            Some(
                quote::quote!(#d::BindingSetup::Sampler(#d::Sampler { filter: #f, address_u: #u, address_v: #v })),
            )
        }
        _ => None,
    };
    match binding {
        Some(b) => (group, b, setup),
        None => {
            cx.error_spanned_by(
                attr,
                format!("`#[{key}]` needs `binding = N` (and optionally `group = N`)"),
            );
            (group, 0, setup)
        }
    }
}

fn parse_param(cx: &Ctxt, pt: &syn::PatType, stage: Option<Stage>) -> Option<Param> {
    let (name, mutable) = match &*pt.pat {
        syn::Pat::Ident(pi) if pi.subpat.is_none() && pi.by_ref.is_none() => {
            (pi.ident.clone(), pi.mutability.is_some())
        }
        other => {
            cx.error_spanned_by(other, "parameters must be plain names (no patterns)");
            return None;
        }
    };
    let mut resource = None;
    let mut binding = None;
    let mut binding_written = false;
    let mut semantic_attr = None;
    let mut specialize = false;
    for attr in &pt.attrs {
        let path = attr.path();
        let kind = path.get_ident().map(|i| i.to_string()).unwrap_or_default();
        match kind.as_str() {
            "specialize" => {
                if stage.is_none() {
                    cx.error_spanned_by(
                        attr,
                        "`#[specialize]` parameters belong on entry points (`#[shader(vertex)]` / \
                         `#[shader(fragment)]`): branch there on the choice, and call a different \
                         helper function in each branch",
                    );
                }
                if let Err(e) = attr.meta.require_path_only() {
                    cx.error_at(e.span(), "`#[specialize]` takes no arguments");
                }
                specialize = true;
            }
            "uniform" | "texture" | "sampler" => {
                if stage.is_none() {
                    cx.error_spanned_by(attr, "resource bindings belong on entry points (`#[shader(vertex)]` / `#[shader(fragment)]`); helper functions take the values as parameters");
                }
                let (group, b, setup) = parse_resource_attr(cx, attr, &kind);
                resource = Some(match kind.as_str() {
                    "uniform" => Resource::Uniform {
                        group,
                        binding: b,
                        ty: (*pt.ty).clone(),
                    },
                    _ => Resource::Handle {
                        group,
                        binding: b,
                        setup,
                    },
                });
            }
            "semantic" => semantic_attr = Some(attr),
            "location" | "builtin" => {
                if binding_written {
                    cx.error_spanned_by(
                        attr,
                        "a parameter takes one `#[location(N)]` or `#[builtin(NAME)]`; remove the others",
                    );
                }
                binding_written = true;
                binding = crate::attr::io_binding(cx, attr).or(binding);
            }
            _ => cx.error_spanned_by(
                attr,
                "unknown parameter attribute: use `#[uniform(binding = N)]`, `#[texture(binding = N)]`, \
                 `#[sampler(binding = N)]`, `#[location(N)]`, `#[builtin(NAME)]`, `#[semantic(NAME)]` \
                 or `#[specialize]`",
            ),
        }
    }
    let semantic = semantic_attr.and_then(|attr| {
        if !matches!(binding, Some(IoBinding::Location(_))) || stage != Some(Stage::Vertex) {
            cx.error_spanned_by(
                attr,
                "`#[semantic]` on a parameter says what a vertex input means: it goes on a \
                 `#[location(N)]` parameter of a `#[shader(vertex)]` entry point (uniform \
                 members take theirs in their `#[derive(Uniform)]` struct)",
            );
            return None;
        }
        crate::attr::semantic(cx, attr, &pt.ty, crate::attr::SemanticPlace::Vertex)
    });
    if specialize {
        if resource.is_some() || binding.is_some() {
            cx.error_spanned_by(
                pt,
                "a `#[specialize]` parameter is a build-time choice, not a shader input: it takes \
                 no binding, location or builtin",
            );
        }
        // Any Rust type: it never reaches the shader.
        return Some(Param {
            name,
            mutable,
            specialize,
            ty: ParamType::Value((*pt.ty).clone()),
            resource,
            binding,
            semantic,
        });
    }
    let ty = match &*pt.ty {
        Type::Reference(r) => {
            if r.mutability.is_some() {
                cx.error_spanned_by(
                    r,
                    "mutable references are not supported in shader functions",
                );
            }
            if !is_handle_type(&r.elem) {
                cx.error_spanned_by(
                    r,
                    "references are only for texture handles (`&Texture2d`, `&Sampler`); pass values by value",
                );
            }
            ParamType::Handle((*r.elem).clone())
        }
        t => {
            check_value_type(cx, t);
            if is_handle_type(t) {
                cx.error_spanned_by(
                    t,
                    "take texture handles by reference: `&Texture2d` / `&Sampler`",
                );
            }
            ParamType::Value(t.clone())
        }
    };
    Some(Param {
        name,
        mutable,
        specialize,
        ty,
        resource,
        binding,
        semantic,
    })
}

fn last_ident(t: &Type) -> Option<String> {
    match t {
        Type::Path(p) => p.path.segments.last().map(|s| s.ident.to_string()),
        _ => None,
    }
}

fn is_handle_type(t: &Type) -> bool {
    matches!(last_ident(t).as_deref(), Some("Texture2d" | "Sampler"))
}

fn check_value_type(cx: &Ctxt, t: &Type) {
    match t {
        Type::Path(p) if p.qself.is_none() => {
            for seg in &p.path.segments {
                if !seg.arguments.is_none() {
                    cx.error_spanned_by(
                        &seg.arguments,
                        "generic types are not supported; use f32, i32, u32, bool, Vec2/Vec3/Vec4, Mat3/Mat4 or a struct declared with #[derive(ShaderIo)] / #[derive(Uniform)]",
                    );
                }
            }
            if let Some(name) = last_ident(t) {
                if matches!(name.as_str(), "f64" | "i64" | "u64" | "i8" | "u8" | "i16" | "u16" | "usize" | "isize") {
                    cx.error_spanned_by(t, format!("`{name}` has no portable shader type; use f32, i32 or u32"));
                }
            }
        }
        Type::Reference(r) => cx.error_spanned_by(r, "references are only for texture handle parameters"),
        Type::Tuple(tt) if tt.elems.is_empty() => {}
        other => cx.error_spanned_by(
            other,
            "unsupported type: use f32, i32, u32, bool, Vec2/Vec3/Vec4, Mat3/Mat4 or a struct declared with #[derive(ShaderIo)] / #[derive(Uniform)]",
        ),
    }
}

fn parse_block(cx: &Scope, block: &syn::Block, fn_name: &Ident) -> Block {
    let mut stmts = Vec::new();
    let mut tail = None;
    let n = block.stmts.len();
    for (i, stmt) in block.stmts.iter().enumerate() {
        match stmt {
            syn::Stmt::Local(local) => {
                if let Some(s) = parse_let(cx, local, fn_name) {
                    stmts.push(s);
                }
            }
            syn::Stmt::Item(item) => match item {
                syn::Item::Const(_) => cx.error_spanned_by(
                    item,
                    "declare `const` items outside the shader function; it can use them by name",
                ),
                _ => cx.error_spanned_by(item, "items inside shader functions are not supported; declare them at module level"),
            },
            syn::Stmt::Macro(m) => cx.error_spanned_by(
                &m.mac,
                "macros are not supported in shader functions (their expansion cannot be lowered); write the code out",
            ),
            syn::Stmt::Expr(e, semi) => {
                if semi.is_none() && i + 1 == n && !is_statement_like(e) {
                    tail = Some(Box::new(parse_expr(cx, e, fn_name)));
                } else if semi.is_none() && i + 1 == n && (if_has_value(e) || match_has_value(e)) {
                    // `if`/`else` at the end of a block whose branches end in values.
                    tail = Some(Box::new(parse_expr(cx, e, fn_name)));
                } else if let Some(s) = parse_stmt_expr(cx, e, fn_name) {
                    stmts.push(s);
                }
            }
        }
    }
    Block { stmts, tail }
}

/// Whether every arm of a `match` gives a value (so the `match` is one).
fn match_has_value(e: &syn::Expr) -> bool {
    let syn::Expr::Match(m) = e else { return false };
    m.arms.iter().all(|arm| match &*arm.body {
        syn::Expr::Block(b) => matches!(b.block.stmts.last(), Some(syn::Stmt::Expr(e, None)) if !is_statement_like(e) || if_has_value(e) || match_has_value(e)),
        body => !is_statement_like(body) || if_has_value(body) || match_has_value(body),
    })
}

/// `match` on integers (and `bool`) as the `if`/`else if` chain it means: the scrutinee
/// bound once, one condition per arm from its patterns (literals, `a..=b` ranges,
/// `const` items, `|`, a guard), the last arm the `else`. The function itself keeps its
/// `match`, so rustc checks that the arms cover every value; the last arm can then stand
/// for whatever the others leave.
fn parse_match(cx: &Scope, m: &syn::ExprMatch, fn_name: &Ident, as_value: bool) -> Expr {
    let span = m.match_token.span;
    let scrutinee = Ident::new("__match", span);
    let value = || Expr::Path(scrutinee.clone().into());
    let bound = Stmt::Let {
        name: scrutinee.clone(),
        mutable: false,
        ty: None,
        init: parse_expr(cx, &m.expr, fn_name),
    };
    let arm_body = |arm: &syn::Arm| -> Block {
        let mut body = match (&*arm.body, as_value) {
            (syn::Expr::Block(b), _) if b.label.is_none() => parse_block(cx, &b.block, fn_name),
            (e, true) => Block {
                stmts: Vec::new(),
                tail: Some(Box::new(parse_expr(cx, e, fn_name))),
            },
            (e, false) => Block {
                stmts: parse_stmt_expr(cx, e, fn_name).into_iter().collect(),
                tail: None,
            },
        };
        if let Some(pi) = binding(&arm.pat) {
            body.stmts.insert(
                0,
                Stmt::Let {
                    name: pi.ident.clone(),
                    mutable: pi.mutability.is_some(),
                    ty: None,
                    init: value(),
                },
            );
        }
        body
    };
    let Some((last, arms)) = m.arms.split_last() else {
        cx.error_spanned_by(m, "a `match` needs at least one arm");
        return Expr::Lit(Lit::Bool(false), span);
    };
    if let Some(guard) = &last.guard {
        cx.error_spanned_by(&guard.1, "the last arm of a `match` in shader code has no guard: it stands for every value the others leave");
    }
    // The last arm is the `else`, but its pattern must still be one the DSL reads: a
    // struct pattern's bindings, say, would otherwise go unbound.
    let _ = match_pattern(cx, &last.pat, &scrutinee);
    let mut chain = Else::Block(arm_body(last));
    for arm in arms.iter().rev() {
        let mut cond = match_pattern(cx, &arm.pat, &scrutinee);
        if let Some((_, guard)) = &arm.guard {
            let mut g = parse_expr(cx, guard, fn_name);
            // `n if n > 1000 =>`: the guard sees the name too.
            if let Some(pi) = binding(&arm.pat) {
                g = Expr::Block(Block {
                    stmts: vec![Stmt::Let {
                        name: pi.ident.clone(),
                        mutable: false,
                        ty: None,
                        init: value(),
                    }],
                    tail: Some(Box::new(g)),
                });
            }
            cond = Expr::Binary(BinOp::And, Box::new(cond), Box::new(g), guard.span());
        }
        chain = Else::If(Box::new(If {
            static_cond: None,
            cond: Box::new(cond),
            then: arm_body(arm),
            otherwise: Some(chain),
            span: arm.pat.span(),
        }));
    }
    let chain = match chain {
        Else::If(i) => *i,
        // One arm: it always runs.
        Else::Block(b) => If {
            static_cond: None,
            cond: Box::new(Expr::Lit(Lit::Bool(true), span)),
            then: b,
            otherwise: Some(Else::Block(Block {
                stmts: Vec::new(),
                tail: None,
            })),
            span,
        },
    };
    if as_value {
        Expr::Block(Block {
            stmts: vec![bound],
            tail: Some(Box::new(Expr::If(Box::new(chain)))),
        })
    } else {
        Expr::Block(Block {
            stmts: vec![bound, Stmt::If(chain)],
            tail: None,
        })
    }
}

/// The condition under which the value bound to `scrutinee` matches `pat`.
fn match_pattern(cx: &Scope, pat: &syn::Pat, scrutinee: &Ident) -> Expr {
    let span = pat.span();
    let compare = |op: BinOp, bound: Expr| {
        let value = Expr::Path(scrutinee.clone().into());
        Expr::Binary(op, Box::new(value), Box::new(bound), span)
    };
    match pat {
        syn::Pat::Lit(l) => compare(BinOp::Eq, pattern_literal(cx, &l.lit, span)),
        syn::Pat::Path(p) => compare(BinOp::Eq, Expr::Path(p.path.clone())),
        syn::Pat::Range(r) => {
            let bound = |e: &syn::Expr| match e {
                syn::Expr::Lit(l) => pattern_literal(cx, &l.lit, span),
                syn::Expr::Path(p) => Expr::Path(p.path.clone()),
                other => {
                    cx.error_spanned_by(
                        other,
                        "range bounds in a shader `match` are literals or `const` items",
                    );
                    Expr::Lit(Lit::Bool(false), span)
                }
            };
            let low = r.start.as_deref().map(|s| compare(BinOp::Ge, bound(s)));
            let high = r.end.as_deref().map(|e| {
                let op = match r.limits {
                    syn::RangeLimits::Closed(_) => BinOp::Le,
                    syn::RangeLimits::HalfOpen(_) => BinOp::Lt,
                };
                compare(op, bound(e))
            });
            match (low, high) {
                (Some(l), Some(h)) => Expr::Binary(BinOp::And, Box::new(l), Box::new(h), span),
                (Some(c), None) | (None, Some(c)) => c,
                (None, None) => Expr::Lit(Lit::Bool(true), span),
            }
        }
        syn::Pat::Or(o) => o
            .cases
            .iter()
            .map(|case| match_pattern(cx, case, scrutinee))
            .reduce(|a, b| Expr::Binary(BinOp::Or, Box::new(a), Box::new(b), span))
            .unwrap_or(Expr::Lit(Lit::Bool(false), span)),
        syn::Pat::Paren(p) => match_pattern(cx, &p.pat, scrutinee),
        syn::Pat::Wild(_) => Expr::Lit(Lit::Bool(true), span),
        // `SPECIAL =>`: a name in capitals is a `const` item, as rustc resolves it.
        syn::Pat::Ident(pi) if is_const_name(&pi.ident) => {
            compare(BinOp::Eq, Expr::Path(pi.ident.clone().into()))
        }
        syn::Pat::Ident(pi) if pi.subpat.is_none() && pi.by_ref.is_none() => {
            Expr::Lit(Lit::Bool(true), span)
        }
        other => {
            cx.error_spanned_by(
                other,
                "patterns in a shader `match` are integer or bool literals, ranges (`0..=3`), `const` items, `|` alternatives, `_` and a name",
            );
            Expr::Lit(Lit::Bool(false), span)
        }
    }
}

/// An index as the DSL reads it: `i as usize`, which Rust's own indexing needs, is `i`.
pub fn table_index(e: &syn::Expr) -> &syn::Expr {
    match e {
        syn::Expr::Cast(c) if matches!(&*c.ty, Type::Path(p) if p.path.is_ident("usize")) => {
            &c.expr
        }
        syn::Expr::Paren(p) => match table_index(&p.expr) {
            inner if !std::ptr::eq(inner, &*p.expr) => inner,
            _ => e,
        },
        other => other,
    }
}

/// The name an arm's pattern binds the value to, if it is one (`other =>`).
fn binding(pat: &syn::Pat) -> Option<&syn::PatIdent> {
    match pat {
        syn::Pat::Ident(pi) if pi.subpat.is_none() && !is_const_name(&pi.ident) => Some(pi),
        _ => None,
    }
}

/// Whether a name in a pattern is a `const` item's (capitals, digits and `_`, by Rust's
/// naming convention) rather than a binding.
fn is_const_name(ident: &Ident) -> bool {
    let name = ident.to_string();
    name.chars().any(|c| c.is_ascii_uppercase())
        && name
            .chars()
            .all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_')
}

/// A literal of a pattern; a negative one (`-1 =>`) as the negation of its magnitude.
fn pattern_literal(cx: &Scope, lit: &syn::Lit, span: Span) -> Expr {
    match parse_lit(cx, lit) {
        Lit::Int(v, suffix) if v < 0 => Expr::Unary(
            UnOp::Neg,
            Box::new(Expr::Lit(Lit::Int(-v, suffix), span)),
            span,
        ),
        Lit::Float(v, suffix) if v < 0.0 => Expr::Unary(
            UnOp::Neg,
            Box::new(Expr::Lit(Lit::Float(-v, suffix), span)),
            span,
        ),
        other => Expr::Lit(other, span),
    }
}

fn if_has_value(e: &syn::Expr) -> bool {
    let syn::Expr::If(i) = e else { return false };
    let then_value = matches!(i.then_branch.stmts.last(), Some(syn::Stmt::Expr(e, None)) if !is_statement_like(e) || if_has_value(e));
    then_value && i.else_branch.is_some()
}

fn is_statement_like(e: &syn::Expr) -> bool {
    matches!(
        e,
        syn::Expr::If(_)
            | syn::Expr::Match(_)
            | syn::Expr::ForLoop(_)
            | syn::Expr::Assign(_)
            | syn::Expr::Return(_)
            | syn::Expr::While(_)
            | syn::Expr::Loop(_)
    ) || matches!(e, syn::Expr::Binary(b) if is_compound(&b.op))
}

fn is_compound(op: &syn::BinOp) -> bool {
    use syn::BinOp::*;
    matches!(
        op,
        AddAssign(_) | SubAssign(_) | MulAssign(_) | DivAssign(_) | RemAssign(_)
    ) || matches!(
        op,
        BitXorAssign(_) | BitAndAssign(_) | BitOrAssign(_) | ShlAssign(_) | ShrAssign(_)
    )
}

fn parse_let(cx: &Scope, local: &syn::Local, fn_name: &Ident) -> Option<Stmt> {
    let (pat, ty) = match &local.pat {
        syn::Pat::Type(pt) => (&*pt.pat, Some((*pt.ty).clone())),
        p => (p, None),
    };
    let (name, mutable) = match pat {
        syn::Pat::Ident(pi) if pi.subpat.is_none() && pi.by_ref.is_none() => {
            (pi.ident.clone(), pi.mutability.is_some())
        }
        other => {
            cx.error_spanned_by(
                other,
                "`let` binds one name in shader functions (no tuple or struct patterns)",
            );
            return None;
        }
    };
    if let Some(t) = &ty {
        check_value_type(cx, t);
    }
    let Some(init) = &local.init else {
        cx.error_spanned_by(local, "`let` needs an initial value in shader functions");
        return None;
    };
    if let Some((_, diverge)) = &init.diverge {
        cx.error_spanned_by(diverge, "`let ... else` is not supported");
    }
    Some(Stmt::Let {
        name,
        mutable,
        ty,
        init: parse_expr(cx, &init.expr, fn_name),
    })
}

fn parse_stmt_expr(cx: &Scope, e: &syn::Expr, fn_name: &Ident) -> Option<Stmt> {
    match e {
        syn::Expr::Assign(a) => Some(Stmt::Assign {
            place: parse_place(cx, &a.left),
            op: None,
            value: parse_expr(cx, &a.right, fn_name),
            span: a.eq_token.span,
        }),
        syn::Expr::Binary(b) if is_compound(&b.op) => {
            use syn::BinOp::*;
            let op = match b.op {
                AddAssign(_) => BinOp::Add,
                SubAssign(_) => BinOp::Sub,
                MulAssign(_) => BinOp::Mul,
                DivAssign(_) => BinOp::Div,
                RemAssign(_) => BinOp::Rem,
                BitAndAssign(_) => BinOp::BitAnd,
                BitOrAssign(_) => BinOp::BitOr,
                BitXorAssign(_) => BinOp::BitXor,
                ShlAssign(_) => BinOp::Shl,
                _ => BinOp::Shr,
            };
            Some(Stmt::Assign {
                place: parse_place(cx, &b.left),
                op: Some(op),
                value: parse_expr(cx, &b.right, fn_name),
                span: b.op.span(),
            })
        }
        syn::Expr::If(i) => Some(Stmt::If(parse_if(cx, i, fn_name))),
        syn::Expr::Match(m) => Some(Stmt::Expr(parse_match(cx, m, fn_name, false))),
        syn::Expr::ForLoop(f) => parse_for(cx, f, fn_name),
        syn::Expr::Return(r) => Some(Stmt::Return {
            value: r.expr.as_ref().map(|e| parse_expr(cx, e, fn_name)),
            span: r.return_token.span,
        }),
        other => Some(Stmt::Expr(parse_expr(cx, other, fn_name))),
    }
}

fn parse_place(cx: &Scope, e: &syn::Expr) -> Expr {
    match e {
        syn::Expr::Path(p) if p.path.get_ident().is_some() => Expr::Path(p.path.clone()),
        syn::Expr::Field(f) => match &f.member {
            syn::Member::Named(n) => Expr::Field(Box::new(parse_place(cx, &f.base)), n.clone()),
            syn::Member::Unnamed(i) => {
                cx.error_spanned_by(i, "tuple fields are not supported");
                Expr::Lit(Lit::Bool(false), i.span)
            }
        },
        syn::Expr::Paren(p) => parse_place(cx, &p.expr),
        other => {
            cx.error_spanned_by(
                other,
                "only `let mut` variables and their fields (`v.x`, `s.field`) can be assigned",
            );
            Expr::Lit(Lit::Bool(false), other.span())
        }
    }
}

fn parse_for(cx: &Scope, f: &syn::ExprForLoop, fn_name: &Ident) -> Option<Stmt> {
    if let Some(l) = &f.label {
        cx.error_spanned_by(l, "loop labels are not supported");
    }
    let var = match &*f.pat {
        syn::Pat::Ident(pi) if pi.subpat.is_none() && pi.mutability.is_none() => pi.ident.clone(),
        syn::Pat::Wild(w) => Ident::new("_i", w.underscore_token.span),
        other => {
            cx.error_spanned_by(other, "the loop variable must be a plain name");
            return None;
        }
    };
    let syn::Expr::Range(range) = &*f.expr else {
        cx.error_spanned_by(
            &f.expr,
            "shader loops iterate a constant range: write `for i in 0..N` with a literal or `const` bound",
        );
        return None;
    };
    let (Some(start), Some(end)) = (&range.start, &range.end) else {
        cx.error_spanned_by(
            range,
            "unbounded ranges are not supported: write `for i in 0..N` with a literal or `const` bound",
        );
        return None;
    };
    for bound in [start, end] {
        if !is_constant_bound(bound) {
            cx.error_spanned_by(
                bound,
                "loop bounds must be integer literals or `const` items (a runtime bound could loop without end on the GPU)",
            );
        }
    }
    Some(Stmt::For {
        var,
        start: parse_expr(cx, start, fn_name),
        end: parse_expr(cx, end, fn_name),
        inclusive: matches!(range.limits, syn::RangeLimits::Closed(_)),
        body: parse_block(cx, &f.body, fn_name),
        span: f.for_token.span,
    })
}

fn is_constant_bound(e: &syn::Expr) -> bool {
    match e {
        syn::Expr::Lit(l) => matches!(l.lit, syn::Lit::Int(_)),
        syn::Expr::Path(p) => p
            .path
            .segments
            .last()
            .map(|s| {
                let name = s.ident.to_string();
                name.chars()
                    .all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_')
            })
            .unwrap_or(false),
        syn::Expr::Paren(p) => is_constant_bound(&p.expr),
        // `-1..=1`, as a cell's neighbours are visited.
        syn::Expr::Unary(u) if matches!(u.op, syn::UnOp::Neg(_)) => is_constant_bound(&u.expr),
        _ => false,
    }
}

fn parse_if(cx: &Scope, i: &syn::ExprIf, fn_name: &Ident) -> If {
    if let syn::Expr::Let(l) = &*i.cond {
        cx.error_spanned_by(l, "`if let` is not supported in shader functions");
    }
    let otherwise = i.else_branch.as_ref().map(|(_, e)| match &**e {
        syn::Expr::If(inner) => Else::If(Box::new(parse_if(cx, inner, fn_name))),
        syn::Expr::Block(b) => Else::Block(parse_block(cx, &b.block, fn_name)),
        other => {
            cx.error_spanned_by(other, "expected a block after `else`");
            Else::Block(Block {
                stmts: vec![],
                tail: None,
            })
        }
    });
    let (static_cond, cond) = if mentions_specialized(cx, &i.cond) {
        if !is_static_condition(cx, &i.cond) {
            cx.error_spanned_by(
                &i.cond,
                "an `if` on a `#[specialize]` parameter is decided when the shader is built, so its \
                 condition may only combine the parameter (and its fields) with `!`, `&&`, `||`, \
                 `==`, `!=`, literals and constants; branch on shader values in a nested `if`",
            );
        }
        (
            Some((*i.cond).clone()),
            Expr::Lit(Lit::Bool(true), i.if_token.span),
        )
    } else {
        (None, parse_expr(cx, &i.cond, fn_name))
    };
    If {
        static_cond,
        cond: Box::new(cond),
        then: parse_block(cx, &i.then_branch, fn_name),
        otherwise,
        span: i.if_token.span,
    }
}

/// Whether `e` names a `#[specialize]` parameter anywhere.
fn mentions_specialized(cx: &Scope, e: &syn::Expr) -> bool {
    struct Finder<'a, 'c> {
        cx: &'a Scope<'c>,
        found: bool,
    }
    impl<'ast> syn::visit::Visit<'ast> for Finder<'_, '_> {
        fn visit_expr_path(&mut self, p: &'ast syn::ExprPath) {
            if let Some(ident) = p.path.get_ident() {
                self.found |= self.cx.is_specialized(&ident.to_string());
            }
        }
    }
    let mut finder = Finder { cx, found: false };
    syn::visit::visit_expr(&mut finder, e);
    finder.found
}

/// Whether `e` can be decided in Rust when the shader is built: `#[specialize]`
/// parameters, their fields and method calls on them with such arguments
/// (`fx.contains(Effects::HALFTONE)`), constants (paths of more than one segment or in
/// upper case), literals, and `!`, `&&`, `||`, `==`, `!=`.
fn is_static_condition(cx: &Scope, e: &syn::Expr) -> bool {
    match e {
        syn::Expr::Path(p) => match p.path.get_ident() {
            Some(ident) => {
                let name = ident.to_string();
                cx.is_specialized(&name)
                    || name
                        .chars()
                        .all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_')
            }
            None => true,
        },
        syn::Expr::Field(f) => is_static_condition(cx, &f.base),
        syn::Expr::MethodCall(m) => {
            is_static_condition(cx, &m.receiver)
                && m.args.iter().all(|a| is_static_condition(cx, a))
        }
        syn::Expr::Lit(_) => true,
        syn::Expr::Paren(p) => is_static_condition(cx, &p.expr),
        syn::Expr::Unary(u) => {
            matches!(u.op, syn::UnOp::Not(_)) && is_static_condition(cx, &u.expr)
        }
        syn::Expr::Binary(b) => {
            matches!(
                b.op,
                syn::BinOp::And(_) | syn::BinOp::Or(_) | syn::BinOp::Eq(_) | syn::BinOp::Ne(_)
            ) && is_static_condition(cx, &b.left)
                && is_static_condition(cx, &b.right)
        }
        _ => false,
    }
}

fn parse_lit(cx: &Ctxt, lit: &syn::Lit) -> Lit {
    match lit {
        syn::Lit::Float(f) => {
            let suffix = (!f.suffix().is_empty()).then(|| f.suffix().to_owned());
            if suffix.as_deref() == Some("f64") {
                cx.error_spanned_by(f, "f64 has no portable shader type; use an f32 literal");
            }
            Lit::Float(f.base10_parse::<f64>().unwrap_or(0.0), suffix)
        }
        syn::Lit::Int(i) => {
            let suffix = (!i.suffix().is_empty()).then(|| i.suffix().to_owned());
            if let Some(s) = &suffix {
                if !matches!(s.as_str(), "i32" | "u32" | "f32") {
                    cx.error_spanned_by(
                        i,
                        format!("`{s}` literals have no portable shader type; use i32, u32 or f32"),
                    );
                }
            }
            match i.base10_parse::<i64>() {
                Ok(v) => Lit::Int(v, suffix),
                Err(e) => {
                    cx.error_spanned_by(i, e);
                    Lit::Int(0, None)
                }
            }
        }
        syn::Lit::Bool(b) => Lit::Bool(b.value),
        other => {
            cx.error_spanned_by(
                other,
                "only float, integer and bool literals exist in shader code",
            );
            Lit::Bool(false)
        }
    }
}

/// The error for `Mat3::name(..)` / `Mat4::name(..)` other than `from_cols`, the one
/// matrix constructor every form has.
fn unsupported_matrix_constructor(func: &syn::Expr) -> Option<String> {
    let syn::Expr::Path(p) = func else {
        return None;
    };
    let segs: Vec<String> = p
        .path
        .segments
        .iter()
        .map(|s| s.ident.to_string())
        .collect();
    let [.., ty, name] = segs.as_slice() else {
        return None;
    };
    let columns = match ty.as_str() {
        "Mat3" => "x_axis, y_axis, z_axis",
        "Mat4" => "x_axis, y_axis, z_axis, w_axis",
        _ => return None,
    };
    (name != "from_cols").then(|| {
        format!(
            "`{ty}::{name}` is not supported: build the matrix from its columns with \
             `{ty}::from_cols({columns})`"
        )
    })
}

fn vector_width(seg: &str) -> Option<u8> {
    match seg {
        "Vec2" => Some(2),
        "Vec3" => Some(3),
        "Vec4" => Some(4),
        _ => None,
    }
}

pub fn parse_expr(cx: &Scope, e: &syn::Expr, fn_name: &Ident) -> Expr {
    let span = e.span();
    match e {
        syn::Expr::Lit(l) => Expr::Lit(parse_lit(cx, &l.lit), span),
        syn::Expr::Path(p) => {
            if let Some(q) = &p.qself {
                cx.error_spanned_by(&q.ty, "qualified paths are not supported");
            }
            if p.path
                .get_ident()
                .is_some_and(|i| cx.is_specialized(&i.to_string()))
            {
                cx.error_spanned_by(
                    p,
                    "a `#[specialize]` parameter is a choice made when the shader is built, not a \
                     shader value: use it only in `if` conditions (`if fx.halftone { .. } else { .. }`)",
                );
            }
            Expr::Path(p.path.clone())
        }
        syn::Expr::Paren(p) => Expr::Paren(Box::new(parse_expr(cx, &p.expr, fn_name))),
        syn::Expr::Group(g) => parse_expr(cx, &g.expr, fn_name),
        syn::Expr::Binary(b) => {
            use syn::BinOp as B;
            let op = match b.op {
                B::Add(_) => BinOp::Add,
                B::Sub(_) => BinOp::Sub,
                B::Mul(_) => BinOp::Mul,
                B::Div(_) => BinOp::Div,
                B::Rem(_) => BinOp::Rem,
                B::Lt(_) => BinOp::Lt,
                B::Le(_) => BinOp::Le,
                B::Gt(_) => BinOp::Gt,
                B::Ge(_) => BinOp::Ge,
                B::Eq(_) => BinOp::Eq,
                B::Ne(_) => BinOp::Ne,
                B::And(_) => BinOp::And,
                B::Or(_) => BinOp::Or,
                B::BitAnd(_) => BinOp::BitAnd,
                B::BitOr(_) => BinOp::BitOr,
                B::BitXor(_) => BinOp::BitXor,
                B::Shl(_) => BinOp::Shl,
                B::Shr(_) => BinOp::Shr,
                ref op => {
                    cx.error_spanned_by(op, "compound assignment is a statement; end it with `;`");
                    BinOp::Add
                }
            };
            Expr::Binary(
                op,
                Box::new(parse_expr(cx, &b.left, fn_name)),
                Box::new(parse_expr(cx, &b.right, fn_name)),
                b.op.span(),
            )
        }
        syn::Expr::Unary(u) => {
            let op = match u.op {
                syn::UnOp::Neg(_) => UnOp::Neg,
                syn::UnOp::Not(_) => UnOp::Not,
                syn::UnOp::Deref(t) => {
                    cx.error_at(
                        t.span,
                        "dereferencing is not supported: shader values are passed by value",
                    );
                    UnOp::Neg
                }
                _ => UnOp::Neg,
            };
            Expr::Unary(op, Box::new(parse_expr(cx, &u.expr, fn_name)), span)
        }
        syn::Expr::Cast(c) => {
            let target = match &*c.ty {
                Type::Path(p) => p.path.get_ident().cloned(),
                _ => None,
            };
            match target {
                Some(t) if matches!(t.to_string().as_str(), "f32" | "i32" | "u32") => Expr::Cast(
                    Box::new(parse_expr(cx, &c.expr, fn_name)),
                    t,
                    c.as_token.span,
                ),
                _ => {
                    cx.error_spanned_by(&c.ty, "`as` converts between f32, i32 and u32 only");
                    parse_expr(cx, &c.expr, fn_name)
                }
            }
        }
        syn::Expr::Field(f) => match &f.member {
            syn::Member::Named(n) => {
                Expr::Field(Box::new(parse_expr(cx, &f.base, fn_name)), n.clone())
            }
            syn::Member::Unnamed(i) => {
                cx.error_spanned_by(i, "tuple fields are not supported in shader functions");
                parse_expr(cx, &f.base, fn_name)
            }
        },
        syn::Expr::MethodCall(m) => {
            let name = m.method.to_string();
            if m.turbofish.is_some() {
                cx.error_spanned_by(&m.turbofish, "generic method calls are not supported");
            }
            if is_swizzle(&name) && m.args.is_empty() {
                Expr::Swizzle(
                    Box::new(parse_expr(cx, &m.receiver, fn_name)),
                    m.method.clone(),
                )
            } else if (name == "extend" && m.args.len() == 1)
                || (name == "truncate" && m.args.is_empty())
            {
                // glam's resizing methods: the function keeps them, the other forms call
                // `dsl::extend_vector` / `dsl::truncate_vector`.
                let mut args = vec![parse_expr(cx, &m.receiver, fn_name)];
                args.extend(m.args.iter().map(|a| parse_expr(cx, a, fn_name)));
                let f = syn::Ident::new(&format!("{name}_vector"), m.method.span());
                Expr::Call(
                    syn::parse_quote!(::toon_core::dsl::#f),
                    args,
                    m.method.span(),
                )
            } else {
                let advice = method_advice(&name).unwrap_or(
                    "shader code calls intrinsics and other #[shader] functions as free functions; \
                     the only methods are swizzles such as `.xy()` or `.zyx()`",
                );
                cx.error_spanned_by(
                    &m.method,
                    format!("method `.{name}()` is not supported: {advice}"),
                );
                parse_expr(cx, &m.receiver, fn_name)
            }
        }
        syn::Expr::Call(c) => {
            if let Some(unsupported) = unsupported_matrix_constructor(&c.func) {
                // One error for the call: its arguments are written for glam's form.
                cx.error_spanned_by(&c.func, unsupported);
                return Expr::Lit(Lit::Bool(false), span);
            }
            let args: Vec<Expr> = c.args.iter().map(|a| parse_expr(cx, a, fn_name)).collect();
            let syn::Expr::Path(p) = &*c.func else {
                cx.error_spanned_by(
                    &c.func,
                    "only named functions can be called (no closures or function values)",
                );
                return Expr::Lit(Lit::Bool(false), span);
            };
            let path = p.path.clone();
            let segs: Vec<String> = path.segments.iter().map(|s| s.ident.to_string()).collect();
            for seg in &path.segments {
                if !seg.arguments.is_none() {
                    cx.error_spanned_by(
                        &seg.arguments,
                        "generic calls are not supported in shader functions",
                    );
                }
            }
            if segs.len() >= 2 {
                let ty = &segs[segs.len() - 2];
                let func = &segs[segs.len() - 1];
                if let Some(width) = vector_width(ty) {
                    return match func.as_str() {
                        "new" => Expr::Ctor(width, false, args, span),
                        "splat" => Expr::Ctor(width, true, args, span),
                        _ => {
                            cx.error_spanned_by(&c.func, format!("`{ty}::{func}` is not supported: construct vectors with `{ty}::new`, `{ty}::splat` or `vec{width}(..)`"));
                            Expr::Lit(Lit::Bool(false), span)
                        }
                    };
                }
            }
            if segs.len() >= 2 {
                let ty = &segs[segs.len() - 2];
                let func = &segs[segs.len() - 1];
                if matches!(ty.as_str(), "Mat3" | "Mat4") && func == "from_cols" {
                    let constructor =
                        syn::Ident::new(&format!("{}_from_cols", ty.to_lowercase()), c.func.span());
                    return Expr::Call(
                        syn::parse_quote!(::toon_core::dsl::#constructor),
                        args,
                        span,
                    );
                }
            }
            if segs.len() == 1 && *fn_name == segs[0] {
                cx.error_spanned_by(&c.func, "recursion is not supported on GPUs: rewrite it as a `for` loop with a constant bound");
            }
            if segs.last().map(String::as_str) == Some("rem_euclid") {
                cx.error_spanned_by(&c.func, method_advice("rem_euclid").unwrap_or_default());
            }
            Expr::Call(path, args, span)
        }
        syn::Expr::Struct(s) => {
            if let Some(rest) = &s.rest {
                cx.error_spanned_by(
                    rest,
                    "`..base` in struct literals is not supported; name every field",
                );
            }
            let fields = s
                .fields
                .iter()
                .filter_map(|f| match &f.member {
                    syn::Member::Named(n) => Some((n.clone(), parse_expr(cx, &f.expr, fn_name))),
                    syn::Member::Unnamed(i) => {
                        cx.error_spanned_by(i, "tuple structs are not supported");
                        None
                    }
                })
                .collect();
            Expr::Struct(s.path.clone(), fields, span)
        }
        syn::Expr::If(i) => Expr::If(Box::new(parse_if(cx, i, fn_name))),
        syn::Expr::Block(b) => {
            if let Some(l) = &b.label {
                cx.error_spanned_by(l, "block labels are not supported");
            }
            Expr::Block(parse_block(cx, &b.block, fn_name))
        }
        syn::Expr::Closure(c) => {
            cx.error_spanned_by(c.or1_token, "closures are not supported in shader functions; write a separate #[shader] function");
            Expr::Lit(Lit::Bool(false), span)
        }
        syn::Expr::Reference(r) => {
            cx.error_spanned_by(r.and_token, "references are not supported here: texture handles are already references (`&Texture2d` parameters); pass them on as they are");
            parse_expr(cx, &r.expr, fn_name)
        }
        syn::Expr::While(w) => {
            cx.error_spanned_by(w.while_token, "`while` loops are not supported (a GPU loop needs a bound); write `for i in 0..N` with a constant N");
            Expr::Lit(Lit::Bool(false), span)
        }
        syn::Expr::Loop(l) => {
            cx.error_spanned_by(l.loop_token, "`loop` is not supported (a GPU loop needs a bound); write `for i in 0..N` with a constant N");
            Expr::Lit(Lit::Bool(false), span)
        }
        syn::Expr::Break(b) => {
            cx.error_spanned_by(b.break_token, "`break` is not supported; loops run their constant count (use an `if` inside the body)");
            Expr::Lit(Lit::Bool(false), span)
        }
        syn::Expr::Continue(c) => {
            cx.error_spanned_by(
                c.continue_token,
                "`continue` is not supported; wrap the rest of the body in an `if`",
            );
            Expr::Lit(Lit::Bool(false), span)
        }
        syn::Expr::Match(m) => parse_match(cx, m, fn_name, true),
        syn::Expr::Index(i)
            if !matches!(&*i.expr, syn::Expr::Path(p)
                if p.path.segments.last().is_some_and(|s| is_const_name(&s.ident))) =>
        {
            cx.error_at(
                i.bracket_token.span.join(),
                "indexing works on `const` tables (`TABLE[i]`); read a vector with fields (`.x`) or swizzles (`.xy()`)",
            );
            Expr::Lit(Lit::Bool(false), span)
        }
        syn::Expr::Index(i) => {
            let index_span = i.bracket_token.span.join();
            let index = match parse_expr(cx, table_index(&i.index), fn_name) {
                // A literal index is a `u32`, so the element's type is known at once.
                Expr::Lit(Lit::Int(v, None), s) => Expr::Lit(Lit::Int(v, Some("u32".into())), s),
                other => other,
            };
            Expr::Index(
                Box::new(parse_expr(cx, &i.expr, fn_name)),
                Box::new(index),
                index_span,
            )
        }
        syn::Expr::Tuple(t) => {
            cx.error_spanned_by(
                t,
                "tuples are not supported; use a vector or a struct declared to the DSL",
            );
            Expr::Lit(Lit::Bool(false), span)
        }
        syn::Expr::Array(a) => {
            cx.error_spanned_by(a, "arrays are not supported in shader functions");
            Expr::Lit(Lit::Bool(false), span)
        }
        syn::Expr::Macro(m) => {
            cx.error_spanned_by(&m.mac, "macros are not supported in shader functions (their expansion cannot be lowered); write the code out");
            Expr::Lit(Lit::Bool(false), span)
        }
        syn::Expr::Range(r) => {
            cx.error_spanned_by(r, "ranges only appear in `for i in 0..N`");
            Expr::Lit(Lit::Bool(false), span)
        }
        syn::Expr::Assign(_) | syn::Expr::Return(_) | syn::Expr::ForLoop(_) => {
            cx.error_spanned_by(e, "this is a statement; it cannot be used as a value");
            Expr::Lit(Lit::Bool(false), span)
        }
        other => {
            cx.error_spanned_by(
                other,
                "this construct is not part of the shader DSL (see docs/dsl.md for what is)",
            );
            Expr::Lit(Lit::Bool(false), span)
        }
    }
}
