//! Texture and sampler handles, and sampling on the CPU by the GPU's rules.
//!
//! A shader function takes its textures by reference (`tex: &Texture2d, s: &Sampler`);
//! on the GPU they are bindings, on the CPU they hold the texels. Sampling here follows
//! what a WebGPU/Vulkan implementation does for a single-level 2D texture: texel
//! coordinates `u * width`, addressing per texel, bilinear weights from the fractional
//! part, and sRGB texels decoded before filtering (as an `*_srgb` format does).
//!
//! Two differences remain and need a tolerance in CPU-vs-GPU comparisons: GPUs quantize
//! the bilinear weights (Vulkan requires at least 4 bits of sub-texel precision; 8 is
//! common), and they decode sRGB with a table or an approximation within their format's
//! precision, where this module uses the exact formula.

use glam::{Vec2, Vec4};
#[cfg(feature = "image")]
use image::RgbaImage;

use super::lanes::{F32xN, Vec2xN, Vec4xN};
use super::math::rounding::{floor, small_integer_to_i32};

pub use crate::ir::declare::{AddressMode, ColorSpace, Filter, Sampler};

/// Why a texture could not be built.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum TextureError {
    /// A side of zero texels; GPUs reject such textures, so the CPU does too.
    #[error("texture size {width}x{height} has no texels; give both sides at least one texel")]
    ZeroSize {
        /// The requested width.
        width: u32,
        /// The requested height.
        height: u32,
    },
    /// The texel data does not match the size.
    #[error("a {width}x{height} texture needs {expected} texels, but {found} were given")]
    TexelCount {
        /// The requested width.
        width: u32,
        /// The requested height.
        height: u32,
        /// `width * height`.
        expected: usize,
        /// The number of texels given.
        found: usize,
    },
}

/// The exact sRGB electro-optical transfer function: an encoded value in [0, 1] to
/// linear light (`c / 12.92` up to 0.04045, `((c + 0.055) / 1.055)^2.4` above).
pub fn srgb_to_linear(c: f32) -> f32 {
    srgb_eotf(f64::from(c)) as f32
}

/// [`srgb_to_linear`] in double precision, so that an 8-bit texel (`b / 255` taken in
/// f64) is decoded with a single rounding to f32.
fn srgb_eotf(c: f64) -> f64 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The inverse of [`srgb_to_linear`]: linear light in [0, 1] to its sRGB encoding.
pub fn linear_to_srgb(l: f32) -> f32 {
    let l = f64::from(l);
    let c = if l <= 0.003_130_8 {
        l * 12.92
    } else {
        1.055 * l.powf(1.0 / 2.4) - 0.055
    };
    c as f32
}

/// A single-level 2D texture of RGBA texels, stored as linear `f32`.
///
/// The texels are kept decoded so that sampling filters in linear space, as a GPU does
/// for an `*_srgb` format; the [`ColorSpace`] records which format the texture has on
/// the GPU, so [`Texture2d::to_rgba8`] can give back the bytes to upload.
#[derive(Clone, Debug, PartialEq)]
pub struct Texture2d {
    width: u32,
    height: u32,
    color_space: ColorSpace,
    texels: Vec<Vec4>,
}

impl Texture2d {
    /// A texture from 8-bit RGBA texels; sRGB channels are decoded with the exact EOTF.
    #[cfg(feature = "image")]
    pub fn from_rgba8(image: RgbaImage, color_space: ColorSpace) -> Result<Self, TextureError> {
        let (width, height) = image.dimensions();
        Self::from_fn(width, height, color_space, |x, y| image.get_pixel(x, y).0)
    }

    /// A texture whose texel `(x, y)` (row `y` from the top) has the 8-bit RGBA value
    /// `f(x, y)`, decoded by `color_space`.
    pub fn from_fn(
        width: u32,
        height: u32,
        color_space: ColorSpace,
        mut f: impl FnMut(u32, u32) -> [u8; 4],
    ) -> Result<Self, TextureError> {
        check_size(width, height)?;
        let texels = (0..height)
            .flat_map(|y| (0..width).map(move |x| (x, y)))
            .map(|(x, y)| decode(f(x, y), color_space))
            .collect();
        Ok(Self {
            width,
            height,
            color_space,
            texels,
        })
    }

