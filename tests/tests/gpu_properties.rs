//! Every intrinsic and every function of `toon_core::shading` (the `paper` and
//! `variants` forms and the halftone's parts included) on the GPU against both CPU forms — the function itself and its `quad` twin — on 10 240 random and special
//! inputs each, with one GPU batch per function and form (`toon_wgpu::eval`).
//!
//! Inputs are drawn by proptest strategies from a `TestRunner` seeded with a hash of the
//! function's name, so every run sees the same inputs; each batch starts with the
//! function's special values (0, -0, ±1, subnormals, large values, the edges of steps,
//! bands and domains) and is filled up with random ones. A quad batch is 2560 quads
//! (10 240 lanes): for functions without derivatives the same inputs, four to a quad;
//! for functions with derivatives, quads of nearby lanes (pixel-sized steps), of
//! unrelated lanes and of four equal lanes.
//!
//! Tolerances come from `toon_tests::accuracy`, which derives a bound per input from the
//! WGSL spec's accuracy table operation by operation (see there for each source); here
//! each function's bound is its formula written with those operations. A difference is
//! accepted when it is within the bound for the input as given, or for the input with
//! its subnormals flushed to zero (which the spec allows, and llvmpipe does).
//!
//! Left out of the domains, where the spec leaves results undefined or without a bound:
//! NaN and infinite inputs everywhere; `sin`, `cos` (and `rotate_uv`'s angle) outside
//! [-pi, pi]; divisions by |y| outside [2^-126, 2^126] (`fmod`'s `y`); `pow` with
//! `x <= 0`; `clamp` with `lo > hi`; `smoothstep` with `lo >= hi` (undefined in SPIR-V,
//! which is what reaches Vulkan); `inverse_sqrt`, `log`, `log2` of values <= 0; `atan2`
//! with both arguments 0; `normalize` of vectors shorter than 2^-40; `tan` within 0.02
//! of its poles.
//!
//! Known differences the bounds allow for, by design:
//! - plain `ddx`/`ddy`/`fwidth` may be coarse on a GPU (the CPU computes fine), and
//!   `_coarse` may be computed fine: both forms are accepted where the spec allows both;
//! - `paper::halftone` (the chapter's form; the default floors the width at
//!   `shading::MIN_WIDTH`) divides by `2 * width`, which is exactly 0 in every scalar
//!   call and in flat quads: WGSL leaves `x / 0` indeterminate, and the comparison
//!   requires the IEEE 754 result (±inf, then clamped), which the CPU and llvmpipe
//!   compute; where the numerator may be 0 as well (0 / 0) the result is indeterminate
//!   and any GPU value in the clamp's range (or NaN) is accepted — such inputs are
//!   counted and printed;
//! - `paper::camera_fade` is `smoothstep` with reversed edges, undefined in SPIR-V; its
//!   bound is the formula's, so it checks that the driver evaluates the formula (the
//!   default puts the edges in order);
//! - `log`, `log2`, `pow` (and `paper::gamma_convert`; the default flushes subnormal
//!   channels to 0 itself) of a subnormal: the GPU may flush it to
//!   0, where GLSL.std.450 (which Vulkan follows) leaves the result undefined, so these
//!   comparisons are indeterminate. llvmpipe returns neither the CPU's value nor -inf
//!   (`log2(3e-45)` is -127 there, -148.3 on the CPU; `pow(1e-45, 1 / 2.2)` is 4.19e-18,
//!   4.09e-21 on the CPU). The random inputs of these functions are normal, so such
//!   comparisons stay few (at most 5% of a function's are allowed);
//! - `screen_halftone` rotates before taking the cell phase, and the spec's absolute
//!   2^-11 bound on `sin`/`cos` moves the phase by up to `rate * 2^-11` cells: pixels
//!   that close to a cell edge are indeterminate, so its random inputs keep to 20 cells
//!   per screen, where they stay under 5%.
//!
//! - the hard edges (`variants::screen_halftone_step`, `halftone_step_2x2`, 4x, 16x):
//!   where a sample's distance is within the errors of the radius, either side may give
//!   0 or 1, so such comparisons are indeterminate (counted; one of 20 480 for 16x).
//!
//! Seen on llvmpipe and accepted by the bounds: `_coarse` derivatives computed fine;
//! `%` off by |y| where `x / y` is within its error of an integer (`30999.998 %
//! -999.99994` is 0 on the GPU, 999.99988 exactly); bilinear weights quantised to 8 bits.

use std::fmt::Debug;
use std::sync::Arc;

use proptest::prelude::*;
use proptest::strategy::ValueTree;
use toon_core::dsl::intrinsics::TABLE;
use toon_core::dsl::*;
use toon_core::shading;
use toon_tests::accuracy::{self, ulp, Approx};
use toon_tests::quads::{runner, Components, Unzip};
use toon_wgpu::eval::{EvalStage, Evaluator, GpuArgs, ShaderFn};

/// Inputs per function and form (a multiple of 4, so the scalar inputs fill quads).
const N: usize = 10_240;

// ---- one #[shader] wrapper per intrinsic, with concrete types ----------------------

mod wrap {
    use toon_core::dsl::*;

    // A vector comparison's mask, made visible: 1 where the component compares true.
    #[shader]
    pub fn less_than_vec3(a: Vec3, b: Vec3) -> Vec3 {
        select(Vec3::ZERO, Vec3::ONE, less_than(a, b))
    }
    #[shader]
    pub fn less_than_equal_vec3(a: Vec3, b: Vec3) -> Vec3 {
        select(Vec3::ZERO, Vec3::ONE, less_than_equal(a, b))
    }
    #[shader]
    pub fn greater_than_vec3(a: Vec3, b: Vec3) -> Vec3 {
        select(Vec3::ZERO, Vec3::ONE, greater_than(a, b))
    }
    #[shader]
    pub fn greater_than_equal_vec3(a: Vec3, b: Vec3) -> Vec3 {
        select(Vec3::ZERO, Vec3::ONE, greater_than_equal(a, b))
    }
    #[shader]
    pub fn abs_f32(x: f32) -> f32 {
        abs(x)
    }
    #[shader]
    pub fn sign_f32(x: f32) -> f32 {
        sign(x)
    }
    #[shader]
    pub fn floor_f32(x: f32) -> f32 {
        floor(x)
    }
    #[shader]
    pub fn ceil_f32(x: f32) -> f32 {
        ceil(x)
    }
    #[shader]
    pub fn fract_f32(x: f32) -> f32 {
        fract(x)
    }
    #[shader]
    pub fn trunc_f32(x: f32) -> f32 {
        trunc(x)
    }
    #[shader]
    pub fn round_f32(x: f32) -> f32 {
        round(x)
    }
    #[shader]
    pub fn fmod_f32(x: f32, y: f32) -> f32 {
        fmod(x, y)
    }
    #[shader]
    pub fn min_f32(a: f32, b: f32) -> f32 {
        min(a, b)
    }
    #[shader]
    pub fn max_f32(a: f32, b: f32) -> f32 {
        max(a, b)
    }
    #[shader]
    pub fn clamp_f32(x: f32, lo: f32, hi: f32) -> f32 {
        clamp(x, lo, hi)
    }
    #[shader]
    pub fn saturate_f32(x: f32) -> f32 {
        saturate(x)
    }
    #[shader]
    pub fn mix_f32(a: f32, b: f32, t: f32) -> f32 {
        mix(a, b, t)
    }
    #[shader]
    pub fn step_f32(edge: f32, x: f32) -> f32 {
        step(edge, x)
    }
    #[shader]
    pub fn smoothstep_f32(lo: f32, hi: f32, x: f32) -> f32 {
        smoothstep(lo, hi, x)
    }
    #[shader]
    pub fn sqrt_f32(x: f32) -> f32 {
        sqrt(x)
    }
    #[shader]
    pub fn inverse_sqrt_f32(x: f32) -> f32 {
        inverse_sqrt(x)
    }
    #[shader]
    pub fn pow_f32(x: f32, y: f32) -> f32 {
        pow(x, y)
    }
    #[shader]
    pub fn exp_f32(x: f32) -> f32 {
        exp(x)
    }
    #[shader]
    pub fn exp2_f32(x: f32) -> f32 {
        exp2(x)
    }
    #[shader]
    pub fn log_f32(x: f32) -> f32 {
        log(x)
    }
    #[shader]
    pub fn log2_f32(x: f32) -> f32 {
        log2(x)
    }
    #[shader]
    pub fn sin_f32(x: f32) -> f32 {
        sin(x)
    }
    #[shader]
    pub fn cos_f32(x: f32) -> f32 {
        cos(x)
    }
    #[shader]
    pub fn tan_f32(x: f32) -> f32 {
        tan(x)
    }
    #[shader]
    pub fn atan2_f32(y: f32, x: f32) -> f32 {
        atan2(y, x)
    }
    #[shader]
    pub fn length_vec3(v: Vec3) -> f32 {
        length(v)
    }
    #[shader]
    pub fn distance_vec3(a: Vec3, b: Vec3) -> f32 {
        distance(a, b)
    }
    #[shader]
    pub fn dot_vec3(a: Vec3, b: Vec3) -> f32 {
        dot(a, b)
    }
    #[shader]
    pub fn cross_vec3(a: Vec3, b: Vec3) -> Vec3 {
        cross(a, b)
    }
    #[shader]
    pub fn normalize_vec3(v: Vec3) -> Vec3 {
        normalize(v)
    }
    #[shader]
    pub fn reflect_vec3(e1: Vec3, e2: Vec3) -> Vec3 {
        reflect(e1, e2)
    }
    #[shader]
    pub fn select_f32(f: f32, t: f32, cond: bool) -> f32 {
        select(f, t, cond)
    }
    #[shader]
    pub fn ddx_f32(x: f32) -> f32 {
        ddx(x)
    }
    #[shader]
    pub fn ddy_f32(x: f32) -> f32 {
        ddy(x)
    }
    #[shader]
    pub fn fwidth_f32(x: f32) -> f32 {
        fwidth(x)
    }
    #[shader]
    pub fn ddx_fine_f32(x: f32) -> f32 {
        ddx_fine(x)
    }
    #[shader]
    pub fn ddy_fine_f32(x: f32) -> f32 {
        ddy_fine(x)
    }
    #[shader]
    pub fn fwidth_fine_f32(x: f32) -> f32 {
        fwidth_fine(x)
    }
    #[shader]
    pub fn ddx_coarse_f32(x: f32) -> f32 {
        ddx_coarse(x)
    }
    #[shader]
    pub fn ddy_coarse_f32(x: f32) -> f32 {
        ddy_coarse(x)
    }
    #[shader]
    pub fn fwidth_coarse_f32(x: f32) -> f32 {
        fwidth_coarse(x)
    }
    #[shader]
    pub fn vec2_f32(x: f32, y: f32) -> Vec2 {
        vec2(x, y)
    }
    #[shader]
    pub fn vec3_f32(x: f32, y: f32, z: f32) -> Vec3 {
        vec3(x, y, z)
    }
    #[shader]
    pub fn vec4_f32(x: f32, y: f32, z: f32, w: f32) -> Vec4 {
        vec4(x, y, z, w)
    }
    #[shader]
    pub fn vec2_splat_f32(x: f32) -> Vec2 {
        vec2_splat(x)
    }
    #[shader]
    pub fn vec3_splat_f32(x: f32) -> Vec3 {
        vec3_splat(x)
    }
    #[shader]
    pub fn vec4_splat_f32(x: f32) -> Vec4 {
        vec4_splat(x)
    }
    #[shader]
    pub fn sample_vec2(t: &Texture2d, s: &Sampler, uv: Vec2) -> Vec4 {
        sample(t, s, uv)
    }
    #[shader]
    pub fn sample_level_vec2(t: &Texture2d, s: &Sampler, uv: Vec2) -> Vec4 {
        sample_level(t, s, uv, 0.0)
    }
}

// ---- values and comparison --------------------------------------------------------

/// Per lane: the bound of each result component, for each result the GPU may give (one
/// candidate usually; more where the spec allows several, e.g. fine or coarse).
type Bound<A> = Arc<dyn Fn(&[A; 4], usize) -> Vec<Vec<Approx>> + Send + Sync>;

/// A bound that depends on the lane's own input only.
fn lanewise<A: 'static>(f: impl Fn(&A) -> Vec<Approx> + Send + Sync + 'static) -> Bound<A> {
    Arc::new(move |quad: &[A; 4], lane| vec![f(&quad[lane])])
}

