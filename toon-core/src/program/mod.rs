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

use std::collections::HashMap;

use crate::export::{Blend, CullFace, HostSetup, PassModule, PipelineState};
use crate::ir::{prune, IrError, ModuleBuilder};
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

/// The outline pass module (`outline_vs`, `outline_fs`).
pub fn outline_module() -> Result<naga::Module, IrError> {
    build_outline(Effects::ALL).map(|(module, _)| module)
}

fn build_outline(
    effects: Effects,
) -> Result<(naga::Module, HashMap<String, &'static str>), IrError> {
    built(|mb| {
        if effects.contains(Effects::THIN_FADE) {
            outline::outline_fade_vs::ir(mb, effects);
            outline::outline_fade_fs::ir(mb);
        } else {
            outline::outline_vs::ir(mb, effects);
            outline::outline_fs::ir(mb);
        }
    })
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
    build_toon(effects, numerics).map(|(module, _)| module)
}

fn build_toon(
    effects: Effects,
    numerics: Numerics,
) -> Result<(naga::Module, HashMap<String, &'static str>), IrError> {
    built(|mb| {
        toon::toon_vs::ir(mb);
        toon::toon_fs::ir(mb, effects, numerics);
    })
}

/// The module `add` builds, compacted, with the Rust paths of its functions.
fn built(
    add: impl FnOnce(&mut ModuleBuilder),
) -> Result<(naga::Module, HashMap<String, &'static str>), IrError> {
    let mut mb = ModuleBuilder::new();
    add(&mut mb);
    let paths = mb.source_paths();
    mb.finish().map(|module| (compacted(module), paths))
}

/// `module` without the functions, globals, types and constants its entry points do not
/// use (naga's compaction). A binding a variant does not read is thereby not declared,
/// so hosts need not bind it.
fn compacted(mut module: naga::Module) -> naga::Module {
    naga::compact::compact(&mut module, naga::compact::KeepUnused::No);
    module
}

/// How the technique draws a pass: per object, the outline (order 0, front faces culled,
/// depth tested but not written, so the hull never hides the object's own toon pass)
/// then the toon pass (order 1, back faces culled, depth tested and written), into an
/// `Rgba8Unorm` target that receives display-encoded colour (`gamma_convert` is the
/// shader's last step).
fn pipeline_state(order: u32, cull: CullFace, depth_write: bool, blend: Blend) -> PipelineState {
    PipelineState {
        blend,
        order,
        cull,
        depth_compare: Some("less".to_owned()),
        depth_write,
        color_format: "rgba8unorm".to_owned(),
        color_encoding: "display".to_owned(),
    }
}

/// The Rust paths of the shader functions a pass is built from, for file headers: its
/// entry points, then its helper functions grouped by the Rust module that defines them
/// (`paths`, from [`ModuleBuilder::source_paths`]), each group's names in module order.
/// Groups closer to the entry points come first: a module lists callees before their
/// callers, so a group whose last function comes later is called from nearer the top.
fn sources(
    entries: &[&str],
    module: &naga::Module,
    paths: &HashMap<String, &'static str>,
) -> Vec<String> {
    let mut sources: Vec<String> = entries.iter().map(|s| s.to_string()).collect();
    // (the defining module, its functions' names, the index of its last function)
    let mut groups: Vec<(&str, Vec<&str>, usize)> = Vec::new();
    let names = module
        .functions
        .iter()
        .filter_map(|(_, f)| f.name.as_deref());
    for (at, name) in names.enumerate() {
        let Some(home) = paths
            .get(name)
            .and_then(|p| p.rsplit_once("::"))
            .map(|(m, _)| m)
        else {
            sources.push(name.to_owned());
            continue;
        };
        match groups.iter_mut().find(|g| g.0 == home) {
            Some(group) => {
                group.1.push(name);
                group.2 = at;
            }
            None => groups.push((home, vec![name], at)),
        }
    }
    groups.sort_by_key(|g| std::cmp::Reverse(g.2));
    for (module_path, names, _) in groups {
        match names.as_slice() {
            [one] => sources.push(format!("{module_path}::{one}")),
            many => sources.push(format!("{module_path}::{{{}}}", many.join(", "))),
        }
    }
    sources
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
    let bindings = interface::binding_setup_with(numerics.ramp_sampler_state());
    let mut passes = Vec::new();
    if effects.contains(Effects::OUTLINE) {
        let (outline, outline_paths) =
            build_outline(effects).map_err(|source| ProgramError::Pass {
                pass: OUTLINE_PASS,
                source,
            })?;
        passes.push(PassModule {
            name: OUTLINE_PASS.into(),
            source_functions: sources(
                &if effects.contains(Effects::THIN_FADE) {
                    [
                        outline::outline_fade_vs::PATH,
                        outline::outline_fade_fs::PATH,
                    ]
                } else {
                    [outline::outline_vs::PATH, outline::outline_fs::PATH]
                },
                &outline,
                &outline_paths,
            ),
            module: outline,
            variant: variant.to_owned(),
            highp_functions: Vec::new(),
            host: HostSetup {
                bindings: bindings.clone(),
                // The fading outline blends its coverage in.
                pipeline: Some(pipeline_state(
                    0,
                    CullFace::Front,
                    false,
                    if effects.contains(Effects::THIN_FADE) {
                        Blend::Alpha
                    } else {
                        Blend::Replace
                    },
                )),
                member_ranges: interface::member_ranges(),
            },
        });
    }
    let (toon, toon_paths) =
        build_toon(effects, numerics).map_err(|source| ProgramError::Pass {
            pass: TOON_PASS,
            source,
        })?;
    passes.push(PassModule {
        name: TOON_PASS.into(),
        source_functions: sources(
            &[toon::toon_vs::PATH, toon::toon_fs::PATH],
            &toon,
            &toon_paths,
        ),
        highp_functions: crate::ir::highp_functions(&toon),
        module: toon,
        variant: variant.to_owned(),
        host: HostSetup {
            bindings,
            pipeline: Some(pipeline_state(1, CullFace::Back, true, Blend::Replace)),
            member_ranges: interface::member_ranges(),
        },
    });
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
