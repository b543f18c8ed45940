//! Rust types the DSL accepts, and the naga types they lower to.
//!
//! Each DSL type knows its naga type and its layout in a uniform buffer (WGSL's
//! uniform-address-space rules, which for the types the DSL has are exactly std140),
//! so one Rust struct both declares a uniform block and writes the bytes a host uploads.

use crate::ir::ModuleBuilder;
use naga::{Handle, Scalar, ScalarKind, Type, TypeInner, VectorSize};

/// Size and alignment of a type in a uniform buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layout {
    /// Bytes the value occupies.
    pub size: u32,
    /// Required alignment of its offset.
    pub align: u32,
}

/// Rounds `offset` up to a multiple of `align` (a power of two).
pub const fn align_to(offset: u32, align: u32) -> u32 {
    offset.div_ceil(align) * align
}

/// A type that can cross into shader code: as a parameter, a result, a struct member.
#[diagnostic::on_unimplemented(
    message = "`{Self}` is not a type shader code can use",
    label = "not declared to the DSL",
    note = "shader code uses f32, i32, u32, bool, Vec2/Vec3/Vec4, Mat3/Mat4, texture handles, \
            and structs declared with #[derive(ShaderIo)] (stage inputs/outputs) or #[derive(Uniform)] (uniform blocks)"
)]
pub trait ShaderType {
    /// The naga type, added to (or found in) the module being built.
    fn ir_type(mb: &mut ModuleBuilder) -> Handle<Type>;
    /// Layout in a uniform buffer.
    const LAYOUT: Layout;
    /// Writes the value's bytes at the start of `out` (little-endian, `LAYOUT.size` bytes).
    fn write_uniform(&self, out: &mut [u8]);
}

/// A value that can be read back from the bytes [`ShaderType::write_uniform`] writes:
/// the DSL's scalars, vectors and matrices, and every struct declared with
/// `#[derive(ShaderIo)]` or `#[derive(Uniform)]` (the derives implement it). Texture
/// handles have no bytes and do not implement it. `toon_wgpu::eval` reads results
/// back through it.
pub trait ReadUniform: ShaderType + Sized {
    /// The value whose `write_uniform` bytes start `bytes` (little-endian, at least
    /// `LAYOUT.size` bytes; padding is ignored).
    fn read_uniform(bytes: &[u8]) -> Self;
}

fn read_f32s<const N: usize>(bytes: &[u8]) -> [f32; N] {
    core::array::from_fn(|i| f32::from_le_bytes(word_at(bytes, i * 4)))
}

fn word_at(bytes: &[u8], at: usize) -> [u8; 4] {
    [bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]]
}

/// A value that fits a uniform block's member: a `ShaderType` plus its WGSL spelling
/// (used in manifests and docs).
pub trait UniformMember: ShaderType {
    /// WGSL spelling of the type, e.g. `vec3<f32>`.
    const WGSL: &'static str;
}

fn scalar_type(mb: &mut ModuleBuilder, scalar: Scalar) -> Handle<Type> {
    mb.insert_type(None, TypeInner::Scalar(scalar))
}

fn vector_type(mb: &mut ModuleBuilder, size: VectorSize) -> Handle<Type> {
    mb.insert_type(
        None,
        TypeInner::Vector {
            size,
            scalar: Scalar::F32,
        },
    )
}

fn write_f32s(values: &[f32], out: &mut [u8]) {
    for (i, v) in values.iter().enumerate() {
        out[i * 4..i * 4 + 4].copy_from_slice(&v.to_le_bytes());
    }
}

macro_rules! scalar_shader_type {
    ($t:ty, $scalar:expr, $wgsl:literal) => {
        impl ShaderType for $t {
            fn ir_type(mb: &mut ModuleBuilder) -> Handle<Type> {
                scalar_type(mb, $scalar)
            }
            const LAYOUT: Layout = Layout { size: 4, align: 4 };
            fn write_uniform(&self, out: &mut [u8]) {
                out[..4].copy_from_slice(&self.to_le_bytes());
            }
        }
        impl UniformMember for $t {
            const WGSL: &'static str = $wgsl;
        }
        impl ReadUniform for $t {
            fn read_uniform(bytes: &[u8]) -> Self {
                <$t>::from_le_bytes(word_at(bytes, 0))
            }
        }
    };
}

