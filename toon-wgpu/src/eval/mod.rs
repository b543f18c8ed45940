//! Running any `#[shader]` function on the GPU over a batch of inputs, to test it
//! against its CPU forms.
//!
//! A shader function's CPU forms (the function itself and its `quad` twin) are what unit
//! tests call; this module runs the *same* naga IR the exporters write out, on a real
//! driver, and returns the results as Rust values, so a test can compare the two sides
//! input by input with a tolerance of its own choosing.
//!
//! - [`Call::run`] evaluates one input per GPU invocation, in a compute pass: thousands
//!   of inputs per dispatch. A function that only a fragment shader can run (it takes
//!   derivatives or samples with an implicit level) runs in the fragment pass instead,
//!   each input filling a whole quad, so its derivatives are 0 — what the scalar CPU
//!   function computes.
//! - [`Call::run_quads`] evaluates 2x2 quads in a fragment pass, one input per lane in
//!   the GPU's lane order (0 upper-left, 1 upper-right, 2 lower-left, 3 lower-right):
//!   what the `quad` twin computes, derivatives included.
//!
//! Arguments and results are transferred bit for bit (see [`values`]); a call whose
//! types do not match the function's signature is an [`EvalError`] naming the
//! function and its signature, never a panic or a GPU validation error.
//!
//! ```
//! use toon_core::dsl::*;
//! use toon_core::shading::{halftone, outline_width};
//! use toon_wgpu::eval::Evaluator;
//!
//! # fn main() -> Result<(), toon_wgpu::eval::EvalError> {
//! // `None` means no GPU adapter: the test is skipped (TOON_REQUIRE_GPU=1 fails it).
//! let Some(gpu) = toon_wgpu::test_gpu() else { return Ok(()) };
//! let eval = Evaluator::new(gpu);
//!
//! // 4000 inputs, one compute dispatch. `clamp(t * s, lo, hi)` is one correctly
//! // rounded product and a clamp on both sides, so the results are identical.
//! let inputs: Vec<(f32, f32, f32, f32)> =
//!     (0..4000).map(|i| (i as f32 * 0.001, 0.1, 0.01, 0.2)).collect();
//! let gpu_widths: Vec<f32> = eval.run(outline_width::ir, &inputs)?;
//! for (&(t, s, lo, hi), gpu_width) in inputs.iter().zip(gpu_widths) {
//!     assert_eq!(gpu_width, outline_width(t, s, lo, hi), "t = {t}");
//! }
//!
//! // Derivatives: one quad, four pixels 0.001 apart across a dot's edge.
//! let lane = |x: f32, y: f32| (10.0f32, 0.8f32, Vec2::new(x, y));
//! let quad = [lane(0.0895, 0.05), lane(0.0905, 0.05), lane(0.0895, 0.051), lane(0.0905, 0.051)];
//! let gpu_quad: Vec<[f32; 4]> = eval.run_quads(halftone::ir, &[quad])?;
//! let cpu_quad: [f32; 4] = halftone::quad(
//!     10.0,
//!     0.8,
//!     Lanes::<Vec2>::from(quad.map(|(_, _, uv)| uv)),
//! )
//! .into();
//! for (g, c) in gpu_quad[0].iter().zip(cpu_quad) {
//!     assert!((g - c).abs() < 1e-3, "GPU {g} vs CPU {c}");
//! }
//!
//! // A wrong argument tuple is an error that names the signature.
//! let wrong = eval.run::<(f32, f32), f32>(outline_width::ir, &[(1.0, 2.0)]);
//! assert!(wrong.unwrap_err().to_string().contains("(f32, f32, f32, f32) -> f32"));
//! # Ok(())
//! # }
//! ```

mod bind;
mod compute;
mod entry;
mod error;
mod quads;
pub mod values;

pub use error::EvalError;
pub use values::{GpuArgs, GpuValue, ValueType};

use toon_core::dsl::{Sampler, Texture2d};
use toon_core::ir::ModuleBuilder;
use toon_core::naga;

use crate::gpu::Gpu;
use bind::{HandleArg, Handles};
use entry::Param;

/// A shader function as the harness takes it: its `ir` associated function, which
/// every `#[shader]` function has (`halftone::ir`). The harness builds its own module
/// from it, so the function is exactly what other modules get.
pub type ShaderFn = fn(&mut ModuleBuilder) -> naga::Handle<naga::Function>;

/// Which pass [`Call::run`] uses for a function.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EvalStage {
    /// A compute pass, one invocation per input.
    Compute,
    /// A fragment pass, one quad per input: the function takes derivatives or samples
    /// a texture with an implicit level, which only fragment shaders can.
    Fragment,
}

