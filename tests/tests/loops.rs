//! Loops as shader libraries write them: negative and inclusive constant ranges, and
//! nested loops over a cell's neighbours (cellular noise, blur kernels). Each form of the
//! function (itself, `quad`, `pair`, and the IR on the GPU through `toon_wgpu::eval`)
//! gives the same bits: the bodies are integer arithmetic, exact in every form, so there
//! is no tolerance.
//!
//! The GPU side uses `toon_wgpu::test_gpu()`; with `TOON_REQUIRE_GPU=1` a missing
//! adapter fails the test instead of skipping it.

use toon_core::dsl::*;
use toon_wgpu::eval::Evaluator;

/// A hash over the 4x3 cells around `(x, y)`: `-2..2` across, `-1..=1` down.
#[shader]
pub fn neighbour_hash(x: i32, y: i32) -> u32 {
    let mut h = 2166136261u32;
    for j in -1..=1 {
        for i in -2..2 {
            let cell = ((x + i) as u32) ^ (((y + j) as u32) << 16);
            h = (h ^ cell) * 16777619u32;
        }
    }
    h
}

const REACH: i32 = 2;

/// A box sum of `REACH` either side, with `const` bounds written negated.
#[shader]
pub fn box_sum(x: i32, y: i32) -> i32 {
    let mut sum = 0;
    for d in -REACH..=REACH {
        sum += (x + d) * (y - d);
    }
    sum
}

fn inputs() -> Vec<(i32, i32)> {
    let edges = [0, 1, -1, 2, i32::MAX, i32::MIN, 65535, -65536];
    let mut out: Vec<(i32, i32)> = edges
        .iter()
        .flat_map(|&a| edges.iter().map(move |&b| (a, b)))
        .collect();
    let mut state = 0x2545_f491_4f6c_dd1du64;
    while out.len() < 2048 {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        out.push(((state >> 32) as i32, state as i32));
    }
    out
}

fn reference_hash(x: i32, y: i32) -> u32 {
    let mut h = 2166136261u32;
    for j in -1..=1 {
        for i in -2..2 {
            let cell = (x.wrapping_add(i) as u32) ^ ((y.wrapping_add(j) as u32) << 16);
            h = (h ^ cell).wrapping_mul(16777619);
        }
    }
    h
}

macro_rules! every_cpu_form {
    ($f:ident, $reference:expr) => {{
        let inputs = inputs();
        for chunk in inputs.chunks_exact(8) {
            let scalar: Vec<_> = chunk.iter().map(|&(x, y)| $f(x, y)).collect();
            for (&(x, y), &s) in chunk.iter().zip(&scalar) {
                assert_eq!(s, $reference(x, y), "{}({x}, {y})", stringify!($f));
            }
            let xs: [i32; 8] = core::array::from_fn(|i| chunk[i].0);
            let ys: [i32; 8] = core::array::from_fn(|i| chunk[i].1);
            let pair: [_; 8] =
                $f::pair(Lanes::<i32, 8>::from(xs), Lanes::<i32, 8>::from(ys)).into();
            assert_eq!(pair.to_vec(), scalar, "{}::pair", stringify!($f));
            for half in 0..2 {
                let x4: [i32; 4] = core::array::from_fn(|i| xs[4 * half + i]);
                let y4: [i32; 4] = core::array::from_fn(|i| ys[4 * half + i]);
                let quad: [_; 4] = $f::quad(Lanes::<i32>::from(x4), Lanes::<i32>::from(y4)).into();
                assert_eq!(
                    quad.to_vec(),
                    scalar[4 * half..4 * half + 4],
                    "{}::quad",
                    stringify!($f)
                );
            }
        }
    }};
}

#[test]
fn negative_inclusive_and_nested_ranges_agree_in_the_cpu_forms() {
    every_cpu_form!(neighbour_hash, reference_hash);
    every_cpu_form!(box_sum, |x: i32, y: i32| (-2..=2)
        .map(|d: i32| x.wrapping_add(d).wrapping_mul(y.wrapping_sub(d)))
        .fold(0i32, i32::wrapping_add));
}

#[test]
fn the_gpu_runs_the_loops_as_the_cpu_does() {
    let Some(gpu) = toon_wgpu::test_gpu() else {
        return;
    };
    let eval = Evaluator::new(gpu);
    let inputs = inputs();
    let hashes: Vec<u32> = eval.run(neighbour_hash::ir, &inputs).expect("runs");
    let sums: Vec<i32> = eval.run(box_sum::ir, &inputs).expect("runs");
    for ((&(x, y), h), s) in inputs.iter().zip(hashes).zip(sums) {
        assert_eq!(h, neighbour_hash(x, y), "neighbour_hash({x}, {y})");
        assert_eq!(s, box_sum(x, y), "box_sum({x}, {y})");
    }
}
