//! `TABLE[i]` on a `const` array in a shader function: the element at an `i32` or `u32`
//! index, or one element per lane for lanes of indices. The index is clamped to the
//! last element (a negative `i32` reads as a large `u32`, so it clamps too), as the IR
//! does on every target (`FnBuilder::index`), where WGSL leaves an out-of-bounds index to
//! the implementation.

use super::super::lanes::{HasLanes, I32xN, Lanes, U32xN};

/// An index into a `[T; N]` table: `i32`, `u32` or their lanes.
#[diagnostic::on_unimplemented(
    message = "`{Self}` cannot index a table in shader code",
    label = "not an i32 or u32 index",
    note = "index a `const` array with an i32 or u32 (`TABLE[i]` or `TABLE[i as usize]`)"
)]
pub trait TableIndex<T, const N: usize> {
    /// The element, or the elements' lanes.
    type Out;
    /// The element at `self` (clamped to the last).
    fn pick(self, table: &[T; N]) -> Self::Out;
}

/// The slot of `i`, clamped to the table.
#[inline]
fn slot(i: u32, n: usize) -> usize {
    (i as usize).min(n.saturating_sub(1))
}

impl<T: Copy, const N: usize> TableIndex<T, N> for u32 {
    type Out = T;
    #[inline]
    fn pick(self, table: &[T; N]) -> T {
        table[slot(self, N)]
    }
}

impl<T: Copy, const N: usize> TableIndex<T, N> for i32 {
    type Out = T;
    #[inline]
    fn pick(self, table: &[T; N]) -> T {
        table[slot(self as u32, N)]
    }
}

/// Lanes of indices: one element per lane.
macro_rules! lane_indices {
    ($($L:ident),+) => {$(
        impl<T: Copy + HasLanes<W>, const N: usize, const W: usize> TableIndex<T, N> for $L<W>
        where
            Lanes<T, W>: From<[T; W]>,
        {
            type Out = Lanes<T, W>;
            #[inline]
            fn pick(self, table: &[T; N]) -> Lanes<T, W> {
                Lanes::<T, W>::from(self.0.map(|i| table[slot(i as u32, N)]))
            }
        }
    )+};
}

lane_indices!(U32xN, I32xN);

/// `table[index]`, as `#[shader]` writes it in every CPU form.
#[inline]
pub fn index_array<T, I: TableIndex<T, N>, const N: usize>(table: &[T; N], index: I) -> I::Out {
    index.pick(table)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn indices_past_either_end_clamp_to_the_last_element() {
        const T: [f32; 4] = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(index_array(&T, 2u32), 3.0);
        assert_eq!(index_array(&T, 9u32), 4.0);
        assert_eq!(index_array(&T, -1i32), 4.0, "-1 reads as u32::MAX");
        let lanes = index_array(&T, I32xN([0, 3, 4, -2]));
        assert_eq!(lanes.0, [1.0, 4.0, 4.0, 4.0]);
    }
}
