//! Metal Shading Language 2.0, both stages in one file.
//!
//! Metal has no bind groups: each stage has one table of buffer slots, one of texture
//! slots and one of sampler slots. Every uniform block, texture and sampler gets the
//! slot [`Resources::collect`](super::resources::Resources::collect) assigns (its index
//! among the pass's resources of the same kind, in `(group, binding)` order), the same
//! in both stages, so a host binds one table with `set{Vertex,Fragment}Buffer` etc.
//! The map is complete, so naga's `fake_missing_bindings` is off and never guesses.

use naga::back::msl;

use super::resources::{ResourceKind, Resources};
use super::{header, CheckedPass, ExportError};

/// The MSL file and the entry point names naga wrote (its namer may rename an entry
/// point that collides with an MSL keyword, e.g. `main`).
pub(crate) struct MslOutput {
    pub text: String,
    pub vertex_name: String,
    pub fragment_name: String,
}

pub(super) fn write(
    pass: &CheckedPass<'_>,
    resources: &Resources,
) -> Result<MslOutput, ExportError> {
    let mut map = msl::EntryPointResources::default();
    for resource in &resources.list {
        let slot = msl::Slot::try_from(resource.msl_slot).map_err(|_| {
            pass.backend_error(
                "MSL",
                format!(
                    "`{}` needs slot {}, past Metal's limit",
                    resource.name, resource.msl_slot
                ),
            )
        })?;
        let target = match resource.kind {
            ResourceKind::UniformBuffer => msl::BindTarget {
                buffer: Some(slot),
                ..Default::default()
            },
            ResourceKind::Texture => msl::BindTarget {
                texture: Some(slot),
                ..Default::default()
            },
            ResourceKind::Sampler => msl::BindTarget {
                sampler: Some(msl::BindSamplerTarget::Resource(slot)),
                ..Default::default()
            },
        };
        map.resources.insert(resource.binding, target);
    }
    let per_entry_point_map = pass
        .module()
        .entry_points
        .iter()
        .map(|ep| (ep.name.clone(), map.clone()))
        .collect();
    let options = msl::Options {
        lang_version: (2, 0),
        per_entry_point_map,
        fake_missing_bindings: false,
        ..msl::Options::default()
    };
    let (body, info) = msl::write_string(
        pass.module(),
        &pass.info,
        &options,
        &msl::PipelineOptions::default(),
    )
    .map_err(|e| pass.backend_error("MSL", e))?;

    let name = |index: usize| {
        info.entry_point_names[index]
            .clone()
            .map_err(|e| pass.backend_error("MSL", e))
    };
    Ok(MslOutput {
        text: format!("{}{body}", header(pass.pass, "Metal Shading Language 2.0")),
        vertex_name: name(pass.vertex)?,
        fragment_name: name(pass.fragment)?,
    })
}