scalar_shader_type!(f32, Scalar::F32, "f32");
scalar_shader_type!(i32, Scalar::I32, "i32");
scalar_shader_type!(u32, Scalar::U32, "u32");

impl ShaderType for bool {
    fn ir_type(mb: &mut ModuleBuilder) -> Handle<Type> {
        scalar_type(mb, Scalar::BOOL)
    }
    /// Booleans cannot live in host-shareable memory (WGSL); they are parameters and
    /// locals only, and the layout is never used for a uniform member.
    const LAYOUT: Layout = Layout { size: 4, align: 4 };
    fn write_uniform(&self, out: &mut [u8]) {
        out[..4].copy_from_slice(&u32::from(*self).to_le_bytes());
    }
}
impl ReadUniform for bool {
    /// Any non-zero word is `true`.
    fn read_uniform(bytes: &[u8]) -> Self {
        u32::from_le_bytes(word_at(bytes, 0)) != 0
    }
}

macro_rules! vector_shader_type {
    ($t:ty, $size:expr, $layout:expr, $wgsl:literal) => {
        impl ShaderType for $t {
            fn ir_type(mb: &mut ModuleBuilder) -> Handle<Type> {
                vector_type(mb, $size)
            }
            const LAYOUT: Layout = $layout;
            fn write_uniform(&self, out: &mut [u8]) {
                write_f32s(&self.to_array(), out);
            }
        }
        impl UniformMember for $t {
            const WGSL: &'static str = $wgsl;
        }
        impl ReadUniform for $t {
            fn read_uniform(bytes: &[u8]) -> Self {
                <$t>::from_array(read_f32s(bytes))
            }
        }
    };
}

vector_shader_type!(
    glam::Vec2,
    VectorSize::Bi,
    Layout { size: 8, align: 8 },
    "vec2<f32>"
);
vector_shader_type!(
    glam::Vec3,
    VectorSize::Tri,
    Layout {
        size: 12,
        align: 16
    },
    "vec3<f32>"
);
vector_shader_type!(
    glam::Vec4,
    VectorSize::Quad,
    Layout {
        size: 16,
        align: 16
    },
    "vec4<f32>"
);

impl ShaderType for glam::Mat3 {
    fn ir_type(mb: &mut ModuleBuilder) -> Handle<Type> {
        mb.insert_type(
            None,
            TypeInner::Matrix {
                columns: VectorSize::Tri,
                rows: VectorSize::Tri,
                scalar: Scalar::F32,
            },
        )
    }
    /// Three `vec3` columns, each padded to 16 bytes.
    const LAYOUT: Layout = Layout {
        size: 48,
        align: 16,
    };
    fn write_uniform(&self, out: &mut [u8]) {
        for (i, column) in self.to_cols_array_2d().iter().enumerate() {
            write_f32s(column, &mut out[i * 16..]);
        }
    }
}
impl UniformMember for glam::Mat3 {
    const WGSL: &'static str = "mat3x3<f32>";
}
impl ReadUniform for glam::Mat3 {
    fn read_uniform(bytes: &[u8]) -> Self {
        let column = |i: usize| glam::Vec3::from_array(read_f32s(&bytes[i * 16..]));
        glam::Mat3::from_cols(column(0), column(1), column(2))
    }
}

impl ShaderType for glam::Mat4 {
    fn ir_type(mb: &mut ModuleBuilder) -> Handle<Type> {
        mb.insert_type(
            None,
            TypeInner::Matrix {
                columns: VectorSize::Quad,
                rows: VectorSize::Quad,
                scalar: Scalar::F32,
            },
        )
    }
    const LAYOUT: Layout = Layout {
        size: 64,
        align: 16,
    };
    fn write_uniform(&self, out: &mut [u8]) {
        write_f32s(&self.to_cols_array(), out);
    }
}
impl UniformMember for glam::Mat4 {
    const WGSL: &'static str = "mat4x4<f32>";
}
impl ReadUniform for glam::Mat4 {
    fn read_uniform(bytes: &[u8]) -> Self {
        glam::Mat4::from_cols_array(&read_f32s(bytes))
    }
}

