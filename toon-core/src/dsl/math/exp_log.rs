//! `exp2`, `log2` and `pow` for `f32` as short polynomials, the way a GPU computes them
//! (`pow(x, y)` is `exp2(y * log2(x))` there), within the bounds WGSL, GLSL ES and
//! Vulkan set (DESIGN.md, "Semantics and tolerances").
//!
//! Why not libm: `powf` and co. are calls, one per component, and they keep the lane
//! forms from being vectorized. These work on four values at once, one array per step
//! of the algorithm (the compiler makes each step one or two SIMD instructions; the
//! same algorithm written per value is too large for it to vectorize, and comes out as
//! scalar code with branches). Every step is elementwise, so a value's result does not
//! depend on the others: a scalar call runs the same code on four copies of its value
//! and takes one ([`Float::map_lanes`](super::Float::map_lanes)), and the scalar and
//! lane forms of each intrinsic agree bit for bit.
//!
//! The polynomials are evaluated in `f64` (still no calls), so the only error that
//! matters is the final rounding to `f32`: measured by the tests below against `f64`'s
//! own functions, `exp2`, `log2` and `pow` are within 0.54 ULP, where the bounds are
//! 3 + 2|x| ULP (`exp2`), 3 ULP (`log2`) and whatever `exp2(y * log2(x))` gives
//! (`pow`). `pow` keeps `y * log2(x)` in `f64`, so its error does not grow with
//! `|y * log2(x)|` as a GPU's does.

use super::{LaneFn, LaneFn2};

/// [`log2`] as a [`LaneFn`].
pub(crate) struct Log2;
impl LaneFn for Log2 {
    #[inline(always)]
    fn apply<const W: usize>(x: [f32; W]) -> [f32; W] {
        log2(x)
    }
}

/// [`exp2`] as a [`LaneFn`].
pub(crate) struct Exp2;
impl LaneFn for Exp2 {
    #[inline(always)]
    fn apply<const W: usize>(x: [f32; W]) -> [f32; W] {
        exp2(x)
    }
}

/// [`pow`] as a [`LaneFn2`].
pub(crate) struct Pow;
impl LaneFn2 for Pow {
    #[inline(always)]
    fn apply<const W: usize>(x: [f32; W], y: [f32; W]) -> [f32; W] {
        pow(x, y)
    }
}

/// `W` `f32` values, computed on independently.
type F32s<const W: usize> = [f32; W];
/// `W` `f64` values.
type F64s<const W: usize> = [f64; W];

/// 2^23, to scale a subnormal into the normal range.
const TWO_POW_23: f32 = 8_388_608.0;

/// The bits of sqrt(1/2): `log2` splits `x = m * 2^e` with `m` in [sqrt(1/2), sqrt(2)).
const SQRT_HALF_BITS: i32 = 0x3f35_04f3;

/// `log2(m) = s * P(s^2)` with `s = (m - 1) / (m + 1)`: `P(z)` approximates
/// `(2 / ln 2) * atanh(sqrt(z)) / sqrt(z)` on `[0, ((sqrt(2) - 1) / (sqrt(2) + 1))^2]`
/// (a fit at Chebyshev nodes, relative error 4.3e-12).
const LOG2_P: [f64; 5] = [
    2.885_390_081_789_986_5,
    0.961_796_673_451_604,
    0.577_083_565_994_195,
    0.411_673_766_812_884_4,
    0.340_712_031_961_305_84,
];

/// `2^f` on [-0.5, 0.5] (a fit at Chebyshev nodes, relative error 2.6e-9, exactly 1
/// at 0 so that integer powers are exact).
const EXP2_P: [f64; 7] = [
    1.0,
    0.693_147_206_702_832_4,
    0.240_226_509_222_887_3,
    0.055_503_272_266_708_46,
    0.009_618_056_678_532_362,
    0.001_340_042_817_741_609_3,
    0.000_154_614_446_956_325_73,
];

/// 1.5 * 2^52: adding and removing it rounds `|t| < 2^51` to an integer, ties to even;
/// the sum also holds that integer in its low mantissa bits.
const ROUND: f64 = 6_755_399_441_055_744.0;

