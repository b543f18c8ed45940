//! Any toon program (`toon_core::declare::Program`) as a Bevy 0.19 material, bound from
//! its manifest and lit by Bevy's own lights and camera.
//!
//! ```ignore
//! app.add_plugins((DefaultPlugins, ProgramPlugin));
//! let program = Arc::new(ShaderProgram::new(&gooch::program())?);
//! let material = ProgramMaterial::new(&program)
//!     .with_parameters(&Gooch { warm: Vec3::new(0.6, 0.3, 0.1), ..Gooch::default() })
//!     .with_map("texture", images.add(albedo));
//! let mesh = meshes.add(toon_bevy::prepare_mesh(&Sphere::new(1.0).mesh().build())?);
//! commands.spawn((Mesh3d(mesh), ProgramMaterial3d(materials.add(material))));
//! commands.spawn((DirectionalLight::default(), Transform::default().looking_to(-Vec3::Y, Vec3::Z)));
//! ```
//!
//! # What is bound, and from where
//!
//! Nothing here names a program's types or members: every value is found through the
//! program's own manifest (`interface.json`, [`toon_core::export::Interface`]).
//!
//! - **Uniform members with a semantic** are written by `toon_core::bind::uniform_bytes`
//!   from a [`Frame`] the plugin fills each frame from Bevy: `MODEL` is the entity's
//!   `GlobalTransform`; `VIEW` the inverse of the active 3D camera's `GlobalTransform`;
//!   `PROJECTION` the camera's own `clip_from_view` (Bevy's reverse-Z, see *Depth*);
//!   `CAMERA_POSITION` the camera's translation; `VIEWPORT` / `VIEWPORT_SIZE` its
//!   `physical_viewport_size`; `TIME` Bevy's `Time::elapsed_secs`; the light and the
//!   ambient from Bevy's lights (below). `bind` defines what each semantic's value is,
//!   so the values are the ones toon's own renderers write.
//! - **Material parameters** (members without a semantic) by member name from
//!   [`ProgramMaterial::parameters`], each else its declared default, kept in its
//!   declared range as the program's `to_bytes` keeps it.
//! - **Maps** by the texture's name in the program ([`ProgramMaterial::maps`]); the
//!   texture's declared colour space is the image's format ([`image_from_texture`] makes
//!   `Rgba8UnormSrgb` for `srgb`), and each sampler is created in its declared state.
//! - **Mesh attributes** by semantic onto Bevy's: `POSITION`, `NORMAL`, `TANGENT`,
//!   `TEXCOORD_0`/`_1`, `COLOR_0`, `JOINTS_0`, `WEIGHTS_0` onto `Mesh::ATTRIBUTE_*`, and a
//!   custom `_NAME` onto the [`MeshVertexAttribute`] [`custom_attribute`] names after it.
//! - **Pipeline state** per pass from `HostSetup::pipeline`: culling, depth test and
//!   write, blending, and the pass's draw order.
//!
//! # Lights
//!
//! The light is Bevy's own [`DirectionalLight`]: `LIGHT_DIRECTION` is its
//! `GlobalTransform`'s back (+Z) axis, the direction *towards* the light (Bevy's lights
//! shine along their forward, -Z), and `LIGHT_COLOR` its linear colour times its
//! illuminance over [`LUX_PER_INTENSITY`]: 10 000 lux (Bevy's default illuminance,
//! `light_consts::lux::AMBIENT_DAYLIGHT`) is toon's intensity 1, so Bevy's default
//! light is toon's default white light, and a scene's `[light] intensity = i` is an
//! illuminance of `i * 10 000` lux. With several, the brightest is taken; with none,
//! the light is black. `AMBIENT_COLOR` is Bevy's ambient light, the camera's
//! [`AmbientLight`] component or else the [`GlobalAmbientLight`] resource: its linear
//! colour times its brightness over [`BRIGHTNESS_PER_AMBIENT`] (1 000 cd/m², what
//! Bevy's default camera exposure, EV100 9.7, shows as about 1).
//!
//! # How the WGSL is made, and why this way
//!
//! The shaders are never text copied from toon: [`ShaderProgram::new`] builds each pass
//! (`Program::build`), moves every binding from its group to Bevy's material group
//! ([`MATERIAL_BIND_GROUP`], 3), and writes WGSL with toon's own exporter
//! (`toon_core::export::emit`, which also checks the text by parsing it back). The
//! result is *raw WGSL that declares what Bevy binds*: it imports nothing of Bevy's
//! (`bevy_pbr::mesh_functions`, the view bindings), because the program's vertex stage
//! takes its matrices from its own uniform blocks, and splicing Bevy's mesh bindings into
//! the IR would make the Bevy shaders differ from the ones every other toon host runs
//! and the CPU simulator checks. Bevy still binds its view (group 0) and mesh (group 2)
//! groups; the shader just does not read them. Each pass's material group layout is its
//! own, from the manifest: `specialize` puts it in the pipeline layout and
//! `as_bind_group` creates the bind group against it.
//!
//! # Passes and draw order
//!
//! A Bevy material draws once per entity, and two materials on one entity draw only one
//! (bevy issue 20092). So each [`ProgramMaterial3d`] entity gets one child entity per
//! pass, sharing its mesh, each with an internal [`PassDraw`] material. Bevy orders the
//! draws of a binned phase by pipeline, not by entity, so the plugin keeps the
//! program's pass order with two phases that Bevy's main opaque pass draws one after
//! the other: the passes of the program's lowest `order` in `Opaque3d`, those of the
//! next in `AlphaMask3d` (its alpha cutoff unused; the shaders do not discard). Every
//! entity's first passes are so drawn before every entity's second passes: per object
//! the order is the program's, but a later object's first pass in front of an earlier
//! object's second pass is covered by it (only where objects overlap on screen). A
//! program with more than two distinct orders is refused. Blended passes stay in these
//! phases too: Bevy's `Transparent3d` would draw a first-order blended pass after its
//! object's second pass. The children are not frustum culled: a vertex stage may move
//! vertices outside the mesh's bounds (an inverted hull does).
//!
//! # Depth
//!
//! Programs declare WebGPU's depth range and comparisons (`less`, ...); Bevy's main pass
//! is reverse-Z, cleared to 0. With Bevy's camera the plugin gives `PROJECTION` as
//! Bevy's own `clip_from_view` and reverses each pass's comparison (`less` is drawn as
//! `greater`, `less-equal` as `greater-equal`), so programs share the depth buffer with
//! Bevy's own meshes. With exact matrices ([`ExactFrame`]) it maps clip z to `w - z`
//! ([`REVERSE_Z`]), which leaves x, y and w (so every pixel's coverage) as they are and
//! reverses the depth order to Bevy's.

