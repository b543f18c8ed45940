//! Running a [`Program`] on one quad.

use super::error::EmulateError;
use super::precision::{self, Rounding};
use super::program::{
    Cmp, Conv, Deriv, Op, Program, ResourceKind, UniformScalar, F1, F2, I1, I2, NONE,
};
use super::value::{Bindings, Quad, Resource, MAX_BINDINGS};
use crate::dsl::lanes::{F32xN, Vec2x4};
use crate::dsl::texture::{Sampler, Texture2d};

/// The most loop iterations one run may take, all loops together: far above any loop
/// the DSL writes (its bounds are constants), so only runaway IR from elsewhere stops.
pub(crate) const LOOP_LIMIT: u32 = 1 << 20;

/// All four lanes.
const ALL: u8 = 0b1111;

/// The working memory of runs: registers and masks, kept between quads so that a run
/// allocates nothing once it has run once. Any program can use any `Scratch`.
#[derive(Clone, Debug, Default)]
pub struct Scratch {
    regs: Vec<Quad>,
    masks: Vec<u8>,
    stack: Vec<u8>,
}

impl Scratch {
    /// Empty; grows on first use.
    pub fn new() -> Self {
        Self::default()
    }
}

#[derive(Clone, Copy)]
enum Bound<'a> {
    None,
    Uniform(&'a [u8]),
    Texture(&'a Texture2d),
    Sampler(Sampler),
}

fn resolve<'a>(
    program: &Program,
    bindings: &Bindings<'a>,
) -> Result<[Bound<'a>; MAX_BINDINGS], EmulateError> {
    let mut out = [Bound::None; MAX_BINDINGS];
    let error = |slot, problem: &str| EmulateError::Binding {
        function: program.function.clone(),
        slot,
        problem: problem.to_owned(),
    };
    if let Some(slot) = bindings.overflow {
        return Err(error(
            slot,
            &format!("did not fit: a Bindings holds at most {MAX_BINDINGS}"),
        ));
    }
    for (i, &(slot, kind)) in program.resources.iter().enumerate() {
        let bound = match (kind, bindings.get(slot)) {
            (_, None) => return Err(error(slot, "is not bound")),
            (ResourceKind::Uniform { size }, Some(Resource::Uniform(bytes))) => {
                if bytes.len() < size as usize {
                    return Err(error(
                        slot,
                        &format!(
                            "has {} bytes where the members read need {size}",
                            bytes.len()
                        ),
                    ));
                }
                Bound::Uniform(bytes)
            }
            (ResourceKind::Texture, Some(Resource::Texture(t))) => Bound::Texture(t),
            (ResourceKind::Sampler, Some(Resource::Sampler(s))) => Bound::Sampler(s),
            (kind, Some(_)) => {
                let want = match kind {
                    ResourceKind::Uniform { .. } => "a uniform block",
                    ResourceKind::Texture => "a texture",
                    ResourceKind::Sampler => "a sampler",
                };
                return Err(error(
                    slot,
                    &format!("is bound to something other than {want}"),
                ));
            }
        };
        match out.get_mut(i) {
            Some(o) => *o = bound,
            None => {
                return Err(error(
                    slot,
                    &format!("is one resource more than the {MAX_BINDINGS} a run can bind"),
                ))
            }
        }
    }
    Ok(out)
}

#[inline(always)]
fn map(a: Quad, f: impl Fn(f64) -> f64) -> Quad {
    [f(a[0]), f(a[1]), f(a[2]), f(a[3])]
}

#[inline(always)]
fn zip(a: Quad, b: Quad, f: impl Fn(f64, f64) -> f64) -> Quad {
    [f(a[0], b[0]), f(a[1], b[1]), f(a[2], b[2]), f(a[3], b[3])]
}

