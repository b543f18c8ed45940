//! Any declared program, drawn by both generic renderers (`toon_core::sim::program` on
//! the CPU, `toon_wgpu::render::program` on the GPU), agrees at the bar toon's own
//! program is held to (`toon_tests::compare`: at least 99.5 % of pixels within 2/255,
//! at most 0.05 % beyond 32/255): the two user programs of `toon_tests::user_programs`
//! (one with a texture and a sampler, one with a second pass that is not an outline,
//! blended over the first at `less-equal`), and toon's own program through the same
//! generic path, which also agrees with toon's dedicated simulator.

use toon_core::bind::{parameters_of, Frame};
use toon_core::dsl::texture::{ColorSpace, Texture2d};
use toon_core::dsl::{Mat4, Vec3};
use toon_core::mesh::generate::{rounded_box, sphere};
use toon_core::mesh::Mesh;
use toon_core::sim::program::{ProgramObject, ProgramRenderer};
use toon_tests::compare::Agreement;
use toon_tests::user_programs::{anime, gooch};
use toon_wgpu::gpu::test_gpu;
use toon_wgpu::render::program::ProgramGpuRenderer;

const SIZE: (u32, u32) = (160, 120);
const BACKGROUND: [f32; 4] = [0.08, 0.09, 0.12, 1.0];

fn meshes() -> (Mesh, Mesh) {
    (
        sphere(32, 16).expect("a sphere"),
        rounded_box(Vec3::new(1.4, 1.0, 1.0), 0.25, 4).expect("a box"),
    )
}

/// A camera slightly above, looking at both objects.
fn frame() -> Frame {
    let mut frame = Frame::looking_at(Vec3::new(0.4, 1.2, 4.6), Vec3::ZERO, 45.0, SIZE);
    frame.light_direction = Vec3::new(-0.4, 0.8, 0.5);
    frame.light_color = Vec3::new(1.0, 0.95, 0.9);
    frame.ambient_color = Vec3::new(0.15, 0.16, 0.2);
    frame
}

/// An sRGB checker of two tones with a gradient, so that filtering and the decode both
/// show.
fn checker() -> Texture2d {
    Texture2d::from_fn(64, 64, ColorSpace::Srgb, |x, y| {
        let on = ((x / 8) + (y / 8)) % 2 == 0;
        let g = (x * 4) as u8;
        if on {
            [230, g, 120, 255]
        } else {
            [40, 90, 200 - g / 2, 255]
        }
    })
    .expect("a texture")
}

/// A matcap: bright at its upper left, dark at its rim.
fn matcap() -> Texture2d {
    Texture2d::from_fn(64, 64, ColorSpace::Srgb, |x, y| {
        let (u, v) = (x as f32 / 63.0 - 0.4, y as f32 / 63.0 - 0.35);
        let light = (1.0 - (u * u + v * v).sqrt() * 1.4).clamp(0.0, 1.0);
        let c = (light * 255.0) as u8;
        [c, c, c.saturating_add(20), 255]
    })
    .expect("a texture")
}

fn placed<'a>(a: &'a Mesh, b: &'a Mesh) -> [ProgramObject<'a>; 2] {
    [
        ProgramObject::new(a).placed(Mat4::from_translation(Vec3::new(-1.1, 0.0, 0.0))),
        ProgramObject::new(b)
            .placed(Mat4::from_translation(Vec3::new(1.1, 0.0, -0.3)) * Mat4::from_rotation_y(0.6)),
    ]
}

