//! glam's `v.extend(s)` and `v.truncate()` in a shader function, on uniform values and
//! on lanes. The Rust form of a function keeps glam's own methods; its twins call
//! [`extend_vector`](fn@extend_vector) and [`truncate_vector`](fn@truncate_vector), and
//! its IR composes or swizzles.

use glam::{Vec2, Vec3, Vec4};

use super::super::lanes::{F32xN, Vec2xN, Vec3xN, Vec4xN};

/// A float vector that one more component extends: `Vec2` and `Vec3`, uniform or lanes,
/// by an `f32` or its lanes.
pub trait Extend<S> {
    /// The longer vector.
    type Out;
    /// `self` with `s` after its last component.
    fn extend_by(self, s: S) -> Self::Out;
}

macro_rules! extend_impls {
    ($($V:ty, $S:ty => $Out:ty, |$v:ident, $s:ident| $body:expr;)+) => {$(
        impl Extend<$S> for $V {
            type Out = $Out;
            #[inline]
            fn extend_by(self, $s: $S) -> $Out {
                let $v = self;
                $body
            }
        }
    )+};
    (lanes $($V:ty, $S:ty => $Out:ty, |$v:ident, $s:ident| $body:expr;)+) => {$(
        impl<const W: usize> Extend<$S> for $V {
            type Out = $Out;
            #[inline]
            fn extend_by(self, $s: $S) -> $Out {
                let $v = self;
                $body
            }
        }
    )+};
}

extend_impls! {
    Vec2, f32 => Vec3, |v, s| v.extend(s);
    Vec3, f32 => Vec4, |v, s| v.extend(s);
}

extend_impls! {
    lanes
    Vec2xN<W>, F32xN<W> => Vec3xN<W>, |v, s| Vec3xN { x: v.x, y: v.y, z: s };
    Vec2xN<W>, f32 => Vec3xN<W>, |v, s| Vec3xN { x: v.x, y: v.y, z: F32xN::from(s) };
    Vec2, F32xN<W> => Vec3xN<W>, |v, s| Vec3xN { x: F32xN::from(v.x), y: F32xN::from(v.y), z: s };
    Vec3xN<W>, F32xN<W> => Vec4xN<W>, |v, s| Vec4xN { x: v.x, y: v.y, z: v.z, w: s };
    Vec3xN<W>, f32 => Vec4xN<W>, |v, s| Vec4xN { x: v.x, y: v.y, z: v.z, w: F32xN::from(s) };
    Vec3, F32xN<W> => Vec4xN<W>, |v, s| Vec4xN { x: F32xN::from(v.x), y: F32xN::from(v.y), z: F32xN::from(v.z), w: s };
}

/// A float vector whose last component can be dropped: `Vec3` and `Vec4`, uniform or
/// lanes.
pub trait Truncate {
    /// The shorter vector.
    type Out;
    /// `self` without its last component.
    fn truncate_last(self) -> Self::Out;
}

impl Truncate for Vec3 {
    type Out = Vec2;
    #[inline]
    fn truncate_last(self) -> Vec2 {
        self.truncate()
    }
}

impl Truncate for Vec4 {
    type Out = Vec3;
    #[inline]
    fn truncate_last(self) -> Vec3 {
        self.truncate()
    }
}

impl<const W: usize> Truncate for Vec3xN<W> {
    type Out = Vec2xN<W>;
    #[inline]
    fn truncate_last(self) -> Vec2xN<W> {
        self.xy()
    }
}

impl<const W: usize> Truncate for Vec4xN<W> {
    type Out = Vec3xN<W>;
    #[inline]
    fn truncate_last(self) -> Vec3xN<W> {
        self.xyz()
    }
}

/// `v.extend(s)`, as the twins write it.
#[inline]
pub fn extend_vector<V: Extend<S>, S>(v: V, s: S) -> V::Out {
    v.extend_by(s)
}

/// `v.truncate()`, as the twins write it.
#[inline]
pub fn truncate_vector<V: Truncate>(v: V) -> V::Out {
    v.truncate_last()
}

twin_module!(
    extend_vector,
    "`v.extend(s)`: a vector composed of `v` and `s`",
    |f, args, loc| f.extend_vector(args[0], args[1], loc)
);
twin_module!(
    truncate_vector,
    "`v.truncate()`: the swizzle of every component but the last",
    |f, args, loc| f.truncate_vector(args[0], loc)
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_extend_and_truncate_as_glam_does() {
        let v = Vec3::new(1.0, 2.0, 3.0);
        assert_eq!(extend_vector(v, 4.0), Vec4::new(1.0, 2.0, 3.0, 4.0));
        assert_eq!(truncate_vector(v), Vec2::new(1.0, 2.0));
        let lanes = extend_vector(Vec2::ONE, F32xN([1.0, 2.0, 3.0, 4.0]));
        assert_eq!(lanes.z, F32xN([1.0, 2.0, 3.0, 4.0]));
        assert_eq!(lanes.x, F32xN([1.0; 4]));
        assert_eq!(truncate_vector(extend_vector(lanes, 0.5)), lanes);
    }
}
