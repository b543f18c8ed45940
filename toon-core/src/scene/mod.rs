//! Scenes: what one frame shows. Loaded from TOML (or the embedded default), resolved
//! into meshes, materials and textures both renderers draw the same way.

mod default;
mod error;
mod file;
pub mod glb;
pub mod motion;
mod resolve;
pub mod textures;

pub use default::{
    default_diffuse_map, default_emission_map, default_light_ramp, default_outline_thickness_map,
    DEFAULT_SCENE_NAME, DEFAULT_SCENE_TOML,
};
pub use error::{Location, SceneError};
pub use resolve::{MAX_PIXELS, MAX_SIDE};

use crate::dsl::{Mat3, Mat4, Texture2d, Vec2, Vec3, Vec4};
use crate::mesh::Mesh;
use crate::program::effects::Effects;
use crate::program::interface::{Material, SceneUniforms};
use crate::program::variants::SceneVariants;

/// A perspective camera.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Eye position, world space.
    pub position: Vec3,
    /// Point looked at.
    pub target: Vec3,
    /// Up direction.
    pub up: Vec3,
    /// Vertical field of view, degrees.
    pub fov_y_degrees: f32,
    /// Near plane distance (> 0).
    pub near: f32,
    /// Far plane distance (> near).
    pub far: f32,
    /// A shift of the whole image by a fraction of a pixel (x right, y down, in pixels):
    /// zero for an ordinary frame (scene files cannot set it). Frames rendered at a grid
    /// of shifts and averaged are a supersampled frame (`toon_core::accuracy`).
    pub jitter: Vec2,
}

impl Camera {
    /// World to view.
    pub fn view(&self) -> Mat4 {
        glam::camera::rh::view::look_at_mat4(self.position, self.target, self.up)
    }

    /// View to clip, with WebGPU/Vulkan's depth range [0, 1] and y up in clip space
    /// (glam's "directx" convention), without the jitter.
    pub fn projection(&self, aspect: f32) -> Mat4 {
        glam::camera::rh::proj::directx::perspective(
            self.fov_y_degrees.to_radians(),
            aspect,
            self.near,
            self.far,
        )
    }

    /// World to clip: [`Self::projection`] times [`Self::view`].
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        self.projection(aspect) * self.view()
    }
}

/// The textures of one material.
#[derive(Clone, Debug)]
pub struct Maps {
    /// `_DiffuseMap` (sRGB).
    pub diffuse: Texture2d,
    /// `_LightRamp` (linear; one row of hard steps).
    pub ramp: Texture2d,
    /// `_EmissionMap` (sRGB).
    pub emission: Texture2d,
    /// `_OutlineThicknessMap` (linear; red channel).
    pub thickness: Texture2d,
}

/// One drawable: a mesh, where it is, and how it looks.
#[derive(Clone, Debug)]
pub struct Object {
    /// Name for messages.
    pub name: String,
    /// The pre-processed mesh.
    pub mesh: Mesh,
    /// Object to world.
    pub transform: Mat4,
    /// The material's uniform values (outline colour included).
    pub material: Material,
    /// The material's textures.
    pub maps: Maps,
    /// The effects the material uses (its `effects` list, or what its parameters can
    /// show: [`Effects::of_material`]), which pick its program variant.
    pub effects: Effects,
    /// For an object drawn by a program of the library (`[object.program]`) rather
    /// than toon's: that program, its parameters and its maps. `material`, `maps` and
    /// `effects` are then unused.
    pub program: Option<ProgramMaterial>,
}

impl Object {
    /// What a host binds by name for this object: its material parameters by uniform
    /// member name and its maps by texture name. An object of a library program
    /// (`[object.program]`) gives its own; an object with toon's material gives every
    /// member of it ([`crate::bind::parameters_of`]) and its four maps under the
    /// texture names of toon's program. With these, an engine that draws a program from
    /// its manifest alone draws either kind of object without knowing any program's
    /// names.
    pub fn inputs(&self) -> (crate::bind::Parameters, crate::bind::Textures<'_>) {
        match &self.program {
            Some(program) => (
                program.parameters.clone(),
                program.maps.iter().map(|(k, v)| (k.clone(), v)).collect(),
            ),
            None => {
                let maps = &self.maps;
                let textures = [
                    ("diffuse_map", &maps.diffuse),
                    ("light_ramp", &maps.ramp),
                    ("emission_map", &maps.emission),
                    ("outline_thickness_map", &maps.thickness),
                ];
                (
                    crate::bind::parameters_of(&self.material),
                    textures
                        .into_iter()
                        .map(|(name, texture)| (name.to_owned(), texture))
                        .collect(),
                )
            }
        }
    }
}

