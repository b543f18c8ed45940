//! The scenes of `scenes/motion/` in motion: on every frame of their motion (the sliding
//! sphere's path, with screen-fixed and object-anchored dots, and the far sphere's
//! orbit, with and without the thin outline's fade), the GPU draws what the CPU
//! simulator draws, within the agreement tests' tolerances (`toon_tests::compare`).

use std::path::Path;

use toon_core::program::effects::Effects;
use toon_core::scene::motion::{Motion, MotionPath};
use toon_core::scene::Scene;
use toon_tests::compare::Agreement;
use toon_tests::scenes::render_cpu;
use toon_wgpu::gpu::test_gpu;
use toon_wgpu::render::{GpuRenderer, RenderOptions};

/// Frames of each motion.
const FRAMES: u32 = 4;

#[test]
fn every_frame_of_the_motion_scenes_agrees_between_cpu_and_gpu() {
    let Some(gpu) = test_gpu() else { return };
    let renderer = GpuRenderer::new(&gpu).expect("renderer");
    let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/motion"));
    let load = |name: &str| {
        Scene::load(&dir.join(name))
            .unwrap_or_else(|e| panic!("{name}: {e}"))
            .with_resolution(480, 270)
            .expect("resolution")
    };
    let slide = |scene: &Scene| {
        Motion::Path(MotionPath::load(&dir.join("slide-path.toml"), scene).expect("the path"))
    };
    let orbit = Motion::Orbit { degrees: 30.0 };
    let mut far_fading = load("far.toml");
    for object in &mut far_fading.objects {
        object.material.outline_fade_width = 2.0;
        object.effects = (object.effects | Effects::THIN_FADE).normalized();
    }
    let cases = [
        ("slide", load("slide.toml"), None),
        ("slide-object", load("slide-object.toml"), None),
        ("far", load("far.toml"), Some(orbit.clone())),
        ("far, fading", far_fading, Some(orbit)),
    ];
    let mut failures = Vec::new();
    for (name, scene, motion) in cases {
        let motion = motion.unwrap_or_else(|| slide(&scene));
        for frame in 0..FRAMES {
            let at = motion.scene_at(&scene, frame, FRAMES);
            let cpu = render_cpu(&at);
            let gpu = renderer
                .render(&at, &RenderOptions { outline: true })
                .unwrap_or_else(|e| panic!("{name}, frame {frame}: {e}"))
                .image;
            let agreement = Agreement::of(&cpu, &gpu);
            println!("{name}, frame {frame}: {agreement}");
            if !agreement.passes() {
                failures.push(format!("{name}, frame {frame}: {agreement}"));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
