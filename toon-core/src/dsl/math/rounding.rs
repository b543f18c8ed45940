//! `floor`, `ceil`, `trunc` and `round` (ties to even) for `f32`, exact for every input,
//! without a libm call.
//!
//! Where the build's target has a rounding instruction ([`HARDWARE_ROUNDING`]: x86 with
//! SSE4.1, which this workspace's `.cargo/config.toml` asks for with `x86-64-v2`;
//! AArch64; WebAssembly) these are `f32::floor` and co., one instruction a component,
//! and four lanes of them one vector instruction. The plain x86-64 target (SSE2, the
//! default when toon is built as a dependency) has none, so there `f32::floor` and
//! friends compile to calls of `floorf` and co., one per component, which also keeps the
//! lane forms from being vectorized. There these are float additions, selects and
//! sign-bit operations ([`by_addition`]; not even a conversion to `i32`, whose
//! saturation on NaN and overflow costs more than the rounding): adding and removing
//! 2^23 rounds a magnitude below 2^23 to an integer, and from 2^23 up, and for
//! infinities and NaN, every `f32` is its own rounding. The sign of a zero result follows
//! the input, as IEEE 754 rounds do. Both forms give the same bits for every input (a
//! test compares each with the library's), so only the speed depends on the target.
//!
//! The choice is made when the crate is compiled, not at run time: the simulator's
//! AVX2 + FMA compilation of its hot paths (`sim::cpu_features`) inlines these into its
//! lane loops, and a choice at run time would be a check inside each of them.

/// Whether the target the crate is compiled for rounds `f32` in one instruction, so that
/// `f32::floor` and co. are not calls into libm.
pub(crate) const HARDWARE_ROUNDING: bool = cfg!(any(
    all(
        any(target_arch = "x86", target_arch = "x86_64"),
        target_feature = "sse4.1"
    ),
    target_arch = "aarch64",
    target_arch = "wasm32",
));

/// `x` rounded toward zero: `f32::trunc`, bit for bit.
#[inline(always)]
pub(crate) fn trunc(x: f32) -> f32 {
    if HARDWARE_ROUNDING {
        x.trunc()
    } else {
        by_addition::trunc(x)
    }
}

/// The largest integer `<= x`: `f32::floor`, bit for bit.
#[inline(always)]
pub(crate) fn floor(x: f32) -> f32 {
    if HARDWARE_ROUNDING {
        x.floor()
    } else {
        by_addition::floor(x)
    }
}

/// The smallest integer `>= x`: `f32::ceil`, bit for bit (`ceil(-0.5) == -0.0`).
#[inline(always)]
pub(crate) fn ceil(x: f32) -> f32 {
    if HARDWARE_ROUNDING {
        x.ceil()
    } else {
        -by_addition::floor(-x)
    }
}

/// `x` rounded to the nearest integer, ties to even: `f32::round_ties_even`, bit for bit.
#[inline(always)]
pub(crate) fn round_ties_even(x: f32) -> f32 {
    if HARDWARE_ROUNDING {
        x.round_ties_even()
    } else {
        by_addition::round_ties_even(x)
    }
}

/// The roundings without a rounding instruction: float additions, selects and sign bits.
mod by_addition {
    /// 2^23: from here up every `f32` is an integer, and below it adding and removing it
    /// rounds a magnitude to the nearest integer, ties to even (the default rounding mode).
    const NO_FRACTION: f32 = 8_388_608.0;

    /// [`super::trunc`] without a rounding instruction.
    #[inline(always)]
    pub(super) fn trunc(x: f32) -> f32 {
        let a = x.abs();
        let nearest = (a + NO_FRACTION) - NO_FRACTION;
        let down = if nearest > a { nearest - 1.0 } else { nearest };
        if a < NO_FRACTION {
            down.copysign(x)
        } else {
            x
        }
    }

