//! toon's "Mobile Toon Shading" program (GPU Pro 7) as a Bevy 0.19 material plugin.
//!
//! ```ignore
//! app.add_plugins((DefaultPlugins, ToonPlugin));
//! let mesh = meshes.add(toon_bevy::prepare_mesh(&Sphere::new(1.0).mesh().build())?);
//! let material = toon_materials.add(ToonMaterial::new(ToonParameters::default(), maps));
//! commands.spawn((Mesh3d(mesh), ToonMaterial3d(material), Transform::default()));
//! ```
//!
//! # How the WGSL is made, and why this way
//!
//! The shaders are never text copied from toon: at plugin start (and again for each new
//! set of effects a material asks for) the plugin builds toon's program for those
//! effects (`toon_core::program::program_for`), moves every binding of the naga module
//! from toon's `@group(0)` to Bevy's material group ([`MATERIAL_BIND_GROUP`], 3), and
//! writes WGSL with toon's own exporter (`toon_core::export::emit`, which also checks the
//! text by parsing it back). The result is *raw WGSL that declares what Bevy binds*: it
//! imports nothing of Bevy's (`bevy_pbr::mesh_functions`, the view bindings), because
//! toon's vertex stages take their matrices from toon's own `SceneUniforms` block, and
//! splicing Bevy's mesh bindings into toon's IR would make the Bevy shaders differ from
//! the ones every other toon host runs and the CPU simulator checks. Bevy still binds
//! its view (group 0) and mesh (group 2) groups; the shader just does not read them.
//! The uniform bytes are toon's too (`UniformBlock::to_bytes`, cut down for a variant
//! with `Repack`, as toon's wgpu renderer does), so a member added to `SceneUniforms`
//! or `Material` needs no change here.
//!
//! # Two passes
//!
//! A Bevy material draws once per entity, and two materials on one entity draw only one
//! (bevy issue 20092). So each [`ToonMaterial3d`] entity gets an internal [`ToonDraw`]
//! material for the toon pass and, when its effects include the outline, a child entity
//! sharing its mesh with the outline pass's [`ToonDraw`]. Each pass's pipeline is
//! specialised from toon's own pipeline state for it (`HostSetup::pipeline`): the outline
//! culls front faces and does not write depth, the toon pass culls back faces, and each
//! blends as its state's `blend` says: `Blend::Replace` writes the colour as is,
//! `Blend::Alpha` (the fading thin outline, `Effects::THIN_FADE`) blends colour
//! `SrcAlpha, OneMinusSrcAlpha` and alpha `One, OneMinusSrcAlpha`. The entry points are
//! the pass module's own (one per stage, whatever toon names them).
//!
//! # Draw order
//!
//! toon draws per object the outline, then the toon pass, which overwrites the hull
//! wherever the object itself covers it. Bevy orders the draws of a binned phase by
//! pipeline, not by entity, so the plugin puts the passes in two phases that Bevy's
//! main opaque pass draws one after the other: the outline (toon's pass order 0) in
//! `Opaque3d`, the toon pass in `AlphaMask3d` (its alpha cutoff unused). So every
//! outline is drawn before every toon pass: each object's outline comes before its own
//! toon pass, as in toon, but a later object's outline in front of an earlier object's
//! surface is covered by that surface here and not in toon (only where objects overlap
//! on screen). The blended outline stays in `Opaque3d` too: Bevy's `Transparent3d`
//! would draw it after its toon pass, showing the hull where a concave object (the
//! torus knot of `scenes/options.toml`) overlaps itself.
//!
//! # Depth
//!
//! toon's matrices use the WebGPU depth range with `less`; Bevy's main pass is
//! reverse-Z with `greater-equal` and clears depth to 0. With Bevy's camera the plugin
//! uses Bevy's own `clip_from_world`; with exact matrices ([`ToonSceneUniforms`]) it
//! maps clip z to `w - z` ([`REVERSE_Z`]), which leaves x, y and w (so every pixel's
//! coverage) as they are and reverses the depth order to Bevy's.

use std::collections::HashMap;
use std::marker::PhantomData;

