//! Values that cross between the host and an evaluated function: their types, and how
//! they are packed into the 32-bit words the generated entry points read and write.
//!
//! Every value travels as whole `u32` words with no padding: a `Vec3` is three words,
//! not the sixteen bytes std430 would give it in an array, a `Mat3` nine (column after
//! column), a `bool` one word (0 or 1, since booleans cannot live in host-shareable
//! memory), and a struct its members' words in declaration order. The generated code
//! reassembles each argument with bitcasts, so what reaches the function is bit for bit
//! what the caller gave (subnormals, `-0.0`, NaN payloads, large integers), and the same
//! holds for the result on the way back.
//!
//! [`GpuValue`] is implemented for every DSL value type: `f32`, `i32`, `u32`, `bool`,
//! `Vec2`..`Vec4`, `Mat3`, `Mat4`, and every struct declared with `#[derive(ShaderIo)]`
//! or `#[derive(Uniform)]`. A value's words are the 32-bit words of its
//! [`ShaderType::write_uniform`] bytes, member by member, skipping the padding; a result
//! is rebuilt with [`ReadUniform::read_uniform`]. A `Uniform` struct *argument* is
//! passed exactly as given (not [`UniformBlock::to_bytes`], which keeps members in their
//! `#[range]`): call the CPU function with the same value. A uniform *binding* of an
//! entry point is uploaded with `to_bytes()`, as a host uploads it (see
//! [`crate::eval::Bind::uniform`]).
//!
//! [`UniformBlock::to_bytes`]: toon_core::ir::UniformBlock::to_bytes

use std::any::TypeId;
use std::cell::RefCell;
use std::collections::HashMap;
use std::rc::Rc;

use toon_core::ir::{ModuleBuilder, ReadUniform, ShaderType};
use toon_core::naga;

/// A type an evaluated function may take or return, as the harness sees it.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub enum ValueType {
    /// `f32`.
    F32,
    /// `i32`.
    I32,
    /// `u32`.
    U32,
    /// `bool`, one word holding 0 or 1.
    Bool,
    /// `vec2<f32>`.
    Vec2,
    /// `vec3<f32>`.
    Vec3,
    /// `vec4<f32>`.
    Vec4,
    /// `mat3x3<f32>`, nine words, column after column.
    Mat3,
    /// `mat4x4<f32>`, sixteen words, column after column.
    Mat4,
    /// A struct declared to the DSL (`#[derive(ShaderIo)]` or `#[derive(Uniform)]`),
    /// its members' words in order.
    Struct(StructType),
}

/// A struct's name and members, as the harness compares and transfers it.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct StructType {
    /// The struct's name (the Rust name).
    pub name: String,
    /// Its members, in declaration order.
    pub members: Vec<StructMember>,
    /// Its size by WGSL's uniform layout, in bytes.
    pub size: u32,
}

/// One member of a [`StructType`].
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct StructMember {
    /// The member's name.
    pub name: String,
    /// Its type.
    pub ty: ValueType,
    /// Its byte offset by WGSL's uniform layout (what `write_uniform` writes).
    pub offset: u32,
}

impl ValueType {
    /// The 32-bit words one value occupies in the packed buffers.
    pub fn words(&self) -> usize {
        match self {
            ValueType::F32 | ValueType::I32 | ValueType::U32 | ValueType::Bool => 1,
            ValueType::Vec2 => 2,
            ValueType::Vec3 => 3,
            ValueType::Vec4 => 4,
            ValueType::Mat3 => 9,
            ValueType::Mat4 => 16,
            ValueType::Struct(s) => s.members.iter().map(|m| m.ty.words()).sum(),
        }
    }

    /// Whether every word is an `f32` bit pattern (so a subnormal may be among them).
    pub fn is_float(&self) -> bool {
        match self {
            ValueType::I32 | ValueType::U32 | ValueType::Bool => false,
            ValueType::Struct(s) => s.members.iter().all(|m| m.ty.is_float()),
            _ => true,
        }
    }

