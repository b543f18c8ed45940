//! The main ("Halftone") pass: Listing 3.2's fragment program, in the chapter's order.

use super::effects::Effects;
use super::interface::{Material, SceneUniforms, ToonVertex};
use super::numerics::{GammaCurve, HalftoneAa, Numerics};
use crate::dsl::*;
use crate::shading::variants::*;
use crate::shading::*;

/// The fragment stage's functions that must run at `highp` when the GLSL ES files are
/// written with a `mediump` default: the screen-space halftone phase, whose cell phase
/// `fract(|uv| * repeat_rate)` and derivative-based width need more than half
/// precision's 11 significant bits (`docs/interface.md`, "Precision"). `sanitize` and
/// `clamp_stable` are the helpers that keep the phase finite, so it passes through them.
/// The other anti-aliasing forms (`shading::variants`) are listed too, so that a
/// program built with them keeps the same precision.
pub const HIGHP_FUNCTIONS: [&str; 17] = [
    "screen_halftone",
    "rotate_uv",
    "halftone",
    "sanitize",
    "clamp_stable",
    "halftone_uv",
    "halftone_cell_distance",
    "halftone_radius",
    "halftone_edge",
    "halftone_gate",
    "screen_halftone_step",
    "screen_halftone_fwidth",
    "screen_halftone_difference",
    "screen_halftone_gradient",
    "halftone_step_2x2",
    "screen_halftone_4x",
    "screen_halftone_16x",
];

/// What the toon vertex stage hands the fragment stage.
#[derive(ShaderIo, Clone, Copy, Debug, Default, PartialEq)]
pub struct ToonVaryings {
    /// Clip-space position.
    #[builtin(position)]
    pub clip: Vec4,
    /// World-space position (camera distance for the fade).
    #[location(0)]
    pub world_position: Vec3,
    /// World-space face normal.
    #[location(1)]
    pub normal: Vec3,
    /// Texture coordinates.
    #[location(2)]
    pub uv: Vec2,
    /// The clip position again, interpolated as the chapter's `screenPos`.
    #[location(3)]
    pub screen: Vec4,
}

/// Transforms a vertex; the face normal goes to world space through the normal matrix.
#[shader(vertex)]
pub fn toon_vs(vertex: ToonVertex, #[uniform(binding = 0)] scene: SceneUniforms) -> ToonVaryings {
    let p = vertex.position;
    let world = scene.model * vec4(p.x, p.y, p.z, 1.0);
    let clip = scene.view_proj * world;
    ToonVaryings {
        clip,
        world_position: world.xyz(),
        normal: scene.normal_matrix * vertex.normal,
        uv: vertex.uv,
        screen: clip,
    }
}

/// Flat ramp shading, halftone in the shadows, soft light over the albedo, emission,
/// gamma: Listing 3.2, built for the `effects` a material uses. An effect that is off
/// is not lowered at all (no derivative without the halftone, no emission texture read
/// without emission), and with every effect on this is the chapter's program.
/// `numerics` picks the halftone's anti-aliasing and the display curve
/// (`program::numerics`); only the chosen form is lowered.
#[shader(fragment)]
#[allow(clippy::too_many_arguments)]
pub fn toon_fs(
    #[specialize] effects: Effects,
    #[specialize] numerics: Numerics,
    v: ToonVaryings,
    #[uniform(binding = 0)] scene: SceneUniforms,
    #[uniform(binding = 1)] material: Material,
    #[texture(binding = 2)] diffuse_map: &Texture2d,
    #[texture(binding = 3)] light_ramp: &Texture2d,
    #[texture(binding = 4)] emission_map: &Texture2d,
    #[sampler(binding = 6)] linear_sampler: &Sampler,
    #[sampler(binding = 7)] ramp_sampler: &Sampler,
) -> Vec4 {
    let diffuse = sample(diffuse_map, linear_sampler, v.uv).xyz();
    let shaded = if effects.soft_light {
        let n_dot_l = saturate_stable(dot(normalize(v.normal), normalize(scene.light_direction)));
        let lbtn = if effects.ramp {
            ramp_sample(light_ramp, ramp_sampler, n_dot_l) * 0.5
        } else {
            n_dot_l * 0.5
        };
        let ht_color = if effects.halftone {
            let cam_dist = length_stable(v.world_position - scene.camera_position);
            let ht_alpha_fade = camera_fade(cam_dist, material.min_fade, material.max_fade);
            let dot_size = (1.0 - n_dot_l) * material.ht_scale;
            let ht_cutoff = step(material.ht_cutoff, dot_size);
            let pattern = if numerics.halftone_aa == HalftoneAa::Coverage {
                screen_halftone(
                    v.screen,
                    material.ht_pattern_angle,
                    material.repeat_rate,
                    dot_size,
                )
            } else if numerics.halftone_aa == HalftoneAa::Step {
                screen_halftone_step(
                    v.screen,
                    material.ht_pattern_angle,
                    material.repeat_rate,
                    dot_size,
                )
            } else if numerics.halftone_aa == HalftoneAa::Fwidth {
                screen_halftone_fwidth(
                    v.screen,
                    material.ht_pattern_angle,
                    material.repeat_rate,
                    dot_size,
                )
            } else if numerics.halftone_aa == HalftoneAa::Difference {
                screen_halftone_difference(
                    v.screen,
                    material.ht_pattern_angle,
                    material.repeat_rate,
                    dot_size,
                )
            } else if numerics.halftone_aa == HalftoneAa::Gradient {
                screen_halftone_gradient(
                    v.screen,
                    material.ht_pattern_angle,
                    material.repeat_rate,
                    dot_size,
                )
            } else if numerics.halftone_aa == HalftoneAa::Supersample4 {
                screen_halftone_4x(
                    v.screen,
                    material.ht_pattern_angle,
                    material.repeat_rate,
                    dot_size,
                )
            } else {
                screen_halftone_16x(
                    v.screen,
                    material.ht_pattern_angle,
                    material.repeat_rate,
                    dot_size,
                )
            };
            let ht = pattern * ht_cutoff * ht_alpha_fade;
            mix(Vec3::splat(lbtn), material.ht_color, ht)
        } else {
            Vec3::splat(lbtn)
        };
        softlight(ht_color, diffuse)
    } else {
        diffuse
    };
    let result = if effects.emission {
        let emission = sample(emission_map, linear_sampler, v.uv).xyz();
        shaded + diffuse * emission * material.emission_intensity
    } else {
        shaded
    };
    let color = if effects.gamma {
        if numerics.gamma == GammaCurve::Pow22 {
            gamma_convert(result)
        } else if numerics.gamma == GammaCurve::Srgb {
            gamma_srgb(result)
        } else {
            gamma_sqrt(result)
        }
    } else {
        result
    };
    vec4(color.x, color.y, color.z, 1.0)
}
