//! Every target through the strictest checker available here: GLSL ES through
//! `glslangValidator` (each stage, then both linked), SPIR-V through `spirv-val`, WGSL
//! back through naga. MSL and HLSL have no compiler on these machines (no Metal, no
//! DXC), so they are pinned by insta snapshots and by a structural check that every
//! resource of the manifest sits in its documented slot.
//!
//! The tests run on every program in `programs()`: the hand-written fixture, which
//! covers interface features the default program does not use (an integer attribute, a
//! flat varying, two textures sharing a sampler), the default program itself, and two
//! variants that hold every option beyond the chapter (`option_variants()`). A
//! snapshot that changes on purpose is accepted with `cargo insta review`, or by
//! rerunning with `INSTA_UPDATE=always` and reading the diff.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use toon_core::export::interface::{Interface, PassInterface, StageNames};
use toon_core::export::CullFace;
use toon_core::export::{
    emit, emit_with, write_files, EmitOptions, ExportError, GlslFlavor, GlslOptions, PassModule,
    Precision, Target,
};
use toon_core::naga;
use toon_tests::fixtures::fixture_passes;

mod common;

use common::{
    assert_tool_ok, glsl_option_sets, manifest, run_tool, scratch_dir, text,
    write_program as write_program_with,
};

/// The program these tests export besides the fixture: the one `toon emit` writes.
fn passes_under_test() -> Vec<PassModule> {
    toon_core::program::default_program().expect("the default program builds")
}

/// The program variants with every option beyond the chapter (`Effects::options`):
/// object-anchored dots with all the outline's options, and round screen dots with an
/// outline in pixels.
fn option_variants() -> Vec<(&'static str, Vec<PassModule>)> {
    use toon_core::program::effects::Effects;
    let object = Effects::ALL
        | Effects::OBJECT
        | Effects::PIXELS
        | Effects::DEPTH_OFFSET
        | Effects::THIN_FADE;
    let round = Effects::ALL | Effects::ROUND | Effects::PIXELS;
    [("options-object", object), ("options-round", round)]
        .into_iter()
        .map(|(label, effects)| {
            let passes = toon_core::program::program_for(effects, &effects.key())
                .unwrap_or_else(|e| panic!("{label}: {e}"));
            (label, passes)
        })
        .collect()
}

/// Every program under test, with a label for messages and snapshot names.
fn programs() -> Vec<(&'static str, Vec<PassModule>)> {
    let mut programs = vec![
        ("fixture", fixture_passes()),
        ("program", passes_under_test()),
    ];
    programs.extend(option_variants());
    programs
}

/// The files of a program for every target, by name.
fn emitted(passes: &[PassModule]) -> BTreeMap<String, Vec<u8>> {
    emit(passes, &Target::all())
        .unwrap_or_else(|e| panic!("export failed: {e}"))
        .into_iter()
        .map(|f| (f.name, f.contents))
        .collect()
}

/// `passes` written for every target with the default options into a fresh folder.
fn write_program(label: &str, passes: &[PassModule]) -> (PathBuf, BTreeMap<String, Vec<u8>>) {
    write_program_with(label, passes, &EmitOptions::default())
}

#[test]
fn every_glsl_es_file_passes_glslang_and_the_stages_link() {
    for ((program, passes), (set, options)) in programs()
        .into_iter()
        .flat_map(|p| glsl_option_sets().into_iter().map(move |o| (p.clone(), o)))
    {
        let label = format!("{program} {set}");
        let (dir, files) = write_program_with(&format!("glsl-{program}-{set}"), &passes, &options);
        for pass in &passes {
            let vert = format!("{}.vert", pass.name);
            let frag = format!("{}.frag", pass.name);
            for file in [&vert, &frag] {
                assert!(
                    files.contains_key(file.as_str()),
                    "{label}: `{file}` missing"
                );
                // The stage comes from the extension (.vert / .frag).
                let out = run_tool("glslangValidator", &[file.as_str()], &dir);
                assert_tool_ok(&out, &format!("{label}: glslangValidator {file}"));
            }
            // GLSL ES links varyings by name: -l checks both stages agree.
            let out = run_tool("glslangValidator", &["-l", &vert, &frag], &dir);
            assert_tool_ok(&out, &format!("{label}: glslangValidator -l {vert} {frag}"));
        }
    }
}

#[test]
fn every_spirv_file_passes_spirv_val() {
    for (label, passes) in programs() {
        let (dir, files) = write_program(&format!("spirv-{label}"), &passes);
        for pass in &passes {
            for stage in ["vert", "frag"] {
                let file = format!("{}.{stage}.spv", pass.name);
                let bytes = &files[&file];
                assert_eq!(
                    &bytes[..4],
                    &0x0723_0203u32.to_le_bytes(),
                    "{file}: SPIR-V magic"
                );
                let out = run_tool("spirv-val", &["--target-env", "vulkan1.0", &file], &dir);
                assert_tool_ok(&out, &format!("{label}: spirv-val {file}"));
            }
        }
    }
}

