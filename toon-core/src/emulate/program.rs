//! The compiled form of a function: a flat list of operations on numbered registers,
//! each register one scalar component of a quad ([`Quad`](super::Quad)).
//!
//! Composites exist only at compile time: a vector is a list of registers, so swizzles,
//! member accesses, splats and constructors cost nothing at run time. Calls are inlined.
//! Control flow is structured jumps with an execution mask (a bit per lane), as a GPU
//! runs a quad: both sides of a divergent `if` execute, and only stores and returns
//! look at the mask.

use super::precision::Rounding;
use super::value::ResourceSlot;

/// A register index.
pub(crate) type Reg = u32;

/// "No register": an unused kill-mask entry.
pub(crate) const NONE: u32 = u32::MAX;

/// A float operation of one argument (each lane on its own).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum F1 {
    Neg,
    Abs,
    Floor,
    Ceil,
    Trunc,
    RoundEven,
    Fract,
    Sqrt,
    InverseSqrt,
    Sin,
    Cos,
    Tan,
    Asin,
    Acos,
    Atan,
    Sinh,
    Cosh,
    Tanh,
    Asinh,
    Acosh,
    Atanh,
    Exp,
    Exp2,
    Log,
    Log2,
    Sign,
    Saturate,
    Radians,
    Degrees,
}

/// A float operation of two arguments.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum F2 {
    Add,
    Sub,
    Mul,
    Div,
    Min,
    Max,
    Pow,
    Atan2,
    /// `1` if `a <= b` (WGSL `step(edge, x)`), else `0`.
    Step,
}

/// A comparison (the result is a boolean, 0 or 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Cmp {
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
}

/// An integer operation of two arguments; `signed` picks i32 or u32 wrapping.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum I2 {
    Add,
    Sub,
    Mul,
    Div,
    Rem,
    And,
    Or,
    Xor,
    Shl,
    Shr,
    Min,
    Max,
}

/// An operation on booleans or integers of one argument.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum I1 {
    Neg,
    BitNot,
    Abs,
    Sign,
    LogicalNot,
}

/// A scalar conversion.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Conv {
    /// Float to i32, saturating (NaN gives 0), as Rust's `as` and WGSL.
    FloatToI32,
    /// Float to u32, saturating.
    FloatToU32,
    /// An integer or boolean to float (rounded by the op's rounding).
    ToFloat,
    /// An integer to i32 (wrapping: u32 → i32 reinterprets).
    ToI32,
    /// An integer to u32 (wrapping).
    ToU32,
    /// Non-zero → 1.
    ToBool,
    /// The bits of an f32 as i32 / u32.
    F32BitsToI32,
    F32BitsToU32,
    /// The bits of an i32 / u32 as an f32.
    BitsToF32,
    /// `isNan`, `isInf`.
    IsNan,
    IsInf,
}

/// A screen-space derivative, the forms of `dsl::lanes` (`F32x4::ddx_fine`..).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Deriv {
    DxFine,
    DyFine,
    DxCoarse,
    DyCoarse,
    WidthFine,
    WidthCoarse,
}

/// The scalar a uniform member holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum UniformScalar {
    F32,
    I32,
    U32,
    F16,
}

