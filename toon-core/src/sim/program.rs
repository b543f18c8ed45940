//! Any declared program on the CPU: its passes drawn by the same rasterizer as toon's
//! (`clip`, `raster`, `interpolate`, `target`), with every input bound by semantic from
//! the program's own manifest. Each stage runs compiled where the pass carries its
//! twin and the twin binds to the draw (`dsl::twin`): the vertex entry point's Rust
//! function per vertex, the fragment entry point's `quad` twin per quad; else the IR
//! interpreter at `f32` (`emulate`) runs it. Nothing here names a program's types or
//! members.
//!
//! Per object, the passes are drawn in their `pipeline.order`; each pass's vertex
//! inputs come from the mesh by their `semantic` (`POSITION`, `NORMAL`, `TEXCOORD_0`,
//! `_SMOOTH_NORMAL`), its uniform blocks from the [`Frame`] and the object's parameters
//! (`bind::uniform_bytes`), its textures from the object's maps by name, and its
//! samplers from the manifest's state. What the rasterizer does not reproduce is an
//! error naming it, never a silently different picture: a varying that is not
//! interpolated perspective-correctly, more than [`MAX_VARYINGS`] varying components, a
//! depth comparison other than `less`, `less-equal` or `always`, a colour target other
//! than display-encoded `rgba8unorm`.
//!
//! ```
//! use toon_core::bind::Frame;
//! use toon_core::dsl::Vec3;
//! use toon_core::mesh::generate::sphere;
//! use toon_core::sim::program::{ProgramObject, ProgramRenderer};
//!
//! let passes = toon_core::program::default_program().unwrap();
//! let renderer = ProgramRenderer::new(&passes).unwrap();
//! let sphere = sphere(16, 8).unwrap();
//! let maps = toon_core::scene::Scene::default_scene().objects[0].maps.clone();
//! let object = ProgramObject::new(&sphere)
//!     .texture("diffuse_map", &maps.diffuse)
//!     .texture("light_ramp", &maps.ramp)
//!     .texture("emission_map", &maps.emission)
//!     .texture("outline_thickness_map", &maps.thickness);
//! let frame = Frame::looking_at(Vec3::new(0.0, 0.0, 4.0), Vec3::ZERO, 40.0, (48, 32));
//! let image = renderer.render(&frame, [0.0, 0.0, 0.0, 1.0], &[object]).unwrap();
//! assert_eq!(image.dimensions(), (48, 32));
//! ```

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::sync::Mutex;

use glam::{Mat4, Vec4};
use image::RgbaImage;
use naga::{Binding, BuiltIn, ShaderStage, TypeInner};

use crate::bind::{
    mesh_attribute, mesh_feeds, uniform_bytes, BindError, Frame, Parameters, MESH_SEMANTICS,
};
use crate::dsl::lanes::{F32xN, Vec4x4};
use crate::dsl::texture::{AddressMode, Filter, Sampler, Texture2d};
use crate::dsl::twin::{FragmentTwin, QuadShader, TwinBindings, TwinQuad, VertexTwin};
use crate::emulate::{Bindings, EmulateError, Emulator, Precision, Quad, Scratch};
use crate::export::interface::{Interface, PassInterface};
use crate::export::PassModule;
use crate::ir::declare::Semantic;
use crate::mesh::Mesh;

use super::clip::ClipVertex;
use super::raster::{
    render_target, BandRaster, Cull, DepthTest, Draw, FragmentStage, QuadInput, RasterState,
};
use super::target::Target;

/// The most varying components (floats) a pass may hand its fragment stage here: eight
/// `vec4`s.
pub const MAX_VARYINGS: usize = 32;

/// Why a program cannot be drawn on the CPU.
#[derive(Debug, thiserror::Error)]
pub enum ProgramRenderError {
    /// The passes did not export (their manifest is what binds them).
    #[error(transparent)]
    Export(#[from] crate::export::ExportError),
    /// A stage did not compile for the interpreter.
    #[error("pass `{pass}`, {stage} stage: {source}")]
    Emulate {
        /// The pass.
        pass: String,
        /// `vertex` or `fragment`.
        stage: &'static str,
        /// The interpreter's error.
        source: EmulateError,
    },
    /// Something of the pass the CPU rasterizer does not reproduce.
    #[error("pass `{pass}`: {message}")]
    Unsupported {
        /// The pass.
        pass: String,
        /// What, and what to do.
        message: String,
    },
    /// An object lacks what a pass reads.
    #[error("object {object}, pass `{pass}`: {message}")]
    Object {
        /// The object's index.
        object: usize,
        /// The pass.
        pass: String,
        /// What is missing.
        message: String,
    },
    /// A uniform block could not be written.
    #[error("object {object}, pass `{pass}`: {source}")]
    Bind {
        /// The object's index.
        object: usize,
        /// The pass.
        pass: String,
        /// Why.
        source: BindError,
    },
    /// The target is empty or larger than the GPU side renders.
    #[error("the target is {0}x{1} pixels; give each side 1 to {max}", max = super::MAX_SIZE)]
    Size(u32, u32),
}

/// One object to draw: its mesh, where it is, its material's parameters by uniform
/// member name and its textures by the texture's name in the manifest.
#[derive(Clone, Debug)]
pub struct ProgramObject<'a> {
    /// The mesh (its attributes are fed by semantic).
    pub mesh: &'a Mesh,
    /// Object to world (the `MODEL` of every semantic that needs it).
    pub model: Mat4,
    /// Material parameters; a parameter not given takes its declared default.
    pub parameters: Parameters,
    /// Textures by name (`textures[].name` of the manifest).
    pub textures: BTreeMap<String, &'a Texture2d>,
    /// Which of the renderer's programs draws it (its index in
    /// [`ProgramRenderer::with_programs`]; 0 for a renderer of one program).
    pub program: usize,
}

impl<'a> ProgramObject<'a> {
    /// `mesh` at the origin, with every parameter at its default and no textures.
    pub fn new(mesh: &'a Mesh) -> Self {
        ProgramObject {
            mesh,
            model: Mat4::IDENTITY,
            parameters: Parameters::new(),
            textures: BTreeMap::new(),
            program: 0,
        }
    }

