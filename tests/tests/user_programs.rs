//! Two programs that are not toon's (`toon_tests::user_programs`: Gooch with a rim over a
//! textured albedo, and an anime toon material with a glaze pass), declared through
//! the public API with names from the targets' reserved lists:
//! - every file `emit` writes passes its target's own checker (`common`), and the GLSL
//!   ES sets link in WebGL 2 in Chromium with every name the manifest gives bound;
//! - `interface.json` holds everything the source declared, compared field by field
//!   with the Rust declarations themselves (the derives' `MEMBERS`, the types'
//!   `Default`, the passes' state).

use std::path::Path;

use toon_core::declare::Program;
use toon_core::export::interface::PassInterface;
use toon_core::export::EmitOptions;
use toon_core::ir::{MemberInfo, ShaderStruct, UniformBlock};
use toon_tests::user_programs::{anime, gooch};

mod common;

fn programs() -> Vec<Program> {
    vec![gooch::program(), anime::program()]
}

#[test]
fn every_target_of_each_user_program_passes_its_checker_and_links_in_webgl2() {
    let mut dirs = Vec::new();
    for program in programs() {
        let passes = program.build().expect("the program builds");
        dirs.extend(common::check_every_target(program.name(), &passes));
    }
    common::assert_links_in_webgl2(&dirs);
}

/// The manifest of `program` emitted with the default options.
fn manifest_of(program: &Program, label: &str) -> toon_core::export::Interface {
    let passes = program.build().expect("the program builds");
    let (_, files) = common::write_program(label, &passes, &EmitOptions::default());
    common::manifest(&files)
}

/// A Rust struct declared to the DSL, as the manifest must describe it: its members'
/// declarations and, where it has a `Default`, that value's bytes.
struct Declared {
    name: &'static str,
    members: &'static [MemberInfo],
    default_bytes: Option<Vec<u8>>,
}

fn uniform<T: ShaderStruct + UniformBlock + Default>() -> Declared {
    Declared {
        name: T::NAME,
        members: T::MEMBERS,
        default_bytes: Some(T::default().to_bytes()),
    }
}

fn no_default<T: ShaderStruct>() -> Declared {
    Declared {
        name: T::NAME,
        members: T::MEMBERS,
        default_bytes: None,
    }
}

/// The f32 components at `offset` of `bytes`, `n` of them `stride` bytes apart in runs
/// of `run` (a matrix's columns), as the manifest writes them.
fn floats(bytes: &[u8], offset: u32, ty: &str) -> Vec<f64> {
    let (count, run, stride) = match ty {
        "f32" => (1, 1, 4),
        "vec2<f32>" => (2, 2, 8),
        "vec3<f32>" => (3, 3, 12),
        "vec4<f32>" => (4, 4, 16),
        "mat3x3<f32>" => (9, 3, 16),
        "mat4x4<f32>" => (16, 4, 16),
        other => panic!("no float layout for {other}"),
    };
    (0..count)
        .map(|i| {
            let at = offset as usize + (i / run) * stride + (i % run) * 4;
            let word = f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
            // The manifest writes the shortest decimal that reads back as this f32.
            word.to_string().parse::<f64>().unwrap()
        })
        .collect()
}

/// Every member of every uniform block of `pass`, and every vertex attribute, against
/// the Rust declarations of their types.
fn check_structs(label: &str, pass: &PassInterface, io: &[Declared], blocks: &[Declared]) {
    for attribute in &pass.vertex_attributes {
        let member = io
            .iter()
            .flat_map(|d| d.members.iter())
            .find(|m| m.name == attribute.name)
            .unwrap_or_else(|| panic!("{label}: attribute `{}` is declared", attribute.name));
        assert_eq!(
            attribute.semantic.as_deref(),
            member.semantic.map(|s| s.name()),
            "{label}: the semantic of attribute `{}`",
            attribute.name
        );
        assert!(
            attribute.semantic.is_some(),
            "{label}: every attribute here has one"
        );
    }
    for block in &pass.uniform_blocks {
        let declared = blocks
            .iter()
            .find(|d| d.name == block.type_name)
            .unwrap_or_else(|| panic!("{label}: block type `{}` is declared", block.type_name));
        // Every declared member is there (the full blocks are never cut down here).
        assert_eq!(
            block
                .members
                .iter()
                .map(|m| m.name.as_str())
                .collect::<Vec<_>>(),
            declared.members.iter().map(|m| m.name).collect::<Vec<_>>(),
            "{label}: the members of `{}`",
            block.type_name
        );
        for (member, info) in block.members.iter().zip(declared.members) {
            let what = format!("{label}: `{}.{}`", block.type_name, member.name);
            assert_eq!(member.ty, info.wgsl, "{what}: type");
            assert_eq!(
                member.semantic.as_deref(),
                info.semantic.map(|s| s.name()),
                "{what}: semantic"
            );
            let range = member.range.map(|r| (r.min, r.max, r.nan, r.wrap));
            let declared_range = info.range.map(|r| (r.lo, r.hi, r.if_nan, r.wrap));
            assert_eq!(range, declared_range, "{what}: range");
            let color = member.color_space.as_deref();
            let declared_color = info.color.map(|c| match c {
                toon_core::dsl::texture::ColorSpace::Linear => "linear",
                toon_core::dsl::texture::ColorSpace::Srgb => "srgb",
            });
            assert_eq!(color, declared_color, "{what}: colour space");
            let default = member
                .default
                .as_ref()
                .map(|d| d.iter().map(|n| n.as_f64().unwrap()).collect::<Vec<_>>());
            let declared_default = declared
                .default_bytes
                .as_ref()
                .map(|bytes| floats(bytes, member.offset, &member.ty));
            assert_eq!(default, declared_default, "{what}: default");
        }
    }
}