    /// A texture of linear texels in row-major order (row 0 at the top), for data that
    /// is not 8-bit color; its color space is [`ColorSpace::Linear`].
    pub fn from_linear(width: u32, height: u32, texels: Vec<Vec4>) -> Result<Self, TextureError> {
        check_size(width, height)?;
        let expected = width as usize * height as usize;
        if texels.len() != expected {
            return Err(TextureError::TexelCount {
                width,
                height,
                expected,
                found: texels.len(),
            });
        }
        Ok(Self {
            width,
            height,
            color_space: ColorSpace::Linear,
            texels,
        })
    }

    /// The width in texels (at least 1).
    pub fn width(&self) -> u32 {
        self.width
    }

    /// The height in texels (at least 1).
    pub fn height(&self) -> u32 {
        self.height
    }

    /// How the texture's 8-bit form encodes color.
    pub fn color_space(&self) -> ColorSpace {
        self.color_space
    }

    /// The linear value of texel `(x, y)`. Panics if the texel is outside the texture.
    pub fn texel(&self, x: u32, y: u32) -> Vec4 {
        assert!(
            x < self.width && y < self.height,
            "texel ({x}, {y}) is outside the {}x{} texture",
            self.width,
            self.height
        );
        self.texels[y as usize * self.width as usize + x as usize]
    }

    /// The texels as 8-bit RGBA in the texture's color space (re-encoded with the exact
    /// sRGB OETF for [`ColorSpace::Srgb`]), for uploading to a GPU texture of the
    /// matching format. Values outside [0, 1] are clamped; 8-bit input round-trips.
    #[cfg(feature = "image")]
    pub fn to_rgba8(&self) -> RgbaImage {
        RgbaImage::from_fn(self.width, self.height, |x, y| {
            image::Rgba(encode(self.texel(x, y), self.color_space))
        })
    }

    /// The filtered value at `uv` (texture coordinates, (0, 0) the top-left corner).
    ///
    /// Nearest picks texel `floor(u * width)`; linear blends the four texels around
    /// `u * width - 0.5` with weights from its fractional part. Each texel index is
    /// addressed on its own: repeat wraps it (euclidean modulo), clamp-to-edge clamps it
    /// to `[0, width - 1]`. A NaN coordinate samples as 0 and an infinite one as the
    /// largest finite value, so no input panics.
    pub fn sample(&self, sampler: &Sampler, uv: Vec2) -> Vec4 {
        let u = texel_space(uv.x, self.width);
        let v = texel_space(uv.y, self.height);
        match sampler.filter {
            Filter::Nearest => {
                let x = address(floor_index(u), self.width, sampler.address_u);
                let y = address(floor_index(v), self.height, sampler.address_v);
                self.texel_unchecked(x, y)
            }
            Filter::Linear => {
                let (u, v) = (u - 0.5, v - 0.5);
                let (fu0, fv0) = (floor(u), floor(v));
                let (i, j) = (fu0 as i64, fv0 as i64);
                let (fu, fv) = (u - fu0, v - fv0);
                // Each of the four texel indices is addressed once.
                let x0 = address(i, self.width, sampler.address_u);
                let x1 = address(i.saturating_add(1), self.width, sampler.address_u);
                let y0 = address(j, self.height, sampler.address_v);
                let y1 = address(j.saturating_add(1), self.height, sampler.address_v);
                let top =
                    self.texel_unchecked(x0, y0) * (1.0 - fu) + self.texel_unchecked(x1, y0) * fu;
                let bottom =
                    self.texel_unchecked(x0, y1) * (1.0 - fu) + self.texel_unchecked(x1, y1) * fu;
                top * (1.0 - fv) + bottom * fv
            }
        }
    }

