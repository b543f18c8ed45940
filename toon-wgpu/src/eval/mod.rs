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
//! - [`EntryCall::run_vertex`] runs a `#[shader(vertex)]` entry point over given
//!   vertices and returns each vertex's outputs (its `ShaderIo` result, clip position
//!   included); [`EntryCall::run_fragment`] runs a `#[shader(fragment)]` entry point
//!   over given varyings and returns each colour (each input on a whole quad,
//!   derivatives 0; [`EntryCall::run_fragment_quads`] for 2x2 quads). The entry point's
//!   `#[uniform]`, `#[texture]` and `#[sampler]` parameters are given by the slot they
//!   declare ([`Bind`], [`EntryCall::uniform`]..); builtins among its inputs are the
//!   values given, as in the CPU call. An entry point with `#[specialize]` parameters
//!   is given as `|mb| my_fs::ir(mb, choice)`.
//!
//! # Contract
//!
//! Arguments and results are transferred bit for bit (see [`values`]): every DSL value
//! type (`f32`, `i32`, `u32`, `bool`, `Vec2`..`Vec4`, `Mat3`, `Mat4`) and every struct
//! declared with `#[derive(ShaderIo)]` or `#[derive(Uniform)]`, as arguments or
//! results; a struct result comes back as the Rust struct. Arguments are a tuple of up
//! to 16 values in parameter order, or [`Args`] for any number. A uniform block bound
//! to an entry point is uploaded with `to_bytes()`, as a host uploads it (members kept
//! in their `#[range]`); a `Uniform` struct passed as a function *argument* arrives as
//! given. Textures are uploaded as the renderer uploads maps and samplers created with
//! the [`Sampler`]'s filter and address modes, so the CPU function called with the
//! same `Texture2d` and `Sampler` is the comparison. A vertex entry point's body runs in
//! a compute pass (the same IR; vertex code has no derivatives), a fragment entry
//! point's in a fragment shader.
//!
//! # Bad input
//!
//! A call that does not fit the function is an [`EvalError`], never a panic or a GPU
//! validation error: an argument of the wrong type names the parameter
//! ([`EvalError::Parameter`]), a wrong count or result the signature
//! ([`EvalError::Signature`]); a type the harness cannot transfer names the parameter
//! ([`EvalError::UnsupportedType`]); a missing, wrong or unknown binding names the
//! parameter, its slot and the call that gives it ([`EvalError::MissingBinding`],
//! [`EvalError::WrongBinding`], [`EvalError::UnknownBinding`]); a plain function given
//! as an entry point, or one of the other stage, says what to call instead
//! ([`EvalError::NotAnEntryPoint`], [`EvalError::WrongStage`]).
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
//!
//! A user's own stage functions, against their CPU forms:
//!
//! ```
//! use toon_core::dsl::*;
//! use toon_wgpu::eval::{Args, Bind, EvalError, Evaluator};
//!
//! #[derive(ShaderIo, Clone, Copy, Debug, Default, PartialEq)]
//! pub struct Vertex {
//!     #[location(0)] pub position: Vec3,
//!     #[location(1)] pub uv: Vec2,
//! }
//!
//! #[derive(ShaderIo, Clone, Copy, Debug, Default, PartialEq)]
//! pub struct Varyings {
//!     #[builtin(position)] pub clip: Vec4,
//!     #[location(0)] pub uv: Vec2,
//! }
//!
//! #[derive(Uniform, Clone, Copy, Debug, PartialEq)]
//! pub struct Scene { pub offset: Vec4, pub tint: Vec4 }
//!
//! #[shader(vertex)]
//! pub fn my_vs(v: Vertex, #[uniform(binding = 0)] scene: Scene) -> Varyings {
//!     Varyings { clip: vec4(v.position.x, v.position.y, v.position.z, 1.0) + scene.offset, uv: v.uv }
//! }
//!
//! #[shader(fragment)]
//! pub fn my_fs(
//!     v: Varyings,
//!     #[uniform(binding = 0)] scene: Scene,
//!     #[texture(binding = 1)] albedo: &Texture2d,
//!     #[sampler(binding = 2)] nearest: &Sampler,
//! ) -> Vec4 {
//!     sample(albedo, nearest, v.uv) * scene.tint
//! }
//!
//! #[shader]
//! pub fn weigh(v: Varyings, scene: Scene, w: f32) -> Vec4 {
//!     v.clip * w + scene.offset
//! }
//!
//! # fn main() -> Result<(), EvalError> {
//! let Some(gpu) = toon_wgpu::test_gpu() else { return Ok(()) };
//! let eval = Evaluator::new(gpu);
//! let scene = Scene { offset: Vec4::new(0.5, 0.0, 0.0, 0.0), tint: Vec4::new(1.0, 0.5, 0.25, 1.0) };
//! let vertices = [Vertex { position: Vec3::new(1.0, 2.0, 0.5), uv: Vec2::new(0.75, 0.5) }];
//!
//! // A vertex entry point over vertices, with its uniform block: additions only, so
//! // each output is the CPU's exactly.
//! let out: Vec<Varyings> = eval.run_vertex(my_vs::ir, &vertices, &[Bind::uniform(0, &scene)])?;
//! assert_eq!(out[0], my_vs(vertices[0], scene));
//!
//! // A fragment entry point over varyings, with a uniform block, a texture and a sampler.
//! let albedo = Texture2d::from_fn(2, 1, ColorSpace::Linear, |x, _| [255 * x as u8, 0, 0, 255]).unwrap();
//! let colours: Vec<Vec4> = eval
//!     .entry(my_fs::ir)
//!     .uniform(0, &scene)
//!     .texture(1, &albedo)
//!     .sampler(2, Sampler::nearest_clamp())
//!     .run_fragment(&out)?;
//! assert_eq!(colours[0], my_fs(out[0], scene, &albedo, &Sampler::nearest_clamp()));
//! assert_eq!(colours[0], Vec4::new(1.0, 0.0, 0.0, 1.0));
//!
//! // A function with struct parameters; Args takes any number of arguments.
//! let tuple: Vec<Vec4> = eval.run(weigh::ir, &[(out[0], scene, 2.0f32)])?;
//! let args: Vec<Vec4> = eval.run(weigh::ir, &[Args::new().with(out[0]).with(scene).with(2.0f32)])?;
//! assert_eq!(tuple, args);
//!
//! // A binding the call forgot is an error naming the parameter.
//! let missing = eval.entry(my_vs::ir).run_vertex::<Vertex, Varyings>(&vertices);
//! assert!(missing.unwrap_err().to_string().contains("parameter `scene` at @group(0) @binding(0)"));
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
pub use values::{
    Args, Arguments, GpuArgs, GpuValue, StageInputs, StructMember, StructType, ValueType,
};

