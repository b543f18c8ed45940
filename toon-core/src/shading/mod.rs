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
#[shader]
pub fn ramp_sample(ramp: &Texture2d, ramp_sampler: &Sampler, n_dot_l: f32) -> f32 {
    sample(ramp, ramp_sampler, vec2(n_dot_l, 0.0)).x
}

/// The ramp lookup at an explicit level, for stages without derivatives.
#[shader]
pub fn ramp_sample_level(ramp: &Texture2d, ramp_sampler: &Sampler, n_dot_l: f32) -> f32 {
    sample_level(ramp, ramp_sampler, vec2(n_dot_l, 0.0), 0.0).x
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