    /// The object drawn by the renderer's program `index`.
    pub fn drawn_by(mut self, index: usize) -> Self {
        self.program = index;
        self
    }

    /// The object placed by `model`.
    pub fn placed(mut self, model: Mat4) -> Self {
        self.model = model;
        self
    }

    /// The object with parameter `name` set to `components`.
    pub fn parameter(mut self, name: &str, components: &[f32]) -> Self {
        self.parameters.insert(name.to_owned(), components.to_vec());
        self
    }

    /// The object with texture `name` bound to `texture`.
    pub fn texture(mut self, name: &str, texture: &'a Texture2d) -> Self {
        self.textures.insert(name.to_owned(), texture);
        self
    }
}

/// Where each scalar component of a stage's inputs or outputs comes from or goes, in
/// the interpreter's flat order (arguments, struct members, components).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Slot {
    /// Component `c` of the value at location `l`.
    Location(u32, u32),
    /// Component `c` of `@builtin(position)`.
    Position(u32),
    /// `@builtin(vertex_index)`.
    VertexIndex,
    /// `@builtin(instance_index)`.
    InstanceIndex,
    /// Component `i` of the packed varyings: a varying's `Location` once the pass's
    /// packing is known, so the rasterizer's loops index it directly.
    Varying(usize),
}

/// The slots of `ep`'s arguments (`output == false`) or result, the location-bound
/// values' interpolation checked: the CPU interpolates every varying perspective-
/// correctly at the pixel centre.
fn slots(module: &naga::Module, ep: &naga::EntryPoint, output: bool) -> Result<Vec<Slot>, String> {
    let mut out = Vec::new();
    let mut add = |binding: Option<&Binding>, ty: naga::Handle<naga::Type>| -> Result<(), String> {
        let count = match module.types[ty].inner {
            TypeInner::Scalar(_) => 1,
            TypeInner::Vector { size, .. } => size as u32,
            ref other => return Err(format!("a stage value of type {other:?}")),
        };
        match binding {
            Some(&Binding::Location {
                location,
                interpolation,
                sampling,
                ..
            }) => {
                let perspective = matches!(interpolation, None | Some(naga::Interpolation::Perspective));
                let center = matches!(sampling, None | Some(naga::Sampling::Center));
                if !(perspective && center) {
                    return Err(format!(
                        "location {location} is interpolated {interpolation:?}, {sampling:?}; the \
                         CPU simulator interpolates perspective-correctly at the pixel centre \
                         only, so render this pass on the GPU"
                    ));
                }
                out.extend((0..count).map(|c| Slot::Location(location, c)));
            }
            Some(Binding::BuiltIn(BuiltIn::Position { .. })) => {
                out.extend((0..4).map(Slot::Position));
            }
            Some(Binding::BuiltIn(BuiltIn::VertexIndex)) => out.push(Slot::VertexIndex),
            Some(Binding::BuiltIn(BuiltIn::InstanceIndex)) => out.push(Slot::InstanceIndex),
            Some(Binding::BuiltIn(other)) => {
                return Err(format!(
                    "the builtin {other:?} is not fed by the CPU simulator; render this pass on the GPU"
                ))
            }
            None => return Err("a stage value without a binding".to_owned()),
        }
        Ok(())
    };
    let mut visit = |binding: Option<&Binding>, ty| match module.types[ty].inner {
        TypeInner::Struct { ref members, .. } if binding.is_none() => members
            .iter()
            .try_for_each(|m| add(m.binding.as_ref(), m.ty)),
        _ => add(binding, ty),
    };
    if output {
        if let Some(result) = &ep.function.result {
            visit(result.binding.as_ref(), result.ty)?;
        }
    } else {
        for arg in &ep.function.arguments {
            visit(arg.binding.as_ref(), arg.ty)?;
        }
    }
    Ok(out)
}

/// One pass compiled for the interpreter, with how its inputs are fed.
struct CompiledPass {
    name: String,
    order: u32,
    interface: PassInterface,
    vertex: Emulator,
    fragment: Emulator,
    vertex_inputs: Vec<Slot>,
    vertex_outputs: Vec<Slot>,
    fragment_inputs: Vec<Slot>,
    /// Where the fragment colour's four components are among the outputs.
    color: [usize; 4],
    /// The varyings' locations in the order they are packed, with their sizes.
    varyings: Vec<(u32, u32)>,
    /// Where each location's components start among the packed varyings.
    varying_offsets: Vec<(u32, usize)>,
    /// The fragment entry point's quad twin, which shades instead of the interpreter
    /// wherever it binds.
    fragment_twin: Option<FragmentTwin>,
    /// The vertex entry point's Rust form, which runs the vertices instead of the
    /// interpreter wherever it binds.
    vertex_twin: Option<VertexTwin>,
    state: RasterState,
}

/// Programs compiled once for drawing on the CPU, frame after frame.
pub struct ProgramRenderer {
    /// Each program's passes, in their order.
    programs: Vec<Vec<CompiledPass>>,
    threads: usize,
}

impl ProgramRenderer {
    /// Compiles every pass of `passes` (a declared program's, built with
    /// `declare::Program::build`). The error names the pass and what the CPU cannot
    /// draw of it.
    pub fn new(passes: &[PassModule]) -> Result<Self, ProgramRenderError> {
        Self::with_programs(&[passes])
    }

    /// Compiles several programs (each a list of passes) to draw in one frame; an
    /// object names its program by index ([`ProgramObject::drawn_by`]).
    pub fn with_programs(programs: &[&[PassModule]]) -> Result<Self, ProgramRenderError> {
        let mut compiled_programs = Vec::new();
        for passes in programs {
            let files = crate::export::emit(passes, &[])?;
            let manifest: Interface = serde_json::from_slice(
                &files
                    .last()
                    .expect("emit writes interface.json last")
                    .contents,
            )
            .expect("toon's own manifest reads back");
            let mut compiled = Vec::new();
            for pass in *passes {
                compiled.push(compile_pass(pass, &manifest.passes[&pass.name])?);
            }
            compiled.sort_by_key(|p| p.order);
            compiled_programs.push(compiled);
        }
        Ok(ProgramRenderer {
            programs: compiled_programs,
            threads: default_threads(),
        })
    }

