//! naga IR → [`Program`]: one function with its callees inlined, every float result
//! given its rounding for the chosen [`Precision`].
//!
//! Types come from naga's validator (`ModuleInfo`), so the emulator sees exactly the
//! types the back ends see. Each expression becomes a list of registers, one per scalar
//! component; only arithmetic, loads, samples and stores produce operations.
//!
//! For [`Precision::Mediump`], each value also has a precision class, assigned as the
//! GLSL ES file written by `export::glsl` declares it (`docs/numerics.md`, "The IR emulator").

use std::collections::HashMap;

use naga::valid::{FunctionInfo, ModuleInfo};
use naga::{
    AddressSpace, BinaryOperator as Bo, Block, Expression, Function, Handle, ImageClass,
    ImageDimension, Literal, MathFunction as Mf, Module, RelationalFunction, SampleLevel, Scalar,
    ScalarKind, ShaderStage, Statement, TypeInner, UnaryOperator,
};

use super::error::EmulateError;
use super::precision::{Precision, Rounding};
use super::program::{
    Cmp, Conv, Deriv, Op, Program, Reg, ResourceKind, UniformScalar, F1, F2, I1, I2, NONE,
};
use super::value::ResourceSlot;

/// The shape of a parameter or result, for turning [`Value`](super::Value)s into
/// registers and back.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum Shape {
    Scalar,
    Vector(usize),
    Matrix { columns: usize, rows: usize },
    Struct(Vec<Shape>),
}

impl Shape {
    /// Scalar components in all.
    pub(crate) fn count(&self) -> usize {
        match self {
            Shape::Scalar => 1,
            Shape::Vector(n) => *n,
            Shape::Matrix { columns, rows } => columns * rows,
            Shape::Struct(members) => members.iter().map(Shape::count).sum(),
        }
    }
}

/// One parameter of the function run.
#[derive(Clone, Debug)]
pub(crate) struct Param {
    pub(crate) name: String,
    /// `None` for a texture or sampler parameter (bound, not passed).
    pub(crate) shape: Option<Shape>,
}

/// A compiled function with its signature.
#[derive(Clone, Debug)]
pub(crate) struct Compiled {
    pub(crate) program: Program,
    pub(crate) params: Vec<Param>,
    pub(crate) result: Option<Shape>,
}

/// A value's precision in the GLSL ES `mediump` model: literals and constants have none
/// (they take their consumer's), values declared `highp` or computed from one are high,
/// values declared in a `mediump` function (its parameters, locals and temporaries) are
/// medium. Ordered so that an operation's class is the largest of its operands'.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
enum Class {
    Const,
    Medium,
    High,
}

/// What an expression is at compile time.
#[derive(Clone, Debug)]
enum CVal {
    /// A value: one register per scalar component.
    Value { regs: Vec<Reg>, class: Class },
    /// A pointer into a local variable: the registers of the pointee.
    Local { regs: Vec<Reg>, class: Class },
    /// A pointer into a uniform block.
    Uniform {
        resource: u16,
        offset: u32,
        ty: TypeInner,
    },
    /// A texture or sampler.
    Resource(u16),
}

/// One inlined function being compiled.
struct Frame<'a> {
    func: &'a Function,
    info: &'a FunctionInfo,
    name: String,
    args: Vec<CVal>,
    exprs: Vec<Option<CVal>>,
    locals: Vec<Vec<Reg>>,
    /// The precision its declarations get.
    class: Class,
    /// The mask register its returns go to.
    exit: u32,
    /// Where its `return` stores the result.
    result: Option<Vec<Reg>>,
    /// Mask registers of the enclosing loops (break; continue is the next one).
    loops: Vec<u32>,
    /// The entry point itself: its result goes to the stage outputs, not a temporary.
    entry: bool,
}

impl Frame<'_> {
    fn kill(&self) -> [u32; 3] {
        match self.loops.last() {
            Some(&lp) => [self.exit, lp, lp + 1],
            None => [self.exit, NONE, NONE],
        }
    }
}

struct Builder<'m> {
    module: &'m Module,
    info: &'m ModuleInfo,
    precision: Precision,
    /// Whether the `mediump` model applies: a fragment stage (or one of its functions)
    /// run at [`Precision::Mediump`]; a vertex stage is `highp` throughout.
    medium_stage: bool,
    highp: &'m [String],
    ops: Vec<Op>,
    registers: u32,
    constants: Vec<(Reg, [f64; 4])>,
    constant_regs: HashMap<u64, Reg>,
    picks: Vec<Reg>,
    resources: Vec<(ResourceSlot, ResourceKind)>,
    masks: u32,
}

type Result<T> = std::result::Result<T, EmulateError>;

fn unsupported(function: &str, construct: impl Into<String>) -> EmulateError {
    EmulateError::Unsupported {
        function: function.to_owned(),
        construct: construct.into(),
    }
}

/// Scalar components of a type, in memory order.
fn scalars(
    module: &Module,
    inner: &TypeInner,
    out: &mut Vec<Scalar>,
) -> std::result::Result<(), String> {
    match *inner {
        TypeInner::Scalar(s) => out.push(s),
        TypeInner::Vector { size, scalar } => {
            out.extend(std::iter::repeat_n(scalar, size as usize))
        }
        TypeInner::Matrix {
            columns,
            rows,
            scalar,
        } => out.extend(std::iter::repeat_n(
            scalar,
            columns as usize * rows as usize,
        )),
        TypeInner::Struct { ref members, .. } => {
            for m in members {
                scalars(module, &module.types[m.ty].inner, out)?;
            }
        }
        TypeInner::Array { .. } => return Err("array types".to_owned()),
        TypeInner::Atomic(_) => return Err("atomic types".to_owned()),
        ref other => return Err(format!("values of type {other:?}")),
    }
    Ok(())
}

fn shape(module: &Module, inner: &TypeInner) -> std::result::Result<Shape, String> {
    Ok(match *inner {
        TypeInner::Scalar(_) => Shape::Scalar,
        TypeInner::Vector { size, .. } => Shape::Vector(size as usize),
        TypeInner::Matrix { columns, rows, .. } => Shape::Matrix {
            columns: columns as usize,
            rows: rows as usize,
        },
        TypeInner::Struct { ref members, .. } => Shape::Struct(
            members
                .iter()
                .map(|m| shape(module, &module.types[m.ty].inner))
                .collect::<std::result::Result<_, _>>()?,
        ),
        TypeInner::Array { .. } => return Err("array types".to_owned()),
        ref other => return Err(format!("values of type {other:?}")),
    })
}

/// The type a pointer type points to.
fn pointee(module: &Module, inner: &TypeInner) -> Option<TypeInner> {
    match *inner {
        TypeInner::Pointer { base, .. } => Some(module.types[base].inner.clone()),
        TypeInner::ValuePointer {
            size: Some(size),
            scalar,
            ..
        } => Some(TypeInner::Vector { size, scalar }),
        TypeInner::ValuePointer {
            size: None, scalar, ..
        } => Some(TypeInner::Scalar(scalar)),
        _ => None,
    }
}

/// The stride between matrix columns in a uniform block (WGSL: a column is aligned as
/// a vector of `rows` components, so 3 rows take 4 slots).
fn column_stride(rows: naga::VectorSize, scalar: Scalar) -> u32 {
    let slots = if rows == naga::VectorSize::Bi { 2 } else { 4 };
    slots * u32::from(scalar.width)
}

fn is_float(s: Scalar) -> bool {
    matches!(s.kind, ScalarKind::Float | ScalarKind::AbstractFloat)
}

