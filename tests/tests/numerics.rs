//! The hard-case catalogue of `docs/numerics.md`, one test per class: the inputs where
//! shader arithmetic stops being ordinary (large remainders, equal and reversed
//! `smoothstep` edges, roots and powers at 0, NaN and ±Inf, half precision, large
//! angles, the ends of the ramp, quads across a cell boundary).
//!
//! Each test runs the default (stable) functions of `toon_core::shading` in every form:
//! the function itself and its quad twin on the CPU, and on the GPU through
//! `toon_wgpu::eval` both in a compute pass ([`Evaluator::run`], or the fragment pass
//! for functions with derivatives) and as 2x2 quads in a fragment pass
//! ([`Evaluator::run_quads`]). Both GPU stages matter: llvmpipe flushes subnormals in
//! fragment shaders and not in compute shaders. The defaults must be finite, in their
//! documented range and agree across the forms within a tolerance that says where it
//! comes from; the chapter's literal forms in `shading::paper` are shown to break (NaN or
//! out of range on some target, or targets that disagree).
//!
//! The CPU side of every test runs without a GPU. The GPU side uses
//! `toon_wgpu::test_gpu()`: with `TOON_REQUIRE_GPU=1` a missing adapter fails the test
//! instead of skipping it. What a particular driver returns where the specs leave the
//! result undefined is asserted only on llvmpipe (the driver the catalogue describes)
//! and printed on any other, since another driver may rightly differ.

#![allow(
    clippy::neg_cmp_op_on_partial_ord,
    reason = "`!(x <= t)` is true for NaN, which is what these checks are about"
)]

use std::fmt::Debug;

use proptest::prelude::*;
use proptest::strategy::ValueTree;
use toon_core::dsl::*;
use toon_core::shading::{self, paper};
use toon_tests::accuracy::{ulp, Approx};
use toon_tests::quads::{runner, Components, Unzip};
use toon_wgpu::eval::{Evaluator, GpuArgs};

const NAN: f32 = f32::NAN;
const INF: f32 = f32::INFINITY;
/// A subnormal, 2^-127.
const SUB: f32 = 5.877_472e-39;
/// The smallest normal, 2^-126.
const MIN_NORMAL: f32 = f32::MIN_POSITIVE;

/// |CPU - GPU| allowed for a default `halftone` value (and `screen_halftone` given the
/// same rotated position). Its distance to the cell centre is at most 0.71 cell, where
/// `length` is within 4 ULP on the GPU (a square root inherited from `inverseSqrt`'s
/// 2 ULP and a division, after a fused or separate multiply-add), 2.4e-7 cell per lane;
/// the width comes from differences of two such distances, within 7.2e-7. The width
/// is at least `MIN_WIDTH` (2^-10). The default's coverage `(radius - dist) / width +
/// 0.5` moves by 1 / width per cell of distance and, where it is not clamped
/// (|radius - dist| <= width / 2), by at most 0.5 / width per cell of width:
/// 1024 * (2.4e-7 + 0.5 * 7.2e-7) = 6.1e-4, plus the division's 2.5 ULP. (The
/// chapter's `smoothstep`, slope at most 1.5 / (2 width): 768 * (2.4e-7 + 7.2e-7) =
/// 7.4e-4.)
const HALFTONE_TOL: f32 = 1e-3;

/// |CPU - GPU| allowed for values in [0, 1] computed with a handful of roundings each
/// (`smoothstep_stable`, `camera_fade`, `softlight_channel`): the division is within 2.5
/// ULP on the GPU, `sqrt` 4.5 ULP (inherited from `1 / inverseSqrt`), the other
/// operations 0.5 ULP each, and the polynomials' slopes are at most 1.5: under 8 ULP of
/// 1, 1e-6.
const UNIT_TOL: f32 = 1e-6;

/// |CPU - GPU| allowed for texel values: Vulkan converts UNORM8 to float within 1 ULP,
/// the CPU divides by 255 once (0.5 ULP), both under 2^-24 at 1; a looser 2^-20 keeps
/// the bound off the rounding of the 8-bit values themselves.
const TEXEL_TOL: f32 = 9.5e-7;

// ---- shader functions the tests probe ---------------------------------------------

/// Intrinsics and the first steps of the halftone, as shader functions of their own so
/// that each runs on the GPU as written. The steps are checked against the functions
/// they are taken from (`the_halftone_steps_match_the_functions`).
mod wrap {
    use toon_core::dsl::*;
    use toon_core::shading::{MAX_CELLS, MAX_DOT_SIZE, MIN_WIDTH};

    #[shader]
    pub fn smoothstep_f32(lo: f32, hi: f32, x: f32) -> f32 {
        smoothstep(lo, hi, x)
    }
    #[shader]
    pub fn sqrt_f32(x: f32) -> f32 {
        sqrt(x)
    }
    #[shader]
    pub fn pow_f32(x: f32, y: f32) -> f32 {
        pow(x, y)
    }
    #[shader]
    pub fn times_f32(x: f32, y: f32) -> f32 {
        x * y
    }
    #[shader]
    pub fn clamp_f32(x: f32, lo: f32, hi: f32) -> f32 {
        clamp(x, lo, hi)
    }
    #[shader]
    pub fn min_f32(a: f32, b: f32) -> f32 {
        min(a, b)
    }
    #[shader]
    pub fn step_f32(edge: f32, x: f32) -> f32 {
        step(edge, x)
    }
    /// 1 where `x != x`: true for NaN on the CPU, false in SPIR-V (`FOrdNotEqual`).
    #[allow(clippy::eq_op, reason = "comparing a value with itself is the probe")]
    #[shader]
    pub fn is_nan_by_ne(x: f32) -> f32 {
        select(0.0, 1.0, x != x)
    }
    #[shader]
    pub fn sin_f32(x: f32) -> f32 {
        sin(x)
    }
    #[shader]
    pub fn normalize_vec3(v: Vec3) -> Vec3 {
        normalize(v)
    }
    #[shader]
    pub fn length_vec3(v: Vec3) -> f32 {
        length(v)
    }

    /// `paper::halftone`'s cell remainder `fmod(|u|, 1 / rate)`, and the cell size.
    #[shader]
    pub fn chapter_remainder(rate: f32, u: f32) -> Vec2 {
        let size = 1.0 / rate;
        vec2(fmod(abs(u), size), size)
    }

    /// `halftone`'s cell phase `fract(|u| * rate)`, in cells.
    #[shader]
    pub fn stable_phase(rate: f32, u: f32) -> f32 {
        fract(clamp_stable(abs(u) * rate, 0.0, MAX_CELLS))
    }

    /// `paper::halftone` up to its `smoothstep`: distance, width and radius (`uv` units).
    #[shader]
    pub fn chapter_parts(repeat_rate: f32, dot_size: f32, uv: Vec2) -> Vec3 {
        let size = 1.0 / repeat_rate;
        let cell = vec2(size, size);
        let center = cell * 0.5;
        let local = fmod(abs(uv), cell);
        let dist = length(local - center);
        let radius = center.x * dot_size;
        let width = length(ddx(dist) - ddy(dist));
        vec3(dist, width, radius)
    }

    /// `halftone` up to its coverage: distance, width and radius (in cells).
    #[shader]
    pub fn stable_parts(repeat_rate: f32, dot_size: f32, uv: Vec2) -> Vec3 {
        let cells = vec2(
            clamp_stable(abs(uv.x) * repeat_rate, 0.0, MAX_CELLS),
            clamp_stable(abs(uv.y) * repeat_rate, 0.0, MAX_CELLS),
        );
        let dist = length(fract(cells) - 0.5);
        let radius = 0.5 * clamp_stable(dot_size, 0.0, MAX_DOT_SIZE);
        let width = max(length(vec2(ddx(dist), ddy(dist))), MIN_WIDTH);
        vec3(dist, width, radius)
    }
}

// ---- running every form -------------------------------------------------------------

/// The GPU evaluator, or `None` to skip the GPU side (which `TOON_REQUIRE_GPU=1` turns
/// into a failure inside `test_gpu`).
fn evaluator() -> Option<Evaluator> {
    toon_wgpu::test_gpu().map(Evaluator::new)
}

fn on_llvmpipe(eval: &Evaluator) -> bool {
    eval.gpu().adapter_info().name.contains("llvmpipe")
}

/// `inputs` four to a quad (the last quad filled up with the last input).
fn fours<A: Copy>(inputs: &[A]) -> Vec<[A; 4]> {
    inputs
        .chunks(4)
        .map(|c| std::array::from_fn(|i| c[i.min(c.len() - 1)]))
        .collect()
}

/// `args` with every subnormal f32 replaced by a zero of the same sign.
fn flush<A: GpuArgs>(args: &A) -> A {
    let mut words = Vec::new();
    args.write(&mut words);
    for word in &mut words {
        // Every value here is f32 or made of f32s; an integer word with these bits
        // would be read as a subnormal too, and none of the functions takes one.
        if f32::from_bits(*word).is_subnormal() {
            *word &= 0x8000_0000;
        }
    }
    A::read(&words)
}

fn same_bits<A: GpuArgs>(a: &A, b: &A) -> bool {
    let (mut x, mut y) = (Vec::new(), Vec::new());
    a.write(&mut x);
    b.write(&mut y);
    x == y
}

/// One function's results in every form.
struct Forms<A, R> {
    name: &'static str,
    inputs: Vec<A>,
    quads: Vec<[A; 4]>,
    /// The function itself on each input.
    scalar: Vec<R>,
    /// The quad twin on each quad.
    quad: Vec<[R; 4]>,
    /// The GPU's `run` on each input (compute, or a flat quad for derivatives).
    gpu: Option<Vec<R>>,
    /// The GPU's `run_quads` on each quad (fragment).
    gpu_quad: Option<Vec<[R; 4]>>,
    llvmpipe: bool,
    /// The CPU forms again, for inputs with their subnormals flushed.
    scalar_fn: Box<dyn Fn(&A) -> R>,
    quad_fn: QuadFn<A, R>,
}

/// A quad twin over a quad of argument tuples.
type QuadFn<A, R> = Box<dyn Fn(&[A; 4]) -> [R; 4]>;

/// Runs a `#[shader]` function of value parameters in every form: on `$inputs` (and
/// four of them to a quad), or on `$inputs` and separate `$quads` for functions with
/// derivatives.
macro_rules! forms {
    ($f:path, ($($arg:ident: $t:ty),*) -> $r:ty, $inputs:expr) => {{
        let inputs: Vec<($($t,)*)> = $inputs;
        let quads = fours(&inputs);
        forms!($f, ($($arg: $t),*) -> $r, inputs, quads)
    }};
    ($f:path, ($($arg:ident: $t:ty),*) -> $r:ty, $inputs:expr, $quads:expr) => {{
        use $f as function;
        let inputs: Vec<($($t,)*)> = $inputs;
        let quads: Vec<[($($t,)*); 4]> = $quads;
        let scalar_fn = |&($($arg,)*): &($($t,)*)| -> $r { function($($arg),*) };
        let quad_fn = |q: &[($($t,)*); 4]| -> [$r; 4] {
            let ($($arg,)*) = Unzip::unzip(q);
            function::quad($(Lanes::<$t>::from($arg)),*).into()
        };
        let scalar: Vec<$r> = inputs.iter().map(scalar_fn).collect();
        let quad: Vec<[$r; 4]> = quads.iter().map(quad_fn).collect();
        let eval = evaluator();
        let name = stringify!($f);
        let gpu = eval.as_ref().map(|e| {
            e.run::<_, $r>(function::ir, &inputs).unwrap_or_else(|err| panic!("{name}: {err}"))
        });
        let gpu_quad = eval.as_ref().map(|e| {
            e.run_quads::<_, $r>(function::ir, &quads)
                .unwrap_or_else(|err| panic!("{name}: {err}"))
        });
        Forms {
            name,
            inputs,
            quads,
            scalar,
            quad,
            gpu,
            gpu_quad,
            llvmpipe: eval.as_ref().is_some_and(on_llvmpipe),
            scalar_fn: Box::new(scalar_fn),
            quad_fn: Box::new(quad_fn),
        }
    }};
}