    /// The renderer on `threads` threads (at least one); every count gives the same
    /// bytes.
    pub fn with_threads(mut self, threads: usize) -> Self {
        self.threads = threads.max(1);
        self
    }

    /// Draws `objects` (each with every pass, in order) over a `frame.viewport`-sized
    /// `Rgba8Unorm` target cleared to `background` (display-encoded RGBA). `frame`'s
    /// `model` is replaced by each object's.
    pub fn render(
        &self,
        frame: &Frame,
        background: [f32; 4],
        objects: &[ProgramObject<'_>],
    ) -> Result<RgbaImage, ProgramRenderError> {
        self.render_target(frame, background, objects)
            .map(Target::into_image)
    }

    /// [`Self::render`], giving the target itself (its depth and, for a caller that
    /// keeps frames, its buffers).
    pub fn render_target(
        &self,
        frame: &Frame,
        background: [f32; 4],
        objects: &[ProgramObject<'_>],
    ) -> Result<Target, ProgramRenderError> {
        let (width, height) = frame.viewport;
        if width == 0 || height == 0 || width > super::MAX_SIZE || height > super::MAX_SIZE {
            return Err(ProgramRenderError::Size(width, height));
        }
        // Everything the draws read, made first so that the draws can borrow it.
        let mut inputs = Vec::new();
        for (index, object) in objects.iter().enumerate() {
            let passes = self.program_of(index, object)?;
            crate::bind::check_parameters(passes.iter().map(|p| &p.interface), &object.parameters)
                .map_err(|source| ProgramRenderError::Bind {
                    object: index,
                    pass: passes
                        .iter()
                        .map(|p| p.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                    source,
                })?;
            let frame = Frame {
                model: object.model,
                ..*frame
            };
            for pass in passes {
                inputs.push(DrawInputs::new(pass, index, object, &frame)?);
            }
        }
        let failure = Mutex::new(None);
        let mut draws: Vec<Box<dyn BandRaster + '_>> = Vec::new();
        let mut at = 0;
        for (index, object) in objects.iter().enumerate() {
            for pass in self.program_of(index, object)? {
                let draw_inputs = &inputs[at];
                at += 1;
                let clip = run_vertices(pass, draw_inputs, object.mesh).map_err(|source| {
                    ProgramRenderError::Emulate {
                        pass: pass.name.clone(),
                        stage: "vertex",
                        source,
                    }
                })?;
                draws.push(draw_of(
                    pass,
                    draw_inputs,
                    &clip,
                    &object.mesh.indices,
                    frame.viewport,
                    &failure,
                ));
            }
        }
        let refs: Vec<&dyn BandRaster> = draws.iter().map(|d| d.as_ref()).collect();
        let target = render_target(width, height, Vec4::from(background), &refs, self.threads);
        drop(refs);
        drop(draws);
        if let Some((pass, source)) = failure.into_inner().unwrap_or_else(|e| e.into_inner()) {
            return Err(ProgramRenderError::Emulate {
                pass,
                stage: "fragment",
                source,
            });
        }
        Ok(target)
    }

    /// The passes of the program that draws `object`.
    fn program_of(
        &self,
        index: usize,
        object: &ProgramObject<'_>,
    ) -> Result<&[CompiledPass], ProgramRenderError> {
        self.programs
            .get(object.program)
            .map(Vec::as_slice)
            .ok_or_else(|| ProgramRenderError::Object {
                object: index,
                pass: String::new(),
                message: format!(
                    "names program {} of a renderer of {}",
                    object.program,
                    self.programs.len()
                ),
            })
    }
}

fn compile_pass(
    pass: &PassModule,
    interface: &PassInterface,
) -> Result<CompiledPass, ProgramRenderError> {
    let unsupported = |message: String| ProgramRenderError::Unsupported {
        pass: pass.name.clone(),
        message,
    };
    let module = &pass.module;
    let entry = |stage| {
        module
            .entry_points
            .iter()
            .find(|e| e.stage == stage)
            .expect("emit checked both stages")
    };
    let (vs, fs) = (entry(ShaderStage::Vertex), entry(ShaderStage::Fragment));
    let emulator = |ep: &naga::EntryPoint, stage: &'static str| {
        Emulator::new(module, &ep.name, Precision::F32).map_err(|source| {
            ProgramRenderError::Emulate {
                pass: pass.name.clone(),
                stage,
                source,
            }
        })
    };
    let vertex_inputs = slots(module, vs, false).map_err(unsupported)?;
    let vertex_outputs = slots(module, vs, true).map_err(unsupported)?;
    let fragment_inputs = slots(module, fs, false).map_err(unsupported)?;
    let fragment_outputs = slots(module, fs, true).map_err(unsupported)?;
    let mut varyings: Vec<(u32, u32)> = Vec::new();
    for slot in &vertex_outputs {
        if let Slot::Location(l, _) = *slot {
            match varyings.iter_mut().find(|(at, _)| *at == l) {
                Some((_, n)) => *n += 1,
                None => varyings.push((l, 1)),
            }
        }
    }
    varyings.sort();
    let components: u32 = varyings.iter().map(|v| v.1).sum();
    if components as usize > MAX_VARYINGS {
        return Err(unsupported(format!(
            "{components} varying components; the CPU simulator draws at most {MAX_VARYINGS}"
        )));
    }
    let packed = |slots: Vec<Slot>| -> Vec<Slot> {
        slots
            .into_iter()
            .map(|slot| match slot {
                Slot::Location(l, c) => Slot::Varying(varying_offset(&varyings, l) + c as usize),
                other => other,
            })
            .collect()
    };
    let vertex_outputs = packed(vertex_outputs);
    let fragment_inputs = packed(fragment_inputs);
    let at = |c| {
        fragment_outputs
            .iter()
            .position(|s| *s == Slot::Location(0, c))
    };
    let color = match [at(0), at(1), at(2), at(3)] {
        [Some(r), Some(g), Some(b), Some(a)] => [r, g, b, a],
        _ => {
            return Err(unsupported(
                "the fragment stage writes no vec4 at location 0".to_owned(),
            ))
        }
    };
    let pipeline = pass.host.pipeline.as_ref().ok_or_else(|| {
        unsupported("no pipeline state; declare the pass with `declare::Pass`".to_owned())
    })?;
    if pipeline.color_format != "rgba8unorm" || pipeline.color_encoding != "display" {
        return Err(unsupported(format!(
            "a {} target of {} colour; the CPU simulator draws display-encoded rgba8unorm",
            pipeline.color_format, pipeline.color_encoding
        )));
    }
    let depth_test = match pipeline.depth_compare.as_deref() {
        Some("less") => DepthTest::Less,
        Some("less-equal") => DepthTest::LessEqual,
        Some("always") | None => DepthTest::Always,
        Some(other) => {
            return Err(unsupported(format!(
            "the depth test `{other}`; the CPU simulator draws `less`, `less-equal` and `always`"
        )))
        }
    };
    let cull = match pipeline.cull {
        crate::export::CullFace::None => Cull::None,
        crate::export::CullFace::Front => Cull::Front,
        crate::export::CullFace::Back => Cull::Back,
    };
    Ok(CompiledPass {
        name: pass.name.clone(),
        order: pipeline.order,
        interface: interface.clone(),
        vertex: emulator(vs, "vertex")?,
        fragment: emulator(fs, "fragment")?,
        vertex_inputs,
        vertex_outputs,
        fragment_inputs,
        color,
        varying_offsets: varyings
            .iter()
            .map(|&(l, _)| (l, varying_offset(&varyings, l)))
            .collect(),
        varyings,
        fragment_twin: pass.fragment_twin,
        vertex_twin: pass.vertex_twin,
        state: RasterState {
            cull,
            depth_test,
            depth_write: pipeline.depth_write,
            blend: pipeline.blend == crate::export::Blend::Alpha,
        },
    })
}

/// What one draw binds: its uniform blocks' bytes, its textures and samplers, and the
/// mesh attribute behind each vertex input location.
struct DrawInputs<'a> {
    blocks: Vec<((u32, u32), Vec<u8>)>,
    textures: Vec<((u32, u32), &'a Texture2d)>,
    samplers: Vec<((u32, u32), Sampler)>,
    attributes: BTreeMap<u32, Semantic>,
}

impl<'a> DrawInputs<'a> {
    fn new(
        pass: &CompiledPass,
        index: usize,
        object: &ProgramObject<'a>,
        frame: &Frame,
    ) -> Result<Self, ProgramRenderError> {
        let object_error = |message: String| ProgramRenderError::Object {
            object: index,
            pass: pass.name.clone(),
            message,
        };
        let iface = &pass.interface;
        let mut blocks = Vec::new();
        for block in &iface.uniform_blocks {
            let bytes = uniform_bytes(block, frame, &object.parameters).map_err(|source| {
                ProgramRenderError::Bind {
                    object: index,
                    pass: pass.name.clone(),
                    source,
                }
            })?;
            blocks.push(((block.group, block.binding), bytes));
        }
        let mut textures = Vec::new();
        for texture in &iface.textures {
            let Some(&bound) = object.textures.get(&texture.name) else {
                let names: Vec<&str> = iface.textures.iter().map(|t| t.name.as_str()).collect();
                return Err(object_error(format!(
                    "no texture `{}` given; the pass samples: {}",
                    texture.name,
                    names.join(", ")
                )));
            };
            textures.push(((texture.group, texture.binding), bound));
        }
        let mut samplers = Vec::new();
        for sampler in &iface.samplers {
            let state = sampler.state.as_ref().ok_or_else(|| {
                object_error(format!(
                    "the sampler `{}` declares no state; give its `#[sampler]` a filter and address",
                    sampler.name
                ))
            })?;
            let address = |a: &str| {
                if a == "repeat" {
                    AddressMode::Repeat
                } else {
                    AddressMode::ClampToEdge
                }
            };
            let filter = if state.filter == "linear" {
                Filter::Linear
            } else {
                Filter::Nearest
            };
            samplers.push((
                (sampler.group, sampler.binding),
                Sampler {
                    filter,
                    address_u: address(&state.address_u),
                    address_v: address(&state.address_v),
                },
            ));
        }
        let mut attributes = BTreeMap::new();
        for attribute in &iface.vertex_attributes {
            let semantic = attribute
                .semantic
                .as_deref()
                .and_then(Semantic::named)
                .ok_or_else(|| {
                    object_error(format!(
                        "the vertex input `{}` has no semantic, so no mesh attribute feeds it; \
                         declare one with `#[semantic(..)]`",
                        attribute.name
                    ))
                })?;
            if !mesh_feeds(semantic) {
                return Err(object_error(format!(
                    "the mesh has no {semantic} attribute for `{}` (meshes have {MESH_SEMANTICS})",
                    attribute.name
                )));
            }
            attributes.insert(attribute.location, semantic);
        }
        Ok(DrawInputs {
            blocks,
            textures,
            samplers,
            attributes,
        })
    }

    fn bindings(&self) -> Bindings<'_> {
        let mut bindings = Bindings::new();
        for ((group, binding), bytes) in &self.blocks {
            bindings = bindings.uniform(*group, *binding, bytes);
        }
        for ((group, binding), texture) in &self.textures {
            bindings = bindings.texture(*group, *binding, texture);
        }
        for ((group, binding), sampler) in &self.samplers {
            bindings = bindings.sampler(*group, *binding, *sampler);
        }
        bindings
    }
}

/// The vertex stage over every vertex of `mesh`, four at a time (the interpreter's
/// quad): clip positions and packed varyings.
fn run_vertices(
    pass: &CompiledPass,
    inputs: &DrawInputs<'_>,
    mesh: &Mesh,
) -> Result<Vec<(Vec4, Vec<f32>)>, EmulateError> {
    if let Some(out) = run_vertex_twin(pass, inputs, mesh) {
        return Ok(out);
    }
    let bindings = inputs.bindings();
    let mut scratch = Scratch::new();
    let mut flat_in = vec![[0.0; 4]; pass.vertex_inputs.len()];
    let mut flat_out = vec![[0.0; 4]; pass.vertex_outputs.len()];
    let count = mesh.vertices.len();
    let mut out = Vec::with_capacity(count);
    for first in (0..count).step_by(4) {
        let lanes = [first, first + 1, first + 2, first + 3].map(|v| v.min(count - 1));
        for (slot, value) in pass.vertex_inputs.iter().zip(&mut flat_in) {
            *value = lanes.map(|v| match *slot {
                Slot::Location(l, c) => inputs
                    .attributes
                    .get(&l)
                    .and_then(|&s| mesh_attribute(mesh, s, v))
                    .map_or(0.0, |a| f64::from(a[c as usize])),
                Slot::VertexIndex => v as f64,
                Slot::InstanceIndex | Slot::Position(_) | Slot::Varying(_) => 0.0,
            });
        }
        pass.vertex
            .run_flat(&mut scratch, &bindings, &flat_in, &mut flat_out)?;
        for lane in 0..4.min(count - first) {
            let mut position = [0.0f32; 4];
            let mut varyings = vec![0.0f32; MAX_VARYINGS];
            for (slot, value) in pass.vertex_outputs.iter().zip(&flat_out) {
                let x = value[lane] as f32;
                match *slot {
                    Slot::Position(c) => position[c as usize] = x,
                    Slot::Varying(i) => varyings[i] = x,
                    _ => {}
                }
            }
            out.push((Vec4::from(position), varyings));
        }
    }
    Ok(out)
}

/// The vertex stage over every vertex of `mesh` by the entry point's Rust form, or
/// `None` where the pass has none or it does not bind (then the interpreter runs it).
fn run_vertex_twin(
    pass: &CompiledPass,
    inputs: &DrawInputs<'_>,
    mesh: &Mesh,
) -> Option<Vec<(Vec4, Vec<f32>)>> {
    let shader = pass.vertex_twin?.bind(&TwinBindings {
        uniforms: &inputs.blocks,
        textures: &inputs.textures,
        samplers: &inputs.samplers,
        varyings: &pass.varying_offsets,
    })?;
    let sizes: BTreeMap<u32, (usize, usize)> = pass
        .varyings
        .iter()
        .map(|&(l, n)| (l, (varying_offset(&pass.varyings, l), n as usize)))
        .collect();
    let mut out = Vec::with_capacity(mesh.vertices.len());
    for v in 0..mesh.vertices.len() {
        let mut attribute = |location: u32| {
            inputs
                .attributes
                .get(&location)
                .and_then(|&s| mesh_attribute(mesh, s, v))
                .unwrap_or([0.0, 0.0, 0.0, 1.0])
        };
        let mut position = Vec4::ZERO;
        let mut varyings = vec![0.0f32; MAX_VARYINGS];
        let mut sink = |location: Option<u32>, c: [f32; 4]| match location {
            None => position = Vec4::from(c),
            Some(l) => {
                if let Some(&(at, n)) = sizes.get(&l) {
                    varyings[at..at + n].copy_from_slice(&c[..n]);
                }
            }
        };
        if !shader(&mut attribute, v as u32, &mut sink) {
            return None;
        }
        out.push((position, varyings));
    }
    Some(out)
}

/// Where location `l`'s components start among the packed varyings.
fn varying_offset(varyings: &[(u32, u32)], l: u32) -> usize {
    varyings
        .iter()
        .take_while(|(at, _)| *at != l)
        .map(|(_, n)| *n as usize)
        .sum()
}

thread_local! {
    /// Each rendering thread's interpreter memory and its quads' flat inputs and
    /// outputs, reused for every quad it shades.
    static SCRATCH: RefCell<(Scratch, Vec<Quad>, Vec<Quad>)> =
        RefCell::new((Scratch::new(), Vec::new(), Vec::new()));
}

/// A pass's fragment stage run by the interpreter on each quad. The first error is
/// kept (and the quad left transparent black) so that the render reports it.
struct EmulatedStage<'a> {
    pass: &'a CompiledPass,
    bindings: Bindings<'a>,
    failure: &'a Mutex<Option<(String, EmulateError)>>,
}

