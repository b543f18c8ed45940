//! Triangle setup and rasterization in 2x2 quads, following llvmpipe's fixed-point
//! rasterizer (`lp_setup_tri.c`, `lp_rast_tri.c`, Mesa 22.3).
//!
//! - **Snapping.** Window positions are moved so that pixel centres fall on integers
//!   (`x - 0.5`) and converted to fixed point with 8 fractional bits (llvmpipe's
//!   `FIXED_ORDER` 8), rounding to nearest with ties to even (`cvtps2dq`).
//! - **Facing.** The signed area `dx01 * dy20 - dx20 * dy01` of the snapped positions
//!   (y down) is positive for a triangle that is counter-clockwise in normalized device
//!   coordinates (y up): wgpu's `FrontFace::Ccw` front face. Zero-area triangles are
//!   dropped; culled ones too. A clockwise triangle that is drawn is reordered
//!   `(v0, v2, v1)`, as llvmpipe does when the provoking vertex is the first.
//! - **Edges.** For each edge `i -> i+1`, `dcdx = y_i - y_{i+1}`, `dcdy = x_i - x_{i+1}`,
//!   `c = dcdx * x_i - dcdy * y_i`, exact in `i64`. A pixel `(X, Y)` is inside when
//!   `c - dcdx * 256 X + dcdy * 256 Y > 0` for all three edges. The top-left rule is a
//!   `+1` on `c` for left edges (`dcdx < 0`) and top edges (`dcdx == 0`, `dcdy > 0`):
//!   a pixel centre exactly on an edge is covered only if the edge is a top or left one.
//! - **Bounds.** The pixel box `[min >> 8, (max - 1) >> 8]` of the snapped positions,
//!   cut to the target (the scissor).
//! - **Quads.** Pixels are visited in 2x2 quads aligned to even coordinates. A quad with
//!   at least one covered pixel that passes the depth test runs the fragment stage on
//!   all four lanes; the others are helper lanes, shaded with extrapolated attributes
//!   (so derivatives work) and never written.
//! - **Depth.** `Less` against the stored `f32`, with the fragment's depth clamped to the
//!   viewport's [0, 1]; written only if the pass writes depth, and only where colour is.
//!
//! Rasterization runs per band of rows of the target ([`execute`]): each band replays
//! every draw's triangles in order over its own rows, so the result does not depend on
//! how many threads there are.

use std::sync::{Mutex, PoisonError};

use glam::Vec4;

use super::batch::{QuadBatch, QuadWrite, BATCH};
use super::clip::{clip_triangle, ClipVertex, Viewport, WindowVertex};
use super::coverage::{Edges, Run, RunLanes};
use super::cpu_features;
use super::interpolate::Interpolants;
use super::target::{encode_unorm8, encode_unorm8_quad, Band, Target};
use crate::dsl::lanes::{Boolx4, BoolxN, F32x4, F32xN, Vec4x4};

/// Fractional bits of snapped window coordinates.
pub const FIXED_ORDER: u32 = 8;
const FIXED_ONE: f32 = (1 << FIXED_ORDER) as f32;

/// Which faces a pass discards.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum Cull {
    /// Draw both.
    #[default]
    None,
    /// Discard front faces (counter-clockwise in normalized device coordinates).
    Front,
    /// Discard back faces.
    Back,
}

/// The depth comparison of a draw: a fragment passes where its depth compares so with
/// the stored one (WebGPU's `CompareFunction`s that programs use).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum DepthTest {
    /// Nearer than what is stored (every pass of toon's program).
    #[default]
    Less,
    /// Nearer or at the same depth: a pass drawn over another at its depth.
    LessEqual,
    /// Every fragment passes.
    Always,
}

/// The fixed-function state of a draw. The depth test is always on; `Always` passes
/// everything.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct RasterState {
    /// Face culling.
    pub cull: Cull,
    /// The depth comparison.
    pub depth_test: DepthTest,
    /// Whether passing fragments write their depth.
    pub depth_write: bool,
    /// Whether the colour is blended by its alpha over what the target holds
    /// (`export::Blend::Alpha`) rather than written as it is.
    pub blend: bool,
}

/// What a fragment stage sees of one 2x2 quad (lane 0 upper-left, 1 upper-right,
/// 2 lower-left, 3 lower-right).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadInput<const N: usize> {
    /// Pixel column of lane 0 (even).
    pub x: u32,
    /// Pixel row of lane 0 (even).
    pub y: u32,
    /// The lanes that will be written: inside the triangle, inside the target and past
    /// the depth test. The others are helper lanes.
    pub covered: Boolx4,
    /// Each lane's `@builtin(position)`: pixel centre `(X + 0.5, Y + 0.5)`, depth, `1/w`.
    pub position: Vec4x4,
    /// The varyings, interpolated perspective-correctly at each lane's pixel centre.
    pub varyings: [F32x4; N],
}

/// A fragment stage: colours one quad. Any `Fn(&QuadInput<N>) -> Vec4x4 + Sync` is one.
pub trait FragmentStage<const N: usize>: Sync {
    /// The colour of each lane, as the shader writes it (display-encoded).
    fn shade(&self, quad: &QuadInput<N>) -> Vec4x4;

    /// Whether the stage shades batches better than quad by quad ([`Self::shade_batch`]
    /// does more than loop). The quads of other stages are shaded and written one at a
    /// time, as soon as they pass the depth test: holding them back costs more than the
    /// loop saves.
    const BATCHED: bool = false;

    /// The colour of every lane of every quad, for a stage whose colour depends on no
    /// fragment input (the outline pass's one colour), else `None`. The rasterizer then
    /// writes it into the pixels that pass the tests, without building quads to shade.
    fn uniform_color(&self) -> Option<Vec4> {
        None
    }

    /// [`Self::shade`] of each of `quads` into the same place of `out` (as long as
    /// `quads`). The rasterizer hands over quads of one draw that passed the depth
    /// test together (of one triangle or several, in the order they passed), so that a
    /// stage can do what is the same for all of them once (see `sim::batch`); this
    /// default shades them one by one.
    #[inline(always)]
    fn shade_batch(&self, quads: &[QuadInput<N>], out: &mut [Vec4x4]) {
        for (quad, color) in quads.iter().zip(out) {
            *color = self.shade(quad);
        }
    }
}

impl<const N: usize, F> FragmentStage<N> for F
where
    F: Fn(&QuadInput<N>) -> Vec4x4 + Sync,
{
    #[inline]
    fn shade(&self, quad: &QuadInput<N>) -> Vec4x4 {
        self(quad)
    }
}

/// A fragment stage whose colour depends on no fragment input (the outline pass's: its
/// shader reads the material block only), given as that colour: every lane's, written
/// by the rasterizer without shading quads ([`FragmentStage::uniform_color`]).
pub struct UniformStage(pub Vec4);

impl FragmentStage<0> for UniformStage {
    fn shade(&self, _: &QuadInput<0>) -> Vec4x4 {
        Vec4x4::splat(self.0)
    }

