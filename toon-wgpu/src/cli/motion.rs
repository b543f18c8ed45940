//! `toon motion`: the technique judged in motion, measured on the CPU simulator from
//! the scene's known motion (`toon_core::motion`): the halftone's swim over the
//! surface, the outline's width on screen against distance and field of view, and its
//! flicker in a slow orbit.

use std::path::PathBuf;

use anyhow::{bail, Context};
use toon_core::motion::{outline, swim, MotionReport, Spread};
use toon_core::scene::motion::{Motion, MotionPath};
use toon_core::sim::SimOptions;

use super::common::SceneArgs;
use super::progress;

/// Measure halftone swim, outline width against distance, and outline flicker.
#[derive(Debug, clap::Args)]
pub struct MotionArgs {
    #[command(flatten)]
    pub scene: SceneArgs,

    /// Measure the swim over this path file's keyed camera and objects (TOML; see
    /// docs/scenes.md) instead of a camera orbit.
    #[arg(long, value_name = "FILE")]
    pub path: Option<PathBuf>,

    /// The camera orbit, in degrees over all the frames, that the swim (without
    /// `--path`) and the flicker are measured over.
    #[arg(
        long,
        value_name = "DEGREES",
        default_value_t = 1.0,
        allow_negative_numbers = true
    )]
    pub orbit: f32,

    /// How many frames the motion is cut into (consecutive pairs are compared).
    #[arg(long, value_name = "N", default_value_t = 9)]
    pub frames: u32,

    /// Print the report as one JSON object instead of tables.
    #[arg(long)]
    pub json: bool,
}

/// Camera distances of the width measure, in the sphere's radii: a 10x range, from
/// where the sphere and its outline just fit a 30° frame (1.04 / sin 15° = 4.02).
const DISTANCES: [f32; 6] = [4.2, 6.6, 10.5, 16.6, 26.5, 42.0];
/// Fields of view of the width measure, degrees.
const FOVS: [f32; 2] = [30.0, 60.0];
/// The most frames a measure may have.
const MAX_FRAMES: u32 = 1000;

pub fn run(args: MotionArgs) -> anyhow::Result<()> {
    if args.frames < 2 || args.frames > MAX_FRAMES {
        bail!(
            "--frames {} is outside 2 to {MAX_FRAMES} (motion compares consecutive frames)",
            args.frames
        );
    }
    if !args.orbit.is_finite() {
        bail!("--orbit {} is not a finite angle", args.orbit);
    }
    let scene = args.scene.load()?;
    let orbit = Motion::Orbit {
        degrees: args.orbit,
    };
    let swim_motion = match &args.path {
        Some(path) => Motion::Path(
            MotionPath::load(path, &scene)
                .with_context(|| format!("could not load the path file `{}`", path.display()))?,
        ),
        None => orbit.clone(),
    };
    // 71 frames at 1280x720 by default, each a whole simulator render: long enough
    // for a bar.
    let renders = swim::renders(args.frames) + outline::renders(&DISTANCES, &FOVS, args.frames);
    let bar = progress::bar(
        renders,
        format!(
            "rendering {renders} frames of {}x{}",
            scene.width, scene.height
        ),
    );
    let mut rendered = || bar.inc(1);
    let measured = (|| -> Result<MotionReport, toon_core::sim::SimError> {
        Ok(MotionReport {
            halftone: swim::measure_with_progress(
                &scene,
                &swim_motion,
                args.frames,
                &SimOptions::default(),
                &mut rendered,
            )?,
            outline: outline::measure_with_progress(
                &scene,
                &DISTANCES,
                &FOVS,
                &orbit,
                args.frames,
                &mut rendered,
            )?,
        })
    })();
    // The bar goes before anything is printed, an error included.
    bar.finish_and_clear();
    let report = measured?;
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
        return Ok(());
    }
    let spread = |s: &Option<Spread>, unit: &str| match s {
        Some(s) => format!("median {:.3}{unit}, p95 {:.3}{unit}", s.median, s.p95),
        None => "no samples".to_owned(),
    };
    println!("halftone swim between consecutive frames (pixels), per anchoring:");
    for h in &report.halftone {
        println!(
            "  {:8} {} over {} dot-region pixels of {} frame pairs; dots {} times wider than tall",
            h.mode,
            spread(&h.swim_px, " px"),
            h.samples,
            h.frame_pairs,
            h.dot_aspect
                .map_or("-".to_owned(), |a| format!("{:.2}", a.median)),
        );
    }
    println!("outline width on screen (pixels), a unit sphere at distance d, per width mode:");
    for o in &report.outline {
        let unit = if o.mode == "pixels" { "px" } else { "units" };
        let error = o
            .max_error_px
            .map_or(String::new(), |e| format!(", at most {e:.3} px off it"));
        let error = match o.fade_width {
            Some(w) => format!("{error}, fading below {w} px"),
            None => error,
        };
        println!(
            "  {:8} push {:.3} {unit}{error}; widest over thinnest {:.2}; flicker in a {}° orbit: {}",
            o.mode,
            o.setting,
            o.widest_over_thinnest,
            args.orbit,
            spread(&o.flicker, "")
        );
        for s in &o.width_px {
            println!(
                "           fov {:>4}°  d {:>5}  {:.3} px",
                s.fov_degrees, s.distance, s.width_px
            );
        }
    }
    Ok(())
}
