//! Renders a scene with the GLSL ES 3.00 files of any program, as `toon emit` (or a
//! user crate's `toon emit --program NAME`) wrote them, on OpenGL ES 3, bound only
//! through the `interface.json` next to them: what an app on a phone does with those
//! files, in a form that runs on a desktop without a display.
//!
//! ```sh
//! cargo run --release -- emit --out out/shaders
//! cargo run --release --example gles_host -- --shaders out/shaders --out gles.png
//! ```
//!
//! Every input is bound by what the manifest says it means: vertex inputs by semantic
//! from the scene's meshes, uniform members by semantic from its camera, objects and
//! light, the rest by name from each object's parameters (defaults and ranges from the
//! manifest), textures by name, and each pass's pipeline state as declared. This binary
//! knows toon's programs ([`toon_wgpu::cli::toon_programs`]); a crate with programs of
//! its own draws their scenes through [`run_with`] and its own library.
//!
//! The context comes from EGL's surfaceless platform (Mesa: `libegl1 libegl-mesa0
//! libgles2`); an app would use the one its view gives it. Everything after that, in
//! `gles_host/`, is what it would do: `program.rs` compiles and binds each pass as the
//! manifest says, `feed.rs` checks that every input is one it can feed, `frame.rs`
//! uploads and draws.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use toon_core::declare::Library;
use toon_core::scene::Scene;

#[path = "gles_host/host.rs"]
pub mod host;

use host::{Host, HostError};

/// Render a scene through OpenGL ES 3 with the shaders of `toon emit`.
#[derive(Parser, Debug)]
#[command(name = "gles_host")]
pub struct Args {
    /// The folder `toon emit --out` wrote: interface.json, and `P.vert` and `P.frag`
    /// for each pass `P` it lists.
    #[arg(long)]
    pub shaders: PathBuf,
    /// A scene file (TOML) whose objects the folder's program draws; the built-in
    /// default scene if left out.
    #[arg(long)]
    pub scene: Option<PathBuf>,
    /// Output width in pixels (the scene's own if left out).
    #[arg(long)]
    pub width: Option<u32>,
    /// Output height in pixels (the scene's own if left out).
    #[arg(long)]
    pub height: Option<u32>,
    /// The PNG to write.
    #[arg(long)]
    pub out: PathBuf,
}

/// Renders as `args` say with toon's programs and writes the PNG; returns a line saying
/// what was done.
pub fn run(args: &Args) -> Result<String, HostError> {
    run_with(args, &toon_wgpu::cli::toon_programs())
}

/// [`run`] with the programs a scene's `[object.program] name = ".."` may name: a crate
/// that declares its own passes its library, and draws its programs' scenes from the
/// folders it emitted them into.
pub fn run_with(args: &Args, programs: &Library) -> Result<String, HostError> {
    let shaders = host::ShaderFiles::load(&args.shaders)?;
    let scene = match &args.scene {
        Some(path) => {
            Scene::load_with(path, programs).map_err(|e| HostError::Scene(e.to_string()))?
        }
        None => Scene::default_scene(),
    };
    let width = args.width.unwrap_or(scene.width);
    let height = args.height.unwrap_or(scene.height);
    let scene = scene
        .with_resolution(width, height)
        .map_err(|e| HostError::Scene(e.to_string()))?;
    let host = Host::from_files(&shaders)?;
    let image = host.render(&scene)?;
    image
        .save_with_format(&args.out, image::ImageFormat::Png)
        .map_err(|e| {
            HostError::Output(format!(
                "cannot write `{}`: {e}; give --out a writable .png path",
                args.out.display()
            ))
        })?;
    Ok(format!(
        "wrote {} ({width}x{height}) with the passes {} in {} on {}",
        args.out.display(),
        host.passes().join(", "),
        args.shaders.display(),
        host.renderer()
    ))
}

fn main() -> ExitCode {
    let args = Args::parse();
    match run(&args) {
        Ok(done) => {
            println!("{done}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
