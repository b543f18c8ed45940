//! Program variants: `scenes/full.toml`, `scenes/flat-only.toml` and each scene in
//! `scenes/effects/` (one effect turned off each) pick a variant, and the variant
//! its materials pick must (1) be the one its header names, (2) draw on the CPU exactly
//! the picture the full program draws for the same scene, bit for bit, where the effect
//! is neutralised through parameters, (3) agree with the GPU within the renderer's
//! tolerances, and (4) hold less code than the full program.

use std::path::{Path, PathBuf};

use toon_core::naga;
use toon_core::program::effects::Effects;
use toon_core::scene::Scene;
use toon_tests::compare::Agreement;
use toon_tests::scenes::render_cpu;
use toon_wgpu::gpu::test_gpu;
use toon_wgpu::render::{GpuRenderer, RenderOptions};

fn effects_dir() -> PathBuf {
    Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/effects")).to_owned()
}

/// `scenes/full.toml`, `scenes/flat-only.toml` and every scene of `scenes/effects/`, by
/// file stem.
fn effect_scenes() -> Vec<(String, Scene, String)> {
    let mut files: Vec<_> = std::fs::read_dir(effects_dir())
        .expect("scenes/effects exists")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    let top = effects_dir().join("..");
    files.insert(0, top.join("full.toml"));
    files.insert(1, top.join("flat-only.toml"));
    assert!(files.len() >= 8, "full, flat-only and one scene per effect");
    files
        .into_iter()
        .map(|path| {
            let text = std::fs::read_to_string(&path).unwrap();
            let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
            (stem, scene, text)
        })
        .collect()
}

/// The scene at 640x360 (the agreement tests' smaller size).
fn small(scene: &Scene) -> Scene {
    scene.clone().with_resolution(640, 360).expect("resolution")
}

/// The same scene with every object drawn by the full program.
fn with_full_program(scene: &Scene) -> Scene {
    let mut full = scene.clone();
    for object in &mut full.objects {
        object.effects = Effects::ALL;
    }
    full
}

#[test]
fn each_scene_uses_the_variant_its_header_names() {
    for (name, scene, text) in effect_scenes() {
        let keys: Vec<String> = scene
            .variants()
            .unwrap()
            .variants
            .iter()
            .map(|v| v.effects.key())
            .collect();
        assert_eq!(keys.len(), 1, "{name}: one variant for all its objects");
        assert!(
            text.contains(&format!("`{}`", keys[0])),
            "{name}: uses `{}`, which its header does not name",
            keys[0]
        );
    }
}

#[test]
fn neutralised_effects_draw_bit_identical_pictures_on_the_cpu() {
    // The scenes whose effects are turned off through parameters (the others say so
    // with an `effects` list, which changes the picture on purpose).
    let neutralised = [
        "flat-only",
        "no-outline",
        "no-halftone",
        "no-emission",
        "no-softlight",
    ];
    let mut checked = 0;
    for (name, scene, _) in effect_scenes() {
        if !neutralised.contains(&name.as_str()) {
            continue;
        }
        let scene = small(&scene);
        assert!(
            scene.objects.iter().all(|o| o.effects != Effects::ALL),
            "{name}: every object should use a smaller variant"
        );
        let variant = render_cpu(&scene);
        let full = render_cpu(&with_full_program(&scene));
        let differing = variant
            .pixels()
            .zip(full.pixels())
            .filter(|(a, b)| a != b)
            .count();
        println!("{name}: {differing} pixels differ between the variant and the full program");
        assert_eq!(differing, 0, "{name}: the variant changed the picture");
        checked += 1;
    }
    assert_eq!(checked, neutralised.len());
}

