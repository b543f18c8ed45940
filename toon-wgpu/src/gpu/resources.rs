//! Bind group layouts reflected from a naga module, filled with the caller's data.
//!
//! Layouts come from the module's global variables (their `ResourceBinding`, address
//! space and type) rather than from hand-written descriptors, so any module toon
//! generates can be drawn by naming only the data for each (group, binding).

use std::collections::BTreeMap;
use std::num::NonZeroU64;

use toon_core::naga;
use wgpu::util::DeviceExt;

use super::error::GpuError;

/// The data for one `@group(g) @binding(b)` resource.
#[derive(Clone, Debug, PartialEq)]
pub enum Binding {
    /// The bytes of a `var<uniform>`, in the memory layout of the module's type (the
    /// offsets and spans naga gives it: mind the padding after a `vec3` and between
    /// struct members).
    Uniform(Vec<u8>),
    /// A 2D texture of 8-bit RGBA texels, rows top to bottom, for a
    /// `texture_2d<f32>`. With `srgb` the texels are sRGB-encoded and sampling returns
    /// linear values.
    Texture {
        /// Width in texels.
        width: u32,
        /// Height in texels.
        height: u32,
        /// `width * height * 4` bytes.
        rgba8: Vec<u8>,
        /// Whether the texture format is `Rgba8UnormSrgb` rather than `Rgba8Unorm`.
        srgb: bool,
    },
    /// A non-comparison `sampler`; the same filter is used for magnification,
    /// minification and mipmaps, and the same address mode on every axis.
    Sampler {
        /// Nearest or linear.
        filter: wgpu::FilterMode,
        /// Repeat, clamp to edge, ...
        address: wgpu::AddressMode,
    },
}

impl Binding {
    /// What kind of binding this is, in the words error messages use.
    pub fn kind(&self) -> &'static str {
        match self {
            Binding::Uniform(_) => "uniform buffer",
            Binding::Texture { .. } => "2D texture",
            Binding::Sampler { .. } => "sampler",
        }
    }
}

/// One resource the chosen entry points use, matched with the data given for it.
#[derive(Debug)]
pub(crate) struct Slot<'a> {
    group: u32,
    binding: u32,
    ty: wgpu::BindingType,
    data: &'a Binding,
}

/// Matches the resources that the entry points `entry_points` (indices into
/// `module.entry_points`) use with `given`.
///
/// Only resources the entry points actually use need data, so one module may hold
/// several passes with different bindings. A given binding at a (group, binding) the
/// module does not declare at all is an error, as it is almost always a wrong index.
pub(crate) fn match_bindings<'a>(
    module: &naga::Module,
    info: &naga::valid::ModuleInfo,
    entry_points: &[usize],
    given: &'a BTreeMap<(u32, u32), Binding>,
) -> Result<Vec<Slot<'a>>, GpuError> {
    let declared: BTreeMap<(u32, u32), naga::Handle<naga::GlobalVariable>> = module
        .global_variables
        .iter()
        .filter_map(|(handle, var)| {
            let rb = var.binding.as_ref()?;
            Some(((rb.group, rb.binding), handle))
        })
        .collect();

    if let Some((&(group, binding), data)) =
        given.iter().find(|(key, _)| !declared.contains_key(key))
    {
        let list: Vec<String> = declared
            .iter()
            .map(|(&(g, b), &h)| format!("({g}, {b}) `{}`", global_name(module, h)))
            .collect();
        return Err(GpuError::UnknownBinding {
            group,
            binding,
            given: data.kind(),
            declared: if list.is_empty() {
                "nothing".to_string()
            } else {
                list.join(", ")
            },
        });
    }

    let mut slots = Vec::new();
    for (&(group, binding), &handle) in &declared {
        let used = entry_points
            .iter()
            .any(|&ep| !info.get_entry_point(ep)[handle].is_empty());
        if !used {
            continue;
        }
        let var = &module.global_variables[handle];
        let declared = describe(module, var);
        let name = global_name(module, handle);
        let Some(data) = given.get(&(group, binding)) else {
            return Err(GpuError::MissingBinding {
                group,
                binding,
                name,
                declared,
            });
        };
        let mismatch = |problem: String| GpuError::BindingMismatch {
            group,
            binding,
            name: name.clone(),
            declared: declared.clone(),
            problem,
        };
        let ty = binding_type(module, var, data).map_err(mismatch)?;
        slots.push(Slot {
            group,
            binding,
            ty,
            data,
        });
    }
    Ok(slots)
}

