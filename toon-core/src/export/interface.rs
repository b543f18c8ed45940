//! The interface manifest (`interface.json`): what a host must bind to draw each pass,
//! on every target, reflected from the naga module and from what the back ends wrote.
//! `docs/interface.md` documents every field; the types here are its schema, and they
//! deserialize too, so a Rust host can read the file back typed.

use std::collections::BTreeMap;

use naga::{
    AddressSpace, GlobalVariable, Handle, ImageClass, ImageDimension, Interpolation,
    ResourceBinding, Sampling, ScalarKind, Type, TypeInner, VectorSize,
};
use serde::{Deserialize, Serialize};

use super::glsl::{GlslFlavor, GlslOptions};
use super::host::{address_name, color_space_name, filter_name, PipelineState};
use super::io::{stage_io, IoSlot};
use super::{CheckedPass, ExportError, PassOutputs, GENERATOR};

/// The version of the manifest's layout; it changes when a field changes meaning or
/// goes away (new fields may appear without a change).
pub const SCHEMA: u32 = 1;

/// The whole manifest: one entry per pass.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Interface {
    /// [`SCHEMA`].
    pub schema: u32,
    /// The tool that wrote the file, e.g. `toon 0.1.0`.
    pub generator: String,
    /// How the GLSL ES files were written.
    pub glsl: GlslManifest,
    /// The passes by name.
    pub passes: BTreeMap<String, PassInterface>,
}

/// The choices the GLSL ES files were written with, and what they ask of the host.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct GlslManifest {
    /// `gles` or `webgl2`.
    pub flavor: String,
    /// The fragment stage's default float precision: `highp` or `mediump`.
    pub fragment_precision: String,
    /// Whether the vertex stage flips Y (render-to-texture convention, rows read back
    /// top-first); `false` for drawing straight to the screen.
    pub y_flip: bool,
    /// The winding of front faces to give `glFrontFace`: `cw` with the Y flip (which
    /// reverses winding), `ccw` without.
    pub front_face: String,
}

impl GlslManifest {
    fn new(options: &GlslOptions) -> Self {
        GlslManifest {
            flavor: options.flavor.name().to_owned(),
            fragment_precision: options.precision.name().to_owned(),
            y_flip: options.y_flip,
            front_face: if options.y_flip { "cw" } else { "ccw" }.to_owned(),
        }
    }

    /// Whether the files follow WebGL 2's rules.
    pub fn is_webgl2(&self) -> bool {
        self.flavor == GlslFlavor::Webgl2.name()
    }
}

impl Interface {
    pub(crate) fn new(glsl: &GlslOptions) -> Self {
        Interface {
            schema: SCHEMA,
            generator: GENERATOR.to_owned(),
            glsl: GlslManifest::new(glsl),
            passes: BTreeMap::new(),
        }
    }

    /// The manifest as pretty-printed JSON with a final newline.
    pub fn to_json(&self) -> String {
        let mut json = serde_json::to_string_pretty(self).expect("the manifest is plain data");
        json.push('\n');
        json
    }
}

/// What one pass needs from the host.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct PassInterface {
    /// The program variant the pass belongs to.
    pub variant: String,
    /// The `#[shader]` functions the pass was built from.
    pub source_functions: Vec<String>,
    /// Per-vertex inputs of the vertex stage, by location.
    pub vertex_attributes: Vec<VertexAttribute>,
    /// Values the vertex stage hands to the fragment stage, by location.
    pub varyings: Vec<Varying>,
    /// Colour outputs of the fragment stage, by location.
    pub fragment_outputs: Vec<FragmentOutput>,
    /// Uniform buffers, by `(group, binding)`.
    pub uniform_blocks: Vec<UniformBlock>,
    /// Sampled textures, by `(group, binding)`.
    pub textures: Vec<Texture>,
    /// Samplers, by `(group, binding)`.
    pub samplers: Vec<Sampler>,
    /// The entry point names in each target's files.
    pub entry_points: EntryPoints,
    /// The fixed-function state to draw the pass with; `null` when the module was built
    /// without a program that records it.
    pub pipeline: Option<PipelineState>,
}

