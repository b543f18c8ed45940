use toon_core::dsl::*;

// Matrices are built from their columns.
#[shader]
pub fn from_an_array(a: f32) -> Mat3 {
    Mat3::from_cols_array(&[a, 0.0, 0.0, 0.0, a, 0.0, 0.0, 0.0, a])
}

fn main() {}
