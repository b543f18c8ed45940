//! `toon stages`: the chapter's Figure 3.4 as one labelled picture, six panels of the
//! same scene, one per stage of the composition.

use std::path::PathBuf;

use anyhow::Context;
use image::RgbaImage;
use indicatif::ProgressBar;
use toon_core::program::stages::Stage;
use toon_core::scene::Scene;

use crate::render::figure::{self, Panel};
use crate::render::{render_stage, stages_module};

use super::common::{check_png_path, render_cpu_stage, write_png, BackendArg, Engine, SceneArgs};
use super::progress;

/// Columns of the figure: (a) (b) (c) above (d) (e) (f).
const COLUMNS: u32 = 3;

/// Write the technique's stages (Figure 3.4) as one labelled picture: (a) albedo,
/// (b) flat shading through the ramp, (c) soft light of (b) over (a), (d) halftone over
/// the flat shading, (e) the outline, (f) the final image.
///
/// --width and --height set each panel's size; without them a panel is half the
/// scene's resolution.
#[derive(Debug, clap::Args)]
pub struct StagesArgs {
    #[command(flatten)]
    pub scene: SceneArgs,

    #[command(flatten)]
    pub backend: BackendArg,

    /// The PNG file to write (replaced only once every panel has rendered).
    #[arg(long, short = 'o', value_name = "FILE.png")]
    pub out: PathBuf,
}

pub fn run(args: StagesArgs) -> anyhow::Result<()> {
    check_png_path(&args.out)?;
    let scene = panel_scene(&args.scene)?;
    let engine = Engine::open(args.backend.backend)?;
    let what = engine.describe();
    let bar = progress::bar(Stage::ALL.len() as u64, "stages");
    let page = figure_of(&engine, &scene, &bar);
    bar.finish_and_clear();
    let page = page?;
    write_png(&args.out, &page)?;
    eprintln!(
        "rendered {} stages of {}x{} on {what}",
        Stage::ALL.len(),
        scene.width,
        scene.height
    );
    println!("{}", args.out.display());
    Ok(())
}

/// The scene at the panels' size: as given with --width/--height, otherwise half the
/// scene's resolution, so the 3x2 figure is about the scene's size and a half.
pub fn panel_scene(args: &SceneArgs) -> anyhow::Result<Scene> {
    if args.width.is_some() || args.height.is_some() {
        return args.load();
    }
    let scene = args.load()?;
    let (width, height) = ((scene.width / 2).max(1), (scene.height / 2).max(1));
    scene
        .with_resolution(width, height)
        .with_context(|| format!("cannot render the panels at {width}x{height}"))
}

/// Renders every stage of `scene` on `engine` and lays them out as the figure,
/// advancing `bar` by one per stage.
pub fn figure_of(engine: &Engine, scene: &Scene, bar: &ProgressBar) -> anyhow::Result<RgbaImage> {
    let mut panels = Vec::new();
    let module = match engine {
        Engine::Gpu(_) => Some(stages_module().context("could not build the stage programs")?),
        Engine::Cpu => None,
    };
    for stage in Stage::ALL {
        bar.set_message(format!("stage {}", stage.label()));
        let image = match (engine, &module) {
            (Engine::Gpu(gpu), Some(module)) => render_stage(gpu, module, scene, stage)
                .map(|frame| frame.image)
                .with_context(|| format!("the GPU render of stage {} failed", stage.label())),
            _ => render_cpu_stage(scene, stage),
        };
        panels.push((stage, image?));
        bar.inc(1);
    }
    compose(panels)
}

/// The figure of rendered stages, captioned with each stage's label.
pub fn compose(panels: Vec<(Stage, RgbaImage)>) -> anyhow::Result<RgbaImage> {
    let panels: Vec<Panel> = panels
        .into_iter()
        .map(|(stage, image)| Panel {
            label: stage.label().to_string(),
            image,
        })
        .collect();
    figure::compose(&panels, COLUMNS)
        .map_err(|e| anyhow::anyhow!("could not lay out the figure: {e}"))
}
