//! Reflection: one pass's entry of `interface.json`, built once from the pass's IR, what
//! its program declared ([`HostSetup`](super::HostSetup): semantics, ranges, colour
//! spaces, defaults, sampler and pipeline state) and the names the back ends wrote.
//! Each part of the manifest has one function here, called once, in the manifest's
//! order; nothing here writes a target.

use naga::{
    GlobalVariable, Handle, ImageClass, ImageDimension, Interpolation, Sampling, ScalarKind, Type,
    TypeInner, VectorSize,
};

use super::glsl::GlslStage;
use super::host::{address_name, color_space_name, filter_name};
use super::interface::{
    EntryPoints, FragmentOutput, HlslRegister, MemberContract, PassInterface, Sampler,
    SamplerState, StageNames, StagePair, Texture, UniformBlock, UniformMember, Varying,
    VertexAttribute,
};
use super::io::{stage_io, IoSlot};
use super::resources::{global_name, Resource, ResourceKind};
use super::{CheckedPass, ExportError, PassOutputs};
use crate::ir::declare::{Semantic, SemanticKind};

/// Builds the manifest entry of one pass from its IR, its declarations and what the
/// back ends wrote. The error names what the manifest cannot describe, or where the two
/// stages do not fit together.
pub(crate) fn reflect(
    pass: &CheckedPass<'_>,
    outputs: &PassOutputs,
) -> Result<PassInterface, ExportError> {
    let r = Reflection { pass, outputs };
    Ok(PassInterface {
        variant: pass.pass.variant.clone(),
        source_functions: pass.pass.source_functions.clone(),
        vertex_attributes: r.vertex_attributes()?,
        varyings: r.varyings()?,
        fragment_outputs: r.fragment_outputs()?,
        uniform_blocks: r.uniform_blocks()?,
        textures: r.textures()?,
        samplers: r.samplers(),
        entry_points: r.entry_points(),
        pipeline: pass.pass.host.pipeline.clone(),
    })
}

struct Reflection<'a, 'p> {
    pass: &'a CheckedPass<'p>,
    outputs: &'a PassOutputs,
}

impl Reflection<'_, '_> {
    fn module(&self) -> &naga::Module {
        self.pass.module()
    }

    fn vertex_ep(&self) -> &naga::EntryPoint {
        &self.module().entry_points[self.pass.vertex]
    }

    fn fragment_ep(&self) -> &naga::EntryPoint {
        &self.module().entry_points[self.pass.fragment]
    }

    fn error(&self, message: String) -> ExportError {
        ExportError::Interface {
            pass: self.pass.name().to_owned(),
            message,
        }
    }

    /// The GLSL name naga's writer (renamed) gave the variable at `location`.
    fn glsl_name(
        &self,
        names: &[(u32, String)],
        location: u32,
        what: &str,
    ) -> Result<String, ExportError> {
        names
            .iter()
            .find(|(l, _)| *l == location)
            .map(|(_, n)| n.clone())
            .ok_or_else(|| {
                self.error(format!(
                    "the GLSL {what} at location {location} is not declared"
                ))
            })
    }

    /// A declared semantic, checked against the type it is given: the derives check the
    /// type as written, and this catches an alias or a hand-built module.
    fn checked_semantic(
        &self,
        semantic: Option<Semantic>,
        kind: SemanticKind,
        what: &str,
        ty: &str,
    ) -> Result<Option<String>, ExportError> {
        let Some(semantic) = semantic else {
            return Ok(None);
        };
        if semantic.kind() != kind {
            return Err(self.error(format!(
                "{what} declares `{semantic}`, which is a {} semantic",
                match semantic.kind() {
                    SemanticKind::Vertex => "vertex input",
                    SemanticKind::Uniform => "uniform",
                }
            )));
        }
        let types = semantic.wgsl_types();
        if !types.is_empty() && !types.contains(&ty) {
            return Err(self.error(format!(
                "{what} declares `{semantic}`, which is a {}, but its type is {ty}",
                types.join(" or ")
            )));
        }
        Ok(Some(semantic.name().to_owned()))
    }

