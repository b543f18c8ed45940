//! An interpreter of naga IR on 2x2 quads, with the arithmetic precision chosen per run:
//! the same IR the GPU targets get, evaluated in f64 (an accuracy reference), in f32
//! (what `highp` computes), in f16, or as GLSL ES `mediump` computes it.
//!
//! ```
//! use toon_core::emulate::{Bindings, Emulator, Precision, Value};
//! use toon_core::shading::softlight_channel;
//!
//! let module = softlight_channel::module();
//! let f16 = Emulator::new(&module, "softlight_channel", Precision::F16).unwrap();
//! let out = f16
//!     .run_quad(&Bindings::new(), &[Value::splat(0.3), Value::from(toon_core::dsl::F32xN([0.1, 0.2, 0.4, 0.8]))])
//!     .unwrap()
//!     .unwrap();
//! let exact = softlight_channel(0.3, 0.4);
//! assert!((out.as_scalar().unwrap()[2] - f64::from(exact)).abs() < 1e-3);
//! ```
//!
//! # How a function runs
//!
//! [`Emulator::new`] validates the module (its types come from naga's validator),
//! inlines every call and compiles the function into a flat list of operations on
//! registers, one register per scalar component of a quad ([`Quad`]); swizzles,
//! constructors and member accesses only rename registers. A run
//! ([`Emulator::run_quad`], or [`Emulator::run_flat`] without allocation) binds the
//! resources and executes the list once for the four lanes.
//!
//! Control flow runs as a GPU (and the DSL's quad twins) runs it: both sides of an `if`
//! whose condition differs between lanes execute under an execution mask; stores and
//! `return`s affect only the lanes of the mask, and a lane that returned stays inactive
//! until the function ends. A called function runs on all four lanes, as the quad twins
//! call their callees, and the caller keeps the lanes it needs. Loops are masked the same
//! way (`break`, `continue`, `break if`). Derivatives are lane differences exactly as in
//! `dsl::lanes` (fine for plain `ddx`/`ddy`/`fwidth`, as llvmpipe). Textures are
//! sampled through [`crate::dsl::texture`], the GPU rules the CPU simulator uses, with
//! the coordinates rounded to f32; toon's textures have one level, so every level
//! choice (implicit, explicit, bias, gradient) reads level 0.
//!
//! # Rounding
//!
//! Each float operation is computed in f64 and its result rounded to the precision
//! (`x as f32`, or to the nearest binary16 with ties to even, ±inf past 65504 and IEEE
//! subnormals; see [`precision`](Precision)). Literals, inputs, uniform members and
//! texels are rounded when they enter. Transcendentals (`sin`, `pow`, `exp2`, ..) are
//! f64 `std` functions rounded once. Built-ins defined as formulas are expanded into
//! their elementary operations in the order of the DSL's CPU forms, each rounded:
//! `dot`, `length` (`sqrt(dot(v, v))`), `distance`, `normalize` (`v / length(v)`),
//! `mix` (`a * (1 - t) + b * t`), `smoothstep`, `cross`, `reflect`, `clamp`, matrix
//! products (column by column), and float `%` (`x - y * trunc(x / y)`, WGSL's
//! definition). At [`Precision::F32`] the emulator therefore computes `+ - * / sqrt`
//! bit for bit as the quad twins do (binary32 is correctly rounded from f64 for these),
//! and differs only where the DSL uses its own polynomials (`pow`, `exp2`, `log2`, within
//! 0.54 ULP) or libm (`sin`, `cos`), or rounds twice (`inverse_sqrt` is `1 / sqrt(x)` on
//! the CPU, one rounding here). Integers are exact, with WGSL's wrapping and division
//! rules.
//!
//! Where real hardware differs: GPU f32 division, square roots and transcendentals are
//! not correctly rounded (see `docs/dsl.md`), and f16 ALUs are allowed larger errors
//! still (no f16 transcendental is correctly rounded on common GPUs; some flush f16
//! subnormals to zero); a GPU may fuse a multiply and an add into one rounding, or
//! evaluate `length` through an inverse square root; the emulator never fuses and
//! always rounds correctly, so it shows the precision's own rounding, not a driver's.
//! GPUs may also filter f16 texture reads in lower precision than `dsl::texture`.
//!
//! # The `mediump` model
//!
//! [`Precision::Mediump`] rounds what the GLSL ES fragment stage written with
//! `--glsl-precision mediump` declares `mediump` (`export::glsl`: every function and
//! `main` default to `mediump`, the functions given to [`Emulator::with_highp_functions`] (the toon program's
//! `HIGHP_FUNCTIONS`) are bracketed by
//! `precision highp float;`, and every declaration shared with the vertex stage stays
//! `highp`), following GLSL ES 3.00 §4.5.2: an operation is evaluated at the highest
//! precision of its operands, literals take the precision of their consumer, and a
//! value stored into a declaration takes the declaration's precision. Concretely, a
//! binary32 value becomes binary16 where it is
//!
//! - the result of an operation of which some operand is `mediump` and none `highp`;
//! - stored into a variable declared in a `mediump` function: its parameters, `let
//!   mut` locals, its return value, and the temporaries naga's GLSL writer introduces:
//!   every named `let`, every load, texture sample, derivative and call result, and
//!   every expression used twice (`Expression::bake_ref_count`, mirrored exactly).
//!
//! It stays binary32 in the `highp` functions, in operations with a `highp` operand
//! that are written inline (a varying read as `v.normal` is a member of the `highp`
//! input struct), in struct members (toon's structs are declared `highp`), in texels
//! as they come back from the `highp` samplers, and in the stage outputs. One
//! consequence of the writer's temporaries: a uniform member is loaded into a
//! temporary of the function reading it, so in `main` uniform values are rounded to
//! binary16 before use — also those `main` passes on to the `highp` halftone functions
//! (the pattern angle and repeat rate). A vertex entry point runs at binary32
//! throughout (the vertex stage is `highp`). Integers are not narrowed (GLSL's
//! `mediump int` is at least 16 bits; toon's programs use none).

