//! `toon variants --program NAME`: what each pass of a registered program costs in
//! shader code, as `toon variants` measures toon's variants: the fragment stage's SPIR-V
//! instructions inside functions after `spirv-opt -O`, the GLSL ES lines of both stages,
//! the bindings it declares and the time to build and validate its IR.

use std::time::Instant;

use anyhow::Context;
use toon_core::export::{self, Target};

use super::spirv_size::optimized_function_instruction_count;

/// Prints one row per pass of the program `name`.
pub fn run(name: &str) -> anyhow::Result<()> {
    let program = super::library::program(name)?;
    let scratch =
        std::env::temp_dir().join(format!("toon-program-variants-{}", std::process::id()));
    let mut missing_tool = None;
    println!("program `{name}`: {} pass(es)", program.passes().len());
    println!(
        "{:<24} {:>11} {:>10} {:>10} bindings",
        "pass", "frag SPIR-V", "GLSL lines", "build ms"
    );
    for (pass, order) in program.passes().iter().zip(0..) {
        let start = Instant::now();
        let built = pass
            .build("default", order)
            .with_context(|| format!("could not build the pass `{}`", pass.name()))?;
        let build_ms = start.elapsed().as_secs_f64() * 1e3;
        let files = export::emit(
            std::slice::from_ref(&built),
            &[Target::GlslEs, Target::Spirv],
        )
        .with_context(|| format!("could not export the pass `{}`", pass.name()))?;
        let glsl_lines = super::variants::glsl_lines(&files);
        let fragment = files
            .iter()
            .find(|f| f.name == format!("{}.frag.spv", built.name))
            .context("the fragment stage was not emitted")?;
        let instructions = match optimized_function_instruction_count(&fragment.contents, &scratch)
        {
            Ok(n) => n.to_string(),
            Err(why) => {
                missing_tool.get_or_insert(why);
                "-".to_owned()
            }
        };
        let mut bindings: Vec<String> = built
            .module
            .global_variables
            .iter()
            .filter_map(|(_, g)| {
                g.binding
                    .as_ref()
                    .map(|b| format!("{}.{}", b.group, b.binding))
            })
            .collect();
        bindings.sort();
        println!(
            "{:<24} {:>11} {:>10} {:>10.2} {}",
            built.name,
            instructions,
            glsl_lines,
            build_ms,
            bindings.join(",")
        );
    }
    let _ = std::fs::remove_dir_all(&scratch);
    if let Some(why) = missing_tool {
        println!("(no SPIR-V instruction counts: {why})");
    }
    Ok(())
}
