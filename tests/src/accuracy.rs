//! Error bounds for comparing f32 results of the CPU and the GPU, derived operation by
//! operation from the accuracy each side guarantees.
//!
//! An [`Approx`] is the exact value of an expression (carried in f64) together with two
//! bounds: how far the GPU's f32 result may be from it under the WGSL spec's accuracy
//! table (which Vulkan's SPIR-V rules match for these operations), and how far the CPU's
//! may be under IEEE 754 and the host's libm. Each method is one operation of the
//! expression and adds that operation's own error to what its operands already carry
//! (propagated through the operation), so a composed function gets an input-dependent
//! bound: large where it is ill-conditioned (near a step, near the edges of a
//! smoothstep, near a pole), tight elsewhere. A CPU and a GPU result then agree when
//! they differ by at most `gpu + cpu`.
//!
//! Sources, for f32 (WGSL § "Floating Point Accuracy"):
//! - `+ - *`: correctly rounded (0.5 ULP). A multiply-add may be fused into one
//!   rounding, which the two separate roundings bound from above.
//! - `x / y`: 2.5 ULP for |y| in [2^-126, 2^126].
//! - `abs neg min max clamp floor ceil trunc round sign step select`: exact.
//! - `fract`, `%`, `mix`, `smoothstep`, `dot`, `length`, `distance`, `normalize`,
//!   `reflect`, `cross`, `tan`, `pow`, `sqrt`: inherited from their defining formulas
//!   (written out here as those formulas).
//! - `inverseSqrt`: 2 ULP. `sqrt`: inherited from `1 / inverseSqrt(x)`.
//! - `exp`, `exp2`: 3 + 2|x| ULP. `log`, `log2`: 3 ULP outside [0.5, 2], absolute
//!   2^-21 inside.
//! - `sin`, `cos`: absolute 2^-11 inside [-pi, pi]; no bound outside.
//! - `atan2`: 4096 ULP.
//! - Subnormals: an implementation may flush subnormal operands and results to zero
//!   (llvmpipe does). Results are covered here (a result that may be subnormal may be 0);
//!   operands that are inputs are covered by comparing against the flushed input too
//!   (see the tests).
//!
//! The CPU side: IEEE 754 operations and `sqrt` are correctly rounded (0.5 ULP); the
//! host libm's `sinf`, `cosf`, `tanf`, `expf`, `exp2f`, `logf`, `log2f` are taken to be
//! within 1 ULP and `atan2f` within 2 (glibc's and musl's are).
//!
//! Where an operation's bound does not exist (a division by a value that may be 0, a
//! logarithm of a value that may be 0), the result is *indeterminate*: later
//! operations that confine any value (`clamp`) give it a finite bound again, and the
//! comparison also accepts NaN from the GPU there.

/// 2^-126, the smallest normal f32.
pub const MIN_NORMAL: f64 = 1.1754943508222875e-38;

/// The spacing of f32 values at magnitude `x`: 2^(e - 23) for |x| in [2^e, 2^(e+1)),
/// 2^-149 among subnormals. Infinite for infinite or NaN `x`.
pub fn ulp(x: f64) -> f64 {
    let a = x.abs();
    if !a.is_finite() {
        return f64::INFINITY;
    }
    if a < MIN_NORMAL {
        return 2f64.powi(-149);
    }
    // The exponent from the f64 bits is exact, unlike log2 near powers of two.
    let exponent = ((a.to_bits() >> 52) & 0x7ff) as i32 - 1023;
    2f64.powi(exponent - 23)
}

/// The relative error of carrying the exact value in f64 (a few f64 roundings per
/// operation), added to every bound so the f64 reference never decides a comparison.
const F64_SLACK: f64 = 1.0 / (1u64 << 48) as f64;

