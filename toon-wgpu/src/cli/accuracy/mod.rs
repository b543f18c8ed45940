//! `toon accuracy`: every numeric variant of the program (`toon_core::accuracy`)
//! rendered, timed on both backends and compared with an f64, 16x16-supersampled
//! reference; written as a table, JSON and a plot of error against time with the
//! Pareto front.
//!
//! The data flow, one file each: [`measure`] renders and times the variants,
//! [`report`] turns the measurements into the JSON and the markdown table, [`plot`]
//! draws the picture.

mod cpu_stage;
mod key;
mod measure;
mod plot;
mod report;

use std::path::PathBuf;

use anyhow::Context;
use toon_core::accuracy::REFERENCE_SAMPLES;

use super::common::{write_atomically, write_png, SceneArgs};

/// Measure what accuracy costs: each variant's CPU and GPU frame time and its error
/// against a supersampled f64 reference (at 1280x720 unless --width or --height is
/// given: the reference draws samples² frames).
#[derive(Debug, clap::Args)]
pub struct AccuracyArgs {
    #[command(flatten)]
    pub scene: SceneArgs,

    /// The folder to write into (created if missing; only `accuracy.md`,
    /// `accuracy.json`, `accuracy.png`, `reference.png`, `variants/NAME.png` and
    /// `variants/NAME-error.png` are replaced).
    #[arg(long, short = 'o', value_name = "DIR")]
    pub out: PathBuf,

    /// Also print the JSON on stdout (instead of the table).
    #[arg(long)]
    pub json: bool,

    /// Samples per pixel along each axis of the reference (n x n a pixel).
    #[arg(long, value_name = "N", default_value_t = REFERENCE_SAMPLES,
          value_parser = clap::value_parser!(u32).range(1..=64))]
    pub samples: u32,

    /// Frames timed per variant and backend in each round.
    #[arg(long, value_name = "N", default_value_t = 5,
          value_parser = clap::value_parser!(u32).range(1..=10_000))]
    pub frames: u32,

    /// Rounds over all variants (the median is over every round's frames, so machine
    /// noise hits every variant alike).
    #[arg(long, value_name = "N", default_value_t = 3,
          value_parser = clap::value_parser!(u32).range(1..=1_000))]
    pub rounds: u32,

    /// Measure the CPU simulator only (no GPU adapter needed; GPU columns are empty).
    #[arg(long)]
    pub cpu_only: bool,

    /// Replace every object's diffuse map by flat white and its emission map by flat
    /// black, for the reference and every variant: the shader's own arithmetic without
    /// the aliasing of texture reads.
    #[arg(long)]
    pub textureless: bool,
}

/// The size `toon accuracy` renders at when neither `--width` nor `--height` is given.
/// The reference draws `samples²` frames (256 by default, about 40–45 s here); below this
/// size the GPU's frame is mostly fixed cost (submission, read-back, llvmpipe's thread
/// wake-ups), and the anti-aliasing forms' costs vanish in its noise.
pub const DEFAULT_SIZE: (u32, u32) = (1280, 720);

pub fn run(args: AccuracyArgs) -> anyhow::Result<()> {
    let scene_args = if args.scene.width.is_none() && args.scene.height.is_none() {
        SceneArgs {
            width: Some(DEFAULT_SIZE.0),
            height: Some(DEFAULT_SIZE.1),
            ..args.scene.clone()
        }
    } else {
        args.scene.clone()
    };
    let scene = scene_args.load()?;
    let scene = if args.textureless {
        toon_core::accuracy::textureless(&scene)
    } else {
        scene
    };
    let scene_name = args.scene.scene.as_ref().map_or_else(
        || "the default scene".to_owned(),
        |p| p.display().to_string(),
    );
    let settings = measure::Settings {
        samples: args.samples,
        frames: args.frames,
        rounds: args.rounds,
        gpu: !args.cpu_only,
        textureless: args.textureless,
    };
    // Everything is measured before anything is written, so a failure leaves the
    // folder as it was.
    let measured = measure::run(&scene, &settings)?;
    let report = report::Report::new(&scene_name, &scene, &settings, &measured);

    let json = serde_json::to_string_pretty(&report)?;
    let table = report.markdown();
    let figure = plot::figure(&report).context("could not draw the plot")?;
    let paths = [
        args.out.join("accuracy.json"),
        args.out.join("accuracy.md"),
        args.out.join("accuracy.png"),
        args.out.join("reference.png"),
    ];
    write_atomically(&paths[0], |w| {
        use std::io::Write;
        writeln!(w, "{json}")?;
        Ok(())
    })?;
    write_atomically(&paths[1], |w| {
        use std::io::Write;
        write!(w, "{table}")?;
        Ok(())
    })?;
    write_png(&paths[2], &figure)?;
    write_png(&paths[3], &measured.reference.to_image())?;
    let mut written: Vec<PathBuf> = paths.to_vec();
    for v in &measured.variants {
        let folder = args.out.join("variants");
        let path = folder.join(format!("{}.png", v.variant.name));
        write_png(&path, &v.cpu_image)?;
        written.push(path);
        let path = folder.join(format!("{}-error.png", v.variant.name));
        write_png(&path, &v.heat_map)?;
        written.push(path);
    }

    eprintln!(
        "measured {} variants of {scene_name}{} at {}x{} against a {}x{}-sample reference{}",
        measured.variants.len(),
        if args.textureless {
            " (textureless)"
        } else {
            ""
        },
        scene.width,
        scene.height,
        args.samples,
        args.samples,
        measured
            .gpu_adapter
            .as_ref()
            .map_or_else(|| " (CPU only)".to_owned(), |a| format!("; GPU: {a}")),
    );
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        print!("{table}");
        for path in written {
            println!("{}", path.display());
        }
    }
    Ok(())
}
