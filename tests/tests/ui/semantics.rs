use toon_core::dsl::*;

// A semantic's type is checked at its token.
#[derive(Uniform, Clone, Copy)]
pub struct WrongType {
    #[semantic(MODEL)]
    pub model: Vec3,
}

// Names outside the closed list, and semantics of the other place.
#[derive(Uniform, Clone, Copy)]
pub struct Misplaced {
    #[semantic(MODEL_MATRIX)]
    pub a: Mat4,
    #[semantic(POSITION)]
    pub b: Vec3,
    #[semantic(_CUSTOM)]
    pub c: Vec3,
}

#[derive(ShaderIo, Clone, Copy)]
pub struct Inputs {
    #[location(0)]
    #[semantic(LIGHT_DIRECTION)]
    pub light: Vec3,
    #[location(1)]
    #[semantic(TEXCOORD_0)]
    pub uv: Vec3,
    #[location(2)]
    #[semantic(_lower)]
    pub lower: Vec3,
}

// A colour is a vector, and a uniform member's.
#[derive(Uniform, Clone, Copy)]
pub struct Colours {
    #[color]
    pub scalar: f32,
    #[color(cmyk)]
    pub unknown: Vec3,
}

// Binding set-up: each key on the resource it describes, with a value it takes.
#[shader(fragment)]
pub fn bindings(
    #[texture(binding = 0, color_space = rgb)] a: &Texture2d,
    #[sampler(binding = 1, filter = bilinear)] b: &Sampler,
    #[sampler(binding = 2, address = mirror)] c: &Sampler,
    #[texture(binding = 3, filter = linear)] d: &Texture2d,
) -> Vec4 {
    sample(a, b, Vec2::ZERO) + sample(d, c, Vec2::ZERO)
}

// A parameter's semantic needs a location on a vertex entry point.
#[shader(vertex)]
pub fn placed(#[semantic(POSITION)] p: Vec4, #[location(0)] #[semantic(MODEL)] q: Vec4) -> Vec4 {
    p + q
}

fn main() {}
