//! Matrix constructors: `Mat3::from_cols(x, y, z)` and `Mat4::from_cols(x, y, z, w)` in
//! a shader function, on uniform columns and on lanes. The Rust form of a function
//! keeps glam's own `from_cols`; its twins call [`mat3_from_cols`](fn@mat3_from_cols) and
//! [`mat4_from_cols`](fn@mat4_from_cols), and its IR composes the matrix from its columns.

use glam::{Mat3, Mat4, Vec3, Vec4};

use super::super::lanes::{Join3, Join4, Mat3xN, Mat4xN, Vec3xN, Vec4xN};

/// A column type three of which make a matrix: `Vec3` (→ `Mat3`) or its lanes.
pub trait Columns3: Sized {
    /// The matrix.
    type Matrix;
    /// The matrix with these columns, in order.
    fn columns3(x: Self, y: Self, z: Self) -> Self::Matrix;
}

impl Columns3 for Vec3 {
    type Matrix = Mat3;
    #[inline]
    fn columns3(x: Vec3, y: Vec3, z: Vec3) -> Mat3 {
        Mat3::from_cols(x, y, z)
    }
}

impl<const W: usize> Columns3 for Vec3xN<W> {
    type Matrix = Mat3xN<W>;
    #[inline]
    fn columns3(x: Self, y: Self, z: Self) -> Mat3xN<W> {
        Mat3xN {
            x_axis: x,
            y_axis: y,
            z_axis: z,
        }
    }
}

/// A column type four of which make a matrix: `Vec4` (→ `Mat4`) or its lanes.
pub trait Columns4: Sized {
    /// The matrix.
    type Matrix;
    /// The matrix with these columns, in order.
    fn columns4(x: Self, y: Self, z: Self, w: Self) -> Self::Matrix;
}

impl Columns4 for Vec4 {
    type Matrix = Mat4;
    #[inline]
    fn columns4(x: Vec4, y: Vec4, z: Vec4, w: Vec4) -> Mat4 {
        Mat4::from_cols(x, y, z, w)
    }
}

impl<const W: usize> Columns4 for Vec4xN<W> {
    type Matrix = Mat4xN<W>;
    #[inline]
    fn columns4(x: Self, y: Self, z: Self, w: Self) -> Mat4xN<W> {
        Mat4xN {
            x_axis: x,
            y_axis: y,
            z_axis: z,
            w_axis: w,
        }
    }
}

/// `Mat3::from_cols(x_axis, y_axis, z_axis)`: uniform columns give a `Mat3`, any lanes
/// among them a `Mat3xN`.
#[inline]
pub fn mat3_from_cols<A: Join3<B, C>, B, C>(
    x_axis: A,
    y_axis: B,
    z_axis: C,
) -> <A::Out as Columns3>::Matrix
where
    A::Out: Columns3,
{
    let (x, y, z) = x_axis.join3(y_axis, z_axis);
    Columns3::columns3(x, y, z)
}

/// `Mat4::from_cols(x_axis, y_axis, z_axis, w_axis)`: uniform columns give a `Mat4`,
/// any lanes among them a `Mat4xN`.
#[inline]
pub fn mat4_from_cols<A: Join4<B, C, D>, B, C, D>(
    x_axis: A,
    y_axis: B,
    z_axis: C,
    w_axis: D,
) -> <A::Out as Columns4>::Matrix
where
    A::Out: Columns4,
{
    let (x, y, z, w) = x_axis.join4(y_axis, z_axis, w_axis);
    Columns4::columns4(x, y, z, w)
}

twin_module!(
    mat3_from_cols,
    "`Mat3::from_cols`: the matrix composed of its columns",
    |f, args, loc| f.compose(<glam::Mat3 as crate::ir::ShaderType>::ir_type, args, loc)
);
twin_module!(
    mat4_from_cols,
    "`Mat4::from_cols`: the matrix composed of its columns",
    |f, args, loc| f.compose(<glam::Mat4 as crate::ir::ShaderType>::ir_type, args, loc)
);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dsl::lanes::F32xN;

    #[test]
    fn columns_make_the_matrix_glam_makes() {
        let (x, y, z) = (Vec3::new(1.0, 2.0, 3.0), Vec3::Y, Vec3::Z);
        assert_eq!(mat3_from_cols(x, y, z), Mat3::from_cols(x, y, z));
        let lanes = Vec3xN::<4> {
            x: F32xN([1.0, 2.0, 3.0, 4.0]),
            y: F32xN([0.0; 4]),
            z: F32xN([5.0; 4]),
        };
        let m = mat3_from_cols(lanes, y, z);
        assert_eq!(m.x_axis, lanes);
        assert_eq!(m.y_axis, Vec3xN::from(y));
        let w = Vec4::W;
        assert_eq!(mat4_from_cols(w, w, w, w), Mat4::from_cols(w, w, w, w));
    }
}
