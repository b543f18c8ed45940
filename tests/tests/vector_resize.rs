//! glam's vector resizing as shader libraries use it: `.extend(s)`, `.truncate()` and
//! swizzles that build a longer vector (`uv.xyxy()`), in every form: the function (glam's
//! own methods), its `quad` and `pair` twins, and its IR on the GPU through
//! `toon_wgpu::eval`. Resizing moves components without arithmetic, and the sums below
//! are of small dyadic values, exact in f32, so every form gives the same bits.
//!
//! The GPU side uses `toon_wgpu::test_gpu()`; with `TOON_REQUIRE_GPU=1` a missing
//! adapter fails the test instead of skipping it.

use toon_core::dsl::*;
use toon_wgpu::eval::Evaluator;

/// A homogeneous point from a position, its depth dropped again, and a 2-D offset spread
/// over four components.
#[shader]
pub fn resize(p: Vec3, uv: Vec2, w: f32) -> Vec4 {
    let homogeneous = p.extend(w);
    let back = homogeneous.truncate();
    let flat = back.truncate().extend(w * 0.5);
    let spread = uv.xyxy() + uv.yyxx();
    flat.extend(0.25) + spread + back.zzz().extend(1.0)
}

fn inputs() -> Vec<(Vec3, Vec2, f32)> {
    (0..512)
        .map(|i| {
            let f = |k: i32| ((i * 7 + k * 13) % 64 - 32) as f32 * 0.25;
            (Vec3::new(f(0), f(1), f(2)), Vec2::new(f(3), f(4)), f(5))
        })
        .collect()
}

fn expected(p: Vec3, uv: Vec2, w: f32) -> Vec4 {
    let flat = Vec4::new(p.x, p.y, w * 0.5, 0.25);
    let spread = Vec4::new(uv.x + uv.y, uv.y + uv.y, uv.x + uv.x, uv.y + uv.x);
    flat + spread + Vec4::new(p.z, p.z, p.z, 1.0)
}

#[test]
fn every_cpu_form_resizes_as_glam_does() {
    let inputs = inputs();
    for chunk in inputs.chunks_exact(8) {
        let scalar: Vec<Vec4> = chunk.iter().map(|&(p, uv, w)| resize(p, uv, w)).collect();
        for (&(p, uv, w), s) in chunk.iter().zip(&scalar) {
            assert_eq!(*s, expected(p, uv, w));
        }
        let p: [Vec3; 8] = core::array::from_fn(|i| chunk[i].0);
        let uv: [Vec2; 8] = core::array::from_fn(|i| chunk[i].1);
        let w: [f32; 8] = core::array::from_fn(|i| chunk[i].2);
        let pair: [Vec4; 8] = resize::pair(
            Lanes::<Vec3, 8>::from(p),
            Lanes::<Vec2, 8>::from(uv),
            Lanes::<f32, 8>::from(w),
        )
        .into();
        assert_eq!(pair.to_vec(), scalar);
        // A uniform `w` with lane vectors: the twin extends lanes by a uniform value.
        let quad: [Vec4; 4] = resize::quad(
            Lanes::<Vec3>::from([p[0], p[1], p[2], p[3]]),
            Lanes::<Vec2>::from([uv[0], uv[1], uv[2], uv[3]]),
            w[0],
        )
        .into();
        for i in 0..4 {
            assert_eq!(quad[i], resize(p[i], uv[i], w[0]));
        }
    }
}

#[test]
fn the_gpu_resizes_as_the_cpu_does() {
    let Some(gpu) = toon_wgpu::test_gpu() else {
        return;
    };
    let eval = Evaluator::new(gpu);
    let inputs = inputs();
    let out: Vec<Vec4> = eval.run(resize::ir, &inputs).expect("runs");
    for (&(p, uv, w), g) in inputs.iter().zip(out) {
        assert_eq!(g, resize(p, uv, w), "resize({p}, {uv}, {w})");
    }
}
