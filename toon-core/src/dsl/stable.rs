//! Helpers written in the DSL that give defined, finite results for every input,
//! NaN and ±Inf included, and the same result on every target.
//!
//! Each decides with `select` on ordered comparisons (false for NaN on every target)
//! whose *false* branch is the fallback, and calls `min`/`max`/`clamp`/`smoothstep`
//! only on values that can no longer be NaN. Why the intrinsics alone do not do this,
//! and what each target does with the hard cases, is in `docs/numerics.md`.
//!
//! Being `#[shader]` functions, each has the usual three forms (the function, its
//! `quad` twin and its IR), so the CPU computes exactly what the shaders do.

use crate::dsl::*;

/// The smallest positive normal f32, 2^-126. Values below it are subnormal, which GPUs
/// may flush to zero (llvmpipe does in fragment shaders, not in compute shaders).
pub const MIN_NORMAL: f32 = f32::MIN_POSITIVE;

/// The largest finite f32, what the helpers give for +Inf where they keep magnitudes.
pub const MAX_FINITE: f32 = f32::MAX;

/// `x` clamped to `[low, high]`, with NaN giving `if_nan`; ±Inf give the bound on their
/// side. Expects `low <= if_nan <= high`.
#[shader]
pub fn sanitize(x: f32, low: f32, high: f32, if_nan: f32) -> f32 {
    // `select` on ordered comparisons, which are false for NaN on every target, so that
    // a NaN never reaches `min` (implementation-defined for NaN in WGSL, undefined in
    // SPIR-V). The second `select` keeps `x` only where `x > low`; below that the first
    // comparison tells `-Inf` and values at or under `low` (true) from NaN (false). What
    // is left is never NaN, so the upper bound is a plain `min`, defined everywhere.
    let below = select(if_nan, low, x <= low);
    let above_low = select(below, x, x > low);
    min(above_low, high)
}

/// `x` brought into `[low, high]` by whole periods of `high - low`, as an angle is
/// brought into `[-pi, pi]`; values already inside are kept as they are, and NaN and
/// ±Inf give `if_nan`. Expects `low < high` and `low <= if_nan <= high`.
///
/// What a host runs on a uniform member declared `#[range(LO, HI, wrap)]`.
#[shader]
pub fn wrap_stable(x: f32, low: f32, high: f32, if_nan: f32) -> f32 {
    // `fract` of a NaN or infinite number of periods is NaN, which fails the ordered
    // test and gives `if_nan`. Rounding may put the wrapped value a step past either
    // end; `max` and `min`, which never see NaN here, bring it back.
    let period = high - low;
    let turns = fract((x - low) / period);
    let wrapped = select(if_nan, low + turns * period, turns >= 0.0);
    let inside = x >= low && x <= high;
    select(min(max(wrapped, low), high), x, inside)
}

/// `x` clamped to `[low, high]`, with NaN giving `low`: [`sanitize()`] with
/// `if_nan = low`, in one `select` and a `min` (NaN and -Inf need not be told apart
/// when both give `low`). Expects `low <= high`.
#[shader]
pub fn clamp_stable(x: f32, low: f32, high: f32) -> f32 {
    let above_low = select(low, x, x > low);
    min(above_low, high)
}

/// `clamp(x, 0, 1)` that is 0 for NaN and for every value below the smallest normal
/// (negative, ±0, subnormal), and 1 for `x >= 1` and +Inf.
///
/// Subnormals go to 0 on purpose, so that the result does not depend on whether the
/// stage and the target flush them.
#[shader]
pub fn saturate_stable(x: f32) -> f32 {
    // A GPU may flush subnormals (llvmpipe does in fragment shaders). The comparison
    // against `MIN_NORMAL` is false for a flushed subnormal as well as for the value
    // itself, so every target agrees; what passes it is never NaN, so the upper bound is
    // a plain `min`.
    let normal = select(0.0, x, x >= MIN_NORMAL);
    min(normal, 1.0)
}