/// `args` with every subnormal f32 replaced by a zero of the same sign.
fn flush<A: GpuArgs>(args: &A) -> A {
    let mut words = Vec::new();
    args.write(&mut words);
    let mut at = 0;
    for ty in A::types() {
        for word in &mut words[at..at + ty.words()] {
            if ty.is_float() && f32::from_bits(*word).is_subnormal() {
                *word &= 0x8000_0000;
            }
        }
        at += ty.words();
    }
    A::read(&words)
}

/// What one function's comparison found.
#[derive(Default)]
struct Report {
    scalar: usize,
    lanes: usize,
    max_abs: f64,
    max_ulps: f64,
    max_ratio: f64,
    /// The input, GPU and CPU values of the largest difference.
    worst: String,
    indeterminate: usize,
    compared: usize,
    failures: Vec<String>,
    failed: usize,
}

impl Report {
    /// Compares one GPU result with one CPU result of the same input.
    fn compare<A: GpuArgs + Debug, R: Components>(
        &mut self,
        form: &str,
        quad: &[A; 4],
        lane: usize,
        bound: &Bound<A>,
        gpu: &R,
        cpu: &R,
    ) {
        let primary = bound(quad, lane);
        let flushed_quad = quad.map(|a| flush(&a));
        let mut candidates = primary.clone();
        if flushed_quad.iter().zip(quad).any(|(f, a)| !same_bits(f, a)) {
            candidates.extend(bound(&flushed_quad, lane));
        }
        let (g, c) = (gpu.components(), cpu.components());
        for k in 0..g.len() {
            self.compared += 1;
            let (gk, ck) = (f64::from(g[k]), f64::from(c[k]));
            if g[k].to_bits() == c[k].to_bits() || gk == ck {
                continue;
            }
            // The GPU may be near any candidate, the CPU is near the exact value of the
            // input as given: GPU - CPU may deviate from the candidate's offset to that
            // value by the two bounds together.
            let reference = &primary[0][k];
            let diff = (gk - ck).abs();
            let (deviation, tolerance) = candidates
                .iter()
                .map(|cand| {
                    let offset = if cand[k].v == reference.v {
                        0.0
                    } else {
                        cand[k].v - reference.v
                    };
                    ((gk - ck - offset).abs(), cand[k].gpu + reference.cpu)
                })
                .filter(|(d, t)| !d.is_nan() && !t.is_nan())
                .min_by(|a, b| (a.0 - a.1).total_cmp(&(b.0 - b.1)))
                .unwrap_or((f64::INFINITY, 0.0));
            let indeterminate = candidates.iter().any(|cand| cand[k].indeterminate);
            if indeterminate && g[k].is_nan() {
                self.indeterminate += 1;
                continue;
            }
            if deviation <= tolerance {
                if indeterminate {
                    self.indeterminate += 1;
                } else {
                    let scale = gk.abs().max(ck.abs()).max(accuracy::MIN_NORMAL);
                    if diff > self.max_abs {
                        self.worst = format!(
                            "{form} {:?} lane {lane}: GPU {gk:e}, CPU {ck:e}, bound {tolerance:e}",
                            quad[lane]
                        );
                    }
                    self.max_abs = self.max_abs.max(diff);
                    self.max_ulps = self.max_ulps.max(diff / ulp(scale));
                    if tolerance > 0.0 {
                        self.max_ratio = self.max_ratio.max(deviation / tolerance);
                    }
                }
                continue;
            }
            self.failed += 1;
            if self.failures.len() < 8 {
                self.failures.push(format!(
                    "{form}: input {:?}, lane {lane}, component {k}: GPU {:e} ({:#010x}), \
                     CPU {:e} ({:#010x}), |GPU - CPU| = {diff:e}, beyond the nearest \
                     candidate by {deviation:e} > bound {tolerance:e}",
                    if form == "quad" {
                        format!("{quad:?}")
                    } else {
                        format!("{:?}", quad[lane])
                    },
                    g[k],
                    g[k].to_bits(),
                    c[k],
                    c[k].to_bits(),
                ));
            }
        }
    }
}

fn same_bits<A: GpuArgs>(a: &A, b: &A) -> bool {
    let (mut x, mut y) = (Vec::new(), Vec::new());
    a.write(&mut x);
    b.write(&mut y);
    x == y
}

// ---- cases ------------------------------------------------------------------------

/// A quad twin over a quad of argument tuples.
type QuadTwin<A, R> = Box<dyn Fn(&[A; 4]) -> [R; 4]>;

/// One function under test: its GPU form, its two CPU forms, its bound and its inputs.
struct Case<A, R> {
    name: &'static str,
    function: ShaderFn,
    scalar: Box<dyn Fn(&A) -> R>,
    quad: QuadTwin<A, R>,
    bound: Bound<A>,
    inputs: Vec<A>,
    /// Quads for functions with derivatives; the others run the inputs four to a quad.
    quads: Vec<[A; 4]>,
    texture: Option<(Arc<Texture2d>, Sampler)>,
}

/// A case with its types erased, so all can sit in one list.
trait Check {
    fn name(&self) -> &'static str;
    fn check(&self, eval: &Evaluator) -> Report;
}

impl<A: GpuArgs + Debug + 'static, R: Components + 'static> Check for Case<A, R> {
    fn name(&self) -> &'static str {
        self.name
    }

    fn check(&self, eval: &Evaluator) -> Report {
        let mut call = eval.call(self.function);
        if let Some((texture, sampler)) = &self.texture {
            call = call.texture(texture).sampler(*sampler);
        }
        let mut report = Report::default();
        let gpu: Vec<R> = call
            .run(&self.inputs)
            .unwrap_or_else(|e| panic!("{}: {e}", self.name));
        for (input, g) in self.inputs.iter().zip(&gpu) {
            let cpu = (self.scalar)(input);
            report.compare("scalar", &[*input; 4], 0, &self.bound, g, &cpu);
        }
        report.scalar = self.inputs.len();

        let stage = call.stage().expect("the function builds");
        let (quads, gpu_quads): (Vec<[A; 4]>, Vec<[R; 4]>) = if stage == EvalStage::Fragment {
            assert!(
                !self.quads.is_empty(),
                "{}: fragment-only, needs quads",
                self.name
            );
            let gpu = call
                .run_quads(&self.quads)
                .unwrap_or_else(|e| panic!("{}: {e}", self.name));
            (self.quads.clone(), gpu)
        } else {
            let quads = self
                .inputs
                .chunks_exact(4)
                .map(|c| [c[0], c[1], c[2], c[3]])
                .collect();
            let gpu = gpu
                .chunks_exact(4)
                .map(|c| [c[0], c[1], c[2], c[3]])
                .collect();
            (quads, gpu)
        };
        for (quad, g) in quads.iter().zip(&gpu_quads) {
            let cpu = (self.quad)(quad);
            for lane in 0..4 {
                report.compare("quad", quad, lane, &self.bound, &g[lane], &cpu[lane]);
            }
        }
        report.lanes = quads.len() * 4;
        report
    }
}

/// A case for a function of value parameters only.
macro_rules! case {
    ($name:literal, $f:path, ($($arg:ident: $t:ty),*) -> $r:ty, $inputs:expr, $bound:expr) => {
        case!($name, $f, ($($arg: $t),*) -> $r, $inputs, Vec::new(), $bound)
    };
    ($name:literal, $f:path, ($($arg:ident: $t:ty),*) -> $r:ty, $inputs:expr, $quads:expr, $bound:expr) => {{
        use $f as function;
        Box::new(Case::<($($t,)*), $r> {
            name: $name,
            function: function::ir,
            scalar: Box::new(|&($($arg,)*): &($($t,)*)| function($($arg),*)),
            quad: Box::new(|quad: &[($($t,)*); 4]| {
                let ($($arg,)*) = Unzip::unzip(quad);
                function::quad($(Lanes::<$t>::from($arg)),*).into()
            }),
            bound: $bound,
            inputs: $inputs,
            quads: $quads,
            texture: None,
        }) as Box<dyn Check>
    }};
}

// ---- inputs -----------------------------------------------------------------------

/// `specials` (every combination the caller listed), then random values of `strategy`
/// up to `N`.
fn inputs<A: Debug>(name: &str, specials: Vec<A>, strategy: impl Strategy<Value = A>) -> Vec<A> {
    let mut runner = runner(name);
    let mut all: Vec<A> = specials.into_iter().take(N / 2).collect();
    while all.len() < N {
        let tree = strategy.new_tree(&mut runner).expect("the strategy draws");
        all.push(tree.current());
    }
    all
}

/// The special values shared by all float domains, as far as they lie in [lo, hi].
fn specials(lo: f32, hi: f32) -> Vec<f32> {
    let sub = f32::from_bits(0x0040_0000); // a subnormal, 2^-127
    let tiny = f32::from_bits(1); // the smallest subnormal
    [
        0.0,
        -0.0,
        1.0,
        -1.0,
        0.5,
        -0.5,
        2.0,
        -2.0,
        sub,
        -sub,
        tiny,
        -tiny,
        f32::MIN_POSITIVE,
        -f32::MIN_POSITIVE,
        1e-30,
        -1e-30,
        1e30,
        -1e30,
        f32::MAX,
        f32::MIN,
        lo,
        hi,
        lo.next_up(),
        hi.next_down(),
    ]
    .into_iter()
    .filter(|x| (lo..=hi).contains(x))
    .collect()
}

/// Floats in [lo, hi]: uniform, log-uniform in magnitude (down to the subnormals, so
/// small values are common) and the shared specials.
fn float(lo: f32, hi: f32) -> BoxedStrategy<f32> {
    float_from(lo, hi, -149.0)
}

/// As [`float`], but the random values are normal (subnormals only among the specials),
/// for functions whose result the spec leaves undefined at 0, where a subnormal may be
/// flushed: those comparisons are indeterminate, and must stay few.
fn float_normal(lo: f32, hi: f32) -> BoxedStrategy<f32> {
    float_from(lo, hi, -126.0)
}

fn float_from(lo: f32, hi: f32, bottom: f64) -> BoxedStrategy<f32> {
    let top = f64::from(lo.abs().max(hi.abs())).log2().min(128.0);
    let log_uniform = (any::<bool>(), bottom..top, any::<u32>()).prop_map(move |(neg, e, m)| {
        let magnitude = 2f64.powf(e) * (1.0 + f64::from(m) / f64::from(u32::MAX));
        let x = if neg { -magnitude } else { magnitude } as f32;
        x.clamp(lo, hi)
    });
    prop_oneof![
        5 => lo..=hi,
        3 => log_uniform,
        2 => prop::sample::select(specials(lo, hi)),
    ]
    .boxed()
}

/// Any finite float, from its bits (every exponent equally likely) and the specials.
fn any_finite() -> BoxedStrategy<f32> {
    prop_oneof![
        6 => any::<u32>().prop_map(|b| {
            let x = f32::from_bits(b);
            if x.is_finite() { x } else { f32::from_bits(b & 0xbfff_ffff) }
        }),
        2 => float(-1e4, 1e4),
        2 => prop::sample::select(specials(f32::MIN, f32::MAX)),
    ]
    .boxed()
}

fn vec3_in(lo: f32, hi: f32) -> BoxedStrategy<Vec3> {
    (float(lo, hi), float(lo, hi), float(lo, hi))
        .prop_map(|(x, y, z)| Vec3::new(x, y, z))
        .boxed()
}

/// Every pair of the listed values.
fn pairs(values: &[f32]) -> Vec<(f32, f32)> {
    values
        .iter()
        .flat_map(|&a| values.iter().map(move |&b| (a, b)))
        .collect()
}

