//! The chapter's Figure 3.4, stage by stage: fragment programs with the toon pass's
//! inputs and bindings that stop at one step of the composition, so both renderers can
//! draw each stage of the same scene.

use super::interface::{Material, SceneUniforms};
use super::toon::ToonVaryings;
use crate::dsl::*;
use crate::ir::{IrError, ModuleBuilder};
use crate::shading::*;

/// One panel of Figure 3.4.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// (a) The albedo: the diffuse map.
    Albedo,
    /// (b) Flat shading through the light ramp.
    FlatRamp,
    /// (c) Soft light of (b) over (a).
    SoftLight,
    /// (d) Halftone over the flat shading.
    Halftone,
    /// (e) The outline alone (the object's interior drawn white).
    Outline,
    /// (f) The final image.
    Final,
}

impl Stage {
    /// Every stage, in the figure's order.
    pub const ALL: [Stage; 6] = [
        Stage::Albedo,
        Stage::FlatRamp,
        Stage::SoftLight,
        Stage::Halftone,
        Stage::Outline,
        Stage::Final,
    ];

    /// The panel's caption.
    pub fn label(self) -> &'static str {
        match self {
            Stage::Albedo => "(a) albedo",
            Stage::FlatRamp => "(b) flat shading through the ramp",
            Stage::SoftLight => "(c) soft light of (b) over (a)",
            Stage::Halftone => "(d) halftone over the flat shading",
            Stage::Outline => "(e) the outline",
            Stage::Final => "(f) final",
        }
    }

    /// The fragment entry point of [`module`] that draws this stage's toon pass.
    pub fn fragment_entry(self) -> &'static str {
        match self {
            Stage::Albedo => stage_albedo_fs::NAME,
            Stage::FlatRamp => stage_flat_ramp_fs::NAME,
            Stage::SoftLight => stage_soft_light_fs::NAME,
            Stage::Halftone => stage_halftone_fs::NAME,
            Stage::Outline => stage_outline_fs::NAME,
            Stage::Final => super::toon::toon_fs::NAME,
        }
    }

    /// Whether the outline pass is drawn in this stage.
    pub fn outline(self) -> bool {
        matches!(self, Stage::Outline | Stage::Final)
    }
}

/// Flat shading: the ramp at `NdL` of the face normal.
#[shader]
pub fn flat_ramp(
    normal: Vec3,
    light_direction: Vec3,
    ramp: &Texture2d,
    ramp_sampler: &Sampler,
) -> f32 {
    let n_dot_l = saturate(dot(normalize(normal), normalize(light_direction)));
    ramp_sample(ramp, ramp_sampler, n_dot_l)
}

/// (a) The albedo.
#[shader(fragment)]
#[allow(clippy::too_many_arguments, unused_variables)]
pub fn stage_albedo_fs(
    v: ToonVaryings,
    #[uniform(binding = 0)] scene: SceneUniforms,
    #[uniform(binding = 1)] material: Material,
    #[texture(binding = 2, color_space = srgb)] diffuse_map: &Texture2d,
    #[texture(binding = 3, color_space = linear)] light_ramp: &Texture2d,
    #[texture(binding = 4, color_space = srgb)] emission_map: &Texture2d,
    #[sampler(binding = 6, filter = linear, address = repeat)] linear_sampler: &Sampler,
    #[sampler(binding = 7, filter = nearest, address = clamp_to_edge)] ramp_sampler: &Sampler,
) -> Vec4 {
    let diffuse = sample(diffuse_map, linear_sampler, v.uv).xyz();
    let color = gamma_convert(diffuse);
    vec4(color.x, color.y, color.z, 1.0)
}

/// (b) Flat shading through the ramp (the ramp value itself, before the chapter's
/// halving).
#[shader(fragment)]
#[allow(clippy::too_many_arguments, unused_variables)]
pub fn stage_flat_ramp_fs(
    v: ToonVaryings,
    #[uniform(binding = 0)] scene: SceneUniforms,
    #[uniform(binding = 1)] material: Material,
    #[texture(binding = 2, color_space = srgb)] diffuse_map: &Texture2d,
    #[texture(binding = 3, color_space = linear)] light_ramp: &Texture2d,
    #[texture(binding = 4, color_space = srgb)] emission_map: &Texture2d,
    #[sampler(binding = 6, filter = linear, address = repeat)] linear_sampler: &Sampler,
    #[sampler(binding = 7, filter = nearest, address = clamp_to_edge)] ramp_sampler: &Sampler,
) -> Vec4 {
    let ramp = flat_ramp(v.normal, scene.light_direction, light_ramp, ramp_sampler);
    let color = gamma_convert(Vec3::splat(ramp));
    vec4(color.x, color.y, color.z, 1.0)
}

