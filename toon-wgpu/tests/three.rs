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

use std::path::{Path, PathBuf};
use std::process::Command;

use common::*;
use compare::{Agreement, FAR, WITHIN};
use image::RgbaImage;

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
        .output()
        .expect("node runs (scripts/test installs nodejs)");
    assert!(
        run.status.success(),
        "{page} on {angle} did not render:\n{}{}",
        String::from_utf8_lossy(&run.stdout),
        String::from_utf8_lossy(&run.stderr)
    );
    image::open(&out).unwrap().to_rgba8()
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
    // renderer and camera and calls createToonMaterials for each mesh.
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
        "export function configureRenderer(",
        "export async function loadToonScene(",
        "export function createToonMaterials(",
    ] {
        assert!(module.contains(api), "{api}");
    }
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
