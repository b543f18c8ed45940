//! The DSL end to end on small functions: every form of one definition agrees — the
//! untouched function, its quad twin lane by lane, and its naga module (which validates
//! and round-trips through WGSL text).

use proptest::prelude::*;
use toon_core::dsl::*;
use toon_core::naga;

const STEPS: u32 = 4;
const HALF: f32 = 0.5;

mod helpers {
    use toon_core::dsl::*;

    /// Lives in another module: calls resolve through paths and imports.
    #[shader]
    pub fn bias(x: f32, amount: f32) -> f32 {
        x + amount
    }
}

use helpers::bias;

/// Early returns, `if`/`else` as statement and expression, `for` with a const bound,
/// compound assignment, casts, swizzles and calls across modules.
#[shader]
pub fn branchy(x: f32, v: Vec3) -> f32 {
    if x < -1.0 {
        return -1.0;
    }
    let mut acc = 0.0;
    for i in 0..STEPS {
        acc += x * (i as f32);
        if acc > 3.0 {
            acc -= 1.0;
        } else if acc < -3.0 {
            acc = -3.0;
        }
    }
    let k = if v.x > HALF {
        v.yz().x
    } else {
        helpers::bias(v.z, 1.0)
    };
    if k > 10.0 {
        return 10.0;
    }
    let n = (x * 3.0) as i32;
    let u = 7u32;
    acc + k + (n as f32) * 0.25 + (u as f32) + bias(0.0, HALF)
}

/// Vector–scalar mixes the way glam writes them.
#[shader]
pub fn mixes(v: Vec3, x: f32) -> Vec3 {
    let a = v * 2.0 + x;
    let b = 1.0 - a / x;
    let c = Vec3::new(x, 1.0, 2.0) * Vec3::splat(0.5) + Vec3::ONE;
    let mut d = vec3(b.z, b.y, b.x);
    d.x = 4.0;
    d += c;
    clamp(d, 0.0, 10.0)
}

/// Derivatives, in every form.
#[shader]
pub fn slopes(x: f32, y: f32) -> Vec4 {
    let f = x * 3.0 + y * y;
    vec4(ddx(f), ddy_fine(f), ddx_coarse(f), fwidth(f))
}

fn wgsl_round_trip(module: &naga::Module) -> String {
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(module)
    .expect("the module validates");
    let text =
        naga::back::wgsl::write_string(module, &info, naga::back::wgsl::WriterFlags::empty())
            .expect("WGSL is written");
    let parsed = naga::front::wgsl::parse_str(&text).unwrap_or_else(|e| {
        panic!(
            "emitted WGSL parses again:\n{}\n{text}",
            e.emit_to_string(&text)
        )
    });
    naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(&parsed)
    .unwrap_or_else(|e| panic!("re-parsed WGSL validates: {e:?}\n{text}"));
    text
}

#[test]
fn every_registered_shader_function_validates_and_round_trips_through_wgsl() {
    let all = toon_core::ir::registered_shaders();
    let paths: Vec<_> = all.iter().map(|s| s.path).collect();
    for expected in [
        "toon_core::shading::halftone",
        "toon_core::program::toon::toon_fs",
        "dsl::branchy",
    ] {
        assert!(
            paths.contains(&expected),
            "{expected} is registered: {paths:?}"
        );
    }
    // `bad_vertex` below is invalid on purpose.
    for shader in all.into_iter().filter(|s| s.path != "dsl::bad_vertex") {
        let module = (shader.try_module)().unwrap_or_else(|e| panic!("{}: {e}", shader.path));
        wgsl_round_trip(&module);
    }
}

#[test]
fn the_two_passes_validate_and_round_trip_through_wgsl() {
    let outline = wgsl_round_trip(&toon_core::program::outline_module().expect("outline pass"));
    let toon = wgsl_round_trip(&toon_core::program::toon_module().expect("toon pass"));
    assert!(outline.contains("fn outline_vs(") && outline.contains("fn outline_fs("));
    assert!(toon.contains("fn toon_vs(") && toon.contains("fn toon_fs("));
}

#[test]
fn named_lets_keep_their_rust_names_and_scalars_are_splatted() {
    let text = wgsl_round_trip(&mixes::module());
    for name in ["let a = ", "let b = ", "let c = ", "var d: vec3<f32>"] {
        assert!(text.contains(name), "`{name}` in:\n{text}");
    }
    // `v * 2.0` stays a vector-scalar product; `+ x` and `1.0 - a / x` broadcast x.
    assert!(text.contains("vec3(x)"), "{text}");
}

#[test]
fn callees_come_first_and_once() {
    let module = branchy::module();
    let names: Vec<_> = module
        .functions
        .iter()
        .map(|(_, f)| f.name.clone().unwrap_or_default())
        .collect();
    assert_eq!(names, vec!["bias".to_string(), "branchy".to_string()]);
}

