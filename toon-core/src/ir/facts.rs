//! What is known about each value while a function is built: a range, and whether the
//! value can be NaN, `-0.0` or subnormal. The builder uses it to leave out guards whose
//! input already satisfies them (a `select` whose condition is decided, a `clamp` of a
//! value already inside its bounds) and to build a callee again for the facts of its
//! arguments (`ModuleBuilder::function_for`).
//!
//! Facts start at what a host guarantees: uniform members with a declared range (the
//! `#[range]` of a `#[derive(Uniform)]` field, enforced by `to_bytes`), texels of the
//! 8-bit textures toon binds (in [0, 1]), literals, and the results of functions built
//! with facts. Everything else, varyings included, is unknown.
//!
//! Every rule holds at every precision a program is exported at (f32, f16 and GLSL ES
//! `mediump`): each computed bound is widened by 2^-10 of itself (mediump's relative
//! precision; every f32 operation the rules cover is within a few ULP), and any bound
//! beyond 65504, the largest half float, counts as reaching infinity.

use naga::{BinaryOperator, Expression, Handle, Literal, MathFunction, UnaryOperator};

/// The largest finite half float: beyond it a value may be infinite at f16 or
/// `mediump`, so ranges reaching past it are taken to reach infinity.
const OVERFLOW: f64 = 65504.0;

/// The relative error allowed for one rounded operation: `mediump`'s 2^-10.
const ROUNDING: f64 = 1.0 / 1024.0;

/// The smallest positive normal f32.
const MIN_NORMAL: f64 = f32::MIN_POSITIVE as f64;

/// What is known of one value (of every component, for vectors).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fact {
    /// Nothing: any value of its type.
    Unknown,
    /// A boolean known at build time.
    Bool(bool),
    /// A float (or float vector) whose every component lies in the range.
    Float(Range),
}

/// A set of floats: `[lo, hi]` (bounds may be infinite), plus whether NaN, `-0.0` and
/// values of magnitude below the smallest normal f32 (other than 0) can occur.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// The least value (`-inf` allowed).
    pub lo: f64,
    /// The greatest value (`+inf` allowed).
    pub hi: f64,
    /// Whether the value can be NaN.
    pub nan: bool,
    /// Whether the value can be `-0.0` (only meaningful when 0 is in the range).
    pub neg_zero: bool,
    /// Whether the value can be subnormal (non-zero, below 2^-126 in magnitude).
    pub tiny: bool,
}

impl Range {
    /// Every float.
    pub const ANY: Range = Range {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
        nan: true,
        neg_zero: true,
        tiny: true,
    };

    /// Exactly `v`.
    pub fn exact(v: f32) -> Range {
        Range {
            lo: v as f64,
            hi: v as f64,
            nan: v.is_nan(),
            neg_zero: v == 0.0 && v.is_sign_negative(),
            tiny: v.is_subnormal(),
        }
    }

    /// A value the host keeps in `[lo, hi]` (finite bounds), as `dsl::stable::sanitize`
    /// leaves it: never NaN, `-0.0` only if the range holds negative values, subnormal
    /// only if the range reaches that close to 0.
    pub fn kept_in(lo: f32, hi: f32) -> Range {
        let (lo, hi) = (lo as f64, hi as f64);
        Range {
            lo,
            hi,
            nan: false,
            neg_zero: lo < 0.0 && hi >= 0.0,
            tiny: lo < MIN_NORMAL && hi > -MIN_NORMAL && !(lo == 0.0 && hi == 0.0),
        }
        .overflowed()
    }

    /// A texel of an 8-bit texture: in [0, 1], never NaN, `-0.0` or subnormal.
    pub const TEXEL: Range = Range {
        lo: 0.0,
        hi: 1.0,
        nan: false,
        neg_zero: false,
        tiny: false,
    };

    fn is_any(&self) -> bool {
        self.nan && self.lo == f64::NEG_INFINITY && self.hi == f64::INFINITY
    }

    fn finite(&self) -> bool {
        !self.nan && self.lo.is_finite() && self.hi.is_finite()
    }

    fn contains_zero(&self) -> bool {
        self.lo <= 0.0 && self.hi >= 0.0
    }

    fn join(self, other: Range) -> Range {
        Range {
            lo: self.lo.min(other.lo),
            hi: self.hi.max(other.hi),
            nan: self.nan || other.nan,
            neg_zero: self.neg_zero || other.neg_zero,
            tiny: self.tiny || other.tiny,
        }
    }