use bevy::asset::RenderAssetUsages;
use bevy::camera::visibility::NoFrustumCulling;
use bevy::ecs::system::lifetimeless::SRes;
use bevy::ecs::system::SystemParamItem;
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
    AddressMode, AsBindGroup, AsBindGroupError, BindGroupLayout, BindGroupLayoutEntry,
    BindingResources, BindingType, BlendComponent, BlendFactor, BlendOperation, BlendState,
    BufferBindingType, BufferInitDescriptor, BufferUsages, CompareFunction, Extent3d, Face,
    FilterMode, MipmapFilterMode, OwnedBindingResource, SamplerBindingType, SamplerDescriptor,
    ShaderStages, SpecializedMeshPipelineError, TextureDimension, TextureFormat, TextureSampleType,
    TextureViewDimension, UnpreparedBindGroup,
};
use bevy::render::renderer::RenderDevice;
use bevy::render::texture::GpuImage;
use bevy::shader::{Shader, ShaderRef};

use toon_core::dsl::texture::{AddressMode as ToonAddress, Filter as ToonFilter};
use toon_core::dsl::{ColorSpace, Texture2d};
use toon_core::export::{Blend, CullFace, Target};
use toon_core::ir::prune::Repack;
use toon_core::ir::UniformBlock;
use toon_core::program::interface::{binding_setup, bindings};
use toon_core::scene::{Object, Scene};

pub use toon_core::program::effects::Effects;
pub use toon_core::program::interface::{Material as ToonParameters, SceneUniforms};

/// Bevy's material bind group, where every toon binding goes.
pub const MATERIAL_BIND_GROUP: u32 = MATERIAL_BIND_GROUP_INDEX as u32;

/// The averaged ("smoothed") normal the outline pass pushes along: toon's
/// `ToonVertex::smooth_normal`, shader location 3. Bevy has no attribute for it, and
/// the chapter's tangent-slot trick would clash with Bevy's tangents.
pub const ATTRIBUTE_SMOOTH_NORMAL: MeshVertexAttribute =
    MeshVertexAttribute::new("Toon_SmoothNormal", 0x7007_0003, VertexFormat::Float32x3);

/// Clip space to clip space, `z -> w - z`: toon's depth (WebGPU range, `less`) as Bevy's
/// reverse-Z (`greater-equal`, cleared to 0). x, y and w are untouched, so coverage is.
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
    /// toon's program did not build or export for a set of effects (a bug in toon).
    #[error("toon's program for effects `{effects}`: {message}")]
    Program {
        /// The effects' key.
        effects: String,
        /// toon's message.
        message: String,
    },
}

/// The plugin: the internal pass material, the variants' shaders, and the systems that
/// keep each toon entity's passes and uniforms up to date.
pub struct ToonPlugin;

impl Plugin for ToonPlugin {
    fn build(&self, app: &mut App) {
        app.add_plugins(MaterialPlugin::<ToonDraw>::default())
            .init_asset::<ToonMaterial>()
            .init_resource::<ToonLight>()
            .init_resource::<Variants>()
            .add_systems(
                PostUpdate,
                (attach_passes, update_passes)
                    .chain()
                    .after(TransformSystems::Propagate)
                    .after(bevy::camera::CameraUpdateSystems),
            );
        // The full program, built once now: a broken toon fails at start, not at the
        // first draw, and the common variant is ready before the first frame.
        let built = {
            let world = app.world_mut();
            world.resource_scope(|world, mut variants: Mut<Variants>| {
                let mut shaders = world.resource_mut::<Assets<Shader>>();
                variants.ensure(Effects::ALL, &mut shaders).map(|_| ())
            })
        };
        if let Err(e) = built {
            error!("toon-bevy: {e}");
        }
    }
}

/// toon's one directional light: the direction *towards* it, world space. Bevy's
/// `DirectionalLight` is not read, so toon objects need no shadow maps.
#[derive(Resource, Clone, Copy, Debug)]
pub struct ToonLight {
    /// Towards the light; normalised by toon when uploaded.
    pub direction: Vec3,
}

impl Default for ToonLight {
    /// The default scene's light: left, up, and in front.
    fn default() -> Self {
        let d = Scene::default_scene().light_direction;
        ToonLight {
            direction: Vec3::new(d.x, d.y, d.z),
        }
    }
}

/// A toon material: the chapter's parameters and its four maps, with the names the
/// scene file uses (`docs/scenes.md`), and the effects it is drawn with.
#[derive(Asset, TypePath, Clone, Debug)]
pub struct ToonMaterial {
    /// `emission_intensity`, `outline_scale`, `ht_color`, ...: toon's `Material` block
    /// (note `ht_pattern_angle` is in radians here, degrees in scene files).
    pub parameters: ToonParameters,
    /// `diffuse_map`, sRGB (`Rgba8UnormSrgb`).
    pub diffuse_map: Handle<Image>,
    /// `light_ramp`, linear (`Rgba8Unorm`), sampled nearest and clamped.
    pub light_ramp: Handle<Image>,
    /// `emission_map`, sRGB.
    pub emission_map: Handle<Image>,
    /// `outline_thickness_map`, linear, read by the outline's vertex stage.
    pub outline_thickness_map: Handle<Image>,
    /// The program variant: each effect off here is not compiled in, and without
    /// [`Effects::OUTLINE`] the entity has no outline pass at all.
    pub effects: Effects,
}

