//! `toon emit` end to end: the built binary, run as a user would run it.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The files the default program's two passes give for every target.
const ALL_FILES: [&str; 15] = [
    "interface.json",
    "outline.frag",
    "outline.frag.spv",
    "outline.hlsl",
    "outline.metal",
    "outline.vert",
    "outline.vert.spv",
    "outline.wgsl",
    "toon.frag",
    "toon.frag.spv",
    "toon.hlsl",
    "toon.metal",
    "toon.vert",
    "toon.vert.spv",
    "toon.wgsl",
];

fn toon(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_toon"))
        .args(args)
        .output()
        .expect("the toon binary runs")
}

fn scratch_dir(label: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("cli_emit")
        .join(label);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn file_names(dir: &Path) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect()
}

fn stdout(output: &Output) -> String {
    String::from_utf8_lossy(&output.stdout).into_owned()
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

fn assert_success(output: &Output) {
    assert!(
        output.status.success(),
        "toon emit failed ({}):\n{}",
        output.status,
        stderr(output)
    );
}

#[test]
fn emit_writes_the_fifteen_files_and_prints_each_path() {
    let dir = scratch_dir("all");
    let out = dir.join("shaders");
    let output = toon(&["emit", "--out", out.to_str().unwrap()]);
    assert_success(&output);
    let expected: BTreeSet<String> = ALL_FILES.iter().map(|s| s.to_string()).collect();
    assert_eq!(file_names(&out), expected);
    let printed: BTreeSet<String> = stdout(&output).lines().map(str::to_owned).collect();
    let paths: BTreeSet<String> = ALL_FILES
        .iter()
        .map(|f| out.join(f).display().to_string())
        .collect();
    assert_eq!(printed, paths);
}

#[test]
fn emit_twice_writes_identical_bytes() {
    let dir = scratch_dir("twice");
    let (a, b) = (dir.join("a"), dir.join("b"));
    assert_success(&toon(&["emit", "--out", a.to_str().unwrap()]));
    assert_success(&toon(&["emit", "--out", b.to_str().unwrap()]));
    for name in ALL_FILES {
        let (x, y) = (
            std::fs::read(a.join(name)).unwrap(),
            std::fs::read(b.join(name)).unwrap(),
        );
        assert!(x == y, "{name} differs between two runs");
    }
}

#[test]
fn targets_can_be_repeated_or_comma_separated() {
    let dir = scratch_dir("some");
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
    let expected: BTreeSet<String> = ALL_FILES
        .iter()
        .filter(|f| !f.ends_with(".metal") && !f.ends_with(".hlsl"))
        .map(|s| s.to_string())
        .collect();
    assert_eq!(file_names(&dir), expected);
}

#[test]
fn emit_leaves_other_files_in_the_folder_alone() {
    let dir = scratch_dir("keep");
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
    let dir = scratch_dir("bogus");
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
    let dir = scratch_dir("under-file");
    let file = dir.join("a-file");
    std::fs::write(&file, b"").unwrap();
    assert_unwritable(&file.join("shaders"));
}

#[test]
fn a_read_only_out_folder_fails_with_the_path_and_no_panic() {
    use std::os::unix::fs::PermissionsExt;
    let dir = scratch_dir("read-only");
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
