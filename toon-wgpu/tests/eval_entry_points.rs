//! The evaluation harness beyond plain values: struct parameters and results (stage IO
//! and uniform structs), any number of arguments, vertex and fragment entry points with
//! their uniform blocks, textures and samplers, and the errors for signatures and
//! bindings that do not fit.

#![allow(
    clippy::needless_range_loop,
    reason = "the checks walk a vector's components, GPU, CPU and bound side by side, by index"
)]

use toon_core::dsl::*;
use toon_wgpu::eval::{Args, Bind, EvalError, Evaluator};

#[derive(ShaderIo, Clone, Copy, Debug, Default, PartialEq)]
pub struct Vertex {
    #[location(0)]
    pub position: Vec3,
    #[location(1)]
    pub normal: Vec3,
    #[location(2)]
    pub uv: Vec2,
}

#[derive(ShaderIo, Clone, Copy, Debug, Default, PartialEq)]
pub struct Varyings {
    #[builtin(position)]
    pub clip: Vec4,
    #[location(0)]
    pub normal: Vec3,
    #[location(1)]
    pub uv: Vec2,
    #[location(2)]
    pub id: u32,
}

/// Every member type a uniform block takes, with a `vec3` followed by an `f32` (packed
/// into its fourth slot) and a `mat3x3` (padded columns).
#[derive(Uniform, Clone, Copy, Debug, PartialEq)]
pub struct Scene {
    pub mvp: Mat4,
    pub normal_matrix: Mat3,
    pub tint: Vec3,
    pub strength: f32,
    pub scale: Vec2,
    pub count: i32,
    pub mask: u32,
}

#[derive(Uniform, Clone, Copy, Debug, PartialEq)]
pub struct Paint {
    #[range(0.0, 1.0)]
    pub gain: Vec4,
}

/// Moves members between the two structs without arithmetic, so every bit must come
/// back as given.
#[shader]
pub fn shuffle(v: Varyings, s: Scene, x: f32) -> Varyings {
    Varyings {
        clip: vec4(s.tint.x, s.tint.y, s.strength, x),
        normal: s.normal_matrix.y_axis,
        uv: vec2(v.clip.w, s.mvp.w_axis.z),
        id: v.id + s.mask,
    }
}

/// A uniform struct as a result (shader code cannot build one: uniform structs have no
/// lane twin, so it hands one on).
#[shader]
pub fn keep(s: Scene, v: Varyings) -> Scene {
    let _unused = v.id;
    s
}

/// Twelve parameters of five types; the sum has no multiplications (no fusing), so
/// each addition is correctly rounded on both sides, in the same order.
#[allow(clippy::too_many_arguments)]
#[shader]
pub fn twelve(
    a: f32,
    b: f32,
    c: f32,
    d: f32,
    e: f32,
    f: f32,
    g: f32,
    h: f32,
    i: Vec2,
    j: Vec3,
    k: u32,
    l: i32,
) -> Vec4 {
    let s = a + b + c + d + e + f + g + h;
    vec4(s + i.x, i.y + j.z, j.x + (k as f32), (l as f32) + j.y)
}

#[shader(vertex)]
pub fn place_vs(v: Vertex, #[uniform(binding = 0)] scene: Scene) -> Varyings {
    Varyings {
        clip: scene.mvp * vec4(v.position.x, v.position.y, v.position.z, 1.0),
        normal: scene.normal_matrix * v.normal,
        uv: v.uv,
        id: scene.mask,
    }
}

