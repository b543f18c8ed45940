//! The `toon` command, one file per subcommand, and [`main`], which runs it with a
//! library of programs: toon's own binary registers toon's program, and a crate's own
//! `src/bin/toon.rs` registers its programs, so every command serves them:
//!
//! ```no_run
//! // src/bin/toon.rs of a crate that declares `gooch::program()`:
//! # mod gooch { pub fn program() -> toon_core::declare::Program { toon_core::program::declaration(Default::default(), Default::default()) } }
//! fn main() -> std::process::ExitCode {
//!     let programs = toon_core::declare::Library::new().with(gooch::program());
//!     toon_wgpu::cli::main(programs)
//! }
//! ```
//!
//! Everything else in this module is the command's own and not API.

mod accuracy;
mod animate;
mod bench;
mod common;
mod demo;
mod emit;
mod export;
pub mod library;
mod motion;
mod program_variants;
mod progress;
mod render;
mod spirv_size;
mod stages;
mod variants;

use std::process::ExitCode;

/// What `toon export --engine three` writes, for a scene a host or a test already holds
/// (one with library programs loaded by [`toon_core::scene::Scene::load_with`]).
pub use export::write_three;

use clap::{Parser, Subcommand};
use toon_core::declare::Library;

/// Runs the `toon` command line with `programs` registered: parses the arguments, runs
/// the subcommand, and reports an error with every cause on stderr (exit status 1).
pub fn main(programs: Library) -> ExitCode {
    give_mesa_a_runtime_dir();
    library::set(programs);
    match Cli::parse().run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err}");
            for cause in err.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            ExitCode::FAILURE
        }
    }
}

/// toon's own programs: the technique, every effect on (`--program toon`).
pub fn toon_programs() -> Library {
    Library::new().with(toon_core::program::declaration(
        toon_core::program::effects::Effects::ALL,
        toon_core::program::numerics::Numerics::default(),
    ))
}

/// Points `XDG_RUNTIME_DIR` at a private empty folder where it is unset or not a folder.
///
/// Mesa's Vulkan device-select layer looks for a display server when it loads, and where
/// the variable is missing (a container, CI, an ssh session) it prints `error:
/// XDG_RUNTIME_DIR is invalid or not set in the environment.` before a run that then
/// works. toon draws offscreen and never needs a display: in an empty folder the layer
/// finds none and says nothing. A folder the user set is left alone.
fn give_mesa_a_runtime_dir() {
    const VAR: &str = "XDG_RUNTIME_DIR";
    if std::env::var_os(VAR).is_some_and(|dir| std::path::Path::new(&dir).is_dir()) {
        return;
    }
    let user = std::env::var("USER").unwrap_or_else(|_| "user".to_owned());
    let dir = std::env::temp_dir().join(format!("toon-runtime-{user}"));
    let mut builder = std::fs::DirBuilder::new();
    builder.recursive(true);
    #[cfg(unix)]
    std::os::unix::fs::DirBuilderExt::mode(&mut builder, 0o700);
    // Without the folder the layer prints its line and the run goes on as before.
    if builder.create(&dir).is_ok() {
        // Sound: this runs before `main` parses the arguments, before any thread exists
        // that could read the environment at the same time.
        std::env::set_var(VAR, &dir);
    }
}

/// toon: shading functions written once in Rust, exported to WGSL, GLSL ES 3.00,
/// SPIR-V, MSL and HLSL.
#[doc(hidden)]
#[derive(Debug, Parser)]
#[command(
    name = "toon",
    version,
    about = "toon: shading functions written once in Rust, rendered on the GPU and on a CPU simulator, exported to WGSL, GLSL ES 3.00, SPIR-V, MSL and HLSL"
)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    Emit(emit::EmitArgs),
    Render(render::RenderArgs),
    Stages(stages::StagesArgs),
    Bench(bench::BenchArgs),
    Demo(demo::DemoArgs),
    Variants(variants::VariantsArgs),
    Accuracy(accuracy::AccuracyArgs),
    Animate(animate::AnimateArgs),
    Motion(motion::MotionArgs),
    Export(export::ExportArgs),
}

impl Cli {
    /// Runs the chosen subcommand.
    pub fn run(self) -> anyhow::Result<()> {
        match self.command {
            Command::Emit(args) => emit::run(args),
            Command::Render(args) => render::run(args),
            Command::Stages(args) => stages::run(args),
            Command::Bench(args) => bench::run(args),
            Command::Demo(args) => demo::run(args),
            Command::Variants(args) => variants::run(args),
            Command::Accuracy(args) => accuracy::run(args),
            Command::Animate(args) => animate::run(args),
            Command::Motion(args) => motion::run(args),
            Command::Export(args) => export::run(args),
        }
    }
}