/// `f` on each of `W` values, a loop of known length so that it is one vector
/// operation (or two, where `W` values fill two registers).
#[inline(always)]
fn each<T: Copy, U: Copy + Default, const W: usize>(a: [T; W], f: impl Fn(T) -> U) -> [U; W] {
    let mut out = [U::default(); W];
    for i in 0..W {
        out[i] = f(a[i]);
    }
    out
}

/// `f` on matching values of `a` and `b`.
#[inline(always)]
fn each2<T: Copy, U: Copy, V: Copy + Default, const W: usize>(
    a: [T; W],
    b: [U; W],
    f: impl Fn(T, U) -> V,
) -> [V; W] {
    let mut out = [V::default(); W];
    for i in 0..W {
        out[i] = f(a[i], b[i]);
    }
    out
}

/// The base-2 logarithm: 0 (either sign) gives -inf, +inf gives +inf, a negative `x`
/// or NaN gives NaN; subnormals are taken at their value (where the simulator flushes
/// them to zero, as llvmpipe does, they give -inf).
#[inline(always)]
pub(crate) fn log2<const W: usize>(x: F32s<W>) -> F32s<W> {
    each(log2_wide(x), |r| r as f32)
}

/// [`log2`] before its rounding to `f32`.
#[inline(always)]
fn log2_wide<const W: usize>(x: F32s<W>) -> F64s<W> {
    let tiny = each(x, |x| x < f32::MIN_POSITIVE);
    let bits = each2(x, tiny, |x, tiny| {
        (if tiny { x * TWO_POW_23 } else { x }).to_bits() as i32
    });
    // Subtracting sqrt(1/2)'s bits moves the exponent boundary to sqrt(1/2): `e` is the
    // exponent of x / sqrt(1/2), and `m` keeps x's mantissa with exponent 2^0 or 2^-1.
    let e = each(bits, |b| b.wrapping_sub(SQRT_HALF_BITS) >> 23);
    let m = each2(bits, e, |b, e| {
        f64::from(f32::from_bits(b.wrapping_sub(e << 23) as u32))
    });
    let e = each2(e, tiny, |e, tiny| f64::from(e - if tiny { 23 } else { 0 }));
    let s = each(m, |m| (m - 1.0) / (m + 1.0));
    let p = each(s, |s| {
        // Estrin's scheme, in pairs of terms: the same polynomial as Horner's in five
        // dependent steps after `z` rather than eight, so a quad's `pow` waits less.
        let z = s * s;
        let z2 = z * z;
        let low = LOG2_P[0] + z * LOG2_P[1];
        let high = LOG2_P[2] + z * LOG2_P[3] + z2 * LOG2_P[4];
        s * (low + z2 * high)
    });
    let r = each2(e, p, |e, p| e + p);
    each2(x, r, |x, r| {
        let r = if x == f32::INFINITY { f64::INFINITY } else { r };
        let r = if x == 0.0 { f64::NEG_INFINITY } else { r };
        if x >= 0.0 {
            r
        } else {
            f64::NAN
        }
    })
}

/// `2^x`: +inf from 128 up, 0 far below -126 (subnormal results are rounded once), NaN
/// for NaN; exact for integer `x` in range.
#[inline(always)]
pub(crate) fn exp2<const W: usize>(x: F32s<W>) -> F32s<W> {
    exp2_wide(each(x, f64::from))
}

/// [`exp2`] of `f64` exponents, rounded once to `f32`.
#[inline(always)]
fn exp2_wide<const W: usize>(t: F64s<W>) -> F32s<W> {
    // Beyond these every result is +inf or 0 anyway; NaN stays NaN.
    let t = each(t, |t| t.clamp(-151.0, 129.0));
    let rounded = each(t, |t| t + ROUND);
    // t - n is exact, in [-0.5, 0.5].
    let f = each2(t, rounded, |t, r| t - (r - ROUND));
    let p = each(f, |f| {
        // Estrin's scheme, as in `log2_wide`: five dependent steps rather than twelve.
        let f2 = f * f;
        let f4 = f2 * f2;
        let low = EXP2_P[0] + f * EXP2_P[1] + f2 * (EXP2_P[2] + f * EXP2_P[3]);
        let high = EXP2_P[4] + f * EXP2_P[5] + f2 * EXP2_P[6];
        low + f4 * high
    });
    // 2^n: the low mantissa bits of `rounded + 1023` are n + 1023 (in [872, 1152]),
    // which the shift moves into the exponent field. NaN gives some finite power,
    // and p is NaN then.
    let scale = each(rounded, |r| f64::from_bits((r + 1023.0).to_bits() << 52));
    each2(p, scale, |p, scale| (p * scale) as f32)
}

