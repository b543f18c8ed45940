//! `toon emit`: writes the default program's shaders and `interface.json`.

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::builder::{PossibleValuesParser, TypedValueParser};
use toon_core::export::{self, Target};

/// Write the default program's passes for the chosen targets, plus `interface.json`
/// (what a host must bind, for every target).
#[derive(Debug, clap::Args)]
pub struct EmitArgs {
    /// Targets to write; repeat the option or separate with commas.
    #[arg(
        long = "target",
        short = 't',
        value_name = "TARGET",
        value_delimiter = ',',
        default_value = "all",
        value_parser = target_parser(),
    )]
    targets: Vec<Choice>,

    /// The folder to write into (created if missing; only the emitted files are replaced).
    #[arg(long, short = 'o', value_name = "DIR")]
    out: PathBuf,
}

/// One `--target` value: a target, or `all` of them.
#[derive(Debug, Clone, Copy)]
enum Choice {
    One(Target),
    All,
}

fn target_parser() -> impl TypedValueParser<Value = Choice> {
    let names = Target::all().map(Target::name).into_iter().chain(["all"]);
    PossibleValuesParser::new(names).map(|name: String| match name.parse() {
        Ok(target) => Choice::One(target),
        Err(_) => Choice::All,
    })
}

pub fn run(args: EmitArgs) -> anyhow::Result<()> {
    let mut targets = Vec::new();
    for choice in &args.targets {
        match *choice {
            Choice::One(target) => targets.push(target),
            Choice::All => targets.extend(Target::all()),
        }
    }

    for path in write_shaders(&targets, &args.out)? {
        println!("{}", path.display());
    }
    Ok(())
}

/// Writes the default program's passes for `targets`, plus `interface.json`, into
/// `out`; returns the paths written.
pub fn write_shaders(targets: &[Target], out: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let passes = toon_core::program::default_program()
        .map_err(|e| anyhow::anyhow!("could not build the default program: {e}"))?;
    let files = export::emit(&passes, targets).context("could not export the default program")?;
    export::write_files(&files, out).with_context(|| {
        format!(
            "could not write the shaders into `{}`; choose a folder you can create and write to with --out",
            out.display()
        )
    })?;
    Ok(files.iter().map(|file| out.join(&file.name)).collect())
}