    fn uniform_color(&self) -> Option<Vec4> {
        Some(self.0)
    }
}

/// A draw that can rasterize itself into one band of the target; [`execute`] runs a list
/// of them over all bands.
pub trait BandRaster: Sync {
    /// Rasterizes every triangle of the draw that touches `band`, in order.
    fn raster_band(&self, band: &mut Band<'_>);
}

/// A triangle after setup.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Triangle<const N: usize> {
    /// Inclusive pixel box `[x0, y0, x1, y1]`, inside the target.
    bbox: [i32; 4],
    edges: Edges,
    interp: Interpolants<N>,
}

/// One draw: a triangle list after vertex processing, clipping and setup, its state and
/// its fragment stage.
pub struct Draw<const N: usize, F> {
    triangles: Vec<Triangle<N>>,
    /// Each triangle's first and last row, apart from the rest: every band scans them
    /// all, and 8 bytes a triangle stay in cache where the whole triangle does not.
    rows: Vec<[i32; 2]>,
    width: u32,
    depth_test: DepthTest,
    depth_write: bool,
    blend: bool,
    fragment: F,
}

impl<const N: usize, F: FragmentStage<N>> Draw<N, F> {
    /// Clips and sets up the triangles `indices` (a triangle list; a trailing partial
    /// triangle is ignored, as GPUs do, and so is a triangle naming a vertex that does
    /// not exist) of `vertices` for a `width` x `height` target.
    pub fn new(
        width: u32,
        height: u32,
        vertices: &[ClipVertex<N>],
        indices: &[u32],
        state: RasterState,
        fragment: F,
    ) -> Self {
        let triangles = set_up_triangles(width, height, vertices, indices, state.cull);
        Self {
            rows: triangles.iter().map(|t| [t.bbox[1], t.bbox[3]]).collect(),
            triangles,
            width,
            depth_test: state.depth_test,
            depth_write: state.depth_write,
            blend: state.blend,
            fragment,
        }
    }

    /// How many triangles survived clipping, culling and the scissor.
    pub fn triangle_count(&self) -> usize {
        self.triangles.len()
    }

    /// Every triangle of the draw that touches `band`, in order. Inlined into both
    /// compilations of [`BandRaster::raster_band`] (see `cpu_features`).
    #[inline(always)]
    fn raster_band_body(&self, band: &mut Band<'_>) {
        let (y0, y1) = (band.y0() as i32, band.y1() as i32);
        let mut batch = QuadBatch::new();
        let mut lanes = RunLanes::new();
        // A band that keeps unencoded colours takes the way through quads, which stores
        // them.
        let uniform = match self.fragment.uniform_color() {
            Some(color) if !band.keeps_linear() && !self.blend => Some(encode_unorm8(color)),
            _ => None,
        };
        for (&[first, last], tri) in self.rows.iter().zip(&self.triangles) {
            if last >= y0 && first < y1 {
                self.raster_triangle(tri, band, &mut lanes, uniform, &mut batch);
            }
        }
        // A batch holds quads of several triangles; the last ones are shaded here.
        self.shade_and_write(band, &mut batch);
    }

    /// [`Self::raster_band_body`] compiled with AVX2 and FMA.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    fn raster_band_wide(&self, band: &mut Band<'_>) {
        self.raster_band_body(band);
    }

    /// Rasterizes `tri` over `band`, its runs tested in `lanes`; with `uniform` (the
    /// stage's encoded colour, see [`FragmentStage::uniform_color`]) written straight
    /// into the pixels that pass, otherwise shaded quad by quad or through `batch`.
    #[inline(always)]
    fn raster_triangle(
        &self,
        tri: &Triangle<N>,
        band: &mut Band<'_>,
        lanes: &mut RunLanes,
        uniform: Option<[u8; 4]>,
        batch: &mut QuadBatch<N>,
    ) {
        let [bx0, by0, bx1, by1] = tri.bbox;
        let y_start = by0.max(band.y0() as i32) & !1;
        let y_end = by1.min(band.y1() as i32 - 1);
        let x_start = bx0 & !1;
        // Only the right lanes of the last quad column and the lower lanes of the last
        // quad row can lie outside the target or band (odd sizes); the box is inside.
        let width = self.width as i32;

        for qy in (y_start..=y_end).step_by(2) {
            let Some((lo, hi)) = quad_span(&tri.edges, qy, x_start, bx1) else {
                continue;
            };
            let lower_row = qy + 1 < band.y1() as i32;
            for run in Run::along(lo, hi, qy, width, lower_row) {
                lanes.test(&run, &tri.edges, &tri.interp.z, band, self.depth_test);
                if let Some(rgba) = uniform {
                    lanes.write_uniform(&run, band, rgba, self.depth_write);
                    continue;
                }
                for q in 0..run.quads {
                    let mask = lanes.quad_mask(q);
                    if mask == 0 {
                        continue;
                    }
                    let qx = (run.x0 + 2 * q as i32) as u32;
                    let z = lanes.quad_depth(q);
                    let (quad, write) = self.quad_input(tri, band, qx, qy as u32, mask, z);
                    if !F::BATCHED {
                        let color = self.fragment.shade(&quad);
                        self.write_shaded(band, &write, &color, self.depth_write);
                        continue;
                    }
                    // The depth now, so that the next triangles are tested against
                    // it; the colour when the batch is shaded (see `sim::batch`).
                    if self.depth_write {
                        band.write_quad_depth(write.base, quad.covered.0, z);
                    }
                    if batch.push(quad, write) {
                        self.shade_and_write(band, batch);
                    }
                }
            }
        }
    }

    /// The fragment stage input of the quad at `(qx, qy)` whose lanes in the mask
    /// `covered` (lane `l` in bit `l`) passed the edge and depth tests at depths `z`, and
    /// where it is written.
    #[inline(always)]
    fn quad_input(
        &self,
        tri: &Triangle<N>,
        band: &Band<'_>,
        qx: u32,
        qy: u32,
        covered: u32,
        z: [f32; 4],
    ) -> (QuadInput<N>, QuadWrite) {
        let xf = qx as f32;
        let yf = qy as f32;
        let x = [xf, xf + 1.0, xf, xf + 1.0];
        let y = [yf, yf, yf + 1.0, yf + 1.0];
        let values = tri.interp.quad(&x, &y);
        let mut varyings = [F32x4::default(); N];
        for (v, a) in varyings.iter_mut().zip(values.varyings) {
            *v = F32xN(a);
        }
        let quad = QuadInput {
            x: qx,
            y: qy,
            covered: BoolxN(covered_lanes(covered)),
            position: Vec4x4 {
                x: F32xN([xf + 0.5, xf + 1.5, xf + 0.5, xf + 1.5]),
                y: F32xN([yf + 0.5, yf + 0.5, yf + 1.5, yf + 1.5]),
                z: F32xN(z),
                w: F32xN(values.oow),
            },
            varyings,
        };
        let base = band.index(qx, qy);
        (quad, QuadWrite { base, covered, z })
    }

    /// Shades the quads of `batch` and writes their covered lanes; empties it.
    #[inline(always)]
    fn shade_and_write(&self, band: &mut Band<'_>, batch: &mut QuadBatch<N>) {
        let (quads, writes) = batch.quads();
        if quads.is_empty() {
            return;
        }
        let mut shaded = [Vec4x4::default(); BATCH];
        let shaded = &mut shaded[..quads.len()];
        self.fragment.shade_batch(quads, shaded);
        // In the order the quads passed their tests, so that where two triangles'
        // quads cover a pixel, the later one's colour stays.
        for (write, color) in writes.iter().zip(shaded.iter()) {
            self.write_shaded(band, write, color, false);
        }
        batch.clear();
    }

    /// Writes the covered lanes of a shaded quad: its colour encoded, and its depth if
    /// `with_depth` (a batched quad's depth is written when it passes its test).
    #[inline(always)]
    fn write_shaded(
        &self,
        band: &mut Band<'_>,
        write: &QuadWrite,
        color: &Vec4x4,
        with_depth: bool,
    ) {
        let QuadWrite { base, covered, z } = *write;
        let lanes = covered_lanes(covered);
        if self.blend {
            band.blend_quad(base, lanes, color, with_depth.then_some(z));
            return;
        }
        if band.keeps_linear() {
            band.write_linear_quad(base, lanes, color);
        }
        let rgba = encode_unorm8_quad(color);
        let depth = with_depth.then_some(z);
        if covered == 0b1111 {
            band.write_whole_quad(base, rgba, depth);
        } else {
            band.write_quad(base, lanes, rgba, depth);
        }
    }
}

