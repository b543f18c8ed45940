use toon_core::dsl::*;

// A range's bounds in order, a wrapped range not empty, and its NaN value inside it.
#[derive(Uniform, Clone, Copy)]
pub struct Reversed {
    #[range(1.0, 0.0)]
    pub x: f32,
}

#[derive(Uniform, Clone, Copy)]
pub struct EmptyWrap {
    #[range(2.0, 2.0, wrap)]
    pub angle: f32,
}

#[derive(Uniform, Clone, Copy)]
pub struct NanOutside {
    #[range(0.0, 1.0, nan = 5.0)]
    pub x: f32,
}

// Fine: a constant's value, and a NaN value at a bound.
#[derive(Uniform, Clone, Copy)]
pub struct Fine {
    #[range(-core::f32::consts::PI, core::f32::consts::PI, wrap)]
    pub angle: f32,
    #[range(0.5, 16.0, nan = 0.5)]
    pub power: f32,
}

fn main() {}
