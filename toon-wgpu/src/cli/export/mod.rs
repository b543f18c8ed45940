//! `toon export --engine three`: a scene for three.js: `scene.glb` (the pre-processed
//! meshes, placements, camera and toon parameters), `toon-three.js` (an ES module with
//! the program's GLSL ES and its manifest, and the functions that build the materials)
//! and `index.html` (a page that draws the scene full-window).

use std::path::PathBuf;

use anyhow::{bail, Context};
use serde_json::{json, Value};
use toon_core::export::{emit_with, EmitOptions, GlslFlavor, GlslOptions, Precision, Target};
use toon_core::program::variants::SceneVariants;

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
    if let Some(object) = scene.objects.iter().find(|o| o.program.is_some()) {
        anyhow::bail!(
            "object `{}` is drawn by a program of its own, and the three.js module binds \
             toon's program only so far; export that program's shaders with `toon emit \
             --program NAME --glsl-flavor webgl2` and bind them from its interface.json",
            object.name
        );
    }
    let EngineArg::Three = args.engine;
    let source = match &args.scene.scene {
        Some(path) => format!("the scene `{}`", path.display()),
        None => "the default scene".to_owned(),
    };
    let variants = scene
        .variants()
        .with_context(|| format!("could not build the program variants of {source}"))?;
    let glb = toon_core::scene::glb::to_glb(&scene, &variants)
        .with_context(|| format!("could not write {source} as glTF"))?;
    let module =
        module(&variants).with_context(|| format!("could not write the shaders of {source}"))?;
    for (name, bytes) in [
        ("scene.glb", glb.as_slice()),
        ("toon-three.js", module.as_bytes()),
        ("index.html", INDEX_HTML.as_bytes()),
    ] {
        let path = args.out.join(name);
        write_atomically(&path, |out| {
            std::io::Write::write_all(out, bytes)?;
            Ok(())
        })?;
        println!("{}", path.display());
    }
    eprintln!(
        "exported {} object(s) for three.js; serve `{}` over HTTP and open index.html",
        scene.objects.len(),
        args.out.display()
    );
    Ok(())
}

/// `toon-three.js`: the imports, `PROGRAM` (every pass of every variant the scene uses,
/// as WebGL 2 GLSL ES without the Y flip and without the `#version` line that three.js
/// writes itself, with the pass's part of `interface.json`), then the functions.
fn module(variants: &SceneVariants) -> anyhow::Result<String> {
    let options = EmitOptions {
        glsl: GlslOptions {
            precision: Precision::Highp,
            flavor: GlslFlavor::Webgl2,
            y_flip: false,
        },
    };
    let mut passes = serde_json::Map::new();
    for variant in &variants.variants {
        let files = emit_with(&variant.passes, &[Target::GlslEs], &options)
            .context("could not write the GLSL ES files")?;
        let text = |name: &str| -> anyhow::Result<String> {
            let file = files
                .iter()
                .find(|f| f.name == name)
                .with_context(|| format!("the export wrote no `{name}`"))?;
            let text = String::from_utf8(file.contents.clone())?;
            Ok(match text.strip_prefix("#version 300 es\n") {
                Some(rest) => rest.to_owned(),
                None => bail!("`{name}` does not start with `#version 300 es`"),
            })
        };
        let manifest: Value = serde_json::from_slice(
            &files
                .iter()
                .find(|f| f.name == "interface.json")
                .context("the export wrote no interface.json")?
                .contents,
        )?;
        for pass in &variant.passes {
            passes.insert(
                pass.name.clone(),
                json!({
                    "vertex": text(&format!("{}.vert", pass.name))?,
                    "fragment": text(&format!("{}.frag", pass.name))?,
                    "interface": manifest["passes"][&pass.name],
                }),
            );
        }
    }
    let program = serde_json::to_string_pretty(&json!({ "passes": passes }))?;
    Ok(format!(
        "// Generated by toon {}. Do not edit: regenerate with `toon export --engine three`.\n\
         import * as THREE from 'three';\n\
         import {{ GLTFLoader }} from 'three/addons/loaders/GLTFLoader.js';\n\n\
         /** The program: each pass's GLSL ES and its part of interface.json. */\n\
         const PROGRAM = {program};\n\n{MODULE_BODY}",
        env!("CARGO_PKG_VERSION")
    ))
}
