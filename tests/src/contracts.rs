//! The hard values every uniform member is sent by the contract tests, and a way to set
//! one member of a material by name.

use toon_core::dsl::{Vec3, Vec4};
use toon_core::ir::ShaderStruct;
use toon_core::program::interface::Material;
use toon_core::scene::Scene;

/// The values every member is sent: the hard cases of `docs/numerics.md`.
pub const HARD: [f32; 7] = [
    f32::NAN,
    f32::INFINITY,
    f32::NEG_INFINITY,
    0.0,
    -1.0,
    -1.0e6,
    1.0e30,
];

/// `material` with its member `name` set to `x` (every component of a colour). Panics
/// for a name `Material` does not have, so a new member cannot go untested.
pub fn with_member(material: Material, name: &str, x: f32) -> Material {
    let mut m = material;
    match name {
        "ht_color" => m.ht_color = Vec3::splat(x),
        "emission_intensity" => m.emission_intensity = x,
        "outline_color" => m.outline_color = Vec4::splat(x),
        "outline_scale" => m.outline_scale = x,
        "outline_min_offset" => m.outline_min_offset = x,
        "outline_max_offset" => m.outline_max_offset = x,
        "repeat_rate" => m.repeat_rate = x,
        "ht_scale" => m.ht_scale = x,
        "ht_cutoff" => m.ht_cutoff = x,
        "ht_pattern_angle" => m.ht_pattern_angle = x,
        "min_fade" => m.min_fade = x,
        "max_fade" => m.max_fade = x,
        "outline_depth_offset" => m.outline_depth_offset = x,
        "outline_fade_width" => m.outline_fade_width = x,
        other => panic!("a member this test does not know: {other}"),
    }
    m
}

/// The default scene at 160x90 once per material member and hard value, with that
/// member of every object's material set to the value: `(member, value, scene)`.
pub fn hard_scenes() -> impl Iterator<Item = (&'static str, f32, Scene)> {
    let base = Scene::default_scene()
        .with_resolution(160, 90)
        .expect("resolution");
    Material::MEMBERS.iter().flat_map(move |member| {
        let base = base.clone();
        HARD.into_iter().map(move |x| {
            let mut scene = base.clone();
            for object in &mut scene.objects {
                object.material = with_member(object.material, member.name, x);
            }
            (member.name, x, scene)
        })
    })
}
