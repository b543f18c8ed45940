//! What a program's Rust source declares besides its IR: what each vertex input and
//! uniform member means (its [`Semantic`]), each uniform member's range, colour space and
//! default, each texture's colour space and each sampler's state. The `#[shader]` macro
//! and the derives write these declarations next to the parameter or field they
//! describe; [`ModuleBuilder`](super::ModuleBuilder) collects them while it builds a
//! module ([`Declarations`]), and the manifest and the renderers read them from there,
//! so nothing a program declares has to be written again by hand.
//!
//! The types are plain data: this layer knows nothing of the DSL or of any program.

use std::collections::BTreeMap;
use std::fmt;
use std::marker::PhantomData;

use super::types::{MemberRange, UniformBlock};

/// How the 8-bit texels of a texture encode color: which GPU format it is uploaded as.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum ColorSpace {
    /// sRGB-encoded color channels (`Rgba8UnormSrgb`): decoded to linear on read;
    /// alpha is always linear.
    #[default]
    Srgb,
    /// Linear channels (`Rgba8Unorm`, or float data): read as stored.
    Linear,
}

/// How a sampler reads between texels.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Filter {
    /// The texel that contains the coordinate.
    #[default]
    Nearest,
    /// Bilinear blend of the four nearest texel centres.
    Linear,
}

/// What a sampler reads outside [0, 1].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum AddressMode {
    /// The texture tiles.
    Repeat,
    /// The edge texels extend outward.
    #[default]
    ClampToEdge,
}

/// Filtering and addressing for a texture read. The filter applies to magnification and
/// minification alike; textures have one level, so the level a GPU would select never
/// changes the result.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Sampler {
    /// The filter for both magnification and minification.
    pub filter: Filter,
    /// Addressing of the horizontal coordinate.
    pub address_u: AddressMode,
    /// Addressing of the vertical coordinate.
    pub address_v: AddressMode,
}

impl Sampler {
    /// A sampler with one addressing mode for both coordinates.
    pub const fn new(filter: Filter, address: AddressMode) -> Self {
        Self {
            filter,
            address_u: address,
            address_v: address,
        }
    }

    /// Nearest texel, edges extended.
    pub const fn nearest_clamp() -> Self {
        Self::new(Filter::Nearest, AddressMode::ClampToEdge)
    }

    /// Nearest texel, tiled.
    pub const fn nearest_repeat() -> Self {
        Self::new(Filter::Nearest, AddressMode::Repeat)
    }

    /// Bilinear, edges extended.
    pub const fn linear_clamp() -> Self {
        Self::new(Filter::Linear, AddressMode::ClampToEdge)
    }

    /// Bilinear, tiled.
    pub const fn linear_repeat() -> Self {
        Self::new(Filter::Linear, AddressMode::Repeat)
    }
}

/// The part of a resource binding's set-up that its WGSL type does not carry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BindingSetup {
    /// A sampled texture: how its texels are stored. sRGB maps must be uploaded in an
    /// sRGB format (`Rgba8UnormSrgb`, `GL_SRGB8_ALPHA8`) so that sampling decodes them
    /// to linear before filtering, as the shading math expects.
    Texture {
        /// The texels' encoding.
        color_space: ColorSpace,
    },
    /// A sampler: its filter (for magnification and minification; the maps have one
    /// level) and addressing.
    Sampler(Sampler),
}