    /// Whether each word, in order, is an `f32` bit pattern.
    pub fn float_words(&self) -> Vec<bool> {
        match self {
            ValueType::Struct(s) => s.members.iter().flat_map(|m| m.ty.float_words()).collect(),
            other => vec![other.is_float(); other.words()],
        }
    }

    /// The WGSL spelling (a struct's name), as error messages show signatures.
    pub fn wgsl(&self) -> String {
        match self {
            ValueType::F32 => "f32".into(),
            ValueType::I32 => "i32".into(),
            ValueType::U32 => "u32".into(),
            ValueType::Bool => "bool".into(),
            ValueType::Vec2 => "vec2<f32>".into(),
            ValueType::Vec3 => "vec3<f32>".into(),
            ValueType::Vec4 => "vec4<f32>".into(),
            ValueType::Mat3 => "mat3x3<f32>".into(),
            ValueType::Mat4 => "mat4x4<f32>".into(),
            ValueType::Struct(s) => s.name.clone(),
        }
    }

    /// The type with a struct's members spelled out (`Varyings { clip: vec4<f32>, .. }`),
    /// for messages about two structs that differ.
    pub fn describe(&self) -> String {
        match self {
            ValueType::Struct(s) => {
                let members: Vec<String> = s
                    .members
                    .iter()
                    .map(|m| format!("{}: {}", m.name, m.ty.describe()))
                    .collect();
                format!("{} {{ {} }}", s.name, members.join(", "))
            }
            other => other.wgsl(),
        }
    }

    /// The harness type for a naga type that is not a struct, if it is one the harness
    /// can transfer ([`ValueType::of`] takes structs too).
    pub fn from_naga(inner: &naga::TypeInner) -> Option<ValueType> {
        use naga::{ScalarKind as K, TypeInner as T, VectorSize as S};
        match inner {
            T::Scalar(s) if s.width == 4 || s.kind == K::Bool => match s.kind {
                K::Float => Some(ValueType::F32),
                K::Sint => Some(ValueType::I32),
                K::Uint => Some(ValueType::U32),
                K::Bool => Some(ValueType::Bool),
                _ => None,
            },
            T::Vector { size, scalar } if *scalar == naga::Scalar::F32 => Some(match size {
                S::Bi => ValueType::Vec2,
                S::Tri => ValueType::Vec3,
                S::Quad => ValueType::Vec4,
            }),
            T::Matrix {
                columns,
                rows,
                scalar,
            } if *scalar == naga::Scalar::F32 && columns == rows => match columns {
                S::Tri => Some(ValueType::Mat3),
                S::Quad => Some(ValueType::Mat4),
                S::Bi => None,
            },
            _ => None,
        }
    }

    /// The harness type of the type `ty` of `module`, structs included, if the harness
    /// can transfer it.
    pub fn of(module: &naga::Module, ty: naga::Handle<naga::Type>) -> Option<ValueType> {
        let t = &module.types[ty];
        match &t.inner {
            naga::TypeInner::Struct { members, span } => {
                let members = members
                    .iter()
                    .map(|m| {
                        Some(StructMember {
                            name: m.name.clone().unwrap_or_default(),
                            ty: ValueType::of(module, m.ty)?,
                            offset: m.offset,
                        })
                    })
                    .collect::<Option<Vec<_>>>()?;
                Some(ValueType::Struct(StructType {
                    name: t.name.clone().unwrap_or_default(),
                    members,
                    size: *span,
                }))
            }
            other => ValueType::from_naga(other),
        }
    }

    /// Size in bytes by WGSL's uniform layout (what `write_uniform` writes).
    pub(crate) fn uniform_size(&self) -> u32 {
        match self {
            ValueType::Mat3 => 48,
            ValueType::Mat4 => 64,
            ValueType::Struct(s) => s.size,
            other => 4 * other.words() as u32,
        }
    }

