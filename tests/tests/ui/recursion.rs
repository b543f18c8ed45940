use toon_core::dsl::*;

#[shader]
pub fn countdown(x: f32) -> f32 {
    if x > 0.0 {
        countdown(x - 1.0)
    } else {
        x
    }
}

fn main() {}
