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
//! [`Emulator::new`] compiles one function of a module for one [`Precision`];
//! [`Emulator::run_quad`] runs it on one quad, [`Emulator::run_flat`] on flat component
//! lists without allocating. A module that does not validate, a missing function, an
//! IR construct the emulator does not implement, arguments or bindings that do not fit:
//! each is an [`EmulateError`], never a panic. A quad runs as a GPU runs it: both sides
//! of a divergent branch under an execution mask, derivatives as lane differences.
//!
//! Each float operation is computed in f64 and its result rounded to the precision:
//! - [`Precision::F64`]: not rounded, the accuracy reference;
//! - [`Precision::F32`]: to binary32, what a GPU computes at `highp`, correctly rounded;
//! - [`Precision::F16`]: to binary16, a GPU that runs the whole stage in half precision;
//! - [`Precision::Mediump`]: binary16 where the GLSL ES files written with
//!   `--glsl-precision mediump` compute in `mediump`, binary32 in the functions kept
//!   `highp` ([`Emulator::with_highp_functions`]).
//!
//! How a function runs, where each rounding happens (the `mediump` model included) and
//! where real hardware differs are in `docs/numerics.md`, "The IR emulator".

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
