//! The intrinsic table is the truth: every row lowers to a module that validates, and
//! each target's emitted text spells the intrinsic as the table (and so `docs/dsl.md`)
//! says. `docs/dsl.md` carries the table exactly as the code generates it.

use std::process::Command;
use toon_core::dsl::intrinsics::{markdown_table, IntrinsicInfo, TABLE};
use toon_core::dsl::*;
use toon_core::export::{emit, PassModule, Target};
use toon_core::ir::{FnBuilder, Loc, Lowering, ModuleBuilder, ShaderType, TypeFn, Val};
use toon_core::naga::{self, MathFunction as M};

const HERE: Loc = Loc::new(file!(), 0, 0);

fn location(n: u32) -> naga::Binding {
    naga::Binding::Location {
        location: n,
        interpolation: Some(naga::Interpolation::Perspective),
        sampling: Some(naga::Sampling::Center),
        blend_src: None,
        per_primitive: false,
    }
}

/// What the probe's fragment stage reads: up to four scalars and three vectors.
#[derive(ShaderIo, Clone, Copy, Debug, Default, PartialEq)]
pub struct ProbeVaryings {
    #[builtin(position)]
    pub clip: Vec4,
    #[location(0)]
    pub a: f32,
    #[location(1)]
    pub b: f32,
    #[location(2)]
    pub c: f32,
    #[location(3)]
    pub d: f32,
    #[location(4)]
    pub u: Vec3,
    #[location(5)]
    pub v: Vec3,
    #[location(6)]
    pub w: Vec3,
}

#[shader(vertex)]
pub fn probe_vs() -> ProbeVaryings {
    ProbeVaryings {
        clip: Vec4::ZERO,
        a: 0.1,
        b: 0.2,
        c: 0.3,
        d: 0.4,
        u: Vec3::X,
        v: Vec3::Y,
        w: Vec3::Z,
    }
}

/// Argument fields and result type for a call of `row` in a fragment shader.
fn signature(row: &IntrinsicInfo) -> (Vec<&'static str>, TypeFn) {
    let f: TypeFn = <f32 as ShaderType>::ir_type;
    let v2: TypeFn = <Vec2 as ShaderType>::ir_type;
    let v3: TypeFn = <Vec3 as ShaderType>::ir_type;
    let v4: TypeFn = <Vec4 as ShaderType>::ir_type;
    let n = row.params.len();
    let scalars = ["a", "b", "c", "d"][..n.min(4)].to_vec();
    let vectors = ["u", "v", "w"][..n.min(3)].to_vec();
    match row.lowering {
        Lowering::Geometric(M::Dot | M::Length | M::Distance) => (vectors, f),
        Lowering::Geometric(_) => (vectors, v3),
        Lowering::Compose(size) | Lowering::Splat(size) => {
            let out = [v2, v3, v4][size as usize - 2];
            (scalars, out)
        }
        Lowering::Sample | Lowering::SampleLevel => (vec![], v4),
        Lowering::Select => (vec!["a", "b"], f),
        // A vector comparison's mask cannot leave the stage: the probe selects with it.
        Lowering::Binary(op) if is_comparison(op) => (vec!["u", "v"], v3),
        _ => (scalars, f),
    }
}

fn is_comparison(op: toon_core::ir::BinOp) -> bool {
    use toon_core::ir::BinOp;
    matches!(op, BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge)
}

