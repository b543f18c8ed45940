//! The reference render: the program's ideal picture, supersampled on the CPU.
//!
//! Each pixel is the mean of `n x n` samples on a regular grid inside it (16 x 16 by
//! default), each sample's colour clamped to [0, 1] as the display shows it. A sample
//! grid is drawn as `n²` frames, each shifted by a fraction of a pixel
//! ([`crate::scene::Camera::jitter`]): the rasterizer then samples every point of the
//! grid, geometry edges included. The halftone pattern is fixed to the screen, not to
//! the surfaces, so each frame's fragment stage is given the screen position of its own
//! sample (the shift taken back out of the `screen` varying).
//!
//! Every variant draws the same geometry, one sample a pixel, so along every silhouette
//! and every edge between two objects each of them differs from the supersampled
//! reference by the same geometric aliasing, which would drown what the variants change.
//! The reference therefore also records which pixels are *interior*: all of their
//! samples fell on the toon pass of one object. Errors are measured there
//! ([`crate::accuracy::ErrorStats`]), and over all pixels as well. Among the interior
//! pixels it records those on a halftone dot's edge: some of their samples inside a
//! dot, some outside, with the hard-edged dot. There the anti-aliasing forms differ.
//!
//! What "ideal" means is [`reference_numerics`]: the dot's edge is a hard step (the
//! supersampling filters it, as the anti-aliasing forms approximate), the display curve
//! and the ramp are the program's. The fragment stage given computes in whatever
//! arithmetic it likes; `toon accuracy` gives it the f64 emulation of the IR
//! (`emulate`).

use glam::{Vec2, Vec4};

use crate::dsl::lanes::{F32xN, Vec4x4};
use crate::dsl::stable::saturate_stable;
use crate::dsl::texture::{ColorSpace, Texture2d};
use crate::program::numerics::{Forms, GammaCurve, HalftoneAa, Numerics, RampFilter};
use crate::program::toon::ToonVaryingsLanes;
use crate::scene::Scene;
use crate::shading::camera_fade;
use crate::shading::variants::screen_halftone_step;
use crate::sim::{render_linear_with, SimError, SimOptions, ToonContext, ToonFragment};

/// Samples per pixel along each axis of the reference: 16 x 16 = 256 per pixel, so a
/// dot edge crossing a pixel is resolved to 1/256 of its coverage, finer than one step
/// of an 8-bit channel.
pub const REFERENCE_SAMPLES: u32 = 16;

/// The program's choices for the reference: the hard-edged dot (filtered by the
/// supersampling), the chapter's display curve `pow(c, 1/2.2)`, and the ramp at its
/// nearest texel, whose steps are meant to be hard. These are what the chapter's
/// picture is, before any approximation for speed; whether another display curve is
/// *better* is a different question from whether it is *accurate*.
pub const fn reference_numerics() -> Numerics {
    Numerics {
        halftone_aa: HalftoneAa::Step,
        gamma: GammaCurve::Pow22,
        ramp_filter: RampFilter::Nearest,
        forms: Forms::Stable,
    }
}

/// A reference picture: per pixel, the mean display colour (RGB, each in [0, 1]).
#[derive(Clone, Debug, PartialEq)]
pub struct Reference {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Samples per pixel along each axis.
    pub samples: u32,
    /// Row-major from the top row.
    pub pixels: Vec<[f64; 3]>,
    /// Per pixel, whether every sample fell on the toon pass of one and the same
    /// object (no silhouette, outline, background or other object inside the pixel).
    pub interior: Vec<bool>,
    /// Per pixel, whether it is interior and straddles a halftone dot's edge: with the
    /// hard-edged dot, some of its samples fell inside a dot and some outside
    /// ([`halftone_inside`]). Where this is false, the anti-aliasing forms can only
    /// differ by their arithmetic.
    pub halftone_edge: Vec<bool>,
}

impl Reference {
    /// The share of pixels that are interior.
    pub fn interior_share(&self) -> f64 {
        let n = self.interior.iter().filter(|&&i| i).count();
        n as f64 / self.interior.len().max(1) as f64
    }

    /// The share of pixels on a halftone dot's edge ([`Reference::halftone_edge`]).
    pub fn halftone_edge_share(&self) -> f64 {
        let n = self.halftone_edge.iter().filter(|&&i| i).count();
        n as f64 / self.halftone_edge.len().max(1) as f64
    }

    /// The reference rounded to 8 bits, as an image to look at.
    pub fn to_image(&self) -> image::RgbaImage {
        let mut img = image::RgbaImage::new(self.width, self.height);
        for (p, r) in img.pixels_mut().zip(&self.pixels) {
            let c = r.map(|v| (v * 255.0).round().clamp(0.0, 255.0) as u8);
            *p = image::Rgba([c[0], c[1], c[2], 255]);
        }
        img
    }
}

