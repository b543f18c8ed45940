//! The emitted files render the picture the simulator draws: the default program is
//! written out as `toon emit` writes it, and the scene renderer is built from the WGSL
//! text and, separately, from the SPIR-V binaries (wgpu's own front ends, not the IR in
//! memory), then compared with the CPU simulator on the default scene and every scene
//! in `scenes/` at 640x360, with the agreement test's tolerances (`toon_tests::compare`).

use std::path::{Path, PathBuf};

use toon_core::export::{self, Target};
use toon_core::scene::Scene;
use toon_tests::compare::{Agreement, FAR, MAX_FAR_SHARE, MIN_WITHIN_SHARE, WITHIN};
use toon_tests::scenes::render_cpu;
use toon_wgpu::gpu::test_gpu;
use toon_wgpu::render::{GpuRenderer, RenderOptions, ShaderFormat, ShaderSet};

const WIDTH: u32 = 640;
const HEIGHT: u32 = 360;

/// A fresh folder holding every target of the default program, as `toon emit` writes it.
fn emitted_dir(label: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("emitted_targets_render")
        .join(label);
    let _ = std::fs::remove_dir_all(&dir);
    let passes = toon_core::program::default_program().expect("the default program builds");
    let files = export::emit(&passes, &Target::all()).expect("the default program exports");
    export::write_files(&files, &dir).expect("the files are written");
    dir
}

/// The default scene and every scene in `scenes/`, at 640x360, but those with objects
/// drawn with options (`scenes/options.toml`): the full program's files do not hold
/// them, so the renderer refuses them (a test below checks it); `agreement.rs` draws
/// them from the IR and `targets.rs` checks their files.
fn scenes() -> Vec<(String, Scene)> {
    let mut all = toon_tests::scenes::test_scenes();
    all.retain(|(_, scene)| scene.objects.iter().all(|o| o.effects.options().is_empty()));
    assert!(
        all.len() >= 3,
        "the default scene and at least two test scenes"
    );
    all.into_iter()
        .map(|(name, scene)| {
            let scene = scene
                .with_resolution(WIDTH, HEIGHT)
                .expect("640x360 is a valid resolution");
            (name, scene)
        })
        .collect()
}

#[test]
fn the_emitted_wgsl_and_spirv_render_what_the_simulator_draws() {
    let Some(gpu) = test_gpu() else { return };
    let dir = emitted_dir("agreement");
    let renderers: Vec<(ShaderFormat, GpuRenderer)> = [ShaderFormat::Wgsl, ShaderFormat::SpirV]
        .into_iter()
        .map(|format| {
            let shaders = ShaderSet::from_dir(&dir, format)
                .unwrap_or_else(|e| panic!("{format:?} files: {e}"));
            let renderer = GpuRenderer::from_shaders(&gpu, &shaders)
                .unwrap_or_else(|e| panic!("a renderer from the {format:?} files: {e}"));
            (format, renderer)
        })
        .collect();
    println!(
        "tolerances (toon_tests::compare): at least {}% of pixels within {WITHIN}/255 in every \
         channel, at most {}% off by more than {FAR}/255",
        MIN_WITHIN_SHARE * 100.0,
        MAX_FAR_SHARE * 100.0
    );
    let mut failures = Vec::new();
    for (name, scene) in scenes() {
        let reference = render_cpu(&scene);
        for (format, renderer) in &renderers {
            let frame = renderer
                .render(&scene, &RenderOptions { outline: true })
                .unwrap_or_else(|e| panic!("{name} from the {format:?} files: {e}"))
                .image;
            let agreement = Agreement::of(&reference, &frame);
            let label = format!("{name} {WIDTH}x{HEIGHT}, {}", format.target_name());
            println!("{label}: {agreement}");
            if !agreement.passes() {
                failures.push(label);
            }
        }
    }
    assert!(
        failures.is_empty(),
        "disagreement beyond tolerance: {failures:?}"
    );
}

