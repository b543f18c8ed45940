//! The two user programs' entry points (`toon_tests::user_programs`) run on the GPU
//! through `toon_wgpu::eval`, each compared with the entry point itself called in Rust
//! with the same values, within a bound derived from the GPU's accuracy requirements.
//!
//! Each comparison carries, next to the CPU value, a bound on `|GPU - CPU|` built up
//! operation by operation ([`E`]):
//! - `+ - *` are correctly rounded on both sides, but the GPU may fuse a multiply-add:
//!   each operation may differ by 2u of its result (u = 2^-24: one rounding on each
//!   side, a fused one skipping the GPU's), on top of the operands' own bounds;
//! - `normalize`: the GPU within 8 ULP of 1 per component of the unit result (`sqrt`
//!   ~5 ULP, a few more for the normalisation), glam's (a correctly rounded `sqrt` and
//!   a division) within 3: 11 ULP of 1 between them, plus the input's error over its
//!   length (twice: the direction moves by at most that);
//! - `pow(x, y)` is `exp2(y * log2(x))` on the GPU: `log2` within 2^-21 absolute in
//!   [0.5, 2] and 3 ULP elsewhere, the product rounded, `exp2` within (3 + 2|t|) ULP;
//!   the CPU within 0.54 ULP; plus `y * x^(y - 1)` times the error of `x`;
//! - a texture sample is taken with constant textures (so neither filter weights nor
//!   coordinates matter) and its GPU value is measured through `eval` on the same
//!   texture (the sRGB decode's and unorm8 conversion's difference), then carried on;
//! - llvmpipe flushes subnormals: every bound has the smallest normal added.

#![allow(
    clippy::needless_range_loop,
    reason = "the checks walk a vector's components, GPU, CPU and bound side by side, by index"
)]

use toon_core::dsl::*;
use toon_tests::user_programs::{anime, gooch};
use toon_wgpu::eval::{Bind, Evaluator};

const U: f64 = 1.0 / 16_777_216.0; // 2^-24
const ULP_OF_ONE: f64 = 2.0 * U; // 2^-23
const FLUSH: f64 = f32::MIN_POSITIVE as f64;

/// A CPU value and a bound on how far the GPU's may be from it.
#[derive(Clone, Copy, Debug)]
struct E {
    v: f64,
    e: f64,
}

fn exact(v: f32) -> E {
    E {
        v: f64::from(v),
        e: 0.0,
    }
}

fn rounded(v: f64, e: f64) -> E {
    E {
        v,
        e: e + 2.0 * U * v.abs(),
    }
}

impl E {
    fn add(self, o: E) -> E {
        rounded(self.v + o.v, self.e + o.e)
    }
    fn sub(self, o: E) -> E {
        rounded(self.v - o.v, self.e + o.e)
    }
    fn mul(self, o: E) -> E {
        rounded(
            self.v * o.v,
            self.v.abs() * o.e + o.v.abs() * self.e + self.e * o.e,
        )
    }
    /// `self / o`: WGSL allows the GPU 2.5 ULP for a divisor in the normal range, the
    /// CPU rounds correctly (0.5 ULP); the operands' bounds carried through the
    /// quotient (for `|o.e| < |o.v|`, which every divisor here meets by far).
    fn div(self, o: E) -> E {
        let r = self.v / o.v;
        assert!(
            o.e < o.v.abs() / 2.0,
            "the division bound needs a divisor away from 0"
        );
        E {
            v: r,
            e: (self.e + r.abs() * o.e) / (o.v.abs() - o.e) + 3.0 * ulp(r),
        }
    }
    fn saturate(self) -> E {
        E {
            v: self.v.clamp(0.0, 1.0),
            e: self.e,
        }
    }
    /// `pow(self, y)` for an exact `y >= 1` (every exponent here: the members' ranges
    /// start at 0.5, the values used are 2 to 5).
    fn pow(self, y: f32) -> E {
        let y = f64::from(y);
        assert!(y >= 1.0, "the bound's input term assumes y >= 1");
        let x = self.v.max(0.0);
        let input = y * (x + self.e).powf(y - 1.0) * self.e;
        let r = x.powf(y);
        if x <= 2.0 * FLUSH || r < FLUSH {
            // log2(0) is -inf and the result 0 on both sides; near it the result is
            // below (x + e)^y.
            return E {
                v: r,
                e: (x + self.e).powf(y) + input + FLUSH,
            };
        }
        let l = x.log2();
        let dl = if (0.5..=2.0).contains(&x) {
            2f64.powi(-21)
        } else {
            3.0 * ulp(l)
        };
        let t = y * l;
        let dt = y * dl + ulp(t) / 2.0;
        let gpu = r * std::f64::consts::LN_2 * dt + (3.0 + 2.0 * t.abs()) * ulp(r);
        let cpu = 0.54 * ulp(r);
        E {
            v: r,
            e: gpu + cpu + input,
        }
    }
}