/// Whether a sample shows a halftone dot with the hard-edged dot
/// (`shading::variants::screen_halftone_step`): the dot's pattern, its cut-off and its
/// camera fade as `toon_fs` computes them, all non-zero, for a material with the
/// halftone (and the soft light it is drawn in). `normal` is the world-space normal,
/// `screen` the sample's clip position.
pub fn halftone_inside(
    cx: &ToonContext<'_>,
    normal: glam::Vec3,
    screen: Vec4,
    cam_dist: f32,
) -> bool {
    if !cx.effects.contains(
        crate::program::effects::Effects::HALFTONE | crate::program::effects::Effects::SOFT_LIGHT,
    ) {
        return false;
    }
    let m = &cx.material;
    let n_dot_l = saturate_stable(
        normal
            .normalize()
            .dot(cx.uniforms.light_direction.normalize()),
    );
    let dot_size = (1.0 - n_dot_l) * m.ht_scale;
    let cutoff = dot_size >= m.ht_cutoff;
    let fade = camera_fade(cam_dist, m.min_fade, m.max_fade);
    cutoff
        && fade > 0.0
        && screen_halftone_step(screen, m.ht_pattern_angle, m.repeat_rate, dot_size) > 0.0
}

/// `scene` without texture detail: every object's diffuse map flat white and its
/// emission map flat black (1 x 1 texels), so that a render of it shows the shader's
/// own arithmetic without the aliasing of texture reads. The ramp and the outline
/// thickness map are kept (the ramp is the shading; the thickness is geometry).
pub fn textureless(scene: &Scene) -> Scene {
    let flat = |texel: [u8; 4]| {
        Texture2d::from_fn(1, 1, ColorSpace::Srgb, |_, _| texel)
            .expect("a 1 x 1 texture is a valid size")
    };
    let mut out = scene.clone();
    for o in &mut out.objects {
        o.maps.diffuse = flat([255, 255, 255, 255]);
        o.maps.emission = flat([0, 0, 0, 255]);
    }
    out
}