    /// Bounds past the half-float range reach infinity.
    fn overflowed(mut self) -> Range {
        if self.hi > OVERFLOW {
            self.hi = f64::INFINITY;
        }
        if self.lo < -OVERFLOW {
            self.lo = f64::NEG_INFINITY;
        }
        if self.lo > OVERFLOW {
            self.lo = OVERFLOW;
        }
        if self.hi < -OVERFLOW {
            self.hi = -OVERFLOW;
        }
        self
    }

    /// The range of a rounded result computed from exact bounds: each bound moved out
    /// by the rounding error (a rounded value keeps its sign), then overflow. A bound
    /// computed as NaN (`0 * inf`, `inf - inf`) makes the range every value.
    fn rounded(lo: f64, hi: f64, nan: bool, neg_zero: bool) -> Range {
        if lo.is_nan() || hi.is_nan() {
            return Range::ANY;
        }
        let out = |x: f64, up: bool| {
            let grow = x.abs() * ROUNDING;
            if up {
                x + grow
            } else {
                x - grow
            }
        };
        let (lo, hi) = (out(lo, false), out(hi, true));
        Range {
            lo,
            hi,
            nan,
            neg_zero: neg_zero && lo <= 0.0 && hi >= 0.0,
            // A rounded product or quotient of normal values can underflow.
            tiny: lo < MIN_NORMAL && hi > -MIN_NORMAL,
        }
        .overflowed()
    }

    fn negate(self) -> Range {
        Range {
            lo: -self.hi,
            hi: -self.lo,
            nan: self.nan,
            neg_zero: self.contains_zero(),
            tiny: self.tiny,
        }
    }

    fn add(self, b: Range) -> Range {
        let nan = self.nan
            || b.nan
            || (self.hi == f64::INFINITY && b.lo == f64::NEG_INFINITY)
            || (self.lo == f64::NEG_INFINITY && b.hi == f64::INFINITY);
        // x + y is -0 only for -0 + -0 (round to nearest).
        let mut r = Range::rounded(
            self.lo + b.lo,
            self.hi + b.hi,
            nan,
            self.neg_zero && b.neg_zero,
        );
        r.tiny = self.tiny || b.tiny || r.tiny;
        r
    }

    fn mul(self, b: Range) -> Range {
        let products = [
            self.lo * b.lo,
            self.lo * b.hi,
            self.hi * b.lo,
            self.hi * b.hi,
        ];
        let zero_times_inf = (self.contains_zero() && (b.lo.is_infinite() || b.hi.is_infinite()))
            || (b.contains_zero() && (self.lo.is_infinite() || self.hi.is_infinite()));
        let nan = self.nan || b.nan || zero_times_inf;
        let products = products.map(|p| if p.is_nan() { 0.0 } else { p });
        let lo = products.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = products.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let signs_mix = self.lo < 0.0 || b.lo < 0.0 || self.neg_zero || b.neg_zero;
        Range::rounded(lo, hi, nan, signs_mix)
    }

    fn div(self, b: Range) -> Range {
        if b.contains_zero() || b.nan {
            return Range::ANY;
        }
        let inf_over_inf = (self.lo.is_infinite() || self.hi.is_infinite())
            && (b.lo.is_infinite() || b.hi.is_infinite());
        let quotients = [
            self.lo / b.lo,
            self.lo / b.hi,
            self.hi / b.lo,
            self.hi / b.hi,
        ]
        .map(|q| if q.is_nan() { 0.0 } else { q });
        let lo = quotients.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = quotients.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let signs_mix = self.lo < 0.0 || b.lo < 0.0 || self.neg_zero;
        Range::rounded(lo, hi, self.nan || inf_over_inf, signs_mix)
    }
}

impl Fact {
    /// The fact as a float range: `ANY` when nothing is known.
    pub fn range(self) -> Range {
        match self {
            Fact::Float(r) => r,
            _ => Range::ANY,
        }
    }

    /// A float fact, `Unknown` where it says nothing.
    pub fn float(r: Range) -> Fact {
        if r.is_any() && r.neg_zero && r.tiny {
            Fact::Unknown
        } else {
            Fact::Float(r)
        }
    }

    /// A key for building a callee once per distinct set of argument facts.
    pub(crate) fn key(self) -> FactKey {
        match self {
            Fact::Unknown => FactKey::Unknown,
            Fact::Bool(b) => FactKey::Bool(b),
            Fact::Float(r) => FactKey::Float {
                lo: r.lo.to_bits(),
                hi: r.hi.to_bits(),
                flags: r.nan as u8 | (r.neg_zero as u8) << 1 | (r.tiny as u8) << 2,
            },
        }
    }
}

