//! The evaluation harness's contract: values cross bit for bit in both passes, quads are
//! laid out in the GPU's lane order, and calls that do not fit the function's signature
//! are errors that name it.

use toon_core::dsl::*;
use toon_wgpu::eval::{EvalError, EvalStage, Evaluator};

#[shader]
pub fn pass_through(a: f32, v: Vec3, i: i32, u: u32, b: bool) -> Vec4 {
    let flag = if b { 1.0 } else { 0.0 };
    vec4(a + v.x * 0.0, v.z, (i as f32) + (u as f32), flag)
}

#[shader]
pub fn echo(v: Vec3) -> Vec3 {
    v
}

#[shader]
pub fn pick(i: i32, u: u32, b: bool) -> i32 {
    if b {
        i
    } else {
        u as i32
    }
}

#[shader]
pub fn slopes(x: f32) -> Vec2 {
    vec2(ddx_fine(x), ddy_fine(x))
}

#[shader]
pub fn lookup(t: &Texture2d, s: &Sampler, u: f32) -> f32 {
    sample_level(t, s, vec2(u, 0.5), 0.0).x
}

fn evaluator() -> Option<Evaluator> {
    toon_wgpu::test_gpu().map(Evaluator::new)
}

#[test]
fn vec3_arguments_and_results_come_back_bit_for_bit_in_both_passes() {
    let Some(eval) = evaluator() else { return };
    // -0, a subnormal and a NaN payload survive the packing (the identity does no
    // arithmetic that could flush or quiet them).
    let values = [
        Vec3::new(-0.0, f32::from_bits(1), 3.5),
        Vec3::new(f32::from_bits(0x7fc0_1234), 1e38, -2.0),
        Vec3::new(7.0, 8.0, 9.0),
        Vec3::new(f32::MIN_POSITIVE, -1.0, 0.25),
    ];
    let inputs: Vec<(Vec3,)> = (0..1000).map(|i| (values[i % 4],)).collect();
    let out: Vec<Vec3> = eval.run(echo::ir, &inputs).expect("compute");
    let bits = |v: Vec3| v.to_array().map(f32::to_bits);
    for (i, o) in out.iter().enumerate() {
        assert_eq!(bits(*o), bits(values[i % 4]), "record {i}");
    }
    let quads: Vec<[(Vec3,); 4]> = (0..300).map(|_| values.map(|v| (v,))).collect();
    let out: Vec<[Vec3; 4]> = eval.run_quads(echo::ir, &quads).expect("fragment");
    for quad in out {
        for (lane, o) in quad.iter().enumerate() {
            assert_eq!(bits(*o), bits(values[lane]), "lane {lane}");
        }
    }
}

#[test]
fn integers_and_booleans_keep_their_values() {
    let Some(eval) = evaluator() else { return };
    let inputs = [
        (i32::MIN, 5u32, true),
        (-7, u32::MAX, false),
        (42, 3, false),
    ];
    let out: Vec<i32> = eval.run(pick::ir, &inputs).expect("compute");
    assert_eq!(out, [i32::MIN, -1, 3]);
    let mixed: Vec<Vec4> = eval
        .run(
            pass_through::ir,
            &[(1.5f32, Vec3::new(0.0, 0.0, 2.0), -3i32, 10u32, true)],
        )
        .expect("compute");
    assert_eq!(mixed, [Vec4::new(1.5, 2.0, 7.0, 1.0)]);
}

