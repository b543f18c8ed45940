//! `toon accuracy` end to end: the built binary at a small size and a coarse
//! reference, its outputs' structure and values, and its refusals.

mod common;

use common::*;
use std::path::Path;

use serde_json::Value;
use toon_wgpu::gpu::test_gpu;

/// A `WGPU_BACKEND` that names no backend this build has, so no adapter opens.
const NO_ADAPTER: (&str, &str) = ("WGPU_BACKEND", "metal");

/// 96x54 with a 4x4-sample reference and one frame per variant: seconds, not minutes.
const SMALL: [&str; 12] = [
    "accuracy",
    "--width",
    "96",
    "--height",
    "54",
    "--samples",
    "4",
    "--frames",
    "1",
    "--rounds",
    "1",
    "--json",
];

fn s(path: &Path) -> &str {
    path.to_str().unwrap()
}

fn json_of(output: &std::process::Output) -> Value {
    assert_success(output);
    let out = String::from_utf8_lossy(&output.stdout);
    let line = out.lines().last().expect("a JSON line");
    serde_json::from_str(line).unwrap_or_else(|e| panic!("not JSON ({e}): {line}"))
}

fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("`{key}` is not a number in {v}"))
}

/// Whether `(t, e)` of variant `i` is dominated by another measured point.
fn dominated(points: &[Option<(f64, f64)>], i: usize) -> bool {
    let Some((t, e)) = points[i] else { return true };
    points
        .iter()
        .flatten()
        .any(|&(t2, e2)| t2 <= t && e2 <= e && (t2 < t || e2 < e))
}

#[test]
fn accuracy_writes_its_table_json_plot_and_pictures_with_sane_values() {
    if test_gpu().is_none() {
        return;
    }
    let dir = scratch_dir("cli_accuracy", "full");
    let report = json_of(&toon(&[&SMALL[..], &["--out", s(&dir)]].concat()));
    let variants = report["variants"].as_array().expect("a variants list");
    let names: Vec<&str> = variants
        .iter()
        .map(|v| v["name"].as_str().unwrap())
        .collect();
    for want in [
        "default",
        "aa-none",
        "aa-fwidth",
        "aa-difference",
        "aa-gradient",
        "aa-4x",
        "aa-16x",
        "f16",
        "mediump",
        "gamma-srgb",
        "gamma-sqrt",
        "ramp-linear",
        "paper",
    ] {
        assert!(names.contains(&want), "{want} missing from {names:?}");
    }
    let defaults: Vec<_> = variants.iter().filter(|v| v["default"] == true).collect();
    assert_eq!(defaults.len(), 1);
    assert_eq!(defaults[0]["name"], "default");

    for v in variants {
        let name = v["name"].as_str().unwrap();
        assert!(num(v, "cpu_ms") > 0.0, "{name}");
        let (max_abs, rmse, over) = (num(v, "max_abs"), num(v, "rmse"), num(v, "over_1_255"));
        // Every variant differs from a supersampled reference somewhere (edges), and
        // none of the stable ones is far off everywhere: a broken pipeline would give
        // RMSE near 0.5. The chapter's literal code is: its soft light's printed sign
        // darkens every blend below 0.5.
        let bound = if name == "paper" { 1.0 } else { 0.1 };
        assert!(rmse > 0.0 && rmse < bound, "{name}: rmse {rmse}");
        assert!(max_abs >= rmse && max_abs <= 1.0, "{name}: max {max_abs}");
        assert!((0.0..=1.0).contains(&over), "{name}: {over}");
        let psnr = num(v, "psnr");
        assert!((20.0 * (1.0 / rmse).log10() - psnr).abs() < 1e-9, "{name}");
        match name {
            "mediump" => {
                assert!(v["gpu_ms"].is_null());
                assert!(v["gpu_note"].as_str().unwrap().contains("mediump"));
            }
            "f16" => {
                // Either measured with SHADER_F16, or a note says why not.
                assert!(v["gpu_ms"].is_number() || v["gpu_note"].is_string(), "{v}");
            }
            _ => {
                assert!(num(v, "gpu_ms") > 0.0, "{name}");
                let g = num(&v["gpu_error"], "rmse");
                // The GPU frame is the CPU frame within the renderer's tolerances.
                assert!(
                    (g - rmse).abs() < 0.2 * rmse + 1.0 / 255.0,
                    "{name}: {g} vs {rmse}"
                );
            }
        }
    }
    // The Pareto flags are the fronts of the reported figures.
    let cpu: Vec<_> = variants
        .iter()
        .map(|v| Some((num(v, "cpu_ms"), num(v, "rmse"))))
        .collect();
    let gpu: Vec<_> = variants
        .iter()
        .map(|v| Some((v["gpu_ms"].as_f64()?, v["gpu_error"]["rmse"].as_f64()?)))
        .collect();
    for (i, v) in variants.iter().enumerate() {
        assert_eq!(v["pareto_cpu"] == true, !dominated(&cpu, i), "{v}");
        assert_eq!(v["pareto_gpu"] == true, !dominated(&gpu, i), "{v}");
    }
    // More samples of the hard edge come closer to the reference than one.
    let rmse_of = |n: &str| num(variants.iter().find(|v| v["name"] == n).unwrap(), "rmse");
    assert!(rmse_of("aa-16x") < rmse_of("aa-none"));
    assert!(rmse_of("aa-4x") < rmse_of("aa-none"));
    assert!(rmse_of("paper") > 5.0 * rmse_of("default"));

    // The files: the same JSON, a table naming every variant, the plot, the pictures.
    let file: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("accuracy.json")).unwrap()).unwrap();
    assert_eq!(file["variants"], report["variants"]);
    let table = std::fs::read_to_string(dir.join("accuracy.md")).unwrap();
    for name in &names {
        assert!(
            table.contains(&format!("| {name}")),
            "{name} not in the table"
        );
    }
    let plot = image::open(dir.join("accuracy.png")).unwrap();
    // Two rows (CPU, GPU) of two 640x480 panels (every variant, near the default), and
    // the legend's 36-pixel strip (`cli/accuracy/plot.rs`).
    assert_eq!((plot.width(), plot.height()), (1280, 2 * 480 + 36));
    let reference = image::open(dir.join("reference.png")).unwrap();
    assert_eq!((reference.width(), reference.height()), (96, 54));
    // Each variant's frame and its error heat map, of the frame's size.
    assert_eq!(file_names(&dir.join("variants")).len(), 2 * names.len());
    for name in &names {
        let map = image::open(dir.join("variants").join(format!("{name}-error.png"))).unwrap();
        assert_eq!((map.width(), map.height()), (96, 54), "{name}");
    }
}

