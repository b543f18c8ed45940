//! toon-core's modules import one way: each uses only the modules of layers below its
//! own. The layers, bottom first (ARCHITECTURE.md draws the same map):
//!
//! 0. `ir`: the IR builder, its facts and passes; knows nothing of the DSL or the
//!    program.
//! 1. `dsl`: the language, its CPU forms and lanes, lowering into `ir`.
//! 2. `shading` (the technique's functions) and `export` (naga IR to files).
//! 3. `emulate`: the IR interpreter, given what it needs as parameters; `declare`: a
//!    program declared as passes of entry points, built into export's pass modules.
//! 4. `program`: the toon program's entry points, interface and variants.
//! 5. `mesh`, 6. `bind` (a manifest's vertex inputs and uniform blocks filled from a
//!    mesh, a host's frame and parameters), 7. `scene`, 8. `sim`, 9. `accuracy` and
//!    `motion`: the renderer side and the studies made with it.
//!
//! The check reads every source file under `src/` and the `crate::` paths in its code
//! (comments aside), so it also covers test modules. Run it with
//! `cargo test -p toon-core --test layers`.

use std::path::{Path, PathBuf};

/// Each top-level module and its layer.
const LAYERS: &[(&str, u32)] = &[
    ("ir", 0),
    ("dsl", 1),
    ("shading", 2),
    ("export", 2),
    ("emulate", 3),
    ("declare", 3),
    ("program", 4),
    ("mesh", 5),
    ("bind", 6),
    ("scene", 7),
    ("sim", 8),
    ("accuracy", 9),
    ("motion", 9),
];

/// Files at the crate root that belong to no layer: the crate's front page and a
/// test-only helper every layer may use.
const ROOT_FILES: &[&str] = &["lib.rs", "test_rng.rs"];

fn layer(module: &str) -> Option<u32> {
    LAYERS.iter().find(|(m, _)| *m == module).map(|&(_, l)| l)
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("readable source folder") {
        let path = entry.expect("a directory entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The first path segment after `crate::` (or each one in `crate::{a, b::c}`).
fn crate_paths(line: &str) -> Vec<String> {
    let ident = |s: &str| -> String {
        s.trim()
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect()
    };
    let mut found = Vec::new();
    let mut rest = line;
    while let Some(at) = rest.find("crate::") {
        let after = &rest[at + "crate::".len()..];
        // `$crate::` in a macro is the crate too; `toon_crate::` is not.
        let before = rest[..at].chars().next_back();
        let is_path = before.is_none_or(|c| c == '$' || !(c.is_alphanumeric() || c == '_'));
        if is_path {
            if let Some(group) = after.strip_prefix('{') {
                let inner = group.split('}').next().unwrap_or("");
                found.extend(inner.split(',').map(ident).filter(|n| !n.is_empty()));
            } else {
                found.extend(Some(ident(after)).filter(|n| !n.is_empty()));
            }
        }
        rest = after;
    }
    found
}

#[test]
fn no_module_imports_one_above_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    assert!(files.len() > 50, "the source tree is where this test looks");
    let mut violations = Vec::new();
    for file in &files {
        let relative = file.strip_prefix(&src).unwrap();
        let top = relative
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy();
        if ROOT_FILES.contains(&top.as_ref()) {
            continue;
        }
        let module = top.trim_end_matches(".rs");
        let Some(own) = layer(module) else {
            violations.push(format!(
                "{}: module `{module}` has no layer: add it to LAYERS in tests/layers.rs and to ARCHITECTURE.md",
                relative.display()
            ));
            continue;
        };
        let text = std::fs::read_to_string(file).expect("readable source");
        for (number, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            for target in crate_paths(code) {
                if target == module {
                    continue;
                }
                if let Some(theirs) = layer(&target) {
                    if theirs >= own {
                        violations.push(format!(
                            "{}:{}: `{module}` (layer {own}) uses `crate::{target}` (layer {theirs}), which is not below it",
                            relative.display(),
                            number + 1
                        ));
                    }
                }
            }
        }
    }
    assert!(violations.is_empty(), "{}", violations.join("\n"));
}

#[test]
fn the_path_reader_finds_plain_grouped_and_macro_paths() {
    assert_eq!(crate_paths("use crate::dsl::lanes::F32x4;"), ["dsl"]);
    assert_eq!(
        crate_paths("use crate::{ir::Val, program::toon};"),
        ["ir", "program"]
    );
    assert_eq!(crate_paths("$crate::ir::FnBuilder"), ["ir"]);
    assert!(crate_paths("toon_crate::x").is_empty());
}