impl<A: GpuArgs + Debug, R: Components> Forms<A, R> {
    /// The results of each form as text, for printing: the CPU's, the GPU compute
    /// shader's and the GPU fragment stage's (the inputs ran four to a quad, so the first
    /// `inputs.len()` lanes are one per input).
    #[allow(clippy::type_complexity)]
    fn shown(
        &self,
        show: impl Fn(&R) -> String,
    ) -> (Vec<String>, Option<Vec<String>>, Option<Vec<String>>) {
        (
            self.scalar.iter().map(&show).collect(),
            self.gpu.as_ref().map(|g| g.iter().map(&show).collect()),
            self.gpu_quad.as_ref().map(|g| {
                g.iter()
                    .flatten()
                    .take(self.inputs.len())
                    .map(&show)
                    .collect()
            }),
        )
    }

    /// Every result with its form and input.
    fn each(&self) -> Vec<(&'static str, A, R)> {
        let mut all: Vec<(&'static str, A, R)> = Vec::new();
        let flat = |quads: &[[A; 4]], results: &[[R; 4]], form, all: &mut Vec<_>| {
            for (q, r) in quads.iter().zip(results) {
                for lane in 0..4 {
                    all.push((form, q[lane], r[lane]));
                }
            }
        };
        all.extend(
            self.inputs
                .iter()
                .zip(&self.scalar)
                .map(|(a, r)| ("cpu", *a, *r)),
        );
        flat(&self.quads, &self.quad, "cpu quad", &mut all);
        if let Some(gpu) = &self.gpu {
            all.extend(self.inputs.iter().zip(gpu).map(|(a, r)| ("gpu", *a, *r)));
        }
        if let Some(gpu_quad) = &self.gpu_quad {
            flat(&self.quads, gpu_quad, "gpu quad", &mut all);
        }
        all
    }

    /// The results outside [lo, hi] or not finite, described.
    fn outside(&self, lo: f32, hi: f32) -> Vec<String> {
        self.each()
            .into_iter()
            .filter(|(_, _, r)| {
                r.components()
                    .iter()
                    .any(|c| !(c.is_finite() && lo <= *c && *c <= hi))
            })
            .map(|(form, a, r)| format!("{form} {a:?} -> {r:?}"))
            .collect()
    }

    /// Every result of every form finite and in [lo, hi].
    fn assert_within(&self, lo: f32, hi: f32) -> &Self {
        let bad = self.outside(lo, hi);
        assert!(
            bad.is_empty(),
            "{}: {} result(s) not finite or outside [{lo}, {hi}]:\n  {}",
            self.name,
            bad.len(),
            bad.iter()
                .take(12)
                .cloned()
                .collect::<Vec<_>>()
                .join("\n  ")
        );
        self
    }

    /// Pairs of results of one input that should agree: the function and the GPU's
    /// `run`; the quad twin and the GPU's quads, lane by lane; and, for functions without
    /// derivatives (`plain`), the function and its quad twin. A GPU pair also carries the
    /// CPU's result for the input with its subnormals flushed to zero, which the specs
    /// allow a GPU to do (llvmpipe does in fragment shaders), where that input differs.
    fn pairs(&self, plain: bool) -> Vec<(String, A, R, R, Option<R>)> {
        let mut pairs = Vec::new();
        if let Some(gpu) = &self.gpu {
            for ((a, c), g) in self.inputs.iter().zip(&self.scalar).zip(gpu) {
                let flushed = flush(a);
                let alt = (!same_bits(&flushed, a)).then(|| (self.scalar_fn)(&flushed));
                pairs.push(("cpu vs gpu".to_owned(), *a, *c, *g, alt));
            }
        }
        if let Some(gpu_quad) = &self.gpu_quad {
            for ((q, c), g) in self.quads.iter().zip(&self.quad).zip(gpu_quad) {
                let flushed = q.map(|a| flush(&a));
                let alt = (0..4)
                    .any(|l| !same_bits(&flushed[l], &q[l]))
                    .then(|| (self.quad_fn)(&flushed));
                for lane in 0..4 {
                    pairs.push((
                        format!("cpu quad vs gpu quad, lane {lane}"),
                        q[lane],
                        c[lane],
                        g[lane],
                        alt.map(|r| r[lane]),
                    ));
                }
            }
        }
        if plain {
            for (i, (q, c)) in self.quads.iter().zip(&self.quad).enumerate() {
                for lane in 0..4 {
                    if let Some(s) = self.scalar.get(4 * i + lane) {
                        pairs.push((
                            format!("cpu vs cpu quad, lane {lane}"),
                            q[lane],
                            *s,
                            c[lane],
                            None,
                        ));
                    }
                }
            }
        }
        pairs
    }

    /// The pairs that differ by more than `tol(input)` in some component (NaN differs
    /// from everything), for the input as given and as flushed, described.
    fn disagreements(&self, plain: bool, tol: impl Fn(&A) -> f32) -> Vec<String> {
        let close = |x: &R, y: &R, t: f32| {
            x.components()
                .iter()
                .zip(y.components())
                .all(|(x, y)| (x - y).abs() <= t)
        };
        self.pairs(plain)
            .into_iter()
            .filter(|(_, a, x, y, alt)| {
                let t = tol(a);
                !close(x, y, t) && !alt.as_ref().is_some_and(|f| close(f, y, t))
            })
            .map(|(what, a, x, y, _)| format!("{what}: {a:?} -> {x:?} vs {y:?}"))
            .collect()
    }

    /// Every pair of [`Forms::pairs`] within `tol(input)`.
    fn assert_agree(&self, plain: bool, tol: impl Fn(&A) -> f32) -> &Self {
        let bad = self.disagreements(plain, tol);
        assert!(
            bad.is_empty(),
            "{}: {} pair(s) of forms disagree:\n  {}",
            self.name,
            bad.len(),
            bad.iter()
                .take(12)
                .cloned()
                .collect::<Vec<_>>()
                .join("\n  ")
        );
        self
    }

    /// Every form gives `expected(input)` exactly where that is `Some` (a GPU form may
    /// give what is expected of the input with its subnormals flushed instead).
    fn assert_exact(&self, expected: impl Fn(&A) -> Option<R>) -> &Self
    where
        R: PartialEq,
    {
        let bad: Vec<String> = self
            .each()
            .into_iter()
            .filter_map(|(form, a, r)| {
                let e = expected(&a)?;
                let flushed = form.starts_with("gpu") && expected(&flush(&a)) == Some(r);
                (r != e && !flushed).then(|| format!("{form} {a:?} -> {r:?}, documented {e:?}"))
            })
            .collect();
        assert!(
            bad.is_empty(),
            "{}: {} result(s) differ from what the documentation says:\n  {}",
            self.name,
            bad.len(),
            bad.iter()
                .take(12)
                .cloned()
                .collect::<Vec<_>>()
                .join("\n  ")
        );
        self
    }

    /// The GPU's result for each input, if there is a GPU.
    fn gpu_of(&self, i: usize) -> Option<R> {
        self.gpu.as_ref().map(|g| g[i])
    }
}

/// `values` in every order, as pairs.
fn pairs_of(values: &[f32]) -> Vec<(f32, f32)> {
    values
        .iter()
        .flat_map(|&a| values.iter().map(move |&b| (a, b)))
        .collect()
}

fn draw<T: Debug>(name: &str, n: usize, strategy: impl Strategy<Value = T>) -> Vec<T> {
    let mut runner = runner(name);
    (0..n)
        .map(|_| strategy.new_tree(&mut runner).expect("draw").current())
        .collect()
}

// ---- remainder at large |uv| -------------------------------------------------------

/// `|u| * rate` in f64 (exact for f32 operands), its phase in [0, 1).
fn exact_phase(rate: f32, u: f32) -> f64 {
    let p = f64::from(u.abs()) * f64::from(rate);
    p - p.floor()
}

/// Distance between two phases on the circle of one cell.
fn phase_gap(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(1.0);
    d.min(1.0 - d)
}

#[test]
fn remainder_at_large_uv_keeps_the_cell_phase_in_range() {
    // Positions whose quotient |u| * rate is near 2^e, for e from 4 to 26, at phases
    // that include 0 (an exact multiple of the cell, where the truncated quotient is
    // most often off by one) and both ends of a cell.
    let rates = [10.0f32, 80.0, 1000.0, 3.7];
    let phases = [0.0f64, 1e-3, 0.25, 0.5, 0.75, 0.999];
    let mut inputs: Vec<(f32, f32)> = Vec::new();
    for &rate in &rates {
        for e in 4..=26 {
            for j in 0..6u32 {
                for &phase in &phases {
                    let k = 2f64.powi(e) + f64::from(j * 37);
                    let u = ((k + phase) / f64::from(rate)) as f32;
                    inputs.push((rate, u));
                    inputs.push((rate, -u));
                }
            }
        }
    }
    let stable = forms!(wrap::stable_phase, (rate: f32, u: f32) -> f32, inputs.clone());
    // A phase in [0, 1), bit for bit the same on every form: one correctly rounded
    // product and an exact `x - floor(x)` (WGSL: `*` correctly rounded, `fract`
    // inherited from `x - floor(x)`, exact for x >= 0).
    stable
        .assert_within(0.0, 1.0f32.next_down())
        .assert_agree(true, |_| 0.0);
    // The worst phase error where the phase still has 7 bits (below 2^16 cells).
    let mut worst_stable: f64 = 0.0;
    for (&(rate, u), &phase) in inputs.iter().zip(&stable.scalar) {
        let p = f64::from(u.abs()) * f64::from(rate);
        let gap = phase_gap(f64::from(phase), exact_phase(rate, u));
        // Off by the product's rounding only: half an ULP of |u| * rate, in cells.
        assert!(
            gap <= 0.5 * ulp(p),
            "phase of {u} at rate {rate}: {phase}, exactly {}",
            exact_phase(rate, u)
        );
        if p >= 8_388_608.0 {
            assert_eq!(phase, 0.0, "from 2^23 cells on every f32 is a whole number");
        }
        if p < 65536.0 {
            worst_stable = worst_stable.max(gap);
        }
    }

    let chapter = forms!(wrap::chapter_remainder, (rate: f32, u: f32) -> Vec2, inputs.clone());
    // The chapter's truncated remainder leaves [0, cell) where the quotient's rounding
    // crosses an integer: below 0 (for |u| >= 0, where the truncated and the floored
    // remainder are the same), a whole cell off the exact phase.
    let out_of_cell = |results: &[Vec2]| {
        results
            .iter()
            .filter(|r| !(r.x >= 0.0 && r.x < r.y))
            .count()
    };
    let cpu_out = out_of_cell(&chapter.scalar);
    let gpu_out = chapter.gpu.as_deref().map(out_of_cell);
    let chapter_disagree = chapter.disagreements(true, |_| 0.0).len();
    println!(
        "{} positions: below 2^16 cells the default's phase is within {worst_stable:.3e} \
         cell of exact on every form; the chapter's remainder leaves [0, cell) for \
         {cpu_out} on the CPU, {gpu_out:?} on the GPU (compute), and {chapter_disagree} \
         pairs of its forms differ",
        inputs.len()
    );
    for e in [10, 16, 20, 23] {
        let p = 2f64.powi(e);
        println!(
            "  at 2^{e} cells the phase is quantised to {:.3e} cell",
            ulp(p)
        );
    }
    assert!(
        cpu_out > 0,
        "the chapter's remainder stays in its cell here: the inputs do not reach the case"
    );
    if let (Some(gpu_out), true) = (gpu_out, chapter.llvmpipe) {
        assert!(
            gpu_out > 0,
            "llvmpipe computes x - y * trunc(x / y) as written"
        );
    }

    // The default halftone on the same positions: finite, in [0, 1], agreeing.
    let halftone_inputs: Vec<(f32, f32, Vec2)> = inputs
        .iter()
        .map(|&(rate, u)| (rate, 0.9, Vec2::new(u, u * 0.5)))
        .collect();
    forms!(shading::halftone, (repeat_rate: f32, dot_size: f32, uv: Vec2) -> f32,
        halftone_inputs.clone(), fours(&halftone_inputs))
    .assert_within(0.0, 1.0)
    .assert_agree(false, |_| HALFTONE_TOL);
}

// ---- smoothstep with equal and reversed edges ----------------------------------------

#[test]
fn smoothstep_with_equal_or_reversed_edges_is_defined_in_the_default() {
    let edges = [0.5f32, 0.0, 1e-30, SUB, 10.0];
    let mut inputs = Vec::new();
    for &e in &edges {
        for x in [e.next_down(), e, e.next_up(), e - 1.0, e + 1.0] {
            inputs.push((e, e, x));
        }
    }
    let reversed: Vec<(f32, f32, f32)> = (0..=40).map(|i| (15.0, 5.0, i as f32 * 0.5)).collect();
    inputs.extend(&reversed);

    // The intrinsic: WGSL defines reversed edges and leaves equal ones to x / 0; GLSL,
    // SPIR-V and MSL leave both undefined. What the CPU and the driver give:
    let intrinsic = forms!(wrap::smoothstep_f32, (lo: f32, hi: f32, x: f32) -> f32, inputs.clone());
    for (i, &(lo, hi, x)) in inputs.iter().enumerate().take(25).step_by(5) {
        println!(
            "smoothstep({lo:e}, {hi:e}, x): x = e-: cpu {} gpu {:?}; x = e: cpu {} gpu {:?}; \
             x = e+: cpu {} gpu {:?}",
            intrinsic.scalar[i],
            intrinsic.gpu_of(i),
            intrinsic.scalar[i + 1],
            intrinsic.gpu_of(i + 1),
            intrinsic.scalar[i + 2],
            intrinsic.gpu_of(i + 2),
        );
        let _ = x;
    }
    if intrinsic.llvmpipe {
        // llvmpipe computes the formula (clamp(0 / 0) is 0 there, as on the CPU) and
        // the reversed curve, as WGSL defines it.
        intrinsic.assert_agree(true, |_| UNIT_TOL);
    }

    // The default: a hard step at equal edges (1 from the edge on), WGSL's curve for
    // reversed ones, the same on every form.
    let stable = forms!(smoothstep_stable, (lo: f32, hi: f32, x: f32) -> f32, inputs.clone());
    stable
        .assert_within(0.0, 1.0)
        .assert_agree(true, |_| UNIT_TOL)
        .assert_exact(|&(lo, hi, x)| (lo == hi).then_some(if x >= lo { 1.0 } else { 0.0 }));
    for (i, &(lo, hi, x)) in inputs.iter().enumerate() {
        if lo > hi {
            let mirrored = 1.0 - smoothstep(hi, lo, x);
            assert!(
                (stable.scalar[i] - mirrored).abs() <= UNIT_TOL,
                "{lo} {hi} {x}"
            );
        }
    }

    // The fade: the chapter's `smoothstep(max_fade, min_fade, d)` with equal fades is
    // the step the wrong way round, 0 near the camera and 1 far away, on every form;
    // the default's `1 - smoothstep(min_fade, max_fade, d)` is 1 near and 0 from the
    // fade distance on.
    let fades: Vec<(f32, f32, f32)> = [5.0f32, 9.999, 10.0, 10.001, 15.0]
        .iter()
        .map(|&d| (d, 10.0, 10.0))
        .chain(reversed.iter().map(|&(_, _, d)| (d, 5.0, 15.0)))
        .collect();
    let stable_fade = forms!(shading::camera_fade, (dist: f32, min_fade: f32, max_fade: f32) -> f32, fades.clone());
    stable_fade
        .assert_within(0.0, 1.0)
        .assert_agree(true, |_| UNIT_TOL)
        .assert_exact(|&(d, lo, hi)| (lo == hi).then_some(if d < lo { 1.0 } else { 0.0 }));
    let paper_fade =
        forms!(paper::camera_fade, (dist: f32, min_fade: f32, max_fade: f32) -> f32, fades.clone());
    assert_eq!(paper::camera_fade(5.0, 10.0, 10.0), 0.0, "near: faded out");
    assert_eq!(
        paper::camera_fade(15.0, 10.0, 10.0),
        1.0,
        "far: pattern kept"
    );
    println!(
        "equal fades at 10, d = 5 / 10 / 15: chapter cpu {:?} gpu {:?}, default cpu {:?}",
        [0, 2, 4].map(|i| paper_fade.scalar[i]),
        [0, 2, 4].map(|i| paper_fade.gpu_of(i)),
        [0, 2, 4].map(|i| stable_fade.scalar[i]),
    );
    // Ordered fades: the two forms are the same curve (smoothstep is symmetric).
    for i in 5..fades.len() {
        assert!((paper_fade.scalar[i] - stable_fade.scalar[i]).abs() <= UNIT_TOL);
    }

    // The halftone's width is exactly 0 along the 45° diagonal through a dot centre:
    // quads there have ddx(dist) == ddy(dist) in lanes 0 and 3. Cells of 0.1 (rate 10),
    // pixels of 1/1080, the quad's first pixel on the dot's edge within a fraction of a
    // pixel.
    let h = 1.0 / 1080.0;
    let diagonal_quads: Vec<[(f32, f32, Vec2); 4]> = [-2e-5f32, -1e-6, 0.0, 1e-6, 2e-5]
        .iter()
        .map(|&off| {
            let t = (0.04 + off) / 2f32.sqrt();
            let p = Vec2::splat(0.05 + t);
            [(0.0, 0.0), (h, 0.0), (0.0, h), (h, h)]
                .map(|(dx, dy)| (10.0, 0.8, p + Vec2::new(dx, dy)))
        })
        .collect();
    let flat: Vec<(f32, f32, Vec2)> = diagonal_quads.iter().map(|q| q[0]).collect();
    let chapter = forms!(wrap::chapter_parts, (rate: f32, dot: f32, uv: Vec2) -> Vec3, flat.clone(), diagonal_quads.clone());
    let parts = forms!(wrap::stable_parts, (rate: f32, dot: f32, uv: Vec2) -> Vec3, flat.clone(), diagonal_quads.clone());
    for (q, quad) in chapter.quad.iter().enumerate() {
        for lane in [0, 3] {
            assert_eq!(quad[lane].y, 0.0, "chapter width, quad {q} lane {lane}");
            assert!(parts.quad[q][lane].y >= shading::MIN_WIDTH);
        }
    }
    if let Some(gpu) = &chapter.gpu_quad {
        let widths: Vec<[f32; 2]> = gpu.iter().map(|q| [q[0].y, q[3].y]).collect();
        println!("chapter width on the diagonal, GPU lanes 0 and 3: {widths:?}");
        if chapter.llvmpipe {
            assert!(widths.iter().flatten().all(|&w| w == 0.0));
        }
    }
    // There the chapter's halftone is a hard 0 or 1 for a pixel on the dot's edge; the
    // default's is a value between, the same on every form.
    let paper_ht = forms!(paper::halftone, (rate: f32, dot: f32, uv: Vec2) -> f32, flat.clone(), diagonal_quads.clone());
    let stable_ht = forms!(shading::halftone, (rate: f32, dot: f32, uv: Vec2) -> f32, flat.clone(), diagonal_quads.clone());
    stable_ht
        .assert_within(0.0, 1.0)
        .assert_agree(false, |_| HALFTONE_TOL);
    for (q, quad) in paper_ht.quad.iter().enumerate() {
        assert!(
            quad[0] == 0.0 || quad[0] == 1.0,
            "chapter, quad {q}: {quad:?}"
        );
    }
    let between = stable_ht
        .quad
        .iter()
        .filter(|q| q[0] > 0.0 && q[0] < 1.0)
        .count();
    println!(
        "on the dot's edge along the diagonal, lane 0: chapter {:?}, default {:?}",
        paper_ht.quad.iter().map(|q| q[0]).collect::<Vec<_>>(),
        stable_ht.quad.iter().map(|q| q[0]).collect::<Vec<_>>()
    );
    assert!(
        between >= 1,
        "the default's edge is not a hard step at its own distance"
    );
}

// ---- sqrt, pow, normalize and subnormals ---------------------------------------------

#[test]
fn roots_powers_and_normalize_at_zero_and_subnormals_stay_finite() {
    // What the intrinsics do, on every form.
    let roots = forms!(wrap::sqrt_f32, (x: f32) -> f32, [-1e-8f32, -SUB, -0.0, 0.0, SUB, 1e-30].map(|x| (x,)).to_vec());
    let powers = forms!(wrap::pow_f32, (x: f32, y: f32) -> f32,
        vec![(0.0, 0.0), (0.0, 2.0), (0.0, 1.0 / 2.2), (0.0, -1.0), (SUB, 1.0 / 2.2), (1e-45, 1.0 / 2.2), (-1e-8, 1.0 / 2.2), (INF, 0.0), (NAN, 0.0)]);
    let times = forms!(wrap::times_f32, (x: f32, y: f32) -> f32, vec![(SUB, 1.0), (1e-20, 1e-20), (MIN_NORMAL, 0.5)]);
    let normals = forms!(wrap::normalize_vec3, (v: Vec3) -> Vec3,
        vec![(Vec3::ZERO,), (Vec3::splat(SUB),), (Vec3::new(1e-30, 0.0, 0.0),), (Vec3::new(1e-20, 0.0, 0.0),), (Vec3::new(3e38, 3e38, 0.0),)]);
    let e = |r: &f32| format!("{r:e}");
    for (name, (cpu, gpu, gpu_quad)) in [
        ("sqrt", roots.shown(e)),
        ("pow", powers.shown(e)),
        ("x * y", times.shown(e)),
        ("normalize", normals.shown(|r| format!("{r}"))),
    ] {
        println!(
            "{name}:\n  cpu          {cpu:?}\n  gpu compute  {gpu:?}\n  gpu fragment {gpu_quad:?}"
        );
    }
    // The CPU: sqrt of a negative and normalize of zero are NaN, pow(0, 0) is 1.
    assert!(roots.scalar[0].is_nan() && roots.scalar[1].is_nan());
    assert_eq!(powers.scalar[0], 1.0);
    assert!(normals.scalar[0].is_nan());
    if powers.llvmpipe {
        // llvmpipe: pow(0, y) is 0 for every y, pow(0, 0) included; subnormals survive
        // a compute shader and are flushed in a fragment shader.
        let gpu = powers.gpu.as_ref().expect("a GPU");
        assert_eq!(&gpu[..4], &[0.0; 4]);
        assert_eq!(times.gpu.as_ref().expect("a GPU")[0], SUB);
        assert_eq!(times.gpu_quad.as_ref().expect("a GPU")[0][0], 0.0);
        let compute = gpu[4];
        let fragment = powers.gpu_quad.as_ref().expect("a GPU")[1][0];
        assert!(
            compute > 0.0 && fragment == 0.0,
            "pow(2^-127, 1/2.2): {compute} vs {fragment}"
        );
    }

    // Soft light over a base just below 0 (after filtering), or subnormal: the chapter's
    // sqrt(base) is NaN there; the default keeps the base in [0, 1].
    let bases = [
        -1e-8f32,
        -SUB,
        -0.0,
        0.0,
        SUB,
        MIN_NORMAL,
        1e-30,
        0.25,
        1.0,
        1.0f32.next_up(),
    ];
    let blends = [0.0f32, 0.25, 0.5, 0.5f32.next_up(), 0.75, 1.0];
    let pairs: Vec<(f32, f32)> = blends
        .iter()
        .flat_map(|&b| bases.iter().map(move |&a| (b, a)))
        .collect();
    forms!(shading::softlight_channel, (blend: f32, base: f32) -> f32, pairs.clone())
        .assert_within(0.0, 1.0)
        .assert_agree(true, |_| UNIT_TOL)
        .assert_exact(|&(_, base)| (!(base >= MIN_NORMAL)).then_some(0.0));
    let chapter = forms!(paper::softlight_channel, (blend: f32, base: f32) -> f32, pairs.clone());
    let chapter_nan = chapter.each().iter().filter(|(_, _, r)| r.is_nan()).count();
    println!(
        "chapter soft light over bases just below 0: {chapter_nan} NaN results over all forms"
    );
    assert!(paper::softlight_channel(0.75, -1e-8).is_nan());
    if chapter.llvmpipe {
        let i = pairs
            .iter()
            .position(|&p| p == (0.75, -1e-8))
            .expect("listed");
        assert!(chapter.gpu_of(i).is_some_and(f32::is_nan));
    }

    // Gamma: pow only ever sees a base in {0} ∪ [2^-126, 1] and the exponent 1/2.2, so
    // pow(0, 0) never arises and subnormals are flushed by the function itself.
    let colours: Vec<(Vec3,)> = [
        Vec3::new(0.0, -0.0, SUB),
        Vec3::new(-1e-8, 1e-45, MIN_NORMAL),
        Vec3::new(1e-30, 0.5, 1.0),
        Vec3::new(1.5, INF, NAN),
    ]
    .iter()
    .map(|&c| (c,))
    .collect();
    // The bound: `gamma_tol`.
    forms!(shading::gamma_convert, (c: Vec3) -> Vec3, colours.clone())
        .assert_within(0.0, 1.0)
        .assert_agree(true, gamma_tol)
        .assert_exact(|&(c,)| (c == Vec3::new(0.0, -0.0, SUB)).then_some(Vec3::ZERO));
    let chapter_gamma = forms!(paper::gamma_convert, (c: Vec3) -> Vec3, colours.clone());
    assert!(paper::gamma_convert(Vec3::splat(-1e-8)).x.is_nan());
    assert_eq!(paper::gamma_convert(Vec3::splat(INF)).x, INF);
    if let (Some(gpu), Some(gpu_quad)) = (&chapter_gamma.gpu, &chapter_gamma.gpu_quad) {
        println!(
            "chapter gamma of (0, -0, 2^-127): cpu {}, gpu compute {}, gpu fragment {}",
            chapter_gamma.scalar[0], gpu[0], gpu_quad[0][0]
        );
        if chapter_gamma.llvmpipe {
            // The subnormal channel: three forms, three answers.
            assert!(
                gpu[0].z > 0.0 && gpu_quad[0][0].z == 0.0 && gpu[0].z != chapter_gamma.scalar[0].z
            );
        }
    }

    // normalize and length of zero, subnormal, tiny and huge vectors.
    let vectors: Vec<(Vec3,)> = [
        Vec3::ZERO,
        Vec3::splat(SUB),
        Vec3::new(1e-30, 0.0, 0.0),
        Vec3::new(1e-20, -1e-20, 0.0),
        Vec3::new(3e38, 3e38, 0.0),
        Vec3::new(NAN, 1.0, 0.0),
        Vec3::new(-INF, 0.0, 0.0),
        Vec3::new(3.0, 0.0, 4.0),
    ]
    .iter()
    .map(|&v| (v,))
    .collect();
    let unit = forms!(normalize_stable, (v: Vec3) -> Vec3, vectors.clone());
    unit.assert_within(-1.0, 1.0);
    for (form, (v,), n) in unit.each() {
        let len = n.length();
        // A unit vector within the division's and the root's ULPs, or zero where the
        // direction is undefined (and where a fragment shader flushed a subnormal one).
        assert!(
            (len - 1.0).abs() <= 1e-6 || n == Vec3::ZERO,
            "{form} normalize_stable({v}) = {n}"
        );
        if v == Vec3::ZERO || (v.x.is_nan() && v.y == 1.0) {
            let expected = if v == Vec3::ZERO { Vec3::ZERO } else { Vec3::Y };
            assert_eq!(n, expected, "{form} normalize_stable({v})");
        }
    }
    assert!(normalize(Vec3::new(1e-30, 0.0, 0.0)).x.is_infinite());
    let lengths = forms!(length_stable, (v: Vec3) -> f32, vectors.clone());
    lengths
        .assert_within(0.0, f32::MAX)
        .assert_agree(true, |&(v,)| {
            // Relative: a division per component (2.5 ULP), the root (4.5 ULP), a product
            // (0.5 ULP), the sum of squares (1.5 ULP), under 16 ULP; or the flush of a
            // subnormal result.
            let exact = f64::from(v.x).hypot(f64::from(v.y)).hypot(f64::from(v.z));
            if exact.is_finite() {
                (16.0 * ulp(exact)).max(f64::from(MIN_NORMAL)) as f32
            } else {
                0.0
            }
        });
    assert_eq!(length(Vec3::new(3e38, 3e38, 0.0)), INF);
}

// ---- NaN, ±Inf, zero and negative parameters ------------------------------------------

/// Values that break arithmetic, for every parameter.
const NASTY: [f32; 12] = [
    NAN,
    INF,
    -INF,
    0.0,
    -0.0,
    SUB,
    -1.0,
    1e30,
    -1e30,
    f32::MAX,
    0.5,
    1.0,
];

/// How many results of `forms` are not finite or outside [lo, hi], over every form.
fn broken<A: GpuArgs + Debug, R: Components>(forms: &Forms<A, R>, lo: f32, hi: f32) -> usize {
    forms.outside(lo, hi).len()
}

#[test]
fn nan_infinite_zero_and_negative_parameters_give_documented_finite_results() {
    // What the intrinsics do with NaN: WGSL makes min, max and clamp of NaN
    // implementation-defined, SPIR-V's FMin, FMax, FClamp, Step undefined; comparisons
    // are ordered (false for NaN) in SPIR-V, where x != x is false.
    let clamps = forms!(wrap::clamp_f32, (x: f32, lo: f32, hi: f32) -> f32, vec![(NAN, 0.0, 1.0), (0.5, NAN, 1.0), (0.5, 0.0, NAN), (0.5, 1.0, 0.0)]);
    let mins =
        forms!(wrap::min_f32, (a: f32, b: f32) -> f32, vec![(NAN, 1.0), (1.0, NAN), (NAN, NAN)]);
    let steps = forms!(wrap::step_f32, (edge: f32, x: f32) -> f32, vec![(NAN, 0.0), (0.0, NAN)]);
    let self_ne = forms!(wrap::is_nan_by_ne, (x: f32) -> f32, vec![(NAN,), (1.0,)]);
    for (name, cpu, gpu) in [
        (
            "clamp(NaN, 0, 1), clamp(0.5, NaN, 1), clamp(0.5, 0, NaN), clamp(0.5, 1, 0)",
            clamps.scalar.clone(),
            clamps.gpu.clone(),
        ),
        (
            "min(NaN, 1), min(1, NaN), min(NaN, NaN)",
            mins.scalar.clone(),
            mins.gpu.clone(),
        ),
        (
            "step(NaN, 0), step(0, NaN)",
            steps.scalar.clone(),
            steps.gpu.clone(),
        ),
        (
            "select(0, 1, x != x) for NaN, 1",
            self_ne.scalar.clone(),
            self_ne.gpu.clone(),
        ),
    ] {
        println!("{name}: cpu {cpu:?}, gpu {gpu:?}");
    }
    // The CPU's step gives 0 for NaN (`edge <= x`), and `x != x` is true for NaN.
    assert_eq!(steps.scalar, [0.0, 0.0]);
    assert_eq!(self_ne.scalar, [1.0, 0.0]);
    if steps.llvmpipe {
        // llvmpipe: Step is `x < edge ? 0 : 1`, so NaN gives 1; `FOrdNotEqual` is false.
        assert_eq!(steps.gpu.as_deref(), Some(&[1.0, 1.0][..]));
        assert_eq!(self_ne.gpu.as_deref(), Some(&[0.0, 0.0][..]));
        assert_eq!(clamps.gpu.as_deref(), Some(&[0.0, 0.5, 0.5, 0.0][..]));
        assert_eq!(mins.gpu.as_ref().map(|g| &g[..2]), Some(&[1.0, 1.0][..]));
    }

    // halftone: a rate or dot size that is not positive gives 0; every result in [0, 1].
    let uvs = [
        Vec2::new(NAN, NAN),
        Vec2::new(INF, -INF),
        Vec2::new(0.05, 0.05),
        Vec2::new(1e30, 1e-30),
        Vec2::new(SUB, -SUB),
        Vec2::new(-0.15, 0.25),
    ];
    let mut ht: Vec<(f32, f32, Vec2)> = Vec::new();
    for &rate in &[NAN, INF, -INF, 0.0, -0.0, -10.0, 10.0, 1e30, SUB] {
        for &dot in &[NAN, INF, -INF, 0.0, -1.0, 0.8, 1e30, SUB] {
            for &uv in &uvs {
                ht.push((rate, dot, uv));
            }
        }
    }
    forms!(shading::halftone, (rate: f32, dot: f32, uv: Vec2) -> f32, ht.clone(), fours(&ht))
        .assert_within(0.0, 1.0)
        .assert_agree(false, |_| HALFTONE_TOL)
        .assert_exact(|&(rate, dot, _)| (!(rate > 0.0 && dot > 0.0)).then_some(0.0));
    // The chapter's steps on the same inputs: NaN distances or widths reach its
    // smoothstep, whose result is then whatever the target's clamp does with NaN.
    let chapter = forms!(wrap::chapter_parts, (rate: f32, dot: f32, uv: Vec2) -> Vec3, ht.clone(), fours(&ht));
    let nan_parts = chapter.scalar.iter().filter(|p| p.is_nan()).count();
    let paper_ht =
        forms!(paper::halftone, (rate: f32, dot: f32, uv: Vec2) -> f32, ht.clone(), fours(&ht));
    println!(
        "halftone over {} inputs: the chapter hands NaN to smoothstep for {nan_parts} on the \
         CPU; its results out of [0, 1] or NaN over all forms: {}",
        ht.len(),
        broken(&paper_ht, 0.0, 1.0)
    );
    assert!(nan_parts > 0);

    // screen_halftone: w = 0, NaN and infinite clip positions.
    let mut sh: Vec<(Vec4, f32, f32, f32)> = Vec::new();
    for screen in [
        Vec4::new(0.0, 0.0, 0.5, 1.0),
        Vec4::new(0.3, -0.2, 0.5, 0.0),
        Vec4::new(0.0, 0.0, 0.5, 0.0),
        Vec4::splat(NAN),
        Vec4::new(INF, -INF, 0.0, 1.0),
        Vec4::new(1e30, 1e30, 0.0, 1e-30),
    ] {
        for angle in [NAN, INF, 1e20, 0.4] {
            for rate in [NAN, 0.0, 80.0, INF] {
                for dot in [NAN, 0.8, INF, -1.0] {
                    sh.push((screen, angle, rate, dot));
                }
            }
        }
    }
    forms!(shading::screen_halftone, (screen: Vec4, angle: f32, rate: f32, dot: f32) -> f32, sh.clone(), fours(&sh))
        .assert_within(0.0, 1.0)
        .assert_agree(false, |_| HALFTONE_TOL)
        .assert_exact(|&(_, _, rate, dot)| (!(rate > 0.0 && dot > 0.0)).then_some(0.0));

    // Soft light: NaN and every value below the smallest normal count as 0, above 1 as 1.
    let sl: Vec<(f32, f32)> = pairs_of(&NASTY);
    forms!(shading::softlight_channel, (blend: f32, base: f32) -> f32, sl.clone())
        .assert_within(0.0, 1.0)
        .assert_agree(true, |_| UNIT_TOL)
        .assert_exact(|&(_, base)| (!(base >= MIN_NORMAL)).then_some(0.0));
    let paper_sl = forms!(paper::softlight_channel, (blend: f32, base: f32) -> f32, sl.clone());
    let v3: Vec<(Vec3, Vec3)> = sl
        .iter()
        .map(|&(b, a)| (Vec3::new(b, a, 0.5), Vec3::new(a, b, NAN)))
        .collect();
    forms!(shading::softlight, (blend: Vec3, base: Vec3) -> Vec3, v3.clone())
        .assert_within(0.0, 1.0)
        .assert_agree(true, |_| UNIT_TOL);
    let paper_v3 = forms!(paper::softlight, (blend: Vec3, base: Vec3) -> Vec3, v3.clone());

    // rotate_uv: a NaN angle is no rotation, a NaN position the centre; always finite.
    let mut rot: Vec<(Vec2, f32)> = Vec::new();
    for uv in [
        Vec2::new(NAN, NAN),
        Vec2::new(NAN, 0.3),
        Vec2::new(INF, -INF),
        Vec2::new(1e30, -1e30),
        Vec2::new(0.3, 0.9),
        Vec2::new(SUB, 1.0),
    ] {
        for angle in [
            NAN,
            INF,
            -INF,
            0.0,
            1e20,
            3e38,
            1e8,
            -1e4,
            std::f32::consts::PI,
            0.4,
        ] {
            rot.push((uv, angle));
        }
    }
    let limit = 0.5 + 1.5 * shading::MAX_UV;
    forms!(shading::rotate_uv, (uv: Vec2, angle: f32) -> Vec2, rot.clone())
        .assert_within(-limit, limit)
        .assert_agree(true, |&(uv, _)| rotate_tol(uv))
        .assert_exact(|&(uv, angle)| {
            if uv.x.is_nan() && uv.y.is_nan() {
                Some(Vec2::splat(0.5))
            } else if !angle.is_finite() && uv == Vec2::new(0.3, 0.9) {
                Some(uv)
            } else {
                None
            }
        });
    let paper_rot = forms!(paper::rotate_uv, (uv: Vec2, angle: f32) -> Vec2, rot.clone());

    // outline_width: NaN operands count as 0, infinities as ±f32::MAX, then clamped.
    let mut ow: Vec<(f32, f32, f32, f32)> = Vec::new();
    let few = [NAN, INF, -INF, 0.0, -1.0, 0.5, 0.01, 0.2];
    for &t in &few {
        for &s in &few {
            for &lo in &few {
                for &hi in &few {
                    ow.push((t, s, lo, hi));
                }
            }
        }
    }
    // Exact: one correctly rounded product and selects (or a flushed subnormal, 2^-126).
    forms!(shading::outline_width, (thickness: f32, scale: f32, min_offset: f32, max_offset: f32) -> f32, ow.clone())
        .assert_within(-f32::MAX, f32::MAX)
        .assert_agree(true, |_| MIN_NORMAL)
        .assert_exact(|&(t, s, lo, hi)| match (t, s, lo, hi) {
            (t, 0.1, 0.01, 0.2) if t.is_nan() => Some(0.01),
            (t, s, 0.01, 0.2) if t == INF && s == INF => Some(0.2),
            (0.5, s, lo, hi) if s == 0.01 && lo.is_nan() && hi.is_nan() => Some(0.0),
            _ => None,
        });
    let paper_ow = forms!(paper::outline_width, (thickness: f32, scale: f32, min_offset: f32, max_offset: f32) -> f32, ow.clone());

    // camera_fade: equal fades cut hard, +Inf is faded out, NaN keeps the pattern.
    let fade_values = [NAN, INF, -INF, 0.0, 5.0, 10.0, 15.0, 1e30, -5.0, SUB];
    let mut cf: Vec<(f32, f32, f32)> = Vec::new();
    for &d in &fade_values {
        for &lo in &fade_values {
            for &hi in &fade_values {
                cf.push((d, lo, hi));
            }
        }
    }
    forms!(shading::camera_fade, (dist: f32, min_fade: f32, max_fade: f32) -> f32, cf.clone())
        .assert_within(0.0, 1.0)
        .assert_agree(true, |_| UNIT_TOL)
        .assert_exact(|&(d, lo, hi)| match (d, lo, hi) {
            (d, 5.0, 15.0) if d == INF => Some(0.0),
            (d, 5.0, 15.0) if d.is_nan() => Some(1.0),
            (10.0, lo, 15.0) if lo.is_nan() => Some(1.0),
            (d, 10.0, 10.0) if d.is_finite() => Some(if d < 10.0 { 1.0 } else { 0.0 }),
            (0.0, 15.0, 5.0) => Some(0.0),
            _ => None,
        });

    // gamma_convert: NaN and everything below the smallest normal give 0, above 1 give 1.
    let gc: Vec<(Vec3,)> = NASTY
        .iter()
        .map(|&x| (Vec3::new(x, -x, x * 0.5),))
        .collect();
    forms!(shading::gamma_convert, (c: Vec3) -> Vec3, gc.clone())
        .assert_within(0.0, 1.0)
        .assert_agree(true, gamma_tol)
        .assert_exact(|&(c,)| c.x.is_nan().then_some(Vec3::ZERO));
    let paper_gc = forms!(paper::gamma_convert, (c: Vec3) -> Vec3, gc.clone());

    // The ramp coordinate: NaN and values below 0 read the first texel, 1 and above the
    // last (exactly the largest f32 below 1).
    forms!(shading::ramp_coordinate, (n_dot_l: f32) -> f32, NASTY.map(|x| (x,)).to_vec())
        .assert_within(0.0, shading::ONE_BELOW)
        .assert_agree(true, |_| 0.0)
        .assert_exact(|&(x,)| {
            if !(x > 0.0) {
                Some(0.0)
            } else if x >= 1.0 {
                Some(shading::ONE_BELOW)
            } else {
                None
            }
        });

    // The chapter's forms on the same inputs break on at least one target: NaN from
    // sqrt of a negative base, from cos/sin of an infinite angle, from pow of a
    // negative channel, +Inf from an infinite product between infinite bounds.
    let counts = [
        ("paper::softlight_channel", broken(&paper_sl, 0.0, 1.0)),
        ("paper::softlight", broken(&paper_v3, 0.0, 1.0)),
        ("paper::rotate_uv", broken(&paper_rot, -limit, limit)),
        (
            "paper::outline_width",
            broken(&paper_ow, -f32::MAX, f32::MAX),
        ),
        ("paper::gamma_convert", broken(&paper_gc, 0.0, 1.0)),
    ];
    println!("results not finite or out of range over all forms: {counts:?}");
    for (name, count) in counts {
        assert!(
            count > 0,
            "{name} stays finite and in range on these inputs"
        );
    }
    assert!(paper::rotate_uv(Vec2::new(0.3, 0.9), INF).x.is_nan());
    assert_eq!(paper::outline_width(INF, 1.0, -INF, INF), INF);
}

/// |CPU - GPU| allowed for a rotated position: both take `cos` and `sin` of the same
/// reduced angle, in [-pi, pi], where the GPU may be off by 2^-11 absolute; each is
/// multiplied by a component of `uv - 0.5` and summed (0.5 ULP each, a few ULP of the
/// result).
fn rotate_tol(uv: Vec2) -> f32 {
    let p = |x: f32| {
        if x.is_nan() {
            0.0
        } else {
            (x.clamp(-shading::MAX_UV, shading::MAX_UV) - 0.5).abs()
        }
    };
    let (px, py) = (p(uv.x), p(uv.y));
    let magnitude = px + py + 0.5;
    2f32.powi(-11) * (px + py) + 4.0 * ulp(f64::from(magnitude)) as f32
}

// ---- half precision -----------------------------------------------------------------

/// `x` rounded to the nearest f16 (±Inf past 65504), as a half-precision operation's
/// result is.
fn h(x: f32) -> f32 {
    half::f16::from_f32(x).to_f32()
}

/// `length(v)` with every operation rounded to f16: what a GPU with half-precision ALUs
/// computes for a `mediump` `length`.
fn length_f16(v: Vec3) -> f32 {
    let (x, y, z) = (h(v.x), h(v.y), h(v.z));
    h(h(h(h(x * x) + h(y * y)) + h(z * z)).sqrt())
}

/// `length_stable(v)` with every operation rounded to f16.
fn length_stable_f16(v: Vec3) -> f32 {
    let (x, y, z) = (h(v.x), h(v.y), h(v.z));
    let m = x.abs().max(y.abs()).max(z.abs());
    let scale = if m > 0.0 { m } else { 1.0 };
    let (sx, sy, sz) = (h(x / scale), h(y / scale), h(z / scale));
    h(m * length_f16(Vec3::new(sx, sy, sz)))
}

#[test]
fn half_precision_overflows_lengths_and_loses_the_halftone_phase() {
    // A camera distance at mediump: the squared sum passes 65504 (the largest f16) from
    // |d| = 255.9, and mediump only guarantees (-2^14, 2^14), passed from |d| = 128.
    let directions = draw(
        "half directions",
        64,
        (-1.0f32..1.0, -1.0f32..1.0, -1.0f32..1.0)
            .prop_filter("not zero", |&(x, y, z)| x.abs() + y.abs() + z.abs() > 0.1),
    );
    let mut worst = 0.0f64;
    for d in [
        1.0f32, 10.0, 100.0, 181.0, 255.0, 256.0, 300.0, 1000.0, 10_000.0, 30_000.0,
    ] {
        for &(x, y, z) in &directions {
            let v = Vec3::new(x, y, z).normalize() * d;
            let exact = f64::from(v.x).hypot(f64::from(v.y)).hypot(f64::from(v.z));
            let naive = length_f16(v);
            let stable = length_stable_f16(v);
            // Overflow exactly where the rounded squared sum passes 65504.
            let squares = h(h(h(h(v.x) * h(v.x)) + h(h(v.y) * h(v.y))) + h(h(v.z) * h(v.z)));
            assert_eq!(naive.is_infinite(), squares.is_infinite(), "{v}");
            // 256^2 is 65536, but the rounded squares may still sum to 65504 or less.
            if d >= 300.0 {
                assert!(
                    naive.is_infinite(),
                    "length of {v} at half precision: {naive}"
                );
            }
            // The scaled length: finite, within a few f16 roundings (2^-11 relative
            // each: three inputs, three divisions, squares, sums, the root and the
            // product, 12 in all, and a last one: 2^-7.3 relative).
            assert!(stable.is_finite(), "{v}");
            let relative = (f64::from(stable) - exact).abs() / exact;
            assert!(
                relative <= 13.0 * 2f64.powi(-11),
                "{v}: {stable} vs {exact}"
            );
            worst = worst.max(relative);
        }
    }
    println!(
        "length at f16: plain overflows from |d| = 256 (squared sum > 65504), always by \
         |d| = 300; length_stable \
         stays within {worst:.2e} relative up to |d| = 30000"
    );

    // The same at f32 on every form: plain length is +Inf past |v| = 1.8e19, the
    // default's stays finite and agrees.
    let huge: Vec<(Vec3,)> = [1e20f32, 1e30, 3e38]
        .iter()
        .flat_map(|&s| {
            directions
                .iter()
                .take(8)
                .map(move |&(x, y, z)| (Vec3::new(x, y, z).normalize() * s,))
        })
        .collect();
    let plain = forms!(wrap::length_vec3, (v: Vec3) -> f32, huge.clone());
    assert!(plain.scalar.iter().all(|l| l.is_infinite()));
    if let Some(gpu) = &plain.gpu {
        println!(
            "plain length past 1.8e19 on the GPU: {} of {} infinite",
            gpu.iter().filter(|l| l.is_infinite()).count(),
            gpu.len()
        );
    }
    forms!(length_stable, (v: Vec3) -> f32, huge.clone())
        .assert_within(0.0, f32::MAX)
        .assert_agree(true, |&(v,)| {
            // Relative 16 ULP, as in the roots test; capped at f32::MAX on both sides.
            let exact = f64::from(v.x).hypot(f64::from(v.y)).hypot(f64::from(v.z));
            (16.0 * ulp(exact.min(f64::from(f32::MAX)))) as f32
        });

    // The halftone phase on a 1920-pixel-wide screen at 80 cells across (24 pixels per
    // cell): the normalized position of each pixel centre, its phase in cells. At f32
    // the product rounds once; at f16 the position itself rounds to 2^-11 (half a pixel
    // at 1920 near 1) and the product to 2^-5 or 2^-4 cell (0.75 or 1.5 pixels).
    let (width, rate) = (1920u32, 80.0f32);
    let pixels_per_cell = width as f32 / rate;
    let (mut worst32, mut worst16, mut flat16, mut flat32) = (0.0f64, 0.0f64, 0, 0);
    let mut previous: Option<(f32, f32)> = None;
    for i in 0..width {
        let uv = (i as f32 + 0.5) / width as f32;
        let exact = exact_phase(rate, uv);
        let p32 = uv * rate;
        let phase32 = p32 - p32.floor();
        let p16 = h(h(uv) * rate);
        let phase16 = h(p16 - p16.floor());
        worst32 = worst32.max(phase_gap(f64::from(phase32), exact));
        worst16 = worst16.max(phase_gap(f64::from(phase16), exact));
        if let Some((q32, q16)) = previous {
            // `ddx` of the phase between neighbours: exactly 0 makes the chapter's width 0.
            flat32 += usize::from(phase32 == q32);
            flat16 += usize::from(phase16 == q16);
        }
        previous = Some((phase32, phase16));
    }
    let px = |cells: f64| cells * f64::from(pixels_per_cell);
    println!(
        "halftone phase, {width} px at {rate} cells: f32 off by at most {:.2e} px, f16 by \
         {:.2} px; neighbours with the same phase (ddx = 0): f32 {flat32}, f16 {flat16} of {}",
        px(worst32),
        px(worst16),
        width - 1
    );
    assert!(px(worst32) < 1e-3);
    assert!(
        px(worst16) > 0.5,
        "half precision keeps the phase: {} px",
        px(worst16)
    );
    assert_eq!(flat32, 0);
    assert!(flat16 > 0);

    // The GPU computes the f32 phase this comparison starts from exactly as the CPU
    // does (one rounded product and an exact fract).
    let centres: Vec<(f32, f32)> = (0..width)
        .map(|i| (rate, (i as f32 + 0.5) / width as f32))
        .collect();
    forms!(wrap::stable_phase, (rate: f32, u: f32) -> f32, centres)
        .assert_within(0.0, 1.0f32.next_down())
        .assert_agree(true, |_| 0.0);

    // Which is why the GLSL ES files keep the phase at highp: every function the
    // phase passes through (the callees of the program's `pattern`, its form of
    // `screen_halftone`, transitively, walked here on its own) is among the pass's
    // highp functions.
    let module = toon_core::program::toon_module().expect("the toon pass builds");
    let by_name = |name: &str| {
        module
            .functions
            .iter()
            .find(|(_, f)| f.name.as_deref() == Some(name))
            .map(|(handle, _)| handle)
    };
    let mut pending = vec![by_name("pattern").expect("pattern is in the pass")];
    let mut reached = Vec::new();
    while let Some(handle) = pending.pop() {
        let function = &module.functions[handle];
        let name = function.name.clone().unwrap_or_default();
        if reached.contains(&name) {
            continue;
        }
        reached.push(name);
        collect_calls(&function.body, &mut pending);
    }
    let highp = toon_core::ir::highp_functions(&module);
    for name in &reached {
        assert!(
            highp.contains(name),
            "`{name}` computes part of the halftone phase but is not kept highp"
        );
    }
    println!("the phase passes through {reached:?}, all kept highp in mediump GLSL ES");
}

/// The functions `block` calls, nested blocks included.
fn collect_calls(
    block: &toon_core::naga::Block,
    out: &mut Vec<toon_core::naga::Handle<toon_core::naga::Function>>,
) {
    use toon_core::naga::Statement;
    for statement in block.iter() {
        match statement {
            Statement::Call { function, .. } => out.push(*function),
            Statement::Block(b) => collect_calls(b, out),
            Statement::If { accept, reject, .. } => {
                collect_calls(accept, out);
                collect_calls(reject, out);
            }
            Statement::Loop {
                body, continuing, ..
            } => {
                collect_calls(body, out);
                collect_calls(continuing, out);
            }
            _ => {}
        }
    }
}

// ---- large angles and high repeat rates -----------------------------------------------

#[test]
fn large_angles_and_high_repeat_rates_agree_once_the_angle_is_reduced() {
    let angles = [
        1e2f32,
        -1e2,
        1e4,
        -1e4,
        1e6,
        1e8,
        -1e8,
        1e20,
        -1e20,
        3e38,
        16_777_217.0,
        31.415_926,
    ];
    let positions = [
        Vec2::new(0.0, 0.0),
        Vec2::new(1.0, 1.0),
        Vec2::new(0.25, 0.8),
        Vec2::new(-0.3, 1.7),
    ];
    let inputs: Vec<(Vec2, f32)> = angles
        .iter()
        .flat_map(|&a| positions.iter().map(move |&p| (p, a)))
        .collect();
    // The default: cos and sin of the reduced angle, inside [-pi, pi], where the spec
    // bounds them (2^-11), on every form.
    let stable = forms!(shading::rotate_uv, (uv: Vec2, angle: f32) -> Vec2, inputs.clone());
    stable
        .assert_within(-3.0, 4.0)
        .assert_agree(true, |&(uv, _)| rotate_tol(uv));
    // The chapter's rotation takes cos and sin of the angle as given, where the spec
    // promises nothing: llvmpipe's sin(1e20) is -1, the CPU's 0.657.
    let chapter = forms!(paper::rotate_uv, (uv: Vec2, angle: f32) -> Vec2, inputs.clone());
    let chapter_off = chapter.disagreements(true, |&(uv, _)| rotate_tol(uv));
    let sines = forms!(wrap::sin_f32, (x: f32) -> f32, angles.map(|a| (a,)).to_vec());
    println!(
        "sin of {angles:?}:\n  cpu {:?}\n  gpu {:?}\nthe chapter's rotation: {} of {} pairs \
         of forms beyond the bound for a reduced angle",
        sines.scalar,
        sines.gpu,
        chapter_off.len(),
        chapter.pairs(true).len()
    );
    if chapter.llvmpipe {
        assert!(
            !chapter_off.is_empty(),
            "llvmpipe's sin and cos of huge angles are the CPU's"
        );
    }

    // At high repeat rates the rotation's error is multiplied by the rate: the spec's
    // 2^-11 on sin and cos allows up to rate * 2^-11 cells, so an end-to-end bound says
    // nothing past a few cells per screen. The halftone of one and the same rotated
    // position agrees within HALFTONE_TOL on every form, and every result is in [0, 1].
    let mut ht: Vec<(f32, f32, Vec2)> = Vec::new();
    for &rate in &[80.0f32, 1000.0, 1e5] {
        for (&(uv, angle), r) in inputs.iter().zip(&stable.scalar) {
            let _ = (uv, angle);
            ht.push((rate, 0.9, *r));
        }
    }
    forms!(shading::halftone, (rate: f32, dot: f32, uv: Vec2) -> f32, ht.clone(), fours(&ht))
        .assert_within(0.0, 1.0)
        .assert_agree(false, |_| HALFTONE_TOL);
    // End to end, through screen_halftone: how many pixels agree on each form pair, for
    // the default and the chapter (informative; asserted on llvmpipe, whose sin and cos
    // of a reduced angle are within an ULP or two).
    let screens: Vec<(Vec4, f32, f32, f32)> = inputs
        .iter()
        .flat_map(|&(uv, angle)| {
            [80.0f32, 1000.0].map(move |rate| {
                (
                    Vec4::new(uv.x * 2.0 - 1.0, uv.y * 2.0 - 1.0, 0.5, 1.0),
                    angle,
                    rate,
                    0.9,
                )
            })
        })
        .collect();
    let end_stable = forms!(shading::screen_halftone, (screen: Vec4, angle: f32, rate: f32, dot: f32) -> f32, screens.clone(), fours(&screens));
    end_stable.assert_within(0.0, 1.0);
    let end_chapter = forms!(paper::screen_halftone, (screen: Vec4, angle: f32, rate: f32, dot: f32) -> f32, screens.clone(), fours(&screens));
    let (off_stable, off_chapter) = (
        end_stable.disagreements(false, |_| HALFTONE_TOL).len(),
        end_chapter.disagreements(false, |_| HALFTONE_TOL).len(),
    );
    println!(
        "screen_halftone at 80 and 1000 cells with large angles: pairs beyond {HALFTONE_TOL}: \
         default {off_stable}, chapter {off_chapter} of {}",
        end_stable.pairs(false).len()
    );
    if end_stable.llvmpipe {
        assert_eq!(off_stable, 0);
        assert!(off_chapter > 0);
    }
}

// ---- the ramp at 0 and 1 -------------------------------------------------------------

#[test]
fn ramp_lookups_at_zero_and_one_read_the_end_texels_with_any_address_mode() {
    let eval = evaluator();
    let ends = [
        0.0f32,
        -0.0,
        1.0,
        shading::ONE_BELOW,
        1.5,
        -0.5,
        NAN,
        INF,
        -INF,
        0.5,
    ];
    for width in [3u32, 16, 256] {
        // Darkest texel first, brightest last, mid grey between.
        let ramp = Texture2d::from_fn(width, 1, ColorSpace::Linear, |x, _| {
            let v = if x == 0 {
                10
            } else if x == width - 1 {
                250
            } else {
                128
            };
            [v, v, v, 255]
        })
        .expect("ramp");
        let (first, last) = (10.0 / 255.0, 250.0 / 255.0);
        for sampler in [
            Sampler::nearest_clamp(),
            Sampler::nearest_repeat(),
            Sampler::linear_clamp(),
            Sampler::linear_repeat(),
        ] {
            let label = format!(
                "{width} texels, {:?} {:?}",
                sampler.filter, sampler.address_u
            );
            type Scalar = fn(&Texture2d, &Sampler, f32) -> f32;
            type Quad = fn(&Texture2d, &Sampler, F32x4) -> F32x4;
            let forms: [(&str, Scalar, Quad, toon_wgpu::eval::ShaderFn); 4] = [
                (
                    "ramp_sample",
                    shading::ramp_sample,
                    shading::ramp_sample::quad,
                    shading::ramp_sample::ir,
                ),
                (
                    "ramp_sample_level",
                    shading::ramp_sample_level,
                    shading::ramp_sample_level::quad,
                    shading::ramp_sample_level::ir,
                ),
                (
                    "paper::ramp_sample",
                    paper::ramp_sample,
                    paper::ramp_sample::quad,
                    paper::ramp_sample::ir,
                ),
                (
                    "paper::ramp_sample_level",
                    paper::ramp_sample_level,
                    paper::ramp_sample_level::quad,
                    paper::ramp_sample_level::ir,
                ),
            ];
            for (name, scalar, quad, ir) in forms {
                let cpu: Vec<f32> = ends.iter().map(|&x| scalar(&ramp, &sampler, x)).collect();
                let cpu_quad: Vec<f32> = fours(&ends)
                    .iter()
                    .flat_map(|q| <[f32; 4]>::from(quad(&ramp, &sampler, F32xN(*q))))
                    .take(ends.len())
                    .collect();
                let gpu: Option<(Vec<f32>, Vec<f32>)> = eval.as_ref().map(|e| {
                    let inputs: Vec<(f32,)> = ends.iter().map(|&x| (x,)).collect();
                    let quads: Vec<[(f32,); 4]> = fours(&inputs);
                    let call = || e.call(ir).texture(&ramp).sampler(sampler);
                    let run: Vec<f32> = call().run(&inputs).expect("the ramp runs");
                    let lanes: Vec<[f32; 4]> = call().run_quads(&quads).expect("the ramp runs");
                    (run, lanes.into_iter().flatten().take(ends.len()).collect())
                });
                let stable = !name.starts_with("paper");
                let nearest = sampler.filter == Filter::Nearest;
                let repeat = sampler.address_u == AddressMode::Repeat;
                let mut off = Vec::new();
                for (i, &x) in ends.iter().enumerate() {
                    let mut all = vec![("cpu", cpu[i]), ("cpu quad", cpu_quad[i])];
                    if let Some((run, lanes)) = &gpu {
                        all.push(("gpu", run[i]));
                        all.push(("gpu quad", lanes[i]));
                    }
                    let disagree = all.iter().any(|(_, v)| !((v - cpu[i]).abs() <= TEXEL_TOL));
                    if stable {
                        // The default reads the ends on every form, whatever the address
                        // mode with nearest filtering, and with clamping when linear.
                        for (form, v) in &all {
                            assert!((0.0..=1.0).contains(v), "{name} {label} {x}: {form} {v}");
                            let expected = if !(x > 0.0) {
                                Some(first)
                            } else if x >= 1.0 {
                                Some(last)
                            } else {
                                None
                            };
                            if let (Some(e), true) = (expected, nearest || !repeat) {
                                assert!(
                                    (v - e).abs() <= TEXEL_TOL,
                                    "{name} {label} n.l = {x}: {form} {v}, not {e}"
                                );
                            }
                        }
                        // Linear filtering with repeat blends the two ends at 0 and 1
                        // (documented): the forms agree there within the filter's
                        // weights, 2^-4 of the end texels' difference (Vulkan's
                        // minimum sub-texel precision).
                        let tol = if nearest {
                            TEXEL_TOL
                        } else {
                            (last - first) / 16.0
                        };
                        assert!(
                            all.iter().all(|(_, v)| (v - cpu[i]).abs() <= tol),
                            "{name} {label} n.l = {x}: {all:?}"
                        );
                    } else if disagree || !all.iter().all(|(_, v)| v.is_finite()) {
                        off.push(format!("n.l = {x}: {all:?}"));
                    }
                }
                if !stable {
                    if nearest && repeat {
                        // n.l = 1 wraps to the first texel, the darkest step for a
                        // fully lit face, on the CPU and the GPU alike.
                        assert_eq!(cpu[2], first, "{name} {label}");
                    }
                    if !off.is_empty() && name == "paper::ramp_sample_level" {
                        println!("{name}, {label}: the forms disagree at {}", off.join("; "));
                    }
                }
            }
        }
    }
    // On llvmpipe the chapter's lookup at NaN or infinite n.l reads other texels than
    // the CPU's sampler does.
    if let Some(e) = &eval {
        if on_llvmpipe(e) {
            let ramp = Texture2d::from_fn(3, 1, ColorSpace::Linear, |x, _| {
                let v = [10u8, 128, 250][x as usize];
                [v, v, v, 255]
            })
            .expect("ramp");
            let sampler = Sampler::nearest_clamp();
            let inputs = [(NAN,), (INF,)];
            let gpu: Vec<f32> = e
                .call(paper::ramp_sample_level::ir)
                .texture(&ramp)
                .sampler(sampler)
                .run(&inputs)
                .expect("the ramp runs");
            let cpu = inputs.map(|(x,)| paper::ramp_sample_level(&ramp, &sampler, x));
            println!("paper ramp at NaN and +Inf, nearest clamp: cpu {cpu:?}, gpu {gpu:?}");
            assert_ne!(
                gpu[1], cpu[1],
                "+Inf: llvmpipe reads the first texel, the CPU the last"
            );
        }
    }
}

// ---- quads across a cell boundary ------------------------------------------------------

#[test]
fn quads_across_a_cell_boundary_keep_a_defined_edge() {
    // One cell per unit (rate 1), so every step below is exact: a quad of pixels 2^-10
    // either side of the cell corner at (1, 1), and quads across the edge x = 1. The
    // distance field folds at the boundary, so lanes on either side have equal distances
    // and the chapter's width `length(ddx(dist) - ddy(dist))` collapses: at the corner
    // it is exactly 0 in every lane, on every target.
    let a = 2f32.powi(-10);
    let corner = |dot: f32| {
        [(-a, -a), (a, -a), (-a, a), (a, a)]
            .map(|(dx, dy)| (1.0f32, dot, Vec2::new(1.0 + dx, 1.0 + dy)))
    };
    let across = |y: f32, dot: f32| {
        [(-a, 0.0), (a, 0.0), (-a, a), (a, a)]
            .map(|(dx, dy)| (1.0f32, dot, Vec2::new(1.0 + dx, y + dy)))
    };
    // A dot whose radius is the corner lanes' distance exactly: 0.5 * dot == dist.
    let dist = (2.0 * (0.5 - a) * (0.5 - a)).sqrt();
    let dots = [0.8f32, 1.0, 1.5, 2.0 * dist, 2.0 * dist.next_up()];
    let mut quads = Vec::new();
    for &dot in &dots {
        quads.push(corner(dot));
        for y in [0.25f32, 0.5, 0.5 + a / 2.0, 0.9] {
            quads.push(across(y, dot));
        }
    }
    let flat: Vec<(f32, f32, Vec2)> = quads.iter().map(|q| q[0]).collect();
    let chapter = forms!(wrap::chapter_parts, (rate: f32, dot: f32, uv: Vec2) -> Vec3, flat.clone(), quads.clone());
    let parts = forms!(wrap::stable_parts, (rate: f32, dot: f32, uv: Vec2) -> Vec3, flat.clone(), quads.clone());
    for (q, quad) in quads.iter().enumerate().filter(|(q, _)| q % 5 == 0) {
        let widths = |r: &[Vec3; 4]| r.map(|p| p.y);
        assert_eq!(
            widths(&chapter.quad[q]),
            [0.0; 4],
            "chapter width at the corner {quad:?}"
        );
        if let Some(gpu) = &chapter.gpu_quad {
            assert_eq!(
                widths(&gpu[q]),
                [0.0; 4],
                "GPU: chapter width at the corner {quad:?}"
            );
        }
        assert!(widths(&parts.quad[q])
            .iter()
            .all(|&w| w == shading::MIN_WIDTH));
    }

    let stable = forms!(shading::halftone, (rate: f32, dot: f32, uv: Vec2) -> f32, flat.clone(), quads.clone());
    stable
        .assert_within(0.0, 1.0)
        .assert_agree(false, |_| HALFTONE_TOL);
    let chapter_ht = forms!(paper::halftone, (rate: f32, dot: f32, uv: Vec2) -> f32, flat.clone(), quads.clone());
    chapter_ht.assert_within(0.0, 1.0);
    // The corner quad whose radius is its distance: the chapter computes
    // smoothstep(d, d, d), 0 / 0 before the clamp (undefined in GLSL, SPIR-V and MSL;
    // what the CPU and llvmpipe give is printed); the default gives the edge's midpoint,
    // 0.5, on every form (t = w / 2w exactly).
    let q = 15;
    println!(
        "corner quad with radius = distance: chapter cpu {:?} gpu {:?}; default cpu {:?} gpu {:?}",
        chapter_ht.quad[q],
        chapter_ht.gpu_quad.as_ref().map(|g| g[q]),
        stable.quad[q],
        stable.gpu_quad.as_ref().map(|g| g[q])
    );
    assert_eq!(stable.quad[q], [0.5; 4]);
    if let Some(gpu) = &stable.gpu_quad {
        assert!(gpu[q].iter().all(|v| (v - 0.5).abs() <= HALFTONE_TOL));
    }
    assert!(chapter_ht.quad[q].iter().all(|&v| v == 0.0 || v == 1.0));
}

#[test]
fn the_halftone_steps_match_the_functions() {
    // The probes `chapter_parts` and `stable_parts` are the functions' first steps: the
    // chapter's smoothstep and the default's coverage of their outputs are the
    // functions' results, bit for bit, on both CPU forms, so what the tests above
    // measure with them is what the functions compute.
    let quads: Vec<[(f32, f32, Vec2); 4]> = draw(
        "halftone steps",
        256,
        (
            1.0f32..100.0,
            0.0f32..1.5,
            -2.0f32..2.0,
            -2.0f32..2.0,
            0.0f32..0.01,
        ),
    )
    .into_iter()
    .map(|(rate, dot, x, y, step)| {
        [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]
            .map(|(dx, dy)| (rate, dot, Vec2::new(x + dx * step, y + dy * step)))
    })
    .collect();
    for quad in &quads {
        let lanes = |i: usize| Lanes::<f32>::from(quad.map(|a| if i == 0 { a.0 } else { a.1 }));
        let uv = Lanes::<Vec2>::from(quad.map(|a| a.2));
        let chapter: [Vec3; 4] = wrap::chapter_parts::quad(lanes(0), lanes(1), uv).into();
        let stable: [Vec3; 4] = wrap::stable_parts::quad(lanes(0), lanes(1), uv).into();
        let paper_ht: [f32; 4] = paper::halftone::quad(lanes(0), lanes(1), uv).into();
        let stable_ht: [f32; 4] = shading::halftone::quad(lanes(0), lanes(1), uv).into();
        for lane in 0..4 {
            let [d, w, r] = chapter[lane].to_array();
            assert_eq!(
                smoothstep(d - w, d + w, r).to_bits(),
                paper_ht[lane].to_bits()
            );
            let [d, w, r] = stable[lane].to_array();
            let gated = if quad[lane].0 > 0.0 && quad[lane].1 > 0.0 {
                saturate((r - d) / w + 0.5)
            } else {
                0.0
            };
            assert_eq!(gated.to_bits(), stable_ht[lane].to_bits());
        }
        let (rate, u) = (quad[0].0, quad[0].2.x);
        let phase = wrap::stable_phase(rate, u);
        let cells = (u.abs() * rate).clamp(0.0, shading::MAX_CELLS);
        assert_eq!(phase, cells - cells.floor());
    }
}

/// `gamma_convert`'s tolerance: `pow` inherited from `exp2(y * log2(x))`
/// (tests/src/accuracy.rs, from the WGSL accuracy table) at the clamped base, the
/// largest over the channels; 0 where the base clamps to 0 (both sides give 0).
fn gamma_tol(&(c,): &(Vec3,)) -> f32 {
    c.to_array()
        .iter()
        .map(|&x| {
            let base = if x >= MIN_NORMAL { x.min(1.0) } else { 0.0 };
            if base == 0.0 {
                0.0
            } else {
                Approx::exact(base).pow(Approx::constant(1.0 / 2.2)).bound() as f32
            }
        })
        .fold(0.0, f32::max)
}

// ---- never NaN or Inf, over random inputs ---------------------------------------------

/// Inputs per function and form (at least 10 000).
const N: usize = 10_240;

/// Any f32 that breaks arithmetic or is ordinary: NaN (several payloads), ±Inf, ±0,
/// subnormals, the largest and smallest normals, huge and tiny magnitudes, random bit
/// patterns, and plain values in [-2, 2].
fn nasty() -> BoxedStrategy<f32> {
    let specials = vec![
        NAN,
        -NAN,
        f32::from_bits(0x7f80_0001),
        INF,
        -INF,
        0.0,
        -0.0,
        SUB,
        -SUB,
        f32::from_bits(1),
        MIN_NORMAL,
        -MIN_NORMAL,
        f32::MAX,
        f32::MIN,
        1e30,
        -1e30,
        1e-30,
        0.5,
        1.0,
        -1.0,
        shading::ONE_BELOW,
    ];
    prop_oneof![
        3 => prop::sample::select(specials),
        3 => any::<u32>().prop_map(f32::from_bits),
        2 => -2.0f32..2.0,
        2 => (any::<bool>(), -149.0f64..128.0).prop_map(|(neg, e)| {
            let m = 2f64.powf(e) as f32;
            if neg { -m } else { m }
        }),
    ]
    .boxed()
}

fn nasty_vec2() -> BoxedStrategy<Vec2> {
    (nasty(), nasty())
        .prop_map(|(x, y)| Vec2::new(x, y))
        .boxed()
}

fn nasty_vec3() -> BoxedStrategy<Vec3> {
    (nasty(), nasty(), nasty())
        .prop_map(|(x, y, z)| Vec3::new(x, y, z))
        .boxed()
}

/// Quads of nasty lanes: unrelated, equal, or nearby (a pixel step from one nasty value).
fn nasty_quads<A: Clone + Debug + 'static>(
    name: &str,
    base: BoxedStrategy<A>,
    near: impl Fn(&A, usize) -> A + 'static,
) -> Vec<[A; 4]> {
    let near = std::sync::Arc::new(near);
    let near_quad = {
        let near = near.clone();
        base.clone()
            .prop_map(move |a| std::array::from_fn(|lane| near(&a, lane)))
    };
    let strategy = prop_oneof![
        4 => prop::array::uniform4(base.clone()),
        2 => base.prop_map(|a| [a.clone(), a.clone(), a.clone(), a]),
        4 => near_quad,
    ];
    draw(name, N / 4, strategy)
}

