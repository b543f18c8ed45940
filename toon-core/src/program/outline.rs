//! The outline pass: the inverted hull, pushed along averaged normals by the
//! threshold map, drawn front-culled in one unlit colour. Its options
//! ([`Effects::PIXELS`], [`Effects::DEPTH_OFFSET`], [`Effects::THIN_FADE`]) measure
//! the push in pixels, bias the hull back along the view ray, and fade a thin outline
//! out (`outline_fade_vs`, `outline_fade_fs`, drawn blended).

use super::effects::Effects;
use super::interface::{Material, SceneUniforms, ToonVertex};
use crate::dsl::*;
use crate::shading::outline_width;

/// Pushes the vertex along its averaged normal by the clamped threshold-map width
/// (sampled at level 0: the vertex stage has no derivatives): in object units (the
/// chapter's), or with [`Effects::PIXELS`] in pixels on screen. With
/// [`Effects::DEPTH_OFFSET`] the vertex then moves `outline_depth_offset` world units
/// away from the camera along its view ray, which leaves its place on screen as it was.
#[shader(vertex)]
pub fn outline_vs(
    #[specialize] effects: Effects,
    vertex: ToonVertex,
    #[uniform(binding = 0)] scene: SceneUniforms,
    #[uniform(binding = 1)] material: Material,
    #[texture(binding = 5, color_space = linear)] outline_thickness_map: &Texture2d,
    #[sampler(binding = 6, filter = linear, address = repeat)] linear_sampler: &Sampler,
) -> Vec4 {
    let width = threshold_width(
        vertex.uv,
        material.outline_scale,
        material.outline_min_offset,
        material.outline_max_offset,
        outline_thickness_map,
        linear_sampler,
    );
    if effects.intersects(Effects::OUTLINE_OPTIONS) {
        let pushed = if effects.contains(Effects::PIXELS) {
            vertex.position
        } else {
            vertex.position + normalize(vertex.smooth_normal) * width
        };
        let placed = scene.model * vec4(pushed.x, pushed.y, pushed.z, 1.0);
        let world = if effects.contains(Effects::DEPTH_OFFSET) {
            placed + away_from_camera(placed, scene.camera_position, material.outline_depth_offset)
        } else {
            placed
        };
        let clip = scene.view_proj * world;
        if effects.contains(Effects::PIXELS) {
            let n = normalize(vertex.smooth_normal);
            let along = scene.view_proj * (scene.model * vec4(n.x, n.y, n.z, 0.0));
            clip + pixel_push(clip, along, scene.viewport, width)
        } else {
            clip
        }
    } else {
        // The chapter's hull.
        let pushed = vertex.position + normalize(vertex.smooth_normal) * width;
        scene.view_proj * (scene.model * vec4(pushed.x, pushed.y, pushed.z, 1.0))
    }
}

/// The push of the threshold map at `uv` (sampled at level 0: the vertex stage has no
/// derivatives) through the material's scale and offsets: `shading::outline_width`.
/// (The three floats rather than the `Material` block: a block passed by value is a
/// copy of all of it in some targets.)
#[shader]
pub fn threshold_width(
    uv: Vec2,
    scale: f32,
    min_offset: f32,
    max_offset: f32,
    map: &Texture2d,
    sampler: &Sampler,
) -> f32 {
    let thickness = sample_level(map, sampler, uv, 0.0).x;
    outline_width(thickness, scale, min_offset, max_offset)
}

/// The step (a direction, `w = 0`) of `offset` world units from the point `world`
/// along the camera's ray through it, away from the camera at `camera`: nothing for a
/// point at the camera (or within 1e-19 of it, where the ray's length squared leaves
/// the normal floats), so that the step is finite for every finite input.
#[shader]
#[allow(clippy::manual_range_contains)] // shader code has no ranges
pub fn away_from_camera(world: Vec4, camera: Vec3, offset: f32) -> Vec4 {
    let ray = world.xyz() - camera;
    let length_squared = dot(ray, ray);
    let step = select(
        Vec3::ZERO,
        normalize(ray) * offset,
        length_squared >= MIN_NORMAL && length_squared <= MAX_FINITE,
    );
    vec4(step.x, step.y, step.z, 0.0)
}