impl ToonMaterial {
    /// A material with every effect on.
    pub fn new(parameters: ToonParameters, maps: [Handle<Image>; 4]) -> ToonMaterial {
        let [diffuse_map, light_ramp, emission_map, outline_thickness_map] = maps;
        ToonMaterial {
            parameters,
            diffuse_map,
            light_ramp,
            emission_map,
            outline_thickness_map,
            effects: Effects::ALL,
        }
    }

    /// A scene object's material, its maps added to `images` (exactly toon's texels).
    pub fn from_object(object: &Object, images: &mut Assets<Image>) -> ToonMaterial {
        let maps = &object.maps;
        let mut add = |texture: &Texture2d| images.add(image_from_texture(texture));
        ToonMaterial {
            parameters: object.material,
            diffuse_map: add(&maps.diffuse),
            light_ramp: add(&maps.ramp),
            emission_map: add(&maps.emission),
            outline_thickness_map: add(&maps.thickness),
            effects: object.effects,
        }
    }

    fn maps(&self) -> [Handle<Image>; 4] {
        [
            self.diffuse_map.clone(),
            self.light_ramp.clone(),
            self.emission_map.clone(),
            self.outline_thickness_map.clone(),
        ]
    }
}

/// Draws the entity's `Mesh3d` with a [`ToonMaterial`]. The mesh needs positions,
/// normals, `UV_0` and [`ATTRIBUTE_SMOOTH_NORMAL`]: see [`prepare_mesh`] and
/// [`mesh_from_toon`].
#[derive(Component, Clone, Debug)]
#[require(Transform, Visibility)]
pub struct ToonMaterial3d(pub Handle<ToonMaterial>);

/// Exact per-object uniforms (toon's matrices, WebGPU depth range) for hosts that have
/// them, such as a toon scene file's `Scene::uniforms`: with it the entity ignores
/// Bevy's camera, its own transform and [`ToonLight`], and draws exactly what toon's
/// other renderers draw. Its `viewport` must be the render target's size in pixels
/// (`Scene::uniforms` of a scene at the target's resolution gives it); without this
/// component the plugin fills it from the camera (`Camera::physical_viewport_size`).
#[derive(Component, Clone, Copy, Debug)]
pub struct ToonSceneUniforms(pub SceneUniforms);

/// A texture of toon's as a Bevy image: `Rgba8UnormSrgb` for sRGB maps,
/// `Rgba8Unorm` for linear ones, one level (as toon's wgpu renderer uploads them).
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

/// A pre-processed toon mesh as a Bevy mesh: position, face normal, uv and
/// [`ATTRIBUTE_SMOOTH_NORMAL`] per vertex, u32 indices.
pub fn mesh_from_toon(mesh: &toon_core::mesh::Mesh) -> Mesh {
    let v = &mesh.vertices;
    let vec3 = |a: toon_core::dsl::Vec3| [a.x, a.y, a.z];
    Mesh::new(
        PrimitiveTopology::TriangleList,
        RenderAssetUsages::RENDER_WORLD,
    )
    .with_inserted_attribute(
        Mesh::ATTRIBUTE_POSITION,
        v.iter().map(|v| vec3(v.position)).collect::<Vec<_>>(),
    )
    .with_inserted_attribute(
        Mesh::ATTRIBUTE_NORMAL,
        v.iter().map(|v| vec3(v.normal)).collect::<Vec<_>>(),
    )
    .with_inserted_attribute(
        Mesh::ATTRIBUTE_UV_0,
        v.iter().map(|v| [v.uv.x, v.uv.y]).collect::<Vec<_>>(),
    )
    .with_inserted_attribute(
        ATTRIBUTE_SMOOTH_NORMAL,
        v.iter().map(|v| vec3(v.smooth_normal)).collect::<Vec<_>>(),
    )
    .with_inserted_indices(Indices::U32(mesh.indices.clone()))
}

