//! Halftone swim: how far the dot pattern slides relative to the surface between two
//! frames, in pixels. For each pixel of frame t+1 inside a dot region (where the
//! halftone is drawn: a material with the halftone, a dot size at or above the cut-off,
//! a camera fade above 0), the surface point it shows is carried back to frame t by the
//! object's known transforms and projected with frame t's camera. The pattern's
//! position under that point moved by the difference of the two places in the pattern's
//! own coordinates, converted to pixels. The chapter's pattern is fixed to the screen
//! (`screen`), so there it is how far the point moved on screen.

use glam::{Mat4, Vec2, Vec3, Vec4};
use serde::Serialize;

use super::Spread;
use crate::dsl::Vec4x4;
use crate::program::effects::Effects;
use crate::program::forms::fade;
use crate::scene::motion::Motion;
use crate::scene::Scene;
use crate::sim::{render_linear_with, SimError, SimOptions, ToonContext};

/// What one halftone anchoring mode's dots do over an animation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SwimReport {
    /// The anchoring mode: `screen`, the chapter's pattern fixed to the screen (the one
    /// mode the program has).
    pub mode: &'static str,
    /// The pattern's slide over the surface between consecutive frames, in pixels, over
    /// every dot-region pixel of every pair of frames; `None` when no pixel of any
    /// frame was in a dot region.
    pub swim_px: Option<Spread>,
    /// How many pixel samples that is.
    pub samples: usize,
    /// Over how many pairs of consecutive frames.
    pub frame_pairs: u32,
}

/// The swim of the halftone's modes over `frames` frames of `motion` (at least 2),
/// rendered on the CPU simulator at the scene's size with `options`' numerics.
pub fn measure(
    scene: &Scene,
    motion: &Motion,
    frames: u32,
    options: &SimOptions,
) -> Result<Vec<SwimReport>, SimError> {
    let mut screen = Vec::new();
    let mut before = motion.scene_at(scene, 0, frames);
    for frame in 1..frames {
        let after = motion.scene_at(scene, frame, frames);
        screen.extend(screen_swim(&before, &after, options)?);
        before = after;
    }
    let samples = screen.len();
    Ok(vec![SwimReport {
        mode: "screen",
        swim_px: Spread::of(&mut screen),
        samples,
        frame_pairs: frames.saturating_sub(1),
    }])
}

/// Per dot-region pixel of `after`, how far its surface point moved on screen since
/// `before` (the same scene one frame earlier, with the same objects): the swim of a
/// pattern fixed to the screen.
pub fn screen_swim(
    before: &Scene,
    after: &Scene,
    options: &SimOptions,
) -> Result<Vec<f64>, SimError> {
    let points = surface_points(after, options)?;
    let (width, height) = (after.width as f32, after.height as f32);
    // Per object, world space at t+1 to clip space at t: back to object space, out
    // with the object's transform at t, through frame t's camera.
    let back: Vec<Mat4> = (after.objects.iter().zip(&before.objects))
        .map(|(now, then)| {
            before.uniforms(then).view_proj * then.transform * now.transform.inverse()
        })
        .collect();
    let mut swim = Vec::with_capacity(points.len());
    for point in points {
        let Some(back) = back.get(point.object) else {
            continue;
        };
        let clip = *back * point.world.extend(1.0);
        // Behind frame t's camera the point had no place on screen.
        if clip.w <= f32::EPSILON {
            continue;
        }
        let ndc = Vec2::new(clip.x, clip.y) / clip.w;
        let then_px = Vec2::new((ndc.x * 0.5 + 0.5) * width, (0.5 - ndc.y * 0.5) * height);
        swim.push(f64::from(point.pixel.distance(then_px)));
    }
    Ok(swim)
}

/// One pixel of a frame inside a dot region.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SurfacePoint {
    /// The pixel's centre, in pixels from the top-left corner.
    pub pixel: Vec2,
    /// The world-space point the pixel shows.
    pub world: Vec3,
    /// The index of the object it belongs to in the scene.
    pub object: usize,
}