impl<const N: usize> FragmentStage<N> for EmulatedStage<'_> {
    fn shade(&self, quad: &QuadInput<N>) -> Vec4x4 {
        let pass = self.pass;
        let position = [
            quad.position.x,
            quad.position.y,
            quad.position.z,
            quad.position.w,
        ];
        let run = SCRATCH.with(|scratch| {
            let (scratch, inputs, outputs) = &mut *scratch.borrow_mut();
            inputs.clear();
            inputs.extend(pass.fragment_inputs.iter().map(|slot| {
                let lanes: [f32; 4] = match *slot {
                    Slot::Position(c) => position[c as usize].0,
                    Slot::Varying(i) => quad.varyings[i].0,
                    _ => [0.0; 4],
                };
                lanes.map(f64::from)
            }));
            outputs.resize(pass.fragment.output_len(), [0.0; 4]);
            pass.fragment
                .run_flat(scratch, &self.bindings, inputs, outputs)
                .map(|()| pass.color.map(|at| F32xN(outputs[at].map(|x| x as f32))))
        });
        let color = match run {
            Ok(color) => color,
            Err(e) => {
                let mut failure = self.failure.lock().unwrap_or_else(|e| e.into_inner());
                failure.get_or_insert((pass.name.clone(), e));
                return Vec4x4::splat(Vec4::ZERO);
            }
        };
        let [x, y, z, w] = color;
        Vec4x4 { x, y, z, w }
    }
}

