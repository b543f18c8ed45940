//! The technique of "Mobile Toon Shading" (GPU Pro 7, ch. 3), written once as DSL
//! functions: each runs on the CPU as it stands, on 2x2 quads through `::quad`, and on
//! every GPU target through `::ir`.
//!
//! Decisions where the chapter is ambiguous (see `docs/technique.md`):
//! - soft light uses the standard formula; the chapter's sign erratum lives in [`paper`];
//! - [`rotate_uv`] rotates about the centre of the normalized screen, (0.5, 0.5), by an
//!   angle in radians, counter-clockwise;
//! - [`gamma_convert`] is `pow(c, 1 / 2.2)`, the display gamma the chapter's Unity
//!   shaders assume;
//! - [`camera_fade`] is the chapter's `smoothstep(max_fade, min_fade, d)` as written, with
//!   reversed edges (defined in WGSL; a stable lowering is a separate variant).

pub mod paper;
pub mod variants;

use crate::dsl::*;

/// Listing 3.1's dot pattern: 1 inside a dot, 0 outside, anti-aliased over the width
/// `length(ddx(dist) - ddy(dist))` (the chapter's *difference* of derivatives, not
/// `fwidth`). `uv` is the rotated normalized screen position; `dot_size` in [0, 1]
/// scales the dot radius relative to half a cell.
#[shader]
pub fn halftone(repeat_rate: f32, dot_size: f32, uv: Vec2) -> f32 {
    let size = 1.0 / repeat_rate;
    let cell = vec2(size, size);
    let center = cell * 0.5;
    let local = fmod(abs(uv), cell);
    let dist = length(local - center);
    let radius = center.x * dot_size;
    let width = length(ddx(dist) - ddy(dist));
    smoothstep(dist - width, dist + width, radius)
}

/// The halftone at a fragment from its interpolated clip position `screen` (the
/// chapter's `screenPos`): the normalized screen position, rotated by `angle`
/// ([`rotate_uv`]), through [`halftone`]. The whole screen-space phase sits in this one
/// function so a target with reduced precision can keep it at full precision as a
/// unit: at 80 cells per screen, half precision would misplace a 1080p dot by a pixel.
#[shader]
pub fn screen_halftone(screen: Vec4, angle: f32, repeat_rate: f32, dot_size: f32) -> f32 {
    let uv = rotate_uv(screen.xy() / screen.w * 0.5 + 0.5, angle);
    halftone(repeat_rate, dot_size, uv)
}

/// One channel of soft light: `blend` (the shading layer) lightens or darkens `base`.
#[shader]
pub fn softlight_channel(blend: f32, base: f32) -> f32 {
    if blend <= 0.5 {
        2.0 * base * blend + base * base * (1.0 - 2.0 * blend)
    } else {
        2.0 * base * (1.0 - blend) + sqrt(base) * (2.0 * blend - 1.0)
    }
}

/// The standard ("Photoshop") soft-light blend of `blend` over `base`, per channel;
/// argument order as the chapter's `Softlight(htColor, diffuseMap)`.
#[shader]
pub fn softlight(blend: Vec3, base: Vec3) -> Vec3 {
    vec3(
        softlight_channel(blend.x, base.x),
        softlight_channel(blend.y, base.y),
        softlight_channel(blend.z, base.z),
    )
}

/// Rotates a normalized screen position by `angle` radians (counter-clockwise) about
/// the screen centre (0.5, 0.5), so the pattern turns in place.
#[shader]
pub fn rotate_uv(uv: Vec2, angle: f32) -> Vec2 {
    let c = cos(angle);
    let s = sin(angle);
    let p = uv - 0.5;
    vec2(c * p.x - s * p.y, s * p.x + c * p.y) + 0.5
}

/// The light-ramp lookup at `(n_dot_l, 0)`: the red channel of the ramp texture.
/// `nearest` should be a nearest, clamped sampler so the ramp's steps stay hard. (The
/// parameter is not called `ramp_sampler` so that it does not take the name of the
/// program's sampler binding: naga's writers give every name one meaning per file, and
/// would rename the binding.)
#[shader]
pub fn ramp_sample(ramp: &Texture2d, nearest: &Sampler, n_dot_l: f32) -> f32 {
    sample(ramp, nearest, vec2(n_dot_l, 0.0)).x
}

/// The ramp lookup at an explicit level, for stages without derivatives.
#[shader]
pub fn ramp_sample_level(ramp: &Texture2d, nearest: &Sampler, n_dot_l: f32) -> f32 {
    sample_level(ramp, nearest, vec2(n_dot_l, 0.0), 0.0).x
}

/// How far the outline hull pushes a vertex along its averaged normal: the threshold
/// map's value scaled, then clamped to `[min_offset, max_offset]`.
#[shader]
pub fn outline_width(thickness: f32, scale: f32, min_offset: f32, max_offset: f32) -> f32 {
    clamp(thickness * scale, min_offset, max_offset)
}

/// The chapter's camera-distance fade, `smoothstep(max_fade, min_fade, dist)`: 1 near
/// the camera, 0 beyond `max_fade` (edges reversed as the chapter writes them).
#[shader]
pub fn camera_fade(dist: f32, min_fade: f32, max_fade: f32) -> f32 {
    smoothstep(max_fade, min_fade, dist)
}

