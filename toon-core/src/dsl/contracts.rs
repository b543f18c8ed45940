//! Uniform contracts kept on the CPU: a member's declared [`MemberRange`] applied to its
//! value with the DSL's own [`sanitize()`](super::stable::sanitize()) (or
//! [`wrap_stable()`](super::stable::wrap_stable()) for a range declared `wrap`), the
//! functions the shaders would run, so what a host uploads is what the shaders were
//! built to assume.
//! `#[derive(Uniform)]`'s `kept_in_range` calls [`KeepInRange::kept`] per member.

use crate::ir::MemberRange;

impl MemberRange {
    /// `x` as the host uploads it.
    pub fn keep(&self, x: f32) -> f32 {
        if self.wrap {
            super::stable::wrap_stable(x, self.lo, self.hi, self.if_nan)
        } else {
            super::stable::sanitize(x, self.lo, self.hi, self.if_nan)
        }
    }
}

/// A uniform member type whose components a [`MemberRange`] can keep in range.
pub trait KeepInRange: Sized {
    /// Every component kept by `range`.
    fn kept(self, range: &MemberRange) -> Self;
}

impl KeepInRange for f32 {
    fn kept(self, range: &MemberRange) -> Self {
        range.keep(self)
    }
}

macro_rules! keep_componentwise {
    ($($t:ty),*) => {$(
        impl KeepInRange for $t {
            fn kept(self, range: &MemberRange) -> Self {
                <$t>::from_array(self.to_array().map(|x| range.keep(x)))
            }
        }
    )*};
}
keep_componentwise!(glam::Vec2, glam::Vec3, glam::Vec4);

impl KeepInRange for glam::Mat3 {
    fn kept(self, range: &MemberRange) -> Self {
        glam::Mat3::from_cols_array(&self.to_cols_array().map(|x| range.keep(x)))
    }
}

impl KeepInRange for glam::Mat4 {
    fn kept(self, range: &MemberRange) -> Self {
        glam::Mat4::from_cols_array(&self.to_cols_array().map(|x| range.keep(x)))
    }
}
