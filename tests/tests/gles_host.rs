//! The GLSL ES 3.00 files of `toon emit`, drawn on OpenGL ES 3 by the `gles_host`
//! example, bound only through `interface.json`: they draw the CPU simulator's
//! picture within stated tolerances, and the example's errors say what went wrong.
//!
//! The context is Mesa's llvmpipe through EGL's surfaceless platform. Without one the
//! tests print a notice and pass, unless `TOON_REQUIRE_GPU=1` (set by `scripts/test`)
//! makes that a failure.

#[allow(
    dead_code,
    reason = "the example's `main` and the parts of its host only the binary calls"
)]
#[path = "../../toon-wgpu/examples/gles_host.rs"]
mod example;

use std::path::{Path, PathBuf};

use clap::Parser;
use example::host::{Host, HostError, RenderOptions};
use toon_core::export::Interface;
use toon_core::export::{
    emit_with, write_files, EmitOptions, GlslFlavor, GlslOptions, Precision, Target,
};
use toon_core::scene::Scene;
use toon_tests::compare::Agreement;
use toon_tests::contracts::hard_scenes;

use toon_tests::scenes::{render_cpu, test_scenes};
use toon_wgpu::gpu::device::REQUIRE_GPU_VAR;

/// A fresh folder for one test.
fn scratch_dir(label: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("gles_host")
        .join(label);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

/// The default program's GLSL ES files and manifest, as `toon emit` writes them, in a
/// fresh folder.
fn emit_default(label: &str) -> PathBuf {
    emit_with_options(label, &EmitOptions::default())
}

/// The same, written with `options`.
fn emit_with_options(label: &str, options: &EmitOptions) -> PathBuf {
    let dir = scratch_dir(label);
    let passes = toon_core::program::default_program().expect("the default program");
    let files = emit_with(&passes, &[Target::GlslEs], options).expect("emit GLSL ES");
    write_files(&files, &dir).expect("write the shader files");
    dir
}

/// The GLSL option sets drawn by the agreement test: the default, the `mediump`
/// fragment stage, and WebGL 2 files for drawing straight to the screen (no Y flip).
fn option_sets() -> Vec<(&'static str, EmitOptions)> {
    let with = |precision, flavor, y_flip| EmitOptions {
        glsl: GlslOptions {
            precision,
            flavor,
            y_flip,
        },
    };
    vec![
        ("highp", EmitOptions::default()),
        ("mediump", with(Precision::Mediump, GlslFlavor::Gles, true)),
        (
            "webgl2-no-y-flip",
            with(Precision::Highp, GlslFlavor::Webgl2, false),
        ),
    ]
}

fn gles_required() -> bool {
    std::env::var(REQUIRE_GPU_VAR).is_ok_and(|value| value.trim() == "1")
}

/// `Ok(None)` where the machine has no GLES 3 and the test may skip; panics where it
/// may not.
fn skip_without_gles<T>(result: Result<T, HostError>) -> Result<Option<T>, HostError> {
    match result {
        Ok(value) => Ok(Some(value)),
        Err(HostError::NoGles(why)) if gles_required() => panic!(
            "{REQUIRE_GPU_VAR}=1 is set, so this OpenGL ES test may not be skipped, but there \
             is no OpenGL ES 3 context: {why}. Install libegl1 libegl-mesa0 libgles2 \
             (scripts/test installs them)."
        ),
        Err(HostError::NoGles(why)) => {
            eprintln!("skipping OpenGL ES test ({REQUIRE_GPU_VAR}=1 makes this a failure): {why}");
            Ok(None)
        }
        Err(other) => Err(other),
    }
}

/// The [`HostError::Shaders`] message of building a host on `dir`; `None` where the
/// machine has no GLES 3 and the test may skip.
fn shader_error(dir: &Path) -> Option<String> {
    match skip_without_gles(Host::new(dir)) {
        Ok(None) => None,
        Ok(Some(_)) => panic!("the host on `{}` should not build", dir.display()),
        Err(HostError::Shaders(why)) => Some(why),
        Err(other) => panic!("expected a shader error, got: {other}"),
    }
}

#[test]
fn gles_host_and_cpu_simulator_agree_on_the_test_scenes() {
    let (width, height) = (640, 360);
    let mut cpu_images = Vec::new();
    let mut failures = Vec::new();
    for (set, options) in option_sets() {
        let dir = emit_with_options(&format!("agreement-{set}"), &options);
        let Some(host) = skip_without_gles(Host::new(&dir)).unwrap_or_else(|e| panic!("{e}"))
        else {
            return;
        };
        println!("OpenGL ES: {} ({set} files)", host.renderer());
        if cpu_images.is_empty() {
            // Scenes with options need their variants' files, which this host does not
            // draw (it refuses them: below); the wgpu renderer draws them from the IR.
            let drawable = test_scenes()
                .into_iter()
                .filter(|(_, s)| s.objects.iter().all(|o| o.effects.options().is_empty()));
            for (name, scene) in drawable {
                let scene = scene.with_resolution(width, height).expect("resolution");
                let cpu = render_cpu(&scene);
                cpu_images.push((name, scene, cpu));
            }
        }
        for (name, scene, cpu) in &cpu_images {
            let gles = host
                .render(scene, &RenderOptions { outline: true })
                .unwrap_or_else(|e| panic!("{name} ({set}): {e}"));
            let a = Agreement::of(cpu, &gles);
            println!("{set} {name} {width}x{height}: {a}");
            // The tolerances of every CPU-against-GPU test (tests/src/compare.rs says
            // where each comes from): the same llvmpipe rasterizer and shader compiler run
            // behind both APIs. GL adds the depth remap `z * 2 - w` done in the vertex
            // stage and undone by the viewport, which can round a depth by an ULP, and
            // GLSL ES lets a driver evaluate `mediump` at more precision than asked, which
            // llvmpipe mostly does (on a GPU with half-precision ALUs,
            // `docs/interface.md` gives the expected error).
            if !a.passes() {
                failures.push(format!("{set} {name} {width}x{height}"));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "disagreement beyond tolerance: {failures:?}"
    );
}

/// Every member of every material sent NaN, ±inf, 0, negative and huge values: the host
/// keeps its bytes in the ranges of `interface.json` (not through `to_bytes`), and the
/// frame it draws agrees with the CPU simulator's, which is finite and in range by
/// `tests/uniform_contracts.rs`.
#[test]
fn an_object_drawn_with_options_is_refused_not_drawn_without_them() {
    let dir = emit_default("options");
    let Some(host) = skip_without_gles(Host::new(&dir)).unwrap_or_else(|e| panic!("{e}")) else {
        return;
    };
    let path = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../scenes/options.toml"
    ));
    let scene = Scene::load(path).unwrap().with_resolution(64, 32).unwrap();
    let err = host
        .render(&scene, &RenderOptions { outline: true })
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("`round, pixels`") && err.contains("options `round-pixels`"),
        "{err}"
    );
}