/// What a program of the library draws an object with: the program, its material
/// parameters by uniform member name (the ones not given take their declared
/// defaults) and its maps by texture name, each in the colour space the program
/// declares for it.
#[derive(Clone, Debug)]
pub struct ProgramMaterial {
    /// The program.
    pub program: crate::declare::Program,
    /// Parameters by uniform member name.
    pub parameters: crate::bind::Parameters,
    /// Maps by texture name.
    pub maps: std::collections::BTreeMap<String, Texture2d>,
}

/// One frame: resolution, background, camera, light and objects, drawn in order (each
/// object's outline pass, then its toon pass).
#[derive(Clone, Debug)]
pub struct Scene {
    /// Output width in pixels.
    pub width: u32,
    /// Output height in pixels.
    pub height: u32,
    /// Clear colour, as written to the (display-encoded) target.
    pub background: Vec4,
    /// The camera.
    pub camera: Camera,
    /// Direction *towards* the directional light, world space.
    pub light_direction: Vec3,
    /// The light's colour times its intensity, linear (`LIGHT_COLOR`; toon's own
    /// program does not read it).
    pub light_color: Vec3,
    /// The ambient light, linear (`AMBIENT_COLOR`).
    pub ambient_color: Vec3,
    /// What is drawn, in order.
    pub objects: Vec<Object>,
}

impl Scene {
    /// The program variants the scene needs: one per distinct feature set among its
    /// objects' materials ([`SceneVariants::build`]).
    pub fn variants(&self) -> Result<SceneVariants, crate::program::ProgramError> {
        SceneVariants::build(
            self.objects
                .iter()
                .filter(|o| o.program.is_none())
                .map(|o| (o.name.as_str(), o.effects)),
        )
    }

    /// Clip space to clip space, shifting normalized device coordinates by the camera's
    /// [`Camera::jitter`] (the identity for no jitter): `x + tx w`, `y + ty w`, where a
    /// pixel is `2 / width` across in x and `-2 / height` in y (clip y points up).
    pub fn jitter_matrix(&self) -> Mat4 {
        let [tx, ty] = self.jitter_ndc();
        Mat4::from_translation(Vec3::new(tx, ty, 0.0))
    }

    /// [`Camera::jitter`] in normalized device coordinates.
    pub fn jitter_ndc(&self) -> [f32; 2] {
        let j = self.camera.jitter;
        [
            2.0 * j.x / self.width as f32,
            -2.0 * j.y / self.height as f32,
        ]
    }

    /// What a host binds by semantic for `object` in this scene: its model matrix, the
    /// camera's view and its projection with the scene's jitter (so `VIEWPROJECTION` is
    /// [`Self::uniforms`]' `view_proj`: bit for bit without jitter, else within the
    /// rounding of the product's other order), the light, and the target's size.
    pub fn frame(&self, object: &Object) -> crate::bind::Frame {
        let aspect = self.width as f32 / self.height as f32;
        crate::bind::Frame {
            model: object.transform,
            view: self.camera.view(),
            projection: self.jitter_matrix() * self.camera.projection(aspect),
            camera_position: self.camera.position,
            light_direction: self.light_direction,
            light_color: self.light_color,
            ambient_color: self.ambient_color,
            viewport: (self.width, self.height),
            time: 0.0,
        }
    }

    /// The per-object uniform block both passes read.
    pub fn uniforms(&self, object: &Object) -> SceneUniforms {
        let aspect = self.width as f32 / self.height as f32;
        let normal_matrix = Mat3::from_mat4(object.transform).inverse().transpose();
        SceneUniforms {
            model: object.transform,
            view_proj: self.jitter_matrix() * self.camera.view_proj(aspect),
            normal_matrix,
            camera_position: self.camera.position,
            light_direction: self.light_direction.normalize(),
            viewport: Vec2::new(self.width as f32, self.height as f32),
        }
    }
}

#[cfg(test)]
mod tests;
