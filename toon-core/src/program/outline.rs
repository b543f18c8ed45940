//! The outline pass: the inverted hull, pushed along averaged normals by the
//! threshold map, drawn front-culled in one unlit colour.

use super::interface::{Material, SceneUniforms, ToonVertex};
use crate::dsl::*;
use crate::shading::outline_width;

/// Pushes the vertex along its averaged normal by the clamped threshold-map width
/// (sampled at level 0: the vertex stage has no derivatives).
#[shader(vertex)]
pub fn outline_vs(
    vertex: ToonVertex,
    #[uniform(binding = 0)] scene: SceneUniforms,
    #[uniform(binding = 1)] material: Material,
    #[texture(binding = 5)] outline_thickness_map: &Texture2d,
    #[sampler(binding = 6)] linear_sampler: &Sampler,
) -> Vec4 {
    let thickness = sample_level(outline_thickness_map, linear_sampler, vertex.uv, 0.0).x;
    let width = outline_width(
        thickness,
        material.outline_scale,
        material.outline_min_offset,
        material.outline_max_offset,
    );
    let pushed = vertex.position + normalize(vertex.smooth_normal) * width;
    scene.view_proj * (scene.model * vec4(pushed.x, pushed.y, pushed.z, 1.0))
}

/// The outline colour.
#[shader(fragment)]
pub fn outline_fs(#[uniform(binding = 1)] material: Material) -> Vec4 {
    material.outline_color
}
