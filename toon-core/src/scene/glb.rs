//! A scene as binary glTF (`.glb`), for engines that load glTF: every object's mesh
//! after toon's pre-processing, its placement, the camera, and what the toon shaders need
//! that glTF has no words for, under `extras.toon`.
//!
//! Each primitive has `POSITION`, `NORMAL` (the per-face normal toon shades with),
//! `TEXCOORD_0` and `_SMOOTH_NORMAL` (the welded, angle-weighted normal the outline pushes
//! along; three.js's `GLTFLoader` keeps it as the attribute `_smooth_normal`), and
//! 32-bit indices. The maps are PNG images with a glTF texture each. `extras.toon`:
//!
//! - on the root: `background` (display-encoded RGBA), `light_direction` (towards the
//!   light, world space), `width` and `height`, and `camera` (`position`, `target`,
//!   `up`, `fov_y_degrees`, `near`, `far`: toon's own camera, which the glTF camera node
//!   also gives);
//! - on each material: `parameters` (every member of the `Material` uniform block by its
//!   Rust name, numbers and arrays), `maps` (each texture parameter's name, such as
//!   `diffuse_map`, to its glTF texture index), `effects` (the names of its effects and
//!   options, in key order), and `passes` (the pass names of the variant the material uses, as `toon emit
//!   --scene` writes them: `{"outline": "outline.<key>" or null, "toon": "toon.<key>"}`).

use std::io::Cursor;

use serde_json::{json, Value};

use crate::dsl::texture::Texture2d;
use crate::ir::{align_to, ShaderStruct, UniformBlock};
use crate::program::interface::Material;
use crate::program::variants::SceneVariants;
use crate::program::{OUTLINE_PASS, TOON_PASS};

use super::{Object, Scene};

/// A scene that cannot be written as glTF.
#[derive(Debug, thiserror::Error)]
pub enum GlbError {
    /// A map could not be encoded as PNG.
    #[error("object `{object}`: cannot encode its `{map}` as PNG: {message}")]
    Map {
        /// The object.
        object: String,
        /// The map's name (`diffuse_map`, ...).
        map: &'static str,
        /// The encoder's message.
        message: String,
    },
    /// The variants given draw none of one of the scene's objects.
    #[error("the scene's program variants do not draw `{0}`")]
    Variants(String),
    /// More data than a glTF buffer may hold (4 GiB).
    #[error("the scene's meshes and maps are larger than a .glb file can hold")]
    TooLarge,
}

/// `scene` as a `.glb` file's bytes (see the module docs), naming each material's passes
/// after `variants`, the scene's program variants ([`Scene::variants`]), which a caller
/// that also writes the shaders builds once for both.
pub fn to_glb(scene: &Scene, variants: &SceneVariants) -> Result<Vec<u8>, GlbError> {
    let mut out = Writer::default();
    let mut nodes = Vec::new();
    for object in &scene.objects {
        let variant = variants
            .variants
            .iter()
            .find(|v| v.objects.contains(&object.name))
            .ok_or_else(|| GlbError::Variants(object.name.clone()))?;
        let pass = |name: &str| {
            variant
                .passes
                .iter()
                .find(|p| p.pass_name() == name)
                .map(|p| p.name.clone())
        };
        let passes = json!({ "outline": pass(OUTLINE_PASS), "toon": pass(TOON_PASS) });
        let effects: Vec<&str> = (object.effects.list().into_iter())
            .filter_map(|e| e.name())
            .collect();
        let material = out.material(object, passes, effects)?;
        let mesh = out.mesh(object, material);
        nodes.push(json!({
            "name": object.name,
            "mesh": mesh,
            "matrix": object.transform.to_cols_array(),
        }));
    }
    let camera = &scene.camera;
    let camera_to_world =
        glam::camera::rh::view::look_at_mat4(camera.position, camera.target, camera.up).inverse();
    nodes.push(json!({ "name": "camera", "camera": 0, "matrix": camera_to_world.to_cols_array() }));
    let node_indices: Vec<usize> = (0..nodes.len()).collect();
    let root = json!({
        "asset": { "version": "2.0", "generator": concat!("toon ", env!("CARGO_PKG_VERSION")) },
        "scene": 0,
        "scenes": [{ "nodes": node_indices }],
        "nodes": nodes,
        "cameras": [{
            "type": "perspective",
            "perspective": {
                "yfov": camera.fov_y_degrees.to_radians(),
                "aspectRatio": scene.width as f32 / scene.height as f32,
                "znear": camera.near,
                "zfar": camera.far,
            }
        }],
        "meshes": out.meshes,
        "materials": out.materials,
        "accessors": out.accessors,
        "bufferViews": out.views,
        "buffers": [{ "byteLength": out.bin.len() }],
        "images": out.images,
        "textures": out.textures,
        "samplers": [{}],
        "extras": { "toon": {
            "background": scene.background.to_array(),
            "light_direction": scene.light_direction.normalize().to_array(),
            "width": scene.width,
            "height": scene.height,
            "camera": {
                "position": camera.position.to_array(),
                "target": camera.target.to_array(),
                "up": camera.up.to_array(),
                "fov_y_degrees": camera.fov_y_degrees,
                "near": camera.near,
                "far": camera.far,
            },
        }},
    });
    let json = serde_json::to_vec(&root).expect("a JSON value serialises");
    let length = 12 + 8 + align_to(json.len() as u32, 4) as usize + 8 + out.bin.len();
    let glb = gltf::binary::Glb {
        header: gltf::binary::Header {
            magic: *b"glTF",
            version: 2,
            length: u32::try_from(length).map_err(|_| GlbError::TooLarge)?,
        },
        json: json.into(),
        bin: Some(out.bin.into()),
    };
    glb.to_vec().map_err(|_| GlbError::TooLarge)
}

