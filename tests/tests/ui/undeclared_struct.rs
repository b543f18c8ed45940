use toon_core::dsl::*;

#[derive(Clone, Copy)]
pub struct Light {
    pub intensity: f32,
}

#[shader]
pub fn lit(light: Light) -> f32 {
    light.intensity
}

fn main() {}
