//! Generated material maps, so a scene shows the technique without any image files, and
//! image files (PNG, JPEG) for the rest.
//!
//! Generated colours are given as the 8-bit texel values would be (`round(c * 255)`),
//! exactly like a painted image: sRGB-encoded for the diffuse and emission maps, linear
//! for the ramp and the threshold map. They go through the same 8-bit path as an image
//! file, so the CPU and the GPU see the same texels.

use std::path::Path;

use crate::dsl::{ColorSpace, Texture2d, TextureError};

/// Largest side, in texels, of a generated texture or an image file: a 4096² texture
/// already takes 256 MiB as the CPU's linear `f32` texels.
pub const MAX_TEXTURE_SIDE: u32 = 4096;

/// Which texture coordinate stripes run across.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum StripeAxis {
    /// Stripes repeat along u (each stripe is a vertical band of the texture).
    U,
    /// Stripes repeat along v (horizontal bands).
    V,
}

/// A generated texture. Colours are RGBA in [0, 1], as 8-bit texel values.
#[derive(Clone, Debug, PartialEq)]
pub enum TextureSpec {
    /// `cells` squares across and down, alternating between the two colours.
    Checker {
        /// Width and height in texels.
        size: [u32; 2],
        /// Squares across and down.
        cells: [u32; 2],
        /// The two alternating colours (the top-left square has the first).
        colors: [[f32; 4]; 2],
    },
    /// A `width`x1 light ramp with hard steps: `NdL` in `[i / n, (i + 1) / n)` reads
    /// `steps[i]` (grey).
    Ramp {
        /// The steps' values, darkest (NdL = 0) first.
        steps: Vec<f32>,
        /// Texels across (at least one per step).
        width: u32,
    },
    /// Smooth value noise on a `cells` lattice that wraps, so it tiles seamlessly,
    /// blending between the two colours.
    Noise {
        /// Width and height in texels.
        size: [u32; 2],
        /// Lattice cells across and down.
        cells: [u32; 2],
        /// Picks the lattice values.
        seed: u32,
        /// The colours at noise 0 and 1.
        colors: [[f32; 4]; 2],
    },
    /// `count` stripes of the second colour over the first, each `duty` of its period.
    Stripes {
        /// Width and height in texels.
        size: [u32; 2],
        /// Stripes across the texture.
        count: u32,
        /// The coordinate the stripes repeat along.
        along: StripeAxis,
        /// Fraction of each period in the stripe colour, in [0, 1].
        duty: f32,
        /// Background, then stripe.
        colors: [[f32; 4]; 2],
    },
    /// One texel of one colour.
    Solid {
        /// The colour.
        color: [f32; 4],
    },
}

impl TextureSpec {
    /// The texture, decoded by `color_space` (sRGB for diffuse and emission, linear for
    /// the ramp and the threshold map). Fails only for a side of zero texels.
    pub fn generate(&self, color_space: ColorSpace) -> Result<Texture2d, TextureError> {
        match self {
            TextureSpec::Checker {
                size,
                cells,
                colors,
            } => {
                let c = colors.map(to_rgba8);
                Texture2d::from_fn(size[0], size[1], color_space, |x, y| {
                    let cx = u64::from(x) * u64::from(cells[0]) / u64::from(size[0]);
                    let cy = u64::from(y) * u64::from(cells[1]) / u64::from(size[1]);
                    c[((cx + cy) % 2) as usize]
                })
            }
            TextureSpec::Ramp { steps, width } => {
                let n = steps.len().max(1) as u64;
                Texture2d::from_fn(*width, 1, color_space, |x, _| {
                    let i = (u64::from(x) * n / u64::from(*width).max(1)) as usize;
                    let v = steps.get(i).copied().unwrap_or(1.0);
                    to_rgba8([v, v, v, 1.0])
                })
            }
            TextureSpec::Noise {
                size,
                cells,
                seed,
                colors,
            } => Texture2d::from_fn(size[0], size[1], color_space, |x, y| {
                let u = (x as f32 + 0.5) / size[0] as f32 * cells[0] as f32;
                let v = (y as f32 + 0.5) / size[1] as f32 * cells[1] as f32;
                let t = value_noise(u, v, *cells, *seed);
                to_rgba8(lerp(colors[0], colors[1], t))
            }),
            TextureSpec::Stripes {
                size,
                count,
                along,
                duty,
                colors,
            } => {
                let c = colors.map(to_rgba8);
                Texture2d::from_fn(size[0], size[1], color_space, |x, y| {
                    let (i, n) = match along {
                        StripeAxis::U => (x, size[0]),
                        StripeAxis::V => (y, size[1]),
                    };
                    let t = (i as f32 + 0.5) / n as f32 * *count as f32;
                    c[usize::from(t.fract() < *duty)]
                })
            }
            TextureSpec::Solid { color } => {
                let c = to_rgba8(*color);
                Texture2d::from_fn(1, 1, color_space, |_, _| c)
            }
        }
    }
}