/// The glTF arrays and the binary chunk, filled object by object.
#[derive(Default)]
struct Writer {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
    meshes: Vec<Value>,
    materials: Vec<Value>,
    images: Vec<Value>,
    textures: Vec<Value>,
}

impl Writer {
    /// Appends `bytes` as a buffer view (4-byte aligned); returns its index.
    fn view(&mut self, bytes: &[u8], target: Option<u32>) -> usize {
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.bin
            .resize(align_to(self.bin.len() as u32, 4) as usize, 0);
        let mut view = json!({ "buffer": 0, "byteOffset": offset, "byteLength": bytes.len() });
        if let Some(target) = target {
            view["target"] = json!(target);
        }
        self.views.push(view);
        self.views.len() - 1
    }

    /// A tightly packed `VEC2`/`VEC3` float accessor of `values`.
    fn floats<const N: usize>(&mut self, values: &[[f32; N]], bounds: bool) -> usize {
        let bytes: Vec<u8> = values
            .iter()
            .flatten()
            .flat_map(|f| f.to_le_bytes())
            .collect();
        let view = self.view(&bytes, Some(34962));
        let mut accessor = json!({
            "bufferView": view,
            "componentType": 5126,
            "count": values.len(),
            "type": format!("VEC{N}"),
        });
        if bounds {
            // glTF requires POSITION's bounds.
            let fold = |pick: fn(f32, f32) -> f32, start: f32| {
                (0..N)
                    .map(|i| values.iter().map(|v| v[i]).fold(start, pick))
                    .collect::<Vec<f32>>()
            };
            accessor["min"] = json!(fold(f32::min, f32::INFINITY));
            accessor["max"] = json!(fold(f32::max, f32::NEG_INFINITY));
        }
        self.accessors.push(accessor);
        self.accessors.len() - 1
    }

    fn mesh(&mut self, object: &Object, material: usize) -> usize {
        let vertices = &object.mesh.vertices;
        let position: Vec<[f32; 3]> = vertices.iter().map(|v| v.position.to_array()).collect();
        let normal: Vec<[f32; 3]> = vertices.iter().map(|v| v.normal.to_array()).collect();
        let uv: Vec<[f32; 2]> = vertices.iter().map(|v| v.uv.to_array()).collect();
        let smooth: Vec<[f32; 3]> = vertices
            .iter()
            .map(|v| v.smooth_normal.to_array())
            .collect();
        let attributes = json!({
            "POSITION": self.floats(&position, true),
            "NORMAL": self.floats(&normal, false),
            "TEXCOORD_0": self.floats(&uv, false),
            "_SMOOTH_NORMAL": self.floats(&smooth, false),
        });
        let indices: Vec<u8> = object
            .mesh
            .indices
            .iter()
            .flat_map(|i| i.to_le_bytes())
            .collect();
        let view = self.view(&indices, Some(34963));
        self.accessors.push(json!({
            "bufferView": view,
            "componentType": 5125,
            "count": object.mesh.indices.len(),
            "type": "SCALAR",
        }));
        let indices = self.accessors.len() - 1;
        self.meshes.push(json!({
            "name": object.mesh.name,
            "primitives": [{ "attributes": attributes, "indices": indices, "material": material, "mode": 4 }],
        }));
        self.meshes.len() - 1
    }

    /// A texture of `map` (PNG, 8-bit RGBA as the GPU gets it); returns its index.
    fn texture(
        &mut self,
        object: &Object,
        name: &'static str,
        map: &Texture2d,
    ) -> Result<usize, GlbError> {
        let mut png = Cursor::new(Vec::new());
        map.to_rgba8()
            .write_to(&mut png, image::ImageFormat::Png)
            .map_err(|e| GlbError::Map {
                object: object.name.clone(),
                map: name,
                message: e.to_string(),
            })?;
        let view = self.view(png.get_ref(), None);
        self.images.push(json!({ "bufferView": view, "mimeType": "image/png", "name": format!("{}.{name}", object.name) }));
        self.textures
            .push(json!({ "source": self.images.len() - 1, "sampler": 0 }));
        Ok(self.textures.len() - 1)
    }

