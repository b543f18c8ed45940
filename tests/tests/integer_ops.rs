//! Integer arithmetic, bit operators and shifts in every form of a shader function: the
//! function itself, its `quad` and `pair` twins, and its IR on the GPU through
//! `toon_wgpu::eval`. Each gives WGSL's bits on the edge inputs (0, 1, `MAX`, `MIN`,
//! -1, shifts of 31, 32 and 33) and on pseudo-random ones: integer overflow wraps,
//! `e / 0 == e`, `e % 0 == 0`, `i32::MIN / -1 == i32::MIN`, `i32::MIN % -1 == 0`, and
//! a shift amount is taken modulo 32. There is no tolerance: integer results are exact
//! in every form.
//!
//! The CPU side runs without a GPU; the GPU side uses `toon_wgpu::test_gpu()`, and with
//! `TOON_REQUIRE_GPU=1` a missing adapter fails the test instead of skipping it.

use toon_core::dsl::*;
use toon_core::naga;
use toon_wgpu::eval::Evaluator;

#[shader]
pub fn add_i(a: i32, b: i32) -> i32 {
    a + b
}

#[shader]
pub fn sub_i(a: i32, b: i32) -> i32 {
    a - b
}

#[shader]
pub fn mul_i(a: i32, b: i32) -> i32 {
    a * b
}

#[shader]
pub fn div_i(a: i32, b: i32) -> i32 {
    a / b
}

#[shader]
pub fn rem_i(a: i32, b: i32) -> i32 {
    a % b
}

#[shader]
pub fn neg_i(a: i32, _b: i32) -> i32 {
    -a
}

#[shader]
pub fn bits_i(a: i32, b: i32) -> i32 {
    (a & b) ^ (!a | b)
}

#[shader]
pub fn add_u(a: u32, b: u32) -> u32 {
    a + b
}

#[shader]
pub fn sub_u(a: u32, b: u32) -> u32 {
    a - b
}

#[shader]
pub fn mul_u(a: u32, b: u32) -> u32 {
    a * b
}

#[shader]
pub fn div_u(a: u32, b: u32) -> u32 {
    a / b
}

#[shader]
pub fn rem_u(a: u32, b: u32) -> u32 {
    a % b
}

#[shader]
pub fn bits_u(a: u32, b: u32) -> u32 {
    (a | b) & !(a ^ b)
}

#[shader]
pub fn shl_u(a: u32, n: u32) -> u32 {
    a << n
}

#[shader]
pub fn shr_u(a: u32, n: u32) -> u32 {
    a >> n
}

#[shader]
pub fn shl_i(a: i32, n: u32) -> i32 {
    a << n
}

#[shader]
pub fn shr_i(a: i32, n: u32) -> i32 {
    a >> n
}

/// Compound assignments of every operator, on a mutable local.
#[shader]
pub fn compound(a: u32, b: u32) -> u32 {
    let mut x = a;
    x += b;
    x *= 0x9e37_79b9u32;
    x ^= x >> 15;
    x <<= b;
    x |= a;
    x &= !b;
    x -= 1;
    x /= b;
    x %= 0xffffu32;
    x >>= 3;
    x
}

/// The PCG hash of Jarzynski and Olano, "Hash Functions for GPU Rendering" (JCGT 2020),
/// as shader libraries write it: wrapping products and a data-dependent shift.
#[shader]
pub fn pcg(v: u32, _unused: u32) -> u32 {
    let state = v * 747796405u32 + 2891336453u32;
    let word = ((state >> ((state >> 28) + 4)) ^ state) * 277803737u32;
    (word >> 22) ^ word
}

/// Integer arithmetic on values that stay uniform in the twins (the loop counter), mixed
/// with lanes.
#[shader]
pub fn fnv(a: u32, b: u32) -> u32 {
    let mut h = 2166136261u32;
    for i in 0..4 {
        let step = (i as u32) * 0x8000_0001u32 + 0xffff_fffeu32;
        h = (h ^ (a + step)) * 16777619u32;
        h ^= b >> (i as u32 * 11);
    }
    h
}

/// `&`, `|` and `^` on `bool`: without short-circuit.
#[shader]
pub fn bool_ops(a: u32, b: u32) -> u32 {
    let p = a > b;
    let q = a % 2 == 0;
    let mut r = 0u32;
    if p & q {
        r |= 1;
    }
    if p | q {
        r |= 2;
    }
    if p ^ q {
        r |= 4;
    }
    r
}

