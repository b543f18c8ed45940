//! Every emitted text of a program through its target's own checker, for the tests
//! of toon's targets, names and user programs (`targets.rs`, `names.rs`,
//! `reserved_names.rs`, `user_programs.rs`): GLSL ES through `glslangValidator` (each
//! stage and linked, for every option set) and WebGL 2 in Chromium (`tests/three/
//! link.mjs`), SPIR-V through `spirv-val`, WGSL back through naga, HLSL through
//! glslang's HLSL front end, and MSL, which has no compiler here, checked for reserved
//! words where a name is declared. A missing tool fails the test: these tests exist to
//! run the checkers.

#![allow(dead_code)] // each test file uses its part

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use toon_core::export::interface::Interface;
use toon_core::export::{
    emit_with, write_files, EmitOptions, GlslFlavor, GlslOptions, PassModule, Precision, Target,
};
use toon_core::naga;

/// A fresh folder under the target directory for files an external tool reads.
pub fn scratch_dir(label: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("programs")
        .join(label);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Runs an external checker; a missing tool fails the test with what to do.
pub fn run_tool(tool: &str, args: &[&str], dir: &Path) -> std::process::Output {
    Command::new(tool)
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap_or_else(|e| {
            panic!(
                "cannot run `{tool}` ({e}); run scripts/test, which installs it \
                 (Debian packages glslang-tools, spirv-tools, chromium, nodejs)"
            )
        })
}

pub fn assert_tool_ok(output: &std::process::Output, what: &str) {
    assert!(
        output.status.success(),
        "{what} failed ({}):\n{}{}",
        output.status,
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
}

/// Every combination of the GLSL ES options, with a label.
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

/// The files of `passes` for every target, written into a fresh folder.
pub fn write_program(
    label: &str,
    passes: &[PassModule],
    options: &EmitOptions,
) -> (PathBuf, BTreeMap<String, Vec<u8>>) {
    let dir = scratch_dir(label);
    let files = emit_with(passes, &Target::all(), options)
        .unwrap_or_else(|e| panic!("{label}: export failed: {e}"));
    write_files(&files, &dir).unwrap();
    let by_name = files.into_iter().map(|f| (f.name, f.contents)).collect();
    (dir, by_name)
}

pub fn text(files: &BTreeMap<String, Vec<u8>>, name: &str) -> String {
    String::from_utf8(files[name].clone()).unwrap_or_else(|_| panic!("`{name}` is not UTF-8"))
}

pub fn manifest(files: &BTreeMap<String, Vec<u8>>) -> Interface {
    serde_json::from_str(&text(files, "interface.json")).expect("interface.json reads back")
}

/// Checks every file of `passes` with its target's checker, for every GLSL option set,
/// and returns the folders of the GLSL sets (for [`assert_links_in_webgl2`]).
pub fn check_every_target(label: &str, passes: &[PassModule]) -> Vec<PathBuf> {
    let mut glsl_dirs = Vec::new();
    for (set, options) in glsl_option_sets() {
        let (dir, files) = write_program(&format!("{label}-{set}"), passes, &options);
        for pass in passes {
            let vert = format!("{}.vert", pass.name);
            let frag = format!("{}.frag", pass.name);
            for file in [&vert, &frag] {
                let out = run_tool("glslangValidator", &[file.as_str()], &dir);
                assert_tool_ok(&out, &format!("{label} {set}: glslangValidator {file}"));
            }
            let out = run_tool("glslangValidator", &["-l", &vert, &frag], &dir);
            assert_tool_ok(&out, &format!("{label} {set}: glslangValidator -l"));
        }
        assert_manifest_names_ascii(&manifest(&files), &format!("{label} {set}"));
        glsl_dirs.push(dir);
    }
    // The other targets do not depend on the GLSL options.
    let (dir, files) = write_program(&format!("{label}-targets"), passes, &EmitOptions::default());
    let iface = manifest(&files);
    for pass in passes {
        for stage in ["vert", "frag"] {
            let file = format!("{}.{stage}.spv", pass.name);
            let out = run_tool("spirv-val", &["--target-env", "vulkan1.0", &file], &dir);
            assert_tool_ok(&out, &format!("{label}: spirv-val {file}"));
        }
        let wgsl = text(&files, &format!("{}.wgsl", pass.name));
        let module = naga::front::wgsl::parse_str(&wgsl)
            .unwrap_or_else(|e| panic!("{label}: WGSL re-parse: {}", e.emit_to_string(&wgsl)));
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::default(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{label}: WGSL re-validation: {e:?}"));

        let hlsl = format!("{}.hlsl", pass.name);
        let entry = &iface.passes[&pass.name].entry_points.hlsl;
        for (stage, name) in [("vert", &entry.vertex), ("frag", &entry.fragment)] {
            // -D: HLSL input; -S: the stage; -e: the entry point interface.json names;
            // -V: glslang checks HLSL only while compiling it to SPIR-V (into `-o`).
            let spv = format!("{hlsl}.{stage}.spv");
            let out = run_tool(
                "glslangValidator",
                &["-V", "-D", "-S", stage, "-e", name, "-o", &spv, &hlsl],
                &dir,
            );
            assert_tool_ok(
                &out,
                &format!("{label}: glslangValidator -D -S {stage} {hlsl}"),
            );
        }
        let msl = text(&files, &format!("{}.metal", pass.name));
        let declared = msl_reserved_declarations(&msl);
        assert!(
            declared.is_empty(),
            "{label}: {}.metal declares reserved words {declared:?}:\n{msl}",
            pass.name
        );
    }
    glsl_dirs
}

/// Every GLSL name of the manifest is ASCII (a host's binding API, and GLSL ES, take
/// no other).
fn assert_manifest_names_ascii(iface: &Interface, label: &str) {
    let json = serde_json::to_value(iface).unwrap();
    fn visit(value: &serde_json::Value, key: &str, label: &str) {
        match value {
            serde_json::Value::Object(map) => {
                for (k, v) in map {
                    visit(v, k, label);
                }
            }
            serde_json::Value::Array(items) => items.iter().for_each(|v| visit(v, key, label)),
            serde_json::Value::String(s)
                if key.contains("glsl") || key == "vertex" || key == "fragment" =>
            {
                assert!(
                    s.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_'),
                    "{label}: GLSL name `{s}` is not an ASCII identifier"
                );
            }
            _ => {}
        }
    }
    for pass in json["passes"].as_object().unwrap().values() {
        for key in [
            "vertex_attributes",
            "varyings",
            "fragment_outputs",
            "uniform_blocks",
            "textures",
        ] {
            for item in pass[key].as_array().unwrap() {
                visit(&item["glsl_name"], "glsl_name", label);
            }
        }
    }
}

/// Links every GLSL ES set in `dirs` in WebGL 2 in headless Chromium, on both of
/// ANGLE's back ends, and binds every name interface.json gives (`tests/three/
/// link.mjs`; `npm ci --prefix tests/three` installs its one dependency).
pub fn assert_links_in_webgl2(dirs: &[PathBuf]) {
    let three = Path::new(env!("CARGO_MANIFEST_DIR")).join("three");
    assert!(
        three.join("node_modules").exists(),
        "run `npm ci --prefix tests/three` first (scripts/test does)"
    );
    for angle in ["gl-egl", "swiftshader"] {
        let mut args = vec![
            three.join("link.mjs").to_str().unwrap().to_owned(),
            "--angle".to_owned(),
            angle.to_owned(),
        ];
        args.extend(dirs.iter().map(|d| d.to_str().unwrap().to_owned()));
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let run = run_tool("node", &args, &three);
        assert_tool_ok(&run, &format!("WebGL 2 link on {angle}"));
    }
}

/// The reserved words the MSL text declares as names: a word of naga's MSL list or
/// C++14's keywords right after a type (an identifier that is not a statement keyword)
/// and before what ends a declarator (`;` `=` `,` `)` `[` `(` `{`). naga writes
/// keywords itself in other positions (`return float4(..)`, `metal::float4`,
/// `[[buffer(0)]]`), which this does not count; a name naga failed to rename would be
/// declared somewhere, which it does.
pub fn msl_reserved_declarations(msl: &str) -> Vec<String> {
    let reserved = msl_reserved();
    let tokens = tokens(msl);
    let not_types = [
        "return",
        "else",
        "case",
        "namespace",
        "using",
        "goto",
        "throw",
        "new",
        "delete",
        "sizeof",
        "not",
        "and",
        "or",
    ];
    let mut found = Vec::new();
    for w in tokens.windows(3) {
        let [prev, word, next] = [w[0], w[1], w[2]];
        let prev_is_type = prev.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
            && !not_types.contains(&prev);
        if prev_is_type
            && reserved.contains(&word)
            && [";", "=", ",", ")", "[", "(", "{"].contains(&next)
        {
            found.push(format!("{prev} {word}{next}"));
        }
    }
    found
}

/// Identifiers and single punctuation characters of a C-like text, without comments
/// and preprocessor lines.
fn tokens(text: &str) -> Vec<&str> {
    let mut out = Vec::new();
    for line in text.lines() {
        let line = line.split("//").next().unwrap();
        if line.trim_start().starts_with('#') {
            continue;
        }
        let mut rest = line;
        while let Some(c) = rest.chars().next() {
            let len = if c.is_ascii_alphanumeric() || c == '_' {
                rest.find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                    .unwrap_or(rest.len())
            } else {
                c.len_utf8()
            };
            let (token, tail) = rest.split_at(len);
            if !token.trim().is_empty() {
                out.push(token);
            }
            rest = tail;
        }
    }
    out
}

/// naga's MSL reserved words (naga 30 `src/back/msl/keywords.rs`, `RESERVED`, read
/// from the source this build compiles, as naga does not export it) and C++14's
/// keywords (ISO/IEC 14882:2014 section 2.12, table 4, and the alternative tokens of
/// table 5), which the naga list includes; both written out here would be copies.
pub fn msl_reserved() -> Vec<&'static str> {
    static WORDS: std::sync::OnceLock<Vec<&'static str>> = std::sync::OnceLock::new();
    WORDS
        .get_or_init(|| {
            let mut words = naga_list("back/msl/keywords.rs", "const RESERVED: &[&str] = &[");
            words.extend(CPP14_KEYWORDS);
            words
        })
        .clone()
}

/// C++14's keywords and alternative tokens (ISO/IEC 14882:2014, 2.12 table 4 and
/// 2.6 table 5), copied by hand: naga's MSL list carries them but names no version.
pub const CPP14_KEYWORDS: &[&str] = &[
    "alignas",
    "alignof",
    "asm",
    "auto",
    "bool",
    "break",
    "case",
    "catch",
    "char",
    "char16_t",
    "char32_t",
    "class",
    "const",
    "constexpr",
    "const_cast",
    "continue",
    "decltype",
    "default",
    "delete",
    "do",
    "double",
    "dynamic_cast",
    "else",
    "enum",
    "explicit",
    "export",
    "extern",
    "false",
    "float",
    "for",
    "friend",
    "goto",
    "if",
    "inline",
    "int",
    "long",
    "mutable",
    "namespace",
    "new",
    "noexcept",
    "nullptr",
    "operator",
    "private",
    "protected",
    "public",
    "register",
    "reinterpret_cast",
    "return",
    "short",
    "signed",
    "sizeof",
    "static",
    "static_assert",
    "static_cast",
    "struct",
    "switch",
    "template",
    "this",
    "thread_local",
    "throw",
    "true",
    "try",
    "typedef",
    "typeid",
    "typename",
    "union",
    "unsigned",
    "using",
    "virtual",
    "void",
    "volatile",
    "wchar_t",
    "while",
    "and",
    "and_eq",
    "bitand",
    "bitor",
    "compl",
    "not",
    "not_eq",
    "or",
    "or_eq",
    "xor",
    "xor_eq",
];

/// The string literals of the array that starts with `start` in naga's source file
/// `file` (the registry's copy of the version Cargo.lock holds; the test fails
/// without it). Constants in the array (naga's helper names) are left out: they are
/// not words a Rust name can be.
pub fn naga_list(file: &str, start: &str) -> Vec<&'static str> {
    let source = naga_source("naga", file);
    let list = source
        .split(start)
        .nth(1)
        .and_then(|rest| rest.split("\n];").next())
        .unwrap_or_else(|| panic!("naga's {file} has no `{start}`"));
    let mut words: Vec<&'static str> = Vec::new();
    for line in list.lines().map(str::trim) {
        if let Some(word) = line.strip_prefix('"').and_then(|l| l.strip_suffix("\",")) {
            let word: &'static str = Box::leak(word.to_owned().into_boxed_str());
            if !words.contains(&word) {
                words.push(word);
            }
        }
    }
    words
}

/// A file of `package`'s source as this build compiles it.
pub fn naga_source(package: &str, file: &str) -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let lock = std::fs::read_to_string(root.join("Cargo.lock")).unwrap();
    let version = lock
        .split("[[package]]")
        .find(|p| p.contains(&format!("\nname = \"{package}\"\n")))
        .and_then(|p| p.split("version = \"").nth(1))
        .and_then(|v| v.split('"').next())
        .unwrap_or_else(|| panic!("Cargo.lock lists {package}"));
    let home = std::env::var_os("CARGO_HOME")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(std::env::var_os("HOME").unwrap()).join(".cargo"));
    let registry = home.join("registry/src");
    for dir in std::fs::read_dir(&registry)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", registry.display()))
        .flatten()
    {
        let path = dir.path().join(format!("{package}-{version}/src/{file}"));
        if let Ok(text) = std::fs::read_to_string(&path) {
            return text;
        }
    }
    panic!(
        "{package} {version}'s source is not under {}",
        registry.display()
    )
}
