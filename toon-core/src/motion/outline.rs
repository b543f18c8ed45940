//! The outline on screen: its width in pixels against camera distance and field of
//! view, and its flicker, the share of its pixels that change between consecutive frames
//! of a slow orbit. Outline pixels are told apart by drawing the toon pass in one marker
//! colour and the outline in another, into the simulator's unencoded colours.

use glam::{Mat4, Vec3, Vec4};
use serde::Serialize;

use super::Spread;
use crate::dsl::Vec4x4;
use crate::mesh::generate::sphere;
use crate::scene::motion::Motion;
use crate::scene::{Camera, Scene};
use crate::sim::{render_linear_with, SimError, SimOptions, ToonContext};

/// What the toon pass writes in the probes: red.
const SURFACE: Vec4 = Vec4::new(1.0, 0.0, 0.0, 1.0);
/// What the outline pass writes: green.
const OUTLINE: Vec4 = Vec4::new(0.0, 1.0, 0.0, 1.0);

/// One outline width mode's behaviour on screen.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OutlineReport {
    /// The width mode: `world`, the chapter's push along the normals in object units
    /// (the one mode the program has).
    pub mode: &'static str,
    /// The outline's width in pixels at each distance and field of view.
    pub width_px: Vec<WidthSample>,
    /// The widest of those over the thinnest: 1 for a width constant on screen.
    pub widest_over_thinnest: f64,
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

/// The outline's width on a unit sphere with `scene`'s first material (its width
/// fixed at the material's largest push, so that the threshold map does not vary it),
/// seen from each of `distances` with each of `fovs_degrees`, at the scene's size. A
/// view where the sphere does not fit in the frame gives no sample.
pub fn widths(
    scene: &Scene,
    distances: &[f32],
    fovs_degrees: &[f32],
) -> Result<Vec<WidthSample>, SimError> {
    let Some(first) = scene.objects.first() else {
        return Ok(Vec::new());
    };
    let mut object = first.clone();
    object.mesh = sphere(96, 48).expect("96 x 48 is within the sphere's limits");
    object.transform = Mat4::IDENTITY;
    let push = object.material.outline_max_offset;
    object.material.outline_min_offset = push;
    object.material.outline_max_offset = push;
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
            // A disc cut by the frame's edge has lost area: no width from it.
            if touches_the_border(&pixels, probe.width as usize) {
                continue;
            }
            let (surface, outline) = counts(&pixels);
            // Both cover discs: the sphere's silhouette and the pushed hull's.
            let radius = |area: usize| (area as f64 / std::f64::consts::PI).sqrt();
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
/// those in either.
pub fn flicker(scene: &Scene, motion: &Motion, frames: u32) -> Result<Vec<f64>, SimError> {
    let mut shares = Vec::new();
    let mut previous: Option<Vec<Pixel>> = None;
    for frame in 0..frames {
        let now = mask(motion.scene_at(scene, frame, frames))?;
        if let Some(before) = &previous {
            let (mut changed, mut either) = (0usize, 0usize);
            for (a, b) in before.iter().zip(&now) {
                let (was, is) = (*a == Pixel::Outline, *b == Pixel::Outline);
                changed += usize::from(was != is);
                either += usize::from(was || is);
            }
            if either > 0 {
                shares.push(changed as f64 / either as f64);
            }
        }
        previous = Some(now);
    }
    Ok(shares)
}

/// [`widths`] and [`flicker`] as one report of the `world` mode.
pub fn measure(
    scene: &Scene,
    distances: &[f32],
    fovs_degrees: &[f32],
    orbit: &Motion,
    frames: u32,
) -> Result<Vec<OutlineReport>, SimError> {
    let width_px = widths(scene, distances, fovs_degrees)?;
    let (thinnest, widest) = width_px
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), s| {
            (lo.min(s.width_px), hi.max(s.width_px))
        });
    Ok(vec![OutlineReport {
        mode: "world",
        widest_over_thinnest: if thinnest > 0.0 {
            widest / thinnest
        } else {
            f64::INFINITY
        },
        width_px,
        flicker: Spread::of(&mut flicker(scene, orbit, frames)?),
    }])
}

/// What a probe's pixel shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Pixel {
    Background,
    Surface,
    Outline,
}

/// Each pixel of `scene` drawn with both passes, the toon pass in [`SURFACE`] and every
/// outline in [`OUTLINE`].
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
        .map(|c| {
            if c == SURFACE {
                Pixel::Surface
            } else if c == OUTLINE {
                Pixel::Outline
            } else {
                Pixel::Background
            }
        })
        .collect())
}

/// Whether anything but the background lies on the outermost rows or columns.
fn touches_the_border(pixels: &[Pixel], width: usize) -> bool {
    let height = pixels.len() / width.max(1);
    pixels.iter().enumerate().any(|(i, p)| {
        let (x, y) = (i % width, i / width);
        *p != Pixel::Background && (x == 0 || y == 0 || x + 1 == width || y + 1 == height)
    })
}

/// How many pixels show the surface, and how many the outline.
fn counts(pixels: &[Pixel]) -> (usize, usize) {
    pixels.iter().fold((0, 0), |(s, o), p| match p {
        Pixel::Surface => (s + 1, o),
        Pixel::Outline => (s, o + 1),
        Pixel::Background => (s, o),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_world_width_outline_thins_with_distance_as_the_projection_says() {
        let scene = Scene::default_scene().with_resolution(640, 360).unwrap();
        let push = scene.objects[0].material.outline_max_offset;
        let samples = widths(&scene, &[3.5, 7.0], &[40.0]).unwrap();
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
        assert!(widths(&scene, &[2.5], &[40.0]).unwrap().is_empty());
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
