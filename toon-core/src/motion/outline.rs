//! The outline on screen: its width in pixels against camera distance and field of
//! view, and its flicker, the share of its pixels that change between consecutive frames
//! of a slow orbit. Outline pixels are told apart by drawing the toon pass in one marker
//! colour and the outline in another, into the simulator's unencoded colours.

use glam::{Mat4, Vec3, Vec4};
use serde::Serialize;

use super::Spread;
use crate::dsl::Vec4x4;
use crate::mesh::generate::sphere;
use crate::program::effects::{Effects, OutlineWidth};
use crate::scene::motion::Motion;
use crate::scene::{Camera, Object, Scene};
use crate::sim::{render_linear_with, SimError, SimOptions, ToonContext};

/// What the toon pass writes in the probes: red.
const SURFACE: Vec4 = Vec4::new(1.0, 0.0, 0.0, 1.0);
/// What the outline pass writes: green.
const OUTLINE: Vec4 = Vec4::new(0.0, 1.0, 0.0, 1.0);

/// One outline width mode's behaviour on screen.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OutlineReport {
    /// The width mode: `world`, the chapter's push along the normals in object units;
    /// `pixels`, a width on screen; `world-thinfade`, the chapter's with the thin
    /// outline's fade.
    pub mode: &'static str,
    /// The push the sphere is drawn with, in the mode's unit (object units for `world`,
    /// pixels for `pixels`).
    pub setting: f32,
    /// The width in pixels below which the outline fades (`world-thinfade`), if it does.
    pub fade_width: Option<f32>,
    /// The outline's width in pixels at each distance and field of view.
    pub width_px: Vec<WidthSample>,
    /// The widest of those over the thinnest: 1 for a width constant on screen.
    pub widest_over_thinnest: f64,
    /// For `pixels`, the largest difference between a width and the setting, pixels.
    pub max_error_px: Option<f64>,
    /// The share of outline pixels that change between consecutive frames of the slow
    /// orbit, over its pairs of frames; `None` when no frame has an outline.
    pub flicker: Option<Spread>,
}

/// The outline's width on screen with the camera at one distance and field of view.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct WidthSample {
    /// The vertical field of view, degrees.
    pub fov_degrees: f32,
    /// The camera's distance from the sphere's centre, in the sphere's radii.
    pub distance: f32,
    /// The outline's width in pixels: the difference of the radii of the discs the
    /// outline and the sphere cover.
    pub width_px: f64,
}

/// `object` drawn in `mode` with a push of `push` in the mode's unit, fading below
/// `fade` pixels if given: its effects' width and fade options set, and its outline
/// offsets scaled so that the largest is `push` (the threshold map still shapes it as
/// before).
fn in_mode(mut object: Object, mode: OutlineWidth, push: f32, fade: Option<f32>) -> Object {
    object.effects = object.effects.with_outline_width(mode);
    object.effects.set(Effects::THIN_FADE, fade.is_some());
    object.effects = object.effects.normalized();
    object.material.outline_fade_width = fade.unwrap_or(0.0);
    let m = &mut object.material;
    let scale = if m.outline_max_offset > 0.0 {
        push / m.outline_max_offset
    } else {
        0.0
    };
    m.outline_scale *= scale;
    m.outline_min_offset *= scale;
    m.outline_max_offset = push;
    object
}

/// The outline's width on a unit sphere with `scene`'s first material in `mode` (fading
/// below `fade` pixels if given), its width fixed at `push` (in the mode's unit) so
/// that the threshold map does not vary it, seen from each of `distances` with each of
/// `fovs_degrees`, at the scene's size. A view where the sphere does not fit in the
/// frame gives no sample. A faded outline counts by its coverage.
pub fn widths(
    scene: &Scene,
    mode: OutlineWidth,
    push: f32,
    fade: Option<f32>,
    distances: &[f32],
    fovs_degrees: &[f32],
) -> Result<Vec<WidthSample>, SimError> {
    let views = Views {
        distances,
        fovs_degrees,
    };
    widths_with(scene, mode, push, fade, &views, &mut || {})
}