    /// The semantic declared for a vertex input: on the input struct's member, or on
    /// the location-bound parameter itself.
    fn input_semantic(&self, slot: &IoSlot) -> Option<Semantic> {
        let host = &self.pass.pass.host;
        let ep = self.vertex_ep();
        let name = slot.name.as_deref()?;
        ep.function
            .arguments
            .iter()
            .find_map(|arg| {
                let ty = &self.module().types[arg.ty];
                match (&ty.inner, &ty.name) {
                    (TypeInner::Struct { .. }, Some(ty_name)) if arg.binding.is_none() => {
                        host.member(ty_name, name)?.semantic
                    }
                    _ => None,
                }
            })
            .or_else(|| {
                host.inputs
                    .get(&(ep.name.clone(), name.to_owned()))
                    .copied()
            })
    }

    fn vertex_attributes(&self) -> Result<Vec<VertexAttribute>, ExportError> {
        let module = self.module();
        let mut attributes = Vec::new();
        for slot in stage_io(module, self.vertex_ep(), false) {
            let format = vertex_format(&module.types[slot.ty].inner).ok_or_else(|| {
                self.error(format!(
                    "vertex attribute at location {} has type {}, which no vertex format holds",
                    slot.location,
                    type_name(module, slot.ty)
                ))
            })?;
            let ty = type_name(module, slot.ty);
            let name = io_name(&slot);
            attributes.push(VertexAttribute {
                semantic: self.checked_semantic(
                    self.input_semantic(&slot),
                    SemanticKind::Vertex,
                    &format!("the vertex input `{name}`"),
                    &ty,
                )?,
                glsl_name: self.glsl_name(
                    &self.outputs.glsl_vertex.inputs,
                    slot.location,
                    "vertex input",
                )?,
                name,
                location: slot.location,
                format: format.to_owned(),
                ty,
            });
        }
        Ok(attributes)
    }