use std::collections::{BTreeMap, HashMap, HashSet};
use std::hash::{Hash, Hasher};
use std::marker::PhantomData;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

use bevy::asset::RenderAssetUsages;
use bevy::camera::visibility::NoFrustumCulling;
use bevy::ecs::system::lifetimeless::SRes;
use bevy::ecs::system::SystemParamItem;
use bevy::light::GlobalAmbientLight;
use bevy::mesh::{
    Indices, MeshVertexAttribute, MeshVertexBufferLayoutRef, PrimitiveTopology, VertexFormat,
};
use bevy::pbr::{
    Material, MaterialPipeline, MaterialPipelineKey, MaterialPlugin, MeshMaterial3d,
    MATERIAL_BIND_GROUP_INDEX,
};
use bevy::prelude::*;
use bevy::render::render_asset::RenderAssets;
use bevy::render::render_resource::{
    AddressMode, AsBindGroup, AsBindGroupError, BindGroupEntry, BindGroupLayout,
    BindGroupLayoutDescriptor, BindGroupLayoutEntry, BindingResources, BindingType, BlendComponent,
    BlendFactor, BlendOperation, BlendState, BufferBindingType, BufferInitDescriptor, BufferUsages,
    CompareFunction, Extent3d, Face, FilterMode, MipmapFilterMode, OwnedBindingResource,
    PipelineCache, PreparedBindGroup, SamplerBindingType, SamplerDescriptor, ShaderStages,
    SpecializedMeshPipelineError, TextureDimension, TextureFormat, TextureSampleType,
    TextureViewDimension, UnpreparedBindGroup,
};
use bevy::render::renderer::RenderDevice;
use bevy::render::texture::GpuImage;
use bevy::shader::{Shader, ShaderRef};

use toon_core::bind::{check_parameters, uniform_bytes, Frame, Parameters};
use toon_core::declare::Program;
use toon_core::dsl::{ColorSpace, Texture2d};
use toon_core::export::interface::{Interface, PassInterface};
use toon_core::export::{Blend, CullFace, PassModule, Target};
use toon_core::ir::declare::Semantic;

pub use toon_core::bind;

/// Bevy's material bind group, where every binding of a program goes.
pub const MATERIAL_BIND_GROUP: u32 = MATERIAL_BIND_GROUP_INDEX as u32;

/// The illuminance of a Bevy [`DirectionalLight`] (lux) that is toon's light intensity
/// 1: Bevy's default illuminance (`light_consts::lux::AMBIENT_DAYLIGHT`), so a default
/// Bevy light is toon's default light. `LIGHT_COLOR` is the light's linear colour times
/// `illuminance / LUX_PER_INTENSITY`.
pub const LUX_PER_INTENSITY: f32 = 10_000.0;

/// The brightness of Bevy's ambient light (cd/m²) that is toon's ambient 1: about what
/// Bevy's default camera exposure (EV100 9.7, a factor of 1/998) shows as 1. Bevy's
/// default ambient (white, 80 cd/m²) is so a dim 0.08. `AMBIENT_COLOR` is the ambient's
/// linear colour times `brightness / BRIGHTNESS_PER_AMBIENT`.
pub const BRIGHTNESS_PER_AMBIENT: f32 = 1_000.0;

/// Clip space to clip space, `z -> w - z`: WebGPU's depth (`less`) as Bevy's reverse-Z
/// (`greater-equal`, cleared to 0). x, y and w are untouched, so coverage is.
pub const REVERSE_Z: [f32; 16] = [
    1.0, 0.0, 0.0, 0.0, //
    0.0, 1.0, 0.0, 0.0, //
    0.0, 0.0, -1.0, 0.0, //
    0.0, 0.0, 1.0, 1.0, //
];

/// What went wrong turning a Bevy or toon input into something the plugin draws.
#[derive(Debug, thiserror::Error)]
pub enum ToonBevyError {
    /// A Bevy mesh the pre-processing cannot take.
    #[error("mesh: {0}")]
    Mesh(String),
    /// toon's pre-processing refused the mesh.
    #[error("mesh pre-processing: {0}")]
    Preprocess(#[from] toon_core::mesh::MeshError),
    /// The program did not build or export, or asks for what Bevy cannot draw here.
    #[error("program `{program}`: {message}")]
    Program {
        /// The program's name.
        program: String,
        /// What is wrong, and what to do.
        message: String,
    },
    /// A material does not fit its program.
    #[error("a material of program `{program}`: {message}")]
    Material {
        /// The program's name.
        program: String,
        /// What is wrong, and what to do.
        message: String,
    },
}

/// The plugin: the internal pass material and the systems that keep each
/// [`ProgramMaterial3d`] entity's passes and uniforms up to date.
pub struct ProgramPlugin;

impl Plugin for ProgramPlugin {
    fn build(&self, app: &mut App) {
        app.add_plugins(MaterialPlugin::<PassDraw>::default())
            .init_asset::<ProgramMaterial>()
            .init_resource::<Registered>()
            .add_systems(
                PostUpdate,
                (attach_passes, update_passes)
                    .chain()
                    .after(TransformSystems::Propagate)
                    .after(bevy::camera::CameraUpdateSystems),
            );
    }
}

/// How a pass is drawn in Bevy: what `specialize` and `as_bind_group` need, from the
/// pass's manifest and pipeline state.
#[derive(Debug)]
struct PassSpec {
    /// The program's id and the pass's index: the key's identity.
    id: (u64, usize),
    /// The pass's name, for messages.
    name: String,
    /// The pass's manifest entry (bindings as the program declares them; only the group
    /// differs in the WGSL).
    interface: PassInterface,
    shader: Handle<Shader>,
    wgsl: String,
    vertex_entry: String,
    fragment_entry: String,
    /// (the Bevy attribute, its shader location), from each vertex input's semantic.
    attributes: Vec<(MeshVertexAttribute, u32)>,
    /// 0: drawn in `Opaque3d`, 1: in `AlphaMask3d`.
    phase: u8,
    cull: Option<Face>,
    /// Already reversed for Bevy's reverse-Z; `None`: no depth test.
    depth_compare: Option<CompareFunction>,
    depth_write: bool,
    blend: Option<BlendState>,
    layout: BindGroupLayoutDescriptor,
}

/// The key a [`PassDraw`] specialises by: its pass, compared by identity.
#[derive(Clone, Debug)]
pub struct PassKey(Arc<PassSpec>);

impl PartialEq for PassKey {
    fn eq(&self, other: &Self) -> bool {
        self.0.id == other.0.id
    }
}

impl Eq for PassKey {}

impl Hash for PassKey {
    fn hash<H: Hasher>(&self, state: &mut H) {
        self.0.id.hash(state);
    }
}

/// A program ready for Bevy: each pass's WGSL (bindings in Bevy's material group), its
/// manifest, and how it is drawn. Build it once and share it (`Arc`) between the
/// materials that use it.
#[derive(Debug)]
pub struct ShaderProgram {
    id: u64,
    name: String,
    manifest: Interface,
    passes: Vec<Arc<PassSpec>>,
}

static NEXT_PROGRAM: AtomicU64 = AtomicU64::new(1);

impl ShaderProgram {
    /// Builds `program`'s passes for Bevy. The error names the program and what is wrong
    /// (a pass that does not build, or something Bevy cannot draw here).
    pub fn new(program: &Program) -> Result<ShaderProgram, ToonBevyError> {
        let passes = program.build().map_err(|e| ToonBevyError::Program {
            program: program.name().to_owned(),
            message: e.to_string(),
        })?;
        ShaderProgram::from_passes(program.name(), passes)
    }