#[test]
fn the_gooch_manifest_holds_every_declaration() {
    let program = gooch::program();
    let manifest = manifest_of(&program, "gooch-manifest");
    assert_eq!(manifest.passes.keys().collect::<Vec<_>>(), ["gooch"]);
    let pass = &manifest.passes["gooch"];
    check_structs(
        "gooch",
        pass,
        &[no_default::<gooch::GoochVertex>()],
        &[no_default::<gooch::GoochScene>(), uniform::<gooch::Gooch>()],
    );
    // The texture's and the sampler's attributes: `color_space = srgb`; `filter =
    // linear, address = repeat`.
    assert_eq!(pass.textures.len(), 1);
    assert_eq!(pass.textures[0].name, "texture");
    assert_eq!(pass.textures[0].color_space.as_deref(), Some("srgb"));
    assert_eq!(pass.textures[0].sampler.as_deref(), Some("sampler"));
    let state = pass.samplers[0].state.as_ref().expect("declared");
    assert_eq!(
        (
            state.filter.as_str(),
            state.address_u.as_str(),
            state.address_v.as_str()
        ),
        ("linear", "repeat", "repeat")
    );
    // The pass's state as declared (`cull(CullFace::None)`, the rest the defaults).
    let declared = program.passes()[0].pipeline_state(0);
    assert_eq!(pass.pipeline.as_ref(), Some(&declared));
    assert_eq!(
        serde_json::to_value(&pass.pipeline).unwrap(),
        serde_json::json!({"order": 0, "cull": "none", "depth_compare": "less", "depth_write": true,
            "color_format": "rgba8unorm", "color_encoding": "display"})
    );
}

#[test]
fn the_anime_manifest_holds_every_declaration_of_both_passes() {
    let program = anime::program();
    let manifest = manifest_of(&program, "anime-manifest");
    assert_eq!(
        manifest.passes.keys().collect::<Vec<_>>(),
        ["base", "glaze"]
    );
    for (order, declared) in program.passes().iter().enumerate() {
        let pass = &manifest.passes[declared.name()];
        check_structs(
            declared.name(),
            pass,
            &[no_default::<anime::AnimeVertex>()],
            &[no_default::<anime::AnimeScene>(), uniform::<anime::Anime>()],
        );
        assert_eq!(
            pass.pipeline.as_ref(),
            Some(&declared.pipeline_state(order as u32)),
            "{}: pipeline",
            declared.name()
        );
    }
    let base = &manifest.passes["base"];
    assert_eq!(base.textures[0].name, "matcap");
    assert_eq!(base.textures[0].color_space.as_deref(), Some("srgb"));
    let state = base.samplers[0].state.as_ref().expect("declared");
    assert_eq!(
        (
            state.filter.as_str(),
            state.address_u.as_str(),
            state.address_v.as_str()
        ),
        ("linear", "clamp-to-edge", "clamp-to-edge")
    );
    // The glaze is a second pass that is not an outline: over the base, blended.
    assert_eq!(
        serde_json::to_value(&manifest.passes["glaze"].pipeline).unwrap(),
        serde_json::json!({"order": 1, "cull": "back", "depth_compare": "less-equal",
            "depth_write": false, "color_format": "rgba8unorm", "color_encoding": "display",
            "blend": "alpha"})
    );
    assert!(manifest.passes["glaze"].textures.is_empty());
}

/// README's "Your own program" is the user crate's `paint.rs` (which
/// `scripts/check-user-crate` builds and tests against the packaged crates): every line
/// of the README's block but the last two (the calls) is in the file, in order.
#[test]
fn the_readmes_program_is_the_one_the_user_crate_compiles() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let section = &readme[readme.find("### Your own program").expect("the section")..];
    let start = section.find("```rust\n").expect("a Rust block") + "```rust\n".len();
    let block = &section[start..start + section[start..].find("```").unwrap()];
    let file =
        std::fs::read_to_string(root.join("tests/fixtures/user-crate/src/paint.rs")).unwrap();
    let mut rest = file.as_str();
    let lines: Vec<&str> = block.lines().collect();
    let calls = lines
        .iter()
        .position(|l| l.starts_with("// Every target"))
        .expect("the calls");
    for line in lines[..calls]
        .iter()
        .filter(|l| !l.trim().is_empty() && !l.starts_with("use "))
    {
        let at = rest
            .find(line)
            .unwrap_or_else(|| panic!("README's line `{line}` is not in paint.rs (in order)"));
        rest = &rest[at + line.len()..];
    }
}
