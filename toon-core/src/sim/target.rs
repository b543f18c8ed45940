//! The render target: an 8-bit RGBA colour buffer and an `f32` depth buffer, the CPU
//! form of the GPU's `Rgba8Unorm` + `Depth32Float` attachments, and their split into
//! bands of rows that threads own while they rasterize.
//!
//! Colour is stored already encoded, 4 bytes a pixel, as the GPU stores it: a frame at
//! 3840x2160 needs 8 bytes a pixel (about 66 MB) and no float colour buffer.

use glam::Vec4;
use image::RgbaImage;

/// An 8-bit RGBA colour buffer and an `f32` depth buffer of the same size, row 0 at the
/// top.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    width: u32,
    height: u32,
    color: Vec<u8>,
    depth: Vec<f32>,
}

impl Target {
    /// A target cleared to `clear` (encoded as [`encode_unorm8`] does) and depth 1.0, the
    /// far end of WebGPU's depth range, so that the first `Less` test passes anywhere
    /// in front of it.
    pub fn new(width: u32, height: u32, clear: Vec4) -> Self {
        let pixels = width as usize * height as usize;
        let color = encode_unorm8(clear).repeat(pixels);
        Self {
            width,
            height,
            color,
            depth: vec![1.0; pixels],
        }
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The depth buffer, row-major from the top row.
    pub fn depth(&self) -> &[f32] {
        &self.depth
    }

    /// The colour of pixel `(x, y)`, or `None` outside the target.
    pub fn pixel(&self, x: u32, y: u32) -> Option<[u8; 4]> {
        (x < self.width && y < self.height).then(|| {
            let i = (y as usize * self.width as usize + x as usize) * 4;
            [
                self.color[i],
                self.color[i + 1],
                self.color[i + 2],
                self.color[i + 3],
            ]
        })
    }

    /// The colour buffer as an image (no copy).
    pub fn into_image(self) -> RgbaImage {
        RgbaImage::from_raw(self.width, self.height, self.color)
            .expect("the colour buffer holds width * height RGBA pixels")
    }

    /// The target cut into bands of `rows` rows (the last may be shorter), each owning
    /// its rows of both buffers, so that threads can fill them without sharing.
    /// `rows` is rounded up to an even number so that no 2x2 quad straddles two bands.
    pub fn bands(&mut self, rows: u32) -> Vec<Band<'_>> {
        let rows = rows.max(2).next_multiple_of(2);
        let width = self.width as usize;
        let per_band = rows as usize * width;
        if per_band == 0 {
            return Vec::new();
        }
        self.color
            .chunks_mut(per_band * 4)
            .zip(self.depth.chunks_mut(per_band))
            .enumerate()
            .map(|(i, (color, depth))| Band {
                y0: i as u32 * rows,
                rows: (depth.len() / width) as u32,
                width: self.width,
                color,
                depth,
            })
            .collect()
    }
}

/// Rows `y0 .. y0 + rows` of a [`Target`], borrowed mutably.
#[derive(Debug)]
pub struct Band<'a> {
    y0: u32,
    rows: u32,
    width: u32,
    color: &'a mut [u8],
    depth: &'a mut [f32],
}

impl Band<'_> {
    /// The first row (even).
    pub fn y0(&self) -> u32 {
        self.y0
    }

    /// One past the last row.
    pub fn y1(&self) -> u32 {
        self.y0 + self.rows
    }

    /// Width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Index of pixel `(x, y)` in this band's depth buffer (four times it in colour).
    /// The caller keeps `x < width` and `y0 <= y < y1`.
    #[inline]
    pub(crate) fn index(&self, x: u32, y: u32) -> usize {
        (y - self.y0) as usize * self.width as usize + x as usize
    }

    /// The stored depth at `index`.
    #[inline]
    pub(crate) fn depth_at(&self, index: usize) -> f32 {
        self.depth[index]
    }

    /// Stores a depth value.
    #[inline]
    pub(crate) fn set_depth(&mut self, index: usize, z: f32) {
        self.depth[index] = z;
    }

    /// Stores an encoded colour.
    #[inline]
    pub(crate) fn set_color(&mut self, index: usize, rgba: [u8; 4]) {
        self.color[index * 4..index * 4 + 4].copy_from_slice(&rgba);
    }
}

/// A shader's colour output as `Rgba8Unorm` stores it: each channel clamped to [0, 1]
/// (NaN to 0), times 255, rounded to nearest with ties to even — the conversion llvmpipe
/// compiles (`cvtps2dq` after a multiply by 255), and the rounding of a clear colour.
pub fn encode_unorm8(c: Vec4) -> [u8; 4] {
    c.to_array().map(unorm8)
}

#[inline]
fn unorm8(c: f32) -> u8 {
    let c = if c.is_nan() { 0.0 } else { c.clamp(0.0, 1.0) };
    // Adding and removing 2^23 rounds a value in [0, 255] to an integer, ties to even,
    // without a call to `rintf` (the same trick llvmpipe's conversions use).
    const ROUND: f32 = 8_388_608.0;
    ((c * 255.0 + ROUND) - ROUND) as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clear_fills_colour_and_far_depth() {
        let t = Target::new(3, 2, Vec4::new(1.0, 0.5, 0.0, 1.0));
        assert_eq!(t.pixel(2, 1), Some([255, 128, 0, 255]));
        assert_eq!(t.pixel(3, 0), None);
        assert!(t.depth().iter().all(|&d| d == 1.0));
        let img = t.into_image();
        assert_eq!(img.dimensions(), (3, 2));
        assert_eq!(img.get_pixel(0, 0).0, [255, 128, 0, 255]);
    }

    #[test]
    fn encoding_clamps_rounds_to_even_and_maps_nan_to_zero() {
        assert_eq!(
            encode_unorm8(Vec4::new(-1.0, 2.0, f32::NAN, 0.5)),
            [0, 255, 0, 128]
        );
        // 0.5 / 255 * 255 is exactly 0.5 in f32: ties go to the even value.
        assert_eq!(unorm8(0.5 / 255.0), 0);
        assert_eq!(unorm8(1.5 / 255.0), 2);
    }

    #[test]
    fn bands_are_even_and_cover_every_row_once() {
        let mut t = Target::new(5, 11, Vec4::ZERO);
        let bands = t.bands(3);
        let spans: Vec<_> = bands.iter().map(|b| (b.y0(), b.y1())).collect();
        assert_eq!(spans, vec![(0, 4), (4, 8), (8, 11)]);
        assert!(bands.iter().all(|b| b.width() == 5));
    }
}