/// [`Fact`] in a hashable form.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum FactKey {
    Unknown,
    Bool(bool),
    Float { lo: u64, hi: u64, flags: u8 },
}

/// Whether `a op b` holds for every value the facts allow (`Some(true)`), for none
/// (`Some(false)`), or is not decided. Ordered comparisons are false when an operand
/// is NaN, on every target.
pub(crate) fn compare(op: BinaryOperator, a: Range, b: Range) -> Option<bool> {
    let may_nan = a.nan || b.nan;
    let (always, never) = match op {
        BinaryOperator::Less => (a.hi < b.lo, a.lo >= b.hi),
        BinaryOperator::LessEqual => (a.hi <= b.lo, a.lo > b.hi),
        BinaryOperator::Greater => (a.lo > b.hi, a.hi <= b.lo),
        BinaryOperator::GreaterEqual => (a.lo >= b.hi, a.hi < b.lo),
        _ => return None,
    };
    if never {
        Some(false)
    } else if always && !may_nan {
        Some(true)
    } else {
        None
    }
}

/// Whether `select(reject, a, a op c)` is always `a`: `a` is never NaN, and every value
/// of `a` that fails the comparison equals `reject` (the constant `reject_value`), sign
/// of zero included. This is the lower bound of `clamp_stable` meeting a value already
/// at or above it: at the bound, both branches give the same number.
pub(crate) fn select_keeps(op: BinaryOperator, a: Range, c: Range, reject_value: f32) -> bool {
    if a.nan || c.nan || c.lo != c.hi {
        return false;
    }
    let (c, r) = (c.lo, reject_value as f64);
    // The values of `a` that fail `a op c`, as an interval (closed where it can be).
    let (fail_lo, fail_hi, fail_hi_open) = match op {
        BinaryOperator::Greater => (a.lo, a.hi.min(c), false),
        BinaryOperator::GreaterEqual => (a.lo, a.hi.min(c), true),
        _ => return false,
    };
    let empty = fail_lo > fail_hi || (fail_hi_open && fail_lo >= fail_hi);
    if empty {
        return true;
    }
    // Otherwise the failing values must all be `r`: the interval is the point `r`
    // (a half-open one that ends at `c` holds the point only if no value lies between).
    let point =
        fail_lo == r && (fail_hi == r || (fail_hi_open && !a.tiny && r == 0.0 && c <= MIN_NORMAL));
    let sign_ok = r != 0.0 || (reject_value.is_sign_positive() && !a.neg_zero);
    point && sign_ok
}

/// The fact of an expression from the facts of its operands (`of`). Uniform loads,
/// arguments and call results are the builder's: this covers the rest.
pub(crate) fn transfer(expr: &Expression, of: impl Fn(Handle<Expression>) -> Fact) -> Fact {
    let r = |h: Handle<Expression>| of(h).range();
    match *expr {
        Expression::Literal(Literal::F32(v)) => Fact::Float(Range::exact(v)),
        Expression::Literal(Literal::Bool(b)) => Fact::Bool(b),
        Expression::AccessIndex { base, .. } | Expression::Access { base, .. } => match of(base) {
            Fact::Float(range) => Fact::Float(range),
            _ => Fact::Unknown,
        },
        Expression::Swizzle { vector, .. } => of(vector),
        Expression::Splat { value, .. } => of(value),
        Expression::Compose { ref components, .. } => {
            let mut joined: Option<Range> = None;
            for &c in components {
                match of(c) {
                    Fact::Float(range) => joined = Some(joined.map_or(range, |j| j.join(range))),
                    _ => return Fact::Unknown,
                }
            }
            joined.map_or(Fact::Unknown, Fact::float)
        }
        Expression::Unary { op, expr } => match (op, of(expr)) {
            (UnaryOperator::Negate, Fact::Float(range)) => Fact::float(range.negate()),
            (UnaryOperator::LogicalNot, Fact::Bool(b)) => Fact::Bool(!b),
            _ => Fact::Unknown,
        },
        Expression::Binary { op, left, right } => match op {
            BinaryOperator::Add => Fact::float(r(left).add(r(right))),
            BinaryOperator::Subtract => Fact::float(r(left).add(r(right).negate())),
            BinaryOperator::Multiply => {
                // Only scalar and componentwise products: a matrix or dot product sums.
                Fact::float(r(left).mul(r(right)))
            }
            BinaryOperator::Divide => Fact::float(r(left).div(r(right))),
            BinaryOperator::LogicalAnd => match (of(left), of(right)) {
                (Fact::Bool(false), _) | (_, Fact::Bool(false)) => Fact::Bool(false),
                (Fact::Bool(true), Fact::Bool(true)) => Fact::Bool(true),
                _ => Fact::Unknown,
            },
            BinaryOperator::LogicalOr => match (of(left), of(right)) {
                (Fact::Bool(true), _) | (_, Fact::Bool(true)) => Fact::Bool(true),
                (Fact::Bool(false), Fact::Bool(false)) => Fact::Bool(false),
                _ => Fact::Unknown,
            },
            _ => match (of(left), of(right)) {
                (Fact::Float(a), Fact::Float(b)) => {
                    compare(op, a, b).map_or(Fact::Unknown, Fact::Bool)
                }
                _ => Fact::Unknown,
            },
        },
        Expression::Select { accept, reject, .. } => match (of(accept), of(reject)) {
            (Fact::Float(a), Fact::Float(b)) => Fact::float(a.join(b)),
            _ => Fact::Unknown,
        },
        Expression::Math {
            fun,
            arg,
            arg1,
            arg2,
            ..
        } => math(fun, r(arg), arg1.map(r), arg2.map(r)),
        Expression::ImageSample { .. } => Fact::Float(Range::TEXEL),
        _ => Fact::Unknown,
    }
}

