use toon_core::dsl::*;

#[shader]
pub fn with_closure(x: f32) -> f32 {
    let double = |y: f32| y * 2.0;
    double(x)
}

fn main() {}
