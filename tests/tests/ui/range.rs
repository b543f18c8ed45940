use toon_core::dsl::*;

// A range needs both bounds.
#[derive(Uniform, Clone, Copy)]
pub struct OneBound {
    #[range(0.0)]
    pub x: f32,
}

// Only `nan = V` and `wrap` may follow them, each once.
#[derive(Uniform, Clone, Copy)]
pub struct UnknownKey {
    #[range(0.0, 1.0, clamp)]
    pub x: f32,
}

#[derive(Uniform, Clone, Copy)]
pub struct TwiceWrapped {
    #[range(-1.0, 1.0, wrap, wrap)]
    pub angle: f32,
}

// A range is what a host uploads: it belongs on uniform members only.
#[derive(ShaderIo, Clone, Copy)]
pub struct Varyings {
    #[location(0)]
    #[range(0.0, 1.0)]
    pub uv: Vec2,
}

fn main() {}