mod compile;
mod error;
mod precision;
mod program;
mod run;
mod value;

pub use error::EmulateError;
pub use precision::Precision;
pub use run::Scratch;
pub use value::{Bindings, Quad, ResourceSlot, Value, MAX_BINDINGS};

use compile::{Compiled, Shape};

/// One function of a module compiled for one precision, ready to run on quads.
///
/// `Emulator` holds no bindings and no working memory, so one can serve many threads
/// (it is `Sync`); each run brings its [`Bindings`] and, for [`Emulator::run_flat`], its
/// [`Scratch`].
#[derive(Clone, Debug)]
pub struct Emulator {
    compiled: Compiled,
    precision: Precision,
}

impl Emulator {
    /// Compiles `function` of `module` (an entry point of that name, or else a function)
    /// at `precision`; under [`Precision::Mediump`] every function is `mediump`.
    pub fn new(
        module: &naga::Module,
        function: &str,
        precision: Precision,
    ) -> Result<Self, EmulateError> {
        Self::with_highp_functions(module, function, precision, &[])
    }

    /// [`Emulator::new`] with the functions to keep at `highp` under
    /// [`Precision::Mediump`], as the GLSL export keeps a pass's
    /// `PassModule::highp_functions` (the toon program's are
    /// `program::toon::HIGHP_FUNCTIONS`).
    pub fn with_highp_functions(
        module: &naga::Module,
        function: &str,
        precision: Precision,
        highp_functions: &[&str],
    ) -> Result<Self, EmulateError> {
        let highp: Vec<String> = highp_functions.iter().map(|s| s.to_string()).collect();
        let compiled = compile::compile(module, function, precision, &highp)?;
        Ok(Emulator {
            compiled,
            precision,
        })
    }

    /// The precision it computes in.
    pub fn precision(&self) -> Precision {
        self.precision
    }

    /// The function it runs.
    pub fn function(&self) -> &str {
        &self.compiled.program.function
    }