/// Compiles `function` (an entry point, or else a function, of that name).
pub(crate) fn compile(
    module: &Module,
    function: &str,
    precision: Precision,
    highp: &[String],
) -> Result<Compiled> {
    let info = crate::ir::validate(module, naga::valid::Capabilities::all()).map_err(|e| {
        EmulateError::Invalid {
            message: crate::ir::describe_validation_error(&e),
        }
    })?;
    let entry = module
        .entry_points
        .iter()
        .enumerate()
        .find(|(_, e)| e.name == function);
    let (func, finfo, stage) = match entry {
        Some((i, e)) => (&e.function, info.get_entry_point(i), Some(e.stage)),
        None => match module
            .functions
            .iter()
            .find(|(_, f)| f.name.as_deref() == Some(function))
        {
            Some((h, f)) => (f, &info[h], None),
            None => {
                let available: Vec<&str> = module
                    .entry_points
                    .iter()
                    .map(|e| e.name.as_str())
                    .chain(
                        module
                            .functions
                            .iter()
                            .filter_map(|(_, f)| f.name.as_deref()),
                    )
                    .collect();
                return Err(EmulateError::NotFound {
                    name: function.to_owned(),
                    available: available.join(", "),
                });
            }
        },
    };
    let medium_stage =
        precision == Precision::Mediump && matches!(stage, None | Some(ShaderStage::Fragment));
    let mut b = Builder {
        module,
        info: &info,
        precision,
        medium_stage,
        highp,
        ops: Vec::new(),
        registers: 0,
        constants: Vec::new(),
        constant_regs: HashMap::new(),
        picks: Vec::new(),
        resources: Vec::new(),
        masks: 0,
    };
    // The function's own declarations (an entry point's are those of GLSL's `main`).
    let body_class = b.function_class(function);
    let class = if stage.is_some() {
        // Entry-point inputs are the stage's `in` variables and structs, declared highp.
        Class::High
    } else {
        body_class
    };
    let mut inputs = Vec::new();
    let mut args = Vec::new();
    let mut params = Vec::new();
    for (i, arg) in func.arguments.iter().enumerate() {
        let name = arg.name.clone().unwrap_or_else(|| format!("argument {i}"));
        let inner = &module.types[arg.ty].inner;
        let resource = match *inner {
            TypeInner::Image { .. } => Some(ResourceKind::Texture),
            TypeInner::Sampler { .. } => Some(ResourceKind::Sampler),
            _ => None,
        };
        if let Some(kind) = resource {
            let r = b.resource(ResourceSlot::Argument(i as u32), kind, function)?;
            args.push(CVal::Resource(r));
            params.push(Param { name, shape: None });
            continue;
        }
        let param_shape = shape(module, inner)
            .map_err(|c| unsupported(function, format!("a parameter with {c}")))?;
        let mut kinds = Vec::new();
        scalars(module, inner, &mut kinds).map_err(|c| unsupported(function, c))?;
        let regs: Vec<Reg> = kinds.iter().map(|_| b.reg()).collect();
        inputs.extend_from_slice(&regs);
        // Inputs enter at the precision of the parameter that receives them.
        for (&reg, &s) in regs.iter().zip(&kinds) {
            let r = b.rounding(s, class);
            if is_float(s) && r != Rounding::Exact {
                b.ops.push(Op::Round {
                    dst: reg,
                    src: reg,
                    r,
                });
            }
        }
        args.push(CVal::Value { regs, class });
        params.push(Param {
            name,
            shape: Some(param_shape),
        });
    }
    let (outputs, result) = match &func.result {
        Some(r) => {
            let inner = &module.types[r.ty].inner;
            let s = shape(module, inner)
                .map_err(|c| unsupported(function, format!("a result with {c}")))?;
            let regs: Vec<Reg> = (0..s.count()).map(|_| b.reg()).collect();
            (regs, Some(s))
        }
        None => (Vec::new(), None),
    };
    let zero = b.constant(0.0);
    for &reg in &outputs {
        b.ops.push(Op::Copy {
            dst: reg,
            src: zero,
        });
    }
    let exit = b.new_masks(1);
    b.body(
        func,
        finfo,
        function.to_owned(),
        args,
        body_class,
        exit,
        Some(outputs.clone()).filter(|_| func.result.is_some()),
        true,
    )?;
    Ok(Compiled {
        program: Program {
            ops: b.ops,
            registers: b.registers as usize,
            constants: b.constants,
            inputs,
            outputs,
            picks: b.picks,
            resources: b.resources,
            masks: b.masks as usize,
            function: function.to_owned(),
        },
        params,
        result,
    })
}

impl<'m> Builder<'m> {
    fn reg(&mut self) -> Reg {
        self.registers += 1;
        self.registers - 1
    }

    fn new_masks(&mut self, n: u32) -> u32 {
        self.masks += n;
        self.masks - n
    }

    fn push(&mut self, op: Op) -> u32 {
        self.ops.push(op);
        self.ops.len() as u32 - 1
    }

    /// A register holding `value` in every lane (shared between equal constants).
    fn constant(&mut self, value: f64) -> Reg {
        if let Some(&r) = self.constant_regs.get(&value.to_bits()) {
            return r;
        }
        let r = self.reg();
        self.constants.push((r, [value; 4]));
        self.constant_regs.insert(value.to_bits(), r);
        r
    }

    /// The precision class of a function's declarations.
    fn function_class(&self, name: &str) -> Class {
        if !self.medium_stage || self.highp.iter().any(|h| h == name) {
            Class::High
        } else {
            Class::Medium
        }
    }

    /// The rounding of a result of scalar type `s` and class `class`.
    fn rounding(&self, s: Scalar, class: Class) -> Rounding {
        if !is_float(s) {
            return Rounding::Exact;
        }
        let declared = match s.width {
            2 => Rounding::F16,
            4 => Rounding::F32,
            _ => Rounding::Exact,
        };
        match self.precision {
            Precision::F64 => Rounding::Exact,
            Precision::F32 => declared,
            Precision::F16 => Rounding::F16,
            Precision::Mediump if s.width == 4 && class == Class::Medium => Rounding::F16,
            Precision::Mediump => declared,
        }
    }

    fn resource(&mut self, slot: ResourceSlot, kind: ResourceKind, function: &str) -> Result<u16> {
        if let Some(i) = self.resources.iter().position(|(s, _)| *s == slot) {
            let existing = &mut self.resources[i].1;
            match (existing, kind) {
                (ResourceKind::Uniform { size }, ResourceKind::Uniform { size: more }) => {
                    *size = (*size).max(more);
                }
                (a, b) if *a == b => {}
                _ => {
                    return Err(unsupported(
                        function,
                        format!("{slot} used as two kinds of resource"),
                    ))
                }
            }
            return Ok(i as u16);
        }
        self.resources.push((slot, kind));
        Ok(self.resources.len() as u16 - 1)
    }

    /// Converts `regs` (of type `inner`, class `from`) to a declaration of class `to`:
    /// under the `mediump` model a value stored into a `mediump` declaration is rounded
    /// to binary16. Struct members keep the precision of the struct's declaration
    /// (toon's structs are declared `highp`), so structs pass unchanged.
    fn coerce(&mut self, regs: Vec<Reg>, inner: &TypeInner, from: Class, to: Class) -> Vec<Reg> {
        if !self.medium_stage || to != Class::Medium || from == Class::Medium {
            return regs;
        }
        let mut kinds = Vec::new();
        if matches!(inner, TypeInner::Struct { .. })
            || scalars(self.module, inner, &mut kinds).is_err()
        {
            return regs;
        }
        regs.into_iter()
            .zip(kinds)
            .map(|(src, s)| {
                if is_float(s) && s.width == 4 {
                    let dst = self.reg();
                    self.ops.push(Op::Round {
                        dst,
                        src,
                        r: Rounding::F16,
                    });
                    dst
                } else {
                    src
                }
            })
            .collect()
    }

