//! The error of an 8-bit render against a float reference.

use image::RgbaImage;

use super::Reference;

/// How far a render is from the reference: over the interior pixels (where only the
/// shading can differ; see [`Reference::interior`]), over those of them on a halftone
/// dot's edge (where the anti-aliasing forms act; [`Reference::halftone_edge`]) and
/// over all pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameError {
    /// Over the pixels whose reference samples all fell on one object's toon pass.
    pub interior: ErrorStats,
    /// Over the interior pixels whose samples straddle a halftone dot's edge (all
    /// zero, with `pixels` 0, where there are none).
    pub halftone_edge: ErrorStats,
    /// Over every pixel, silhouettes and outlines included.
    pub all: ErrorStats,
}

impl FrameError {
    /// `image` (8-bit, display-encoded) against `reference` of the same size. `None`
    /// when the sizes differ.
    pub fn of(image: &RgbaImage, reference: &Reference) -> Option<FrameError> {
        if (image.width(), image.height()) != (reference.width, reference.height) {
            return None;
        }
        Some(FrameError {
            interior: ErrorStats::over(image, reference, |i| reference.interior[i]),
            halftone_edge: ErrorStats::over(image, reference, |i| reference.halftone_edge[i]),
            all: ErrorStats::over(image, reference, |_| true),
        })
    }
}

/// How far a render is from the reference over a set of pixels, RGB channels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErrorStats {
    /// The largest absolute difference of a channel, in [0, 1].
    pub max_abs: f64,
    /// Root mean square difference over all channels.
    pub rmse: f64,
    /// Peak signal-to-noise ratio in dB, `20 log10(1 / rmse)` (infinite for no error).
    pub psnr: f64,
    /// The share of pixels (0 to 1) with a channel more than 1/255 from the reference:
    /// more than the 8-bit target's own rounding (at most 0.5/255) can explain.
    pub over_1_255: f64,
    /// How many pixels the figures are over.
    pub pixels: usize,
}

impl ErrorStats {
    /// Over the pixels (by index) that `counts`; the sizes are the caller's to check.
    fn over(image: &RgbaImage, reference: &Reference, counts: impl Fn(usize) -> bool) -> Self {
        let (mut max_abs, mut squares, mut over, mut n) = (0.0f64, 0.0f64, 0usize, 0usize);
        for (i, (p, r)) in image.pixels().zip(&reference.pixels).enumerate() {
            if !counts(i) {
                continue;
            }
            n += 1;
            let mut worst = 0.0f64;
            for (&byte, &want) in p.0.iter().zip(r) {
                let d = (f64::from(byte) / 255.0 - want).abs();
                worst = worst.max(d);
                squares += d * d;
            }
            max_abs = max_abs.max(worst);
            over += usize::from(worst > 1.0 / 255.0);
        }
        let pixels = n;
        let n = n.max(1) as f64;
        let rmse = (squares / (3.0 * n)).sqrt();
        ErrorStats {
            max_abs,
            rmse,
            psnr: 20.0 * (1.0 / rmse).log10(),
            over_1_255: over as f64 / n,
            pixels,
        }
    }
}

/// The error a heat map shows at full scale: 16/255, so that one 8-bit step is already
/// visible and the texture aliasing does not saturate the picture.
pub const HEAT_MAP_FULL_SCALE: f64 = 16.0 / 255.0;

/// A picture of where `image` differs from `reference`: per pixel the largest channel
/// difference, `full_scale` (e.g. [`HEAT_MAP_FULL_SCALE`]) and above at the ramp's top,
/// through black (no error), blue, magenta, orange to white. `None` when the sizes
/// differ or `full_scale` is not positive.
pub fn error_heat_map(
    image: &RgbaImage,
    reference: &Reference,
    full_scale: f64,
) -> Option<RgbaImage> {
    if (image.width(), image.height()) != (reference.width, reference.height)
        || full_scale.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)
    {
        return None;
    }
    let mut out = RgbaImage::new(image.width(), image.height());
    for ((o, p), r) in out.pixels_mut().zip(image.pixels()).zip(&reference.pixels) {
        let worst =
            p.0.iter()
                .zip(r)
                .map(|(&byte, &want)| (f64::from(byte) / 255.0 - want).abs())
                .fold(0.0f64, f64::max);
        let c = heat((worst / full_scale).clamp(0.0, 1.0));
        *o = image::Rgba([c[0], c[1], c[2], 255]);
    }
    Some(out)
}

