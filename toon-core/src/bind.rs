//! Binding any program from its manifest: the values a host fills by semantic from its
//! own object, camera, light and clock ([`Frame`]), the bytes of a uniform block
//! written from them and from a material's parameters, by the member names and offsets
//! `interface.json` gives, and the vertex data of a mesh by each attribute's semantic
//! ([`vertex_bytes`]). What every renderer and engine host does, in one place, so none
//! of them names a program's types or members.
//!
//! ```
//! use toon_core::bind::{uniform_bytes, Frame, Parameters};
//! use toon_core::dsl::*;
//!
//! let passes = toon_core::program::default_program().unwrap();
//! let files = toon_core::export::emit(&passes, &[]).unwrap();
//! let manifest: toon_core::export::Interface =
//!     serde_json::from_slice(&files.last().unwrap().contents).unwrap();
//! let block = &manifest.passes["toon"].uniform_blocks[0];
//! let frame = Frame::looking_at(Vec3::new(0.0, 0.0, 5.0), Vec3::ZERO, 40.0, (64, 64));
//! let bytes = uniform_bytes(block, &frame, &Parameters::new()).unwrap();
//! assert_eq!(bytes.len() as u32, block.size);
//! ```

use std::collections::BTreeMap;

use glam::{Mat3, Mat4, Vec3};

use crate::export::interface::UniformBlock;
#[cfg(feature = "scene")]
use crate::export::interface::VertexAttribute;
use crate::ir::declare::Semantic;
use crate::ir::ShaderStruct;
#[cfg(feature = "scene")]
use crate::mesh::Mesh;

/// What a host knows of one object in one frame: everything a uniform semantic asks
/// for. Matrices are column-major, clip space WebGPU's (depth 0 to 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    /// Object to world.
    pub model: Mat4,
    /// World to view.
    pub view: Mat4,
    /// View to clip.
    pub projection: Mat4,
    /// The camera's position, world space.
    pub camera_position: Vec3,
    /// Towards the main directional light, world space (normalized when written).
    pub light_direction: Vec3,
    /// The light's colour times its intensity, linear.
    pub light_color: Vec3,
    /// The ambient light's colour times its intensity, linear.
    pub ambient_color: Vec3,
    /// The render target's width and height in pixels.
    pub viewport: (u32, u32),
    /// Seconds since the animation started.
    pub time: f32,
}

impl Frame {
    /// A camera at `eye` looking at `target` (`y` up) with a vertical field of view of
    /// `fov_y_degrees`, near 0.1 and far 100, a `viewport`-sized target, the object at
    /// the origin, a white light from the upper right front and no ambient light.
    pub fn looking_at(eye: Vec3, target: Vec3, fov_y_degrees: f32, viewport: (u32, u32)) -> Self {
        let aspect = viewport.0.max(1) as f32 / viewport.1.max(1) as f32;
        Frame {
            model: Mat4::IDENTITY,
            view: glam::camera::rh::view::look_at_mat4(eye, target, Vec3::Y),
            projection: glam::camera::rh::proj::directx::perspective(
                fov_y_degrees.to_radians(),
                aspect,
                0.1,
                100.0,
            ),
            camera_position: eye,
            light_direction: Vec3::new(0.5, 0.8, 0.6),
            light_color: Vec3::ONE,
            ambient_color: Vec3::ZERO,
            viewport,
            time: 0.0,
        }
    }

    /// The frame lit by a directional light from `towards` (world space, towards the
    /// light) of linear colour times intensity `color`, and by the ambient light
    /// `ambient`: for a host that takes the camera and the lights from two places (an
    /// engine's view and its light entities), without naming the fields one by one.
    pub fn with_lights(self, towards: Vec3, color: Vec3, ambient: Vec3) -> Self {
        Frame {
            light_direction: towards,
            light_color: color,
            ambient_color: ambient,
            ..self
        }
    }

