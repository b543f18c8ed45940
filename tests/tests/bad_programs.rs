//! Programs that are wrong in ways only the whole pass shows: each is an `Err` from
//! `Pass::build` naming the Rust file, line and column, never a module that fails later
//! in a driver, and never a silent choice.

use toon_core::declare::{Pass, Program};
use toon_core::dsl::*;

#[derive(Uniform, Clone, Copy, Debug, Default, PartialEq)]
pub struct Placement {
    pub mvp: Mat4,
}

#[derive(Uniform, Clone, Copy, Debug, Default, PartialEq)]
pub struct Tint {
    pub color: Vec4,
}

#[shader(vertex)]
pub fn placed_vs(#[location(0)] p: Vec3, #[uniform(binding = 0)] xf: Placement) -> Vec4 {
    xf.mvp * vec4(p.x, p.y, p.z, 1.0)
}

/// Binds its block where the vertex stage binds another type.
#[shader(fragment)]
pub fn tinted_fs(#[uniform(binding = 0)] tint: Tint) -> Vec4 {
    tint.color
}

#[shader(fragment)]
pub fn placed_vs_fs(#[uniform(binding = 1)] tint: Tint) -> Vec4 {
    tint.color
}

#[test]
fn two_types_at_one_slot_of_a_pass_are_an_error_at_the_second() {
    let program =
        Program::new("clash").pass(Pass::new("main", placed_vs::entry(), tinted_fs::entry()));
    let error = program
        .build()
        .expect_err("two types at @group(0) @binding(0)")
        .to_string();
    for part in [
        "`tint`",
        "`Tint`",
        "`xf`",
        "`Placement`",
        "@group(0) @binding(0)",
        "bad_programs.rs:",
    ] {
        assert!(error.contains(part), "{part} missing from: {error}");
    }
}

#[test]
fn the_same_block_at_its_own_slot_builds() {
    let program =
        Program::new("fine").pass(Pass::new("main", placed_vs::entry(), placed_vs_fs::entry()));
    program
        .build()
        .expect("the vertex block at 0 and the fragment block at 1");
}

/// A vertex stage's output with no position.
#[derive(ShaderIo, Clone, Copy, Debug, Default, PartialEq)]
pub struct NoPosition {
    #[location(0)]
    pub uv: Vec2,
}

#[shader(vertex)]
pub fn no_position_vs(#[location(0)] p: Vec3) -> NoPosition {
    NoPosition { uv: vec2(p.x, p.y) }
}

/// Two varyings at one location.
#[derive(ShaderIo, Clone, Copy, Debug, Default, PartialEq)]
pub struct SameLocation {
    #[builtin(position)]
    pub clip: Vec4,
    #[location(0)]
    pub a: Vec2,
    #[location(0)]
    pub b: Vec2,
}

#[shader(vertex)]
pub fn same_location_vs(#[location(0)] p: Vec3) -> SameLocation {
    SameLocation {
        clip: vec4(p.x, p.y, p.z, 1.0),
        a: vec2(p.x, p.y),
        b: vec2(p.y, p.z),
    }
}

/// `front_facing` is a `bool`.
#[shader(fragment)]
pub fn facing_fs(#[builtin(front_facing)] facing: f32) -> Vec4 {
    vec4(facing, 0.0, 0.0, 1.0)
}

/// The validation errors naga gives without a span of their own name the entry point
/// and where it was written.
#[test]
fn entry_point_interface_errors_name_the_rust_location() {
    let cases = [
        ("no position", no_position_vs::try_module().map(drop)),
        (
            "one location twice",
            same_location_vs::try_module().map(drop),
        ),
        (
            "a builtin of the wrong type",
            facing_fs::try_module().map(drop),
        ),
    ];
    for (what, result) in cases {
        let error = result.expect_err(what).to_string();
        assert!(error.contains("bad_programs.rs:"), "{what}: {error}");
        assert!(error.contains("entry point"), "{what}: {error}");
    }
}

#[shader]
pub fn reversed_edges(x: f32) -> f32 {
    smoothstep(1.0, 0.0, x)
}

