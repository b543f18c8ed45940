//! The forms the toon pass computes where the host's contracts, or what follows in the
//! program, already keep a value finite: the same maths as [`crate::shading`], without
//! the guards a direct caller needs.
//!
//! A `shading` function is stable for *every* input, because nothing is known of its
//! caller. Inside the program more is known: the host keeps every uniform member in its
//! declared range (`program::interface`), binds the samplers `interface.json` names,
//! and [`halftone()`], [`camera_fade()`] and [`gamma_convert()`] are stable for any
//! input, so a guard in front of them that only keeps a value finite is paid twice.
//! Each function says which guard it leaves out and what covers for it; the program's
//! output stays finite and in range for every input (`docs/numerics.md`, "What the
//! program relies on").

use crate::dsl::*;
use crate::shading::*;

/// The camera distance for [`camera_fade()`]: plain `length`, +Inf where the squared
/// sum overflows and NaN for a NaN position, both of which [`camera_fade()`] takes (0
/// and 1). Kept at full precision, where `mediump` would overflow past 256 units.
#[shader(highp)]
pub fn fade_distance(world: Vec3, camera: Vec3) -> f32 {
    length(world - camera)
}

/// The halftone pattern's coordinates, as [`halftone_uv()`] computes them, without
/// [`rotate_uv()`]'s two guards: the host keeps the angle in [-pi, pi] (`Material`'s
/// `ht_pattern_angle` is declared `wrap`), where `cos` and `sin` are accurate on every
/// target, and a NaN or infinite position (`screen.w == 0`) reaches [`halftone()`],
/// which counts NaN as 0 cells and infinity as [`MAX_CELLS`].
#[shader(highp)]
pub fn pattern_uv(screen: Vec4, angle: f32) -> Vec2 {
    // The normalized position less the rotation centre, (xy / w * 0.5 + 0.5) - 0.5,
    // without the round trip through 0.5.
    let p = screen.xy() * (0.5 / screen.w);
    let c = cos(angle);
    let s = sin(angle);
    vec2(c * p.x - s * p.y, s * p.x + c * p.y) + 0.5
}

/// [`screen_halftone()`] on [`pattern_uv()`]: the same dots for every angle the host
/// uploads, finite and in [0, 1] for every `screen`. Kept at full precision as a unit.
#[shader(highp)]
pub fn pattern(screen: Vec4, angle: f32, repeat_rate: f32, dot_size: f32) -> f32 {
    halftone(repeat_rate, dot_size, pattern_uv(screen, angle))
}

/// [`softlight()`] for a `blend` that is finite and within rounding of [0, 1]: the
/// program's is a mix of the ramp texel, the contract's `ht_color` and factors in
/// [0, 1]. Both branches are finite there, so neither the guard on `blend` nor the
/// final clamp is needed: the result lies within rounding of [0, 1], and
/// [`gamma_convert()`] clamps what follows. The base is still kept in [0, 1] (for
/// `sqrt`); for the program's texel that guard is left out by the build.
#[shader]
pub fn softlight_over(blend: Vec3, base: Vec3) -> Vec3 {
    // softlight()'s two branches, chosen per component, as there.
    let a = saturate_stable_vec3(base);
    let dark = 2.0 * a * blend + a * a * (1.0 - 2.0 * blend);
    let light = 2.0 * a * (1.0 - blend) + sqrt(a) * (2.0 * blend - 1.0);
    select(light, dark, less_than_equal(blend, 0.5))
}

/// [`gamma_convert()`] of a colour the program knows is finite and not negative (soft
/// light within rounding of [0, 1] plus non-negative emission): only the clamp to 1 is
/// kept, since `pow` of a base in [0, 1] with a positive exponent is defined on every
/// target. A subnormal channel gives at most 5e-18, which any 8- or 16-bit target
/// stores as 0 whether the GPU flushes it or not.
#[shader]
pub fn display(c: Vec3) -> Vec3 {
    min(pow(min(c, Vec3::ONE), Vec3::splat(1.0 / 2.2)), Vec3::ONE)
}