/// A pass's fragment stage: its entry point's quad twin where it has one that binds,
/// else the interpreter.
enum Stage<'a> {
    Twin(QuadShader<'a>),
    Emulated(Box<EmulatedStage<'a>>),
}

impl<const N: usize> FragmentStage<N> for Stage<'_> {
    fn shade(&self, quad: &QuadInput<N>) -> Vec4x4 {
        match self {
            Stage::Twin(shader) => shader(&TwinQuad {
                position: quad.position,
                varyings: &quad.varyings,
            }),
            Stage::Emulated(stage) => stage.as_ref().shade(quad),
        }
    }
}

/// The draw of one pass of one object, with its varyings packed into the narrowest
/// width the rasterizer is built for that holds them.
fn draw_of<'a>(
    pass: &'a CompiledPass,
    inputs: &'a DrawInputs<'a>,
    clip: &[(Vec4, Vec<f32>)],
    indices: &[u32],
    (width, height): (u32, u32),
    failure: &'a Mutex<Option<(String, EmulateError)>>,
) -> Box<dyn BandRaster + 'a> {
    let twin = pass.fragment_twin.and_then(|twin| {
        twin.bind(&TwinBindings {
            uniforms: &inputs.blocks,
            textures: &inputs.textures,
            samplers: &inputs.samplers,
            varyings: &pass.varying_offsets,
        })
    });
    let stage = match twin {
        Some(shader) => Stage::Twin(shader),
        None => Stage::Emulated(Box::new(EmulatedStage {
            pass,
            bindings: inputs.bindings(),
            failure,
        })),
    };
    fn packed<const N: usize>(clip: &[(Vec4, Vec<f32>)]) -> Vec<ClipVertex<N>> {
        clip.iter()
            .map(|(position, varyings)| ClipVertex {
                position: *position,
                varyings: std::array::from_fn(|i| varyings[i]),
            })
            .collect()
    }
    let components: usize = pass.varyings.iter().map(|v| v.1 as usize).sum();
    match components {
        0..=4 => Box::new(Draw::new(
            width,
            height,
            &packed::<4>(clip),
            indices,
            pass.state,
            stage,
        )),
        5..=8 => Box::new(Draw::new(
            width,
            height,
            &packed::<8>(clip),
            indices,
            pass.state,
            stage,
        )),
        9..=16 => Box::new(Draw::new(
            width,
            height,
            &packed::<16>(clip),
            indices,
            pass.state,
            stage,
        )),
        _ => Box::new(Draw::new(
            width,
            height,
            &packed::<32>(clip),
            indices,
            pass.state,
            stage,
        )),
    }
}