/// One vertex attribute.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct VertexAttribute {
    /// The name in the IR (the struct member or argument name).
    pub name: String,
    /// The `in` variable of the GLSL vertex file.
    pub glsl_name: String,
    /// `@location` (GLSL `layout(location)`, MSL `[[attribute]]`, Vulkan location).
    pub location: u32,
    /// The wgpu `VertexFormat` name (`float32x3`, `uint32`, ...).
    pub format: String,
    /// The WGSL type.
    #[serde(rename = "type")]
    pub ty: String,
}

/// One varying (a location-bound vertex output).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Varying {
    /// The name in the IR.
    pub name: String,
    /// The `out` variable of the GLSL vertex file, which is also the `in` variable of
    /// the fragment file (GLSL ES 3.00 links varyings by name).
    pub glsl_name: String,
    /// `@location`.
    pub location: u32,
    /// The WGSL type.
    #[serde(rename = "type")]
    pub ty: String,
    /// `perspective`, `linear` or `flat`.
    pub interpolation: String,
    /// `center`, `centroid`, `sample`, `first` or `either`.
    pub sampling: String,
}

/// One fragment output.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FragmentOutput {
    /// The name in the IR (`location0` where the output has none).
    pub name: String,
    /// The `out` variable of the GLSL fragment file.
    pub glsl_name: String,
    /// `@location`: the colour attachment index.
    pub location: u32,
    /// The WGSL type.
    #[serde(rename = "type")]
    pub ty: String,
}

/// The GLSL name of one resource in each stage's file. A stage that does not use the
/// resource does not declare it, and has no entry; where both declare it, the names
/// are equal (`docs/interface.md`, "GLSL names").
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct StageNames {
    /// The name in the `.vert` file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vertex: Option<String>,
    /// The name in the `.frag` file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fragment: Option<String>,
}

/// An HLSL register and space.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct HlslRegister {
    /// The register number: `bN` for uniform blocks, `tN` for textures; for samplers,
    /// the position in the group's sampler index buffer.
    pub register: u32,
    /// The register space: the WGSL group.
    pub space: u32,
}

/// One uniform buffer.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct UniformBlock {
    /// The global variable's name.
    pub name: String,
    /// The name of its struct type.
    pub type_name: String,
    /// The GLSL uniform block name per stage (for `glGetUniformBlockIndex`).
    pub glsl_name: StageNames,
    /// WGSL `@group` (Vulkan descriptor set).
    pub group: u32,
    /// WGSL `@binding` (Vulkan binding).
    pub binding: u32,
    /// The buffer size in bytes (the struct's span, padding included).
    pub size: u32,
    /// The stages that read it: `vertex`, `fragment`.
    pub stages: Vec<String>,
    /// The MSL `[[buffer(N)]]` slot.
    pub msl_slot: u32,
    /// The HLSL `register(bN, spaceS)`.
    pub hlsl: HlslRegister,
    /// The members at the top level of the struct.
    pub members: Vec<UniformMember>,
}

/// One member of a uniform block, at its byte offset in the WGSL uniform layout (which
/// the std140 blocks of the GLSL files and the other targets' structs reproduce).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct UniformMember {
    /// The member name.
    pub name: String,
    /// Byte offset from the start of the buffer.
    pub offset: u32,
    /// Size in bytes.
    pub size: u32,
    /// The WGSL type.
    #[serde(rename = "type")]
    pub ty: String,
    /// The range the shaders expect every component in, if the member declares one: a
    /// host that writes its own bytes keeps each component in it as `to_bytes` does.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range: Option<MemberContract>,
}