    /// The value of `semantic` as its components in memory order (a matrix column by
    /// column), or `None` for a vertex semantic, which no frame holds.
    pub fn value(&self, semantic: Semantic) -> Option<Vec<f32>> {
        let m4 = |m: Mat4| Some(m.to_cols_array().to_vec());
        let m3 = |m: Mat3| Some(m.to_cols_array().to_vec());
        let v3 = |v: Vec3| Some(v.to_array().to_vec());
        let model_view = self.view * self.model;
        let (w, h) = (self.viewport.0 as f32, self.viewport.1 as f32);
        match semantic {
            Semantic::Model => m4(self.model),
            Semantic::View => m4(self.view),
            Semantic::Projection => m4(self.projection),
            Semantic::ModelView => m4(model_view),
            Semantic::ModelViewProjection => m4(self.projection * model_view),
            Semantic::ViewProjection => m4(self.projection * self.view),
            Semantic::ModelInverse => m4(self.model.inverse()),
            Semantic::ViewInverse => m4(self.view.inverse()),
            Semantic::ProjectionInverse => m4(self.projection.inverse()),
            Semantic::ModelViewInverse => m4(model_view.inverse()),
            Semantic::ModelViewProjectionInverse => m4((self.projection * model_view).inverse()),
            Semantic::ModelInverseTranspose => {
                m3(Mat3::from_mat4(self.model).inverse().transpose())
            }
            Semantic::ModelViewInverseTranspose => {
                m3(Mat3::from_mat4(model_view).inverse().transpose())
            }
            Semantic::Viewport => Some(vec![0.0, 0.0, w, h]),
            Semantic::ViewportSize => Some(vec![w, h]),
            Semantic::CameraPosition => v3(self.camera_position),
            Semantic::LightDirection => v3(self.light_direction.normalize_or_zero()),
            Semantic::LightColor => v3(self.light_color),
            Semantic::AmbientColor => v3(self.ambient_color),
            Semantic::Time => Some(vec![self.time]),
            _ => None,
        }
    }
}

/// A material's parameters by uniform member name, each as its components in memory
/// order (a colour `[r, g, b]`, a scalar `[x]`).
pub type Parameters = BTreeMap<String, Vec<f32>>;

/// The material parameters of `value` (every member without a semantic) by name, as
/// `to_bytes` uploads them (kept in their ranges): what a host that holds the program's
/// own parameter struct gives [`uniform_bytes`].
pub fn parameters_of<T: ShaderStruct + crate::ir::UniformBlock>(value: &T) -> Parameters {
    let bytes = value.to_bytes();
    let layouts: Vec<crate::ir::Layout> = T::MEMBERS.iter().map(|m| m.layout).collect();
    let mut parameters = Parameters::new();
    for (index, member) in T::MEMBERS.iter().enumerate() {
        let Some((offsets, float)) = component_offsets(member.wgsl) else {
            continue;
        };
        if member.semantic.is_some() {
            continue;
        }
        let base = crate::ir::member_offset(&layouts, index);
        let components = offsets
            .iter()
            .map(|at| {
                let at = (base + at) as usize;
                let word: [u8; 4] = bytes[at..at + 4].try_into().expect("inside the block");
                if float {
                    f32::from_le_bytes(word)
                } else {
                    i32::from_le_bytes(word) as f32
                }
            })
            .collect();
        parameters.insert(member.name.to_owned(), components);
    }
    parameters
}

/// Why a uniform block could not be written.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum BindError {
    /// A parameter with no value given and no default in the manifest.
    #[error(
        "`{block}.{member}` is a material parameter with no default: give it a value \
         ({components} components)"
    )]
    Missing {
        /// The block's type name.
        block: String,
        /// The member.
        member: String,
        /// How many components it takes.
        components: usize,
    },
    /// A value with the wrong number of components.
    #[error("`{block}.{member}` takes {expected} components, but {given} were given")]
    Shape {
        /// The block's type name.
        block: String,
        /// The member.
        member: String,
        /// Components it takes.
        expected: usize,
        /// Components given.
        given: usize,
    },
    /// A parameter that no uniform block of the program has.
    #[error("the program has no parameter `{member}`; its parameters are: {known}")]
    Unknown {
        /// The name given.
        member: String,
        /// The program's parameters, comma-separated.
        known: String,
    },
    /// A member whose type a host cannot write from floats (a nested struct, an array).
    #[error("`{block}.{member}` has type {ty}, which a host cannot fill from a list of numbers")]
    Type {
        /// The block's type name.
        block: String,
        /// The member.
        member: String,
        /// Its WGSL type.
        ty: String,
    },
}