use toon_core::dsl::{Sampler, Texture2d};
use toon_core::ir::{ModuleBuilder, UniformBlock};
use toon_core::naga::{self, ShaderStage};

use crate::gpu::Gpu;
use bind::{HandleArg, Handles};
use entry::{ParamKind, ResourceKind};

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
    pub fn run<A: Arguments, R: GpuValue>(
        &self,
        function: ShaderFn,
        inputs: &[A],
    ) -> Result<Vec<R>, EvalError> {
        self.call(function).run(inputs)
    }

    /// `function` on each quad of four lane inputs; see [`Call::run_quads`].
    pub fn run_quads<A: Arguments, R: GpuValue>(
        &self,
        function: ShaderFn,
        quads: &[[A; 4]],
    ) -> Result<Vec<[R; 4]>, EvalError> {
        self.call(function).run_quads(quads)
    }

    /// Starts a call of an entry point: `build` is its `ir` (`my_vs::ir`), or a
    /// closure passing its `#[specialize]` choices (`|mb| my_fs::ir(mb, knobs)`). Give
    /// its resources on the result, then run it.
    pub fn entry<'a, T>(&self, build: impl Fn(&mut ModuleBuilder) -> T + 'a) -> EntryCall<'_, 'a> {
        EntryCall {
            evaluator: self,
            build: Box::new(move |mb| {
                build(mb);
            }),
            binds: Vec::new(),
        }
    }

    /// The vertex entry point `build` adds on each vertex, with `bindings`; see
    /// [`EntryCall::run_vertex`].
    pub fn run_vertex<'a, T, I: StageInputs, R: GpuValue>(
        &self,
        build: impl Fn(&mut ModuleBuilder) -> T + 'a,
        vertices: &[I],
        bindings: &[Bind<'a>],
    ) -> Result<Vec<R>, EvalError> {
        self.entry(build).binds(bindings).run_vertex(vertices)
    }

    /// The fragment entry point `build` adds on each fragment's inputs, with
    /// `bindings`; see [`EntryCall::run_fragment`].
    pub fn run_fragment<'a, T, I: StageInputs, R: GpuValue>(
        &self,
        build: impl Fn(&mut ModuleBuilder) -> T + 'a,
        fragments: &[I],
        bindings: &[Bind<'a>],
    ) -> Result<Vec<R>, EvalError> {
        self.entry(build).binds(bindings).run_fragment(fragments)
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
    /// `A` is the tuple of value parameters in order (`(f32, Vec2)`, `(f32,)`), or
    /// [`Args`] for any number of them; `R` the result type. Inputs go to a compute
    /// pass; a function only fragment shaders can run ([`EvalStage::Fragment`]) runs
    /// with each input on all four lanes of a quad, so its derivatives are 0 as in a
    /// scalar CPU call.
    pub fn run<A: Arguments, R: GpuValue>(&self, inputs: &[A]) -> Result<Vec<R>, EvalError> {
        let built = self.prepare::<A, R>(inputs)?;
        if inputs.is_empty() {
            return Ok(Vec::new());
        }
        let handles = self.handles.clone();
        if built.signature.fragment_only {
            let records = pack(inputs.iter().flat_map(|a| [a; 4]));
            let words = run_fragment(self.evaluator, built, &handles, &records)?;
            return Ok(unpack::<R>(&words).into_iter().step_by(4).collect());
        }
        let words = run_compute(self.evaluator, built, &handles, &pack(inputs), inputs.len())?;
        Ok(unpack::<R>(&words))
    }

    /// The function on each quad, four lane inputs each, in the GPU's lane order (0
    /// upper-left, 1 upper-right, 2 lower-left, 3 lower-right); results per quad in the
    /// same order: the GPU's counterpart of the `quad` twin.
    ///
    /// Runs in a fragment pass for every function, so derivatives (plain, fine and
    /// coarse) are the driver's lane differences.
    pub fn run_quads<A: Arguments, R: GpuValue>(
        &self,
        quads: &[[A; 4]],
    ) -> Result<Vec<[R; 4]>, EvalError> {
        let lanes: Vec<&A> = quads.iter().flatten().collect();
        let built = self.prepare::<A, R>(lanes.iter().copied())?;
        if quads.is_empty() {
            return Ok(Vec::new());
        }
        let words = run_fragment(self.evaluator, built, &self.handles, &pack(lanes))?;
        Ok(quads_of(unpack::<R>(&words)))
    }

    /// Builds the function and checks the call against its signature.
    fn prepare<'r, A: Arguments + 'r, R: GpuValue>(
        &self,
        inputs: impl IntoIterator<Item = &'r A>,
    ) -> Result<entry::Built, EvalError> {
        let built = entry::build(self.function)?;
        let sig = &built.signature;
        let types = A::record_types(inputs).map_err(|m| records_error(sig, m))?;
        check_types::<R>(sig, &types)?;
        let given: Vec<ParamKind> = self
            .handles
            .iter()
            .filter_map(|h| match h {
                HandleArg::Texture(_) => Some(ParamKind::Texture),
                HandleArg::Sampler(_) => Some(ParamKind::Sampler),
                HandleArg::Uniform(_) => None,
            })
            .collect();
        if given != sig.handles() {
            return Err(EvalError::Resources {
                function: sig.name.clone(),
                expected: describe_handles(&sig.handles()),
                given: describe_handles(&given),
            });
        }
        check_texture_sizes(self.evaluator, sig, &self.handles)?;
        Ok(built)
    }
}