/// Builds one program's passes, or says why it cannot.
type BuildPasses<'a> = Box<dyn Fn() -> Result<Vec<PassModule>, String> + 'a>;

/// A scene's objects for the generic renderers: the distinct programs that draw them
/// (a library program's passes, or toon's variant for a toon material), and each object
/// as a [`ProgramObject`] naming its program, with its parameters and maps by name.
pub struct ScenePrograms<'s> {
    /// Each distinct program's passes, in the order objects first use them.
    pub programs: Vec<Vec<PassModule>>,
    /// What each of [`Self::programs`] is (`program NAME`, or `toon KEY` for a toon
    /// variant): equal keys mean equal passes, so a renderer compiled for one list of
    /// keys draws every scene with that list.
    pub keys: Vec<String>,
    /// The scene's objects, in order.
    pub objects: Vec<ProgramObject<'s>>,
}

/// Programs built for earlier frames, by their [`ScenePrograms::keys`], so that a scene
/// drawn frame after frame builds each of its programs once
/// ([`ScenePrograms::of_cached`]).
#[derive(Debug, Default)]
pub struct BuiltPrograms {
    built: Vec<(String, Vec<PassModule>)>,
}

impl<'s> ScenePrograms<'s> {
    /// `scene`'s objects: those with `[object.program]` by their program, the others by
    /// toon's program variant for their effects (without the outline pass when
    /// `outline` is false), built with `numerics`. The error names the program that
    /// does not build.
    pub fn of(
        scene: &'s crate::scene::Scene,
        numerics: crate::program::numerics::Numerics,
        outline: bool,
    ) -> Result<Self, ProgramRenderError> {
        Self::of_cached(scene, numerics, outline, &mut BuiltPrograms::default())
    }

    /// [`Self::of`], taking each program from `built` where an earlier call built it
    /// (with the same numerics and outline choice: they are part of the keys), and
    /// keeping there what it builds.
    pub fn of_cached(
        scene: &'s crate::scene::Scene,
        numerics: crate::program::numerics::Numerics,
        outline: bool,
        built: &mut BuiltPrograms,
    ) -> Result<Self, ProgramRenderError> {
        use crate::program::effects::Effects;
        let mut programs: Vec<Vec<PassModule>> = Vec::new();
        let mut keys: Vec<String> = Vec::new();
        let mut objects = Vec::new();
        for object in &scene.objects {
            let (key, build): (String, BuildPasses<'_>) = match &object.program {
                Some(p) => (
                    format!("program {}", p.program.name()),
                    Box::new(|| p.program.build().map_err(|e| e.to_string())),
                ),
                None => {
                    let mut effects = object.effects;
                    if !outline {
                        effects.remove(Effects::OUTLINE);
                    }
                    let key = effects.key();
                    let variant = key.clone();
                    (
                        format!("toon {key} {numerics:?}"),
                        Box::new(move || {
                            crate::program::program_with(effects, numerics, &variant)
                                .map_err(|e| e.to_string())
                        }),
                    )
                }
            };
            let index = match keys.iter().position(|k| *k == key) {
                Some(i) => i,
                None => {
                    let passes = match built.built.iter().find(|(k, _)| *k == key) {
                        Some((_, passes)) => passes.clone(),
                        None => {
                            let passes =
                                build().map_err(|message| ProgramRenderError::Unsupported {
                                    pass: key.clone(),
                                    message,
                                })?;
                            built.built.push((key.clone(), passes.clone()));
                            passes
                        }
                    };
                    keys.push(key);
                    programs.push(passes);
                    programs.len() - 1
                }
            };
            let mut drawn = ProgramObject::new(&object.mesh)
                .placed(object.transform)
                .drawn_by(index);
            let (parameters, textures) = object.inputs();
            drawn.textures = textures;
            drawn.parameters = match &object.program {
                Some(_) => parameters,
                // toon's material less the members a variant's cut-down blocks no
                // longer hold.
                None => {
                    let read = crate::export::uniform_member_names(&programs[index]);
                    parameters
                        .into_iter()
                        .filter(|(name, _)| read.contains(name))
                        .collect()
                }
            };
            objects.push(drawn);
        }
        Ok(ScenePrograms {
            programs,
            keys,
            objects,
        })
    }
}