/// `x^y` as the GPU computes it, `exp2(y * log2(x))`, except that `y == 0` gives 1 for
/// every `x` (IEEE 754 and Rust's `powf` agree). So `pow(0, y > 0) == 0`,
/// `pow(0, y < 0) == +inf`, and a negative `x` gives NaN (GPUs leave it undefined).
#[inline(always)]
pub(crate) fn pow<const W: usize>(x: F32s<W>, y: F32s<W>) -> F32s<W> {
    let t = each2(y, log2_wide(x), |y, l| f64::from(y) * l);
    each2(y, exp2_wide(t), |y, r| if y == 0.0 { 1.0 } else { r })
}

#[cfg(test)]
mod tests {
    use super::*;

    // One value at a time, as a scalar call runs them.
    fn log2(x: f32) -> f32 {
        super::log2([x; 4])[0]
    }
    fn exp2(x: f32) -> f32 {
        super::exp2([x; 4])[0]
    }
    fn pow(x: f32, y: f32) -> f32 {
        super::pow([x; 4], [y; 4])[0]
    }

    /// The distance in ULP (of the exact value's magnitude in f32) between `got` and
    /// the exact `want`.
    fn ulps(got: f32, want: f64) -> f64 {
        let w = want as f32;
        let ulp = if w == 0.0 {
            f64::from(f32::from_bits(1))
        } else {
            let next = f32::from_bits(w.abs().to_bits() + 1);
            f64::from(next) - f64::from(w.abs())
        };
        (f64::from(got) - want).abs() / ulp
    }

    /// Bit patterns spread over every positive finite float, plus the interval where
    /// `log2` cancels most (around 1) in finer steps.
    fn positive_floats() -> impl Iterator<Item = f32> {
        let sweep = (1..0x7f80_0000u32).step_by(331).map(f32::from_bits);
        let near_one = (0..200_000).map(|i| 0.75 + i as f32 * (0.5 / 200_000.0));
        sweep.chain(near_one)
    }

    #[test]
    fn log2_is_within_1_ulp_of_the_exact_value() {
        let mut worst = (0.0, 0.0f32);
        for x in positive_floats() {
            let e = ulps(log2(x), f64::from(x).log2());
            if e > worst.0 {
                worst = (e, x);
            }
        }
        // The bound is 3 ULP (and 2^-21 absolute inside [0.5, 2]).
        println!("log2: worst {} ULP at {:e}", worst.0, worst.1);
        assert!(worst.0 <= 1.0, "log2: {} ULP at {:e}", worst.0, worst.1);
    }

    #[test]
    fn exp2_is_within_1_ulp_of_the_exact_value() {
        let mut worst = (0.0, 0.0f32);
        let sweep = (0..2_000_000).map(|i| -160.0 + i as f32 * (290.0 / 2_000_000.0));
        let small = (0..100_000).map(|i| (i as f32 - 50_000.0) * 1e-6);
        for x in sweep.chain(small) {
            let want = f64::from(x).exp2();
            if want > f64::from(f32::MAX) {
                assert_eq!(exp2(x), f32::INFINITY, "{x}");
                continue;
            }
            let e = ulps(exp2(x), want);
            if e > worst.0 {
                worst = (e, x);
            }
        }
        // The bound is 3 + 2|x| ULP; this is well inside it everywhere.
        println!("exp2: worst {} ULP at {:e}", worst.0, worst.1);
        assert!(worst.0 <= 1.0, "exp2: {} ULP at {:e}", worst.0, worst.1);
    }

