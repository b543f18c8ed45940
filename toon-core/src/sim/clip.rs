//! Clipping in clip space and the viewport transform, as Mesa's draw module does them
//! for llvmpipe/lavapipe.
//!
//! llvmpipe clips x and y at the view volume, not at a guard band: its guard band is
//! only enabled for the linear rasterizer, which requires that no depth buffer is bound
//! (`check_linear_rasterizer` in `lp_state_derived.c`), and both of toon's passes bind
//! one. So a triangle that leaves the screen is cut at `|x| = w`, `|y| = w` as well as at
//! the near and far planes (`0 <= z <= w`, Vulkan's half-z range), and every window
//! coordinate handed to the fixed-point rasterizer lies within the viewport (up to
//! rounding). This matters beyond edge cases: where a triangle is cut, its pieces are
//! new triangles whose vertices, edges and interpolation planes the GPU computes from
//! the cut, so cutting the same way reproduces the same pixels.
//!
//! What is reproduced from `draw_llvm.c` / `draw_pipe_clip.c`:
//! - the clip mask per vertex: `x > w`, `x + w < 0`, `y > w`, `y + w < 0`, `z < 0`,
//!   `z > w` (planes 0..5); a triangle with an empty union is drawn as is, one whose
//!   masks share a plane is dropped, others are clipped;
//! - Sutherland–Hodgman against the planes of the union, in plane order, with plane
//!   distances `w - x`, `x + w`, `w - y`, `y + w`, `z`, `w - z`; a new vertex is
//!   interpolated from the vertex nearer to the plane (`t <= 1/2`), all attributes
//!   with the same `t` (perspective-correct varyings are linear in clip space);
//! - the polygon emitted as a fan around its first vertex (Vulkan's provoking vertex is
//!   the first, so `(p0, p[i-1], p[i])`);
//! - window coordinates `x_w = fma(x * (1/w), W/2, W/2)`, `y_w = fma(y * (1/w), -H/2,
//!   H/2)` (wgpu flips y with a negative viewport height), `z_w = z * (1/w)`, and `1/w`
//!   kept for interpolation; for vertices made by clipping, the same without the fused
//!   multiply-add, as the C clipper computes them.
//!
//! Non-finite clip coordinates drop the triangle (draw discards NaN distances too).

use glam::Vec4;

/// A vertex as the vertex stage leaves it: clip-space position and `N` varyings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClipVertex<const N: usize> {
    /// Clip-space position (`@builtin(position)` of the vertex stage).
    pub position: Vec4,
    /// The varyings, all interpolated perspective-correctly.
    pub varyings: [f32; N],
}

/// A vertex after the perspective division and the viewport transform.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WindowVertex<const N: usize> {
    /// Window x, pixels from the left edge.
    pub x: f32,
    /// Window y, pixels from the top edge.
    pub y: f32,
    /// Depth, `z / w`.
    pub z: f32,
    /// `1 / w`, the perspective divisor that interpolation needs.
    pub oow: f32,
    /// The varyings, as the vertex stage wrote them.
    pub varyings: [f32; N],
}

/// The viewport of a `width` x `height` target covering all of it, depth range [0, 1].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Viewport {
    half_width: f32,
    half_height: f32,
}

impl Viewport {
    /// The full-target viewport.
    pub fn new(width: u32, height: u32) -> Self {
        Self {
            half_width: 0.5 * width as f32,
            half_height: 0.5 * height as f32,
        }
    }

    /// Window coordinates of a vertex straight from the vertex stage (draw's compiled
    /// viewport code: one fused multiply-add per coordinate).
    #[inline(always)]
    pub fn window<const N: usize>(&self, v: &ClipVertex<N>) -> WindowVertex<N> {
        let p = v.position;
        let oow = 1.0 / p.w;
        WindowVertex {
            x: (p.x * oow).mul_add(self.half_width, self.half_width),
            y: (p.y * oow).mul_add(-self.half_height, self.half_height),
            z: p.z * oow,
            oow,
            varyings: v.varyings,
        }
    }

    /// Window coordinates of a vertex made by clipping (draw's C clipper: separate
    /// multiply and add).
    #[inline(always)]
    fn window_unfused<const N: usize>(&self, v: &ClipVertex<N>) -> WindowVertex<N> {
        let p = v.position;
        let oow = 1.0 / p.w;
        WindowVertex {
            x: p.x * oow * self.half_width + self.half_width,
            y: p.y * oow * -self.half_height + self.half_height,
            z: p.z * oow,
            oow,
            varyings: v.varyings,
        }
    }
}

