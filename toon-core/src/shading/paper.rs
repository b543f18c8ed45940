//! The chapter's formulas exactly as printed, errata included, kept for comparison with
//! the corrected defaults in [`crate::shading`].

use crate::dsl::*;

/// One channel of soft light as the chapter prints it: `2ab - a²(1 - 2b)` for
/// `b <= 0.5` (the minus sign is an erratum: it goes negative for dark blends).
#[shader]
pub fn softlight_channel(blend: f32, base: f32) -> f32 {
    if blend <= 0.5 {
        2.0 * base * blend - base * base * (1.0 - 2.0 * blend)
    } else {
        2.0 * base * (1.0 - blend) + sqrt(base) * (2.0 * blend - 1.0)
    }
}

/// Soft light with the chapter's printed sign, per channel.
#[shader]
pub fn softlight(blend: Vec3, base: Vec3) -> Vec3 {
    vec3(
        softlight_channel(blend.x, base.x),
        softlight_channel(blend.y, base.y),
        softlight_channel(blend.z, base.z),
    )
}