/// Quads of one float argument: nearby lanes (steps of up to a few ULP to pixel-sized
/// fractions), unrelated lanes, and four equal lanes.
fn float_quads(name: &str, base: BoxedStrategy<f32>) -> Vec<[(f32,); 4]> {
    let near = (
        base.clone(),
        -1.0f32..1.0,
        -1.0f32..1.0,
        -1.0f32..1.0,
        0u8..3,
    )
        .prop_map(|(x, a, b, c, scale)| {
            let step = match scale {
                0 => ulp(f64::from(x)) as f32 * 4.0,
                1 => x.abs().max(1e-3) * 1e-3,
                _ => 1.0,
            };
            [x, x + a * step, x + b * step, x + c * step].map(|v| (v,))
        });
    let unrelated = prop::array::uniform4(base.clone()).prop_map(|l| l.map(|v| (v,)));
    let flat = base.prop_map(|x| [(x,); 4]);
    let strategy = prop_oneof![5 => near, 3 => unrelated, 2 => flat];
    let mut runner = runner(&format!("{name} quads"));
    let mut quads = vec![
        [(0.0,), (1.0,), (-1.0,), (2.0,)],
        [(1.0,), (1.0,), (1.0,), (1.0,)],
        [(f32::from_bits(1),), (0.0,), (-0.0,), (f32::MIN_POSITIVE,)],
    ];
    while quads.len() < N / 4 {
        quads.push(strategy.new_tree(&mut runner).expect("draw").current());
    }
    quads
}

// ---- bounds -----------------------------------------------------------------------

fn e(x: f32) -> Approx {
    Approx::exact(x)
}

fn c(x: f64) -> Approx {
    Approx::constant(x)
}

fn exactly(v: f64) -> Vec<Approx> {
    vec![Approx {
        v,
        gpu: 0.0,
        cpu: 0.0,
        indeterminate: false,
    }]
}

fn wgsl_sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

fn v3(v: Vec3) -> [Approx; 3] {
    [e(v.x), e(v.y), e(v.z)]
}

/// WGSL's `%`: inherited from `x - y * trunc(x / y)`. The exact value is the exact
/// remainder (f64's `%` is exact); the bound is the formula's, where the error of
/// `x / y` may move `trunc` by one, and the result by |y|.
fn fmod_bound(x: f32, y: f32) -> Approx {
    let q = e(x).div(e(y)).stepwise(f64::trunc);
    let formula = e(x).sub(e(y).mul(q));
    Approx {
        v: f64::from(x) % f64::from(y),
        ..formula
    }
}

/// A derivative's candidates: which lanes each lane differences, fine and coarse.
#[derive(Clone, Copy, PartialEq)]
enum Form {
    Fine,
    Coarse,
}

fn ddx_of(lanes: &[Approx; 4], lane: usize, form: Form) -> Approx {
    let row = if form == Form::Fine { lane / 2 } else { 0 };
    lanes[2 * row + 1].sub(lanes[2 * row])
}

fn ddy_of(lanes: &[Approx; 4], lane: usize, form: Form) -> Approx {
    let column = if form == Form::Fine { lane % 2 } else { 0 };
    lanes[column + 2].sub(lanes[column])
}

/// Four equal lanes run the same instructions on the same values: their differences
/// are exactly 0 on both sides, whatever the errors of the values.
fn equal_lanes<A: GpuArgs>(quad: &[A; 4]) -> bool {
    quad.iter().all(|a| same_bits(a, &quad[0]))
}

fn derivative_bound(
    forms: &'static [Form],
    f: fn(&[Approx; 4], usize, Form) -> Approx,
) -> Bound<(f32,)> {
    Arc::new(move |quad: &[(f32,); 4], lane| {
        let lanes = quad.map(|(x,)| e(x));
        forms
            .iter()
            .map(|&form| vec![f(&lanes, lane, form)])
            .collect()
    })
}

fn fwidth_of(lanes: &[Approx; 4], lane: usize, form: Form) -> Approx {
    ddx_of(lanes, lane, form)
        .abs()
        .add(ddy_of(lanes, lane, form).abs())
}

/// Bilinear or nearest filtering of a linear RGBA8 texture at `uv`, per channel.
///
/// Vulkan guarantees at least 4 bits of sub-texel precision (`subTexelPrecisionBits`),
/// so the GPU's filter position, and with it the weights, may be off by 2^-4 of a texel:
/// for nearest filtering any texel within 2^-4 of `u * width` may be chosen, for linear
/// filtering the result may move by 2^-4 times the texel differences along each axis.
/// The unorm8 texels themselves convert within 1 ULP (GPU) and 0.5 ULP (CPU, one
/// division), and the filter's arithmetic is taken as 4 ULP of 1 on each side.
fn texture_bound(texture: &Texture2d, sampler: &Sampler, uv: Vec2) -> Vec<Approx> {
    const DELTA: f64 = 1.0 / 16.0;
    let (w, h) = (texture.width() as i64, texture.height() as i64);
    let wrap = |i: i64, size: i64, mode: AddressMode| match mode {
        AddressMode::Repeat => i.rem_euclid(size),
        AddressMode::ClampToEdge => i.clamp(0, size - 1),
    };
    let u = f64::from(uv.x) * w as f64;
    let v = f64::from(uv.y) * h as f64;
    let texel = |x: i64, y: i64| {
        let x = wrap(x, w, sampler.address_u) as u32;
        let y = wrap(y, h, sampler.address_v) as u32;
        texture.texel(x, y).to_array().map(f64::from)
    };
    let conversion = |t: f64| ulp(t);
    (0..4)
        .map(|k| match sampler.filter {
            Filter::Nearest => {
                let (x, y) = (u.floor() as i64, v.floor() as i64);
                let primary = texel(x, y)[k];
                let mut spread: f64 = 0.0;
                for xs in [(u - DELTA).floor() as i64, (u + DELTA).floor() as i64] {
                    for ys in [(v - DELTA).floor() as i64, (v + DELTA).floor() as i64] {
                        spread = spread.max((texel(xs, ys)[k] - primary).abs());
                    }
                }
                Approx {
                    v: primary,
                    gpu: spread + conversion(primary),
                    cpu: 0.5 * conversion(primary),
                    indeterminate: false,
                }
            }
            Filter::Linear => {
                let (s, t) = (u - 0.5, v - 0.5);
                let (x0, y0) = (s.floor() as i64, t.floor() as i64);
                let (a, b) = (s - s.floor(), t - t.floor());
                let t00 = texel(x0, y0)[k];
                let t10 = texel(x0 + 1, y0)[k];
                let t01 = texel(x0, y0 + 1)[k];
                let t11 = texel(x0 + 1, y0 + 1)[k];
                let value =
                    (1.0 - b) * ((1.0 - a) * t00 + a * t10) + b * ((1.0 - a) * t01 + a * t11);
                let horizontal = (t10 - t00).abs().max((t11 - t01).abs());
                let vertical = (t01 - t00).abs().max((t11 - t10).abs());
                let arithmetic = 4.0 * ulp(1.0);
                Approx {
                    v: value,
                    gpu: DELTA * (horizontal + vertical) + arithmetic + conversion(value),
                    cpu: arithmetic + conversion(value) + 1e-6 * (horizontal + vertical),
                    indeterminate: false,
                }
            }
        })
        .collect()
}

/// A texture with a gradient and hard edges, linear RGBA8.
fn test_texture(width: u32, height: u32) -> Arc<Texture2d> {
    Arc::new(
        Texture2d::from_fn(width, height, ColorSpace::Linear, |x, y| {
            let r = (x * 255 / (width - 1).max(1)) as u8;
            let g = if (x + y) % 2 == 0 { 255 } else { 0 };
            let b = ((x * 37 + y * 91) % 256) as u8;
            [r, g, b, (y * 255 / (height - 1).max(1)) as u8]
        })
        .expect("test texture"),
    )
}

/// One of `halftone`'s lanes, as the function computes it: the distance to the cell
/// centre and the radius (in cells for the stable form, in `uv` units for the
/// chapter's).
fn halftone_parts(rate: f32, dot_size: f32, uv: Vec2, stable: bool) -> (Approx, Approx) {
    halftone_parts_at(rate, dot_size, [e(uv.x), e(uv.y)], stable)
}

/// [`halftone_parts`] at a position that is itself computed (and so carries a bound).
fn halftone_parts_at(rate: f32, dot_size: f32, uv: [Approx; 2], stable: bool) -> (Approx, Approx) {
    if stable {
        // fract(|u| * rate) - 0.5: one rounded product, an exact x - floor(x) (which the
        // step function models where the product's error reaches an integer), an
        // exact subtraction of 0.5.
        let phase = |u: Approx| {
            let p = u.abs().mul(e(rate));
            p.sub(p.stepwise(f64::floor)).sub(c(0.5))
        };
        let dist = accuracy::length(&[phase(uv[0]), phase(uv[1])]);
        let dot = dot_size.clamp(0.0, shading::MAX_DOT_SIZE);
        return (dist, c(0.5).mul(e(dot)));
    }
    let size = c(1.0).div(e(rate));
    let center = size.mul(c(0.5));
    let local = |u: Approx| {
        let a = u.abs();
        let q = a.div(size).stepwise(f64::trunc);
        a.sub(size.mul(q))
    };
    let dx = local(uv[0]).sub(center);
    let dy = local(uv[1]).sub(center);
    let dist = accuracy::length(&[dx, dy]);
    (dist, center.mul(e(dot_size)))
}

type HalftoneArgs = (f32, f32, Vec2);

/// Which halftone edge a bound is for.
#[derive(Clone, Copy, PartialEq)]
enum Edge {
    /// The default: the coverage `saturate((radius - dist) / width + 0.5)` over the
    /// gradient length.
    Coverage,
    /// `saturate(smoothstep(dist ± width, radius))` over the chapter's `length(ddx -
    /// ddy)`, the width floored (`variants::screen_halftone_difference`).
    Difference,
    /// The same over the gradient length (`variants::screen_halftone_gradient`).
    Gradient,
    /// The same over `fwidth` (`variants::screen_halftone_fwidth`).
    Fwidth,
    /// The chapter's literal form: `smoothstep` over `length(ddx - ddy)`, no floor.
    Paper,
}

impl Edge {
    fn stable(self) -> bool {
        self != Edge::Paper
    }
}

/// `halftone`'s bound: the lanes' distances, the width from them (fine or coarse, as
/// plain derivatives may be either; exactly 0 for equal lanes; at least `MIN_WIDTH` in
/// the stable forms), then the edge ([`Edge`]); the stable forms are exactly 0 for a
/// rate or dot size that is not positive.
fn halftone_bound(quad: &[HalftoneArgs; 4], lane: usize, edge: Edge) -> Vec<Vec<Approx>> {
    let (rate, dot, _) = quad[lane];
    if edge.stable() && !(rate > 0.0 && dot > 0.0) {
        return vec![exactly(0.0)];
    }
    let parts = quad.map(|(rate, dot, uv)| halftone_parts(rate, dot, uv, edge.stable()));
    halftone_bound_of(parts, equal_lanes(quad), lane, edge)
}

type ScreenHalftoneArgs = (Vec4, f32, f32, f32);

/// `halftone_uv`'s bound: the normalized screen position `xy / w * 0.5 + 0.5`, then its
/// rotation about (0.5, 0.5) (as [`rotate_uv_bound`] composes it; the stable form
/// takes `cos` and `sin` of the reduced angle).
fn halftone_uv_bound(screen: Vec4, angle: f32, stable: bool) -> [Approx; 2] {
    let normalized = |v: f32| e(v).div(e(screen.w)).mul(c(0.5)).add(c(0.5));
    let (px, py) = (
        normalized(screen.x).sub(c(0.5)),
        normalized(screen.y).sub(c(0.5)),
    );
    let angle = if stable { reduced_angle(angle) } else { angle };
    let (co, si) = (e(angle).cos(), e(angle).sin());
    [
        co.mul(px).sub(si.mul(py)).add(c(0.5)),
        si.mul(px).add(co.mul(py)).add(c(0.5)),
    ]
}

/// `screen_halftone`'s bound (and its forms'): [`halftone_uv_bound`] per lane, then
/// [`halftone_bound`]'s steps.
fn screen_halftone_bound(
    quad: &[ScreenHalftoneArgs; 4],
    lane: usize,
    edge: Edge,
) -> Vec<Vec<Approx>> {
    let (_, _, rate, dot) = quad[lane];
    if edge.stable() && !(rate > 0.0 && dot > 0.0) {
        return vec![exactly(0.0)];
    }
    let parts = quad.map(|(screen, angle, rate, dot)| {
        halftone_parts_at(
            rate,
            dot,
            halftone_uv_bound(screen, angle, edge.stable()),
            edge.stable(),
        )
    });
    halftone_bound_of(parts, equal_lanes(quad), lane, edge)
}

