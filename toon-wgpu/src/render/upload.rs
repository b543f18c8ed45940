//! One object's GPU copies: vertex and index buffers, the four maps, the two uniform
//! buffers and the bind group that ties them to the program's interface.

use toon_core::dsl::{ColorSpace, Texture2d};
use toon_core::ir::prune::Repack;
use toon_core::ir::UniformBlock;
use toon_core::mesh::Mesh;
use toon_core::program::interface::{bindings, Material, SceneUniforms};
use toon_core::scene::{Maps, Object, Scene};
use wgpu::util::DeviceExt;

use crate::gpu::resources::Resource;
use crate::gpu::{Binding, GpuError};

use super::pipelines::{uniform_size, Pipelines, VERTEX_STRIDE};

/// The buffers of a mesh with at least one triangle.
pub(super) struct Geometry {
    pub(super) vertices: wgpu::Buffer,
    pub(super) indices: wgpu::Buffer,
    pub(super) index_count: u32,
}

/// What one object has on the GPU, with the mesh and maps it was made from, so that a
/// later frame can tell whether it still holds the object.
pub(super) struct ObjectResources {
    mesh: Mesh,
    maps: Maps,
    /// `None` for a mesh without triangles, which draws nothing.
    pub(super) geometry: Option<Geometry>,
    scene_uniforms: wgpu::Buffer,
    material: wgpu::Buffer,
    pub(super) bind_group: wgpu::BindGroup,
}

impl ObjectResources {
    /// Uploads `object`'s mesh and maps and makes its bind group; the uniform buffers
    /// are created empty, for [`ObjectResources::write_uniforms`].
    pub(super) fn upload(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        limits: &wgpu::Limits,
        pipelines: &Pipelines,
        object: &Object,
    ) -> Result<ObjectResources, GpuError> {
        let geometry = upload_mesh(device, limits, object)?;
        let maps = &object.maps;
        let textures = [
            ("diffuse", &maps.diffuse),
            ("ramp", &maps.ramp),
            ("emission", &maps.emission),
            ("thickness", &maps.thickness),
        ]
        .map(|(name, texture)| upload_texture(device, queue, limits, object, name, texture));
        let [diffuse, ramp, emission, thickness] = textures;
        let (diffuse, ramp, emission, thickness) = (diffuse?, ramp?, emission?, thickness?);

        let uniform_buffer = |label, size| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        };
        let scene_uniforms = uniform_buffer("toon scene uniforms", uniform_size::<SceneUniforms>());
        let material = uniform_buffer("toon material", uniform_size::<Material>());
        let entry = |binding, resource| wgpu::BindGroupEntry { binding, resource };
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("toon object"),
            layout: &pipelines.layout,
            entries: &[
                entry(bindings::SCENE, scene_uniforms.as_entire_binding()),
                entry(bindings::MATERIAL, material.as_entire_binding()),
                entry(bindings::DIFFUSE_MAP, diffuse.as_binding()),
                entry(bindings::LIGHT_RAMP, ramp.as_binding()),
                entry(bindings::EMISSION_MAP, emission.as_binding()),
                entry(bindings::OUTLINE_THICKNESS_MAP, thickness.as_binding()),
                entry(
                    bindings::LINEAR_SAMPLER,
                    wgpu::BindingResource::Sampler(&pipelines.linear_sampler),
                ),
                entry(
                    bindings::RAMP_SAMPLER,
                    wgpu::BindingResource::Sampler(&pipelines.ramp_sampler),
                ),
            ],
        });
        Ok(ObjectResources {
            mesh: object.mesh.clone(),
            maps: object.maps.clone(),
            geometry,
            scene_uniforms,
            material,
            bind_group,
        })
    }

    /// Whether these are the GPU copies of `object`'s mesh and maps.
    pub(super) fn holds(&self, object: &Object) -> bool {
        let (mine, theirs) = (&self.maps, &object.maps);
        self.mesh == object.mesh
            && mine.diffuse == theirs.diffuse
            && mine.ramp == theirs.ramp
            && mine.emission == theirs.emission
            && mine.thickness == theirs.thickness
    }

    /// Writes the object's two uniform blocks for this frame, laid out for its program
    /// variant where that reads fewer members (`scene_block`, `material_block`).
    pub(super) fn write_uniforms(
        &self,
        queue: &wgpu::Queue,
        scene: &Scene,
        object: &Object,
        scene_block: Option<&Repack>,
        material_block: Option<&Repack>,
    ) {
        let laid_out = |bytes: Vec<u8>, plan: Option<&Repack>| match plan {
            Some(plan) => plan.apply(&bytes),
            None => bytes,
        };
        let scene_bytes = laid_out(scene.uniforms(object).to_bytes(), scene_block);
        queue.write_buffer(&self.scene_uniforms, 0, &scene_bytes);
        let material_bytes = laid_out(object.material.to_bytes(), material_block);
        queue.write_buffer(&self.material, 0, &material_bytes);
    }
}