fn lanes_of(values: [f32; 4]) -> Lanes<f32> {
    Lanes::<f32>::from(values)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// The masked quad twin computes, lane by lane, what the scalar function computes:
    /// divergent `if`s, early returns and loops included. Exact equality: both run the
    /// same f32 operations in the same order.
    #[test]
    fn quad_twin_of_branchy_matches_the_scalar_function_lane_by_lane(
        xs in prop::array::uniform4(-5.0f32..5.0),
        vs in prop::array::uniform4(prop::array::uniform3(-2.0f32..12.0)),
    ) {
        let v: [Vec3; 4] = vs.map(Vec3::from_array);
        let quad: [f32; 4] = branchy::quad(lanes_of(xs), Lanes::<Vec3>::from(v)).into();
        for i in 0..4 {
            let scalar = branchy(xs[i], v[i]);
            prop_assert_eq!(quad[i].to_bits(), scalar.to_bits(), "lane {}: {} vs {}", i, quad[i], scalar);
        }
    }

    #[test]
    fn quad_twin_of_mixes_matches_the_scalar_function_lane_by_lane(
        xs in prop::array::uniform4(0.1f32..5.0),
        vs in prop::array::uniform4(prop::array::uniform3(-2.0f32..2.0)),
    ) {
        let v: [Vec3; 4] = vs.map(Vec3::from_array);
        let quad: [Vec3; 4] = mixes::quad(Lanes::<Vec3>::from(v), lanes_of(xs)).into();
        for i in 0..4 {
            prop_assert_eq!(quad[i], mixes(v[i], xs[i]));
        }
    }
}

#[test]
fn quad_derivatives_of_a_linear_and_a_quadratic_input_are_the_gpu_lane_differences() {
    // Lanes: 0 (0,0) upper-left, 1 (1,0), 2 (0,1), 3 (1,1).
    let x = lanes_of([10.0, 11.0, 10.0, 11.0]);
    let y = lanes_of([20.0, 20.0, 21.0, 21.0]);
    let out: [Vec4; 4] = slopes::quad(x, y).into();
    // f = 3x + y²: ddx is exactly 3 in every lane (fine and coarse).
    for lane in out {
        assert_eq!(lane.x, 3.0);
        assert_eq!(lane.z, 3.0);
    }
    // ddy_fine per column: 21² - 20² = 41 in both columns; fwidth = |3| + |41|.
    assert_eq!(out[0].y, 41.0);
    assert_eq!(out[3].y, 41.0);
    assert_eq!(out[0].w, 44.0);
    // A scalar call is a quad of four identical pixels: every derivative is 0.
    assert_eq!(slopes(10.0, 20.0), Vec4::ZERO);
}

#[derive(ShaderIo, Clone, Copy, Debug, Default, PartialEq)]
pub struct Input {
    #[location(0)]
    pub value: f32,
}

#[shader(vertex)]
pub fn bad_vertex(input: Input) -> Vec4 {
    let slope = ddx(input.value);
    vec4(slope, 0.0, 0.0, 1.0)
}

#[test]
fn derivatives_outside_the_fragment_stage_name_the_rust_line() {
    let error = bad_vertex::try_module().expect_err("derivatives are fragment-only");
    let message = error.to_string();
    assert!(message.contains("tests/tests/dsl.rs:"), "{message}");
    assert!(message.contains("fragment stage only"), "{message}");
}

#[test]
fn a_validation_error_names_the_rust_line_of_the_offending_construct() {
    use toon_core::ir::{Loc, ModuleBuilder, ShaderType};
    // Built by hand to get past rustc: a function declared to return f32 returns a Vec3.
    let mut mb = ModuleBuilder::new();
    let here = Loc::new("src/example.rs", 42, 7);
    mb.function("example::wrong", "wrong", here, |f| {
        f.result(<f32 as ShaderType>::ir_type, None);
        let v = f.val(Vec3::ONE, here);
        f.ret(Some(v), here);
    });
    let message = mb
        .finish()
        .expect_err("the return type is wrong")
        .to_string();
    assert!(message.contains("src/example.rs:42:7"), "{message}");
}