/// What a vertex input or a uniform member means, so that a host binds it without
/// reading the shader: glTF's attribute semantics and `KHR_techniques_webgl`'s uniform
/// semantics, and what a lit material needs besides. The list is closed; its names,
/// types and spaces are documented in `docs/interface.md` ("Semantics"). A uniform member
/// without a semantic is a material parameter.
///
/// Every space is right-handed with `y` up, as glTF's. Clip space is WebGPU's (depth
/// 0..1); a GL host's projection differs only in depth, which the GLSL files remap.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Semantic {
    /// Vertex position, object space (`Vec3`, or `Vec4` with `w = 1`).
    Position,
    /// Vertex normal, object space (`Vec3`).
    Normal,
    /// Vertex tangent, object space, `w` the bitangent's sign (`Vec4`, or `Vec3`).
    Tangent,
    /// The first texture coordinates (`Vec2`), `v` down as glTF's.
    Texcoord0,
    /// The second texture coordinates (`Vec2`).
    Texcoord1,
    /// Vertex colour, linear (`Vec3` or `Vec4`).
    Color0,
    /// Skinning joint indices (`Vec4` of whole numbers).
    Joints0,
    /// Skinning weights (`Vec4`).
    Weights0,
    /// An application-specific vertex attribute: glTF's `_NAME` (underscore first,
    /// upper case), of any vertex type; the host feeds the mesh attribute of that name.
    Custom(&'static str),
    /// Object to world (`Mat4`).
    Model,
    /// World to view (`Mat4`).
    View,
    /// View to clip (`Mat4`).
    Projection,
    /// Object to view (`Mat4`).
    ModelView,
    /// Object to clip (`Mat4`).
    ModelViewProjection,
    /// World to clip (`Mat4`).
    ViewProjection,
    /// World to object (`Mat4`).
    ModelInverse,
    /// View to world (`Mat4`).
    ViewInverse,
    /// Clip to view (`Mat4`).
    ProjectionInverse,
    /// View to object (`Mat4`).
    ModelViewInverse,
    /// Clip to object (`Mat4`).
    ModelViewProjectionInverse,
    /// Object-space normals to world space: the inverse transpose of the model
    /// matrix's upper 3x3 (`Mat3`).
    ModelInverseTranspose,
    /// Object-space normals to view space (`Mat3`).
    ModelViewInverseTranspose,
    /// The viewport as glTF gives it: `x`, `y`, width, height in pixels (`Vec4`).
    Viewport,
    /// The render target's width and height in pixels (`Vec2`).
    ViewportSize,
    /// The camera's position, world space (`Vec3`).
    CameraPosition,
    /// The unit direction *towards* the main directional light, world space (`Vec3`).
    LightDirection,
    /// The main directional light's colour times its intensity, linear (`Vec3`).
    LightColor,
    /// The ambient light's colour times its intensity, linear (`Vec3`).
    AmbientColor,
    /// Seconds since the start of the animation (`f32`).
    Time,
}

/// Whether a semantic names a vertex input or a uniform member.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SemanticKind {
    /// A per-vertex attribute.
    Vertex,
    /// A uniform member the host fills from its object, camera, light or clock.
    Uniform,
}

impl Semantic {
    /// Every semantic but [`Semantic::Custom`], in the order `docs/interface.md` lists
    /// them.
    pub const ALL: [Semantic; 28] = [
        Semantic::Position,
        Semantic::Normal,
        Semantic::Tangent,
        Semantic::Texcoord0,
        Semantic::Texcoord1,
        Semantic::Color0,
        Semantic::Joints0,
        Semantic::Weights0,
        Semantic::Model,
        Semantic::View,
        Semantic::Projection,
        Semantic::ModelView,
        Semantic::ModelViewProjection,
        Semantic::ViewProjection,
        Semantic::ModelInverse,
        Semantic::ViewInverse,
        Semantic::ProjectionInverse,
        Semantic::ModelViewInverse,
        Semantic::ModelViewProjectionInverse,
        Semantic::ModelInverseTranspose,
        Semantic::ModelViewInverseTranspose,
        Semantic::Viewport,
        Semantic::ViewportSize,
        Semantic::CameraPosition,
        Semantic::LightDirection,
        Semantic::LightColor,
        Semantic::AmbientColor,
        Semantic::Time,
    ];