    fn material(
        &mut self,
        object: &Object,
        passes: Value,
        effects: Vec<&str>,
    ) -> Result<usize, GlbError> {
        let maps = &object.maps;
        let maps = json!({
            "diffuse_map": self.texture(object, "diffuse_map", &maps.diffuse)?,
            "light_ramp": self.texture(object, "light_ramp", &maps.ramp)?,
            "emission_map": self.texture(object, "emission_map", &maps.emission)?,
            "outline_thickness_map": self.texture(object, "outline_thickness_map", &maps.thickness)?,
        });
        self.materials.push(json!({
            "name": object.name,
            "extras": { "toon": {
                "parameters": parameters(&object.material),
                "maps": maps,
                "effects": effects,
                "passes": passes,
            }},
        }));
        Ok(self.materials.len() - 1)
    }
}

/// Every member of `material`'s uniform block by name, as the bytes the host uploads
/// hold it (kept in its range): a number, or an array for a vector.
fn parameters(material: &Material) -> Value {
    let bytes = material.to_bytes();
    let mut out = serde_json::Map::new();
    let mut offset = 0;
    for member in <Material as ShaderStruct>::MEMBERS {
        offset = align_to(offset, member.layout.align);
        let floats: Vec<f32> = bytes[offset as usize..(offset + member.layout.size) as usize]
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        offset += member.layout.size;
        let value = match floats.as_slice() {
            [one] => json!(one),
            many => json!(many),
        };
        out.insert(member.name.to_owned(), value);
    }
    Value::Object(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Mat4, Vec3};

    #[test]
    fn the_default_scene_reads_back_with_its_meshes_camera_and_toon_extras() {
        let scene = Scene::default_scene();
        let bytes = to_glb(&scene, &scene.variants().unwrap()).unwrap();
        let gltf = gltf::Gltf::from_slice(&bytes).expect("a valid .glb");
        let blob = gltf.blob.as_deref().expect("a BIN chunk");
        let root: Value =
            serde_json::from_slice(&gltf::binary::Glb::from_slice(&bytes).unwrap().json).unwrap();
        let meshes: Vec<_> = gltf.meshes().collect();
        assert_eq!(meshes.len(), scene.objects.len());
        for (i, (mesh, object)) in meshes.iter().zip(&scene.objects).enumerate() {
            let primitive = mesh.primitives().next().unwrap();
            let reader = primitive.reader(|_| Some(blob));
            let positions: Vec<[f32; 3]> = reader.read_positions().unwrap().collect();
            let expected: Vec<[f32; 3]> = object
                .mesh
                .vertices
                .iter()
                .map(|v| v.position.to_array())
                .collect();
            assert_eq!(positions, expected, "{}", object.name);
            let indices: Vec<u32> = reader.read_indices().unwrap().into_u32().collect();
            assert_eq!(indices, object.mesh.indices);
            let json_primitive = &root["meshes"][i]["primitives"][0];
            let smooth = json_primitive["attributes"]["_SMOOTH_NORMAL"]
                .as_u64()
                .unwrap();
            assert_eq!(
                root["accessors"][smooth as usize]["count"],
                json!(object.mesh.vertices.len())
            );
            let material = json_primitive["material"].as_u64().unwrap() as usize;
            let toon = &root["materials"][material]["extras"]["toon"];
            assert_eq!(toon["passes"]["toon"], json!(TOON_PASS));
            assert_eq!(
                toon["parameters"]["repeat_rate"],
                json!(object.material.repeat_rate)
            );
            assert!(toon["maps"]["light_ramp"].is_u64());
        }
        let node = gltf
            .nodes()
            .find(|n| n.name() == Some("near sphere"))
            .unwrap();
        let matrix = Mat4::from_cols_array_2d(&node.transform().matrix());
        assert_eq!(matrix, scene.objects[0].transform);
        assert_eq!(gltf.cameras().count(), 1);
        let eye: Vec<f32> =
            serde_json::from_value(root["extras"]["toon"]["camera"]["position"].clone()).unwrap();
        assert_eq!(Vec3::from_slice(&eye), scene.camera.position);
    }

    /// toon's own loader reads the file back, its `_SMOOTH_NORMAL` attribute included
    /// (glTF allows attributes named with a leading `_`).
    #[test]
    fn toons_gltf_loader_reads_the_exported_file() {
        let scene = Scene::default_scene();
        let path = std::env::temp_dir().join(format!("toon-glb-{}.glb", std::process::id()));
        std::fs::write(&path, to_glb(&scene, &scene.variants().unwrap()).unwrap()).unwrap();
        let meshes = crate::mesh::gltf::load(&path);
        let _ = std::fs::remove_file(&path);
        let meshes = meshes.unwrap();
        assert_eq!(meshes.len(), scene.objects.len());
        assert_eq!(meshes[0].indices.len(), scene.objects[0].mesh.indices.len());
    }
}
