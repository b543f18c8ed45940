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

/// The clip position `screen` with its x scaled by the aspect ratio of `viewport`
/// (width over height, both at least 1 by the host's contract): the halftone pattern
/// laid over it has square cells in pixels, `repeat_rate` of them per frame height,
/// where the chapter's stretches them by the aspect ratio. Kept at full precision,
/// as the pattern's position is.
#[shader(highp)]
pub fn round_screen(screen: Vec4, viewport: Vec2) -> Vec4 {
    vec4(
        screen.x * (viewport.x / viewport.y),
        screen.y,
        screen.z,
        screen.w,
    )
}

/// The position on the halftone pattern anchored to the object, as a clip position
/// for [`pattern_uv()`]: the surface point's clip position less the object's pivot's
/// (`pivot`, the clip position of the object's origin), x scaled by the aspect ratio
/// of `viewport` as in [`round_screen()`], and w = 1.
///
/// A clip position is an affine function of the world position, so the difference
/// is the same for the same point of an object that moved without turning: the dots
/// stay on the surface under any translation of the object, exactly. The difference
/// is the view-space offset from the pivot times the projection's scale, so on screen
/// a cell is `1 / repeat_rate` of the frame height for a surface one unit from the
/// camera, and shrinks as the object moves away. No depth divides it: a pivot behind
/// the camera or at it gives the same finite pattern as any other.
#[shader(highp)]
pub fn object_screen(screen: Vec4, pivot: Vec4, viewport: Vec2) -> Vec4 {
    let offset = screen.xy() - pivot.xy();
    vec4(offset.x * (viewport.x / viewport.y), offset.y, 0.0, 1.0)
}

/// The camera fade of [`camera_fade()`], `1 - smoothstep(min_fade, max_fade, dist)`, for
/// fade distances the host keeps in [[`MIN_FADE`](super::interface::MIN_FADE), [`MAX_PARAMETER`](super::interface::MAX_PARAMETER)]: written as
/// `smoothstep(0, 1, (max_fade - dist) / (max_fade - min_fade))`, whose ordered edges
/// are defined on every target, and which mirrors for reversed fades as the chapter's
/// does. In [0, 1] for every `dist`, at every precision it is exported at.
///
/// The contract is what makes the guards of [`camera_fade()`] unneeded: every float
/// from [`MIN_FADE`](super::interface::MIN_FADE) (2^-20) up is a multiple of 2^-43, so the span and `max_fade -
/// dist` are 0 or at least 2^-44 in size, never subnormal, and a GPU that flushes
/// subnormals computes what the CPU does. A zero span (equal fades) gives ±Inf, which
/// `smoothstep` clamps to the hard cut: 1 before the fade distance, 0 after. Left is 0 /
/// 0, at the fade distance of equal fades, and a NaN `dist`: both give 0, through the
/// one ordered test.
#[shader(highp)]
pub fn fade(dist: f32, min_fade: f32, max_fade: f32) -> f32 {
    let far = (max_fade - dist) / (max_fade - min_fade);
    smoothstep(0.0, 1.0, select(0.0, far, far >= 0.0))
}

