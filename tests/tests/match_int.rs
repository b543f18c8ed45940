//! `match` on integers and `bool` in every form of a shader function: the function
//! itself (Rust's own `match`), its `quad` and `pair` twins, and its IR on the GPU
//! through `toon_wgpu::eval`. The arms give integer values, exact in every form, so the
//! forms must agree bit for bit.
//!
//! The GPU side uses `toon_wgpu::test_gpu()`; with `TOON_REQUIRE_GPU=1` a missing
//! adapter fails the test instead of skipping it.

use toon_core::dsl::*;
use toon_wgpu::eval::Evaluator;

const SPECIAL: i32 = 42;

/// Every pattern the DSL takes, as a value: literals (negative too), `|`, closed and
/// half-open ranges, a `const` item, a guard, and a last arm that binds the value.
#[shader]
pub fn classify(x: i32, y: i32) -> i32 {
    match x {
        0 => 100,
        -1 | 1 => 101,
        2..=9 => 102 + x,
        10..20 => {
            let t = x * 2;
            t + y
        }
        SPECIAL => 142,
        i32::MIN..=-100 => -7,
        n if n > 1000 => n % 7,
        other => other - y,
    }
}

/// `match` as a statement, assigning in its arms, with nested matches and `bool`.
#[shader]
pub fn tally(x: i32, y: i32) -> u32 {
    let mut r = 0u32;
    match x % 4 {
        0 => r += 1,
        1 | -1 => {
            r += 10;
            match y > 0 {
                true => r += 100,
                false => r += 1000,
            }
        }
        _ => r = 7,
    }
    r
}

fn inputs() -> Vec<(i32, i32)> {
    let xs = [
        0,
        1,
        -1,
        2,
        9,
        10,
        19,
        20,
        42,
        -99,
        -100,
        i32::MIN,
        1000,
        1001,
        i32::MAX,
        5,
        -3,
    ];
    let ys = [0, 3, -3];
    let mut out: Vec<(i32, i32)> = xs
        .iter()
        .flat_map(|&x| ys.iter().map(move |&y| (x, y)))
        .collect();
    let mut state = 0xdead_beef_u32;
    while !out.len().is_multiple_of(8) || out.len() < 512 {
        state ^= state << 13;
        state ^= state >> 17;
        state ^= state << 5;
        out.push(((state as i32) >> (state % 24), (state >> 8) as i32 % 5));
    }
    out
}

macro_rules! every_cpu_form {
    ($f:ident) => {{
        let inputs = inputs();
        for chunk in inputs.chunks_exact(8) {
            let scalar: Vec<_> = chunk.iter().map(|&(x, y)| $f(x, y)).collect();
            let xs: [i32; 8] = core::array::from_fn(|i| chunk[i].0);
            let ys: [i32; 8] = core::array::from_fn(|i| chunk[i].1);
            let pair: [_; 8] =
                $f::pair(Lanes::<i32, 8>::from(xs), Lanes::<i32, 8>::from(ys)).into();
            assert_eq!(
                pair.to_vec(),
                scalar,
                "{}::pair on {chunk:?}",
                stringify!($f)
            );
            for h in 0..2 {
                let x4: [i32; 4] = core::array::from_fn(|i| xs[4 * h + i]);
                let y4: [i32; 4] = core::array::from_fn(|i| ys[4 * h + i]);
                let quad: [_; 4] = $f::quad(Lanes::<i32>::from(x4), Lanes::<i32>::from(y4)).into();
                assert_eq!(
                    quad.to_vec(),
                    scalar[4 * h..4 * h + 4],
                    "{}::quad",
                    stringify!($f)
                );
            }
        }
    }};
}

#[test]
fn the_twins_take_the_arms_rust_takes() {
    assert_eq!(classify(0, 5), 100);
    assert_eq!(classify(-1, 5), 101);
    assert_eq!(classify(5, 0), 107);
    assert_eq!(classify(12, 1), 25);
    assert_eq!(classify(SPECIAL, 0), 142);
    assert_eq!(classify(-500, 0), -7);
    assert_eq!(classify(1003, 0), 1003 % 7);
    assert_eq!(classify(-50, 3), -53);
    assert_eq!(tally(4, 1), 1);
    assert_eq!(tally(5, 1), 110);
    assert_eq!(
        tally(-3, -1),
        7,
        "-3 % 4 is -3 (truncated), which the `_` arm takes"
    );
    assert_eq!(tally(-5, -1), 1010, "-5 % 4 is -1");
    every_cpu_form!(classify);
    every_cpu_form!(tally);
}

#[test]
fn the_gpu_takes_the_same_arms() {
    let Some(gpu) = toon_wgpu::test_gpu() else {
        return;
    };
    let eval = Evaluator::new(gpu);
    let inputs = inputs();
    let classes: Vec<i32> = eval.run(classify::ir, &inputs).expect("runs");
    let tallies: Vec<u32> = eval.run(tally::ir, &inputs).expect("runs");
    for ((&(x, y), c), t) in inputs.iter().zip(classes).zip(tallies) {
        assert_eq!(c, classify(x, y), "classify({x}, {y})");
        assert_eq!(t, tally(x, y), "tally({x}, {y})");
    }
}
