//! What the scene commands share: the scene options, choosing and opening a backend,
//! rendering on the CPU simulator, and writing files so that a failed command never
//! leaves a partial one.

use std::ffi::OsString;
use std::fs;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use image::RgbaImage;
use toon_core::dsl::lanes::Vec4x4;
use toon_core::program::stages::{self, Stage};
use toon_core::program::toon::ToonVaryingsLanes;
use toon_core::scene::Scene;
use toon_core::sim::{self, SimOptions, ToonContext, ToonFragment};

use crate::gpu::Gpu;
use crate::render::{adapter_description, GpuRenderer, RenderOptions, ShaderSet};

/// Which scene, at which resolution.
#[derive(Debug, Clone, clap::Args)]
pub struct SceneArgs {
    /// A scene file (TOML); the built-in default scene when left out.
    #[arg(long, value_name = "FILE")]
    pub scene: Option<PathBuf>,

    /// Output width in pixels (default: the scene's).
    #[arg(long, value_name = "W")]
    pub width: Option<u32>,

    /// Output height in pixels (default: the scene's).
    #[arg(long, value_name = "H")]
    pub height: Option<u32>,
}

impl SceneArgs {
    /// The scene, loaded and checked, at the requested resolution.
    pub fn load(&self) -> anyhow::Result<Scene> {
        let scene = match &self.scene {
            Some(path) => Scene::load_with(path, super::library::get())
                .with_context(|| format!("could not load the scene `{}`", path.display()))?,
            None => Scene::default_scene(),
        };
        if self.width.is_none() && self.height.is_none() {
            return Ok(scene);
        }
        let width = self.width.unwrap_or(scene.width);
        let height = self.height.unwrap_or(scene.height);
        scene
            .with_resolution(width, height)
            .with_context(|| format!("cannot render at {width}x{height}"))
    }
}

/// Where a scene is rendered.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Backend {
    /// The GPU when an adapter exists (a software one counts), otherwise the CPU.
    Auto,
    /// wgpu on a GPU adapter; an error when there is none.
    Gpu,
    /// toon's CPU simulator of the same shader functions.
    Cpu,
}

/// The `--backend` option.
#[derive(Debug, Clone, Copy, clap::Args)]
pub struct BackendArg {
    /// Where to render.
    #[arg(long, value_enum, default_value_t = Backend::Auto)]
    pub backend: Backend,
}

/// A backend that is ready to render.
pub enum Engine {
    /// A GPU device (boxed: it is large, and an engine is moved around).
    Gpu(Box<Gpu>),
    /// The CPU simulator.
    Cpu,
}

impl Engine {
    /// Opens the chosen backend. `auto` falls back to the CPU, and says so on stderr,
    /// when no GPU adapter can be opened; `gpu` never does.
    pub fn open(backend: Backend) -> anyhow::Result<Engine> {
        match backend {
            Backend::Cpu => Ok(Engine::Cpu),
            Backend::Gpu => Gpu::new()
                .map(|gpu| Engine::Gpu(Box::new(gpu)))
                .context("--backend gpu needs a GPU adapter, and none could be opened"),
            Backend::Auto => match Gpu::new() {
                Ok(gpu) => Ok(Engine::Gpu(Box::new(gpu))),
                Err(why) => {
                    eprintln!("no GPU adapter could be opened, so the CPU renders ({why})");
                    Ok(Engine::Cpu)
                }
            },
        }
    }

    /// The backend in words, e.g. `gpu (llvmpipe (LLVM 15.0.6, 256 bits), Vulkan)` or
    /// `cpu (2 threads)`.
    pub fn describe(&self) -> String {
        match self {
            Engine::Gpu(gpu) => format!("gpu ({})", adapter_description(gpu)),
            Engine::Cpu => {
                let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
                format!(
                    "cpu ({threads} thread{})",
                    if threads == 1 { "" } else { "s" }
                )
            }
        }
    }

    /// One frame of `scene`, with or without the outline pass.
    pub fn render(&self, scene: &Scene, outline: bool) -> anyhow::Result<RgbaImage> {
        self.render_with(scene, outline, &ShaderSet::Ir)
    }