/// What a host must do to a uniform member's components before uploading them
/// (`#[range]` on the member, `ir::MemberRange`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MemberContract {
    /// The least value; smaller values and `-inf` are uploaded as this (unless `wrap`).
    pub min: f32,
    /// The greatest value; larger values and `+inf` are uploaded as this (unless `wrap`).
    pub max: f32,
    /// What NaN is uploaded as; with `wrap`, ±inf too.
    pub nan: f32,
    /// Whether values outside `[min, max]` are uploaded moved by whole periods
    /// (`max - min`) into it, as angles are, rather than clamped; ±inf then upload as
    /// `nan`. Left out of `interface.json` when false.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub wrap: bool,
}

/// The bounds come from `MemberRange`s, which are compile-time constants and never NaN.
impl Eq for MemberContract {}

impl MemberContract {
    /// `x` as the host uploads it.
    pub fn keep(&self, x: f32) -> f32 {
        if self.wrap {
            crate::dsl::stable::wrap_stable(x, self.min, self.max, self.nan)
        } else {
            crate::dsl::stable::sanitize(x, self.min, self.max, self.nan)
        }
    }
}

impl UniformBlock {
    /// Keeps every member of `bytes` (this block's contents, as a host wrote them) in the
    /// range `interface.json` states for it, component by component, as the program's own
    /// `to_bytes` does: what a host that fills its buffers itself runs before uploading.
    ///
    /// Only the float components of a member are touched, never the padding inside a
    /// `mat3x3<f32>`; a member whose type has no float components, or that lies past the
    /// end of `bytes`, is left as it is (the block's size is `self.size`).
    pub fn keep_in_range(&self, bytes: &mut [u8]) {
        for member in &self.members {
            let Some(contract) = member.range else {
                continue;
            };
            for at in float_component_offsets(&member.ty, member.size) {
                let start = (member.offset + at) as usize;
                let Some(word) = bytes.get_mut(start..start + 4) else {
                    continue;
                };
                let x = f32::from_le_bytes([word[0], word[1], word[2], word[3]]);
                word.copy_from_slice(&contract.keep(x).to_le_bytes());
            }
        }
    }
}

/// The byte offsets of a member's `f32` components inside it, by its WGSL type: a
/// `matCxR<f32>` has `C` columns of `R` floats, each column at a multiple of its
/// alignment (16 bytes for three or four rows, 8 for two).
fn float_component_offsets(ty: &str, size: u32) -> Vec<u32> {
    let Some(inner) = ty.strip_suffix("<f32>") else {
        return if ty == "f32" { vec![0] } else { Vec::new() };
    };
    let digit = |c: Option<char>| c.and_then(|c| c.to_digit(10));
    if let Some(n) = inner
        .strip_prefix("vec")
        .and_then(|n| digit(n.chars().next()))
    {
        return (0..n).map(|i| 4 * i).collect();
    }
    if let Some(shape) = inner.strip_prefix("mat") {
        let mut chars = shape.chars();
        let (Some(columns), Some('x'), Some(rows)) =
            (digit(chars.next()), chars.next(), digit(chars.next()))
        else {
            return Vec::new();
        };
        let stride = if rows == 2 { 8 } else { 16 };
        return (0..columns)
            .flat_map(|c| (0..rows).map(move |r| c * stride + 4 * r))
            .filter(|&at| at + 4 <= size)
            .collect();
    }
    Vec::new()
}

