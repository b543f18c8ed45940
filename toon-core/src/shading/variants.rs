//! Other forms of two steps of the technique, each a drop-in replacement for the
//! default function with the same inputs: how the halftone dot's edge is anti-aliased,
//! and which curve encodes the display colour. They are the axes along which
//! `toon accuracy` measures what each gain in accuracy costs (`docs/numerics.md`), and
//! `program::numerics::Numerics` picks one of each when the program is built.
//!
//! The default forms are [`super::screen_halftone`] (the chapter's
//! `length(ddx(dist) - ddy(dist))` width) and [`super::gamma_convert`] (`pow(c, 1/2.2)`).

use super::rotate_uv;
use crate::dsl::*;

/// The rotated normalized screen position of a fragment, from its interpolated clip
/// position: the halftone pattern's coordinates, as in [`super::screen_halftone`].
#[shader]
pub fn halftone_uv(screen: Vec4, angle: f32) -> Vec2 {
    rotate_uv(screen.xy() / screen.w * 0.5 + 0.5, angle)
}

/// Distance from `uv` to the centre of its halftone cell (cells `1 / repeat_rate` on
/// a side, WGSL's truncated remainder of `|uv|`), as in [`super::halftone`].
#[shader]
pub fn halftone_cell_distance(repeat_rate: f32, uv: Vec2) -> f32 {
    let size = 1.0 / repeat_rate;
    let cell = vec2(size, size);
    let center = cell * 0.5;
    let local = fmod(abs(uv), cell);
    length(local - center)
}

/// The dot radius: `dot_size` times half a cell, as in [`super::halftone`].
#[shader]
pub fn halftone_radius(repeat_rate: f32, dot_size: f32) -> f32 {
    let size = 1.0 / repeat_rate;
    size * 0.5 * dot_size
}

/// The dot's edge anti-aliased over `width` either side of the radius, as the chapter
/// writes it: `smoothstep(dist - width, dist + width, radius)`.
#[shader]
pub fn halftone_edge(dist: f32, width: f32, radius: f32) -> f32 {
    smoothstep(dist - width, dist + width, radius)
}

/// The halftone with a hard edge: 1 where the cell distance is within the radius, else
/// 0. No derivatives, and the most aliasing.
#[shader]
pub fn screen_halftone_step(screen: Vec4, angle: f32, repeat_rate: f32, dot_size: f32) -> f32 {
    let uv = halftone_uv(screen, angle);
    step(
        halftone_cell_distance(repeat_rate, uv),
        halftone_radius(repeat_rate, dot_size),
    )
}

/// The halftone anti-aliased over `fwidth(dist) = |ddx| + |ddy|`, which never vanishes
/// where the distance changes (unlike the chapter's difference of derivatives).
#[shader]
pub fn screen_halftone_fwidth(screen: Vec4, angle: f32, repeat_rate: f32, dot_size: f32) -> f32 {
    let uv = halftone_uv(screen, angle);
    let dist = halftone_cell_distance(repeat_rate, uv);
    halftone_edge(dist, fwidth(dist), halftone_radius(repeat_rate, dot_size))
}

/// The halftone anti-aliased over the gradient length `length(vec2(ddx, ddy))`: the
/// distance's change per pixel in the steepest direction, the same in every direction.
#[shader]
pub fn screen_halftone_gradient(screen: Vec4, angle: f32, repeat_rate: f32, dot_size: f32) -> f32 {
    let uv = halftone_uv(screen, angle);
    let dist = halftone_cell_distance(repeat_rate, uv);
    let width = length(vec2(ddx(dist), ddy(dist)));
    halftone_edge(dist, width, halftone_radius(repeat_rate, dot_size))
}

/// The mean of the hard-edged halftone at four points of a 2x2 grid centred on `uv`,
/// `spacing` pixels apart, where `du_dx` and `du_dy` are `uv`'s change per pixel.
#[shader]
pub fn halftone_step_2x2(
    repeat_rate: f32,
    radius: f32,
    uv: Vec2,
    du_dx: Vec2,
    du_dy: Vec2,
    spacing: f32,
) -> f32 {
    let h = spacing * 0.5;
    let a = step(
        halftone_cell_distance(repeat_rate, uv - du_dx * h - du_dy * h),
        radius,
    );
    let b = step(
        halftone_cell_distance(repeat_rate, uv + du_dx * h - du_dy * h),
        radius,
    );
    let c = step(
        halftone_cell_distance(repeat_rate, uv - du_dx * h + du_dy * h),
        radius,
    );
    let d = step(
        halftone_cell_distance(repeat_rate, uv + du_dx * h + du_dy * h),
        radius,
    );
    (a + b + c + d) * 0.25
}

/// The halftone supersampled: the hard edge at a 2x2 grid of points inside the pixel
/// (at ±1/4 pixel), averaged. The pixel's footprint in pattern space comes from the
/// derivatives of the pattern coordinates.
#[shader]
pub fn screen_halftone_4x(screen: Vec4, angle: f32, repeat_rate: f32, dot_size: f32) -> f32 {
    let uv = halftone_uv(screen, angle);
    let radius = halftone_radius(repeat_rate, dot_size);
    halftone_step_2x2(repeat_rate, radius, uv, ddx(uv), ddy(uv), 0.5)
}

/// The halftone supersampled at a 4x4 grid inside the pixel (at ±1/8 and ±3/8 pixel):
/// four 2x2 grids, a quarter pixel apart, each [`halftone_step_2x2`].
#[shader]
pub fn screen_halftone_16x(screen: Vec4, angle: f32, repeat_rate: f32, dot_size: f32) -> f32 {
    let uv = halftone_uv(screen, angle);
    let radius = halftone_radius(repeat_rate, dot_size);
    let dx = ddx(uv);
    let dy = ddy(uv);
    let a = halftone_step_2x2(
        repeat_rate,
        radius,
        uv - dx * 0.25 - dy * 0.25,
        dx,
        dy,
        0.25,
    );
    let b = halftone_step_2x2(
        repeat_rate,
        radius,
        uv + dx * 0.25 - dy * 0.25,
        dx,
        dy,
        0.25,
    );
    let c = halftone_step_2x2(
        repeat_rate,
        radius,
        uv - dx * 0.25 + dy * 0.25,
        dx,
        dy,
        0.25,
    );
    let d = halftone_step_2x2(
        repeat_rate,
        radius,
        uv + dx * 0.25 + dy * 0.25,
        dx,
        dy,
        0.25,
    );
    (a + b + c + d) * 0.25
}

/// One channel of the exact sRGB encoding (IEC 61966-2-1): linear below 0.0031308,
/// `1.055 x^(1/2.4) - 0.055` above.
#[shader]
pub fn srgb_encode_channel(x: f32) -> f32 {
    if x <= 0.0031308 {
        12.92 * x
    } else {
        1.055 * pow(x, 1.0 / 2.4) - 0.055
    }
}

/// Linear to display colour through the exact sRGB curve, per channel.
#[shader]
pub fn gamma_srgb(c: Vec3) -> Vec3 {
    vec3(
        srgb_encode_channel(c.x),
        srgb_encode_channel(c.y),
        srgb_encode_channel(c.z),
    )
}

/// Linear to display colour as `sqrt(c)`: gamma 2.0 instead of 2.2, one instruction
/// instead of `exp2(log2(c) / 2.2)`. Negative channels read as 0.
#[shader]
pub fn gamma_sqrt(c: Vec3) -> Vec3 {
    sqrt(max(c, Vec3::ZERO))
}
