//! The numeric variants `toon accuracy` measures (`toon_core::accuracy::variants`):
//! each f32 variant draws on the GPU (from the IR, `GpuRenderer::with_numerics`) what
//! the CPU simulator draws for it, within the renderer's tolerances (`compare`), and
//! each one changes the picture (so the choice reached the shader or the sampler).

use toon_core::accuracy::{variants, Arithmetic};
use toon_core::scene::Scene;
use toon_core::sim::{self, SimOptions};
use toon_tests::compare::Agreement;
use toon_wgpu::gpu::test_gpu;
use toon_wgpu::render::{GpuRenderer, RenderOptions};

#[test]
fn every_f32_variant_agrees_with_the_gpu_and_changes_the_picture() {
    let Some(gpu) = test_gpu() else { return };
    let scene = Scene::default_scene()
        .with_resolution(640, 360)
        .expect("resolution");
    let default = sim::render(&scene, &SimOptions::default()).expect("default render");
    let mut failures = Vec::new();
    for variant in variants()
        .into_iter()
        .filter(|v| v.arithmetic == Arithmetic::F32)
    {
        let options = SimOptions {
            numerics: variant.numerics,
            ..SimOptions::default()
        };
        let cpu = sim::render(&scene, &options).expect("CPU render");
        let renderer = GpuRenderer::with_numerics(&gpu, variant.numerics).expect("renderer");
        let frame = renderer
            .render(&scene, &RenderOptions::default())
            .expect("GPU render");
        let a = Agreement::of(&cpu, &frame.image);
        let changed = cpu
            .pixels()
            .zip(default.pixels())
            .filter(|(p, q)| p != q)
            .count();
        println!(
            "{:<14} CPU vs GPU: {a}; {changed} pixels differ from the default",
            variant.name
        );
        if !a.passes() {
            failures.push(format!("{}: {a}", variant.name));
        }
        if variant.is_default() {
            assert_eq!(changed, 0);
        } else if changed == 0 {
            failures.push(format!("{}: the same picture as the default", variant.name));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
