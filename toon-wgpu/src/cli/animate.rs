//! `toon animate`: a scene in motion (a camera orbit, or a path file's keyed camera and
//! objects), rendered frame by frame on the GPU or the CPU, written as numbered PNGs and
//! an animated GIF (each frame quantised to its own 256 colours, which toon's flat
//! shading needs few of).

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use image::codecs::gif::{GifEncoder, Repeat};
use image::{Delay, Frame};
use toon_core::scene::motion::{Motion, MotionPath};

use crate::render::{GpuRenderer, RenderOptions};

use super::common::{render_cpu, write_atomically, write_png, BackendArg, Engine, SceneArgs};
use super::progress;

/// Render a scene in motion: numbered PNG frames and an animated GIF.
#[derive(Debug, clap::Args)]
pub struct AnimateArgs {
    #[command(flatten)]
    pub scene: SceneArgs,

    #[command(flatten)]
    pub backend: BackendArg,

    /// How many frames to render.
    #[arg(long, value_name = "N")]
    pub frames: u32,

    /// Orbit the camera this many degrees about its target over the animation (the
    /// default, 360, loops without repeating the first frame).
    #[arg(
        long,
        value_name = "DEGREES",
        conflicts_with = "path",
        allow_negative_numbers = true
    )]
    pub orbit: Option<f32>,

    /// Move the camera and objects as this path file keys them (TOML; see
    /// docs/scenes.md) instead of orbiting.
    #[arg(long, value_name = "FILE")]
    pub path: Option<PathBuf>,

    /// Frames per second of the animated GIF.
    #[arg(long, value_name = "FPS", default_value_t = 25)]
    pub fps: u32,

    /// The folder to write `frame-0000.png`.. and `animation.gif` into (created if
    /// missing; other files in it are left alone).
    #[arg(long, short = 'o', value_name = "DIR")]
    pub out: PathBuf,
}

/// The most frames one animation may have (the frame files are numbered with four
/// digits).
const MAX_FRAMES: u32 = 10_000;

pub fn run(args: AnimateArgs) -> anyhow::Result<()> {
    if args.frames == 0 || args.frames > MAX_FRAMES {
        bail!("--frames {} is outside 1 to {MAX_FRAMES}", args.frames);
    }
    if args.fps == 0 || args.fps > 100 {
        bail!(
            "--fps {} is outside 1 to 100 (a GIF counts delays in hundredths of a second)",
            args.fps
        );
    }
    if args.out.is_file() {
        bail!("`{}` is a file; give --out a folder", args.out.display());
    }
    let scene = args.scene.load()?;
    let motion = match (&args.path, args.orbit) {
        (Some(path), _) => Motion::Path(
            MotionPath::load(path, &scene)
                .with_context(|| format!("could not load the path file `{}`", path.display()))?,
        ),
        (None, degrees) => {
            let degrees = degrees.unwrap_or(360.0);
            if !degrees.is_finite() {
                bail!("--orbit {degrees} is not a finite angle");
            }
            Motion::Orbit { degrees }
        }
    };
    let engine = Engine::open(args.backend.backend)?;
    let what = engine.describe();
    let renderer = match &engine {
        Engine::Gpu(gpu) => {
            Some(GpuRenderer::new(gpu).context("could not build the GPU pipelines")?)
        }
        Engine::Cpu => None,
    };
    let bar = progress::bar(
        u64::from(args.frames),
        format!(
            "rendering {} frames of {}x{} on {what}",
            args.frames, scene.width, scene.height
        ),
    );
    // Each frame goes to its PNG and into the GIF as it is rendered, so an animation
    // of any length holds one frame in memory.
    let gif = args.out.join("animation.gif");
    write_atomically(&gif, |out| {
        let mut encoder = GifEncoder::new_with_speed(out, 10);
        encoder.set_repeat(Repeat::Infinite)?;
        let delay = Delay::from_numer_denom_ms(1000, args.fps);
        for i in 0..args.frames {
            let at = motion.scene_at(&scene, i, args.frames);
            let image = match &renderer {
                Some(renderer) => {
                    renderer
                        .render(&at, &RenderOptions { outline: true })
                        .with_context(|| format!("the GPU render of frame {i} failed"))?
                        .image
                }
                None => render_cpu(&at, true).with_context(|| format!("frame {i}"))?,
            };
            write_png(&frame_path(&args.out, i), &image)?;
            encoder.encode_frame(Frame::from_parts(image, 0, 0, delay))?;
            bar.inc(1);
        }
        Ok(())
    })?;
    bar.finish_and_clear();
    eprintln!(
        "rendered {} frames of {}x{} on {what}",
        args.frames, scene.width, scene.height
    );
    println!("{}", args.out.join("frame-0000.png").display());
    println!("{}", gif.display());
    Ok(())
}

/// `DIR/frame-NNNN.png`.
fn frame_path(dir: &Path, frame: u32) -> PathBuf {
    dir.join(format!("frame-{frame:04}.png"))
}