impl<const N: usize, F: FragmentStage<N>> BandRaster for Draw<N, F> {
    fn raster_band(&self, band: &mut Band<'_>) {
        #[cfg(target_arch = "x86_64")]
        if cpu_features::wide() {
            // SAFETY: the CPU has AVX2 and FMA, checked just above.
            return unsafe { self.raster_band_wide(band) };
        }
        self.raster_band_body(band);
    }
}

/// `[f(0), f(1), f(2), f(3)]`, written out: the band loop's per-lane steps must be
/// inlined into it, and `array::from_fn` or `array::map` are not always, which leaves
/// them compiled for the baseline target (where `mul_add` is a libm call).
#[inline(always)]
fn lanes4<T>(f: impl Fn(usize) -> T) -> [T; 4] {
    [f(0), f(1), f(2), f(3)]
}

/// A 4-bit lane mask (lane `l` in bit `l`) as four flags.
#[inline(always)]
fn covered_lanes(mask: u32) -> [bool; 4] {
    lanes4(|l| mask & 1 << l != 0)
}

/// The quads of the quad row at `qy` (pixel rows `qy`, `qy + 1`) that can have a pixel
/// inside the triangle: from the even column `lo` to `hi`, within `x_start ..= x_end`,
/// or `None` if none can. The quads outside are those where every lane fails one edge,
/// so skipping them leaves the same quads to the exact test (a superset of the quads
/// that draw): a quad row of a thin or slanted triangle's box is mostly empty.
///
/// Each edge `E = c + dcdy Y - dcdx X` bounds the columns on one side: its largest value
/// over the quad's lanes is at the lower or upper row (by the sign of `dcdy`) and at the
/// left or right column (by the sign of `dcdx`), and `E > 0` there is a bound on `qx`.
/// The bound is computed in `f64` (a division per edge instead of a walk over the
/// empty quads) and widened by a quad on each side, far more than its rounding error
/// within any box the target can have.
#[inline(always)]
fn quad_span(edges: &Edges, qy: i32, x_start: i32, x_end: i32) -> Option<(i32, i32)> {
    let (mut lo, mut hi) = (x_start, x_end);
    for i in 0..3 {
        let (dcdx, dcdy) = (edges.dcdx[i], edges.dcdy[i]);
        // The edge's largest value over the quad row's two pixel rows, at X = 0.
        let y = i64::from(qy) + i64::from(dcdy > 0);
        let b = edges.c[i] + dcdy * y;
        if dcdx == 0 {
            if b <= 0 {
                return None;
            }
            continue;
        }
        let q = b as f64 / dcdx as f64;
        if dcdx > 0 {
            // Inside needs qx < b / dcdx (the quad's left column is its best).
            hi = hi.min((q.floor() as i32).saturating_add(2));
        } else {
            // Inside needs qx + 1 > b / dcdx (the right column is its best).
            lo = lo.max((q.floor() as i32).saturating_sub(3) & !1);
        }
    }
    (lo <= hi).then_some((lo, hi))
}

/// Rows per band: small enough that two threads finish at nearly the same time, large
/// enough that the per-band pass over each draw's triangle list stays negligible.
const BAND_ROWS: u32 = 16;

/// Runs `draws` in order over `target` on `threads` threads (at least one). Each band
/// of rows replays all draws, so the output is identical for any number of threads.
pub fn execute(target: &mut Target, draws: &[&dyn BandRaster], threads: usize) {
    run_bands(target, None, draws, threads);
}

/// A `width` x `height` target cleared to `clear` (as [`Target::new`] clears) with
/// `draws` run over it as [`execute`] runs them. The same bytes as `Target::new` then
/// `execute`, but each band is cleared by the thread that draws it, just before, rather
/// than the whole target up front on one thread.
pub fn render_target(
    width: u32,
    height: u32,
    clear: Vec4,
    draws: &[&dyn BandRaster],
    threads: usize,
) -> Target {
    let mut target = Target::empty();
    render_into(&mut target, width, height, clear, draws, threads);
    target
}

/// [`render_target`] into `target`, whatever it held before: it becomes a `width` x
/// `height` target, its buffers reused where they are large enough (see
/// `Target::prepare_uncleared`), so that frame after frame costs no new memory.
pub fn render_into(
    target: &mut Target,
    width: u32,
    height: u32,
    clear: Vec4,
    draws: &[&dyn BandRaster],
    threads: usize,
) {
    target.prepare_uncleared(width, height);
    run_bands(target, Some(encode_unorm8(clear)), draws, threads);
}

/// [`execute`], clearing each band to `clear` first if it is given.
fn run_bands(
    target: &mut Target,
    clear: Option<[u8; 4]>,
    draws: &[&dyn BandRaster],
    threads: usize,
) {
    let bands = target.bands(BAND_ROWS);
    let threads = threads.clamp(1, bands.len().max(1));
    let run = |band: &mut Band<'_>| {
        if let Some(rgba) = clear {
            band.clear(rgba);
        }
        let _float_mode = GpuFloatMode::enter();
        for draw in draws {
            draw.raster_band(band);
        }
    };
    if threads == 1 {
        bands.into_iter().for_each(|mut band| run(&mut band));
        return;
    }
    let queue = Mutex::new(bands.into_iter());
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| loop {
                let next = queue.lock().unwrap_or_else(PoisonError::into_inner).next();
                let Some(mut band) = next else { break };
                run(&mut band);
            });
        }
    });
}