/// [`saturate_stable()`] per component of a `Vec3`, as one vector `select` and `min`:
/// each component is 0 for NaN and below the smallest normal, 1 for `x >= 1` and +Inf.
#[shader]
pub fn saturate_stable_vec3(x: Vec3) -> Vec3 {
    let normal = select(Vec3::ZERO, x, greater_than_equal(x, MIN_NORMAL));
    min(normal, Vec3::ONE)
}

/// WGSL's `smoothstep(low, high, x)` written out, with defined results everywhere:
/// `t = (x - low) / (high - low)` kept in [0, 1], then `t * t * (3 - 2t)`.
///
/// - `low < high`: the ordinary curve, 0 at and below `low`, 1 at and above `high`.
/// - `low > high` (reversed edges, undefined for SPIR-V's `SmoothStep`, GLSL and MSL):
///   WGSL's definition, the mirrored curve, on every target.
/// - Equal edges, or edges closer than the smallest normal (where the division has no
///   accuracy bound and a flushing GPU divides by 0): a hard step, 1 where `x >= low`,
///   0 below.
/// - NaN anywhere gives 0, as does a NaN quotient (`Inf / Inf`); infinite edges or `x`
///   give the limit of the formula where it has one (`x = +Inf` with `low < high`: 1).
///
/// The result is always in [0, 1].
#[shader]
pub fn smoothstep_stable(low: f32, high: f32, x: f32) -> f32 {
    let span = high - low;
    let hard = select(0.0, 1.0, x >= low);
    let ramp = (x - low) / span;
    let t = saturate_stable(select(hard, ramp, abs(span) >= MIN_NORMAL));
    saturate(t * t * (3.0 - 2.0 * t))
}

/// `length(v)` without overflow or underflow of the squared sum: `m * length(v / m)`
/// with `m` the largest magnitude of a component, so the squares stay in [0, 3].
///
/// Finite up to `f32::MAX` and exact for tiny vectors, at half precision (GLSL ES
/// `mediump`) too. The zero vector (and, on a GPU that flushes them, a subnormal one)
/// has length 0. A NaN or infinite component gives `f32::MAX` (an unknown distance
/// counts as far); finite results are capped at `f32::MAX` too.
#[shader]
pub fn length_stable(v: Vec3) -> f32 {
    // At f32, plain `length` is +Inf once the squared sum passes 3.4e38 (from
    // |v| = 1.8e19) and 0 once the squares underflow (below |v| = 1e-19); at half
    // precision the squared sum overflows at 65504, so this is what keeps a distance
    // over 256 finite. A NaN or infinite component makes the length NaN whatever `max`
    // does with it, and the last step turns that into `f32::MAX`. The test for the zero
    // vector is `m > 0`, which holds at half precision too (see `normalize_stable`). The
    // components are divided by `m`, not multiplied by `1 / m`, which would overflow for
    // subnormal `m`.
    let m = max(max(abs(v.x), abs(v.y)), abs(v.z));
    let scale = select(1.0, m, m > 0.0);
    // `m` and the length are at least +0 or NaN, so the product is too: one ordered
    // comparison keeps it where it is finite and gives `f32::MAX` for +Inf and NaN
    // (what `sanitize(r, 0, MAX_FINITE, MAX_FINITE)` gives, in two instructions).
    let r = m * length(v / scale);
    select(MAX_FINITE, r, r < MAX_FINITE)
}

