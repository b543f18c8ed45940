//! `toon render`, `stages`, `bench` and `demo` end to end: the built binary, run as a
//! user would run it, on the default scene at small sizes.

mod common;

use common::*;
use std::collections::BTreeSet;
use std::path::Path;
use std::process::Output;

use toon_wgpu::gpu::test_gpu;

/// A `WGPU_BACKEND` that names no backend this build has, so no adapter opens.
const NO_ADAPTER: (&str, &str) = ("WGPU_BACKEND", "metal");

fn png_size(path: &Path) -> (u32, u32) {
    image::open(path)
        .unwrap_or_else(|e| panic!("{} is not a readable PNG: {e}", path.display()))
        .to_rgba8()
        .dimensions()
}

fn s(path: &Path) -> &str {
    path.to_str().unwrap()
}

#[test]
fn render_on_the_cpu_writes_a_png_of_the_requested_size_and_says_so() {
    let dir = scratch_dir("cli_render", "cpu");
    let out = dir.join("frame.png");
    let output = toon(&[
        "render",
        "--backend",
        "cpu",
        "--width",
        "64",
        "--height",
        "36",
        "--out",
        s(&out),
    ]);
    assert_success(&output);
    assert_eq!(png_size(&out), (64, 36));
    let err = stderr(&output);
    assert!(err.contains("rendered 64x36 on cpu"), "{err}");
    assert_eq!(stdout(&output).trim(), out.display().to_string());
    assert_eq!(file_names(&dir), BTreeSet::from(["frame.png".to_string()]));
}

/// A run that works prints no `error:` or warning line, even where the environment has
/// no `XDG_RUNTIME_DIR` (Mesa's Vulkan layer complains of it unless toon gives it one).
#[test]
fn a_gpu_run_without_xdg_runtime_dir_prints_no_error_or_warning() {
    let Some(_gpu) = test_gpu() else { return };
    let dir = scratch_dir("cli_render", "clean-first-run");
    let out = dir.join("frame.png");
    let args = [
        "render",
        "--backend",
        "gpu",
        "--width",
        "64",
        "--height",
        "36",
        "--out",
        s(&out),
    ];
    let output = toon_without(&args, &["XDG_RUNTIME_DIR"]);
    assert_success(&output);
    let err = stderr(&output);
    let noisy: Vec<&str> = err
        .lines()
        .filter(|l| {
            let l = l.to_lowercase();
            l.contains("error") || l.contains("warning")
        })
        .collect();
    assert!(
        noisy.is_empty(),
        "a successful run printed:\n{}",
        noisy.join("\n")
    );
}

#[test]
fn render_on_the_gpu_writes_a_png_of_the_requested_size_and_names_the_adapter() {
    let Some(gpu) = test_gpu() else { return };
    let dir = scratch_dir("cli_render", "gpu");
    let out = dir.join("frame.png");
    let output = toon(&[
        "render",
        "--backend",
        "gpu",
        "--width",
        "64",
        "--height",
        "36",
        "--out",
        s(&out),
    ]);
    assert_success(&output);
    assert_eq!(png_size(&out), (64, 36));
    let err = stderr(&output);
    let expected = format!("rendered 64x36 on gpu ({}", gpu.adapter_info().name);
    assert!(err.contains(&expected), "`{expected}` missing from:\n{err}");
}

#[test]
fn render_auto_uses_the_gpu_when_there_is_one_and_says_which() {
    let dir = scratch_dir("cli_render", "auto");
    let out = dir.join("frame.png");
    let output = toon(&[
        "render",
        "--width",
        "32",
        "--height",
        "18",
        "--out",
        s(&out),
    ]);
    assert_success(&output);
    assert_eq!(png_size(&out), (32, 18));
    let err = stderr(&output);
    let backend = if test_gpu().is_some() { "gpu" } else { "cpu" };
    assert!(
        err.contains(&format!("rendered 32x18 on {backend}")),
        "{err}"
    );
}

