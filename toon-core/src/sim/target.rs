//! The render target: an 8-bit RGBA colour buffer and an `f32` depth buffer, the CPU
//! form of the GPU's `Rgba8Unorm` + `Depth32Float` attachments, and their split into
//! bands of rows that threads own while they rasterize.
//!
//! Colour is stored already encoded, 4 bytes a pixel, as the GPU stores it: a frame at
//! 3840x2160 needs 8 bytes a pixel (about 66 MB) and no float colour buffer. A target
//! made with [`Target::with_linear`] also keeps each pixel's colour as the shader wrote
//! it, unclamped `f32`, for measurements that must not see the 8-bit rounding (the
//! accuracy reference).

use glam::Vec4;
use image::{ImageBuffer, Rgba, RgbaImage};

use crate::dsl::lanes::{F32x4, Vec4x4};
use crate::dsl::math::rounding::small_integer_to_i32;

/// An 8-bit RGBA colour buffer and an `f32` depth buffer of the same size, row 0 at the
/// top.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    width: u32,
    height: u32,
    color: Vec<u8>,
    depth: Vec<f32>,
    /// The shader's colours before encoding, or empty when not kept.
    linear: Vec<Vec4>,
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
            linear: Vec::new(),
        }
    }

    /// [`Target::new`] that also keeps every pixel's colour unencoded: `clear` where
    /// nothing is drawn, else the last written fragment's shader output as it was
    /// (not clamped, not rounded). Costs 16 more bytes a pixel.
    pub fn with_linear(width: u32, height: u32, clear: Vec4) -> Self {
        let mut target = Self::new(width, height, clear);
        target.linear = vec![clear; target.depth.len()];
        target
    }

    /// A target of no pixels, holding no memory: the start of a [`super::Renderer`]'s.
    pub(super) fn empty() -> Self {
        Self {
            width: 0,
            height: 0,
            color: Vec::new(),
            depth: Vec::new(),
            linear: Vec::new(),
        }
    }

    /// Makes this a `width` x `height` target whose pixels hold anything, for
    /// [`super::raster::render_into`] only, which clears each band itself before drawing
    /// into it (on the thread that draws it, while its rows are in cache).
    ///
    /// The buffers are kept where they are large enough, so a renderer drawing frame
    /// after frame writes into memory it already has: fresh pages cost a page fault each
    /// on first touch, about as much as drawing them. Buffers too small are replaced by
    /// zeroed ones, which cost nothing until touched (the band clear is their first
    /// write). Never keeps a linear buffer.
    pub(super) fn prepare_uncleared(&mut self, width: u32, height: u32) {
        let pixels = width as usize * height as usize;
        self.width = width;
        self.height = height;
        if self.color.capacity() < pixels * 4 {
            self.color = Vec::new();
            self.color = vec![0; pixels * 4];
        } else {
            self.color.resize(pixels * 4, 0);
        }
        if self.depth.capacity() < pixels {
            self.depth = Vec::new();
            self.depth = vec![0.0; pixels];
        } else {
            self.depth.resize(pixels, 0.0);
        }
        self.linear = Vec::new();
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

    /// The unencoded colours, row-major from the top row, if the target was made with
    /// [`Target::with_linear`].
    pub fn linear(&self) -> Option<&[Vec4]> {
        (!self.linear.is_empty()).then_some(&self.linear[..])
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

    /// The colour buffer, 4 bytes (RGBA) a pixel, row-major from the top row.
    pub fn color(&self) -> &[u8] {
        &self.color
    }

    /// The colour buffer as an image borrowed from the target (no copy).
    pub fn image(&self) -> ImageBuffer<Rgba<u8>, &[u8]> {
        ImageBuffer::from_raw(self.width, self.height, &self.color[..])
            .expect("the colour buffer holds width * height RGBA pixels")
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
        // Without a linear buffer every band gets an empty slice of it.
        let linear_per_band = if self.linear.is_empty() { 0 } else { per_band };
        let mut linear = self.linear.chunks_mut(linear_per_band.max(1));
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
                linear: if linear_per_band == 0 {
                    &mut []
                } else {
                    linear.next().expect("one linear chunk per band")
                },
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
    /// This band's rows of [`Target::with_linear`]'s buffer, or empty.
    linear: &'a mut [Vec4],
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

    /// Sets every pixel of the band to the encoded colour `rgba` and depth 1.0, as
    /// [`Target::new`] clears.
    pub(crate) fn clear(&mut self, rgba: [u8; 4]) {
        for pixel in self.color.chunks_exact_mut(4) {
            pixel.copy_from_slice(&rgba);
        }
        self.depth.fill(1.0);
        debug_assert!(
            self.linear.is_empty(),
            "linear targets are cleared up front"
        );
    }

    /// Whether this band keeps unencoded colours ([`Target::with_linear`]).
    #[inline]
    pub(crate) fn keeps_linear(&self) -> bool {
        !self.linear.is_empty()
    }

    /// Stores the unencoded colours of a quad's `covered` lanes (upper-left pixel at
    /// `index`), for a band that [`Band::keeps_linear`].
    pub(crate) fn write_linear_quad(&mut self, index: usize, covered: [bool; 4], c: &Vec4x4) {
        let w = self.width as usize;
        let at = [index, index + 1, index + w, index + w + 1];
        for l in 0..4 {
            if covered[l] {
                self.linear[at[l]] = Vec4::new(c.x.0[l], c.y.0[l], c.z.0[l], c.w.0[l]);
            }
        }
    }

    /// Blends the colours of a quad's `covered` lanes (upper-left pixel at `index`) by
    /// their alpha over what the band holds, as a GPU blends into an 8-bit target
    /// (`export::Blend::Alpha`): colour `src * a + dst * (1 - a)` and alpha
    /// `a + dst_a * (1 - a)`, from the stored 8-bit `dst`, then encoded; the unencoded
    /// colours alike from the stored ones, for a band that [`Band::keeps_linear`].
    /// Writes the depth too if given.
    pub(crate) fn blend_quad(
        &mut self,
        index: usize,
        covered: [bool; 4],
        c: &Vec4x4,
        depth: Option<[f32; 4]>,
    ) {
        let w = self.width as usize;
        let at = [index, index + 1, index + w, index + w + 1];
        let over = |src: Vec4, dst: Vec4| {
            let a = src.w.clamp(0.0, 1.0);
            let rgb = src.truncate() * a + dst.truncate() * (1.0 - a);
            rgb.extend(a + dst.w * (1.0 - a))
        };
        for l in 0..4 {
            if !covered[l] {
                continue;
            }
            let i = at[l];
            let src = Vec4::new(c.x.0[l], c.y.0[l], c.z.0[l], c.w.0[l]);
            let stored = &self.color[i * 4..i * 4 + 4];
            let dst = Vec4::new(
                f32::from(stored[0]),
                f32::from(stored[1]),
                f32::from(stored[2]),
                f32::from(stored[3]),
            ) / 255.0;
            let rgba = encode_unorm8(over(src, dst));
            self.color[i * 4..i * 4 + 4].copy_from_slice(&rgba);
            if !self.linear.is_empty() {
                self.linear[i] = over(src, self.linear[i]);
            }
            if let Some(z) = depth {
                self.depth[i] = z[l];
            }
        }
    }

    /// Index of pixel `(x, y)` in this band's depth buffer (four times it in colour).
    /// The caller keeps `x < width` and `y0 <= y < y1`.
    #[inline(always)]
    pub(crate) fn index(&self, x: u32, y: u32) -> usize {
        (y - self.y0) as usize * self.width as usize + x as usize
    }

    /// The stored depths of `len` pixels from `(x, y)` along row `y`. The caller keeps
    /// them inside the row and the band.
    #[inline(always)]
    pub(crate) fn depth_row(&self, x: u32, y: u32, len: usize) -> &[f32] {
        let at = self.index(x, y);
        &self.depth[at..at + len]
    }

    /// The encoded colours (4 bytes each) and the depths of `len` pixels from `(x, y)`
    /// along row `y`, to write. The caller keeps them inside the row and the band.
    #[inline(always)]
    pub(crate) fn row_mut(&mut self, x: u32, y: u32, len: usize) -> (&mut [u8], &mut [f32]) {
        let at = self.index(x, y);
        (
            &mut self.color[at * 4..(at + len) * 4],
            &mut self.depth[at..at + len],
        )
    }

    /// [`Band::write_quad`] for a quad whose four lanes are all written: two rows of two
    /// pixels, without a test per lane.
    #[inline(always)]
    pub(crate) fn write_whole_quad(
        &mut self,
        index: usize,
        rgba: [[u8; 4]; 4],
        depth: Option<[f32; 4]>,
    ) {
        let w = self.width as usize;
        let top = &mut self.color[index * 4..index * 4 + 8];
        top[..4].copy_from_slice(&rgba[0]);
        top[4..].copy_from_slice(&rgba[1]);
        let bottom = &mut self.color[(index + w) * 4..(index + w) * 4 + 8];
        bottom[..4].copy_from_slice(&rgba[2]);
        bottom[4..].copy_from_slice(&rgba[3]);
        if let Some(z) = depth {
            self.depth[index..index + 2].copy_from_slice(&z[..2]);
            self.depth[index + w..index + w + 2].copy_from_slice(&z[2..]);
        }
    }

    /// Writes the depths `z` of the `covered` lanes of the quad whose upper-left pixel
    /// is at `index`, ahead of its colour (see `sim::batch`).
    #[inline(always)]
    pub(crate) fn write_quad_depth(&mut self, index: usize, covered: [bool; 4], z: [f32; 4]) {
        let w = self.width as usize;
        let at = [index, index + 1, index + w, index + w + 1];
        for l in 0..4 {
            if covered[l] {
                self.depth[at[l]] = z[l];
            }
        }
    }

    /// Writes the lanes of a quad (upper-left pixel at `index`) where `covered`: the
    /// encoded colour, and the depth if given. Covered lanes are inside the band.
    #[inline(always)]
    pub(crate) fn write_quad(
        &mut self,
        index: usize,
        covered: [bool; 4],
        rgba: [[u8; 4]; 4],
        depth: Option<[f32; 4]>,
    ) {
        let w = self.width as usize;
        let at = [index, index + 1, index + w, index + w + 1];
        for l in 0..4 {
            if covered[l] {
                let i = at[l];
                self.color[i * 4..i * 4 + 4].copy_from_slice(&rgba[l]);
            }
        }
        if let Some(z) = depth {
            self.write_quad_depth(index, covered, z);
        }
    }
}

/// A shader's colour output as `Rgba8Unorm` stores it: each channel clamped to [0, 1]
/// (NaN to 0), times 255, rounded to nearest with ties to even — the conversion llvmpipe
/// compiles (`cvtps2dq` after a multiply by 255), and the rounding of a clear colour.
pub fn encode_unorm8(c: Vec4) -> [u8; 4] {
    c.to_array().map(unorm8)
}

/// [`encode_unorm8`] for the four lanes of a quad's colour, channel by channel in lane
/// form (so it is vector code), with the same results.
#[inline(always)]
pub fn encode_unorm8_quad(c: &Vec4x4) -> [[u8; 4]; 4] {
    // Each channel's four values as integers (exact: they are in [0, 255]), packed
    // into one little-endian RGBA word per lane. Written out rather than with
    // `array::map`, which is not always inlined into the rasterizer's loop.
    let channel = |v: F32x4| {
        let [a, b, c, d] = v.0;
        let q = |x: f32| small_integer_to_i32(unorm8_value(x)) as u32;
        [q(a), q(b), q(c), q(d)]
    };
    let (r, g, b, a) = (channel(c.x), channel(c.y), channel(c.z), channel(c.w));
    let word = |l: usize| (r[l] | g[l] << 8 | b[l] << 16 | a[l] << 24).to_le_bytes();
    [word(0), word(1), word(2), word(3)]
}

#[inline]
fn unorm8(c: f32) -> u8 {
    unorm8_value(c) as u8
}

/// The 8-bit value of `c` as an `f32` integer in [0, 255].
#[inline(always)]
fn unorm8_value(c: f32) -> f32 {
    // Kept in [0, 1], NaN as 0 (the GPU stores 0): written as the comparisons that are
    // one `maxps` and one `minps`, where `f32::max`/`min` add a NaN test each and
    // `f32::clamp` keeps NaN.
    let c = if c > 0.0 { c } else { 0.0 };
    let c = if c < 1.0 { c } else { 1.0 };
    // Adding and removing 2^23 rounds a value in [0, 255] to an integer, ties to even,
    // without a call to `rintf` (the same trick llvmpipe's conversions use).
    const ROUND: f32 = 8_388_608.0;
    (c * 255.0 + ROUND) - ROUND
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