const I_EDGES: [i32; 12] = [
    0,
    1,
    -1,
    2,
    -2,
    31,
    32,
    33,
    i32::MAX,
    i32::MIN,
    i32::MIN + 1,
    7,
];
const U_EDGES: [u32; 11] = [
    0,
    1,
    2,
    31,
    32,
    33,
    64,
    u32::MAX,
    u32::MAX - 1,
    1 << 31,
    0xdead_beef,
];

/// Every pair of edge values, then pseudo-random pairs (a 64-bit LCG), 4096 in all so
/// the lane forms get whole groups of eight.
fn pairs<T: Copy>(edges: &[T], from_bits: impl Fn(u32) -> T) -> Vec<(T, T)> {
    let mut out: Vec<(T, T)> = edges
        .iter()
        .flat_map(|&a| edges.iter().map(move |&b| (a, b)))
        .collect();
    let mut state = 0x853c_49e6_748f_ea9bu64;
    let mut next = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 32) as u32
    };
    while out.len() < 4096 {
        let (a, b) = (next(), next());
        // Small amounts and divisors as often as large ones.
        let b = if out.len().is_multiple_of(2) {
            b % 40
        } else {
            b
        };
        out.push((from_bits(a), from_bits(b)));
    }
    out
}

fn i_pairs() -> Vec<(i32, i32)> {
    pairs(&I_EDGES, |b| b as i32)
}

fn i_shift_pairs() -> Vec<(i32, u32)> {
    pairs(&U_EDGES, |b| b)
        .into_iter()
        .map(|(a, n)| (a as i32, n))
        .collect()
}

fn u_pairs() -> Vec<(u32, u32)> {
    pairs(&U_EDGES, |b| b)
}

/// The function, its `quad` and its `pair` twin agree on every input, and the expected
/// value (when given) is what the function returns. Returns the function's results.
macro_rules! cpu_forms {
    ($f:ident, $A:ty, $B:ty, $inputs:expr) => {{
        let inputs: Vec<($A, $B)> = $inputs;
        let scalar: Vec<_> = inputs.iter().map(|&(a, b)| $f(a, b)).collect();
        for (chunk, expected) in inputs.chunks_exact(4).zip(scalar.chunks_exact(4)) {
            let a: [_; 4] = core::array::from_fn(|i| chunk[i].0);
            let b: [_; 4] = core::array::from_fn(|i| chunk[i].1);
            let quad: [_; 4] = $f::quad(Lanes::<$A>::from(a), Lanes::<$B>::from(b)).into();
            assert_eq!(quad, expected, "{}::quad on {chunk:?}", stringify!($f));
        }
        for (chunk, expected) in inputs.chunks_exact(8).zip(scalar.chunks_exact(8)) {
            let a: [_; 8] = core::array::from_fn(|i| chunk[i].0);
            let b: [_; 8] = core::array::from_fn(|i| chunk[i].1);
            let pair: [_; 8] = $f::pair(Lanes::<$A, 8>::from(a), Lanes::<$B, 8>::from(b)).into();
            assert_eq!(pair, expected, "{}::pair on {chunk:?}", stringify!($f));
        }
        scalar
    }};
}