/// The f32 ULP at `x`.
fn ulp(x: f64) -> f64 {
    let x = (x.abs() as f32).max(f32::MIN_POSITIVE);
    f64::from(f32::from_bits(x.to_bits() + 1) - x)
}

/// `mix(a, b, t)` as `a * (1 - t) + b * t`, plus what a driver's other form
/// (`a + t * (b - a)`) may differ by: both are within a few roundings of the exact value,
/// each rounding at most 2u of the largest magnitude involved, four on the two sides.
fn mix_e(a: E, b: E, t: E) -> E {
    let m = a.mul(exact(1.0).sub(t)).add(b.mul(t));
    E {
        v: m.v,
        e: m.e + 8.0 * U * (a.v.abs() + b.v.abs()),
    }
}

/// `smoothstep_stable(low, high, x)` for `low < high` apart by far more than their
/// bounds: `t = saturate((x - low) / (high - low))` (saturating moves no value
/// further from another), then `t * t * (3 - 2t)`.
fn smoothstep_e(low: E, high: E, x: E) -> E {
    let t = x.sub(low).div(high.sub(low)).saturate();
    t.mul(t).mul(exact(3.0).sub(exact(2.0).mul(t))).saturate()
}

fn vec3e(v: Vec3) -> [E; 3] {
    v.to_array().map(exact)
}

fn dot(a: &[E], b: &[E]) -> E {
    a.iter()
        .zip(b)
        .map(|(x, y)| x.mul(*y))
        .reduce(E::add)
        .expect("non-empty")
}

/// `normalize` of a vector with per-component bounds (see the module docs).
fn normalize(v: [E; 3]) -> [E; 3] {
    let length = v.iter().map(|c| c.v * c.v).sum::<f64>().sqrt();
    let moved = v.iter().map(|c| c.e * c.e).sum::<f64>().sqrt();
    v.map(|c| E {
        v: c.v / length,
        e: 11.0 * ULP_OF_ONE + 2.0 * moved / length,
    })
}

/// `m * x` of a column-major matrix with bounded `x`: each row a sum of products.
fn mat_vec<const N: usize>(columns: [[f32; N]; N], x: [E; N]) -> [E; N] {
    std::array::from_fn(|row| {
        let m: Vec<E> = columns.iter().map(|c| exact(c[row])).collect();
        dot(&m, &x)
    })
}

fn check(what: &str, gpu: f32, cpu: f32, bound: E) {
    let limit = bound.e + FLUSH;
    let d = f64::from(gpu - cpu).abs();
    assert!(
        d <= limit,
        "{what}: GPU {gpu}, CPU {cpu}, |difference| {d:e} over the bound {limit:e}"
    );
    // The bound tracks the CPU value it was built with.
    assert!(
        (bound.v - f64::from(cpu)).abs() <= bound.e.max(1e-6) + 1e-6 * bound.v.abs(),
        "{what}: the bound's value {} is not the CPU's {cpu}",
        bound.v
    );
}

fn evaluator() -> Option<Evaluator> {
    toon_wgpu::test_gpu().map(Evaluator::new)
}