    /// The byte offset, in the `write_uniform` layout, of each of the value's words.
    pub(crate) fn word_offsets(&self, base: u32, out: &mut Vec<u32>) {
        match self {
            ValueType::Mat3 | ValueType::Mat4 => {
                let n = if *self == ValueType::Mat3 { 3 } else { 4 };
                for column in 0..n {
                    for row in 0..n {
                        out.push(base + 16 * column + 4 * row);
                    }
                }
            }
            ValueType::Struct(s) => {
                for m in &s.members {
                    m.ty.word_offsets(base + m.offset, out);
                }
            }
            other => out.extend((0..other.words() as u32).map(|k| base + 4 * k)),
        }
    }
}

/// A value the GPU evaluation harness can pass to a function or read back from it.
///
/// Implemented for every type that is a [`ShaderType`] with [`ReadUniform`]: `f32`,
/// `i32`, `u32`, `bool`, glam's `Vec2`, `Vec3`, `Vec4`, `Mat3`, `Mat4`, and every
/// struct declared with `#[derive(ShaderIo)]` or `#[derive(Uniform)]`.
pub trait GpuValue: Copy + 'static {
    /// Its type in function signatures.
    fn value_type() -> ValueType;
    /// How many words it packs into (`value_type().words()`).
    fn words() -> usize;
    /// Appends its `words()` words to `out`.
    fn write(&self, out: &mut Vec<u32>);
    /// The value from exactly `words()` words.
    fn read(words: &[u32]) -> Self;
}

/// A type's harness type and where its words lie in its `write_uniform` bytes.
struct Shape {
    ty: ValueType,
    offsets: Vec<u32>,
    size: usize,
}

thread_local! {
    static SHAPES: RefCell<HashMap<TypeId, Rc<Shape>>> = RefCell::new(HashMap::new());
}

/// The shape of `T`, from its naga type, computed once per thread.
fn shape<T: ShaderType + 'static>() -> Rc<Shape> {
    if let Some(shape) = SHAPES.with(|s| s.borrow().get(&TypeId::of::<T>()).cloned()) {
        return shape;
    }
    let mut mb = ModuleBuilder::new();
    let handle = T::ir_type(&mut mb);
    let ty = ValueType::of(mb.module(), handle).unwrap_or_else(|| {
        // Every DSL type with `ReadUniform` maps; only a hand-written impl could not.
        panic!(
            "`{}` implements ShaderType and ReadUniform but its naga type {:?} is not one \
             the evaluation harness transfers",
            std::any::type_name::<T>(),
            mb.module().types[handle].inner
        )
    });
    let mut offsets = Vec::new();
    ty.word_offsets(0, &mut offsets);
    let size = (T::LAYOUT.size.max(ty.uniform_size())) as usize;
    let shape = Rc::new(Shape { ty, offsets, size });
    SHAPES.with(|s| s.borrow_mut().insert(TypeId::of::<T>(), shape.clone()));
    shape
}

impl<T: ShaderType + ReadUniform + Copy + 'static> GpuValue for T {
    fn value_type() -> ValueType {
        shape::<T>().ty.clone()
    }

    fn words() -> usize {
        shape::<T>().offsets.len()
    }

    fn write(&self, out: &mut Vec<u32>) {
        let shape = shape::<T>();
        let mut bytes = vec![0u8; shape.size];
        self.write_uniform(&mut bytes);
        out.extend(shape.offsets.iter().map(|&at| {
            let at = at as usize;
            u32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]])
        }));
    }

    fn read(words: &[u32]) -> Self {
        let shape = shape::<T>();
        let mut bytes = vec![0u8; shape.size];
        for (&at, word) in shape.offsets.iter().zip(words) {
            bytes[at as usize..at as usize + 4].copy_from_slice(&word.to_le_bytes());
        }
        T::read_uniform(&bytes)
    }
}