#[test]
fn every_wgsl_file_parses_and_validates_again() {
    for (label, passes) in programs() {
        let files = emitted(&passes);
        for pass in &passes {
            let name = format!("{}.wgsl", pass.name);
            let source = text(&files, &name);
            let module = naga::front::wgsl::parse_str(&source).unwrap_or_else(|e| {
                panic!(
                    "{label}: {name} does not parse:\n{}",
                    e.emit_to_string(&source)
                )
            });
            naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::default(),
            )
            .validate(&module)
            .unwrap_or_else(|e| {
                panic!(
                    "{label}: {name} does not validate:\n{}",
                    e.emit_to_string(&source)
                )
            });
            assert_eq!(module.entry_points.len(), 2, "{label}: {name}");
        }
    }
}

#[test]
fn msl_and_hlsl_match_their_snapshots() {
    for (label, passes) in programs() {
        let files = emitted(&passes);
        for pass in &passes {
            for ext in ["metal", "hlsl"] {
                let name = format!("{}.{ext}", pass.name);
                insta::assert_snapshot!(format!("{label}__{name}"), text(&files, &name));
            }
        }
    }
}

#[test]
fn the_fixture_manifest_matches_its_snapshot() {
    let files = emitted(&fixture_passes());
    insta::assert_snapshot!("fixture__interface.json", text(&files, "interface.json"));
}

/// Whether `word` is `name` as a back end wrote it: naga's namer appends `_<n>` to a
/// global whose name a function argument or keyword already took.
fn is_written_name(word: &str, name: &str) -> bool {
    word == name
        || word
            .strip_prefix(name)
            .and_then(|rest| rest.strip_prefix('_'))
            .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()))
}

/// Whether a line of `text` names `name` (as written) together with `attribute`.
fn line_with(text: &str, name: &str, attribute: &str) -> bool {
    text.lines().any(|line| {
        line.contains(attribute)
            && line
                .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                .any(|word| is_written_name(word, name))
    })
}

#[test]
fn msl_declares_every_resource_in_its_slot() {
    for (label, passes) in programs() {
        let files = emitted(&passes);
        for (pass, iface) in manifest(&files).passes {
            let msl = text(&files, &format!("{pass}.metal"));
            let check = |name: &str, attribute: String| {
                assert!(
                    line_with(&msl, name, &attribute),
                    "{label}: {pass}.metal has no `{name} {attribute}`"
                );
            };
            for u in &iface.uniform_blocks {
                check(&u.name, format!("[[buffer({})]]", u.msl_slot));
            }
            for t in &iface.textures {
                check(&t.name, format!("[[texture({})]]", t.msl_slot));
            }
            for s in &iface.samplers {
                check(&s.name, format!("[[sampler({})]]", s.msl_slot));
            }
            for a in &iface.vertex_attributes {
                assert!(
                    msl.contains(&format!("[[attribute({})]]", a.location)),
                    "{label}: {pass}.metal has no attribute {}",
                    a.location
                );
            }
            for ep in [
                &iface.entry_points.msl.vertex,
                &iface.entry_points.msl.fragment,
            ] {
                assert!(line_with(&msl, ep, "vertex ") || line_with(&msl, ep, "fragment "));
            }
        }
    }
}

fn hlsl_register(class: char, register: u32, space: u32) -> String {
    if space == 0 {
        format!("register({class}{register})")
    } else {
        format!("register({class}{register}, space{space})")
    }
}

#[test]
fn hlsl_declares_every_resource_in_its_register() {
    for (label, passes) in programs() {
        let files = emitted(&passes);
        for (pass, iface) in manifest(&files).passes {
            let hlsl = text(&files, &format!("{pass}.hlsl"));
            let check = |name: &str, attribute: String| {
                assert!(
                    line_with(&hlsl, name, &attribute),
                    "{label}: {pass}.hlsl has no `{name}` with `{attribute}`"
                );
            };
            for u in &iface.uniform_blocks {
                check(&u.name, hlsl_register('b', u.hlsl.register, u.hlsl.space));
            }
            for t in &iface.textures {
                check(&t.name, hlsl_register('t', t.hlsl.register, t.hlsl.space));
            }
            for s in &iface.samplers {
                // Samplers are indices into the group's sampler index buffer.
                let buffer = format!("nagaGroup{}SamplerIndexArray", s.group);
                check(&s.name, format!("{buffer}[{}]", s.hlsl.register));
                check(&buffer, format!("register(t{}, space255)", s.group));
            }
            for ep in [
                &iface.entry_points.hlsl.vertex,
                &iface.entry_points.hlsl.fragment,
            ] {
                assert!(
                    line_with(&hlsl, ep, "("),
                    "{label}: {pass}.hlsl lacks `{ep}`"
                );
            }
        }
    }
}

