//! The external validators the target tests run (glslang, SPIRV-Tools, the WebGL 2 link
//! in Chromium), and the option sets the GLSL ES files are written with.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use toon_core::export::{EmitOptions, GlslFlavor, GlslOptions, Precision};

/// A fresh, empty folder for one test's files under the test target's scratch space.
pub fn scratch_dir(base: &Path, label: &str) -> PathBuf {
    let dir = base.join(label);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a scratch folder can be made");
    dir
}

/// Runs an external tool in `dir`; a missing tool fails the test with what to do.
pub fn run_tool(tool: &str, args: &[&str], dir: &Path) -> Output {
    Command::new(tool)
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap_or_else(|e| {
            panic!(
                "cannot run `{tool}` ({e}); run scripts/test, which installs it \
                 (Debian packages glslang-tools, spirv-tools, nodejs and chromium)"
            )
        })
}

/// Fails with the tool's output unless it succeeded.
pub fn assert_tool_ok(output: &Output, what: &str) {
    assert!(
        output.status.success(),
        "{what} failed ({}):\n{}{}",
        output.status,
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
}

/// Every combination of the GLSL ES options (precision, flavour, Y flip), labelled.
pub fn glsl_option_sets() -> Vec<(String, EmitOptions)> {
    let mut sets = Vec::new();
    for precision in [Precision::Highp, Precision::Mediump] {
        for flavor in [GlslFlavor::Gles, GlslFlavor::Webgl2] {
            for y_flip in [true, false] {
                let label = format!(
                    "{precision}-{flavor}-{}",
                    if y_flip { "flip" } else { "noflip" }
                );
                let glsl = GlslOptions {
                    precision,
                    flavor,
                    y_flip,
                };
                sets.push((label, EmitOptions { glsl }));
            }
        }
    }
    sets
}

/// The folder of the browser checks (`link.mjs`, `render.mjs`), with their npm packages.
pub fn three_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("three")
}

/// Compiles and links every GLSL ES file set in `dirs` (folders `emit` wrote) in WebGL 2
/// in headless Chromium, on ANGLE's `angle` back end (`gl-egl` or `swiftshader`), and
/// checks that every name their manifests give binds; the report has a line per pass.
pub fn link_in_webgl2(angle: &str, dirs: &[PathBuf]) -> String {
    let run = Command::new("node")
        .arg(three_dir().join("link.mjs"))
        .args(["--angle", angle])
        .args(dirs)
        .output()
        .expect("node runs (scripts/test installs nodejs, and `npm ci` in tests/three)");
    let report = String::from_utf8_lossy(&run.stdout).into_owned();
    assert!(
        run.status.success(),
        "WebGL 2 link on {angle}:\n{report}{}",
        String::from_utf8_lossy(&run.stderr)
    );
    report
}