/// The six view-volume planes a vertex is outside of, one bit each (0: `x > w`,
/// 1: `x < -w`, 2: `y > w`, 3: `y < -w`, 4: `z < 0`, 5: `z > w`).
pub fn clip_mask(p: Vec4) -> u8 {
    u8::from(p.x > p.w)
        | u8::from(0.0 > p.x + p.w) << 1
        | u8::from(p.y > p.w) << 2
        | u8::from(0.0 > p.y + p.w) << 3
        | u8::from(0.0 > p.z) << 4
        | u8::from(p.z > p.w) << 5
}

/// Signed distance to plane `plane` (non-negative inside).
#[inline]
fn distance(p: Vec4, plane: u32) -> f32 {
    match plane {
        0 => p.w - p.x,
        1 => p.x + p.w,
        2 => p.w - p.y,
        3 => p.y + p.w,
        4 => p.z,
        _ => p.w - p.z,
    }
}

/// The most vertices a polygon can have after clipping a triangle at six planes.
const MAX_POLYGON: usize = 3 + 6;

/// A polygon vertex: where it came from decides how its window position is computed.
#[derive(Clone, Copy)]
struct PolyVertex<const N: usize> {
    clip: ClipVertex<N>,
    made_by_clipping: bool,
}

/// Clips triangle `tri` to the view volume and hands each resulting triangle, in window
/// coordinates and in the order the GPU draws them, to `emit`. Always inlined, so that
/// it is compiled for the caller's instruction set (the rasterizer's setup has an
/// AVX2 + FMA compilation, where `mul_add` is one instruction).
#[inline(always)]
pub fn clip_triangle<const N: usize>(
    tri: [&ClipVertex<N>; 3],
    viewport: &Viewport,
    mut emit: impl FnMut([WindowVertex<N>; 3]),
) {
    if !tri.iter().all(|v| v.position.is_finite()) {
        return;
    }
    let masks = tri.map(|v| clip_mask(v.position));
    let union = masks[0] | masks[1] | masks[2];
    if union == 0 {
        emit(tri.map(|v| viewport.window(v)));
        return;
    }
    if masks[0] & masks[1] & masks[2] != 0 {
        return;
    }

    let original = |v: &ClipVertex<N>| PolyVertex {
        clip: *v,
        made_by_clipping: false,
    };
    let mut a = [original(tri[0]); MAX_POLYGON + 1];
    a[1] = original(tri[1]);
    a[2] = original(tri[2]);
    let mut b = a;
    let (mut input, mut output) = (&mut a, &mut b);
    let mut n = 3;

    for plane in 0..6 {
        if union & (1 << plane) == 0 || n < 3 {
            continue;
        }
        // Closing the loop at the end keeps the first vertex first.
        input[n] = input[0];
        let mut count = 0;
        let mut prev = input[0];
        let mut dp_prev = distance(prev.clip.position, plane);
        for vert in input[1..=n].iter().copied() {
            let dp = distance(vert.clip.position, plane);
            if !dp_prev.is_finite() || !dp.is_finite() {
                return;
            }
            let crosses = if dp_prev >= 0.0 {
                output[count] = prev;
                count += 1;
                dp < 0.0
            } else {
                dp >= 0.0
            };
            if crosses {
                let denom = dp - dp_prev;
                // Interpolate from the vertex nearer to the plane, as draw does.
                let new = if dp < 0.0 {
                    if -dp < dp_prev {
                        lerp(dp / denom, &vert.clip, &prev.clip)
                    } else {
                        lerp(-dp_prev / denom, &prev.clip, &vert.clip)
                    }
                } else if -dp_prev < dp {
                    lerp(-dp_prev / denom, &prev.clip, &vert.clip)
                } else {
                    lerp(dp / denom, &vert.clip, &prev.clip)
                };
                output[count] = PolyVertex {
                    clip: new,
                    made_by_clipping: true,
                };
                count += 1;
            }
            prev = vert;
            dp_prev = dp;
        }
        std::mem::swap(&mut input, &mut output);
        n = count;
    }
    if n < 3 {
        return;
    }

    let window = |v: &PolyVertex<N>| {
        if v.made_by_clipping {
            viewport.window_unfused(&v.clip)
        } else {
            viewport.window(&v.clip)
        }
    };
    let first = window(&input[0]);
    let mut prev = window(&input[1]);
    for v in &input[2..n] {
        let next = window(v);
        emit([first, prev, next]);
        prev = next;
    }
}