/// Whether a global-scope line of `glsl` declares `name` (as a block, uniform, `in` or
/// `out`).
fn glsl_declares(glsl: &str, name: &str) -> bool {
    glsl.lines()
        .filter(|line| !line.starts_with(char::is_whitespace))
        .filter(|line| line.contains("uniform ") || line.contains(" in ") || line.contains(" out "))
        .any(|line| {
            line.split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                .any(|word| word == name)
        })
}

fn check_stage_names(
    label: &str,
    pass: &str,
    what: &str,
    names: &StageNames,
    stages: &[String],
    files: &BTreeMap<String, Vec<u8>>,
) {
    for (stage, name, ext) in [
        ("vertex", &names.vertex, "vert"),
        ("fragment", &names.fragment, "frag"),
    ] {
        let used = stages.iter().any(|s| s == stage);
        assert_eq!(
            used,
            name.is_some(),
            "{label}: {pass} {what}: GLSL name present iff {stage} uses it"
        );
        if let Some(name) = name {
            let glsl = text(files, &format!("{pass}.{ext}"));
            assert!(
                glsl_declares(&glsl, name),
                "{label}: {pass}.{ext} does not declare `{name}` ({what})"
            );
        }
    }
}

#[test]
fn manifest_glsl_names_are_declared_in_the_glsl_files() {
    for (label, passes) in programs() {
        let files = emitted(&passes);
        for (pass, iface) in manifest(&files).passes {
            let vert = text(&files, &format!("{pass}.vert"));
            let frag = text(&files, &format!("{pass}.frag"));
            for u in &iface.uniform_blocks {
                check_stage_names(label, &pass, &u.name, &u.glsl_name, &u.stages, &files);
            }
            for t in &iface.textures {
                check_stage_names(label, &pass, &t.name, &t.glsl_name, &t.stages, &files);
            }
            for v in &iface.varyings {
                assert!(
                    glsl_declares(&vert, &v.glsl_name),
                    "{label}: {pass}.vert lacks `{}`",
                    v.glsl_name
                );
            }
            for o in &iface.fragment_outputs {
                let decl = format!("layout(location = {}) out ", o.location);
                assert!(
                    frag.lines().any(|l| l.starts_with(&decl) && l.ends_with(&format!(" {};", o.glsl_name))),
                    "{label}: {pass}.frag lacks `{decl}... {};`",
                    o.glsl_name
                );
            }
        }
    }
}

#[test]
fn manifest_attribute_locations_match_the_glsl_vertex_file() {
    for (label, passes) in programs() {
        let files = emitted(&passes);
        for (pass, iface) in manifest(&files).passes {
            let vert = text(&files, &format!("{pass}.vert"));
            let declared: Vec<&str> = vert
                .lines()
                .filter(|l| l.starts_with("layout(location = ") && l.contains(") in "))
                .collect();
            assert_eq!(
                declared.len(),
                iface.vertex_attributes.len(),
                "{label}: {pass}.vert inputs"
            );
            for a in &iface.vertex_attributes {
                let prefix = format!("layout(location = {}) in ", a.location);
                let suffix = format!(" {};", a.glsl_name);
                assert!(
                    declared
                        .iter()
                        .any(|l| l.starts_with(&prefix) && l.ends_with(&suffix)),
                    "{label}: {pass}.vert lacks `{prefix}... {};`",
                    a.glsl_name
                );
            }
        }
    }
}

/// What the fixture is built to show: the shapes the manifest must get right.
#[test]
fn fixture_manifest_records_per_stage_names_units_and_slots() {
    let iface = manifest(&emitted(&fixture_passes()));
    let toon: &PassInterface = &iface.passes["toon"];
    let formats: Vec<_> = toon
        .vertex_attributes
        .iter()
        .map(|a| (a.location, a.format.as_str()))
        .collect();
    assert_eq!(
        formats,
        [
            (0, "float32x3"),
            (1, "float32x3"),
            (2, "float32x2"),
            (3, "float32x4"),
            (4, "uint32")
        ]
    );
    assert_eq!(toon.varyings[3].interpolation, "flat");
    let material = &toon.uniform_blocks[0];
    assert_eq!(
        (material.size, material.msl_slot, material.hlsl.register),
        (112, 0, 0)
    );
    let offsets: Vec<_> = material
        .members
        .iter()
        .map(|m| (m.name.as_str(), m.offset))
        .collect();
    assert_eq!(
        offsets,
        [
            ("model_view_proj", 0),
            ("light_dir", 64),
            ("repeat_rate", 76),
            ("ht_color", 80),
            ("screen_size", 96),
            ("ht_scale", 104),
            ("emission_intensity", 108)
        ]
    );
    // Two textures share one sampler: consecutive units and slots, one sampler slot.
    let textures: Vec<_> = toon
        .textures
        .iter()
        .map(|t| (t.name.as_str(), t.unit, t.msl_slot, t.sampler.as_deref()))
        .collect();
    assert_eq!(
        textures,
        [
            ("diffuse_map", 0, 0, Some("linear_sampler")),
            ("emission_map", 1, 1, Some("linear_sampler"))
        ]
    );
    assert_eq!(toon.samplers.len(), 1);
    assert_eq!(toon.samplers[0].msl_slot, 0);

    // The outline's block is read by both stages, under one name.
    let outline = &iface.passes["outline"];
    let names = &outline.uniform_blocks[0].glsl_name;
    assert!(names.vertex.is_some() && names.fragment.is_some());
    assert_eq!(names.vertex, names.fragment);
    assert_eq!(outline.textures[0].stages, ["vertex"]);
    assert!(outline.textures[0].glsl_name.fragment.is_none());
}