fn math(fun: MathFunction, a: Range, b: Option<Range>, c: Option<Range>) -> Fact {
    let unit = |nan: bool| Range {
        lo: 0.0,
        hi: 1.0,
        nan,
        neg_zero: false,
        tiny: true,
    };
    let fact = match (fun, b, c) {
        (MathFunction::Abs, None, None) => Range {
            lo: if a.contains_zero() {
                0.0
            } else {
                a.lo.abs().min(a.hi.abs())
            },
            hi: a.lo.abs().max(a.hi.abs()),
            nan: a.nan,
            neg_zero: false,
            tiny: a.tiny,
        },
        // x - floor(x) is in [0, 1] for finite x (1 where a tiny negative x rounds up).
        (MathFunction::Fract, None, None) => unit(!a.finite()),
        (MathFunction::Saturate, None, None) if !a.nan => Range {
            lo: a.lo.clamp(0.0, 1.0),
            hi: a.hi.clamp(0.0, 1.0),
            nan: false,
            neg_zero: a.neg_zero,
            tiny: a.tiny,
        },
        (MathFunction::Min, Some(b), None) if !a.nan && !b.nan => Range {
            lo: a.lo.min(b.lo),
            hi: a.hi.min(b.hi),
            nan: false,
            neg_zero: a.neg_zero || b.neg_zero,
            tiny: a.tiny || b.tiny,
        },
        (MathFunction::Max, Some(b), None) if !a.nan && !b.nan => Range {
            lo: a.lo.max(b.lo),
            hi: a.hi.max(b.hi),
            nan: false,
            neg_zero: a.neg_zero || b.neg_zero,
            tiny: a.tiny || b.tiny,
        },
        (MathFunction::Clamp, Some(lo), Some(hi)) if !a.nan && !lo.nan && !hi.nan => Range {
            lo: a.lo.max(lo.lo).min(hi.hi),
            hi: a.hi.min(hi.hi).max(lo.lo),
            nan: false,
            neg_zero: a.neg_zero || lo.neg_zero || hi.neg_zero,
            tiny: a.tiny || lo.tiny || hi.tiny,
        },
        (MathFunction::Sqrt, None, None) if !a.nan && a.lo >= 0.0 => {
            let mut r = Range::rounded(a.lo.sqrt(), a.hi.sqrt(), false, a.neg_zero);
            r.tiny = a.tiny;
            r
        }
        (MathFunction::Sin | MathFunction::Cos, None, None) => Range {
            lo: -1.0,
            hi: 1.0,
            nan: !a.finite(),
            neg_zero: true,
            tiny: true,
        },
        // step(edge, x) is 0 or 1 whatever its operands (1 where `x < edge` is false).
        (MathFunction::Step, Some(_), None) => Range {
            tiny: false,
            ..unit(false)
        },
        (MathFunction::Length, None, None) if a.finite() => {
            let m = a.lo.abs().max(a.hi.abs());
            Range::rounded(0.0, 2.0 * m, false, false)
        }
        (MathFunction::Mix, Some(b), Some(t))
            if a.finite() && b.finite() && t.finite() && t.lo >= 0.0 && t.hi <= 1.0 =>
        {
            Range::rounded(a.lo.min(b.lo), a.hi.max(b.hi), false, true)
        }
        _ => return Fact::Unknown,
    };
    Fact::float(fact)
}