/// The byte offsets of the components of a member of WGSL type `ty`, in memory order,
/// and whether they are floats (`f32`) rather than 32-bit integers; `None` for a type
/// with other parts. A matrix's columns lie 16 bytes apart for three or four rows, 8
/// for two.
pub fn component_offsets(ty: &str) -> Option<(Vec<u32>, bool)> {
    let scalar = |s: &str| match s {
        "f32" => Some(true),
        "i32" | "u32" | "bool" => Some(false),
        _ => None,
    };
    if let Some(float) = scalar(ty) {
        return Some((vec![0], float));
    }
    let (shape, inner) = ty.strip_suffix('>')?.split_once('<')?;
    let float = scalar(inner)?;
    let digit = |c: Option<char>| c.and_then(|c| c.to_digit(10));
    if let Some(n) = shape.strip_prefix("vec") {
        let n = digit(n.chars().next())?;
        return Some(((0..n).map(|i| 4 * i).collect(), float));
    }
    let mut dims = shape.strip_prefix("mat")?.chars();
    let (Some(columns), Some('x'), Some(rows)) =
        (digit(dims.next()), dims.next(), digit(dims.next()))
    else {
        return None;
    };
    let stride = if rows == 2 { 8 } else { 16 };
    let offsets = (0..columns).flat_map(|c| (0..rows).map(move |r| c * stride + 4 * r));
    Some((offsets.collect(), float))
}

/// Checks that every name of `parameters` is a material parameter (a member without a
/// semantic) of some uniform block of `passes` (a program's, from its manifest): the
/// error names the first that is not, with the program's parameters.
pub fn check_parameters<'a>(
    passes: impl IntoIterator<Item = &'a crate::export::interface::PassInterface>,
    parameters: &Parameters,
) -> Result<(), BindError> {
    let mut known: Vec<&str> = passes
        .into_iter()
        .flat_map(|p| &p.uniform_blocks)
        .flat_map(|b| &b.members)
        .filter(|m| m.semantic.is_none())
        .map(|m| m.name.as_str())
        .collect();
    known.sort_unstable();
    known.dedup();
    match parameters
        .keys()
        .find(|k| known.binary_search(&k.as_str()).is_err())
    {
        Some(unknown) => Err(BindError::Unknown {
            member: unknown.clone(),
            known: known.join(", "),
        }),
        None => Ok(()),
    }
}

/// The bytes of `block` for one draw: each member with a semantic from `frame`, each
/// material parameter from `parameters` by name or else the manifest's default, then
/// every member kept in its declared range ([`UniformBlock::keep_in_range`]), as the
/// program's own `to_bytes` would. Names that are no member of this block are left to
/// the program's other blocks ([`check_parameters`] refuses those no block has). The
/// error names a parameter that has no value, or one given with the wrong number of
/// components.
pub fn uniform_bytes(
    block: &UniformBlock,
    frame: &Frame,
    parameters: &Parameters,
) -> Result<Vec<u8>, BindError> {
    let mut bytes = vec![0u8; block.size as usize];
    for member in &block.members {
        let Some((offsets, float)) = component_offsets(&member.ty) else {
            return Err(BindError::Type {
                block: block.type_name.clone(),
                member: member.name.clone(),
                ty: member.ty.clone(),
            });
        };
        let semantic = member.semantic.as_deref().and_then(Semantic::named);
        let values: Vec<f32> = match semantic {
            Some(semantic) => frame.value(semantic).unwrap_or_default(),
            None => match (parameters.get(&member.name), &member.default) {
                (Some(given), _) => given.clone(),
                (None, Some(default)) => default
                    .iter()
                    .map(|n| n.as_f64().unwrap_or(0.0) as f32)
                    .collect(),
                (None, None) => {
                    return Err(BindError::Missing {
                        block: block.type_name.clone(),
                        member: member.name.clone(),
                        components: offsets.len(),
                    })
                }
            },
        };
        if values.len() != offsets.len() {
            return Err(BindError::Shape {
                block: block.type_name.clone(),
                member: member.name.clone(),
                expected: offsets.len(),
                given: values.len(),
            });
        }
        for (at, value) in offsets.iter().zip(values) {
            let at = (member.offset + at) as usize;
            let word = if float {
                value.to_le_bytes()
            } else {
                (value as i32).to_le_bytes()
            };
            if let Some(slot) = bytes.get_mut(at..at + 4) {
                slot.copy_from_slice(&word);
            }
        }
    }
    block.keep_in_range(&mut bytes);
    Ok(bytes)
}