    /// The name written in `#[semantic(NAME)]` and in `interface.json`.
    pub const fn name(self) -> &'static str {
        match self {
            Semantic::Position => "POSITION",
            Semantic::Normal => "NORMAL",
            Semantic::Tangent => "TANGENT",
            Semantic::Texcoord0 => "TEXCOORD_0",
            Semantic::Texcoord1 => "TEXCOORD_1",
            Semantic::Color0 => "COLOR_0",
            Semantic::Joints0 => "JOINTS_0",
            Semantic::Weights0 => "WEIGHTS_0",
            Semantic::Custom(name) => name,
            Semantic::Model => "MODEL",
            Semantic::View => "VIEW",
            Semantic::Projection => "PROJECTION",
            Semantic::ModelView => "MODELVIEW",
            Semantic::ModelViewProjection => "MODELVIEWPROJECTION",
            Semantic::ViewProjection => "VIEWPROJECTION",
            Semantic::ModelInverse => "MODELINVERSE",
            Semantic::ViewInverse => "VIEWINVERSE",
            Semantic::ProjectionInverse => "PROJECTIONINVERSE",
            Semantic::ModelViewInverse => "MODELVIEWINVERSE",
            Semantic::ModelViewProjectionInverse => "MODELVIEWPROJECTIONINVERSE",
            Semantic::ModelInverseTranspose => "MODELINVERSETRANSPOSE",
            Semantic::ModelViewInverseTranspose => "MODELVIEWINVERSETRANSPOSE",
            Semantic::Viewport => "VIEWPORT",
            Semantic::ViewportSize => "VIEWPORT_SIZE",
            Semantic::CameraPosition => "CAMERA_POSITION",
            Semantic::LightDirection => "LIGHT_DIRECTION",
            Semantic::LightColor => "LIGHT_COLOR",
            Semantic::AmbientColor => "AMBIENT_COLOR",
            Semantic::Time => "TIME",
        }
    }

    /// The semantic of that name; a custom one for `_NAME` (an underscore, then upper
    /// case letters, digits and underscores). `None` for any other name.
    pub fn named(name: &str) -> Option<Semantic> {
        if let Some(known) = Semantic::ALL.into_iter().find(|s| s.name() == name) {
            return Some(known);
        }
        is_custom_name(name).then(|| Semantic::Custom(leak(name)))
    }

    /// Whether it names a vertex input or a uniform member.
    pub const fn kind(self) -> SemanticKind {
        match self {
            Semantic::Position
            | Semantic::Normal
            | Semantic::Tangent
            | Semantic::Texcoord0
            | Semantic::Texcoord1
            | Semantic::Color0
            | Semantic::Joints0
            | Semantic::Weights0
            | Semantic::Custom(_) => SemanticKind::Vertex,
            _ => SemanticKind::Uniform,
        }
    }

    /// The WGSL types a value of this meaning may have; empty for a custom attribute,
    /// which may have any vertex type. The derives check the same list at compile time.
    pub const fn wgsl_types(self) -> &'static [&'static str] {
        const MAT4: &[&str] = &["mat4x4<f32>"];
        const MAT3: &[&str] = &["mat3x3<f32>"];
        const VEC2: &[&str] = &["vec2<f32>"];
        const VEC3: &[&str] = &["vec3<f32>"];
        const VEC4: &[&str] = &["vec4<f32>"];
        const VEC34: &[&str] = &["vec3<f32>", "vec4<f32>"];
        match self {
            Semantic::Position | Semantic::Color0 => VEC34,
            Semantic::Tangent => &["vec4<f32>", "vec3<f32>"],
            Semantic::Normal
            | Semantic::CameraPosition
            | Semantic::LightDirection
            | Semantic::LightColor
            | Semantic::AmbientColor => VEC3,
            Semantic::Texcoord0 | Semantic::Texcoord1 | Semantic::ViewportSize => VEC2,
            Semantic::Joints0 | Semantic::Weights0 | Semantic::Viewport => VEC4,
            Semantic::Custom(_) => &[],
            Semantic::ModelInverseTranspose | Semantic::ModelViewInverseTranspose => MAT3,
            Semantic::Time => &["f32"],
            _ => MAT4,
        }
    }
}

impl fmt::Display for Semantic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// glTF's rule for application-specific attribute names, upper case as its own.
fn is_custom_name(name: &str) -> bool {
    name.len() > 1
        && name.starts_with('_')
        && name[1..]
            .bytes()
            .all(|b| b.is_ascii_uppercase() || b.is_ascii_digit() || b == b'_')
}

/// A custom semantic's name for the life of the process: the macro writes them as
/// literals, so only names read back at run time (a manifest, a hand-built program) come
/// through here, once each.
fn leak(name: &str) -> &'static str {
    use std::sync::Mutex;
    static NAMES: Mutex<Vec<&'static str>> = Mutex::new(Vec::new());
    let mut names = NAMES.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(&known) = names.iter().find(|&&n| n == name) {
        return known;
    }
    let leaked: &'static str = Box::leak(name.to_owned().into_boxed_str());
    names.push(leaked);
    leaked
}

/// What a struct member declares besides its type: its meaning, and for a uniform
/// member its range and its colour space.
#[derive(Debug, Clone, PartialEq)]
pub struct MemberDecl {
    /// The member's name.
    pub name: String,
    /// `#[semantic(NAME)]`.
    pub semantic: Option<Semantic>,
    /// `#[range(..)]` (uniform members).
    pub range: Option<MemberRange>,
    /// `#[color]` / `#[color(srgb)]` (uniform members): the value is a colour in that
    /// space, which an editor shows as a colour.
    pub color: Option<ColorSpace>,
}

/// What a struct declared to the DSL declares of its members, and for a uniform block
/// whose type implements `Default`, the bytes of that default (what `to_bytes` writes).
#[derive(Debug, Clone, PartialEq)]
pub struct StructDecl {
    /// The members, in order.
    pub members: Vec<MemberDecl>,
    /// `T::default().to_bytes()` for a `#[derive(Uniform)]` type that implements
    /// `Default`, recorded where a uniform parameter of that type is bound.
    pub default_bytes: Option<Vec<u8>>,
}

