//! `toon variants`: the program variants a scene's materials use, and what each costs in
//! shader code.

use std::path::{Path, PathBuf};

use super::progress;
use super::spirv_size::optimized_function_instruction_count;
use anyhow::Context;
use indicatif::ProgressBar;
use toon_core::export::{self, Target};
use toon_core::program::effects::Effects;
use toon_core::program::numerics::{Forms, Numerics};
use toon_core::program::variants::Variant;
use toon_core::scene::Scene;

/// Print a table of the scene's program variants: key, the objects using it, the toon
/// fragment shader's SPIR-V instructions inside functions after `spirv-opt -O`, the
/// GLSL ES line count of both passes, the bindings the toon pass declares, and the
/// build time; then, for comparison, the instruction count of the chapter's literal
/// program (the `shading::paper` forms with every effect on).
#[derive(Debug, clap::Args)]
pub struct VariantsArgs {
    /// A scene file (TOML); the built-in default scene when left out.
    #[arg(long, value_name = "FILE", conflicts_with = "program")]
    scene: Option<PathBuf>,

    /// Measure each pass of the program of this name that the running `toon`
    /// registered, instead of a scene's variants.
    #[arg(long, value_name = "NAME")]
    program: Option<String>,
}

/// What one variant costs, measured on its emitted files.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct VariantCost {
    /// The toon pass's fragment stage's instructions inside functions after
    /// `spirv-opt -O` (`spirv_size::optimized_function_instruction_count`), or
    /// why it is missing.
    pub fragment_instructions: Result<usize, String>,
    /// Lines of GLSL ES in all of the variant's `.vert` and `.frag` files.
    pub glsl_lines: usize,
    /// The `@binding`s the toon pass declares.
    pub toon_bindings: Vec<u32>,
}

pub fn run(args: VariantsArgs) -> anyhow::Result<()> {
    if let Some(name) = &args.program {
        return super::program_variants::run(name);
    }
    let scene = match &args.scene {
        Some(path) => Scene::load_with(path, super::library::get())
            .with_context(|| format!("could not load the scene `{}`", path.display()))?,
        None => Scene::default_scene(),
    };
    let variants = scene
        .variants()
        .map_err(|e| anyhow::anyhow!("could not build the scene's program variants: {e}"))?;
    let scratch = std::env::temp_dir().join(format!("toon-variants-{}", std::process::id()));
    // Each variant is emitted and its SPIR-V optimised by `spirv-opt` (about 70 ms on a
    // 2-core machine): a scene whose materials use many effect sets takes seconds.
    let bar = progress::bar(
        variants.variants.len() as u64 + 1,
        "emitting and counting variants",
    );
    let measured = measure_all(&variants.variants, &scratch, &bar);
    bar.finish_and_clear();
    let _ = std::fs::remove_dir_all(&scratch);
    let (rows, paper) = measured?;
    let mut missing_tool = None;
    for (_, cost) in &rows {
        if let Err(why) = &cost.fragment_instructions {
            missing_tool.get_or_insert_with(|| why.clone());
        }
    }

    println!(
        "{} variant(s) for {} object(s)",
        variants.variants.len(),
        scene.objects.len()
    );
    println!(
        "{:<46} {:>10} {:>10} {:>10} {:<22} objects",
        "variant", "frag SPIR-V", "GLSL lines", "build ms", "toon bindings"
    );
    for (variant, cost) in rows {
        let instructions = match cost.fragment_instructions {
            Ok(n) => n.to_string(),
            Err(_) => "-".to_owned(),
        };
        let bindings: Vec<String> = cost.toon_bindings.iter().map(u32::to_string).collect();
        println!(
            "{:<46} {:>10} {:>10} {:>10.2} {:<22} {}",
            variant.effects.key(),
            instructions,
            cost.glsl_lines,
            variant.build_time.as_secs_f64() * 1e3,
            bindings.join(","),
            variant.objects.join(", ")
        );
    }
    match paper {
        Ok(n) => println!(
            "the chapter's literal program ({}, every effect): {n} frag SPIR-V instructions",
            paper_numerics()
        ),
        Err(why) => {
            missing_tool.get_or_insert(why);
        }
    }
    if let Some(why) = missing_tool {
        println!("(no SPIR-V instruction counts: {why})");
    }
    Ok(())
}

/// Each variant with its cost, and the chapter's literal program's instructions (as
/// [`paper_instructions`]).
type Measured<'a> = (Vec<(&'a Variant, VariantCost)>, Result<usize, String>);

/// Every variant's cost, then the chapter's literal program's instructions, one step
/// of `bar` each.
fn measure_all<'a>(
    variants: &'a [Variant],
    scratch: &Path,
    bar: &ProgressBar,
) -> anyhow::Result<Measured<'a>> {
    let mut rows = Vec::new();
    for variant in variants {
        rows.push((variant, measure(variant, scratch)?));
        bar.inc(1);
    }
    let paper = paper_instructions(scratch)?;
    bar.inc(1);
    Ok((rows, paper))
}

/// The numerics of the chapter's literal program: the `shading::paper` forms.
fn paper_numerics() -> Numerics {
    Numerics {
        forms: Forms::Paper,
        ..Numerics::default()
    }
}

/// The toon fragment stage's instructions (as [`VariantCost::fragment_instructions`])
/// of the chapter's literal program: the `paper` forms with every effect on, the
/// chapter's Listing 3.2. The outer error is a program that does not build; the inner
/// one, why it could not be counted.
pub fn paper_instructions(scratch: &Path) -> anyhow::Result<Result<usize, String>> {
    let passes = toon_core::program::program_with(Effects::ALL, paper_numerics(), "paper")
        .context("could not build the chapter's literal program")?;
    let files =
        export::emit(&passes, &[Target::Spirv]).context("could not export the literal program")?;
    let fragment = files
        .iter()
        .find(|f| f.name == "toon.frag.spv")
        .context("the literal program's toon fragment stage was not emitted")?;
    Ok(optimized_function_instruction_count(
        &fragment.contents,
        scratch,
    ))
}

/// Emits `variant` and measures its files.
pub fn measure(variant: &Variant, scratch: &Path) -> anyhow::Result<VariantCost> {
    let files = export::emit(&variant.passes, &[Target::GlslEs, Target::Spirv])
        .context("could not export the variant")?;
    let toon = variant
        .passes
        .iter()
        .find(|p| p.pass_name() == toon_core::program::TOON_PASS)
        .expect("every variant has a toon pass");
    let glsl_lines = glsl_lines(&files);
    let fragment = files
        .iter()
        .find(|f| f.name == format!("{}.frag.spv", toon.name))
        .expect("the toon fragment stage was emitted");
    let mut toon_bindings: Vec<u32> = toon
        .module
        .global_variables
        .iter()
        .filter_map(|(_, g)| g.binding.as_ref().map(|b| b.binding))
        .collect();
    toon_bindings.sort_unstable();
    Ok(VariantCost {
        fragment_instructions: optimized_function_instruction_count(&fragment.contents, scratch),
        glsl_lines,
        toon_bindings,
    })
}

/// Lines of GLSL ES in all of `files`' `.vert` and `.frag` files.
pub fn glsl_lines(files: &[export::EmittedFile]) -> usize {
    files
        .iter()
        .filter(|f| f.name.ends_with(".vert") || f.name.ends_with(".frag"))
        .map(|f| String::from_utf8_lossy(&f.contents).lines().count())
        .sum()
}