/// One member of a struct declared to the DSL, as the derives describe it.
#[derive(Clone, Debug)]
pub struct MemberInfo {
    /// Rust field name (kept as the member name in every target).
    pub name: &'static str,
    /// Adds the member's naga type.
    pub ir_type: fn(&mut ModuleBuilder) -> Handle<Type>,
    /// Layout of the member's type.
    pub layout: Layout,
    /// WGSL spelling of the member's type.
    pub wgsl: &'static str,
    /// Stage input/output binding, for IO structs.
    pub binding: Option<naga::Binding>,
    /// The range a uniform member's host keeps it in (`#[range]`), if it declares one.
    pub range: Option<MemberRange>,
    /// What the member means (`#[semantic(NAME)]`), if it declares it.
    pub semantic: Option<super::declare::Semantic>,
    /// The colour space of a uniform member that is a colour (`#[color]`).
    pub color: Option<super::declare::ColorSpace>,
}

/// A uniform member's contract, declared with `#[range(LO, HI)]` or
/// `#[range(LO, HI, nan = V)]` on a `#[derive(Uniform)]` field, either followed by
/// `, wrap`: every component the host uploads lies in `[lo, hi]`.
/// [`UniformBlock::to_bytes`] enforces it with the DSL's own guards: by default
/// `dsl::stable::sanitize` (values below `lo` and `-inf` become `lo`, values above `hi`
/// and `+inf` become `hi`, NaN becomes `if_nan`); with `wrap`, `dsl::stable::wrap_stable`
/// (values outside the range move by whole periods `hi - lo` into it, as angles do, and
/// NaN and ±inf become `if_nan`). A program may leave out the guards that such values
/// already satisfy (`ir::facts`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MemberRange {
    /// The least value.
    pub lo: f32,
    /// The greatest value.
    pub hi: f32,
    /// What NaN becomes (inside the range), and with `wrap` what ±inf become.
    pub if_nan: f32,
    /// Whether values outside the range are brought into it by whole periods
    /// (`hi - lo`) rather than clamped: for angles.
    pub wrap: bool,
}

/// A declared range is written as constants in the source; NaN bounds would make every
/// comparison false, so the derive's values are never NaN.
impl Eq for MemberRange {}

/// Whether a naga scalar kind is a float (used when lowering literals and casts).
pub(crate) fn is_float(kind: ScalarKind) -> bool {
    matches!(kind, ScalarKind::Float | ScalarKind::AbstractFloat)
}

/// Layout of a struct with members of `layouts`, by WGSL's uniform rules (a struct
/// aligns to at least 16 bytes and its size rounds up to its alignment).
pub const fn struct_layout(layouts: &[Layout]) -> Layout {
    let mut offset = 0;
    let mut align = 16;
    let mut i = 0;
    while i < layouts.len() {
        offset = align_to(offset, layouts[i].align) + layouts[i].size;
        if layouts[i].align > align {
            align = layouts[i].align;
        }
        i += 1;
    }
    Layout {
        size: align_to(offset, align),
        align,
    }
}

/// Offset of member `index` of a struct with members of `layouts`.
pub const fn member_offset(layouts: &[Layout], index: usize) -> u32 {
    let mut offset = 0;
    let mut i = 0;
    while i < index {
        offset = align_to(offset, layouts[i].align) + layouts[i].size;
        i += 1;
    }
    align_to(offset, layouts[index].align)
}

