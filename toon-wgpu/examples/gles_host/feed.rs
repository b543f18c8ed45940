//! The app's side of the interface: the data the host has for the program, keyed the
//! way `interface.json` identifies each input.
//!
//! The manifest says where things go (names, locations, units, offsets); it cannot
//! say what they are. Resources are recognised by their `(group, binding)`, the
//! program's own numbering in `toon_core::program::interface::bindings` that every
//! target shares; vertex attributes by their IR name, the fields of `ToonVertex`.

use glow::HasContext;
use toon_core::dsl::Texture2d;
use toon_core::export::interface::{SamplerState, UniformBlock as ManifestBlock};
use toon_core::ir::ShaderType;
use toon_core::program::interface::{bindings, Material, SceneUniforms};
use toon_core::scene::{Maps, Object, Scene};

use super::HostError;

/// The bind group every resource of the program is in.
const GROUP: u32 = 0;

/// What a uniform block holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum BlockData {
    /// [`SceneUniforms`]: transforms, camera and light, per object.
    Scene,
    /// [`Material`]: the object's material parameters.
    Material,
}

impl BlockData {
    /// The block at `@group(group) @binding(binding)`, if the host has one there.
    pub fn at(group: u32, binding: u32) -> Option<BlockData> {
        match (group, binding) {
            (GROUP, bindings::SCENE) => Some(BlockData::Scene),
            (GROUP, bindings::MATERIAL) => Some(BlockData::Material),
            _ => None,
        }
    }

    /// The name of the Rust type that fills it (the manifest's `type_name`).
    pub fn type_name(self) -> &'static str {
        match self {
            BlockData::Scene => "SceneUniforms",
            BlockData::Material => "Material",
        }
    }

    /// The size of the bytes [`BlockData::bytes`] gives.
    pub fn size(self) -> u32 {
        match self {
            BlockData::Scene => SceneUniforms::LAYOUT.size,
            BlockData::Material => Material::LAYOUT.size,
        }
    }

    /// The block's contents for `object` in `scene`, in the uniform layout the std140
    /// blocks of the GLSL files declare, with every member kept in the range that
    /// `manifest` (the block's entry in `interface.json`) states for it.
    ///
    /// The host writes the values as the scene holds them and applies the manifest's
    /// contracts itself, as an app that fills its own buffers would, rather than calling
    /// `to_bytes` (which applies the same contracts from the Rust types).
    pub fn bytes(self, scene: &Scene, object: &Object, manifest: &ManifestBlock) -> Vec<u8> {
        let mut bytes = vec![0; self.size() as usize];
        match self {
            BlockData::Scene => scene.uniforms(object).write_uniform(&mut bytes),
            BlockData::Material => object.material.write_uniform(&mut bytes),
        }
        manifest.keep_in_range(&mut bytes);
        bytes
    }
}

/// Which of an object's maps a texture is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum MapData {
    /// `_DiffuseMap` (sRGB).
    Diffuse,
    /// `_LightRamp` (linear).
    Ramp,
    /// `_EmissionMap` (sRGB).
    Emission,
    /// `_OutlineThicknessMap` (linear).
    Thickness,
}

impl MapData {
    /// The map at `@group(group) @binding(binding)`, if the host has one there.
    pub fn at(group: u32, binding: u32) -> Option<MapData> {
        match (group, binding) {
            (GROUP, bindings::DIFFUSE_MAP) => Some(MapData::Diffuse),
            (GROUP, bindings::LIGHT_RAMP) => Some(MapData::Ramp),
            (GROUP, bindings::EMISSION_MAP) => Some(MapData::Emission),
            (GROUP, bindings::OUTLINE_THICKNESS_MAP) => Some(MapData::Thickness),
            _ => None,
        }
    }

    /// The texture in `maps`; its `color_space()` says whether it is uploaded as
    /// `GL_SRGB8_ALPHA8` (decoded to linear when sampled) or `GL_RGBA8`.
    pub fn texture(self, maps: &Maps) -> &Texture2d {
        match self {
            MapData::Diffuse => &maps.diffuse,
            MapData::Ramp => &maps.ramp,
            MapData::Emission => &maps.emission,
            MapData::Thickness => &maps.thickness,
        }
    }
}

/// A sampler's filtering and addressing as GL enums, read from the manifest's
/// `samplers[].state`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SamplerGl {
    /// `GL_LINEAR` or `GL_NEAREST`, for both minification and magnification: the maps
    /// have one level, so no mipmap filter applies.
    filter: u32,
    /// `GL_REPEAT` or `GL_CLAMP_TO_EDGE`, in s.
    wrap_s: u32,
    /// The same in t (and r).
    wrap_t: u32,
}