    /// [`Texture2d::sample`] at the `W` coordinates of lanes (one quad or two), with
    /// the same results bit for bit.
    ///
    /// Coordinates, texel indices, addressing and weights are computed for all
    /// lanes together (arrays the compiler turns into SIMD, with `i32` indices); only
    /// the texel reads and their blend are per lane, with the very operations of the
    /// one-coordinate path. Lanes with a coordinate that is not finite or lies more
    /// than 2^22 texels out takes the one-coordinate path lane by lane: there the `i64`
    /// indices and the saturation of huge values matter.
    // Always inlined, like the quad twins that call it, so that it is compiled for the
    // caller's instruction set.
    #[inline(always)]
    pub fn sample_lanes<const W: usize>(&self, sampler: &Sampler, uv: Vec2xN<W>) -> Vec4xN<W> {
        let (width, height) = (self.width as f32, self.height as f32);
        let u = uv.x.0.map(|c| c * width);
        let v = uv.y.0.map(|c| c * height);
        // NaN fails the comparison too. Texel indices are computed in `u32` below.
        let near = u
            .iter()
            .chain(&v)
            .fold(true, |ok, t| ok & (t.abs() < LANE_RANGE));
        if !near || self.texels.len() > u32::MAX as usize {
            return Vec4xN::from_fn(|l| self.sample(sampler, uv.lane(l)));
        }
        let texels: [Vec4; W] = match sampler.filter {
            Filter::Nearest => {
                let index = |t: f32| small_integer_to_i32(floor(t));
                let x = address_lanes(u.map(index), self.width, sampler.address_u);
                let y = address_lanes(v.map(index), self.height, sampler.address_v);
                self.texels_at(self.row_starts(y), x)
            }
            Filter::Linear => {
                let u = u.map(|t| t - 0.5);
                let v = v.map(|t| t - 0.5);
                let (fu0, fv0) = (u.map(floor), v.map(floor));
                let fu: [f32; W] = std::array::from_fn(|l| u[l] - fu0[l]);
                let fv: [f32; W] = std::array::from_fn(|l| v[l] - fv0[l]);
                let (i, j) = (fu0.map(small_integer_to_i32), fv0.map(small_integer_to_i32));
                let (mode_u, mode_v) = (sampler.address_u, sampler.address_v);
                let x0 = address_lanes(i, self.width, mode_u);
                let x1 = address_lanes(i.map(|i| i + 1), self.width, mode_u);
                let y0 = address_lanes(j, self.height, mode_v);
                let y1 = address_lanes(j.map(|j| j + 1), self.height, mode_v);
                let (r0, r1) = (self.row_starts(y0), self.row_starts(y1));
                let (t00, t10) = (self.texels_at(r0, x0), self.texels_at(r0, x1));
                let (t01, t11) = (self.texels_at(r1, x0), self.texels_at(r1, x1));
                std::array::from_fn(|l| {
                    let (fu, fv) = (fu[l], fv[l]);
                    let top = t00[l] * (1.0 - fu) + t10[l] * fu;
                    let bottom = t01[l] * (1.0 - fu) + t11[l] * fu;
                    top * (1.0 - fv) + bottom * fv
                })
            }
        };
        Vec4xN::from(texels)
    }

    /// The index of the first texel of each of `W` rows (addressed, so in range; the
    /// caller has checked that indices fit `u32`).
    #[inline(always)]
    fn row_starts<const W: usize>(&self, y: [u32; W]) -> [u32; W] {
        let w = self.width;
        let mut out = y;
        for r in &mut out {
            *r *= w;
        }
        out
    }

    /// The texels at columns `x` of rows starting at `row` (see [`Self::row_starts`]).
    ///
    /// Read without bounds checks: sixteen checked reads a bilinear quad were a tenth of
    /// its sampling cost, and the indices are in range by construction.
    #[inline(always)]
    fn texels_at<const W: usize>(&self, row: [u32; W], x: [u32; W]) -> [Vec4; W] {
        let at = |l: usize| {
            let i = (row[l] + x[l]) as usize;
            debug_assert!(i < self.texels.len());
            // SAFETY: `address_lanes` gives `x < width` and `y < height`, `row = y *
            // width` (no overflow: the caller checked that the texel count fits `u32`),
            // and every constructor makes `texels.len() == width * height`.
            unsafe { *self.texels.get_unchecked(i) }
        };
        let mut out = [Vec4::ZERO; W];
        for (l, texel) in out.iter_mut().enumerate() {
            *texel = at(l);
        }
        out
    }

    /// The texel at an index [`address`] produced (always in range).
    #[inline]
    fn texel_unchecked(&self, x: u32, y: u32) -> Vec4 {
        self.texels[y as usize * self.width as usize + x as usize]
    }
}

