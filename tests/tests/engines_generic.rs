//! The engine packages bind any program from its manifest: none of their sources names
//! toon's own program. The names are taken from toon's declaration itself (its struct
//! types, their members, its textures and samplers, over the effect sets that between
//! them use every member), so a member added to toon's program is covered without
//! editing this test. A name found as a whole word in an engine's source, comments
//! included, fails the test with the file and line.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use toon_core::program::effects::Effects;
use toon_core::program::numerics::Numerics;

/// Words of toon's program that are also what any program calls these things, or what
/// the engines' own APIs call them; naming them says nothing about toon's program.
const GENERIC: &[&str] = &[
    "position",
    "normal",
    "uv",
    "model",
    "viewport",
    "camera_position",
    "clip",
    "coverage",
    "screen",
    "world_position",
    // toon's uniform parameters are named `scene` and `material`, and its block type
    // `Material`: every engine has scenes and materials (Bevy's trait is `Material`).
    "scene",
    "material",
    "Material",
];

/// Every struct type, member, texture and sampler name of toon's program.
fn toon_names() -> BTreeSet<String> {
    let sets = [
        Effects::ALL,
        Effects::ALL | Effects::OBJECT | Effects::PIXELS | Effects::DEPTH_OFFSET,
        Effects::ALL | Effects::THIN_FADE,
    ];
    let mut names = BTreeSet::new();
    for effects in sets {
        let program = toon_core::program::declaration(effects, Numerics::default());
        for pass in program.build().expect("toon's program builds") {
            for (type_name, decl) in &pass.host.structs {
                names.insert(type_name.clone());
                names.extend(decl.members.iter().map(|m| m.name.clone()));
            }
            for (_, global) in pass.module.global_variables.iter() {
                names.extend(global.name.clone());
            }
            for (_, ty) in pass.module.types.iter() {
                if let toon_core::naga::TypeInner::Struct { members, .. } = &ty.inner {
                    names.extend(ty.name.clone());
                    names.extend(members.iter().filter_map(|m| m.name.clone()));
                }
            }
        }
    }
    names.retain(|n| !GENERIC.contains(&n.as_str()));
    names
}

/// The engine sources: the three.js module, the GLES host example and the Bevy plugin.
fn engine_sources() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut files = vec![
        root.join("toon-wgpu/src/cli/export/toon-three.js"),
        root.join("toon-wgpu/examples/gles_host.rs"),
    ];
    for dir in ["toon-wgpu/examples/gles_host", "engines/bevy/src"] {
        let mut stack = vec![root.join(dir)];
        while let Some(dir) = stack.pop() {
            for entry in
                std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            {
                let path = entry.expect("a folder entry").path();
                if path.is_dir() {
                    stack.push(path);
                } else if path
                    .extension()
                    .is_some_and(|e| e == "rs" || e == "js" || e == "wgsl")
                {
                    files.push(path);
                }
            }
        }
    }
    files.sort();
    files
}

/// The whole words of `line` (identifier characters: letters, digits, `_`).
fn words(line: &str) -> impl Iterator<Item = &str> {
    line.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .filter(|w| !w.is_empty())
}

#[test]
fn no_engine_source_names_toons_program() {
    let names = toon_names();
    // The list really holds toon's program: a renamed or emptied declaration would
    // make the search vacuous.
    for expected in [
        "SceneUniforms",
        "view_proj",
        "light_direction",
        "outline_scale",
        "light_ramp",
    ] {
        assert!(
            names.contains(expected),
            "toon's names lack `{expected}`: {names:?}"
        );
    }
    let mut found = Vec::new();
    let files = engine_sources();
    assert!(files.len() >= 4, "too few engine sources found: {files:?}");
    for file in &files {
        let text =
            std::fs::read_to_string(file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        for (number, line) in text.lines().enumerate() {
            for word in words(line).filter(|w| names.contains(*w)) {
                found.push(format!("{}:{}: `{word}`", file.display(), number + 1));
            }
        }
    }
    assert!(
        found.is_empty(),
        "the engine packages must bind programs from their manifests, by semantic and \
         member name, without naming toon's program; found:\n{}",
        found.join("\n")
    );
}
