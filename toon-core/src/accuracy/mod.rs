//! What accuracy costs: the program's numeric variants, an f64 supersampled reference
//! render, and the error of a render against it. `toon accuracy` (in `toon-wgpu`) times
//! each variant on both backends and reports these numbers; `docs/numerics.md` explains
//! them.
//!
//! Each [`Variant`] differs from the default program in one thing: the halftone's
//! anti-aliasing, the display curve or the ramp filter (`program::numerics`, all shader
//! code or sampler state), the arithmetic precision ([`Arithmetic`]), or the stable
//! shading functions against the chapter's literal ones. What each costs in shader code
//! starts from [`toon_fragment_spirv`], which `toon accuracy` counts after `spirv-opt -O`.

mod code_size;
mod metrics;
mod pareto;
mod reference;
mod variant;

pub use code_size::toon_fragment_spirv;
pub use metrics::{error_heat_map, heat, ErrorStats, FrameError, HEAT_MAP_FULL_SCALE};
pub use pareto::pareto_front;
pub use reference::{
    halftone_inside, reference_numerics, render_reference, textureless, Reference,
    REFERENCE_SAMPLES,
};
pub use variant::{variants, Arithmetic, Axis, Variant};