/// [`screen_halftone()`] on [`pattern_uv()`] for the program's `dot_size`, `(1 - n·l) *
/// ht_scale`, in [0, [`MAX_PARAMETER`](super::interface::MAX_PARAMETER)]: the same dots for every angle the host uploads,
/// finite and in [0, 1] for every `screen`. Kept at full precision as a unit.
///
/// Three of [`halftone()`]'s guards are left out, for what the program does around it:
/// - the cap of the radius at [`MAX_DOT_SIZE`]: a larger `dot_size` gives a radius of
///   at most 8192 cells, whose coverage is finite, and 1 wherever the cap's was (up to
///   the corner at 0.71 cells and half a width past it);
/// - the test of `dot_size > 0`: the program multiplies the pattern by `step(ht_cutoff,
///   dot_size)`, and the host keeps `ht_cutoff` at least [`MIN_CUTOFF`](super::interface::MIN_CUTOFF), so that step
///   is 0 wherever `dot_size` is 0;
/// - the `max` that keeps the width at least [`MIN_WIDTH`] is the length of `(ddx,
///   ddy, MIN_WIDTH)`, which is never less. It differs from the larger of the two by
///   under 1e-4 of the width where the width is a pixel of a cell of a few pixels or
///   more, and by at most a factor of sqrt(2) where the derivatives cancel (a quad
///   across a cell's edge), which moves an edge pixel's coverage by at most 0.15.
#[shader(highp)]
pub fn pattern(screen: Vec4, angle: f32, repeat_rate: f32, dot_size: f32) -> f32 {
    let dist = halftone_cell_distance(repeat_rate, pattern_uv(screen, angle));
    let width = length(vec3(ddx(dist), ddy(dist), MIN_WIDTH));
    let coverage = saturate(0.5 - (dist - 0.5 * dot_size) / width);
    select(0.0, coverage, repeat_rate > 0.0)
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
/// light within rounding of [0, 1] plus emission of at most [`MAX_PARAMETER`](super::interface::MAX_PARAMETER) times a
/// texel): only the clamp of the result to 1 is kept, since `pow` of a finite base that
/// is not negative, with a positive exponent, is defined on every target (the largest
/// sum, 16385, gives 83 before the clamp). A subnormal channel gives at most 5e-18,
/// which any 8- or 16-bit target stores as 0 whether the GPU flushes it or not.
#[shader]
pub fn display(c: Vec3) -> Vec3 {
    min(pow(c, Vec3::splat(1.0 / 2.2)), Vec3::ONE)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::program::interface::{MAX_PARAMETER, MIN_CUTOFF, MIN_FADE};

    #[test]
    fn the_fade_is_camera_fades_curve_for_every_pair_of_fade_distances_the_host_uploads() {
        let (nan, inf) = (f32::NAN, f32::INFINITY);
        let distances = [
            0.0, 1e-30, MIN_FADE, 0.5, 2.0, 5.0, 9.3, 10.0, 15.0, 1e4, inf,
        ];
        let fades = [
            MIN_FADE,
            2.0 * MIN_FADE,
            1.0,
            5.0,
            10.0,
            15.0,
            MAX_PARAMETER,
        ];
        for &min_fade in &fades {
            for &max_fade in &fades {
                for &d in &distances {
                    let (program, stable) = (
                        fade(d, min_fade, max_fade),
                        camera_fade(d, min_fade, max_fade),
                    );
                    // Both are smoothstep of the same ramp, one as `S(t')` of `t' = (max
                    // - d) / span`, the other as `S(1 - t)`: a few roundings of a value
                    // in [0, 1] apart, and no more than f32's 2^-24 each.
                    assert!(
                        (program - stable).abs() <= 1e-6,
                        "d {d}, fades {min_fade}..{max_fade}: {program} against {stable}"
                    );
                }
            }
        }
        // Equal fades cut hard, at the fade distance too; reversed fades mirror.
        assert_eq!(fade(9.0, 10.0, 10.0), 1.0);
        assert_eq!(fade(10.0, 10.0, 10.0), 0.0);
        assert_eq!(fade(11.0, 10.0, 10.0), 0.0);
        assert_eq!(fade(2.0, 15.0, 5.0), 0.0);
        assert_eq!(fade(20.0, 15.0, 5.0), 1.0);
        // What only a varying can bring: +Inf is far, NaN gives 0 (no dots).
        assert_eq!(fade(inf, 5.0, 15.0), 0.0);
        assert_eq!(fade(nan, 5.0, 15.0), 0.0);
        assert_eq!(fade(nan, 10.0, 10.0), 0.0);
    }

    #[test]
    fn the_pattern_draws_halftones_dots_for_the_programs_dot_sizes() {
        // Quads a pixel wide at 1080 pixels, over a screen of cells of 13.5 pixels, with
        // dot sizes up to the cap and past it.
        let pixel = 2.0 / 1080.0;
        let (mut worst, mut lanes, mut moved) = (0.0f32, 0, 0);
        for i in 0..400 {
            let (x, y) = ((i % 20) as f32 / 10.0 - 1.0, (i / 20) as f32 / 10.0 - 1.0);
            let screen = Vec4x4 {
                x: Lanes::<f32>::from([x, x + pixel, x, x + pixel]),
                y: Lanes::<f32>::from([y, y, y + pixel, y + pixel]),
                z: Lanes::<f32>::splat(0.5),
                w: Lanes::<f32>::splat(1.0),
            };
            for dot_size in [0.1, 0.5, 0.8, 1.2, 2.0, 3.0, 100.0] {
                let program: [f32; 4] = pattern::quad(screen, 0.7, 80.0, dot_size).into();
                let uv = pattern_uv::quad(screen, 0.7);
                let stable: [f32; 4] = halftone::quad(80.0, dot_size, uv).into();
                for (p, s) in program.into_iter().zip(stable) {
                    assert!((0.0..=1.0).contains(&p), "{p}");
                    worst = worst.max((p - s).abs());
                    lanes += 1;
                    moved += usize::from((p - s).abs() > 1e-4);
                }
            }
        }
        // The width's floor as a length moves the edge's `(d - r) / width`, at most 0.5
        // where the coverage is not clamped, by a factor of at most
        // `1 - width / hypot(width, MIN_WIDTH)`: about (2^-10 / 0.074)^2 / 2 = 9e-5 of
        // it at this screen's width of 0.074 cell a pixel, and at most 1 - 1/sqrt(2)
        // where the derivatives cancel (a quad across a cell's edge, where the distance
        // is mirrored), so by at most 0.5 * 0.293. The reordered edge adds a few ULP of
        // 1; past the cap (dot sizes 3 and 100) both cover these cells fully.
        assert!(
            worst <= 0.5 * (1.0 - std::f32::consts::FRAC_1_SQRT_2),
            "{worst}"
        );
        // Over 1e-4 needs a width under 50 * MIN_WIDTH = 0.049 cell, two thirds of this
        // screen's pixel, which only quads whose derivatives partly cancel (across a
        // cell's edge, or about its centre) have: few of the 2800 quads here, and 1 % is
        // the bound this check keeps on them.
        assert!(
            moved * 100 < lanes,
            "{moved} of {lanes} lanes moved by over 1e-4"
        );
        // A dot of size 0 still half-covers a cell centre in the pattern: it is the
        // cut-off, at least MIN_CUTOFF, that removes it.
        let centre = pattern(
            Vec4::new(1.0 / 80.0 - 1.0, 1.0 / 80.0, 0.5, 1.0),
            0.0,
            80.0,
            0.0,
        );
        assert!(centre > 0.0, "{centre}");
        assert_eq!(step(MIN_CUTOFF, 0.0), 0.0);
        // No dots at rate 0, for any dot size.
        assert_eq!(pattern(Vec4::new(0.3, 0.2, 0.5, 1.0), 0.7, 0.0, 2.0), 0.0);
    }

    #[test]
    fn the_anchored_patterns_are_finite_and_in_range_in_their_hard_cases() {
        let viewport = Vec2::new(1920.0, 1080.0);
        let pixel = 2.0 / 1080.0;
        let quad = |x: f32, y: f32, w: f32| Vec4x4 {
            x: Lanes::<f32>::from([x, x + pixel, x, x + pixel]),
            y: Lanes::<f32>::from([y, y, y + pixel, y + pixel]),
            z: Lanes::<f32>::splat(0.5),
            w: Lanes::<f32>::splat(w),
        };
        let lanes = |q: Vec4x4, f: &dyn Fn(Vec4) -> Vec4| Vec4x4::from_fn(|l| f(q.lane(l)));
        let huge = f32::MAX;
        // Pivots in front of the camera, at it (w = 0), behind it, and at the far ends
        // of the floats; surface points likewise.
        let pivots = [
            Vec4::new(0.1, -0.2, 0.5, 4.0),
            Vec4::new(0.3, 0.1, 0.0, 0.0),
            Vec4::new(-2.0, 1.0, -0.5, -3.0),
            Vec4::new(huge, -huge, huge, huge),
        ];
        for pivot in pivots {
            for (x, y, w) in [
                (0.2, 0.1, 1.0),
                (0.0, 0.0, 0.0),
                (-1.0, 3.0, -2.0),
                (huge, huge, 1.0),
            ] {
                let screen = quad(x, y, w);
                let object = lanes(screen, &|s| object_screen(s, pivot, viewport));
                let round = lanes(screen, &|s| round_screen(s, viewport));
                for laid in [object, round] {
                    for dot_size in [0.0, 0.8, 100.0] {
                        let p: [f32; 4] = pattern::quad(laid, 0.7, 80.0, dot_size).into();
                        assert!(
                            p.iter().all(|p| (0.0..=1.0).contains(p)),
                            "{pivot} {x} {p:?}"
                        );
                    }
                }
                // Object anchoring divides by no depth: its position is w = 1 and finite
                // wherever the difference of the two positions is.
                let anchored = object_screen(Vec4::new(x, y, 0.5, w), pivot, viewport);
                assert_eq!(anchored.w, 1.0);
                if (x - pivot.x).is_finite() && (y - pivot.y).abs() < 1e30 {
                    assert!(anchored.is_finite(), "{anchored}");
                }
            }
        }
        // Round dots: one pixel across moves the pattern as far as one pixel down.
        let at = Vec4::new(0.25, -0.4, 0.5, 2.0);
        let step = |d: Vec4| {
            pattern_uv(round_screen(at + d, viewport), 0.0)
                - pattern_uv(round_screen(at, viewport), 0.0)
        };
        let across = step(Vec4::new(2.0 * 2.0 / 1920.0, 0.0, 0.0, 0.0)).length();
        let down = step(Vec4::new(0.0, 2.0 * 2.0 / 1080.0, 0.0, 0.0)).length();
        // Equal lengths but for f32 rounding of positions near 1 (a few 1e-7) over
        // steps of 1e-3: within 1e-4 of each other.
        assert!((across / down - 1.0).abs() < 1e-4, "{across} {down}");
    }
}