/// The width and edge of `halftone` from each lane's distance and radius.
fn halftone_bound_of(
    parts: [(Approx, Approx); 4],
    flat: bool,
    lane: usize,
    edge: Edge,
) -> Vec<Vec<Approx>> {
    let dist = parts.map(|p| p.0);
    let (own_dist, radius) = parts[lane];
    let widths: Vec<Approx> = if flat {
        vec![Approx {
            v: 0.0,
            gpu: 0.0,
            cpu: 0.0,
            indeterminate: false,
        }]
    } else {
        [Form::Fine, Form::Coarse]
            .iter()
            .map(|&form| {
                let (dx, dy) = (ddx_of(&dist, lane, form), ddy_of(&dist, lane, form));
                match edge {
                    // sqrt(dx * dx + dy * dy) on both sides.
                    Edge::Coverage | Edge::Gradient => accuracy::length(&[dx, dy]),
                    Edge::Fwidth => dx.abs().add(dy.abs()),
                    Edge::Difference | Edge::Paper => {
                        let d = dx.sub(dy);
                        // `length` of a scalar: |d| on the CPU, inherited from
                        // sqrt(d * d) on the GPU.
                        let gpu = accuracy::length(&[d]);
                        Approx {
                            gpu: gpu.gpu,
                            ..d.abs()
                        }
                    }
                }
            })
            .collect()
    };
    widths
        .into_iter()
        .map(|width| {
            if edge == Edge::Paper {
                return vec![accuracy::smoothstep(
                    own_dist.sub(width),
                    own_dist.add(width),
                    radius,
                )];
            }
            let width = width.max(c(f64::from(shading::MIN_WIDTH)));
            let h = if edge == Edge::Coverage {
                radius.sub(own_dist).div(width).add(c(0.5))
            } else {
                accuracy::smoothstep(own_dist.sub(width), own_dist.add(width), radius)
            };
            vec![h.clamp(0.0, 1.0)]
        })
        .collect()
}

/// `step(edge, x)`, 1 where `x >= edge`: exact where the two are farther apart than
/// their errors on either side; otherwise 0 or 1 on either side (0.5 ± 0.5), and
/// indeterminate, so such comparisons are counted.
fn step_bound(edge: Approx, x: Approx) -> Approx {
    let gap = x.v - edge.v;
    let reach = (x.gpu + edge.gpu).max(x.cpu + edge.cpu);
    if x.indeterminate || edge.indeterminate || (reach > 0.0 && gap.abs() <= reach) {
        return Approx {
            v: 0.5,
            gpu: 0.5,
            cpu: 0.5,
            indeterminate: true,
        };
    }
    exactly(if gap >= 0.0 { 1.0 } else { 0.0 })[0]
}

/// `halftone_step_2x2`'s bound: the mean of the hard edge at `uv ± du_dx * h ± du_dy *
/// h`, `h = spacing / 2`, each position's cell distance as the default computes it.
fn step_2x2_bound(
    rate: f32,
    radius: Approx,
    uv: [Approx; 2],
    du_dx: [Approx; 2],
    du_dy: [Approx; 2],
    spacing: Approx,
) -> Approx {
    let h = spacing.mul(c(0.5));
    let at = |sx: f64, sy: f64| {
        let offset = |k: usize| {
            let x = du_dx[k].mul(h);
            let y = du_dy[k].mul(h);
            let p = if sx < 0.0 { uv[k].sub(x) } else { uv[k].add(x) };
            if sy < 0.0 {
                p.sub(y)
            } else {
                p.add(y)
            }
        };
        // The radius is an argument here, so only the distance part is used.
        let (dist, _) = halftone_parts_at(rate, 0.0, [offset(0), offset(1)], true);
        step_bound(dist, radius)
    };
    at(-1.0, -1.0)
        .add(at(1.0, -1.0))
        .add(at(-1.0, 1.0))
        .add(at(1.0, 1.0))
        .mul(c(0.25))
}

/// `screen_halftone_4x` (`samples` 4) and `_16x` (16): the pattern coordinates'
/// derivatives per lane (fine or coarse), then one or four [`step_2x2_bound`]s.
fn supersampled_bound(
    quad: &[ScreenHalftoneArgs; 4],
    lane: usize,
    samples: u32,
) -> Vec<Vec<Approx>> {
    let (_, _, rate, dot) = quad[lane];
    if !(rate > 0.0 && dot > 0.0) {
        return vec![exactly(0.0)];
    }
    let radius = e(dot.clamp(0.0, shading::MAX_DOT_SIZE)).mul(c(0.5));
    let uv = quad.map(|(screen, angle, _, _)| halftone_uv_bound(screen, angle, true));
    let component = |k: usize| uv.map(|p| p[k]);
    let forms: &[Form] = if equal_lanes(quad) {
        &[Form::Fine]
    } else {
        &[Form::Fine, Form::Coarse]
    };
    forms
        .iter()
        .map(|&form| {
            let d = |f: fn(&[Approx; 4], usize, Form) -> Approx| {
                [0, 1].map(|k| {
                    if equal_lanes(quad) {
                        exactly(0.0)[0]
                    } else {
                        f(&component(k), lane, form)
                    }
                })
            };
            let (dx, dy) = (d(ddx_of), d(ddy_of));
            let own = uv[lane];
            let h = if samples == 4 {
                step_2x2_bound(rate, radius, own, dx, dy, c(0.5))
            } else {
                let shifted = |sx: f64, sy: f64| {
                    [0, 1].map(|k| {
                        let x = dx[k].mul(c(0.25));
                        let y = dy[k].mul(c(0.25));
                        let p = if sx < 0.0 {
                            own[k].sub(x)
                        } else {
                            own[k].add(x)
                        };
                        if sy < 0.0 {
                            p.sub(y)
                        } else {
                            p.add(y)
                        }
                    })
                };
                [(-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0)]
                    .map(|(sx, sy)| step_2x2_bound(rate, radius, shifted(sx, sy), dx, dy, c(0.25)))
                    .into_iter()
                    .reduce(Approx::add)
                    .expect("four grids")
                    .mul(c(0.25))
            };
            vec![h]
        })
        .collect()
}

/// The stable `rotate_uv`'s reduced angle, computed as every target computes it: the
/// product is correctly rounded, `fract` and the subtraction are exact, and so is the
/// result on both sides (no multiply-add can fuse: no product is added to).
fn reduced_angle(angle: f32) -> f32 {
    let turns = angle * (1.0 / std::f32::consts::TAU);
    let turns = turns - turns.floor();
    let turns = if turns > 0.5 { turns - 1.0 } else { turns };
    turns * std::f32::consts::TAU
}

/// `saturate_stable` as the DSL writes it (exact on both sides).
fn saturate_stable_model(x: f32) -> f32 {
    if x >= f32::MIN_POSITIVE {
        x.min(1.0)
    } else {
        0.0
    }
}

/// `ramp_coordinate` as the DSL writes it (exact on both sides).
fn ramp_coordinate(x: f32) -> f32 {
    if x > 0.0 {
        x.min(shading::ONE_BELOW)
    } else {
        0.0
    }
}

/// One channel of the stable `gamma_convert`: `min(pow(saturate_stable(x), 1 / 2.2),
/// 1)`, where `pow(0, y)` is 0 on both sides.
fn gamma_channel_bound(x: f32) -> Approx {
    let base = saturate_stable_model(x);
    if base == 0.0 {
        return exactly(0.0)[0];
    }
    e(base).pow(c(f64::from(1.0f32 / 2.2))).min(c(1.0))
}

/// `variants::srgb_encode_channel`: `12.92 x` up to 0.0031308 (the comparison is
/// exact on both sides), `1.055 pow(x, 1 / 2.4) - 0.055` above, the exponent a
/// literal both sides round to the same f32.
fn srgb_channel_bound(x: f32) -> Approx {
    if x <= 0.0031308 {
        return c(12.92).mul(e(x));
    }
    c(1.055)
        .mul(e(x).pow(c(f64::from(1.0f32 / 2.4))))
        .sub(c(0.055))
}

/// Which soft-light formula a bound is for.
#[derive(Clone, Copy, PartialEq)]
enum Form3 {
    /// The default: operands through `saturate_stable`, result saturated.
    Stable,
    /// The chapter's printed sign, operands as given.
    Paper,
}

fn softlight_channel_bound(blend: f32, base: f32, form: Form3) -> Approx {
    let (blend, base) = match form {
        Form3::Stable => (saturate_stable_model(blend), saturate_stable_model(base)),
        Form3::Paper => (blend, base),
    };
    let (b, a) = (e(blend), e(base));
    let two = c(2.0);
    let one = c(1.0);
    let r = if blend <= 0.5 {
        let first = two.mul(a).mul(b);
        let second = a.mul(a).mul(one.sub(two.mul(b)));
        if form == Form3::Paper {
            first.sub(second)
        } else {
            first.add(second)
        }
    } else {
        two.mul(a)
            .mul(one.sub(b))
            .add(a.sqrt().mul(two.mul(b).sub(one)))
    };
    match form {
        Form3::Stable => r.clamp(0.0, 1.0),
        Form3::Paper => r,
    }
}

/// `rotate_uv`'s bound; the stable form takes `cos` and `sin` of the reduced angle.
fn rotate_uv_bound(uv: Vec2, angle: f32, stable: bool) -> Vec<Approx> {
    let angle = if stable { reduced_angle(angle) } else { angle };
    let (co, si) = (e(angle).cos(), e(angle).sin());
    let (px, py) = (e(uv.x).sub(c(0.5)), e(uv.y).sub(c(0.5)));
    vec![
        co.mul(px).sub(si.mul(py)).add(c(0.5)),
        si.mul(px).add(co.mul(py)).add(c(0.5)),
    ]
}

// ---- the lists ----------------------------------------------------------------------

const PI_BELOW: f32 = 3.141_592_5; // the largest f32 below pi

/// Vector pairs that put each comparison on its edge: equal components, ±0, neighbours.
fn compare_specials() -> Vec<(Vec3, Vec3)> {
    let one_up = 1.0f32.next_up();
    vec![
        (Vec3::new(0.0, -0.0, 1.0), Vec3::new(-0.0, 0.0, 1.0)),
        (Vec3::new(1.0, one_up, -1.0), Vec3::new(one_up, 1.0, -1.0)),
        (Vec3::new(0.5, -2.0, 3.0), Vec3::splat(0.5)),
        (
            Vec3::new(-f32::MAX, f32::MAX, 0.0),
            Vec3::new(f32::MAX, -f32::MAX, f32::from_bits(1)),
        ),
    ]
}

/// The exact mask `cmp` gives per component, as 0 and 1.
fn mask(a: Vec3, b: Vec3, cmp: impl Fn(f32, f32) -> bool) -> Vec<Approx> {
    a.to_array()
        .iter()
        .zip(b.to_array())
        .map(|(&x, y)| e(if cmp(x, y) { 1.0 } else { 0.0 }))
        .collect()
}