/// The GLSL names are the Rust source's, as an engine that binds by name needs them:
/// the same name for a block or sampler in both stages, attributes after the vertex
/// fields, varyings after the vertex outputs, and nothing left of naga's slot names.
#[test]
fn glsl_names_are_the_rust_sources_in_every_program() {
    let default = manifest(&emitted(&passes_under_test()));
    let toon = &default.passes["toon"];
    let attributes: Vec<&str> = toon
        .vertex_attributes
        .iter()
        .map(|a| a.glsl_name.as_str())
        .collect();
    assert_eq!(attributes, ["position", "normal", "uv", "smooth_normal"]);
    let varyings: Vec<&str> = toon.varyings.iter().map(|v| v.glsl_name.as_str()).collect();
    assert_eq!(
        varyings,
        ["v_world_position", "v_normal", "v_uv", "v_screen"]
    );
    assert_eq!(toon.fragment_outputs[0].glsl_name, "frag_color");
    for (label, passes) in programs() {
        for options in [
            GlslOptions::default(),
            GlslOptions {
                y_flip: false,
                precision: Precision::Mediump,
                flavor: GlslFlavor::Webgl2,
            },
        ] {
            let files: BTreeMap<_, _> =
                emit_with(&passes, &[Target::GlslEs], &EmitOptions { glsl: options })
                    .unwrap()
                    .into_iter()
                    .map(|f| (f.name, f.contents))
                    .collect();
            for (pass, iface) in manifest(&files).passes {
                for block in &iface.uniform_blocks {
                    for name in [&block.glsl_name.vertex, &block.glsl_name.fragment]
                        .into_iter()
                        .flatten()
                    {
                        assert_eq!(
                            *name,
                            format!("{}Block", block.type_name),
                            "{label}: {pass}"
                        );
                    }
                }
                for texture in &iface.textures {
                    for name in [&texture.glsl_name.vertex, &texture.glsl_name.fragment]
                        .into_iter()
                        .flatten()
                    {
                        assert_eq!(*name, texture.name, "{label}: {pass}");
                    }
                }
                for (name, contents) in files
                    .iter()
                    .filter(|(name, _)| name.starts_with(&format!("{pass}.")))
                {
                    let text = String::from_utf8_lossy(contents);
                    for naga_name in ["_p2vs_", "_vs2fs_", "_fs2p_", "_group_", "_block_"] {
                        assert!(
                            !text.contains(naga_name),
                            "{label}: {name} has `{naga_name}`:\n{text}"
                        );
                    }
                }
            }
        }
    }
}

#[test]
fn emitting_twice_gives_identical_bytes() {
    for (label, passes) in programs() {
        for (set, options) in glsl_option_sets() {
            let first = emit_with(&passes, &Target::all(), &options).unwrap();
            let second = emit_with(&passes.clone(), &Target::all(), &options).unwrap();
            assert_eq!(first, second, "{label} {set}");
        }
    }
}

#[test]
fn mediump_keeps_the_halftone_phase_highp() {
    let passes = passes_under_test();
    let options = EmitOptions {
        glsl: GlslOptions {
            precision: Precision::Mediump,
            ..GlslOptions::default()
        },
    };
    let files: BTreeMap<_, _> = emit_with(&passes, &[Target::GlslEs], &options)
        .unwrap()
        .into_iter()
        .map(|f| (f.name, f.contents))
        .collect();
    let frag = text(&files, "toon.frag");
    let lines: Vec<&str> = frag.lines().collect();
    // The precision in force at each function definition: the last precision statement
    // above it.
    let precision_at = |name: &str| {
        let at = lines
            .iter()
            .position(|l| {
                !l.starts_with(' ') && l.contains(&format!(" {name}(")) && l.ends_with('{')
            })
            .unwrap_or_else(|| panic!("`{name}` is defined in toon.frag"));
        lines[..at]
            .iter()
            .rev()
            .find_map(|l| {
                l.strip_prefix("precision ")
                    .and_then(|l| l.strip_suffix(" float;"))
            })
            .unwrap_or("none")
    };
    // The default program defines these; the other highp functions belong to other
    // anti-aliasing forms (`program::numerics`).
    let toon = toon_core::program::toon_module().expect("the toon pass builds");
    let highp = toon_core::ir::highp_functions(&toon);
    for name in [
        "pattern",
        "pattern_uv",
        "halftone_cell_distance",
        "fade_distance",
        "fade",
    ] {
        assert!(highp.iter().any(|h| h == name), "{name} is kept highp");
    }
    for name in highp
        .iter()
        .map(String::as_str)
        .filter(|name| frag.contains(&format!(" {name}(")))
    {
        assert_eq!(precision_at(name), "highp", "{name}");
    }
    for name in ["softlight_over", "display", "main"] {
        assert_eq!(precision_at(name), "mediump", "{name}");
    }
    // Everything both stages declare stays highp, so the stages link: no global
    // declaration follows the switch to mediump.
    let switch = lines
        .iter()
        .position(|l| *l == "precision mediump float;")
        .expect("a mediump default");
    let shared = [
        "struct ",
        "layout(",
        "uniform ",
        "smooth in ",
        "flat in ",
        "in ",
    ];
    assert!(
        !lines[switch..]
            .iter()
            .any(|l| shared.iter().any(|d| l.starts_with(d))),
        "{frag}"
    );
    // The vertex stage is untouched.
    assert!(!text(&files, "toon.vert").contains("mediump"));
}