/// The text is what is compiled: an outline fragment stage edited in `outline.wgsl`
/// shows up in the frame, which the IR in memory could not do.
#[test]
fn an_edit_to_the_wgsl_file_shows_in_the_frame() {
    let Some(gpu) = test_gpu() else { return };
    let dir = emitted_dir("edited");
    let path = dir.join("outline.wgsl");
    let text = std::fs::read_to_string(&path).unwrap();
    let start = text
        .find("fn outline_fs(")
        .expect("outline_fs in outline.wgsl");
    let open = start + text[start..].find('{').unwrap();
    let close = open + text[open..].find("\n}").unwrap();
    let edited = format!(
        "{}{{\n    return vec4<f32>(1.0, 0.0, 1.0, 1.0);{}",
        &text[..open],
        &text[close..]
    );
    std::fs::write(&path, edited).unwrap();

    let scene = Scene::default_scene()
        .with_resolution(160, 90)
        .expect("resolution");
    let magenta =
        |image: &image::RgbaImage| image.pixels().filter(|p| p.0 == [255, 0, 255, 255]).count();
    let shaders = ShaderSet::from_dir(&dir, ShaderFormat::Wgsl).unwrap();
    let edited = GpuRenderer::from_shaders(&gpu, &shaders)
        .unwrap()
        .render(&scene, &RenderOptions::default())
        .unwrap()
        .image;
    let original = GpuRenderer::new(&gpu)
        .unwrap()
        .render(&scene, &RenderOptions::default())
        .unwrap()
        .image;
    assert_eq!(magenta(&original), 0);
    assert!(
        magenta(&edited) > 50,
        "{} magenta outline pixels",
        magenta(&edited)
    );
}

#[test]
fn an_object_drawn_with_options_is_refused_by_the_full_programs_files() {
    let Some(gpu) = test_gpu() else { return };
    let dir = emitted_dir("options");
    let shaders = ShaderSet::from_dir(&dir, ShaderFormat::Wgsl).unwrap();
    let renderer = GpuRenderer::from_shaders(&gpu, &shaders).unwrap();
    let path = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../scenes/options.toml"
    ));
    let scene = Scene::load(path).unwrap().with_resolution(64, 32).unwrap();
    let err = renderer
        .render(&scene, &RenderOptions { outline: true })
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("`round, pixels`") && err.contains("options `round, pixels`"),
        "{err}"
    );
    assert!(err.contains("without --shaders"), "{err}");
}

#[test]
fn a_wgsl_file_that_does_not_compile_is_an_error_naming_it() {
    let Some(gpu) = test_gpu() else { return };
    let dir = emitted_dir("corrupted");
    let path = dir.join("toon.wgsl");
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, text.replacen("fn toon_fs(", "fn toon_fs((", 1)).unwrap();
    let shaders = ShaderSet::from_dir(&dir, ShaderFormat::Wgsl).unwrap();
    let err = GpuRenderer::from_shaders(&gpu, &shaders)
        .unwrap_err()
        .to_string();
    assert!(err.contains("`toon.wgsl`"), "{err}");
    assert!(!err.contains("outline.wgsl"), "{err}");
}

#[test]
fn a_spirv_file_that_does_not_load_is_an_error_naming_it() {
    let Some(gpu) = test_gpu() else { return };
    let dir = emitted_dir("truncated");
    let path = dir.join("outline.frag.spv");
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() / 8 * 4]).unwrap();
    let shaders = ShaderSet::from_dir(&dir, ShaderFormat::SpirV).unwrap();
    let err = GpuRenderer::from_shaders(&gpu, &shaders)
        .unwrap_err()
        .to_string();
    assert!(err.contains("`outline.frag.spv`"), "{err}");
}

#[test]
fn a_missing_file_is_named_with_the_command_that_writes_it() {
    let dir = emitted_dir("missing");
    std::fs::remove_file(dir.join("toon.frag.spv")).unwrap();
    let err = ShaderSet::from_dir(&dir, ShaderFormat::SpirV)
        .unwrap_err()
        .to_string();
    assert!(err.contains("toon.frag.spv"), "{err}");
    assert!(err.contains("toon emit --target spirv"), "{err}");
    // The WGSL files do not need it.
    ShaderSet::from_dir(&dir, ShaderFormat::Wgsl).unwrap();

    std::fs::remove_file(dir.join("interface.json")).unwrap();
    let err = ShaderSet::from_dir(&dir, ShaderFormat::Wgsl)
        .unwrap_err()
        .to_string();
    assert!(err.contains("interface.json"), "{err}");
}