/// The views of the width measure.
struct Views<'a> {
    distances: &'a [f32],
    fovs_degrees: &'a [f32],
}

/// [`widths`], calling `rendered` after each view it renders.
fn widths_with(
    scene: &Scene,
    mode: OutlineWidth,
    push: f32,
    fade: Option<f32>,
    views: &Views<'_>,
    rendered: &mut dyn FnMut(),
) -> Result<Vec<WidthSample>, SimError> {
    let Views {
        distances,
        fovs_degrees,
    } = *views;
    let Some(first) = scene.objects.first() else {
        return Ok(Vec::new());
    };
    let mut object = in_mode(first.clone(), mode, push, fade);
    object.mesh = sphere(96, 48).expect("96 x 48 is within the sphere's limits");
    object.transform = Mat4::IDENTITY;
    object.material.outline_min_offset = push;
    let mut probe = Scene {
        objects: vec![object],
        camera: Camera {
            target: Vec3::ZERO,
            up: Vec3::Y,
            ..scene.camera
        },
        ..*scene
    };
    let mut samples = Vec::new();
    for &fov_degrees in fovs_degrees {
        for &distance in distances {
            probe.camera.position = Vec3::new(0.0, 0.0, distance);
            probe.camera.fov_y_degrees = fov_degrees;
            let pixels = mask(probe.clone())?;
            rendered();
            // A disc cut by the frame's edge has lost area: no width from it.
            if touches_the_border(&pixels, probe.width as usize) {
                continue;
            }
            let (surface, outline) = counts(&pixels);
            // Both cover discs: the sphere's silhouette and the pushed hull's.
            let radius = |area: f64| (area / std::f64::consts::PI).sqrt();
            samples.push(WidthSample {
                fov_degrees,
                distance,
                width_px: radius(surface + outline) - radius(surface),
            });
        }
    }
    Ok(samples)
}

/// The share of outline pixels that change between consecutive frames of `motion`
/// over `frames` frames: pixels in the outline of one frame and not the other, over
/// those in either, each pixel counted by its outline coverage (1 for an outline drawn
/// as it is; a fading outline's own, so a pixel that goes from 0.2 to 0.3 changes by
/// 0.1).
pub fn flicker(scene: &Scene, motion: &Motion, frames: u32) -> Result<Vec<f64>, SimError> {
    flicker_with(scene, motion, frames, &mut || {})
}

/// [`flicker`], calling `rendered` after each frame it renders.
fn flicker_with(
    scene: &Scene,
    motion: &Motion,
    frames: u32,
    rendered: &mut dyn FnMut(),
) -> Result<Vec<f64>, SimError> {
    let mut shares = Vec::new();
    let mut previous: Option<Vec<Pixel>> = None;
    for frame in 0..frames {
        let now = mask(motion.scene_at(scene, frame, frames))?;
        rendered();
        if let Some(before) = &previous {
            let (mut changed, mut either) = (0.0f64, 0.0f64);
            for (a, b) in before.iter().zip(&now) {
                let (was, is) = (f64::from(a.outline), f64::from(b.outline));
                changed += (was - is).abs();
                either += was.max(is);
            }
            if either > 0.0 {
                shares.push(changed / either);
            }
        }
        previous = Some(now);
    }
    Ok(shares)
}

/// The fade width the `world-thinfade` report draws with when the scene's first
/// material has none: 2 pixels, below which an outline drawn as it is breaks up into
/// pixels that come and go (see the world mode's flicker on `scenes/motion/far.toml`).
pub const MEASURE_FADE_WIDTH: f32 = 2.0;

