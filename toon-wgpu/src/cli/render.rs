//! `toon render`: one frame of a scene, on the GPU or the CPU, to a PNG file; on the
//! GPU also from the files `toon emit` wrote (`--shaders`), to check them.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};

use crate::gpu::Gpu;
use crate::render::{ShaderFormat, ShaderSet};

use super::common::{check_png_path, write_png, Backend, BackendArg, Engine, SceneArgs};
use super::progress;

/// Render a scene to a PNG file, on the GPU or the CPU.
#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    #[command(flatten)]
    pub scene: SceneArgs,

    #[command(flatten)]
    pub backend: BackendArg,

    /// Render with the shaders `toon emit` wrote into DIR instead of the built-in
    /// program, to check the emitted files (on the GPU only).
    #[arg(long, value_name = "DIR")]
    pub shaders: Option<PathBuf>,

    /// Which of the emitted files in the --shaders folder to render with.
    #[arg(long, value_enum, default_value_t = ShaderFormatArg::Wgsl, requires = "shaders")]
    pub shader_format: ShaderFormatArg,

    /// The PNG file to write (replaced only once the render has succeeded).
    #[arg(long, short = 'o', value_name = "FILE.png")]
    pub out: PathBuf,
}

/// The `--shader-format` values: `toon emit --target` names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ShaderFormatArg {
    /// `outline.wgsl`, `toon.wgsl`, compiled from the text by wgpu.
    Wgsl,
    /// `outline.vert.spv`, `outline.frag.spv`, `toon.vert.spv`, `toon.frag.spv`.
    #[value(name = "spirv")]
    SpirV,
}

impl From<ShaderFormatArg> for ShaderFormat {
    fn from(arg: ShaderFormatArg) -> Self {
        match arg {
            ShaderFormatArg::Wgsl => ShaderFormat::Wgsl,
            ShaderFormatArg::SpirV => ShaderFormat::SpirV,
        }
    }
}

pub fn run(args: RenderArgs) -> anyhow::Result<()> {
    check_png_path(&args.out)?;
    let scene = args.scene.load()?;
    let (shaders, engine, what) = match &args.shaders {
        None => {
            let engine = Engine::open(args.backend.backend)?;
            let what = engine.describe();
            (ShaderSet::Ir, engine, what)
        }
        Some(dir) => {
            let (shaders, engine) = open_emitted(dir, args.shader_format, args.backend.backend)?;
            let what = format!(
                "{} from the {} in `{}`",
                engine.describe(),
                shaders.describe(),
                dir.display()
            );
            (shaders, engine, what)
        }
    };
    let spinner = progress::spinner(format!(
        "rendering {}x{} on {what}",
        scene.width, scene.height
    ));
    let image = engine.render_with(&scene, true, &shaders);
    spinner.finish_and_clear();
    let image = image?;
    write_png(&args.out, &image)?;
    eprintln!("rendered {}x{} on {what}", image.width(), image.height());
    println!("{}", args.out.display());
    Ok(())
}

/// Reads the emitted `format` files in `dir` and opens the GPU to run them: emitted
/// shaders need a GPU, so `--backend auto` does not fall back to the CPU here and
/// `--backend cpu` is refused.
fn open_emitted(
    dir: &Path,
    format: ShaderFormatArg,
    backend: Backend,
) -> anyhow::Result<(ShaderSet, Engine)> {
    if backend == Backend::Cpu {
        bail!(
            "--shaders renders the emitted files on the GPU; leave out --backend cpu (the \
             CPU simulator runs the shader functions themselves, not emitted files)"
        );
    }
    let shaders = ShaderSet::from_dir(dir, format.into())
        .with_context(|| format!("could not read the shaders in `{}`", dir.display()))?;
    let gpu =
        Gpu::new().context("--shaders renders on the GPU, and no GPU adapter could be opened")?;
    Ok((shaders, Engine::Gpu(Box::new(gpu))))
}