/// An exact value with the error bounds of the GPU's and the CPU's f32 results.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Approx {
    /// The exact value of the expression (to f64 precision).
    pub v: f64,
    /// Bound on |GPU result - v|.
    pub gpu: f64,
    /// Bound on |CPU result - v|.
    pub cpu: f64,
    /// Somewhere along the way an operation had no bound; see the module docs.
    pub indeterminate: bool,
}

impl Approx {
    /// An input: exactly representable, no error yet.
    pub fn exact(x: f32) -> Approx {
        Approx {
            v: f64::from(x),
            gpu: 0.0,
            cpu: 0.0,
            indeterminate: false,
        }
    }

    /// A literal constant of the function: both sides round it to the same f32.
    pub fn constant(x: f64) -> Approx {
        Approx::exact(x as f32)
    }

    /// A value about which nothing is known.
    fn unknown() -> Approx {
        Approx {
            v: 0.0,
            gpu: f64::INFINITY,
            cpu: f64::INFINITY,
            indeterminate: true,
        }
    }

    /// The tolerance for |GPU - CPU|.
    pub fn bound(&self) -> f64 {
        self.gpu + self.cpu
    }

    /// The result `v` of one operation whose operands contribute `gpu_in` / `cpu_in`
    /// (already propagated), which itself adds `gpu_own` on the GPU and `cpu_ulps` ULP
    /// of the result on the CPU.
    fn op(v: f64, gpu_in: f64, cpu_in: f64, gpu_own: Own, cpu_ulps: f64, ind: bool) -> Approx {
        let slack = v.abs() * F64_SLACK;
        let gpu_own = match gpu_own {
            Own::Ulps(n) => n * ulp(v.abs() + gpu_in),
            Own::Abs(a) => a,
        };
        // A result that may be subnormal may be flushed to 0 on the GPU.
        let flush = if v.abs() - gpu_in < MIN_NORMAL {
            MIN_NORMAL
        } else {
            0.0
        };
        let result = Approx {
            v,
            gpu: gpu_in + gpu_own + flush + slack,
            cpu: cpu_in + cpu_ulps * ulp(v.abs() + cpu_in) + slack,
            indeterminate: ind,
        };
        if result.v.is_finite() {
            result
        } else {
            Approx::unknown()
        }
    }

    /// Propagates the operand error of a monotone function `f` at this value:
    /// the farther of `f(v - e)` and `f(v + e)` from `f(v)`, for each side's `e`.
    fn through(&self, f: impl Fn(f64) -> f64) -> (f64, f64, f64) {
        let v = f(self.v);
        let spread = |e: f64| {
            if e == 0.0 {
                0.0
            } else {
                (f(self.v - e) - v).abs().max((f(self.v + e) - v).abs())
            }
        };
        (v, spread(self.gpu), spread(self.cpu))
    }

    fn either(&self, other: &Approx) -> bool {
        self.indeterminate || other.indeterminate
    }

    /// `a + b`.
    #[allow(clippy::should_implement_trait)]
    pub fn add(self, b: Approx) -> Approx {
        // x + 0 is x exactly, on both sides.
        if b == Approx::exact(0.0) {
            return self;
        }
        if self == Approx::exact(0.0) {
            return b;
        }
        let ind = self.either(&b);
        Approx::op(
            self.v + b.v,
            self.gpu + b.gpu,
            self.cpu + b.cpu,
            Own::Ulps(0.5),
            0.5,
            ind,
        )
    }

    /// `a - b`.
    #[allow(clippy::should_implement_trait)]
    pub fn sub(self, b: Approx) -> Approx {
        self.add(b.neg())
    }

    /// `-a` (exact).
    #[allow(clippy::should_implement_trait)]
    pub fn neg(self) -> Approx {
        Approx { v: -self.v, ..self }
    }

    /// `|a|` (exact, 1-Lipschitz).
    pub fn abs(self) -> Approx {
        Approx {
            v: self.v.abs(),
            ..self
        }
    }