#[test]
fn quads_are_2x2_pixel_blocks_in_the_gpu_lane_order() {
    let Some(eval) = evaluator() else { return };
    // Lanes 0 upper-left, 1 upper-right, 2 lower-left, 3 lower-right: ddx_fine is the
    // row difference, ddy_fine the column difference. Enough quads for several rows.
    let quads: Vec<[(f32,); 4]> = (0..5000)
        .map(|q| {
            let base = q as f32;
            [(base,), (base + 1.0,), (base + 10.0,), (base + 13.0,)]
        })
        .collect();
    let out: Vec<[Vec2; 4]> = eval.run_quads(slopes::ir, &quads).expect("fragment");
    for (q, lanes) in out.iter().enumerate() {
        assert_eq!(
            *lanes,
            [
                Vec2::new(1.0, 10.0),
                Vec2::new(1.0, 12.0),
                Vec2::new(3.0, 10.0),
                Vec2::new(3.0, 12.0)
            ],
            "quad {q}"
        );
    }
    // A scalar call of a fragment-only function fills whole quads: derivatives are 0.
    let call = eval.call(slopes::ir);
    assert_eq!(call.stage().expect("builds"), EvalStage::Fragment);
    let scalar: Vec<Vec2> = call.run(&[(5.0f32,), (-1.0,)]).expect("fragment");
    assert_eq!(scalar, [Vec2::ZERO, Vec2::ZERO]);
}

#[test]
fn textures_and_samplers_bind_to_handle_parameters_in_order() {
    let Some(eval) = evaluator() else { return };
    let texture = Texture2d::from_fn(4, 1, ColorSpace::Linear, |x, _| {
        [
            [10, 0, 0, 255],
            [60, 0, 0, 255],
            [120, 0, 0, 255],
            [250, 0, 0, 255],
        ][x as usize]
    })
    .expect("texture");
    let sampler = Sampler::nearest_clamp();
    let inputs = [(0.1f32,), (0.3,), (0.6,), (0.9,), (-1.0,), (2.0,)];
    let out: Vec<f32> = eval
        .call(lookup::ir)
        .texture(&texture)
        .sampler(sampler)
        .run(&inputs)
        .expect("compute");
    let cpu: Vec<f32> = inputs
        .iter()
        .map(|&(u,)| lookup(&texture, &sampler, u))
        .collect();
    // The texel each lookup picks is the CPU's; its unorm8 value may be 1 ULP from
    // c / 255 (llvmpipe's conversion is), far less than between texels.
    for ((g, c), (u,)) in out.iter().zip(&cpu).zip(inputs) {
        assert!(
            (g - c).abs() <= c.abs() * f32::EPSILON,
            "u = {u}: GPU {g}, CPU {c}"
        );
    }
}

#[test]
fn a_call_that_does_not_fit_the_signature_is_an_error_naming_it() {
    let Some(eval) = evaluator() else { return };
    // One argument of the wrong type names its parameter.
    let err = eval
        .run::<(f32,), Vec3>(echo::ir, &[(1.0,)])
        .expect_err("wrong types");
    assert!(
        matches!(&err, EvalError::Parameter { function, parameter, position: 1, .. }
            if function == "echo" && parameter == "v"),
        "{err:?}"
    );
    let text = err.to_string();
    assert!(
        text.contains(
            "`echo` takes its parameter `v` (argument 1) as vec3<f32>, but the call gives f32"
        ),
        "{text}"
    );
    // A wrong count or result type gives the whole signature.
    let err = eval
        .run::<(Vec3,), f32>(echo::ir, &[(Vec3::ONE,)])
        .expect_err("wrong result");
    assert!(matches!(&err, EvalError::Signature { function, .. } if function == "echo"));
    let text = err.to_string();
    assert!(
        text.contains("`echo` has the signature (vec3<f32>) -> vec3<f32>")
            && text.contains("called as (vec3<f32>) -> f32"),
        "{text}"
    );

    let err = eval
        .run::<(f32,), f32>(lookup::ir, &[(0.5,)])
        .expect_err("no texture bound");
    assert!(
        err.to_string()
            .contains("takes (texture_2d<f32>, sampler) as its texture and sampler parameters"),
        "{err}"
    );
    let err = eval
        .call(lookup::ir)
        .sampler(Sampler::nearest_clamp())
        .run::<(f32,), f32>(&[(0.5,)])
        .expect_err("sampler where the texture goes");
    assert!(err.to_string().contains("bound (sampler)"), "{err}");
}
