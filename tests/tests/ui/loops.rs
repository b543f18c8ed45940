use toon_core::dsl::*;

const N: i32 = 4;

#[shader]
pub fn loops(x: f32, n: i32) -> f32 {
    let mut acc = 0.0;
    while acc < x {
        acc += 1.0;
    }
    loop {
        acc += 1.0;
    }
    for i in 0.. {
        acc += 1.0;
    }
    for i in 0..n {
        acc += 1.0;
    }
    for i in 0..N {
        if acc > 2.0 {
            break;
        }
    }
    acc
}

fn main() {}
