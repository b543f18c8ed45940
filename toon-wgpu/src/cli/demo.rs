//! `toon demo`: everything toon makes of the default scene, in one folder.

use std::path::PathBuf;

use toon_core::export::Target;
use toon_core::program::stages::Stage;

use super::common::{write_png, BackendArg, Engine, SceneArgs};
use super::emit::write_shaders;
use super::progress;
use super::stages::{figure_of, panel_scene};

/// Render the default scene (`render.png`), its stages (`stages.png`) and write its
/// shaders for every target (`shaders/`, as `toon emit` does).
#[derive(Debug, clap::Args)]
pub struct DemoArgs {
    /// The folder to write into (created if missing; only the demo's files are
    /// replaced).
    #[arg(long, short = 'o', value_name = "DIR", default_value = "out")]
    pub out: PathBuf,

    #[command(flatten)]
    pub backend: BackendArg,
}

pub fn run(args: DemoArgs) -> anyhow::Result<()> {
    let defaults = SceneArgs {
        scene: None,
        width: None,
        height: None,
    };
    let engine = Engine::open(args.backend.backend)?;
    let what = engine.describe();

    // Both pictures are rendered before anything is written, so a failed render
    // leaves the folder as it was.
    let steps = progress::bar(Stage::ALL.len() as u64 + 2, "demo");
    let pictures = (|| -> anyhow::Result<_> {
        steps.set_message("demo: rendering the default scene");
        let scene = defaults.load()?;
        let render = engine.render(&scene, true)?;
        steps.inc(1);
        steps.set_message("demo: rendering the stages");
        let panels = panel_scene(&defaults)?;
        let stages = figure_of(&engine, &panels, &steps)?;
        Ok((scene, render, panels, stages))
    })();
    let (scene, render, panels, stages) = match pictures {
        Ok(pictures) => pictures,
        Err(err) => {
            steps.finish_and_clear();
            return Err(err);
        }
    };
    steps.set_message("demo: writing the shaders");
    let render_path = args.out.join("render.png");
    let stages_path = args.out.join("stages.png");
    let written = (|| -> anyhow::Result<_> {
        write_png(&render_path, &render)?;
        write_png(&stages_path, &stages)?;
        write_shaders(
            &Target::all(),
            &args.out.join("shaders"),
            &Default::default(),
        )
    })();
    steps.inc(1);
    steps.finish_and_clear();
    let shaders = written?;

    eprintln!(
        "rendered the default scene at {}x{} and its stages at {}x{} on {what}",
        scene.width, scene.height, panels.width, panels.height
    );
    println!("{}", render_path.display());
    println!("{}", stages_path.display());
    for path in shaders {
        println!("{}", path.display());
    }
    Ok(())
}