/// Gives a Bevy triangle mesh toon's pre-processing (`toon_core::mesh`): flat face
/// normals, positions welded for the outline and the angle-weighted averaged normal in
/// [`ATTRIBUTE_SMOOTH_NORMAL`]. Reads positions, `UV_0` where present, and the indices
/// (or the vertices in order); counter-clockwise triangles face out.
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

/// Which pass a [`ToonDraw`] draws, and how (from toon's pipeline state for it).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct DrawKey {
    /// The variant's effects.
    pub effects: Effects,
    /// The pass's index in toon's program for those effects.
    pub pass: u8,
    /// toon's draw order for the pass (`PipelineState::order`): 0 the outline, 1 the
    /// toon pass. Order 0 draws in Bevy's `Opaque3d` phase, later orders in
    /// `AlphaMask3d`, which Bevy's main opaque pass draws right after it.
    pub order: u8,
    /// Faces culled: 0 none, 1 front, 2 back.
    pub cull: u8,
    /// Whether the pass writes depth.
    pub depth_write: bool,
    /// Whether the pass blends by its alpha (toon's `Blend::Alpha`, the fading thin
    /// outline) rather than writing its colour as is (`Blend::Replace`).
    pub alpha_blend: bool,
}

/// One pass of one toon entity, as a Bevy material: its uniform blocks' bytes (already
/// in the variant's layout) and the four maps. Made and updated by the plugin.
#[derive(Asset, TypePath, Clone, Debug)]
pub struct ToonDraw {
    key: DrawKey,
    scene: Vec<u8>,
    material: Vec<u8>,
    maps: [Handle<Image>; 4],
}

/// The handle the plugin stores a variant pass's shader under: fixed per (effects,
/// pass), so that `Material::specialize`, which sees only the key, can name it.
fn shader_handle(key: &DrawKey) -> Handle<Shader> {
    const BASE: u128 = 0x7007_b3f1_0000_4000_8000_0000_0000_0000;
    let uuid = BASE | (u128::from(key.effects.bits()) << 8) | u128::from(key.pass);
    Handle::Uuid(bevy::asset::uuid::Uuid::from_u128(uuid), PhantomData)
}

fn sampler_descriptor(state: &toon_core::dsl::texture::Sampler) -> SamplerDescriptor<'static> {
    let address = |mode| match mode {
        ToonAddress::Repeat => AddressMode::Repeat,
        ToonAddress::ClampToEdge => AddressMode::ClampToEdge,
    };
    let filter = match state.filter {
        ToonFilter::Nearest => FilterMode::Nearest,
        ToonFilter::Linear => FilterMode::Linear,
    };
    SamplerDescriptor {
        label: Some("toon sampler"),
        address_mode_u: address(state.address_u),
        address_mode_v: address(state.address_v),
        address_mode_w: address(state.address_v),
        mag_filter: filter,
        min_filter: filter,
        mipmap_filter: MipmapFilterMode::Nearest,
        ..Default::default()
    }
}

const MAP_BINDINGS: [u32; 4] = [
    bindings::DIFFUSE_MAP,
    bindings::LIGHT_RAMP,
    bindings::EMISSION_MAP,
    bindings::OUTLINE_THICKNESS_MAP,
];
const SAMPLER_BINDINGS: [u32; 2] = [bindings::LINEAR_SAMPLER, bindings::RAMP_SAMPLER];

impl AsBindGroup for ToonDraw {
    type Data = DrawKey;
    type Param = SRes<RenderAssets<GpuImage>>;

