//! The renderer's promise: the CPU simulator and wgpu (lavapipe here, a real GPU
//! elsewhere) draw the same picture from one scene, within stated tolerances, on the
//! default scene and every test scene in `scenes/`, at 640x360 and 1280x720.

use std::path::Path;
use toon_core::scene::Scene;
use toon_tests::compare::Agreement;
use toon_tests::scenes::render_cpu;
use toon_wgpu::gpu::test_gpu;
use toon_wgpu::render::{GpuRenderer, RenderOptions};

/// Writes a binary glTF (`.glb`) of an octahedron with UVs, and a scene that draws it
/// twice, into `dir`; returns the scene's path. The model is made here, not shipped, so
/// the test covers what a user's exporter hands the loader.
fn write_glb_scene(dir: &Path) -> std::path::PathBuf {
    let positions: [[f32; 3]; 6] = [
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
    ];
    let uvs: [[f32; 2]; 6] = [
        [0.0, 0.5],
        [0.5, 0.5],
        [0.25, 0.0],
        [0.25, 1.0],
        [0.75, 0.25],
        [0.75, 0.75],
    ];
    // Counter-clockwise seen from outside.
    let indices: [u16; 24] = [
        0, 2, 4, 4, 2, 1, 1, 2, 5, 5, 2, 0, 4, 3, 0, 1, 3, 4, 5, 3, 1, 0, 3, 5,
    ];
    let mut bin = Vec::new();
    for p in positions {
        for c in p {
            bin.extend_from_slice(&c.to_le_bytes());
        }
    }
    let uv_offset = bin.len();
    for uv in uvs {
        for c in uv {
            bin.extend_from_slice(&c.to_le_bytes());
        }
    }
    let index_offset = bin.len();
    for i in indices {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let json = serde_json::json!({
        "asset": {"version": "2.0", "generator": "toon agreement test"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "rotation": [0.0, 0.3826834, 0.0, 0.9238795]}],
        "meshes": [{"name": "Octahedron", "primitives": [{
            "attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2, "mode": 4}]}],
        "buffers": [{"byteLength": bin.len()}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": uv_offset},
            {"buffer": 0, "byteOffset": uv_offset, "byteLength": index_offset - uv_offset},
            {"buffer": 0, "byteOffset": index_offset, "byteLength": indices.len() * 2}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 6, "type": "VEC3",
             "min": [-1.0, -1.0, -1.0], "max": [1.0, 1.0, 1.0]},
            {"bufferView": 1, "componentType": 5126, "count": 6, "type": "VEC2"},
            {"bufferView": 2, "componentType": 5123, "count": indices.len(), "type": "SCALAR"}
        ]
    });
    let mut json = serde_json::to_vec(&json).expect("json");
    while !json.len().is_multiple_of(4) {
        json.push(b' ');
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut glb = Vec::with_capacity(total);
    glb.extend_from_slice(b"glTF");
    glb.extend_from_slice(&2u32.to_le_bytes());
    glb.extend_from_slice(&(total as u32).to_le_bytes());
    glb.extend_from_slice(&(json.len() as u32).to_le_bytes());
    glb.extend_from_slice(b"JSON");
    glb.extend_from_slice(&json);
    glb.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    glb.extend_from_slice(b"BIN\0");
    glb.extend_from_slice(&bin);
    std::fs::write(dir.join("octahedron.glb"), glb).expect("write glb");
    let scene = r#"
[camera]
position = [0.0, 1.0, 5.0]
target = [0.0, 0.0, 0.0]
fov_y = 45.0

[light]
direction = [0.6, 0.7, 0.4]

[[object]]
name = "octahedron, near"
mesh = { kind = "gltf", path = "octahedron.glb" }
position = [-1.1, 0.0, 0.0]

[[object]]
name = "octahedron, farther"
mesh = { kind = "gltf", path = "octahedron.glb" }
position = [1.4, 0.2, -3.0]
rotation = [20.0, 0.0, 10.0]

[object.material]
repeat_rate = 40.0
outline_max_offset = 0.08
outline_scale = 0.08
"#;
    let path = dir.join("glb-model.toml");
    std::fs::write(&path, scene).expect("write scene");
    path
}

fn scenes() -> Vec<(String, Scene)> {
    let mut all = toon_tests::scenes::test_scenes();
    let dir = std::env::temp_dir().join(format!("toon-agreement-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let glb = write_glb_scene(&dir);
    let scene = Scene::load(&glb).unwrap_or_else(|e| panic!("{}: {e}", glb.display()));
    assert_eq!(scene.objects.len(), 2);
    all.push(("glb written by this test".to_string(), scene));
    assert!(
        all.len() >= 7,
        "the default scene and at least five test scenes"
    );
    all
}

#[test]
fn cpu_simulator_and_gpu_agree_on_every_test_scene() {
    let Some(gpu) = test_gpu() else { return };
    let renderer = GpuRenderer::new(&gpu).expect("renderer");
    let mut failures = Vec::new();
    for (name, scene) in scenes() {
        for (width, height) in [(640, 360), (1280, 720)] {
            let scene = scene
                .clone()
                .with_resolution(width, height)
                .expect("resolution");
            let cpu = render_cpu(&scene);
            let gpu_image = renderer
                .render(&scene, &RenderOptions { outline: true })
                .expect("gpu")
                .image;
            let agreement = Agreement::of(&cpu, &gpu_image);
            println!("{name} {width}x{height}: {agreement}");
            // The tolerances and their sources: toon_tests::compare.
            if !agreement.passes() {
                failures.push(format!("{name} {width}x{height}"));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "disagreement beyond tolerance: {failures:?}"
    );
}