    /// The program of already built passes (`Program::build`, or any `PassModule`s with
    /// their host set-up, such as a program variant with cut-down blocks), named `name`
    /// in messages.
    pub fn from_passes(
        name: &str,
        passes: Vec<PassModule>,
    ) -> Result<ShaderProgram, ToonBevyError> {
        let error = |message: String| ToonBevyError::Program {
            program: name.to_owned(),
            message,
        };
        let files = toon_core::export::emit(&passes, &[]).map_err(|e| error(e.to_string()))?;
        let manifest: Interface = files
            .iter()
            .find(|f| f.name == "interface.json")
            .ok_or_else(|| error("the export wrote no interface.json".into()))
            .and_then(|f| {
                serde_json::from_slice(&f.contents)
                    .map_err(|e| error(format!("its interface.json does not read back: {e}")))
            })?;
        let id = NEXT_PROGRAM.fetch_add(1, Ordering::Relaxed);
        let mut orders: Vec<u32> = Vec::new();
        for pass in &passes {
            let state = pass.host.pipeline.as_ref().ok_or_else(|| {
                error(format!(
                    "pass `{}` has no pipeline state; declare it with `Pass::new`",
                    pass.name
                ))
            })?;
            orders.push(state.order);
        }
        let mut distinct = orders.clone();
        distinct.sort_unstable();
        distinct.dedup();
        if distinct.len() > 2 {
            return Err(error(format!(
                "its passes have {} draw orders ({distinct:?}); Bevy's main pass keeps two \
                 apart here (Opaque3d, then AlphaMask3d): give passes drawn in any order \
                 among themselves the same order",
                distinct.len()
            )));
        }
        let mut specs = Vec::new();
        for (index, mut pass) in passes.into_iter().enumerate() {
            let interface = manifest
                .passes
                .get(pass.pass_name())
                .or_else(|| manifest.passes.get(&pass.name))
                .cloned()
                .ok_or_else(|| error(format!("the manifest has no pass `{}`", pass.name)))?;
            let state = pass.host.pipeline.clone().expect("checked above");
            let phase = u8::from(distinct.first() != Some(&state.order));
            let spec_error = |message: String| error(format!("pass `{}`: {message}", pass.name));
            // Every binding to Bevy's material group, keeping its number: two of one
            // number in different groups cannot both go there.
            let mut seen: HashMap<u32, u32> = HashMap::new();
            for (_, global) in pass.module.global_variables.iter_mut() {
                if let Some(binding) = global.binding.as_mut() {
                    if let Some(group) = seen.insert(binding.binding, binding.group) {
                        if group != binding.group {
                            return Err(spec_error(format!(
                                "binding {} is used in groups {group} and {}; Bevy gives a \
                                 material one group, so give every binding its own number",
                                binding.binding, binding.group
                            )));
                        }
                    }
                    binding.group = MATERIAL_BIND_GROUP;
                }
            }
            let files = toon_core::export::emit(std::slice::from_ref(&pass), &[Target::Wgsl])
                .map_err(|e| spec_error(e.to_string()))?;
            let wgsl = files
                .into_iter()
                .find(|f| f.name.ends_with(".wgsl"))
                .ok_or_else(|| spec_error("the export wrote no WGSL".into()))?;
            let wgsl = String::from_utf8(wgsl.contents)
                .map_err(|e| spec_error(format!("its WGSL is not UTF-8: {e}")))?;
            let mut attributes = Vec::new();
            for input in &interface.vertex_attributes {
                let semantic = input
                    .semantic
                    .as_deref()
                    .and_then(Semantic::named)
                    .ok_or_else(|| {
                        spec_error(format!(
                            "the vertex input `{}` has no semantic, so no mesh attribute \
                             feeds it; declare one with `#[semantic(..)]`",
                            input.name
                        ))
                    })?;
                let format = vertex_format(&input.format).ok_or_else(|| {
                    spec_error(format!(
                        "the vertex input `{}` is `{}`, which toon-bevy does not feed",
                        input.name, input.format
                    ))
                })?;
                let attribute = mesh_attribute_for(semantic, format).ok_or_else(|| {
                    spec_error(format!(
                        "the vertex input `{}` has semantic {}, which is no vertex semantic",
                        input.name,
                        semantic.name()
                    ))
                })?;
                attributes.push((attribute, input.location));
            }
            let layout = layout_descriptor(&interface, &pass.name);
            let depth_compare = match state.depth_compare.as_deref() {
                None => None,
                Some(name) => Some(reversed_compare(name).ok_or_else(|| {
                    spec_error(format!("the depth comparison `{name}` is unknown"))
                })?),
            };
            specs.push(Arc::new(PassSpec {
                id: (id, index),
                name: pass.name.clone(),
                vertex_entry: interface.entry_points.wgsl.vertex.clone(),
                fragment_entry: interface.entry_points.wgsl.fragment.clone(),
                interface,
                shader: shader_handle(id, index),
                wgsl,
                attributes,
                phase,
                cull: match state.cull {
                    CullFace::Front => Some(Face::Front),
                    CullFace::Back => Some(Face::Back),
                    CullFace::None => None,
                },
                depth_compare,
                depth_write: state.depth_write,
                blend: pass_blend(state.blend),
                layout,
            }));
        }
        Ok(ShaderProgram {
            id,
            name: name.to_owned(),
            manifest,
            passes: specs,
        })
    }

