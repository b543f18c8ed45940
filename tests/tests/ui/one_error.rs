// A function with one unsupported construct: the user sees that one error, at its
// token, and not "cannot find" errors where the function is used.
use toon_core::dsl::*;

#[shader]
pub fn brighten(x: f32) -> f32 {
    let mut y = x;
    while y < 1.0 {
        y *= 2.0;
    }
    y
}

#[shader]
pub fn caller(x: f32) -> f32 {
    brighten(x) * 0.5
}

fn main() {
    let _ = brighten(0.3);
    let _ = caller::module();
}
