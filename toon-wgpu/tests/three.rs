//! `toon export --engine three` in a real browser: Debian's Chromium, headless, drives
//! the exported page (`tests/three/render.mjs`, through puppeteer-core), and its canvas
//! is compared with the CPU simulator's frame of the same scene.
//!
//! WebGL 2 runs on two drivers. ANGLE over Mesa's llvmpipe (`gl-egl`) is the rasterizer
//! the CPU simulator models, so it is held to the agreement test's thresholds
//! (`tests/src/compare.rs`, which says where they come from). SwiftShader is an independent driver
//! with rules of its own (derivatives, rasterisation); its agreement is measured and
//! printed, and it must render every page.
//!
//! Needs `chromium`, `node` and `npm ci` in `tests/three` (scripts/test does all three).

mod common;
// The agreement test's comparison and thresholds, shared with the workspace tests
// (toon-tests depends on toon-wgpu, so toon-wgpu's tests cannot depend on it).
#[path = "../../tests/src/compare.rs"]
mod compare;
// The user crate's two programs, which need only toon_core: what its own `toon` bin
// registers, given here to `toon_wgpu::cli::write_three` and the CPU simulator.
#[path = "../../tests/fixtures/user-crate/src/programs.rs"]
#[allow(dead_code, reason = "the tests use the programs, not every item")]
mod user_programs;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::*;
use compare::{Agreement, FAR, WITHIN};
use image::RgbaImage;
use toon_core::declare::Library;
use toon_core::dsl::Vec3;
use toon_core::scene::Scene;

/// Where `frame` and `reference` differ: the reference faded to a quarter where they
/// agree within [`WITHIN`], and red, full at [`FAR`] or more, where they do not.
fn difference_picture(frame: &RgbaImage, reference: &RgbaImage) -> RgbaImage {
    RgbaImage::from_fn(frame.width(), frame.height(), |x, y| {
        let (p, q) = (frame.get_pixel(x, y), reference.get_pixel(x, y));
        let worst = (0..3).map(|c| p.0[c].abs_diff(q.0[c])).max().unwrap();
        if worst <= WITHIN {
            let faded = |c: u8| 191 + c / 4;
            image::Rgba([faded(q.0[0]), faded(q.0[1]), faded(q.0[2]), 255])
        } else {
            let red = (128 + u32::from(worst.min(FAR)) * 4).min(255) as u8;
            image::Rgba([red, 0, 0, 255])
        }
    })
}

fn three_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/three")
}

/// The page `page` of the export in `dir`, rendered in Chromium on `angle`.
fn browser_frame(dir: &Path, page: &str, angle: &str, size: [u32; 2]) -> RgbaImage {
    browser_frames(dir, page, angle, size, &[]).remove(0)
}

/// The page `page` of the export in `dir`, rendered in Chromium on `angle`: its first
/// frame, then one frame per direction of `lights`, the page's DirectionalLight moved
/// to shine from it (in the same page, between frames: `window.toonMoveLight`).
fn browser_frames(
    dir: &Path,
    page: &str,
    angle: &str,
    size: [u32; 2],
    lights: &[Vec3],
) -> Vec<RgbaImage> {
    let three = three_dir();
    assert!(
        three.join("node_modules/puppeteer-core").is_dir(),
        "tests/three has no node_modules: run `npm ci --prefix tests/three` (scripts/test does)"
    );
    let out = dir.join(format!("{page}.{angle}.png"));
    let run = Command::new("node")
        .arg(three.join("render.mjs"))
        .args([
            "--dir",
            dir.to_str().unwrap(),
            "--page",
            page,
            "--angle",
            angle,
        ])
        .args([
            "--width",
            &size[0].to_string(),
            "--height",
            &size[1].to_string(),
        ])
        .args(["--out", out.to_str().unwrap()])
        .args(if lights.is_empty() {
            vec![]
        } else {
            let list: Vec<String> = (lights.iter())
                .map(|l| format!("{},{},{}", l.x, l.y, l.z))
                .collect();
            vec!["--lights".to_owned(), list.join(";")]
        })
        .output()
        .expect("node runs (scripts/test installs nodejs)");
    assert!(
        run.status.success(),
        "{page} on {angle} did not render:\n{}{}",
        String::from_utf8_lossy(&run.stdout),
        String::from_utf8_lossy(&run.stderr)
    );
    let mut frames = vec![image::open(&out).unwrap().to_rgba8()];
    for i in 0..lights.len() {
        let moved = out.with_extension(format!("light{i}.png"));
        frames.push(image::open(&moved).unwrap().to_rgba8());
    }
    frames
}

