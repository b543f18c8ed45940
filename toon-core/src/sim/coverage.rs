//! The edge and depth tests of a run of quads along one quad row, pixel by pixel.
//!
//! Tested one quad at a time, a quad's four lanes are twelve `i64` edge values and four
//! depths: too many values for the registers, so the compiler keeps them on the stack
//! and compares depths one lane at a time. Over a run of quads the same tests are two
//! loops along each pixel row, a pixel per iteration, and those are vector code: four
//! pixels' edge values per `i64` register, eight depths per `f32` one. The rasterizer
//! then visits only the quads that have a lane left.
//!
//! The values are the ones the tests per quad compute, bit for bit: the edge functions
//! are exact integers, and a pixel's depth is the same fused plane evaluation and clamp.

use super::interpolate::Plane;
use super::raster::DepthTest;
use super::target::Band;

/// Quads in a run: 64 pixels a row, eight vectors of eight depths, and a run's values
/// (under 1 KB) stay in the first-level cache. Other lengths were not measured.
const RUN: usize = 32;

/// Pixels in a row of a run.
const RUN_PIXELS: usize = 2 * RUN;

/// Three edge functions in fixed point, `E(X, Y) = c - dcdx X + dcdy Y` over integer
/// pixel coordinates (`dcdx`, `dcdy` already scaled by 256), top-left bias included. A
/// pixel is inside where all three are positive.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Edges {
    pub(super) c: [i64; 3],
    pub(super) dcdx: [i64; 3],
    pub(super) dcdy: [i64; 3],
}

/// Where a run lies: `quads` quads from the even column `x0` along the quad row at the
/// even row `y0`, and which of its pixels exist.
#[derive(Clone, Copy, Debug)]
pub(super) struct Run {
    pub(super) x0: i32,
    pub(super) y0: i32,
    /// At most [`RUN`].
    pub(super) quads: usize,
    /// Pixels of each row inside the target (an odd width cuts the last quad's right
    /// column).
    pub(super) columns: usize,
    /// Whether the lower pixel row is inside the band (bands have an even number of
    /// rows, so only the last band of a target of odd height cuts it).
    pub(super) lower_row: bool,
}

impl Run {
    /// The runs that cover the quads from the even column `lo` to `hi` of the quad row
    /// at `y0`, in a target `width` pixels wide, in order; `lower_row` as in [`Run`].
    pub(super) fn along(
        lo: i32,
        hi: i32,
        y0: i32,
        width: i32,
        lower_row: bool,
    ) -> impl Iterator<Item = Run> {
        let mut x0 = lo;
        std::iter::from_fn(move || {
            if x0 > hi {
                return None;
            }
            let quads = (((hi - x0) / 2 + 1) as usize).min(RUN);
            let run = Run {
                x0,
                y0,
                quads,
                columns: (2 * quads).min((width - x0) as usize),
                lower_row,
            };
            x0 += 2 * quads as i32;
            Some(run)
        })
    }
}

/// What the tests leave of a run.
pub(super) struct RunLanes {
    /// Per pixel, 1 where it is inside the triangle, the target and the band and passes
    /// the depth test, else 0: upper row, then lower row.
    pub(super) pass: [[u8; RUN_PIXELS]; 2],
    /// Each pixel's depth clamped to [0, 1], for every pixel of the run (helper lanes
    /// outside the target or band included): upper row, then lower row.
    pub(super) depth: [[f32; RUN_PIXELS]; 2],
}

impl RunLanes {
    /// A run with no lanes.
    pub(super) fn new() -> Self {
        Self {
            pass: [[0; RUN_PIXELS]; 2],
            depth: [[0.0; RUN_PIXELS]; 2],
        }
    }

    /// The lanes of the run's quad `q` that pass, lane `l` in bit `l` (0 upper-left,
    /// 1 upper-right, 2 lower-left, 3 lower-right).
    #[inline(always)]
    pub(super) fn quad_mask(&self, q: usize) -> u32 {
        let [upper, lower] = &self.pass;
        let x = 2 * q;
        u32::from(upper[x] | upper[x + 1] << 1 | lower[x] << 2 | lower[x + 1] << 3)
    }