    /// Scalar components of the arguments in all: the length of `run_flat`'s `inputs`.
    pub fn input_len(&self) -> usize {
        self.compiled.program.inputs.len()
    }

    /// Scalar components of the result: the length of `run_flat`'s `outputs`.
    pub fn output_len(&self) -> usize {
        self.compiled.program.outputs.len()
    }

    /// Runs one quad. `args` holds a value for each parameter that is not a texture or
    /// sampler, in order (those are bound: [`Bindings::texture_argument`]); the result
    /// is `None` for a function without one.
    pub fn run_quad(
        &self,
        bindings: &Bindings<'_>,
        args: &[Value],
    ) -> Result<Option<Value>, EmulateError> {
        let params: Vec<_> = self
            .compiled
            .params
            .iter()
            .filter_map(|p| p.shape.as_ref().map(|s| (p.name.as_str(), s)))
            .collect();
        let error = |message: String| EmulateError::Arguments {
            function: self.function().to_owned(),
            message,
        };
        if args.len() != params.len() {
            return Err(error(format!(
                "{} arguments given for the {} value parameters ({})",
                args.len(),
                params.len(),
                params.iter().map(|p| p.0).collect::<Vec<_>>().join(", ")
            )));
        }
        let mut inputs = Vec::with_capacity(self.input_len());
        for (value, (name, shape)) in args.iter().zip(&params) {
            if !fits(shape, value) {
                return Err(error(format!(
                    "the argument for `{name}` is not shaped like its type ({shape:?})"
                )));
            }
            value.flatten_into(&mut inputs);
        }
        let mut outputs = vec![[0.0; 4]; self.output_len()];
        self.run_flat(&mut Scratch::new(), bindings, &inputs, &mut outputs)?;
        Ok(self
            .compiled
            .result
            .as_ref()
            .map(|s| unflatten(s, &mut outputs.into_iter())))
    }

    /// Runs one quad from and into flat component lists (every argument's scalar
    /// components in memory order, see [`Value::components`]) with reused working
    /// memory: the form for millions of quads.
    pub fn run_flat(
        &self,
        scratch: &mut Scratch,
        bindings: &Bindings<'_>,
        inputs: &[Quad],
        outputs: &mut [Quad],
    ) -> Result<(), EmulateError> {
        if inputs.len() != self.input_len() || outputs.len() != self.output_len() {
            return Err(EmulateError::Arguments {
                function: self.function().to_owned(),
                message: format!(
                    "{} input and {} output components given where the function has {} and {}",
                    inputs.len(),
                    outputs.len(),
                    self.input_len(),
                    self.output_len()
                ),
            });
        }
        run::run(&self.compiled.program, scratch, bindings, inputs, outputs)
    }

    /// Operations in the compiled program (a measure of its cost).
    pub fn op_count(&self) -> usize {
        self.compiled.program.ops.len()
    }
}

fn fits(shape: &Shape, value: &Value) -> bool {
    match (shape, value) {
        (Shape::Scalar, Value::Scalar(_)) => true,
        (Shape::Vector(n), Value::Vector(v)) => v.len() == *n,
        (Shape::Matrix { columns, rows }, Value::Matrix(m)) => {
            m.len() == *columns && m.iter().all(|c| c.len() == *rows)
        }
        (Shape::Struct(members), Value::Struct(values)) => {
            members.len() == values.len() && members.iter().zip(values).all(|(s, v)| fits(s, v))
        }
        _ => false,
    }
}

fn unflatten(shape: &Shape, components: &mut impl Iterator<Item = Quad>) -> Value {
    let mut next = || components.next().unwrap_or([0.0; 4]);
    match shape {
        Shape::Scalar => Value::Scalar(next()),
        Shape::Vector(n) => Value::Vector((0..*n).map(|_| next()).collect()),
        Shape::Matrix { columns, rows } => Value::Matrix(
            (0..*columns)
                .map(|_| (0..*rows).map(|_| next()).collect())
                .collect(),
        ),
        Shape::Struct(members) => {
            Value::Struct(members.iter().map(|m| unflatten(m, components)).collect())
        }
    }
}