/// One sampled texture.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Texture {
    /// The global variable's name.
    pub name: String,
    /// The GLSL combined-sampler uniform per stage (for `glGetUniformLocation`).
    pub glsl_name: StageNames,
    /// WGSL `@group`.
    pub group: u32,
    /// WGSL `@binding`.
    pub binding: u32,
    /// The GL texture unit: the texture's index among the pass's textures in
    /// `(group, binding)` order.
    pub unit: u32,
    /// The sampler GLSL combines it with (a [`Sampler::name`]); `None` for a texture
    /// that is only loaded, never sampled.
    pub sampler: Option<String>,
    /// The view dimension in wgpu's spelling: `1d`, `2d`, `2d-array`, `3d`, `cube`,
    /// `cube-array`.
    pub dimension: String,
    /// `float`, `sint`, `uint` or `depth`.
    pub sample_type: String,
    /// Whether it is multisampled.
    pub multisampled: bool,
    /// How its texels are encoded: `srgb` (upload as `Rgba8UnormSrgb` /
    /// `GL_SRGB8_ALPHA8`, so sampling decodes to linear) or `linear`; `null` when not
    /// recorded.
    pub color_space: Option<String>,
    /// The stages that read it.
    pub stages: Vec<String>,
    /// The MSL `[[texture(N)]]` slot.
    pub msl_slot: u32,
    /// The HLSL `register(tN, spaceS)`.
    pub hlsl: HlslRegister,
}

/// One sampler.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Sampler {
    /// The global variable's name.
    pub name: String,
    /// WGSL `@group`.
    pub group: u32,
    /// WGSL `@binding`.
    pub binding: u32,
    /// Whether it is a comparison sampler.
    pub comparison: bool,
    /// The filtering and addressing to create it with; `null` when not recorded.
    pub state: Option<SamplerState>,
    /// The stages that use it.
    pub stages: Vec<String>,
    /// The MSL `[[sampler(N)]]` slot.
    pub msl_slot: u32,
    /// The position in `nagaGroup<group>SamplerIndexArray` of the HLSL file.
    pub hlsl: HlslRegister,
}

/// A sampler's filtering and addressing, in wgpu's spelling.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SamplerState {
    /// `nearest` or `linear`, for magnification and minification alike (the textures
    /// have one level, so there is no mipmap filter).
    pub filter: String,
    /// `repeat` or `clamp-to-edge`, horizontally (GL's S).
    pub address_u: String,
    /// The same, vertically (GL's T).
    pub address_v: String,
}

/// A vertex and a fragment entry point name.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct StagePair {
    /// The vertex stage's entry point.
    pub vertex: String,
    /// The fragment stage's entry point.
    pub fragment: String,
}

/// Entry point names per target.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct EntryPoints {
    /// In the `.wgsl` file.
    pub wgsl: StagePair,
    /// In the `.vert` / `.frag` files: always `main`.
    pub glsl: StagePair,
    /// The `OpEntryPoint` names of the `.spv` files.
    pub spirv: StagePair,
    /// In the `.metal` file.
    pub msl: StagePair,
    /// In the `.hlsl` file.
    pub hlsl: StagePair,
}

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

    fn of_kind(&self, kind: ResourceKind) -> impl Iterator<Item = &Resource> {
        self.list.iter().filter(move |r| r.kind == kind)
    }
}

fn global_name(module: &naga::Module, handle: Handle<GlobalVariable>) -> String {
    module.global_variables[handle]
        .name
        .clone()
        .unwrap_or_else(|| format!("global{}", handle.index()))
}