/// Where an entry point's resource is bound: `0` is binding 0 of group 0, `(1, 2)`
/// binding 2 of group 1.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Slot {
    /// The bind group (`#[uniform(group = G, ..)]`, 0 where not written).
    pub group: u32,
    /// The binding.
    pub binding: u32,
}

impl From<u32> for Slot {
    fn from(binding: u32) -> Slot {
        Slot { group: 0, binding }
    }
}

impl From<(u32, u32)> for Slot {
    fn from((group, binding): (u32, u32)) -> Slot {
        Slot { group, binding }
    }
}

/// One resource for an entry point's `#[uniform]`, `#[texture]` or `#[sampler]`
/// parameter, at the slot it declares.
#[derive(Clone, Debug)]
pub struct Bind<'a> {
    slot: Slot,
    resource: BindResource<'a>,
}

#[derive(Clone, Debug)]
enum BindResource<'a> {
    Uniform { ty: ValueType, bytes: Vec<u8> },
    Texture(&'a Texture2d),
    Sampler(Sampler),
}

impl BindResource<'_> {
    fn describe(&self) -> String {
        match self {
            BindResource::Uniform { ty, .. } => format!("a uniform block `{}`", ty.describe()),
            BindResource::Texture(_) => "a texture".to_owned(),
            BindResource::Sampler(_) => "a sampler".to_owned(),
        }
    }
}

