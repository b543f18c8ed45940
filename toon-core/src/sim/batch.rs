//! The quads of one draw that passed the depth test, waiting to be shaded together.
//!
//! A fragment stage called once per quad redoes, per quad, the work that is the same for
//! every quad of a draw: loading its bindings, the parts of the shading that depend on
//! uniforms only (a normalized light direction, a pattern angle), the call itself. Given
//! a batch, the stage runs them once and then loops over the quads
//! ([`super::FragmentStage::shade_batch`]); the toon pass's stage does, two quads at a
//! time. Stages that gain nothing from it (`FragmentStage::BATCHED` false: a closure)
//! have each quad shaded and written as soon as it passes the depth test, since holding
//! quads back costs more than a loop of calls saves.
//!
//! A batch holds quads of as many triangles as come before it is full: most triangles
//! of a frame give a quad or two, too few to fill one. Holding them back does not change
//! the picture:
//! - a quad's depth is known when it passes the test (no stage writes depth), so it is
//!   written then, and the next triangles are tested against it as if it had been shaded;
//! - colours are written in the order the quads passed, so where quads of two triangles
//!   cover one pixel, the later one's colour stays, as it does quad by quad.
//!
//! The last quads of a draw are shaded at the end of its pass over a band.

#[cfg(test)]
use std::cell::Cell;

use super::raster::QuadInput;
use crate::dsl::lanes::{Boolx4, F32x4, Vec4x4};

#[cfg(test)]
thread_local! {
    /// Set by [`one_quad_batches`]: batches on this thread hold one quad.
    static ONE_QUAD: Cell<bool> = const { Cell::new(false) };
}

/// Runs `f` with batches of one quad on this thread (each quad shaded and written as
/// soon as it passes the depth test), so that tests can compare with batching.
#[cfg(test)]
pub(super) fn one_quad_batches<R>(f: impl FnOnce() -> R) -> R {
    super::with_thread_flag(&ONE_QUAD, f)
}

/// How many quads a batch holds: enough to spread the per-call work thin, few enough
/// that a batch of the toon pass (about 6 KB with its results) stays in the first-level
/// cache.
pub(super) const BATCH: usize = 16;

/// Where a quad that passed the depth test is written once it is shaded.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct QuadWrite {
    /// The index of its upper-left pixel in the band.
    pub(super) base: usize,
    /// The lanes written (lane `l` in bit `l`).
    pub(super) covered: u32,
    /// Its depth per lane.
    pub(super) z: [f32; 4],
}

/// Up to [`BATCH`] quads of one draw, with where each is written.
pub(super) struct QuadBatch<const N: usize> {
    quads: [QuadInput<N>; BATCH],
    writes: [QuadWrite; BATCH],
    len: usize,
    /// When the batch counts as full: [`BATCH`], or 1 under [`one_quad_batches`].
    capacity: usize,
}

impl<const N: usize> QuadBatch<N> {
    /// An empty batch (made once per band and draw, then reused).
    pub(super) fn new() -> Self {
        let quad = QuadInput {
            x: 0,
            y: 0,
            covered: Boolx4::default(),
            position: Vec4x4::default(),
            varyings: [F32x4::default(); N],
        };
        #[cfg(test)]
        let capacity = if ONE_QUAD.with(Cell::get) { 1 } else { BATCH };
        #[cfg(not(test))]
        let capacity = BATCH;
        Self {
            quads: [quad; BATCH],
            writes: [QuadWrite::default(); BATCH],
            len: 0,
            capacity,
        }
    }

    /// Adds a quad; returns whether the batch is now full.
    #[inline(always)]
    pub(super) fn push(&mut self, quad: QuadInput<N>, write: QuadWrite) -> bool {
        self.quads[self.len] = quad;
        self.writes[self.len] = write;
        self.len += 1;
        self.len == self.capacity
    }

    /// The quads held, in the order they were added, with their writes.
    #[inline(always)]
    pub(super) fn quads(&self) -> (&[QuadInput<N>], &[QuadWrite]) {
        (&self.quads[..self.len], &self.writes[..self.len])
    }

    /// Empties the batch.
    #[inline(always)]
    pub(super) fn clear(&mut self) {
        self.len = 0;
    }
}
