//! Matrices built in shader code with glam's `Mat3::from_cols` / `Mat4::from_cols`, in
//! every form: the function itself (glam's own constructor), its `quad` and `pair`
//! twins (columns uniform or lanes), and its IR on the GPU through `toon_wgpu::eval`.
//! The twins give the function's bits exactly (the DSL's contract); the GPU is within a
//! bound of the products and sums it computes (below).
//!
//! The GPU side uses `toon_wgpu::test_gpu()`; with `TOON_REQUIRE_GPU=1` a missing
//! adapter fails the test instead of skipping it.

use toon_core::dsl::*;
use toon_wgpu::eval::Evaluator;

/// A tangent frame from a normal and a tangent, applied to a tangent-space vector, as
/// normal mapping does: one column uniform (`Vec3::Z` crossed in), two from the inputs.
#[shader]
pub fn tangent_to_world(normal: Vec3, tangent: Vec3, v: Vec3) -> Vec3 {
    let bitangent = cross(normal, tangent);
    let frame = Mat3::from_cols(tangent, bitangent, normal);
    frame * v
}

/// A 4x4 transform with a uniform last column, applied to a point.
#[shader]
pub fn translate_scale(p: Vec4, scale: f32) -> Vec4 {
    let m = Mat4::from_cols(
        Vec4::new(scale, 0.0, 0.0, 0.0),
        Vec4::new(0.0, scale, 0.0, 0.0),
        Vec4::new(0.0, 0.0, scale, 0.0),
        Vec4::new(1.0, 2.0, 3.0, 1.0),
    );
    m * p
}

fn inputs() -> Vec<(Vec3, Vec3, Vec3)> {
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 40) as f32 / (1u64 << 24) as f32) * 4.0 - 2.0
    };
    (0..1024)
        .map(|_| {
            let mut v = || Vec3::new(next(), next(), next());
            (v(), v(), v())
        })
        .collect()
}

#[test]
fn the_twins_build_the_matrices_glam_builds() {
    let inputs = inputs();
    for chunk in inputs.chunks_exact(8) {
        let scalar: Vec<Vec3> = chunk
            .iter()
            .map(|&(n, t, v)| tangent_to_world(n, t, v))
            .collect();
        for (&(n, t, v), s) in chunk.iter().zip(&scalar) {
            let b = n.cross(t);
            assert_eq!(*s, Mat3::from_cols(t, b, n) * v);
        }
        let lanes = |k: usize| -> Lanes<Vec3, 8> {
            Lanes::<Vec3, 8>::from(core::array::from_fn::<Vec3, 8, _>(|i| match k {
                0 => chunk[i].0,
                1 => chunk[i].1,
                _ => chunk[i].2,
            }))
        };
        let pair: [Vec3; 8] = tangent_to_world::pair(lanes(0), lanes(1), lanes(2)).into();
        assert_eq!(pair.to_vec(), scalar);
        let quad_of = |k: usize, h: usize| -> Lanes<Vec3> {
            Lanes::<Vec3>::from(core::array::from_fn::<Vec3, 4, _>(|i| match k {
                0 => chunk[4 * h + i].0,
                1 => chunk[4 * h + i].1,
                _ => chunk[4 * h + i].2,
            }))
        };
        for h in 0..2 {
            let quad: [Vec3; 4] =
                tangent_to_world::quad(quad_of(0, h), quad_of(1, h), quad_of(2, h)).into();
            assert_eq!(quad.to_vec(), scalar[4 * h..4 * h + 4]);
        }
        // One input for every lane gives every lane the function's value.
        let (n, t, v) = chunk[0];
        let quad: [Vec3; 4] = tangent_to_world::quad(n, t, v).into();
        assert_eq!(quad, [scalar[0]; 4]);
    }
    let p = Vec4::new(1.0, -2.0, 0.5, 1.0);
    assert_eq!(translate_scale(p, 2.0), Vec4::new(3.0, -2.0, 4.0, 1.0));
    let quad: [Vec4; 4] =
        translate_scale::quad(p, Lanes::<f32>::from([2.0, 1.0, 0.0, -1.0])).into();
    assert_eq!(quad[0], translate_scale(p, 2.0));
    assert_eq!(quad[3], translate_scale(p, -1.0));
}

#[test]
fn the_gpu_builds_the_same_matrices() {
    let Some(gpu) = toon_wgpu::test_gpu() else {
        return;
    };
    let eval = Evaluator::new(gpu);
    let inputs = inputs();
    let gpu_out: Vec<Vec3> = eval.run(tangent_to_world::ir, &inputs).expect("runs");
    for (&(n, t, v), g) in inputs.iter().zip(gpu_out) {
        let c = tangent_to_world(n, t, v);
        // Each component is three products of a column entry and a component of `v`,
        // summed: each operation rounds within half an ULP (or fuses), and the bitangent's
        // entries are themselves a difference of two products. 8 ULPs of the sum of the
        // terms' magnitudes covers both roundings on either side.
        let b = n.cross(t);
        let magnitude = (t.abs() * v.x.abs() + b.abs() * v.y.abs() + n.abs() * v.z.abs())
            + (n.abs().yzx() * t.abs().zxy() + n.abs().zxy() * t.abs().yzx()) * v.y.abs();
        let bound = magnitude * (8.0 * f32::EPSILON);
        assert!(
            (g - c).abs().cmple(bound).all(),
            "GPU {g} vs CPU {c} (bound {bound}) for {n} {t} {v}"
        );
    }
    let points: Vec<(Vec4, f32)> = (0..256)
        .map(|i| {
            (
                Vec4::new(i as f32, -(i as f32), 0.5, 1.0),
                (i % 7) as f32 - 3.0,
            )
        })
        .collect();
    let gpu_points: Vec<Vec4> = eval.run(translate_scale::ir, &points).expect("runs");
    for (&(p, s), g) in points.iter().zip(gpu_points) {
        // Exact: small integers and halves times small integers, summed with zeros.
        assert_eq!(g, translate_scale(p, s), "translate_scale({p}, {s})");
    }
}
