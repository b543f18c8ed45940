// A misspelt builtin is an error at its name, from the struct derive and from an entry
// point's parameter alike, naming the builtins there are.
use toon_core::dsl::*;

#[derive(ShaderIo, Clone, Copy, Debug, Default, PartialEq)]
pub struct Varyings {
    #[builtin(postion)]
    pub clip: Vec4,
    #[location(0)]
    pub uv: Vec2,
}

#[shader(fragment)]
pub fn front(#[builtin(front_face)] facing: bool, #[location(0)] uv: Vec2) -> Vec4 {
    vec4(uv.x, uv.y, 0.0, 1.0)
}

fn main() {}
