//! Programs: the technique's entry points grouped into passes, each pass one naga module
//! ready for export or for a GPU pipeline.

pub mod interface;
pub mod outline;
pub mod stages;
pub mod toon;

use crate::export::{CullFace, HostSetup, PassModule, PipelineState};
use crate::ir::{IrError, ModuleBuilder};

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
}

/// The outline pass module (`outline_vs`, `outline_fs`).
pub fn outline_module() -> Result<naga::Module, IrError> {
    let mut mb = ModuleBuilder::new();
    outline::outline_vs::ir(&mut mb);
    outline::outline_fs::ir(&mut mb);
    mb.finish()
}

/// The toon pass module (`toon_vs`, `toon_fs`).
pub fn toon_module() -> Result<naga::Module, IrError> {
    let mut mb = ModuleBuilder::new();
    toon::toon_vs::ir(&mut mb);
    toon::toon_fs::ir(&mut mb);
    mb.finish()
}

/// How the technique draws a pass: per object, the outline (order 0, front faces culled,
/// depth tested but not written, so the hull never hides the object's own toon pass)
/// then the toon pass (order 1, back faces culled, depth tested and written), into an
/// `Rgba8Unorm` target that receives display-encoded colour (`gamma_convert` is the
/// shader's last step).
fn pipeline_state(order: u32, cull: CullFace, depth_write: bool) -> PipelineState {
    PipelineState {
        order,
        cull,
        depth_compare: Some("less".to_owned()),
        depth_write,
        color_format: "rgba8unorm".to_owned(),
        color_encoding: "display".to_owned(),
    }
}

/// The Rust paths of the shader functions a pass is built from, for file headers.
fn sources(pass: &str) -> Vec<String> {
    let functions: &[&str] = match pass {
        "outline" => &[
            "toon_core::program::outline::outline_vs",
            "toon_core::program::outline::outline_fs",
            "toon_core::shading::outline_width",
        ],
        _ => &[
            "toon_core::program::toon::toon_vs",
            "toon_core::program::toon::toon_fs",
            "toon_core::shading::{camera_fade, ramp_sample, screen_halftone, rotate_uv, halftone, softlight, gamma_convert}",
        ],
    };
    functions.iter().map(|s| s.to_string()).collect()
}

/// The default material's program: the outline pass, then the toon pass.
pub fn default_program() -> Result<Vec<PassModule>, ProgramError> {
    let outline = outline_module().map_err(|source| ProgramError::Pass {
        pass: "outline",
        source,
    })?;
    let toon = toon_module().map_err(|source| ProgramError::Pass {
        pass: "toon",
        source,
    })?;
    Ok(vec![
        PassModule {
            name: "outline".into(),
            module: outline,
            variant: "default".into(),
            source_functions: sources("outline"),
            highp_functions: Vec::new(),
            host: HostSetup {
                bindings: interface::binding_setup(),
                pipeline: Some(pipeline_state(0, CullFace::Front, false)),
            },
        },
        PassModule {
            name: "toon".into(),
            module: toon,
            variant: "default".into(),
            source_functions: sources("toon"),
            highp_functions: toon::HIGHP_FUNCTIONS
                .iter()
                .map(|f| f.to_string())
                .collect(),
            host: HostSetup {
                bindings: interface::binding_setup(),
                pipeline: Some(pipeline_state(1, CullFace::Back, true)),
            },
        },
    ])
}