/// [`widths`] and [`flicker`] for each width mode ([`OutlineWidth::ALL`]), then for
/// `world` with the thin outline's fade (`world-thinfade`, at the first material's
/// `outline_fade_width`, or [`MEASURE_FADE_WIDTH`] without one). The scene's first
/// material sets the push of its own mode; the other mode's push is the same outline at
/// the first view: in `pixels`, the width of `world`'s first sample (the first distance
/// and field of view where the sphere fits); in `world`, the push that gives the
/// material's pixels at the first distance and field of view. Every object of the
/// flicker's orbit is drawn in each mode with its outline scaled alike.
pub fn measure(
    scene: &Scene,
    distances: &[f32],
    fovs_degrees: &[f32],
    orbit: &Motion,
    frames: u32,
) -> Result<Vec<OutlineReport>, SimError> {
    measure_with_progress(scene, distances, fovs_degrees, orbit, frames, &mut || {})
}

/// The width modes [`measure`] reports: `world`, `pixels`, `world-thinfade`.
const MODES: u64 = 3;

/// How many frames [`measure`] renders: for each of its three modes every view of the
/// width measure (`distances` by `fovs_degrees`) and every frame of the flicker's
/// orbit. A scene without objects renders none.
pub fn renders(distances: &[f32], fovs_degrees: &[f32], frames: u32) -> u64 {
    MODES * ((distances.len() * fovs_degrees.len()) as u64 + u64::from(frames))
}

/// [`measure`], calling `rendered` after each frame it renders ([`renders`] in all),
/// so that a caller can show how far a long measure has come.
pub fn measure_with_progress(
    scene: &Scene,
    distances: &[f32],
    fovs_degrees: &[f32],
    orbit: &Motion,
    frames: u32,
    rendered: &mut dyn FnMut(),
) -> Result<Vec<OutlineReport>, SimError> {
    let views = Views {
        distances,
        fovs_degrees,
    };
    let Some(first) = scene.objects.first() else {
        return Ok(Vec::new());
    };
    let own = first.effects.outline_width();
    let push = first.material.outline_max_offset;
    // In its own mode the material's push is `world`'s, whose widths are measured here
    // once: their first sample (the first distance and field of view that fit) sets
    // `pixels`.
    let mut world_widths = None;
    let (world_push, pixel_push) = match own {
        OutlineWidth::World => {
            let measured = widths_with(scene, OutlineWidth::World, push, None, &views, rendered)?;
            let first = measured.first().map_or(push, |s| s.width_px as f32);
            world_widths = Some(measured);
            (push, first)
        }
        OutlineWidth::Pixels => {
            // A push of p radii at distance d is about p f / d pixels, f the pixels per
            // unit at one unit (half the height over tan of half the field of view).
            let (d, fov) = (
                distances.first().copied().unwrap_or(1.0),
                fovs_degrees.first().copied().unwrap_or(40.0),
            );
            let f = scene.height as f32 / 2.0 / (fov.to_radians() / 2.0).tan();
            (push * d / f, push)
        }
    };
    let fade_width = Some(first.material.outline_fade_width)
        .filter(|w| *w > 0.0)
        .unwrap_or(MEASURE_FADE_WIDTH);
    let modes: [_; MODES as usize] = [
        ("world", OutlineWidth::World, world_push, None),
        ("pixels", OutlineWidth::Pixels, pixel_push, None),
        (
            "world-thinfade",
            OutlineWidth::World,
            world_push,
            Some(fade_width),
        ),
    ];
    let mut reports = Vec::new();
    for (name, mode, setting, fade) in modes {
        let measured = if name == "world" {
            world_widths.take()
        } else {
            None
        };
        let width_px = match measured {
            Some(measured) => measured,
            None => widths_with(scene, mode, setting, fade, &views, rendered)?,
        };
        let (thinnest, widest) = width_px
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(lo, hi), s| {
                (lo.min(s.width_px), hi.max(s.width_px))
            });
        let max_error_px = (mode == OutlineWidth::Pixels).then(|| {
            width_px
                .iter()
                .map(|s| (s.width_px - f64::from(setting)).abs())
                .fold(0.0, f64::max)
        });
        let mut in_this_mode = scene.clone();
        in_this_mode.objects = (scene.objects.iter().cloned())
            .map(|o| {
                let push = o.material.outline_max_offset * setting / push.max(f32::MIN_POSITIVE);
                in_mode(o, mode, push, fade)
            })
            .collect();
        reports.push(OutlineReport {
            mode: name,
            setting,
            fade_width: fade,
            widest_over_thinnest: if thinnest > 0.0 {
                widest / thinnest
            } else {
                f64::INFINITY
            },
            width_px,
            max_error_px,
            flicker: Spread::of(&mut flicker_with(&in_this_mode, orbit, frames, rendered)?),
        });
    }
    Ok(reports)
}