    /// `a * b`: each operand's error scaled by the other's magnitude, plus the product
    /// of the errors.
    #[allow(clippy::should_implement_trait)]
    pub fn mul(self, b: Approx) -> Approx {
        // A zero factor contributes nothing, even against an unbounded error.
        let times = |x: f64, y: f64| if x == 0.0 || y == 0.0 { 0.0 } else { x * y };
        let prop =
            |ea: f64, eb: f64| times(self.v.abs(), eb) + times(b.v.abs(), ea) + times(ea, eb);
        let ind = self.either(&b);
        Approx::op(
            self.v * b.v,
            prop(self.gpu, b.gpu),
            prop(self.cpu, b.cpu),
            Own::Ulps(0.5),
            0.5,
            ind,
        )
    }

    /// `a / b`: 2.5 ULP on the GPU for |b| in [2^-126, 2^126]; indeterminate where `b`
    /// may be 0 — except an exact 0 that both sides compute exactly, where both
    /// follow IEEE 754 (±inf for a numerator that cannot be 0), as the CPU does and
    /// llvmpipe does; WGSL leaves that case indeterminate, so the comparisons list it
    /// as a known difference for GPUs that do otherwise.
    #[allow(clippy::should_implement_trait)]
    pub fn div(self, b: Approx) -> Approx {
        let ind = self.either(&b);
        if b.v == 0.0 && b.gpu == 0.0 && b.cpu == 0.0 {
            let e = self.gpu.max(self.cpu);
            if self.v.abs() > e {
                return Approx {
                    v: self.v.signum() * f64::INFINITY,
                    gpu: 0.0,
                    cpu: 0.0,
                    indeterminate: ind,
                };
            }
            return Approx::unknown();
        }
        let (e_max, b_mag) = (b.gpu.max(b.cpu), b.v.abs());
        if b_mag <= e_max || b_mag < MIN_NORMAL || b_mag > 2f64.powi(126) {
            return Approx::unknown();
        }
        let v = self.v / b.v;
        let prop = |ea: f64, eb: f64| (ea + v.abs() * eb) / (b_mag - eb);
        Approx::op(
            v,
            prop(self.gpu, b.gpu),
            prop(self.cpu, b.cpu),
            Own::Ulps(2.5),
            0.5,
            ind,
        )
    }

    /// `min(a, b)` (exact, 1-Lipschitz in each operand).
    pub fn min(self, b: Approx) -> Approx {
        Approx {
            v: self.v.min(b.v),
            gpu: self.gpu.max(b.gpu),
            cpu: self.cpu.max(b.cpu),
            indeterminate: self.either(&b),
        }
    }

    /// `max(a, b)` (exact, 1-Lipschitz in each operand).
    pub fn max(self, b: Approx) -> Approx {
        Approx {
            v: self.v.max(b.v),
            gpu: self.gpu.max(b.gpu),
            cpu: self.cpu.max(b.cpu),
            indeterminate: self.either(&b),
        }
    }

    /// `clamp(a, lo, hi)` for exact `lo <= hi`: exact, and whatever `a` is, the result
    /// lies in [lo, hi], so even an indeterminate operand gets a finite bound.
    pub fn clamp(self, lo: f64, hi: f64) -> Approx {
        if !self.gpu.is_finite() || !self.cpu.is_finite() {
            let mid = 0.5 * (lo + hi);
            let half = 0.5 * (hi - lo);
            return Approx {
                v: mid,
                gpu: half,
                cpu: half,
                indeterminate: true,
            };
        }
        let clamp = |x: f64| x.clamp(lo, hi);
        let (v, gpu, cpu) = self.through(clamp);
        Approx {
            v,
            gpu: gpu.min(hi - lo),
            cpu: cpu.min(hi - lo),
            indeterminate: self.indeterminate,
        }
    }

    /// A step function `f` (floor, ceil, trunc, round, sign, step): exact, but where
    /// the operand's error reaches across a step, either side of it.
    pub fn stepwise(self, f: impl Fn(f64) -> f64) -> Approx {
        if !self.gpu.is_finite() || !self.cpu.is_finite() {
            return Approx::unknown();
        }
        let (v, gpu, cpu) = self.through(&f);
        Approx {
            v,
            gpu,
            cpu,
            indeterminate: self.indeterminate,
        }
    }