fn f1(f: F1, a: Quad) -> Quad {
    match f {
        F1::Neg => map(a, |x| -x),
        F1::Abs => map(a, f64::abs),
        F1::Floor => map(a, precision::floor),
        F1::Ceil => map(a, precision::ceil),
        F1::Trunc => map(a, precision::trunc),
        F1::RoundEven => map(a, precision::round_ties_even),
        F1::Fract => map(a, |x| x - precision::floor(x)),
        F1::Sqrt => map(a, f64::sqrt),
        F1::InverseSqrt => map(a, |x| 1.0 / x.sqrt()),
        F1::Sin => map(a, f64::sin),
        F1::Cos => map(a, f64::cos),
        F1::Tan => map(a, f64::tan),
        F1::Asin => map(a, f64::asin),
        F1::Acos => map(a, f64::acos),
        F1::Atan => map(a, f64::atan),
        F1::Sinh => map(a, f64::sinh),
        F1::Cosh => map(a, f64::cosh),
        F1::Tanh => map(a, f64::tanh),
        F1::Asinh => map(a, f64::asinh),
        F1::Acosh => map(a, f64::acosh),
        F1::Atanh => map(a, f64::atanh),
        F1::Exp => map(a, f64::exp),
        F1::Exp2 => map(a, f64::exp2),
        F1::Log => map(a, f64::ln),
        F1::Log2 => map(a, f64::log2),
        F1::Sign => map(a, |x| {
            if x > 0.0 {
                1.0
            } else if x < 0.0 {
                -1.0
            } else {
                0.0
            }
        }),
        // `min(max(..))`, not `f64::clamp`: NaN gives 0, as in WGSL and the DSL.
        #[allow(clippy::manual_clamp, reason = "f64::clamp keeps NaN")]
        F1::Saturate => map(a, |x| x.max(0.0).min(1.0)),
        F1::Radians => map(a, f64::to_radians),
        F1::Degrees => map(a, f64::to_degrees),
    }
}

/// WGSL's `pow` as the DSL defines it on the CPU: 1 for a zero exponent, NaN for a
/// negative base (`exp2(y * log2(x))` is), otherwise the f64 power.
fn pow(x: f64, y: f64) -> f64 {
    if y == 0.0 {
        1.0
    } else if x < 0.0 || x.is_nan() || y.is_nan() {
        f64::NAN
    } else {
        x.powf(y)
    }
}

fn f2(f: F2, a: Quad, b: Quad) -> Quad {
    match f {
        F2::Add => zip(a, b, |x, y| x + y),
        F2::Sub => zip(a, b, |x, y| x - y),
        F2::Mul => zip(a, b, |x, y| x * y),
        F2::Div => zip(a, b, |x, y| x / y),
        F2::Min => zip(a, b, f64::min),
        F2::Max => zip(a, b, f64::max),
        F2::Pow => zip(a, b, pow),
        F2::Atan2 => zip(a, b, f64::atan2),
        F2::Step => zip(a, b, |e, x| if e <= x { 1.0 } else { 0.0 }),
    }
}

fn cmp(c: Cmp, a: Quad, b: Quad) -> Quad {
    let t = |p: bool| if p { 1.0 } else { 0.0 };
    match c {
        Cmp::Eq => zip(a, b, |x, y| t(x == y)),
        Cmp::Ne => zip(a, b, |x, y| t(x != y)),
        Cmp::Lt => zip(a, b, |x, y| t(x < y)),
        Cmp::Le => zip(a, b, |x, y| t(x <= y)),
        Cmp::Gt => zip(a, b, |x, y| t(x > y)),
        Cmp::Ge => zip(a, b, |x, y| t(x >= y)),
    }
}

/// An integer result wrapped to i32 or u32.
fn wrap(v: i64, signed: bool) -> f64 {
    if signed {
        f64::from(v as i32)
    } else {
        f64::from(v as u32)
    }
}

