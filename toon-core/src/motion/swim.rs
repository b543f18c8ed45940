//! Halftone swim: how far the dot pattern slides relative to the surface between two
//! frames, in pixels. For each pixel of frame t+1 inside a dot region (where the
//! halftone is drawn: a material with the halftone, a dot size at or above the cut-off,
//! a camera fade above 0), the surface point it shows is carried back to frame t by the
//! object's known transforms. The pattern's position under that point in each frame
//! (each anchoring mode's own, as the program computes it: `program::forms`) differs by
//! how far the pattern slid over the surface, which the pattern's scale at the pixel
//! turns into pixels. The chapter's pattern is fixed to the screen (`screen`), so there
//! it is how far the point moved on screen.

use glam::{Mat2, Mat4, Vec2, Vec3, Vec4};
use serde::Serialize;

use super::Spread;
use crate::dsl::Vec4x4;
use crate::program::effects::{Effects, HalftoneAnchor};
use crate::program::forms::{fade, object_screen, pattern_uv, round_screen};
use crate::program::interface::SceneUniforms;
use crate::scene::motion::Motion;
use crate::scene::Scene;
use crate::sim::{render_linear_with, SimError, SimOptions, ToonContext};

/// What one halftone anchoring mode's dots do over an animation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SwimReport {
    /// The anchoring mode ([`HalftoneAnchor::name`]): `screen`, the chapter's pattern
    /// fixed to the screen; `round`, the same with round dots; `object`, the pattern
    /// anchored to the object's projected pivot.
    pub mode: &'static str,
    /// The pattern's slide over the surface between consecutive frames, in pixels, over
    /// every dot-region pixel of every pair of frames; `None` when no pixel of any
    /// frame was in a dot region.
    pub swim_px: Option<Spread>,
    /// The dots' shape on screen: the widest over the narrowest extent of a round cell
    /// of the pattern in pixels, over the same pixels (1 for round dots; the frame's
    /// aspect ratio for the chapter's).
    pub dot_aspect: Option<Spread>,
    /// How many pixel samples that is.
    pub samples: usize,
    /// Over how many pairs of consecutive frames.
    pub frame_pairs: u32,
}

/// The swim of each halftone anchoring mode ([`HalftoneAnchor::ALL`]) over `frames`
/// frames of `motion` (at least 2), rendered on the CPU simulator at the scene's size
/// with `options`' numerics. The dot regions are the scene's own; only where the
/// pattern lies in them differs between the modes.
pub fn measure(
    scene: &Scene,
    motion: &Motion,
    frames: u32,
    options: &SimOptions,
) -> Result<Vec<SwimReport>, SimError> {
    measure_with_progress(scene, motion, frames, options, &mut || {})
}

/// How many frames [`measure`] renders over `frames` frames: one for each after the
/// first (the first one's positions need no picture).
pub fn renders(frames: u32) -> u64 {
    u64::from(frames.saturating_sub(1))
}

/// [`measure`], calling `rendered` after each frame it renders ([`renders`] in all),
/// so that a caller can show how far a long measure has come.
pub fn measure_with_progress(
    scene: &Scene,
    motion: &Motion,
    frames: u32,
    options: &SimOptions,
    rendered: &mut dyn FnMut(),
) -> Result<Vec<SwimReport>, SimError> {
    let mut per_mode: Vec<(Vec<f64>, Vec<f64>)> =
        vec![Default::default(); HalftoneAnchor::ALL.len()];
    let mut before = motion.scene_at(scene, 0, frames);
    for frame in 1..frames {
        let after = motion.scene_at(scene, frame, frames);
        let points = surface_points(&after, options)?;
        rendered();
        for (anchor, (swim, aspect)) in HalftoneAnchor::ALL.into_iter().zip(&mut per_mode) {
            for sample in slides(&before, &after, &points, anchor) {
                swim.push(sample.swim_px);
                aspect.push(sample.dot_aspect);
            }
        }
        before = after;
    }
    Ok(HalftoneAnchor::ALL
        .into_iter()
        .zip(per_mode)
        .map(|(anchor, (mut swim, mut aspect))| SwimReport {
            mode: anchor.name(),
            samples: swim.len(),
            swim_px: Spread::of(&mut swim),
            dot_aspect: Spread::of(&mut aspect),
            frame_pairs: frames.saturating_sub(1),
        })
        .collect())
}

/// One dot-region pixel's measure under one anchoring.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Slide {
    /// How far the pattern slid over the surface point since the frame before, pixels.
    pub swim_px: f64,
    /// The widest over the narrowest extent of a round pattern cell there, on screen.
    pub dot_aspect: f64,
}

