//! Attribute interpolation as llvmpipe sets it up and evaluates it.
//!
//! Per triangle, every attribute gets a plane equation over integer pixel coordinates,
//! `a(X, Y) = a0 + dadx * X + dady * Y`, computed in `f32` from the three vertices'
//! *unsnapped* window positions (`lp_state_setup.c`, Mesa 22.3 as shipped with Debian
//! 12's lavapipe):
//!
//! ```text
//! ooa  = 1 / (dx01 * dy20 - dy01 * dx20)        (dxy01 = p0 - p1, dxy20 = p2 - p0)
//! dadx = da01 * (dy20 * ooa) - da20 * (dy01 * ooa)
//! dady = da20 * (dx01 * ooa) - da01 * (dx20 * ooa)
//! a0   = a_0 - (dadx * (x0 - 0.5) + dady * (y0 - 0.5))
//! ```
//!
//! The `- 0.5` puts the sample point at the pixel centre. At a fragment, the plane is
//! evaluated with two fused multiply-adds (`lp_build_fmuladd`, fused on hosts with FMA),
//! `fma(dady, Y, fma(dadx, X, a0))`. Depth is the plane of window z, linear in screen
//! space; `1/w` has a plane of its own, and a perspective-correct varying is the plane
//! of `a/w` (each vertex's value premultiplied by its `1/w`) divided by the interpolated
//! `1/w` — a true division, as llvmpipe's `lp_build_rcp` is one.
//!
//! Evaluating planes for all four lanes of a quad, helper lanes included, extrapolates
//! naturally past the triangle's edges, which is what derivatives need.
//!
//! The evaluation uses `f32::mul_add` so that results do not depend on the host; the
//! rasterizer's band loop is compiled a second time with FMA and runs that way where
//! the CPU has it (same results, much faster than the library call; see
//! `sim::cpu_features`).

use super::clip::WindowVertex;

/// `a(X, Y) = a0 + dadx * X + dady * Y` over integer pixel coordinates, the sample point
/// of pixel `(X, Y)` being its centre.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Plane {
    /// The value at pixel (0, 0).
    pub a0: f32,
    /// Change per pixel to the right.
    pub dadx: f32,
    /// Change per pixel down.
    pub dady: f32,
}

impl Plane {
    /// The plane at the four lanes `(x[l], y[l])` of a quad.
    ///
    /// Written out lane by lane, not with `array::from_fn`: that one is not always
    /// inlined, and out of line it is compiled for the baseline target, where each
    /// `mul_add` is a call into libm instead of one FMA instruction.
    #[inline(always)]
    pub fn at(&self, x: &[f32; 4], y: &[f32; 4]) -> [f32; 4] {
        [
            self.at_pixel(x[0], y[0]),
            self.at_pixel(x[1], y[1]),
            self.at_pixel(x[2], y[2]),
            self.at_pixel(x[3], y[3]),
        ]
    }

    /// The plane at one pixel: `fma(dady, Y, fma(dadx, X, a0))`.
    #[inline(always)]
    pub(crate) fn at_pixel(&self, x: f32, y: f32) -> f32 {
        self.dady.mul_add(y, self.dadx.mul_add(x, self.a0))
    }
}

/// The triangle-wide factors every attribute's plane is built from.
#[derive(Clone, Copy, Debug)]
struct Gradients {
    dx01_ooa: f32,
    dy01_ooa: f32,
    dx20_ooa: f32,
    dy20_ooa: f32,
    x0_center: f32,
    y0_center: f32,
}

impl Gradients {
    fn new<const N: usize>(v: [&WindowVertex<N>; 3]) -> Self {
        let (dx01, dy01) = (v[0].x - v[1].x, v[0].y - v[1].y);
        let (dx20, dy20) = (v[2].x - v[0].x, v[2].y - v[0].y);
        let ooa = 1.0 / (dx01 * dy20 - dy01 * dx20);
        Self {
            dx01_ooa: dx01 * ooa,
            dy01_ooa: dy01 * ooa,
            dx20_ooa: dx20 * ooa,
            dy20_ooa: dy20 * ooa,
            x0_center: v[0].x - 0.5,
            y0_center: v[0].y - 0.5,
        }
    }