/// What a probe's pixel shows: the toon pass, and how much outline colour covers it.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Pixel {
    /// The sphere's own surface.
    surface: bool,
    /// The outline's coverage: 1 drawn as it is, its alpha where it fades, 0 for none.
    outline: f32,
}

/// Each pixel of `scene` drawn with both passes, the toon pass in [`SURFACE`] and every
/// outline in [`OUTLINE`] (blended over the black background where it fades, so its
/// green is its coverage).
fn mask(mut probe: Scene) -> Result<Vec<Pixel>, SimError> {
    probe.background = Vec4::ZERO;
    for object in &mut probe.objects {
        object.material.outline_color = OUTLINE;
    }
    let fragment = |_: &ToonContext<'_>, _: crate::program::toon::ToonVaryingsLanes| {
        Vec4x4::from_fn(|_| SURFACE)
    };
    let options = SimOptions {
        outline: true,
        ..SimOptions::default()
    };
    Ok(render_linear_with(&probe, &options, &fragment)?
        .into_iter()
        .map(|c| Pixel {
            surface: c == SURFACE,
            outline: if c == SURFACE { 0.0 } else { c.y },
        })
        .collect())
}

/// Whether anything but the background lies on the outermost rows or columns.
fn touches_the_border(pixels: &[Pixel], width: usize) -> bool {
    let height = pixels.len() / width.max(1);
    pixels.iter().enumerate().any(|(i, p)| {
        let (x, y) = (i % width, i / width);
        (p.surface || p.outline > 0.0) && (x == 0 || y == 0 || x + 1 == width || y + 1 == height)
    })
}