fn upload_mesh(
    device: &wgpu::Device,
    limits: &wgpu::Limits,
    object: &Object,
) -> Result<Option<Geometry>, GpuError> {
    let mesh = &object.mesh;
    if mesh.indices.is_empty() {
        return Ok(None);
    }
    let invalid = |problem: String| {
        GpuError::InvalidDraw(format!(
            "object `{}` (mesh `{}`): {problem}",
            object.name, mesh.name
        ))
    };
    if !mesh.indices.len().is_multiple_of(3) {
        return Err(invalid(format!(
            "{} indices do not make whole triangles",
            mesh.indices.len()
        )));
    }
    if let Some(&bad) = mesh
        .indices
        .iter()
        .find(|&&i| i as usize >= mesh.vertices.len())
    {
        return Err(invalid(format!(
            "index {bad} is past its {} vertices",
            mesh.vertices.len()
        )));
    }
    let vertex_bytes = mesh.vertices.len() as u64 * VERTEX_STRIDE;
    let index_bytes = mesh.indices.len() as u64 * 4;
    let largest = vertex_bytes.max(index_bytes);
    if largest > limits.max_buffer_size {
        return Err(invalid(format!(
            "its {largest}-byte buffer is larger than the adapter allows ({} bytes)",
            limits.max_buffer_size
        )));
    }
    let index_count = u32::try_from(mesh.indices.len())
        .map_err(|_| invalid("more than 2^32 indices".to_string()))?;

    let vertices = mesh.vertex_bytes();
    let vertices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("toon vertices"),
        contents: &vertices,
        usage: wgpu::BufferUsages::VERTEX,
    });
    let indices = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("toon indices"),
        contents: bytemuck::cast_slice(&mesh.indices),
        usage: wgpu::BufferUsages::INDEX,
    });
    Ok(Some(Geometry {
        vertices,
        indices,
        index_count,
    }))
}

/// A map as a one-level texture: `Rgba8UnormSrgb` for sRGB maps (diffuse, emission),
/// `Rgba8Unorm` for linear ones (ramp, thickness), from [`Texture2d::to_rgba8`].
fn upload_texture(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    limits: &wgpu::Limits,
    object: &Object,
    name: &str,
    texture: &Texture2d,
) -> Result<Resource, GpuError> {
    let (width, height) = (texture.width(), texture.height());
    let side = limits.max_texture_dimension_2d;
    if width > side || height > side {
        return Err(GpuError::InvalidDraw(format!(
            "the {name} map of object `{}` is {width}x{height} texels; this adapter's \
             textures are at most {side}x{side}",
            object.name
        )));
    }
    let data = Binding::Texture {
        width,
        height,
        rgba8: texture.to_rgba8().into_raw(),
        srgb: texture.color_space() == ColorSpace::Srgb,
    };
    Ok(Resource::create(device, queue, &data))
}