#[shader]
pub fn reversed_vector_edges(x: Vec2) -> Vec2 {
    smoothstep(vec2(0.0, 1.0), vec2(1.0, 0.5), x)
}

#[shader]
pub fn ordered_edges(x: f32, low: f32) -> f32 {
    smoothstep(0.0, 1.0, x) + smoothstep(low, 0.5, x)
}

/// WGSL rejects `smoothstep` with constant edges `low >= high`: an error at the call,
/// not a WGSL file that does not compile. Edges that are not both constants are the
/// host's to order.
#[test]
fn constant_reversed_smoothstep_edges_are_an_error_at_the_call() {
    for (what, result) in [
        ("scalar", reversed_edges::try_module()),
        ("vector", reversed_vector_edges::try_module()),
    ] {
        let error = result.expect_err(what).to_string();
        assert!(
            error.contains("bad_programs.rs:") && error.contains("smoothstep_stable"),
            "{what}: {error}"
        );
    }
    ordered_edges::try_module().expect("ordered constant edges, and a uniform one");
}

#[shader(fragment)]
pub fn sampled_in_a_branch_fs(
    #[location(0)] uv: Vec2,
    #[texture(binding = 0)] map: &Texture2d,
    #[sampler(binding = 1)] s: &Sampler,
) -> Vec4 {
    let mut c = vec4(0.0, 0.0, 0.0, 1.0);
    if uv.x > 0.5 {
        c = sample(map, s, uv);
    }
    c
}

/// A derivative under a branch on a uniform value is fine; so is sampling at level 0.
#[shader(fragment)]
pub fn uniform_branch_fs(
    #[location(0)] uv: Vec2,
    #[uniform(binding = 2)] tint: Tint,
    #[texture(binding = 0)] map: &Texture2d,
    #[sampler(binding = 1)] s: &Sampler,
) -> Vec4 {
    let mut c = sample_level(map, s, uv, 0.0);
    if tint.color.w > 0.5 {
        c += sample(map, s, uv) * fwidth(uv.x);
    }
    if uv.y > 0.5 {
        c *= sample_level(map, s, uv, 0.0);
    }
    c
}

#[shader]
pub fn texel(map: &Texture2d, s: &Sampler, uv: Vec2) -> Vec4 {
    sample(map, s, uv)
}

/// A helper that samples, called under a branch on a fragment input.
#[shader(fragment)]
pub fn helper_in_a_branch_fs(
    #[location(0)] uv: Vec2,
    #[texture(binding = 0)] map: &Texture2d,
    #[sampler(binding = 1)] s: &Sampler,
) -> Vec4 {
    let mut c = vec4(0.0, 0.0, 0.0, 1.0);
    if uv.x > 0.5 {
        c = texel(map, s, uv);
    }
    c
}

/// A derivative after a `return` under such a branch.
#[shader(fragment)]
pub fn after_a_return_fs(#[location(0)] uv: Vec2) -> Vec4 {
    if uv.x > 0.5 {
        return vec4(1.0, 0.0, 0.0, 1.0);
    }
    let d = fwidth(uv.y);
    vec4(d, 0.0, 0.0, 1.0)
}

/// WGSL requires derivatives and implicit-level sampling in uniform control flow, which
/// naga does not check in fragment stages: an error at the construct, naming the branch.
#[test]
fn sampling_and_derivatives_under_a_varying_branch_are_errors() {
    for (what, result) in [
        ("sample in a branch", sampled_in_a_branch_fs::try_module()),
        ("a helper that samples", helper_in_a_branch_fs::try_module()),
        (
            "a derivative after a return",
            after_a_return_fs::try_module(),
        ),
    ] {
        let error = result.expect_err(what).to_string();
        assert!(
            error.contains("bad_programs.rs:")
                && error.contains("the branch at")
                && error.contains("uniform control flow"),
            "{what}: {error}"
        );
    }
    uniform_branch_fs::try_module().expect("a uniform branch, and level-0 samples anywhere");
}
