//! Programs: the technique's entry points grouped into passes, each pass one naga module
//! ready for export or for a GPU pipeline.

pub mod effects;
pub mod forms;
pub mod interface;
pub mod numerics;
pub mod outline;
pub mod stages;
pub mod toon;
pub mod variants;

use naga::ShaderStage;

use crate::declare::{DeclareError, Entry, Pass, Program};
use crate::export::{Blend, CullFace, PassModule};
use crate::ir::{prune, IrError};
use effects::Effects;
use numerics::Numerics;

/// The outline pass's name: in file names, the manifest and [`PassModule::pass_name`].
pub const OUTLINE_PASS: &str = "outline";
/// The toon pass's name: in file names, the manifest and [`PassModule::pass_name`].
pub const TOON_PASS: &str = "toon";

/// A program that failed to build.
#[derive(Debug, thiserror::Error)]
pub enum ProgramError {
    /// A pass did not lower or validate.
    #[error("pass `{pass}`: {source}")]
    Pass {
        /// The pass.
        pass: &'static str,
        /// What went wrong, with Rust locations.
        source: IrError,
    },
    /// The declaration itself is wrong (a bug in toon, not in the program).
    #[error("the program's declaration: {0}")]
    Declaration(String),
    /// A pass no longer validated once its uniform blocks were cut down to the members
    /// the program reads (a bug in toon, not in the program).
    #[error("pass `{pass}` with its uniform blocks cut down: {message}")]
    Pruned {
        /// The pass (its name in the files: `outline`, `toon`, `toon.<variant key>`).
        pass: String,
        /// naga's validation message.
        message: String,
    },
}

/// The declaration of the program for `effects` and `numerics`: the outline pass (only
/// when the outline is on), then the toon pass, each with the state the technique draws
/// it with. Per object, the outline comes first (front faces culled, depth tested but
/// not written, so the hull never hides the object's own toon pass), then the toon pass
/// (back faces culled, depth tested and written), into an `Rgba8Unorm` target that
/// receives display-encoded colour (`gamma_convert` is the shader's last step). The
/// fading outline blends its coverage in. Everything else (semantics, ranges, colour
/// spaces, sampler state) is declared in the entry points' and types' source; only the
/// ramp's sampler follows the numerics' ramp filter here.
pub fn declaration(effects: Effects, numerics: Numerics) -> Program {
    let mut program = Program::new("toon");
    if effects.contains(Effects::OUTLINE) {
        let (vertex, fragment) = if effects.contains(Effects::THIN_FADE) {
            (
                Entry::new(
                    outline::outline_fade_vs::PATH,
                    ShaderStage::Vertex,
                    move |mb| outline::outline_fade_vs::ir(mb, effects),
                ),
                outline::outline_fade_fs::entry(),
            )
        } else {
            (
                Entry::new(outline::outline_vs::PATH, ShaderStage::Vertex, move |mb| {
                    outline::outline_vs::ir(mb, effects)
                }),
                outline::outline_fs::entry(),
            )
        };
        let blend = if effects.contains(Effects::THIN_FADE) {
            Blend::Alpha
        } else {
            Blend::Replace
        };
        program = program.pass(
            Pass::new(OUTLINE_PASS, vertex, fragment)
                .order(0)
                .cull(CullFace::Front)
                .depth_write(false)
                .blend(blend),
        );
    }
    program.pass(
        Pass::new(
            TOON_PASS,
            toon::toon_vs::entry(),
            Entry::new(toon::toon_fs::PATH, ShaderStage::Fragment, move |mb| {
                toon::toon_fs::ir(mb, effects, numerics)
            }),
        )
        .order(1)
        .cull(CullFace::Back)
        .sampler_state(
            0,
            interface::bindings::RAMP_SAMPLER,
            numerics.ramp_sampler_state(),
        ),
    )
}

/// The outline pass module (`outline_vs`, `outline_fs`).
pub fn outline_module() -> Result<naga::Module, IrError> {
    pass_module(
        &declaration(Effects::ALL, Numerics::default()),
        OUTLINE_PASS,
    )
}