    /// The program's name.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Its manifest (`interface.json`), as every other toon host reads it.
    pub fn manifest(&self) -> &Interface {
        &self.manifest
    }

    /// Each pass's name, in the program's order.
    pub fn pass_names(&self) -> Vec<&str> {
        self.passes.iter().map(|p| p.name.as_str()).collect()
    }

    /// The names of the textures the passes sample: the maps a material gives.
    pub fn map_names(&self) -> Vec<String> {
        let mut names: Vec<String> = self
            .passes
            .iter()
            .flat_map(|p| p.interface.textures.iter().map(|t| t.name.clone()))
            .collect();
        names.sort();
        names.dedup();
        names
    }

    /// Checks that `material`'s parameters are the program's (by name and number of
    /// components) and that it gives exactly the maps the program samples.
    fn check(&self, parameters: &Parameters, maps: &[&str]) -> Result<(), ToonBevyError> {
        let error = |message: String| ToonBevyError::Material {
            program: self.name.clone(),
            message,
        };
        check_parameters(self.passes.iter().map(|p| &p.interface), parameters)
            .map_err(|e| error(e.to_string()))?;
        let probe = Frame::looking_at(
            toon_core::dsl::Vec3::Z,
            toon_core::dsl::Vec3::ZERO,
            40.0,
            (1, 1),
        );
        for pass in &self.passes {
            for block in &pass.interface.uniform_blocks {
                uniform_bytes(block, &probe, parameters).map_err(|e| error(e.to_string()))?;
            }
        }
        let known = self.map_names();
        for name in &known {
            if !maps.contains(&name.as_str()) {
                return Err(error(format!(
                    "it gives no map `{name}`; the program samples {} (give each with \
                     `ProgramMaterial::with_map`)",
                    known.join(", ")
                )));
            }
        }
        if let Some(unknown) = maps.iter().find(|m| !known.iter().any(|k| k == *m)) {
            return Err(error(format!(
                "it gives a map `{unknown}`, which the program does not sample; its maps are: {}",
                if known.is_empty() {
                    "none".to_owned()
                } else {
                    known.join(", ")
                }
            )));
        }
        Ok(())
    }
}

/// A material of a program: the program, its parameters by uniform member name (those
/// not given take their declared defaults) and its maps by texture name.
#[derive(Asset, TypePath, Clone, Debug)]
pub struct ProgramMaterial {
    /// The program that draws it.
    pub program: Arc<ShaderProgram>,
    /// Material parameters by uniform member name, each its components in memory order.
    pub parameters: Parameters,
    /// Maps by the texture's name in the program, each in the colour space the program
    /// declares for it (an sRGB texture an `*Srgb` image format).
    pub maps: BTreeMap<String, Handle<Image>>,
}

impl ProgramMaterial {
    /// A material of `program` with every parameter at its default and no maps yet.
    pub fn new(program: &Arc<ShaderProgram>) -> ProgramMaterial {
        ProgramMaterial {
            program: program.clone(),
            parameters: Parameters::new(),
            maps: BTreeMap::new(),
        }
    }

    /// The material with parameter `name` set to `components`.
    pub fn with_parameter(mut self, name: &str, components: &[f32]) -> ProgramMaterial {
        self.parameters.insert(name.to_owned(), components.to_vec());
        self
    }

    /// The material with every parameter of `value`, the program's own parameter struct
    /// (`bind::parameters_of`: its members without a semantic, kept in their ranges).
    pub fn with_parameters<T>(mut self, value: &T) -> ProgramMaterial
    where
        T: toon_core::ir::ShaderStruct + toon_core::ir::UniformBlock,
    {
        self.parameters.extend(bind::parameters_of(value));
        self
    }

    /// The material with the map `name` (a texture of the program).
    pub fn with_map(mut self, name: &str, image: Handle<Image>) -> ProgramMaterial {
        self.maps.insert(name.to_owned(), image);
        self
    }

