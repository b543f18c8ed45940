//! The arithmetic precisions an emulation can run at, and the rounding of one result.

/// The precision an [`Emulator`](super::Emulator) computes in: which rounding every
/// floating-point result gets.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Precision {
    /// Nothing is rounded below f64: the accuracy reference. Values the IR holds as f32
    /// (literals, uniforms, texels) enter exactly; every operation keeps its f64 result.
    F64,
    /// Every value at the width the IR declares (f32 for everything the DSL writes):
    /// what a GPU computes at `highp`, with correctly rounded operations.
    F32,
    /// Every float result rounded to IEEE binary16, inputs and constants included: a
    /// GPU that runs the whole stage in half precision.
    F16,
    /// What the GLSL ES files written with `--glsl-precision mediump` compute on a GPU
    /// with half-precision ALUs: binary16 in the fragment stage's functions, binary32 in
    /// the functions kept `highp`, following GLSL ES's rule that an operation is
    /// evaluated at the highest precision of its operands. `docs/numerics.md` ("The IR
    /// emulator") says where each rounding happens.
    Mediump,
}

/// How one operation's float result is rounded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Rounding {
    /// Kept as computed in f64.
    Exact,
    /// To the nearest binary32 (ties to even).
    F32,
    /// To the nearest binary16 (ties to even), overflowing to ±inf.
    F16,
}

impl Rounding {
    /// `x` rounded.
    #[inline(always)]
    pub(crate) fn apply(self, x: f64) -> f64 {
        match self {
            Rounding::Exact => x,
            Rounding::F32 => x as f32 as f64,
            Rounding::F16 => round_f16(x),
        }
    }

    /// Each lane rounded.
    #[inline(always)]
    pub(crate) fn lanes(self, x: [f64; 4]) -> [f64; 4] {
        match self {
            Rounding::Exact => x,
            // Written out: `array::map` is not reliably inlined, and this is the
            // emulator's innermost loop.
            Rounding::F32 => [
                x[0] as f32 as f64,
                x[1] as f32 as f64,
                x[2] as f32 as f64,
                x[3] as f32 as f64,
            ],
            Rounding::F16 => [
                round_f16(x[0]),
                round_f16(x[1]),
                round_f16(x[2]),
                round_f16(x[3]),
            ],
        }
    }
}

/// The largest finite binary16 value.
const F16_MAX: f64 = 65504.0;

/// `x` rounded to the nearest IEEE binary16 value, ties to even: ±inf from 65520 in
/// magnitude up, subnormals (steps of 2^-24 below 2^-14) as IEEE defines them, NaN kept.
///
/// The rounding is done here rather than by `half::f16::from_f64`, which rounds twice
/// (through f32 where the CPU has F16C, or after dropping the low 32 mantissa bits in its
/// portable path) and so misrounds values just above a tie. Scaling by a power of two is
/// exact, so rounding `x / q` to an integer, `q` the binary16 step at `x`, and scaling
/// back gives the correctly rounded value; it converts to `half::f16` without loss.
#[inline]
pub(crate) fn round_f16(x: f64) -> f64 {
    let exponent = ((x.to_bits() >> 52) & 0x7ff) as i64 - 1023;
    if exponent >= 16 {
        // |x| >= 65536, inf or NaN: overflow keeps the sign, NaN stays NaN.
        return if x.is_nan() {
            x
        } else {
            f64::INFINITY.copysign(x)
        };
    }
    // The step of binary16 at x: 2^(e - 10) for normals, 2^-24 for subnormals.
    let e = exponent.max(-14);
    let step = f64::from_bits(((e - 10 + 1023) as u64) << 52);
    let inverse = f64::from_bits(((10 - e + 1023) as u64) << 52);
    // |x * inverse| < 2^11, where adding 2^52 rounds to an integer, ties to even.
    let r = round_ties_even(x * inverse) * step;
    if r.abs() > F16_MAX {
        f64::INFINITY.copysign(x)
    } else {
        r
    }
}

/// 2^52: from here on every f64 is an integer.
const INTEGRAL: f64 = 4_503_599_627_370_496.0;

/// `x` rounded to an integer, ties to even, without a libm call (the baseline x86-64
/// instruction set has no rounding instruction): adding 2^52 rounds in the FPU's
/// default mode.
#[inline(always)]
pub(crate) fn round_ties_even(x: f64) -> f64 {
    if x.abs() < INTEGRAL {
        ((x.abs() + INTEGRAL) - INTEGRAL).copysign(x)
    } else {
        x
    }
}