/// The heat map's colour ramp at `t` in [0, 1] (the error over the full scale),
/// linear between five stops; public so that a picture's key shows the same colours.
pub fn heat(t: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 5] = [
        [0.0, 0.0, 0.0],
        [0.15, 0.1, 0.7],
        [0.8, 0.1, 0.6],
        [1.0, 0.6, 0.1],
        [1.0, 1.0, 1.0],
    ];
    let x = t * (STOPS.len() - 1) as f64;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - i as f64;
    std::array::from_fn(|k| {
        let v = STOPS[i][k] + (STOPS[i + 1][k] - STOPS[i][k]) * f;
        (v * 255.0).round() as u8
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reference(pixels: Vec<[f64; 3]>, width: u32) -> Reference {
        Reference {
            width,
            height: pixels.len() as u32 / width,
            samples: 1,
            interior: vec![true; pixels.len()],
            halftone_edge: vec![false; pixels.len()],
            pixels,
        }
    }

    #[test]
    fn exact_pixels_have_no_error_and_one_step_is_counted_only_past_1_255() {
        let r = reference(vec![[0.0, 0.5, 1.0], [0.2, 0.2, 0.2]], 2);
        let mut img = RgbaImage::new(2, 1);
        img.put_pixel(0, 0, image::Rgba([0, 128, 255, 255]));
        img.put_pixel(1, 0, image::Rgba([51, 51, 51, 255]));
        let e = FrameError::of(&img, &r).unwrap().all;
        // 128/255 - 0.5 = 0.5/255: the rounding of 8 bits, not counted.
        assert!((e.max_abs - 0.5 / 255.0).abs() < 1e-12, "{e:?}");
        assert_eq!(e.over_1_255, 0.0);
        img.put_pixel(1, 0, image::Rgba([53, 51, 51, 255]));
        let e = FrameError::of(&img, &r).unwrap().all;
        assert!((e.max_abs - 2.0 / 255.0).abs() < 1e-12);
        assert_eq!(e.over_1_255, 0.5);
        let expected = (((0.5f64 / 255.0).powi(2) + (2.0f64 / 255.0).powi(2)) / 6.0).sqrt();
        assert!((e.rmse - expected).abs() < 1e-12);
        assert!((e.psnr - 20.0 * (1.0 / expected).log10()).abs() < 1e-9);
    }

    #[test]
    fn the_heat_map_is_black_where_exact_and_white_at_full_scale() {
        let mut r = reference(vec![[0.0; 3], [0.0; 3], [0.0; 3]], 3);
        r.halftone_edge[2] = true;
        let mut img = RgbaImage::new(3, 1);
        img.put_pixel(1, 0, image::Rgba([0, 8, 0, 255]));
        img.put_pixel(2, 0, image::Rgba([0, 0, 200, 255]));
        let map = error_heat_map(&img, &r, HEAT_MAP_FULL_SCALE).unwrap();
        assert_eq!((map.width(), map.height()), (3, 1));
        assert_eq!(map.get_pixel(0, 0).0, [0, 0, 0, 255]);
        // Half scale: between black and white, neither.
        let half = map.get_pixel(1, 0).0;
        assert!(
            half != [0, 0, 0, 255] && half != [255, 255, 255, 255],
            "{half:?}"
        );
        assert_eq!(map.get_pixel(2, 0).0, [255, 255, 255, 255]);
        assert!(error_heat_map(&img, &r, 0.0).is_none());
        assert!(error_heat_map(&RgbaImage::new(1, 1), &r, 1.0).is_none());
        // The edge figures are over the one edge pixel only.
        let e = FrameError::of(&img, &r).unwrap();
        assert_eq!(e.halftone_edge.pixels, 1);
        assert!((e.halftone_edge.max_abs - 200.0 / 255.0).abs() < 1e-12);
        assert_eq!(e.interior.pixels, 3);
    }

    #[test]
    fn sizes_must_match() {
        let r = reference(vec![[0.0; 3]; 4], 2);
        assert!(FrameError::of(&RgbaImage::new(4, 1), &r).is_none());
    }

    #[test]
    fn interior_figures_leave_out_the_edge_pixels() {
        let mut r = reference(vec![[0.0; 3], [0.0; 3]], 2);
        r.interior[1] = false;
        let mut img = RgbaImage::new(2, 1);
        img.put_pixel(1, 0, image::Rgba([255, 0, 0, 255]));
        let e = FrameError::of(&img, &r).unwrap();
        assert_eq!(e.interior.max_abs, 0.0);
        assert_eq!(e.all.max_abs, 1.0);
        assert_eq!(e.all.over_1_255, 0.5);
    }
}
