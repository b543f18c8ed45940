use toon_core::dsl::*;

#[shader]
pub fn methods(v: Vec3, x: f32) -> f32 {
    let a = v.length();
    let b = x.rem_euclid(2.0);
    let c = x.round();
    let d = v.normalize();
    a + b + c + d.x
}

fn main() {}
