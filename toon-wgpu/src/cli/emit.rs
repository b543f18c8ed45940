//! `toon emit`: writes the program's shaders and `interface.json`: the default program,
//! a registered program (`--program NAME`), or with `--scene`, one set of files per
//! program variant the scene's materials use.

use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::builder::{PossibleValuesParser, TypedValueParser};
use toon_core::export::{self, EmitOptions, GlslFlavor, GlslOptions, Precision, Target};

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

    /// Write the program variants this scene's materials use (file names carry the
    /// variant key, e.g. `toon.halftone-softlight-ramp-gamma.frag`, unless the scene
    /// has only one) instead of the default program.
    #[arg(long, value_name = "FILE", conflicts_with = "program")]
    scene: Option<PathBuf>,

    /// Write the program of this name that the running `toon` registered (toon's own is
    /// `toon`; a crate's own `toon` bin registers its programs) instead of the default
    /// program.
    #[arg(long, value_name = "NAME")]
    program: Option<String>,

    #[command(flatten)]
    glsl: GlslArgs,
}

/// How the GLSL ES files are written (`docs/interface.md`, "GLSL ES options").
#[derive(Debug, Clone, clap::Args)]
pub struct GlslArgs {
    /// Default float precision of the GLSL ES fragment stage: `mediump` keeps only the
    /// screen-space halftone phase at highp.
    #[arg(long = "glsl-precision", value_name = "PRECISION", default_value = "highp",
          value_parser = PossibleValuesParser::new(["highp", "mediump"]).map(|s: String| s.parse::<Precision>().expect("listed")))]
    precision: Precision,

    /// GLSL ES dialect: `gles` (OpenGL ES 3.0) or `webgl2` (WebGL 2's extra rules checked).
    #[arg(long = "glsl-flavor", value_name = "FLAVOR", default_value = "gles",
          value_parser = PossibleValuesParser::new(["gles", "webgl2"]).map(|s: String| s.parse::<GlslFlavor>().expect("listed")))]
    flavor: GlslFlavor,

    /// Do not flip Y in the GLSL ES vertex stage: for drawing straight to the screen or a
    /// WebGL canvas (upright picture, counter-clockwise front faces) rather than into a
    /// texture that is read back.
    #[arg(long = "glsl-no-y-flip")]
    no_y_flip: bool,
}

impl GlslArgs {
    /// The export options these flags ask for.
    pub fn options(&self) -> EmitOptions {
        EmitOptions {
            glsl: GlslOptions {
                precision: self.precision,
                flavor: self.flavor,
                y_flip: !self.no_y_flip,
            },
        }
    }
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

    let passes = match (&args.scene, &args.program) {
        (_, Some(name)) => super::library::program(name)?
            .build()
            .with_context(|| format!("could not build the program `{name}`"))?,
        (None, None) => toon_core::program::default_program()
            .map_err(|e| anyhow::anyhow!("could not build the default program: {e}"))?,
        (Some(path), None) => {
            let scene = toon_core::scene::Scene::load_with(path, super::library::get())
                .with_context(|| format!("could not load the scene `{}`", path.display()))?;
            let mut programs: Vec<&str> = scene
                .objects
                .iter()
                .filter_map(|o| o.program.as_ref().map(|p| p.program.name()))
                .collect();
            programs.dedup();
            if !programs.is_empty() {
                anyhow::bail!(
                    "the scene `{}` draws objects with the programs {}, which --scene does \
                     not emit (it writes toon's variants); emit each with --program NAME",
                    path.display(),
                    programs.join(", ")
                );
            }
            scene
                .variants()
                .map_err(|e| anyhow::anyhow!("could not build the scene's program variants: {e}"))?
                .passes()
        }
    };
    for path in write_passes(&passes, &targets, &args.out, &args.glsl.options())? {
        println!("{}", path.display());
    }
    Ok(())
}

/// Writes the default program's passes for `targets`, plus `interface.json`, into
/// `out`; returns the paths written.
pub fn write_shaders(
    targets: &[Target],
    out: &Path,
    options: &EmitOptions,
) -> anyhow::Result<Vec<PathBuf>> {
    let passes = toon_core::program::default_program()
        .map_err(|e| anyhow::anyhow!("could not build the default program: {e}"))?;
    write_passes(&passes, targets, out, options)
}

/// Writes `passes` for `targets`, plus `interface.json`, into `out`; returns the paths
/// written.
fn write_passes(
    passes: &[export::PassModule],
    targets: &[Target],
    out: &Path,
    options: &EmitOptions,
) -> anyhow::Result<Vec<PathBuf>> {
    let files =
        export::emit_with(passes, targets, options).context("could not export the program")?;
    export::write_files(&files, out).with_context(|| {
        format!(
            "could not write the shaders into `{}`; choose a folder you can create and write to with --out",
            out.display()
        )
    })?;
    Ok(files.iter().map(|file| out.join(&file.name)).collect())
}
