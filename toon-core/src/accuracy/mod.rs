//! What accuracy costs: the program's numeric variants, an f64 supersampled reference
//! render, and the error of a render against it. `toon accuracy` (in `toon-wgpu`) times
//! each variant on both backends and reports these numbers; `docs/numerics.md` explains
//! them.
//!
//! Each [`Variant`] differs from the default program in one thing: the halftone's
//! anti-aliasing, the display curve or the ramp filter (`program::numerics`, all shader
//! code or sampler state), or the arithmetic precision ([`Arithmetic`]).

mod metrics;
mod pareto;
mod reference;
mod variant;

pub use metrics::{ErrorStats, FrameError};
pub use pareto::pareto_front;
pub use reference::{reference_numerics, render_reference, Reference, REFERENCE_SAMPLES};
pub use variant::{variants, Arithmetic, Axis, Variant};