fn cpu_frame(scene: Option<&Path>, size: [u32; 2], dir: &Path) -> RgbaImage {
    let out = dir.join("cpu.png");
    let (w, h) = (size[0].to_string(), size[1].to_string());
    let mut args = vec!["render", "--backend", "cpu", "--width", &w, "--height", &h];
    if let Some(scene) = scene {
        args.extend(["--scene", scene.to_str().unwrap()]);
    }
    args.extend(["--out", out.to_str().unwrap()]);
    assert_success(&toon(&args));
    image::open(&out).unwrap().to_rgba8()
}

fn export(scene: Option<&Path>, dir: &Path) {
    let mut args = vec![
        "export",
        "--engine",
        "three",
        "--out",
        dir.to_str().unwrap(),
    ];
    if let Some(scene) = scene {
        args.extend(["--scene", scene.to_str().unwrap()]);
    }
    assert_success(&toon(&args));
}

/// Every scene in `scenes/` (with `scenes/effects/`); `scenes/default.toml` is the
/// built-in default scene.
fn scenes() -> Vec<(String, PathBuf)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes");
    let mut scenes = Vec::new();
    for folder in [root.clone(), root.join("effects")] {
        let mut files: Vec<PathBuf> = std::fs::read_dir(&folder)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .collect();
        files.sort();
        for file in files {
            let name = file.file_stem().unwrap().to_string_lossy().into_owned();
            scenes.push((name, file));
        }
    }
    scenes
}

#[test]
fn every_scene_renders_in_chromium_as_the_cpu_simulator_draws_it() {
    let size = [640, 360];
    let mut swiftshader = Vec::new();
    for (name, scene) in scenes() {
        let dir = scratch_dir("three", &name);
        export(Some(&scene), &dir);
        let cpu = cpu_frame(Some(&scene), size, &dir);
        let llvmpipe = Agreement::of(&browser_frame(&dir, "index.html", "gl-egl", size), &cpu);
        println!("{name}: llvmpipe {llvmpipe}");
        assert!(llvmpipe.passes(), "{name} on llvmpipe: {llvmpipe}");
        let swift = browser_frame(&dir, "index.html", "swiftshader", size);
        let agreement = Agreement::of(&swift, &cpu);
        let picture = dir.join("swiftshader-difference.png");
        difference_picture(&swift, &cpu).save(&picture).unwrap();
        println!(
            "{name}: SwiftShader {agreement} (where: {})",
            picture.display()
        );
        swiftshader.push(agreement.within);
    }
    let worst = swiftshader.iter().copied().fold(1.0, f64::min);
    println!(
        "SwiftShader: worst scene {:.3} % within 2/255",
        worst * 100.0
    );
}

#[test]
fn a_page_written_against_the_module_api_draws_the_same_frame() {
    // A size no other test uses, through the page in tests/three that builds its own
    // renderer and camera and binds each mesh with createProgramMaterials.
    let size = [500, 280];
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes/full.toml");
    let dir = scratch_dir("three", "independent");
    export(Some(&scene), &dir);
    std::fs::copy(
        three_dir().join("independent.html"),
        dir.join("independent.html"),
    )
    .unwrap();
    let page = browser_frame(&dir, "independent.html", "gl-egl", size);
    let cpu = cpu_frame(Some(&scene), size, &dir);
    let agreement = Agreement::of(&page, &cpu);
    println!("independent page: {agreement}");
    assert!(agreement.passes(), "{agreement}");
}

