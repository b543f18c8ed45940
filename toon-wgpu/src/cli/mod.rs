//! The `toon` command, one file per subcommand.
//!
//! Public only so that the binary can call [`Cli::run`]; hidden from the documentation
//! and not part of the library's API.

mod accuracy;
mod animate;
mod bench;
mod common;
mod demo;
mod emit;
mod export;
mod motion;
mod progress;
mod render;
mod spirv_size;
mod stages;
mod variants;

use clap::{Parser, Subcommand};

/// toon: shading functions written once in Rust, exported to WGSL, GLSL ES 3.00,
/// SPIR-V, MSL and HLSL.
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