/// The layout entry type for `var` when it is given `data`, or why they do not fit.
fn binding_type(
    module: &naga::Module,
    var: &naga::GlobalVariable,
    data: &Binding,
) -> Result<wgpu::BindingType, String> {
    let inner = &module.types[var.ty].inner;
    let given = || format!("a {} was given", data.kind());
    match (var.space, inner, data) {
        (naga::AddressSpace::Uniform, _, Binding::Uniform(bytes)) => {
            let size = u64::from(inner.size(module.to_ctx()));
            if (bytes.len() as u64) < size {
                return Err(format!(
                    "the uniform data given is {} bytes, fewer than the type's {size}",
                    bytes.len()
                ));
            }
            Ok(wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: NonZeroU64::new(size),
            })
        }
        (
            naga::AddressSpace::Handle,
            naga::TypeInner::Image {
                dim: naga::ImageDimension::D2,
                arrayed: false,
                class:
                    naga::ImageClass::Sampled {
                        kind: naga::ScalarKind::Float,
                        multi: false,
                    },
            },
            Binding::Texture {
                width,
                height,
                rgba8,
                ..
            },
        ) => {
            let expected = u64::from(*width) * u64::from(*height) * 4;
            if *width == 0 || *height == 0 || rgba8.len() as u64 != expected {
                return Err(format!(
                    "the {width}x{height} texture given has {} bytes of texels instead of \
                     width * height * 4 = {expected}",
                    rgba8.len()
                ));
            }
            Ok(wgpu::BindingType::Texture {
                sample_type: wgpu::TextureSampleType::Float { filterable: true },
                view_dimension: wgpu::TextureViewDimension::D2,
                multisampled: false,
            })
        }
        (
            naga::AddressSpace::Handle,
            naga::TypeInner::Sampler { comparison: false },
            Binding::Sampler { .. },
        ) => Ok(wgpu::BindingType::Sampler(
            wgpu::SamplerBindingType::Filtering,
        )),
        _ => Err(given()),
    }
}

/// What the module declares for `var`, in the words error messages use.
fn describe(module: &naga::Module, var: &naga::GlobalVariable) -> String {
    let inner = &module.types[var.ty].inner;
    match (var.space, inner) {
        (naga::AddressSpace::Uniform, _) => {
            format!("a uniform buffer of {} bytes", inner.size(module.to_ctx()))
        }
        (naga::AddressSpace::Storage { .. }, _) => "a storage buffer".to_string(),
        (
            naga::AddressSpace::Handle,
            naga::TypeInner::Image {
                dim,
                arrayed,
                class,
            },
        ) => {
            let array = if *arrayed { " array" } else { "" };
            let class = match class {
                naga::ImageClass::Sampled { kind, multi } => {
                    let ms = if *multi { "multisampled " } else { "" };
                    format!("{ms}sampled {kind:?}")
                }
                naga::ImageClass::Depth { .. } => "depth".to_string(),
                naga::ImageClass::Storage { format, .. } => format!("storage {format:?}"),
                naga::ImageClass::External => "external".to_string(),
            };
            format!("a {dim:?}{array} {class} texture")
        }
        (naga::AddressSpace::Handle, naga::TypeInner::Sampler { comparison: true }) => {
            "a comparison sampler".to_string()
        }
        (naga::AddressSpace::Handle, naga::TypeInner::Sampler { comparison: false }) => {
            "a sampler".to_string()
        }
        (space, _) => format!("a {space:?} resource"),
    }
}

fn global_name(module: &naga::Module, handle: naga::Handle<naga::GlobalVariable>) -> String {
    module.global_variables[handle]
        .name
        .clone()
        .unwrap_or_else(|| format!("(unnamed global {})", handle.index()))
}