/// Builds the manifest entry of one pass from its IR and what the back ends wrote.
pub(crate) fn reflect(
    pass: &CheckedPass<'_>,
    outputs: &PassOutputs,
) -> Result<PassInterface, ExportError> {
    let module = pass.module();
    let error = |message: String| ExportError::Interface {
        pass: pass.name().to_owned(),
        message,
    };
    let vertex_ep = &module.entry_points[pass.vertex];
    let fragment_ep = &module.entry_points[pass.fragment];
    let glsl_name = |names: &[(u32, String)], location: u32, what: &str| {
        names
            .iter()
            .find(|(l, _)| *l == location)
            .map(|(_, n)| n.clone())
            .ok_or_else(|| {
                error(format!(
                    "the GLSL {what} at location {location} is not declared"
                ))
            })
    };

    let mut vertex_attributes = Vec::new();
    for slot in stage_io(module, vertex_ep, false) {
        let format = vertex_format(&module.types[slot.ty].inner).ok_or_else(|| {
            error(format!(
                "vertex attribute at location {} has type {}, which no vertex format holds",
                slot.location,
                type_name(module, slot.ty)
            ))
        })?;
        vertex_attributes.push(VertexAttribute {
            name: io_name(&slot),
            glsl_name: glsl_name(&outputs.glsl_vertex.inputs, slot.location, "vertex input")?,
            location: slot.location,
            format: format.to_owned(),
            ty: type_name(module, slot.ty),
        });
    }

    let vertex_outputs = stage_io(module, vertex_ep, true);
    let mut varyings = Vec::new();
    for slot in &vertex_outputs {
        let name = glsl_name(&outputs.glsl_vertex.outputs, slot.location, "vertex output")?;
        if let Some((_, fragment_name)) = outputs
            .glsl_fragment
            .inputs
            .iter()
            .find(|(l, _)| *l == slot.location)
        {
            if *fragment_name != name {
                return Err(error(format!(
                    "the GLSL stages name the varying at location {} differently (`{name}`, \
                     `{fragment_name}`), so they would not link",
                    slot.location
                )));
            }
        }
        varyings.push(Varying {
            name: io_name(slot),
            glsl_name: name,
            location: slot.location,
            ty: type_name(module, slot.ty),
            interpolation: interpolation_name(slot.interpolation),
            sampling: sampling_name(slot.sampling),
        });
    }
    for input in stage_io(module, fragment_ep, false) {
        let matching = vertex_outputs.iter().find(|o| o.location == input.location);
        match matching {
            None => {
                return Err(error(format!(
                    "the fragment stage reads location {} (`{}`), which the vertex stage does not write",
                    input.location,
                    io_name(&input)
                )))
            }
            Some(out) if module.types[out.ty].inner != module.types[input.ty].inner => {
                return Err(error(format!(
                    "location {} is {} in the vertex stage but {} in the fragment stage",
                    input.location,
                    type_name(module, out.ty),
                    type_name(module, input.ty)
                )))
            }
            Some(out)
                if interpolation_name(out.interpolation) != interpolation_name(input.interpolation)
                    || sampling_name(out.sampling) != sampling_name(input.sampling) =>
            {
                return Err(error(format!(
                    "location {} is interpolated differently in the two stages",
                    input.location
                )))
            }
            Some(_) => {}
        }
    }

    let mut fragment_outputs = Vec::new();
    for slot in stage_io(module, fragment_ep, true) {
        fragment_outputs.push(FragmentOutput {
            name: slot
                .name
                .clone()
                .unwrap_or_else(|| format!("location{}", slot.location)),
            glsl_name: glsl_name(
                &outputs.glsl_fragment.outputs,
                slot.location,
                "fragment output",
            )?,
            location: slot.location,
            ty: type_name(module, slot.ty),
        });
    }

    let resources = &outputs.resources;
    let stages = |r: &Resource| {
        let mut stages = Vec::new();
        if r.vertex {
            stages.push("vertex".to_owned());
        }
        if r.fragment {
            stages.push("fragment".to_owned());
        }
        stages
    };
    let hlsl = |r: &Resource| HlslRegister {
        register: r.hlsl_register,
        space: r.hlsl_space,
    };
    let stage_names = |find: &dyn Fn(&super::glsl::GlslStage) -> Option<String>| StageNames {
        vertex: find(&outputs.glsl_vertex),
        fragment: find(&outputs.glsl_fragment),
    };

    let mut uniform_blocks = Vec::new();
    for r in resources.of_kind(ResourceKind::UniformBuffer) {
        let var = &module.global_variables[r.handle];
        let ty = &module.types[var.ty];
        let members = match ty.inner {
            TypeInner::Struct { ref members, .. } => members
                .iter()
                .enumerate()
                .map(|(i, m)| {
                    let name = m.name.clone().unwrap_or_else(|| format!("member{i}"));
                    let range = ty.name.as_ref().and_then(|block| {
                        pass.pass
                            .host
                            .member_ranges
                            .get(&(block.clone(), name.clone()))
                    });
                    UniformMember {
                        range: range.map(|r| MemberContract {
                            min: r.lo,
                            max: r.hi,
                            nan: r.if_nan,
                            wrap: r.wrap,
                        }),
                        name,
                        offset: m.offset,
                        size: module.types[m.ty].inner.size(module.to_ctx()),
                        ty: type_name(module, m.ty),
                    }
                })
                .collect(),
            _ => vec![UniformMember {
                name: r.name.clone(),
                offset: 0,
                size: ty.inner.size(module.to_ctx()),
                ty: type_name(module, var.ty),
                range: None,
            }],
        };
        uniform_blocks.push(UniformBlock {
            name: r.name.clone(),
            type_name: type_name(module, var.ty),
            glsl_name: stage_names(&|s| {
                s.blocks
                    .iter()
                    .find(|(h, _)| *h == r.handle)
                    .map(|(_, n)| n.clone())
            }),
            group: r.binding.group,
            binding: r.binding.binding,
            size: ty.inner.size(module.to_ctx()),
            stages: stages(r),
            msl_slot: r.msl_slot,
            hlsl: hlsl(r),
            members,
        });
    }

    let mut textures = Vec::new();
    for r in resources.of_kind(ResourceKind::Texture) {
        let mut samplers: Vec<Handle<GlobalVariable>> =
            [&outputs.glsl_vertex, &outputs.glsl_fragment]
                .iter()
                .flat_map(|s| s.textures.iter())
                .filter(|(t, _, _)| *t == r.handle)
                .filter_map(|(_, s, _)| *s)
                .collect();
        samplers.dedup();
        if samplers.len() > 1 {
            return Err(error(format!(
                "`{}` is sampled with a different sampler in each stage; GLSL ES combines a \
                 texture with one sampler",
                r.name
            )));
        }
        let TypeInner::Image {
            dim,
            arrayed,
            class,
            ..
        } = module.types[module.global_variables[r.handle].ty].inner
        else {
            unreachable!("textures are images")
        };
        let (sample_type, multisampled) = match class {
            ImageClass::Sampled { kind, multi } => (
                match kind {
                    ScalarKind::Sint => "sint",
                    ScalarKind::Uint => "uint",
                    _ => "float",
                },
                multi,
            ),
            ImageClass::Depth { multi } => ("depth", multi),
            _ => unreachable!("only sampled and depth images are collected"),
        };
        textures.push(Texture {
            name: r.name.clone(),
            glsl_name: stage_names(&|s| {
                s.textures
                    .iter()
                    .find(|(h, _, _)| *h == r.handle)
                    .map(|(_, _, n)| n.clone())
            }),
            group: r.binding.group,
            binding: r.binding.binding,
            unit: r.msl_slot,
            sampler: samplers.first().map(|&s| global_name(module, s)),
            dimension: dimension_name(dim, arrayed).to_owned(),
            sample_type: sample_type.to_owned(),
            multisampled,
            color_space: pass
                .pass
                .host
                .color_space(r.binding.group, r.binding.binding)
                .map(|c| color_space_name(c).to_owned()),
            stages: stages(r),
            msl_slot: r.msl_slot,
            hlsl: hlsl(r),
        });
    }

    let samplers = resources
        .of_kind(ResourceKind::Sampler)
        .map(|r| Sampler {
            name: r.name.clone(),
            group: r.binding.group,
            binding: r.binding.binding,
            comparison: matches!(
                module.types[module.global_variables[r.handle].ty].inner,
                TypeInner::Sampler { comparison: true }
            ),
            state: pass
                .pass
                .host
                .sampler(r.binding.group, r.binding.binding)
                .map(|s| SamplerState {
                    filter: filter_name(s.filter).to_owned(),
                    address_u: address_name(s.address_u).to_owned(),
                    address_v: address_name(s.address_v).to_owned(),
                }),
            stages: stages(r),
            msl_slot: r.msl_slot,
            hlsl: hlsl(r),
        })
        .collect();

    let pair = |vertex: &str, fragment: &str| StagePair {
        vertex: vertex.to_owned(),
        fragment: fragment.to_owned(),
    };
    let entry_points = EntryPoints {
        wgsl: pair(&vertex_ep.name, &fragment_ep.name),
        glsl: pair("main", "main"),
        spirv: pair(&vertex_ep.name, &fragment_ep.name),
        msl: pair(&outputs.msl.vertex_name, &outputs.msl.fragment_name),
        hlsl: pair(&outputs.hlsl.vertex_name, &outputs.hlsl.fragment_name),
    };

    Ok(PassInterface {
        variant: pass.pass.variant.clone(),
        source_functions: pass.pass.source_functions.clone(),
        vertex_attributes,
        varyings,
        fragment_outputs,
        uniform_blocks,
        textures,
        samplers,
        entry_points,
        pipeline: pass.pass.host.pipeline.clone(),
    })
}

