use toon_core::dsl::*;

// A shift amount is a `u32` in WGSL.
#[shader]
pub fn shift_by_i32(a: u32, n: i32) -> u32 {
    a << n
}

// `f32` and an integer literal do not mix.
#[shader]
pub fn float_times_int(x: f32) -> f32 {
    x * 2
}

// `u32` has no negation.
#[shader]
pub fn negate_unsigned(u: u32) -> u32 {
    -u
}

fn main() {}
