//! The renderer's promise: the CPU simulator and wgpu (lavapipe here, a real GPU
//! elsewhere) draw the same picture from one scene, within stated tolerances, on the
//! default scene and every test scene in `scenes/`, at 640x360 and 1280x720.

use std::path::Path;
use toon_core::scene::Scene;
use toon_core::sim::{self, SimOptions};
use toon_wgpu::gpu::test_gpu;
use toon_wgpu::render::{GpuRenderer, RenderOptions};

/// Per-pixel comparison figures of two images of one size.
struct Agreement {
    within_2: f64,
    over_32: f64,
    worst: u8,
}

fn compare(a: &image::RgbaImage, b: &image::RgbaImage) -> Agreement {
    assert_eq!(a.dimensions(), b.dimensions());
    let total = (a.width() * a.height()) as f64;
    let (mut within_2, mut over_32, mut worst) = (0usize, 0usize, 0u8);
    for (p, q) in a.pixels().zip(b.pixels()) {
        let diff = (0..4).map(|c| p.0[c].abs_diff(q.0[c])).max().unwrap_or(0);
        worst = worst.max(diff);
        if diff <= 2 {
            within_2 += 1;
        }
        if diff > 32 {
            over_32 += 1;
        }
    }
    Agreement {
        within_2: within_2 as f64 / total,
        over_32: over_32 as f64 / total,
        worst,
    }
}

fn scenes() -> Vec<(String, Scene)> {
    let mut all = vec![("embedded default".to_string(), Scene::default_scene())];
    let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes"));
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .expect("scenes/ exists")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    for path in files {
        let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        all.push((
            path.file_name().unwrap().to_string_lossy().into_owned(),
            scene,
        ));
    }
    assert!(
        all.len() >= 6,
        "the default scene and at least five test scenes"
    );
    all
}

#[test]
fn cpu_simulator_and_gpu_agree_on_every_test_scene() {
    let Some(gpu) = test_gpu() else { return };
    let renderer = GpuRenderer::new(&gpu).expect("renderer");
    let mut failures = Vec::new();
    for (name, scene) in scenes() {
        for (width, height) in [(640, 360), (1280, 720)] {
            let scene = scene
                .clone()
                .with_resolution(width, height)
                .expect("resolution");
            let cpu = sim::render(
                &scene,
                &SimOptions {
                    outline: true,
                    threads: None,
                },
            )
            .expect("cpu");
            let gpu_image = renderer
                .render(&scene, &RenderOptions { outline: true })
                .expect("gpu")
                .image;
            let a = compare(&cpu, &gpu_image);
            println!(
                "{name} {width}x{height}: {:.3}% of pixels within 2/255, {:.4}% off by more than 32/255, worst {}/255",
                a.within_2 * 100.0,
                a.over_32 * 100.0,
                a.worst
            );
            // Tolerances. 2/255: 8-bit quantisation (1 step) plus 1 step for the GPU's
            // transcendental bounds (pow 1/2.2 inherits exp2/log2's ULP bounds; sqrt,
            // length, normalize a few ULP) moving values across a rounding boundary.
            // 32/255: whole-pixel differences where a value sits exactly on a hard edge —
            // the halftone's zero-width smoothstep (derivative form: the chapter's
            // length(ddx - ddy) is 0 on the 45° diagonal), ramp steps at NdL exactly on a
            // texel boundary, and coverage of pixel centres within float rounding of an
            // edge after near-plane clipping.
            if a.within_2 < 0.995 || a.over_32 > 0.0005 {
                failures.push(format!("{name} {width}x{height}"));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "disagreement beyond tolerance: {failures:?}"
    );
}