fn intrinsic_cases() -> Vec<Box<dyn Check>> {
    let fin = any_finite;
    let unit = [
        0.0f32,
        -0.0,
        0.5,
        -0.5,
        1.0,
        -1.0,
        1.5,
        -1.5,
        2.5,
        -2.5,
        0.49999997,
        8388607.5,
        8388608.0,
        -8388609.0,
        1e20,
        f32::from_bits(1),
    ];
    let x1 = |name: &str, specials: &[f32], s: BoxedStrategy<f32>| -> Vec<(f32,)> {
        inputs(
            name,
            specials.iter().map(|&x| (x,)).collect(),
            s.prop_map(|x| (x,)),
        )
    };
    let edges = [
        0.0f32,
        -0.0,
        1.0,
        -1.0,
        0.5,
        2.0,
        1e-30,
        f32::from_bits(1),
        1e30,
    ];
    let ordered = |(a, b): (f32, f32)| if a <= b { (a, b) } else { (b, a) };
    let tex = test_texture(8, 8);
    let ramp_uv = (float(-1.5, 2.5), float(-1.5, 2.5)).prop_map(|(x, y)| (Vec2::new(x, y),));
    let uv_specials: Vec<(Vec2,)> = pairs(&[0.0, 0.5, 1.0, 0.0625, 0.125, 1.0 / 16.0 + 1e-7, -0.5])
        .into_iter()
        .map(|(x, y)| (Vec2::new(x, y),))
        .collect();
    let uv_quads = |name: &str| -> Vec<[(Vec2,); 4]> {
        let mut runner = runner(name);
        let strategy =
            (float(-1.5, 2.5), float(-1.5, 2.5), 0.0f32..0.05).prop_map(|(x, y, step)| {
                [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]
                    .map(|(dx, dy)| (Vec2::new(x + dx * step, y + dy * step),))
            });
        (0..N / 4)
            .map(|_| strategy.new_tree(&mut runner).expect("draw").current())
            .collect()
    };
    let sample_case =
        |name: &'static str, function: ShaderFn, sampler: Sampler, level: bool| -> Box<dyn Check> {
            let (t1, t2, t3) = (tex.clone(), tex.clone(), tex.clone());
            Box::new(Case::<(Vec2,), Vec4> {
                name,
                function,
                scalar: if level {
                    Box::new(move |&(uv,)| wrap::sample_level_vec2(&t1, &sampler, uv))
                } else {
                    Box::new(move |&(uv,)| wrap::sample_vec2(&t1, &sampler, uv))
                },
                quad: if level {
                    Box::new(move |q| {
                        wrap::sample_level_vec2::quad(
                            &t2,
                            &sampler,
                            Lanes::<Vec2>::from(q.map(|a| a.0)),
                        )
                        .into()
                    })
                } else {
                    Box::new(move |q| {
                        wrap::sample_vec2::quad(&t2, &sampler, Lanes::<Vec2>::from(q.map(|a| a.0)))
                            .into()
                    })
                },
                bound: lanewise(move |&(uv,)| texture_bound(&t3, &sampler, uv)),
                inputs: inputs(name, uv_specials.clone(), ramp_uv.clone()),
                quads: uv_quads(name),
                texture: Some((tex.clone(), sampler)),
            })
        };
    // The first form is the CPU's: fine for plain and `_fine` derivatives, coarse for
    // `_coarse`.
    static FINE_OR_COARSE: &[Form] = &[Form::Fine, Form::Coarse];
    static COARSE_OR_FINE: &[Form] = &[Form::Coarse, Form::Fine];
    static FINE: &[Form] = &[Form::Fine];
    let deriv = float(-1e4, 1e4);
    vec![
        case!("abs", wrap::abs_f32, (x: f32) -> f32, x1("abs", &unit, fin()), lanewise(|&(x,)| vec![e(x).abs()])),
        case!("sign", wrap::sign_f32, (x: f32) -> f32, x1("sign", &unit, fin()), lanewise(|&(x,)| exactly(wgsl_sign(f64::from(x))))),
        case!("floor", wrap::floor_f32, (x: f32) -> f32, x1("floor", &unit, fin()), lanewise(|&(x,)| exactly(f64::from(x).floor()))),
        case!("ceil", wrap::ceil_f32, (x: f32) -> f32, x1("ceil", &unit, fin()), lanewise(|&(x,)| exactly(f64::from(x).ceil()))),
        // fract: inherited from x - floor(x).
        case!("fract", wrap::fract_f32, (x: f32) -> f32, x1("fract", &unit, fin()), lanewise(|&(x,)| vec![e(x).sub(e(x).stepwise(f64::floor))])),
        case!("trunc", wrap::trunc_f32, (x: f32) -> f32, x1("trunc", &unit, fin()), lanewise(|&(x,)| exactly(f64::from(x).trunc()))),
        case!("round", wrap::round_f32, (x: f32) -> f32, x1("round", &unit, fin()), lanewise(|&(x,)| exactly(f64::from(x).round_ties_even()))),
        case!("fmod", wrap::fmod_f32, (x: f32, y: f32) -> f32,
            inputs("fmod",
                pairs(&[0.0, -0.0, 1.0, -1.0, 3.0, -3.0, 0.1, 7.5, 1e6, -1e6, 2.5, f32::from_bits(1)])
                    .into_iter()
                    .filter(|&(_, y)| y.abs() >= 0.1)
                    .collect(),
                (float(-1e6, 1e6), float(0.001, 1000.0), any::<bool>(), -50i32..50, any::<bool>())
                    .prop_map(|(x, y, neg, k, multiple)| {
                        let y = if neg { -y } else { y };
                        // Exact multiples of y put x / y on an integer, trunc's step.
                        if multiple { (k as f32 * y, y) } else { (x, y) }
                    })),
            lanewise(|&(x, y)| vec![fmod_bound(x, y)])),
        case!("min", wrap::min_f32, (a: f32, b: f32) -> f32, inputs("min", pairs(&edges), (fin(), fin())), lanewise(|&(a, b)| vec![e(a).min(e(b))])),
        case!("max", wrap::max_f32, (a: f32, b: f32) -> f32, inputs("max", pairs(&edges), (fin(), fin())), lanewise(|&(a, b)| vec![e(a).max(e(b))])),
        case!("clamp", wrap::clamp_f32, (x: f32, lo: f32, hi: f32) -> f32,
            inputs("clamp",
                [(-1.0, 0.0, 1.0), (0.0, 0.0, 1.0), (1.0, 0.0, 1.0), (2.0, 0.0, 1.0), (0.5, 0.5, 0.5), (-0.0, 0.0, 0.0)].to_vec(),
                (fin(), fin(), fin()).prop_map(move |(x, a, b)| { let (lo, hi) = ordered((a, b)); (x, lo, hi) })),
            lanewise(|&(x, lo, hi)| vec![e(x).clamp(f64::from(lo), f64::from(hi))])),
        case!("saturate", wrap::saturate_f32, (x: f32) -> f32, x1("saturate", &unit, fin()), lanewise(|&(x,)| vec![e(x).clamp(0.0, 1.0)])),
        // mix: inherited from a * (1 - t) + b * t.
        case!("mix", wrap::mix_f32, (a: f32, b: f32, t: f32) -> f32,
            inputs("mix", pairs(&[0.0, 1.0, -1.0, 0.5, 1e6]).into_iter().flat_map(|(a, b)| [0.0, 0.5, 1.0].map(|t| (a, b, t))).collect(),
                (float(-1e6, 1e6), float(-1e6, 1e6), float(-2.0, 3.0))),
            lanewise(|&(a, b, t)| vec![e(a).mul(c(1.0).sub(e(t))).add(e(b).mul(e(t)))])),
        case!("step", wrap::step_f32, (edge: f32, x: f32) -> f32,
            inputs("step", pairs(&edges), (fin(), fin(), any::<bool>()).prop_map(|(a, b, equal)| if equal { (a, a) } else { (a, b) })),
            lanewise(|&(edge, x)| exactly(if edge <= x { 1.0 } else { 0.0 }))),
        case!("smoothstep", wrap::smoothstep_f32, (lo: f32, hi: f32, x: f32) -> f32,
            inputs("smoothstep",
                [(0.0, 1.0, 0.0), (0.0, 1.0, 1.0), (0.0, 1.0, 0.5), (0.0, 1.0, -1.0), (0.0, 1.0, 2.0), (-1.0, 1.0, 0.0), (0.25, 0.75, 0.25f32.next_up())].to_vec(),
                (float(-1e4, 1e4), float(-1e4, 1e4), float(-1e4, 1e4), 0u8..4)
                    .prop_filter_map("distinct edges", |(a, b, x, near)| {
                        let (lo, hi) = ordered((a, b));
                        let x = match near { 0 => lo, 1 => hi, 2 => lo + (hi - lo) * 0.5, _ => x };
                        (lo < hi).then_some((lo, hi, x))
                    })),
            lanewise(|&(lo, hi, x)| vec![accuracy::smoothstep(e(lo), e(hi), e(x))])),
        case!("sqrt", wrap::sqrt_f32, (x: f32) -> f32, x1("sqrt", &[0.0, 1.0, 4.0, 2.0, f32::MAX, f32::MIN_POSITIVE, f32::from_bits(1)], float(0.0, f32::MAX)), lanewise(|&(x,)| vec![e(x).sqrt()])),
        case!("inverse_sqrt", wrap::inverse_sqrt_f32, (x: f32) -> f32, x1("inverse_sqrt", &[1.0, 4.0, 2.0, f32::MAX, f32::MIN_POSITIVE, f32::from_bits(1)], float(f32::MIN_POSITIVE, f32::MAX)), lanewise(|&(x,)| vec![e(x).inverse_sqrt()])),
        case!("pow", wrap::pow_f32, (x: f32, y: f32) -> f32,
            inputs("pow",
                pairs(&[1.0, 2.0, 0.5, 10.0, 1.0 / 2.2, 2.2, 0.0, -1.0, 3.0]).into_iter().filter(|&(x, _)| x > 0.0).collect(),
                (float_normal(1e-6, 1e6), float(-10.0, 10.0))),
            lanewise(|&(x, y)| vec![e(x).pow(e(y))])),
        case!("exp", wrap::exp_f32, (x: f32) -> f32, x1("exp", &[0.0, -0.0, 1.0, -1.0, 87.0, -87.0, f32::from_bits(1)], float(-87.0, 88.0)), lanewise(|&(x,)| vec![e(x).exp()])),
        case!("exp2", wrap::exp2_f32, (x: f32) -> f32, x1("exp2", &[0.0, -0.0, 1.0, -1.0, 127.0, -126.0, 0.5, f32::from_bits(1)], float(-126.0, 127.0)), lanewise(|&(x,)| vec![e(x).exp2()])),
        case!("log", wrap::log_f32, (x: f32) -> f32, x1("log", &[0.5, 2.0, 1.0, 0.5f32.next_down(), 2.0f32.next_up(), f32::MAX, f32::MIN_POSITIVE, f32::from_bits(1)], float_normal(f32::MIN_POSITIVE, f32::MAX)), lanewise(|&(x,)| vec![e(x).ln()])),
        case!("log2", wrap::log2_f32, (x: f32) -> f32, x1("log2", &[0.5, 2.0, 1.0, 0.5f32.next_down(), 2.0f32.next_up(), 1024.0, f32::MAX, f32::MIN_POSITIVE, f32::from_bits(1)], float_normal(f32::MIN_POSITIVE, f32::MAX)), lanewise(|&(x,)| vec![e(x).log2()])),
        case!("sin", wrap::sin_f32, (x: f32) -> f32, x1("sin", &[0.0, -0.0, PI_BELOW, -PI_BELOW, std::f32::consts::FRAC_PI_2, f32::from_bits(1)], float(-PI_BELOW, PI_BELOW)), lanewise(|&(x,)| vec![e(x).sin()])),
        case!("cos", wrap::cos_f32, (x: f32) -> f32, x1("cos", &[0.0, -0.0, PI_BELOW, -PI_BELOW, std::f32::consts::FRAC_PI_2, f32::from_bits(1)], float(-PI_BELOW, PI_BELOW)), lanewise(|&(x,)| vec![e(x).cos()])),
        // tan: inherited from sin / cos; kept 0.02 away from the poles at ±pi/2.
        case!("tan", wrap::tan_f32, (x: f32) -> f32, x1("tan", &[0.0, -0.0, 1.0, -1.0, 1.55, -1.55, f32::from_bits(1)], float(-1.55, 1.55)), lanewise(|&(x,)| vec![e(x).tan()])),
        case!("atan2", wrap::atan2_f32, (y: f32, x: f32) -> f32,
            inputs("atan2",
                pairs(&[0.0, -0.0, 1.0, -1.0, 1e6, -1e-6]).into_iter().filter(|&(y, x)| y != 0.0 || x != 0.0).collect(),
                (float(-1e6, 1e6), float(-1e6, 1e6)).prop_filter("not both zero", |&(y, x)| y.abs().max(x.abs()) >= f32::MIN_POSITIVE)),
            lanewise(|&(y, x)| vec![e(y).atan2(e(x))])),
        case!("length", wrap::length_vec3, (v: Vec3) -> f32,
            inputs("length", vec![(Vec3::ZERO,), (Vec3::X,), (Vec3::splat(-1.0),), (Vec3::new(1e15, 0.0, -1e15),), (Vec3::splat(f32::from_bits(1)),)], vec3_in(-1e15, 1e15).prop_map(|v| (v,))),
            lanewise(|&(v,)| vec![accuracy::length(&v3(v))])),
        case!("distance", wrap::distance_vec3, (a: Vec3, b: Vec3) -> f32,
        inputs("distance", vec![(Vec3::ZERO, Vec3::ZERO), (Vec3::X, Vec3::Y), (Vec3::ONE, Vec3::ONE)], (vec3_in(-1e15, 1e15), vec3_in(-1e15, 1e15))),
        lanewise(|&(a, b)| {
            let d: Vec<Approx> = v3(a).iter().zip(v3(b)).map(|(x, y)| x.sub(y)).collect();
            vec![accuracy::length(&d)]
        })),
        case!("dot", wrap::dot_vec3, (a: Vec3, b: Vec3) -> f32,
            inputs("dot", vec![(Vec3::ZERO, Vec3::ONE), (Vec3::X, Vec3::Y), (Vec3::ONE, Vec3::splat(-1.0))], (vec3_in(-1e15, 1e15), vec3_in(-1e15, 1e15))),
            lanewise(|&(a, b)| vec![accuracy::dot(&v3(a), &v3(b))])),
        // cross: inherited from (a.y b.z - a.z b.y, a.z b.x - a.x b.z, a.x b.y - a.y b.x).
        case!("cross", wrap::cross_vec3, (a: Vec3, b: Vec3) -> Vec3,
        inputs("cross", vec![(Vec3::X, Vec3::Y), (Vec3::ONE, Vec3::ONE), (Vec3::ZERO, Vec3::X)], (vec3_in(-1e15, 1e15), vec3_in(-1e15, 1e15))),
        lanewise(|&(a, b)| {
            let (a, b) = (v3(a), v3(b));
            (0..3).map(|i| {
                let (j, k) = ((i + 1) % 3, (i + 2) % 3);
                a[j].mul(b[k]).sub(a[k].mul(b[j]))
            }).collect()
        })),
        // normalize: inherited from v / length(v).
        case!("normalize", wrap::normalize_vec3, (v: Vec3) -> Vec3,
        inputs("normalize", vec![(Vec3::X,), (Vec3::splat(-1.0),), (Vec3::new(1e15, 0.0, -1e15),), (Vec3::new(3.0, 4.0, 0.0),)],
            vec3_in(-1e15, 1e15).prop_filter("not too short", |v| v.abs().max_element() >= 2f32.powi(-40)).prop_map(|v| (v,))),
        lanewise(|&(v,)| {
            let v = v3(v);
            let l = accuracy::length(&v);
            v.iter().map(|x| x.div(l)).collect()
        })),
        // reflect: inherited from e1 - 2 * dot(e2, e1) * e2.
        case!("reflect", wrap::reflect_vec3, (e1: Vec3, e2: Vec3) -> Vec3,
        inputs("reflect", vec![(Vec3::X, Vec3::Y), (Vec3::new(1.0, -1.0, 0.0), Vec3::Y), (Vec3::ONE, Vec3::ZERO)], (vec3_in(-1e6, 1e6), vec3_in(-1e3, 1e3))),
        lanewise(|&(e1, e2)| {
            let (a, n) = (v3(e1), v3(e2));
            let k = c(2.0).mul(accuracy::dot(&n, &a));
            a.iter().zip(n).map(|(x, y)| x.sub(k.mul(y))).collect()
        })),
        // Vector comparisons are exact: ordered, false for NaN, -0 equal to +0.
        case!("less_than", wrap::less_than_vec3, (a: Vec3, b: Vec3) -> Vec3,
            inputs("less_than", compare_specials(), (vec3_in(-4.0, 4.0), vec3_in(-4.0, 4.0))),
            lanewise(|&(a, b)| mask(a, b, |x, y| x < y))),
        case!("less_than_equal", wrap::less_than_equal_vec3, (a: Vec3, b: Vec3) -> Vec3,
            inputs("less_than_equal", compare_specials(), (vec3_in(-4.0, 4.0), vec3_in(-4.0, 4.0))),
            lanewise(|&(a, b)| mask(a, b, |x, y| x <= y))),
        case!("greater_than", wrap::greater_than_vec3, (a: Vec3, b: Vec3) -> Vec3,
            inputs("greater_than", compare_specials(), (vec3_in(-4.0, 4.0), vec3_in(-4.0, 4.0))),
            lanewise(|&(a, b)| mask(a, b, |x, y| x > y))),
        case!("greater_than_equal", wrap::greater_than_equal_vec3, (a: Vec3, b: Vec3) -> Vec3,
            inputs("greater_than_equal", compare_specials(), (vec3_in(-4.0, 4.0), vec3_in(-4.0, 4.0))),
            lanewise(|&(a, b)| mask(a, b, |x, y| x >= y))),
        case!("select", wrap::select_f32, (f: f32, t: f32, cond: bool) -> f32,
            inputs("select", vec![(0.0, 1.0, true), (0.0, 1.0, false), (-0.0, f32::from_bits(1), true)], (fin(), fin(), any::<bool>())),
            lanewise(|&(f, t, cond)| vec![e(if cond { t } else { f })])),
        // Derivatives: a fine derivative is the lane difference (Vulkan's definition of
        // dPdxFine/dPdyFine), one correctly rounded subtraction.
        case!("ddx", wrap::ddx_f32, (x: f32) -> f32, x1("ddx", &edges, deriv.clone()), float_quads("ddx", deriv.clone()), derivative_bound(FINE_OR_COARSE, ddx_of)),
        case!("ddy", wrap::ddy_f32, (x: f32) -> f32, x1("ddy", &edges, deriv.clone()), float_quads("ddy", deriv.clone()), derivative_bound(FINE_OR_COARSE, ddy_of)),
        case!("fwidth", wrap::fwidth_f32, (x: f32) -> f32, x1("fwidth", &edges, deriv.clone()), float_quads("fwidth", deriv.clone()), derivative_bound(FINE_OR_COARSE, fwidth_of)),
        case!("ddx_fine", wrap::ddx_fine_f32, (x: f32) -> f32, x1("ddx_fine", &edges, deriv.clone()), float_quads("ddx_fine", deriv.clone()), derivative_bound(FINE, ddx_of)),
        case!("ddy_fine", wrap::ddy_fine_f32, (x: f32) -> f32, x1("ddy_fine", &edges, deriv.clone()), float_quads("ddy_fine", deriv.clone()), derivative_bound(FINE, ddy_of)),
        case!("fwidth_fine", wrap::fwidth_fine_f32, (x: f32) -> f32, x1("fwidth_fine", &edges, deriv.clone()), float_quads("fwidth_fine", deriv.clone()), derivative_bound(FINE, fwidth_of)),
        // Coarse derivatives may be computed at finer granularity (WGSL: "may result in
        // fewer unique positions than" the fine form), so both are accepted.
        case!("ddx_coarse", wrap::ddx_coarse_f32, (x: f32) -> f32, x1("ddx_coarse", &edges, deriv.clone()), float_quads("ddx_coarse", deriv.clone()), derivative_bound(COARSE_OR_FINE, ddx_of)),
        case!("ddy_coarse", wrap::ddy_coarse_f32, (x: f32) -> f32, x1("ddy_coarse", &edges, deriv.clone()), float_quads("ddy_coarse", deriv.clone()), derivative_bound(COARSE_OR_FINE, ddy_of)),
        case!("fwidth_coarse", wrap::fwidth_coarse_f32, (x: f32) -> f32, x1("fwidth_coarse", &edges, deriv.clone()), float_quads("fwidth_coarse", deriv.clone()), derivative_bound(COARSE_OR_FINE, fwidth_of)),
        case!("vec2", wrap::vec2_f32, (x: f32, y: f32) -> Vec2, inputs("vec2", pairs(&edges), (fin(), fin())), lanewise(|&(x, y)| vec![e(x), e(y)])),
        case!("vec3", wrap::vec3_f32, (x: f32, y: f32, z: f32) -> Vec3, inputs("vec3", vec![(0.0, -0.0, 1.0)], (fin(), fin(), fin())), lanewise(|&(x, y, z)| vec![e(x), e(y), e(z)])),
        case!("vec4", wrap::vec4_f32, (x: f32, y: f32, z: f32, w: f32) -> Vec4, inputs("vec4", vec![(0.0, -0.0, 1.0, f32::MAX)], (fin(), fin(), fin(), fin())), lanewise(|&(x, y, z, w)| vec![e(x), e(y), e(z), e(w)])),
        case!("vec2_splat", wrap::vec2_splat_f32, (x: f32) -> Vec2, x1("vec2_splat", &unit, fin()), lanewise(|&(x,)| vec![e(x); 2])),
        case!("vec3_splat", wrap::vec3_splat_f32, (x: f32) -> Vec3, x1("vec3_splat", &unit, fin()), lanewise(|&(x,)| vec![e(x); 3])),
        case!("vec4_splat", wrap::vec4_splat_f32, (x: f32) -> Vec4, x1("vec4_splat", &unit, fin()), lanewise(|&(x,)| vec![e(x); 4])),
        sample_case(
            "sample",
            wrap::sample_vec2::ir,
            Sampler::linear_repeat(),
            false,
        ),
        sample_case(
            "sample_level",
            wrap::sample_level_vec2::ir,
            Sampler::nearest_repeat(),
            true,
        ),
    ]
}