    fn plane(&self, a: [f32; 3]) -> Plane {
        let da01 = a[0] - a[1];
        let da20 = a[2] - a[0];
        let dadx = da01 * self.dy20_ooa - da20 * self.dy01_ooa;
        let dady = da20 * self.dx01_ooa - da01 * self.dx20_ooa;
        Plane {
            a0: a[0] - (dadx * self.x0_center + dady * self.y0_center),
            dadx,
            dady,
        }
    }
}

/// The planes of one triangle: depth, `1/w`, and `N` perspective-correct varyings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interpolants<const N: usize> {
    /// Window z, interpolated linearly in screen space.
    pub z: Plane,
    /// `1/w`, linear in screen space.
    pub oow: Plane,
    /// `a/w` for each varying.
    pub varyings: [Plane; N],
}

/// The interpolated values of one quad.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadValues<const N: usize> {
    /// `1/w` per lane.
    pub oow: [f32; 4],
    /// Each varying per lane.
    pub varyings: [[f32; 4]; N],
}

impl<const N: usize> Interpolants<N> {
    /// The planes of triangle `v`, in the vertex order the rasterizer uses.
    pub fn new(v: [&WindowVertex<N>; 3]) -> Self {
        let g = Gradients::new(v);
        Self {
            z: g.plane([v[0].z, v[1].z, v[2].z]),
            oow: g.plane([v[0].oow, v[1].oow, v[2].oow]),
            varyings: std::array::from_fn(|i| {
                g.plane([
                    v[0].varyings[i] * v[0].oow,
                    v[1].varyings[i] * v[1].oow,
                    v[2].varyings[i] * v[2].oow,
                ])
            }),
        }
    }

    /// `1/w` and the varyings at the four lanes `(x[l], y[l])`.
    ///
    /// Plain loops rather than `array::from_fn`, for the reason given at [`Plane::at`].
    #[inline(always)]
    pub fn quad(&self, x: &[f32; 4], y: &[f32; 4]) -> QuadValues<N> {
        let oow = self.oow.at(x, y);
        let w = [1.0 / oow[0], 1.0 / oow[1], 1.0 / oow[2], 1.0 / oow[3]];
        let mut varyings = [[0.0; 4]; N];
        for (v, plane) in varyings.iter_mut().zip(&self.varyings) {
            let a = plane.at(x, y);
            *v = [a[0] * w[0], a[1] * w[1], a[2] * w[2], a[3] * w[3]];
        }
        QuadValues { oow, varyings }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wv(x: f32, y: f32, z: f32, oow: f32, a: f32) -> WindowVertex<1> {
        WindowVertex {
            x,
            y,
            z,
            oow,
            varyings: [a],
        }
    }

    #[test]
    fn planes_reproduce_vertex_values_at_their_positions() {
        // Vertices at pixel centres, so the plane at those pixels is the vertex value.
        let v = [
            wv(0.5, 0.5, 0.0, 1.0, 1.0),
            wv(8.5, 0.5, 0.5, 1.0, 3.0),
            wv(0.5, 4.5, 1.0, 1.0, 5.0),
        ];
        let p = Interpolants::new([&v[0], &v[1], &v[2]]);
        let x = [0.0, 8.0, 0.0, 4.0];
        let y = [0.0, 0.0, 4.0, 2.0];
        assert_eq!(p.z.at(&x, &y), [0.0, 0.5, 1.0, 0.75]);
        let q = p.quad(&x, &y);
        assert_eq!(q.oow, [1.0; 4]);
        assert_eq!(q.varyings[0], [1.0, 3.0, 5.0, 4.0]);
    }

    #[test]
    fn varyings_are_perspective_correct_and_depth_is_not() {
        // Along the top edge, w goes from 1 to 3: halfway on screen is a quarter of the
        // way in clip space for a/w interpolation.
        let v = [
            wv(0.5, 0.5, 0.0, 1.0, 0.0),
            wv(8.5, 0.5, 1.0, 1.0 / 3.0, 1.0),
            wv(0.5, 8.5, 0.0, 1.0, 0.0),
        ];
        let p = Interpolants::new([&v[0], &v[1], &v[2]]);
        let q = p.quad(&[4.0; 4], &[0.0; 4]);
        // a/w at the midpoint: (0 + 1/3) / 2; 1/w: (1 + 1/3) / 2; a = 1/4.
        assert!((q.varyings[0][0] - 0.25).abs() < 1e-6, "{q:?}");
        assert!((p.z.at(&[4.0; 4], &[0.0; 4])[0] - 0.5).abs() < 1e-6);
    }
}
