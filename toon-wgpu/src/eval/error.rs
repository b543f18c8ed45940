//! Why an evaluation could not be run; every message names the function and says what
//! to change.

use crate::gpu::GpuError;

/// A failed [`Call`](crate::eval::Call): wrong arguments for the function's signature,
/// a function the harness cannot drive, or a GPU failure.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// The function does not build into a valid naga module.
    #[error("the shader function does not build: {0}")]
    Build(#[from] toon_core::ir::IrError),
    /// The argument tuple or result type does not match the function's signature.
    #[error(
        "`{function}` has the signature {expected}, but it was called as {given}; \
         make the argument tuple and the result type match it (texture and sampler \
         parameters are given with `.texture(..)` / `.sampler(..)`, not in the tuple)"
    )]
    Signature {
        /// The function's name.
        function: String,
        /// Its value parameters and result, e.g. `(f32, vec2<f32>) -> f32`.
        expected: String,
        /// What the call asked for, in the same form.
        given: String,
    },
    /// The texture and sampler parameters do not match what was bound.
    #[error(
        "`{function}` takes {expected} as its texture and sampler parameters, in that \
         order, but the call bound {given}"
    )]
    Resources {
        /// The function's name.
        function: String,
        /// The handle parameters, e.g. `(texture_2d<f32>, sampler)`.
        expected: String,
        /// What was bound with `.texture(..)` / `.sampler(..)`.
        given: String,
    },
    /// A parameter or the result has a type the harness cannot transfer.
    #[error(
        "`{function}` {what} has the type `{ty}`, which the evaluation harness cannot \
         transfer; it passes f32, i32, u32, bool, Vec2, Vec3 and Vec4 values and \
         texture/sampler handles: wrap the function in a #[shader] function with such \
         parameters"
    )]
    UnsupportedType {
        /// The function's name.
        function: String,
        /// Which parameter (`parameter `x``) or `result`.
        what: String,
        /// naga's description of the type.
        ty: String,
    },
    /// The function reads a resource global (a uniform block, say) the harness does
    /// not know how to fill.
    #[error(
        "`{function}` uses the resource `{global}` at @group({group}) @binding({binding}); \
         the evaluation harness binds only parameters, so pass the values as parameters"
    )]
    UsesGlobal {
        /// The function's name.
        function: String,
        /// The global's name.
        global: String,
        /// Its bind group.
        group: u32,
        /// Its binding.
        binding: u32,
    },
    /// A texture bound for the call cannot be created on this adapter.
    #[error("the texture bound to `{function}` is {width}x{height} texels; this adapter allows at most {max}x{max}")]
    TextureTooLarge {
        /// The function's name.
        function: String,
        /// The texture's width.
        width: u32,
        /// The texture's height.
        height: u32,
        /// The adapter's largest 2D texture side.
        max: u32,
    },
    /// Creating, running or reading back the evaluation failed on the GPU.
    #[error("evaluating `{function}` on the GPU failed: {source}")]
    Gpu {
        /// The function's name.
        function: String,
        /// What the GPU side reported.
        source: GpuError,
    },
}