/// The clip-space step that moves the vertex at `clip` by `width` pixels on a
/// `viewport`-sized target, in the direction its normal points on screen (`along`, the
/// normal as a clip-space direction): the derivative of the projected position along
/// the normal, `along.xy * clip.w - clip.xy * along.w` (over `clip.w^2`, which leaves
/// its direction alone), in pixels, made a unit vector, then `width` pixels of it back
/// in clip units at the vertex's depth. Nothing where the normal points along the view
/// ray (no direction on screen) or the direction does not fit in a float.
#[shader]
#[allow(clippy::manual_range_contains)] // shader code has no ranges
pub fn pixel_push(clip: Vec4, along: Vec4, viewport: Vec2, width: f32) -> Vec4 {
    let screen = (along.xy() * clip.w - clip.xy() * along.w) * viewport;
    let length_squared = dot(screen, screen);
    let unit = select(
        Vec2::ZERO,
        normalize(screen),
        length_squared >= MIN_NORMAL && length_squared <= MAX_FINITE,
    );
    let step = unit * (2.0 * width / viewport) * clip.w;
    vec4(step.x, step.y, 0.0, 0.0)
}

/// What the fading outline's vertex stage hands its fragment stage.
#[derive(ShaderIo, Clone, Copy, Debug, Default, PartialEq)]
pub struct OutlineVaryings {
    /// Clip-space position.
    #[builtin(position)]
    pub clip: Vec4,
    /// How much of the outline's colour covers the pixel: 1 for an outline at least
    /// `outline_fade_width` pixels wide, its width over that below.
    #[location(0)]
    pub coverage: f32,
}

/// [`outline_vs()`] for [`Effects::THIN_FADE`]: an outline narrower on screen than
/// `outline_fade_width` pixels is drawn that wide, with its colour's coverage its own
/// width over that, so that it fades out instead of breaking into pixels that come and
/// go between frames. The width on screen is the push's, projected at the vertex (in
/// pixels mode, the push itself). An outline under 1e-4 of the fade width is not
/// widened (its coverage is then under 1e-4 too).
#[shader(vertex)]
pub fn outline_fade_vs(
    #[specialize] effects: Effects,
    vertex: ToonVertex,
    #[uniform(binding = 0)] scene: SceneUniforms,
    #[uniform(binding = 1)] material: Material,
    #[texture(binding = 5, color_space = linear)] outline_thickness_map: &Texture2d,
    #[sampler(binding = 6, filter = linear, address = repeat)] linear_sampler: &Sampler,
) -> OutlineVaryings {
    let width = threshold_width(
        vertex.uv,
        material.outline_scale,
        material.outline_min_offset,
        material.outline_max_offset,
        outline_thickness_map,
        linear_sampler,
    );
    let fade_width = material.outline_fade_width;
    let p = vertex.position;
    let n = normalize(vertex.smooth_normal);
    let placed = scene.model * vec4(p.x, p.y, p.z, 1.0);
    if effects.contains(Effects::PIXELS) {
        let world = if effects.contains(Effects::DEPTH_OFFSET) {
            placed + away_from_camera(placed, scene.camera_position, material.outline_depth_offset)
        } else {
            placed
        };
        let clip = scene.view_proj * world;
        let along = scene.view_proj * (scene.model * vec4(n.x, n.y, n.z, 0.0));
        let thin = width < fade_width;
        let drawn = select(width, fade_width, thin);
        OutlineVaryings {
            clip: clip + pixel_push(clip, along, scene.viewport, drawn),
            coverage: select(1.0, max(width, 0.0) / fade_width, thin),
        }
    } else {
        let pushed = p + n * width;
        let tip = scene.model * vec4(pushed.x, pushed.y, pushed.z, 1.0);
        // The depth offset's step at the pushed point moves the vertex and its push
        // alike, so the push stays a straight line in world space.
        let back = if effects.contains(Effects::DEPTH_OFFSET) {
            away_from_camera(tip, scene.camera_position, material.outline_depth_offset)
        } else {
            Vec4::ZERO
        };
        let base = scene.view_proj * (placed + back);
        let clip = scene.view_proj * (tip + back);
        let on_screen = projected_pixels(base, clip, scene.viewport);
        let thin = on_screen < fade_width;
        // Clip space is affine in world space: the vertex pushed k times as far.
        let widen = select(
            1.0,
            fade_width / on_screen,
            thin && on_screen * 10000.0 >= fade_width,
        );
        OutlineVaryings {
            clip: base + (clip - base) * widen,
            coverage: select(1.0, on_screen / fade_width, thin),
        }
    }
}