/// The pipeline's bind group layouts and the bind groups holding the data, one per
/// group index from 0 to the highest used; groups with nothing in them are empty, as
/// wgpu wants every index below the highest one filled.
pub(crate) struct BoundResources {
    pub(crate) layouts: Vec<wgpu::BindGroupLayout>,
    pub(crate) groups: Vec<wgpu::BindGroup>,
}

/// Uploads the data of `slots` and builds the layouts and bind groups for them.
pub(crate) fn bind(device: &wgpu::Device, queue: &wgpu::Queue, slots: &[Slot]) -> BoundResources {
    let group_count = slots.iter().map(|s| s.group + 1).max().unwrap_or(0);
    let mut layouts = Vec::new();
    let mut groups = Vec::new();
    for group in 0..group_count {
        let members: Vec<&Slot> = slots.iter().filter(|s| s.group == group).collect();
        let layout_entries: Vec<wgpu::BindGroupLayoutEntry> = members
            .iter()
            .map(|slot| wgpu::BindGroupLayoutEntry {
                binding: slot.binding,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: slot.ty,
                count: None,
            })
            .collect();
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("toon reflected layout"),
            entries: &layout_entries,
        });
        let resources: Vec<Resource> = members
            .iter()
            .map(|slot| Resource::create(device, queue, slot.data))
            .collect();
        let entries: Vec<wgpu::BindGroupEntry> = members
            .iter()
            .zip(&resources)
            .map(|(slot, resource)| wgpu::BindGroupEntry {
                binding: slot.binding,
                resource: resource.as_binding(),
            })
            .collect();
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("toon bindings"),
            layout: &layout,
            entries: &entries,
        });
        layouts.push(layout);
        groups.push(bind_group);
    }
    BoundResources { layouts, groups }
}

/// A GPU object created from one [`Binding`].
pub(crate) enum Resource {
    Buffer(wgpu::Buffer),
    Texture(wgpu::TextureView),
    Sampler(wgpu::Sampler),
}