/// (c) Soft light of the flat shading (`lbtn`) over the albedo, without halftone.
#[shader(fragment)]
#[allow(clippy::too_many_arguments, unused_variables)]
pub fn stage_soft_light_fs(
    v: ToonVaryings,
    #[uniform(binding = 0)] scene: SceneUniforms,
    #[uniform(binding = 1)] material: Material,
    #[texture(binding = 2, color_space = srgb)] diffuse_map: &Texture2d,
    #[texture(binding = 3, color_space = linear)] light_ramp: &Texture2d,
    #[texture(binding = 4, color_space = srgb)] emission_map: &Texture2d,
    #[sampler(binding = 6, filter = linear, address = repeat)] linear_sampler: &Sampler,
    #[sampler(binding = 7, filter = nearest, address = clamp_to_edge)] ramp_sampler: &Sampler,
) -> Vec4 {
    let diffuse = sample(diffuse_map, linear_sampler, v.uv).xyz();
    let lbtn = flat_ramp(v.normal, scene.light_direction, light_ramp, ramp_sampler) * 0.5;
    let color = gamma_convert(softlight(Vec3::splat(lbtn), diffuse));
    vec4(color.x, color.y, color.z, 1.0)
}

/// (d) The halftone dots over the flat shading (`htColor`, shown at the ramp's scale).
#[shader(fragment)]
#[allow(clippy::too_many_arguments, unused_variables)]
pub fn stage_halftone_fs(
    v: ToonVaryings,
    #[uniform(binding = 0)] scene: SceneUniforms,
    #[uniform(binding = 1)] material: Material,
    #[texture(binding = 2, color_space = srgb)] diffuse_map: &Texture2d,
    #[texture(binding = 3, color_space = linear)] light_ramp: &Texture2d,
    #[texture(binding = 4, color_space = srgb)] emission_map: &Texture2d,
    #[sampler(binding = 6, filter = linear, address = repeat)] linear_sampler: &Sampler,
    #[sampler(binding = 7, filter = nearest, address = clamp_to_edge)] ramp_sampler: &Sampler,
) -> Vec4 {
    let cam_dist = length(v.world_position - scene.camera_position);
    let ht_alpha_fade = camera_fade(cam_dist, material.min_fade, material.max_fade);
    let n_dot_l = saturate(dot(normalize(v.normal), normalize(scene.light_direction)));
    let ramp = ramp_sample(light_ramp, ramp_sampler, n_dot_l);
    let dot_size = (1.0 - n_dot_l) * material.ht_scale;
    let ht_cutoff = step(material.ht_cutoff, dot_size);
    let ht = screen_halftone(
        v.screen,
        material.ht_pattern_angle,
        material.repeat_rate,
        dot_size,
    ) * ht_cutoff
        * ht_alpha_fade;
    let color = gamma_convert(mix(Vec3::splat(ramp), material.ht_color, ht));
    vec4(color.x, color.y, color.z, 1.0)
}

/// (e) The outline alone: the toon pass draws the object's interior white, so only the
/// hull's rim shows.
#[shader(fragment)]
#[allow(clippy::too_many_arguments, unused_variables)]
pub fn stage_outline_fs(
    v: ToonVaryings,
    #[uniform(binding = 0)] scene: SceneUniforms,
    #[uniform(binding = 1)] material: Material,
    #[texture(binding = 2, color_space = srgb)] diffuse_map: &Texture2d,
    #[texture(binding = 3, color_space = linear)] light_ramp: &Texture2d,
    #[texture(binding = 4, color_space = srgb)] emission_map: &Texture2d,
    #[sampler(binding = 6, filter = linear, address = repeat)] linear_sampler: &Sampler,
    #[sampler(binding = 7, filter = nearest, address = clamp_to_edge)] ramp_sampler: &Sampler,
) -> Vec4 {
    Vec4::ONE
}

/// The toon pass with every stage's fragment entry point (and `toon_fs` for the final
/// stage), sharing `toon_vs` and the bindings.
pub fn module() -> Result<naga::Module, IrError> {
    let mut mb = ModuleBuilder::new();
    super::toon::toon_vs::ir(&mut mb);
    stage_albedo_fs::ir(&mut mb);
    stage_flat_ramp_fs::ir(&mut mb);
    stage_soft_light_fs::ir(&mut mb);
    stage_halftone_fs::ir(&mut mb);
    stage_outline_fs::ir(&mut mb);
    super::toon::toon_fs::ir(
        &mut mb,
        super::effects::Effects::ALL,
        super::numerics::Numerics::default(),
    );
    mb.finish()
}