fn check_size(width: u32, height: u32) -> Result<(), TextureError> {
    if width == 0 || height == 0 {
        Err(TextureError::ZeroSize { width, height })
    } else {
        Ok(())
    }
}

fn decode(rgba: [u8; 4], color_space: ColorSpace) -> Vec4 {
    let unorm = |b: u8| f32::from(b) / 255.0;
    let color = |b: u8| match color_space {
        ColorSpace::Srgb => srgb_eotf(f64::from(b) / 255.0) as f32,
        ColorSpace::Linear => unorm(b),
    };
    Vec4::new(
        color(rgba[0]),
        color(rgba[1]),
        color(rgba[2]),
        unorm(rgba[3]),
    )
}

#[cfg(feature = "image")]
fn encode(texel: Vec4, color_space: ColorSpace) -> [u8; 4] {
    let unorm = |c: f32| (c.clamp(0.0, 1.0) * 255.0).round() as u8;
    let color = |c: f32| match color_space {
        ColorSpace::Srgb => unorm(linear_to_srgb(c.clamp(0.0, 1.0))),
        ColorSpace::Linear => unorm(c),
    };
    [
        color(texel.x),
        color(texel.y),
        color(texel.z),
        unorm(texel.w),
    ]
}

/// `coord * size`, with NaN taken as 0 and infinities as the largest finite values.
fn texel_space(coord: f32, size: u32) -> f32 {
    let t = coord * size as f32;
    if t.is_nan() {
        0.0
    } else {
        t.clamp(f32::MIN, f32::MAX)
    }
}

/// `floor(t)` as a texel index (saturating far outside the texture, where every
/// addressing mode gives the same texel anyway for clamp, and f32 has no fraction left).
fn floor_index(t: f32) -> i64 {
    floor(t) as i64
}

fn address(i: i64, size: u32, mode: AddressMode) -> u32 {
    let size = i64::from(size);
    let i = match mode {
        // Power-of-two sizes (the usual case) wrap with a mask, the same as the
        // euclidean remainder in two's complement; others divide.
        AddressMode::Repeat if size & (size - 1) == 0 => i & (size - 1),
        AddressMode::Repeat => i.rem_euclid(size),
        AddressMode::ClampToEdge => i.clamp(0, size - 1),
    };
    i as u32
}

/// How far out (in texels) [`Texture2d::sample_lanes`] computes indices in `i32`: far
/// enough that `t - 0.5` and `floor(t) + 1` stay exact, and `i32` addressing equals the
/// `i64` addressing of the one-coordinate path.
const LANE_RANGE: f32 = 4_194_304.0;

/// [`address`] for four in-range `i32` indices at once.
///
/// Always inlined and written out per lane with always-inlined helpers (not
/// `array::map` or closures, which are not always inlined), so that it is compiled for
/// the caller's instruction set as part of [`Texture2d::sample_lanes`]. Clamping is
/// `max` then `min` rather than `i32::clamp`, which checks its bounds (the same values:
/// `size` is at least 1).
#[inline(always)]
fn address_lanes<const W: usize>(i: [i32; W], size: u32, mode: AddressMode) -> [u32; W] {
    let size = size as i32;
    match mode {
        AddressMode::Repeat if size & (size - 1) == 0 => each_lane(i, size, wrap_power_of_two),
        AddressMode::Repeat => each_lane(i, size, wrap),
        AddressMode::ClampToEdge => each_lane(i, size, clamp_to_edge),
    }
}

/// `f(i, size)` on each lane: a loop of known length over a function item (a type of
/// its own, so the call is static and inlined).
#[inline(always)]
fn each_lane<const W: usize>(i: [i32; W], size: i32, f: impl Fn(i32, i32) -> u32) -> [u32; W] {
    let mut out = [0; W];
    for l in 0..W {
        out[l] = f(i[l], size);
    }
    out
}

#[inline(always)]
fn wrap_power_of_two(i: i32, size: i32) -> u32 {
    (i & (size - 1)) as u32
}

#[inline(always)]
fn wrap(i: i32, size: i32) -> u32 {
    // `i.rem_euclid(size)` for `size > 0`, spelled out: the library's is not inlined.
    let r = i % size;
    (if r < 0 { r + size } else { r }) as u32
}