/// One operation. Registers are written in every lane unless the op says otherwise
/// (`Store`, `Return`): lanes outside the mask compute too, as on a GPU.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Op {
    Copy {
        dst: Reg,
        src: Reg,
    },
    /// A copy into the lanes of the execution mask only (stores to variables, results).
    Store {
        dst: Reg,
        src: Reg,
    },
    Round {
        dst: Reg,
        src: Reg,
        r: Rounding,
    },
    F1 {
        f: F1,
        dst: Reg,
        a: Reg,
        r: Rounding,
    },
    F2 {
        f: F2,
        dst: Reg,
        a: Reg,
        b: Reg,
        r: Rounding,
    },
    /// `a * b + c` with one rounding.
    Fma {
        dst: Reg,
        a: Reg,
        b: Reg,
        c: Reg,
        r: Rounding,
    },
    Cmp {
        c: Cmp,
        dst: Reg,
        a: Reg,
        b: Reg,
    },
    I2 {
        f: I2,
        signed: bool,
        dst: Reg,
        a: Reg,
        b: Reg,
    },
    I1 {
        f: I1,
        signed: bool,
        dst: Reg,
        a: Reg,
    },
    /// `cond ? accept : reject`, lane by lane.
    Select {
        dst: Reg,
        cond: Reg,
        accept: Reg,
        reject: Reg,
    },
    Convert {
        to: Conv,
        dst: Reg,
        src: Reg,
        r: Rounding,
    },
    Deriv {
        d: Deriv,
        dst: Reg,
        src: Reg,
        r: Rounding,
    },
    /// `regs[dst] = regs[picks[table + index]]`, lane by lane: a runtime index into a
    /// vector or matrix value (clamped to the last element, as bounds-checked targets do).
    Pick {
        dst: Reg,
        index: Reg,
        table: u32,
        len: u32,
    },
    /// One scalar of a uniform block, the same in every lane.
    Uniform {
        dst: Reg,
        resource: u16,
        offset: u32,
        scalar: UniformScalar,
        r: Rounding,
    },
    /// A filtered texel through `dsl::texture`; `dst` holds r, g, b, a.
    Sample {
        dst: [Reg; 4],
        texture: u16,
        sampler: u16,
        u: Reg,
        v: Reg,
        r: Rounding,
    },
    /// `if`: saves the mask, keeps the lanes where `cond` holds; none → jump to the `Else`.
    IfBegin {
        cond: Reg,
        else_at: u32,
    },
    /// The saved mask's lanes where `cond` fails (and still alive); none → jump to `IfEnd`.
    Else {
        cond: Reg,
        end_at: u32,
        kill: [u32; 3],
    },
    /// Restores the saved mask, less the lanes that returned, broke or continued inside.
    IfEnd {
        kill: [u32; 3],
    },
    /// An inlined call: saves the caller's mask and runs the callee on every lane (the
    /// quad twins call callees on whole quads too).
    CallBegin {
        frame: u32,
    },
    CallEnd,
    /// The active lanes leave the function (their result was stored just before).
    Return {
        frame: u32,
    },
    /// Saves the mask and clears the loop's break and continue lanes.
    LoopBegin {
        lp: u32,
    },
    /// Top of each iteration: no lane left → jump past `LoopEnd`.
    LoopTop {
        end_at: u32,
    },
    /// Before the continuing block: lanes that continued rejoin.
    Continuing {
        lp: u32,
        frame: u32,
    },
    /// `break if cond`.
    BreakIf {
        lp: u32,
        cond: Reg,
    },
    /// End of an iteration: back to the top with the lanes still looping.
    LoopBack {
        top_at: u32,
        lp: u32,
        frame: u32,
    },
    /// Restores the mask saved by `LoopBegin`, less the lanes that returned.
    LoopEnd {
        frame: u32,
    },
    Break {
        lp: u32,
    },
    Continue {
        lp: u32,
    },
}

/// A kind of resource the program reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum ResourceKind {
    Uniform {
        /// Bytes the block must have for every member read.
        size: u32,
    },
    Texture,
    Sampler,
}

/// A compiled function, ready to run on quads.
#[derive(Clone, Debug)]
pub(crate) struct Program {
    pub(crate) ops: Vec<Op>,
    /// Registers in all.
    pub(crate) registers: usize,
    /// The registers holding constants, with their values, set at the start of a run.
    pub(crate) constants: Vec<(Reg, [f64; 4])>,
    /// Where the inputs go, in order, one register per scalar component.
    pub(crate) inputs: Vec<Reg>,
    /// Where the result is, one register per scalar component.
    pub(crate) outputs: Vec<Reg>,
    pub(crate) picks: Vec<Reg>,
    pub(crate) resources: Vec<(ResourceSlot, ResourceKind)>,
    /// Execution-mask registers for returns, breaks and continues (one byte each).
    pub(crate) masks: usize,
    /// The function's name, for run-time errors.
    pub(crate) function: String,
}