    /// `inverseSqrt(a)`: 2 ULP on the GPU; `1 / sqrt(a)` on the CPU, 0.5 ULP for the
    /// root (relative 2^-24, at most 1 ULP after `1 / x`) plus 0.5 for the division.
    pub fn inverse_sqrt(self) -> Approx {
        if self.v - self.gpu.max(self.cpu) <= 0.0 {
            return Approx::unknown();
        }
        let (v, gpu, cpu) = self.through(|x| 1.0 / x.max(0.0).sqrt());
        Approx::op(v, gpu, cpu, Own::Ulps(2.0), 1.5, self.indeterminate)
    }

    /// `sqrt(a)`: on the GPU inherited from `1 / inverseSqrt(a)`; correctly rounded on
    /// the CPU. `sqrt(0)` is 0 on both sides.
    pub fn sqrt(self) -> Approx {
        let (v, _, cpu) = self.through(|x| x.max(0.0).sqrt());
        let gpu = if self.v == 0.0 && self.gpu == 0.0 {
            // 1 / inverseSqrt(0) = 1 / inf = 0 exactly.
            0.0
        } else {
            let composed = Approx::constant(1.0).div(self.inverse_sqrt());
            if composed.gpu.is_finite() {
                composed.gpu
            } else {
                // Near 0 the composition has no bound; the root is still within the
                // root of the operand's upper end.
                (self.v + self.gpu).max(0.0).sqrt()
            }
        };
        Approx {
            v,
            gpu,
            cpu: cpu + 0.5 * ulp(v + cpu) + v * F64_SLACK,
            indeterminate: self.indeterminate,
        }
    }

    /// `exp2(a)`: (3 + 2|a|) ULP on the GPU, 1 ULP on the CPU.
    pub fn exp2(self) -> Approx {
        let (v, gpu, cpu) = self.through(f64::exp2);
        let own = 3.0 + 2.0 * self.v.abs();
        Approx::op(v, gpu, cpu, Own::Ulps(own), 1.0, self.indeterminate)
    }

    /// `exp(a)`: (3 + 2|a|) ULP on the GPU, 1 ULP on the CPU.
    pub fn exp(self) -> Approx {
        let (v, gpu, cpu) = self.through(f64::exp);
        let own = 3.0 + 2.0 * self.v.abs();
        Approx::op(v, gpu, cpu, Own::Ulps(own), 1.0, self.indeterminate)
    }

    fn logarithm(self, f: fn(f64) -> f64) -> Approx {
        if self.v - self.gpu.max(self.cpu) <= 0.0 {
            return Approx::unknown();
        }
        let (v, gpu, cpu) = self.through(f);
        let own = if (0.5..=2.0).contains(&self.v) {
            Own::Abs(2f64.powi(-21))
        } else {
            Own::Ulps(3.0)
        };
        Approx::op(v, gpu, cpu, own, 1.0, self.indeterminate)
    }

    /// `log2(a)`: 3 ULP on the GPU, absolute 2^-21 for `a` in [0.5, 2]; 1 ULP on the CPU.
    pub fn log2(self) -> Approx {
        self.logarithm(f64::log2)
    }

    /// `log(a)`: as `log2`.
    pub fn ln(self) -> Approx {
        self.logarithm(f64::ln)
    }

    fn trig(self, f: fn(f64) -> f64) -> Approx {
        let reach = self.v.abs() + self.gpu;
        if reach > std::f64::consts::PI || !self.gpu.is_finite() {
            return Approx::unknown();
        }
        // sin and cos are 1-Lipschitz.
        let v = f(self.v);
        Approx::op(
            v,
            self.gpu,
            self.cpu,
            Own::Abs(2f64.powi(-11)),
            1.0,
            self.indeterminate,
        )
    }