/// Runs shader functions on one GPU device.
///
/// Each call builds a module and pipeline for its function; nothing is cached between
/// calls, so batch the inputs of one function into one call.
#[derive(Clone, Debug)]
pub struct Evaluator {
    gpu: Gpu,
}

impl Evaluator {
    /// An evaluator on `gpu` (for tests, [`crate::test_gpu`]).
    pub fn new(gpu: Gpu) -> Evaluator {
        Evaluator { gpu }
    }

    /// The device evaluations run on (its adapter info names the driver).
    pub fn gpu(&self) -> &Gpu {
        &self.gpu
    }

    /// Starts a call of `function`; bind its textures and samplers on the result, then
    /// run it.
    pub fn call(&self, function: ShaderFn) -> Call<'_, 'static> {
        Call {
            evaluator: self,
            function,
            handles: Vec::new(),
        }
    }

    /// `function` on each input; see [`Call::run`].
    pub fn run<A: GpuArgs, R: GpuValue>(
        &self,
        function: ShaderFn,
        inputs: &[A],
    ) -> Result<Vec<R>, EvalError> {
        self.call(function).run(inputs)
    }

    /// `function` on each quad of four lane inputs; see [`Call::run_quads`].
    pub fn run_quads<A: GpuArgs, R: GpuValue>(
        &self,
        function: ShaderFn,
        quads: &[[A; 4]],
    ) -> Result<Vec<[R; 4]>, EvalError> {
        self.call(function).run_quads(quads)
    }
}

/// One function with the textures and samplers for its handle parameters, ready to
/// run over a batch.
#[derive(Clone, Debug)]
pub struct Call<'e, 'a> {
    evaluator: &'e Evaluator,
    function: ShaderFn,
    handles: Vec<HandleArg<'a>>,
}

