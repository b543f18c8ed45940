//! Why an evaluation could not be run; every message names the function and says what
//! to change.

use crate::gpu::GpuError;

/// A failed [`Call`](crate::eval::Call) or [`EntryCall`](crate::eval::EntryCall): wrong
/// arguments or bindings for the function's signature, a function the harness cannot
/// drive, or a GPU failure.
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
    /// One argument's type differs from its parameter's.
    #[error(
        "`{function}` takes its parameter `{parameter}` (argument {position}) as {expected}, \
         but the call gives {given}; give that parameter's type there"
    )]
    Parameter {
        /// The function's name.
        function: String,
        /// The parameter's name.
        parameter: String,
        /// Its position among the value parameters, from 1.
        position: u32,
        /// Its type (a struct with its members spelled out).
        expected: String,
        /// The type the call gave, in the same form.
        given: String,
    },
    /// A record of [`Args`](crate::eval::Args) has other types than the first record.
    #[error(
        "argument record {record} for `{function}` has the types ({given}), but the first \
         record has ({first}); every record of a batch takes the same types"
    )]
    Records {
        /// The function's name.
        function: String,
        /// The record's index.
        record: usize,
        /// Its types.
        given: String,
        /// The first record's types.
        first: String,
    },
    /// What was given to run as an entry point adds no entry point of that stage.
    #[error(
        "the {stage} evaluation takes a `#[shader({stage})]` entry point's `ir` \
         (`my_entry::ir`, or `|mb| my_entry::ir(mb, choice)` for one with `#[specialize]` \
         parameters), but it built {found}; a plain `#[shader]` function runs with \
         `Evaluator::run`"
    )]
    NotAnEntryPoint {
        /// `vertex` or `fragment`.
        stage: &'static str,
        /// What it built instead (`no entry point`, or the entry points' names).
        found: String,
    },
    /// The entry point is of the other stage.
    #[error(
        "`{function}` is a {actual} entry point; run it with `run_{actual}`, not as a \
         {expected} entry point"
    )]
    WrongStage {
        /// The entry point's name.
        function: String,
        /// The stage the call asked for.
        expected: &'static str,
        /// The entry point's stage.
        actual: &'static str,
    },
    /// The entry point binds a resource the call did not give.
    #[error(
        "`{function}` binds {kind} as its parameter `{parameter}` at @group({group}) \
         @binding({binding}), and the call gave nothing there; give it with \
         `{method}(({group}, {binding}), ..)` on the call (or `Bind::{method_name}`)"
    )]
    MissingBinding {
        /// The entry point's name.
        function: String,
        /// The parameter's name.
        parameter: String,
        /// Its group.
        group: u32,
        /// Its binding.
        binding: u32,
        /// What it binds (`a uniform block `Scene``, `a texture_2d<f32>`, `a sampler`).
        kind: String,
        /// The call's method that gives it (`.uniform`, `.texture`, `.sampler`).
        method: &'static str,
        /// The same without the dot, as `Bind`'s constructor.
        method_name: &'static str,
    },
    /// The call gave a resource of another kind or type than the parameter's.
    #[error(
        "`{function}` binds {expected} as its parameter `{parameter}` at @group({group}) \
         @binding({binding}), but the call gave {given} there"
    )]
    WrongBinding {
        /// The entry point's name.
        function: String,
        /// The parameter's name.
        parameter: String,
        /// Its group.
        group: u32,
        /// Its binding.
        binding: u32,
        /// What it binds, a uniform block's members spelled out.
        expected: String,
        /// What the call gave, in the same form.
        given: String,
    },
    /// The call gave a resource where the entry point binds nothing, or twice at one
    /// binding.
    #[error(
        "the call gives {given} at @group({group}) @binding({binding}), where `{function}` \
         {problem}; it binds {declared}"
    )]
    UnknownBinding {
        /// The entry point's name.
        function: String,
        /// The group.
        group: u32,
        /// The binding.
        binding: u32,
        /// What was given there.
        given: String,
        /// `binds nothing`, or `binds one resource, given twice`.
        problem: &'static str,
        /// What the entry point binds, for the message.
        declared: String,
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
         transfer; it passes f32, i32, u32, bool, Vec2, Vec3, Vec4, Mat3 and Mat4 values, \
         structs of them declared with #[derive(ShaderIo)] or #[derive(Uniform)], and \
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
