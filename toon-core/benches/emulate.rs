//! What an emulated quad of the toon pass's fragment stage costs, at each precision,
//! next to the quad twin the simulator runs natively: the quads of the default scene at
//! 640x360, shaded one after another on one thread. Criterion's throughput is quads per
//! second; a microsecond per quad is a million quads per second.
//!
//! `cargo bench -p toon-core --bench emulate`

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use std::hint::black_box;
use std::sync::Mutex;
use std::time::Duration;
use toon_core::dsl::Vec4x4;
use toon_core::emulate::Precision;
use toon_core::program::interface::{bindings, SceneUniforms};
use toon_core::program::toon::ToonVaryingsLanes;
use toon_core::scene::Scene;
use toon_core::sim::emulated::emulated_toon_fragment;
use toon_core::sim::{render_with, toon_fragment, SimOptions, ToonContext};

/// One shaded quad: which object, its scene block, its varyings.
type Quad = (usize, SceneUniforms, ToonVaryingsLanes);

fn quads(scene: &Scene) -> Vec<Quad> {
    let captured = Mutex::new(Vec::new());
    let capture = |cx: &ToonContext<'_>, v: ToonVaryingsLanes| -> Vec4x4 {
        let object = scene
            .objects
            .iter()
            .position(|o| std::ptr::eq(&o.maps, cx.maps))
            .expect("the maps of a scene object");
        captured
            .lock()
            .expect("capture")
            .push((object, cx.uniforms, v));
        toon_fragment(cx, v)
    };
    let options = SimOptions {
        outline: false,
        threads: Some(1),
        ..SimOptions::default()
    };
    render_with(scene, &options, &capture).expect("render");
    captured.into_inner().expect("capture")
}

fn shade_all(
    scene: &Scene,
    quads: &[Quad],
    shade: &dyn Fn(&ToonContext<'_>, ToonVaryingsLanes) -> Vec4x4,
) -> f32 {
    let mut sum = 0.0;
    for &(i, uniforms, v) in quads {
        let o = &scene.objects[i];
        let cx = ToonContext {
            effects: o.effects,
            numerics: Default::default(),
            uniforms,
            material: o.material,
            maps: &o.maps,
            linear_sampler: bindings::LINEAR_SAMPLER_STATE,
            ramp_sampler: bindings::RAMP_SAMPLER_STATE,
        };
        sum += shade(&cx, black_box(v)).x.0[0];
    }
    sum
}

fn benches(c: &mut Criterion) {
    let scene = Scene::default_scene()
        .with_resolution(640, 360)
        .expect("resolution");
    let quads = quads(&scene);
    let mut group = c.benchmark_group("emulate_toon_fs");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(5));
    group.throughput(Throughput::Elements(quads.len() as u64));
    group.bench_function("quad_twin", |b| {
        b.iter(|| shade_all(&scene, &quads, &toon_fragment))
    });
    for precision in [
        Precision::F64,
        Precision::F32,
        Precision::F16,
        Precision::Mediump,
    ] {
        let emulated = emulated_toon_fragment(precision).expect("emulator");
        group.bench_function(format!("{precision:?}"), |b| {
            b.iter(|| shade_all(&scene, &quads, &emulated.as_fragment()))
        });
    }
    group.finish();
}

criterion_group!(emulate, benches);
criterion_main!(emulate);