/// The value arguments of one call, as a tuple in parameter order: `(f32, Vec2)`, or
/// `(f32,)` for one argument, `()` for none; tuples of up to 16 values. For more, or
/// for arguments chosen at run time, use [`Args`].
///
/// Texture and sampler parameters are not part of the tuple; they are bound once per
/// batch (see [`crate::eval::Call::texture`]).
pub trait GpuArgs: Copy {
    /// The types, in parameter order.
    fn types() -> Vec<ValueType>;
    /// Appends every argument's words to `out`, in order.
    fn write(&self, out: &mut Vec<u32>);
    /// The arguments from their words (as many as `types()` take together).
    fn read(words: &[u32]) -> Self;
}

macro_rules! args_tuple {
    ($($name:ident),*) => {
        impl<$($name: GpuValue),*> GpuArgs for ($($name,)*) {
            fn types() -> Vec<ValueType> {
                vec![$($name::value_type()),*]
            }
            #[allow(non_snake_case, unused_variables)]
            fn write(&self, out: &mut Vec<u32>) {
                let ($($name,)*) = self;
                $(GpuValue::write($name, out);)*
            }
            #[allow(unused_assignments, unused_mut, unused_variables, clippy::unused_unit)]
            fn read(words: &[u32]) -> Self {
                let mut at = 0;
                ($({
                    let n = <$name as GpuValue>::words();
                    let value = <$name as GpuValue>::read(&words[at..at + n]);
                    at += n;
                    value
                },)*)
            }
        }
    };
}
args_tuple!();
args_tuple!(A);
args_tuple!(A, B);
args_tuple!(A, B, C);
args_tuple!(A, B, C, D);
args_tuple!(A, B, C, D, E);
args_tuple!(A, B, C, D, E, F);
args_tuple!(A, B, C, D, E, F, G);
args_tuple!(A, B, C, D, E, F, G, H);
args_tuple!(A, B, C, D, E, F, G, H, I);
args_tuple!(A, B, C, D, E, F, G, H, I, J);
args_tuple!(A, B, C, D, E, F, G, H, I, J, K);
args_tuple!(A, B, C, D, E, F, G, H, I, J, K, L);
args_tuple!(A, B, C, D, E, F, G, H, I, J, K, L, M);
args_tuple!(A, B, C, D, E, F, G, H, I, J, K, L, M, N);
args_tuple!(A, B, C, D, E, F, G, H, I, J, K, L, M, N, O);
args_tuple!(A, B, C, D, E, F, G, H, I, J, K, L, M, N, O, P);

/// The arguments of one call as a list built at run time: any number of values of any
/// [`GpuValue`] types, in parameter order.
///
/// ```
/// use toon_core::dsl::*;
/// use toon_wgpu::eval::{Args, ValueType};
///
/// let args = Args::new().with(1.5f32).with(Vec3::X).with(7u32);
/// assert_eq!(args.types(), [ValueType::F32, ValueType::Vec3, ValueType::U32]);
/// assert_eq!(args.words().len(), 5);
/// // A tuple converts, and more can be pushed after it.
/// let mut more = Args::from((1.0f32, 2.0f32));
/// more.push(Vec2::ONE);
/// assert_eq!(more.len(), 3);
/// ```
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Args {
    types: Vec<ValueType>,
    words: Vec<u32>,
}

impl Args {
    /// No arguments.
    pub fn new() -> Args {
        Args::default()
    }

    /// These arguments with `value` after them.
    pub fn with<T: GpuValue>(mut self, value: T) -> Args {
        self.push(value);
        self
    }

    /// Appends `value` as the next argument.
    pub fn push<T: GpuValue>(&mut self, value: T) {
        self.types.push(T::value_type());
        GpuValue::write(&value, &mut self.words);
    }

    /// The arguments' types, in order.
    pub fn types(&self) -> &[ValueType] {
        &self.types
    }