    fn label() -> &'static str {
        "toon_draw"
    }

    fn bind_group_data(&self) -> DrawKey {
        self.key
    }

    /// toon's group-0 interface (`toon_core::program::interface::bindings`), moved to
    /// Bevy's material group: two uniform buffers, four maps, and the two samplers in
    /// the states toon's host set-up gives them.
    fn unprepared_bind_group(
        &self,
        _layout: &BindGroupLayout,
        render_device: &RenderDevice,
        images: &mut SystemParamItem<'_, '_, Self::Param>,
        _force_no_bindless: bool,
    ) -> Result<UnpreparedBindGroup, AsBindGroupError> {
        // The plugin writes the uniforms right after making the material.
        if self.scene.is_empty() {
            return Err(AsBindGroupError::RetryNextUpdate);
        }
        let buffer = |label: &'static str, bytes: &[u8]| {
            OwnedBindingResource::Buffer(render_device.create_buffer_with_data(
                &BufferInitDescriptor {
                    label: Some(label),
                    contents: bytes,
                    usage: BufferUsages::UNIFORM,
                },
            ))
        };
        let mut entries = vec![
            (bindings::SCENE, buffer("toon scene uniforms", &self.scene)),
            (bindings::MATERIAL, buffer("toon material", &self.material)),
        ];
        for (binding, map) in MAP_BINDINGS.into_iter().zip(&self.maps) {
            let image = images.get(map).ok_or(AsBindGroupError::RetryNextUpdate)?;
            entries.push((
                binding,
                OwnedBindingResource::TextureView(
                    TextureViewDimension::D2,
                    image.texture_view.clone(),
                ),
            ));
        }
        let setup = binding_setup();
        for binding in SAMPLER_BINDINGS {
            let state = setup
                .get(&(0, binding))
                .and_then(|s| match s {
                    toon_core::export::BindingSetup::Sampler(state) => Some(*state),
                    _ => None,
                })
                .unwrap_or(bindings::LINEAR_SAMPLER_STATE);
            let sampler = render_device.create_sampler(&sampler_descriptor(&state));
            entries.push((
                binding,
                OwnedBindingResource::Sampler(SamplerBindingType::Filtering, sampler),
            ));
        }
        Ok(UnpreparedBindGroup {
            bindings: BindingResources(entries),
        })
    }

    fn bind_group_layout_entries(
        _render_device: &RenderDevice,
        _force_no_bindless: bool,
    ) -> Vec<BindGroupLayoutEntry> {
        let entry = |binding, ty| BindGroupLayoutEntry {
            binding,
            visibility: ShaderStages::VERTEX_FRAGMENT,
            ty,
            count: None,
        };
        let uniform = BindingType::Buffer {
            ty: BufferBindingType::Uniform,
            has_dynamic_offset: false,
            min_binding_size: None,
        };
        let texture = BindingType::Texture {
            sample_type: TextureSampleType::Float { filterable: true },
            view_dimension: TextureViewDimension::D2,
            multisampled: false,
        };
        let mut entries = vec![
            entry(bindings::SCENE, uniform),
            entry(bindings::MATERIAL, uniform),
        ];
        entries.extend(MAP_BINDINGS.map(|b| entry(b, texture)));
        entries.extend(
            SAMPLER_BINDINGS.map(|b| entry(b, BindingType::Sampler(SamplerBindingType::Filtering))),
        );
        entries
    }
}

impl Material for ToonDraw {
    fn vertex_shader() -> ShaderRef {
        // Replaced per variant in `specialize`.
        ShaderRef::Default
    }

    fn fragment_shader() -> ShaderRef {
        ShaderRef::Default
    }

    /// The phase that keeps toon's pass order (each object's outline before its toon
    /// pass, which overwrites the hull where the two overlap): the first pass in
    /// `Opaque3d`, the later in `AlphaMask3d`, drawn after `Opaque3d` in the same
    /// render pass. (Within a phase Bevy orders draws by pipeline, not by entity.)
    /// So every outline is drawn before every toon pass. No pass goes to `Transparent3d`,
    /// not even the blended one (the fading outline): there it would be drawn after its
    /// object's toon pass. The mask's cutoff is never read (toon's shaders do not
    /// discard; `specialize` replaces Bevy's).
    fn alpha_mode(&self) -> AlphaMode {
        if self.key.order == 0 {
            AlphaMode::Opaque
        } else {
            AlphaMode::Mask(0.5)
        }
    }

    /// toon's passes have no depth prepass of their own.
    fn enable_prepass() -> bool {
        false
    }

    /// toon's lighting is its one [`ToonLight`]: no shadow maps.
    fn enable_shadows() -> bool {
        false
    }