/// Renders `scene` through the generic path: every object by its program (toon's
/// materials by their variants), both stages interpreted. What `sim::render` does for a
/// scene with `[object.program]` objects.
pub fn render_scene(
    scene: &crate::scene::Scene,
    options: &super::SimOptions,
) -> Result<Target, ProgramRenderError> {
    SceneRenderer::default().render(scene, options)
}

/// Draws scenes through the generic path frame after frame, building and compiling
/// each program once: what `sim::Renderer` keeps for scenes with `[object.program]`
/// objects, so that `toon animate` and `toon bench` time the frames, not the builds.
#[derive(Default)]
pub struct SceneRenderer {
    built: BuiltPrograms,
    compiled: Option<(Vec<String>, ProgramRenderer)>,
}

impl std::fmt::Debug for SceneRenderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SceneRenderer")
            .field("built", &self.built.built.len())
            .field("compiled", &self.compiled.as_ref().map(|(keys, _)| keys))
            .finish()
    }
}

impl SceneRenderer {
    /// [`render_scene`], with the programs of earlier calls reused where the scene's
    /// objects are drawn by the same ones.
    pub fn render(
        &mut self,
        scene: &crate::scene::Scene,
        options: &super::SimOptions,
    ) -> Result<Target, ProgramRenderError> {
        let set =
            ScenePrograms::of_cached(scene, options.numerics, options.outline, &mut self.built)?;
        let renderer = match &mut self.compiled {
            Some((keys, renderer)) if *keys == set.keys => renderer,
            compiled => {
                let programs: Vec<&[PassModule]> = set.programs.iter().map(Vec::as_slice).collect();
                let renderer = ProgramRenderer::with_programs(&programs)?;
                &mut compiled.insert((set.keys.clone(), renderer)).1
            }
        };
        renderer.threads = options.threads.map_or_else(default_threads, |t| t.max(1));
        draw_scene(renderer, scene, &set)
    }
}

/// As many threads as the machine runs at once.
fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
}

/// One frame of `scene`'s objects with `renderer`.
fn draw_scene(
    renderer: &ProgramRenderer,
    scene: &crate::scene::Scene,
    set: &ScenePrograms<'_>,
) -> Result<Target, ProgramRenderError> {
    let frame = scene_frame(scene);
    renderer.render_target(&frame, scene.background.to_array(), &set.objects)
}

