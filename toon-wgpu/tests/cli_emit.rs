//! `toon emit` end to end: the built binary, run as a user would run it.

mod common;

use common::*;
use std::collections::BTreeSet;
use std::path::Path;

#[test]
fn emit_writes_the_fifteen_files_and_prints_each_path() {
    let dir = scratch_dir("cli_emit", "all");
    let out = dir.join("shaders");
    let output = toon(&["emit", "--out", out.to_str().unwrap()]);
    assert_success(&output);
    let expected: BTreeSet<String> = SHADER_FILES.iter().map(|s| s.to_string()).collect();
    assert_eq!(file_names(&out), expected);
    let printed: BTreeSet<String> = stdout(&output).lines().map(str::to_owned).collect();
    let paths: BTreeSet<String> = SHADER_FILES
        .iter()
        .map(|f| out.join(f).display().to_string())
        .collect();
    assert_eq!(printed, paths);
}

#[test]
fn emit_twice_writes_identical_bytes() {
    let dir = scratch_dir("cli_emit", "twice");
    let (a, b) = (dir.join("a"), dir.join("b"));
    assert_success(&toon(&["emit", "--out", a.to_str().unwrap()]));
    assert_success(&toon(&["emit", "--out", b.to_str().unwrap()]));
    for name in SHADER_FILES {
        let (x, y) = (
            std::fs::read(a.join(name)).unwrap(),
            std::fs::read(b.join(name)).unwrap(),
        );
        assert!(x == y, "{name} differs between two runs");
    }
}

#[test]
fn targets_can_be_repeated_or_comma_separated() {
    let dir = scratch_dir("cli_emit", "some");
    let output = toon(&[
        "emit",
        "--target",
        "wgsl,glsl-es",
        "--target",
        "spirv",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert_success(&output);
    let expected: BTreeSet<String> = SHADER_FILES
        .iter()
        .filter(|f| !f.ends_with(".metal") && !f.ends_with(".hlsl"))
        .map(|s| s.to_string())
        .collect();
    assert_eq!(file_names(&dir), expected);
}

#[test]
fn emit_leaves_other_files_in_the_folder_alone() {
    let dir = scratch_dir("cli_emit", "keep");
    std::fs::write(dir.join("notes.txt"), b"mine").unwrap();
    assert_success(&toon(&[
        "emit",
        "-t",
        "msl",
        "--out",
        dir.to_str().unwrap(),
    ]));
    assert_eq!(std::fs::read(dir.join("notes.txt")).unwrap(), b"mine");
}

#[test]
fn an_unknown_target_fails_and_lists_the_valid_ones() {
    let dir = scratch_dir("cli_emit", "bogus");
    let output = toon(&["emit", "--target", "bogus", "--out", dir.to_str().unwrap()]);
    assert!(!output.status.success());
    let err = stderr(&output);
    assert!(err.contains("bogus"), "{err}");
    for name in ["wgsl", "glsl-es", "spirv", "msl", "hlsl", "all"] {
        assert!(err.contains(name), "`{name}` missing from:\n{err}");
    }
    assert!(file_names(&dir).is_empty(), "nothing is written");
}

fn assert_unwritable(out: &Path) {
    let output = toon(&["emit", "--out", out.to_str().unwrap()]);
    assert!(
        !output.status.success(),
        "writing to {} succeeded",
        out.display()
    );
    let err = stderr(&output);
    assert!(
        err.contains(&out.display().to_string()),
        "the path is not named:\n{err}"
    );
    assert!(err.contains("--out"), "no advice on what to do:\n{err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn an_out_path_under_a_regular_file_fails_with_the_path_and_no_panic() {
    let dir = scratch_dir("cli_emit", "under-file");
    let file = dir.join("a-file");
    std::fs::write(&file, b"").unwrap();
    assert_unwritable(&file.join("shaders"));
}

#[test]
fn a_read_only_out_folder_fails_with_the_path_and_no_panic() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch_dir("cli_emit", "read-only");
    let out = dir.join("locked");
    std::fs::create_dir(&out).unwrap();
    std::fs::set_permissions(&out, std::fs::Permissions::from_mode(0o555)).unwrap();
    // A privileged user (root in a container) may write anyway: nothing to test then.
    let privileged = std::fs::write(out.join("probe"), b"").is_ok();
    if !privileged {
        assert_unwritable(&out);
    }
    std::fs::set_permissions(&out, std::fs::Permissions::from_mode(0o755)).unwrap();
}

#[test]
fn glsl_options_reach_the_files_and_the_manifest() {
    let dir = scratch_dir("cli_emit", "glsl-options");
    assert_success(&toon(&[
        "emit",
        "-t",
        "glsl-es",
        "--glsl-precision",
        "mediump",
        "--glsl-flavor",
        "webgl2",
        "--glsl-no-y-flip",
        "--out",
        dir.to_str().unwrap(),
    ]));
    let frag = std::fs::read_to_string(dir.join("toon.frag")).unwrap();
    assert!(frag.contains("precision mediump float;"), "{frag}");
    let vert = std::fs::read_to_string(dir.join("toon.vert")).unwrap();
    assert!(!vert.contains("-gl_Position.y"), "{vert}");
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("interface.json")).unwrap())
            .unwrap();
    assert_eq!(
        manifest["glsl"],
        serde_json::json!({"flavor": "webgl2", "fragment_precision": "mediump",
                           "y_flip": false, "front_face": "ccw"})
    );
}

#[test]
fn an_unknown_glsl_precision_lists_the_valid_ones() {
    let dir = scratch_dir("cli_emit", "lowp");
    let output = toon(&[
        "emit",
        "--glsl-precision",
        "lowp",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(!output.status.success());
    let err = stderr(&output);
    assert!(
        err.contains("lowp") && err.contains("highp") && err.contains("mediump"),
        "{err}"
    );
    assert!(file_names(&dir).is_empty(), "nothing written");
}
