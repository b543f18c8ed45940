//! What the command-line tests share: running the built binary and looking at what it
//! wrote.

#![allow(dead_code, reason = "each test binary uses its own subset")]

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The files the default program's two passes give for every target.
pub const SHADER_FILES: [&str; 15] = [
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

/// Runs `toon` with `args` and extra environment variables.
pub fn toon_with(args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_toon"));
    command.args(args);
    for (key, value) in env {
        command.env(key, value);
    }
    command.output().expect("the toon binary runs")
}

/// Runs `toon` with `args` and the variables `removed` taken out of its environment.
pub fn toon_without(args: &[&str], removed: &[&str]) -> Output {
    let mut command = Command::new(env!("CARGO_BIN_EXE_toon"));
    command.args(args);
    for key in removed {
        command.env_remove(key);
    }
    command.output().expect("the toon binary runs")
}

/// Runs `toon` with `args`.
pub fn toon(args: &[&str]) -> Output {
    toon_with(args, &[])
}

/// An empty folder of its own for one test of one suite.
pub fn scratch_dir(suite: &str, label: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join(suite)
        .join(label);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The names of the files in `dir`.
pub fn file_names(dir: &Path) -> BTreeSet<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect()
}

/// What the command printed on stdout.
pub fn stdout(output: &Output) -> String {
    String::from_utf8_lossy(&output.stdout).into_owned()
}

/// What the command printed on stderr.
pub fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// Fails the test with the command's stderr unless it succeeded.
pub fn assert_success(output: &Output) {
    assert!(
        output.status.success(),
        "toon failed ({}):\n{}",
        output.status,
        stderr(output)
    );
}