fn shading_cases() -> Vec<Box<dyn Check>> {
    let blend_specials: Vec<(f32, f32)> = pairs(&[
        0.0,
        0.5,
        0.5f32.next_up(),
        0.5f32.next_down(),
        1.0,
        0.25,
        f32::from_bits(1),
    ]);
    let v3_unit = || vec3_in(0.0, 1.0);
    let ramp = Arc::new(
        Texture2d::from_fn(16, 1, ColorSpace::Linear, |x, _| {
            let v = [
                20u8, 20, 20, 90, 90, 90, 90, 160, 160, 160, 220, 220, 220, 220, 250, 250,
            ][x as usize];
            [v, v, v, 255]
        })
        .expect("ramp"),
    );
    let n_dot_l = || float(-0.5, 1.5);
    let ramp_specials: Vec<(f32,)> = (0..=16)
        .map(|i| (i as f32 / 16.0,))
        .chain([(0.0,), (-0.0,), (1.0,), (0.5f32.next_up(),)])
        .collect();
    type RampScalar = fn(&Texture2d, &Sampler, f32) -> f32;
    type RampQuad = fn(&Texture2d, &Sampler, F32x4) -> F32x4;
    let ramp_case = |name: &'static str,
                     function: ShaderFn,
                     scalar: RampScalar,
                     quad: RampQuad,
                     sampler: Sampler,
                     stable: bool|
     -> Box<dyn Check> {
        let (r1, r2, r3) = (ramp.clone(), ramp.clone(), ramp.clone());
        Box::new(Case::<(f32,), f32> {
            name,
            function,
            scalar: Box::new(move |&(x,)| scalar(&r1, &sampler, x)),
            quad: Box::new(move |q| quad(&r2, &sampler, Lanes::<f32>::from(q.map(|a| a.0))).into()),
            bound: lanewise(move |&(x,)| {
                let u = if stable { ramp_coordinate(x) } else { x };
                vec![texture_bound(&r3, &sampler, Vec2::new(u, 0.0))[0]]
            }),
            inputs: inputs(name, ramp_specials.clone(), n_dot_l().prop_map(|x| (x,))),
            quads: float_quads(name, n_dot_l()),
            texture: Some((ramp.clone(), sampler)),
        })
    };
    let halftone_quads = {
        let mut runner = runner("halftone quads");
        let strategy = (
            1.0f32..64.0,
            0.0f32..=1.0,
            float(-2.0, 2.0),
            float(-2.0, 2.0),
            0u8..10,
        )
            .prop_map(|(rate, dot, x, y, kind)| {
                // Pixel steps of a 256..2048-pixel screen, as the renderer has them;
                // some quads flat (equal lanes).
                let step = if kind == 0 {
                    0.0
                } else {
                    1.0 / (128.0 * f32::from(kind))
                };
                [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]
                    .map(|(dx, dy)| (rate, dot, Vec2::new(x + dx * step, y + dy * step)))
            });
        let mut quads = vec![
            // The doc example: four pixels 0.001 apart across a dot's edge.
            [
                (10.0, 0.8, Vec2::new(0.0895, 0.05)),
                (10.0, 0.8, Vec2::new(0.0905, 0.05)),
                (10.0, 0.8, Vec2::new(0.0895, 0.051)),
                (10.0, 0.8, Vec2::new(0.0905, 0.051)),
            ],
        ];
        while quads.len() < N / 4 {
            quads.push(strategy.new_tree(&mut runner).expect("draw").current());
        }
        quads
    };
    let screen_halftone_quads = {
        let mut runner = runner("screen_halftone quads");
        let strategy = (
            float(-1.0, 1.0),
            float(-1.0, 1.0),
            float(0.5, 20.0),
            float(-PI_BELOW, PI_BELOW),
            // Up to 20 cells per screen: the spec lets sin/cos be off by 2^-11, which
            // moves the rotated position by up to 2^-11 and the cell phase by
            // `rate * 2^-11` cells, so at higher rates most comparisons near a cell
            // edge become indeterminate (checked: at most 5 % may be).
            1.0f32..20.0,
            0.0f32..=1.0,
            0u8..10,
        )
            .prop_map(|(x, y, w, angle, rate, dot, kind)| {
                // Neighbouring pixels of a 256..2048-pixel screen in clip space (two
                // clip units per screen), some quads flat.
                let step = if kind == 0 {
                    0.0
                } else {
                    1.0 / (64.0 * f32::from(kind))
                };
                [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)].map(|(dx, dy)| {
                    let screen = Vec4::new((x + dx * step) * w, (y - dy * step) * w, 0.5, w);
                    (screen, angle, rate, dot)
                })
            });
        let mut quads = Vec::new();
        while quads.len() < N / 4 {
            quads.push(strategy.new_tree(&mut runner).expect("draw").current());
        }
        quads
    };
    // `halftone`'s inputs, the default's and the chapter's alike: a cell centre and a
    // corner, points inside and just outside a dot's edge, no dot, one cell per unit;
    // then random rates up to 64 cells per unit.
    let halftone_inputs = |name: &str| -> Vec<HalftoneArgs> {
        inputs(
            name,
            vec![
                (10.0, 0.8, Vec2::new(0.05, 0.05)),
                (10.0, 0.8, Vec2::ZERO),
                (10.0, 0.8, Vec2::new(-0.15, 0.25)),
                (10.0, 0.8, Vec2::new(0.095, 0.05)),
                (10.0, 0.0, Vec2::new(0.05, 0.05)),
                (1.0, 1.0, Vec2::new(0.5, 1.0)),
            ],
            (
                1.0f32..64.0,
                float(0.0, 1.0),
                float(-2.0, 2.0),
                float(-2.0, 2.0),
            )
                .prop_map(|(r, d, x, y)| (r, d, Vec2::new(x, y))),
        )
    };
    // The screen-space forms' inputs: clip positions of a 256..2048-pixel screen at
    // depths 0.5..20, the whole angle range, up to 20 cells per screen (see
    // `screen_halftone_quads`).
    let screen_inputs = |name: &str| -> Vec<ScreenHalftoneArgs> {
        inputs(
            name,
            vec![
                (Vec4::new(0.0, 0.0, 0.5, 1.0), 0.0, 10.0, 0.8),
                (Vec4::new(-0.9, 0.3, 0.2, 2.0), 0.785, 80.0, 1.0),
                (Vec4::new(0.5, -0.5, 0.9, 1.0), 0.0, 10.0, 0.0),
            ],
            (
                float(-1.0, 1.0),
                float(-1.0, 1.0),
                float(0.5, 20.0),
                float(-PI_BELOW, PI_BELOW),
                1.0f32..20.0,
                float(0.0, 1.0),
            )
                .prop_map(|(x, y, w, a, r, d)| (Vec4::new(x * w, y * w, 0.5, w), a, r, d)),
        )
    };
    vec![
        case!("halftone", shading::halftone, (repeat_rate: f32, dot_size: f32, uv: Vec2) -> f32,
            halftone_inputs("halftone"),
            halftone_quads.clone(),
            Arc::new(|q: &[HalftoneArgs; 4], lane| halftone_bound(q, lane, Edge::Coverage))),
        case!("paper::halftone", shading::paper::halftone, (repeat_rate: f32, dot_size: f32, uv: Vec2) -> f32,
            halftone_inputs("paper::halftone"),
            halftone_quads,
            Arc::new(|q: &[HalftoneArgs; 4], lane| halftone_bound(q, lane, Edge::Paper))),
        case!("screen_halftone", shading::screen_halftone, (screen: Vec4, angle: f32, repeat_rate: f32, dot_size: f32) -> f32,
            screen_inputs("screen_halftone"),
            screen_halftone_quads.clone(),
            Arc::new(|q: &[ScreenHalftoneArgs; 4], lane| screen_halftone_bound(q, lane, Edge::Coverage))),
        case!("paper::screen_halftone", shading::paper::screen_halftone, (screen: Vec4, angle: f32, repeat_rate: f32, dot_size: f32) -> f32,
            screen_inputs("paper::screen_halftone"),
            screen_halftone_quads.clone(),
            Arc::new(|q: &[ScreenHalftoneArgs; 4], lane| screen_halftone_bound(q, lane, Edge::Paper))),
        case!("variants::screen_halftone_difference", shading::variants::screen_halftone_difference, (screen: Vec4, angle: f32, repeat_rate: f32, dot_size: f32) -> f32,
            screen_inputs("variants::screen_halftone_difference"),
            screen_halftone_quads.clone(),
            Arc::new(|q: &[ScreenHalftoneArgs; 4], lane| screen_halftone_bound(q, lane, Edge::Difference))),
        case!("variants::screen_halftone_gradient", shading::variants::screen_halftone_gradient, (screen: Vec4, angle: f32, repeat_rate: f32, dot_size: f32) -> f32,
            screen_inputs("variants::screen_halftone_gradient"),
            screen_halftone_quads.clone(),
            Arc::new(|q: &[ScreenHalftoneArgs; 4], lane| screen_halftone_bound(q, lane, Edge::Gradient))),
        case!("variants::screen_halftone_fwidth", shading::variants::screen_halftone_fwidth, (screen: Vec4, angle: f32, repeat_rate: f32, dot_size: f32) -> f32,
            screen_inputs("variants::screen_halftone_fwidth"),
            screen_halftone_quads.clone(),
            Arc::new(|q: &[ScreenHalftoneArgs; 4], lane| screen_halftone_bound(q, lane, Edge::Fwidth))),
        case!("variants::screen_halftone_4x", shading::variants::screen_halftone_4x, (screen: Vec4, angle: f32, repeat_rate: f32, dot_size: f32) -> f32,
            screen_inputs("variants::screen_halftone_4x"),
            screen_halftone_quads.clone(),
            Arc::new(|q: &[ScreenHalftoneArgs; 4], lane| supersampled_bound(q, lane, 4))),
        case!("variants::screen_halftone_16x", shading::variants::screen_halftone_16x, (screen: Vec4, angle: f32, repeat_rate: f32, dot_size: f32) -> f32,
            screen_inputs("variants::screen_halftone_16x"),
            screen_halftone_quads.clone(),
            Arc::new(|q: &[ScreenHalftoneArgs; 4], lane| supersampled_bound(q, lane, 16))),
        // No derivatives: a compute shader, the inputs four to a quad.
        case!("variants::screen_halftone_step", shading::variants::screen_halftone_step, (screen: Vec4, angle: f32, repeat_rate: f32, dot_size: f32) -> f32,
        screen_inputs("variants::screen_halftone_step"),
        lanewise(|&(screen, angle, rate, dot): &ScreenHalftoneArgs| {
            if !(rate > 0.0 && dot > 0.0) {
                return exactly(0.0);
            }
            let (dist, radius) = halftone_parts_at(rate, dot, halftone_uv_bound(screen, angle, true), true);
            vec![step_bound(dist, radius)]
        })),
        case!("variants::halftone_step_2x2", shading::variants::halftone_step_2x2, (repeat_rate: f32, radius: f32, uv: Vec2, du_dx: Vec2, du_dy: Vec2, spacing: f32) -> f32,
        inputs("variants::halftone_step_2x2",
            vec![(10.0, 0.4, Vec2::splat(0.05), Vec2::new(0.001, 0.0), Vec2::new(0.0, 0.001), 0.5), (10.0, 0.4, Vec2::new(0.09, 0.05), Vec2::new(0.01, 0.0), Vec2::new(0.0, 0.01), 0.25)],
            (1.0f32..64.0, float(0.0, 1.0), float(-2.0, 2.0), float(-2.0, 2.0), float(-0.01, 0.01), float(-0.01, 0.01), float(-0.01, 0.01), float(-0.01, 0.01), prop::sample::select(vec![0.25f32, 0.5, 1.0]))
                .prop_map(|(r, rad, x, y, a, b, cc, d, sp)| (r, rad, Vec2::new(x, y), Vec2::new(a, b), Vec2::new(cc, d), sp))),
        lanewise(|&(rate, radius, uv, du_dx, du_dy, spacing): &(f32, f32, Vec2, Vec2, Vec2, f32)| {
            vec![step_2x2_bound(rate, e(radius), [e(uv.x), e(uv.y)], [e(du_dx.x), e(du_dx.y)], [e(du_dy.x), e(du_dy.y)], e(spacing))]
        })),
        case!("halftone_cell_distance", shading::halftone_cell_distance, (repeat_rate: f32, uv: Vec2) -> f32,
            inputs("halftone_cell_distance", vec![(10.0, Vec2::splat(0.05)), (10.0, Vec2::ZERO), (1.0, Vec2::new(-0.25, 1.75))],
                (1.0f32..64.0, float(-2.0, 2.0), float(-2.0, 2.0)).prop_map(|(r, x, y)| (r, Vec2::new(x, y)))),
            lanewise(|&(rate, uv)| vec![halftone_parts(rate, 1.0, uv, true).0])),
        case!("halftone_radius", shading::halftone_radius, (dot_size: f32) -> f32,
            inputs("halftone_radius", vec![(0.0,), (1.0,), (2.0,), (3.0,), (-1.0,)], float(-1.0, 3.0).prop_map(|d| (d,))),
            lanewise(|&(dot,): &(f32,)| vec![e(dot.clamp(0.0, shading::MAX_DOT_SIZE)).mul(c(0.5))])),
        case!("halftone_edge", shading::halftone_edge, (dist: f32, width: f32, radius: f32) -> f32,
        inputs("halftone_edge", vec![(0.4, 0.0, 0.4), (0.4, 0.01, 0.4), (0.3, 0.05, 0.4), (0.5, -1.0, 0.4)],
            (float(0.0, 0.71), float(-0.1, 0.1), float(0.0, 1.0))),
        lanewise(|&(dist, width, radius)| {
            let w = e(width).max(c(f64::from(shading::MIN_WIDTH)));
            vec![accuracy::smoothstep(e(dist).sub(w), e(dist).add(w), e(radius)).clamp(0.0, 1.0)]
        })),
        case!("halftone_gate", shading::halftone_gate, (repeat_rate: f32, dot_size: f32, h: f32) -> f32,
            inputs("halftone_gate", vec![(10.0, 0.5, 0.25), (0.0, 0.5, 0.25), (10.0, 0.0, 0.25), (-1.0, -1.0, 1.0)],
                (float(-2.0, 64.0), float(-1.0, 2.0), float(0.0, 1.0))),
            lanewise(|&(rate, dot, h)| exactly(if rate > 0.0 && dot > 0.0 { f64::from(h) } else { 0.0 }))),
        case!("halftone_uv", shading::halftone_uv, (screen: Vec4, angle: f32) -> Vec2,
            inputs("halftone_uv", vec![(Vec4::new(0.0, 0.0, 0.5, 1.0), 0.0), (Vec4::new(-0.9, 0.3, 0.2, 2.0), 0.785)],
                (float(-1.0, 1.0), float(-1.0, 1.0), float(0.5, 20.0), float(-PI_BELOW, PI_BELOW)).prop_map(|(x, y, w, a)| (Vec4::new(x * w, y * w, 0.5, w), a))),
            lanewise(|&(screen, angle)| halftone_uv_bound(screen, angle, true).to_vec())),
        case!("softlight_channel", shading::softlight_channel, (blend: f32, base: f32) -> f32,
            inputs("softlight_channel", blend_specials.clone(), (float(0.0, 1.0), float(0.0, 1.0))),
            lanewise(|&(blend, base)| vec![softlight_channel_bound(blend, base, Form3::Stable)])),
        case!("softlight", shading::softlight, (blend: Vec3, base: Vec3) -> Vec3,
            inputs("softlight", blend_specials.iter().map(|&(a, b)| (Vec3::splat(a), Vec3::new(b, 1.0 - b, 0.5))).collect(), (v3_unit(), v3_unit())),
            lanewise(|&(blend, base): &(Vec3, Vec3)| (0..3).map(|i| softlight_channel_bound(blend[i], base[i], Form3::Stable)).collect())),
        case!("paper::softlight_channel", shading::paper::softlight_channel, (blend: f32, base: f32) -> f32,
            inputs("paper::softlight_channel", blend_specials.clone(), (float(0.0, 1.0), float(0.0, 1.0))),
            lanewise(|&(blend, base)| vec![softlight_channel_bound(blend, base, Form3::Paper)])),
        case!("paper::softlight", shading::paper::softlight, (blend: Vec3, base: Vec3) -> Vec3,
            inputs("paper::softlight", blend_specials.iter().map(|&(a, b)| (Vec3::splat(a), Vec3::new(b, 1.0 - b, 0.5))).collect(), (v3_unit(), v3_unit())),
            lanewise(|&(blend, base): &(Vec3, Vec3)| (0..3).map(|i| softlight_channel_bound(blend[i], base[i], Form3::Paper)).collect())),
        case!("rotate_uv", shading::rotate_uv, (uv: Vec2, angle: f32) -> Vec2,
            inputs("rotate_uv", vec![(Vec2::new(1.0, 0.5), std::f32::consts::FRAC_PI_2), (Vec2::splat(0.5), 1.3), (Vec2::ZERO, PI_BELOW), (Vec2::ONE, -PI_BELOW), (Vec2::ONE, 0.0)],
                (float(-2.0, 3.0), float(-2.0, 3.0), float(-PI_BELOW, PI_BELOW)).prop_map(|(x, y, a)| (Vec2::new(x, y), a))),
            lanewise(|&(uv, angle)| rotate_uv_bound(uv, angle, true))),
        case!("paper::rotate_uv", shading::paper::rotate_uv, (uv: Vec2, angle: f32) -> Vec2,
            inputs("paper::rotate_uv", vec![(Vec2::new(1.0, 0.5), std::f32::consts::FRAC_PI_2), (Vec2::splat(0.5), 1.3), (Vec2::ZERO, PI_BELOW), (Vec2::ONE, -PI_BELOW), (Vec2::ONE, 0.0)],
                (float(-2.0, 3.0), float(-2.0, 3.0), float(-PI_BELOW, PI_BELOW)).prop_map(|(x, y, a)| (Vec2::new(x, y), a))),
            lanewise(|&(uv, angle)| rotate_uv_bound(uv, angle, false))),
        case!("ramp_coordinate", shading::ramp_coordinate, (n_dot_l: f32) -> f32,
            inputs("ramp_coordinate", ramp_specials.clone(), n_dot_l().prop_map(|x| (x,))),
            lanewise(|&(x,)| exactly(f64::from(ramp_coordinate(x))))),
        ramp_case(
            "ramp_sample",
            shading::ramp_sample::ir,
            shading::ramp_sample,
            shading::ramp_sample::quad,
            Sampler::nearest_clamp(),
            true,
        ),
        ramp_case(
            "ramp_sample_level",
            shading::ramp_sample_level::ir,
            shading::ramp_sample_level,
            shading::ramp_sample_level::quad,
            Sampler::linear_clamp(),
            true,
        ),
        ramp_case(
            "paper::ramp_sample",
            shading::paper::ramp_sample::ir,
            shading::paper::ramp_sample,
            shading::paper::ramp_sample::quad,
            Sampler::nearest_clamp(),
            false,
        ),
        ramp_case(
            "paper::ramp_sample_level",
            shading::paper::ramp_sample_level::ir,
            shading::paper::ramp_sample_level,
            shading::paper::ramp_sample_level::quad,
            Sampler::linear_clamp(),
            false,
        ),
        case!("outline_width", shading::outline_width, (thickness: f32, scale: f32, min_offset: f32, max_offset: f32) -> f32,
            inputs("outline_width", vec![(0.5, 0.1, 0.01, 0.2), (0.0, 0.1, 0.01, 0.2), (10.0, 0.1, 0.01, 0.2), (0.1, 0.1, 0.01, 0.01)],
                (float(0.0, 1.0), float(0.0, 10.0), float(0.0, 0.5), float(0.0, 0.5)).prop_map(|(t, s, a, b)| if a <= b { (t, s, a, b) } else { (t, s, b, a) })),
            lanewise(|&(t, s, lo, hi)| vec![e(t).mul(e(s)).clamp(f64::from(lo), f64::from(hi))])),
        case!("paper::outline_width", shading::paper::outline_width, (thickness: f32, scale: f32, min_offset: f32, max_offset: f32) -> f32,
            inputs("paper::outline_width", vec![(0.5, 0.1, 0.01, 0.2), (0.0, 0.1, 0.01, 0.2), (10.0, 0.1, 0.01, 0.2), (0.1, 0.1, 0.01, 0.01)],
                (float(0.0, 1.0), float(0.0, 10.0), float(0.0, 0.5), float(0.0, 0.5)).prop_map(|(t, s, a, b)| if a <= b { (t, s, a, b) } else { (t, s, b, a) })),
            lanewise(|&(t, s, lo, hi)| vec![e(t).mul(e(s)).clamp(f64::from(lo), f64::from(hi))])),
        case!("camera_fade", shading::camera_fade, (dist: f32, min_fade: f32, max_fade: f32) -> f32,
            inputs("camera_fade", vec![(2.0, 5.0, 15.0), (20.0, 5.0, 15.0), (10.0, 5.0, 15.0), (5.0, 5.0, 15.0), (15.0, 5.0, 15.0)],
                (float(0.0, 100.0), float(0.0, 100.0), float(0.0, 100.0))
                    .prop_filter_map("min_fade < max_fade", |(d, a, b)| (a < b).then_some((d, a, b)).or((b < a).then_some((d, b, a))))),
            // The ramp `t = (d - min) / (max - min)`, then the built-in `smoothstep(0, 1,
            // 1 - t)` (inherited from its formula), then the clamp.
            lanewise(|&(d, min_fade, max_fade)| vec![accuracy::smoothstep(c(0.0), c(1.0), c(1.0).sub(e(d).sub(e(min_fade)).div(e(max_fade).sub(e(min_fade))))).clamp(0.0, 1.0)])),
        case!("paper::camera_fade", shading::paper::camera_fade, (dist: f32, min_fade: f32, max_fade: f32) -> f32,
            inputs("paper::camera_fade", vec![(2.0, 5.0, 15.0), (20.0, 5.0, 15.0), (10.0, 5.0, 15.0), (5.0, 5.0, 15.0), (15.0, 5.0, 15.0)],
                (float(0.0, 100.0), float(0.0, 100.0), float(0.0, 100.0))
                    .prop_filter_map("min_fade < max_fade", |(d, a, b)| (a < b).then_some((d, a, b)).or((b < a).then_some((d, b, a))))),
            lanewise(|&(d, min_fade, max_fade)| vec![accuracy::smoothstep(e(max_fade), e(min_fade), e(d))])),
        case!("variants::srgb_encode_channel", shading::variants::srgb_encode_channel, (x: f32) -> f32,
            inputs("variants::srgb_encode_channel", vec![(0.0,), (0.0031308,), (0.0031308f32.next_up(),), (0.5,), (1.0,)], float(-1.0, 2.0).prop_map(|x| (x,))),
            lanewise(|&(x,)| vec![srgb_channel_bound(x)])),
        case!("variants::gamma_srgb", shading::variants::gamma_srgb, (c: Vec3) -> Vec3,
            inputs("variants::gamma_srgb", vec![(Vec3::new(0.0, 0.5, 1.0),), (Vec3::new(f32::from_bits(1), 0.0031308, 16.0),)], (float(-1.0, 2.0), float(-1.0, 2.0), float(-1.0, 2.0)).prop_map(|(x, y, z)| (Vec3::new(x, y, z),))),
            lanewise(|&(col,): &(Vec3,)| col.to_array().iter().map(|&x| srgb_channel_bound(saturate_stable_model(x))).collect())),
        case!("variants::gamma_sqrt", shading::variants::gamma_sqrt, (c: Vec3) -> Vec3,
            inputs("variants::gamma_sqrt", vec![(Vec3::new(0.0, 0.5, 1.0),), (Vec3::new(f32::from_bits(1), 1e-30, 16.0),)], (float(-1.0, 2.0), float(-1.0, 2.0), float(-1.0, 2.0)).prop_map(|(x, y, z)| (Vec3::new(x, y, z),))),
            lanewise(|&(col,): &(Vec3,)| col.to_array().iter().map(|&x| e(saturate_stable_model(x)).sqrt()).collect())),
        case!("gamma_convert", shading::gamma_convert, (c: Vec3) -> Vec3,
            inputs("gamma_convert", vec![(Vec3::new(0.0, 0.5, 1.0),), (Vec3::new(f32::from_bits(1), 1e-30, 16.0),)], (float_normal(f32::MIN_POSITIVE, 16.0), float_normal(f32::MIN_POSITIVE, 16.0), float_normal(f32::MIN_POSITIVE, 16.0)).prop_map(|(x, y, z)| (Vec3::new(x, y, z),))),
            lanewise(|&(col,): &(Vec3,)| col.to_array().iter().map(|&x| gamma_channel_bound(x)).collect())),
        case!("paper::gamma_convert", shading::paper::gamma_convert, (c: Vec3) -> Vec3,
            inputs("paper::gamma_convert", vec![(Vec3::new(0.0, 0.5, 1.0),), (Vec3::new(f32::from_bits(1), 1e-30, 16.0),)], (float_normal(f32::MIN_POSITIVE, 16.0), float_normal(f32::MIN_POSITIVE, 16.0), float_normal(f32::MIN_POSITIVE, 16.0)).prop_map(|(x, y, z)| (Vec3::new(x, y, z),))),
            lanewise(|&(col,): &(Vec3,)| col.to_array().iter().map(|&x| e(x).pow(c(f64::from(1.0f32 / 2.2)))).collect())),
    ]
}

