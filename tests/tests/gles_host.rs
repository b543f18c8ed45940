//! The GLSL ES 3.00 files of `toon emit`, drawn on OpenGL ES 3 by the `gles_host`
//! example, bound only through `interface.json` by each input's semantic or name:
//! toon's program and the two user programs of `toon_tests::user_programs` (`gooch`, one
//! pass with a texture; `anime`, a second pass blended over the first) draw the CPU
//! simulator's picture at the bar of `toon_tests::compare`, also with the light the host
//! is given moved between two frames, and the example's errors say what went wrong and
//! what to do.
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
use example::host::{Host, HostError, Light};
use toon_core::declare::{Library, Program};
use toon_core::dsl::Vec3;
use toon_core::export::Interface;
use toon_core::export::{
    emit_with, write_files, EmitOptions, GlslFlavor, GlslOptions, Precision, Target,
};
use toon_core::scene::Scene;
use toon_tests::compare::Agreement;
use toon_tests::contracts::hard_scenes;
use toon_tests::user_programs::{anime, gooch};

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

/// `program`'s GLSL ES files and manifest, as `Program::emit_with` (what a user crate's
/// `toon emit --program NAME` runs) writes them, in a fresh folder.
fn emit_program(label: &str, program: &Program, options: &EmitOptions) -> PathBuf {
    let dir = scratch_dir(label);
    let files = program
        .emit_with(&[Target::GlslEs], options)
        .unwrap_or_else(|e| panic!("emit {}: {e}", program.name()));
    write_files(&files, &dir).expect("write the shader files");
    dir
}

/// The two user programs, as a user crate's `src/bin/toon.rs` registers them.
fn user_library() -> Library {
    Library::new().with(gooch::program()).with(anime::program())
}

/// `tests/fixtures/user-crate/scenes/NAME.toml`.
fn user_scene_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/user-crate/scenes")
        .join(format!("{name}.toml"))
}

/// That scene, loaded with the user programs.
fn user_scene(name: &str) -> Scene {
    let path = user_scene_path(name);
    Scene::load_with(&path, &user_library()).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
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
                .render(scene)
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
    let err = host.render(&scene).unwrap_err().to_string();
    assert!(
        err.contains("`round, pixels`") && err.contains("options `round-pixels`"),
        "{err}"
    );
}

/// Every member of every material sent NaN, ±inf, 0, negative and huge values: the host
/// keeps its bytes in the ranges of `interface.json` (not through `to_bytes`), and the
/// frame it draws agrees with the CPU simulator's, which is finite and in range by
/// `tests/uniform_contracts.rs`.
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
            .render(&scene)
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
        Some(host.render(&scene).unwrap_or_else(|e| panic!("{e}")))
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

/// The light of `scene` (`[light]`), as the host takes it.
fn scene_light(scene: &Scene) -> Light {
    Light {
        direction: scene.light_direction,
        color: scene.light_color,
        ambient: scene.ambient_color,
    }
}

/// The CPU simulator's frame of `scene` lit by `light` instead of its own light.
fn cpu_frame(scene: &Scene, light: &Light) -> image::RgbaImage {
    render_cpu(&Scene {
        light_direction: light.direction,
        light_color: light.color,
        ambient_color: light.ambient,
        ..scene.clone()
    })
}

/// The host's frame of `scene` under `light`, compared with the CPU simulator's `cpu`
/// at the bar of `tests/src/compare.rs` (the tolerances of every CPU-against-GPU test,
/// and where each comes from); both are kept under the target folder for a look.
/// Returns the host's frame.
fn agree_with_cpu(
    label: &str,
    host: &Host,
    scene: &Scene,
    light: &Light,
    cpu: &image::RgbaImage,
) -> image::RgbaImage {
    let gles = host
        .render_lit(scene, light)
        .unwrap_or_else(|e| panic!("{label}: {e}"));
    let background = image::Rgba(toon_core::sim::encode_unorm8(scene.background));
    let drawn = cpu.pixels().filter(|p| **p != background).count();
    let pixels = (scene.width * scene.height) as usize;
    // A frame that is mostly background would agree whatever the shaders did.
    assert!(
        drawn > pixels / 10,
        "{label}: the objects cover only {drawn} of {pixels} pixels"
    );
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("gles_host/frames");
    std::fs::create_dir_all(&dir).unwrap();
    cpu.save(dir.join(format!("{label}-cpu.png"))).unwrap();
    gles.save(dir.join(format!("{label}-gles.png"))).unwrap();
    let a = Agreement::of(cpu, &gles);
    println!("{label} {}x{}: {a}", scene.width, scene.height);
    assert!(a.passes(), "{label}: GLES against the CPU simulator: {a}");
    gles
}