    /// `sin(a)`: absolute 2^-11 on the GPU inside [-pi, pi]; 1 ULP on the CPU.
    pub fn sin(self) -> Approx {
        self.trig(f64::sin)
    }

    /// `cos(a)`: as `sin`.
    pub fn cos(self) -> Approx {
        self.trig(f64::cos)
    }

    /// `tan(a)`: on the GPU inherited from `sin(a) / cos(a)`; `tanf`, 1 ULP, on the CPU.
    pub fn tan(self) -> Approx {
        let gpu = self.sin().div(self.cos()).gpu;
        let (v, _, cpu) = self.through(f64::tan);
        let mut r = Approx::op(v, 0.0, cpu, Own::Abs(0.0), 1.0, self.indeterminate);
        r.gpu = gpu;
        if !gpu.is_finite() {
            r.indeterminate = true;
        }
        r
    }

    /// `pow(a, b)` for `a > 0`: inherited from `exp2(b * log2(a))` on the GPU. The CPU
    /// side is bounded by the same composition with its libm's 1 ULP steps, which also
    /// bounds a direct `powf` (1 ULP).
    pub fn pow(self, b: Approx) -> Approx {
        let composed = b.mul(self.log2()).exp2();
        Approx {
            v: self.v.powf(b.v),
            ..composed
        }
    }

    /// `atan2(a, b)` (y = a, x = b): 4096 ULP on the GPU, 2 ULP on the CPU; operand
    /// errors propagate through the gradient `(x dy - y dx) / (x^2 + y^2)`.
    pub fn atan2(self, x: Approx) -> Approx {
        let r2 = self.v * self.v + x.v * x.v;
        if r2 == 0.0 {
            return Approx::unknown();
        }
        let prop = |ey: f64, ex: f64| (x.v.abs() * ey + self.v.abs() * ex) / r2;
        Approx::op(
            self.v.atan2(x.v),
            prop(self.gpu, x.gpu),
            prop(self.cpu, x.cpu),
            Own::Ulps(4096.0),
            2.0,
            self.either(&x),
        )
    }
}

/// An operation's own error on the GPU.
#[derive(Clone, Copy, Debug)]
enum Own {
    Ulps(f64),
    Abs(f64),
}

/// WGSL's `smoothstep(lo, hi, x)`, as its accuracy is inherited:
/// `t = clamp((x - lo) / (hi - lo), 0, 1)`, `t * t * (3 - 2t)`.
///
/// The polynomial `h(t)` is monotone on [0, 1], so `t`'s error propagates as the
/// spread of `h` over `t`'s interval, and the polynomial's own roundings are those of
/// its three operations at the exact `t`.
///
/// Edges that are one and the same value (as in `halftone` where the width is exactly
/// 0) make `hi - lo` exactly 0 on both sides, so the division follows IEEE 754 there
/// (see [`Approx::div`]).
pub fn smoothstep(lo: Approx, hi: Approx, x: Approx) -> Approx {
    let width = if lo == hi {
        Approx::exact(0.0)
    } else {
        hi.sub(lo)
    };
    let t = x.sub(lo).div(width).clamp(0.0, 1.0);
    let h = |t: f64| {
        let t = t.clamp(0.0, 1.0);
        t * t * (3.0 - 2.0 * t)
    };
    let at = Approx {
        gpu: 0.0,
        cpu: 0.0,
        ..t
    };
    let own = at
        .mul(at)
        .mul(Approx::constant(3.0).sub(Approx::constant(2.0).mul(at)));
    let (v, gpu, cpu) = t.through(h);
    Approx {
        v,
        gpu: gpu + own.gpu,
        cpu: cpu + own.cpu,
        indeterminate: t.indeterminate,
    }
}