#[cfg(feature = "scene")]
/// Component `c` of the attribute of `semantic` of vertex `v` of `mesh`, all four of
/// them, where toon's meshes have it (`POSITION` with `w = 1`, `NORMAL`, `TEXCOORD_0`,
/// `_SMOOTH_NORMAL`); `None` for another semantic or a vertex past the end.
pub fn mesh_attribute(mesh: &Mesh, semantic: Semantic, v: usize) -> Option<[f32; 4]> {
    if !mesh_feeds(semantic) {
        return None;
    }
    let vertex = mesh.vertices.get(v)?;
    let v3 = |a: glam::Vec3, w: f32| [a.x, a.y, a.z, w];
    match semantic {
        Semantic::Position => Some(v3(vertex.position, 1.0)),
        Semantic::Normal => Some(v3(vertex.normal, 0.0)),
        Semantic::Texcoord0 => Some([vertex.uv.x, vertex.uv.y, 0.0, 0.0]),
        Semantic::Custom("_SMOOTH_NORMAL") => Some(v3(vertex.smooth_normal, 0.0)),
        _ => None,
    }
}

/// Whether a mesh has an attribute of this meaning.
pub fn mesh_feeds(semantic: Semantic) -> bool {
    matches!(
        semantic,
        Semantic::Position
            | Semantic::Normal
            | Semantic::Texcoord0
            | Semantic::Custom("_SMOOTH_NORMAL")
    )
}

/// The semantics a mesh feeds ([`mesh_attribute`]), for messages.
pub const MESH_SEMANTICS: &str = "POSITION, NORMAL, TEXCOORD_0 and _SMOOTH_NORMAL";

#[cfg(feature = "scene")]
/// Why a mesh cannot feed a pass's vertex inputs.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum VertexError {
    /// An input without a semantic.
    #[error(
        "the vertex input `{0}` has no semantic, so no mesh attribute feeds it; declare one \
         with `#[semantic(..)]`"
    )]
    NoSemantic(String),
    /// A semantic the mesh has no attribute for.
    #[error("the mesh has no {semantic} attribute for `{input}` (meshes have {MESH_SEMANTICS})")]
    Missing {
        /// The input.
        input: String,
        /// Its semantic.
        semantic: String,
    },
    /// An input of a type other than `f32` vectors.
    #[error("the vertex input `{input}` is `{format}`; meshes feed float32 inputs only")]
    Format {
        /// The input.
        input: String,
        /// Its vertex format.
        format: String,
    },
}

#[cfg(feature = "scene")]
/// The vertex data of `mesh` for `attributes` (a pass's `vertex_attributes`),
/// interleaved in their order, each as its format's floats: the bytes and the stride,
/// with each attribute's byte offset.
pub fn vertex_bytes(
    mesh: &Mesh,
    attributes: &[VertexAttribute],
) -> Result<(Vec<u8>, u32, Vec<u32>), VertexError> {
    let mut layout = Vec::new();
    let mut stride = 0;
    for attribute in attributes {
        let semantic = attribute
            .semantic
            .as_deref()
            .and_then(Semantic::named)
            .ok_or_else(|| VertexError::NoSemantic(attribute.name.clone()))?;
        let components = match attribute.format.as_str() {
            "float32" => 1,
            "float32x2" => 2,
            "float32x3" => 3,
            "float32x4" => 4,
            other => {
                return Err(VertexError::Format {
                    input: attribute.name.clone(),
                    format: other.to_owned(),
                })
            }
        };
        if !mesh_feeds(semantic) {
            return Err(VertexError::Missing {
                input: attribute.name.clone(),
                semantic: semantic.name().to_owned(),
            });
        }
        layout.push((semantic, components, stride));
        stride += 4 * components;
    }
    let mut bytes = Vec::with_capacity(mesh.vertices.len() * stride as usize);
    for v in 0..mesh.vertices.len() {
        for &(semantic, components, _) in &layout {
            let value = mesh_attribute(mesh, semantic, v).unwrap_or_default();
            for x in &value[..components as usize] {
                bytes.extend_from_slice(&x.to_le_bytes());
            }
        }
    }
    Ok((bytes, stride, layout.iter().map(|l| l.2).collect()))
}

