//! The main ("Halftone") pass: Listing 3.2's fragment program, in the chapter's order.

use super::effects::Effects;
use super::forms;
use super::interface::{Material, SceneUniforms, ToonVertex};
use super::numerics::{Forms, GammaCurve, HalftoneAa, Numerics};
use crate::dsl::*;
use crate::shading::paper;
use crate::shading::variants::*;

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
/// `numerics` picks the halftone's anti-aliasing and the display curve, or the
/// chapter's literal functions (`shading::paper`) in place of the stable ones
/// (`program::numerics`); only the chosen form is lowered. Where the host's contracts
/// or a later stable step already keep a value finite, the program computes the cheaper
/// forms of `program::forms`.
#[shader(fragment)]
#[allow(clippy::too_many_arguments)]
pub fn toon_fs(
    #[specialize] effects: Effects,
    #[specialize] numerics: Numerics,
    v: ToonVaryings,
    #[uniform(binding = 0)] scene: SceneUniforms,
    #[uniform(binding = 1)] material: Material,
    #[texture(binding = 2, color_space = srgb)] diffuse_map: &Texture2d,
    #[texture(binding = 3, color_space = linear)] light_ramp: &Texture2d,
    #[texture(binding = 4, color_space = srgb)] emission_map: &Texture2d,
    #[sampler(binding = 6, filter = linear, address = repeat)] linear_sampler: &Sampler,
    #[sampler(binding = 7, filter = nearest, address = clamp_to_edge)] ramp_sampler: &Sampler,
) -> Vec4 {
    let diffuse = sample(diffuse_map, linear_sampler, v.uv).xyz();
    let shaded = if effects.contains(Effects::SOFT_LIGHT) {
        let n_dot_l = saturate_stable(dot(normalize(v.normal), normalize(scene.light_direction)));
        let lbtn = if effects.contains(Effects::RAMP) {
            // The coordinate as given: `n_dot_l` is already in [0, 1], and the host binds
            // `ramp_sampler` clamp-to-edge (`interface.json`), where 1 reads the last
            // texel, so `ramp_sample`'s clamp below 1 is not needed.
            paper::ramp_sample(light_ramp, ramp_sampler, n_dot_l) * 0.5
        } else {
            n_dot_l * 0.5
        };
        let ht_color = if effects.contains(Effects::HALFTONE) {
            let cam_dist = forms::fade_distance(v.world_position, scene.camera_position);
            let ht_alpha_fade = if numerics.forms == Forms::Paper {
                paper::camera_fade(cam_dist, material.min_fade, material.max_fade)
            } else {
                forms::fade(cam_dist, material.min_fade, material.max_fade)
            };
            let dot_size = (1.0 - n_dot_l) * material.ht_scale;
            let ht_cutoff = step(material.ht_cutoff, dot_size);
            // Where the pattern is laid: the chapter's screen position, or one of the
            // halftone's options.
            let dots_at = if effects.contains(Effects::OBJECT) {
                let pivot = scene.view_proj * (scene.model * vec4(0.0, 0.0, 0.0, 1.0));
                forms::object_screen(v.screen, pivot, scene.viewport)
            } else if effects.contains(Effects::ROUND) {
                forms::round_screen(v.screen, scene.viewport)
            } else {
                v.screen
            };
            let pattern = if numerics.forms == Forms::Paper {
                paper::screen_halftone(
                    dots_at,
                    material.ht_pattern_angle,
                    material.repeat_rate,
                    dot_size,
                )
            } else if numerics.halftone_aa == HalftoneAa::Coverage {
                forms::pattern(
                    dots_at,
                    material.ht_pattern_angle,
                    material.repeat_rate,
                    dot_size,
                )
            } else if numerics.halftone_aa == HalftoneAa::Step {
                screen_halftone_step(
                    dots_at,
                    material.ht_pattern_angle,
                    material.repeat_rate,
                    dot_size,
                )
            } else if numerics.halftone_aa == HalftoneAa::Fwidth {
                screen_halftone_fwidth(
                    dots_at,
                    material.ht_pattern_angle,
                    material.repeat_rate,
                    dot_size,
                )
            } else if numerics.halftone_aa == HalftoneAa::Difference {
                screen_halftone_difference(
                    dots_at,
                    material.ht_pattern_angle,
                    material.repeat_rate,
                    dot_size,
                )
            } else if numerics.halftone_aa == HalftoneAa::Gradient {
                screen_halftone_gradient(
                    dots_at,
                    material.ht_pattern_angle,
                    material.repeat_rate,
                    dot_size,
                )
            } else if numerics.halftone_aa == HalftoneAa::Supersample4 {
                screen_halftone_4x(
                    dots_at,
                    material.ht_pattern_angle,
                    material.repeat_rate,
                    dot_size,
                )
            } else {
                screen_halftone_16x(
                    dots_at,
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
        if numerics.forms == Forms::Paper {
            paper::softlight(ht_color, diffuse)
        } else {
            forms::softlight_over(ht_color, diffuse)
        }
    } else {
        diffuse
    };
    let result = if effects.contains(Effects::EMISSION) {
        let emission = sample(emission_map, linear_sampler, v.uv).xyz();
        shaded + diffuse * emission * material.emission_intensity
    } else {
        shaded
    };
    let color = if effects.contains(Effects::GAMMA) {
        if numerics.forms == Forms::Paper {
            paper::gamma_convert(result)
        } else if numerics.gamma == GammaCurve::Pow22 {
            forms::display(result)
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::program::numerics::RampFilter;
    use crate::test_rng::Xorshift64;

    /// Bit patterns of four colours, so that NaN and -0.0 compare as what they are.
    fn bits(c: Vec4x4) -> [[u32; 4]; 4] {
        std::array::from_fn(|l| c.lane(l).to_array().map(f32::to_bits))
    }

    #[test]
    fn the_pair_twin_gives_each_lane_the_bits_of_the_quad_twin() {
        let mut rng = Xorshift64::new(0x9e37_79b9_7f4a_7c15);
        let texture = |rng: &mut Xorshift64| {
            let texels: Vec<[u8; 4]> = (0..13 * 7)
                .map(|_| std::array::from_fn(|_| (rng.next_u64() >> 56) as u8))
                .collect();
            Texture2d::from_fn(13, 7, ColorSpace::Srgb, |x, y| {
                texels[(y * 13 + x) as usize]
            })
            .unwrap()
        };
        let (diffuse, ramp, emission) = (texture(&mut rng), texture(&mut rng), texture(&mut rng));
        let (linear, clamped) = (Sampler::linear_repeat(), Sampler::linear_clamp());
        let scene = SceneUniforms {
            model: Mat4::IDENTITY,
            view_proj: Mat4::IDENTITY,
            normal_matrix: Mat3::IDENTITY,
            camera_position: Vec3::new(0.3, 1.5, 4.0),
            light_direction: Vec3::new(0.4, 0.8, 0.2),
            viewport: Vec2::new(640.0, 360.0),
        };
        let material = Material {
            ht_pattern_angle: 0.7,
            ..Material::default()
        };
        // Lane values spread over the screen and the texture, with quads whose lanes
        // differ by a pixel's step, as a rasterizer's do, and some far apart.
        let quad = |rng: &mut Xorshift64| {
            let mut unit = |scale: f32| (rng.next_unit() * 2.0 - 1.0) * scale;
            let (p, n, uv) = (
                Vec3::new(unit(3.0), unit(3.0), unit(3.0)),
                Vec3::new(unit(1.0), unit(1.0), unit(1.0)),
                Vec2::new(unit(2.0), unit(2.0)),
            );
            let (s, step) = (
                Vec4::new(unit(1.0), unit(1.0), 0.5, 1.0 + unit(0.5)),
                unit(0.02),
            );
            let at = |l: usize| (l % 2) as f32 * step + (l / 2) as f32 * step * 0.5;
            ToonVaryingsLanes {
                clip: Vec4x4::from_fn(|l| s + at(l)),
                world_position: Vec3x4::from_fn(|l| p + at(l)),
                normal: Vec3x4::from_fn(|l| n - at(l)),
                uv: Vec2x4::from_fn(|l| uv + at(l)),
                screen: Vec4x4::from_fn(|l| s + at(l)),
            }
        };
        let mut checked = 0;
        // Every subset of the effects, in the order of their masks over `Effects::EACH`
        // (the random quads are drawn in this order).
        for effects in (0..1u32 << Effects::EACH.len()).map(|mask| {
            let on: Vec<Effects> = (Effects::EACH.iter().enumerate())
                .filter(|(i, _)| mask & 1 << i != 0)
                .map(|(_, &e)| e)
                .collect();
            Effects::from_list(&on)
        }) {
            let choices = HalftoneAa::ALL.iter().zip(GammaCurve::ALL.iter().cycle());
            let stable = choices.map(|(&halftone_aa, &gamma)| Numerics {
                halftone_aa,
                gamma,
                ramp_filter: RampFilter::default(),
                forms: Forms::Stable,
            });
            let paper = Numerics {
                forms: Forms::Paper,
                ..Numerics::default()
            };
            for numerics in stable.chain([paper]) {
                let (a, b) = (quad(&mut rng), quad(&mut rng));
                let shade = |v| {
                    toon_fs::quad(
                        effects, numerics, v, scene, material, &diffuse, &ramp, &emission, &linear,
                        &clamped,
                    )
                };
                let pair = ToonVaryingsLanes {
                    clip: Vec4x8::from_quads(a.clip, b.clip),
                    world_position: Vec3x8::from_quads(a.world_position, b.world_position),
                    normal: Vec3x8::from_quads(a.normal, b.normal),
                    uv: Vec2x8::from_quads(a.uv, b.uv),
                    screen: Vec4x8::from_quads(a.screen, b.screen),
                };
                let (pa, pb) = toon_fs::pair(
                    effects, numerics, pair, scene, material, &diffuse, &ramp, &emission, &linear,
                    &clamped,
                )
                .quads();
                assert_eq!(
                    bits(pa),
                    bits(shade(a)),
                    "{effects:?} {numerics:?}, first quad"
                );
                assert_eq!(
                    bits(pb),
                    bits(shade(b)),
                    "{effects:?} {numerics:?}, second quad"
                );
                // A pair of two different quads: the halftone's derivatives differ
                // between them, so a pair that mixed its quads' lanes would fail.
                assert_ne!(bits(pa), bits(pb));
                checked += 1;
            }
        }
        assert_eq!(checked, 64 * (7 + 1));
    }
}