    /// Every argument's words, in order.
    pub fn words(&self) -> &[u32] {
        &self.words
    }

    /// How many arguments there are.
    pub fn len(&self) -> usize {
        self.types.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.types.is_empty()
    }
}

impl<A: GpuArgs> From<A> for Args {
    fn from(args: A) -> Args {
        let mut words = Vec::new();
        args.write(&mut words);
        Args {
            types: A::types(),
            words,
        }
    }
}

/// Where a batch's records disagree: the index of the first record whose types differ
/// from the first record's, the first record's types and that record's.
#[doc(hidden)]
pub type RecordMismatch = (usize, Vec<ValueType>, Vec<ValueType>);

/// A batch of argument records: each record's types and words. Implemented for
/// [`GpuArgs`] tuples and for [`Args`]; the methods are the harness's.
pub trait Arguments {
    /// The types every record has (all of them the same).
    #[doc(hidden)]
    fn record_types<'r>(
        records: impl IntoIterator<Item = &'r Self>,
    ) -> Result<Vec<ValueType>, RecordMismatch>
    where
        Self: 'r;
    /// Appends this record's words to `out`.
    #[doc(hidden)]
    fn write_record(&self, out: &mut Vec<u32>);
}

impl<A: GpuArgs> Arguments for A {
    fn record_types<'r>(
        _: impl IntoIterator<Item = &'r Self>,
    ) -> Result<Vec<ValueType>, RecordMismatch>
    where
        Self: 'r,
    {
        Ok(A::types())
    }
    fn write_record(&self, out: &mut Vec<u32>) {
        self.write(out);
    }
}

/// The types of `records` of [`Args`], all the same, or where they differ.
fn args_types<'r>(
    records: impl IntoIterator<Item = &'r Args>,
) -> Result<Vec<ValueType>, RecordMismatch> {
    let mut first: Option<&'r [ValueType]> = None;
    for (i, record) in records.into_iter().enumerate() {
        match first {
            None => first = Some(&record.types),
            Some(types) if types != record.types.as_slice() => {
                return Err((i, types.to_vec(), record.types.clone()))
            }
            Some(_) => {}
        }
    }
    Ok(first.map(<[ValueType]>::to_vec).unwrap_or_default())
}

impl Arguments for Args {
    fn record_types<'r>(
        records: impl IntoIterator<Item = &'r Self>,
    ) -> Result<Vec<ValueType>, RecordMismatch> {
        args_types(records)
    }
    fn write_record(&self, out: &mut Vec<u32>) {
        out.extend_from_slice(&self.words);
    }
}

/// The stage inputs of an entry point, one record per vertex or fragment: a single
/// value for an entry point with one stage-input parameter (a `ShaderIo` struct, say),
/// or [`Args`] for several (`#[location]` and `#[builtin]` parameters in order).
pub trait StageInputs {
    /// As [`Arguments::record_types`].
    #[doc(hidden)]
    fn record_types<'r>(
        records: impl IntoIterator<Item = &'r Self>,
    ) -> Result<Vec<ValueType>, RecordMismatch>
    where
        Self: 'r;
    /// As [`Arguments::write_record`].
    #[doc(hidden)]
    fn write_record(&self, out: &mut Vec<u32>);
}

impl<V: GpuValue> StageInputs for V {
    fn record_types<'r>(
        _: impl IntoIterator<Item = &'r Self>,
    ) -> Result<Vec<ValueType>, RecordMismatch>
    where
        Self: 'r,
    {
        Ok(vec![V::value_type()])
    }
    fn write_record(&self, out: &mut Vec<u32>) {
        GpuValue::write(self, out);
    }
}

impl StageInputs for Args {
    fn record_types<'r>(
        records: impl IntoIterator<Item = &'r Self>,
    ) -> Result<Vec<ValueType>, RecordMismatch> {
        args_types(records)
    }
    fn write_record(&self, out: &mut Vec<u32>) {
        out.extend_from_slice(&self.words);
    }
}