/// Per dot-region pixel of `after` (`points`, from [`surface_points`]), how far the
/// pattern laid by `anchor` slid over its surface point since `before` (the same scene
/// one frame earlier, with the same objects). A point that was behind frame t's camera,
/// or whose pattern has no scale there, gives no sample.
pub fn slides(
    before: &Scene,
    after: &Scene,
    points: &[SurfacePoint],
    anchor: HalftoneAnchor,
) -> Vec<Slide> {
    // Per object, world space at t+1 to world space at t: back to object space, out
    // with the object's transform at t.
    let back: Vec<(Mat4, SceneUniforms, SceneUniforms)> = (after.objects.iter())
        .zip(&before.objects)
        .map(|(now, then)| {
            (
                then.transform * now.transform.inverse(),
                before.uniforms(then),
                after.uniforms(now),
            )
        })
        .collect();
    let (width, height) = (after.width as f32, after.height as f32);
    let mut out = Vec::with_capacity(points.len());
    for point in points {
        let Some((back, then, now)) = back.get(point.object) else {
            continue;
        };
        let then_world = back.transform_point3(point.world);
        let then_clip = then.view_proj * then_world.extend(1.0);
        // Behind frame t's camera the point had no place on screen.
        if then_clip.w <= f32::EPSILON {
            continue;
        }
        let clip = now.view_proj * point.world.extend(1.0);
        let here = pattern_at(anchor, now, clip);
        let slid = here - pattern_at(anchor, then, then_clip);
        // The pattern's scale at the pixel: its position one pixel to the right and one
        // down, at the point's depth (clip x and y move by 2 w / size per pixel).
        let step = |dx: f32, dy: f32| {
            let moved = clip
                + Vec4::new(
                    2.0 * clip.w * dx / width,
                    -2.0 * clip.w * dy / height,
                    0.0,
                    0.0,
                );
            pattern_at(anchor, now, moved) - here
        };
        let per_pixel = Mat2::from_cols(step(1.0, 0.0), step(0.0, 1.0));
        let det = per_pixel.determinant();
        if !det.is_normal() {
            continue;
        }
        let swim = per_pixel.inverse() * slid;
        out.push(Slide {
            swim_px: f64::from(swim.length()),
            dot_aspect: stretch(per_pixel),
        });
    }
    out
}

/// Where the pattern of `anchor` lies under the surface point at `clip` with
/// `uniforms`, as the program computes it before the cells (`program::forms`), the
/// pattern's rotation left out (it moves no distance).
fn pattern_at(anchor: HalftoneAnchor, uniforms: &SceneUniforms, clip: Vec4) -> Vec2 {
    let laid = match anchor {
        HalftoneAnchor::Screen => clip,
        HalftoneAnchor::Round => round_screen(clip, uniforms.viewport),
        HalftoneAnchor::Object => {
            let pivot = uniforms.view_proj * (uniforms.model * Vec4::W);
            object_screen(clip, pivot, uniforms.viewport)
        }
    };
    pattern_uv(laid, 0.0)
}

/// How much a round cell of the pattern is stretched on screen: the larger singular
/// value of the pixel-to-pattern map `m` over the smaller (a circle in the pattern is
/// an ellipse on screen whose axes are in the inverse ratio).
fn stretch(m: Mat2) -> f64 {
    let (a, b, c, d) = (
        f64::from(m.x_axis.x),
        f64::from(m.y_axis.x),
        f64::from(m.x_axis.y),
        f64::from(m.y_axis.y),
    );
    let sum = a * a + b * b + c * c + d * d;
    let det = (a * d - b * c).abs();
    let root = (sum * sum - 4.0 * det * det).max(0.0).sqrt();
    ((sum + root) / (sum - root).max(f64::MIN_POSITIVE)).sqrt()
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
    fn the_screen_pattern_swims_by_the_objects_screen_motion_and_the_object_pattern_not_at_all() {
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
        let mut renders_seen = 0;
        let reports = measure_with_progress(
            &scene,
            &Motion::Path(path),
            frames,
            &SimOptions::default(),
            &mut || renders_seen += 1,
        )
        .unwrap();
        assert_eq!(renders_seen, renders(frames), "one call per frame rendered");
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
        // The chapter's cells are the frame's aspect ratio wide (640 / 360), round ones
        // round; within f32 rounding of the one-pixel steps that measure them.
        let aspect = |r: &SwimReport| r.dot_aspect.unwrap().median;
        assert!((aspect(screen) - 640.0 / 360.0).abs() < 1e-3, "{screen:?}");
        let (round, object) = (&reports[1], &reports[2]);
        assert_eq!((round.mode, object.mode), ("round", "object"));
        assert!((aspect(round) - 1.0).abs() < 1e-3, "{round:?}");
        assert!((aspect(object) - 1.0).abs() < 1e-3, "{object:?}");
        // Round dots on the screen swim as the chapter's do; dots anchored to an object
        // that only moves stay on its surface, to f32 rounding of the clip positions.
        // The same screen displacement measured through a pattern scale that differs
        // by the aspect ratio, so the two differ only by f32 rounding: `toon motion`
        // gives equal medians and p95s within 3e-6 of each other; 1e-3 leaves room for
        // another machine's libm.
        let r = round.swim_px.unwrap();
        assert!(
            (r.median - swim.median).abs() < 1e-3 * swim.median,
            "{round:?}"
        );
        let o = object.swim_px.unwrap();
        assert!(o.p95 < 0.01, "{object:?}");
    }
}
