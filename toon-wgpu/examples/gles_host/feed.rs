//! The app's side of the interface: what it feeds each input the manifest lists, found
//! by what the manifest says the input *means*, never by a program's own names.
//!
//! - Vertex inputs by their `semantic` (`POSITION`, `NORMAL`, `TEXCOORD_0`, a custom
//!   `_NAME`), from the mesh through `toon_core::bind::vertex_bytes`, so the layout is the
//!   one every renderer of toon feeds.
//! - Uniform members with a `semantic` from the camera, object and light
//!   (`toon_core::bind::Frame::value`); the others are material parameters, by member
//!   name, with the manifest's defaults and `#[range]`s (`toon_core::bind::uniform_bytes`).
//! - Textures by their manifest name, in the colour space the manifest declares; samplers
//!   with the manifest's `state`.
//!
//! This module checks, before any shader is compiled, that every input is one the host
//! can feed, so a manifest it cannot draw is refused with the input's name and what to do.

use glow::HasContext;
use toon_core::bind::{vertex_bytes, Frame, MESH_SEMANTICS};
use toon_core::dsl::Vec3;
use toon_core::export::interface::{
    SamplerState, UniformBlock as ManifestBlock, VertexAttribute as ManifestAttribute,
};
use toon_core::ir::declare::Semantic;
use toon_core::mesh::Mesh;

use super::HostError;

/// One vertex input: the manifest's location, where it sits in the pass's vertex buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct VertexInput {
    /// `glVertexAttribPointer`'s index (`vertex_attributes[].location`).
    pub location: u32,
    /// Bytes from the start of a vertex.
    pub offset: i32,
    /// `f32` components.
    pub components: i32,
}

/// Where each of a pass's vertex inputs sits in the buffer `bind::vertex_bytes` writes
/// for them, and the buffer's stride; or why the mesh cannot feed one of them.
pub fn vertex_layout(attributes: &[ManifestAttribute]) -> Result<(Vec<VertexInput>, i32), String> {
    // An empty mesh has every check of a real one (a semantic on each input, one a mesh
    // has, a float format) and no vertices to write.
    let (_, stride, offsets) = vertex_bytes(&Mesh::default(), attributes).map_err(|e| {
        format!(
            "{e}; this host feeds vertex inputs from the scene's meshes by semantic              ({MESH_SEMANTICS}), so declare the input with one of those"
        )
    })?;
    let ends = offsets.iter().skip(1).copied().chain([stride]);
    let inputs = attributes
        .iter()
        .zip(offsets.iter().zip(ends))
        .map(|(a, (&start, end))| VertexInput {
            location: a.location,
            offset: start as i32,
            components: ((end - start) / 4) as i32,
        })
        .collect();
    Ok((inputs, stride as i32))
}

/// A frame to ask which semantics a [`Frame`] holds and in how many components; its
/// values do not matter.
fn probe_frame() -> Frame {
    Frame::looking_at(Vec3::Z, Vec3::ZERO, 40.0, (1, 1))
}

/// The uniform semantics this host fills, for messages: every one a [`Frame`] holds.
fn frame_semantics() -> Vec<&'static str> {
    let frame = probe_frame();
    Semantic::ALL
        .into_iter()
        .filter(|s| frame.value(*s).is_some())
        .map(Semantic::name)
        .collect()
}

/// Checks that the host can fill every member of `block`: each member with a semantic
/// from a [`Frame`] (a semantic it knows, of a uniform's kind, with as many components as
/// the member's type), each other member from a list of numbers (a scalar, vector or
/// matrix, not a nested struct or an array).
pub fn check_block(block: &ManifestBlock) -> Result<(), String> {
    let frame = probe_frame();
    for member in &block.members {
        let what = format!("uniform member `{}.{}`", block.type_name, member.name);
        let Some((components, _)) = toon_core::bind::component_offsets(&member.ty) else {
            return Err(format!(
                "{what} has type `{}`, which the host cannot fill from a list of numbers;                  make it a scalar, vector or matrix",
                member.ty
            ));
        };
        let Some(name) = &member.semantic else {
            continue;
        };
        let fed = Semantic::named(name).and_then(|s| frame.value(s));
        let Some(value) = fed else {
            return Err(format!(
                "{what} has the semantic `{name}`, which the host cannot feed: it fills                  uniform members from its camera, object and light by {}; give the member                  one of those, or no semantic to make it a material parameter",
                frame_semantics().join(", ")
            ));
        };
        if value.len() != components.len() {
            return Err(format!(
                "{what} is a `{}` ({} components), but `{name}` has {}; declare it with                  the semantic's type",
                member.ty,
                components.len(),
                value.len()
            ));
        }
    }
    Ok(())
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
