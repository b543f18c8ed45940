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
/// WebGPU's `maxBindGroups` (its default limit, which every target meets).
pub const MAX_BIND_GROUPS: u32 = 4;
/// WebGPU's `maxBindingsPerBindGroup`.
pub const MAX_BINDINGS: u32 = 1000;
/// WebGPU's `maxVertexAttributes` and `maxInterStageShaderVariables` (16 each): the
/// locations a vertex input or a varying may take.
pub const MAX_LOCATIONS: u32 = 16;

pub fn io_binding(cx: &Ctxt, attr: &syn::Attribute) -> Option<IoBinding> {
    if attr.path().is_ident("location") {
        match attr
            .parse_args::<syn::LitInt>()
            .and_then(|l| l.base10_parse().map(|n: u32| (n, l.span())))
        {
            Ok((n, span)) if n >= MAX_LOCATIONS => {
                cx.error_at(
                    span,
                    format!(
                        "`#[location({n})]`: WebGPU gives vertex inputs and varyings {MAX_LOCATIONS} locations, 0 to {}; use one of those",
                        MAX_LOCATIONS - 1
                    ),
                );
                None
            }
            Ok((n, _)) => Some(IoBinding::Location(n)),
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

/// The semantics the derives and entry points accept (`#[semantic(NAME)]`): each name,
/// the variant of `toon_core::ir::declare::Semantic` it stands for, whether it names a
/// vertex input, and the DSL types a value of that meaning may have. The same list as
/// `Semantic::ALL` and `Semantic::wgsl_types` (a test in toon-core's `tests/semantics.rs`
/// declares every name here and compares).
pub const SEMANTICS: &[(&str, &str, bool, &[&str])] = &[
    ("POSITION", "Position", true, &["Vec3", "Vec4"]),
    ("NORMAL", "Normal", true, &["Vec3"]),
    ("TANGENT", "Tangent", true, &["Vec4", "Vec3"]),
    ("TEXCOORD_0", "Texcoord0", true, &["Vec2"]),
    ("TEXCOORD_1", "Texcoord1", true, &["Vec2"]),
    ("COLOR_0", "Color0", true, &["Vec3", "Vec4"]),
    ("JOINTS_0", "Joints0", true, &["Vec4"]),
    ("WEIGHTS_0", "Weights0", true, &["Vec4"]),
    ("MODEL", "Model", false, &["Mat4"]),
    ("VIEW", "View", false, &["Mat4"]),
    ("PROJECTION", "Projection", false, &["Mat4"]),
    ("MODELVIEW", "ModelView", false, &["Mat4"]),
    (
        "MODELVIEWPROJECTION",
        "ModelViewProjection",
        false,
        &["Mat4"],
    ),
    ("VIEWPROJECTION", "ViewProjection", false, &["Mat4"]),
    ("MODELINVERSE", "ModelInverse", false, &["Mat4"]),
    ("VIEWINVERSE", "ViewInverse", false, &["Mat4"]),
    ("PROJECTIONINVERSE", "ProjectionInverse", false, &["Mat4"]),
    ("MODELVIEWINVERSE", "ModelViewInverse", false, &["Mat4"]),
    (
        "MODELVIEWPROJECTIONINVERSE",
        "ModelViewProjectionInverse",
        false,
        &["Mat4"],
    ),
    (
        "MODELINVERSETRANSPOSE",
        "ModelInverseTranspose",
        false,
        &["Mat3"],
    ),
    (
        "MODELVIEWINVERSETRANSPOSE",
        "ModelViewInverseTranspose",
        false,
        &["Mat3"],
    ),
    ("VIEWPORT", "Viewport", false, &["Vec4"]),
    ("VIEWPORT_SIZE", "ViewportSize", false, &["Vec2"]),
    ("CAMERA_POSITION", "CameraPosition", false, &["Vec3"]),
    ("LIGHT_DIRECTION", "LightDirection", false, &["Vec3"]),
    ("LIGHT_COLOR", "LightColor", false, &["Vec3"]),
    ("AMBIENT_COLOR", "AmbientColor", false, &["Vec3"]),
    ("TIME", "Time", false, &["f32"]),
];

/// Where a semantic is written, which decides the names it may take.
#[derive(Clone, Copy, PartialEq, Eq)]
pub enum SemanticPlace {
    /// A vertex input: a `ShaderIo` field or a location-bound entry parameter.
    Vertex,
    /// A uniform block member.
    Uniform,
}

/// `#[semantic(NAME)]` on a field or parameter of type `ty`: the tokens of its
/// `Semantic`, or `None` after recording an error at the offending token (an unknown
/// name, one for the other place, or a type the semantic cannot have).
pub fn semantic(
    cx: &Ctxt,
    attr: &syn::Attribute,
    ty: &syn::Type,
    place: SemanticPlace,
) -> Option<TokenStream> {
    let ident = match attr.parse_args::<syn::Ident>() {
        Ok(ident) => ident,
        Err(e) => {
            cx.error_at(
                e.span(),
                "expected `#[semantic(NAME)]`, e.g. `#[semantic(POSITION)]` or `#[semantic(_SMOOTH_NORMAL)]`",
            );
            return None;
        }
    };
    let name = ident.to_string();
    let s = quote!(::toon_core::ir::declare::Semantic);
    let names = |vertex: bool| {
        SEMANTICS
            .iter()
            .filter(|e| e.2 == vertex)
            .map(|e| e.0)
            .collect::<Vec<_>>()
            .join(", ")
    };
    let Some(&(_, variant, vertex, types)) = SEMANTICS.iter().find(|e| e.0 == name) else {
        let custom = name.len() > 1
            && name.starts_with('_')
            && name[1..]
                .bytes()
                .all(|b| b.is_ascii_uppercase() || b.is_ascii_digit() || b == b'_');
        return match (custom, place) {
            (true, SemanticPlace::Vertex) => Some(quote!(#s::Custom(#name))),
            (true, SemanticPlace::Uniform) => {
                cx.error_spanned_by(
                    &ident,
                    format!(
                        "`{name}` is a custom vertex attribute semantic; uniform members take one \
                         of: {}, or none for a material parameter",
                        names(false)
                    ),
                );
                None
            }
            (false, _) => {
                cx.error_spanned_by(
                    &ident,
                    format!(
                        "unknown semantic `{name}`; vertex inputs take {} or a custom `_NAME` \
                         (upper case); uniform members take {} (docs/interface.md, \"Semantics\")",
                        names(true),
                        names(false)
                    ),
                );
                None
            }
        };
    };
    match (vertex, place) {
        (true, SemanticPlace::Uniform) => {
            cx.error_spanned_by(
                &ident,
                format!(
                    "`{name}` is a vertex attribute semantic; put it on a vertex input, or give \
                     this uniform member one of: {}",
                    names(false)
                ),
            );
            return None;
        }
        (false, SemanticPlace::Vertex) => {
            cx.error_spanned_by(
                &ident,
                format!(
                    "`{name}` is a uniform semantic; put it on a `#[derive(Uniform)]` member, or \
                     give this vertex input one of: {}",
                    names(true)
                ),
            );
            return None;
        }
        _ => {}
    }
    // The type as written: a path whose last segment is the DSL type's name. Anything
    // else (an alias) is checked by rustc against the same list, through the
    // `SemanticType` trait the expansion names.
    let written = match ty {
        syn::Type::Path(p) if p.qself.is_none() => {
            p.path.segments.last().map(|s| s.ident.to_string())
        }
        _ => None,
    };
    if let Some(written) = written {
        let known_dsl_type = matches!(
            written.as_str(),
            "f32" | "i32" | "u32" | "bool" | "Vec2" | "Vec3" | "Vec4" | "Mat3" | "Mat4"
        );
        if known_dsl_type && !types.contains(&written.as_str()) {
            cx.error_spanned_by(
                ty,
                format!(
                    "`{name}` is a {}, but this is a `{written}`",
                    types
                        .iter()
                        .map(|t| format!("`{t}`"))
                        .collect::<Vec<_>>()
                        .join(" or ")
                ),
            );
            return None;
        }
    }
    let variant = syn::Ident::new(variant, ident.span());
    Some(quote!(#s::#variant))
}

/// `#[color]` (linear) or `#[color(srgb)]` / `#[color(linear)]` on a uniform member:
/// the tokens of its `ColorSpace`, or `None` after recording an error.
pub fn color(cx: &Ctxt, attr: &syn::Attribute, ty: &syn::Type) -> Option<TokenStream> {
    let space = match &attr.meta {
        syn::Meta::Path(_) => "linear".to_owned(),
        _ => match attr.parse_args::<syn::Ident>() {
            Ok(ident) => ident.to_string(),
            Err(e) => {
                cx.error_at(
                    e.span(),
                    "expected `#[color]`, `#[color(linear)]` or `#[color(srgb)]`",
                );
                return None;
            }
        },
    };
    let written = match ty {
        syn::Type::Path(p) => p.path.segments.last().map(|s| s.ident.to_string()),
        _ => None,
    };
    if matches!(
        written.as_deref(),
        Some("f32" | "i32" | "u32" | "bool" | "Vec2" | "Mat3" | "Mat4")
    ) {
        cx.error_spanned_by(
            ty,
            "`#[color]` goes on a `Vec3` (RGB) or `Vec4` (RGBA) member",
        );
        return None;
    }
    let c = quote!(::toon_core::ir::declare::ColorSpace);
    match space.as_str() {
        "linear" => Some(quote!(#c::Linear)),
        "srgb" => Some(quote!(#c::Srgb)),
        other => {
            cx.error_spanned_by(
                attr,
                format!("unknown colour space `{other}`: use `#[color]` (linear), `#[color(linear)]` or `#[color(srgb)]`"),
            );
            None
        }
    }
}
