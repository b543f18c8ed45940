//! How close a GPU frame is to the CPU simulator's frame of the same scene, and the
//! tolerances the renderer promises.
//!
//! Tolerances: [`WITHIN`] (2/255) is 8-bit quantisation (1 step) plus 1 step for the
//! GPU's transcendental bounds (`pow(c, 1/2.2)` inherits exp2/log2's ULP bounds; sqrt,
//! length, normalize a few ULP) moving values across a rounding boundary. [`FAR`]
//! (32/255) separates those from whole-pixel differences where a value sits exactly on
//! a hard edge: the halftone's zero-width smoothstep (derivative form: the chapter's
//! `length(ddx - ddy)` is 0 on the 45° diagonal), ramp steps at NdL exactly on a texel
//! boundary, and coverage of pixel centres within float rounding of an edge after
//! near-plane clipping. Such edges are rare, hence [`MIN_WITHIN_SHARE`] and
//! [`MAX_FAR_SHARE`].

use image::RgbaImage;

/// A channel difference (in 1/255 steps) that counts as agreeing.
pub const WITHIN: u8 = 2;
/// A channel difference (in 1/255 steps) beyond which a pixel is a different colour.
pub const FAR: u8 = 32;
/// The share of pixels whose every channel is within [`WITHIN`]: at least 99.5 %.
pub const MIN_WITHIN_SHARE: f64 = 0.995;
/// The share of pixels with a channel off by more than [`FAR`]: at most 0.05 %.
pub const MAX_FAR_SHARE: f64 = 0.0005;

/// Per-pixel comparison figures of two images of one size; a pixel's difference is its
/// largest channel difference.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Agreement {
    /// The share of pixels within [`WITHIN`].
    pub within: f64,
    /// The share of pixels off by more than [`FAR`].
    pub far: f64,
    /// The largest difference of any pixel, in 1/255 steps.
    pub worst: u8,
}

impl Agreement {
    /// Compares `a` and `b` pixel by pixel.
    ///
    /// # Panics
    /// When the images differ in size: that is a broken renderer, not a tolerance.
    pub fn of(a: &RgbaImage, b: &RgbaImage) -> Agreement {
        assert_eq!(a.dimensions(), b.dimensions(), "images of different sizes");
        let total = f64::from(a.width()) * f64::from(a.height());
        let (mut within, mut far, mut worst) = (0usize, 0usize, 0u8);
        for (p, q) in a.pixels().zip(b.pixels()) {
            let diff = (0..4).map(|c| p.0[c].abs_diff(q.0[c])).max().unwrap_or(0);
            worst = worst.max(diff);
            if diff <= WITHIN {
                within += 1;
            }
            if diff > FAR {
                far += 1;
            }
        }
        Agreement {
            within: within as f64 / total,
            far: far as f64 / total,
            worst,
        }
    }

    /// Whether the figures meet both tolerances.
    pub fn passes(&self) -> bool {
        self.within >= MIN_WITHIN_SHARE && self.far <= MAX_FAR_SHARE
    }
}

impl std::fmt::Display for Agreement {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{:.3}% of pixels within {WITHIN}/255, {:.4}% off by more than {FAR}/255, worst {}/255",
            self.within * 100.0,
            self.far * 100.0,
            self.worst
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn differences_are_counted_by_their_largest_channel() {
        let a = RgbaImage::from_pixel(10, 10, image::Rgba([100, 100, 100, 255]));
        let mut b = a.clone();
        b.put_pixel(0, 0, image::Rgba([102, 100, 100, 255]));
        b.put_pixel(1, 0, image::Rgba([100, 103, 100, 255]));
        b.put_pixel(2, 0, image::Rgba([100, 100, 133, 255]));
        let agreement = Agreement::of(&a, &b);
        assert_eq!(agreement.within, 0.98);
        assert_eq!(agreement.far, 0.01);
        assert_eq!(agreement.worst, 33);
        assert!(!agreement.passes());
        assert!(Agreement::of(&a, &a).passes());
    }
}