/// Linear to display colour: `pow(c, 1 / 2.2)` per channel.
#[shader]
pub fn gamma_convert(c: Vec3) -> Vec3 {
    pow(c, Vec3::splat(1.0 / 2.2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn halftone_is_one_at_a_dot_centre_and_zero_at_a_cell_corner() {
        // Cells of 0.1: centre (0.05, 0.05); radius 0.05 * 0.8 = 0.04. A scalar call has
        // zero derivatives, so the edge is hard.
        assert_eq!(halftone(10.0, 0.8, Vec2::new(0.05, 0.05)), 1.0);
        assert_eq!(halftone(10.0, 0.8, Vec2::new(0.0, 0.0)), 0.0);
        // |uv| and the truncated remainder: (-0.15, 0.25) lies at (0.05, 0.05) of its cell.
        assert_eq!(halftone(10.0, 0.8, Vec2::new(-0.15, 0.25)), 1.0);
        // Just outside the radius: distance 0.045 > 0.04.
        assert_eq!(halftone(10.0, 0.8, Vec2::new(0.095, 0.05)), 0.0);
    }

    #[test]
    fn halftone_on_a_quad_is_smooth_across_the_dot_edge() {
        // Four pixels 0.001 apart straddling the edge of a dot of radius 0.04.
        let x = Lanes::<f32>::from([0.0895, 0.0905, 0.0895, 0.0905]);
        let y = Lanes::<f32>::from([0.05, 0.05, 0.051, 0.051]);
        let uv = Vec2x4 { x, y };
        let h: [f32; 4] = halftone::quad(10.0, 0.8, uv).into();
        assert!(h.iter().all(|&v| v > 0.0 && v < 1.0), "{h:?}");
        // Farther from the centre is darker (less dot).
        assert!(h[1] < h[0], "{h:?}");
    }

    #[test]
    fn softlight_at_the_three_anchor_blends() {
        let base = Vec3::new(0.25, 0.5, 0.81);
        // b = 0.5 leaves the base unchanged, b = 0 squares it, b = 1 takes its root.
        assert!(
            (softlight(Vec3::splat(0.5), base) - base)
                .abs()
                .max_element()
                < 1e-7
        );
        assert!(
            (softlight(Vec3::ZERO, base) - base * base)
                .abs()
                .max_element()
                < 1e-7
        );
        let root = Vec3::new(0.5, 0.5f32.sqrt(), 0.9);
        assert!((softlight(Vec3::ONE, base) - root).abs().max_element() < 1e-6);
        // The chapter's printed sign goes negative where the standard formula does not.
        assert!(paper::softlight(Vec3::ZERO, base).x < 0.0);
        assert_eq!(
            paper::softlight(Vec3::ONE, base),
            softlight(Vec3::ONE, base)
        );
    }

    #[test]
    fn rotate_uv_turns_about_the_screen_centre() {
        let r = rotate_uv(Vec2::new(1.0, 0.5), std::f32::consts::FRAC_PI_2);
        assert!((r - Vec2::new(0.5, 1.0)).length() < 1e-6, "{r}");
        assert_eq!(rotate_uv(Vec2::new(0.5, 0.5), 1.3), Vec2::new(0.5, 0.5));
    }

    #[test]
    fn outline_width_clamps_the_scaled_threshold() {
        assert_eq!(outline_width(0.5, 0.1, 0.01, 0.2), 0.05);
        assert_eq!(outline_width(0.0, 0.1, 0.01, 0.2), 0.01);
        assert_eq!(outline_width(10.0, 0.1, 0.01, 0.2), 0.2);
    }

    #[test]
    fn camera_fade_is_one_near_zero_far_and_half_between() {
        assert_eq!(camera_fade(2.0, 5.0, 15.0), 1.0);
        assert_eq!(camera_fade(20.0, 5.0, 15.0), 0.0);
        assert_eq!(camera_fade(10.0, 5.0, 15.0), 0.5);
    }

    #[test]
    fn gamma_convert_is_the_inverse_2_2_power() {
        let c = gamma_convert(Vec3::new(0.0, 0.5, 1.0));
        assert_eq!(c.x, 0.0);
        assert!((c.y - 0.5f32.powf(1.0 / 2.2)).abs() < 1e-7);
        assert_eq!(c.z, 1.0);
    }

    #[test]
    fn ramp_sample_reads_the_step_under_n_dot_l() {
        // A three-step ramp, one row: dark, mid, bright.
        let steps = [40u8, 128, 230];
        let ramp = Texture2d::from_fn(3, 1, ColorSpace::Linear, |x, _| {
            let v = steps[x as usize];
            [v, v, v, 255]
        })
        .expect("ramp");
        let nearest = Sampler::nearest_clamp();
        assert_eq!(ramp_sample(&ramp, &nearest, 0.1), 40.0 / 255.0);
        assert_eq!(ramp_sample(&ramp, &nearest, 0.5), 128.0 / 255.0);
        assert_eq!(ramp_sample(&ramp, &nearest, 1.0), 230.0 / 255.0);
        assert_eq!(ramp_sample_level(&ramp, &nearest, 0.5), 128.0 / 255.0);
    }
}
