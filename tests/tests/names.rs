//! Names that broke a target once, each through every target's checker (`common`): a
//! vertex attribute `input`, a texture `texture` and a sampler `sampler` (GLSL
//! reserved words), two uniform blocks read one by each stage whose parameters are
//! both `ol` (a WebGL 2 program refuses two nameless blocks with a member of one
//! name), a raw identifier (`r#in`), and non-ASCII names (`färg`, `π`) for a field, a
//! parameter, a local, a struct and a function.

#![allow(uncommon_codepoints, mixed_script_confusables)] // the names under test

mod common;

use toon_core::dsl::*;
use toon_core::export::PassModule;
use toon_core::ir::ModuleBuilder;

/// The vertex stage's block.
#[derive(Uniform, Clone, Copy, Debug, PartialEq)]
pub struct OutlineVs {
    pub scale: f32,
}

/// The fragment stage's block, another resource under the same parameter name.
#[derive(Uniform, Clone, Copy, Debug, PartialEq)]
pub struct OutlineFs {
    pub färg: Vec4,
}

/// The varyings: non-ASCII struct and field names.
#[derive(ShaderIo, Clone, Copy, Debug, Default, PartialEq)]
pub struct Färg {
    #[builtin(position)]
    pub clip: Vec4,
    #[location(0)]
    pub färg: Vec2,
    #[location(1)]
    pub π: f32,
}

/// A function with a non-ASCII name and parameter.
#[shader]
pub fn grön(π: f32) -> f32 {
    π * 2.0
}

#[shader(vertex)]
pub fn names_vs(
    #[location(0)] input: Vec3,
    #[location(1)] r#in: Vec2,
    #[uniform(binding = 0)] ol: OutlineVs,
    #[texture(binding = 2)] texture: &Texture2d,
    #[sampler(binding = 3)] sampler: &Sampler,
) -> Färg {
    let π = sample_level(texture, sampler, r#in, 0.0).x;
    let färg = r#in * ol.scale;
    Färg {
        clip: vec4(input.x, input.y, input.z, 1.0),
        färg,
        π: grön(π),
    }
}

#[shader(fragment)]
pub fn names_fs(
    v: Färg,
    #[uniform(binding = 1)] ol: OutlineFs,
    #[texture(binding = 2)] texture: &Texture2d,
    #[sampler(binding = 3)] sampler: &Sampler,
) -> Vec4 {
    let färg = sample(texture, sampler, v.färg);
    färg * ol.färg + vec4(grön(v.π), 0.0, 0.0, 0.0)
}

fn passes() -> Vec<PassModule> {
    let mut mb = ModuleBuilder::new();
    names_vs::ir(&mut mb);
    names_fs::ir(&mut mb);
    let module = mb.finish().unwrap_or_else(|e| panic!("{e}"));
    vec![PassModule::new("names", module)]
}

#[test]
fn every_target_accepts_the_names_and_the_stages_link() {
    let dirs = common::check_every_target("hand-written", &passes());
    common::assert_links_in_webgl2(&dirs);
}

/// What the manifest records is what the GLSL files declare: the reserved words with
/// naga's `_` after them, the second `ol` numbered, the non-ASCII names in naga's ASCII
/// form, and the same names in both stages.
#[test]
fn the_manifest_records_the_safe_names() {
    let (_, files) = common::write_program("manifest", &passes(), &Default::default());
    let iface = &common::manifest(&files).passes["names"];
    let attributes: Vec<&str> = iface
        .vertex_attributes
        .iter()
        .map(|a| a.glsl_name.as_str())
        .collect();
    // `in` is a GLSL keyword too.
    assert_eq!(attributes, ["input_", "in_"]);
    let varyings: Vec<&str> = iface
        .varyings
        .iter()
        .map(|v| v.glsl_name.as_str())
        .collect();
    assert_eq!(varyings, ["v_f_u00e4_rg", "v_u03c0"]);
    let blocks: Vec<(Option<&str>, Option<&str>)> = iface
        .uniform_blocks
        .iter()
        .map(|b| {
            (
                b.glsl_name.vertex.as_deref(),
                b.glsl_name.fragment.as_deref(),
            )
        })
        .collect();
    assert_eq!(
        blocks,
        [
            (Some("OutlineVsBlock"), None),
            (None, Some("OutlineFsBlock"))
        ]
    );
    let texture = &iface.textures[0].glsl_name;
    assert_eq!(texture.vertex.as_deref(), Some("texture_"));
    assert_eq!(texture.fragment.as_deref(), Some("texture_"));
    let vertex = common::text(&files, "names.vert");
    let fragment = common::text(&files, "names.frag");
    assert!(vertex.contains("OutlineVs ol; };"), "{vertex}");
    assert!(fragment.contains("OutlineFs ol_1; };"), "{fragment}");
    // Each stage holds only what it reaches: `grön` is in both, nothing else is.
    assert!(vertex.contains("float gr_u00f6_n("), "{vertex}");
    assert!(!vertex.contains("names_fs"), "{vertex}");
}

/// The MSL check finds a reserved word where a name is declared, and not where naga
/// writes keywords itself.
#[test]
fn the_msl_check_finds_declared_reserved_words() {
    let found =
        common::msl_reserved_declarations("float class = 1.0;\nstruct S { int typename; };");
    assert_eq!(found, ["float class=", "int typename;"]);
    let clean = "using metal::uint;\nfloat4 f(float x) {\n    return float4(x);\n} else if (x) {}";
    assert!(common::msl_reserved_declarations(clean).is_empty());
}