/// Every GLSL ES file set `toon emit` writes (both flavours, both precisions, with and
/// without the Y flip, for the default program and each effect variant) compiles and
/// links in WebGL 2 on both drivers, and every name interface.json gives binds.
#[test]
fn every_glsl_es_file_set_links_in_webgl2_with_its_names() {
    let mut dirs = Vec::new();
    for (name, scene) in scenes()
        .into_iter()
        .filter(|(n, _)| n == "default" || n.starts_with("no-"))
    {
        for flavor in ["gles", "webgl2"] {
            for precision in ["highp", "mediump"] {
                for flip in [true, false] {
                    let label = format!(
                        "{name}-{flavor}-{precision}-{}",
                        if flip { "flip" } else { "noflip" }
                    );
                    let dir = scratch_dir("three-link", &label);
                    let mut args = vec![
                        "emit",
                        "--target",
                        "glsl-es",
                        "--glsl-flavor",
                        flavor,
                        "--glsl-precision",
                        precision,
                    ];
                    if !flip {
                        args.push("--glsl-no-y-flip");
                    }
                    args.extend(["--scene", scene.to_str().unwrap()]);
                    args.extend(["--out", dir.to_str().unwrap()]);
                    assert_success(&toon(&args));
                    dirs.push(dir);
                }
            }
        }
    }
    for angle in ["gl-egl", "swiftshader"] {
        let run = Command::new("node")
            .arg(three_dir().join("link.mjs"))
            .args(["--angle", angle])
            .args(&dirs)
            .output()
            .expect("node runs (scripts/test installs nodejs)");
        let report = String::from_utf8_lossy(&run.stdout);
        assert!(
            run.status.success(),
            "on {angle}:\n{report}{}",
            String::from_utf8_lossy(&run.stderr)
        );
        // Two passes per set, except where a variant has no outline.
        assert!(report.lines().count() >= dirs.len(), "{report}");
    }
}