#[test]
fn the_user_programs_draw_what_the_cpu_draws_in_every_glsl_flavour() {
    for (program, scene) in [(gooch::program(), "gooch"), (anime::program(), "anime")] {
        let scene = user_scene(scene);
        let light = scene_light(&scene);
        let cpu = cpu_frame(&scene, &light);
        for (set, options) in option_sets() {
            let label = format!("{}-{set}", program.name());
            let dir = emit_program(&label, &program, &options);
            let Some(host) = skip_without_gles(Host::new(&dir)).unwrap_or_else(|e| panic!("{e}"))
            else {
                return;
            };
            let mut held = host.passes();
            held.sort_unstable();
            let mut declared: Vec<&str> = program.passes().iter().map(|p| p.name()).collect();
            declared.sort_unstable();
            assert_eq!(
                held, declared,
                "{label}: every pass of the manifest is drawn"
            );
            agree_with_cpu(&label, &host, &scene, &light, &cpu);
        }
    }
}

/// The second light of the moved-light test: from the other side, lower, and another
/// colour and ambient, so that each `LIGHT_*` and `AMBIENT_COLOR` member changes.
fn moved_light(scene: &Scene) -> Light {
    let first = scene_light(scene);
    Light {
        direction: Vec3::new(-first.direction.x, 0.35, -first.direction.z * 0.5 + 0.6),
        color: Vec3::new(0.6, 0.75, 1.0) * 1.3,
        ambient: Vec3::new(0.05, 0.12, 0.2),
    }
}

#[test]
fn the_light_given_to_the_host_drives_every_program() {
    let toon_scene = Scene::default_scene()
        .with_resolution(320, 180)
        .expect("resolution");
    let cases = [
        ("toon", emit_default("moved-light-toon"), toon_scene),
        (
            "gooch",
            emit_program(
                "moved-light-gooch",
                &gooch::program(),
                &EmitOptions::default(),
            ),
            user_scene("gooch"),
        ),
        (
            "anime",
            emit_program(
                "moved-light-anime",
                &anime::program(),
                &EmitOptions::default(),
            ),
            user_scene("anime"),
        ),
    ];
    for (program, dir, scene) in cases {
        // One host, one context, one program: only the light given to it changes.
        let Some(host) = skip_without_gles(Host::new(&dir)).unwrap_or_else(|e| panic!("{e}"))
        else {
            return;
        };
        let lights = [scene_light(&scene), moved_light(&scene)];
        let [first, second] = [0, 1].map(|i| {
            let cpu = cpu_frame(&scene, &lights[i]);
            let label = format!("{program}-light-{}", i + 1);
            agree_with_cpu(&label, &host, &scene, &lights[i], &cpu)
        });
        let a = Agreement::of(&first, &second);
        let changed = 1.0 - a.within;
        println!(
            "{program}: {:.2}% of pixels changed by more than 2/255 with the light",
            changed * 100.0
        );
        // The objects cover more than a tenth of each frame (`agree_with_cpu`), and the
        // light comes from the other side: most lit pixels change. A host that ignored the
        // light it is given would change none; 5 % of the frame tells the two apart.
        assert!(
            changed > 0.05,
            "{program}: moving the light changed only {:.2}% of the pixels",
            changed * 100.0
        );
    }
}

