//! The technique of "Mobile Toon Shading" (GPU Pro 7, ch. 3), written once as DSL
//! functions: each runs on the CPU as it stands, on 2x2 quads through `::quad`, and on
//! every GPU target through `::ir`.
//!
//! Every function here is *stable*: for every input, NaN, ±Inf, zero and negative rates
//! and sizes included, it returns a finite value in the range its documentation gives,
//! and says what it returns for those. The guards are written in the DSL (with the
//! helpers of [`crate::dsl::stable`]), so every target computes the same stable thing.
//! The chapter's literal forms, with the same signatures, are in [`paper`]; other
//! anti-aliasing and gamma forms are in [`variants`].
//!
//! Where the chapter is ambiguous (the soft-light sign, the centre and unit of
//! [`rotate_uv()`], what [`gamma_convert()`] is, the reversed edges of [`camera_fade()`]),
//! `docs/technique.md` says what toon does; `docs/numerics.md` catalogues the hard
//! cases, what each target does with them, and where the literal forms break.

pub mod paper;
pub mod variants;

use crate::dsl::*;

/// The largest cell phase kept, in cells: from 2^23 on every f32 is an integer, so the
/// phase within a cell is 0 anyway; the cap only turns +Inf into a finite value.
pub const MAX_CELLS: f32 = 8_388_608.0;

/// The narrowest anti-aliasing width of the halftone, in cells: 2^-10.
///
/// Where the distance is flat across a quad the width is 0; the floor keeps the edge
/// defined there, and hard (it is below a pixel for cells up to 1024 pixels wide).
// Every width form is exactly 0 in flat quads, the chapter's `length(ddx(dist) -
// ddy(dist))` also on the 45° diagonal through every dot centre: the default would
// divide by it, and `smoothstep` with equal edges is undefined in GLSL, SPIR-V and MSL.
// 2^-10 of a cell keeps `dist - width < dist + width` with room to spare: the distance
// is at most 0.71 cell, where an f32's step is 2^-24 and even a half float's is 2^-11.
// Below a pixel for cells up to 1024 pixels wide, so the edge stays as hard as the
// chapter's where the width is 0 (docs/numerics.md, "smoothstep with equal or reversed
// edges").
pub const MIN_WIDTH: f32 = 1.0 / 1024.0;

/// The largest dot size kept: a dot of radius one cell covers the whole cell (its
/// corners are 0.71 cell from the centre).
pub const MAX_DOT_SIZE: f32 = 2.0;

/// The largest |uv| component [`rotate_uv()`] keeps (2^24): rotated, it stays far from
/// f32 overflow; [`halftone()`] caps the phase at [`MAX_CELLS`] anyway.
pub const MAX_UV: f32 = 16_777_216.0;

/// 1 / (2 pi), for angles in turns.
const INV_TAU: f32 = 1.0 / std::f32::consts::TAU;

/// 2 pi.
const TAU: f32 = std::f32::consts::TAU;

/// Listing 3.1's dot pattern: 1 inside a dot, 0 outside, and between them the share of
/// the pixel inside the dot's edge.
///
/// `uv` is the rotated normalized screen position; `repeat_rate` is cells per unit of
/// `uv`; `dot_size` scales the dot radius relative to half a cell. The edge is the
/// pixel's coverage over the gradient length of the cell distance, not the chapter's
/// `smoothstep` (see `docs/technique.md`, "The halftone's edge").
///
/// Always finite, in [0, 1]:
/// - a `repeat_rate` or `dot_size` that is 0, negative or NaN gives 0 (no dots);
/// - `dot_size` above [`MAX_DOT_SIZE`] (or +Inf) counts as [`MAX_DOT_SIZE`], a full
///   cell;
/// - a NaN `uv` component counts as 0, an infinite one (or an infinite rate) puts the
///   phase at [`MAX_CELLS`]; from 2^23 cells on every phase is 0, and from about 2^16
///   cells the phase is quantised visibly (2^-7 cell);
/// - where the distance is flat across the quad (a scalar call included) the width is
///   [`MIN_WIDTH`] and the edge is hard.
#[shader]
pub fn halftone(repeat_rate: f32, dot_size: f32, uv: Vec2) -> f32 {
    let dist = halftone_cell_distance(repeat_rate, uv);
    let width = max(length(vec2(ddx(dist), ddy(dist))), MIN_WIDTH);
    let coverage = saturate((halftone_radius(dot_size) - dist) / width + 0.5);
    halftone_gate(repeat_rate, dot_size, coverage)
}