/// `dot(a, b)`: inherited from the sum of the products, in any order. Each product is
/// rounded once; each of the n - 1 additions is bounded by 0.5 ULP of the sum of the
/// products' magnitudes, whatever the order.
pub fn dot(a: &[Approx], b: &[Approx]) -> Approx {
    let products: Vec<Approx> = a.iter().zip(b).map(|(x, y)| x.mul(*y)).collect();
    let v: f64 = products.iter().map(|p| p.v).sum();
    let magnitude: f64 = products.iter().map(|p| p.v.abs() + p.gpu.max(p.cpu)).sum();
    let additions = (products.len() - 1) as f64 * 0.5 * ulp(magnitude);
    let gpu: f64 = products.iter().map(|p| p.gpu).sum::<f64>() + additions;
    let cpu: f64 = products.iter().map(|p| p.cpu).sum::<f64>() + additions;
    let flush = if magnitude < MIN_NORMAL {
        MIN_NORMAL
    } else {
        0.0
    };
    Approx {
        v,
        gpu: gpu + flush + v.abs() * F64_SLACK,
        cpu: cpu + v.abs() * F64_SLACK,
        indeterminate: products.iter().any(|p| p.indeterminate),
    }
}

/// `length(v)`: inherited from `sqrt(dot(v, v))`.
pub fn length(v: &[Approx]) -> Approx {
    dot(v, v).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ulp_is_the_f32_spacing() {
        assert_eq!(ulp(1.0), f64::from(f32::EPSILON));
        assert_eq!(ulp(1.5), f64::from(f32::EPSILON));
        assert_eq!(ulp(2.0), 2.0 * f64::from(f32::EPSILON));
        assert_eq!(ulp(0.0), 2f64.powi(-149));
        let below_one = f64::from(f32::from_bits(1f32.to_bits() - 1));
        assert_eq!(ulp(below_one), f64::from(f32::EPSILON) / 2.0);
    }

    #[test]
    fn a_sum_of_exact_inputs_allows_half_an_ulp_each_side() {
        let s = Approx::exact(1.0).add(Approx::exact(2.0f32.powi(-30)));
        assert!((s.gpu - 0.5 * ulp(1.0)).abs() < 1e-12 && s.gpu >= 0.5 * ulp(1.0));
        assert!(s.cpu >= 0.5 * ulp(1.0) && s.cpu < 0.51 * ulp(1.0));
    }

    #[test]
    fn exp2_allows_more_for_larger_arguments() {
        let small = Approx::exact(0.5).exp2();
        let large = Approx::exact(100.0).exp2();
        assert!(small.gpu / ulp(small.v) < 4.5);
        assert!(large.gpu / ulp(large.v) > 200.0);
    }

    #[test]
    fn a_step_is_exact_unless_the_error_reaches_across_it() {
        // 2 - 1e-9 rounds to 2 in f32: the interval reaches across the step at 2.
        let near = Approx::exact(2.0)
            .sub(Approx::exact(1e-9))
            .stepwise(f64::floor);
        assert_eq!(near.v, 1.0);
        assert_eq!(near.gpu, 1.0);
        let far = Approx::exact(1.5).stepwise(f64::floor);
        assert_eq!((far.v, far.gpu), (1.0, 0.0));
    }

    #[test]
    fn smoothstep_with_equal_exact_edges_is_an_ieee_step() {
        let e = Approx::exact(0.25);
        assert_eq!(smoothstep(e, e, Approx::exact(0.3)).v, 1.0);
        assert_eq!(smoothstep(e, e, Approx::exact(0.2)).v, 0.0);
        let at_edge = smoothstep(e, e, e);
        assert!(at_edge.indeterminate && at_edge.bound() <= 2.0);
    }

    #[test]
    fn division_by_what_may_be_zero_is_indeterminate() {
        let maybe_zero = Approx::exact(1.0)
            .sub(Approx::exact(1.0))
            .add(Approx::exact(0.0));
        let q = Approx::exact(1.0).div(Approx {
            gpu: 1e-9,
            ..maybe_zero
        });
        assert!(q.indeterminate && !q.gpu.is_finite());
    }
}