impl<'a> Bind<'a> {
    /// The uniform block `value` at `slot`, uploaded as a host uploads it: the bytes
    /// [`UniformBlock::to_bytes`] gives (WGSL's uniform layout, every member with a
    /// `#[range]` kept in it). The CPU function sees the same values when called with
    /// `value.kept_in_range()` (or `value` itself when it is in range).
    pub fn uniform<U: UniformBlock + 'static>(slot: impl Into<Slot>, value: &U) -> Bind<'static> {
        Bind {
            slot: slot.into(),
            resource: BindResource::Uniform {
                ty: values::value_type_of::<U>(),
                bytes: value.to_bytes(),
            },
        }
    }

    /// The texture at `slot`, uploaded as [`Call::texture`] uploads it.
    pub fn texture(slot: impl Into<Slot>, texture: &'a Texture2d) -> Bind<'a> {
        Bind {
            slot: slot.into(),
            resource: BindResource::Texture(texture),
        }
    }

    /// The sampler at `slot`, created as [`Call::sampler`] creates it.
    pub fn sampler(slot: impl Into<Slot>, sampler: Sampler) -> Bind<'static> {
        Bind {
            slot: slot.into(),
            resource: BindResource::Sampler(sampler),
        }
    }
}

/// One entry point with the resources it binds, ready to run over a batch of stage
/// inputs. Made by [`Evaluator::entry`].
pub struct EntryCall<'e, 'a> {
    evaluator: &'e Evaluator,
    build: Box<dyn Fn(&mut ModuleBuilder) + 'a>,
    binds: Vec<Bind<'a>>,
}

impl std::fmt::Debug for EntryCall<'_, '_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("EntryCall")
            .field("binds", &self.binds)
            .finish_non_exhaustive()
    }
}

impl<'e, 'a> EntryCall<'e, 'a> {
    /// Gives `bind` to the parameter declared at its slot.
    pub fn bind(mut self, bind: Bind<'a>) -> Self {
        self.binds.push(bind);
        self
    }

    /// Gives each of `binds`.
    pub fn binds(mut self, binds: &[Bind<'a>]) -> Self {
        self.binds.extend_from_slice(binds);
        self
    }

    /// The uniform block `value` for the `#[uniform]` parameter at `slot`; see
    /// [`Bind::uniform`].
    pub fn uniform<U: UniformBlock + 'static>(self, slot: impl Into<Slot>, value: &U) -> Self {
        self.bind(Bind::uniform(slot, value))
    }