/// A function's results, its expected value, and its name.
type Case<T> = (Vec<T>, fn(T, T) -> T, &'static str);

#[test]
fn integer_arithmetic_follows_wgsl_in_the_cpu_forms() {
    let cases: [Case<i32>; 7] = [
        (
            cpu_forms!(add_i, i32, i32, i_pairs()),
            |a, b| a.wrapping_add(b),
            "add_i",
        ),
        (
            cpu_forms!(sub_i, i32, i32, i_pairs()),
            |a, b| a.wrapping_sub(b),
            "sub_i",
        ),
        (
            cpu_forms!(mul_i, i32, i32, i_pairs()),
            |a, b| a.wrapping_mul(b),
            "mul_i",
        ),
        (
            cpu_forms!(div_i, i32, i32, i_pairs()),
            |a, b| if b == 0 { a } else { a.wrapping_div(b) },
            "div_i",
        ),
        (
            cpu_forms!(rem_i, i32, i32, i_pairs()),
            |a, b| if b == 0 { 0 } else { a.wrapping_rem(b) },
            "rem_i",
        ),
        (
            cpu_forms!(neg_i, i32, i32, i_pairs()),
            |a, _| a.wrapping_neg(),
            "neg_i",
        ),
        (
            cpu_forms!(bits_i, i32, i32, i_pairs()),
            |a, b| (a & b) ^ (!a | b),
            "bits_i",
        ),
    ];
    for (got, expected, name) in cases {
        for (&(a, b), got) in i_pairs().iter().zip(got) {
            assert_eq!(got, expected(a, b), "{name}({a}, {b})");
        }
    }
    // The cases Rust would panic on, spelled out.
    assert_eq!(add_i(i32::MAX, 1), i32::MIN);
    assert_eq!(div_i(5, 0), 5);
    assert_eq!(rem_i(5, 0), 0);
    assert_eq!(div_i(i32::MIN, -1), i32::MIN);
    assert_eq!(rem_i(i32::MIN, -1), 0);
    assert_eq!(rem_i(-7, 2), -1, "truncated, as WGSL's `%`");
    assert_eq!(neg_i(i32::MIN, 0), i32::MIN);
    assert_eq!(div_u(5, 0), 5);
    assert_eq!(sub_u(0, 1), u32::MAX);
    assert_eq!(shl_u(1, 32), 1, "amount modulo 32");
    assert_eq!(shl_u(1, 31), 1 << 31);
    assert_eq!(shr_i(-8, 1), -4, "arithmetic on i32");
    assert_eq!(shr_i(-8, 33), -4);
    assert_eq!(shr_u(u32::MAX, 33), u32::MAX >> 1);
}

#[test]
fn unsigned_arithmetic_and_shifts_follow_wgsl_in_the_cpu_forms() {
    let cases: [Case<u32>; 8] = [
        (
            cpu_forms!(add_u, u32, u32, u_pairs()),
            |a, b| a.wrapping_add(b),
            "add_u",
        ),
        (
            cpu_forms!(sub_u, u32, u32, u_pairs()),
            |a, b| a.wrapping_sub(b),
            "sub_u",
        ),
        (
            cpu_forms!(mul_u, u32, u32, u_pairs()),
            |a, b| a.wrapping_mul(b),
            "mul_u",
        ),
        (
            cpu_forms!(div_u, u32, u32, u_pairs()),
            |a, b| a.checked_div(b).unwrap_or(a),
            "div_u",
        ),
        (
            cpu_forms!(rem_u, u32, u32, u_pairs()),
            |a, b| if b == 0 { 0 } else { a % b },
            "rem_u",
        ),
        (
            cpu_forms!(bits_u, u32, u32, u_pairs()),
            |a, b| (a | b) & !(a ^ b),
            "bits_u",
        ),
        (
            cpu_forms!(shl_u, u32, u32, u_pairs()),
            |a, n| a << (n % 32),
            "shl_u",
        ),
        (
            cpu_forms!(shr_u, u32, u32, u_pairs()),
            |a, n| a >> (n % 32),
            "shr_u",
        ),
    ];
    for (got, expected, name) in cases {
        for (&(a, b), got) in u_pairs().iter().zip(got) {
            assert_eq!(got, expected(a, b), "{name}({a}, {b})");
        }
    }
    for (&(a, n), got) in i_shift_pairs()
        .iter()
        .zip(cpu_forms!(shl_i, i32, u32, i_shift_pairs()))
    {
        assert_eq!(got, a << (n % 32), "shl_i({a}, {n})");
    }
    for (&(a, n), got) in i_shift_pairs()
        .iter()
        .zip(cpu_forms!(shr_i, i32, u32, i_shift_pairs()))
    {
        assert_eq!(got, a >> (n % 32), "shr_i({a}, {n})");
    }
}

#[test]
fn hashes_and_compound_assignments_agree_in_the_cpu_forms() {
    let pcg_reference = |v: u32| {
        let state = v.wrapping_mul(747796405).wrapping_add(2891336453);
        let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277803737);
        (word >> 22) ^ word
    };
    for (&(v, _), got) in u_pairs().iter().zip(cpu_forms!(pcg, u32, u32, u_pairs())) {
        assert_eq!(got, pcg_reference(v), "pcg({v})");
    }
    // The shader's hash is the reference's, and 0 and 1 hash apart.
    assert_eq!(pcg(0, 0), pcg_reference(0));
    assert_ne!(pcg(0, 0), pcg(1, 0));
    cpu_forms!(compound, u32, u32, u_pairs());
    cpu_forms!(fnv, u32, u32, u_pairs());
    let bools = cpu_forms!(bool_ops, u32, u32, u_pairs());
    for (&(a, b), got) in u_pairs().iter().zip(bools) {
        let (p, q) = (a > b, a % 2 == 0);
        let expected = u32::from(p & q) | u32::from(p | q) << 1 | u32::from(p ^ q) << 2;
        assert_eq!(got, expected, "bool_ops({a}, {b})");
    }
}