fn io_name(slot: &IoSlot) -> String {
    slot.name
        .clone()
        .unwrap_or_else(|| format!("location{}", slot.location))
}

/// WGSL's defaults where the IR leaves interpolation or sampling unset.
fn interpolation_name(interpolation: Option<Interpolation>) -> String {
    match interpolation {
        None | Some(Interpolation::Perspective) => "perspective",
        Some(Interpolation::Linear) => "linear",
        Some(Interpolation::Flat) => "flat",
        Some(Interpolation::PerVertex) => "per-vertex",
    }
    .to_owned()
}

fn sampling_name(sampling: Option<Sampling>) -> String {
    match sampling {
        None | Some(Sampling::Center) => "center",
        Some(Sampling::Centroid) => "centroid",
        Some(Sampling::Sample) => "sample",
        Some(Sampling::First) => "first",
        Some(Sampling::Either) => "either",
    }
    .to_owned()
}

fn dimension_name(dim: ImageDimension, arrayed: bool) -> &'static str {
    match (dim, arrayed) {
        (ImageDimension::D1, _) => "1d",
        (ImageDimension::D2, false) => "2d",
        (ImageDimension::D2, true) => "2d-array",
        (ImageDimension::D3, _) => "3d",
        (ImageDimension::Cube, false) => "cube",
        (ImageDimension::Cube, true) => "cube-array",
    }
}