    #[test]
    fn pow_for_gamma_is_within_the_bound_exp2_and_log2_give_it() {
        // pow inherits exp2(y * log2(x)) on a GPU, a few ULP for display gamma; here
        // the product stays in f64.
        let mut worst = 0.0f64;
        for i in 1..=1_000_000 {
            let x = i as f32 / 1_000_000.0;
            for y in [1.0 / 2.2, 2.2, 2.4, 0.5] {
                let want = f64::from(x).powf(f64::from(y));
                if want < 1e-30 {
                    continue;
                }
                worst = worst.max(ulps(pow(x, y), want));
            }
        }
        println!("pow, display gamma: worst {worst} ULP");
        assert!(worst <= 1.0, "pow: {worst} ULP");
    }

    #[test]
    fn pow_is_within_1_ulp_over_the_whole_range() {
        let mut worst = (0.0, 0.0f32, 0.0f32);
        for x in positive_floats().step_by(7) {
            for y in [-7.5, -1.0, -0.3, 0.1, 1.0 / 2.2, 1.0, 3.0, 11.0] {
                let want = f64::from(x).powf(f64::from(y));
                // Results that overflow or leave the normal range are checked above.
                if !(1.2e-38..=3.4e38).contains(&want) {
                    continue;
                }
                let e = ulps(pow(x, y), want);
                if e > worst.0 {
                    worst = (e, x, y);
                }
            }
        }
        println!("pow: worst {} ULP at ({:e}, {})", worst.0, worst.1, worst.2);
        assert!(worst.0 <= 1.0, "pow: {worst:?}");
    }

    #[test]
    fn each_value_is_computed_on_its_own() {
        // The lanes of one call do not influence each other: any mix gives each value
        // the bits it has alone.
        let xs = [0.3, 0.0, f32::NAN, 7e-39, -2.0, 1e30, 1.0, f32::INFINITY];
        let ys = [0.5, 0.0, -3.0, 2.2, 1.0, 0.1, f32::NAN, -1.0];
        for k in 0..xs.len() {
            let x: F32s<4> = std::array::from_fn(|l| xs[(k + l) % xs.len()]);
            let y: F32s<4> = std::array::from_fn(|l| ys[(k * 3 + l) % ys.len()]);
            for l in 0..4 {
                let same = |a: f32, b: f32| a.to_bits() == b.to_bits();
                assert!(same(super::log2(x)[l], log2(x[l])));
                assert!(same(super::exp2(x)[l], exp2(x[l])));
                assert!(same(super::pow(x, y)[l], pow(x[l], y[l])));
            }
        }
    }

    #[test]
    fn special_values_are_the_documented_ones() {
        assert_eq!(log2(0.0), f32::NEG_INFINITY);
        assert_eq!(log2(-0.0), f32::NEG_INFINITY);
        assert_eq!(log2(f32::INFINITY), f32::INFINITY);
        assert!(log2(-1.0).is_nan());
        assert!(log2(f32::NEG_INFINITY).is_nan());
        assert!(log2(f32::NAN).is_nan());
        assert_eq!(log2(1.0), 0.0);
        for k in -149..128 {
            let x = f64::from(k).exp2() as f32;
            assert_eq!(log2(x), k as f32, "log2(2^{k})");
            assert_eq!(exp2(k as f32), x, "exp2({k})");
        }
        assert_eq!(exp2(128.0), f32::INFINITY);
        assert_eq!(exp2(f32::INFINITY), f32::INFINITY);
        assert_eq!(exp2(f32::NEG_INFINITY), 0.0);
        assert_eq!(exp2(-151.0), 0.0);
        assert!(exp2(f32::NAN).is_nan());
        assert_eq!(pow(0.0, 0.4), 0.0);
        assert_eq!(pow(0.0, -1.0), f32::INFINITY);
        assert_eq!(pow(0.0, 0.0), 1.0);
        assert_eq!(pow(f32::NAN, 0.0), 1.0);
        assert!(pow(-8.0, 1.0 / 3.0).is_nan());
        assert!(pow(-2.0, 2.0).is_nan());
        assert_eq!(pow(1.0, 7.5), 1.0);
        assert_eq!(pow(2.0, 10.0), 1024.0);
        assert_eq!(pow(f32::INFINITY, 2.0), f32::INFINITY);
        assert_eq!(pow(f32::INFINITY, -2.0), 0.0);
    }
}
