use toon_core::dsl::*;

#[shader]
pub fn generic<T: Copy>(x: T) -> T {
    x
}

fn main() {}