#[test]
fn hard_member_values_kept_by_the_manifest_draw_what_the_cpu_draws() {
    let dir = emit_default("hard-values");
    let Some(host) = skip_without_gles(Host::new(&dir)).unwrap_or_else(|e| panic!("{e}")) else {
        return;
    };
    let mut failures = Vec::new();
    for (member, x, scene) in hard_scenes() {
        let cpu = render_cpu(&scene);
        let gles = host
            .render(&scene, &RenderOptions { outline: true })
            .unwrap_or_else(|e| panic!("{member} = {x}: {e}"));
        // The tolerances of every CPU-against-GPU test (tests/src/compare.rs).
        let a = Agreement::of(&cpu, &gles);
        if !a.passes() {
            failures.push(format!("{member} = {x}: {a}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn sampler_state_comes_from_the_manifest() {
    // Every sampler's filter swapped (nearest <-> linear) in interface.json alone: the
    // host must draw soft ramp steps and blocky maps, so the picture changes.
    let scene = Scene::default_scene()
        .with_resolution(320, 180)
        .expect("resolution");
    let as_emitted = emit_default("sampler-as-emitted");
    let edited = emit_default("sampler-edited");
    let path = edited.join("interface.json");
    let mut manifest: Interface =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let mut changed = 0;
    for pass in manifest.passes.values_mut() {
        for sampler in &mut pass.samplers {
            let state = sampler
                .state
                .as_mut()
                .expect("toon's samplers have a state");
            state.filter = match state.filter.as_str() {
                "nearest" => "linear",
                _ => "nearest",
            }
            .to_owned();
            changed += 1;
        }
    }
    assert!(changed > 0, "the passes have samplers");
    std::fs::write(&path, manifest.to_json()).unwrap();

    let render = |dir: &Path| {
        let host = skip_without_gles(Host::new(dir)).unwrap_or_else(|e| panic!("{e}"))?;
        Some(
            host.render(&scene, &RenderOptions { outline: true })
                .unwrap_or_else(|e| panic!("{e}")),
        )
    };
    let (Some(nearest), Some(linear)) = (render(&as_emitted), render(&edited)) else {
        return;
    };
    let a = Agreement::of(&nearest, &linear);
    println!(
        "swapped filters: {:.3}% of pixels within 2/255 of the emitted state's picture",
        a.within * 100.0
    );
    // Swapped filters change every ramp band edge and every magnified map texel (97.6 %
    // of pixels stay within 2/255 here); an ignored `state` would leave the picture
    // unchanged, so 1 % of pixels changed tells the two apart.
    assert!(
        a.within < 0.99,
        "swapped sampler filters should change the picture, but {:.2}% of pixels stayed \
         within 2/255",
        a.within * 100.0
    );
}

#[test]
fn a_sampler_without_state_is_refused() {
    let dir = emit_default("no-sampler-state");
    let path = dir.join("interface.json");
    let mut manifest: Interface =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    for pass in manifest.passes.values_mut() {
        for sampler in &mut pass.samplers {
            sampler.state = None;
        }
    }
    std::fs::write(&path, manifest.to_json()).unwrap();
    let Some(why) = shader_error(&dir) else {
        return;
    };
    assert!(why.contains("has no `state`"), "{why}");
}

#[test]
fn the_example_renders_a_scene_to_png_end_to_end() {
    let shaders = emit_default("example");
    let out = shaders.join("frame.png");
    let args = example::Args::try_parse_from([
        "gles_host".as_ref(),
        "--shaders".as_ref(),
        shaders.as_os_str(),
        "--scene".as_ref(),
        Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../scenes/outlines.toml"
        ))
        .as_os_str(),
        "--width".as_ref(),
        "320".as_ref(),
        "--height".as_ref(),
        "200".as_ref(),
        "--out".as_ref(),
        out.as_os_str(),
    ])
    .expect("the arguments parse");
    let Some(said) = skip_without_gles(example::run(&args)).unwrap_or_else(|e| panic!("{e}"))
    else {
        return;
    };
    assert!(said.contains("320x200"), "{said}");
    let image = image::open(&out).expect("the PNG reads back").to_rgba8();
    assert_eq!(image.dimensions(), (320, 200));
    let background = image.get_pixel(0, 0);
    let drawn = image.pixels().filter(|p| *p != background).count();
    assert!(
        drawn > 320 * 200 / 20,
        "only {drawn} pixels differ from the background"
    );
}

#[test]
fn a_missing_shader_folder_says_how_to_make_one() {
    let dir = scratch_dir("missing").join("nothing here");
    let why = shader_error(&dir).expect("the folder is read before any context is made");
    assert!(
        why.contains("does not exist") && why.contains("toon emit --out"),
        "{why}"
    );
}

#[test]
fn a_broken_manifest_names_the_file() {
    let dir = emit_default("bad-manifest");
    std::fs::write(dir.join("interface.json"), "{ \"schema\": 1, ").unwrap();
    let why = shader_error(&dir).expect("the manifest is read before any context is made");
    assert!(
        why.contains("interface.json") && why.contains("not a toon manifest"),
        "{why}"
    );
}

#[test]
fn a_shader_that_does_not_compile_shows_the_info_log() {
    let dir = emit_default("bad-shader");
    let path = dir.join("toon.frag");
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(
        &path,
        text.replace("void main() {", "void main() { undeclared();"),
    )
    .unwrap();
    let Some(why) = shader_error(&dir) else {
        return;
    };
    assert!(
        why.contains("toon.frag") && why.contains("does not compile") && why.contains("undeclared"),
        "{why}"
    );
}

#[test]
fn a_manifest_that_does_not_describe_the_files_is_refused() {
    let dir = emit_default("wrong-block");
    let path = dir.join("interface.json");
    let json = std::fs::read_to_string(&path).unwrap();
    assert!(json.contains("\"SceneUniformsBlock\""));
    std::fs::write(
        &path,
        json.replace("\"SceneUniformsBlock\"", "\"NoSuchBlock\""),
    )
    .unwrap();
    let Some(why) = shader_error(&dir) else {
        return;
    };
    assert!(why.contains("no uniform block `NoSuchBlock`"), "{why}");
}