    /// The texture for the `#[texture]` parameter at `slot`.
    pub fn texture(self, slot: impl Into<Slot>, texture: &'a Texture2d) -> Self {
        self.bind(Bind::texture(slot, texture))
    }

    /// The sampler for the `#[sampler]` parameter at `slot`.
    pub fn sampler(self, slot: impl Into<Slot>, sampler: Sampler) -> Self {
        self.bind(Bind::sampler(slot, sampler))
    }

    /// The vertex entry point on each vertex: its result (the `ShaderIo` output struct
    /// with its clip position, or the `Vec4` position) per vertex, in order.
    ///
    /// `vertices` holds the stage inputs: one value per vertex for an entry point with
    /// one stage-input parameter (its `ShaderIo` vertex struct), or [`Args`] with each
    /// `#[location]` / `#[builtin]` parameter in order. Builtins are the values given
    /// (a `vertex_index` is what the record says), as in the CPU call. The entry
    /// point's body runs as a function in a compute pass, one invocation per vertex:
    /// the same IR a vertex shader runs (vertex code has no derivatives and samples
    /// with explicit levels only), with results read back bit for bit.
    pub fn run_vertex<I: StageInputs, R: GpuValue>(
        &self,
        vertices: &[I],
    ) -> Result<Vec<R>, EvalError> {
        let (built, handles) = self.prepare::<I, R>(ShaderStage::Vertex, vertices)?;
        if vertices.is_empty() {
            return Ok(Vec::new());
        }
        let words = run_compute(
            self.evaluator,
            built,
            &handles,
            &pack_inputs(vertices.iter()),
            vertices.len(),
        )?;
        Ok(unpack::<R>(&words))
    }

    /// The fragment entry point on each fragment's inputs: its result (the colour,
    /// `Vec4`, or its output struct) per input, in order.
    ///
    /// `fragments` holds the stage inputs as for [`EntryCall::run_vertex`] (usually the
    /// varyings struct); a `#[builtin(position)]` member is the value given, not the
    /// pixel's own coordinates, as in the CPU call. It runs in a fragment shader with
    /// each input on all four lanes of a quad, so derivatives (`ddx`, `fwidth`, the
    /// level `sample` picks) are 0 (level 0), what the scalar CPU function computes;
    /// [`EntryCall::run_fragment_quads`] runs 2x2 quads.
    pub fn run_fragment<I: StageInputs, R: GpuValue>(
        &self,
        fragments: &[I],
    ) -> Result<Vec<R>, EvalError> {
        let (built, handles) = self.prepare::<I, R>(ShaderStage::Fragment, fragments)?;
        if fragments.is_empty() {
            return Ok(Vec::new());
        }
        let records = pack_inputs(fragments.iter().flat_map(|f| [f; 4]));
        let words = run_fragment(self.evaluator, built, &handles, &records)?;
        Ok(unpack::<R>(&words).into_iter().step_by(4).collect())
    }

    /// The fragment entry point on each 2x2 quad of inputs, in the GPU's lane order (0
    /// upper-left, 1 upper-right, 2 lower-left, 3 lower-right): derivatives are the
    /// lanes' differences, as in the entry point's `quad` twin.
    pub fn run_fragment_quads<I: StageInputs, R: GpuValue>(
        &self,
        quads: &[[I; 4]],
    ) -> Result<Vec<[R; 4]>, EvalError> {
        let lanes: Vec<&I> = quads.iter().flatten().collect();
        let (built, handles) =
            self.prepare::<I, R>(ShaderStage::Fragment, lanes.iter().copied())?;
        if quads.is_empty() {
            return Ok(Vec::new());
        }
        let words = run_fragment(self.evaluator, built, &handles, &pack_inputs(lanes))?;
        Ok(quads_of(unpack::<R>(&words)))
    }

