//! What a CPU frame costs: the simulator rendering a flat-shaded sphere of about 4,000
//! triangles with the full technique (outline and toon passes) at 1920x1080, on all
//! cores and on one, and with a constant fragment stage (the rasterizer's own share).
//!
//! `cargo bench -p toon-core --bench sim`

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::time::Duration;
use toon_core::dsl::Vec4x4;
use toon_core::dsl::{ColorSpace, Mat4, Texture2d, Vec2, Vec3, Vec4};
use toon_core::mesh::Mesh;
use toon_core::program::interface::{Material, ToonVertex};
use toon_core::program::toon::ToonVaryingsLanes;
use toon_core::scene::{Camera, Maps, Object, Scene};
use toon_core::sim::{render, render_with, SimOptions, ToonContext};

/// A UV sphere of radius 1, `segments` around and `rings` from pole to pole, split per
/// face: face normals for flat shading, the smooth normal (the position).
fn sphere(segments: u32, rings: u32) -> Mesh {
    let point = |s: u32, r: u32| {
        let theta = std::f32::consts::TAU * s as f32 / segments as f32;
        let phi = std::f32::consts::PI * r as f32 / rings as f32;
        Vec3::new(phi.sin() * theta.cos(), phi.cos(), -phi.sin() * theta.sin())
    };
    let uv = |s: u32, r: u32| Vec2::new(s as f32 / segments as f32, r as f32 / rings as f32);
    let mut vertices = Vec::new();
    let mut triangle = |corners: [(u32, u32); 3]| {
        let p = corners.map(|(s, r)| point(s, r));
        let normal = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
        for (i, &(s, r)) in corners.iter().enumerate() {
            vertices.push(ToonVertex {
                position: p[i],
                normal,
                uv: uv(s, r),
                smooth_normal: p[i],
            });
        }
    };
    for r in 0..rings {
        for s in 0..segments {
            // Counter-clockwise seen from outside.
            if r > 0 {
                triangle([(s, r), (s, r + 1), (s + 1, r)]);
            }
            if r + 1 < rings {
                triangle([(s + 1, r), (s, r + 1), (s + 1, r + 1)]);
            }
        }
    }
    let indices = (0..vertices.len() as u32).collect();
    Mesh {
        name: "bench sphere".into(),
        vertices,
        indices,
    }
}

fn scene() -> Scene {
    let checker = Texture2d::from_fn(64, 64, ColorSpace::Srgb, |x, y| {
        if (x / 8 + y / 8) % 2 == 0 {
            [240, 140, 64, 255]
        } else {
            [252, 220, 150, 255]
        }
    })
    .expect("checker");
    let ramp = Texture2d::from_fn(3, 1, ColorSpace::Linear, |x, _| {
        let v = [51, 140, 255][x as usize];
        [v, v, v, 255]
    })
    .expect("ramp");
    let black = Texture2d::from_fn(1, 1, ColorSpace::Srgb, |_, _| [0, 0, 0, 255]).expect("black");
    let thickness = Texture2d::from_fn(16, 16, ColorSpace::Linear, |x, y| {
        [((x * 37 + y * 91) % 256) as u8, 0, 0, 255]
    })
    .expect("thickness");
    Scene {
        width: 1920,
        height: 1080,
        background: Vec4::new(0.92, 0.92, 0.9, 1.0),
        camera: Camera {
            position: Vec3::new(0.0, 0.6, 3.2),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y_degrees: 40.0,
            near: 0.1,
            far: 100.0,
            jitter: glam::Vec2::ZERO,
        },
        light_direction: Vec3::new(-0.55, 0.75, 0.45),
        light_color: Vec3::ONE,
        ambient_color: Vec3::ZERO,
        objects: vec![Object {
            name: "sphere".into(),
            mesh: sphere(64, 32),
            transform: Mat4::IDENTITY,
            material: Material::default(),
            maps: Maps {
                diffuse: checker,
                ramp,
                emission: black.clone(),
                thickness,
            },
            effects: toon_core::program::effects::Effects::ALL,
            program: None,
        }],
    }
}

fn benches(c: &mut Criterion) {
    let scene = scene();
    let triangles = scene.objects[0].mesh.indices.len() / 3;
    let mut group = c.benchmark_group("sim");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(10));
    group.bench_function(format!("sphere_{triangles}_tris_1920x1080"), |b| {
        let options = SimOptions::default();
        b.iter(|| render(black_box(&scene), &options).expect("render"))
    });
    group.bench_function(format!("sphere_{triangles}_tris_1920x1080_1_thread"), |b| {
        let options = SimOptions {
            outline: true,
            threads: Some(1),
            ..SimOptions::default()
        };
        b.iter(|| render(black_box(&scene), &options).expect("render"))
    });
    // The same frame with a constant toon fragment stage: what clipping, setup,
    // rasterization, interpolation and the outline pass cost without `toon_fs`.
    group.bench_function(
        format!("sphere_{triangles}_tris_1920x1080_flat_fragment"),
        |b| {
            let options = SimOptions::default();
            let flat = |_: &ToonContext<'_>, _: ToonVaryingsLanes| Vec4x4::splat(Vec4::ONE);
            b.iter(|| render_with(black_box(&scene), &options, &flat).expect("render"))
        },
    );
    group.finish();
}

criterion_group!(sim, benches);
criterion_main!(sim);
