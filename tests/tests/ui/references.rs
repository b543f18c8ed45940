use toon_core::dsl::*;

#[shader]
pub fn by_reference(v: &Vec3, tex: &Texture2d, s: &Sampler) -> f32 {
    let t = &tex;
    v.x + sample(tex, s, vec2(0.0, 0.0)).x
}

fn main() {}