/// The distance from `uv` to the centre of its halftone cell, in cells (the part of
/// [`halftone()`] every anti-aliasing form shares): the phase `fract(|uv| * repeat_rate)`
/// with each product kept in [0, [`MAX_CELLS`]] (NaN as 0), its distance from 0.5.
/// Always in [0, 0.71].
#[shader]
pub fn halftone_cell_distance(repeat_rate: f32, uv: Vec2) -> f32 {
    // `clamp_stable(x, 0, MAX_CELLS)` per component, as one vector `select` and `min`.
    let scaled = abs(uv) * repeat_rate;
    let cells = min(
        select(Vec2::ZERO, scaled, greater_than(scaled, 0.0)),
        Vec2::splat(MAX_CELLS),
    );
    length(fract(cells) - 0.5)
}

/// The dot radius in cells: half a cell times `dot_size`, kept in [0,
/// [`MAX_DOT_SIZE`]] (NaN as 0).
#[shader]
pub fn halftone_radius(dot_size: f32) -> f32 {
    0.5 * clamp_stable(dot_size, 0.0, MAX_DOT_SIZE)
}

/// The dot's edge anti-aliased over `width` (at least [`MIN_WIDTH`]) either side of the
/// radius: `smoothstep(dist - width, dist + width, radius)`, in [0, 1].
#[shader]
pub fn halftone_edge(dist: f32, width: f32, radius: f32) -> f32 {
    let w = max(width, MIN_WIDTH);
    saturate(smoothstep(dist - w, dist + w, radius))
}

/// `h` where the pattern has dots (a positive `repeat_rate` and `dot_size`), else 0:
/// the last step of every anti-aliasing form.
#[shader]
pub fn halftone_gate(repeat_rate: f32, dot_size: f32, h: f32) -> f32 {
    select(0.0, h, repeat_rate > 0.0 && dot_size > 0.0)
}

/// The rotated normalized screen position of a fragment from its interpolated clip
/// position: the halftone pattern's coordinates ([`rotate_uv()`] keeps them finite).
#[shader]
pub fn halftone_uv(screen: Vec4, angle: f32) -> Vec2 {
    rotate_uv(screen.xy() / screen.w * 0.5 + 0.5, angle)
}

/// The halftone at a fragment from its interpolated clip position `screen` (the
/// chapter's `screenPos`): the normalized screen position, rotated by `angle`
/// ([`rotate_uv()`]), through [`halftone()`]. Kept at full precision as a unit where a
/// target reduces precision (`docs/numerics.md`, "Half precision").
///
/// Always finite, in [0, 1]: `screen.w == 0` (or any NaN or infinite component) makes
/// the position NaN or infinite, which [`rotate_uv()`] keeps finite.
// The whole screen-space phase sits in this one function so that a target with reduced
// precision can keep it at full precision: at 80 cells per screen, half precision would
// misplace a 1080p dot by a pixel.
#[shader(highp)]
pub fn screen_halftone(screen: Vec4, angle: f32, repeat_rate: f32, dot_size: f32) -> f32 {
    halftone(repeat_rate, dot_size, halftone_uv(screen, angle))
}

/// One channel of soft light: `blend` (the shading layer) lightens or darkens `base`.
///
/// Both operands are kept in [0, 1] first ([`saturate_stable()`]: NaN, negative and
/// subnormal values count as 0, values above 1 and +Inf as 1), so a base just below 0
/// gives 0 where the chapter's `sqrt(base)` is NaN. The result is in [0, 1].
#[shader]
pub fn softlight_channel(blend: f32, base: f32) -> f32 {
    let b = saturate_stable(blend);
    let a = saturate_stable(base);
    let r = if b <= 0.5 {
        2.0 * a * b + a * a * (1.0 - 2.0 * b)
    } else {
        2.0 * a * (1.0 - b) + sqrt(a) * (2.0 * b - 1.0)
    };
    saturate(r)
}

/// The standard ("Photoshop") soft-light blend of `blend` over `base`, per channel;
/// argument order as the chapter's `Softlight(htColor, diffuseMap)`. Each channel is
/// [`softlight_channel()`]'s, bit for bit, in [0, 1] for every input.
#[shader]
pub fn softlight(blend: Vec3, base: Vec3) -> Vec3 {
    // Written on whole vectors (a componentwise `select` between the two branches rather
    // than an `if` per channel), so a GPU computes the three channels in vector
    // instructions: both branches are finite for operands in [0, 1], and at `b = 0.5`
    // they agree.
    let b = saturate_stable_vec3(blend);
    let a = saturate_stable_vec3(base);
    let dark = 2.0 * a * b + a * a * (1.0 - 2.0 * b);
    let light = 2.0 * a * (1.0 - b) + sqrt(a) * (2.0 * b - 1.0);
    saturate(select(light, dark, less_than_equal(b, 0.5)))
}

