//! Other forms of two steps of the technique, each a drop-in replacement for the
//! default function with the same inputs: how the halftone dot's edge is anti-aliased
//! (the default is [`super::screen_halftone()`]), and which curve encodes the display
//! colour (the default is [`super::gamma_convert()`]). `toon accuracy` measures what each
//! gain in accuracy costs (`docs/accuracy.md`), and `program::numerics::Numerics` picks
//! one of each when the program is built.
//!
//! Every form here is as stable as the default (`docs/numerics.md`): it shares the
//! default's cell distance, radius, edge and gate ([`super::halftone_cell_distance()`]
//! and the rest), or clamps its operand first.

use super::{halftone_cell_distance, halftone_edge, halftone_gate, halftone_radius, halftone_uv};
use crate::dsl::*;

/// The halftone with a hard edge: 1 where the cell distance is within the radius, else
/// 0. No derivatives, and the most aliasing.
#[shader(highp)]
pub fn screen_halftone_step(screen: Vec4, angle: f32, repeat_rate: f32, dot_size: f32) -> f32 {
    let uv = halftone_uv(screen, angle);
    let inside = step(
        halftone_cell_distance(repeat_rate, uv),
        halftone_radius(dot_size),
    );
    halftone_gate(repeat_rate, dot_size, inside)
}

/// The halftone anti-aliased over `fwidth(dist) = |ddx| + |ddy|`, which never vanishes
/// where the distance changes (unlike the chapter's difference of derivatives), but
/// is up to 1.41 times the gradient length, along the diagonals.
#[shader(highp)]
pub fn screen_halftone_fwidth(screen: Vec4, angle: f32, repeat_rate: f32, dot_size: f32) -> f32 {
    let uv = halftone_uv(screen, angle);
    let dist = halftone_cell_distance(repeat_rate, uv);
    let h = halftone_edge(dist, fwidth(dist), halftone_radius(dot_size));
    halftone_gate(repeat_rate, dot_size, h)
}

/// The halftone anti-aliased over the chapter's width `length(ddx(dist) - ddy(dist))`
/// (Listing 3.1, kept stable: the width is floored at [`super::MIN_WIDTH`]). The
/// difference vanishes on the 45° diagonal through every dot centre, where `ddx(dist)
/// == ddy(dist)`, so the edge is hard there.
#[shader(highp)]
pub fn screen_halftone_difference(
    screen: Vec4,
    angle: f32,
    repeat_rate: f32,
    dot_size: f32,
) -> f32 {
    let uv = halftone_uv(screen, angle);
    let dist = halftone_cell_distance(repeat_rate, uv);
    let width = length(ddx(dist) - ddy(dist));
    let h = halftone_edge(dist, width, halftone_radius(dot_size));
    halftone_gate(repeat_rate, dot_size, h)
}

/// The halftone anti-aliased by `smoothstep` over the gradient length
/// `length(vec2(ddx, ddy))`: the chapter's edge with the default's width, spread over
/// two widths, where the default ramps over one.
#[shader(highp)]
pub fn screen_halftone_gradient(screen: Vec4, angle: f32, repeat_rate: f32, dot_size: f32) -> f32 {
    let uv = halftone_uv(screen, angle);
    let dist = halftone_cell_distance(repeat_rate, uv);
    let width = length(vec2(ddx(dist), ddy(dist)));
    let h = halftone_edge(dist, width, halftone_radius(dot_size));
    halftone_gate(repeat_rate, dot_size, h)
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
#[shader(highp)]
pub fn screen_halftone_4x(screen: Vec4, angle: f32, repeat_rate: f32, dot_size: f32) -> f32 {
    let uv = halftone_uv(screen, angle);
    let radius = halftone_radius(dot_size);
    let h = halftone_step_2x2(repeat_rate, radius, uv, ddx(uv), ddy(uv), 0.5);
    halftone_gate(repeat_rate, dot_size, h)
}

/// The halftone supersampled at a 4x4 grid inside the pixel (at ±1/8 and ±3/8 pixel):
/// four 2x2 grids, a quarter pixel apart, each [`halftone_step_2x2()`].
#[shader(highp)]
pub fn screen_halftone_16x(screen: Vec4, angle: f32, repeat_rate: f32, dot_size: f32) -> f32 {
    let uv = halftone_uv(screen, angle);
    let radius = halftone_radius(dot_size);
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
    halftone_gate(repeat_rate, dot_size, (a + b + c + d) * 0.25)
}

/// One channel of the exact sRGB encoding (IEC 61966-2-1) of a channel already in
/// [0, 1]: linear below 0.0031308, `1.055 x^(1/2.4) - 0.055` above.
#[shader]
pub fn srgb_encode_channel(x: f32) -> f32 {
    if x <= 0.0031308 {
        12.92 * x
    } else {
        1.055 * pow(x, 1.0 / 2.4) - 0.055
    }
}

/// Linear to display colour through the exact sRGB curve, per channel, each channel
/// kept in [0, 1] first as [`super::gamma_convert()`] does.
#[shader]
pub fn gamma_srgb(c: Vec3) -> Vec3 {
    let k = saturate_stable_vec3(c);
    vec3(
        srgb_encode_channel(k.x),
        srgb_encode_channel(k.y),
        srgb_encode_channel(k.z),
    )
}

/// Linear to display colour as `sqrt(c)`: gamma 2.0 instead of 2.2, one instruction
/// instead of `exp2(log2(c) / 2.2)`. Each channel is kept in [0, 1] first.
#[shader]
pub fn gamma_sqrt(c: Vec3) -> Vec3 {
    sqrt(saturate_stable_vec3(c))
}