#[test]
fn the_defaults_never_return_nan_or_inf_over_random_inputs() {
    let n = || N;
    let offset = |lane: usize| Vec2::new((lane % 2) as f32, (lane / 2) as f32) / 1080.0;
    let ht_base = (nasty(), nasty(), nasty_vec2()).boxed();
    let ht_quads = nasty_quads(
        "halftone",
        ht_base.clone(),
        move |&(r, d, uv): &(f32, f32, Vec2), lane| (r, d, uv + offset(lane)),
    );
    forms!(shading::halftone, (rate: f32, dot: f32, uv: Vec2) -> f32, draw("halftone", n(), ht_base), ht_quads)
        .assert_within(0.0, 1.0);
    let sh_base = (
        (nasty(), nasty(), nasty(), nasty()).prop_map(|(x, y, z, w)| Vec4::new(x, y, z, w)),
        nasty(),
        nasty(),
        nasty(),
    )
        .boxed();
    let sh_quads = nasty_quads(
        "screen_halftone",
        sh_base.clone(),
        move |&(s, a, r, d): &(Vec4, f32, f32, f32), lane| {
            let o = offset(lane) * 2.0;
            (s + Vec4::new(o.x, -o.y, 0.0, 0.0), a, r, d)
        },
    );
    forms!(shading::screen_halftone, (screen: Vec4, angle: f32, rate: f32, dot: f32) -> f32, draw("screen_halftone", n(), sh_base), sh_quads)
        .assert_within(0.0, 1.0);
    forms!(shading::softlight_channel, (blend: f32, base: f32) -> f32, draw("softlight_channel", n(), (nasty(), nasty())))
        .assert_within(0.0, 1.0);
    forms!(shading::softlight, (blend: Vec3, base: Vec3) -> Vec3, draw("softlight", n(), (nasty_vec3(), nasty_vec3())))
        .assert_within(0.0, 1.0);
    let limit = 0.5 + 1.5 * shading::MAX_UV;
    forms!(shading::rotate_uv, (uv: Vec2, angle: f32) -> Vec2, draw("rotate_uv", n(), (nasty_vec2(), nasty())))
        .assert_within(-limit, limit);
    forms!(shading::outline_width, (thickness: f32, scale: f32, min_offset: f32, max_offset: f32) -> f32,
        draw("outline_width", n(), (nasty(), nasty(), nasty(), nasty())))
        .assert_within(-f32::MAX, f32::MAX);
    forms!(shading::camera_fade, (dist: f32, min_fade: f32, max_fade: f32) -> f32, draw("camera_fade", n(), (nasty(), nasty(), nasty())))
        .assert_within(0.0, 1.0);
    forms!(shading::gamma_convert, (c: Vec3) -> Vec3, draw("gamma_convert", n(), nasty_vec3().prop_map(|c| (c,))))
        .assert_within(0.0, 1.0);
    forms!(shading::ramp_coordinate, (n_dot_l: f32) -> f32, draw("ramp_coordinate", n(), nasty().prop_map(|x| (x,))))
        .assert_within(0.0, shading::ONE_BELOW);
    // The helpers of toon_core::dsl::stable, with the bounds `sanitize` expects
    // (finite, low <= if_nan <= high).
    let bounds =
        (nasty(), -1e30f32..1e30, -1e30f32..1e30, 0.0f32..=1.0).prop_map(|(x, a, b, t)| {
            let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
            (x, lo, hi, lo + (hi - lo) * t)
        });
    let sanitized = forms!(sanitize, (x: f32, low: f32, high: f32, if_nan: f32) -> f32, draw("sanitize", n(), bounds));
    for (form, (_, lo, hi, _), r) in sanitized.each() {
        assert!(
            r.is_finite() && lo <= r && r <= hi,
            "{form} sanitize -> {r} outside [{lo}, {hi}]"
        );
    }
    let ordered =
        (nasty(), -1e30f32..1e30, -1e30f32..1e30).prop_map(|(x, a, b)| (x, a.min(b), a.max(b)));
    let clamped = forms!(clamp_stable, (x: f32, low: f32, high: f32) -> f32, draw("clamp_stable", n(), ordered));
    for (form, (_, lo, hi), r) in clamped.each() {
        assert!(
            r.is_finite() && lo <= r && r <= hi,
            "{form} clamp_stable -> {r} outside [{lo}, {hi}]"
        );
    }
    forms!(saturate_stable, (x: f32) -> f32, draw("saturate_stable", n(), nasty().prop_map(|x| (x,))))
        .assert_within(0.0, 1.0);
    forms!(saturate_stable_vec3, (v: Vec3) -> Vec3, draw("saturate_stable_vec3", n(), nasty_vec3().prop_map(|v| (v,))))
        .assert_within(0.0, 1.0);
    forms!(smoothstep_stable, (low: f32, high: f32, x: f32) -> f32, draw("smoothstep_stable", n(), (nasty(), nasty(), nasty())))
        .assert_within(0.0, 1.0);
    forms!(length_stable, (v: Vec3) -> f32, draw("length_stable", n(), nasty_vec3().prop_map(|v| (v,))))
        .assert_within(0.0, f32::MAX);
    forms!(normalize_stable, (v: Vec3) -> Vec3, draw("normalize_stable", n(), nasty_vec3().prop_map(|v| (v,))))
        .assert_within(-1.0, 1.0);

    // The ramp lookups need a texture and a sampler, and so their own loop.
    let ramp = Texture2d::from_fn(16, 1, ColorSpace::Linear, |x, _| {
        let v = (x * 16) as u8;
        [v, v, v, 255]
    })
    .expect("ramp");
    let inputs: Vec<(f32,)> = draw("ramp_sample", n(), nasty().prop_map(|x| (x,)));
    let quads = fours(&inputs);
    let eval = evaluator();
    for sampler in [
        Sampler::nearest_clamp(),
        Sampler::nearest_repeat(),
        Sampler::linear_clamp(),
        Sampler::linear_repeat(),
    ] {
        let mut all: Vec<f32> = inputs
            .iter()
            .map(|&(x,)| shading::ramp_sample(&ramp, &sampler, x))
            .collect();
        all.extend(
            inputs
                .iter()
                .map(|&(x,)| shading::ramp_sample_level(&ramp, &sampler, x)),
        );
        for q in &quads {
            let lanes = Lanes::<f32>::from(q.map(|a| a.0));
            all.extend(<[f32; 4]>::from(shading::ramp_sample::quad(
                &ramp, &sampler, lanes,
            )));
            all.extend(<[f32; 4]>::from(shading::ramp_sample_level::quad(
                &ramp, &sampler, lanes,
            )));
        }
        if let Some(e) = &eval {
            for ir in [shading::ramp_sample::ir, shading::ramp_sample_level::ir] {
                let call = || e.call(ir).texture(&ramp).sampler(sampler);
                all.extend(call().run::<_, f32>(&inputs).expect("the ramp runs"));
                all.extend(
                    call()
                        .run_quads::<_, f32>(&quads)
                        .expect("the ramp runs")
                        .into_iter()
                        .flatten(),
                );
            }
        }
        assert!(all.len() >= 4 * N);
        assert!(
            all.iter().all(|v| (0.0..=1.0).contains(v)),
            "ramp lookups through {sampler:?} left [0, 1]"
        );
    }
}