/// Integer operations with WGSL's definitions: wrapping arithmetic, `e / 0 == e`,
/// `e % 0 == 0`, `MIN / -1 == MIN`, shifts by the low 5 bits.
fn i2(f: I2, signed: bool, a: Quad, b: Quad) -> Quad {
    zip(a, b, |x, y| {
        let (x, y) = (x as i64, y as i64);
        match f {
            I2::Add => wrap(x + y, signed),
            I2::Sub => wrap(x - y, signed),
            I2::Mul => wrap(x.wrapping_mul(y), signed),
            I2::Div if y == 0 => wrap(x, signed),
            I2::Div => wrap(
                if signed {
                    i64::from((x as i32).wrapping_div(y as i32))
                } else {
                    x / y
                },
                signed,
            ),
            I2::Rem if y == 0 => 0.0,
            I2::Rem => wrap(
                if signed {
                    i64::from((x as i32).wrapping_rem(y as i32))
                } else {
                    x % y
                },
                signed,
            ),
            I2::And => wrap(x & y, signed),
            I2::Or => wrap(x | y, signed),
            I2::Xor => wrap(x ^ y, signed),
            I2::Shl => wrap(x << (y & 31), signed),
            I2::Shr if signed => f64::from((x as i32) >> (y & 31)),
            I2::Shr => f64::from((x as u32) >> (y & 31)),
            I2::Min => wrap(x.min(y), signed),
            I2::Max => wrap(x.max(y), signed),
        }
    })
}

fn i1(f: I1, signed: bool, a: Quad) -> Quad {
    map(a, |x| {
        let v = x as i64;
        match f {
            I1::Neg => wrap(-v, signed),
            I1::BitNot => wrap(!v, signed),
            I1::Abs if signed => wrap(v.abs(), true),
            I1::Abs => x,
            I1::Sign => wrap(v.signum(), signed),
            I1::LogicalNot => f64::from(u8::from(v == 0)),
        }
    })
}

fn convert(to: Conv, a: Quad) -> Quad {
    map(a, |x| match to {
        Conv::FloatToI32 => f64::from(x as i32),
        Conv::FloatToU32 => f64::from(x as u32),
        Conv::ToFloat => x,
        Conv::ToI32 => wrap(x as i64, true),
        Conv::ToU32 => wrap(x as i64, false),
        Conv::ToBool => f64::from(u8::from(x != 0.0)),
        Conv::F32BitsToI32 => f64::from((x as f32).to_bits() as i32),
        Conv::F32BitsToU32 => f64::from((x as f32).to_bits()),
        Conv::BitsToF32 => f64::from(f32::from_bits(x as i64 as u32)),
        Conv::IsNan => f64::from(u8::from(x.is_nan())),
        Conv::IsInf => f64::from(u8::from(x.is_infinite())),
    })
}

/// The derivatives of `dsl::lanes` (`F32x4::ddx_fine`..), each difference rounded.
fn deriv(d: Deriv, p: Quad, r: Rounding) -> Quad {
    let [p0, p1, p2, p3] = p;
    let dx = || {
        let (a, b) = (r.apply(p1 - p0), r.apply(p3 - p2));
        [a, a, b, b]
    };
    let dy = || {
        let (a, b) = (r.apply(p2 - p0), r.apply(p3 - p1));
        [a, b, a, b]
    };
    match d {
        Deriv::DxFine => dx(),
        Deriv::DyFine => dy(),
        Deriv::DxCoarse => [r.apply(p1 - p0); 4],
        Deriv::DyCoarse => [r.apply(p2 - p0); 4],
        Deriv::WidthFine => r.lanes(zip(dx(), dy(), |x, y| x.abs() + y.abs())),
        Deriv::WidthCoarse => [r.apply(r.apply(p1 - p0).abs() + r.apply(p2 - p0).abs()); 4],
    }
}