    fn specialize(
        _pipeline: &MaterialPipeline,
        descriptor: &mut bevy::render::render_resource::RenderPipelineDescriptor,
        layout: &MeshVertexBufferLayoutRef,
        key: MaterialPipelineKey<Self>,
    ) -> Result<(), SpecializedMeshPipelineError> {
        let key = key.bind_group_data;
        // toon's `ToonVertex` locations: position 0, normal 1, uv 2, smooth normal 3.
        let vertex_layout = layout.0.get_layout(&[
            Mesh::ATTRIBUTE_POSITION.at_shader_location(0),
            Mesh::ATTRIBUTE_NORMAL.at_shader_location(1),
            Mesh::ATTRIBUTE_UV_0.at_shader_location(2),
            ATTRIBUTE_SMOOTH_NORMAL.at_shader_location(3),
        ])?;
        descriptor.vertex.buffers = vec![vertex_layout];
        let shader = shader_handle(&key);
        descriptor.vertex.shader = shader.clone();
        // Each module has exactly one entry point per stage, whatever toon names it
        // (`outline_vs`, `outline_fade_vs`, `toon_vs`, ...; `build_variant` checks the
        // count): wgpu's default picks the module's own.
        descriptor.vertex.entry_point = None;
        if let Some(fragment) = descriptor.fragment.as_mut() {
            fragment.shader = shader;
            fragment.entry_point = None;
            for target in fragment.targets.iter_mut().flatten() {
                target.blend = pass_blend(key.alpha_blend);
            }
        }
        descriptor.primitive.cull_mode = match key.cull {
            1 => Some(Face::Front),
            2 => Some(Face::Back),
            _ => None,
        };
        if let Some(depth) = descriptor.depth_stencil.as_mut() {
            depth.depth_write_enabled = Some(key.depth_write);
            // toon's `less`, reversed with the depth (see the crate docs).
            depth.depth_compare = Some(CompareFunction::Greater);
        }
        Ok(())
    }
}

/// The colour target's blend state for a pass: none (toon's `Blend::Replace`, the colour
/// written as is) or toon's `Blend::Alpha`: colour `SrcAlpha, OneMinusSrcAlpha`, alpha
/// `One, OneMinusSrcAlpha`, both added, so an opaque target stays opaque.
fn pass_blend(alpha_blend: bool) -> Option<BlendState> {
    alpha_blend.then_some(BlendState {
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
    })
}

/// One built variant: its passes' draw keys and how to lay out its uniform blocks.
#[derive(Clone, Debug)]
struct Variant {
    passes: Vec<DrawKey>,
    scene: Option<Repack>,
    material: Option<Repack>,
}

impl Variant {
    fn scene_bytes(&self, uniforms: &SceneUniforms) -> Vec<u8> {
        let bytes = uniforms.to_bytes();
        match &self.scene {
            Some(plan) => plan.apply(&bytes),
            None => bytes,
        }
    }

    fn material_bytes(&self, material: &ToonParameters) -> Vec<u8> {
        let bytes = material.to_bytes();
        match &self.material {
            Some(plan) => plan.apply(&bytes),
            None => bytes,
        }
    }
}

/// The variants built so far, by effects, and a template scene whose `uniforms` fills
/// every member of `SceneUniforms` that Bevy's camera does not give.
#[derive(Resource)]
struct Variants {
    built: HashMap<Effects, Result<Variant, String>>,
    template: Scene,
    object: Object,
}

impl Default for Variants {
    fn default() -> Self {
        let mut template = Scene::default_scene();
        // One object is kept apart (its transform set per entity) and the rest dropped:
        // `Scene::uniforms` reads only the object's transform.
        let object = template.objects.swap_remove(0);
        template.objects.clear();
        Variants {
            built: HashMap::new(),
            template,
            object,
        }
    }
}

impl Variants {
    /// The variant for `effects`, building its shaders into `shaders` the first time.
    fn ensure(
        &mut self,
        effects: Effects,
        shaders: &mut Assets<Shader>,
    ) -> Result<&Variant, ToonBevyError> {
        let effects = effects.normalized();
        let built = self
            .built
            .entry(effects)
            .or_insert_with(|| build_variant(effects, shaders).map_err(|e| e.to_string()));
        built.as_ref().map_err(|message| ToonBevyError::Program {
            effects: effects.key(),
            message: message.clone(),
        })
    }
}