/// The area the surface covers and the area the outline covers (by coverage), pixels.
fn counts(pixels: &[Pixel]) -> (f64, f64) {
    pixels.iter().fold((0.0, 0.0), |(s, o), p| {
        (s + f64::from(u8::from(p.surface)), o + f64::from(p.outline))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_world_width_outline_thins_with_distance_as_the_projection_says() {
        let scene = Scene::default_scene().with_resolution(640, 360).unwrap();
        let push = scene.objects[0].material.outline_max_offset;
        let samples = widths(
            &scene,
            OutlineWidth::World,
            push,
            None,
            &[3.5, 7.0],
            &[40.0],
        )
        .unwrap();
        for s in &samples {
            // A push of `push` radii at distance d: the hull's silhouette radius less
            // the sphere's, each asin(r / d) projected, in pixels of the 360 rows.
            let f = 180.0 / (s.fov_degrees.to_radians() / 2.0).tan() as f64;
            let silhouette = |r: f64| {
                let d = f64::from(s.distance);
                let half_angle = (r / d).asin();
                f * half_angle.tan()
            };
            let expected = silhouette(1.0 + f64::from(push)) - silhouette(1.0);
            // Point sampling puts a disc's area within about its perimeter of pixels:
            // over 2 pi r pixels that is half a pixel of radius at most.
            assert!(
                (s.width_px - expected).abs() < 0.5,
                "at {}: {} px against {expected}",
                s.distance,
                s.width_px
            );
        }
        assert!(
            samples[0].width_px > 1.5 * samples[1].width_px,
            "{samples:?}"
        );
        // Closer than 1 / sin(20°) = 2.92 radii the sphere overflows a 40° frame.
        assert!(
            widths(&scene, OutlineWidth::World, push, None, &[2.5], &[40.0])
                .unwrap()
                .is_empty()
        );
    }

    #[test]
    fn a_pixel_width_outline_keeps_its_width_at_every_distance_and_field_of_view() {
        let scene = Scene::default_scene().with_resolution(640, 360).unwrap();
        let samples = widths(
            &scene,
            OutlineWidth::Pixels,
            3.0,
            None,
            &[3.5, 7.0, 35.0],
            &[30.0, 60.0],
        )
        .unwrap();
        // Closer than 1 / sin(15°) = 3.86 radii the sphere overflows a 30° frame.
        assert_eq!(samples.len(), 5, "{samples:?}");
        for s in &samples {
            // The disc-area estimate is within half a pixel of radius (above).
            assert!((s.width_px - 3.0).abs() < 0.5, "{s:?}");
        }
    }

    #[test]
    fn a_fading_outline_keeps_its_weight_and_is_drawn_no_thinner_than_its_fade_width() {
        let scene = Scene::default_scene().with_resolution(640, 360).unwrap();
        let push = scene.objects[0].material.outline_max_offset;
        // Far enough for the chapter's outline to be under a pixel wide.
        let far = [30.0];
        let plain = widths(&scene, OutlineWidth::World, push, None, &far, &[40.0]).unwrap();
        let faded = widths(&scene, OutlineWidth::World, push, Some(3.0), &far, &[40.0]).unwrap();
        assert!(plain[0].width_px < 1.0, "{plain:?}");
        // Drawn 3 pixels wide at a coverage of its own width over 3: about the same
        // amount of outline colour (within the half pixel the disc estimate allows).
        assert!(
            (faded[0].width_px - plain[0].width_px).abs() < 0.5,
            "{faded:?} {plain:?}"
        );
        let mut sphere = scene.clone();
        sphere.objects.truncate(1);
        sphere.objects[0] = in_mode(
            sphere.objects[0].clone(),
            OutlineWidth::World,
            push,
            Some(3.0),
        );
        sphere.camera.position = sphere.camera.target + Vec3::new(0.0, 0.0, 30.0);
        let pixels = mask(sphere).unwrap();
        let partial = pixels
            .iter()
            .filter(|p| p.outline > 0.0 && p.outline < 1.0)
            .count();
        let full = pixels.iter().filter(|p| p.outline >= 1.0).count();
        assert!(partial > 50 && full == 0, "{partial} partial, {full} full");
    }

    #[test]
    fn the_measure_reports_each_frame_it_renders() {
        let scene = Scene::default_scene().with_resolution(160, 90).unwrap();
        let (distances, fovs, frames) = ([4.2, 10.5], [30.0], 2);
        let mut seen = 0;
        let orbit = Motion::Orbit { degrees: 1.0 };
        let reports =
            measure_with_progress(&scene, &distances, &fovs, &orbit, frames, &mut || seen += 1)
                .unwrap();
        assert_eq!(reports.len() as u64, MODES);
        assert_eq!(seen, renders(&distances, &fovs, frames));
    }

    #[test]
    fn an_outline_that_does_not_move_does_not_flicker() {
        let scene = Scene::default_scene().with_resolution(320, 180).unwrap();
        let still = flicker(&scene, &Motion::Orbit { degrees: 0.0 }, 3).unwrap();
        assert_eq!(still, vec![0.0, 0.0]);
        let moving = flicker(&scene, &Motion::Orbit { degrees: 20.0 }, 2).unwrap();
        assert!(moving[0] > 0.0, "{moving:?}");
    }
}
