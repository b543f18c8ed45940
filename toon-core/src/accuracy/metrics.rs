//! The error of an 8-bit render against a float reference.

use image::RgbaImage;

use super::Reference;

/// How far a render is from the reference: over the interior pixels (where only the
/// shading can differ; see [`Reference::interior`]) and over all pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameError {
    /// Over the pixels whose reference samples all fell on one object's toon pass.
    pub interior: ErrorStats,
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
        let n = n.max(1) as f64;
        let rmse = (squares / (3.0 * n)).sqrt();
        ErrorStats {
            max_abs,
            rmse,
            psnr: 20.0 * (1.0 / rmse).log10(),
            over_1_255: over as f64 / n,
        }
    }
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
