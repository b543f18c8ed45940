//! The scenes the CPU-against-GPU tests draw: the embedded default and every file in
//! `scenes/`, named for messages.

use std::path::Path;
use toon_core::scene::Scene;
use toon_core::sim::{self, SimOptions};

/// The embedded default scene, then each `scenes/*.toml` in file-name order.
pub fn test_scenes() -> Vec<(String, Scene)> {
    let mut all = vec![("embedded default".to_string(), Scene::default_scene())];
    let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes"));
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .expect("scenes/ exists")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    for path in files {
        let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        all.push((name, scene));
    }
    all
}

/// `scene` on the CPU simulator with the whole technique on every core: the reference
/// picture of the agreement tests.
pub fn render_cpu(scene: &Scene) -> image::RgbaImage {
    sim::render(scene, &SimOptions::default())
        .unwrap_or_else(|e| panic!("the simulator renders the scene: {e}"))
}
