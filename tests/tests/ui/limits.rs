use toon_core::dsl::*;

// One binding per field or parameter, and each within WebGPU's limits.
#[derive(ShaderIo, Clone, Copy)]
pub struct Twice {
    #[location(0)]
    #[location(1)]
    pub uv: Vec2,
}

#[derive(ShaderIo, Clone, Copy)]
pub struct Far {
    #[location(64)]
    pub uv: Vec2,
}

#[derive(Uniform, Clone, Copy)]
pub struct Block {
    pub x: f32,
}

#[shader(fragment)]
pub fn far_group(#[uniform(group = 9, binding = 0)] b: Block) -> Vec4 {
    vec4(b.x, 0.0, 0.0, 1.0)
}

#[shader(fragment)]
pub fn far_binding(#[uniform(binding = 1000)] b: Block) -> Vec4 {
    vec4(b.x, 0.0, 0.0, 1.0)
}

#[shader(fragment)]
pub fn binding_twice(#[uniform(binding = 0, binding = 1)] b: Block) -> Vec4 {
    vec4(b.x, 0.0, 0.0, 1.0)
}

#[shader(vertex)]
pub fn two_locations(#[location(0)] #[location(1)] p: Vec4) -> Vec4 {
    p
}

fn main() {}
