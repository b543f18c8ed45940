//! Values that cross between the host and an evaluated function: their types, and how
//! they are packed into the 32-bit words the generated entry points read and write.
//!
//! Every value travels as whole `u32` words with no padding: a `Vec3` is three words,
//! not the sixteen bytes std430 would give it in an array, and a `bool` is one word
//! (0 or 1, since booleans cannot live in host-shareable memory). The generated code
//! reassembles each argument with bitcasts, so what reaches the function is bit for bit
//! what the caller gave (subnormals, `-0.0`, large integers), and the same holds for the
//! result on the way back.

use toon_core::dsl::{Vec2, Vec3, Vec4};
use toon_core::naga;

/// A type an evaluated function may take or return, as the harness sees it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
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
}

impl ValueType {
    /// The 32-bit words one value occupies in the packed buffers.
    pub const fn words(self) -> usize {
        match self {
            ValueType::F32 | ValueType::I32 | ValueType::U32 | ValueType::Bool => 1,
            ValueType::Vec2 => 2,
            ValueType::Vec3 => 3,
            ValueType::Vec4 => 4,
        }
    }

    /// Whether the words are `f32` bit patterns (so a subnormal may be among them).
    pub const fn is_float(self) -> bool {
        matches!(
            self,
            ValueType::F32 | ValueType::Vec2 | ValueType::Vec3 | ValueType::Vec4
        )
    }

    /// The WGSL spelling, as error messages show signatures.
    pub const fn wgsl(self) -> &'static str {
        match self {
            ValueType::F32 => "f32",
            ValueType::I32 => "i32",
            ValueType::U32 => "u32",
            ValueType::Bool => "bool",
            ValueType::Vec2 => "vec2<f32>",
            ValueType::Vec3 => "vec3<f32>",
            ValueType::Vec4 => "vec4<f32>",
        }
    }

    /// The harness type for a naga type, if it is one the harness can transfer.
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
            _ => None,
        }
    }

    /// The naga type of one value.
    pub(crate) fn naga(self) -> naga::TypeInner {
        use naga::{Scalar, TypeInner as T, VectorSize as S};
        let vector = |size| T::Vector {
            size,
            scalar: Scalar::F32,
        };
        match self {
            ValueType::F32 => T::Scalar(Scalar::F32),
            ValueType::I32 => T::Scalar(Scalar::I32),
            ValueType::U32 => T::Scalar(Scalar::U32),
            ValueType::Bool => T::Scalar(Scalar::BOOL),
            ValueType::Vec2 => vector(S::Bi),
            ValueType::Vec3 => vector(S::Tri),
            ValueType::Vec4 => vector(S::Quad),
        }
    }
}

/// A value the GPU evaluation harness can pass to a function or read back from it.
///
/// Implemented for `f32`, `i32`, `u32`, `bool` and glam's `Vec2`, `Vec3`, `Vec4`: the
/// DSL's value types that fit in a storage buffer word by word.
pub trait GpuValue: Copy {
    /// Its type in function signatures.
    const TYPE: ValueType;
    /// Appends its `TYPE.words()` words to `out`.
    fn write(&self, out: &mut Vec<u32>);
    /// The value from exactly `TYPE.words()` words.
    fn read(words: &[u32]) -> Self;
}

impl GpuValue for f32 {
    const TYPE: ValueType = ValueType::F32;
    fn write(&self, out: &mut Vec<u32>) {
        out.push(self.to_bits());
    }
    fn read(words: &[u32]) -> Self {
        f32::from_bits(words[0])
    }
}

impl GpuValue for i32 {
    const TYPE: ValueType = ValueType::I32;
    fn write(&self, out: &mut Vec<u32>) {
        out.push(*self as u32);
    }
    fn read(words: &[u32]) -> Self {
        words[0] as i32
    }
}

impl GpuValue for u32 {
    const TYPE: ValueType = ValueType::U32;
    fn write(&self, out: &mut Vec<u32>) {
        out.push(*self);
    }
    fn read(words: &[u32]) -> Self {
        words[0]
    }
}

impl GpuValue for bool {
    const TYPE: ValueType = ValueType::Bool;
    fn write(&self, out: &mut Vec<u32>) {
        out.push(u32::from(*self));
    }
    fn read(words: &[u32]) -> Self {
        words[0] != 0
    }
}

macro_rules! vector_value {
    ($t:ty, $variant:ident, $n:literal) => {
        impl GpuValue for $t {
            const TYPE: ValueType = ValueType::$variant;
            fn write(&self, out: &mut Vec<u32>) {
                out.extend(self.to_array().map(f32::to_bits));
            }
            fn read(words: &[u32]) -> Self {
                <$t>::from_array(core::array::from_fn::<f32, $n, _>(|i| {
                    f32::from_bits(words[i])
                }))
            }
        }
    };
}
vector_value!(Vec2, Vec2, 2);
vector_value!(Vec3, Vec3, 3);
vector_value!(Vec4, Vec4, 4);

/// The value arguments of one call, as a tuple in parameter order: `(f32, Vec2)`, or
/// `(f32,)` for one argument, `()` for none.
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
                vec![$($name::TYPE),*]
            }
            #[allow(non_snake_case, unused_variables)]
            fn write(&self, out: &mut Vec<u32>) {
                let ($($name,)*) = self;
                $($name.write(out);)*
            }
            #[allow(unused_assignments, unused_mut, unused_variables, clippy::unused_unit)]
            fn read(words: &[u32]) -> Self {
                let mut at = 0;
                ($({
                    let value = $name::read(&words[at..at + $name::TYPE.words()]);
                    at += $name::TYPE.words();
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

/// A signature as error messages show it: `(f32, vec2<f32>) -> f32`.
pub(crate) fn signature(params: &[String], result: &str) -> String {
    format!("({}) -> {result}", params.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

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
    }

    #[test]
    fn naga_types_map_to_harness_types_and_back() {
        for ty in [
            ValueType::F32,
            ValueType::I32,
            ValueType::U32,
            ValueType::Bool,
            ValueType::Vec2,
            ValueType::Vec3,
            ValueType::Vec4,
        ] {
            assert_eq!(ValueType::from_naga(&ty.naga()), Some(ty));
        }
        let mat = naga::TypeInner::Matrix {
            columns: naga::VectorSize::Tri,
            rows: naga::VectorSize::Tri,
            scalar: naga::Scalar::F32,
        };
        assert_eq!(ValueType::from_naga(&mat), None);
    }
}