/// What `a` can be where `a op bound` held: an ordered comparison that held means `a`
/// is not NaN, and lies on the bound's side.
pub(crate) fn narrowed(op: BinaryOperator, a: Range, bound: Range) -> Range {
    let mut r = a;
    match op {
        BinaryOperator::Greater | BinaryOperator::GreaterEqual => r.lo = r.lo.max(bound.lo),
        BinaryOperator::Less | BinaryOperator::LessEqual => r.hi = r.hi.min(bound.hi),
        _ => return a,
    }
    r.nan = false;
    if r.lo > 0.0 {
        r.neg_zero = false;
    }
    if r.lo >= MIN_NORMAL || r.hi <= -MIN_NORMAL {
        r.tiny = false;
    }
    if r.lo > r.hi {
        // Never taken (the comparison cannot hold); keep a valid range.
        r.hi = r.lo;
    }
    r
}

/// The union of two ranges.
pub(crate) fn join(a: Range, b: Range) -> Range {
    a.join(b)
}

/// The one value a range holds, if it holds exactly one (sign of zero included).
pub(crate) fn exact_value(r: Range) -> Option<f32> {
    // A range of only zeros that may hold -0 may hold +0 too: not one value.
    (r.lo == r.hi && !r.nan && !(r.lo == 0.0 && r.neg_zero)).then_some(r.lo as f32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_value_at_or_above_the_bound_keeps_itself_through_the_lower_select() {
        // fract of a finite value: [0, 1], never NaN or -0.
        let fract = Range {
            lo: 0.0,
            hi: 1.0,
            nan: false,
            neg_zero: false,
            tiny: true,
        };
        let zero = Range::exact(0.0);
        assert!(select_keeps(BinaryOperator::Greater, fract, zero, 0.0));
        // A NaN input is not kept: the select turns it into the bound.
        assert!(!select_keeps(
            BinaryOperator::Greater,
            Range { nan: true, ..fract },
            zero,
            0.0
        ));
        // -0 would come out as -0 instead of +0.
        assert!(!select_keeps(
            BinaryOperator::Greater,
            Range {
                neg_zero: true,
                ..fract
            },
            zero,
            0.0
        ));
        // Values below the bound are changed by the select.
        assert!(!select_keeps(
            BinaryOperator::Greater,
            Range { lo: -1.0, ..fract },
            zero,
            0.0
        ));
        // A texel is 0 or at least 1/255: `x >= 2^-126` fails only at 0.
        let min_normal = Range::exact(f32::MIN_POSITIVE);
        assert!(select_keeps(
            BinaryOperator::GreaterEqual,
            Range::TEXEL,
            min_normal,
            0.0
        ));
        // An arithmetic value in [0, 1] may be subnormal, which the select flushes.
        assert!(!select_keeps(
            BinaryOperator::GreaterEqual,
            fract,
            min_normal,
            0.0
        ));
    }

    #[test]
    fn comparisons_are_decided_only_where_every_value_agrees() {
        let unit = Range::TEXEL;
        assert_eq!(
            compare(BinaryOperator::Greater, Range::exact(2.0), unit),
            Some(true)
        );
        assert_eq!(
            compare(BinaryOperator::Greater, unit, Range::exact(0.0)),
            None
        );
        assert_eq!(
            compare(BinaryOperator::Less, unit, Range::exact(0.0)),
            Some(false)
        );
        // With NaN possible, an ordered comparison can still be always false...
        let nan_unit = Range { nan: true, ..unit };
        assert_eq!(
            compare(BinaryOperator::Greater, nan_unit, Range::exact(1.0)),
            Some(false)
        );
        // ...but never always true.
        assert_eq!(
            compare(BinaryOperator::Less, nan_unit, Range::exact(2.0)),
            None
        );
    }

    #[test]
    fn products_that_can_meet_zero_and_infinity_can_be_nan() {
        let finite = Range::kept_in(0.0, 100.0);
        let unbounded = Range {
            hi: f64::INFINITY,
            ..finite
        };
        assert!(!finite.mul(finite).nan);
        assert!(finite.mul(unbounded).nan);
        // Past the half-float range a product counts as reaching infinity.
        assert_eq!(finite.mul(Range::kept_in(0.0, 1000.0)).hi, f64::INFINITY);
    }

    #[test]
    fn rounding_widens_every_computed_bound() {
        let r = Range::kept_in(1.0, 2.0).add(Range::kept_in(1.0, 2.0));
        assert!(r.lo < 2.0 && r.hi > 4.0, "{r:?}");
        assert!(r.lo > 1.99 && r.hi < 4.01, "{r:?}");
    }
}