/// The naga struct type of a struct declared to the DSL. For stage IO structs
/// (`io`), members keep their bindings, and integer members are interpolated flat as
/// WGSL requires.
pub fn struct_type(
    mb: &mut ModuleBuilder,
    name: &str,
    members: &[MemberInfo],
    io: bool,
) -> Handle<Type> {
    let layouts: Vec<Layout> = members.iter().map(|m| m.layout).collect();
    let naga_members = members
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let ty = (m.ir_type)(mb);
            let mut binding = if io { m.binding.clone() } else { None };
            if let Some(naga::Binding::Location {
                interpolation,
                sampling,
                ..
            }) = &mut binding
            {
                let float = mb.module.types[ty]
                    .inner
                    .scalar()
                    .is_some_and(|s| is_float(s.kind));
                if !float {
                    *interpolation = Some(naga::Interpolation::Flat);
                    *sampling = None;
                }
            }
            naga::StructMember {
                name: Some(m.name.to_owned()),
                ty,
                binding,
                offset: member_offset(&layouts, i),
            }
        })
        .collect();
    let span = struct_layout(&layouts).size;
    let handle = mb.insert_type(
        Some(name),
        TypeInner::Struct {
            members: naga_members,
            span,
        },
    );
    mb.declarations
        .structs
        .entry(name.to_owned())
        .or_insert_with(|| super::declare::StructDecl {
            members: members
                .iter()
                .map(|m| super::declare::MemberDecl {
                    name: m.name.to_owned(),
                    semantic: m.semantic,
                    range: m.range,
                    color: m.color,
                })
                .collect(),
            default_bytes: None,
        });
    if !io {
        for (i, m) in members.iter().enumerate() {
            if let Some(range) = m.range {
                mb.contracts.insert(
                    (handle, i as u32),
                    crate::ir::facts::Range::kept_in(range.lo, range.hi),
                );
            }
        }
    }
    handle
}

/// A uniform block declared with `#[derive(Uniform)]`: its bytes, as a host uploads them.
pub trait UniformBlock: ShaderType + Sized {
    /// The block with every member that declares a [`MemberRange`] kept in it: what the
    /// shaders are built to receive. Members without a range are unchanged.
    fn kept_in_range(&self) -> Self;

    /// The block's bytes by WGSL's uniform layout (std140 for the DSL's types), padding
    /// zeroed, with each member kept in its declared range first ([`Self::kept_in_range`]).
    fn to_bytes(&self) -> Vec<u8> {
        let mut out = vec![0; Self::LAYOUT.size as usize];
        self.kept_in_range().write_uniform(&mut out);
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn round_trip<T: ReadUniform + PartialEq + core::fmt::Debug>(value: T) {
        let mut bytes = vec![0xAB; T::LAYOUT.size as usize];
        value.write_uniform(&mut bytes);
        assert_eq!(T::read_uniform(&bytes), value);
    }

    #[test]
    fn read_uniform_inverts_write_uniform() {
        round_trip(-0.0f32);
        round_trip(i32::MIN);
        round_trip(u32::MAX);
        round_trip(true);
        round_trip(glam::Vec3::new(1.0, -2.0, f32::from_bits(1)));
        round_trip(glam::Vec4::new(1.0, 2.0, 3.0, 4.0));
        round_trip(glam::Mat3::from_cols_array(&[
            1., 2., 3., 4., 5., 6., 7., 8., 9.,
        ]));
        round_trip(glam::Mat4::from_cols_array(&core::array::from_fn(|i| {
            i as f32
        })));
    }

    #[test]
    fn a_float_after_a_vec3_packs_into_its_fourth_slot() {
        let layouts = [
            glam::Vec3::LAYOUT,
            f32::LAYOUT,
            glam::Vec2::LAYOUT,
            glam::Mat4::LAYOUT,
            glam::Mat3::LAYOUT,
        ];
        let offsets: Vec<u32> = (0..layouts.len())
            .map(|i| member_offset(&layouts, i))
            .collect();
        assert_eq!(offsets, vec![0, 12, 16, 32, 96]);
        assert_eq!(struct_layout(&layouts).size, 144);
    }

    #[test]
    fn struct_size_rounds_up_to_sixteen() {
        assert_eq!(struct_layout(&[f32::LAYOUT]).size, 16);
        assert_eq!(
            struct_layout(&[glam::Vec3::LAYOUT, f32::LAYOUT, f32::LAYOUT]).size,
            32
        );
    }
}