#[test]
fn without_an_adapter_auto_falls_back_to_the_cpu_and_gpu_is_an_error() {
    let dir = scratch_dir("cli_render", "no-adapter");
    let out = dir.join("frame.png");
    let args = ["--width", "16", "--height", "9", "--out", s(&out)];
    let auto = toon_with(&[&["render"][..], &args].concat(), &[NO_ADAPTER]);
    assert_success(&auto);
    let err = stderr(&auto);
    assert!(err.contains("no GPU adapter"), "{err}");
    assert!(err.contains("rendered 16x9 on cpu"), "{err}");
    std::fs::remove_file(&out).unwrap();

    let gpu = toon_with(
        &[&["render", "--backend", "gpu"][..], &args].concat(),
        &[NO_ADAPTER],
    );
    assert_refused(&gpu, &dir, &["--backend gpu", "no GPU adapter"]);
}

/// A failed command: non-zero exit, an error naming the problem, no panic, and nothing
/// left in `dir` but `keep`.
fn assert_refused_keeping(output: &Output, dir: &Path, names: &[&str], keep: &[&str]) {
    let err = stderr(output);
    assert!(!output.status.success(), "toon succeeded:\n{err}");
    assert!(!err.contains("panicked"), "{err}");
    for name in names {
        assert!(err.contains(name), "`{name}` missing from:\n{err}");
    }
    let left: BTreeSet<String> = keep.iter().map(|s| s.to_string()).collect();
    assert_eq!(file_names(dir), left, "files left behind");
}

fn assert_refused(output: &Output, dir: &Path, names: &[&str]) {
    assert_refused_keeping(output, dir, names, &[]);
}

#[test]
fn a_missing_scene_file_is_an_error_that_names_it() {
    let dir = scratch_dir("cli_render", "missing-scene");
    let out = dir.join("frame.png");
    let scene = dir.join("nowhere.toml");
    let output = toon(&["render", "--scene", s(&scene), "--out", s(&out)]);
    assert_refused(&output, &dir, &["nowhere.toml"]);
}

#[test]
fn a_scene_with_an_unknown_key_is_an_error_that_names_the_key() {
    let dir = scratch_dir("cli_render", "unknown-key");
    let scene = dir.join("scene.toml");
    std::fs::write(&scene, "frobnicate = 3\n").unwrap();
    let out = dir.join("frame.png");
    let output = toon(&[
        "render",
        "--backend",
        "cpu",
        "--scene",
        s(&scene),
        "--out",
        s(&out),
    ]);
    assert_refused_keeping(&output, &dir, &["frobnicate"], &["scene.toml"]);
}

#[test]
fn a_zero_width_is_refused() {
    let dir = scratch_dir("cli_render", "zero");
    let out = dir.join("frame.png");
    let output = toon(&["render", "--width", "0", "--height", "36", "--out", s(&out)]);
    assert_refused(&output, &dir, &["0x36"]);
}

#[test]
fn an_absurd_resolution_is_refused_before_anything_is_allocated() {
    let dir = scratch_dir("cli_render", "absurd");
    let out = dir.join("frame.png");
    for backend in ["cpu", "gpu", "auto"] {
        let output = toon(&[
            "render",
            "--backend",
            backend,
            "--width",
            "100000",
            "--height",
            "100000",
            "--out",
            s(&out),
        ]);
        assert_refused(&output, &dir, &["100000x100000"]);
    }
}

#[test]
fn an_unknown_backend_is_refused_with_the_valid_ones() {
    let dir = scratch_dir("cli_render", "bogus-backend");
    let out = dir.join("frame.png");
    let output = toon(&["render", "--backend", "bogus", "--out", s(&out)]);
    assert_refused(&output, &dir, &["bogus", "auto", "gpu", "cpu"]);
}

#[test]
fn a_failed_render_leaves_an_existing_output_as_it_was() {
    let dir = scratch_dir("cli_render", "keep-old");
    let out = dir.join("frame.png");
    std::fs::write(&out, b"the old picture").unwrap();
    let output = toon(&["render", "--width", "0", "--height", "4", "--out", s(&out)]);
    assert_refused_keeping(&output, &dir, &["0x4"], &["frame.png"]);
    assert_eq!(std::fs::read(&out).unwrap(), b"the old picture");

    let output = toon(&[
        "render",
        "--backend",
        "cpu",
        "--width",
        "8",
        "--height",
        "4",
        "--out",
        s(&out),
    ]);
    assert_success(&output);
    assert_eq!(png_size(&out), (8, 4), "a successful render replaces it");
}

