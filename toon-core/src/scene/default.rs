//! The values a scene file may leave out, and the embedded default scene, which spells
//! all of them out (`assets/default.toml`).

use std::path::Path;
use std::sync::OnceLock;

use glam::{Vec2, Vec3, Vec4};

use super::textures::{StripeAxis, TextureSpec};
use super::{Camera, Scene};

/// The embedded default scene's text.
pub const DEFAULT_SCENE_TOML: &str = include_str!("../../assets/default.toml");

/// The name the default scene's messages use.
pub const DEFAULT_SCENE_NAME: &str = "<default scene>";

/// `[output] width`.
pub const DEFAULT_WIDTH: u32 = 1280;
/// `[output] height`.
pub const DEFAULT_HEIGHT: u32 = 720;
/// `[output] background`: a light neutral grey, so outlines and dots read against it.
pub const DEFAULT_BACKGROUND: Vec4 = Vec4::new(0.92, 0.92, 0.9, 1.0);

/// `[camera]`: high and back enough that a near, a middle and a far object all fit.
pub const DEFAULT_CAMERA: Camera = Camera {
    position: Vec3::new(0.0, 1.8, 7.0),
    target: Vec3::new(0.0, 0.2, -1.5),
    up: Vec3::Y,
    fov_y_degrees: 40.0,
    near: 0.1,
    far: 100.0,
    jitter: Vec2::ZERO,
};

/// `[light] direction` (towards the light): from the upper left, in front of the scene.
pub const DEFAULT_LIGHT_DIRECTION: Vec3 = Vec3::new(-0.55, 0.75, 0.45);

/// The default `diffuse_map`'s colours, and `generate = "checker"`'s (sRGB-encoded).
pub const DEFAULT_CHECKER_COLORS: [[f32; 4]; 2] = [[0.93, 0.52, 0.25, 1.0], [0.97, 0.7, 0.4, 1.0]];

/// The default light ramp's three steps, darkest first.
pub const DEFAULT_RAMP_STEPS: [f32; 3] = [0.2, 0.55, 1.0];

/// Black to white, the default colours of `noise` and `stripes`.
pub const BLACK_TO_WHITE: [[f32; 4]; 2] = [[0.0, 0.0, 0.0, 1.0], [1.0, 1.0, 1.0, 1.0]];

/// `diffuse_map` when left out: a warm two-tone checker (sRGB).
pub fn default_diffuse_map() -> TextureSpec {
    TextureSpec::Checker {
        size: [256, 256],
        cells: [8, 8],
        colors: DEFAULT_CHECKER_COLORS,
    }
}

/// `light_ramp` when left out: three hard steps, 0.2 / 0.55 / 1.0, across 256 texels.
pub fn default_light_ramp() -> TextureSpec {
    TextureSpec::Ramp {
        steps: DEFAULT_RAMP_STEPS.to_vec(),
        width: 256,
    }
}

/// `emission_map` when left out: black with six thin warm stripes along u (sRGB).
pub fn default_emission_map() -> TextureSpec {
    TextureSpec::Stripes {
        size: [256, 4],
        count: 6,
        along: StripeAxis::U,
        duty: 0.06,
        colors: [[0.0, 0.0, 0.0, 1.0], [1.0, 0.85, 0.35, 1.0]],
    }
}

/// `outline_thickness_map` when left out: smooth noise from 0.15 to 1 (linear), mostly
/// along u, so the outline's width visibly swells and thins like a brush stroke.
pub fn default_outline_thickness_map() -> TextureSpec {
    TextureSpec::Noise {
        size: [256, 64],
        cells: [12, 3],
        seed: 7,
        colors: [[0.15, 0.15, 0.15, 1.0], [1.0, 1.0, 1.0, 1.0]],
    }
}

impl Scene {
    /// The embedded default scene (`assets/default.toml`): a sphere near the camera, a
    /// torus knot in the middle of the halftone fade and a cube at its far end, at
    /// 1280x720. Built once and cloned.
    pub fn default_scene() -> Scene {
        static DEFAULT: OnceLock<Scene> = OnceLock::new();
        DEFAULT
            .get_or_init(|| {
                Scene::from_toml_str(DEFAULT_SCENE_TOML, DEFAULT_SCENE_NAME, Path::new("."))
                    .unwrap_or_else(|e| panic!("the embedded default scene is valid (tested): {e}"))
            })
            .clone()
    }
}