    /// Whether the material fits its program: every parameter is one of its members with
    /// the right number of components, and the maps are exactly its textures. The
    /// plugin checks this before drawing and logs the error (drawing nothing) otherwise.
    pub fn check(&self) -> Result<(), ToonBevyError> {
        let maps: Vec<&str> = self.maps.keys().map(String::as_str).collect();
        self.program.check(&self.parameters, &maps)
    }
}

/// Draws the entity's `Mesh3d` with a [`ProgramMaterial`]. The mesh needs the attribute
/// of every vertex input's semantic (see [`prepare_mesh`] and [`mesh_from_toon`]).
#[derive(Component, Clone, Debug)]
#[require(Transform, Visibility)]
pub struct ProgramMaterial3d(pub Handle<ProgramMaterial>);

/// Exact per-object values for hosts that have them (a toon scene file's
/// `Scene::frame`): with it the entity ignores Bevy's camera, lights and its own
/// transform, and draws exactly what toon's other renderers draw. Its projection is
/// WebGPU's (depth 0 to 1, `less`), which the plugin maps to Bevy's reverse-Z
/// ([`REVERSE_Z`]); its `viewport` must be the render target's size in pixels.
#[derive(Component, Clone, Copy, Debug)]
pub struct ExactFrame(pub Frame);

/// A toon texture as a Bevy image: `Rgba8UnormSrgb` for sRGB maps, `Rgba8Unorm` for
/// linear ones, one level (as toon's wgpu renderer uploads them).
pub fn image_from_texture(texture: &Texture2d) -> Image {
    let format = match texture.color_space() {
        ColorSpace::Srgb => TextureFormat::Rgba8UnormSrgb,
        ColorSpace::Linear => TextureFormat::Rgba8Unorm,
    };
    Image::new(
        Extent3d {
            width: texture.width(),
            height: texture.height(),
            depth_or_array_layers: 1,
        },
        TextureDimension::D2,
        texture.to_rgba8().into_raw(),
        format,
        RenderAssetUsages::RENDER_WORLD,
    )
}

/// The Bevy attribute a custom semantic `_NAME` is fed from: named after the semantic,
/// with an id hashed from the name, so a mesh that inserts it feeds every program that
/// declares that semantic.
pub fn custom_attribute(semantic: &'static str, format: VertexFormat) -> MeshVertexAttribute {
    // FNV-1a: stable across runs and builds, unlike `DefaultHasher`.
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for byte in semantic.bytes() {
        hash ^= u64::from(byte);
        hash = hash.wrapping_mul(0x0100_0000_01b3);
    }
    MeshVertexAttribute::new(semantic, hash, format)
}

/// The Bevy mesh attribute of a vertex semantic, `None` for a uniform semantic.
pub fn mesh_attribute_for(semantic: Semantic, format: VertexFormat) -> Option<MeshVertexAttribute> {
    Some(match semantic {
        Semantic::Position => Mesh::ATTRIBUTE_POSITION,
        Semantic::Normal => Mesh::ATTRIBUTE_NORMAL,
        Semantic::Tangent => Mesh::ATTRIBUTE_TANGENT,
        Semantic::Texcoord0 => Mesh::ATTRIBUTE_UV_0,
        Semantic::Texcoord1 => Mesh::ATTRIBUTE_UV_1,
        Semantic::Color0 => Mesh::ATTRIBUTE_COLOR,
        Semantic::Joints0 => Mesh::ATTRIBUTE_JOINT_INDEX,
        Semantic::Weights0 => Mesh::ATTRIBUTE_JOINT_WEIGHT,
        Semantic::Custom(name) => custom_attribute(name, format),
        _ => return None,
    })
}

fn vertex_format(name: &str) -> Option<VertexFormat> {
    Some(match name {
        "float32" => VertexFormat::Float32,
        "float32x2" => VertexFormat::Float32x2,
        "float32x3" => VertexFormat::Float32x3,
        "float32x4" => VertexFormat::Float32x4,
        "uint32" => VertexFormat::Uint32,
        "uint32x2" => VertexFormat::Uint32x2,
        "uint32x3" => VertexFormat::Uint32x3,
        "uint32x4" => VertexFormat::Uint32x4,
        "sint32" => VertexFormat::Sint32,
        "sint32x2" => VertexFormat::Sint32x2,
        "sint32x3" => VertexFormat::Sint32x3,
        "sint32x4" => VertexFormat::Sint32x4,
        _ => return None,
    })
}

/// The semantics a toon mesh feeds (`bind::mesh_feeds`), each with its component count:
/// the vertex semantics, and the custom ones `bind::MESH_SEMANTICS` lists.
fn toon_mesh_semantics() -> Vec<(Semantic, usize)> {
    let customs = bind::MESH_SEMANTICS
        .split([',', ' '])
        .filter(|w| w.starts_with('_'))
        .filter_map(Semantic::named);
    Semantic::ALL
        .into_iter()
        .chain(customs)
        .filter(|&s| bind::mesh_feeds(s))
        .map(|s| {
            let uv = matches!(s, Semantic::Texcoord0 | Semantic::Texcoord1);
            (s, if uv { 2 } else { 3 })
        })
        .collect()
}

/// A pre-processed toon mesh as a Bevy mesh: every attribute toon's meshes have
/// (`bind::mesh_attribute`: position, face normal, uv and the custom ones such as the
/// averaged normal), each under its semantic's Bevy attribute, u32 indices.
pub fn mesh_from_toon(mesh: &toon_core::mesh::Mesh) -> Mesh {
    let mut out = Mesh::new(
        PrimitiveTopology::TriangleList,
        RenderAssetUsages::RENDER_WORLD,
    );
    let count = mesh.vertices.len();
    for (semantic, components) in toon_mesh_semantics() {
        let value = |v| bind::mesh_attribute(mesh, semantic, v).unwrap_or_default();
        if components == 2 {
            let format = VertexFormat::Float32x2;
            let Some(attribute) = mesh_attribute_for(semantic, format) else {
                continue;
            };
            let values: Vec<[f32; 2]> = (0..count)
                .map(|v| {
                    let a = value(v);
                    [a[0], a[1]]
                })
                .collect();
            out.insert_attribute(attribute, values);
        } else {
            let format = VertexFormat::Float32x3;
            let Some(attribute) = mesh_attribute_for(semantic, format) else {
                continue;
            };
            let values: Vec<[f32; 3]> = (0..count)
                .map(|v| {
                    let a = value(v);
                    [a[0], a[1], a[2]]
                })
                .collect();
            out.insert_attribute(attribute, values);
        }
    }
    out.with_inserted_indices(Indices::U32(mesh.indices.clone()))
}

/// Gives a Bevy triangle mesh toon's pre-processing (`toon_core::mesh`): flat face
/// normals, positions welded, and the attributes toon's meshes add (see
/// [`mesh_from_toon`]). Reads positions, `UV_0` where present, and the indices (or the
/// vertices in order); counter-clockwise triangles face out.
pub fn prepare_mesh(mesh: &Mesh) -> Result<Mesh, ToonBevyError> {
    if mesh.primitive_topology() != PrimitiveTopology::TriangleList {
        return Err(ToonBevyError::Mesh(format!(
            "the topology is {:?}; toon draws triangle lists",
            mesh.primitive_topology()
        )));
    }
    let positions: Vec<toon_core::dsl::Vec3> = match mesh.attribute(Mesh::ATTRIBUTE_POSITION) {
        Some(bevy::mesh::VertexAttributeValues::Float32x3(p)) => p
            .iter()
            .map(|&[x, y, z]| toon_core::dsl::Vec3::new(x, y, z))
            .collect(),
        _ => {
            return Err(ToonBevyError::Mesh(
                "it has no Float32x3 positions (Mesh::ATTRIBUTE_POSITION)".into(),
            ))
        }
    };
    let uvs: Option<Vec<toon_core::dsl::Vec2>> = match mesh.attribute(Mesh::ATTRIBUTE_UV_0) {
        Some(bevy::mesh::VertexAttributeValues::Float32x2(uv)) => Some(
            uv.iter()
                .map(|&[u, v]| toon_core::dsl::Vec2::new(u, v))
                .collect(),
        ),
        _ => None,
    };
    let indices: Vec<u32> = match mesh.indices() {
        Some(indices) => indices.iter().map(|i| i as u32).collect(),
        None => (0..positions.len() as u32).collect(),
    };
    let toon =
        toon_core::mesh::Mesh::from_triangles("bevy mesh", &positions, uvs.as_deref(), &indices)?;
    Ok(mesh_from_toon(&toon))
}

/// One pass of one entity, as a Bevy material: its uniform blocks' bytes by binding
/// and its maps by binding. Made and updated by the plugin.
#[derive(Asset, TypePath, Clone, Debug)]
pub struct PassDraw {
    key: PassKey,
    uniforms: Vec<(u32, Vec<u8>)>,
    maps: Vec<(u32, Handle<Image>)>,
}

/// The handle a pass's shader is stored under: fixed per (program, pass), so that
/// `Material::specialize`, which sees only the key, can name it.
fn shader_handle(program: u64, pass: usize) -> Handle<Shader> {
    const BASE: u128 = 0x7007_b3f1_0000_4000_8000_0000_0000_0000;
    let uuid = BASE | (u128::from(program) << 16) | (pass as u128 & 0xffff);
    Handle::Uuid(bevy::asset::uuid::Uuid::from_u128(uuid), PhantomData)
}

/// The comparison that keeps `name`'s (WebGPU depth) order in Bevy's reverse-Z.
fn reversed_compare(name: &str) -> Option<CompareFunction> {
    Some(match name {
        "never" => CompareFunction::Never,
        "less" => CompareFunction::Greater,
        "equal" => CompareFunction::Equal,
        "less-equal" => CompareFunction::GreaterEqual,
        "greater" => CompareFunction::Less,
        "not-equal" => CompareFunction::NotEqual,
        "greater-equal" => CompareFunction::LessEqual,
        "always" => CompareFunction::Always,
        _ => return None,
    })
}

/// The colour target's blend state for a pass: none (`Blend::Replace`, the colour
/// written as is) or `Blend::Alpha`: colour `SrcAlpha, OneMinusSrcAlpha`, alpha
/// `One, OneMinusSrcAlpha`, both added, so an opaque target stays opaque.
fn pass_blend(blend: Blend) -> Option<BlendState> {
    match blend {
        Blend::Replace => None,
        Blend::Alpha => Some(BlendState {
            color: BlendComponent {
                src_factor: BlendFactor::SrcAlpha,
                dst_factor: BlendFactor::OneMinusSrcAlpha,
                operation: BlendOperation::Add,
            },
            alpha: BlendComponent {
                src_factor: BlendFactor::One,
                dst_factor: BlendFactor::OneMinusSrcAlpha,
                operation: BlendOperation::Add,
            },
        }),
    }
}

/// The pass's material group layout, from its manifest: each uniform block, texture and
/// sampler at its binding, visible to both stages.
fn layout_descriptor(interface: &PassInterface, pass: &str) -> BindGroupLayoutDescriptor {
    let entry = |binding, ty| BindGroupLayoutEntry {
        binding,
        visibility: ShaderStages::VERTEX_FRAGMENT,
        ty,
        count: None,
    };
    let mut entries = Vec::new();
    for block in &interface.uniform_blocks {
        entries.push(entry(
            block.binding,
            BindingType::Buffer {
                ty: BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: None,
            },
        ));
    }
    for texture in &interface.textures {
        entries.push(entry(
            texture.binding,
            BindingType::Texture {
                sample_type: TextureSampleType::Float { filterable: true },
                view_dimension: TextureViewDimension::D2,
                multisampled: false,
            },
        ));
    }
    for sampler in &interface.samplers {
        entries.push(entry(
            sampler.binding,
            BindingType::Sampler(SamplerBindingType::Filtering),
        ));
    }
    entries.sort_by_key(|e| e.binding);
    BindGroupLayoutDescriptor {
        label: format!("toon-bevy pass `{pass}`").into(),
        entries,
    }
}

fn sampler_descriptor(
    state: Option<&toon_core::export::interface::SamplerState>,
) -> SamplerDescriptor<'static> {
    let address = |mode: &str| match mode {
        "clamp-to-edge" => AddressMode::ClampToEdge,
        "mirror-repeat" => AddressMode::MirrorRepeat,
        _ => AddressMode::Repeat,
    };
    let (filter, u, v) = match state {
        Some(s) => (
            if s.filter == "nearest" {
                FilterMode::Nearest
            } else {
                FilterMode::Linear
            },
            address(&s.address_u),
            address(&s.address_v),
        ),
        // No recorded state: WebGPU's default sampler.
        None => (
            FilterMode::Nearest,
            AddressMode::ClampToEdge,
            AddressMode::ClampToEdge,
        ),
    };
    SamplerDescriptor {
        label: Some("toon-bevy sampler"),
        address_mode_u: u,
        address_mode_v: v,
        address_mode_w: v,
        mag_filter: filter,
        min_filter: filter,
        mipmap_filter: MipmapFilterMode::Nearest,
        ..Default::default()
    }
}