/// A texel times a uniform gain: one correctly rounded product per channel.
#[shader(fragment)]
pub fn gain_fs(
    v: Varyings,
    #[uniform(group = 1, binding = 0)] paint: Paint,
    #[texture(binding = 1)] albedo: &Texture2d,
    #[sampler(binding = 2)] nearest: &Sampler,
) -> Vec4 {
    sample(albedo, nearest, v.uv) * paint.gain
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Knobs {
    pub slope: bool,
}

/// A specialised entry point with a derivative in one of its choices.
#[shader(fragment)]
pub fn slope_fs(#[specialize] knobs: Knobs, #[location(0)] d: f32, #[location(1)] e: f32) -> Vec4 {
    if knobs.slope {
        vec4(ddx_fine(d), ddy_fine(d), e, 1.0)
    } else {
        vec4(d, e, 0.0, 1.0)
    }
}

fn evaluator() -> Option<Evaluator> {
    toon_wgpu::test_gpu().map(Evaluator::new)
}

fn scene() -> Scene {
    Scene {
        mvp: Mat4::from_cols_array(&[
            1.5,
            0.1,
            -0.2,
            0.0, //
            0.0,
            1.2,
            0.3,
            0.05, //
            0.25,
            -0.4,
            0.9,
            1.0, //
            0.3,
            -0.7,
            f32::from_bits(0x8000_0001),
            3.0,
        ]),
        normal_matrix: Mat3::from_cols_array(&[
            0.9,
            0.1,
            0.0,
            -0.1,
            f32::from_bits(1),
            0.2,
            0.0,
            0.3,
            1.1,
        ]),
        tint: Vec3::new(-0.0, 0.25, 0.5),
        strength: f32::from_bits(0x7fc0_0abc),
        scale: Vec2::new(2.0, -3.0),
        count: -7,
        mask: 0x1000,
    }
}

fn bits4(v: Vec4) -> [u32; 4] {
    v.to_array().map(f32::to_bits)
}

fn bits3(v: Vec3) -> [u32; 3] {
    v.to_array().map(f32::to_bits)
}

#[test]
fn struct_arguments_and_results_cross_bit_for_bit() {
    let Some(eval) = evaluator() else { return };
    let s = scene();
    let inputs: Vec<(Varyings, Scene, f32)> = (0..300u32)
        .map(|i| {
            let v = Varyings {
                clip: Vec4::new(0.0, 0.0, 0.0, f32::from_bits(0x8000_0000 | i)),
                normal: Vec3::splat(i as f32),
                uv: Vec2::new(i as f32 * 0.5, -1.0),
                id: i,
            };
            (v, s, f32::from_bits(i * 3 + 1))
        })
        .collect();
    let gpu: Vec<Varyings> = eval.run(shuffle::ir, &inputs).expect("compute");
    for ((v, s, x), g) in inputs.iter().zip(&gpu) {
        let c = shuffle(*v, *s, *x);
        assert_eq!(bits4(g.clip), bits4(c.clip), "{v:?}");
        assert_eq!(bits3(g.normal), bits3(c.normal));
        assert_eq!(
            g.uv.to_array().map(f32::to_bits),
            c.uv.to_array().map(f32::to_bits)
        );
        assert_eq!(g.id, c.id);
    }
    // The subnormal, the NaN payload and -0 went through untouched.
    assert_eq!(gpu[5].normal.y.to_bits(), 1);
    assert_eq!(gpu[5].clip.z.to_bits(), 0x7fc0_0abc);
    assert_eq!(gpu[5].clip.x.to_bits(), 0x8000_0000);
    assert_eq!(gpu[5].uv.y.to_bits(), 0x8000_0001);

    // A uniform struct comes back as the Rust struct, Mat3 padding and all.
    let gpu: Vec<Scene> = eval
        .run(keep::ir, &[(s, inputs[7].0), (s, inputs[9].0)])
        .expect("compute");
    assert_eq!(gpu.len(), 2);
    for (g, (v, _, _)) in gpu.iter().zip([inputs[7], inputs[9]]) {
        let c = keep(s, v);
        assert_eq!(
            g.mvp.to_cols_array().map(f32::to_bits),
            c.mvp.to_cols_array().map(f32::to_bits)
        );
        assert_eq!(
            g.normal_matrix.to_cols_array().map(f32::to_bits),
            c.normal_matrix.to_cols_array().map(f32::to_bits)
        );
        assert_eq!(
            (g.tint, g.scale, g.count, g.mask),
            (c.tint, c.scale, c.count, c.mask)
        );
        assert_eq!(g.strength.to_bits(), c.strength.to_bits());
    }

    // The same in the fragment pass, as quads.
    let quads: Vec<[(Varyings, Scene, f32); 4]> = inputs
        .chunks_exact(4)
        .map(|q| [q[0], q[1], q[2], q[3]])
        .collect();
    let gpu: Vec<[Varyings; 4]> = eval.run_quads(shuffle::ir, &quads).expect("fragment");
    for (quad, lanes) in quads.iter().zip(&gpu) {
        for ((v, s, x), g) in quad.iter().zip(lanes) {
            let c = shuffle(*v, *s, *x);
            assert_eq!(bits4(g.clip), bits4(c.clip));
            assert_eq!(g.id, c.id);
        }
    }
}

#[test]
fn twelve_arguments_as_a_tuple_and_as_args() {
    let Some(eval) = evaluator() else { return };
    let inputs: Vec<_> = (0..500)
        .map(|n| {
            let x = n as f32;
            (
                x * 0.1,
                1.0 / (x + 1.0),
                -x,
                1e-3,
                x * x,
                0.5,
                -0.25,
                1e7,
                Vec2::new(x, -x),
                Vec3::new(0.1, x * 0.01, 3.0),
                n as u32,
                -n,
            )
        })
        .collect();
    let cpu: Vec<Vec4> = inputs
        .iter()
        .map(|&(a, b, c, d, e, f, g, h, i, j, k, l)| twelve(a, b, c, d, e, f, g, h, i, j, k, l))
        .collect();
    let tuple: Vec<Vec4> = eval.run(twelve::ir, &inputs).expect("tuple");
    assert_eq!(
        tuple.iter().map(|v| bits4(*v)).collect::<Vec<_>>(),
        cpu.iter().map(|v| bits4(*v)).collect::<Vec<_>>()
    );
    let args: Vec<Args> = inputs.iter().map(|&t| Args::from(t)).collect();
    let dynamic: Vec<Vec4> = eval.run(twelve::ir, &args).expect("args");
    assert_eq!(dynamic, tuple);
    // Args built one value at a time, run as quads: each lane its own record.
    let quads: Vec<[Args; 4]> = inputs
        .chunks_exact(4)
        .map(|q| {
            std::array::from_fn(|lane| {
                let (a, b, c, d, e, f, g, h, i, j, k, l) = q[lane];
                let mut args = Args::new().with(a).with(b).with(c).with(d);
                for x in [e, f, g, h] {
                    args.push(x);
                }
                args.with(i).with(j).with(k).with(l)
            })
        })
        .collect();
    let gpu: Vec<[Vec4; 4]> = eval.run_quads(twelve::ir, &quads).expect("quads");
    let flat: Vec<Vec4> = gpu.into_iter().flatten().collect();
    assert_eq!(flat, cpu[..flat.len()]);
}

/// The bound on `|GPU - CPU|` for one row of a matrix-vector product, `sum_j m_j x_j`
/// with `n` terms: each side is within `gamma_n * sum |m_j x_j|` of the exact sum
/// (Higham, Accuracy and Stability, 3.1, for any order of the additions and with or
/// without fused multiply-adds), `gamma_n = n u / (1 - n u)`, `u = 2^-24`; plus
/// `sum |m_j| e_j` where the inputs `x_j` differ by `e_j` between the sides.
fn row_bound(m: &[f32], x: &[f32], x_err: &[f64]) -> f64 {
    let n = m.len() as f64;
    let u = f64::from(f32::EPSILON) / 2.0;
    let gamma = n * u / (1.0 - n * u);
    let magnitude: f64 = m.iter().zip(x).map(|(a, b)| f64::from(*a * *b).abs()).sum();
    let carried: f64 = m
        .iter()
        .zip(x_err)
        .map(|(a, e)| f64::from(*a).abs() * e)
        .sum();
    2.0 * gamma * magnitude + carried
}

fn vertices() -> Vec<Vertex> {
    (0..1000)
        .map(|i| {
            let t = i as f32 * 0.013;
            Vertex {
                position: Vec3::new(t.sin() * 3.0, t.cos() - 0.5, t * 0.1 - 4.0),
                normal: Vec3::new(t.cos(), 0.3, t.sin()).normalize(),
                uv: Vec2::new(t.fract(), 1.0 - (t * 0.5).fract()),
            }
        })
        .collect()
}

#[test]
fn a_vertex_entry_point_runs_over_vertices_with_its_uniforms() {
    let Some(eval) = evaluator() else { return };
    let scene = scene();
    let vertices = vertices();
    let gpu: Vec<Varyings> = eval
        .run_vertex(place_vs::ir, &vertices, &[Bind::uniform(0, &scene)])
        .expect("vertex");
    assert_eq!(gpu.len(), vertices.len());
    let bound_rows = |m: [[f32; 4]; 4], x: [f32; 4]| -> [f64; 4] {
        std::array::from_fn(|r| row_bound(&m.map(|c| c[r]), &x, &[0.0; 4]))
    };
    for (v, g) in vertices.iter().zip(&gpu) {
        // The CPU form: the entry point itself, called with the same values.
        let c = place_vs(*v, scene);
        let p = [v.position.x, v.position.y, v.position.z, 1.0];
        let clip_bound = bound_rows(scene.mvp.to_cols_array_2d(), p);
        for k in 0..4 {
            let d = f64::from((g.clip[k] - c.clip[k]).abs());
            assert!(
                d <= clip_bound[k],
                "clip[{k}] of {v:?}: GPU {} CPU {} bound {}",
                g.clip[k],
                c.clip[k],
                clip_bound[k]
            );
        }
        let m = scene.normal_matrix.to_cols_array_2d();
        for k in 0..3 {
            let bound = row_bound(&m.map(|col| col[k]), &v.normal.to_array(), &[0.0; 3]);
            let d = f64::from((g.normal[k] - c.normal[k]).abs());
            assert!(
                d <= bound,
                "normal[{k}] of {v:?}: GPU {} CPU {}",
                g.normal[k],
                c.normal[k]
            );
        }
        assert_eq!(g.uv, c.uv);
        assert_eq!(g.id, scene.mask);
    }
    // The builder form gives the same.
    let again: Vec<Varyings> = eval
        .entry(place_vs::ir)
        .uniform(0, &scene)
        .run_vertex(&vertices[..10])
        .expect("vertex");
    assert_eq!(again, gpu[..10]);
}

fn albedo() -> Texture2d {
    Texture2d::from_fn(8, 4, ColorSpace::Linear, |x, y| {
        [
            (x * 31) as u8,
            (y * 60 + 10) as u8,
            ((x + y) * 17) as u8,
            255 - (x * 20) as u8,
        ]
    })
    .expect("texture")
}

#[test]
fn a_fragment_entry_point_runs_with_its_uniform_block_texture_and_sampler() {
    let Some(eval) = evaluator() else { return };
    let paint = Paint {
        gain: Vec4::new(0.8, 0.55, 1.0, 0.3),
    };
    let texture = albedo();
    let sampler = Sampler::nearest_clamp();
    // Texel centres, so the texel nearest filtering picks is never in doubt (Vulkan's
    // sub-texel precision moves the position by at most 2^-4 texel).
    let varyings: Vec<Varyings> = (0..32u32)
        .map(|i| Varyings {
            uv: Vec2::new(((i % 8) as f32 + 0.5) / 8.0, ((i / 8) as f32 + 0.5) / 4.0),
            id: i,
            ..Default::default()
        })
        .collect();
    let gpu: Vec<Vec4> = eval
        .entry(gain_fs::ir)
        .uniform((1, 0), &paint)
        .texture(1, &texture)
        .sampler(2, sampler)
        .run_fragment(&varyings)
        .expect("fragment");
    for (v, g) in varyings.iter().zip(&gpu) {
        let c = gain_fs(*v, paint.kept_in_range(), &texture, &sampler);
        // The unorm8 texel converts within 1 ULP on the GPU and 0.5 ULP on the CPU
        // (one division); the product rounds once on each side: 2 ULP of the result,
        // plus the smallest normal for results that flush.
        for k in 0..4 {
            let bound = c[k].abs() * 2.0 * f32::EPSILON + f32::MIN_POSITIVE;
            assert!(
                (g[k] - c[k]).abs() <= bound,
                "{v:?}[{k}]: GPU {} CPU {}",
                g[k],
                c[k]
            );
        }
    }
    // A uniform block is uploaded with `to_bytes()`, members kept in their `#[range]`.
    let loud = Paint {
        gain: Vec4::new(4.0, -1.0, 0.5, f32::NAN),
    };
    let gpu: Vec<Vec4> = eval
        .run_fragment(
            gain_fs::ir,
            &varyings[9..10],
            &[
                Bind::uniform((1, 0), &loud),
                Bind::texture(1, &texture),
                Bind::sampler(2, sampler),
            ],
        )
        .expect("fragment");
    let texel = texture.texel(1, 1);
    assert_eq!(loud.kept_in_range().gain, Vec4::new(1.0, 0.0, 0.5, 0.0));
    assert!(
        (gpu[0] - texel * Vec4::new(1.0, 0.0, 0.5, 0.0))
            .abs()
            .max_element()
            <= 2.0 * f32::EPSILON
    );
}

#[test]
fn specialized_fragment_entry_points_run_as_whole_quads_or_as_quads() {
    let Some(eval) = evaluator() else { return };
    let slope = Knobs { slope: true };
    let inputs: Vec<Args> = (0..50)
        .map(|i| Args::new().with(i as f32).with(-(i as f32)))
        .collect();
    // One input per quad: derivatives are 0, as the scalar CPU call gives.
    let gpu: Vec<Vec4> = eval
        .entry(|mb| slope_fs::ir(mb, slope))
        .run_fragment(&inputs)
        .expect("fragment");
    for (i, g) in gpu.iter().enumerate() {
        assert_eq!(*g, slope_fs(slope, i as f32, -(i as f32)), "input {i}");
        assert_eq!(*g, Vec4::new(0.0, 0.0, -(i as f32), 1.0));
    }
    // As 2x2 quads, the lane differences, as the quad twin gives them.
    let quads: Vec<[Args; 4]> = (0..40)
        .map(|q| {
            let b = q as f32;
            [b, b + 1.0, b + 10.0, b + 13.0].map(|d| Args::new().with(d).with(b))
        })
        .collect();
    let gpu: Vec<[Vec4; 4]> = eval
        .entry(|mb| slope_fs::ir(mb, slope))
        .run_fragment_quads(&quads)
        .expect("quads");
    for (q, lanes) in gpu.iter().enumerate() {
        let b = q as f32;
        let d = Lanes::<f32>::from([b, b + 1.0, b + 10.0, b + 13.0]);
        let cpu: [Vec4; 4] = slope_fs::quad(slope, d, b).into();
        assert_eq!(*lanes, cpu, "quad {q}");
    }
    // The other choice has no derivative and passes the values through.
    let gpu: Vec<Vec4> = eval
        .entry(|mb| slope_fs::ir(mb, Knobs::default()))
        .run_fragment(&inputs[..3])
        .expect("fragment");
    assert_eq!(gpu[2], Vec4::new(2.0, -2.0, 0.0, 1.0));
}

fn error_text<T: std::fmt::Debug>(r: Result<T, EvalError>) -> (EvalError, String) {
    let e = r.expect_err("an error");
    let text = e.to_string();
    (e, text)
}

#[test]
fn signatures_and_bindings_that_do_not_fit_are_errors_naming_the_parameter() {
    let Some(eval) = evaluator() else { return };
    let scene = scene();
    let texture = albedo();
    let paint = Paint { gain: Vec4::ONE };
    let v = Varyings::default();

    // A struct argument of the wrong struct.
    let (e, text) =
        error_text(eval.run::<(Varyings, Paint, f32), Varyings>(shuffle::ir, &[(v, paint, 1.0)]));
    assert!(
        matches!(e, EvalError::Parameter { ref parameter, position: 2, .. } if parameter == "s"),
        "{e:?}"
    );
    assert!(
        text.contains("parameter `s` (argument 2) as Scene { mvp: mat4x4<f32>"),
        "{text}"
    );
    assert!(
        text.contains("the call gives Paint { gain: vec4<f32> }"),
        "{text}"
    );

    // Args records must agree with each other.
    let (e, _) = error_text(eval.run::<Args, Vec4>(
        twelve::ir,
        &[Args::new().with(1.0f32), Args::new().with(1u32)],
    ));
    assert!(matches!(e, EvalError::Records { record: 1, .. }), "{e:?}");

    // A missing uniform block names the parameter and the call that gives it.
    let (e, text) = error_text(
        eval.entry(place_vs::ir)
            .run_vertex::<Vertex, Varyings>(&[Vertex::default()]),
    );
    assert!(
        matches!(e, EvalError::MissingBinding { ref parameter, .. } if parameter == "scene"),
        "{e:?}"
    );
    assert!(text.contains("`place_vs` binds a uniform block `Scene` as its parameter `scene` at @group(0) @binding(0)"), "{text}");
    assert!(text.contains(".uniform((0, 0), ..)"), "{text}");

    // The wrong uniform struct at a binding.
    let (e, text) = error_text(
        eval.entry(place_vs::ir)
            .uniform(0, &paint)
            .run_vertex::<Vertex, Varyings>(&[Vertex::default()]),
    );
    assert!(
        matches!(e, EvalError::WrongBinding { ref parameter, .. } if parameter == "scene"),
        "{e:?}"
    );
    assert!(
        text.contains("but the call gave a uniform block `Paint { gain: vec4<f32> }`"),
        "{text}"
    );

    // A texture where the sampler goes, and a binding the entry point does not have.
    let (e, _) = error_text(
        eval.entry(gain_fs::ir)
            .uniform((1, 0), &paint)
            .texture(1, &texture)
            .texture(2, &texture)
            .run_fragment::<Varyings, Vec4>(&[v]),
    );
    assert!(
        matches!(e, EvalError::WrongBinding { ref parameter, binding: 2, .. } if parameter == "nearest"),
        "{e:?}"
    );
    let (e, text) = error_text(
        eval.entry(gain_fs::ir)
            .uniform((1, 0), &paint)
            .uniform(0, &scene)
            .texture(1, &texture)
            .sampler(2, Sampler::nearest_clamp())
            .run_fragment::<Varyings, Vec4>(&[v]),
    );
    assert!(
        matches!(
            e,
            EvalError::UnknownBinding {
                group: 0,
                binding: 0,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(
        text.contains("`paint` (a uniform block `Paint`) at @group(1) @binding(0)"),
        "{text}"
    );
    let (e, _) = error_text(
        eval.entry(place_vs::ir)
            .uniform(0, &scene)
            .uniform(0, &scene)
            .run_vertex::<Vertex, Varyings>(&[Vertex::default()]),
    );
    assert!(matches!(e, EvalError::UnknownBinding { .. }), "{e:?}");

    // Stage inputs of the wrong type name the parameter.
    let (e, _) = error_text(eval.run_vertex::<_, Varyings, Varyings>(
        place_vs::ir,
        &[v],
        &[Bind::uniform(0, &scene)],
    ));
    assert!(
        matches!(e, EvalError::Parameter { ref parameter, .. } if parameter == "v"),
        "{e:?}"
    );

    // An entry point of the other stage, and a plain function given as an entry point.
    let (e, text) = error_text(
        eval.entry(place_vs::ir)
            .uniform(0, &scene)
            .run_fragment::<Vertex, Vec4>(&[Vertex::default()]),
    );
    assert!(matches!(e, EvalError::WrongStage { .. }), "{e:?}");
    assert!(
        text.contains("`place_vs` is a vertex entry point; run it with `run_vertex`"),
        "{text}"
    );
    let (e, text) = error_text(
        eval.entry(shuffle::ir)
            .run_vertex::<Varyings, Varyings>(&[v]),
    );
    assert!(
        matches!(
            e,
            EvalError::NotAnEntryPoint {
                stage: "vertex",
                ..
            }
        ),
        "{e:?}"
    );
    assert!(text.contains("built no entry point"), "{text}");

    // A function's result type that differs.
    let (e, _) = error_text(
        eval.entry(place_vs::ir)
            .uniform(0, &scene)
            .run_vertex::<Vertex, Vec4>(&[Vertex::default()]),
    );
    assert!(matches!(e, EvalError::Signature { .. }), "{e:?}");
}
