//! A scene as binary glTF (`.glb`), for engines that load glTF: every object's mesh
//! after toon's pre-processing, its placement, the camera and the light, and what glTF
//! has no words for (which program draws each object, with its parameters and maps)
//! under `extras.toon`.
//!
//! Each primitive has `POSITION`, `NORMAL` (the per-face normal toon shades with),
//! `TEXCOORD_0` and `_SMOOTH_NORMAL` (the welded, angle-weighted normal an outline pushes
//! along; three.js's `GLTFLoader` keeps it as the attribute `_smooth_normal`), and
//! 32-bit indices: the attributes toon's meshes feed by semantic
//! ([`crate::bind::MESH_SEMANTICS`]). The maps are PNG images with a glTF texture each,
//! their texels as the scene gives them (the program's manifest says each one's colour
//! space). `extras.toon`:
//!
//! - on the root: `background` (display-encoded RGBA), `light` (`direction`: towards
//!   the light, world space, normalized; `color`: its colour times its intensity,
//!   linear, what `LIGHT_COLOR` is; `ambient`: the ambient light, linear, what
//!   `AMBIENT_COLOR` is), `width` and `height`, and `camera` (`position`, `target`,
//!   `up`, `fov_y_degrees`, `near`, `far`: toon's own camera, which the glTF camera node
//!   also gives);
//! - on each material: `program` (the key of the program that draws the object: a
//!   library program's name for an `[object.program]` object, [`toon_program_key`] of
//!   its variant for one of toon's materials; the exported module holds one entry per
//!   key), `passes` (that program's pass names in draw order), `parameters` (material
//!   parameters by uniform member name, numbers and arrays; members not listed take the
//!   manifest's defaults), `maps` (each texture's name, as the program's manifest names
//!   it, to its glTF texture index), and for toon's materials `effects` (the names of
//!   its effects and options, in key order).

use std::io::Cursor;

use serde_json::{json, Value};

use crate::dsl::texture::Texture2d;
use crate::export::PassModule;
use crate::ir::{align_to, ShaderStruct, UniformBlock};
use crate::program::effects::Effects;
use crate::program::interface::Material;
use crate::program::variants::SceneVariants;

use super::{Object, Scene};

