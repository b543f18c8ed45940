//! What the host feeds both passes: the vertex layout and the two uniform blocks.

use crate::dsl::*;
use std::f32::consts::PI;

/// One vertex of a pre-processed mesh (see `toon_core::mesh`): the face normal for flat
/// shading, and the averaged normal for the outline (the chapter carries it in the
/// tangent slot; here it is an attribute of its own name, `smooth_normal`).
#[derive(ShaderIo, Clone, Copy, Debug, Default, PartialEq)]
pub struct ToonVertex {
    /// Object-space position.
    #[location(0)]
    #[semantic(POSITION)]
    pub position: Vec3,
    /// The face normal (object space), identical at the three corners of a face.
    #[location(1)]
    #[semantic(NORMAL)]
    pub normal: Vec3,
    /// Texture coordinates of the diffuse, emission and threshold maps.
    #[location(2)]
    #[semantic(TEXCOORD_0)]
    pub uv: Vec2,
    /// The averaged normal (welded by position, angle-weighted), which the outline pass
    /// pushes along.
    #[location(3)]
    #[semantic(_SMOOTH_NORMAL)]
    pub smooth_normal: Vec3,
}

/// The largest magnitude a material parameter is kept at: 2^14, the range GLSL ES
/// guarantees `mediump` floats, so that every guard the program leaves out for a
/// parameter is left out rightly at every precision it is exported at.
pub const MAX_PARAMETER: f32 = 16384.0;

/// The smallest fade distance the host uploads (2^-20 units): from it up every float is
/// a multiple of 2^-43, so a difference of two fade distances, or of one and a camera
/// distance, is 0 or far from the subnormals some GPUs flush, and the program's fade
/// (`program::forms::fade`) needs no guard for them. 0 and negative distances count as
/// this, which no picture can tell from 0.
pub const MIN_FADE: f32 = 1.0 / 1_048_576.0;

/// The smallest halftone cut-off the host uploads (2^-14, the smallest normal `mediump`
/// float): the cut-off then removes every dot of size 0, which the program's pattern
/// (`program::forms::pattern`) relies on. A cut-off of 0 counts as this: it differs only
/// for dots smaller than 2^-14, which are no dots.
pub const MIN_CUTOFF: f32 = 1.0 / 16_384.0;

/// Per-frame and per-object values: transforms, camera and light (each component
/// finite: NaN becomes 0 and ±inf the largest finite f32 of its sign).
#[derive(Uniform, Clone, Copy, Debug, PartialEq)]
pub struct SceneUniforms {
    /// Object to world.
    #[semantic(MODEL)]
    #[range(-MAX_FINITE, MAX_FINITE)]
    pub model: Mat4,
    /// World to clip (WebGPU/Vulkan depth range [0, 1]).
    #[semantic(VIEWPROJECTION)]
    #[range(-MAX_FINITE, MAX_FINITE)]
    pub view_proj: Mat4,
    /// Object-to-world transform of normals (inverse transpose of the model's 3x3).
    #[semantic(MODELINVERSETRANSPOSE)]
    #[range(-MAX_FINITE, MAX_FINITE)]
    pub normal_matrix: Mat3,
    /// Camera position in world space (for the halftone fade).
    #[semantic(CAMERA_POSITION)]
    #[range(-MAX_FINITE, MAX_FINITE)]
    pub camera_position: Vec3,
    /// Direction *towards* the directional light, world space.
    #[semantic(LIGHT_DIRECTION)]
    #[range(-MAX_FINITE, MAX_FINITE)]
    pub light_direction: Vec3,
    /// The render target's size in pixels, width and height, each in [1,
    /// [`MAX_VIEWPORT`]]: round halftone dots and outlines measured in pixels read it.
    #[semantic(VIEWPORT_SIZE)]
    #[range(1.0, MAX_VIEWPORT)]
    pub viewport: Vec2,
}

/// The largest render target side the host uploads in [`SceneUniforms::viewport`]
/// (2^16 pixels, beyond every GPU's largest texture).
pub const MAX_VIEWPORT: f32 = 65536.0;