/// The wgpu `VertexFormat` that feeds an attribute of this type without conversion.
fn vertex_format(inner: &TypeInner) -> Option<&'static str> {
    let (scalar, size) = match *inner {
        TypeInner::Scalar(scalar) => (scalar, None),
        TypeInner::Vector { size, scalar } => (scalar, Some(size)),
        _ => return None,
    };
    let format = match (scalar.kind, scalar.width, size) {
        (ScalarKind::Float, 4, None) => "float32",
        (ScalarKind::Float, 4, Some(VectorSize::Bi)) => "float32x2",
        (ScalarKind::Float, 4, Some(VectorSize::Tri)) => "float32x3",
        (ScalarKind::Float, 4, Some(VectorSize::Quad)) => "float32x4",
        (ScalarKind::Float, 2, None) => "float16",
        (ScalarKind::Float, 2, Some(VectorSize::Bi)) => "float16x2",
        (ScalarKind::Float, 2, Some(VectorSize::Quad)) => "float16x4",
        (ScalarKind::Sint, 4, None) => "sint32",
        (ScalarKind::Sint, 4, Some(VectorSize::Bi)) => "sint32x2",
        (ScalarKind::Sint, 4, Some(VectorSize::Tri)) => "sint32x3",
        (ScalarKind::Sint, 4, Some(VectorSize::Quad)) => "sint32x4",
        (ScalarKind::Uint, 4, None) => "uint32",
        (ScalarKind::Uint, 4, Some(VectorSize::Bi)) => "uint32x2",
        (ScalarKind::Uint, 4, Some(VectorSize::Tri)) => "uint32x3",
        (ScalarKind::Uint, 4, Some(VectorSize::Quad)) => "uint32x4",
        _ => return None,
    };
    Some(format)
}

