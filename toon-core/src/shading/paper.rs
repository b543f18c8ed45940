//! The chapter's formulas exactly as printed, errata included, kept for comparison with
//! the corrected and stable defaults in [`crate::shading`]. Each has the signature of
//! its default, so either can be called in its place.
//!
//! These forms are literal on purpose, and so they break where the chapter's
//! arithmetic does (`docs/numerics.md` lists each case and the test that shows it):
//! NaN from `sqrt` of a slightly negative base, from `0 / 0` and from infinite inputs;
//! `smoothstep` with reversed or equal edges, undefined in GLSL, SPIR-V and MSL;
//! `sin`/`cos` of angles outside [-pi, pi], where GPUs promise no accuracy; `pow(0, 0)`
//! (0 on llvmpipe, 1 on the CPU); `clamp` of NaN (implementation-defined).

use crate::dsl::*;

/// One channel of soft light as the chapter prints it: `2ab - a²(1 - 2b)` for
/// `b <= 0.5` (the minus sign is an erratum: it goes negative for dark blends).
#[shader]
pub fn softlight_channel(blend: f32, base: f32) -> f32 {
    if blend <= 0.5 {
        2.0 * base * blend - base * base * (1.0 - 2.0 * blend)
    } else {
        2.0 * base * (1.0 - blend) + sqrt(base) * (2.0 * blend - 1.0)
    }
}

/// Soft light with the chapter's printed sign, per channel.
#[shader]
pub fn softlight(blend: Vec3, base: Vec3) -> Vec3 {
    vec3(
        softlight_channel(blend.x, base.x),
        softlight_channel(blend.y, base.y),
        softlight_channel(blend.z, base.z),
    )
}

/// Listing 3.1's dot pattern as printed: `size = 1 / RepeatRate`, the truncated
/// remainder `fmod(abs(uv), cell)` as the cell phase, `dist = length(local - center)`,
/// `radius = center.x * DotSize`, the width `length(ddx(dist) - ddy(dist))` and
/// `smoothstep(dist - width, dist + width, radius)`.
///
/// The width is exactly 0 in flat quads and on the 45° diagonal through every dot
/// centre (where `ddx(dist) == ddy(dist)`), so `smoothstep` gets equal edges there,
/// which only WGSL defines; a zero, negative or NaN rate or an infinite `uv` makes the
/// remainder NaN.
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

/// The halftone at a fragment from its clip position `screen`, with the literal
/// [`rotate_uv()`] and [`halftone()`]: `w == 0` gives NaN.
#[shader(highp)]
pub fn screen_halftone(screen: Vec4, angle: f32, repeat_rate: f32, dot_size: f32) -> f32 {
    let uv = rotate_uv(screen.xy() / screen.w * 0.5 + 0.5, angle);
    halftone(repeat_rate, dot_size, uv)
}

/// `RotateUV` as toon reads it (the chapter gives neither centre nor unit): `angle`
/// radians counter-clockwise about (0.5, 0.5), with `cos`/`sin` of the angle as given,
/// which GPUs compute accurately only inside [-pi, pi].
#[shader]
pub fn rotate_uv(uv: Vec2, angle: f32) -> Vec2 {
    let c = cos(angle);
    let s = sin(angle);
    let p = uv - 0.5;
    vec2(c * p.x - s * p.y, s * p.x + c * p.y) + 0.5
}

/// `ramp(NdL, 0).r`: the coordinate as given, so a NaN `n_dot_l` reaches the sampler
/// and `n_dot_l = 1` reads the first texel through a repeating sampler.
#[shader]
pub fn ramp_sample(ramp: &Texture2d, nearest: &Sampler, n_dot_l: f32) -> f32 {
    sample(ramp, nearest, vec2(n_dot_l, 0.0)).x
}

/// [`ramp_sample()`] at level 0, for stages without derivatives.
#[shader]
pub fn ramp_sample_level(ramp: &Texture2d, nearest: &Sampler, n_dot_l: f32) -> f32 {
    sample_level(ramp, nearest, vec2(n_dot_l, 0.0), 0.0).x
}

/// `clamp(thickness * _OutlineScale, _OutlineMinOffset, _OutlineMaxOffset)`: `clamp` of
/// a NaN product is implementation-defined in WGSL and undefined in SPIR-V, as is
/// `min_offset > max_offset` in SPIR-V.
#[shader]
pub fn outline_width(thickness: f32, scale: f32, min_offset: f32, max_offset: f32) -> f32 {
    clamp(thickness * scale, min_offset, max_offset)
}

/// `smoothstep(_MaxFade, _MinFade, camDist)`, reversed edges as printed: defined in
/// WGSL (the mirrored curve), undefined in GLSL, SPIR-V and MSL; equal fades divide
/// 0 by 0 at `dist == min_fade`.
#[shader]
pub fn camera_fade(dist: f32, min_fade: f32, max_fade: f32) -> f32 {
    smoothstep(max_fade, min_fade, dist)
}

/// `gammaConvert` as toon reads it: `pow(c, 1 / 2.2)` per channel, NaN for a negative
/// channel, +Inf for an infinite one, and subnormal channels computed differently by a
/// GPU that flushes them.
#[shader]
pub fn gamma_convert(c: Vec3) -> Vec3 {
    pow(c, Vec3::splat(1.0 / 2.2))
}