    /// The varyings, with the checks that the fragment stage reads only what the
    /// vertex stage writes, typed and interpolated the same, and that both GLSL files
    /// name each the same (GLSL ES 3.00 links them by name).
    fn varyings(&self) -> Result<Vec<Varying>, ExportError> {
        let module = self.module();
        let vertex_outputs = stage_io(module, self.vertex_ep(), true);
        let mut varyings = Vec::new();
        for slot in &vertex_outputs {
            let name = self.glsl_name(
                &self.outputs.glsl_vertex.outputs,
                slot.location,
                "vertex output",
            )?;
            let fragment_name = self
                .outputs
                .glsl_fragment
                .inputs
                .iter()
                .find(|(l, _)| *l == slot.location);
            if let Some((_, fragment_name)) = fragment_name {
                if *fragment_name != name {
                    return Err(self.error(format!(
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
        for input in stage_io(module, self.fragment_ep(), false) {
            match vertex_outputs.iter().find(|o| o.location == input.location) {
                None => {
                    return Err(self.error(format!(
                        "the fragment stage reads location {} (`{}`), which the vertex stage \
                         does not write",
                        input.location,
                        io_name(&input)
                    )))
                }
                Some(out) if module.types[out.ty].inner != module.types[input.ty].inner => {
                    return Err(self.error(format!(
                        "location {} is {} in the vertex stage but {} in the fragment stage",
                        input.location,
                        type_name(module, out.ty),
                        type_name(module, input.ty)
                    )))
                }
                Some(out)
                    if interpolation_name(out.interpolation)
                        != interpolation_name(input.interpolation)
                        || sampling_name(out.sampling) != sampling_name(input.sampling) =>
                {
                    return Err(self.error(format!(
                        "location {} is interpolated differently in the two stages",
                        input.location
                    )))
                }
                Some(_) => {}
            }
        }
        Ok(varyings)
    }

    fn fragment_outputs(&self) -> Result<Vec<FragmentOutput>, ExportError> {
        let module = self.module();
        stage_io(module, self.fragment_ep(), true)
            .into_iter()
            .map(|slot| {
                Ok(FragmentOutput {
                    name: io_name(&slot),
                    glsl_name: self.glsl_name(
                        &self.outputs.glsl_fragment.outputs,
                        slot.location,
                        "fragment output",
                    )?,
                    location: slot.location,
                    ty: type_name(module, slot.ty),
                })
            })
            .collect()
    }

    fn stage_names(&self, find: impl Fn(&GlslStage) -> Option<String>) -> StageNames {
        StageNames {
            vertex: find(&self.outputs.glsl_vertex),
            fragment: find(&self.outputs.glsl_fragment),
        }
    }

    fn uniform_blocks(&self) -> Result<Vec<UniformBlock>, ExportError> {
        let module = self.module();
        let mut blocks = Vec::new();
        for r in self.outputs.resources.of_kind(ResourceKind::UniformBuffer) {
            let var = &module.global_variables[r.handle];
            let ty = &module.types[var.ty];
            let members = match ty.inner {
                TypeInner::Struct { ref members, .. } => {
                    let type_name = ty.name.as_deref().unwrap_or_default();
                    let mut out = Vec::new();
                    for (i, m) in members.iter().enumerate() {
                        let name = m.name.clone().unwrap_or_else(|| format!("member{i}"));
                        out.push(self.uniform_member(type_name, name, m.offset, m.ty)?);
                    }
                    out
                }
                _ => vec![UniformMember {
                    name: r.name.clone(),
                    offset: 0,
                    size: ty.inner.size(module.to_ctx()),
                    ty: type_name(module, var.ty),
                    range: None,
                    semantic: None,
                    color_space: None,
                    default: None,
                }],
            };
            blocks.push(UniformBlock {
                name: r.name.clone(),
                type_name: type_name(module, var.ty),
                glsl_name: self.stage_names(|s| {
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
        Ok(blocks)
    }

    /// One member of a uniform block of struct type `block`, with what the struct's
    /// source declares of it and, where the type has a `Default`, its default.
    fn uniform_member(
        &self,
        block: &str,
        name: String,
        offset: u32,
        ty: Handle<Type>,
    ) -> Result<UniformMember, ExportError> {
        let module = self.module();
        let host = &self.pass.pass.host;
        let declared = host.member(block, &name);
        let wgsl = type_name(module, ty);
        let size = module.types[ty].inner.size(module.to_ctx());
        let default = host
            .structs
            .get(block)
            .and_then(|s| s.default_bytes.as_deref())
            .and_then(|bytes| components(&module.types[ty].inner, bytes.get(offset as usize..)?));
        Ok(UniformMember {
            semantic: self.checked_semantic(
                declared.and_then(|d| d.semantic),
                SemanticKind::Uniform,
                &format!("the uniform member `{block}.{name}`"),
                &wgsl,
            )?,
            range: declared.and_then(|d| d.range).map(|r| MemberContract {
                min: r.lo,
                max: r.hi,
                nan: r.if_nan,
                wrap: r.wrap,
            }),
            color_space: declared
                .and_then(|d| d.color)
                .map(|c| color_space_name(c).to_owned()),
            default,
            name,
            offset,
            size,
            ty: wgsl,
        })
    }

    fn textures(&self) -> Result<Vec<Texture>, ExportError> {
        let module = self.module();
        let mut textures = Vec::new();
        for r in self.outputs.resources.of_kind(ResourceKind::Texture) {
            let mut samplers: Vec<Handle<GlobalVariable>> =
                [&self.outputs.glsl_vertex, &self.outputs.glsl_fragment]
                    .iter()
                    .flat_map(|s| s.textures.iter())
                    .filter(|(t, _, _)| *t == r.handle)
                    .filter_map(|(_, s, _)| *s)
                    .collect();
            samplers.dedup();
            if samplers.len() > 1 {
                return Err(self.error(format!(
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
                return Err(
                    self.error(format!("`{}` is bound as a texture but is not one", r.name))
                );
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
                _ => {
                    return Err(self.error(format!(
                        "`{}` is a storage or external image, which no target binds alike",
                        r.name
                    )))
                }
            };
            textures.push(Texture {
                name: r.name.clone(),
                glsl_name: self.stage_names(|s| {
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
                color_space: self
                    .pass
                    .pass
                    .host
                    .color_space(r.binding.group, r.binding.binding)
                    .map(|c| color_space_name(c).to_owned()),
                stages: stages(r),
                msl_slot: r.msl_slot,
                hlsl: hlsl(r),
            });
        }
        Ok(textures)
    }

    fn samplers(&self) -> Vec<Sampler> {
        let module = self.module();
        self.outputs
            .resources
            .of_kind(ResourceKind::Sampler)
            .map(|r| Sampler {
                name: r.name.clone(),
                group: r.binding.group,
                binding: r.binding.binding,
                comparison: matches!(
                    module.types[module.global_variables[r.handle].ty].inner,
                    TypeInner::Sampler { comparison: true }
                ),
                state: self
                    .pass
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
            .collect()
    }

    fn entry_points(&self) -> EntryPoints {
        let pair = |vertex: &str, fragment: &str| StagePair {
            vertex: vertex.to_owned(),
            fragment: fragment.to_owned(),
        };
        let (vertex, fragment) = (&self.vertex_ep().name, &self.fragment_ep().name);
        let (msl, hlsl) = (&self.outputs.msl, &self.outputs.hlsl);
        EntryPoints {
            wgsl: pair(vertex, fragment),
            glsl: pair("main", "main"),
            spirv: pair(vertex, fragment),
            msl: pair(&msl.vertex_name, &msl.fragment_name),
            hlsl: pair(&hlsl.vertex_name, &hlsl.fragment_name),
        }
    }
}

/// The stages that use a resource.
fn stages(r: &Resource) -> Vec<String> {
    let mut stages = Vec::new();
    if r.vertex {
        stages.push("vertex".to_owned());
    }
    if r.fragment {
        stages.push("fragment".to_owned());
    }
    stages
}

fn hlsl(r: &Resource) -> HlslRegister {
    HlslRegister {
        register: r.hlsl_register,
        space: r.hlsl_space,
    }
}

/// The components of a value of type `inner` at the start of `bytes` (WGSL's uniform
/// layout: a matrix's columns 16 bytes apart for three or four rows, 8 for two), as
/// JSON numbers: floats, integers, and booleans as 0 or 1. `None` for a type with other
/// parts (a struct, an array), bytes too short, or a component JSON cannot hold (NaN,
/// infinities).
fn components(inner: &TypeInner, bytes: &[u8]) -> Option<Vec<serde_json::Number>> {
    let word = |at: usize| -> Option<[u8; 4]> { bytes.get(at..at + 4)?.try_into().ok() };
    let scalar = |s: naga::Scalar, at: usize| -> Option<serde_json::Number> {
        let w = word(at)?;
        match (s.kind, s.width) {
            // The shortest decimal that reads back as the same f32 (`0.05`, not
            // `0.05000000074505806`), as f32's `Display` writes it.
            (ScalarKind::Float, 4) => {
                let shortest = f32::from_le_bytes(w).to_string().parse::<f64>().ok()?;
                serde_json::Number::from_f64(shortest)
            }
            (ScalarKind::Sint, 4) => Some(i32::from_le_bytes(w).into()),
            (ScalarKind::Uint | ScalarKind::Bool, 4) => Some(u32::from_le_bytes(w).into()),
            _ => None,
        }
    };
    match *inner {
        TypeInner::Scalar(s) => Some(vec![scalar(s, 0)?]),
        TypeInner::Vector { size, scalar: s } => {
            (0..size as usize).map(|i| scalar(s, 4 * i)).collect()
        }
        TypeInner::Matrix {
            columns,
            rows,
            scalar: s,
        } => {
            let stride = if rows == VectorSize::Bi { 8 } else { 16 };
            (0..columns as usize)
                .flat_map(|c| (0..rows as usize).map(move |r| c * stride + 4 * r))
                .map(|at| scalar(s, at))
                .collect()
        }
        _ => None,
    }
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
