use toon_core::dsl::*;

#[derive(Clone, Copy, Default)]
pub struct Knobs {
    pub smooth: bool,
}

// Only entry points take build-time choices.
#[shader]
pub fn helper(#[specialize] knobs: Knobs, x: f32) -> f32 {
    x
}

#[shader(fragment)]
pub fn misuse(#[specialize] knobs: Knobs, #[location(0)] x: f32) -> Vec4 {
    // A build-time choice is not a shader value.
    let k = knobs;
    // Nor can a condition mix it with one.
    let y = if knobs.smooth && x > 0.5 { 1.0 } else { 0.0 };
    vec4(x, y, 0.0, 1.0)
}

#[shader(fragment)]
pub fn bound(#[specialize] #[location(1)] knobs: Knobs) -> Vec4 {
    vec4(0.0, 0.0, 0.0, 1.0)
}

fn main() {}