// ---- the tests --------------------------------------------------------------------

fn check_all(what: &str, cases: Vec<Box<dyn Check>>) {
    let Some(gpu) = toon_wgpu::test_gpu() else {
        return;
    };
    let eval = Evaluator::new(gpu);
    println!("{what} on {}:", eval.gpu().adapter_info().name);
    let mut failures = Vec::new();
    for case in &cases {
        let report = case.check(&eval);
        println!(
            "  {:<26} {:>6} scalar + {:>6} quad-lane inputs: max |GPU - CPU| {:.3e} ({:.1} ULP), \
             at most {:.3} of its bound{}",
            case.name(),
            report.scalar,
            report.lanes,
            report.max_abs,
            report.max_ulps,
            report.max_ratio,
            if report.indeterminate > 0 {
                format!(", {} indeterminate", report.indeterminate)
            } else {
                String::new()
            },
        );
        if report.max_abs > 0.0 {
            println!("  {:<26} largest at {}", "", report.worst);
        }
        assert!(report.scalar >= 10_000 && report.lanes >= 10_000);
        // Indeterminate results (divisions by what may be 0) are accepted, so they
        // must stay rare or the bound would not be testing anything.
        let checked = report.compared;
        if report.indeterminate * 20 > checked {
            failures.push(format!(
                "{}: {} of {checked} comparisons are indeterminate",
                case.name(),
                report.indeterminate
            ));
        }
        if report.failed > 0 {
            failures.push(format!(
                "{}: {} comparison(s) beyond the bound:\n    {}",
                case.name(),
                report.failed,
                report.failures.join("\n    ")
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn every_intrinsic_agrees_with_the_gpu_within_its_spec_bound() {
    check_all("intrinsics", intrinsic_cases());
}

#[test]
fn every_shading_function_agrees_with_the_gpu_within_its_spec_bound() {
    check_all("shading functions", shading_cases());
}

#[test]
fn the_cases_cover_every_intrinsic_and_every_shading_function() {
    let mut tested: Vec<&str> = intrinsic_cases().iter().map(|c| c.name()).collect();
    tested.sort_unstable();
    let mut table: Vec<&str> = TABLE.iter().map(|row| row.name).collect();
    table.sort_unstable();
    assert_eq!(tested, table, "one case per row of the intrinsic table");

    let mut tested: Vec<String> = shading_cases()
        .iter()
        .map(|c| format!("toon_core::shading::{}", c.name()))
        .collect();
    tested.sort_unstable();
    // Every function of `toon_core::shading`, its `paper` and `variants` forms and the
    // halftone's parts included.
    let mut registered: Vec<String> = toon_core::ir::registered_shaders()
        .iter()
        .map(|s| s.path.to_owned())
        .filter(|path| path.starts_with("toon_core::shading::"))
        .collect();
    registered.sort_unstable();
    assert_eq!(
        tested, registered,
        "one case per registered shading function"
    );
}
