//! `toon export --engine three`: a scene for three.js: `scene.glb` (the pre-processed
//! meshes, placements, camera, light, and per object the program that draws it with its
//! parameters and maps), `toon-three.js` (an ES module with every program's GLSL ES and
//! manifest, and a binder that builds three.js materials for any program from them) and
//! `index.html` (a page that draws the scene full-window). toon's own materials and a
//! library's programs (`[object.program]`, through a crate's own `toon` bin) go through
//! the same binder.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use serde_json::{json, Value};
use toon_core::export::{
    emit_with, EmitOptions, GlslFlavor, GlslOptions, PassModule, Precision, Target,
};
use toon_core::program::variants::SceneVariants;
use toon_core::scene::glb::toon_program_key;
use toon_core::scene::Scene;

use super::common::{write_atomically, SceneArgs};

/// Export a scene and its shaders for an engine.
#[derive(Debug, clap::Args)]
pub struct ExportArgs {
    #[command(flatten)]
    pub scene: SceneArgs,

    /// The engine to export for.
    #[arg(long, value_enum)]
    pub engine: EngineArg,

    /// The folder to write `scene.glb`, `toon-three.js` and `index.html` into (created
    /// if missing; other files in it are left alone).
    #[arg(long, short = 'o', value_name = "DIR")]
    pub out: PathBuf,
}

/// The engines `toon export` writes for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum EngineArg {
    /// three.js (WebGL 2): a glTF scene, an ES module and a page.
    Three,
}

/// The module's code; [`module`] puts the imports and the program above it.
const MODULE_BODY: &str = include_str!("toon-three.js");
/// The page.
const INDEX_HTML: &str = include_str!("index.html");

pub fn run(args: ExportArgs) -> anyhow::Result<()> {
    if args.out.is_file() {
        bail!("`{}` is a file; give --out a folder", args.out.display());
    }
    let scene = args.scene.load()?;
    let EngineArg::Three = args.engine;
    let source = match &args.scene.scene {
        Some(path) => format!("the scene `{}`", path.display()),
        None => "the default scene".to_owned(),
    };
    let written =
        write_three(&scene, &args.out).with_context(|| format!("could not export {source}"))?;
    for path in &written {
        println!("{}", path.display());
    }
    eprintln!(
        "exported {} object(s) for three.js; serve `{}` over HTTP and open index.html",
        scene.objects.len(),
        args.out.display()
    );
    Ok(())
}

/// Writes `scene` for three.js into the folder `out` (created if missing): `scene.glb`,
/// `toon-three.js` and `index.html`, what `toon export --engine three` writes; returns
/// the paths written. Objects with toon's materials are drawn by toon's program
/// variants, objects with `[object.program]` by their library program, all through the
/// module's one generic binder. Everything is built before the first file is written,
/// so a scene that cannot be exported leaves `out` as it was.
pub fn write_three(scene: &Scene, out: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let variants = scene
        .variants()
        .context("could not build toon's program variants")?;
    let programs = programs(scene, &variants)?;
    let glb = toon_core::scene::glb::to_glb(scene, &variants)
        .context("could not write the scene as glTF")?;
    let module = module(&programs)?;
    let mut written = Vec::new();
    for (name, bytes) in [
        ("scene.glb", glb.as_slice()),
        ("toon-three.js", module.as_bytes()),
        ("index.html", INDEX_HTML.as_bytes()),
    ] {
        let path = out.join(name);
        write_atomically(&path, |out| {
            std::io::Write::write_all(out, bytes)?;
            Ok(())
        })?;
        written.push(path);
    }
    Ok(written)
}

/// Every program the scene's objects are drawn by, under the key the `.glb` names it
/// by: toon's variants ([`toon_program_key`]), then each library program once, in the
/// order objects first use it.
fn programs(
    scene: &Scene,
    variants: &SceneVariants,
) -> anyhow::Result<Vec<(String, Vec<PassModule>)>> {
    let mut programs: Vec<(String, Vec<PassModule>)> = (variants.variants.iter())
        .map(|v| (toon_program_key(v.effects), v.passes.clone()))
        .collect();
    for object in &scene.objects {
        let Some(material) = &object.program else {
            continue;
        };
        let name = material.program.name();
        if programs.iter().any(|(key, _)| key == name) {
            continue;
        }
        let passes = material.program.build().with_context(|| {
            format!(
                "could not build the program `{name}`, which draws the object `{}`",
                object.name
            )
        })?;
        programs.push((name.to_owned(), passes));
    }
    Ok(programs)
}

/// `toon-three.js`: the imports, `PROGRAMS` (per program key, its passes in draw order,
/// each as WebGL 2 GLSL ES without the Y flip and without the `#version` line that
/// three.js writes itself, with the pass's part of `interface.json`), then the binder.
fn module(programs: &[(String, Vec<PassModule>)]) -> anyhow::Result<String> {
    let options = EmitOptions {
        glsl: GlslOptions {
            precision: Precision::Highp,
            flavor: GlslFlavor::Webgl2,
            y_flip: false,
        },
    };
    let mut table = serde_json::Map::new();
    for (key, passes) in programs {
        let files = emit_with(passes, &[Target::GlslEs], &options)
            .with_context(|| format!("could not write the GLSL ES files of `{key}`"))?;
        let text = |name: &str| -> anyhow::Result<String> {
            let file = files
                .iter()
                .find(|f| f.name == name)
                .with_context(|| format!("the export of `{key}` wrote no `{name}`"))?;
            let text = String::from_utf8(file.contents.clone())?;
            Ok(match text.strip_prefix("#version 300 es\n") {
                Some(rest) => rest.to_owned(),
                None => bail!("`{name}` of `{key}` does not start with `#version 300 es`"),
            })
        };
        let manifest: Value = serde_json::from_slice(
            &files
                .iter()
                .find(|f| f.name == "interface.json")
                .with_context(|| format!("the export of `{key}` wrote no interface.json"))?
                .contents,
        )?;
        let mut ordered: Vec<&PassModule> = passes.iter().collect();
        ordered.sort_by_key(|p| p.host.pipeline.as_ref().map_or(0, |s| s.order));
        let mut entries = Vec::new();
        for pass in ordered {
            entries.push(json!({
                "name": pass.name,
                "vertex": text(&format!("{}.vert", pass.name))?,
                "fragment": text(&format!("{}.frag", pass.name))?,
                "interface": manifest["passes"][&pass.name],
            }));
        }
        table.insert(key.clone(), json!({ "passes": entries }));
    }
    let programs = serde_json::to_string_pretty(&Value::Object(table))?;
    Ok(format!(
        "// Generated by toon {}. Do not edit: regenerate with `toon export --engine three`.\n\
         import * as THREE from 'three';\n\
         import {{ GLTFLoader }} from 'three/addons/loaders/GLTFLoader.js';\n\n\
         /**\n \
         * The programs, by the key a `.glb` material's `extras.toon.program` names: each\n \
         * pass in draw order, its GLSL ES and its part of interface.json.\n \
         * @type {{Record<string, Program>}}\n \
         */\n\
         export const PROGRAMS = {programs};\n\n{MODULE_BODY}",
        env!("CARGO_PKG_VERSION")
    ))
}