/// Everything a module's Rust source declared besides its IR, collected by the
/// [`ModuleBuilder`](super::ModuleBuilder) that built it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Declarations {
    /// Each DSL struct type the module uses, by its name.
    pub structs: BTreeMap<String, StructDecl>,
    /// Each texture's colour space and each sampler's state, by `(group, binding)`, as
    /// `#[texture(.., color_space = ..)]` and `#[sampler(.., filter = .., address =
    /// ..)]` declare them.
    pub bindings: BTreeMap<(u32, u32), BindingSetup>,
    /// The semantics of entry point parameters bound to a location (`#[location(N)]
    /// #[semantic(NAME)] position: Vec3`), by (entry point, parameter).
    pub inputs: BTreeMap<(String, String), Semantic>,
}

impl Declarations {
    /// The member declaration of `member` of struct type `ty`, if the struct was
    /// declared to the DSL.
    pub fn member(&self, ty: &str, member: &str) -> Option<&MemberDecl> {
        self.structs
            .get(ty)?
            .members
            .iter()
            .find(|m| m.name == member)
    }

    /// Adds `other`'s declarations to these. A binding both declare differently keeps
    /// this one's, and is returned so the caller can report it.
    pub fn merge(&mut self, other: &Declarations) -> Vec<(u32, u32)> {
        let mut conflicts = Vec::new();
        for (name, decl) in &other.structs {
            let entry = self
                .structs
                .entry(name.clone())
                .or_insert_with(|| decl.clone());
            if entry.default_bytes.is_none() {
                entry.default_bytes.clone_from(&decl.default_bytes);
            }
        }
        for (&slot, setup) in &other.bindings {
            match self.bindings.get(&slot) {
                Some(known) if known != setup => conflicts.push(slot),
                Some(_) => {}
                None => {
                    self.bindings.insert(slot, *setup);
                }
            }
        }
        for (key, semantic) in &other.inputs {
            self.inputs.entry(key.clone()).or_insert(*semantic);
        }
        conflicts
    }
}

/// Finds, in code the `#[shader]` macro writes for a uniform parameter of type `T`,
/// `T::default().to_bytes()` when `T` is a uniform block that implements `Default`, and
/// `None` otherwise: `(&&DefaultsProbe::<T>::new()).default_bytes()` with both
/// [`DefaultBytes`] and [`NoDefaultBytes`] in scope picks the first where it applies
/// (method resolution tries `&&DefaultsProbe<T>` before `&DefaultsProbe<T>`).
#[doc(hidden)]
pub struct DefaultsProbe<T>(PhantomData<T>);

impl<T> DefaultsProbe<T> {
    /// The probe.
    #[allow(clippy::new_without_default)]
    pub const fn new() -> Self {
        DefaultsProbe(PhantomData)
    }
}

/// See [`DefaultsProbe`].
#[doc(hidden)]
pub trait DefaultBytes {
    /// The default's bytes.
    fn default_bytes(&self) -> Option<Vec<u8>>;
}

impl<T: UniformBlock + Default> DefaultBytes for &DefaultsProbe<T> {
    fn default_bytes(&self) -> Option<Vec<u8>> {
        Some(T::default().to_bytes())
    }
}

/// See [`DefaultsProbe`].
#[doc(hidden)]
pub trait NoDefaultBytes {
    /// `None`: the type has no default.
    fn default_bytes(&self) -> Option<Vec<u8>>;
}

impl<T> NoDefaultBytes for DefaultsProbe<T> {
    fn default_bytes(&self) -> Option<Vec<u8>> {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_semantic_reads_back_from_its_name_and_custom_names_follow_gltf() {
        for semantic in Semantic::ALL {
            assert_eq!(Semantic::named(semantic.name()), Some(semantic));
            assert!(!semantic.wgsl_types().is_empty(), "{semantic}");
        }
        assert_eq!(
            Semantic::named("_SMOOTH_NORMAL"),
            Some(Semantic::Custom("_SMOOTH_NORMAL"))
        );
        for bad in ["position", "_", "_lower", "SMOOTH", "MODEL "] {
            assert_eq!(Semantic::named(bad), None, "{bad:?}");
        }
        assert_eq!(Semantic::Time.kind(), SemanticKind::Uniform);
        assert_eq!(Semantic::Custom("_X").kind(), SemanticKind::Vertex);
    }

    #[test]
    fn merging_keeps_the_first_binding_and_reports_a_different_one() {
        let mut a = Declarations::default();
        a.bindings.insert(
            (0, 1),
            BindingSetup::Texture {
                color_space: ColorSpace::Srgb,
            },
        );
        let mut b = a.clone();
        assert!(a.merge(&b).is_empty());
        b.bindings.insert(
            (0, 1),
            BindingSetup::Texture {
                color_space: ColorSpace::Linear,
            },
        );
        assert_eq!(a.merge(&b), vec![(0, 1)]);
        assert_eq!(
            a.bindings[&(0, 1)],
            BindingSetup::Texture {
                color_space: ColorSpace::Srgb
            }
        );
    }
}