/// Every scalar and colour parameter the chapter's material lists (the maps are
/// texture bindings).
#[derive(Uniform, Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// `_HtColor`: the colour of the halftone dots, linear, in [0, 1].
    #[color]
    #[range(0.0, 1.0)]
    pub ht_color: Vec3,
    /// `_EmissionIntensity`, in [0, [`MAX_PARAMETER`]].
    #[range(0.0, MAX_PARAMETER)]
    pub emission_intensity: f32,
    /// Outline colour (unlit), in [0, 1].
    #[color]
    #[range(0.0, 1.0)]
    pub outline_color: Vec4,
    /// `_OutlineScale`: threshold map value → push distance (object units).
    #[range(-MAX_PARAMETER, MAX_PARAMETER)]
    pub outline_scale: f32,
    /// `_OutlineMinOffset`.
    #[range(-MAX_PARAMETER, MAX_PARAMETER)]
    pub outline_min_offset: f32,
    /// `_OutlineMaxOffset`.
    #[range(-MAX_PARAMETER, MAX_PARAMETER)]
    pub outline_max_offset: f32,
    /// `_RepeatRate`: halftone cells per unit of normalized screen; 0 draws no dots.
    #[range(0.0, MAX_PARAMETER)]
    pub repeat_rate: f32,
    /// `_HtScale`: dot size per unit of darkness `(1 - NdL)`; 0 draws no dots.
    #[range(0.0, MAX_PARAMETER)]
    pub ht_scale: f32,
    /// `_HtCutoff`: dots smaller than this are removed; at least [`MIN_CUTOFF`].
    #[range(MIN_CUTOFF, MAX_PARAMETER)]
    pub ht_cutoff: f32,
    /// `_HtPatternAngle`, radians, uploaded in [-pi, pi]: other angles by whole turns,
    /// NaN and ±inf as 0.
    #[range(-PI, PI, nan = 0.0, wrap)]
    pub ht_pattern_angle: f32,
    /// `_MinFade`: camera distance where the halftone fade starts, at least
    /// [`MIN_FADE`] (NaN: far, so the pattern is kept).
    #[range(MIN_FADE, MAX_PARAMETER, nan = MAX_PARAMETER)]
    pub min_fade: f32,
    /// `_MaxFade`: camera distance where the halftone is gone, at least [`MIN_FADE`]
    /// (NaN: far).
    #[range(MIN_FADE, MAX_PARAMETER, nan = MAX_PARAMETER)]
    pub max_fade: f32,
    /// How far the outline's hull is pushed away from the camera along the view ray,
    /// in world units, in [0, [`MAX_PARAMETER`]]: a depth bias that keeps the hull
    /// from poking through surfaces just in front of it, without moving it on screen.
    /// 0 is the chapter's hull. (Last, as the members beyond the chapter's are, so
    /// that the chapter's keep their offsets.)
    #[range(0.0, MAX_PARAMETER)]
    pub outline_depth_offset: f32,
    /// The width in pixels below which the outline fades out rather than flickering
    /// (drawn this wide, its colour blended in by its own width over this), in [0,
    /// [`MAX_PARAMETER`]]; 0 is the chapter's outline, which never fades.
    #[range(0.0, MAX_PARAMETER)]
    pub outline_fade_width: f32,
}

impl Default for Material {
    /// Values that show every part of the technique on an object a few units away.
    fn default() -> Self {
        Material {
            ht_color: Vec3::new(0.05, 0.05, 0.12),
            emission_intensity: 1.0,
            outline_color: Vec4::new(0.02, 0.02, 0.05, 1.0),
            outline_scale: 0.04,
            outline_min_offset: 0.005,
            outline_max_offset: 0.04,
            repeat_rate: 80.0,
            ht_scale: 1.2,
            ht_cutoff: 0.15,
            ht_pattern_angle: std::f32::consts::FRAC_PI_4,
            min_fade: 6.0,
            max_fade: 14.0,
            outline_depth_offset: 0.0,
            outline_fade_width: 0.0,
        }
    }
}

/// Group-0 binding slots, the same in both passes.
pub mod bindings {
    use crate::dsl::texture::Sampler;

    /// [`super::SceneUniforms`].
    pub const SCENE: u32 = 0;
    /// [`super::Material`].
    pub const MATERIAL: u32 = 1;
    /// `_DiffuseMap` (sRGB).
    pub const DIFFUSE_MAP: u32 = 2;
    /// `_LightRamp` (linear, sampled nearest so its steps stay hard).
    pub const LIGHT_RAMP: u32 = 3;
    /// `_EmissionMap` (sRGB).
    pub const EMISSION_MAP: u32 = 4;
    /// `_OutlineThicknessMap` (linear, sampled in the vertex stage at level 0).
    pub const OUTLINE_THICKNESS_MAP: u32 = 5;
    /// Linear filtering, repeat: the material maps.
    pub const LINEAR_SAMPLER: u32 = 6;
    /// Nearest filtering, clamp to edge: the light ramp.
    pub const RAMP_SAMPLER: u32 = 7;

    /// The state of [`LINEAR_SAMPLER`]: the material maps tile and blend.
    pub const LINEAR_SAMPLER_STATE: Sampler = Sampler::linear_repeat();
    /// The state of [`RAMP_SAMPLER`]: nearest, so the ramp's steps stay hard, and
    /// clamped, so `n·l = 1` does not wrap round to the dark end.
    pub const RAMP_SAMPLER_STATE: Sampler = Sampler::nearest_clamp();
}

/// The host set-up of every binding of the full program (group 0): each map's encoding
/// and each sampler's state, as the entry points' attributes declare them.
pub fn binding_setup() -> std::collections::BTreeMap<(u32, u32), crate::export::BindingSetup> {
    let mut setup = std::collections::BTreeMap::new();
    // Building the full program only fails on a bug in toon, which its tests catch;
    // the set-up is then whatever the passes that built declared.
    for pass in super::default_program().into_iter().flatten() {
        setup.extend(pass.host.bindings);
    }
    setup
}