/// Maps already warned about for a colour space that is not the declared one.
fn warned_maps() -> &'static Mutex<HashSet<(u64, usize, u32)>> {
    static WARNED: OnceLock<Mutex<HashSet<(u64, usize, u32)>>> = OnceLock::new();
    WARNED.get_or_init(Default::default)
}

impl AsBindGroup for PassDraw {
    type Data = PassKey;
    type Param = SRes<RenderAssets<GpuImage>>;

    fn label() -> &'static str {
        "toon_bevy_pass"
    }

    fn bind_group_data(&self) -> PassKey {
        self.key.clone()
    }

    /// Each pass has its own layout, which `as_bind_group` uses.
    fn unprepared_bind_group(
        &self,
        _layout: &BindGroupLayout,
        _render_device: &RenderDevice,
        _images: &mut SystemParamItem<'_, '_, Self::Param>,
        _force_no_bindless: bool,
    ) -> Result<UnpreparedBindGroup, AsBindGroupError> {
        Err(AsBindGroupError::CreateBindGroupDirectly)
    }

    /// The pass's bind group against its own layout (the one `specialize` gives its
    /// pipeline): its uniform buffers, its maps and its samplers in their declared
    /// states.
    fn as_bind_group(
        &self,
        _layout_descriptor: &BindGroupLayoutDescriptor,
        render_device: &RenderDevice,
        pipeline_cache: &PipelineCache,
        images: &mut SystemParamItem<'_, '_, Self::Param>,
    ) -> Result<PreparedBindGroup, AsBindGroupError> {
        let spec = &self.key.0;
        // The plugin writes the uniforms right after making the material.
        if self.uniforms.is_empty() && !spec.interface.uniform_blocks.is_empty() {
            return Err(AsBindGroupError::RetryNextUpdate);
        }
        let mut bindings = Vec::new();
        for (binding, bytes) in &self.uniforms {
            bindings.push((
                *binding,
                OwnedBindingResource::Buffer(render_device.create_buffer_with_data(
                    &BufferInitDescriptor {
                        label: Some("toon-bevy uniform block"),
                        contents: bytes,
                        usage: BufferUsages::UNIFORM,
                    },
                )),
            ));
        }
        for (binding, map) in &self.maps {
            let image = images.get(map).ok_or(AsBindGroupError::RetryNextUpdate)?;
            if let Some(texture) = spec
                .interface
                .textures
                .iter()
                .find(|t| t.binding == *binding)
            {
                let declared_srgb = texture.color_space.as_deref() == Some("srgb");
                if texture.color_space.is_some()
                    && image.texture_descriptor.format.is_srgb() != declared_srgb
                    && warned_maps()
                        .lock()
                        .map(|mut w| w.insert((spec.id.0, spec.id.1, *binding)))
                        .unwrap_or(false)
                {
                    warn!(
                        "toon-bevy: pass `{}`: the map `{}` is declared {} but its image is \
                         {:?}; give it an {} format (`image_from_texture` does)",
                        spec.name,
                        texture.name,
                        texture.color_space.as_deref().unwrap_or("linear"),
                        image.texture_descriptor.format,
                        if declared_srgb { "sRGB" } else { "linear" },
                    );
                }
            }
            bindings.push((
                *binding,
                OwnedBindingResource::TextureView(
                    TextureViewDimension::D2,
                    image.texture_view.clone(),
                ),
            ));
        }
        for sampler in &spec.interface.samplers {
            let created = render_device.create_sampler(&sampler_descriptor(sampler.state.as_ref()));
            bindings.push((
                sampler.binding,
                OwnedBindingResource::Sampler(SamplerBindingType::Filtering, created),
            ));
        }
        let layout = pipeline_cache.get_bind_group_layout(&spec.layout);
        let entries: Vec<BindGroupEntry> = bindings
            .iter()
            .map(|(binding, resource)| BindGroupEntry {
                binding: *binding,
                resource: resource.get_binding(),
            })
            .collect();
        let bind_group = render_device.create_bind_group(Self::label(), &layout, &entries);
        Ok(PreparedBindGroup {
            bindings: BindingResources(bindings),
            bind_group,
        })
    }

    /// Unused: each pass's layout replaces it in `specialize`.
    fn bind_group_layout_entries(
        _render_device: &RenderDevice,
        _force_no_bindless: bool,
    ) -> Vec<BindGroupLayoutEntry> {
        Vec::new()
    }
}

