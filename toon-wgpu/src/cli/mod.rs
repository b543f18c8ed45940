//! The command line: one file per subcommand.

mod emit;

use clap::{Parser, Subcommand};

/// toon: shading functions written once in Rust, exported to WGSL, GLSL ES 3.00,
/// SPIR-V, MSL and HLSL.
#[derive(Debug, Parser)]
#[command(name = "toon", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    Emit(emit::EmitArgs),
}

impl Cli {
    /// Runs the chosen subcommand.
    pub fn run(self) -> anyhow::Result<()> {
        match self.command {
            Command::Emit(args) => emit::run(args),
        }
    }
}