/// The GPU's float environment on this thread while it lives: subnormal inputs and
/// results flush to zero (x86 DAZ and FTZ), as llvmpipe's shaders run. Restores the
/// previous mode when dropped, so code outside the simulator keeps IEEE subnormals.
struct GpuFloatMode {
    #[cfg(target_arch = "x86_64")]
    previous: u32,
}

impl GpuFloatMode {
    #[allow(
        deprecated,
        reason = "the MXCSR intrinsics are the only way to set FTZ/DAZ"
    )]
    fn enter() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::{_mm_getcsr, _mm_setcsr};
            const FLUSH_TO_ZERO: u32 = 1 << 15;
            const DENORMALS_ARE_ZERO: u32 = 1 << 6;
            // SAFETY: changes only this thread's rounding/flush flags, restored on drop.
            let previous = unsafe { _mm_getcsr() };
            unsafe { _mm_setcsr(previous | FLUSH_TO_ZERO | DENORMALS_ARE_ZERO) };
            GpuFloatMode { previous }
        }
        #[cfg(not(target_arch = "x86_64"))]
        GpuFloatMode {}
    }
}

impl Drop for GpuFloatMode {
    #[allow(
        deprecated,
        reason = "the MXCSR intrinsics are the only way to set FTZ/DAZ"
    )]
    fn drop(&mut self) {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: restores the flags read in `enter` on the same thread.
        unsafe {
            std::arch::x86_64::_mm_setcsr(self.previous)
        };
    }
}

/// Clipping and triangle setup of every triangle of a draw, in order (see [`Draw::new`]),
/// compiled with AVX2 and FMA where the CPU has them: there the viewport transform's
/// and the planes' fused multiply-adds and the snapping's rounding are one instruction
/// each, where the baseline calls libm for them (same results, see `cpu_features`).
fn set_up_triangles<const N: usize>(
    width: u32,
    height: u32,
    vertices: &[ClipVertex<N>],
    indices: &[u32],
    cull: Cull,
) -> Vec<Triangle<N>> {
    #[cfg(target_arch = "x86_64")]
    if cpu_features::wide() {
        // SAFETY: the CPU has AVX2 and FMA, checked just above.
        return unsafe { set_up_triangles_wide(width, height, vertices, indices, cull) };
    }
    set_up_triangles_body(width, height, vertices, indices, cull)
}

/// [`set_up_triangles`] compiled with AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn set_up_triangles_wide<const N: usize>(
    width: u32,
    height: u32,
    vertices: &[ClipVertex<N>],
    indices: &[u32],
    cull: Cull,
) -> Vec<Triangle<N>> {
    set_up_triangles_body(width, height, vertices, indices, cull)
}

#[inline(always)]
fn set_up_triangles_body<const N: usize>(
    width: u32,
    height: u32,
    vertices: &[ClipVertex<N>],
    indices: &[u32],
    cull: Cull,
) -> Vec<Triangle<N>> {
    let viewport = Viewport::new(width, height);
    let mut triangles = Vec::with_capacity(indices.len() / 3);
    for t in indices.chunks_exact(3) {
        let vertex = |i: u32| vertices.get(i as usize);
        let (Some(a), Some(b), Some(c)) = (vertex(t[0]), vertex(t[1]), vertex(t[2])) else {
            continue;
        };
        clip_triangle([a, b, c], &viewport, |w| {
            if let Some(tri) = setup(&w, cull, width, height) {
                triangles.push(tri);
            }
        });
    }
    triangles
}

/// A window coordinate in fixed point, pixel centres on multiples of 256; `None` where
/// it is not finite or too large for exact edge arithmetic (clipping keeps real
/// coordinates within the viewport, so this only rejects garbage).
#[inline(always)]
fn snap(c: f32) -> Option<i64> {
    let s = ((c - 0.5) * FIXED_ONE).round_ties_even();
    (s.abs() < (1u32 << 30) as f32).then_some(s as i64)
}