/// Both renderers' frames of `objects`, compared.
fn agree(label: &str, passes: &[toon_core::export::PassModule], objects: &[ProgramObject<'_>]) {
    let cpu = ProgramRenderer::new(passes)
        .unwrap_or_else(|e| panic!("{label}: {e}"))
        .render(&frame(), BACKGROUND, objects)
        .unwrap_or_else(|e| panic!("{label}: CPU: {e}"));
    let Some(gpu) = test_gpu() else { return };
    let gpu_frame = ProgramGpuRenderer::new(&gpu, passes)
        .unwrap_or_else(|e| panic!("{label}: {e}"))
        .render(&frame(), BACKGROUND, objects)
        .unwrap_or_else(|e| panic!("{label}: GPU: {e}"));
    let background = image::Rgba(toon_core::sim::encode_unorm8(BACKGROUND.into()));
    let drawn = cpu.pixels().filter(|p| **p != background).count();
    assert!(
        drawn > (SIZE.0 * SIZE.1 / 10) as usize,
        "{label}: the objects cover only {drawn} pixels"
    );
    let agreement = Agreement::of(&cpu, &gpu_frame);
    // Both frames are kept for a look when the figures move.
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("program_agreement");
    std::fs::create_dir_all(&dir).unwrap();
    cpu.save(dir.join(format!("{label}-cpu.png"))).unwrap();
    gpu_frame
        .save(dir.join(format!("{label}-gpu.png")))
        .unwrap();
    eprintln!("{label}: CPU against GPU: {agreement}");
    assert!(agreement.passes(), "{label}: CPU against GPU: {agreement}");
}

#[test]
fn the_gooch_program_agrees_between_the_cpu_and_the_gpu() {
    let (a, b) = meshes();
    let texture = checker();
    let objects = placed(&a, &b).map(|o| o.texture("texture", &texture));
    let passes = gooch::program().build().unwrap();
    agree("gooch", &passes, &objects);
}

#[test]
fn the_anime_program_and_its_glaze_agree_between_the_cpu_and_the_gpu() {
    let (a, b) = meshes();
    let cap = matcap();
    let [first, second] = placed(&a, &b).map(|o| o.texture("matcap", &cap));
    // The second object with other parameters than the defaults.
    let second = second
        .parameter("vec3", &[0.6, 0.85, 0.7])
        .parameter("switch", &[0.4])
        .parameter("using", &[1.0, 0.6, 0.3, 0.9]);
    let passes = anime::program().build().unwrap();
    agree("anime", &passes, &[first, second]);
}

#[test]
fn toons_program_through_the_generic_path_agrees_with_its_own_simulator_and_the_gpu() {
    let mut scene = toon_core::scene::Scene::default_scene();
    (scene.width, scene.height) = SIZE;
    let passes = toon_core::program::default_program().unwrap();
    let objects: Vec<ProgramObject<'_>> = scene
        .objects
        .iter()
        .map(|o| {
            let mut object = ProgramObject::new(&o.mesh).placed(o.transform);
            object.parameters = parameters_of(&o.material);
            object
                .texture("diffuse_map", &o.maps.diffuse)
                .texture("light_ramp", &o.maps.ramp)
                .texture("emission_map", &o.maps.emission)
                .texture("outline_thickness_map", &o.maps.thickness)
        })
        .collect();
    // `Scene::frame` gives the camera's own matrices, so the `VIEWPROJECTION` the
    // generic path writes is the bits toon's simulator uses.
    let mut frame = scene.frame(&scene.objects[0]);
    frame.viewport = SIZE;
    let background = scene.background.to_array();
    let generic = ProgramRenderer::new(&passes)
        .unwrap()
        .render(&frame, background, &objects)
        .unwrap();
    let own = toon_core::sim::render(&scene, &Default::default()).unwrap();
    let agreement = Agreement::of(&generic, &own);
    eprintln!("toon: generic CPU path against toon's simulator: {agreement}");
    assert!(
        agreement.passes(),
        "generic CPU path against toon's simulator: {agreement}"
    );
    let Some(gpu) = test_gpu() else { return };
    let gpu_frame = ProgramGpuRenderer::new(&gpu, &passes)
        .unwrap()
        .render(&frame, background, &objects)
        .unwrap();
    let agreement = Agreement::of(&generic, &gpu_frame);
    eprintln!("toon: generic CPU path against the GPU: {agreement}");
    assert!(
        agreement.passes(),
        "generic CPU path against the GPU: {agreement}"
    );
}

/// The renderers that keep a scene's programs between frames (`sim::Renderer`,
/// `GpuRenderer`) draw a scene again after another exactly as a fresh one does: what
/// they keep is keyed by the programs, never by a scene's objects or values.
#[test]
fn kept_programs_draw_what_fresh_renderers_draw() {
    use std::path::Path;
    use toon_core::declare::Library;
    use toon_core::scene::Scene;
    use toon_core::sim::{Renderer, SimOptions};

    let library = Library::new().with(gooch::program()).with(anime::program());
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fixtures/user-crate/scenes");
    let load = |name: &str| {
        Scene::load_with(&dir.join(format!("{name}.toml")), &library).expect("the scene loads")
    };
    let (gooch_scene, anime_scene) = (load("gooch"), load("anime"));
    let mut moved = gooch_scene.clone();
    moved.camera.position += Vec3::new(0.6, 0.3, 0.0);
    let options = SimOptions::default();
    let fresh = |scene: &Scene| {
        Renderer::new()
            .render(scene, &options)
            .expect("renders")
            .clone()
            .into_image()
    };
    let mut kept = Renderer::new();
    for scene in [&gooch_scene, &anime_scene, &moved, &gooch_scene] {
        let frame = kept
            .render(scene, &options)
            .expect("renders")
            .clone()
            .into_image();
        assert_eq!(frame, fresh(scene), "the CPU renderer's kept programs");
    }
    let Some(gpu) = test_gpu() else { return };
    let renderer = toon_wgpu::render::GpuRenderer::new(&gpu).expect("the GPU renderer");
    let draw = |renderer: &toon_wgpu::render::GpuRenderer, scene: &Scene| {
        renderer
            .render(scene, &toon_wgpu::render::RenderOptions { outline: true })
            .expect("renders")
            .image
    };
    for scene in [&gooch_scene, &anime_scene, &moved, &gooch_scene] {
        let fresh_renderer = toon_wgpu::render::GpuRenderer::new(&gpu).expect("the GPU renderer");
        assert_eq!(
            draw(&renderer, scene),
            draw(&fresh_renderer, scene),
            "the GPU renderer's kept programs"
        );
    }
}