/// A right-handed view from `eye` towards the origin, y up.
fn look_at(eye: Vec3) -> Mat4 {
    let f = (-eye).normalize();
    let s = f.cross(Vec3::Y).normalize();
    let u = s.cross(f);
    Mat4::from_cols(
        Vec4::new(s.x, u.x, -f.x, 0.0),
        Vec4::new(s.y, u.y, -f.y, 0.0),
        Vec4::new(s.z, u.z, -f.z, 0.0),
        Vec4::new(-s.dot(eye), -u.dot(eye), f.dot(eye), 1.0),
    )
}

/// A right-handed perspective projection to WebGPU's depth range [0, 1].
fn perspective(fov_y: f32, aspect: f32, near: f32, far: f32) -> Mat4 {
    let h = 1.0 / (0.5 * fov_y).tan();
    let r = far / (near - far);
    Mat4::from_cols(
        Vec4::new(h / aspect, 0.0, 0.0, 0.0),
        Vec4::new(0.0, h, 0.0, 0.0),
        Vec4::new(0.0, 0.0, r, -1.0),
        Vec4::new(0.0, 0.0, r * near, 0.0),
    )
}

fn gooch_scene() -> gooch::GoochScene {
    let model = Mat4::from_translation(Vec3::new(0.5, -0.25, 2.0))
        * Mat4::from_rotation_y(0.7)
        * Mat4::from_rotation_x(-0.3)
        * Mat4::from_scale(Vec3::new(1.2, 0.8, 1.0));
    let view = look_at(Vec3::new(1.0, 2.0, 6.0));
    let projection = perspective(0.9, 16.0 / 9.0, 0.1, 50.0);
    gooch::GoochScene {
        model,
        matrix: projection * view,
        vector: Mat3::from_mat4(model).inverse().transpose(),
        constant: Vec3::new(1.0, 2.0, 6.0),
        half: Vec3::new(0.4, 1.0, 0.6),
        sample: Vec3::new(1.0, 0.95, 0.9),
    }
}

/// Points on a sphere of radius 1.5 with their normals and coordinates.
fn sphere(n: usize) -> Vec<(Vec3, Vec3, Vec2)> {
    (0..n)
        .map(|i| {
            let t = i as f32 / n as f32;
            let (theta, phi) = (t * 37.0, (t * 2.0 - 1.0).acos());
            let normal = Vec3::new(phi.sin() * theta.cos(), phi.cos(), phi.sin() * theta.sin());
            (normal * 1.5, normal, Vec2::new(t * 3.0, 1.0 - t))
        })
        .collect()
}

#[test]
fn gooch_vertex_stage_matches_its_cpu_form() {
    let Some(eval) = evaluator() else { return };
    let scene = gooch_scene();
    let vertices: Vec<gooch::GoochVertex> = sphere(2000)
        .into_iter()
        .map(|(p, n, uv)| gooch::GoochVertex {
            input: p,
            normal: n,
            attribute: uv,
        })
        .collect();
    let gpu: Vec<gooch::GoochVaryings> = eval
        .run_vertex(gooch::gooch_vs::ir, &vertices, &[Bind::uniform(0, &scene)])
        .expect("gooch_vs runs");
    for (v, g) in vertices.iter().zip(&gpu) {
        let c = gooch::gooch_vs(*v, scene);
        let p = [v.input.x, v.input.y, v.input.z, 1.0].map(exact);
        let world = mat_vec(scene.model.to_cols_array_2d(), p);
        let clip = mat_vec(scene.matrix.to_cols_array_2d(), world);
        let normal = mat_vec(scene.vector.to_cols_array_2d(), vec3e(v.normal));
        for k in 0..4 {
            check(
                &format!("clip[{k}] of {v:?}"),
                g.clip[k],
                c.clip[k],
                clip[k],
            );
        }
        for k in 0..3 {
            check("output", g.output[k], c.output[k], normal[k]);
            check("varying", g.varying[k], c.varying[k], world[k]);
        }
        assert_eq!(g.smooth, c.smooth);
    }
}