fn call_module(row: &IntrinsicInfo) -> naga::Module {
    let (fields, result) = signature(row);
    let mut mb = ModuleBuilder::new();
    probe_vs::ir(&mut mb);
    mb.entry_point(
        "fs_main",
        naga::ShaderStage::Fragment,
        |f: &mut FnBuilder<'_>| {
            let input = f.param("input", <ProbeVaryings as ShaderType>::ir_type, None, HERE);
            let mut args: Vec<Val> = fields
                .iter()
                .map(|name| f.field(input, name, HERE))
                .collect();
            match row.lowering {
                Lowering::Select => {
                    let cond = f.binary(toon_core::ir::BinOp::Lt, args[0], args[1], HERE);
                    args.push(cond);
                }
                Lowering::Sample | Lowering::SampleLevel => {
                    let tex = f.handle("tex", <Texture2d as ShaderType>::ir_type, 0, 0, HERE);
                    let samp = f.handle("samp", <Sampler as ShaderType>::ir_type, 0, 1, HERE);
                    let uv = f.val(Vec2::new(0.25, 0.75), HERE);
                    args = vec![tex, samp, uv];
                    if row.lowering == Lowering::SampleLevel {
                        args.push(Val::AbstractFloat(0.0));
                    }
                }
                _ => {}
            }
            f.result(result, Some(location(0)));
            let mut value = f.intrinsic(row.name, row.lowering, &args, HERE);
            if matches!(row.lowering, Lowering::Binary(op) if is_comparison(op)) {
                value = f.intrinsic("select", Lowering::Select, &[args[0], args[1], value], HERE);
            }
            f.ret(Some(value), HERE);
        },
    );
    mb.finish()
        .unwrap_or_else(|e| panic!("`{}` lowers to a valid module: {e}", row.name))
}

fn spirv_dis(words: &[u8]) -> String {
    let dir = std::env::temp_dir().join(format!("toon-intrinsic-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let path = dir.join("module.spv");
    std::fs::write(&path, words).expect("write spv");
    let out = Command::new("spirv-dis")
        .arg(&path)
        .output()
        .expect("spirv-dis is installed (scripts/test installs spirv-tools)");
    assert!(
        out.status.success(),
        "spirv-dis: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn every_intrinsic_lowers_validates_and_is_spelled_as_the_table_says() {
    let mut wrong = Vec::new();
    for row in TABLE {
        let pass = PassModule {
            name: "probe".into(),
            module: call_module(row),
            // Neutral header values: the header must not contain the spelling looked for.
            variant: "probe".into(),
            source_functions: vec!["probe".into()],
            ..Default::default()
        };
        let files =
            emit(&[pass], &Target::all()).unwrap_or_else(|e| panic!("`{}` exports: {e}", row.name));
        let text_of = |name: &str| -> String {
            let file = files
                .iter()
                .find(|f| f.name == name)
                .unwrap_or_else(|| panic!("{name} emitted"));
            let text = if name.ends_with(".spv") {
                spirv_dis(&file.contents)
            } else {
                String::from_utf8_lossy(&file.contents).into_owned()
            };
            // Only code counts: drop comment lines (`//` headers, `;` in disassembly).
            text.lines()
                .filter(|l| !l.trim_start().starts_with("//") && !l.trim_start().starts_with(';'))
                .collect::<Vec<_>>()
                .join("\n")
        };
        let s = row.spelling;
        for (target, file, spelling) in [
            ("WGSL", "probe.wgsl", s.wgsl),
            ("GLSL ES", "probe.frag", s.glsl),
            ("HLSL", "probe.hlsl", s.hlsl),
            ("MSL", "probe.metal", s.msl),
            ("SPIR-V", "probe.frag.spv", s.spirv),
        ] {
            let text = text_of(file);
            if !text.contains(spelling) {
                wrong.push(format!("{}: {target} text lacks `{spelling}`", row.name));
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "spellings the table gets wrong:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn docs_dsl_md_carries_the_generated_intrinsic_table() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/dsl.md");
    let doc = std::fs::read_to_string(path).expect("docs/dsl.md exists");
    let (begin, end) = ("<!-- intrinsics:begin -->\n", "<!-- intrinsics:end -->");
    let start = doc.find(begin).expect("begin marker") + begin.len();
    let stop = doc.find(end).expect("end marker");
    let table = markdown_table();
    if std::env::var_os("TOON_BLESS").is_some() {
        let updated = format!("{}{}{}", &doc[..start], table, &doc[stop..]);
        std::fs::write(path, updated).expect("write docs/dsl.md");
        return;
    }
    assert_eq!(
        &doc[start..stop],
        table,
        "docs/dsl.md is out of date: run `TOON_BLESS=1 cargo test -p toon-tests --test intrinsics`"
    );
}