/// A scene that cannot be written as glTF.
#[derive(Debug, thiserror::Error)]
pub enum GlbError {
    /// A map could not be encoded as PNG.
    #[error("object `{object}`: cannot encode its `{map}` as PNG: {message}")]
    Map {
        /// The object.
        object: String,
        /// The map's name (the texture's name in its program).
        map: String,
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

/// The key under which an engine package finds toon's program variant for `effects`
/// (`toon.<key>`, [`Effects::key`]): distinct from every library program's name that
/// has no `.`, and the same in the `.glb` and in the module written with it.
pub fn toon_program_key(effects: Effects) -> String {
    format!("toon.{}", effects.key())
}

/// `scene` as a `.glb` file's bytes (see the module docs). `variants`, the scene's
/// program variants ([`Scene::variants`], which a caller that also writes the shaders
/// builds once for both), draw the objects with toon's materials; an object with
/// `[object.program]` names its library program.
pub fn to_glb(scene: &Scene, variants: &SceneVariants) -> Result<Vec<u8>, GlbError> {
    let mut out = Writer::default();
    let mut nodes = Vec::new();
    for object in &scene.objects {
        let material = match &object.program {
            Some(program) => {
                let declared = program.program.passes();
                let mut order: Vec<(u32, usize)> = (declared.iter().enumerate())
                    .map(|(i, pass)| (pass.pipeline_state(i as u32).order, i))
                    .collect();
                order.sort_unstable();
                let passes: Vec<&str> = order.iter().map(|&(_, i)| declared[i].name()).collect();
                let parameters: serde_json::Map<String, Value> = (program.parameters.iter())
                    .map(|(name, value)| (name.clone(), components(value)))
                    .collect();
                let maps: Vec<(&str, &Texture2d)> =
                    program.maps.iter().map(|(k, v)| (k.as_str(), v)).collect();
                let extras = json!({
                    "program": program.program.name(),
                    "passes": passes,
                    "parameters": parameters,
                });
                out.material(object, extras, &maps)?
            }
            None => {
                let variant = variants
                    .variants
                    .iter()
                    .find(|v| v.objects.contains(&object.name))
                    .ok_or_else(|| GlbError::Variants(object.name.clone()))?;
                let mut passes: Vec<&PassModule> = variant.passes.iter().collect();
                passes.sort_by_key(|p| p.host.pipeline.as_ref().map_or(0, |s| s.order));
                let passes: Vec<&str> = passes.iter().map(|p| p.name.as_str()).collect();
                let effects: Vec<&str> = (object.effects.list().into_iter())
                    .filter_map(|e| e.name())
                    .collect();
                let read = crate::export::uniform_member_names(&variant.passes);
                let mut parameters = parameters(&object.material);
                parameters.retain(|name, _| read.contains(name));
                let maps = &object.maps;
                let maps = [
                    ("diffuse_map", &maps.diffuse),
                    ("light_ramp", &maps.ramp),
                    ("emission_map", &maps.emission),
                    ("outline_thickness_map", &maps.thickness),
                ];
                let extras = json!({
                    "program": toon_program_key(variant.effects),
                    "passes": passes,
                    "parameters": parameters,
                    "effects": effects,
                });
                out.material(object, extras, &maps)?
            }
        };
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
            "light": {
                "direction": scene.light_direction.normalize_or_zero().to_array(),
                "color": scene.light_color.to_array(),
                "ambient": scene.ambient_color.to_array(),
            },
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

/// A parameter's components as JSON: a number for one, an array for more.
fn components(value: &[f32]) -> Value {
    match value {
        [one] => json!(one),
        many => json!(many),
    }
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
    fn texture(&mut self, object: &Object, name: &str, map: &Texture2d) -> Result<usize, GlbError> {
        let mut png = Cursor::new(Vec::new());
        map.to_rgba8()
            .write_to(&mut png, image::ImageFormat::Png)
            .map_err(|e| GlbError::Map {
                object: object.name.clone(),
                map: name.to_owned(),
                message: e.to_string(),
            })?;
        let view = self.view(png.get_ref(), None);
        self.images.push(json!({ "bufferView": view, "mimeType": "image/png", "name": format!("{}.{name}", object.name) }));
        self.textures
            .push(json!({ "source": self.images.len() - 1, "sampler": 0 }));
        Ok(self.textures.len() - 1)
    }

    /// A material whose `extras.toon` is `extras` with `maps` (each written as a
    /// texture, by name) added; returns its index.
    fn material(
        &mut self,
        object: &Object,
        mut extras: Value,
        maps: &[(&str, &Texture2d)],
    ) -> Result<usize, GlbError> {
        let mut indices = serde_json::Map::new();
        for &(name, map) in maps {
            indices.insert(name.to_owned(), json!(self.texture(object, name, map)?));
        }
        extras["maps"] = Value::Object(indices);
        self.materials.push(json!({
            "name": object.name,
            "extras": { "toon": extras },
        }));
        Ok(self.materials.len() - 1)
    }
}

/// Every member of `material`'s uniform block by name, as the bytes the host uploads
/// hold it (kept in its range): a number, or an array for a vector.
fn parameters(material: &Material) -> serde_json::Map<String, Value> {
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
        out.insert(member.name.to_owned(), components(&floats));
    }
    out
}

// The user crate's two programs, which need only toon_core (the workspace tests include
// them the same way), for the tests of an object drawn by a library program.
#[cfg(test)]
#[path = "../../../tests/fixtures/user-crate/src/programs.rs"]
#[allow(dead_code, reason = "the tests use the programs, not every item")]
mod user_programs;

#[cfg(test)]
mod tests {
    use super::user_programs;
    use super::*;
    use crate::program::{OUTLINE_PASS, TOON_PASS};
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
            assert_eq!(toon["program"], json!(toon_program_key(object.effects)));
            // The default scene has one variant, whose passes keep their plain names,
            // the outline drawn first.
            assert_eq!(toon["passes"], json!([OUTLINE_PASS, TOON_PASS]));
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

    /// An object drawn by a library program names that program, its passes in their
    /// declared order, the parameters the scene gives and its maps by the program's
    /// texture names; the root carries the light as the semantics define it.
    #[test]
    fn a_program_object_names_its_program_passes_parameters_and_maps() {
        let library = crate::declare::Library::new()
            .with(user_programs::gooch::program())
            .with(user_programs::anime::program());
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../tests/fixtures/user-crate/scenes");
        let scene = Scene::load_with(&dir.join("anime.toml"), &library).unwrap();
        let bytes = to_glb(&scene, &scene.variants().unwrap()).unwrap();
        let root: Value =
            serde_json::from_slice(&gltf::binary::Glb::from_slice(&bytes).unwrap().json).unwrap();
        let knot = &root["materials"][1]["extras"]["toon"];
        assert_eq!(knot["program"], json!("anime"));
        assert_eq!(knot["passes"], json!(["base", "glaze"]));
        assert_eq!(knot["parameters"]["switch"], json!(0.4f32));
        assert_eq!(
            knot["parameters"]["using"],
            json!(vec![1.0f32, 0.6, 0.3, 0.9])
        );
        assert!(knot["maps"]["matcap"].is_u64(), "{knot}");
        assert!(knot.get("effects").is_none());
        // The sphere gives no parameters: every member takes the manifest's default.
        let sphere = &root["materials"][0]["extras"]["toon"];
        assert_eq!(sphere["parameters"], json!({}));
        assert_ne!(sphere["maps"]["matcap"], knot["maps"]["matcap"]);
        let light = &root["extras"]["toon"]["light"];
        let color: Vec<f32> = serde_json::from_value(light["color"].clone()).unwrap();
        assert_eq!(Vec3::from_slice(&color), scene.light_color);
        let ambient: Vec<f32> = serde_json::from_value(light["ambient"].clone()).unwrap();
        assert_eq!(Vec3::from_slice(&ambient), scene.ambient_color);
        let direction: Vec<f32> = serde_json::from_value(light["direction"].clone()).unwrap();
        assert!((Vec3::from_slice(&direction) - scene.light_direction.normalize()).length() < 1e-6);
    }
}