#[test]
fn every_variant_has_an_instruction_count_and_edge_figures() {
    let dir = scratch_dir("cli_accuracy", "counts");
    let args = [&SMALL[..], &["--cpu-only", "--out", s(&dir)]].concat();
    let report = json_of(&toon_with(&args, &[NO_ADAPTER]));
    let variants = report["variants"].as_array().unwrap();
    let count = |name: &str| {
        let v = variants.iter().find(|v| v["name"] == name).unwrap();
        v["spirv_instructions"]
            .as_u64()
            .unwrap_or_else(|| panic!("{name}: no instruction count: {v}"))
    };
    for v in variants {
        assert!(count(v["name"].as_str().unwrap()) > 0, "{v}");
    }
    // The chapter's literal code is other code than the default's; mediump is the f32
    // SPIR-V; the ramp filter is sampler state, not code.
    assert_ne!(count("paper"), count("default"));
    assert_eq!(count("mediump"), count("default"));
    assert_eq!(count("ramp-linear"), count("default"));
    assert!(count("aa-16x") > count("aa-none"));
    // Some interior pixels straddle a dot's edge, not all of them; the anti-aliasing
    // forms' edge errors differ, the display curves' errors elsewhere too.
    let r = &report["reference"];
    let (edge, interior) = (num(r, "halftone_edge_share"), num(r, "interior_share"));
    assert!(edge > 0.0 && edge < interior, "{edge} of {interior}");
    assert_eq!(r["textureless"], false);
    let edge_rmse = |name: &str| {
        let v = variants.iter().find(|v| v["name"] == name).unwrap();
        assert!(v["edge_pixels"]["pixels"].as_u64().unwrap() > 0, "{v}");
        num(&v["edge_pixels"], "rmse")
    };
    assert!(edge_rmse("aa-16x") < edge_rmse("aa-none"));
    // Without the flat maps' detail the reference changes.
    let flat_dir = scratch_dir("cli_accuracy", "textureless");
    let args = [
        &SMALL[..],
        &["--cpu-only", "--textureless", "--out", s(&flat_dir)],
    ]
    .concat();
    let flat = json_of(&toon_with(&args, &[NO_ADAPTER]));
    assert_eq!(flat["reference"]["textureless"], true);
    let a = image::open(dir.join("reference.png")).unwrap().to_rgba8();
    let b = image::open(flat_dir.join("reference.png"))
        .unwrap()
        .to_rgba8();
    let changed = a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
    assert!(changed > 96 * 54 / 10, "{changed} pixels changed");
    let table = std::fs::read_to_string(flat_dir.join("accuracy.md")).unwrap();
    assert!(table.contains("textureless"), "{table}");
    assert!(
        table.contains("| SPIR-V |") && table.contains("edge rmse"),
        "{table}"
    );
}

#[test]
fn cpu_only_runs_without_an_adapter_and_leaves_the_gpu_columns_empty() {
    let dir = scratch_dir("cli_accuracy", "cpu-only");
    let args = [&SMALL[..], &["--cpu-only", "--out", s(&dir)]].concat();
    let report = json_of(&toon_with(&args, &[NO_ADAPTER]));
    for v in report["variants"].as_array().unwrap() {
        assert!(v["gpu_ms"].is_null(), "{v}");
        assert_eq!(v["pareto_gpu"], false);
    }
    assert!(report["gpu_adapter"].is_null());
}

#[test]
fn without_an_adapter_it_refuses_before_writing_anything() {
    let dir = scratch_dir("cli_accuracy", "no-adapter");
    let out = dir.join("out");
    let output = toon_with(&[&SMALL[..], &["--out", s(&out)]].concat(), &[NO_ADAPTER]);
    let err = stderr(&output);
    assert!(!output.status.success());
    assert!(
        err.contains("no GPU adapter") && err.contains("--cpu-only"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    assert!(!out.exists());
}

#[test]
fn bad_arguments_are_refused_with_what_to_give() {
    let dir = scratch_dir("cli_accuracy", "bad");
    let out = dir.join("out");
    for (args, expect) in [
        (vec!["--samples", "0"], "--samples"),
        (
            vec!["--scene", "/no/such/scene.toml"],
            "/no/such/scene.toml",
        ),
        (vec!["--width", "0"], "cannot render at 0x"),
    ] {
        let all = [&["accuracy", "--cpu-only", "--out", s(&out)][..], &args].concat();
        let output = toon(&all);
        let err = stderr(&output);
        assert!(!output.status.success(), "{args:?}");
        assert!(err.contains(expect), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
        assert!(!out.exists(), "{args:?} left files");
    }
}