/// An image file (PNG or JPEG) as a texture decoded by `color_space`; sides over
/// [`MAX_TEXTURE_SIDE`] are refused before decoding.
pub fn load_image(
    path: &Path,
    color_space: ColorSpace,
) -> Result<Texture2d, Box<dyn std::error::Error + Send + Sync>> {
    let mut reader = image::ImageReader::open(path)?.with_guessed_format()?;
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_TEXTURE_SIDE);
    limits.max_image_height = Some(MAX_TEXTURE_SIDE);
    reader.limits(limits);
    let image = reader.decode()?.to_rgba8();
    Ok(Texture2d::from_rgba8(image, color_space)?)
}

fn to_rgba8(c: [f32; 4]) -> [u8; 4] {
    c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)
}

fn lerp(a: [f32; 4], b: [f32; 4], t: f32) -> [f32; 4] {
    [0, 1, 2, 3].map(|i| a[i] + (b[i] - a[i]) * t)
}

/// Bilinear value noise with smoothstep weights on a lattice that wraps at `cells`.
fn value_noise(u: f32, v: f32, cells: [u32; 2], seed: u32) -> f32 {
    let (iu, iv) = (u.floor(), v.floor());
    let (fu, fv) = (u - iu, v - iv);
    let lattice = |du: u32, dv: u32| {
        let x = (iu as u32).wrapping_add(du) % cells[0].max(1);
        let y = (iv as u32).wrapping_add(dv) % cells[1].max(1);
        hash01(x, y, seed)
    };
    let s = |t: f32| t * t * (3.0 - 2.0 * t);
    let (su, sv) = (s(fu), s(fv));
    let top = lattice(0, 0) * (1.0 - su) + lattice(1, 0) * su;
    let bottom = lattice(0, 1) * (1.0 - su) + lattice(1, 1) * su;
    top * (1.0 - sv) + bottom * sv
}

/// A well-mixed hash of a lattice point to [0, 1] (the lowbias32 finaliser).
fn hash01(x: u32, y: u32, seed: u32) -> f32 {
    let mut h =
        x.wrapping_mul(0x8da6_b343) ^ y.wrapping_mul(0xd816_3841) ^ seed.wrapping_mul(0xcb1a_b31f);
    h ^= h >> 16;
    h = h.wrapping_mul(0x7feb_352d);
    h ^= h >> 15;
    h = h.wrapping_mul(0x846c_a68b);
    h ^= h >> 16;
    (h >> 8) as f32 / (1u32 << 24) as f32
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ramp_has_hard_steps() {
        let ramp = TextureSpec::Ramp {
            steps: vec![0.2, 0.55, 1.0],
            width: 3,
        }
        .generate(ColorSpace::Linear)
        .unwrap();
        let values: Vec<f32> = (0..3).map(|x| ramp.texel(x, 0).x).collect();
        assert_eq!(values, vec![51.0 / 255.0, 140.0 / 255.0, 1.0]);
        let wide = TextureSpec::Ramp {
            steps: vec![0.2, 0.55, 1.0],
            width: 256,
        }
        .generate(ColorSpace::Linear)
        .unwrap();
        assert_eq!(wide.texel(85, 0).x, 51.0 / 255.0);
        assert_eq!(wide.texel(86, 0).x, 140.0 / 255.0);
        assert_eq!(wide.texel(255, 0).x, 1.0);
    }

    #[test]
    fn checker_stripes_and_solid_use_their_colours() {
        let black = [0.0, 0.0, 0.0, 1.0];
        let white = [1.0; 4];
        let checker = TextureSpec::Checker {
            size: [4, 4],
            cells: [2, 2],
            colors: [black, white],
        }
        .generate(ColorSpace::Srgb)
        .unwrap();
        assert_eq!(checker.texel(0, 0).x, 0.0);
        assert_eq!(checker.texel(2, 0).x, 1.0);
        assert_eq!(checker.texel(2, 2).x, 0.0);
        let stripes = TextureSpec::Stripes {
            size: [8, 1],
            count: 2,
            along: StripeAxis::U,
            duty: 0.25,
            colors: [black, white],
        }
        .generate(ColorSpace::Linear)
        .unwrap();
        let row: Vec<f32> = (0..8).map(|x| stripes.texel(x, 0).x).collect();
        assert_eq!(row, vec![1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
        let solid = TextureSpec::Solid { color: white }
            .generate(ColorSpace::Srgb)
            .unwrap();
        assert_eq!((solid.width(), solid.height()), (1, 1));
    }

    #[test]
    fn noise_varies_tiles_and_is_deterministic() {
        let spec = TextureSpec::Noise {
            size: [64, 8],
            cells: [8, 1],
            seed: 3,
            colors: [[0.0, 0.0, 0.0, 1.0], [1.0; 4]],
        };
        let a = spec.generate(ColorSpace::Linear).unwrap();
        assert_eq!(a, spec.generate(ColorSpace::Linear).unwrap());
        let row: Vec<f32> = (0..64).map(|x| a.texel(x, 0).x).collect();
        let (lo, hi) = row
            .iter()
            .fold((1.0f32, 0.0f32), |(lo, hi), &v| (lo.min(v), hi.max(v)));
        assert!(hi - lo > 0.3, "{lo}..{hi}");
        // Wraps: the last texel and the first are neighbours on the lattice.
        assert!((row[63] - row[0]).abs() < 0.2);
    }

    #[test]
    fn a_missing_image_is_an_error() {
        let e = load_image(Path::new("/nonexistent/toon/x.png"), ColorSpace::Srgb);
        assert!(e.is_err());
    }
}