/// Renders the reference of `scene` with `samples x samples` samples a pixel, the toon
/// pass's fragment stage being `fragment` (built for [`reference_numerics`]; the
/// options' numerics are replaced by them). `progress` is told after each of the
/// `samples²` frames.
pub fn render_reference(
    scene: &Scene,
    options: &SimOptions,
    samples: u32,
    fragment: &ToonFragment<'_>,
    progress: &dyn Fn(u32, u32),
) -> Result<Reference, SimError> {
    let samples = samples.max(1);
    let options = SimOptions {
        numerics: reference_numerics(),
        ..*options
    };
    let pixels = scene.width as usize * scene.height as usize;
    let mut sum = vec![[0.0f64; 3]; pixels];
    let mut first_surface: Vec<Option<f32>> = Vec::new();
    let mut interior = vec![true; pixels];
    // Per pixel: whether a sample fell inside a dot, and whether one fell outside.
    let mut inside_dot = vec![[false; 2]; pixels];
    let total = samples * samples;
    for k in 0..total {
        let (i, j) = (k % samples, k / samples);
        // The sample's place in the pixel, from its centre: (i + 0.5) / n - 0.5.
        let at = |i: u32| (f64::from(i) + 0.5) / f64::from(samples) - 0.5;
        let mut frame = scene.clone();
        // Shifting the image by -at brings the point at the pixel centre + at under
        // the pixel centre.
        frame.camera.jitter = Vec2::new(-at(i) as f32, -at(j) as f32);
        let [tx, ty] = frame.jitter_ndc();
        let at_sample = |cx: &ToonContext<'_>, mut v: ToonVaryingsLanes| {
            let w = v.screen.w.0;
            let s = &mut v.screen;
            s.x = F32xN(std::array::from_fn(|l| s.x.0[l] - tx * w[l]));
            s.y = F32xN(std::array::from_fn(|l| s.y.0[l] - ty * w[l]));
            fragment(cx, v)
        };
        let linear = render_linear_with(&frame, &options, &at_sample)?;
        // Which surface each sample fell on: the toon pass writes the object's index
        // with w = -1 (no shader colour has a negative alpha), and in y whether the
        // sample is inside a halftone dot; the outline pass and the background write
        // their own colours.
        let surface = |cx: &ToonContext<'_>, v: ToonVaryingsLanes| {
            let index = frame
                .objects
                .iter()
                .position(|o| std::ptr::eq(&o.maps, cx.maps))
                .map_or(-1.0, |i| i as f32);
            let camera = cx.uniforms.camera_position;
            Vec4x4::from_fn(|l| {
                let mut screen = v.screen.lane(l);
                screen.x -= tx * screen.w;
                screen.y -= ty * screen.w;
                let cam_dist = (v.world_position.lane(l) - camera).length();
                let inside = halftone_inside(cx, v.normal.lane(l), screen, cam_dist);
                Vec4::new(index, f32::from(u8::from(inside)), 0.0, -1.0)
            })
        };
        let surfaces = render_linear_with(&frame, &options, &surface)?;
        if first_surface.is_empty() {
            first_surface = surfaces
                .iter()
                .map(|&s| (s.w == -1.0).then_some(s.x))
                .collect();
        }
        for ((inside, first), s) in interior.iter_mut().zip(&first_surface).zip(&surfaces) {
            *inside &= s.w == -1.0 && *first == Some(s.x);
        }
        for (seen, s) in inside_dot.iter_mut().zip(&surfaces) {
            if s.w == -1.0 {
                seen[usize::from(s.y > 0.0)] = true;
            }
        }
        for (acc, c) in sum.iter_mut().zip(&linear) {
            for (a, v) in acc.iter_mut().zip([c.x, c.y, c.z]) {
                // NaN shows as 0, as the 8-bit target stores it.
                *a += if v.is_nan() {
                    0.0
                } else {
                    f64::from(v).clamp(0.0, 1.0)
                };
            }
        }
        progress(k + 1, total);
    }
    let n = f64::from(total);
    let halftone_edge = interior
        .iter()
        .zip(&inside_dot)
        .map(|(&i, &[outside, inside])| i && outside && inside)
        .collect();
    Ok(Reference {
        width: scene.width,
        height: scene.height,
        samples,
        pixels: sum.into_iter().map(|s| s.map(|v| v / n)).collect(),
        interior,
        halftone_edge,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accuracy::FrameError;
    use crate::sim::{render, toon_fragment};

    #[test]
    fn one_sample_is_the_plain_render_and_more_samples_smooth_the_edges() {
        let scene = Scene::default_scene().with_resolution(96, 54).unwrap();
        let options = SimOptions {
            numerics: reference_numerics(),
            ..SimOptions::default()
        };
        let plain = render(&scene, &options).unwrap();
        let one = render_reference(&scene, &options, 1, &toon_fragment, &|_, _| {}).unwrap();
        let e = FrameError::of(&plain, &one).unwrap();
        // One sample at the pixel centre is the ordinary frame: only the 8-bit rounding
        // (at most 0.5/255) separates them.
        assert!(e.all.max_abs <= 0.5 / 255.0 + 1e-6, "{e:?}");
        let calls = std::cell::Cell::new(0);
        let four = render_reference(&scene, &options, 4, &toon_fragment, &|done, total| {
            assert_eq!(total, 16);
            calls.set(done);
        })
        .unwrap();
        assert_eq!(calls.get(), 16);
        // Supersampled, edges blend: far more pixels differ from the plain frame by
        // more than a step, and some take values between the plain frame's.
        let e4 = FrameError::of(&plain, &four).unwrap();
        assert!(e4.all.over_1_255 > 0.02, "{e4:?}");
        assert!(e4.all.max_abs > 0.2, "{e4:?}");
        // Interior pixels are a good part of the frame (the objects, not the
        // background) but not all of it; the large differences are at the edges.
        let share = four.interior_share();
        assert!(share > 0.1 && share < 0.9, "{share}");
        assert!(one.interior_share() > share);
        assert!(e4.interior.max_abs < e4.all.max_abs, "{e4:?}");
    }

    #[test]
    fn the_halftone_edge_is_a_part_of_the_interior_and_textureless_changes_the_picture() {
        let scene = Scene::default_scene().with_resolution(96, 54).unwrap();
        let options = SimOptions::default();
        let r = render_reference(&scene, &options, 4, &toon_fragment, &|_, _| {}).unwrap();
        let count = |m: &[bool]| m.iter().filter(|&&b| b).count();
        let (edge, interior) = (count(&r.halftone_edge), count(&r.interior));
        // The default scene's dots cover its shadows: some interior pixels straddle a
        // dot's edge, not all of them (at this size the dots are a few pixels across,
        // so most shadow pixels do).
        assert!(edge > 0 && edge < interior, "{edge} of {interior}");
        assert!(r
            .halftone_edge
            .iter()
            .zip(&r.interior)
            .all(|(&e, &i)| !e || i));
        assert!((r.halftone_edge_share() - edge as f64 / r.pixels.len() as f64).abs() < 1e-12);
        // One sample a pixel straddles nothing.
        let one = render_reference(&scene, &options, 1, &toon_fragment, &|_, _| {}).unwrap();
        assert_eq!(count(&one.halftone_edge), 0);

        let flat = textureless(&scene);
        for o in &flat.objects {
            assert_eq!((o.maps.diffuse.width(), o.maps.emission.width()), (1, 1));
        }
        let t = render_reference(&flat, &options, 4, &toon_fragment, &|_, _| {}).unwrap();
        let changed = (t.pixels.iter().zip(&r.pixels))
            .filter(|(a, b)| (0..3).any(|k| (a[k] - b[k]).abs() > 1.0 / 255.0))
            .count();
        assert!(
            changed > interior / 4,
            "{changed} of {interior} interior pixels changed"
        );
        // The geometry is the same: the same interior pixels.
        assert_eq!(t.interior, r.interior);
    }
}