fn uniform(bytes: &[u8], offset: u32, scalar: UniformScalar) -> f64 {
    let at = offset as usize;
    let word = |n: usize| bytes.get(at..at + n);
    match scalar {
        UniformScalar::F32 => word(4).map_or(0.0, |b| {
            f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        }),
        UniformScalar::I32 => word(4).map_or(0.0, |b| {
            f64::from(i32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        }),
        UniformScalar::U32 => word(4).map_or(0.0, |b| {
            f64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        }),
        UniformScalar::F16 => {
            word(2).map_or(0.0, |b| half::f16::from_le_bytes([b[0], b[1]]).to_f64())
        }
    }
}

/// Runs `program` on one quad: `inputs` are the parameters' components, `outputs`
/// receive the result's.
pub(crate) fn run(
    program: &Program,
    scratch: &mut Scratch,
    bindings: &Bindings<'_>,
    inputs: &[Quad],
    outputs: &mut [Quad],
) -> Result<(), EmulateError> {
    let bound = resolve(program, bindings)?;
    let Scratch { regs, masks, stack } = scratch;
    if regs.len() < program.registers {
        regs.resize(program.registers, [0.0; 4]);
    }
    masks.clear();
    masks.resize(program.masks, 0);
    stack.clear();
    for &(r, v) in &program.constants {
        regs[r as usize] = v;
    }
    for (&r, &v) in program.inputs.iter().zip(inputs) {
        regs[r as usize] = v;
    }
    let dead = |masks: &[u8], kill: [u32; 3]| {
        kill.iter()
            .filter(|&&k| k != NONE)
            .fold(0, |acc, &k| acc | masks[k as usize])
    };
    let mut mask = ALL;
    let mut iterations = 0u32;
    let mut pc = 0usize;
    let ops = &program.ops;
    while let Some(&op) = ops.get(pc) {
        pc += 1;
        match op {
            Op::Copy { dst, src } => regs[dst as usize] = regs[src as usize],
            Op::Store { dst, src } => {
                let s = regs[src as usize];
                let d = &mut regs[dst as usize];
                for (l, (d, s)) in d.iter_mut().zip(s).enumerate() {
                    if mask & (1 << l) != 0 {
                        *d = s;
                    }
                }
            }
            Op::Round { dst, src, r } => regs[dst as usize] = r.lanes(regs[src as usize]),
            Op::F1 { f, dst, a, r } => regs[dst as usize] = r.lanes(f1(f, regs[a as usize])),
            Op::F2 { f, dst, a, b, r } => {
                regs[dst as usize] = r.lanes(f2(f, regs[a as usize], regs[b as usize]));
            }
            Op::Fma { dst, a, b, c, r } => {
                let (a, b, c) = (regs[a as usize], regs[b as usize], regs[c as usize]);
                regs[dst as usize] = r.lanes(std::array::from_fn(|l| a[l].mul_add(b[l], c[l])));
            }
            Op::Cmp { c, dst, a, b } => {
                regs[dst as usize] = cmp(c, regs[a as usize], regs[b as usize])
            }
            Op::I2 {
                f,
                signed,
                dst,
                a,
                b,
            } => {
                regs[dst as usize] = i2(f, signed, regs[a as usize], regs[b as usize]);
            }
            Op::I1 { f, signed, dst, a } => regs[dst as usize] = i1(f, signed, regs[a as usize]),
            Op::Select {
                dst,
                cond,
                accept,
                reject,
            } => {
                let (c, a, b) = (
                    regs[cond as usize],
                    regs[accept as usize],
                    regs[reject as usize],
                );
                regs[dst as usize] = std::array::from_fn(|l| if c[l] != 0.0 { a[l] } else { b[l] });
            }
            Op::Convert { to, dst, src, r } => {
                regs[dst as usize] = r.lanes(convert(to, regs[src as usize]))
            }
            Op::Deriv { d, dst, src, r } => regs[dst as usize] = deriv(d, regs[src as usize], r),
            Op::Pick {
                dst,
                index,
                table,
                len,
            } => {
                let idx = regs[index as usize];
                let mut out = [0.0; 4];
                for (l, o) in out.iter_mut().enumerate() {
                    let i = (idx[l].max(0.0) as u32).min(len - 1);
                    let src = program.picks[(table + i) as usize];
                    *o = regs[src as usize][l];
                }
                regs[dst as usize] = out;
            }
            Op::Uniform {
                dst,
                resource,
                offset,
                scalar,
                r,
            } => {
                let x = match bound[resource as usize] {
                    Bound::Uniform(bytes) => uniform(bytes, offset, scalar),
                    _ => 0.0,
                };
                regs[dst as usize] = [r.apply(x); 4];
            }
            Op::Sample {
                dst,
                texture,
                sampler,
                u,
                v,
                r,
            } => {
                let (Bound::Texture(t), Bound::Sampler(s)) =
                    (bound[texture as usize], bound[sampler as usize])
                else {
                    continue;
                };
                let f32s = |x: Quad| F32xN([x[0] as f32, x[1] as f32, x[2] as f32, x[3] as f32]);
                let uv = Vec2x4 {
                    x: f32s(regs[u as usize]),
                    y: f32s(regs[v as usize]),
                };
                let texel = t.sample_lanes(&s, uv);
                for (&d, c) in dst.iter().zip([texel.x, texel.y, texel.z, texel.w]) {
                    let [a, b, c, d2] = c.0;
                    regs[d as usize] =
                        r.lanes([f64::from(a), f64::from(b), f64::from(c), f64::from(d2)]);
                }
            }
            Op::IfBegin { cond, else_at } => {
                stack.push(mask);
                mask &= truth(regs[cond as usize]);
                if mask == 0 {
                    pc = else_at as usize;
                }
            }
            Op::Else { cond, end_at, kill } => {
                let saved = stack.last().copied().unwrap_or(ALL);
                mask = saved & !truth(regs[cond as usize]) & !dead(masks, kill);
                if mask == 0 {
                    pc = end_at as usize;
                }
            }
            Op::IfEnd { kill } => {
                mask = stack.pop().unwrap_or(ALL) & !dead(masks, kill);
            }
            Op::CallBegin { frame } => {
                stack.push(mask);
                mask = ALL;
                masks[frame as usize] = 0;
            }
            Op::CallEnd => mask = stack.pop().unwrap_or(ALL),
            Op::Return { frame } => {
                masks[frame as usize] |= mask;
                mask = 0;
            }
            Op::LoopBegin { lp } => {
                stack.push(mask);
                masks[lp as usize] = 0;
                masks[lp as usize + 1] = 0;
            }
            Op::LoopTop { end_at } => {
                if mask == 0 {
                    pc = end_at as usize;
                    continue;
                }
                iterations += 1;
                if iterations > LOOP_LIMIT {
                    return Err(EmulateError::LoopLimit {
                        function: program.function.clone(),
                        limit: LOOP_LIMIT,
                    });
                }
            }
            Op::Continuing { lp, frame } => {
                let saved = stack.last().copied().unwrap_or(ALL);
                mask = saved & !masks[lp as usize] & !masks[frame as usize];
                masks[lp as usize + 1] = 0;
            }
            Op::BreakIf { lp, cond } => {
                let c = truth(regs[cond as usize]);
                masks[lp as usize] |= mask & c;
                mask &= !c;
            }
            Op::LoopBack { top_at, lp, frame } => {
                let saved = stack.last().copied().unwrap_or(ALL);
                mask = saved & !masks[lp as usize] & !masks[frame as usize];
                pc = top_at as usize;
            }
            Op::LoopEnd { frame } => mask = stack.pop().unwrap_or(ALL) & !masks[frame as usize],
            Op::Break { lp } => {
                masks[lp as usize] |= mask;
                mask = 0;
            }
            Op::Continue { lp } => {
                masks[lp as usize + 1] |= mask;
                mask = 0;
            }
        }
    }
    for (o, &r) in outputs.iter_mut().zip(&program.outputs) {
        *o = regs[r as usize];
    }
    Ok(())
}

/// The lanes where a boolean register is true, as mask bits.
#[inline]
fn truth(c: Quad) -> u8 {
    c.iter()
        .enumerate()
        .fold(0, |m, (l, &x)| if x != 0.0 { m | (1 << l) } else { m })
}