#[test]
fn every_variant_agrees_with_the_gpu() {
    let Some(gpu) = test_gpu() else { return };
    let renderer = GpuRenderer::new(&gpu).expect("renderer");
    let mut failures = Vec::new();
    for (name, scene, _) in effect_scenes() {
        let scene = small(&scene);
        let gpu_frame = renderer
            .render(&scene, &RenderOptions::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        let a = Agreement::of(&render_cpu(&scene), &gpu_frame.image);
        println!("{name} ({}): {a}", scene.objects[0].effects);
        // The renderer's tolerances (tests/src/compare.rs says where each comes from).
        if !a.passes() {
            failures.push(name);
        }
    }
    assert!(failures.is_empty(), "beyond tolerance: {failures:?}");
    // Only the variants the scenes use were built, one per effects scene.
    assert_eq!(renderer.variant_pipelines(), effect_scenes().len());
}

#[test]
fn one_variant_is_built_per_distinct_feature_set() {
    let mut scene = Scene::default_scene();
    assert_eq!(scene.objects.len(), 3);
    scene.objects[1].effects = Effects::ALL.without(Effects::HALFTONE);
    scene.objects[2].effects = Effects::ALL.without(Effects::HALFTONE);
    let variants = scene.variants().unwrap();
    assert_eq!(variants.variants.len(), 2);
    let names: Vec<String> = variants.passes().iter().map(|p| p.name.clone()).collect();
    assert!(
        names.contains(&"toon.outline-softlight-emission-ramp-gamma".to_owned()),
        "{names:?}"
    );
    let without = &variants.variants[0];
    assert_eq!(without.objects.len(), 2);
    for v in &variants.variants {
        println!(
            "{}: built in {:.2} ms",
            v.effects,
            v.build_time.as_secs_f64() * 1e3
        );
    }
    // A single variant keeps the plain pass names.
    let single = Scene::default_scene().variants().unwrap();
    let names: Vec<String> = single.passes().iter().map(|p| p.name.clone()).collect();
    assert_eq!(names, ["outline", "toon"]);
}

fn count(module: &naga::Module, kind: fn(&naga::Expression) -> bool) -> usize {
    module
        .entry_points
        .iter()
        .map(|ep| &ep.function)
        .chain(module.functions.iter().map(|(_, f)| f))
        .map(|f| f.expressions.iter().filter(|(_, e)| kind(e)).count())
        .sum()
}

#[test]
fn an_effect_that_is_off_leaves_nothing_in_the_module() {
    let module = |e: Effects| toon_core::program::toon_module_for(e).expect("validates");
    let derivative = |e: &naga::Expression| matches!(e, naga::Expression::Derivative { .. });
    let bindings = |m: &naga::Module| -> Vec<u32> {
        m.global_variables
            .iter()
            .filter_map(|(_, g)| g.binding.as_ref().map(|b| b.binding))
            .collect()
    };
    let full = module(Effects::ALL);
    assert!(count(&full, derivative) > 0);
    let no_halftone = module(Effects::ALL.without(Effects::HALFTONE));
    assert_eq!(
        count(&no_halftone, derivative),
        0,
        "no derivative without the halftone"
    );
    assert!(!bindings(&module(Effects::ALL.without(Effects::EMISSION))).contains(&4));
    assert!(!bindings(&module(Effects::ALL.without(Effects::RAMP))).contains(&3));
    assert!(!bindings(&module(Effects::ALL.without(Effects::RAMP))).contains(&7));
    let no_gamma = module(Effects::ALL.without(Effects::GAMMA));
    assert!(no_gamma
        .functions
        .iter()
        .all(|(_, f)| f.name.as_deref() != Some("gamma_convert")));
    // Uniform blocks hold only the members the variant's passes read, laid out alike in
    // both passes (they share one bind group).
    let members = |m: &naga::Module, binding: u32| -> Vec<String> {
        let (_, g) = m
            .global_variables
            .iter()
            .find(|(_, g)| g.binding.as_ref().is_some_and(|b| b.binding == binding))
            .expect("the block is declared");
        match &m.types[g.ty].inner {
            naga::TypeInner::Struct { members, .. } => members
                .iter()
                .map(|m| format!("{}@{}", m.name.as_deref().unwrap_or(""), m.offset))
                .collect(),
            _ => unreachable!("blocks are structs"),
        }
    };
    let no_halftone =
        toon_core::program::program_for(Effects::ALL.without(Effects::HALFTONE), "x").unwrap();
    let (outline, toon) = (&no_halftone[0].module, &no_halftone[1].module);
    let material = members(toon, 1);
    assert_eq!(material, members(outline, 1));
    assert!(
        material
            .iter()
            .all(|m| !m.starts_with("ht_") && !m.starts_with("repeat_rate")),
        "{material:?}"
    );
    assert!(
        material.iter().any(|m| m.starts_with("outline_color@")),
        "{material:?}"
    );
    let full_material = members(&toon_core::program::toon_module().unwrap(), 1);
    assert!(material.len() < full_material.len());
    // No outline pass without the outline.
    let passes =
        toon_core::program::program_for(Effects::ALL.without(Effects::OUTLINE), "x").unwrap();
    assert_eq!(passes.len(), 1);
}
