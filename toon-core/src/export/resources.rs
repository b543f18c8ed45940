//! The resources a pass binds (uniform buffers, textures, samplers), each with the slot
//! every target gives it: the MSL slot, the HLSL register and space, the GL texture
//! unit. Collected once per pass, before the back ends run, and read by the MSL and
//! HLSL writers and the manifest alike, so they agree.

use std::collections::BTreeMap;

use naga::{AddressSpace, GlobalVariable, Handle, ImageClass, ResourceBinding, TypeInner};

use super::{CheckedPass, ExportError};

/// What kind of thing a host binds for a resource.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ResourceKind {
    UniformBuffer,
    Texture,
    Sampler,
}

/// One resource the pass uses, with the slot every target gives it.
#[derive(Debug, Clone)]
pub(crate) struct Resource {
    pub handle: Handle<GlobalVariable>,
    pub name: String,
    pub binding: ResourceBinding,
    pub kind: ResourceKind,
    pub vertex: bool,
    pub fragment: bool,
    /// The index among the pass's resources of the same kind: the MSL slot, and for
    /// textures the GL texture unit.
    pub msl_slot: u32,
    /// The WGSL group.
    pub hlsl_space: u32,
    /// The index among the group's resources of the same kind.
    pub hlsl_register: u32,
}

/// The resources a pass uses, in `(group, binding)` order.
pub(crate) struct Resources {
    pub list: Vec<Resource>,
}

impl Resources {
    /// Collects every bound global that at least one of the two entry points uses (an
    /// unused one needs nothing from the host, and back ends leave it out), and assigns
    /// slots: per kind, in `(group, binding)` order, counting from 0 over the pass for
    /// MSL and GL texture units, and within the group for HLSL.
    pub fn collect(pass: &CheckedPass<'_>) -> Result<Self, ExportError> {
        let module = pass.module();
        let vertex_info = pass.info.get_entry_point(pass.vertex);
        let fragment_info = pass.info.get_entry_point(pass.fragment);
        let mut list = Vec::new();
        for (handle, var) in module.global_variables.iter() {
            let Some(binding) = var.binding else { continue };
            let vertex = !vertex_info[handle].is_empty();
            let fragment = !fragment_info[handle].is_empty();
            if !vertex && !fragment {
                continue;
            }
            let name = global_name(module, handle);
            let kind = match (var.space, &module.types[var.ty].inner) {
                (AddressSpace::Uniform, _) => ResourceKind::UniformBuffer,
                (
                    AddressSpace::Handle,
                    TypeInner::Image {
                        class: ImageClass::Sampled { .. } | ImageClass::Depth { .. },
                        ..
                    },
                ) => ResourceKind::Texture,
                (AddressSpace::Handle, TypeInner::Sampler { .. }) => ResourceKind::Sampler,
                (space, _) => {
                    return Err(ExportError::Interface {
                        pass: pass.name().to_owned(),
                        message: format!(
                            "`{name}` (address space {space:?}) is not a uniform buffer, sampled \
                             texture or sampler, the only resources every target can bind"
                        ),
                    })
                }
            };
            list.push(Resource {
                handle,
                name,
                binding,
                kind,
                vertex,
                fragment,
                msl_slot: 0,
                hlsl_space: binding.group,
                hlsl_register: 0,
            });
        }
        list.sort_by_key(|r| (r.binding.group, r.binding.binding));
        // naga only rejects a shared binding within one entry point; across the two
        // stages it would give the host two resources for one slot.
        if let Some(pair) = list.windows(2).find(|w| w[0].binding == w[1].binding) {
            return Err(ExportError::Interface {
                pass: pass.name().to_owned(),
                message: format!(
                    "`{}` and `{}` are both bound at @group({}) @binding({}); declare one \
                     global and use it from both stages",
                    pair[0].name, pair[1].name, pair[0].binding.group, pair[0].binding.binding
                ),
            });
        }
        let mut per_pass: BTreeMap<u8, u32> = BTreeMap::new();
        let mut per_group: BTreeMap<(u8, u32), u32> = BTreeMap::new();
        for resource in &mut list {
            let kind = resource.kind as u8;
            let next = per_pass.entry(kind).or_default();
            resource.msl_slot = *next;
            *next += 1;
            let next = per_group.entry((kind, resource.binding.group)).or_default();
            resource.hlsl_register = *next;
            *next += 1;
        }
        Ok(Resources { list })
    }

    pub fn of_kind(&self, kind: ResourceKind) -> impl Iterator<Item = &Resource> {
        self.list.iter().filter(move |r| r.kind == kind)
    }
}

pub(crate) fn global_name(module: &naga::Module, handle: Handle<GlobalVariable>) -> String {
    module.global_variables[handle]
        .name
        .clone()
        .unwrap_or_else(|| format!("global{}", handle.index()))
}