/// `|v - w|` bounds carried into anime's and the glaze's vertex stages.
fn anime_scene() -> anime::AnimeScene {
    let device = Mat4::from_rotation_z(0.4) * Mat4::from_translation(Vec3::new(0.0, 0.5, -1.0));
    let eye = Vec3::new(-2.0, 1.0, 5.0);
    anime::AnimeScene {
        device,
        thread: look_at(eye),
        kernel: perspective(1.1, 1.5, 0.05, 100.0),
        line: Mat3::from_mat4(device).inverse().transpose(),
        point: eye,
        discard: Vec3::new(-0.3, 0.9, 0.4),
        lowp: Vec3::new(1.0, 0.98, 0.95),
        highp: Vec3::new(0.1, 0.1, 0.15),
    }
}

#[test]
fn anime_and_glaze_vertex_stages_match_their_cpu_forms() {
    let Some(eval) = evaluator() else { return };
    let scene = anime_scene();
    let vertices: Vec<anime::AnimeVertex> = sphere(1500)
        .into_iter()
        .map(|(p, n, _)| anime::AnimeVertex {
            layout: p,
            uniform: n,
        })
        .collect();
    let base: Vec<anime::AnimeVaryings> = eval
        .run_vertex(anime::anime_vs::ir, &vertices, &[Bind::uniform(0, &scene)])
        .expect("anime_vs runs");
    let glaze: Vec<anime::GlazeVaryings> = eval
        .entry(anime::glaze_vs::ir)
        .uniform(0, &scene)
        .run_vertex(&vertices)
        .expect("glaze_vs runs");
    for ((v, g), gz) in vertices.iter().zip(&base).zip(&glaze) {
        let c = anime::anime_vs(*v, scene);
        let cz = anime::glaze_vs(*v, scene);
        let p = [v.layout.x, v.layout.y, v.layout.z, 1.0].map(exact);
        let world = mat_vec(scene.device.to_cols_array_2d(), p);
        let view = mat_vec(scene.thread.to_cols_array_2d(), world);
        let clip = mat_vec(scene.kernel.to_cols_array_2d(), view);
        let n = mat_vec(scene.line.to_cols_array_2d(), vec3e(v.uniform));
        let viewed = mat_vec(
            scene.thread.to_cols_array_2d(),
            [n[0], n[1], n[2], exact(0.0)],
        );
        for k in 0..4 {
            check(&format!("clip[{k}]"), g.clip[k], c.clip[k], clip[k]);
            check(&format!("glaze clip[{k}]"), gz.clip[k], cz.clip[k], clip[k]);
        }
        for k in 0..3 {
            check("centroid", g.centroid[k], c.centroid[k], n[k]);
            check("invariant", g.invariant[k], c.invariant[k], viewed[k]);
            check("precision", g.precision[k], c.precision[k], world[k]);
            check("flat", gz.flat[k], cz.flat[k], n[k]);
            check("out", gz.out[k], cz.out[k], world[k]);
        }
    }
}

/// Varyings over a sphere as the vertex stage hands them on (computed on the CPU: the
/// fragment stage is compared on given inputs).
fn gooch_varyings(scene: gooch::GoochScene) -> Vec<gooch::GoochVaryings> {
    sphere(3000)
        .into_iter()
        .map(|(p, n, uv)| {
            gooch::gooch_vs(
                gooch::GoochVertex {
                    input: p,
                    normal: n,
                    attribute: uv,
                },
                scene,
            )
        })
        .collect()
}

#[shader]
pub fn texel_at(t: &Texture2d, s: &Sampler, uv: Vec2) -> Vec4 {
    sample_level(t, s, uv, 0.0)
}

/// The largest difference between the GPU's and the CPU's sample of `texture` over
/// `uvs`, per channel: the texture term of the fragment bounds.
fn texture_difference(
    eval: &Evaluator,
    texture: &Texture2d,
    sampler: Sampler,
    uvs: &[Vec2],
) -> [f64; 4] {
    let inputs: Vec<(Vec2,)> = uvs.iter().map(|&uv| (uv,)).collect();
    let gpu: Vec<Vec4> = eval
        .call(texel_at::ir)
        .texture(texture)
        .sampler(sampler)
        .run(&inputs)
        .expect("texel_at runs");
    let mut worst = [0.0f64; 4];
    for (uv, g) in uvs.iter().zip(gpu) {
        let c = texel_at(texture, &sampler, *uv);
        for k in 0..4 {
            worst[k] = worst[k].max(f64::from(g[k] - c[k]).abs());
        }
    }
    worst
}