#[cfg(feature = "scene")]
/// The textures of an object by the manifest's texture names (`textures[].name`).
pub type Textures<'a> = BTreeMap<String, &'a crate::dsl::texture::Texture2d>;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::UniformBlock as _;
    use crate::program::interface::{Material, SceneUniforms};

    fn manifest() -> crate::export::Interface {
        let passes = crate::program::default_program().unwrap();
        let files = crate::export::emit(&passes, &[]).unwrap();
        serde_json::from_slice(&files.last().unwrap().contents).unwrap()
    }

    #[test]
    fn the_scene_block_from_a_frame_is_what_the_program_uploads() {
        let manifest = manifest();
        let block = manifest.passes["toon"]
            .uniform_blocks
            .iter()
            .find(|b| b.type_name == "SceneUniforms")
            .unwrap()
            .clone();
        let mut frame = Frame::looking_at(Vec3::new(1.0, 2.0, 5.0), Vec3::ZERO, 40.0, (320, 180));
        frame.model = Mat4::from_rotation_y(0.3) * Mat4::from_scale(Vec3::splat(2.0));
        let bytes = uniform_bytes(&block, &frame, &Parameters::new()).unwrap();
        let expected = SceneUniforms {
            model: frame.model,
            view_proj: frame.projection * frame.view,
            normal_matrix: Mat3::from_mat4(frame.model).inverse().transpose(),
            camera_position: frame.camera_position,
            light_direction: frame.light_direction.normalize(),
            viewport: glam::Vec2::new(320.0, 180.0),
        };
        assert_eq!(bytes, expected.to_bytes(), "byte for byte, padding zeroed");
    }

    #[test]
    fn parameters_take_defaults_ranges_and_refuse_what_does_not_fit() {
        let manifest = manifest();
        let block = manifest.passes["toon"]
            .uniform_blocks
            .iter()
            .find(|b| b.type_name == "Material")
            .unwrap()
            .clone();
        let frame = Frame::looking_at(Vec3::Z, Vec3::ZERO, 40.0, (8, 8));
        let defaults = uniform_bytes(&block, &frame, &Parameters::new()).unwrap();
        assert_eq!(defaults, Material::default().to_bytes());
        // A struct's own values round-trip through `parameters_of`.
        let other = Material {
            ht_color: glam::Vec3::new(0.9, 0.1, 0.4),
            repeat_rate: 33.0,
            ..Material::default()
        };
        let written = uniform_bytes(&block, &frame, &parameters_of(&other)).unwrap();
        assert_eq!(written, other.to_bytes());
        // A value outside its range is kept in it, as `to_bytes` keeps it.
        let given = Parameters::from([("repeat_rate".to_owned(), vec![-5.0])]);
        let kept = uniform_bytes(&block, &frame, &given).unwrap();
        let material = Material {
            repeat_rate: -5.0,
            ..Material::default()
        };
        assert_eq!(kept, material.to_bytes());
        let wrong = Parameters::from([("ht_color".to_owned(), vec![1.0])]);
        assert!(matches!(
            uniform_bytes(&block, &frame, &wrong),
            Err(BindError::Shape {
                expected: 3,
                given: 1,
                ..
            })
        ));
        // A name no block of the program has is refused for the whole program (a block
        // leaves names of its program's other blocks alone).
        let unknown = Parameters::from([("htcolor".to_owned(), vec![1.0])]);
        let err = check_parameters(manifest.passes.values(), &unknown)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("`htcolor`") && err.contains("ht_color"),
            "{err}"
        );
        assert!(check_parameters(manifest.passes.values(), &given).is_ok());
    }
}
