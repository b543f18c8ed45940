use toon_core::dsl::*;

#[shader]
pub fn misc(x: f32, v: Vec3) -> f32 {
    let (a, b) = (x, x);
    let arr = [x, x];
    let m = match v { Vec3 { x, .. } => x };
    let i = v[0];
    let big = 1.0f64;
    println!("{}", x);
    x
}

fn main() {}