    /// Builds the entry point, checks the inputs and result against its signature and
    /// the bindings against its resources; returns the resources in binding order.
    fn prepare<'r, I: StageInputs + 'r, R: GpuValue>(
        &self,
        stage: ShaderStage,
        inputs: impl IntoIterator<Item = &'r I>,
    ) -> Result<(entry::Built, Vec<HandleArg<'a>>), EvalError> {
        let built = entry::build_entry(&self.build, stage)?;
        let sig = &built.signature;
        let types = I::record_types(inputs).map_err(|m| records_error(sig, m))?;
        check_types::<R>(sig, &types)?;
        let handles = match_bindings(sig, &self.binds)?;
        check_texture_sizes(self.evaluator, sig, &handles)?;
        Ok((built, handles))
    }
}

fn records_error(
    sig: &entry::Signature,
    (record, first, given): values::RecordMismatch,
) -> EvalError {
    let list = |t: &[ValueType]| t.iter().map(ValueType::wgsl).collect::<Vec<_>>().join(", ");
    EvalError::Records {
        function: sig.name.clone(),
        record,
        given: list(&given),
        first: list(&first),
    }
}

/// `types` and `R` against the value parameters and the result: a differing parameter
/// is named; a different count or result gives the whole signature.
fn check_types<R: GpuValue>(sig: &entry::Signature, types: &[ValueType]) -> Result<(), EvalError> {
    let expected = sig.values();
    let result = R::value_type();
    if types.len() == expected.len() {
        let names = sig.value_names();
        if let Some(i) = (0..types.len()).find(|&i| types[i] != expected[i]) {
            return Err(EvalError::Parameter {
                function: sig.name.clone(),
                parameter: names[i].to_owned(),
                position: i as u32 + 1,
                expected: expected[i].describe(),
                given: types[i].describe(),
            });
        }
        if result == sig.result {
            return Ok(());
        }
    }
    let given: Vec<String> = types.iter().map(ValueType::wgsl).collect();
    Err(EvalError::Signature {
        function: sig.name.clone(),
        expected: sig.describe(),
        given: values::signature(&given, &result.wgsl()),
    })
}

/// The resources for the entry point's bindings, in its binding order, from the
/// call's `binds`.
fn match_bindings<'a>(
    sig: &entry::Signature,
    binds: &[Bind<'a>],
) -> Result<Vec<HandleArg<'a>>, EvalError> {
    let declared = || {
        if sig.resources.is_empty() {
            return "nothing".to_owned();
        }
        let list: Vec<String> = sig
            .resources
            .iter()
            .map(|r| {
                format!(
                    "`{}` ({}) at @group({}) @binding({})",
                    r.name,
                    r.kind.describe(),
                    r.group,
                    r.binding
                )
            })
            .collect();
        list.join(", ")
    };
    for (i, bind) in binds.iter().enumerate() {
        let Slot { group, binding } = bind.slot;
        let known = sig
            .resources
            .iter()
            .any(|r| (r.group, r.binding) == (group, binding));
        let twice = binds[..i].iter().any(|b| b.slot == bind.slot);
        if !known || twice {
            return Err(EvalError::UnknownBinding {
                function: sig.name.clone(),
                group,
                binding,
                given: bind.resource.describe(),
                problem: if twice {
                    "binds one resource, and the call gives it twice"
                } else {
                    "binds nothing"
                },
                declared: declared(),
            });
        }
    }
    let mut handles = Vec::new();
    for r in &sig.resources {
        let slot = Slot {
            group: r.group,
            binding: r.binding,
        };
        let Some(bind) = binds.iter().find(|b| b.slot == slot) else {
            let (method, method_name) = match r.kind {
                ResourceKind::Uniform(_) => (".uniform", "uniform"),
                ResourceKind::Texture => (".texture", "texture"),
                ResourceKind::Sampler => (".sampler", "sampler"),
            };
            return Err(EvalError::MissingBinding {
                function: sig.name.clone(),
                parameter: r.name.clone(),
                group: r.group,
                binding: r.binding,
                kind: r.kind.describe(),
                method,
                method_name,
            });
        };
        let handle = match (&r.kind, &bind.resource) {
            (ResourceKind::Uniform(expected), BindResource::Uniform { ty, bytes })
                if ty == expected =>
            {
                HandleArg::Uniform(bytes.clone())
            }
            (ResourceKind::Texture, BindResource::Texture(t)) => HandleArg::Texture(t),
            (ResourceKind::Sampler, BindResource::Sampler(s)) => HandleArg::Sampler(*s),
            (expected, given) => {
                let expected = match expected {
                    ResourceKind::Uniform(ty) => format!("a uniform block `{}`", ty.describe()),
                    other => other.describe(),
                };
                return Err(EvalError::WrongBinding {
                    function: sig.name.clone(),
                    parameter: r.name.clone(),
                    group: r.group,
                    binding: r.binding,
                    expected,
                    given: given.describe(),
                });
            }
        };
        handles.push(handle);
    }
    Ok(handles)
}

