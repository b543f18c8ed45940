//! The CPU renderer of any program (`sim::program`) on the two user programs' scenes,
//! each frame run by the entry points' twins (the vertex function, the fragment quad
//! twin) and, side by side in the same run, by the IR interpreter (the same passes with
//! their twins taken away).
//!
//! `cargo bench -p toon-tests --bench program_cpu`.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::Path;
use toon_core::declare::Library;
use toon_core::scene::Scene;
use toon_core::sim::program::{ProgramRenderer, ScenePrograms};
use toon_tests::user_programs::{anime, gooch};

fn benches(c: &mut Criterion) {
    let library = Library::new().with(gooch::program()).with(anime::program());
    let scenes = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/user-crate/scenes");
    let mut group = c.benchmark_group("program_cpu_640x360");
    group.sample_size(10);
    for name in ["gooch", "anime"] {
        let path = scenes.join(format!("{name}.toml"));
        let mut scene = Scene::load_with(&path, &library).expect("the scene loads");
        scene.width = 640;
        scene.height = 360;
        let set = ScenePrograms::of(&scene, Default::default(), true).expect("the programs build");
        let frame = toon_core::bind::Frame {
            viewport: (scene.width, scene.height),
            ..scene.frame(&scene.objects[0])
        };
        let background = scene.background.to_array();
        for twins in [true, false] {
            let programs: Vec<Vec<_>> = set
                .programs
                .iter()
                .map(|passes| {
                    let mut passes = passes.clone();
                    if !twins {
                        passes.iter_mut().for_each(|p| {
                            p.fragment_twin = None;
                            p.vertex_twin = None;
                        });
                    }
                    passes
                })
                .collect();
            let refs: Vec<&[_]> = programs.iter().map(Vec::as_slice).collect();
            let renderer = ProgramRenderer::with_programs(&refs).expect("compiles");
            let how = if twins { "twins" } else { "interpreter" };
            group.bench_function(format!("{name}/{how}"), |b| {
                b.iter(|| {
                    black_box(
                        renderer
                            .render(&frame, background, &set.objects)
                            .expect("renders"),
                    )
                })
            });
        }
    }
    group.finish();
}

criterion_group!(program_cpu, benches);
criterion_main!(program_cpu);