    /// One frame of `scene` drawn with `shaders`; only the GPU runs emitted files.
    pub fn render_with(
        &self,
        scene: &Scene,
        outline: bool,
        shaders: &ShaderSet,
    ) -> anyhow::Result<RgbaImage> {
        match self {
            Engine::Gpu(gpu) => {
                let renderer = GpuRenderer::from_shaders(gpu, shaders).with_context(|| {
                    format!(
                        "could not build the GPU pipelines from the {}",
                        shaders.describe()
                    )
                })?;
                let frame = renderer
                    .render(scene, &RenderOptions { outline })
                    .context("the GPU render failed")?;
                Ok(frame.image)
            }
            Engine::Cpu if matches!(shaders, ShaderSet::Ir) => render_cpu(scene, outline),
            Engine::Cpu => bail!(
                "the CPU simulator runs the shader functions themselves, not the {}",
                shaders.describe()
            ),
        }
    }
}

/// One frame of `scene` on the CPU simulator.
pub fn render_cpu(scene: &Scene, outline: bool) -> anyhow::Result<RgbaImage> {
    let options = SimOptions {
        outline,
        ..SimOptions::default()
    };
    sim::render(scene, &options).context("the CPU render failed")
}

/// One stage of the technique (Figure 3.4) of `scene` on the CPU simulator: the
/// stage's fragment program (the quad twin of its entry point in
/// `toon_core::program::stages`) in place of the toon pass.
pub fn render_cpu_stage(scene: &Scene, stage: Stage) -> anyhow::Result<RgbaImage> {
    /// A stage's quad twin as the simulator's toon fragment stage.
    macro_rules! fragment {
        ($stage:ident) => {
            &|cx: &ToonContext<'_>, v: ToonVaryingsLanes| -> Vec4x4 {
                stages::$stage::quad(
                    v,
                    cx.uniforms,
                    cx.material,
                    &cx.maps.diffuse,
                    &cx.maps.ramp,
                    &cx.maps.emission,
                    &cx.linear_sampler,
                    &cx.ramp_sampler,
                )
            }
        };
    }
    let fragment: &ToonFragment<'_> = match stage {
        Stage::Albedo => fragment!(stage_albedo_fs),
        Stage::FlatRamp => fragment!(stage_flat_ramp_fs),
        Stage::SoftLight => fragment!(stage_soft_light_fs),
        Stage::Halftone => fragment!(stage_halftone_fs),
        Stage::Outline => fragment!(stage_outline_fs),
        Stage::Final => &sim::toon_fragment,
    };
    let options = SimOptions {
        outline: stage.outline(),
        ..SimOptions::default()
    };
    sim::render_with(scene, &options, fragment)
        .with_context(|| format!("the CPU render of stage {} failed", stage.label()))
}

/// Refuses an output path that cannot become a PNG file, before any work is done.
pub fn check_png_path(path: &Path) -> anyhow::Result<()> {
    let is_png = path
        .extension()
        .is_some_and(|ext| ext.eq_ignore_ascii_case("png"));
    if !is_png {
        bail!(
            "`{}` does not end in .png; give --out a PNG file name",
            path.display()
        );
    }
    if path.is_dir() {
        bail!(
            "`{}` is a folder; give --out a PNG file name",
            path.display()
        );
    }
    Ok(())
}

/// Writes `image` as a PNG to `path` all at once, as [`write_atomically`] does.
pub fn write_png(path: &Path, image: &RgbaImage) -> anyhow::Result<()> {
    write_atomically(path, |out| {
        image.write_to(out, image::ImageFormat::Png)?;
        Ok(())
    })
}

/// Writes a file all at once: `write` fills a temporary file in the same folder as
/// `path` (created if missing), which is then renamed over `path`. On any error the
/// temporary file is removed and an existing `path` is left as it was.
pub fn write_atomically(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<fs::File>) -> anyhow::Result<()>,
) -> anyhow::Result<()> {
    let file_name = path
        .file_name()
        .with_context(|| format!("`{}` names no file", path.display()))?;
    let dir = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent.to_path_buf(),
        _ => PathBuf::from("."),
    };
    fs::create_dir_all(&dir)
        .with_context(|| format!("could not create the folder `{}`", dir.display()))?;
    let mut temp_name = OsString::from(".");
    temp_name.push(file_name);
    temp_name.push(format!(".{}.tmp", std::process::id()));
    let temp = dir.join(temp_name);
    let written = (|| -> anyhow::Result<()> {
        let file = fs::File::create(&temp)?;
        let mut out = BufWriter::new(file);
        write(&mut out)?;
        out.flush()?;
        out.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        fs::rename(&temp, path)?;
        Ok(())
    })();
    if written.is_err() {
        let _ = fs::remove_file(&temp);
    }
    written.with_context(|| format!("could not write `{}`", path.display()))
}