/// `from + t * (to - from)` for the position and every varying (draw's `LINTERP`).
#[inline]
fn lerp<const N: usize>(t: f32, from: &ClipVertex<N>, to: &ClipVertex<N>) -> ClipVertex<N> {
    let l = |a: f32, b: f32| a + t * (b - a);
    let (p, q) = (from.position, to.position);
    ClipVertex {
        position: Vec4::new(l(p.x, q.x), l(p.y, q.y), l(p.z, q.z), l(p.w, q.w)),
        varyings: std::array::from_fn(|i| l(from.varyings[i], to.varyings[i])),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f32, y: f32, z: f32, w: f32, a: f32) -> ClipVertex<1> {
        ClipVertex {
            position: Vec4::new(x, y, z, w),
            varyings: [a],
        }
    }

    fn clip_all(tri: [ClipVertex<1>; 3]) -> Vec<[WindowVertex<1>; 3]> {
        let mut out = Vec::new();
        clip_triangle([&tri[0], &tri[1], &tri[2]], &Viewport::new(100, 100), |t| {
            out.push(t)
        });
        out
    }

    #[test]
    fn masks_name_the_planes_a_vertex_is_outside_of() {
        assert_eq!(clip_mask(Vec4::new(0.0, 0.0, 0.5, 1.0)), 0);
        assert_eq!(clip_mask(Vec4::new(2.0, 0.0, 0.5, 1.0)), 1);
        assert_eq!(clip_mask(Vec4::new(-2.0, -2.0, 0.5, 1.0)), 0b1010);
        assert_eq!(clip_mask(Vec4::new(0.0, 2.0, -0.1, 1.0)), 0b10100);
        assert_eq!(clip_mask(Vec4::new(0.0, 0.0, 1.5, 1.0)), 0b100000);
        // On a plane is inside.
        assert_eq!(clip_mask(Vec4::new(1.0, -1.0, 0.0, 1.0)), 0);
        assert_eq!(clip_mask(Vec4::new(0.0, 0.0, 1.0, 1.0)), 0);
    }

    #[test]
    fn inside_triangles_pass_through_the_viewport_transform() {
        let out = clip_all([
            v(-1.0, 1.0, 0.0, 1.0, 0.0),
            v(1.0, -1.0, 0.5, 2.0, 1.0),
            v(0.0, 0.0, 1.0, 1.0, 2.0),
        ]);
        assert_eq!(out.len(), 1);
        let [a, b, c] = out[0];
        assert_eq!((a.x, a.y, a.z, a.oow), (0.0, 0.0, 0.0, 1.0));
        assert_eq!((b.x, b.y, b.z, b.oow), (75.0, 75.0, 0.25, 0.5));
        assert_eq!((c.x, c.y, c.z), (50.0, 50.0, 1.0));
        assert_eq!(c.varyings, [2.0]);
    }

    #[test]
    fn near_plane_cuts_a_triangle_into_a_fan_with_interpolated_attributes() {
        // One vertex behind the near plane (z < 0): a quadrilateral, two triangles.
        let out = clip_all([
            v(0.0, 0.0, -1.0, 1.0, 0.0),
            v(0.5, 0.0, 1.0, 1.0, 4.0),
            v(0.0, 0.5, 1.0, 1.0, 8.0),
        ]);
        assert_eq!(out.len(), 2);
        for tri in &out {
            for p in tri {
                assert!(p.z >= 0.0 && p.z <= 1.0, "{p:?}");
            }
        }
        // The cut points are halfway along the edges from the clipped vertex.
        let cut: Vec<_> = out
            .iter()
            .flatten()
            .filter(|p| p.z == 0.0)
            .map(|p| (p.x, p.y, p.varyings[0]))
            .collect();
        assert!(cut.contains(&(62.5, 50.0, 2.0)), "{cut:?}");
        assert!(cut.contains(&(50.0, 37.5, 4.0)), "{cut:?}");
    }

    #[test]
    fn triangles_outside_one_plane_are_dropped_and_nan_never_panics() {
        assert!(clip_all([
            v(2.0, 0.0, 0.5, 1.0, 0.0),
            v(3.0, 0.0, 0.5, 1.0, 0.0),
            v(2.0, 0.5, 0.5, 1.0, 0.0),
        ])
        .is_empty());
        assert!(clip_all([
            v(f32::NAN, 0.0, 0.5, 1.0, 0.0),
            v(0.5, 0.0, 0.5, 1.0, 0.0),
            v(0.0, 0.5, 0.5, 1.0, 0.0),
        ])
        .is_empty());
        assert!(clip_all([
            v(0.0, 0.0, 0.5, 0.0, 0.0),
            v(f32::INFINITY, 0.0, 0.5, 1.0, 0.0),
            v(0.0, 0.5, -0.5, 1.0, 0.0),
        ])
        .is_empty());
    }

    #[test]
    fn a_triangle_larger_than_the_view_volume_is_cut_to_it() {
        let out = clip_all([
            v(-10.0, -10.0, 0.5, 1.0, 0.0),
            v(10.0, -10.0, 0.5, 1.0, 0.0),
            v(0.0, 10.0, 0.5, 1.0, 0.0),
        ]);
        assert!(!out.is_empty());
        for p in out.iter().flatten() {
            assert!((0.0..=100.0).contains(&p.x) && (0.0..=100.0).contains(&p.y));
        }
    }
}