impl Material for PassDraw {
    fn vertex_shader() -> ShaderRef {
        // Replaced per pass in `specialize`.
        ShaderRef::Default
    }

    fn fragment_shader() -> ShaderRef {
        ShaderRef::Default
    }

    /// The phase that keeps the program's pass order: the lowest order in `Opaque3d`,
    /// the next in `AlphaMask3d`, drawn after `Opaque3d` in the same render pass. The
    /// mask's cutoff is never read (`specialize` replaces Bevy's shaders).
    fn alpha_mode(&self) -> AlphaMode {
        if self.key.0.phase == 0 {
            AlphaMode::Opaque
        } else {
            AlphaMode::Mask(0.5)
        }
    }

    /// The passes have no depth prepass of their own.
    fn enable_prepass() -> bool {
        false
    }

    /// The program's lighting is its own (the light's semantics): no shadow maps.
    fn enable_shadows() -> bool {
        false
    }

    fn specialize(
        _pipeline: &MaterialPipeline,
        descriptor: &mut bevy::render::render_resource::RenderPipelineDescriptor,
        layout: &MeshVertexBufferLayoutRef,
        key: MaterialPipelineKey<Self>,
    ) -> Result<(), SpecializedMeshPipelineError> {
        let spec = &key.bind_group_data.0;
        let attributes: Vec<_> = spec
            .attributes
            .iter()
            .map(|(attribute, location)| attribute.at_shader_location(*location))
            .collect();
        descriptor.vertex.buffers = vec![layout.0.get_layout(&attributes)?];
        descriptor.vertex.shader = spec.shader.clone();
        descriptor.vertex.entry_point = Some(spec.vertex_entry.clone().into());
        if let Some(fragment) = descriptor.fragment.as_mut() {
            fragment.shader = spec.shader.clone();
            fragment.entry_point = Some(spec.fragment_entry.clone().into());
            for target in fragment.targets.iter_mut().flatten() {
                target.blend = spec.blend;
            }
        }
        descriptor.primitive.cull_mode = spec.cull;
        if let Some(depth) = descriptor.depth_stencil.as_mut() {
            depth.depth_write_enabled = Some(spec.depth_write);
            depth.depth_compare = Some(spec.depth_compare.unwrap_or(CompareFunction::Always));
        }
        let group = MATERIAL_BIND_GROUP_INDEX;
        if descriptor.layout.len() > group {
            descriptor.layout[group] = spec.layout.clone();
        }
        Ok(())
    }
}

/// The programs whose shaders are in `Assets<Shader>`.
#[derive(Resource, Default)]
struct Registered(HashSet<u64>);

/// The pass entities the plugin made for a program entity.
#[derive(Component)]
struct ProgramPasses {
    material: AssetId<ProgramMaterial>,
    program: u64,
    draws: Vec<(Entity, Handle<PassDraw>)>,
    /// A per-frame binding error was logged (once).
    logged: bool,
}

fn glam_mat4(m: Mat4) -> toon_core::dsl::Mat4 {
    toon_core::dsl::Mat4::from_cols_array(&m.to_cols_array())
}

fn toon_vec3(v: Vec3) -> toon_core::dsl::Vec3 {
    toon_core::dsl::Vec3::new(v.x, v.y, v.z)
}

fn linear_rgb(color: Color, scale: f32) -> toon_core::dsl::Vec3 {
    let c = color.to_linear();
    toon_core::dsl::Vec3::new(c.red * scale, c.green * scale, c.blue * scale)
}

/// The maps of `material` a pass samples, by binding.
fn pass_maps(spec: &PassSpec, material: &ProgramMaterial) -> Vec<(u32, Handle<Image>)> {
    spec.interface
        .textures
        .iter()
        .filter_map(|t| material.maps.get(&t.name).map(|m| (t.binding, m.clone())))
        .collect()
}