/// `x` rounded toward zero, without a libm call.
#[inline(always)]
pub(crate) fn trunc(x: f64) -> f64 {
    if x.abs() < INTEGRAL {
        (x as i64 as f64).copysign(x)
    } else {
        x
    }
}

/// The largest integer `<= x`, without a libm call.
#[inline(always)]
pub(crate) fn floor(x: f64) -> f64 {
    let t = trunc(x);
    if t > x {
        t - 1.0
    } else {
        t
    }
}

/// The smallest integer `>= x`, without a libm call.
#[inline(always)]
pub(crate) fn ceil(x: f64) -> f64 {
    let t = trunc(x);
    if t < x {
        t + 1.0
    } else {
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use half::f16;

    #[test]
    fn every_binary16_value_is_kept_and_every_midpoint_rounds_to_even() {
        for bits in 0..=u16::MAX {
            let h = f16::from_bits(bits);
            if h.is_nan() {
                assert!(round_f16(h.to_f64()).is_nan());
                continue;
            }
            let x = h.to_f64();
            assert_eq!(round_f16(x).to_bits(), x.to_bits(), "{h}");
            if h.is_infinite() || bits & 0x7fff == 0x7bff {
                continue;
            }
            // The midpoint to the next value away from zero rounds to the even one of
            // the two; a hair above it rounds away, a hair below towards zero.
            let next = f16::from_bits(bits + 1).to_f64();
            let mid = (x + next) / 2.0;
            let even = if bits & 1 == 0 { x } else { next };
            assert_eq!(round_f16(mid), even, "midpoint after {h}");
            let above = if mid > 0.0 {
                mid.next_up()
            } else {
                mid.next_down()
            };
            let below = if mid > 0.0 {
                mid.next_down()
            } else {
                mid.next_up()
            };
            assert_eq!(round_f16(above), next, "just past the midpoint after {h}");
            assert_eq!(round_f16(below), x, "just short of the midpoint after {h}");
        }
    }

    #[test]
    fn the_rounding_functions_agree_with_std() {
        let mut rng = crate::test_rng::Xorshift64::new(0x2545_f491_4f6c_dd1d);
        let specials = [
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.5,
            2.5,
            -2.5,
            1e300,
            -1e300,
            f64::INFINITY,
            f64::NAN,
            4503599627370495.5,
        ];
        for i in 0..200_000 {
            let state = rng.next_u64();
            let x = match i % 3 {
                0 => specials[i % specials.len()],
                1 => f64::from_bits(state),
                _ => (state >> 11) as f64 / (1u64 << 40) as f64 - 4096.0,
            };
            let same = |a: f64, b: f64| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
            assert!(same(trunc(x), x.trunc()), "trunc {x:e}");
            assert!(same(floor(x), x.floor()), "floor {x:e}");
            assert!(same(ceil(x), x.ceil()), "ceil {x:e}");
            assert!(same(round_ties_even(x), x.round_ties_even()), "round {x:e}");
        }
    }

    #[test]
    fn overflow_gives_infinity_and_binary32_inputs_match_half() {
        assert_eq!(round_f16(65504.0), 65504.0);
        assert_eq!(round_f16(65519.99), 65504.0);
        assert_eq!(round_f16(65520.0), f64::INFINITY);
        assert_eq!(round_f16(-1e300), f64::NEG_INFINITY);
        assert_eq!(round_f16(1e-30), 0.0);
        assert_eq!(round_f16(2f64.powi(-24)), 2f64.powi(-24));
        assert_eq!(
            round_f16(2f64.powi(-25)),
            0.0,
            "the tie below the least subnormal"
        );
        // binary32 → binary16 is a single rounding in `half`, so it must agree.
        let mut rng = crate::test_rng::Xorshift64::new(0x9e37_79b9_7f4a_7c15);
        for _ in 0..200_000 {
            let x = f32::from_bits((rng.next_u64() >> 32) as u32);
            let mine = round_f16(f64::from(x));
            let theirs = f16::from_f32(x).to_f64();
            assert!(
                mine.to_bits() == theirs.to_bits() || (mine.is_nan() && theirs.is_nan()),
                "{x:e}: {mine:e} vs {theirs:e}"
            );
        }
    }
}
