//! The intrinsic table: the single source of truth for every intrinsic's CPU form, its
//! naga lowering, its spelling per target and its documentation.
//!
//! Each row generates a module of the intrinsic's name (beside the function of that
//! name, which lives in [`crate::dsl::math`] or [`crate::dsl::texture`]) holding `quad`
//! and `pair` (the CPU form the lane twins call, one generic function for every width)
//! and `ir_call` (the lowering the IR twins call), so
//! a call in a `#[shader]` body resolves the same way whether it names an intrinsic or
//! another shader function. `docs/dsl.md` is generated from [`TABLE`] and checked
//! against it by a test.

use crate::ir::Lowering;
use naga::{DerivativeAxis as Axis, DerivativeControl as Ctrl, MathFunction as M, VectorSize};

/// How one target spells an intrinsic (what a reader finds in the emitted text).
#[derive(Clone, Copy, Debug)]
pub struct Spelling {
    /// WGSL.
    pub wgsl: &'static str,
    /// GLSL ES 3.00.
    pub glsl: &'static str,
    /// HLSL.
    pub hlsl: &'static str,
    /// MSL.
    pub msl: &'static str,
    /// SPIR-V (GLSL.std.450 instruction or core opcode, as `spirv-dis` prints it).
    pub spirv: &'static str,
}

/// One row of the intrinsic table.
#[derive(Clone, Copy, Debug)]
pub struct IntrinsicInfo {
    /// The DSL name.
    pub name: &'static str,
    /// Parameter names, in order.
    pub params: &'static [&'static str],
    /// What the CPU computes (WGSL's definition) and its edge cases.
    pub semantics: &'static str,
    /// How it lowers to naga IR.
    pub lowering: Lowering,
    /// Its spelling in each target.
    pub spelling: Spelling,
}

macro_rules! intrinsics {
    ($( $name:ident ( $($param:ident),* ) = $cpu:path, $lowering:expr,
        [$wgsl:literal, $glsl:literal, $hlsl:literal, $msl:literal, $spirv:literal],
        $semantics:literal; )*) => {
        /// Every intrinsic, in documentation order.
        pub static TABLE: &[IntrinsicInfo] = &[$(
            IntrinsicInfo {
                name: stringify!($name),
                params: &[$(stringify!($param)),*],
                semantics: $semantics,
                lowering: $lowering,
                spelling: Spelling { wgsl: $wgsl, glsl: $glsl, hlsl: $hlsl, msl: $msl, spirv: $spirv },
            },
        )*];

        $(
            #[doc = concat!("The `", stringify!($name), "` intrinsic's twins: ", $semantics)]
            pub mod $name {
                #[allow(unused_imports)]
                use super::*;

                /// The CPU form, for uniform and lane arguments alike.
                pub use $cpu as quad;

                /// The same CPU form, called by the `pair` twins (eight lanes).
                pub use $cpu as pair;

                /// Lowers a call to naga IR.
                pub fn ir_call(
                    f: &mut $crate::ir::FnBuilder<'_>,
                    args: &[$crate::ir::Val],
                    loc: $crate::ir::Loc,
                ) -> $crate::ir::Val {
                    f.intrinsic(stringify!($name), $lowering, args, loc)
                }
            }
        )*
    };
}