/// Gives every new (or re-materialled) program entity one child per pass.
fn attach_passes(
    mut commands: Commands,
    mut registered: ResMut<Registered>,
    mut shaders: ResMut<Assets<Shader>>,
    materials: Res<Assets<ProgramMaterial>>,
    mut draws: ResMut<Assets<PassDraw>>,
    entities: Query<(Entity, &ProgramMaterial3d, &Mesh3d, Option<&ProgramPasses>)>,
) {
    for (entity, handle, mesh, passes) in &entities {
        let Some(material) = materials.get(&handle.0) else {
            continue;
        };
        let program = &material.program;
        if passes.is_some_and(|p| p.material == handle.0.id() && p.program == program.id) {
            continue;
        }
        if let Some(old) = passes {
            for &(e, _) in &old.draws {
                commands.entity(e).despawn();
            }
        }
        if registered.0.insert(program.id) {
            for spec in &program.passes {
                let path = format!("toon-bevy://{}/{}.wgsl", program.name, spec.name);
                let _ =
                    shaders.insert(spec.shader.id(), Shader::from_wgsl(spec.wgsl.clone(), path));
            }
        }
        let mut made = Vec::new();
        match material.check() {
            Err(e) => error!("toon-bevy: entity {entity}: {e}"),
            Ok(()) => {
                for spec in &program.passes {
                    let draw = draws.add(PassDraw {
                        key: PassKey(spec.clone()),
                        uniforms: Vec::new(),
                        maps: pass_maps(spec, material),
                    });
                    let child = commands
                        .spawn((
                            Mesh3d(mesh.0.clone()),
                            MeshMaterial3d(draw.clone()),
                            Transform::IDENTITY,
                            NoFrustumCulling,
                            ChildOf(entity),
                        ))
                        .id();
                    made.push((child, draw));
                }
            }
        }
        commands.entity(entity).insert(ProgramPasses {
            material: handle.0.id(),
            program: program.id,
            draws: made,
            logged: false,
        });
    }
}

/// Writes each program entity's uniform blocks for this frame into its pass materials
/// (only where the bytes changed, so a still scene re-uploads nothing).
#[allow(clippy::type_complexity, clippy::too_many_arguments)]
fn update_passes(
    materials: Res<Assets<ProgramMaterial>>,
    mut draws: ResMut<Assets<PassDraw>>,
    time: Res<Time>,
    global_ambient: Option<Res<GlobalAmbientLight>>,
    cameras: Query<(&Camera, &GlobalTransform, Option<&AmbientLight>), With<Camera3d>>,
    lights: Query<(Entity, &DirectionalLight, &GlobalTransform)>,
    mut entities: Query<(
        Entity,
        &ProgramMaterial3d,
        &mut ProgramPasses,
        &GlobalTransform,
        Option<&ExactFrame>,
    )>,
) {
    let camera = cameras
        .iter()
        .filter(|(c, _, _)| c.is_active)
        .min_by_key(|(c, _, _)| c.order);
    // The brightest directional light (ties: the lowest entity, so the choice is stable).
    let light = lights.iter().max_by(|a, b| {
        a.1.illuminance
            .total_cmp(&b.1.illuminance)
            .then(b.0.cmp(&a.0))
    });
    let (towards, light_color) = match light {
        Some((_, light, transform)) => (
            toon_vec3(transform.back().as_vec3()),
            linear_rgb(light.color, light.illuminance / LUX_PER_INTENSITY),
        ),
        None => (toon_core::dsl::Vec3::ZERO, toon_core::dsl::Vec3::ZERO),
    };
    let ambient_color = match (camera.and_then(|c| c.2), &global_ambient) {
        (Some(a), _) => linear_rgb(a.color, a.brightness / BRIGHTNESS_PER_AMBIENT),
        (None, Some(a)) => linear_rgb(a.color, a.brightness / BRIGHTNESS_PER_AMBIENT),
        (None, None) => toon_core::dsl::Vec3::ZERO,
    };
    for (entity, handle, mut passes, transform, exact) in &mut entities {
        let Some(material) = materials.get(&handle.0) else {
            continue;
        };
        let frame = match exact {
            Some(ExactFrame(frame)) => Frame {
                projection: toon_core::dsl::Mat4::from_cols_array(&REVERSE_Z) * frame.projection,
                ..*frame
            },
            None => {
                let Some((camera, view, _)) = camera else {
                    continue;
                };
                // `VIEWPORT`: the pixels clip space spans, the camera's physical size
                // (its sub-rectangle where it sets a `Viewport`). Unknown until Bevy has
                // seen the target: then the passes wait a frame rather than drawing with
                // a wrong size.
                let Some(size) = camera.physical_viewport_size() else {
                    continue;
                };
                let viewport = (size.x.max(1), size.y.max(1));
                let base = Frame::looking_at(
                    toon_core::dsl::Vec3::Z,
                    toon_core::dsl::Vec3::ZERO,
                    40.0,
                    viewport,
                );
                Frame {
                    model: glam_mat4(transform.to_matrix()),
                    view: glam_mat4(view.to_matrix().inverse()),
                    projection: glam_mat4(camera.clip_from_view()),
                    camera_position: toon_vec3(view.translation()),
                    viewport,
                    time: time.elapsed_secs(),
                    ..base
                }
                .with_lights(towards, light_color, ambient_color)
            }
        };
        for (_, draw_handle) in &passes.draws.clone() {
            let Some(draw) = draws.get(draw_handle) else {
                continue;
            };
            let mut uniforms = Vec::new();
            let mut failed = None;
            for block in &draw.key.0.interface.uniform_blocks {
                match uniform_bytes(block, &frame, &material.parameters) {
                    Ok(bytes) => uniforms.push((block.binding, bytes)),
                    Err(e) => failed = Some(e),
                }
            }
            if let Some(e) = failed {
                if !passes.logged {
                    error!(
                        "toon-bevy: entity {entity}: program `{}`: {e}",
                        material.program.name
                    );
                    passes.logged = true;
                }
                continue;
            }
            let maps = pass_maps(&draw.key.0, material);
            if draw.uniforms != uniforms || draw.maps != maps {
                if let Some(mut draw) = draws.get_mut(draw_handle) {
                    draw.uniforms = uniforms;
                    draw.maps = maps;
                }
            }
        }
    }
}