#[test]
fn the_module_has_no_version_line_and_bad_input_is_refused() {
    let dir = scratch_dir("three", "module");
    export(None, &dir);
    let module = std::fs::read_to_string(dir.join("toon-three.js")).unwrap();
    assert!(module.starts_with("// Generated by toon"));
    assert!(module.contains("import * as THREE from 'three';"));
    assert!(
        !module.contains("#version"),
        "three.js writes the #version line itself"
    );
    for api in [
        "export const PROGRAMS = ",
        "export function configureRenderer(",
        "export function createProgramMaterials(",
        "export function addProgramMeshes(",
        "export function sceneLights(",
        "export async function loadToonScene(",
    ] {
        assert!(module.contains(api), "{api}");
    }
    // The default scene's one variant, its two passes in draw order.
    assert!(
        module.contains("\"toon.outline-halftone"),
        "the variant's key"
    );
    let outline = module
        .find("\"name\": \"outline\"")
        .expect("the outline pass");
    let toon_pass = module.find("\"name\": \"toon\"").expect("the toon pass");
    assert!(outline < toon_pass, "the outline is drawn first");
    let html = std::fs::read_to_string(dir.join("index.html")).unwrap();
    assert!(html.contains("\"importmap\"") && html.contains("\"three\""));

    // An unknown engine, an --out that is a file, and a scene that does not load.
    let output = toon(&[
        "export",
        "--engine",
        "unreal",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(!output.status.success());
    assert!(stderr(&output).contains("unreal"), "{}", stderr(&output));
    let file = dir.join("scene.glb");
    let output = toon(&[
        "export",
        "--engine",
        "three",
        "--out",
        file.to_str().unwrap(),
    ]);
    assert!(!output.status.success());
    assert!(stderr(&output).contains("is a file"), "{}", stderr(&output));
    let output = toon(&[
        "export",
        "--engine",
        "three",
        "--scene",
        "no/such.toml",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(!output.status.success());
    assert!(
        stderr(&output).contains("no/such.toml"),
        "{}",
        stderr(&output)
    );
}

/// The user crate's programs, as its own `toon` bin registers them.
fn user_library() -> Library {
    Library::new()
        .with(user_programs::gooch::program())
        .with(user_programs::anime::program())
}

fn user_scene(name: &str, size: [u32; 2]) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/fixtures/user-crate/scenes")
        .join(format!("{name}.toml"));
    Scene::load_with(&path, &user_library())
        .unwrap()
        .with_resolution(size[0], size[1])
        .unwrap()
}

/// The CPU simulator's frame of `scene` with its light shining from `light`.
fn cpu_frame_lit(scene: &Scene, light: Option<Vec3>) -> RgbaImage {
    let mut scene = scene.clone();
    if let Some(light) = light {
        scene.light_direction = light;
    }
    toon_core::sim::render(&scene, &Default::default()).unwrap()
}

/// The fraction of pixels where two frames differ by more than [`WITHIN`]: how much
/// moving the light changed the picture.
fn changed(a: &RgbaImage, b: &RgbaImage) -> f64 {
    let moved = a
        .pixels()
        .zip(b.pixels())
        .filter(|(p, q)| (0..3).any(|c| p.0[c].abs_diff(q.0[c]) > WITHIN))
        .count();
    moved as f64 / a.pixels().len() as f64
}

/// Two programs that are not toon's (`gooch`: one pass, a texture, VIEWPROJECTION and
/// the light's direction and colour; `anime`: a base pass and a blended glaze, VIEW,
/// PROJECTION and the ambient light, members named after reserved words), and toon's
/// own default scene, exported through `write_three` with the user's library, each
/// drawn in Chromium by the generic binder: the frame as loaded, then two frames with
/// the page's three.js DirectionalLight moved, each held to the agreement bar against
/// the CPU simulator's frame of the same scene under the same light. The two moved
/// frames must differ from each other, so the engine's light is what lights them.
#[test]
fn user_programs_and_toons_follow_the_pages_light_in_chromium_as_the_cpu_simulator_draws_them() {
    let size = [320, 240];
    let lights = [Vec3::new(0.9, 0.35, 0.4), Vec3::new(-0.6, -0.2, 0.9)];
    let default = Scene::default_scene()
        .with_resolution(size[0], size[1])
        .unwrap();
    let cases = [
        ("gooch", user_scene("gooch", size)),
        ("anime", user_scene("anime", size)),
        ("toon", default),
    ];
    let mut failures = Vec::new();
    for (name, scene) in cases {
        let dir = scratch_dir("three-programs", name);
        let written = toon_wgpu::cli::write_three(&scene, &dir).unwrap();
        assert_eq!(written.len(), 3, "{written:?}");
        let frames = browser_frames(&dir, "index.html", "gl-egl", size, &lights);
        let references = [
            cpu_frame_lit(&scene, None),
            cpu_frame_lit(&scene, Some(lights[0])),
            cpu_frame_lit(&scene, Some(lights[1])),
        ];
        for (i, (frame, reference)) in frames.iter().zip(&references).enumerate() {
            let label = match i {
                0 => "scene's light".to_owned(),
                i => format!("light moved to {:?}", lights[i - 1].to_array()),
            };
            let agreement = Agreement::of(frame, reference);
            println!("{name}, {label}: llvmpipe {agreement}");
            if !agreement.passes() {
                let picture = dir.join(format!("difference-{i}.png"));
                difference_picture(frame, reference).save(&picture).unwrap();
                failures.push(format!(
                    "{name}, {label}: {agreement} (where: {})",
                    picture.display()
                ));
            }
        }
        // The moved light changes the picture, and the CPU frames change alike.
        let moved = changed(&frames[1], &frames[2]);
        println!(
            "{name}: moving the light changed {:.1} % of the pixels",
            moved * 100.0
        );
        assert!(
            moved > 0.05,
            "{name}: moving the page's light changed only {:.2} % of the pixels",
            moved * 100.0
        );
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The user's program goes through the module API as a page of one's own writes it
/// (`independent.html`: its own renderer, camera and DirectionalLight aimed at a
/// target away from the origin), and a scene naming a program the `toon` it runs
/// under does not know is refused with the names it knows.
#[test]
fn a_page_of_ones_own_draws_a_user_program_and_unknown_programs_are_refused() {
    let size = [300, 220];
    let scene = user_scene("anime", size);
    let dir = scratch_dir("three", "independent-anime");
    toon_wgpu::cli::write_three(&scene, &dir).unwrap();
    std::fs::copy(
        three_dir().join("independent.html"),
        dir.join("independent.html"),
    )
    .unwrap();
    let page = browser_frame(&dir, "independent.html", "gl-egl", size);
    let agreement = Agreement::of(&page, &cpu_frame_lit(&scene, None));
    println!("independent page, anime: {agreement}");
    assert!(agreement.passes(), "{agreement}");

    // toon's own bin has no library programs: the scene does not load, and nothing
    // is written.
    let out = scratch_dir("three", "unknown-program");
    let gooch = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/fixtures/user-crate/scenes/gooch.toml");
    let output = toon(&[
        "export",
        "--engine",
        "three",
        "--scene",
        gooch.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!output.status.success());
    assert!(stderr(&output).contains("gooch"), "{}", stderr(&output));
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 0);
}