/// The dot-region pixels of `scene` with the points they show: the toon pass drawn
/// with a fragment stage that writes each pixel's world position and object (the
/// outline pass left out, so every pixel is the surface's own).
pub fn surface_points(scene: &Scene, options: &SimOptions) -> Result<Vec<SurfacePoint>, SimError> {
    let mut probe = scene.clone();
    probe.background = Vec4::ZERO;
    let models: Vec<Mat4> = probe.objects.iter().map(|o| o.transform).collect();
    let fragment = |cx: &ToonContext<'_>, v: crate::program::toon::ToonVaryingsLanes| {
        let object = models.iter().position(|m| *m == cx.uniforms.model);
        let light = cx.uniforms.light_direction.normalize_or_zero();
        Vec4x4::from_fn(|l| {
            let world = v.world_position.lane(l);
            let tag = match object {
                Some(i) if in_dot_region(cx, light, world, v.normal.lane(l)) => (i + 1) as f32,
                _ => 0.0,
            };
            world.extend(tag)
        })
    };
    let options = SimOptions {
        outline: false,
        ..*options
    };
    let colors = render_linear_with(&probe, &options, &fragment)?;
    let width = probe.width as usize;
    Ok(colors
        .iter()
        .enumerate()
        .filter(|(_, c)| c.w >= 1.0)
        .map(|(i, c)| SurfacePoint {
            pixel: Vec2::new((i % width) as f32 + 0.5, (i / width) as f32 + 0.5),
            world: c.truncate(),
            object: c.w as usize - 1,
        })
        .collect())
}

/// Whether the toon pass draws halftone dots at this point: the material has the
/// halftone and a positive rate, the dot size `(1 - n·l) * ht_scale` reaches the
/// cut-off, and the program's camera fade has not removed the pattern. `light` is the unit
/// direction towards the light.
fn in_dot_region(cx: &ToonContext<'_>, light: Vec3, world: Vec3, normal: Vec3) -> bool {
    let m = &cx.material;
    let n_dot_l = normal.normalize_or_zero().dot(light).clamp(0.0, 1.0);
    let dot_size = (1.0 - n_dot_l) * m.ht_scale;
    let distance = world.distance(cx.uniforms.camera_position);
    cx.effects.contains(Effects::HALFTONE)
        && m.repeat_rate > 0.0
        && dot_size > 0.0
        && dot_size >= m.ht_cutoff
        && fade(distance, m.min_fade, m.max_fade) > 0.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::motion::MotionPath;

    #[test]
    fn a_pattern_fixed_to_the_screen_swims_by_the_objects_own_screen_motion() {
        // The default scene's near sphere moved 0.1 units along x per frame, the camera
        // still: each of its points moves by 0.1 units at its depth on screen.
        let mut scene = Scene::default_scene().with_resolution(640, 360).unwrap();
        scene.objects.truncate(1);
        let (step, frames) = (0.1, 3);
        let path = MotionPath::from_toml_str(
            "[[object]]\nname = \"near sphere\"\ntime = 0.0\n\n\
             [[object]]\nname = \"near sphere\"\ntime = 1.0\ntranslation = [0.2, 0.0, 0.0]\n",
            "path.toml",
            &scene,
        )
        .unwrap();
        let reports = measure(&scene, &Motion::Path(path), frames, &SimOptions::default()).unwrap();
        let screen = &reports[0];
        assert_eq!((screen.mode, screen.frame_pairs), ("screen", 2));
        assert!(screen.samples > 100, "{screen:?}");
        // 0.1 units at the object's distance, in pixels: the object's centre projected
        // before and after. The sphere's visible points lie within its radius of that
        // depth, nearer ones moving more, so the median lies within their spread.
        let object = &scene.objects[0];
        let centre = object.transform.transform_point3(Vec3::ZERO);
        let px = |p: Vec3| {
            let c = scene.uniforms(object).view_proj * p.extend(1.0);
            Vec2::new(c.x / c.w * 0.5, -c.y / c.w * 0.5) * Vec2::new(640.0, 360.0)
        };
        let expected = f64::from(px(centre + Vec3::X * step).distance(px(centre)));
        let depth = f64::from(centre.distance(scene.camera.position));
        let radius = 1.0; // the default scene's sphere is a unit sphere, unscaled
        let swim = screen.swim_px.unwrap();
        assert!(
            swim.median > expected * 0.98 && swim.median < expected * depth / (depth - radius),
            "median {} against {expected} (depth {depth})",
            swim.median
        );
    }
}