#[test]
fn without_the_y_flip_only_depth_is_remapped_and_ddy_keeps_its_sign() {
    let passes = passes_under_test();
    let options = EmitOptions {
        glsl: GlslOptions {
            y_flip: false,
            ..GlslOptions::default()
        },
    };
    let files: BTreeMap<_, _> = emit_with(&passes, &[Target::GlslEs], &options)
        .unwrap()
        .into_iter()
        .map(|f| (f.name, f.contents))
        .collect();
    for pass in ["toon", "outline"] {
        let vert = text(&files, &format!("{pass}.vert"));
        // No flip line; the depth remap `z * 2 - w` is written into the position.
        assert!(!vert.contains("gl_Position.y"), "{pass}.vert:\n{vert}");
        assert!(vert.contains(".z * 2.0) - "), "{pass}.vert:\n{vert}");
    }
    // Every y derivative is read only through its negation: `float _eN = dFdy(..);`,
    // then `-(_eN)` wherever the function uses `_eN` (naga numbers per function).
    let frag = text(&files, "toon.frag");
    let functions: Vec<&str> = frag.split("\n}\n").collect();
    let derivatives: Vec<(&str, &str)> = functions
        .iter()
        .flat_map(|body| {
            body.lines()
                .filter_map(|l| l.trim().strip_prefix("float "))
                .filter_map(|l| l.split_once(" = dFdy("))
                .map(move |(name, _)| (name, *body))
        })
        .collect();
    assert!(!derivatives.is_empty(), "{frag}");
    for (name, body) in derivatives {
        // Whole-identifier occurrences in the function, less the definition.
        let uses = body
            .split(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
            .filter(|word| *word == name)
            .count()
            - 1;
        let negated = body.matches(&format!("-({name})")).count();
        assert!(
            negated > 0 && negated == uses,
            "`{name}`: {negated} of {uses} uses negated\n{frag}"
        );
    }
    let manifest = manifest(&files);
    assert!(!manifest.glsl.y_flip);
    assert_eq!(manifest.glsl.front_face, "ccw");
}

#[test]
fn the_manifest_says_how_to_set_up_samplers_textures_and_pipelines() {
    let files = emitted(&passes_under_test());
    let manifest = manifest(&files);
    assert_eq!(manifest.glsl.front_face, "cw");
    let toon = &manifest.passes["toon"];
    let state = |name: &str| {
        toon.samplers
            .iter()
            .find(|s| s.name == name)
            .and_then(|s| s.state.clone())
            .unwrap_or_else(|| panic!("sampler `{name}` has a state"))
    };
    let linear = state("linear_sampler");
    assert_eq!(
        (
            linear.filter.as_str(),
            linear.address_u.as_str(),
            linear.address_v.as_str()
        ),
        ("linear", "repeat", "repeat")
    );
    let ramp = state("ramp_sampler");
    assert_eq!(
        (ramp.filter.as_str(), ramp.address_u.as_str()),
        ("nearest", "clamp-to-edge")
    );
    let space = |name: &str| {
        toon.textures
            .iter()
            .find(|t| t.name == name)
            .and_then(|t| t.color_space.clone())
            .unwrap_or_else(|| panic!("texture `{name}` has a colour space"))
    };
    assert_eq!(space("diffuse_map"), "srgb");
    assert_eq!(space("emission_map"), "srgb");
    assert_eq!(space("light_ramp"), "linear");
    let outline = &manifest.passes["outline"];
    assert_eq!(
        outline.textures[0].color_space.as_deref(),
        Some("linear"),
        "the thickness map is data"
    );
    let (o, t) = (
        outline.pipeline.as_ref().expect("outline pipeline"),
        toon.pipeline.as_ref().expect("toon pipeline"),
    );
    assert!(o.order < t.order, "outline first");
    assert_eq!((o.cull, o.depth_write), (CullFace::Front, false));
    assert_eq!((t.cull, t.depth_write), (CullFace::Back, true));
    assert_eq!(t.color_encoding, "display");

    // A module built without a program records nothing, and says so with nulls.
    let fixture = manifest_of(&fixture_passes());
    for pass in fixture.passes.values() {
        assert!(pass.pipeline.is_none());
        assert!(pass.samplers.iter().all(|s| s.state.is_none()));
        assert!(pass.textures.iter().all(|t| t.color_space.is_none()));
    }
}

fn manifest_of(passes: &[PassModule]) -> Interface {
    manifest(&emitted(passes))
}

#[test]
fn each_pass_writes_seven_files_and_one_manifest() {
    let passes = passes_under_test();
    let names: Vec<String> = emit(&passes, &Target::all())
        .unwrap()
        .into_iter()
        .map(|f| f.name)
        .collect();
    let mut expected = Vec::new();
    for pass in &passes {
        for ext in [
            "wgsl", "vert", "frag", "vert.spv", "frag.spv", "metal", "hlsl",
        ] {
            expected.push(format!("{}.{ext}", pass.name));
        }
    }
    expected.push("interface.json".to_owned());
    assert_eq!(names, expected);
}

#[test]
fn a_subset_of_targets_writes_only_those_and_the_same_manifest() {
    let passes = passes_under_test();
    let all = emitted(&passes);
    let some = emit(&passes, &[Target::Msl, Target::Wgsl, Target::Msl]).unwrap();
    let names: Vec<&str> = some.iter().map(|f| f.name.as_str()).collect();
    let mut expected: Vec<String> = Vec::new();
    for pass in &passes {
        expected.push(format!("{}.wgsl", pass.name));
        expected.push(format!("{}.metal", pass.name));
    }
    expected.push("interface.json".to_owned());
    assert_eq!(names, expected);
    for file in &some {
        assert_eq!(
            file.contents, all[&file.name],
            "{} differs from the full export",
            file.name
        );
    }
}

#[test]
fn every_text_file_starts_with_a_header_naming_pass_variant_and_sources() {
    for (label, passes) in programs() {
        let files = emitted(&passes);
        for pass in &passes {
            for ext in ["wgsl", "vert", "frag", "metal", "hlsl"] {
                let name = format!("{}.{ext}", pass.name);
                let text = text(&files, &name);
                // GLSL requires `#version` first; the header follows it.
                let header = match ext {
                    "vert" | "frag" => text.split_once('\n').unwrap().1,
                    _ => text.as_str(),
                };
                let version = concat!("toon ", env!("CARGO_PKG_VERSION"));
                assert!(
                    header.starts_with(&format!("// Generated by {version}")),
                    "{label}: {name}"
                );
                assert!(
                    header.contains(&format!("// pass: {}\n", pass.name)),
                    "{label}: {name}"
                );
                assert!(
                    header.contains(&format!("// variant: {}\n", pass.variant)),
                    "{label}: {name}"
                );
                for f in &pass.source_functions {
                    assert!(
                        header.contains(&format!("//   {f}\n")),
                        "{label}: {name} lacks {f}"
                    );
                }
            }
        }
    }
}

#[test]
fn target_names_read_back_and_unknown_ones_list_the_valid_ones() {
    for target in Target::all() {
        assert_eq!(target.name().parse::<Target>(), Ok(target));
    }
    let err = "bogus".parse::<Target>().unwrap_err().to_string();
    for target in Target::all() {
        assert!(err.contains(target.name()), "{err}");
    }
}

#[test]
fn an_invalid_module_is_reported_with_its_pass_name() {
    let mut passes = fixture_passes();
    // A vertex stage that returns a value its signature does not declare.
    passes[1].module.entry_points[0].function.result = None;
    let err = emit(&passes, &Target::all()).unwrap_err();
    assert!(
        matches!(err, ExportError::Validation { ref pass, .. } if pass == "toon"),
        "{err:?}"
    );
    assert!(
        err.to_string().contains("pass `toon` does not validate"),
        "{err}"
    );
}

#[test]
fn a_pass_without_a_fragment_stage_is_refused() {
    let mut passes = fixture_passes();
    passes[0]
        .module
        .entry_points
        .retain(|ep| ep.stage == naga::ShaderStage::Vertex);
    let err = emit(&passes, &Target::all()).unwrap_err();
    assert!(
        matches!(err, ExportError::EntryPoints { ref pass, .. } if pass == "outline"),
        "{err:?}"
    );
}

#[test]
fn writing_under_a_regular_file_names_the_folder() {
    let dir = scratch_dir("unwritable");
    let file = dir.join("a-file");
    std::fs::write(&file, b"").unwrap();
    let target = file.join("out");
    let files = emit(&fixture_passes(), &[Target::Wgsl]).unwrap();
    let err = write_files(&files, &target).unwrap_err();
    assert!(
        matches!(err, ExportError::CreateDir { ref path, .. } if *path == target),
        "{err:?}"
    );
    assert!(
        err.to_string().contains(&target.display().to_string()),
        "{err}"
    );
}

#[test]
fn entry_points_renamed_by_a_writer_are_recorded_as_written() {
    let mut passes = fixture_passes();
    // Both are keywords in MSL (and `main` is special in HLSL and GLSL too).
    passes[1].module.entry_points[0].name = "main".to_owned();
    passes[1].module.entry_points[1].name = "fragment".to_owned();
    let files = emitted(&passes);
    let eps = &manifest(&files).passes["toon"].entry_points;
    assert_eq!(
        (eps.wgsl.vertex.as_str(), eps.wgsl.fragment.as_str()),
        ("main", "fragment")
    );
    let msl = text(&files, "toon.metal");
    assert!(msl.contains(&format!(" {}(", eps.msl.vertex)), "{msl}");
    assert!(msl.contains(&format!(" {}(", eps.msl.fragment)), "{msl}");
    assert_ne!(eps.msl.fragment, "fragment");
    let hlsl = text(&files, "toon.hlsl");
    assert!(hlsl.contains(&format!(" {}(", eps.hlsl.vertex)), "{hlsl}");
    assert!(hlsl.contains(&format!(" {}(", eps.hlsl.fragment)), "{hlsl}");
}

#[test]
fn two_globals_at_one_binding_are_refused() {
    const SHARED: &str = r#"
        @group(0) @binding(0) var<uniform> a: vec4<f32>;
        @group(0) @binding(0) var<uniform> b: vec4<f32>;
        @vertex fn vs() -> @builtin(position) vec4<f32> { return a; }
        @fragment fn fs() -> @location(0) vec4<f32> { return b; }
    "#;
    let pass = PassModule {
        name: "shared".to_owned(),
        module: naga::front::wgsl::parse_str(SHARED).unwrap(),
        variant: "default".to_owned(),
        source_functions: Vec::new(),
        ..Default::default()
    };
    let err = emit(&[pass], &Target::all()).unwrap_err();
    assert!(matches!(err, ExportError::Interface { .. }), "{err:?}");
    assert!(err.to_string().contains("@group(0) @binding(0)"), "{err}");
}

/// The halftone cell needs the truncated remainder (HLSL `fmod`, Rust `%`) on every
/// target; GLSL's `mod()` floors instead and would shift the cells of negative UVs.
#[test]
fn float_remainder_is_the_truncated_one_on_every_target() {
    let files = emitted(&fixture_passes());
    assert!(text(&files, "toon.wgsl").contains("abs(uv) % cell"));
    let glsl = text(&files, "toon.frag");
    assert!(
        glsl.contains("(abs(uv) - cell * trunc(abs(uv) / cell))"),
        "{glsl}"
    );
    assert!(!glsl.contains("mod("), "{glsl}");
    assert!(text(&files, "toon.metal").contains("metal::fmod(metal::abs(uv), cell)"));
    assert!(text(&files, "toon.hlsl").contains("lhs - rhs * trunc(lhs / rhs)"));
    let words: Vec<u32> = files["toon.frag.spv"]
        .chunks_exact(4)
        .map(|w| u32::from_le_bytes(w.try_into().unwrap()))
        .collect();
    const OP_FREM: u32 = (5 << 16) | 140;
    assert!(words.contains(&OP_FREM), "no OpFRem in toon.frag.spv");
}

/// What a SPIR-V file declares, read from `spirv-dis --raw-id`: entry point names by
/// stage, and the descriptor set and binding of each named variable.
struct SpirvDeclarations {
    entry_points: Vec<(String, String)>,
    bindings: Vec<(String, u32, u32)>,
    input_locations: Vec<u32>,
}

fn spirv_declarations(dir: &Path, file: &str) -> SpirvDeclarations {
    let out = run_tool("spirv-dis", &["--raw-id", file], dir);
    assert_tool_ok(&out, &format!("spirv-dis {file}"));
    let text = String::from_utf8(out.stdout).unwrap();
    let mut names = BTreeMap::new();
    let mut sets = BTreeMap::new();
    let mut bindings = BTreeMap::new();
    let mut locations = BTreeMap::new();
    let mut inputs = Vec::new();
    let mut entry_points = Vec::new();
    for line in text.lines() {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["OpName", id, name] => {
                names.insert(id.to_string(), name.trim_matches('"').to_owned());
            }
            ["OpDecorate", id, "DescriptorSet", n] => {
                sets.insert(id.to_string(), n.parse::<u32>().unwrap());
            }
            ["OpDecorate", id, "Binding", n] => {
                bindings.insert(id.to_string(), n.parse::<u32>().unwrap());
            }
            ["OpDecorate", id, "Location", n] => {
                locations.insert(id.to_string(), n.parse::<u32>().unwrap());
            }
            ["OpEntryPoint", stage, _, name, ..] => {
                entry_points.push((stage.to_string(), name.trim_matches('"').to_owned()));
            }
            [id, "=", "OpVariable", _, "Input", ..] => inputs.push(id.to_string()),
            _ => {}
        }
    }
    let bindings = sets
        .iter()
        .map(|(id, &set)| {
            let name = names.get(id).cloned().unwrap_or_default();
            (name, set, bindings[id])
        })
        .collect();
    let mut input_locations: Vec<u32> = inputs
        .iter()
        .filter_map(|id| locations.get(id).copied())
        .collect();
    input_locations.sort();
    SpirvDeclarations {
        entry_points,
        bindings,
        input_locations,
    }
}