/// How far apart the clip positions `a` and `b` are on a `viewport`-sized target, in
/// pixels; 0 unless both are in front of the camera (`w > 0`).
#[shader]
pub fn projected_pixels(a: Vec4, b: Vec4, viewport: Vec2) -> f32 {
    let apart = (b.xy() / b.w - a.xy() / a.w) * viewport * 0.5;
    select(0.0, length(apart), a.w > 0.0 && b.w > 0.0)
}

/// The fading outline's colour: the outline colour with its alpha times the coverage,
/// blended over what is drawn (`PipelineState::blend`).
#[shader(fragment)]
pub fn outline_fade_fs(v: OutlineVaryings, #[uniform(binding = 1)] material: Material) -> Vec4 {
    let c = material.outline_color;
    vec4(c.x, c.y, c.z, c.w * v.coverage)
}

/// The outline colour.
#[shader(fragment)]
pub fn outline_fs(#[uniform(binding = 1)] material: Material) -> Vec4 {
    material.outline_color
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pixel_push_moves_the_projected_vertex_by_its_width_in_pixels() {
        let viewport = Vec2::new(640.0, 360.0);
        let proj = glam::camera::rh::proj::directx::perspective(0.7, 640.0 / 360.0, 0.1, 100.0);
        let view =
            glam::camera::rh::view::look_at_mat4(Vec3::new(0.3, 0.2, 5.0), Vec3::ZERO, Vec3::Y);
        let pixels = |c: Vec4| Vec2::new(c.x / c.w, c.y / c.w) * viewport * 0.5;
        for (point, normal) in [
            (Vec3::new(1.0, 0.0, 0.0), Vec3::X),
            (
                Vec3::new(0.0, 1.0, 0.0),
                Vec3::new(0.0, 1.0, 0.2).normalize(),
            ),
            (
                Vec3::new(-0.7, -0.7, 0.1),
                Vec3::new(-0.7, -0.7, 0.1).normalize(),
            ),
        ] {
            let clip = proj * view * point.extend(1.0);
            let along = proj * view * normal.extend(0.0);
            for width in [0.5, 2.0, 7.0] {
                let moved = clip + pixel_push(clip, along, viewport, width);
                let step = pixels(moved) - pixels(clip);
                // Within f32 rounding of the projection (1e-4 px at 640 pixels).
                assert!((step.length() - width).abs() < 1e-3, "{point}: {step}");
                // Along the normal's direction on screen.
                let ahead =
                    pixels(proj * view * (point + normal * 1e-3).extend(1.0)) - pixels(clip);
                assert!(
                    step.normalize().dot(ahead.normalize()) > 0.9999,
                    "{step} {ahead}"
                );
                assert_eq!((moved.z, moved.w), (clip.z, clip.w));
            }
        }
    }

    #[test]
    fn the_pushes_are_finite_in_their_hard_cases() {
        let viewport = Vec2::new(640.0, 360.0);
        // The normal along the view ray: no direction on screen, no push.
        let clip = Vec4::new(0.0, 0.0, 0.5, 2.0);
        assert_eq!(
            pixel_push(clip, Vec4::new(0.0, 0.0, 1.0, 1.0), viewport, 3.0),
            Vec4::ZERO
        );
        // A direction too large for a float.
        let huge = Vec4::splat(f32::MAX);
        assert!(pixel_push(huge, -huge, viewport, 3.0).is_finite());
        // A vertex behind the camera still moves by a finite step.
        let behind = Vec4::new(1.0, 0.5, -0.2, -1.0);
        assert!(pixel_push(behind, Vec4::new(1.0, 0.0, 0.0, 0.0), viewport, 3.0).is_finite());
        // At the camera there is no ray to move along.
        let at = Vec3::new(1.0, 2.0, 3.0);
        assert_eq!(away_from_camera(at.extend(1.0), at, 0.5), Vec4::ZERO);
        assert_eq!(
            away_from_camera((at + 1e-30).extend(1.0), at, 0.5),
            Vec4::ZERO
        );
        let step = away_from_camera(Vec4::new(1.0, 2.0, 7.0, 1.0), at, 0.5);
        assert!(
            (step - Vec4::new(0.0, 0.0, 0.5, 0.0)).length() < 1e-6,
            "{step}"
        );
    }
}