    /// The clamped depths of the run's quad `q`, in lane order.
    #[inline(always)]
    pub(super) fn quad_depth(&self, q: usize) -> [f32; 4] {
        let [upper, lower] = &self.depth;
        let x = 2 * q;
        [upper[x], upper[x + 1], lower[x], lower[x + 1]]
    }

    /// Tests `run` against the triangle's `edges` and depth `plane` and the depths
    /// stored in `band` by `compare`, into `self`.
    #[inline(always)]
    pub(super) fn test(
        &mut self,
        run: &Run,
        edges: &Edges,
        plane: &Plane,
        band: &Band<'_>,
        compare: DepthTest,
    ) {
        let pixels = 2 * run.quads;
        self.pass = [[0; RUN_PIXELS]; 2];
        for (row, (pass, depth)) in self.pass.iter_mut().zip(&mut self.depth).enumerate() {
            let y = run.y0 + row as i32;
            // Each edge along the row, at X = 0, less one: inside is `>= 0` for all
            // three, that is where their bitwise or is not negative.
            let at_row = |i: usize| edges.c[i] + edges.dcdy[i] * i64::from(y) - 1;
            let at_row = [at_row(0), at_row(1), at_row(2)];
            let yf = y as f32;
            let mut inside = [0u8; RUN_PIXELS];
            for (k, (inside, depth)) in inside[..pixels]
                .iter_mut()
                .zip(&mut depth[..pixels])
                .enumerate()
            {
                let x = run.x0 + k as i32;
                let xi = i64::from(x);
                let e = (at_row[0] - edges.dcdx[0] * xi)
                    | (at_row[1] - edges.dcdx[1] * xi)
                    | (at_row[2] - edges.dcdx[2] * xi);
                *inside = u8::from(e >= 0);
                *depth = plane.at_pixel(x as f32, yf).clamp(0.0, 1.0);
            }
            if row == 1 && !run.lower_row {
                break;
            }
            let stored = band.depth_row(run.x0 as u32, y as u32, run.columns);
            let tested = pass.iter_mut().zip(&inside).zip(&*depth).zip(stored);
            // One loop per comparison, so that each stays a vector compare.
            match compare {
                DepthTest::Less => {
                    for (((pass, &inside), &z), &stored) in tested {
                        *pass = inside & u8::from(z < stored);
                    }
                }
                DepthTest::LessEqual => {
                    for (((pass, &inside), &z), &stored) in tested {
                        *pass = inside & u8::from(z <= stored);
                    }
                }
                DepthTest::Always => {
                    for (((pass, &inside), _), _) in tested {
                        *pass = inside;
                    }
                }
            }
        }
    }

    /// Writes the encoded colour `rgba` into every pixel of `run` that passes, and its
    /// depth too if `depth_write`: what shading and writing each quad does for a stage
    /// whose colour is the same everywhere, without building the quads.
    #[inline(always)]
    pub(super) fn write_uniform(
        &self,
        run: &Run,
        band: &mut Band<'_>,
        rgba: [u8; 4],
        depth_write: bool,
    ) {
        let rows = if run.lower_row { 2 } else { 1 };
        let word = u32::from_le_bytes(rgba);
        for row in 0..rows {
            let y = (run.y0 + row as i32) as u32;
            let (color, depth) = band.row_mut(run.x0 as u32, y, run.columns);
            let pass = &self.pass[row][..run.columns];
            // Every pixel is stored, the ones that do not pass with what they held, so
            // that the loop is vector blends.
            for (pixel, &pass) in color.chunks_exact_mut(4).zip(pass) {
                let old = u32::from_le_bytes([pixel[0], pixel[1], pixel[2], pixel[3]]);
                let new = if pass != 0 { word } else { old };
                pixel.copy_from_slice(&new.to_le_bytes());
            }
            if depth_write {
                for ((stored, &z), &pass) in depth.iter_mut().zip(&self.depth[row]).zip(pass) {
                    *stored = if pass != 0 { z } else { *stored };
                }
            }
        }
    }
}