#[test]
fn an_output_that_is_not_a_png_file_is_refused_up_front() {
    let dir = scratch_dir("cli_render", "not-png");
    let out = dir.join("frame.jpg");
    let output = toon(&["render", "--out", s(&out)]);
    assert_refused(&output, &dir, &["frame.jpg", ".png"]);
    let output = toon(&["render", "--out", s(&dir)]);
    assert_refused(&output, &dir, &[".png"]);
}

#[test]
fn stages_lays_out_six_labelled_panels() {
    if test_gpu().is_none() {
        return;
    }
    let dir = scratch_dir("cli_render", "stages");
    let out = dir.join("stages.png");
    let output = toon(&[
        "stages",
        "--backend",
        "gpu",
        "--width",
        "80",
        "--height",
        "45",
        "--out",
        s(&out),
    ]);
    assert_success(&output);
    let (w, h) = png_size(&out);
    // Three columns of 80 pixels with 8-pixel gutters; two rows of 45 plus captions.
    assert_eq!(w, 8 + 3 * (80 + 8));
    assert!(h > 8 + 2 * (45 + 8) && h < 8 + 2 * (45 + 8 + 60), "{h}");
    assert!(stderr(&output).contains("on gpu"), "{}", stderr(&output));
}

fn bench_json(output: &Output) -> serde_json::Map<String, serde_json::Value> {
    assert_success(output);
    let text = stdout(output);
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1, "one line: {text}");
    match serde_json::from_str(lines[0]) {
        Ok(serde_json::Value::Object(map)) => map,
        other => panic!("not a JSON object: {other:?} in {text}"),
    }
}

#[test]
fn bench_json_prints_one_line_with_both_timings() {
    let args = [
        "bench", "--json", "--frames", "2", "--width", "64", "--height", "36",
    ];
    if test_gpu().is_none() {
        let map = bench_json(&toon(&[&args[..], &["--backend", "cpu"]].concat()));
        assert!(map["cpu_ms"].as_f64().unwrap() > 0.0);
        assert!(!map.contains_key("gpu_ms") && !map.contains_key("gpu_adapter"));
        return;
    }
    let map = bench_json(&toon(&args));
    let keys: Vec<&str> = map.keys().map(String::as_str).collect();
    let mut expected = vec![
        "width",
        "height",
        "frames",
        "cpu_ms",
        "gpu_ms",
        "gpu_adapter",
    ];
    expected.sort_unstable();
    assert_eq!(keys, expected);
    assert_eq!(map["width"], 64);
    assert_eq!(map["height"], 36);
    assert_eq!(map["frames"], 2);
    assert!(map["cpu_ms"].as_f64().unwrap() > 0.0);
    assert!(map["gpu_ms"].as_f64().unwrap() > 0.0);
    assert!(!map["gpu_adapter"].as_str().unwrap().is_empty());
}