/// The toon pass module of the full program (every effect on).
pub fn toon_module() -> Result<naga::Module, IrError> {
    toon_module_for(Effects::ALL)
}

/// The toon pass module built for `effects`: `toon_fs` lowers only the effects that are
/// on, and whatever that leaves unused (helper functions, texture and sampler bindings)
/// is dropped from the module.
pub fn toon_module_for(effects: Effects) -> Result<naga::Module, IrError> {
    toon_module_with(effects, Numerics::default())
}

/// [`toon_module_for`] with other numeric choices than the technique's
/// (`program::numerics`): the forms `toon accuracy` measures.
pub fn toon_module_with(effects: Effects, numerics: Numerics) -> Result<naga::Module, IrError> {
    pass_module(&declaration(effects, numerics), TOON_PASS)
}

/// The compacted module of the pass `name` of `program`.
fn pass_module(program: &Program, name: &str) -> Result<naga::Module, IrError> {
    let found = program
        .passes()
        .iter()
        .zip(0..)
        .find(|(p, _)| p.name() == name);
    let Some((pass, order)) = found else {
        return Err(IrError::Lowering {
            function: name.to_owned(),
            loc: crate::ir::Loc::new(file!(), line!(), column!()),
            message: format!("the program declares no `{name}` pass"),
        });
    };
    match pass.build("default", order) {
        Ok(built) => Ok(built.module),
        Err(DeclareError::Ir { source, .. }) => Err(source),
        Err(other) => Err(IrError::Lowering {
            function: name.to_owned(),
            loc: crate::ir::Loc::new(file!(), line!(), column!()),
            message: other.to_string(),
        }),
    }
}

/// The passes of the program for `effects`: the outline pass (only when the outline is
/// on), then the toon pass. `variant` names the variant in file headers and the
/// manifest.
pub fn program_for(effects: Effects, variant: &str) -> Result<Vec<PassModule>, ProgramError> {
    program_with(effects, Numerics::default(), variant)
}

/// [`program_for`] with other numeric choices than the technique's
/// (`program::numerics`): the toon pass is built with them, and the manifest's ramp
/// sampler state follows the ramp filter.
pub fn program_with(
    effects: Effects,
    numerics: Numerics,
    variant: &str,
) -> Result<Vec<PassModule>, ProgramError> {
    let declared = declaration(effects, numerics);
    let mut passes = Vec::new();
    for (pass, order) in declared.passes().iter().zip(0..) {
        passes.push(pass.build(variant, order).map_err(|e| match e {
            DeclareError::Ir { source, .. } => ProgramError::Pass {
                pass: if pass.name() == OUTLINE_PASS {
                    OUTLINE_PASS
                } else {
                    TOON_PASS
                },
                source,
            },
            other => ProgramError::Declaration(other.to_string()),
        })?);
    }
    // The full program keeps its blocks whole: their layout is the types' own, what
    // `UniformBlock::to_bytes` writes, so a host uploads those bytes as they are, and
    // repacks them for a variant from this program's layout (`ir::prune::Repack`). Its
    // options' members (the viewport, the depth offset) are left unread in it.
    if effects == Effects::ALL {
        return Ok(passes);
    }
    // The passes share one bind group, so a uniform block has one layout for both:
    // the members either pass reads.
    let used = passes
        .iter()
        .map(|p| prune::used_members(&p.module))
        .fold(prune::UsedMembers::new(), prune::union);
    for pass in &mut passes {
        if !prune::keep_members(&mut pass.module, &used) {
            continue;
        }
        naga::compact::compact(&mut pass.module, naga::compact::KeepUnused::No);
        // A cut is toon's own rewrite of a module that validated: check it here, so a
        // mistake in it is reported as such and not by a back end later.
        crate::ir::validate(&pass.module, naga::valid::Capabilities::default()).map_err(|e| {
            ProgramError::Pruned {
                pass: pass.name.clone(),
                message: crate::ir::describe_validation_error(&e),
            }
        })?;
    }
    Ok(passes)
}

/// The default material's program: every effect on, the outline pass, then the toon
/// pass.
pub fn default_program() -> Result<Vec<PassModule>, ProgramError> {
    program_for(Effects::ALL, "default")
}