/// `normalize(v)` that is the zero vector where the direction is undefined: for the
/// zero vector (plain `normalize` gives NaN) and for NaN components (counted as 0).
/// Vectors as short as 1e-30 or as long as `f32::MAX` normalise; ±Inf components count
/// as ±`f32::MAX`. A vector whose components are all subnormal is the zero vector on a
/// GPU that flushes them (llvmpipe's fragment shaders), and normalised elsewhere.
#[shader]
pub fn normalize_stable(v: Vec3) -> Vec3 {
    // Scaling by the largest component first keeps short and long vectors normalisable
    // (plain `normalize` gives Inf/NaN for |v| < 1e-19 and 0 past 1.8e19). The test is
    // `m > 0` for the largest magnitude `m`, not `m >= 2^-126`, so that it also holds at
    // half precision (GLSL ES `mediump`), where 2^-126 is 0: a vector whose components
    // are all subnormal is normalised on the CPU and on a GPU that keeps subnormals.
    let x = sanitize(v.x, -MAX_FINITE, MAX_FINITE, 0.0);
    let y = sanitize(v.y, -MAX_FINITE, MAX_FINITE, 0.0);
    let z = sanitize(v.z, -MAX_FINITE, MAX_FINITE, 0.0);
    let m = max(max(abs(x), abs(y)), abs(z));
    let scaled = vec3(x, y, z) / select(1.0, m, m > 0.0);
    select(Vec3::ZERO, scaled / length(scaled), m > 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    const NAN: f32 = f32::NAN;
    const INF: f32 = f32::INFINITY;
    const SUB: f32 = 5.877472e-39;

    #[test]
    fn sanitize_keeps_values_in_range_and_names_what_nan_gives() {
        assert_eq!(sanitize(0.25, 0.0, 1.0, 0.5), 0.25);
        assert_eq!(sanitize(NAN, 0.0, 1.0, 0.5), 0.5);
        assert_eq!(sanitize(INF, 0.0, 1.0, 0.5), 1.0);
        assert_eq!(sanitize(-INF, 0.0, 1.0, 0.5), 0.0);
        assert_eq!(sanitize(-3.0, 0.0, 1.0, 0.5), 0.0);
        assert_eq!(sanitize(0.0, 0.0, 1.0, 0.5), 0.0);
    }

    #[test]
    fn wrap_stable_moves_values_by_whole_periods_and_keeps_those_inside() {
        use std::f32::consts::PI;
        let wrap = |x| wrap_stable(x, -PI, PI, 0.0);
        assert_eq!(wrap(0.25), 0.25);
        assert_eq!(wrap(PI), PI);
        assert_eq!(wrap(-PI), -PI);
        assert!((wrap(0.25 + 2.0 * PI) - 0.25).abs() < 1e-6);
        assert!((wrap(0.25 - 6.0 * PI) - 0.25).abs() < 1e-5);
        for x in [NAN, INF, -INF] {
            assert_eq!(wrap(x), 0.0, "{x}");
        }
        for x in [1e30, -1e30, 7.0, -7.0, f32::MAX, 3.2, -3.2] {
            let w = wrap(x);
            assert!((-PI..=PI).contains(&w), "{x} -> {w}");
        }
    }

    #[test]
    fn clamp_stable_gives_low_for_nan() {
        assert_eq!(clamp_stable(0.25, 0.0, 1.0), 0.25);
        assert_eq!(clamp_stable(NAN, 0.0, 1.0), 0.0);
        assert_eq!(clamp_stable(INF, 0.0, 1.0), 1.0);
        assert_eq!(clamp_stable(-INF, 0.0, 1.0), 0.0);
        assert_eq!(clamp_stable(2.0, 1.0, 0.0), 0.0, "low > high gives high");
    }

    #[test]
    fn saturate_stable_flushes_subnormals_and_nan_to_zero() {
        for x in [NAN, -INF, -1.0, -0.0, 0.0, SUB, -SUB] {
            assert_eq!(saturate_stable(x), 0.0, "{x}");
        }
        assert_eq!(saturate_stable(MIN_NORMAL), MIN_NORMAL);
        assert_eq!(saturate_stable(0.5), 0.5);
        assert_eq!(saturate_stable(1.0), 1.0);
        assert_eq!(saturate_stable(INF), 1.0);
    }

    #[test]
    fn saturate_stable_vec3_is_saturate_stable_per_component() {
        let xs = [
            NAN, -INF, -1.0, -0.0, 0.0, SUB, MIN_NORMAL, 0.5, 1.0, 2.0, INF,
        ];
        for &x in &xs {
            for &y in &xs {
                let v = Vec3::new(x, y, 0.25);
                let expected = Vec3::new(saturate_stable(x), saturate_stable(y), 0.25);
                assert_eq!(saturate_stable_vec3(v), expected, "{v}");
            }
        }
    }

    #[test]
    fn smoothstep_stable_is_wgsl_smoothstep_with_a_hard_step_for_equal_edges() {
        assert_eq!(smoothstep_stable(0.0, 1.0, 0.5), 0.5);
        assert_eq!(smoothstep_stable(0.0, 1.0, -1.0), 0.0);
        assert_eq!(smoothstep_stable(0.0, 1.0, 2.0), 1.0);
        assert_eq!(
            smoothstep_stable(1.0, 0.0, 0.25),
            smoothstep(1.0, 0.0, 0.25)
        );
        // Equal edges: 1 from the edge on (the literal formula gives 0 at the edge).
        assert_eq!(smoothstep_stable(0.5, 0.5, 0.5), 1.0);
        assert_eq!(smoothstep_stable(0.5, 0.5, 0.4), 0.0);
        assert_eq!(smoothstep_stable(0.5, 0.5, 0.6), 1.0);
        assert_eq!(smoothstep_stable(0.0, SUB, SUB), 1.0);
        assert_eq!(smoothstep_stable(0.0, 1.0, NAN), 0.0);
        assert_eq!(smoothstep_stable(NAN, 1.0, 0.5), 0.0);
        assert_eq!(smoothstep_stable(0.0, 1.0, INF), 1.0);
        assert_eq!(smoothstep_stable(-INF, INF, 0.0), 0.0);
    }

    #[test]
    fn length_stable_neither_overflows_nor_underflows() {
        assert_eq!(length_stable(Vec3::new(3.0, 0.0, 4.0)), 5.0);
        assert_eq!(length(Vec3::new(3e20, 0.0, 4e20)), INF);
        assert!((length_stable(Vec3::new(3e20, 0.0, 4e20)) / 5e20 - 1.0).abs() < 1e-6);
        assert_eq!(length(Vec3::new(3e-25, 0.0, 4e-25)), 0.0);
        assert!((length_stable(Vec3::new(3e-25, 0.0, 4e-25)) / 5e-25 - 1.0).abs() < 1e-6);
        assert_eq!(length_stable(Vec3::ZERO), 0.0);
        assert_eq!(length_stable(Vec3::new(NAN, 3.0, 4.0)), f32::MAX);
        assert_eq!(length_stable(Vec3::new(1e-40, 0.0, 0.0)), 1e-40);
        assert_eq!(length_stable(Vec3::new(INF, INF, 0.0)), f32::MAX);
    }

    #[test]
    fn normalize_stable_gives_zero_where_the_direction_is_undefined() {
        assert_eq!(
            normalize_stable(Vec3::new(3.0, 0.0, 4.0)),
            Vec3::new(0.6, 0.0, 0.8)
        );
        assert_eq!(normalize_stable(Vec3::ZERO), Vec3::ZERO);
        let n = normalize_stable(Vec3::splat(SUB));
        assert!((n - Vec3::splat(1.0 / 3f32.sqrt())).abs().max_element() < 1e-7);
        assert_eq!(normalize_stable(Vec3::splat(NAN)), Vec3::ZERO);
        assert_eq!(normalize_stable(Vec3::new(1e-30, 0.0, 0.0)), Vec3::X);
        assert_eq!(normalize_stable(Vec3::new(3e38, 0.0, 0.0)), Vec3::X);
        assert_eq!(normalize_stable(Vec3::new(-INF, 0.0, 0.0)), -Vec3::X);
    }
}