#[test]
fn bench_of_one_backend_leaves_the_other_out() {
    let output = toon(&[
        "bench",
        "--json",
        "--frames",
        "1",
        "--width",
        "16",
        "--height",
        "9",
        "--backend",
        "cpu",
    ]);
    let map = bench_json(&output);
    assert!(map.contains_key("cpu_ms"));
    assert!(!map.contains_key("gpu_ms") && !map.contains_key("gpu_adapter"));

    let output = toon_with(
        &["bench", "--frames", "1", "--width", "16", "--height", "9"],
        &[NO_ADAPTER],
    );
    let err = stderr(&output);
    assert!(
        !output.status.success() && err.contains("no GPU adapter"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn demo_writes_both_pictures_and_the_fifteen_shader_files() {
    if test_gpu().is_none() {
        return;
    }
    let dir = scratch_dir("cli_render", "demo");
    let output = toon(&["demo", "--out", s(&dir)]);
    assert_success(&output);
    assert_eq!(
        file_names(&dir),
        BTreeSet::from(["render.png", "shaders", "stages.png"].map(String::from))
    );
    let shaders: BTreeSet<String> = SHADER_FILES.iter().map(|s| s.to_string()).collect();
    assert_eq!(file_names(&dir.join("shaders")), shaders);
    png_size(&dir.join("render.png"));
    png_size(&dir.join("stages.png"));
    let printed: BTreeSet<String> = stdout(&output).lines().map(str::to_owned).collect();
    assert!(printed.contains(&dir.join("render.png").display().to_string()));
    assert!(printed.contains(&dir.join("shaders").join("toon.wgsl").display().to_string()));
    assert!(stderr(&output).contains("on gpu"), "{}", stderr(&output));
}

/// The share of pixels of `a` and `b` whose every channel is within 2/255.
fn share_within_2(a: &Path, b: &Path) -> f64 {
    let (a, b) = (
        image::open(a).unwrap().to_rgba8(),
        image::open(b).unwrap().to_rgba8(),
    );
    assert_eq!(a.dimensions(), b.dimensions());
    let close = a
        .pixels()
        .zip(b.pixels())
        .filter(|(p, q)| (0..4).all(|c| p.0[c].abs_diff(q.0[c]) <= 2))
        .count();
    close as f64 / f64::from(a.width() * a.height())
}

#[test]
fn render_with_the_emitted_shaders_draws_what_the_built_in_program_draws() {
    if test_gpu().is_none() {
        return;
    }
    let dir = scratch_dir("cli_render", "emitted-shaders");
    let shaders = dir.join("shaders");
    assert_success(&toon(&["emit", "--out", s(&shaders)]));
    let size = ["--width", "96", "--height", "54"];
    let built_in = dir.join("built-in.png");
    assert_success(&toon(
        &[
            &["render", "--backend", "gpu"][..],
            &size,
            &["--out", s(&built_in)],
        ]
        .concat(),
    ));
    for (format, described) in [("wgsl", "WGSL text"), ("spirv", "SPIR-V binaries")] {
        let out = dir.join(format!("{format}.png"));
        let output = toon(
            &[
                &[
                    "render",
                    "--shaders",
                    s(&shaders),
                    "--shader-format",
                    format,
                ][..],
                &size,
                &["--out", s(&out)],
            ]
            .concat(),
        );
        assert_success(&output);
        assert_eq!(png_size(&out), (96, 54));
        let err = stderr(&output);
        assert!(err.contains("on gpu ("), "{err}");
        let expected = format!("from the {described} in `{}`", shaders.display());
        assert!(err.contains(&expected), "`{expected}` missing from:\n{err}");
        // The agreement test's first tolerance (tests/src/compare.rs), here between two
        // GPU frames of the same program.
        let share = share_within_2(&built_in, &out);
        assert!(share >= 0.995, "{format}: {share} of pixels within 2/255");
    }
}

#[test]
fn emitted_shaders_that_cannot_be_run_are_refused_with_the_reason() {
    let dir = scratch_dir("cli_render", "emitted-refused");
    let shaders = dir.join("shaders");
    assert_success(&toon(&["emit", "--target", "wgsl", "--out", s(&shaders)]));
    let out = dir.join("frame.png");
    let keep = ["shaders"];
    let base = ["render", "--shaders", s(&shaders), "--out", s(&out)];

    let cpu = toon(&[&base[..], &["--backend", "cpu"]].concat());
    assert_refused_keeping(&cpu, &dir, &["--shaders", "--backend cpu"], &keep);

    // Only the WGSL was emitted: the SPIR-V files are named, with the command that
    // writes them.
    let spirv = toon(&[&base[..], &["--shader-format", "spirv"]].concat());
    assert_refused_keeping(
        &spirv,
        &dir,
        &["outline.vert.spv", "toon emit --target spirv"],
        &keep,
    );

    let no_dir = toon(&["render", "--shader-format", "wgsl", "--out", s(&out)]);
    assert_refused_keeping(&no_dir, &dir, &["--shaders"], &keep);

    let no_adapter = toon_with(&base, &[NO_ADAPTER]);
    assert_refused_keeping(&no_adapter, &dir, &["--shaders", "no GPU adapter"], &keep);

    if test_gpu().is_some() {
        let wgsl = shaders.join("toon.wgsl");
        std::fs::write(&wgsl, "fn toon_fs( {").unwrap();
        let broken = toon(&base);
        assert_refused_keeping(&broken, &dir, &["`toon.wgsl`", "WGSL text"], &keep);
    }
}