/// Rotates a normalized screen position by `angle` radians (counter-clockwise) about
/// the screen centre (0.5, 0.5), so the pattern turns in place. The angle is reduced to
/// (-pi, pi] first, so every target takes `cos` and `sin` of the same angle.
///
/// Always finite: a NaN or infinite angle counts as 0, and from 2^23 turns on every
/// angle is a whole number of turns; a NaN `uv` component counts as 0.5 (the centre,
/// which stays put), and components are capped at ±[`MAX_UV`], so the result lies
/// within 0.5 ± 1.42 [`MAX_UV`].
#[shader]
pub fn rotate_uv(uv: Vec2, angle: f32) -> Vec2 {
    // The angle in turns: `t = fract(angle / 2pi)`, less one above a half turn, times
    // 2pi. The product is correctly rounded and `fract` and the subtraction are exact on
    // every target, so all of them take `cos` and `sin` of the same angle, inside
    // [-pi, pi] where GPUs promise 2^-11; given a large angle directly, llvmpipe's
    // `sin(1e20)` is -1 and the CPU's 0.657. A NaN or infinite angle has NaN turns,
    // which `clamp_stable` makes 0.
    let turns = clamp_stable(fract(angle * INV_TAU), 0.0, 1.0);
    let a = select(turns, turns - 1.0, turns > 0.5) * TAU;
    let c = cos(a);
    let s = sin(a);
    let p = vec2(
        sanitize(uv.x, -MAX_UV, MAX_UV, 0.5),
        sanitize(uv.y, -MAX_UV, MAX_UV, 0.5),
    ) - 0.5;
    vec2(c * p.x - s * p.y, s * p.x + c * p.y) + 0.5
}

/// The largest f32 below 1: where [`ramp_sample()`] reads for `n_dot_l >= 1`.
pub const ONE_BELOW: f32 = 0.999_999_94;

/// The ramp coordinate for `n_dot_l`: in [0, [`ONE_BELOW`]], NaN giving 0 (the darkest
/// step, as an unlit fragment).
///
/// With nearest filtering, `n_dot_l >= 1` reads the last texel of any ramp narrower
/// than 2^24 texels whatever the sampler's address mode (`docs/numerics.md`, "The ramp
/// at 0 and 1").
#[shader]
pub fn ramp_coordinate(n_dot_l: f32) -> f32 {
    // The top end is the largest f32 below 1 rather than 1: with a repeating sampler
    // `u = 1` wraps to the first texel (the darkest step for a fully lit face), while
    // `floor((1 - 2^-24) * width)` is the last texel for any width below 2^24. A GPU that
    // quantises coordinates to fewer bits than f32 may still round it up, so the program
    // binds a clamp-to-edge sampler, and with linear filtering a repeating sampler blends
    // the two ends at both 0 and 1 anyway.
    clamp_stable(n_dot_l, 0.0, ONE_BELOW)
}

/// The light-ramp lookup at `(n_dot_l, 0)`: the red channel of the ramp texture.
/// `nearest` should be a nearest, clamped sampler so the ramp's steps stay hard.
///
/// `n_dot_l` goes through [`ramp_coordinate()`]: NaN reads the first texel, values at or
/// above 1 the last, with any address mode. The result is a texel value (in [0, 1] for
/// the 8-bit ramps toon uploads).
#[shader]
pub fn ramp_sample(ramp: &Texture2d, nearest: &Sampler, n_dot_l: f32) -> f32 {
    // The sampler parameter is not called `ramp_sampler` so that it does not take the
    // name of the program's sampler binding: naga's writers give every name one meaning
    // per file, and would rename the binding.
    sample(ramp, nearest, vec2(ramp_coordinate(n_dot_l), 0.0)).x
}

/// The ramp lookup at an explicit level, for stages without derivatives; `n_dot_l` as
/// in [`ramp_sample()`].
#[shader]
pub fn ramp_sample_level(ramp: &Texture2d, nearest: &Sampler, n_dot_l: f32) -> f32 {
    sample_level(ramp, nearest, vec2(ramp_coordinate(n_dot_l), 0.0), 0.0).x
}