impl SamplerGl {
    /// The GL state for the manifest's description, or what is wrong with it.
    pub fn from_manifest(state: &SamplerState) -> Result<SamplerGl, String> {
        let filter = match state.filter.as_str() {
            "linear" => glow::LINEAR,
            "nearest" => glow::NEAREST,
            other => {
                return Err(format!(
                    "filter `{other}` is neither `linear` nor `nearest`"
                ))
            }
        };
        let wrap = |mode: &str| match mode {
            "repeat" => Ok(glow::REPEAT),
            "clamp-to-edge" => Ok(glow::CLAMP_TO_EDGE),
            other => Err(format!(
                "address mode `{other}` is neither `repeat` nor `clamp-to-edge`"
            )),
        };
        Ok(SamplerGl {
            filter,
            wrap_s: wrap(&state.address_u)?,
            wrap_t: wrap(&state.address_v)?,
        })
    }
}

/// GL sampler objects, one per sampler the host has, by `(group, binding)`.
///
/// GLSL ES combines each texture with a sampler; GL keeps the sampler state per
/// texture unit, so a sampler object is bound (`glBindSampler`) to the unit of every
/// texture the manifest pairs with that sampler.
pub struct SamplerObjects {
    objects: Vec<((u32, u32), glow::Sampler)>,
}

impl SamplerObjects {
    /// Creates one sampler object per `(group, binding)` in `states` (the passes'
    /// samplers, as their manifest entries describe them). Two passes that give one
    /// binding different states are refused: the wgpu renderer shares one sampler
    /// between the passes, and so does this host.
    ///
    /// # Safety
    /// `gl` must be current on this thread.
    pub unsafe fn new(
        gl: &glow::Context,
        states: &[((u32, u32), SamplerGl)],
    ) -> Result<SamplerObjects, HostError> {
        let mut unique: Vec<((u32, u32), SamplerGl)> = Vec::new();
        for &(key, state) in states {
            match unique.iter().find(|(k, _)| *k == key) {
                Some((_, known)) if *known != state => {
                    return Err(HostError::Shaders(format!(
                        "interface.json gives the sampler at group {} binding {} a different \
                         state in each pass; emit the shaders again",
                        key.0, key.1
                    )))
                }
                Some(_) => {}
                None => unique.push((key, state)),
            }
        }
        let mut objects = SamplerObjects {
            objects: Vec::new(),
        };
        for (key, state) in unique {
            // SAFETY: `gl` is current (the caller's promise).
            unsafe {
                let sampler = match gl.create_sampler() {
                    Ok(sampler) => sampler,
                    Err(e) => {
                        objects.delete(gl);
                        return Err(HostError::Gl(format!("glGenSamplers failed: {e}")));
                    }
                };
                let filter = state.filter as i32;
                gl.sampler_parameter_i32(sampler, glow::TEXTURE_MIN_FILTER, filter);
                gl.sampler_parameter_i32(sampler, glow::TEXTURE_MAG_FILTER, filter);
                gl.sampler_parameter_i32(sampler, glow::TEXTURE_WRAP_S, state.wrap_s as i32);
                gl.sampler_parameter_i32(sampler, glow::TEXTURE_WRAP_T, state.wrap_t as i32);
                gl.sampler_parameter_i32(sampler, glow::TEXTURE_WRAP_R, state.wrap_t as i32);
                objects.objects.push((key, sampler));
            }
        }
        Ok(objects)
    }

    /// The sampler object at `(group, binding)`.
    pub fn get(&self, key: (u32, u32)) -> Option<glow::Sampler> {
        self.objects
            .iter()
            .find(|(k, _)| *k == key)
            .map(|&(_, sampler)| sampler)
    }

    /// Deletes every sampler object.
    ///
    /// # Safety
    /// `gl` must be the context that made them, current on this thread.
    pub unsafe fn delete(&self, gl: &glow::Context) {
        for &(_, sampler) in &self.objects {
            // SAFETY: the caller's promise.
            unsafe { gl.delete_sampler(sampler) };
        }
    }
}

/// Where a vertex attribute sits in the host's vertex buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VertexAttribute {
    /// Bytes from the start of a vertex.
    pub offset: i32,
    /// `f32` components (`glVertexAttribPointer`'s size).
    pub components: i32,
    /// The manifest's `format` for that many `f32`s.
    pub format: &'static str,
}

/// Bytes of one vertex of [`Mesh::vertex_bytes`], as GL takes it.
///
/// [`Mesh::vertex_bytes`]: toon_core::mesh::Mesh::vertex_bytes
pub const VERTEX_STRIDE: i32 = toon_core::mesh::VERTEX_STRIDE as i32;

/// The attribute named `name` in the IR (a `ToonVertex` field), if the host feeds one,
/// at its offset in [`toon_core::mesh::VERTEX_STRIDE`]'s layout.
pub fn vertex_attribute(name: &str) -> Option<VertexAttribute> {
    let (offset, components, format) = match name {
        "position" => (0, 3, "float32x3"),
        "normal" => (12, 3, "float32x3"),
        "uv" => (24, 2, "float32x2"),
        "smooth_normal" => (32, 3, "float32x3"),
        _ => return None,
    };
    Some(VertexAttribute {
        offset,
        components,
        format,
    })
}