intrinsics! {
    abs(x) = crate::dsl::math::abs, Lowering::Math(M::Abs), ["abs", "abs", "abs", "abs", "FAbs"],
        "|x|, componentwise.";
    sign(x) = crate::dsl::math::sign, Lowering::Math(M::Sign), ["sign", "sign", "sign", "sign", "FSign"],
        "1 for x > 0, -1 for x < 0, 0 for ±0 (and for NaN on the CPU).";
    floor(x) = crate::dsl::math::floor, Lowering::Math(M::Floor), ["floor", "floor", "floor", "floor", "Floor"],
        "Largest integer ≤ x.";
    ceil(x) = crate::dsl::math::ceil, Lowering::Math(M::Ceil), ["ceil", "ceil", "ceil", "ceil", "Ceil"],
        "Smallest integer ≥ x.";
    fract(x) = crate::dsl::math::fract, Lowering::Math(M::Fract), ["fract", "fract", "frac", "fract", "Fract"],
        "x - floor(x) (WGSL; in [0, 1) — not glam's x - trunc(x)).";
    trunc(x) = crate::dsl::math::trunc, Lowering::Math(M::Trunc), ["trunc", "trunc", "trunc", "trunc", "Trunc"],
        "x rounded toward zero.";
    round(x) = crate::dsl::math::round, Lowering::Math(M::Round), ["round", "roundEven", "round", "rint", "RoundEven"],
        "x rounded to the nearest integer, ties to even (unlike f32::round).";
    fmod(x, y) = crate::dsl::math::fmod, Lowering::Binary(crate::ir::BinOp::Rem), ["%", "trunc", "naga_mod", "fmod", "OpFRem"],
        "Truncated remainder x - y * trunc(x / y), computed as written (WGSL's `%` and what llvmpipe computes; not Rust's exact `%`), sign of x; GLSL and HLSL get `x - y * trunc(x / y)` written out, never GLSL's floored mod().";
    min(a, b) = crate::dsl::math::min, Lowering::Math(M::Min), ["min", "min", "min", "min", "FMin"],
        "Smaller of a and b, componentwise (a NaN operand gives the other on the CPU).";
    max(a, b) = crate::dsl::math::max, Lowering::Math(M::Max), ["max", "max", "max", "max", "FMax"],
        "Larger of a and b, componentwise.";
    clamp(x, lo, hi) = crate::dsl::math::clamp, Lowering::Math(M::Clamp), ["clamp", "clamp", "clamp", "clamp", "FClamp"],
        "min(max(x, lo), hi).";
    saturate(x) = crate::dsl::math::saturate, Lowering::Math(M::Saturate), ["saturate", "clamp", "saturate", "saturate", "FClamp"],
        "clamp(x, 0, 1).";
    mix(a, b, t) = crate::dsl::math::mix, Lowering::Math(M::Mix), ["mix", "mix", "lerp", "mix", "FMix"],
        "a * (1 - t) + b * t; t may be a scalar for vector a, b.";
    step(edge, x) = crate::dsl::math::step, Lowering::Math(M::Step), ["step", "step", "step", "step", "Step"],
        "1 if edge ≤ x, else 0 (NaN gives 0 here; SPIR-V's Step, `x < edge ? 0 : 1`, gives 1).";
    smoothstep(lo, hi, x) = crate::dsl::math::smoothstep, Lowering::Math(M::SmoothStep), ["smoothstep", "smoothstep", "smoothstep", "smoothstep", "SmoothStep"],
        "t = clamp((x - lo) / (hi - lo), 0, 1); t * t * (3 - 2t), computed literally: equal edges divide by zero and reversed edges give the reversed curve (WGSL's formula at run time, undefined in GLSL, SPIR-V and MSL); `smoothstep_stable` is defined for both. Constant edges with `lo >= hi` are an error at the call (WGSL rejects them).";
    sqrt(x) = crate::dsl::math::sqrt, Lowering::Math(M::Sqrt), ["sqrt", "sqrt", "sqrt", "sqrt", "Sqrt"],
        "Square root; NaN for x < 0.";
    inverse_sqrt(x) = crate::dsl::math::inverse_sqrt, Lowering::Math(M::InverseSqrt), ["inverseSqrt", "inversesqrt", "rsqrt", "rsqrt", "InverseSqrt"],
        "1 / sqrt(x).";
    pow(x, y) = crate::dsl::math::pow, Lowering::Math(M::Pow), ["pow", "pow", "pow", "pow", "Pow"],
        "x^y as exp2(y * log2(x)), within 0.54 ULP on the CPU; pow(x, 0) = 1 on the CPU, llvmpipe returns 0 for pow(0, y); NaN for x < 0.";
    exp(x) = crate::dsl::math::exp, Lowering::Math(M::Exp), ["exp", "exp", "exp", "exp", "Exp"],
        "e^x.";
    exp2(x) = crate::dsl::math::exp2, Lowering::Math(M::Exp2), ["exp2", "exp2", "exp2", "exp2", "Exp2"],
        "2^x (a polynomial within 0.54 ULP on the CPU).";
    log(x) = crate::dsl::math::log, Lowering::Math(M::Log), ["log", "log", "log", "log", "Log"],
        "Natural logarithm.";
    log2(x) = crate::dsl::math::log2, Lowering::Math(M::Log2), ["log2", "log2", "log2", "log2", "Log2"],
        "Base-2 logarithm (a polynomial within 0.51 ULP on the CPU).";
    sin(x) = crate::dsl::math::sin, Lowering::Math(M::Sin), ["sin", "sin", "sin", "sin", "Sin"],
        "Sine (radians).";
    cos(x) = crate::dsl::math::cos, Lowering::Math(M::Cos), ["cos", "cos", "cos", "cos", "Cos"],
        "Cosine (radians).";
    tan(x) = crate::dsl::math::tan, Lowering::Math(M::Tan), ["tan", "tan", "tan", "tan", "Tan"],
        "Tangent (radians).";
    atan2(y, x) = crate::dsl::math::atan2, Lowering::Math(M::Atan2), ["atan2", "atan", "atan2", "atan2", "Atan2"],
        "Angle of (x, y) in radians, WGSL argument order (y first).";
    length(v) = crate::dsl::math::length, Lowering::Geometric(M::Length), ["length", "length", "length", "length", "Length"],
        "sqrt(dot(v, v)); |v| for a scalar.";
    distance(a, b) = crate::dsl::math::distance, Lowering::Geometric(M::Distance), ["distance", "distance", "distance", "distance", "Distance"],
        "length(a - b).";
    dot(a, b) = crate::dsl::math::dot, Lowering::Geometric(M::Dot), ["dot", "dot", "dot", "dot", "OpDot"],
        "Sum of componentwise products.";
    cross(a, b) = crate::dsl::math::cross, Lowering::Geometric(M::Cross), ["cross", "cross", "cross", "cross", "Cross"],
        "Cross product of two Vec3.";
    normalize(v) = crate::dsl::math::normalize, Lowering::Geometric(M::Normalize), ["normalize", "normalize", "normalize", "normalize", "Normalize"],
        "v / length(v); the zero vector gives NaN.";
    reflect(e1, e2) = crate::dsl::math::reflect, Lowering::Geometric(M::Reflect), ["reflect", "reflect", "reflect", "reflect", "Reflect"],
        "e1 - 2 * dot(e2, e1) * e2.";
    less_than(a, b) = crate::dsl::math::less_than, Lowering::Binary(crate::ir::BinOp::Lt), ["<", "lessThan", "<", "<", "OpFOrdLessThan"],
        "Componentwise a < b of two vectors (or a vector and a scalar): a mask (BVec2..BVec4) for select; false where either side is NaN.";
    less_than_equal(a, b) = crate::dsl::math::less_than_equal, Lowering::Binary(crate::ir::BinOp::Le), ["<=", "lessThanEqual", "<=", "<=", "OpFOrdLessThanEqual"],
        "Componentwise a <= b; see less_than.";
    greater_than(a, b) = crate::dsl::math::greater_than, Lowering::Binary(crate::ir::BinOp::Gt), [">", "greaterThan", ">", ">", "OpFOrdGreaterThan"],
        "Componentwise a > b; see less_than.";
    greater_than_equal(a, b) = crate::dsl::math::greater_than_equal, Lowering::Binary(crate::ir::BinOp::Ge), [">=", "greaterThanEqual", ">=", ">=", "OpFOrdGreaterThanEqual"],
        "Componentwise a >= b; see less_than.";
    select(f, t, cond) = crate::dsl::math::select, Lowering::Select, ["select", "?", "?", "?", "OpSelect"],
        "t if cond else f (WGSL argument order: false value, true value, condition); a vector mask (less_than, ...) chooses per component.";
    ddx(x) = crate::dsl::math::ddx, Lowering::Derivative(Axis::X, Ctrl::None), ["dpdx", "dFdx", "ddx", "dfdx", "OpDPdx"],
        "Screen-space x derivative; the CPU computes the fine form (as llvmpipe does), 0 on uniform values.";
    ddy(x) = crate::dsl::math::ddy, Lowering::Derivative(Axis::Y, Ctrl::None), ["dpdy", "dFdy", "ddy", "dfdy", "OpDPdy"],
        "Screen-space y derivative (fine on the CPU).";
    fwidth(x) = crate::dsl::math::fwidth, Lowering::Derivative(Axis::Width, Ctrl::None), ["fwidth", "fwidth", "fwidth", "fwidth", "OpFwidth"],
        "|ddx(x)| + |ddy(x)|.";
    ddx_fine(x) = crate::dsl::math::ddx_fine, Lowering::Derivative(Axis::X, Ctrl::Fine), ["dpdxFine", "dFdx", "ddx_fine", "dfdx", "OpDPdxFine"],
        "x derivative per quad row: lanes 0,1 get P1-P0, lanes 2,3 get P3-P2.";
    ddy_fine(x) = crate::dsl::math::ddy_fine, Lowering::Derivative(Axis::Y, Ctrl::Fine), ["dpdyFine", "dFdy", "ddy_fine", "dfdy", "OpDPdyFine"],
        "y derivative per quad column: lanes 0,2 get P2-P0, lanes 1,3 get P3-P1.";
    fwidth_fine(x) = crate::dsl::math::fwidth_fine, Lowering::Derivative(Axis::Width, Ctrl::Fine), ["fwidthFine", "fwidth", "ddx_fine", "fwidth", "OpFwidthFine"],
        "|ddx_fine(x)| + |ddy_fine(x)|.";
    ddx_coarse(x) = crate::dsl::math::ddx_coarse, Lowering::Derivative(Axis::X, Ctrl::Coarse), ["dpdxCoarse", "dFdx", "ddx_coarse", "dfdx", "OpDPdxCoarse"],
        "One x derivative per quad, P1-P0.";
    ddy_coarse(x) = crate::dsl::math::ddy_coarse, Lowering::Derivative(Axis::Y, Ctrl::Coarse), ["dpdyCoarse", "dFdy", "ddy_coarse", "dfdy", "OpDPdyCoarse"],
        "One y derivative per quad, P2-P0.";
    fwidth_coarse(x) = crate::dsl::math::fwidth_coarse, Lowering::Derivative(Axis::Width, Ctrl::Coarse), ["fwidthCoarse", "fwidth", "ddx_coarse", "fwidth", "OpFwidthCoarse"],
        "|ddx_coarse(x)| + |ddy_coarse(x)|.";
    vec2(x, y) = crate::dsl::math::vec2, Lowering::Compose(VectorSize::Bi), ["vec2<f32>", "vec2", "float2", "float2", "OpCompositeConstruct"],
        "A Vec2 from two scalars (also written Vec2::new).";
    vec3(x, y, z) = crate::dsl::math::vec3, Lowering::Compose(VectorSize::Tri), ["vec3<f32>", "vec3", "float3", "float3", "OpCompositeConstruct"],
        "A Vec3 from three scalars (also written Vec3::new).";
    vec4(x, y, z, w) = crate::dsl::math::vec4, Lowering::Compose(VectorSize::Quad), ["vec4<f32>", "vec4", "float4", "float4", "OpCompositeConstruct"],
        "A Vec4 from four scalars (also written Vec4::new).";
    vec2_splat(x) = crate::dsl::math::vec2_splat, Lowering::Splat(VectorSize::Bi), ["vec2(", "vec2(", "float2", "float2", "OpCompositeConstruct"],
        "A Vec2 with both components x (also written Vec2::splat).";
    vec3_splat(x) = crate::dsl::math::vec3_splat, Lowering::Splat(VectorSize::Tri), ["vec3(", "vec3(", "float3", "float3", "OpCompositeConstruct"],
        "A Vec3 with every component x (also written Vec3::splat).";
    vec4_splat(x) = crate::dsl::math::vec4_splat, Lowering::Splat(VectorSize::Quad), ["vec4(", "vec4(", "float4", "float4", "OpCompositeConstruct"],
        "A Vec4 with every component x (also written Vec4::splat).";
    sample(texture, sampler, uv) = crate::dsl::texture::sample, Lowering::Sample, ["textureSample", "texture", "Sample", "sample", "OpImageSampleImplicitLod"],
        "Filtered texel at uv (fragment stage: the level comes from derivatives; textures have one level, so it is level 0).";
    sample_level(texture, sampler, uv, level) = crate::dsl::texture::sample_level, Lowering::SampleLevel, ["textureSampleLevel", "textureLod", "SampleLevel", "sample", "OpImageSampleExplicitLod"],
        "Filtered texel at uv at an explicit level (any stage; the vertex stage needs this form).";
}

