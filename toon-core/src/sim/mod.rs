//! The CPU simulator: the toon program's two passes rasterized on the CPU the way the
//! GPU side renders them on Mesa's lavapipe (llvmpipe), so CPU and GPU images can be
//! compared pixel by pixel.
//!
//! The GPU pipeline being reproduced: an `Rgba8Unorm` target cleared to the scene's
//! background, a `Depth32Float` buffer cleared to 1.0 with the `Less` test, and per
//! object in order the outline pass (front faces culled, depth tested, not written),
//! then the toon pass (back faces culled, depth tested and written). Front faces are
//! counter-clockwise in normalized device coordinates.
//!
//! The stages, one module each, in data-flow order:
//! - vertex stage: the untouched scalar `#[shader]` functions, per vertex ([`toon`]);
//! - [`clip`]: clipping at the view volume and the viewport transform, as Mesa's
//!   draw module does it (llvmpipe uses no x/y guard band when a depth buffer is bound);
//! - [`raster`]: triangle setup in 8-bit sub-pixel fixed point, exact `i64` edge
//!   functions with the top-left rule, 2x2 quads with helper lanes, depth test;
//! - [`interpolate`]: llvmpipe's per-triangle plane equations, perspective-correct
//!   varyings, depth linear in screen space;
//! - fragment stage: the quad twins (`toon_fs::quad`, `outline_fs::quad`), the toon
//!   pass's replaceable ([`ToonFragment`]);
//! - [`target`]: the colour and depth buffers, and their bands of rows: each thread owns
//!   whole bands and replays every draw over them in order, so any thread count gives
//!   the same bytes.
//!
//! The band loop, the toon pass's fragment stage and triangle setup also exist compiled
//! for AVX2 and FMA, taken where the CPU has them, with the same results
//! (`cpu_features`). A [`Renderer`] draws frame after frame into the same buffers
//! ([`render`] and [`render_with`] are one frame of a new one).
//!
//! Each module's documentation names the Mesa code it follows. What remains different
//! from the GPU is arithmetic inside shaders (transcendentals, texture filtering
//! weights; see `dsl::texture`) and, at most, the last bit of interpolated values where
//! llvmpipe's compiled code orders operations differently.

use crate::program::numerics::Numerics;

/// Runs `f` with the thread-local test switch `flag` set on this thread, then clears it:
/// how the tests take the simulator's other paths (`cpu_features::baseline_only`,
/// `batch::one_quad_batches`) to compare them with the usual ones.
#[cfg(test)]
fn with_thread_flag<R>(
    flag: &'static std::thread::LocalKey<std::cell::Cell<bool>>,
    f: impl FnOnce() -> R,
) -> R {
    flag.set(true);
    let result = f();
    flag.set(false);
    result
}

mod batch;
pub mod clip;
mod coverage;
mod cpu_features;
pub mod emulated;
pub mod interpolate;
pub mod program;
pub mod raster;
pub mod target;
pub mod toon;

pub use clip::{ClipVertex, Viewport, WindowVertex};
pub use raster::{
    execute, render_into, render_target, BandRaster, Cull, DepthTest, Draw, FragmentStage,
    QuadInput, RasterState, UniformStage,
};
pub use target::{encode_unorm8, Band, Target};
pub use toon::{
    render, render_linear_with, render_with, toon_fragment, Renderer, ToonContext, ToonFragment,
};

/// The largest width or height a render may have: lavapipe's `maxImageDimension2D`,
/// so that every size the simulator accepts, the GPU side can render too.
pub const MAX_SIZE: u32 = 16384;

/// How to render.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct SimOptions {
    /// Whether to draw each object's outline pass before its toon pass.
    pub outline: bool,
    /// Threads to rasterize on; `None` uses every available core. At least one is used.
    pub threads: Option<usize>,
    /// The program's numeric choices (`program::numerics`); the default is the
    /// technique's.
    pub numerics: Numerics,
}

impl Default for SimOptions {
    /// The whole technique (outline on), on every core.
    fn default() -> Self {
        Self {
            outline: true,
            threads: None,
            numerics: Numerics::default(),
        }
    }
}

/// Why a scene could not be rendered.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SimError {
    /// A side of zero pixels.
    #[error("the scene is {width}x{height} pixels; give width and height at least 1")]
    EmptyTarget {
        /// The scene's width.
        width: u32,
        /// The scene's height.
        height: u32,
    },
    /// Larger than the GPU side can render.
    #[error(
        "the scene is {width}x{height} pixels, larger than {MAX_SIZE} on a side; render it smaller"
    )]
    TooLarge {
        /// The scene's width.
        width: u32,
        /// The scene's height.
        height: u32,
    },
    /// A scene object's program could not be drawn on the CPU (`sim::program`).
    #[error("{0}")]
    Program(String),
    /// A mesh index names a vertex that does not exist.
    #[error(
        "object `{object}`: index {index} is out of range for its {vertices} vertices; fix the mesh's index list"
    )]
    IndexOutOfRange {
        /// The object's name.
        object: String,
        /// The offending index.
        index: u32,
        /// How many vertices the mesh has.
        vertices: usize,
    },
}