impl<'e, 'a> Call<'e, 'a> {
    /// Binds `texture` to the function's next `&Texture2d` parameter (parameters are
    /// bound in order). It is uploaded as the renderer uploads maps: 8-bit RGBA,
    /// `Rgba8UnormSrgb` for an sRGB texture, `Rgba8Unorm` for a linear one.
    pub fn texture<'b>(self, texture: &'b Texture2d) -> Call<'e, 'b>
    where
        'a: 'b,
    {
        let mut handles: Vec<HandleArg<'b>> = self.handles;
        handles.push(HandleArg::Texture(texture));
        Call {
            evaluator: self.evaluator,
            function: self.function,
            handles,
        }
    }

    /// Binds `sampler` to the function's next `&Sampler` parameter: its filter for
    /// magnification and minification, its address mode per axis.
    pub fn sampler(mut self, sampler: Sampler) -> Self {
        self.handles.push(HandleArg::Sampler(sampler));
        self
    }

    /// The pass [`Call::run`] will use, or why the function cannot be evaluated.
    pub fn stage(&self) -> Result<EvalStage, EvalError> {
        let built = entry::build(self.function)?;
        Ok(if built.signature.fragment_only {
            EvalStage::Fragment
        } else {
            EvalStage::Compute
        })
    }

    /// The function on each input, results in input order: the GPU's counterpart of
    /// calling the function itself on the CPU.
    ///
    /// `A` is the tuple of value parameters in order (`(f32, Vec2)`, `(f32,)`), `R`
    /// the result type. Inputs go to a compute pass; a function only fragment shaders
    /// can run ([`EvalStage::Fragment`]) runs with each input on all four lanes of a
    /// quad, so its derivatives are 0 as in a scalar CPU call.
    pub fn run<A: GpuArgs, R: GpuValue>(&self, inputs: &[A]) -> Result<Vec<R>, EvalError> {
        let mut built = self.prepare::<A, R>()?;
        if inputs.is_empty() {
            return Ok(Vec::new());
        }
        if built.signature.fragment_only {
            let records = pack(inputs.iter().flat_map(|&a| [a; 4]));
            let words = self.run_fragment(&mut built, &records)?;
            return Ok(unpack::<R>(&words).into_iter().step_by(4).collect());
        }
        entry::add_compute(&mut built);
        check_module(&built)?;
        let records = pack(inputs.iter().copied());
        let gpu = &self.evaluator.gpu;
        let handles = Handles::create(gpu, &self.handles);
        let words = compute::run(gpu, &built, &handles, &records, inputs.len())
            .map_err(|source| gpu_error(&built, source))?;
        Ok(unpack::<R>(&words))
    }

    /// The function on each quad, four lane inputs each, in the GPU's lane order (0
    /// upper-left, 1 upper-right, 2 lower-left, 3 lower-right); results per quad in the
    /// same order: the GPU's counterpart of the `quad` twin.
    ///
    /// Runs in a fragment pass for every function, so derivatives (plain, fine and
    /// coarse) are the driver's lane differences.
    pub fn run_quads<A: GpuArgs, R: GpuValue>(
        &self,
        quads: &[[A; 4]],
    ) -> Result<Vec<[R; 4]>, EvalError> {
        let mut built = self.prepare::<A, R>()?;
        if quads.is_empty() {
            return Ok(Vec::new());
        }
        let words = self.run_fragment(&mut built, &pack(quads.iter().flatten().copied()))?;
        let lanes: Vec<R> = unpack::<R>(&words);
        Ok(lanes
            .chunks_exact(4)
            .map(|l| [l[0], l[1], l[2], l[3]])
            .collect())
    }

    /// Builds the function and checks the call against its signature.
    fn prepare<A: GpuArgs, R: GpuValue>(&self) -> Result<entry::Built, EvalError> {
        let built = entry::build(self.function)?;
        let sig = &built.signature;
        if A::types() != sig.values() || R::TYPE != sig.result {
            let given: Vec<String> = A::types().iter().map(|t| t.wgsl().to_owned()).collect();
            return Err(EvalError::Signature {
                function: sig.name.clone(),
                expected: sig.describe(),
                given: values::signature(&given, R::TYPE.wgsl()),
            });
        }
        let given: Vec<Param> = self
            .handles
            .iter()
            .map(|h| match h {
                HandleArg::Texture(_) => Param::Texture,
                HandleArg::Sampler(_) => Param::Sampler,
            })
            .collect();
        if given != sig.handles() {
            return Err(EvalError::Resources {
                function: sig.name.clone(),
                expected: describe_handles(&sig.handles()),
                given: describe_handles(&given),
            });
        }
        let max = self
            .evaluator
            .gpu
            .device()
            .limits()
            .max_texture_dimension_2d;
        for handle in &self.handles {
            if let HandleArg::Texture(t) = handle {
                if t.width() > max || t.height() > max {
                    return Err(EvalError::TextureTooLarge {
                        function: sig.name.clone(),
                        width: t.width(),
                        height: t.height(),
                        max,
                    });
                }
            }
        }
        Ok(built)
    }

    /// Adds the fragment entry points and runs `records` (four lane records per quad).
    fn run_fragment(
        &self,
        built: &mut entry::Built,
        records: &[u32],
    ) -> Result<Vec<u32>, EvalError> {
        let gpu = &self.evaluator.gpu;
        let stride = built.signature.input_stride() as usize;
        let quad_count = records.len() / (stride * 4);
        let max_side = gpu.device().limits().max_texture_dimension_2d;
        let per_row = quads::quads_per_row(quad_count, stride as u32, max_side);
        entry::add_quads(built);
        check_module(built)?;
        let handles = Handles::create(gpu, &self.handles);
        quads::run(gpu, built, per_row, &handles, records, quad_count)
            .map_err(|source| gpu_error(built, source))
    }
}

/// Every record's words, in order; functions without value parameters get one padding
/// word per record (a storage binding cannot be empty).
fn pack<A: GpuArgs>(records: impl IntoIterator<Item = A>) -> Vec<u32> {
    let mut words = Vec::new();
    for record in records {
        let before = words.len();
        record.write(&mut words);
        if words.len() == before {
            words.push(0);
        }
    }
    words
}

fn unpack<R: GpuValue>(words: &[u32]) -> Vec<R> {
    words.chunks_exact(R::TYPE.words()).map(R::read).collect()
}

/// Validates the module with its generated entry points, so a mistake there comes back
/// as naga's message rather than as wgpu's.
fn check_module(built: &entry::Built) -> Result<(), EvalError> {
    entry::validate(&built.module)
        .map(drop)
        .map_err(|message| gpu_error(built, crate::gpu::GpuError::InvalidModule(message)))
}

fn gpu_error(built: &entry::Built, source: crate::gpu::GpuError) -> EvalError {
    EvalError::Gpu {
        function: built.signature.name.clone(),
        source,
    }
}

fn describe_handles(handles: &[Param]) -> String {
    if handles.is_empty() {
        return "nothing".to_owned();
    }
    let names: Vec<&str> = handles
        .iter()
        .map(|h| match h {
            Param::Texture => "texture_2d<f32>",
            Param::Sampler => "sampler",
            Param::Value(_) => "a value",
        })
        .collect();
    format!("({})", names.join(", "))
}