/// Triangle setup: snapping, facing and culling, bounds, edge functions, interpolation
/// planes. `None` for triangles that draw nothing. Always inlined, so that it is
/// compiled for [`set_up_triangles`]'s instruction set.
#[inline(always)]
fn setup<const N: usize>(
    v: &[WindowVertex<N>; 3],
    cull: Cull,
    width: u32,
    height: u32,
) -> Option<Triangle<N>> {
    let mut x = [snap(v[0].x)?, snap(v[1].x)?, snap(v[2].x)?];
    let mut y = [snap(v[0].y)?, snap(v[1].y)?, snap(v[2].y)?];
    let area = (x[0] - x[1]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[0] - y[1]);
    let front = match area.signum() {
        0 => return None,
        s => s > 0,
    };
    match (cull, front) {
        (Cull::Front, true) | (Cull::Back, false) => return None,
        _ => {}
    }
    let mut order = [&v[0], &v[1], &v[2]];
    if !front {
        x.swap(1, 2);
        y.swap(1, 2);
        order.swap(1, 2);
    }

    let min = |a: [i64; 3]| a[0].min(a[1]).min(a[2]);
    let max = |a: [i64; 3]| a[0].max(a[1]).max(a[2]);
    let bbox = [
        min(x) >> FIXED_ORDER,
        min(y) >> FIXED_ORDER,
        (max(x) - 1) >> FIXED_ORDER,
        (max(y) - 1) >> FIXED_ORDER,
    ];
    let (w, h) = (i64::from(width), i64::from(height));
    if bbox[0] > w - 1 || bbox[2] < 0 || bbox[1] > h - 1 || bbox[3] < 0 {
        return None;
    }
    let bbox = [
        bbox[0].max(0) as i32,
        bbox[1].max(0) as i32,
        bbox[2].min(w - 1) as i32,
        bbox[3].min(h - 1) as i32,
    ];

    let mut edges = Edges {
        c: [0; 3],
        dcdx: [0; 3],
        dcdy: [0; 3],
    };
    for i in 0..3 {
        let j = (i + 1) % 3;
        let dcdx = y[i] - y[j];
        let dcdy = x[i] - x[j];
        let mut c = dcdx * x[i] - dcdy * y[i];
        if dcdx < 0 || (dcdx == 0 && dcdy > 0) {
            c += 1;
        }
        edges.c[i] = c;
        edges.dcdx[i] = dcdx << FIXED_ORDER;
        edges.dcdy[i] = dcdy << FIXED_ORDER;
    }

    Some(Triangle {
        bbox,
        edges,
        interp: Interpolants::new(order),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashMap;

    const SIZE: u32 = 16;

    /// A clip-space vertex at window position `(x, y)` of the 16x16 target, depth `z`,
    /// clip `w`, with varyings `a`.
    fn at<const N: usize>(x: f32, y: f32, z: f32, w: f32, a: [f32; N]) -> ClipVertex<N> {
        let half = SIZE as f32 / 2.0;
        let ndc_x = (x - half) / half;
        let ndc_y = (half - y) / half;
        ClipVertex {
            position: Vec4::new(ndc_x * w, ndc_y * w, z * w, w),
            varyings: a,
        }
    }

    fn flat(x: f32, y: f32) -> ClipVertex<0> {
        at(x, y, 0.5, 1.0, [])
    }

    /// Pixels written by `triangles` (each a list of vertices and indices) drawn in
    /// order without depth writes, with the number of times each was written.
    fn coverage(draws: &[(&[ClipVertex<0>], &[u32])], cull: Cull) -> HashMap<(u32, u32), u32> {
        let writes = Mutex::new(HashMap::new());
        let record = |q: &QuadInput<0>| {
            let mut w = writes.lock().unwrap();
            for l in 0..4 {
                if q.covered.0[l] {
                    *w.entry((q.x + l as u32 % 2, q.y + l as u32 / 2))
                        .or_insert(0) += 1;
                }
            }
            Vec4x4::splat(Vec4::ONE)
        };
        let state = RasterState {
            depth_test: DepthTest::Less,
            cull,
            depth_write: false,
            blend: false,
        };
        let draws: Vec<_> = draws
            .iter()
            .map(|(v, i)| Draw::new(SIZE, SIZE, v, i, state, &record))
            .collect();
        let refs: Vec<&dyn BandRaster> = draws.iter().map(|d| d as &dyn BandRaster).collect();
        let mut target = Target::new(SIZE, SIZE, Vec4::ZERO);
        execute(&mut target, &refs, 1);
        writes.into_inner().unwrap()
    }

    fn pixels(f: impl Fn(u32, u32) -> bool) -> Vec<(u32, u32)> {
        let mut v: Vec<_> = (0..SIZE)
            .flat_map(|y| (0..SIZE).map(move |x| (x, y)))
            .filter(|&(x, y)| f(x, y))
            .collect();
        v.sort();
        v
    }

    fn keys(m: &HashMap<(u32, u32), u32>) -> Vec<(u32, u32)> {
        let mut v: Vec<_> = m.keys().copied().collect();
        v.sort();
        v
    }

    #[test]
    fn two_triangles_sharing_an_edge_cover_a_square_exactly_once() {
        // Corners on pixel centres: every edge, the diagonal included, runs through
        // pixel centres, where only the fill rule decides.
        let v = [
            flat(2.5, 2.5),
            flat(2.5, 10.5),
            flat(10.5, 10.5),
            flat(10.5, 2.5),
        ];
        for diagonal in [[0, 1, 2, 0, 2, 3], [0, 1, 3, 1, 2, 3]] {
            let w = coverage(&[(&v, &diagonal)], Cull::None);
            assert!(w.values().all(|&n| n == 1), "double writes: {w:?}");
            let expected = pixels(|x, y| (2..10).contains(&x) && (2..10).contains(&y));
            assert_eq!(keys(&w), expected);
        }
        // Also when each half is its own draw, and at sub-pixel offsets.
        let o = 0.3;
        let v = [
            flat(2.5 + o, 2.2),
            flat(3.1, 12.7 - o),
            flat(11.9, 11.1),
            flat(13.4, 1.8 + o),
        ];
        let w = coverage(&[(&v, &[0, 1, 2]), (&v, &[0, 2, 3])], Cull::None);
        assert!(w.values().all(|&n| n == 1), "double writes: {w:?}");
        let inside = |x: u32, y: u32| w.contains_key(&(x, y));
        // No gaps: the union is convex, so each row's covered span is contiguous.
        for y in 0..SIZE {
            let row: Vec<_> = (0..SIZE).filter(|&x| inside(x, y)).collect();
            if let (Some(a), Some(b)) = (row.first(), row.last()) {
                assert_eq!(row.len() as u32, b - a + 1, "gap in row {y}: {row:?}");
            }
        }
    }

    #[test]
    fn pixel_centres_on_top_and_left_edges_are_in_on_bottom_and_right_out() {
        // Upper-left half of the square: top edge y = 2.5 and left edge x = 2.5 are
        // included, the diagonal (a bottom-right edge here) is not.
        let v = [flat(2.5, 2.5), flat(2.5, 10.5), flat(10.5, 2.5)];
        let w = coverage(&[(&v, &[0, 1, 2])], Cull::None);
        assert_eq!(
            keys(&w),
            pixels(|x, y| x >= 2 && y >= 2 && x + y < 12),
            "{w:?}"
        );
        // Lower-right half: right edge x = 10.5 and bottom edge y = 10.5 are excluded,
        // the diagonal (a top-left edge here) is included.
        let v = [flat(10.5, 10.5), flat(10.5, 2.5), flat(2.5, 10.5)];
        let w = coverage(&[(&v, &[0, 1, 2])], Cull::None);
        assert_eq!(keys(&w), pixels(|x, y| x < 10 && y < 10 && x + y >= 12));
        // A one-pixel-wide rectangle's pixel at its left/top corner only.
        let v = [
            flat(4.5, 4.5),
            flat(4.5, 5.5),
            flat(5.5, 5.5),
            flat(5.5, 4.5),
        ];
        let w = coverage(&[(&v, &[0, 1, 2, 0, 2, 3])], Cull::None);
        assert_eq!(keys(&w), vec![(4, 4)]);
    }

    #[test]
    fn winding_decides_which_faces_are_culled() {
        // Counter-clockwise in NDC (y up) is clockwise-looking in the y-down list below.
        let ccw = [flat(2.5, 10.5), flat(10.5, 10.5), flat(2.5, 2.5)];
        let cw = [flat(2.5, 10.5), flat(2.5, 2.5), flat(10.5, 10.5)];
        let i: &[u32] = &[0, 1, 2];
        assert!(!coverage(&[(&ccw, i)], Cull::Back).is_empty());
        assert!(coverage(&[(&ccw, i)], Cull::Front).is_empty());
        assert!(coverage(&[(&cw, i)], Cull::Back).is_empty());
        assert!(!coverage(&[(&cw, i)], Cull::Front).is_empty());
        // Both orders cover the same pixels when nothing is culled.
        assert_eq!(
            keys(&coverage(&[(&ccw, i)], Cull::None)),
            keys(&coverage(&[(&cw, i)], Cull::None))
        );
        // The NDC winding, spelled out: (-1,-1) -> (1,-1) -> (-1,1) is counter-clockwise.
        let ndc = |x: f32, y: f32| ClipVertex {
            position: Vec4::new(x, y, 0.5, 1.0),
            varyings: [],
        };
        let front = [ndc(-1.0, -1.0), ndc(1.0, -1.0), ndc(-1.0, 1.0)];
        assert!(coverage(&[(&front, i)], Cull::Front).is_empty());
        assert!(!coverage(&[(&front, i)], Cull::Back).is_empty());
    }

    #[test]
    fn helper_lanes_run_with_extrapolated_attributes() {
        // A tiny triangle around the centre of pixel (5, 5): one covered lane, three
        // helpers, all four shaded; the attribute is window x, so each lane sees its
        // own pixel centre's x, inside the triangle or not.
        let v = [
            at(5.2, 5.2, 0.5, 1.0, [5.2]),
            at(5.2, 5.9, 0.5, 1.0, [5.2]),
            at(5.9, 5.2, 0.5, 1.0, [5.9]),
        ];
        let calls = Mutex::new(Vec::new());
        let f = |q: &QuadInput<1>| {
            calls.lock().unwrap().push(*q);
            Vec4x4::splat(Vec4::ONE)
        };
        let state = RasterState::default();
        let draw = Draw::new(SIZE, SIZE, &v, &[0, 1, 2], state, &f);
        let mut target = Target::new(SIZE, SIZE, Vec4::ZERO);
        execute(&mut target, &[&draw], 1);
        let calls = calls.into_inner().unwrap();
        assert_eq!(calls.len(), 1);
        let q = calls[0];
        assert_eq!((q.x, q.y), (4, 4));
        assert_eq!(q.covered, BoolxN([false, false, false, true]));
        for (l, expected) in [4.5f32, 5.5, 4.5, 5.5].into_iter().enumerate() {
            assert!((q.varyings[0].0[l] - expected).abs() < 1e-4, "{q:?}");
            assert_eq!(q.position.x.0[l], expected);
        }
        assert_eq!(q.position.y.0, [4.5, 4.5, 5.5, 5.5]);
        // Fine derivatives of the attribute are one per pixel.
        let ddx = q.varyings[0].ddx_fine().0;
        assert!(ddx.iter().all(|d| (d - 1.0).abs() < 1e-4), "{ddx:?}");
        // Only the covered lane was written.
        assert_eq!(target.pixel(5, 5), Some([255; 4]));
        assert_eq!(target.pixel(4, 5), Some([0; 4]));
    }

    #[test]
    fn varyings_are_perspective_correct_at_pixel_centres() {
        // A triangle whose vertices lie at different depths (w = 1, 2, 4) carrying
        // attribute u = 0, 1, 2; compare each written pixel against the analytic
        // perspective-correct value from screen-space barycentrics.
        let p = [(1.0f32, 1.0f32, 1.0f32), (15.0, 3.0, 2.0), (4.0, 14.0, 4.0)];
        let u = [0.0f32, 1.0, 2.0];
        let v: Vec<_> = (0..3)
            .map(|i| at(p[i].0, p[i].1, 0.5, p[i].2, [u[i]]))
            .collect();
        let seen = Mutex::new(Vec::new());
        let f = |q: &QuadInput<1>| {
            seen.lock().unwrap().push(*q);
            Vec4x4::splat(Vec4::ONE)
        };
        let draw = Draw::new(SIZE, SIZE, &v, &[0, 1, 2], RasterState::default(), &f);
        let mut target = Target::new(SIZE, SIZE, Vec4::ZERO);
        execute(&mut target, &[&draw], 1);
        let seen = seen.into_inner().unwrap();
        assert!(seen.len() > 10);
        let area = |a: (f64, f64), b: (f64, f64), c: (f64, f64)| {
            (b.0 - a.0) * (c.1 - a.1) - (c.0 - a.0) * (b.1 - a.1)
        };
        let pv: Vec<(f64, f64)> = p.iter().map(|q| (q.0 as f64, q.1 as f64)).collect();
        let total = area(pv[0], pv[1], pv[2]);
        for q in &seen {
            for l in 0..4 {
                let s = (q.position.x.0[l] as f64, q.position.y.0[l] as f64);
                let b = [
                    area(s, pv[1], pv[2]) / total,
                    area(pv[0], s, pv[2]) / total,
                    area(pv[0], pv[1], s) / total,
                ];
                let oow: f64 = (0..3).map(|i| b[i] / p[i].2 as f64).sum();
                let uw: f64 = (0..3).map(|i| b[i] * u[i] as f64 / p[i].2 as f64).sum();
                let expected = uw / oow;
                let got = q.varyings[0].0[l] as f64;
                // f32 planes over a 16-pixel triangle: a few ULP of values up to ~4.
                assert!(
                    (got - expected).abs() < 2e-5,
                    "{got} vs {expected} at {s:?}"
                );
                assert!((q.position.w.0[l] as f64 - oow).abs() < 1e-6);
            }
        }
    }

    #[test]
    fn a_blended_draw_mixes_by_its_alpha_over_the_stored_colour_and_stays_opaque() {
        let tri = [
            at(1.0, 1.0, 0.5, 1.0, []),
            at(1.0, 15.0, 0.5, 1.0, []),
            at(15.0, 1.0, 0.5, 1.0, []),
        ];
        let state = RasterState {
            depth_test: DepthTest::Less,
            cull: Cull::None,
            depth_write: false,
            blend: true,
        };
        let quarter_red = UniformStage(Vec4::new(1.0, 0.0, 0.0, 0.25));
        let draw = Draw::new(SIZE, SIZE, &tri, &[0, 1, 2], state, quarter_red);
        let mut t = Target::new(SIZE, SIZE, Vec4::new(0.0, 0.0, 1.0, 1.0));
        execute(&mut t, &[&draw], 1);
        // 0.25 * 255 = 63.75 and 0.75 * 255 = 191.25, rounded to the nearest; alpha
        // 0.25 + 1 * 0.75.
        assert_eq!(t.pixel(3, 3), Some([64, 0, 191, 255]));
        // Outside the triangle the clear colour stays.
        assert_eq!(t.pixel(14, 14), Some([0, 0, 255, 255]));
    }

    #[test]
    fn depth_test_keeps_the_nearer_fragment_in_either_order_and_the_first_on_ties() {
        let tri = |z: f32| {
            [
                at(1.0, 1.0, z, 1.0, []),
                at(1.0, 15.0, z, 1.0, []),
                at(15.0, 1.0, z, 1.0, []),
            ]
        };
        let (near, far) = (tri(0.25), tri(0.75));
        let red = |_: &QuadInput<0>| Vec4x4::splat(Vec4::new(1.0, 0.0, 0.0, 1.0));
        let blue = |_: &QuadInput<0>| Vec4x4::splat(Vec4::new(0.0, 0.0, 1.0, 1.0));
        let state = RasterState {
            depth_test: DepthTest::Less,
            cull: Cull::None,
            depth_write: true,
            blend: false,
        };
        let i = [0, 1, 2];
        let run = |a: &[ClipVertex<0>], b: &[ClipVertex<0>]| {
            let first = Draw::new(SIZE, SIZE, a, &i, state, red);
            let second = Draw::new(SIZE, SIZE, b, &i, state, blue);
            let mut t = Target::new(SIZE, SIZE, Vec4::ZERO);
            execute(&mut t, &[&first, &second], 1);
            (t.pixel(3, 3).unwrap(), t.depth()[3 * SIZE as usize + 3])
        };
        assert_eq!(run(&near, &far), ([255, 0, 0, 255], 0.25));
        assert_eq!(run(&far, &near), ([0, 0, 255, 255], 0.25));
        // Less, not LessEqual: an equal depth does not overwrite.
        assert_eq!(run(&near, &near).0, [255, 0, 0, 255]);
        // Without depth writes the second draw still tests against the clear value.
        let no_write = RasterState {
            depth_test: DepthTest::Less,
            cull: Cull::None,
            depth_write: false,
            blend: false,
        };
        let first = Draw::new(SIZE, SIZE, &near, &i, no_write, red);
        let second = Draw::new(SIZE, SIZE, &far, &i, state, blue);
        let mut t = Target::new(SIZE, SIZE, Vec4::ZERO);
        execute(&mut t, &[&first, &second], 1);
        assert_eq!(t.pixel(3, 3), Some([0, 0, 255, 255]));
    }

    #[test]
    fn a_triangle_through_the_near_plane_is_drawn_only_in_front_of_it() {
        // The left vertex is behind the camera (z < 0): only the part with z >= 0 is
        // drawn, and its depth stays within [0, 1].
        let v = [
            at(2.0, 8.0, -1.0, 1.0, [0.0]),
            at(14.0, 2.0, 1.0, 1.0, [1.0]),
            at(14.0, 14.0, 1.0, 1.0, [1.0]),
        ];
        let f = |q: &QuadInput<1>| {
            let mut c = Vec4x4::splat(Vec4::ONE);
            c.x = q.varyings[0];
            c
        };
        let state = RasterState {
            depth_test: DepthTest::Less,
            cull: Cull::None,
            depth_write: true,
            blend: false,
        };
        let draw = Draw::new(SIZE, SIZE, &v, &[0, 1, 2], state, f);
        assert_eq!(draw.triangle_count(), 2, "cut into a quadrilateral");
        let mut t = Target::new(SIZE, SIZE, Vec4::ZERO);
        execute(&mut t, &[&draw], 1);
        // The near plane is at window x = 8 (halfway in z from -1 to 1).
        for y in 0..SIZE {
            for x in 0..SIZE {
                let written = t.pixel(x, y).unwrap()[3] == 255;
                if x < 8 {
                    assert!(!written, "({x}, {y}) is behind the near plane");
                }
            }
        }
        assert!(t.pixel(12, 8).unwrap()[3] == 255);
        assert!(t.depth().iter().all(|&d| (0.0..=1.0).contains(&d)));
        // u = (x - 2) / 12 along the triangle (w = 1): 0.625 at pixel 9's centre, so
        // the cut kept the attribute's values.
        let u_at_9 = t.pixel(9, 8).unwrap()[0];
        assert!((155..=164).contains(&u_at_9), "{u_at_9}");
    }

    #[test]
    fn each_quad_row_keeps_every_quad_with_a_pixel_inside_and_cuts_the_others() {
        // Thin, slanted and steep triangles of every orientation, large and small, in a
        // target of odd size: each quad row's span holds every quad with a lane inside
        // (the exact test, all three edges > 0), and the spans drop most of the boxes'
        // empty quads.
        let (width, height) = (301, 203);
        let v = random_triangles(width, height, 400, 0x9e37_79b9_7f4a_7c15);
        let indices: Vec<u32> = (0..v.len() as u32).collect();
        let triangles = set_up_triangles(width, height, &v, &indices, Cull::None);
        assert!(triangles.len() > 350, "{} triangles", triangles.len());
        let (mut in_boxes, mut in_spans) = (0u64, 0u64);
        for tri in &triangles {
            let [bx0, by0, bx1, by1] = tri.bbox;
            let Edges { c, dcdx, dcdy } = tri.edges;
            let inside = |x: i32, y: i32| {
                (0..3).all(|i| c[i] - dcdx[i] * i64::from(x) + dcdy[i] * i64::from(y) > 0)
            };
            for qy in (by0 & !1..=by1).step_by(2) {
                let span = quad_span(&tri.edges, qy, bx0 & !1, bx1);
                for qx in (bx0 & !1..=bx1).step_by(2) {
                    in_boxes += 1;
                    let lit = [(0, 0), (1, 0), (0, 1), (1, 1)]
                        .iter()
                        .any(|&(dx, dy)| inside(qx + dx, qy + dy));
                    let kept = span.is_some_and(|(lo, hi)| (lo..=hi).contains(&qx));
                    in_spans += u64::from(kept);
                    assert!(
                        kept || !lit,
                        "quad ({qx}, {qy}) has a pixel inside but the span is {span:?}"
                    );
                }
            }
        }
        println!("the spans kept {in_spans} of the boxes' {in_boxes} quads");
        // Without the cut every quad of the boxes is kept; these triangles keep 26 %
        // with it, so 70 % fails only where the cut has stopped cutting.
        assert!(
            in_spans * 10 < in_boxes * 7,
            "the spans kept {in_spans} of {in_boxes} quads"
        );
    }

    /// `count` triangles with random positions and depths in a `width` x `height`
    /// target, each a third of the list: one in four spans the target and beyond.
    fn random_triangles(width: u32, height: u32, count: usize, seed: u64) -> Vec<ClipVertex<0>> {
        let mut rng = crate::test_rng::Xorshift64::new(seed);
        let mut next = move || rng.next_unit();
        let mut v = Vec::new();
        for t in 0..count {
            let (scale, ox, oy) = if t % 4 == 0 {
                (
                    1.2 * width as f32,
                    -0.1 * width as f32,
                    -0.1 * height as f32,
                )
            } else {
                (40.0, next() * width as f32, next() * height as f32)
            };
            for _ in 0..3 {
                let (x, y) = (ox + next() * scale, oy + next() * scale * 0.7);
                let (ndc_x, ndc_y) = (2.0 * x / width as f32 - 1.0, 1.0 - 2.0 * y / height as f32);
                v.push(ClipVertex::<0> {
                    position: Vec4::new(ndc_x, ndc_y, next(), 1.0),
                    varyings: [],
                });
            }
        }
        v
    }

    #[test]
    fn a_run_of_quads_passes_the_lanes_that_pass_the_exact_tests_one_by_one() {
        // Depths left by earlier triangles, then every quad of other triangles' boxes
        // tested in runs, against each lane's exact edge test (all three edges > 0),
        // the target's and band's bounds and the depth test on the plane's value.
        let (width, height) = (301, 203);
        let earlier = random_triangles(width, height, 60, 7);
        let indices: Vec<u32> = (0..earlier.len() as u32).collect();
        let state = RasterState {
            depth_test: DepthTest::Less,
            cull: Cull::None,
            depth_write: true,
            blend: false,
        };
        let draw = Draw::new(
            width,
            height,
            &earlier,
            &indices,
            state,
            |_: &QuadInput<0>| Vec4x4::splat(Vec4::ONE),
        );
        let mut target = Target::new(width, height, Vec4::ZERO);
        execute(&mut target, &[&draw], 1);
        let depth = target.depth().to_vec();
        assert!(depth.iter().filter(|&&d| d < 1.0).count() > 10_000);

        let later = random_triangles(width, height, 200, 11);
        let indices: Vec<u32> = (0..later.len() as u32).collect();
        let triangles = set_up_triangles(width, height, &later, &indices, Cull::None);
        let mut lanes = RunLanes::new();
        let (mut lanes_passed, mut lanes_failed) = (0u64, 0u64);
        for band in target.bands(BAND_ROWS) {
            for tri in &triangles {
                let [bx0, by0, bx1, by1] = tri.bbox;
                let Edges { c, dcdx, dcdy } = tri.edges;
                let (y0, y1) = (band.y0() as i32, band.y1() as i32);
                for qy in (by0.max(y0) & !1..=by1.min(y1 - 1)).step_by(2) {
                    for run in Run::along(bx0 & !1, bx1, qy, width as i32, qy + 1 < y1) {
                        let x0 = run.x0;
                        lanes.test(&run, &tri.edges, &tri.interp.z, &band, DepthTest::Less);
                        for q in 0..run.quads {
                            let mask = lanes.quad_mask(q);
                            let z = lanes.quad_depth(q);
                            for l in 0..4 {
                                let (x, y) = (x0 + 2 * q as i32 + l % 2, qy + l / 2);
                                let want_z =
                                    tri.interp.z.at_pixel(x as f32, y as f32).clamp(0.0, 1.0);
                                assert_eq!(
                                    z[l as usize].to_bits(),
                                    want_z.to_bits(),
                                    "depth at ({x}, {y})"
                                );
                                let exists = x < width as i32 && y < y1;
                                let inside = (0..3).all(|i| {
                                    c[i] - dcdx[i] * i64::from(x) + dcdy[i] * i64::from(y) > 0
                                });
                                let want = exists
                                    && inside
                                    && want_z < depth[(y as u32 * width + x as u32) as usize];
                                assert_eq!(mask & 1 << l != 0, want, "lane at ({x}, {y})");
                                if want {
                                    lanes_passed += 1;
                                } else if exists && inside {
                                    lanes_failed += 1;
                                }
                            }
                        }
                    }
                }
            }
        }
        // Both outcomes of the depth test occur often, so a mask that ignored it fails.
        println!("{lanes_passed} lanes inside passed the depth test, {lanes_failed} failed it");
        assert!(lanes_passed > 10_000 && lanes_failed > 10_000);
    }

    #[test]
    fn a_uniform_stage_writes_what_shading_each_quad_writes() {
        // The same draws with a stage that says its colour is uniform (written straight
        // into the pixels) and with one that shades every quad to that colour.
        let (width, height) = (301, 203);
        let v = random_triangles(width, height, 120, 5);
        let indices: Vec<u32> = (0..v.len() as u32).collect();
        let colors = [Vec4::new(0.9, 0.2, 0.1, 1.0), Vec4::new(0.1, 0.5, 0.8, 0.5)];
        for depth_write in [false, true] {
            let state = RasterState {
                depth_test: DepthTest::Less,
                cull: Cull::None,
                depth_write,
                blend: false,
            };
            let render = |uniform: bool| {
                // Two draws, the second tested against what the first left.
                let (first, second) = indices.split_at(indices.len() / 2);
                let mut target = Target::new(width, height, Vec4::ZERO);
                if uniform {
                    let a = Draw::new(width, height, &v, first, state, UniformStage(colors[0]));
                    let b = Draw::new(width, height, &v, second, state, UniformStage(colors[1]));
                    execute(&mut target, &[&a, &b], 2);
                } else {
                    let shade = |c: Vec4| move |_: &QuadInput<0>| Vec4x4::splat(c);
                    let a = Draw::new(width, height, &v, first, state, shade(colors[0]));
                    let b = Draw::new(width, height, &v, second, state, shade(colors[1]));
                    execute(&mut target, &[&a, &b], 2);
                }
                target
            };
            let (uniform, shaded) = (render(true), render(false));
            let second = encode_unorm8(colors[1]);
            let drawn = shaded.color().chunks(4).filter(|&p| p == second).count();
            assert!(drawn > 5_000, "{drawn} pixels of the second colour");
            assert!(uniform == shaded, "depth writes {depth_write}");
        }
    }

    #[test]
    fn band_parallel_rasterization_equals_single_threaded() {
        let v: Vec<_> = (0..40)
            .map(|i| {
                let t = i as f32 * 0.7;
                at(
                    8.0 + 9.0 * t.cos(),
                    8.0 + 9.0 * (1.3 * t).sin(),
                    (i % 7) as f32 / 7.0,
                    1.0 + (i % 3) as f32,
                    [t.sin()],
                )
            })
            .collect();
        let indices: Vec<u32> = (0..38).flat_map(|i| [i, i + 1, i + 2]).collect();
        let f = |q: &QuadInput<1>| {
            let mut c = Vec4x4::splat(Vec4::ONE);
            c.x = q.varyings[0];
            c.y = q.varyings[0].ddx_fine();
            c
        };
        let state = RasterState {
            depth_test: DepthTest::Less,
            cull: Cull::None,
            depth_write: true,
            blend: false,
        };
        let render = |threads| {
            let draw = Draw::new(SIZE * 4, SIZE * 4 + 3, &v, &indices, state, f);
            let mut t = Target::new(SIZE * 4, SIZE * 4 + 3, Vec4::ZERO);
            execute(&mut t, &[&draw], threads);
            t
        };
        let one = render(1);
        assert_eq!(one, render(2));
        assert_eq!(one, render(5));
        // Clearing band by band gives the same target as clearing up front.
        let draw = Draw::new(SIZE * 4, SIZE * 4 + 3, &v, &indices, state, f);
        let clear = Vec4::new(0.2, 0.4, 0.6, 1.0);
        for threads in [1, 2] {
            let mut up_front = Target::new(SIZE * 4, SIZE * 4 + 3, clear);
            execute(&mut up_front, &[&draw], threads);
            let banded = render_target(SIZE * 4, SIZE * 4 + 3, clear, &[&draw], threads);
            assert_eq!(up_front, banded);
        }
    }

    #[test]
    #[cfg(target_arch = "x86_64")]
    fn the_simulator_flushes_subnormals_like_llvmpipe_and_restores_ieee_after() {
        let tiny = std::hint::black_box(1e-39_f32);
        assert!(
            tiny * std::hint::black_box(1.0) > 0.0,
            "IEEE subnormals outside"
        );
        {
            let _mode = GpuFloatMode::enter();
            assert_eq!(std::hint::black_box(tiny) * std::hint::black_box(1.0), 0.0);
        }
        assert!(std::hint::black_box(tiny) * std::hint::black_box(1.0) > 0.0);
    }
}
