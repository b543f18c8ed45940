use toon_core::dsl::{ColorSpace, Mat4, Texture2d, Vec2, Vec3, Vec4};
use toon_core::mesh::Mesh;
use toon_core::program::interface::{Material, ToonVertex};
use toon_core::scene::{Camera, Maps, Object, Scene};

use super::*;
use crate::gpu::test_gpu;

const BACKGROUND: [u8; 4] = [51, 102, 153, 255];

/// A unit cube around the origin: per-face normals, corner directions as the averaged
/// normals, counter-clockwise seen from outside.
fn cube() -> Mesh {
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    let axes = [Vec3::X, Vec3::Y, Vec3::Z];
    for axis in 0..3 {
        for sign in [1.0f32, -1.0] {
            let n = axes[axis] * sign;
            let u = axes[(axis + 1) % 3];
            let v = axes[(axis + 2) % 3] * sign;
            let base = vertices.len() as u32;
            for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                let p = (n + u * a + v * b) * 0.5;
                vertices.push(ToonVertex {
                    position: p,
                    normal: n,
                    uv: Vec2::new((a + 1.0) / 2.0, (b + 1.0) / 2.0),
                    smooth_normal: p.normalize(),
                });
            }
            indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
        }
    }
    Mesh {
        name: "cube".into(),
        vertices,
        indices,
    }
}

fn maps() -> Maps {
    let solid = |rgba: [u8; 4], space| Texture2d::from_fn(1, 1, space, |_, _| rgba).unwrap();
    Maps {
        diffuse: solid([200, 160, 120, 255], ColorSpace::Srgb),
        ramp: Texture2d::from_fn(4, 1, ColorSpace::Linear, |x, _| {
            let v = [40, 110, 190, 255][x as usize];
            [v, v, v, 255]
        })
        .unwrap(),
        emission: solid([0, 0, 0, 255], ColorSpace::Srgb),
        thickness: solid([255, 255, 255, 255], ColorSpace::Linear),
    }
}