/// Builds toon's program for `effects`, moves its bindings to Bevy's material group,
/// exports each pass as WGSL and stores it under [`shader_handle`].
fn build_variant(effects: Effects, shaders: &mut Assets<Shader>) -> Result<Variant, ToonBevyError> {
    let program_error = |message: String| ToonBevyError::Program {
        effects: effects.key(),
        message,
    };
    let passes = toon_core::program::program_for(effects, &effects.key())
        .map_err(|e| program_error(e.to_string()))?;
    let full = toon_core::program::default_program().map_err(|e| program_error(e.to_string()))?;
    let full_module = |outline: bool| {
        let pass = if outline { full.first() } else { full.last() };
        pass.map(|p| &p.module)
    };
    let mut variant = Variant {
        passes: Vec::new(),
        scene: None,
        material: None,
    };
    for (index, mut pass) in passes.into_iter().enumerate() {
        let state =
            pass.host.pipeline.clone().ok_or_else(|| {
                program_error(format!("pass `{}` has no pipeline state", pass.name))
            })?;
        let outline = state.cull == CullFace::Front;
        // `specialize` leaves the entry points to wgpu's default, which needs one per
        // stage: the names are the module's own (the fading outline's differ).
        for stage in [
            toon_core::naga::ShaderStage::Vertex,
            toon_core::naga::ShaderStage::Fragment,
        ] {
            let names: Vec<&str> = pass
                .module
                .entry_points
                .iter()
                .filter(|e| e.stage == stage)
                .map(|e| e.name.as_str())
                .collect();
            if names.len() != 1 {
                return Err(program_error(format!(
                    "pass `{}` has {} {stage:?} entry points ({}); toon-bevy draws one",
                    pass.name,
                    names.len(),
                    names.join(", ")
                )));
            }
        }
        // Both passes share one bind group and cut each block alike (as in toon-wgpu).
        if let Some(full) = full_module(outline) {
            let plan = |binding| Repack::plan(full, &pass.module, 0, binding);
            variant.scene = variant.scene.take().or_else(|| plan(bindings::SCENE));
            variant.material = variant.material.take().or_else(|| plan(bindings::MATERIAL));
        }
        for (_, global) in pass.module.global_variables.iter_mut() {
            if let Some(binding) = global.binding.as_mut() {
                binding.group = MATERIAL_BIND_GROUP;
            }
        }
        let files = toon_core::export::emit(std::slice::from_ref(&pass), &[Target::Wgsl])
            .map_err(|e| program_error(e.to_string()))?;
        let wgsl = files
            .into_iter()
            .find(|f| f.name.ends_with(".wgsl"))
            .ok_or_else(|| program_error(format!("pass `{}` wrote no WGSL", pass.name)))?;
        let text = String::from_utf8(wgsl.contents)
            .map_err(|e| program_error(format!("WGSL is not UTF-8: {e}")))?;
        let key = DrawKey {
            effects,
            pass: index as u8,
            order: u8::try_from(state.order).unwrap_or(u8::MAX),
            cull: match state.cull {
                CullFace::Front => 1,
                CullFace::Back => 2,
                #[allow(unreachable_patterns)]
                _ => 0,
            },
            depth_write: state.depth_write,
            alpha_blend: match state.blend {
                Blend::Replace => false,
                Blend::Alpha => true,
            },
        };
        let path = format!("toon-bevy://{}/{}", effects.key(), wgsl.name);
        let _ = shaders.insert(shader_handle(&key).id(), Shader::from_wgsl(text, path));
        variant.passes.push(key);
    }
    Ok(variant)
}

/// The pass materials the plugin made for a toon entity: its own (toon pass) and, with
/// the outline, the child entity drawing the hull.
#[derive(Component)]
struct ToonPasses {
    effects: Effects,
    draws: Vec<(Entity, Handle<ToonDraw>)>,
}

fn glam_mat4(m: Mat4) -> toon_core::dsl::Mat4 {
    toon_core::dsl::Mat4::from_cols_array(&m.to_cols_array())
}

fn toon_vec3(v: Vec3) -> toon_core::dsl::Vec3 {
    toon_core::dsl::Vec3::new(v.x, v.y, v.z)
}

/// Gives every new (or re-materialled) toon entity its pass materials and, for a
/// variant with an outline, the outline child.
#[allow(clippy::type_complexity)]
fn attach_passes(
    mut commands: Commands,
    mut variants: ResMut<Variants>,
    mut shaders: ResMut<Assets<Shader>>,
    toon_materials: Res<Assets<ToonMaterial>>,
    mut draws: ResMut<Assets<ToonDraw>>,
    entities: Query<(Entity, &ToonMaterial3d, &Mesh3d, Option<&ToonPasses>)>,
) {
    for (entity, material, mesh, passes) in &entities {
        let Some(material) = toon_materials.get(&material.0) else {
            continue;
        };
        let effects = material.effects.normalized();
        if passes.is_some_and(|p| p.effects == effects) {
            continue;
        }
        if let Some(old) = passes {
            for &(e, _) in &old.draws {
                if e != entity {
                    commands.entity(e).despawn();
                }
            }
            commands.entity(entity).remove::<MeshMaterial3d<ToonDraw>>();
        }
        let variant = match variants.ensure(effects, &mut shaders) {
            Ok(v) => v.clone(),
            Err(e) => {
                error!("toon-bevy: entity {entity}: {e}");
                commands.entity(entity).insert(ToonPasses {
                    effects,
                    draws: Vec::new(),
                });
                continue;
            }
        };
        let mut made = Vec::new();
        for key in &variant.passes {
            let draw = draws.add(ToonDraw {
                key: *key,
                scene: Vec::new(),
                material: variant.material_bytes(&material.parameters),
                maps: material.maps(),
            });
            // The outline (front faces culled) draws from a child sharing the mesh: one
            // entity draws one material.
            let target = if key.cull == 1 {
                commands
                    .spawn((
                        Mesh3d(mesh.0.clone()),
                        MeshMaterial3d(draw.clone()),
                        Transform::IDENTITY,
                        NoFrustumCulling,
                        ChildOf(entity),
                    ))
                    .id()
            } else {
                commands
                    .entity(entity)
                    .insert((MeshMaterial3d(draw.clone()), NoFrustumCulling));
                entity
            };
            made.push((target, draw));
        }
        commands.entity(entity).insert(ToonPasses {
            effects,
            draws: made,
        });
    }
}