fn check_texture_sizes(
    evaluator: &Evaluator,
    sig: &entry::Signature,
    handles: &[HandleArg<'_>],
) -> Result<(), EvalError> {
    let max = evaluator.gpu.device().limits().max_texture_dimension_2d;
    for handle in handles {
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
    Ok(())
}

fn quads_of<R: GpuValue>(lanes: Vec<R>) -> Vec<[R; 4]> {
    lanes
        .chunks_exact(4)
        .map(|l| [l[0], l[1], l[2], l[3]])
        .collect()
}

/// Adds the compute entry point and runs `records` (`count` of them).
fn run_compute(
    evaluator: &Evaluator,
    mut built: entry::Built,
    handles: &[HandleArg<'_>],
    records: &[u32],
    count: usize,
) -> Result<Vec<u32>, EvalError> {
    entry::add_compute(&mut built);
    check_module(&built)?;
    let gpu = &evaluator.gpu;
    let handles = Handles::create(gpu, handles);
    compute::run(gpu, &built, &handles, records, count).map_err(|source| gpu_error(&built, source))
}

/// Adds the fragment entry points and runs `records` (four lane records per quad).
fn run_fragment(
    evaluator: &Evaluator,
    mut built: entry::Built,
    handles: &[HandleArg<'_>],
    records: &[u32],
) -> Result<Vec<u32>, EvalError> {
    let gpu = &evaluator.gpu;
    let stride = built.signature.input_stride() as usize;
    let quad_count = records.len() / (stride * 4);
    let max_side = gpu.device().limits().max_texture_dimension_2d;
    let per_row = quads::quads_per_row(quad_count, stride as u32, max_side);
    entry::add_quads(&mut built, per_row);
    check_module(&built)?;
    let handles = Handles::create(gpu, handles);
    quads::run(gpu, &built, per_row, &handles, records, quad_count)
        .map_err(|source| gpu_error(&built, source))
}

/// Every record's words, in order; functions without value parameters get one padding
/// word per record (a storage binding cannot be empty).
fn pack<'r, A: Arguments + 'r>(records: impl IntoIterator<Item = &'r A>) -> Vec<u32> {
    let mut words = Vec::new();
    for record in records {
        let before = words.len();
        record.write_record(&mut words);
        if words.len() == before {
            words.push(0);
        }
    }
    words
}

/// [`pack`] for stage inputs.
fn pack_inputs<'r, I: StageInputs + 'r>(records: impl IntoIterator<Item = &'r I>) -> Vec<u32> {
    let mut words = Vec::new();
    for record in records {
        let before = words.len();
        record.write_record(&mut words);
        if words.len() == before {
            words.push(0);
        }
    }
    words
}

fn unpack<R: GpuValue>(words: &[u32]) -> Vec<R> {
    words.chunks_exact(R::words()).map(R::read).collect()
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

fn describe_handles(handles: &[ParamKind]) -> String {
    if handles.is_empty() {
        return "nothing".to_owned();
    }
    let names: Vec<&str> = handles
        .iter()
        .map(|h| match h {
            ParamKind::Texture => "texture_2d<f32>",
            ParamKind::Sampler => "sampler",
            ParamKind::Value(_) => "a value",
        })
        .collect();
    format!("({})", names.join(", "))
}