/// How far the outline hull pushes a vertex along its averaged normal: the threshold
/// map's value scaled, then clamped to `[min_offset, max_offset]` (WGSL's order: with
/// `min_offset > max_offset`, `max_offset` wins).
///
/// Always finite: each operand that is NaN counts as 0 (no push) and ±Inf as
/// ±`f32::MAX` before the product, and a product that overflows to ±Inf is clamped like
/// any other.
#[shader]
pub fn outline_width(thickness: f32, scale: f32, min_offset: f32, max_offset: f32) -> f32 {
    // Written with `select` so that neither a NaN nor `min_offset > max_offset` reaches
    // `clamp` (undefined for both in SPIR-V).
    let lo = sanitize(min_offset, -MAX_FINITE, MAX_FINITE, 0.0);
    let hi = sanitize(max_offset, -MAX_FINITE, MAX_FINITE, 0.0);
    let t = sanitize(thickness, -MAX_FINITE, MAX_FINITE, 0.0);
    let s = sanitize(scale, -MAX_FINITE, MAX_FINITE, 0.0);
    let width = t * s;
    let above = select(lo, width, width > lo);
    select(hi, above, above < hi)
}

/// The chapter's camera-distance fade: 1 near the camera, 0 beyond `max_fade`.
///
/// Computes `1 - smoothstep(min_fade, max_fade, dist)` as [`smoothstep_stable()`] would
/// (a ramp kept finite, then the built-in `smoothstep` with edges 0 and 1): the curve of
/// the chapter's `smoothstep(max_fade, min_fade, dist)` (kept as
/// [`paper::camera_fade()`]) for `min_fade < max_fade`, with its edges in order. Always
/// in [0, 1]:
/// - `min_fade == max_fade` (or closer than 2^-126) is a hard cut: 1 below, 0 from the
///   fade distance on;
/// - `min_fade > max_fade` gives WGSL's mirrored curve (0 near, 1 far);
/// - `dist = +Inf` gives 0, a NaN `dist` or NaN fade distance gives 1 (the pattern is
///   kept rather than faded by an undefined amount).
#[shader]
pub fn camera_fade(dist: f32, min_fade: f32, max_fade: f32) -> f32 {
    // The chapter's reversed edges are defined only in WGSL; for `min_fade < max_fade`
    // the two forms are the same curve, since `smoothstep` is symmetric. `t` is
    // `smoothstep_stable`'s: the ramp, or for edges closer than the smallest normal
    // (where a flushing GPU divides by 0) the hard step. A NaN `t` (a NaN distance or
    // fade) and values below the smallest normal count as 0, so what reaches the
    // built-in `smoothstep` is never NaN; its ordered edges 0 < 1 are defined on every
    // target, and it clamps the rest. `1 - S(t)` is written `S(1 - t)`, the same curve.
    let span = max_fade - min_fade;
    let hard = select(0.0, 1.0, dist >= min_fade);
    let t = select(hard, (dist - min_fade) / span, abs(span) >= MIN_NORMAL);
    let near = select(0.0, t, t >= MIN_NORMAL);
    saturate(smoothstep(0.0, 1.0, 1.0 - near))
}