#[inline(always)]
fn clamp_to_edge(i: i32, size: i32) -> u32 {
    i.max(0).min(size - 1) as u32
}

/// A texture coordinate, uniform (`Vec2`) or lanes ([`Vec2xN`]).
pub trait SampleCoord: Copy {
    /// `Vec4` for a uniform coordinate, [`Vec4xN`] for lanes.
    type Out;
    /// The filtered value at this coordinate, lane by lane.
    fn sample_from(self, texture: &Texture2d, sampler: &Sampler) -> Self::Out;
}

impl SampleCoord for Vec2 {
    type Out = Vec4;
    #[inline]
    fn sample_from(self, texture: &Texture2d, sampler: &Sampler) -> Vec4 {
        texture.sample(sampler, self)
    }
}

impl<const W: usize> SampleCoord for Vec2xN<W> {
    type Out = Vec4xN<W>;
    #[inline(always)]
    fn sample_from(self, texture: &Texture2d, sampler: &Sampler) -> Vec4xN<W> {
        texture.sample_lanes(sampler, self)
    }
}

/// An explicit level of detail, uniform or lanes. Textures have one level, so its value
/// never changes the result.
pub trait MipLevel: Copy {}

impl MipLevel for f32 {}
impl<const W: usize> MipLevel for F32xN<W> {}

/// `textureSample(tex, s, uv)`: the filtered texel at `uv` (see [`Texture2d::sample`]);
/// lane coordinates give lane results.
#[inline(always)]
pub fn sample<U: SampleCoord>(tex: &Texture2d, s: &Sampler, uv: U) -> U::Out {
    uv.sample_from(tex, s)
}

/// `textureSampleLevel(tex, s, uv, level)`: the same as [`sample`], since textures have
/// a single level; the result's uniformity follows `uv`.
#[inline(always)]
pub fn sample_level<U: SampleCoord, L: MipLevel>(
    tex: &Texture2d,
    s: &Sampler,
    uv: U,
    level: L,
) -> U::Out {
    let _ = level;
    uv.sample_from(tex, s)
}

/// Texture handles are types in shader signatures but have no uniform layout.
impl crate::ir::ShaderType for Texture2d {
    fn ir_type(mb: &mut crate::ir::ModuleBuilder) -> naga::Handle<naga::Type> {
        mb.insert_type(
            None,
            naga::TypeInner::Image {
                dim: naga::ImageDimension::D2,
                arrayed: false,
                class: naga::ImageClass::Sampled {
                    kind: naga::ScalarKind::Float,
                    multi: false,
                },
            },
        )
    }
    const LAYOUT: crate::ir::Layout = crate::ir::Layout { size: 0, align: 1 };
    fn write_uniform(&self, _: &mut [u8]) {}
}

impl crate::ir::ShaderType for Sampler {
    fn ir_type(mb: &mut crate::ir::ModuleBuilder) -> naga::Handle<naga::Type> {
        mb.insert_type(None, naga::TypeInner::Sampler { comparison: false })
    }
    const LAYOUT: crate::ir::Layout = crate::ir::Layout { size: 0, align: 1 };
    fn write_uniform(&self, _: &mut [u8]) {}
}

#[cfg(test)]
#[allow(
    clippy::needless_range_loop,
    reason = "tests walk the four lanes by index"
)]
mod tests {
    use super::*;
    use crate::dsl::lanes::{F32x4, Vec2x4};

    /// 4x2 linear texture whose texel (x, y) is (x, y, x + 4y, 1) / 8.
    fn grid() -> Texture2d {
        let texels = (0..2)
            .flat_map(|y| {
                (0..4).map(move |x| Vec4::new(x as f32, y as f32, (x + 4 * y) as f32, 8.0) / 8.0)
            })
            .collect();
        Texture2d::from_linear(4, 2, texels).unwrap()
    }

    fn centre(x: u32, y: u32) -> Vec2 {
        Vec2::new((x as f32 + 0.5) / 4.0, (y as f32 + 0.5) / 2.0)
    }

    #[test]
    fn texel_centres_are_exact_for_both_filters() {
        let t = grid();
        for s in [
            Sampler::nearest_clamp(),
            Sampler::linear_clamp(),
            Sampler::linear_repeat(),
        ] {
            for y in 0..2 {
                for x in 0..4 {
                    assert_eq!(
                        t.sample(&s, centre(x, y)),
                        t.texel(x, y),
                        "{s:?} at ({x}, {y})"
                    );
                }
            }
        }
    }