/// Writes each toon entity's uniforms for this frame into its pass materials (only
/// where the bytes changed, so a still scene re-uploads nothing).
#[allow(clippy::type_complexity)]
fn update_passes(
    mut variants: ResMut<Variants>,
    mut shaders: ResMut<Assets<Shader>>,
    light: Res<ToonLight>,
    toon_materials: Res<Assets<ToonMaterial>>,
    mut draws: ResMut<Assets<ToonDraw>>,
    cameras: Query<(&Camera, &GlobalTransform, &Projection), With<Camera3d>>,
    entities: Query<(
        &ToonMaterial3d,
        &ToonPasses,
        &GlobalTransform,
        Option<&ToonSceneUniforms>,
    )>,
) {
    let camera = cameras
        .iter()
        .filter(|(c, _, _)| c.is_active)
        .min_by_key(|(c, _, _)| c.order);
    for (material, passes, transform, exact) in &entities {
        let Some(material) = toon_materials.get(&material.0) else {
            continue;
        };
        let Ok(variant) = variants.ensure(passes.effects, &mut shaders).cloned() else {
            continue;
        };
        let uniforms = match exact {
            Some(ToonSceneUniforms(u)) => {
                let mut u = *u;
                u.view_proj = toon_core::dsl::Mat4::from_cols_array(&REVERSE_Z) * u.view_proj;
                u
            }
            None => {
                let Some((camera, view, projection)) = camera else {
                    continue;
                };
                let Variants {
                    template, object, ..
                } = &mut *variants;
                // `SceneUniforms::viewport` (pixel-wide outlines, round dots): the
                // pixels clip space spans, the render target's physical size (the
                // camera's sub-rectangle where it sets a `Viewport`). Unknown until
                // Bevy has seen the target: then the pass waits a frame rather than
                // drawing with a wrong size.
                let Some(size) = camera.physical_viewport_size() else {
                    continue;
                };
                template.width = size.x.max(1);
                template.height = size.y.max(1);
                let position = view.translation();
                template.camera.position = toon_vec3(position);
                template.camera.target = toon_vec3(position + view.forward().as_vec3());
                template.camera.up = toon_vec3(view.up().as_vec3());
                if let Projection::Perspective(p) = projection {
                    template.camera.fov_y_degrees = p.fov.to_degrees();
                    template.camera.near = p.near;
                    template.camera.far = p.far;
                }
                template.camera.jitter = toon_core::dsl::Vec2::ZERO;
                template.light_direction = toon_vec3(light.direction);
                object.transform = glam_mat4(transform.to_matrix());
                let mut u = template.uniforms(object);
                // Bevy's own reverse-Z projection, so toon objects share the depth
                // buffer with Bevy's.
                let clip_from_world = camera.clip_from_view() * view.to_matrix().inverse();
                u.view_proj = glam_mat4(clip_from_world);
                u
            }
        };
        let scene = variant.scene_bytes(&uniforms);
        let material_bytes = variant.material_bytes(&material.parameters);
        for (_, handle) in &passes.draws {
            let Some(draw) = draws.get(handle) else {
                continue;
            };
            if draw.scene != scene
                || draw.material != material_bytes
                || draw.maps != material.maps()
            {
                if let Some(mut draw) = draws.get_mut(handle) {
                    draw.scene = scene.clone();
                    draw.material = material_bytes.clone();
                    draw.maps = material.maps();
                }
            }
        }
    }
}