/// A type spelled as in WGSL (`vec3<f32>`, `mat4x4<f32>`, a struct's name).
pub(crate) fn type_name(module: &naga::Module, ty: Handle<Type>) -> String {
    let scalar = |s: naga::Scalar| match (s.kind, s.width) {
        (ScalarKind::Float, 2) => "f16".to_owned(),
        (ScalarKind::Float, 4) => "f32".to_owned(),
        (ScalarKind::Float, 8) => "f64".to_owned(),
        (ScalarKind::Sint, 4) => "i32".to_owned(),
        (ScalarKind::Uint, 4) => "u32".to_owned(),
        (ScalarKind::Sint, 8) => "i64".to_owned(),
        (ScalarKind::Uint, 8) => "u64".to_owned(),
        (ScalarKind::Bool, _) => "bool".to_owned(),
        (kind, width) => format!("{kind:?}{}", u32::from(width) * 8).to_lowercase(),
    };
    let size = |s: VectorSize| s as u32;
    let t = &module.types[ty];
    match t.inner {
        TypeInner::Scalar(s) => scalar(s),
        TypeInner::Vector { size: n, scalar: s } => format!("vec{}<{}>", size(n), scalar(s)),
        TypeInner::Matrix {
            columns,
            rows,
            scalar: s,
        } => format!("mat{}x{}<{}>", size(columns), size(rows), scalar(s)),
        TypeInner::Array { base, size: n, .. } => match n {
            naga::ArraySize::Constant(n) => format!("array<{}, {n}>", type_name(module, base)),
            _ => format!("array<{}>", type_name(module, base)),
        },
        _ => t
            .name
            .clone()
            .unwrap_or_else(|| format!("type{}", ty.index())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keep_in_range_applies_each_members_contract_and_skips_padding() {
        let contract = MemberContract {
            min: 0.0,
            max: 1.0,
            nan: 0.5,
            wrap: false,
        };
        let member = |name: &str, offset, size, ty: &str| UniformMember {
            name: name.into(),
            offset,
            size,
            ty: ty.into(),
            range: Some(contract),
        };
        let block = UniformBlock {
            name: "b".into(),
            type_name: "B".into(),
            glsl_name: StageNames {
                vertex: None,
                fragment: None,
            },
            group: 0,
            binding: 0,
            size: 64,
            stages: vec![],
            msl_slot: 0,
            hlsl: HlslRegister {
                register: 0,
                space: 0,
            },
            members: vec![member("m", 0, 48, "mat3x3<f32>"), member("x", 48, 4, "f32")],
        };
        let mut words = [7.0f32; 16];
        words[1] = f32::NAN;
        words[2] = -3.0;
        words[12] = f32::INFINITY;
        let mut bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
        block.keep_in_range(&mut bytes);
        let kept: Vec<f32> = bytes
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        assert_eq!(
            &kept[..4],
            &[1.0, 0.5, 0.0, 7.0],
            "column 0, then its padding word"
        );
        assert_eq!(&kept[4..8], &[1.0, 1.0, 1.0, 7.0]);
        assert_eq!(kept[12], 1.0, "the scalar after the matrix");
        assert_eq!(&kept[13..], &[7.0, 7.0, 7.0], "bytes past the members");
    }
}