fn scene(width: u32, height: u32) -> Scene {
    let material = Material {
        outline_color: Vec4::new(1.0, 0.0, 0.0, 1.0),
        outline_scale: 0.1,
        outline_min_offset: 0.05,
        outline_max_offset: 0.1,
        ..Material::default()
    };
    Scene {
        width,
        height,
        background: Vec4::new(0.2, 0.4, 0.6, 1.0),
        camera: Camera {
            position: Vec3::new(2.0, 1.5, 3.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y_degrees: 40.0,
            near: 0.1,
            far: 50.0,
            jitter: toon_core::dsl::Vec2::ZERO,
        },
        light_direction: Vec3::new(0.4, 1.0, 0.6),
        light_color: Vec3::ONE,
        ambient_color: Vec3::ZERO,
        objects: vec![Object {
            name: "cube".into(),
            mesh: cube(),
            transform: Mat4::IDENTITY,
            material,
            maps: maps(),
            effects: toon_core::program::effects::Effects::ALL,
            program: None,
        }],
    }
}

fn count(image: &RgbaImage, rgba: [u8; 4]) -> usize {
    image.pixels().filter(|p| p.0 == rgba).count()
}

#[test]
fn the_cube_is_drawn_with_its_outline_over_the_background() {
    let Some(gpu) = test_gpu() else { return };
    let renderer = GpuRenderer::new(&gpu).unwrap();
    let scene = scene(96, 64);
    let full = renderer.render(&scene, &RenderOptions::default()).unwrap();
    assert_eq!(full.image.dimensions(), (96, 64));
    assert_eq!(full.image.get_pixel(0, 0).0, BACKGROUND);
    assert_ne!(
        full.image.get_pixel(48, 32).0,
        BACKGROUND,
        "the cube covers the centre"
    );
    let red = [255, 0, 0, 255];
    let outlined = count(&full.image, red);
    assert!(outlined > 20, "{outlined} outline pixels");

    let bare = renderer
        .render(&scene, &RenderOptions { outline: false })
        .unwrap();
    assert_eq!(count(&bare.image, red), 0);
    // The outline only adds pixels around the silhouette: the cube itself is the same.
    let background = count(&bare.image, BACKGROUND);
    assert_eq!(count(&full.image, BACKGROUND) + outlined, background);
}

#[test]
fn a_second_frame_reuses_the_uploads_and_repeats_the_first() {
    let Some(gpu) = test_gpu() else { return };
    let renderer = GpuRenderer::new(&gpu).unwrap();
    let mut scene = scene(40, 30);
    let first = renderer.render(&scene, &RenderOptions::default()).unwrap();
    let bind_group = |r: &GpuRenderer| r.cache.lock().unwrap().objects[0].bind_group.clone();
    let before = bind_group(&renderer);
    let second = renderer.render(&scene, &RenderOptions::default()).unwrap();
    assert_eq!(first.image, second.image);
    assert!(
        before == bind_group(&renderer),
        "nothing was uploaded again"
    );

    // A changed map is uploaded again, and a moved camera needs only new uniforms.
    scene.objects[0].maps.ramp =
        Texture2d::from_fn(1, 1, ColorSpace::Linear, |_, _| [255, 255, 255, 255]).unwrap();
    let brighter = renderer.render(&scene, &RenderOptions::default()).unwrap();
    assert!(before != bind_group(&renderer));
    assert_ne!(brighter.image, first.image);
    let after_upload = bind_group(&renderer);
    scene.camera.position = Vec3::new(-2.0, 1.0, 3.0);
    let moved = renderer.render(&scene, &RenderOptions::default()).unwrap();
    assert!(after_upload == bind_group(&renderer));
    assert_ne!(moved.image, brighter.image);

    // Another size gets another target; the image has that size.
    let small = renderer
        .render(
            &Scene {
                width: 17,
                height: 9,
                ..scene
            },
            &RenderOptions::default(),
        )
        .unwrap();
    assert_eq!(small.image.dimensions(), (17, 9));
}

#[test]
fn sizes_the_device_cannot_hold_are_refused_before_allocating() {
    let Some(gpu) = test_gpu() else { return };
    let renderer = GpuRenderer::new(&gpu).unwrap();
    for (w, h) in [(0, 10), (10, 0), (100_000, 100_000)] {
        let err = renderer
            .render(&scene(w, h), &RenderOptions::default())
            .unwrap_err();
        assert!(matches!(err, GpuError::InvalidDraw(_)), "{err:?}");
        assert!(err.to_string().contains(&format!("{w}x{h}")), "{err}");
    }
    // The renderer still works afterwards.
    renderer
        .render(&scene(8, 8), &RenderOptions::default())
        .unwrap();
}

#[test]
fn another_fragment_entry_of_the_same_interface_can_replace_the_toon_pass() {
    let Some(gpu) = test_gpu() else { return };
    let module = toon_core::program::toon_module().unwrap();
    let renderer = GpuRenderer::with_toon_module(&gpu, module.clone(), "toon_fs").unwrap();
    let default = GpuRenderer::new(&gpu).unwrap();
    let scene = scene(32, 24);
    assert_eq!(
        renderer
            .render(&scene, &RenderOptions::default())
            .unwrap()
            .image,
        default
            .render(&scene, &RenderOptions::default())
            .unwrap()
            .image
    );

    // Without its own vertex stage the module gets the default toon pass's.
    let mut fragment_only = module.clone();
    fragment_only
        .entry_points
        .retain(|ep| ep.stage == naga::ShaderStage::Fragment);
    let renderer = GpuRenderer::with_toon_module(&gpu, fragment_only, "toon_fs").unwrap();
    assert_eq!(
        renderer
            .render(&scene, &RenderOptions::default())
            .unwrap()
            .image,
        default
            .render(&scene, &RenderOptions::default())
            .unwrap()
            .image
    );

    let err = GpuRenderer::with_toon_module(&gpu, module, "stage_nope").unwrap_err();
    assert!(
        matches!(&err, GpuError::MissingEntryPoint { name, .. } if name == "stage_nope"),
        "{err:?}"
    );
}

#[test]
fn an_index_past_the_vertices_is_an_error_naming_the_object() {
    let Some(gpu) = test_gpu() else { return };
    let renderer = GpuRenderer::new(&gpu).unwrap();
    let mut scene = scene(8, 8);
    scene.objects[0].mesh.indices[4] = 999;
    let err = renderer
        .render(&scene, &RenderOptions::default())
        .unwrap_err();
    assert!(err.to_string().contains("`cube`"), "{err}");
    assert!(err.to_string().contains("999"), "{err}");
}