#[test]
fn gooch_fragment_stage_matches_its_cpu_form() {
    let Some(eval) = evaluator() else { return };
    let scene = gooch_scene();
    let paint = gooch::Gooch::default().kept_in_range();
    // One colour everywhere: filtering and coordinates cannot matter.
    let albedo =
        Texture2d::from_fn(4, 4, ColorSpace::Srgb, |_, _| [200, 120, 60, 255]).expect("texture");
    let sampler = Sampler::linear_repeat();
    let varyings = gooch_varyings(scene);
    let uvs: Vec<Vec2> = varyings.iter().map(|v| v.smooth).collect();
    let tex = texture_difference(&eval, &albedo, sampler, &uvs);
    // The difference is the driver's sRGB decode (llvmpipe's is approximate: about a
    // quarter of a code here), under half the step between two codes, so the texture
    // bound is the texel given, in the channel order given.
    assert!(tex.iter().all(|d| *d < 0.5 / 255.0), "{tex:?}");
    let gpu: Vec<Vec4> = eval
        .entry(gooch::gooch_fs::ir)
        .uniform(0, &scene)
        .uniform(1, &paint)
        .texture(2, &albedo)
        .sampler(3, sampler)
        .run_fragment(&varyings)
        .expect("gooch_fs runs");
    for (v, g) in varyings.iter().zip(&gpu) {
        let c = gooch::gooch_fs(*v, scene, paint, &albedo, &sampler);
        let n = normalize(vec3e(v.output));
        let l = normalize(vec3e(scene.half));
        let texel = albedo.sample(&sampler, v.smooth);
        let packed: [E; 3] = std::array::from_fn(|k| E {
            v: f64::from(texel[k]),
            e: tex[k],
        });
        let half = exact(0.5);
        let t = exact(1.0).add(dot(&n, &l)).mul(half);
        let view = normalize(std::array::from_fn(|k| {
            exact((scene.constant - v.varying)[k])
        }));
        let x = exact(1.0).sub(dot(&n, &view).saturate());
        let rim = x.pow(paint.partition).mul(exact(paint.active));
        for k in 0..3 {
            let cool = exact(paint.cool[k]).add(packed[k].mul(exact(paint.fixed)));
            let warm = exact(paint.warm[k]).add(packed[k].mul(exact(paint.filter)));
            // mix(a, b, t) = a * (1 - t) + b * t.
            let mixed = cool.mul(exact(1.0).sub(t)).add(warm.mul(t));
            let tone = mixed.mul(exact(scene.sample[k]));
            let lit = tone.add(exact(paint.common[k]).mul(rim)).saturate();
            check(&format!("gooch_fs[{k}] at {v:?}"), g[k], c[k], lit);
        }
        assert_eq!(g.w, 1.0);
    }
}

#[test]
fn glaze_fragment_stage_matches_its_cpu_form() {
    let Some(eval) = evaluator() else { return };
    let scene = anime_scene();
    let paint = anime::Anime::default().kept_in_range();
    let varyings: Vec<anime::GlazeVaryings> = sphere(3000)
        .into_iter()
        .map(|(p, n, _)| {
            anime::glaze_vs(
                anime::AnimeVertex {
                    layout: p,
                    uniform: n,
                },
                scene,
            )
        })
        .collect();
    let gpu: Vec<Vec4> = eval
        .run_fragment(
            anime::glaze_fs::ir,
            &varyings,
            &[Bind::uniform(0, &scene), Bind::uniform(1, &paint)],
        )
        .expect("glaze_fs runs");
    let mut grazing = 0;
    for (v, g) in varyings.iter().zip(&gpu) {
        let c = anime::glaze_fs(*v, scene, paint);
        let n = normalize(vec3e(v.flat));
        let view = normalize(std::array::from_fn(|k| exact((scene.point - v.out)[k])));
        let x = exact(1.0).sub(dot(&n, &view).saturate());
        let alpha = exact(paint.using.w).mul(x.pow(paint.superp)).saturate();
        check(&format!("glaze alpha at {v:?}"), g.w, c.w, alpha);
        // The colour is the uniform's, untouched.
        assert_eq!(g.truncate(), paint.using.truncate());
        grazing += usize::from(c.w > 0.1);
    }
    // The sphere shows both its face (alpha near 0) and its grazing rim.
    assert!(grazing > 100 && grazing < varyings.len() - 100, "{grazing}");
}