#[test]
fn uniform_bytes_follow_the_layout_naga_validates() {
    use toon_core::program::interface::Material;
    let module = toon_core::program::toon_module().expect("toon pass");
    let (_, ty) = module
        .types
        .iter()
        .find(|(_, t)| t.name.as_deref() == Some("Material"))
        .expect("the Material struct");
    let naga::TypeInner::Struct { members, span } = &ty.inner else {
        panic!("Material is a struct")
    };
    let material = Material::default();
    let bytes = material.to_bytes();
    assert_eq!(bytes.len() as u32, *span);
    let offset = |name: &str| {
        members
            .iter()
            .find(|m| m.name.as_deref() == Some(name))
            .expect(name)
            .offset as usize
    };
    let f32_at = |o: usize| f32::from_le_bytes(bytes[o..o + 4].try_into().expect("4 bytes"));
    assert_eq!(f32_at(offset("repeat_rate")), material.repeat_rate);
    assert_eq!(f32_at(offset("max_fade")), material.max_fade);
    assert_eq!(f32_at(offset("ht_color") + 8), material.ht_color.z);
    // The f32 right after a vec3 sits in its fourth slot (WGSL uniform / std140).
    assert_eq!(offset("emission_intensity"), 12);
}

/// A loop counter that goes through a `let` before meeting a float literal.
#[shader]
pub fn counted(x: f32) -> f32 {
    let mut acc = 0.0;
    for i in 0..3 {
        let k = i;
        acc += k as f32 * 0.5 * x;
    }
    acc
}

#[test]
fn loop_counters_are_i32_in_every_form() {
    let quad: [f32; 4] = counted::quad(2.0).into();
    assert_eq!(quad, [3.0; 4]);
    assert_eq!(counted(2.0), 3.0);
    assert!(wgsl_round_trip(&counted::module()).contains("var i: i32"));
}

/// Build-time choices for [`knobbed_fs`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Knobs {
    /// Anti-alias with `fwidth` (else a constant).
    pub smooth: bool,
    /// Add a bias through a helper.
    pub biased: bool,
}

/// Branches on `#[specialize]` knobs: as a statement, as a value, nested and negated.
#[shader(fragment)]
pub fn knobbed_fs(#[specialize] knobs: Knobs, #[location(0)] x: f32) -> Vec4 {
    let width = if knobs.smooth { fwidth(x) * 2.0 } else { 0.25 };
    let mut v = x + width;
    if knobs.biased && !knobs.smooth {
        v = bias(v, 1.0);
    } else if knobs.biased {
        v = bias(v, 2.0);
    }
    if x > 0.5 {
        v -= 1.0;
    }
    vec4(v, width, 0.0, 1.0)
}

/// How many expressions of `kind` the module's functions hold.
fn count_expressions(module: &naga::Module, kind: fn(&naga::Expression) -> bool) -> usize {
    let entries = module.entry_points.iter().map(|ep| &ep.function);
    let functions = module.functions.iter().map(|(_, f)| f);
    entries
        .chain(functions)
        .map(|f| f.expressions.iter().filter(|(_, e)| kind(e)).count())
        .sum()
}

#[test]
fn specialize_parameters_build_only_the_taken_branches() {
    let derivative = |e: &naga::Expression| matches!(e, naga::Expression::Derivative { .. });
    let call = |e: &naga::Expression| matches!(e, naga::Expression::CallResult(_));
    let plain = knobbed_fs::try_module_for(Knobs::default()).expect("validates");
    assert_eq!(count_expressions(&plain, derivative), 0);
    assert_eq!(count_expressions(&plain, call), 0);
    assert!(plain.functions.is_empty(), "no helper without `biased`");
    let smooth = knobbed_fs::try_module_for(Knobs {
        smooth: true,
        biased: true,
    })
    .expect("validates");
    assert_eq!(count_expressions(&smooth, derivative), 1);
    assert_eq!(count_expressions(&smooth, call), 1);
    assert!(wgsl_round_trip(&smooth).contains("fwidth("));
    // `module()` builds the default choices.
    assert_eq!(
        wgsl_round_trip(&knobbed_fs::module()),
        wgsl_round_trip(&plain)
    );

    // The CPU twins take the same choices as plain Rust values.
    let x = F32xN([0.0, 0.1, 0.2, 0.9]);
    let plain_quad = knobbed_fs::quad(Knobs::default(), x);
    assert_eq!(plain_quad.y.0, [0.25; 4]);
    assert_eq!(plain_quad.x.0[0], 0.25);
    let biased = Knobs {
        smooth: false,
        biased: true,
    };
    assert_eq!(knobbed_fs::quad(biased, x).x.0[0], 1.25);
    assert_eq!(knobbed_fs(biased, 0.0).x, 1.25);
    let smooth_quad = knobbed_fs::quad(
        Knobs {
            smooth: true,
            biased: false,
        },
        x,
    );
    // fwidth on the quad: |ddx| + |ddy| = 0.1 + 0.2, doubled.
    assert!(
        (smooth_quad.y.0[0] - 0.6).abs() < 1e-6,
        "{:?}",
        smooth_quad.y
    );
    // Lanes above 0.5 took the dynamic branch, lane by lane.
    assert_eq!(plain_quad.x.0[3], 0.9 + 0.25 - 1.0);
}