/// The harness type of any DSL type (texture handles aside).
pub(crate) fn value_type_of<T: ShaderType + 'static>() -> ValueType {
    shape::<T>().ty.clone()
}

/// A signature as error messages show it: `(f32, vec2<f32>) -> f32`.
pub(crate) fn signature(params: &[String], result: &str) -> String {
    format!("({}) -> {result}", params.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;
    use toon_core::dsl::{Mat3, Mat4, Vec2, Vec3, Vec4};

    fn round_trip<A: GpuArgs + PartialEq + std::fmt::Debug>(args: A) {
        let mut words = Vec::new();
        args.write(&mut words);
        let expected: usize = A::types().iter().map(|t| t.words()).sum();
        assert_eq!(words.len(), expected, "{args:?}");
        assert_eq!(A::read(&words), args);
    }

    #[test]
    fn values_pack_densely_and_come_back_bit_for_bit() {
        round_trip((1.5f32, Vec3::new(-0.0, f32::from_bits(1), 3.0), true));
        round_trip((i32::MIN, u32::MAX, Vec2::new(7.0, -8.0), Vec4::ONE));
        round_trip(());
        let m3 = Mat3::from_cols_array(&[1., 2., 3., 4., 5., 6., 7., 8., 9.]);
        let m4 = Mat4::from_cols_array(&std::array::from_fn(|i| i as f32 - 8.0));
        round_trip((m3, m4, 1u32, 2i32, 3.0f32, Vec2::X, Vec3::Y, Vec4::Z, false));
        let mut words = Vec::new();
        (-0.0f32, Vec3::new(1.0, 2.0, 3.0), 5u32).write(&mut words);
        assert_eq!(
            words,
            [
                0x8000_0000,
                1f32.to_bits(),
                2f32.to_bits(),
                3f32.to_bits(),
                5
            ]
        );
        // A Mat3's words are its nine components, column after column, without the
        // padding its uniform layout has after each column.
        let mut words = Vec::new();
        GpuValue::write(&m3, &mut words);
        assert_eq!(words, m3.to_cols_array().map(f32::to_bits));
    }

    #[test]
    fn naga_types_map_to_harness_types_and_back() {
        let mut mb = ModuleBuilder::new();
        let types = [
            (f32::ir_type(&mut mb), ValueType::F32),
            (i32::ir_type(&mut mb), ValueType::I32),
            (u32::ir_type(&mut mb), ValueType::U32),
            (bool::ir_type(&mut mb), ValueType::Bool),
            (Vec2::ir_type(&mut mb), ValueType::Vec2),
            (Vec3::ir_type(&mut mb), ValueType::Vec3),
            (Vec4::ir_type(&mut mb), ValueType::Vec4),
            (Mat3::ir_type(&mut mb), ValueType::Mat3),
            (Mat4::ir_type(&mut mb), ValueType::Mat4),
        ];
        for (handle, ty) in types {
            assert_eq!(ValueType::of(mb.module(), handle), Some(ty));
        }
        let mat2 = naga::TypeInner::Matrix {
            columns: naga::VectorSize::Bi,
            rows: naga::VectorSize::Bi,
            scalar: naga::Scalar::F32,
        };
        assert_eq!(ValueType::from_naga(&mat2), None);
    }

    #[test]
    fn args_check_that_every_record_has_the_same_types() {
        let records = [
            Args::new().with(1.0f32),
            Args::new().with(2.0f32),
            Args::new().with(3u32),
        ];
        assert_eq!(
            <Args as Arguments>::record_types(&records),
            Err((2, vec![ValueType::F32], vec![ValueType::U32]))
        );
        assert_eq!(
            <Args as Arguments>::record_types(&records[..2]),
            Ok(vec![ValueType::F32])
        );
    }
}