#[test]
fn the_example_draws_a_user_programs_scene_from_its_folder() {
    let shaders = emit_program("example-anime", &anime::program(), &EmitOptions::default());
    let out = shaders.join("frame.png");
    let scene = user_scene_path("anime");
    let args = example::Args::try_parse_from([
        "gles_host".as_ref(),
        "--shaders".as_ref(),
        shaders.as_os_str(),
        "--scene".as_ref(),
        scene.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ])
    .expect("the arguments parse");
    let Some(said) = skip_without_gles(example::run_with(&args, &user_library()))
        .unwrap_or_else(|e| panic!("{e}"))
    else {
        return;
    };
    assert!(
        said.contains("base, glaze") && said.contains("160x120"),
        "{said}"
    );
    let png = image::open(&out).expect("the PNG reads back").to_rgba8();
    let cpu = render_cpu(&user_scene("anime"));
    let a = Agreement::of(&cpu, &png);
    println!("anime through the example's main: {a}");
    // The bar of every CPU-against-GPU test (tests/src/compare.rs).
    assert!(
        a.passes(),
        "the example's PNG against the CPU simulator: {a}"
    );

    // The binary itself knows only toon's programs, and says which it lacks.
    let err = example::run(&args).unwrap_err().to_string();
    assert!(err.contains("anime"), "{err}");
}

/// `program` emitted into a fresh folder with its `interface.json` passed through `edit`.
fn emit_edited(label: &str, program: &Program, edit: impl FnOnce(&mut Interface)) -> PathBuf {
    let dir = emit_program(label, program, &EmitOptions::default());
    let path = dir.join("interface.json");
    let mut manifest: Interface =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    edit(&mut manifest);
    std::fs::write(&path, manifest.to_json()).unwrap();
    dir
}

#[test]
fn a_vertex_semantic_no_mesh_has_names_the_input_and_what_to_do() {
    let dir = emit_edited("no-such-attribute", &gooch::program(), |manifest| {
        let pass = manifest.passes.get_mut("gooch").unwrap();
        let input = pass
            .vertex_attributes
            .iter_mut()
            .find(|a| a.semantic.as_deref() == Some("TEXCOORD_0"))
            .expect("gooch reads TEXCOORD_0");
        input.semantic = Some("TEXCOORD_1".to_owned());
    });
    let Some(why) = shader_error(&dir) else {
        return;
    };
    assert!(
        why.contains("pass `gooch`")
            && why.contains("TEXCOORD_1")
            && why.contains("`attribute`")
            && why.contains("declare the input with one of those"),
        "{why}"
    );
}

#[test]
fn a_uniform_semantic_the_host_cannot_feed_names_the_member_and_what_to_do() {
    let dir = emit_edited("no-such-uniform", &gooch::program(), |manifest| {
        let pass = manifest.passes.get_mut("gooch").unwrap();
        let member = pass
            .uniform_blocks
            .iter_mut()
            .flat_map(|b| &mut b.members)
            .find(|m| m.semantic.as_deref() == Some("LIGHT_COLOR"))
            .expect("gooch reads LIGHT_COLOR");
        member.semantic = Some("SUN_COLOR".to_owned());
    });
    let Some(why) = shader_error(&dir) else {
        return;
    };
    assert!(
        why.contains("`GoochScene.sample`")
            && why.contains("`SUN_COLOR`")
            && why.contains("LIGHT_COLOR")
            && why.contains("no semantic to make it a material parameter"),
        "{why}"
    );
}

#[test]
fn an_object_without_a_map_the_program_samples_is_refused_with_its_name() {
    let dir = emit_program("missing-map", &gooch::program(), &EmitOptions::default());
    let Some(host) = skip_without_gles(Host::new(&dir)).unwrap_or_else(|e| panic!("{e}")) else {
        return;
    };
    let mut scene = user_scene("gooch");
    let material = scene.objects[0].program.as_mut().expect("a gooch object");
    assert!(material.maps.remove("texture").is_some());
    let why = host.render(&scene).unwrap_err().to_string();
    assert!(
        why.contains("object `sphere`")
            && why.contains("texture `texture`")
            && why.contains("maps.texture"),
        "{why}"
    );
}

#[test]
fn a_scene_of_another_program_than_the_folders_is_refused() {
    let dir = emit_program("other-program", &anime::program(), &EmitOptions::default());
    let Some(host) = skip_without_gles(Host::new(&dir)).unwrap_or_else(|e| panic!("{e}")) else {
        return;
    };
    let why = host.render(&user_scene("gooch")).unwrap_err().to_string();
    assert!(
        why.contains("program `gooch`") && why.contains("base, glaze") && why.contains("emit"),
        "{why}"
    );
    // toon's materials on a user program's folder: the parameters say it.
    let why = host
        .render(&Scene::default_scene())
        .unwrap_err()
        .to_string();
    assert!(
        why.contains("has no parameter") && why.contains("vec3"),
        "{why}"
    );
}