    #[test]
    fn repeat_wraps_at_one_and_below_zero() {
        let t = grid();
        let s = Sampler::nearest_repeat();
        assert_eq!(t.sample(&s, Vec2::new(1.0, 0.25)), t.texel(0, 0));
        assert_eq!(t.sample(&s, Vec2::new(1.0 + 0.6, 0.25)), t.texel(2, 0));
        assert_eq!(t.sample(&s, Vec2::new(-0.25, 0.25)), t.texel(3, 0));
        assert_eq!(t.sample(&s, Vec2::new(0.1, -0.25)), t.texel(0, 1));
        // Linear at u = 0 straddles the seam: half the last texel, half the first.
        let l = t.sample(&Sampler::linear_repeat(), Vec2::new(0.0, 0.25));
        assert_eq!(l, (t.texel(3, 0) + t.texel(0, 0)) * 0.5);
    }

    #[test]
    fn clamp_to_edge_extends_the_edge_texels() {
        let t = grid();
        for s in [Sampler::nearest_clamp(), Sampler::linear_clamp()] {
            assert_eq!(t.sample(&s, Vec2::new(1.5, 0.25)), t.texel(3, 0));
            assert_eq!(t.sample(&s, Vec2::new(1.0, 0.75)), t.texel(3, 1));
            assert_eq!(t.sample(&s, Vec2::new(-3.0, -1.0)), t.texel(0, 0));
        }
        assert_eq!(
            t.sample(&Sampler::nearest_clamp(), Vec2::new(-0.25, 0.25)),
            t.texel(0, 0)
        );
    }

    #[test]
    fn bilinear_midpoint_averages_neighbours() {
        let t = grid();
        let s = Sampler::linear_clamp();
        // Halfway between the centres of texels 1 and 2 of row 0.
        assert_eq!(
            t.sample(&s, Vec2::new(0.5, 0.25)),
            (t.texel(1, 0) + t.texel(2, 0)) * 0.5
        );
        // The middle of the four texels (1,0), (2,0), (1,1), (2,1).
        let four = (t.texel(1, 0) + t.texel(2, 0) + t.texel(1, 1) + t.texel(2, 1)) * 0.25;
        assert_eq!(t.sample(&s, Vec2::new(0.5, 0.5)), four);
        // A quarter of the way from texel 0's centre to texel 1's.
        let q = t.sample(&s, Vec2::new(0.5 / 4.0 + 0.25 / 4.0, 0.25));
        assert_eq!(q, t.texel(0, 0) * 0.75 + t.texel(1, 0) * 0.25);
    }