    #[allow(
        clippy::too_many_arguments,
        reason = "one inlined call's whole context"
    )]
    fn body(
        &mut self,
        func: &'m Function,
        info: &'m FunctionInfo,
        name: String,
        args: Vec<CVal>,
        class: Class,
        exit: u32,
        result: Option<Vec<Reg>>,
        entry: bool,
    ) -> Result<()> {
        let mut fr = Frame {
            func,
            info,
            name,
            args,
            exprs: vec![None; func.expressions.len()],
            locals: Vec::with_capacity(func.local_variables.len()),
            class,
            exit,
            result,
            loops: Vec::new(),
            entry,
        };
        // Locals start from their initializer or zero on every entry, so nothing of an
        // earlier quad (or call) shows through lanes a masked store skipped.
        let zero = self.constant(0.0);
        for (_, local) in func.local_variables.iter() {
            let inner = &self.module.types[local.ty].inner;
            let mut kinds = Vec::new();
            scalars(self.module, inner, &mut kinds)
                .map_err(|c| unsupported(&fr.name, format!("a local variable with {c}")))?;
            let regs: Vec<Reg> = kinds.iter().map(|_| self.reg()).collect();
            let init = match local.init {
                Some(init) => {
                    let (values, from) = self.value(&mut fr, init)?;
                    self.coerce(values, inner, from, class)
                }
                None => vec![zero; regs.len()],
            };
            for (&dst, src) in regs.iter().zip(init) {
                self.ops.push(Op::Copy { dst, src });
            }
            fr.locals.push(regs);
        }
        self.block(&mut fr, &func.body)
    }

    fn block(&mut self, fr: &mut Frame<'m>, block: &'m Block) -> Result<()> {
        for statement in block.iter() {
            self.statement(fr, statement)?;
        }
        Ok(())
    }

    fn statement(&mut self, fr: &mut Frame<'m>, statement: &'m Statement) -> Result<()> {
        match *statement {
            Statement::Emit(ref range) => {
                for h in range.clone() {
                    let v = self.expression(fr, h)?;
                    let v = self.bake(fr, h, v);
                    fr.exprs[h.index()] = Some(v);
                }
            }
            Statement::Block(ref block) => self.block(fr, block)?,
            Statement::If {
                condition,
                ref accept,
                ref reject,
            } => {
                let cond = self.scalar(fr, condition)?;
                let begin = self.push(Op::IfBegin { cond, else_at: 0 });
                self.block(fr, accept)?;
                let kill = fr.kill();
                let otherwise = self.push(Op::Else {
                    cond,
                    end_at: 0,
                    kill,
                });
                self.block(fr, reject)?;
                let end = self.push(Op::IfEnd { kill });
                if let Op::IfBegin { else_at, .. } = &mut self.ops[begin as usize] {
                    *else_at = otherwise;
                }
                if let Op::Else { end_at, .. } = &mut self.ops[otherwise as usize] {
                    *end_at = end;
                }
            }
            Statement::Loop {
                ref body,
                ref continuing,
                break_if,
            } => {
                let lp = self.new_masks(2);
                self.push(Op::LoopBegin { lp });
                let top = self.push(Op::LoopTop { end_at: 0 });
                fr.loops.push(lp);
                self.block(fr, body)?;
                self.push(Op::Continuing { lp, frame: fr.exit });
                self.block(fr, continuing)?;
                if let Some(c) = break_if {
                    let cond = self.scalar(fr, c)?;
                    self.push(Op::BreakIf { lp, cond });
                }
                self.push(Op::LoopBack {
                    top_at: top,
                    lp,
                    frame: fr.exit,
                });
                fr.loops.pop();
                let end = self.push(Op::LoopEnd { frame: fr.exit });
                if let Op::LoopTop { end_at } = &mut self.ops[top as usize] {
                    *end_at = end;
                }
            }
            Statement::Break => {
                let lp = *fr
                    .loops
                    .last()
                    .ok_or_else(|| unsupported(&fr.name, "`break` outside a loop"))?;
                self.push(Op::Break { lp });
            }
            Statement::Continue => {
                let lp = *fr
                    .loops
                    .last()
                    .ok_or_else(|| unsupported(&fr.name, "`continue` outside a loop"))?;
                self.push(Op::Continue { lp });
            }
            Statement::Return { value } => {
                if let (Some(value), Some(result)) = (value, fr.result.clone()) {
                    let (regs, class) = self.value(fr, value)?;
                    let regs = if fr.entry {
                        // Stage outputs are declared highp.
                        regs
                    } else {
                        let inner = self.type_of(fr, value);
                        self.coerce(regs, &inner, class, fr.class)
                    };
                    for (&dst, src) in result.iter().zip(regs) {
                        self.ops.push(Op::Store { dst, src });
                    }
                }
                self.push(Op::Return { frame: fr.exit });
            }
            Statement::Store { pointer, value } => {
                let place = self.expr(fr, pointer)?;
                let CVal::Local { regs: dst, class } = place else {
                    return Err(unsupported(
                        &fr.name,
                        "a store to anything but a local variable",
                    ));
                };
                let (src, from) = self.value(fr, value)?;
                let inner = self.type_of(fr, value);
                let src = self.coerce(src, &inner, from, class);
                for (dst, src) in dst.into_iter().zip(src) {
                    self.ops.push(Op::Store { dst, src });
                }
            }
            Statement::Call {
                function,
                ref arguments,
                result,
            } => self.call(fr, function, arguments, result)?,
            Statement::Kill => return Err(unsupported(&fr.name, "`discard`")),
            Statement::Switch { .. } => return Err(unsupported(&fr.name, "a `switch` statement")),
            ref other => {
                let name = format!("{other:?}");
                let name = name
                    .split([' ', '(', '{'])
                    .next()
                    .unwrap_or("this")
                    .to_owned();
                return Err(unsupported(&fr.name, format!("the `{name}` statement")));
            }
        }
        Ok(())
    }

    fn call(
        &mut self,
        fr: &mut Frame<'m>,
        function: Handle<Function>,
        arguments: &[Handle<Expression>],
        result: Option<Handle<Expression>>,
    ) -> Result<()> {
        let module = self.module;
        let callee = &module.functions[function];
        let info = &self.info[function];
        let name = callee
            .name
            .clone()
            .unwrap_or_else(|| format!("function {}", function.index()));
        let class = self.function_class(&name);
        let mut args = Vec::with_capacity(arguments.len());
        for (&a, param) in arguments.iter().zip(&callee.arguments) {
            match self.expr(fr, a)? {
                CVal::Value { regs, class: from } => {
                    let inner = &module.types[param.ty].inner;
                    let regs = self.coerce(regs, inner, from, class);
                    args.push(CVal::Value { regs, class });
                }
                CVal::Resource(r) => args.push(CVal::Resource(r)),
                _ => {
                    return Err(unsupported(
                        &fr.name,
                        format!("a pointer argument to `{name}`"),
                    ))
                }
            }
        }
        let result_regs = match &callee.result {
            Some(r) => {
                let mut kinds = Vec::new();
                scalars(module, &module.types[r.ty].inner, &mut kinds)
                    .map_err(|c| unsupported(&name, format!("a result with {c}")))?;
                Some(kinds.iter().map(|_| self.reg()).collect::<Vec<_>>())
            }
            None => None,
        };
        let exit = self.new_masks(1);
        self.push(Op::CallBegin { frame: exit });
        let zero = self.constant(0.0);
        for &dst in result_regs.iter().flatten() {
            self.ops.push(Op::Copy { dst, src: zero });
        }
        self.body(
            callee,
            info,
            name,
            args,
            class,
            exit,
            result_regs.clone(),
            false,
        )?;
        self.push(Op::CallEnd);
        if let (Some(h), Some(regs), Some(r)) = (result, result_regs, &callee.result) {
            // The caller keeps the result in a temporary of its own precision.
            let regs = self.coerce(regs, &module.types[r.ty].inner, class, fr.class);
            fr.exprs[h.index()] = Some(CVal::Value {
                regs,
                class: fr.class,
            });
        }
        Ok(())
    }

    /// The `mediump` model's temporaries: where naga's GLSL writer stores an emitted
    /// expression in a variable (it is named, or referenced at least as often as
    /// `Expression::bake_ref_count` says: every load, sample and derivative, and
    /// whatever is used twice), the variable is declared in the function, so the value
    /// takes the function's precision.
    fn bake(&mut self, fr: &Frame<'m>, h: Handle<Expression>, v: CVal) -> CVal {
        let CVal::Value { regs, class } = v else {
            return v;
        };
        if !self.medium_stage {
            return CVal::Value { regs, class };
        }
        let named = fr.func.named_expressions.contains_key(&h);
        let baked = named || fr.info[h].ref_count >= fr.func.expressions[h].bake_ref_count();
        if !baked {
            return CVal::Value { regs, class };
        }
        let inner = self.type_of(fr, h);
        if matches!(inner, TypeInner::Struct { .. }) {
            return CVal::Value { regs, class };
        }
        let regs = self.coerce(regs, &inner, class, fr.class);
        CVal::Value {
            regs,
            class: fr.class,
        }
    }

    fn type_of(&self, fr: &Frame<'m>, h: Handle<Expression>) -> TypeInner {
        fr.info[h].ty.inner_with(&self.module.types).clone()
    }

    fn scalar_of(&self, fr: &Frame<'m>, h: Handle<Expression>) -> Scalar {
        self.type_of(fr, h).scalar().unwrap_or(Scalar::F32)
    }

    /// An expression's compile-time form, compiling it now if it has none yet (only
    /// expressions that need no `Emit` should get here before their `Emit`).
    fn expr(&mut self, fr: &mut Frame<'m>, h: Handle<Expression>) -> Result<CVal> {
        if let Some(v) = &fr.exprs[h.index()] {
            return Ok(v.clone());
        }
        if let Expression::CallResult(_) = fr.func.expressions[h] {
            return Err(unsupported(&fr.name, "a call result used before its call"));
        }
        let v = self.expression(fr, h)?;
        fr.exprs[h.index()] = Some(v.clone());
        Ok(v)
    }

    /// An expression that must be a value.
    fn value(&mut self, fr: &mut Frame<'m>, h: Handle<Expression>) -> Result<(Vec<Reg>, Class)> {
        match self.expr(fr, h)? {
            CVal::Value { regs, class } => Ok((regs, class)),
            _ => Err(unsupported(
                &fr.name,
                "a pointer or resource used as a value",
            )),
        }
    }

    /// A scalar value's register.
    fn scalar(&mut self, fr: &mut Frame<'m>, h: Handle<Expression>) -> Result<Reg> {
        let (regs, _) = self.value(fr, h)?;
        match regs.as_slice() {
            [r] => Ok(*r),
            _ => Err(unsupported(
                &fr.name,
                "a vector where a scalar was expected",
            )),
        }
    }

    /// Operands for one operation: their registers converted to the operation's
    /// class (the largest of theirs), and that class.
    fn operands(
        &mut self,
        fr: &mut Frame<'m>,
        hs: &[Handle<Expression>],
    ) -> Result<(Vec<Vec<Reg>>, Class)> {
        let mut values = Vec::with_capacity(hs.len());
        let mut class = Class::Const;
        for &h in hs {
            let (regs, c) = self.value(fr, h)?;
            class = class.max(c);
            values.push((regs, c, h));
        }
        let regs = values
            .into_iter()
            .map(|(regs, c, h)| {
                let inner = self.type_of(fr, h);
                self.coerce(regs, &inner, c, class)
            })
            .collect();
        Ok((regs, class))
    }

    fn f1(&mut self, f: F1, a: Reg, r: Rounding) -> Reg {
        let dst = self.reg();
        self.ops.push(Op::F1 { f, dst, a, r });
        dst
    }

    fn f2(&mut self, f: F2, a: Reg, b: Reg, r: Rounding) -> Reg {
        let dst = self.reg();
        self.ops.push(Op::F2 { f, dst, a, b, r });
        dst
    }

    fn i2(&mut self, f: I2, signed: bool, a: Reg, b: Reg) -> Reg {
        let dst = self.reg();
        self.ops.push(Op::I2 {
            f,
            signed,
            dst,
            a,
            b,
        });
        dst
    }

    fn cmp(&mut self, c: Cmp, a: Reg, b: Reg) -> Reg {
        let dst = self.reg();
        self.ops.push(Op::Cmp { c, dst, a, b });
        dst
    }

    fn convert(&mut self, to: Conv, src: Reg, r: Rounding) -> Reg {
        let dst = self.reg();
        self.ops.push(Op::Convert { to, dst, src, r });
        dst
    }

    /// `a.x * b.x + a.y * b.y + ..`, summed in component order, each step rounded (the
    /// order of the DSL's CPU form).
    fn dot(&mut self, a: &[Reg], b: &[Reg], float: bool, signed: bool, r: Rounding) -> Reg {
        let mul = |s: &mut Self, x, y| {
            if float {
                s.f2(F2::Mul, x, y, r)
            } else {
                s.i2(I2::Mul, signed, x, y)
            }
        };
        let mut sum = mul(self, a[0], b[0]);
        for i in 1..a.len() {
            let p = mul(self, a[i], b[i]);
            sum = if float {
                self.f2(F2::Add, sum, p, r)
            } else {
                self.i2(I2::Add, signed, sum, p)
            };
        }
        sum
    }

    /// `sqrt(dot(v, v))`, or `abs(v)` for a scalar.
    fn length(&mut self, v: &[Reg], r: Rounding) -> Reg {
        if v.len() == 1 {
            return self.f1(F1::Abs, v[0], r);
        }
        let d = self.dot(v, v, true, false, r);
        self.f1(F1::Sqrt, d, r)
    }

    fn expression(&mut self, fr: &mut Frame<'m>, h: Handle<Expression>) -> Result<CVal> {
        let module = self.module;
        let expression = &fr.func.expressions[h];
        let value = |regs, class| Ok(CVal::Value { regs, class });
        match *expression {
            Expression::Literal(literal) => {
                let (x, s) = match literal {
                    Literal::F64(x) => (x, Scalar::F64),
                    Literal::F32(x) => (f64::from(x), Scalar::F32),
                    Literal::F16(x) => (x.to_f64(), Scalar::F16),
                    Literal::U32(x) => (f64::from(x), Scalar::U32),
                    Literal::I32(x) => (f64::from(x), Scalar::I32),
                    Literal::Bool(x) => (f64::from(u8::from(x)), Scalar::BOOL),
                    Literal::AbstractFloat(x) => (x, Scalar::F32),
                    Literal::AbstractInt(x) => (x as f64, Scalar::I32),
                    other => return Err(unsupported(&fr.name, format!("the literal {other:?}"))),
                };
                let x = self.rounding(s, Class::Const).apply(x);
                value(vec![self.constant(x)], Class::Const)
            }
            Expression::Constant(c) => {
                let mut values = Vec::new();
                self.constant_value(&fr.name, module.constants[c].init, &mut values)?;
                let regs = values
                    .into_iter()
                    .map(|(x, s)| {
                        let x = self.rounding(s, Class::Const).apply(x);
                        self.constant(x)
                    })
                    .collect();
                value(regs, Class::Const)
            }
            Expression::ZeroValue(ty) => {
                let mut kinds = Vec::new();
                scalars(module, &module.types[ty].inner, &mut kinds)
                    .map_err(|c| unsupported(&fr.name, c))?;
                let zero = self.constant(0.0);
                value(vec![zero; kinds.len()], Class::Const)
            }
            Expression::Compose { ref components, .. } => {
                let (parts, class) = self.operands(fr, components)?;
                value(parts.concat(), class)
            }
            Expression::Splat { size, value: v } => {
                let (regs, class) = self.value(fr, v)?;
                value(vec![regs[0]; size as usize], class)
            }
            Expression::Swizzle {
                size,
                vector,
                pattern,
            } => {
                let (regs, class) = self.value(fr, vector)?;
                let picked = pattern[..size as usize]
                    .iter()
                    .map(|&c| regs.get(c as usize).copied())
                    .collect::<Option<Vec<_>>>()
                    .ok_or_else(|| unsupported(&fr.name, "a swizzle past the vector's end"))?;
                value(picked, class)
            }
            Expression::AccessIndex { base, index } => self.access(fr, base, index),
            Expression::Access { base, index } => {
                if let Some(i) = self.constant_index(fr, index) {
                    return self.access(fr, base, i);
                }
                let CVal::Value { regs, class } = self.expr(fr, base)? else {
                    return Err(unsupported(
                        &fr.name,
                        "a runtime index into a variable, uniform or resource",
                    ));
                };
                let inner = self.type_of(fr, base);
                let (elements, stride) = match inner {
                    TypeInner::Vector { size, .. } => (size as usize, 1),
                    TypeInner::Matrix { columns, rows, .. } => (columns as usize, rows as usize),
                    _ => return Err(unsupported(&fr.name, "a runtime index into this type")),
                };
                let index = self.scalar(fr, index)?;
                let mut out = Vec::with_capacity(stride);
                for j in 0..stride {
                    let table = self.picks.len() as u32;
                    self.picks
                        .extend((0..elements).map(|i| regs[i * stride + j]));
                    let dst = self.reg();
                    self.ops.push(Op::Pick {
                        dst,
                        index,
                        table,
                        len: elements as u32,
                    });
                    out.push(dst);
                }
                value(out, class)
            }
            Expression::FunctionArgument(i) => fr
                .args
                .get(i as usize)
                .cloned()
                .ok_or_else(|| unsupported(&fr.name, "a missing argument")),
            Expression::GlobalVariable(g) => {
                let global = &module.global_variables[g];
                let slot = match &global.binding {
                    Some(b) => ResourceSlot::Global {
                        group: b.group,
                        binding: b.binding,
                    },
                    None => {
                        return Err(unsupported(&fr.name, "a global variable without a binding"))
                    }
                };
                let inner = &module.types[global.ty].inner;
                match (global.space, inner) {
                    (AddressSpace::Uniform, _) => {
                        let resource =
                            self.resource(slot, ResourceKind::Uniform { size: 0 }, &fr.name)?;
                        Ok(CVal::Uniform {
                            resource,
                            offset: 0,
                            ty: inner.clone(),
                        })
                    }
                    (AddressSpace::Handle, TypeInner::Image { .. }) => Ok(CVal::Resource(
                        self.resource(slot, ResourceKind::Texture, &fr.name)?,
                    )),
                    (AddressSpace::Handle, TypeInner::Sampler { comparison: false }) => Ok(
                        CVal::Resource(self.resource(slot, ResourceKind::Sampler, &fr.name)?),
                    ),
                    (space, _) => Err(unsupported(
                        &fr.name,
                        format!("a global in the {space:?} address space"),
                    )),
                }
            }
            Expression::LocalVariable(l) => Ok(CVal::Local {
                regs: fr.locals[l.index()].clone(),
                class: fr.class,
            }),
            Expression::Load { pointer } => match self.expr(fr, pointer)? {
                CVal::Local { regs, class } => {
                    let out = regs
                        .into_iter()
                        .map(|src| {
                            let dst = self.reg();
                            self.ops.push(Op::Copy { dst, src });
                            dst
                        })
                        .collect();
                    value(out, class)
                }
                CVal::Uniform {
                    resource,
                    offset,
                    ty,
                } => {
                    let mut members = Vec::new();
                    self.uniform_components(&fr.name, &ty, offset, &mut members)?;
                    let mut out = Vec::with_capacity(members.len());
                    let mut end = 0;
                    for (offset, s) in members {
                        let scalar = match (s.kind, s.width) {
                            (ScalarKind::Float, 4) => UniformScalar::F32,
                            (ScalarKind::Float, 2) => UniformScalar::F16,
                            (ScalarKind::Sint, 4) => UniformScalar::I32,
                            (ScalarKind::Uint, 4) => UniformScalar::U32,
                            _ => {
                                return Err(unsupported(
                                    &fr.name,
                                    format!("a uniform member of type {s:?}"),
                                ))
                            }
                        };
                        end = end.max(offset + u32::from(s.width));
                        let dst = self.reg();
                        // Uniform blocks are declared highp.
                        let r = self.rounding(s, Class::High);
                        self.ops.push(Op::Uniform {
                            dst,
                            resource,
                            offset,
                            scalar,
                            r,
                        });
                        out.push(dst);
                    }
                    let slot = self.resources[resource as usize].0;
                    self.resource(slot, ResourceKind::Uniform { size: end }, &fr.name)?;
                    value(out, Class::High)
                }
                _ => Err(unsupported(&fr.name, "a load from a resource")),
            },
            Expression::ImageSample {
                image,
                sampler,
                gather,
                coordinate,
                array_index,
                offset,
                level,
                depth_ref,
                clamp_to_edge,
            } => {
                if gather.is_some()
                    || array_index.is_some()
                    || offset.is_some()
                    || depth_ref.is_some()
                    || clamp_to_edge
                {
                    return Err(unsupported(
                        &fr.name,
                        "texture gathers, arrays, offsets, depth comparisons and base-level clamps",
                    ));
                }
                match self.type_of(fr, image) {
                    TypeInner::Image {
                        dim: ImageDimension::D2,
                        arrayed: false,
                        class:
                            ImageClass::Sampled {
                                kind: ScalarKind::Float,
                                multi: false,
                            },
                    } => {}
                    _ => {
                        return Err(unsupported(
                            &fr.name,
                            "sampling anything but a 2D float texture",
                        ))
                    }
                }
                // toon's textures have one level, so every level choice (the
                // derivative-based one included) reads level 0.
                if let SampleLevel::Exact(l) | SampleLevel::Bias(l) = level {
                    self.value(fr, l)?;
                }
                let (CVal::Resource(texture), CVal::Resource(sampler)) =
                    (self.expr(fr, image)?, self.expr(fr, sampler)?)
                else {
                    return Err(unsupported(
                        &fr.name,
                        "a texture or sampler that is not a binding or parameter",
                    ));
                };
                let (coords, _) = self.value(fr, coordinate)?;
                let dst = [self.reg(), self.reg(), self.reg(), self.reg()];
                // The sampler is declared highp: texels come back at binary32.
                let r = self.rounding(Scalar::F32, Class::High);
                self.ops.push(Op::Sample {
                    dst,
                    texture,
                    sampler,
                    u: coords[0],
                    v: coords[1],
                    r,
                });
                value(dst.to_vec(), Class::High)
            }
            Expression::Unary { op, expr } => {
                let (regs, class) = self.value(fr, expr)?;
                let s = self.scalar_of(fr, expr);
                let r = self.rounding(s, class);
                let signed = s.kind == ScalarKind::Sint;
                let out = regs
                    .into_iter()
                    .map(|a| match (op, s.kind) {
                        (UnaryOperator::Negate, ScalarKind::Float) => self.f1(F1::Neg, a, r),
                        (UnaryOperator::Negate, _) => self.i1(I1::Neg, signed, a),
                        (UnaryOperator::LogicalNot, _)
                        | (UnaryOperator::BitwiseNot, ScalarKind::Bool) => {
                            self.i1(I1::LogicalNot, false, a)
                        }
                        (UnaryOperator::BitwiseNot, _) => self.i1(I1::BitNot, signed, a),
                    })
                    .collect();
                value(out, class)
            }
            Expression::Binary { op, left, right } => self.binary(fr, op, left, right),
            Expression::Select {
                condition,
                accept,
                reject,
            } => {
                let (cond, _) = self.value(fr, condition)?;
                let (ops, class) = self.operands(fr, &[accept, reject])?;
                let out = (0..ops[0].len())
                    .map(|i| {
                        let dst = self.reg();
                        self.ops.push(Op::Select {
                            dst,
                            cond: cond[i.min(cond.len() - 1)],
                            accept: ops[0][i],
                            reject: ops[1][i],
                        });
                        dst
                    })
                    .collect();
                value(out, class)
            }
            Expression::Derivative { axis, ctrl, expr } => {
                use naga::{DerivativeAxis as A, DerivativeControl as C};
                let (regs, class) = self.value(fr, expr)?;
                let r = self.rounding(self.scalar_of(fr, expr), class);
                // Plain derivatives are the fine ones, as the DSL's CPU forms and llvmpipe.
                let d = match (axis, ctrl) {
                    (A::X, C::Coarse) => Deriv::DxCoarse,
                    (A::X, _) => Deriv::DxFine,
                    (A::Y, C::Coarse) => Deriv::DyCoarse,
                    (A::Y, _) => Deriv::DyFine,
                    (A::Width, C::Coarse) => Deriv::WidthCoarse,
                    (A::Width, _) => Deriv::WidthFine,
                };
                let out = regs
                    .into_iter()
                    .map(|src| {
                        let dst = self.reg();
                        self.ops.push(Op::Deriv { d, dst, src, r });
                        dst
                    })
                    .collect();
                value(out, class)
            }
            Expression::Relational { fun, argument } => {
                let (regs, _) = self.value(fr, argument)?;
                let out = match fun {
                    RelationalFunction::All | RelationalFunction::Any => {
                        let f = if fun == RelationalFunction::All {
                            I2::And
                        } else {
                            I2::Or
                        };
                        let mut acc = regs[0];
                        for &r in &regs[1..] {
                            acc = self.i2(f, false, acc, r);
                        }
                        vec![acc]
                    }
                    RelationalFunction::IsNan | RelationalFunction::IsInf => {
                        let to = if fun == RelationalFunction::IsNan {
                            Conv::IsNan
                        } else {
                            Conv::IsInf
                        };
                        regs.into_iter()
                            .map(|a| self.convert(to, a, Rounding::Exact))
                            .collect()
                    }
                };
                value(out, Class::Const)
            }
            Expression::Math {
                fun,
                arg,
                arg1,
                arg2,
                arg3,
            } => self.math(fr, fun, [Some(arg), arg1, arg2, arg3]),
            Expression::As {
                expr,
                kind,
                convert,
            } => {
                let (regs, class) = self.value(fr, expr)?;
                let from = self.scalar_of(fr, expr);
                let to_scalar = Scalar {
                    kind,
                    width: convert.unwrap_or(from.width),
                };
                let r = self.rounding(to_scalar, class);
                let conv = match (from.kind, kind, convert) {
                    (ScalarKind::Float, ScalarKind::Float, Some(_)) => None,
                    (_, ScalarKind::Float, Some(_)) => Some(Conv::ToFloat),
                    (ScalarKind::Float, ScalarKind::Sint, Some(_)) => Some(Conv::FloatToI32),
                    (ScalarKind::Float, ScalarKind::Uint, Some(_)) => Some(Conv::FloatToU32),
                    (ScalarKind::Float, ScalarKind::Sint, None) if from.width == 4 => {
                        Some(Conv::F32BitsToI32)
                    }
                    (ScalarKind::Float, ScalarKind::Uint, None) if from.width == 4 => {
                        Some(Conv::F32BitsToU32)
                    }
                    (ScalarKind::Float, _, None) => {
                        return Err(unsupported(
                            &fr.name,
                            format!("the bitcast of {from:?} to {kind:?}"),
                        ))
                    }
                    (_, ScalarKind::Sint, _) => Some(Conv::ToI32),
                    (_, ScalarKind::Uint, _) => Some(Conv::ToU32),
                    (_, ScalarKind::Bool, Some(_)) => Some(Conv::ToBool),
                    (ScalarKind::Sint | ScalarKind::Uint, ScalarKind::Float, None)
                        if to_scalar.width == 4 =>
                    {
                        Some(Conv::BitsToF32)
                    }
                    _ => {
                        return Err(unsupported(
                            &fr.name,
                            format!("the conversion of {from:?} to {to_scalar:?}"),
                        ))
                    }
                };
                // A bitcast between i32 and u32 above is the wrapping conversion;
                // float-to-float conversions are a rounding to the new width.
                let out = regs
                    .into_iter()
                    .map(|src| match conv {
                        Some(to) => self.convert(to, src, r),
                        None => {
                            let dst = self.reg();
                            self.ops.push(Op::Round { dst, src, r });
                            dst
                        }
                    })
                    .collect();
                let class = if is_float(to_scalar) {
                    class
                } else {
                    Class::Const
                };
                value(out, class)
            }
            Expression::CallResult(_) => {
                Err(unsupported(&fr.name, "a call result used before its call"))
            }
            ref other => {
                let name = format!("{other:?}");
                let name = name
                    .split([' ', '(', '{'])
                    .next()
                    .unwrap_or("this")
                    .to_owned();
                Err(unsupported(&fr.name, format!("the `{name}` expression")))
            }
        }
    }

    fn i1(&mut self, f: I1, signed: bool, a: Reg) -> Reg {
        let dst = self.reg();
        self.ops.push(Op::I1 { f, signed, dst, a });
        dst
    }

    /// A literal integer index, if `index` is one.
    fn constant_index(&self, fr: &Frame<'m>, index: Handle<Expression>) -> Option<u32> {
        match fr.func.expressions[index] {
            Expression::Literal(Literal::I32(i)) => u32::try_from(i).ok(),
            Expression::Literal(Literal::U32(i)) => Some(i),
            _ => None,
        }
    }

    /// `base.index` (a component, column or member), of a value or through a pointer.
    fn access(&mut self, fr: &mut Frame<'m>, base: Handle<Expression>, index: u32) -> Result<CVal> {
        let module = self.module;
        let base_val = self.expr(fr, base)?;
        let past = || unsupported(&fr.name, "an index past the end");
        match base_val {
            CVal::Uniform {
                resource,
                offset,
                ty,
            } => {
                let (delta, ty) = match ty {
                    TypeInner::Struct { ref members, .. } => {
                        let m = members.get(index as usize).ok_or_else(past)?;
                        (m.offset, module.types[m.ty].inner.clone())
                    }
                    TypeInner::Vector { size, scalar } if index < size as u32 => {
                        (index * u32::from(scalar.width), TypeInner::Scalar(scalar))
                    }
                    TypeInner::Matrix {
                        columns,
                        rows,
                        scalar,
                    } if index < columns as u32 => (
                        index * column_stride(rows, scalar),
                        TypeInner::Vector { size: rows, scalar },
                    ),
                    _ => return Err(unsupported(&fr.name, "this access into a uniform block")),
                };
                Ok(CVal::Uniform {
                    resource,
                    offset: offset + delta,
                    ty,
                })
            }
            CVal::Value { ref regs, class } | CVal::Local { ref regs, class } => {
                let inner = self.type_of(fr, base);
                let inner = pointee(module, &inner).unwrap_or(inner);
                let (start, len) = match inner {
                    TypeInner::Vector { .. } => (index as usize, 1),
                    TypeInner::Matrix { rows, .. } => {
                        (index as usize * rows as usize, rows as usize)
                    }
                    TypeInner::Struct { ref members, .. } => {
                        let mut start = 0;
                        for m in members.iter().take(index as usize) {
                            let mut k = Vec::new();
                            scalars(module, &module.types[m.ty].inner, &mut k)
                                .map_err(|c| unsupported(&fr.name, c))?;
                            start += k.len();
                        }
                        let m = members.get(index as usize).ok_or_else(past)?;
                        let mut k = Vec::new();
                        scalars(module, &module.types[m.ty].inner, &mut k)
                            .map_err(|c| unsupported(&fr.name, c))?;
                        (start, k.len())
                    }
                    _ => return Err(unsupported(&fr.name, "an index into this type")),
                };
                let part = regs.get(start..start + len).ok_or_else(past)?.to_vec();
                Ok(match base_val {
                    CVal::Local { .. } => CVal::Local { regs: part, class },
                    _ => CVal::Value { regs: part, class },
                })
            }
            CVal::Resource(_) => Err(unsupported(
                &fr.name,
                "an index into a resource (binding arrays)",
            )),
        }
    }

    /// The scalars of a uniform value of type `ty` at `offset`: where each lies.
    fn uniform_components(
        &self,
        function: &str,
        ty: &TypeInner,
        offset: u32,
        out: &mut Vec<(u32, Scalar)>,
    ) -> Result<()> {
        match *ty {
            TypeInner::Scalar(s) => out.push((offset, s)),
            TypeInner::Vector { size, scalar } => {
                for i in 0..size as u32 {
                    out.push((offset + i * u32::from(scalar.width), scalar));
                }
            }
            TypeInner::Matrix {
                columns,
                rows,
                scalar,
            } => {
                for c in 0..columns as u32 {
                    for r in 0..rows as u32 {
                        out.push((
                            offset + c * column_stride(rows, scalar) + r * u32::from(scalar.width),
                            scalar,
                        ));
                    }
                }
            }
            TypeInner::Struct { ref members, .. } => {
                for m in members {
                    self.uniform_components(
                        function,
                        &self.module.types[m.ty].inner,
                        offset + m.offset,
                        out,
                    )?;
                }
            }
            _ => return Err(unsupported(function, "a uniform member of this type")),
        }
        Ok(())
    }

    /// The scalars of a constant expression of the module.
    fn constant_value(
        &self,
        function: &str,
        h: Handle<Expression>,
        out: &mut Vec<(f64, Scalar)>,
    ) -> Result<()> {
        let module = self.module;
        match module.global_expressions[h] {
            Expression::Literal(l) => out.push(match l {
                Literal::F64(x) => (x, Scalar::F64),
                Literal::F32(x) => (f64::from(x), Scalar::F32),
                Literal::F16(x) => (x.to_f64(), Scalar::F16),
                Literal::U32(x) => (f64::from(x), Scalar::U32),
                Literal::I32(x) => (f64::from(x), Scalar::I32),
                Literal::Bool(x) => (f64::from(u8::from(x)), Scalar::BOOL),
                other => {
                    return Err(unsupported(
                        function,
                        format!("the constant literal {other:?}"),
                    ))
                }
            }),
            Expression::Constant(c) => {
                self.constant_value(function, module.constants[c].init, out)?
            }
            Expression::ZeroValue(ty) => {
                let mut kinds = Vec::new();
                scalars(module, &module.types[ty].inner, &mut kinds)
                    .map_err(|c| unsupported(function, c))?;
                out.extend(kinds.into_iter().map(|s| (0.0, s)));
            }
            Expression::Compose { ref components, .. } => {
                for &c in components {
                    self.constant_value(function, c, out)?;
                }
            }
            Expression::Splat { size, value } => {
                let mut one = Vec::new();
                self.constant_value(function, value, &mut one)?;
                for _ in 0..size as usize {
                    out.extend_from_slice(&one);
                }
            }
            _ => return Err(unsupported(function, "this kind of constant expression")),
        }
        Ok(())
    }

    fn binary(
        &mut self,
        fr: &mut Frame<'m>,
        op: Bo,
        left: Handle<Expression>,
        right: Handle<Expression>,
    ) -> Result<CVal> {
        let lt = self.type_of(fr, left);
        let rt = self.type_of(fr, right);
        let s = lt.scalar().unwrap_or(Scalar::F32);
        let (ops, class) = self.operands(fr, &[left, right])?;
        let (a, b) = (&ops[0], &ops[1]);
        let r = self.rounding(s, class);
        let float = s.kind == ScalarKind::Float;
        let signed = s.kind == ScalarKind::Sint;
        let value = |regs, class| Ok(CVal::Value { regs, class });
        // Matrix products: column `k` of a matrix scales component `k` of the vector,
        // summed in column order (glam's order).
        if op == Bo::Multiply && float {
            match (&lt, &rt) {
                (TypeInner::Matrix { columns, rows, .. }, TypeInner::Vector { .. }) => {
                    let out = self.mat_vec(a, b, *columns as usize, *rows as usize, r);
                    return value(out, class);
                }
                (TypeInner::Vector { .. }, TypeInner::Matrix { columns, rows, .. }) => {
                    let rows = *rows as usize;
                    let out = (0..*columns as usize)
                        .map(|c| self.dot(a, &b[c * rows..(c + 1) * rows], true, false, r))
                        .collect();
                    return value(out, class);
                }
                (
                    TypeInner::Matrix { columns, rows, .. },
                    TypeInner::Matrix {
                        columns: columns2, ..
                    },
                ) => {
                    let (columns, rows) = (*columns as usize, *rows as usize);
                    let mut out = Vec::new();
                    for c in 0..*columns2 as usize {
                        let column = b[c * columns..(c + 1) * columns].to_vec();
                        out.extend(self.mat_vec(a, &column, columns, rows, r));
                    }
                    return value(out, class);
                }
                _ => {}
            }
        }
        let n = a.len().max(b.len());
        let pick = |v: &Vec<Reg>, i: usize| if v.len() == 1 { v[0] } else { v[i] };
        let mut out = Vec::with_capacity(n);
        for i in 0..n {
            let (x, y) = (pick(a, i), pick(b, i));
            let reg = match op {
                Bo::Add if float => self.f2(F2::Add, x, y, r),
                Bo::Subtract if float => self.f2(F2::Sub, x, y, r),
                Bo::Multiply if float => self.f2(F2::Mul, x, y, r),
                Bo::Divide if float => self.f2(F2::Div, x, y, r),
                Bo::Modulo if float => {
                    // WGSL's `x - y * trunc(x / y)`, each step rounded, as GPUs and
                    // the DSL's `fmod` compute it.
                    let q = self.f2(F2::Div, x, y, r);
                    let t = self.f1(F1::Trunc, q, r);
                    let m = self.f2(F2::Mul, y, t, r);
                    self.f2(F2::Sub, x, m, r)
                }
                Bo::Add => self.i2(I2::Add, signed, x, y),
                Bo::Subtract => self.i2(I2::Sub, signed, x, y),
                Bo::Multiply => self.i2(I2::Mul, signed, x, y),
                Bo::Divide => self.i2(I2::Div, signed, x, y),
                Bo::Modulo => self.i2(I2::Rem, signed, x, y),
                Bo::Equal => self.cmp(Cmp::Eq, x, y),
                Bo::NotEqual => self.cmp(Cmp::Ne, x, y),
                Bo::Less => self.cmp(Cmp::Lt, x, y),
                Bo::LessEqual => self.cmp(Cmp::Le, x, y),
                Bo::Greater => self.cmp(Cmp::Gt, x, y),
                Bo::GreaterEqual => self.cmp(Cmp::Ge, x, y),
                Bo::And | Bo::LogicalAnd => self.i2(I2::And, signed, x, y),
                Bo::InclusiveOr | Bo::LogicalOr => self.i2(I2::Or, signed, x, y),
                Bo::ExclusiveOr => self.i2(I2::Xor, signed, x, y),
                Bo::ShiftLeft => self.i2(I2::Shl, signed, x, y),
                Bo::ShiftRight => self.i2(I2::Shr, signed, x, y),
            };
            out.push(reg);
        }
        let comparison = matches!(
            op,
            Bo::Equal | Bo::NotEqual | Bo::Less | Bo::LessEqual | Bo::Greater | Bo::GreaterEqual
        );
        value(
            out,
            if comparison || !float {
                Class::Const
            } else {
                class
            },
        )
    }

    fn mat_vec(
        &mut self,
        m: &[Reg],
        v: &[Reg],
        columns: usize,
        rows: usize,
        r: Rounding,
    ) -> Vec<Reg> {
        (0..rows)
            .map(|i| {
                let mut sum = self.f2(F2::Mul, m[i], v[0], r);
                for k in 1..columns {
                    let p = self.f2(F2::Mul, m[k * rows + i], v[k], r);
                    sum = self.f2(F2::Add, sum, p, r);
                }
                sum
            })
            .collect()
    }

    fn math(
        &mut self,
        fr: &mut Frame<'m>,
        fun: Mf,
        args: [Option<Handle<Expression>>; 4],
    ) -> Result<CVal> {
        let hs: Vec<_> = args.into_iter().flatten().collect();
        let s = self.scalar_of(fr, hs[0]);
        let (ops, class) = self.operands(fr, &hs)?;
        let r = self.rounding(s, class);
        let float = s.kind == ScalarKind::Float;
        let signed = s.kind == ScalarKind::Sint;
        let n = ops.iter().map(Vec::len).max().unwrap_or(1);
        let arg = |k: usize, i: usize| {
            let v: &Vec<Reg> = &ops[k];
            if v.len() == 1 {
                v[0]
            } else {
                v[i]
            }
        };
        let value = |regs, class| Ok(CVal::Value { regs, class });
        let one = self.constant(1.0);
        let each1 =
            |b: &mut Self, f: F1| -> Vec<Reg> { (0..n).map(|i| b.f1(f, arg(0, i), r)).collect() };
        let each2 = |b: &mut Self, f: F2| -> Vec<Reg> {
            (0..n).map(|i| b.f2(f, arg(0, i), arg(1, i), r)).collect()
        };
        let out = match fun {
            Mf::Abs if float => each1(self, F1::Abs),
            Mf::Abs => (0..n)
                .map(|i| self.i1(I1::Abs, signed, arg(0, i)))
                .collect(),
            Mf::Sign if float => each1(self, F1::Sign),
            Mf::Sign => (0..n)
                .map(|i| self.i1(I1::Sign, signed, arg(0, i)))
                .collect(),
            Mf::Min if float => each2(self, F2::Min),
            Mf::Max if float => each2(self, F2::Max),
            Mf::Min => (0..n)
                .map(|i| self.i2(I2::Min, signed, arg(0, i), arg(1, i)))
                .collect(),
            Mf::Max => (0..n)
                .map(|i| self.i2(I2::Max, signed, arg(0, i), arg(1, i)))
                .collect(),
            Mf::Clamp => (0..n)
                .map(|i| {
                    if float {
                        let lo = self.f2(F2::Max, arg(0, i), arg(1, i), r);
                        self.f2(F2::Min, lo, arg(2, i), r)
                    } else {
                        let lo = self.i2(I2::Max, signed, arg(0, i), arg(1, i));
                        self.i2(I2::Min, signed, lo, arg(2, i))
                    }
                })
                .collect(),
            _ if !float => return Err(unsupported(&fr.name, format!("`{fun:?}` on integers"))),
            Mf::Saturate => each1(self, F1::Saturate),
            Mf::Cos => each1(self, F1::Cos),
            Mf::Cosh => each1(self, F1::Cosh),
            Mf::Sin => each1(self, F1::Sin),
            Mf::Sinh => each1(self, F1::Sinh),
            Mf::Tan => each1(self, F1::Tan),
            Mf::Tanh => each1(self, F1::Tanh),
            Mf::Acos => each1(self, F1::Acos),
            Mf::Asin => each1(self, F1::Asin),
            Mf::Atan => each1(self, F1::Atan),
            Mf::Asinh => each1(self, F1::Asinh),
            Mf::Acosh => each1(self, F1::Acosh),
            Mf::Atanh => each1(self, F1::Atanh),
            Mf::Radians => each1(self, F1::Radians),
            Mf::Degrees => each1(self, F1::Degrees),
            Mf::Ceil => each1(self, F1::Ceil),
            Mf::Floor => each1(self, F1::Floor),
            Mf::Round => each1(self, F1::RoundEven),
            Mf::Fract => each1(self, F1::Fract),
            Mf::Trunc => each1(self, F1::Trunc),
            Mf::Exp => each1(self, F1::Exp),
            Mf::Exp2 => each1(self, F1::Exp2),
            Mf::Log => each1(self, F1::Log),
            Mf::Log2 => each1(self, F1::Log2),
            Mf::Sqrt => each1(self, F1::Sqrt),
            Mf::InverseSqrt => each1(self, F1::InverseSqrt),
            Mf::Atan2 => each2(self, F2::Atan2),
            Mf::Pow => each2(self, F2::Pow),
            Mf::Step => each2(self, F2::Step),
            Mf::Fma => (0..n)
                .map(|i| {
                    let dst = self.reg();
                    self.ops.push(Op::Fma {
                        dst,
                        a: arg(0, i),
                        b: arg(1, i),
                        c: arg(2, i),
                        r,
                    });
                    dst
                })
                .collect(),
            Mf::Mix => (0..n)
                .map(|i| {
                    // a * (1 - t) + b * t
                    let u = self.f2(F2::Sub, one, arg(2, i), r);
                    let x = self.f2(F2::Mul, arg(0, i), u, r);
                    let y = self.f2(F2::Mul, arg(1, i), arg(2, i), r);
                    self.f2(F2::Add, x, y, r)
                })
                .collect(),
            Mf::SmoothStep => {
                let (zero, two, three) =
                    (self.constant(0.0), self.constant(2.0), self.constant(3.0));
                (0..n)
                    .map(|i| {
                        // t = clamp((x - lo) / (hi - lo), 0, 1); t * t * (3 - 2 * t)
                        let (lo, hi, x) = (arg(0, i), arg(1, i), arg(2, i));
                        let num = self.f2(F2::Sub, x, lo, r);
                        let den = self.f2(F2::Sub, hi, lo, r);
                        let t = self.f2(F2::Div, num, den, r);
                        let t = self.f2(F2::Max, t, zero, r);
                        let t = self.f2(F2::Min, t, one, r);
                        let tt = self.f2(F2::Mul, t, t, r);
                        let t2 = self.f2(F2::Mul, two, t, r);
                        let k = self.f2(F2::Sub, three, t2, r);
                        self.f2(F2::Mul, tt, k, r)
                    })
                    .collect()
            }
            Mf::Dot => vec![self.dot(&ops[0], &ops[1], true, false, r)],
            Mf::Length => vec![self.length(&ops[0], r)],
            Mf::Distance => {
                let d: Vec<Reg> = (0..n)
                    .map(|i| self.f2(F2::Sub, arg(0, i), arg(1, i), r))
                    .collect();
                vec![self.length(&d, r)]
            }
            Mf::Normalize => {
                let len = self.length(&ops[0], r);
                ops[0]
                    .clone()
                    .into_iter()
                    .map(|c| self.f2(F2::Div, c, len, r))
                    .collect()
            }
            Mf::Cross => {
                let (a, b) = (&ops[0], &ops[1]);
                [(1, 2), (2, 0), (0, 1)]
                    .into_iter()
                    .map(|(j, k)| {
                        let x = self.f2(F2::Mul, a[j], b[k], r);
                        let y = self.f2(F2::Mul, a[k], b[j], r);
                        self.f2(F2::Sub, x, y, r)
                    })
                    .collect()
            }
            Mf::Reflect => {
                // e1 - 2 * dot(e2, e1) * e2
                let d = self.dot(&ops[1], &ops[0], true, false, r);
                let two = self.constant(2.0);
                let k = self.f2(F2::Mul, two, d, r);
                (0..n)
                    .map(|i| {
                        let p = self.f2(F2::Mul, k, ops[1][i], r);
                        self.f2(F2::Sub, ops[0][i], p, r)
                    })
                    .collect()
            }
            Mf::FaceForward => {
                // dot(nref, i) < 0 ? n : -n
                let d = self.dot(&ops[2], &ops[1], true, false, r);
                let zero = self.constant(0.0);
                let negative = self.cmp(Cmp::Lt, d, zero);
                (0..n)
                    .map(|i| {
                        let minus = self.f1(F1::Neg, ops[0][i], r);
                        let dst = self.reg();
                        self.ops.push(Op::Select {
                            dst,
                            cond: negative,
                            accept: ops[0][i],
                            reject: minus,
                        });
                        dst
                    })
                    .collect()
            }
            Mf::Transpose => match self.type_of(fr, hs[0]) {
                TypeInner::Matrix { columns, rows, .. } => {
                    let (columns, rows) = (columns as usize, rows as usize);
                    (0..rows)
                        .flat_map(|i| (0..columns).map(move |c| c * rows + i))
                        .map(|k| ops[0][k])
                        .collect()
                }
                _ => return Err(unsupported(&fr.name, "`transpose` of a non-matrix")),
            },
            other => {
                return Err(unsupported(
                    &fr.name,
                    format!("the math function `{other:?}`"),
                ))
            }
        };
        value(out, class)
    }
}