impl Resource {
    pub(crate) fn create(device: &wgpu::Device, queue: &wgpu::Queue, data: &Binding) -> Resource {
        match data {
            Binding::Uniform(bytes) => {
                // Uniform bindings are sized in 16-byte units on some backends; zero
                // padding past the caller's data is never read by the shader.
                let mut contents = bytes.clone();
                contents.resize(bytes.len().div_ceil(16).max(1) * 16, 0);
                Resource::Buffer(
                    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                        label: Some("toon uniform"),
                        contents: &contents,
                        usage: wgpu::BufferUsages::UNIFORM,
                    }),
                )
            }
            Binding::Texture {
                width,
                height,
                rgba8,
                srgb,
            } => {
                let size = wgpu::Extent3d {
                    width: *width,
                    height: *height,
                    depth_or_array_layers: 1,
                };
                let format = if *srgb {
                    wgpu::TextureFormat::Rgba8UnormSrgb
                } else {
                    wgpu::TextureFormat::Rgba8Unorm
                };
                let texture = device.create_texture(&wgpu::TextureDescriptor {
                    label: Some("toon texture"),
                    size,
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                    view_formats: &[],
                });
                queue.write_texture(
                    texture.as_image_copy(),
                    rgba8,
                    wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(width * 4),
                        rows_per_image: Some(*height),
                    },
                    size,
                );
                Resource::Texture(texture.create_view(&wgpu::TextureViewDescriptor::default()))
            }
            Binding::Sampler { filter, address } => {
                let mipmap_filter = match filter {
                    wgpu::FilterMode::Nearest => wgpu::MipmapFilterMode::Nearest,
                    wgpu::FilterMode::Linear => wgpu::MipmapFilterMode::Linear,
                };
                Resource::Sampler(device.create_sampler(&wgpu::SamplerDescriptor {
                    label: Some("toon sampler"),
                    address_mode_u: *address,
                    address_mode_v: *address,
                    address_mode_w: *address,
                    mag_filter: *filter,
                    min_filter: *filter,
                    mipmap_filter,
                    ..Default::default()
                }))
            }
        }
    }

    pub(crate) fn as_binding(&self) -> wgpu::BindingResource<'_> {
        match self {
            Resource::Buffer(buffer) => buffer.as_entire_binding(),
            Resource::Texture(view) => wgpu::BindingResource::TextureView(view),
            Resource::Sampler(sampler) => wgpu::BindingResource::Sampler(sampler),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SHADER: &str = r#"
        struct Params { tint: vec4<f32> }
        @group(0) @binding(0) var<uniform> params: Params;
        @group(0) @binding(1) var tex: texture_2d<f32>;
        @group(1) @binding(0) var samp: sampler;
        @group(2) @binding(0) var<uniform> unused: vec4<f32>;

        @vertex fn vs(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
            return vec4<f32>(f32(i), 0.0, 0.0, 1.0);
        }
        @fragment fn fs() -> @location(0) vec4<f32> {
            return params.tint * textureSample(tex, samp, vec2<f32>(0.5));
        }
    "#;

    fn module() -> (naga::Module, naga::valid::ModuleInfo) {
        let module = naga::front::wgsl::parse_str(SHADER).expect("test shader parses");
        let info = toon_core::ir::validate(&module, naga::valid::Capabilities::all())
            .expect("test shader validates");
        (module, info)
    }

    fn complete() -> BTreeMap<(u32, u32), Binding> {
        BTreeMap::from([
            ((0, 0), Binding::Uniform(vec![0; 16])),
            (
                (0, 1),
                Binding::Texture {
                    width: 1,
                    height: 1,
                    rgba8: vec![255; 4],
                    srgb: false,
                },
            ),
            (
                (1, 0),
                Binding::Sampler {
                    filter: wgpu::FilterMode::Nearest,
                    address: wgpu::AddressMode::ClampToEdge,
                },
            ),
        ])
    }

    #[test]
    fn resources_unused_by_the_entry_points_need_no_data() {
        let (module, info) = module();
        let given = complete();
        let slots = match_bindings(&module, &info, &[0, 1], &given).unwrap();
        let keys: Vec<(u32, u32)> = slots.iter().map(|s| (s.group, s.binding)).collect();
        assert_eq!(keys, [(0, 0), (0, 1), (1, 0)]);
    }

    #[test]
    fn a_missing_binding_names_group_binding_and_global() {
        let (module, info) = module();
        let mut given = complete();
        given.remove(&(0, 1));
        let err = match_bindings(&module, &info, &[0, 1], &given).unwrap_err();
        assert!(
            matches!(&err, GpuError::MissingBinding { group: 0, binding: 1, name, .. } if name == "tex"),
            "{err:?}"
        );
        let text = err.to_string();
        assert!(text.contains("`tex` at @group(0) @binding(1)"), "{text}");
    }

    #[test]
    fn a_binding_of_the_wrong_kind_is_a_mismatch() {
        let (module, info) = module();
        let mut given = complete();
        given.insert((0, 1), Binding::Uniform(vec![0; 16]));
        let err = match_bindings(&module, &info, &[0, 1], &given).unwrap_err();
        assert!(
            matches!(
                err,
                GpuError::BindingMismatch {
                    group: 0,
                    binding: 1,
                    ..
                }
            ),
            "{err:?}"
        );
    }

    #[test]
    fn uniform_data_shorter_than_its_type_is_a_mismatch() {
        let (module, info) = module();
        let mut given = complete();
        given.insert((0, 0), Binding::Uniform(vec![0; 8]));
        let err = match_bindings(&module, &info, &[0, 1], &given).unwrap_err();
        assert!(
            err.to_string()
                .contains("8 bytes, fewer than the type's 16"),
            "{err}"
        );
    }

    #[test]
    fn a_binding_where_the_module_declares_nothing_is_an_error() {
        let (module, info) = module();
        let mut given = complete();
        given.insert((3, 7), Binding::Uniform(vec![0; 16]));
        let err = match_bindings(&module, &info, &[0, 1], &given).unwrap_err();
        assert!(
            matches!(
                err,
                GpuError::UnknownBinding {
                    group: 3,
                    binding: 7,
                    ..
                }
            ),
            "{err:?}"
        );
    }
}