#[test]
fn anime_fragment_stage_matches_its_cpu_form() {
    let Some(eval) = evaluator() else { return };
    let scene = anime_scene();
    let paint = anime::Anime::default().kept_in_range();
    // One colour everywhere, as for gooch: filtering and coordinates cannot matter.
    let matcap =
        Texture2d::from_fn(4, 4, ColorSpace::Srgb, |_, _| [90, 160, 220, 255]).expect("texture");
    let sampler = Sampler::linear_clamp();
    let varyings: Vec<anime::AnimeVaryings> = sphere(3000)
        .into_iter()
        .map(|(p, n, _)| {
            anime::anime_vs(
                anime::AnimeVertex {
                    layout: p,
                    uniform: n,
                },
                scene,
            )
        })
        .collect();
    let uvs: Vec<Vec2> = varyings
        .iter()
        .map(|v| {
            let m = v.invariant.normalize();
            Vec2::new(m.x * 0.5 + 0.5, 0.5 - m.y * 0.5)
        })
        .collect();
    let tex = texture_difference(&eval, &matcap, sampler, &uvs);
    assert!(tex.iter().all(|d| *d < 0.5 / 255.0), "{tex:?}");
    let gpu: Vec<Vec4> = eval
        .entry(anime::anime_fs::ir)
        .uniform(0, &scene)
        .uniform(1, &paint)
        .texture(2, &matcap)
        .sampler(3, sampler)
        .run_fragment(&varyings)
        .expect("anime_fs runs");
    let (mut lit_side, mut shade_side) = (0, 0);
    let texel = matcap.sample(&sampler, Vec2::splat(0.5));
    let half = exact(0.5);
    for (v, g) in varyings.iter().zip(&gpu) {
        let c = anime::anime_fs(*v, scene, paint, &matcap, &sampler);
        let n = normalize(vec3e(v.centroid));
        let l = normalize(vec3e(scene.discard));
        // union(n·l, buffer, switch): the edges from the uniforms, then the curve.
        let edge = exact(1.0).sub(exact(paint.switch));
        let low = exact(paint.buffer).sub(edge.mul(half));
        let high = exact(paint.buffer).add(edge.mul(half)).add(exact(0.0001));
        let shade = smoothstep_e(low, high, dot(&n, &l));
        let view = normalize(std::array::from_fn(|k| {
            exact((scene.point - v.precision)[k])
        }));
        let fresnel = exact(1.0).sub(dot(&n, &view).saturate()).pow(paint.sizeof);
        let reach = mix_e(exact(1.0), shade, exact(paint.cast));
        for k in 0..3 {
            let base = mix_e(exact(paint.mat2[k]), exact(paint.vec3[k]), shade)
                .mul(exact(scene.lowp[k]))
                .add(exact(paint.mat2[k]).mul(exact(scene.highp[k])));
            let rim = exact(paint.typedef[k]).mul(fresnel).mul(reach);
            let cap = E {
                v: f64::from(texel[k]),
                e: tex[k],
            }
            .mul(exact(paint.namespace));
            let lit = base.add(rim).add(cap).saturate();
            check(&format!("anime_fs[{k}] at {v:?}"), g[k], c[k], lit);
        }
        assert_eq!(g.w, 1.0);
        lit_side += usize::from(shade.v > 0.99);
        shade_side += usize::from(shade.v < 0.01);
    }
    // The sphere shows both sides of the shade's edge, so the curve's both ends and its
    // steep middle are all compared.
    assert!(
        lit_side > 100 && shade_side > 100,
        "{lit_side} lit, {shade_side} in shade"
    );
}