    /// [`super::floor`] without a rounding instruction.
    ///
    /// Rounds `|x|` to the nearest integer and gives it `x`'s sign, then steps down where
    /// that went up. The result's sign bit is always `x`'s (`floor(-0.5) == -1`,
    /// `floor(-0.0) == -0.0`), so the sign is one `or`, not a `copysign`.
    #[inline(always)]
    pub(super) fn floor(x: f32) -> f32 {
        let a = x.abs();
        let nearest = (a + NO_FRACTION) - NO_FRACTION;
        let signed = f32::from_bits(nearest.to_bits() | (x.to_bits() & SIGN_BIT));
        let down = if signed > x { signed - 1.0 } else { signed };
        if a < NO_FRACTION {
            down
        } else {
            x
        }
    }

    /// The sign bit of an `f32`.
    const SIGN_BIT: u32 = 0x8000_0000;

    /// [`super::round_ties_even`] without a rounding instruction.
    #[inline(always)]
    pub(super) fn round_ties_even(x: f32) -> f32 {
        let a = x.abs();
        let nearest = (a + NO_FRACTION) - NO_FRACTION;
        if a < NO_FRACTION {
            nearest.copysign(x)
        } else {
            x
        }
    }
}

/// 1.5 * 2^23, whose bits are [`INTEGER_BITS`]: an integer-valued `k` with
/// `|k| < 2^22` added to it lands where the low mantissa bits are `k` itself.
const INTEGER_BIAS: f32 = 12_582_912.0;
const INTEGER_BITS: i32 = 0x4b40_0000;

/// An integer-valued `k` with `|k| < 2^22` as an `i32`: `k as i32`, but with an
/// addition and bit operations instead of a conversion, whose saturation rules cost
/// more (and keep four lanes of it from being one vector instruction).
#[inline(always)]
pub(crate) fn small_integer_to_i32(k: f32) -> i32 {
    ((k + INTEGER_BIAS).to_bits() as i32).wrapping_sub(INTEGER_BITS)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Values of every kind: zeros, halves, near-integers, the 2^23 boundary, huge,
    /// subnormal, infinite; and a sweep of bit patterns across the whole range.
    fn values() -> Vec<f32> {
        let mut v = vec![
            0.0,
            -0.0,
            0.5,
            -0.5,
            1.5,
            -1.5,
            2.5,
            -2.5,
            0.49999997,
            -0.49999997,
            1.0,
            -1.0,
            8_388_607.5,
            -8_388_607.5,
            8_388_608.0,
            -8_388_609.0,
            16_777_215.0,
            1e30,
            -1e30,
            f32::MAX,
            f32::MIN,
            1e-40,
            -1e-40,
            f32::MIN_POSITIVE,
            f32::INFINITY,
            f32::NEG_INFINITY,
        ];
        v.extend((0..4000).map(|i| (i as f32 - 2000.0) * 0.173));
        v.extend((0..200_000u32).map(|i| f32::from_bits(i.wrapping_mul(21_473))));
        v
    }

    fn same(a: f32, b: f32) -> bool {
        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
    }

    #[test]
    fn each_rounding_is_the_std_one_bit_for_bit() {
        // The form this build uses, and the one without a rounding instruction (the
        // form of builds for plain x86-64), which this build may not use.
        for x in values() {
            assert!(same(by_addition::trunc(x), x.trunc()), "trunc({x:e})");
            assert!(same(by_addition::floor(x), x.floor()), "floor({x:e})");
            assert!(same(-by_addition::floor(-x), x.ceil()), "ceil({x:e})");
            assert!(
                same(by_addition::round_ties_even(x), x.round_ties_even()),
                "round({x:e})"
            );
            assert!(same(trunc(x), x.trunc()), "trunc({x:e})");
            assert!(same(floor(x), x.floor()), "floor({x:e})");
            assert!(same(ceil(x), x.ceil()), "ceil({x:e})");
            assert!(
                same(round_ties_even(x), x.round_ties_even()),
                "round({x:e})"
            );
        }
        for r in [trunc, floor, ceil, round_ties_even] {
            assert!(r(f32::NAN).is_nan());
        }
    }

    #[test]
    fn small_integers_convert_exactly() {
        for k in (-4_194_303..=4_194_303)
            .step_by(7)
            .chain([-4_194_303, -1, 0, 1, 4_194_303])
        {
            assert_eq!(small_integer_to_i32(k as f32), k);
        }
        assert_eq!(small_integer_to_i32(-0.0), 0);
    }
}