/// The intrinsic table as markdown, as `docs/dsl.md` publishes it (a test keeps the two
/// identical).
pub fn markdown_table() -> String {
    let mut out = String::from(
        "| intrinsic | semantics (CPU = WGSL definition) | WGSL | GLSL ES 3.00 | HLSL | MSL | SPIR-V |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for row in TABLE {
        let s = row.spelling;
        out.push_str(&format!(
            "| `{}({})` | {} | `{}` | `{}` | `{}` | `{}` | `{}` |\n",
            row.name,
            row.params.join(", "),
            row.semantics.replace('|', "\\|"),
            s.wgsl,
            s.glsl,
            s.hlsl,
            s.msl,
            s.spirv,
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_every_row_has_spellings() {
        let mut names: Vec<_> = TABLE.iter().map(|r| r.name).collect();
        names.sort_unstable();
        let before = names.len();
        names.dedup();
        assert_eq!(before, names.len(), "duplicate intrinsic names");
        for row in TABLE {
            let s = row.spelling;
            for spelling in [s.wgsl, s.glsl, s.hlsl, s.msl, s.spirv] {
                assert!(!spelling.is_empty(), "{} lacks a spelling", row.name);
            }
        }
    }

    #[test]
    fn the_issue_list_of_intrinsics_is_all_there() {
        for name in [
            "abs",
            "sign",
            "floor",
            "ceil",
            "fract",
            "trunc",
            "round",
            "fmod",
            "min",
            "max",
            "clamp",
            "saturate",
            "mix",
            "step",
            "smoothstep",
            "sqrt",
            "inverse_sqrt",
            "pow",
            "exp",
            "exp2",
            "log",
            "log2",
            "sin",
            "cos",
            "tan",
            "atan2",
            "length",
            "distance",
            "dot",
            "cross",
            "normalize",
            "reflect",
            "select",
            "ddx",
            "ddy",
            "fwidth",
            "ddx_fine",
            "ddy_fine",
            "fwidth_fine",
            "ddx_coarse",
            "ddy_coarse",
            "fwidth_coarse",
        ] {
            assert!(TABLE.iter().any(|r| r.name == name), "{name} missing");
        }
    }
}
