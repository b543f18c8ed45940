//! Quads of argument tuples, as the GPU property and numerics tests draw them: one
//! tuple of arguments per lane, turned into one lane array per argument for a `quad`
//! twin; the results' components, which the tests compare one by one; and the seeded
//! runner they draw their inputs with.

use std::fmt::Debug;

use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};
use toon_core::dsl::{Vec2, Vec3, Vec4};
use toon_wgpu::eval::GpuValue;

/// A result's f32 components.
pub trait Components: GpuValue + Debug + Copy {
    /// Its components in order.
    fn components(&self) -> Vec<f32>;
}

impl Components for f32 {
    fn components(&self) -> Vec<f32> {
        vec![*self]
    }
}

macro_rules! vector_components {
    ($($V:ty),+) => {$(
        impl Components for $V {
            fn components(&self) -> Vec<f32> {
                self.to_array().to_vec()
            }
        }
    )+};
}
vector_components!(Vec2, Vec3, Vec4);

/// Lane arrays of each argument of a quad of argument tuples.
pub trait Unzip: Sized {
    /// One `[T; 4]` per argument.
    type Lanes;
    /// The quad's arguments, lane by lane.
    fn unzip(quad: &[Self; 4]) -> Self::Lanes;
}

macro_rules! unzip_tuple {
    ($($t:ident $i:tt),*) => {
        impl<$($t: Copy),*> Unzip for ($($t,)*) {
            type Lanes = ($([$t; 4],)*);
            fn unzip(quad: &[Self; 4]) -> Self::Lanes {
                ($(quad.map(|a| a.$i),)*)
            }
        }
    };
}
unzip_tuple!(A 0);
unzip_tuple!(A 0, B 1);
unzip_tuple!(A 0, B 1, C 2);
unzip_tuple!(A 0, B 1, C 2, D 3);
unzip_tuple!(A 0, B 1, C 2, D 3, E 4);
unzip_tuple!(A 0, B 1, C 2, D 3, E 4, F 5);

/// A proptest runner whose seed is a hash of `name` (FNV-1a over its bytes): the same
/// inputs every run, different ones per function.
pub fn runner(name: &str) -> TestRunner {
    let mut seed = [0u8; 32];
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for (i, byte) in name.bytes().chain(0..32u8).enumerate() {
        hash = (hash ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3);
        seed[i % 32] ^= (hash >> 24) as u8;
    }
    TestRunner::new_with_rng(
        Config::default(),
        TestRng::from_seed(RngAlgorithm::ChaCha, &seed),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_quad_of_pairs_unzips_into_two_lane_arrays() {
        let quad = [(1, 'a'), (2, 'b'), (3, 'c'), (4, 'd')];
        assert_eq!(Unzip::unzip(&quad), ([1, 2, 3, 4], ['a', 'b', 'c', 'd']));
    }
}