/// What the generic renderers bind for `scene`: its camera, light and target size, and
/// the first object's placement, which each object's own replaces when it is drawn.
pub fn scene_frame(scene: &crate::scene::Scene) -> Frame {
    let frame = match scene.objects.first() {
        Some(first) => scene.frame(first),
        None => Frame::looking_at(
            glam::Vec3::Z,
            glam::Vec3::ZERO,
            40.0,
            (scene.width, scene.height),
        ),
    };
    Frame {
        viewport: (scene.width, scene.height),
        ..frame
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::declare::{Pass, Program};
    use crate::dsl::*;
    use crate::export::CullFace;

    #[derive(ShaderIo, Clone, Copy, Debug, Default, PartialEq)]
    pub struct TwinVertex {
        #[location(0)]
        #[semantic(POSITION)]
        pub position: Vec3,
        #[location(1)]
        #[semantic(NORMAL)]
        pub normal: Vec3,
        #[location(2)]
        #[semantic(TEXCOORD_0)]
        pub uv: Vec2,
    }

    #[derive(ShaderIo, Clone, Copy, Debug, Default, PartialEq)]
    pub struct TwinVaryings {
        #[builtin(position)]
        pub clip: Vec4,
        #[location(0)]
        pub normal: Vec3,
        #[location(1)]
        pub uv: Vec2,
    }

    #[derive(Uniform, Clone, Copy, Debug, PartialEq)]
    pub struct TwinScene {
        #[semantic(MODELVIEWPROJECTION)]
        pub mvp: Mat4,
        #[semantic(LIGHT_DIRECTION)]
        pub light: Vec3,
    }

    #[derive(Uniform, Clone, Copy, Debug, Default, PartialEq)]
    pub struct TwinPaint {
        #[range(0.5, 8.0)]
        pub power: f32,
    }

    #[allow(dead_code, reason = "the test draws the forms, not the Rust functions")]
    #[shader(vertex)]
    pub fn twin_vs(v: TwinVertex, #[uniform(binding = 0)] scene: TwinScene) -> TwinVaryings {
        TwinVaryings {
            clip: scene.mvp * vec4(v.position.x, v.position.y, v.position.z, 1.0),
            normal: v.normal,
            uv: v.uv,
        }
    }

    /// Reads every kind of input a twin binds: varyings, the fragment position, two
    /// blocks, a texture and a sampler.
    #[allow(dead_code, reason = "the test draws the forms, not the Rust functions")]
    #[shader(fragment)]
    pub fn twin_fs(
        v: TwinVaryings,
        #[uniform(binding = 0)] scene: TwinScene,
        #[uniform(binding = 1)] paint: TwinPaint,
        #[texture(binding = 2, color_space = srgb)] map: &Texture2d,
        #[sampler(binding = 3, filter = linear, address = repeat)] s: &Sampler,
    ) -> Vec4 {
        let lit = pow(
            saturate(dot(normalize(v.normal), normalize(scene.light))),
            paint.power,
        );
        let texel = sample(map, s, v.uv * 3.0).xyz();
        let rows = fract(v.clip.y * 0.125);
        vec4(texel.x * lit, texel.y * lit, rows, 1.0)
    }

    fn passes() -> Vec<PassModule> {
        Program::new("twin")
            .pass(Pass::new("main", twin_vs::entry(), twin_fs::entry()).cull(CullFace::None))
            .build()
            .expect("the test program builds")
    }

    fn map() -> Texture2d {
        Texture2d::from_fn(8, 8, ColorSpace::Srgb, |x, y| {
            [(x * 31) as u8, (y * 29) as u8, ((x ^ y) * 17) as u8, 255]
        })
        .expect("the test texture")
    }

    #[test]
    fn entry_points_carry_their_twins_and_they_bind_to_a_draw() {
        let passes = passes();
        assert!(passes[0].fragment_twin.is_some(), "entry() gives the twin");
        let renderer = ProgramRenderer::new(&passes).expect("compiles");
        let pass = &renderer.programs[0][0];
        let sphere = crate::mesh::generate::sphere(12, 6).expect("sphere");
        let map = map();
        let object = ProgramObject::new(&sphere).texture("map", &map);
        let frame = Frame::looking_at(
            glam::Vec3::new(0.0, 0.0, 4.0),
            glam::Vec3::ZERO,
            40.0,
            (32, 32),
        );
        let inputs = DrawInputs::new(pass, 0, &object, &frame).expect("binds");
        // The vertex stage by its Rust form and by the interpreter: the same f32
        // arithmetic (matrix products), so the same values up to the order a product's
        // terms are summed in, a few ULP of the largest term.
        assert!(
            passes[0].vertex_twin.is_some(),
            "entry() gives the vertex twin"
        );
        let by_twin = run_vertex_twin(pass, &inputs, &sphere).expect("the vertex twin binds");
        let mut interpreted_pass = ProgramRenderer::new(&passes).expect("compiles");
        interpreted_pass.programs[0][0].vertex_twin = None;
        let by_ir = run_vertices(&interpreted_pass.programs[0][0], &inputs, &sphere).expect("runs");
        assert_eq!(by_twin.len(), sphere.vertices.len());
        for ((p, v), (q, w)) in by_twin.iter().zip(&by_ir) {
            assert!(
                (*p - *q).abs().max_element() <= 1e-5 * p.abs().max_element().max(1.0),
                "{p} against {q}"
            );
            for (a, b) in v.iter().zip(w) {
                assert!((a - b).abs() <= 1e-6, "varying {a} against {b}");
            }
        }
        // Some varying is written: the normals and coordinates are not all zero.
        assert!(by_twin
            .iter()
            .any(|(_, v)| v[..5].iter().any(|c| *c != 0.0)));
        let bindings = TwinBindings {
            uniforms: &inputs.blocks,
            textures: &inputs.textures,
            samplers: &inputs.samplers,
            varyings: &pass.varying_offsets,
        };
        let shader = pass
            .fragment_twin
            .and_then(|t| t.bind(&bindings))
            .expect("the twin binds to everything the draw gives");
        // The twin and the interpreter on the same quads: the same arithmetic in f32,
        // but `pow`, `normalize` and the sRGB decode are each side's own
        // implementation, within a few ULP of each other; 1e-5 is far below the
        // 1/255 step a pixel is stored with and far above those ULPs.
        let failure = Mutex::new(None);
        let emulated = EmulatedStage {
            pass,
            bindings: inputs.bindings(),
            failure: &failure,
        };
        for k in 0..50 {
            let t = k as f32 / 50.0;
            let f = |a: f32, b: f32| F32xN([a, a + b, a - b, a + 2.0 * b]);
            let mut varyings = [F32x4::splat(0.0); 8];
            varyings[0] = f(t.sin(), 0.05);
            varyings[1] = f(t.cos(), -0.03);
            varyings[2] = f(0.3, 0.02);
            varyings[3] = f(t * 2.0, 0.01);
            varyings[4] = f(1.0 - t, 0.015);
            let quad = QuadInput::<8> {
                x: 2 * k,
                y: 4,
                covered: Boolx4::splat(true),
                position: Vec4x4 {
                    x: f(2.0 * k as f32 + 0.5, 1.0),
                    y: f(4.5 + 37.0 * t, 1.0),
                    z: F32x4::splat(0.5),
                    w: F32x4::splat(1.0),
                },
                varyings,
            };
            let twin = shader(&TwinQuad {
                position: quad.position,
                varyings: &quad.varyings,
            });
            let interpreted = <EmulatedStage<'_> as FragmentStage<8>>::shade(&emulated, &quad);
            for (a, b) in [
                (twin.x, interpreted.x),
                (twin.y, interpreted.y),
                (twin.z, interpreted.z),
                (twin.w, interpreted.w),
            ] {
                for lane in 0..4 {
                    let (a, b) = (a.lane(lane), b.lane(lane));
                    assert!(
                        (a - b).abs() <= 1e-5,
                        "quad {k}, lane {lane}: twin {a}, interpreter {b}"
                    );
                }
            }
        }
        assert!(failure.into_inner().unwrap().is_none());
    }

    #[test]
    fn frames_shaded_by_the_twin_match_the_interpreters() {
        let with_twin = passes();
        let mut without = with_twin.clone();
        without[0].fragment_twin = None;
        without[0].vertex_twin = None;
        let sphere = crate::mesh::generate::sphere(24, 12).expect("sphere");
        let map = map();
        let object = ProgramObject::new(&sphere)
            .texture("map", &map)
            .parameter("power", &[3.0]);
        let frame = Frame::looking_at(
            glam::Vec3::new(0.5, 1.0, 3.5),
            glam::Vec3::ZERO,
            40.0,
            (96, 64),
        );
        let render = |passes: &[PassModule]| {
            ProgramRenderer::new(passes)
                .expect("compiles")
                .render(&frame, [0.1, 0.1, 0.1, 1.0], std::slice::from_ref(&object))
                .expect("renders")
        };
        let (a, b) = (render(&with_twin), render(&without));
        // As above, the two differ by a few ULP, so a stored byte differs by at most
        // one step, only where a value sits on a rounding boundary.
        let mut differing = 0;
        for (p, q) in a.pixels().zip(b.pixels()) {
            for c in 0..4 {
                let d = p.0[c].abs_diff(q.0[c]);
                assert!(d <= 1, "{p:?} against {q:?}");
                differing += usize::from(d > 0);
            }
        }
        assert!(
            differing * 1000 <= a.len(),
            "{differing} bytes of {} differ",
            a.len()
        );
        // The sphere is drawn: the frame is not the background alone.
        assert!(a.pixels().filter(|p| p.0[2] != 26).count() > 500);
    }
}