#[test]
fn manifest_names_and_slots_match_the_wgsl_and_spirv_files() {
    for (label, passes) in programs() {
        let (dir, files) = write_program(&format!("slots-{label}"), &passes);
        let manifest = manifest(&files);
        for (pass_name, pass) in &manifest.passes {
            // WGSL: parsed from the text the file holds.
            let wgsl = text(&files, &format!("{pass_name}.wgsl"));
            let module = naga::front::wgsl::parse_str(&wgsl)
                .unwrap_or_else(|e| panic!("{label} {pass_name}.wgsl: {e}"));
            let binding_of = |name: &str| {
                module
                    .global_variables
                    .iter()
                    .find(|(_, g)| g.name.as_deref() == Some(name))
                    .and_then(|(_, g)| g.binding.as_ref())
                    .map(|b| (b.group, b.binding))
            };
            let resources = pass
                .uniform_blocks
                .iter()
                .map(|b| (&b.name, b.group, b.binding))
                .chain(pass.textures.iter().map(|t| (&t.name, t.group, t.binding)))
                .chain(pass.samplers.iter().map(|s| (&s.name, s.group, s.binding)));
            let resources: Vec<_> = resources.collect();
            for &(name, group, binding) in &resources {
                assert_eq!(
                    binding_of(name),
                    Some((group, binding)),
                    "{label} {pass_name}.wgsl: `{name}`"
                );
            }
            for (stage, entry) in [
                (naga::ShaderStage::Vertex, &pass.entry_points.wgsl.vertex),
                (
                    naga::ShaderStage::Fragment,
                    &pass.entry_points.wgsl.fragment,
                ),
            ] {
                assert!(
                    module
                        .entry_points
                        .iter()
                        .any(|ep| ep.stage == stage && &ep.name == entry),
                    "{label} {pass_name}.wgsl: {stage:?} entry point `{entry}`"
                );
            }
            let vertex = module
                .entry_points
                .iter()
                .find(|ep| ep.stage == naga::ShaderStage::Vertex)
                .unwrap();
            let mut wgsl_locations = Vec::new();
            for arg in &vertex.function.arguments {
                let mut push = |binding: &Option<naga::Binding>| {
                    if let Some(naga::Binding::Location { location, .. }) = binding {
                        wgsl_locations.push(*location);
                    }
                };
                push(&arg.binding);
                if let naga::TypeInner::Struct { members, .. } = &module.types[arg.ty].inner {
                    members.iter().for_each(|m| push(&m.binding));
                }
            }
            wgsl_locations.sort();
            let mut manifest_locations: Vec<u32> =
                pass.vertex_attributes.iter().map(|a| a.location).collect();
            manifest_locations.sort();
            assert_eq!(
                wgsl_locations, manifest_locations,
                "{label} {pass_name}.wgsl"
            );

            // SPIR-V: decorations in the binaries, disassembled.
            for (stage_file, stage_word, entry) in [
                ("vert", "Vertex", &pass.entry_points.spirv.vertex),
                ("frag", "Fragment", &pass.entry_points.spirv.fragment),
            ] {
                let file = format!("{pass_name}.{stage_file}.spv");
                let spirv = spirv_declarations(&dir, &file);
                assert_eq!(
                    spirv.entry_points,
                    vec![(stage_word.to_owned(), entry.clone())],
                    "{label} {file}"
                );
                let uses: Vec<_> = resources
                    .iter()
                    .filter(|(name, ..)| {
                        let stages = pass
                            .uniform_blocks
                            .iter()
                            .find(|b| &b.name == *name)
                            .map(|b| &b.stages)
                            .or_else(|| {
                                pass.textures
                                    .iter()
                                    .find(|t| &t.name == *name)
                                    .map(|t| &t.stages)
                            })
                            .or_else(|| {
                                pass.samplers
                                    .iter()
                                    .find(|s| &s.name == *name)
                                    .map(|s| &s.stages)
                            })
                            .unwrap();
                        stages.iter().any(|s| s.eq_ignore_ascii_case(stage_word))
                    })
                    .collect();
                for &&(name, group, binding) in &uses {
                    assert!(
                        spirv.bindings.contains(&(name.clone(), group, binding)),
                        "{label} {file}: `{name}` at set {group} binding {binding}; declared: {:?}",
                        spirv.bindings
                    );
                }
                assert_eq!(
                    spirv.bindings.len(),
                    uses.len(),
                    "{label} {file}: every bound variable is in the manifest: {:?}",
                    spirv.bindings
                );
                if stage_file == "vert" {
                    assert_eq!(spirv.input_locations, manifest_locations, "{label} {file}");
                }
            }
        }
    }
}