    #[test]
    fn non_finite_coordinates_do_not_panic() {
        let t = grid();
        for s in [
            Sampler::nearest_repeat(),
            Sampler::linear_repeat(),
            Sampler::linear_clamp(),
        ] {
            for c in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY, 1e30] {
                let r = t.sample(&s, Vec2::new(c, c));
                assert!(r.is_finite(), "{s:?} at {c}: {r}");
            }
        }
        assert_eq!(
            t.sample(&Sampler::nearest_clamp(), Vec2::NAN),
            t.texel(0, 0)
        );
    }

    #[test]
    fn srgb_decodes_with_the_exact_eotf() {
        let t = Texture2d::from_fn(3, 1, ColorSpace::Srgb, |x, _| {
            let v = [0, 128, 255][x as usize];
            [v, v, v, v]
        })
        .unwrap();
        assert_eq!(t.texel(0, 0), Vec4::ZERO);
        assert_eq!(t.texel(2, 0), Vec4::ONE);
        let exact = ((128.0_f64 / 255.0 + 0.055) / 1.055).powf(2.4) as f32;
        assert_eq!(t.texel(1, 0).x, exact);
        assert!((exact - 0.215_860_5).abs() < 1e-6);
        assert_eq!(t.texel(1, 0).w, 128.0 / 255.0, "alpha stays linear");
        let low = srgb_to_linear(10.0 / 255.0);
        assert_eq!(low, ((10.0_f64 / 255.0) / 12.92) as f32);
    }

    #[test]
    #[cfg(feature = "image")]
    fn rgba8_round_trips_in_both_color_spaces() {
        let img = RgbaImage::from_fn(256, 1, |x, _| {
            image::Rgba([x as u8, 255 - x as u8, (x * 7) as u8, x as u8])
        });
        for cs in [ColorSpace::Srgb, ColorSpace::Linear] {
            let t = Texture2d::from_rgba8(img.clone(), cs).unwrap();
            assert_eq!(t.color_space(), cs);
            assert_eq!((t.width(), t.height()), (256, 1));
            assert_eq!(t.to_rgba8(), img, "{cs:?}");
        }
    }

    #[test]
    fn empty_or_mismatched_textures_are_errors() {
        assert_eq!(
            Texture2d::from_fn(0, 4, ColorSpace::Srgb, |_, _| [0; 4]),
            Err(TextureError::ZeroSize {
                width: 0,
                height: 4
            })
        );
        #[cfg(feature = "image")]
        assert!(Texture2d::from_rgba8(RgbaImage::new(3, 0), ColorSpace::Linear).is_err());
        let e = Texture2d::from_linear(2, 2, vec![Vec4::ZERO; 3]).unwrap_err();
        assert_eq!(
            e,
            TextureError::TexelCount {
                width: 2,
                height: 2,
                expected: 4,
                found: 3
            }
        );
        assert!(e.to_string().contains("needs 4 texels"));
    }

    #[test]
    fn quads_sample_bit_for_bit_as_single_coordinates_do() {
        // Power-of-two and other sizes, every filter and addressing mode, coordinates
        // from a fixed pseudo-random sequence over several tiles, plus texel edges and
        // values that take the one-coordinate path (far out, infinite, NaN).
        let mut rng = crate::test_rng::Xorshift64::new(0x2545_f491_4f6c_dd1d);
        let mut next = move || rng.next_unit();
        let textures = [(4, 2), (64, 64), (5, 3), (1, 7)].map(|(w, h)| {
            Texture2d::from_fn(w, h, ColorSpace::Srgb, |x, y| {
                let b = (x * 37 + y * 101) as u8;
                [b, b.wrapping_mul(3), 255 - b, b ^ 0x5a]
            })
            .unwrap()
        });
        let samplers = [
            Sampler::nearest_clamp(),
            Sampler::nearest_repeat(),
            Sampler::linear_clamp(),
            Sampler::linear_repeat(),
            Sampler {
                filter: Filter::Linear,
                address_u: AddressMode::Repeat,
                address_v: AddressMode::ClampToEdge,
            },
        ];
        let special = [
            0.0,
            -0.0,
            0.5,
            1.0,
            -1.0,
            0.125,
            3e5,
            -2e6,
            1e7,
            f32::INFINITY,
            f32::NAN,
        ];
        for t in &textures {
            for s in &samplers {
                for k in 0..20_000 {
                    let mut coord = || {
                        if k % 16 == 0 {
                            special[(next() * special.len() as f32) as usize % special.len()]
                        } else {
                            (next() - 0.5) * 6.0
                        }
                    };
                    let uv: [Vec2; 4] = std::array::from_fn(|_| Vec2::new(coord(), coord()));
                    let quad = t.sample_lanes(s, Vec2x4::from(uv));
                    for l in 0..4 {
                        let (a, b) = (quad.lane(l), t.sample(s, uv[l]));
                        assert_eq!(
                            a.to_array().map(f32::to_bits),
                            b.to_array().map(f32::to_bits),
                            "{s:?} at {:?}",
                            uv[l]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn lane_coordinates_sample_lane_by_lane() {
        let t = grid();
        let s = Sampler::linear_repeat();
        let uv = Vec2x4::from([
            centre(0, 0),
            Vec2::new(0.5, 0.5),
            Vec2::new(-0.3, 1.2),
            Vec2::new(0.9, 0.1),
        ]);
        let r = sample(&t, &s, uv);
        for i in 0..4 {
            assert_eq!(r.lane(i), sample(&t, &s, uv.lane(i)));
        }
        assert_eq!(sample_level(&t, &s, uv, 3.0), r);
        assert_eq!(
            sample_level(&t, &s, centre(1, 1), F32x4::splat(0.0)),
            t.texel(1, 1)
        );
    }
}