/// Linear to display colour: `pow(c, 1 / 2.2)` per channel, in [0, 1].
///
/// Each channel is kept in [0, 1] first ([`saturate_stable_vec3()`]: NaN, negative and
/// subnormal values count as 0, values above 1 and +Inf as 1), so every target gives
/// the same result for those (`docs/numerics.md`).
#[shader]
pub fn gamma_convert(c: Vec3) -> Vec3 {
    // After the clamp `pow` only sees a base in {0} ∪ [2^-126, 1] with a positive
    // exponent, where every target defines it (GLSL leaves `pow(x < 0, y)` and
    // `pow(0, y <= 0)` undefined) and `pow(0, y) = 0`. Values above 1 would be clamped by
    // the 8-bit target anyway; subnormals would be flushed by some GPUs and not others
    // (llvmpipe gives `pow(2^-127, 1/2.2)` as 5.0e-18 in a compute shader, 0 in a
    // fragment shader, where it flushes).
    min(
        pow(saturate_stable_vec3(c), Vec3::splat(1.0 / 2.2)),
        Vec3::ONE,
    )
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
    fn halftone_on_a_quad_is_the_pixels_coverage_of_the_dot() {
        // Pixels 0.001 apart (0.01 cell, so the gradient length is one pixel) by the edge
        // of a dot of radius 0.04 about (0.05, 0.05): lane 0 is 0.2 pixel inside it,
        // lane 1 0.8 pixel outside.
        let x = Lanes::<f32>::from([0.0898, 0.0908, 0.0898, 0.0908]);
        let y = Lanes::<f32>::from([0.05, 0.05, 0.051, 0.051]);
        let uv = Vec2x4 { x, y };
        let h: [f32; 4] = halftone::quad(10.0, 0.8, uv).into();
        // 0.2 pixel inside a straight edge: 70 % of the pixel. Off by the row's curvature
        // (1e-4 pixel of width) and the phase's f32 rounding (6e-8 cell over the 0.01
        // cell width): well within 1e-3.
        assert!((h[0] - 0.7).abs() < 1e-3, "{h:?}");
        // More than half a pixel outside the edge: none of the pixel.
        assert_eq!((h[1], h[3]), (0.0, 0.0), "{h:?}");
        // Farther from the centre is less dot.
        assert!(h[2] < h[0] && h[2] > 0.0, "{h:?}");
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
    fn the_defaults_say_what_nan_and_infinite_inputs_give() {
        let nan = f32::NAN;
        let inf = f32::INFINITY;
        // No dots for a NaN, zero or negative rate or dot size.
        for (rate, dot) in [
            (nan, 0.8),
            (0.0, 0.8),
            (-10.0, 0.8),
            (10.0, nan),
            (10.0, -1.0),
        ] {
            assert_eq!(halftone(rate, dot, Vec2::new(0.05, 0.05)), 0.0);
        }
        // An infinite rate or position: the phase is capped (a corner: no dot).
        assert_eq!(halftone(inf, 0.8, Vec2::new(0.05, 0.05)), 0.0);
        assert_eq!(halftone(10.0, 0.8, Vec2::new(inf, nan)), 0.0);
        assert_eq!(halftone(10.0, inf, Vec2::ZERO), 1.0);
        assert_eq!(rotate_uv(Vec2::new(nan, nan), 0.3), Vec2::splat(0.5));
        assert_eq!(rotate_uv(Vec2::new(1.0, 0.5), nan), Vec2::new(1.0, 0.5));
        assert!(rotate_uv(Vec2::new(inf, -inf), inf).is_finite());
        assert_eq!(softlight_channel(1.0, -1e-8), 0.0);
        assert!(paper::softlight_channel(1.0, -1e-8).is_nan());
        assert_eq!(softlight_channel(nan, nan), 0.0);
        assert_eq!(outline_width(nan, 0.1, 0.01, 0.2), 0.01);
        assert_eq!(outline_width(inf, inf, 0.01, 0.2), 0.2);
        assert_eq!(outline_width(0.5, 0.1, nan, nan), 0.0);
        assert_eq!(camera_fade(10.0, 10.0, 10.0), 0.0);
        assert_eq!(camera_fade(9.0, 10.0, 10.0), 1.0);
        assert_eq!(camera_fade(inf, 5.0, 15.0), 0.0);
        assert_eq!(camera_fade(nan, 5.0, 15.0), 1.0);
        assert_eq!(camera_fade(10.0, nan, 15.0), 1.0);
        assert_eq!(
            gamma_convert(Vec3::new(nan, -1.0, inf)),
            Vec3::new(0.0, 0.0, 1.0)
        );
        assert!(paper::gamma_convert(Vec3::splat(-1.0)).x.is_nan());
    }

    #[test]
    fn the_reordered_fade_is_the_chapters_curve() {
        for i in 0..=40 {
            let d = i as f32 * 0.5;
            let (stable, literal) = (camera_fade(d, 5.0, 15.0), paper::camera_fade(d, 5.0, 15.0));
            assert!(
                (stable - literal).abs() < 1e-6,
                "{d}: {stable} vs {literal}"
            );
        }
    }

    #[test]
    fn softlight_is_softlight_channel_per_channel_bit_for_bit() {
        let xs = [
            f32::NAN,
            f32::NEG_INFINITY,
            -0.5,
            -0.0,
            0.0,
            1e-40,
            0.1,
            0.5,
            0.5000001,
            0.9,
            1.0,
            3.0,
            f32::INFINITY,
        ];
        for &b in &xs {
            for &a in &xs {
                let blend = Vec3::new(b, a, 0.3);
                let base = Vec3::new(a, b, 0.7);
                let per_channel = Vec3::new(
                    softlight_channel(b, a),
                    softlight_channel(a, b),
                    softlight_channel(0.3, 0.7),
                );
                let v = softlight(blend, base);
                assert_eq!(
                    v.to_array().map(f32::to_bits),
                    per_channel.to_array().map(f32::to_bits)
                );
                // The quad twin computes the same lanes.
                let quad: [Vec3; 4] = softlight::quad(Lanes::<Vec3>::splat(blend), base).into();
                assert_eq!(quad[3], v);
            }
        }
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