/// The WGSL of a function's module, validated, and parsed back by naga's WGSL front end
/// (which applies WGSL's own typing rules, such as a `u32` shift amount).
fn wgsl_round_trip(module: &naga::Module) -> String {
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::all(),
    )
    .validate(module)
    .expect("the module validates");
    let wgsl =
        naga::back::wgsl::write_string(module, &info, naga::back::wgsl::WriterFlags::empty())
            .expect("WGSL is written");
    naga::front::wgsl::parse_str(&wgsl)
        .unwrap_or_else(|e| panic!("{}\n{wgsl}", e.emit_to_string(&wgsl)));
    wgsl
}

#[test]
fn shifts_mask_run_time_amounts_and_keep_constant_ones() {
    let wgsl = wgsl_round_trip(&shl_u::module());
    assert!(
        wgsl.contains("& 31u"),
        "a run-time amount is masked:\n{wgsl}"
    );
    let wgsl = wgsl_round_trip(&pcg::module());
    assert!(
        wgsl.contains(">> 22u"),
        "a constant amount is used as it is:\n{wgsl}"
    );
    for module in [
        compound::module(),
        fnv::module(),
        bool_ops::module(),
        bits_i::module(),
    ] {
        wgsl_round_trip(&module);
    }
}

#[shader]
pub fn shift_past_the_width(a: u32) -> u32 {
    a << 32u32
}

#[shader]
pub fn shift_of_a_float(a: f32, n: u32) -> f32 {
    let bits = a as u32;
    (bits << n) as f32
}

#[test]
fn a_constant_shift_past_the_width_is_an_error_at_its_line() {
    let err = shift_past_the_width::try_module()
        .expect_err("WGSL rejects a constant shift of 32")
        .to_string();
    assert!(err.contains("outside 0 to 31"), "{err}");
    assert!(err.contains("integer_ops.rs"), "names the Rust file: {err}");
    // A float cast to an integer first shifts fine.
    assert!(shift_of_a_float::try_module().is_ok());
    // On the CPU the function still gives WGSL's run-time meaning (amount modulo 32).
    assert_eq!(shift_past_the_width(5), 5);
}

macro_rules! gpu_agrees {
    ($eval:expr, $f:ident, $R:ty, $inputs:expr) => {{
        let inputs = $inputs;
        let gpu: Vec<$R> = $eval
            .run($f::ir, &inputs)
            .unwrap_or_else(|e| panic!("{} on the GPU: {e}", stringify!($f)));
        for (&(a, b), g) in inputs.iter().zip(gpu) {
            assert_eq!(g, $f(a, b), "{}({a}, {b}): GPU against CPU", stringify!($f));
        }
    }};
}

#[test]
fn the_gpu_gives_the_cpu_forms_bits() {
    let Some(gpu) = toon_wgpu::test_gpu() else {
        return;
    };
    let eval = Evaluator::new(gpu);
    gpu_agrees!(eval, add_i, i32, i_pairs());
    gpu_agrees!(eval, sub_i, i32, i_pairs());
    gpu_agrees!(eval, mul_i, i32, i_pairs());
    gpu_agrees!(eval, div_i, i32, i_pairs());
    gpu_agrees!(eval, rem_i, i32, i_pairs());
    gpu_agrees!(eval, neg_i, i32, i_pairs());
    gpu_agrees!(eval, bits_i, i32, i_pairs());
    gpu_agrees!(eval, add_u, u32, u_pairs());
    gpu_agrees!(eval, sub_u, u32, u_pairs());
    gpu_agrees!(eval, mul_u, u32, u_pairs());
    gpu_agrees!(eval, div_u, u32, u_pairs());
    gpu_agrees!(eval, rem_u, u32, u_pairs());
    gpu_agrees!(eval, bits_u, u32, u_pairs());
    gpu_agrees!(eval, shl_u, u32, u_pairs());
    gpu_agrees!(eval, shr_u, u32, u_pairs());
    gpu_agrees!(eval, shl_i, i32, i_shift_pairs());
    gpu_agrees!(eval, shr_i, i32, i_shift_pairs());
    gpu_agrees!(eval, compound, u32, u_pairs());
    gpu_agrees!(eval, pcg, u32, u_pairs());
    gpu_agrees!(eval, fnv, u32, u_pairs());
    gpu_agrees!(eval, bool_ops, u32, u_pairs());
}
