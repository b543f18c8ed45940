use std::path::{Path, PathBuf};

use glam::{Vec3, Vec4Swizzles};

use super::*;
use crate::dsl::ColorSpace;

fn parse(text: &str) -> Result<Scene, SceneError> {
    Scene::from_toml_str(text, "test.toml", Path::new("."))
}

fn err(text: &str) -> String {
    let e = parse(text).expect_err("the scene should be refused");
    let mut out = e.to_string();
    let mut source = std::error::Error::source(&e);
    while let Some(s) = source {
        out += &format!("\n  caused by: {s}");
        source = s.source();
    }
    out
}

const ONE_SPHERE: &str = "[[object]]\nmesh = { kind = \"sphere\" }\n";

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

#[test]
fn the_default_scene_loads_with_three_objects() {
    let scene = Scene::default_scene();
    assert_eq!((scene.width, scene.height), (1280, 720));
    assert_eq!(scene.objects.len(), 3);
    let names: Vec<&str> = scene.objects.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, ["near sphere", "mid torus knot", "far cube"]);
    assert!(
        scene.background.xyz().min_element() > 0.8,
        "a light background"
    );
    assert!((scene.light_direction.length() - 1.0).abs() < 1e-6);
}

#[test]
fn the_default_scene_frames_all_three_objects() {
    let scene = Scene::default_scene();
    let aspect = scene.width as f32 / scene.height as f32;
    let view_proj = scene.camera.view_proj(aspect);
    for object in &scene.objects {
        let outline = object.material.outline_max_offset;
        for v in &object.mesh.vertices {
            // The outline hull's outermost position.
            let p = object
                .transform
                .transform_point3(v.position + v.smooth_normal * outline);
            let clip = view_proj * p.extend(1.0);
            let ndc = clip.xyz() / clip.w;
            assert!(
                clip.w > scene.camera.near,
                "{} behind the camera",
                object.name
            );
            assert!(
                ndc.x.abs() < 0.97 && ndc.y.abs() < 0.95,
                "{} leaves the frame at {ndc}",
                object.name
            );
        }
    }
}

/// The chapter's fade, `smoothstep(max, min, d)`, as `1 - smoothstep(min, max, d)`.
fn fade(material: &Material, d: f32) -> f32 {
    let t = ((d - material.min_fade) / (material.max_fade - material.min_fade)).clamp(0.0, 1.0);
    1.0 - t * t * (3.0 - 2.0 * t)
}

#[test]
fn the_default_objects_sit_near_mid_and_far_in_the_fade() {
    let scene = Scene::default_scene();
    let fades: Vec<f32> = scene
        .objects
        .iter()
        .map(|o| {
            let centre = o.transform.transform_point3(Vec3::ZERO);
            fade(&o.material, centre.distance(scene.camera.position))
        })
        .collect();
    assert!(fades[0] > 0.97, "near: {fades:?}");
    assert!((0.3..0.7).contains(&fades[1]), "middle: {fades:?}");
    assert!(fades[2] < 0.06, "far: {fades:?}");
}

#[test]
fn the_near_sphere_shows_all_three_ramp_bands_and_a_shadow_side() {
    let scene = Scene::default_scene();
    let sphere = &scene.objects[0];
    let normal_matrix = Mat3::from_mat4(sphere.transform).inverse().transpose();
    let mut bands = [0usize; 3];
    let mut dotted = 0;
    for tri in sphere.mesh.vertices.chunks_exact(3) {
        let n = (normal_matrix * tri[0].normal).normalize();
        let centre = sphere.transform.transform_point3(tri[0].position);
        if n.dot(scene.camera.position - centre) <= 0.0 {
            continue; // faces away from the camera
        }
        let ndl = n.dot(scene.light_direction).clamp(0.0, 1.0);
        bands[((ndl * 3.0) as usize).min(2)] += 1;
        if (1.0 - ndl) * sphere.material.ht_scale > sphere.material.ht_cutoff {
            dotted += 1;
        }
    }
    assert!(
        bands.iter().all(|&n| n >= 10),
        "visible faces per band: {bands:?}"
    );
    assert!(dotted >= 50, "{dotted} visible faces with dots");
}

#[test]
fn left_out_sections_take_the_default_scene_values() {
    let scene = parse(ONE_SPHERE).unwrap();
    let default = Scene::default_scene();
    assert_eq!((scene.width, scene.height), (default.width, default.height));
    assert_eq!(scene.background, default.background);
    assert_eq!(scene.camera, default.camera);
    assert_eq!(scene.light_direction, default.light_direction);
    let o = &scene.objects[0];
    assert_eq!(o.name, "object 0");
    assert_eq!(o.material, Material::default());
    assert_eq!(o.transform, Mat4::IDENTITY);
    // The default maps are the default scene's sphere's (but its diffuse squares).
    let sphere = &default.objects[0];
    assert_eq!(o.maps.ramp, sphere.maps.ramp);
    assert_eq!(o.maps.emission, sphere.maps.emission);
    assert_eq!(o.maps.thickness, sphere.maps.thickness);
    assert_eq!(
        o.maps.diffuse,
        default_diffuse_map().generate(ColorSpace::Srgb).unwrap()
    );
    assert_eq!(o.maps.diffuse.color_space(), ColorSpace::Srgb);
    assert_eq!(o.maps.ramp.color_space(), ColorSpace::Linear);
    assert_eq!(o.maps.emission.color_space(), ColorSpace::Srgb);
    assert_eq!(o.maps.thickness.color_space(), ColorSpace::Linear);
    assert_eq!(default.objects[0].material, Material::default());
}

#[test]
fn the_scenes_folder_has_the_default_scene_verbatim() {
    let copy = std::fs::read_to_string(repo().join("scenes/default.toml")).unwrap();
    assert_eq!(
        copy, DEFAULT_SCENE_TOML,
        "scenes/default.toml must equal toon-core/assets/default.toml"
    );
}

#[test]
fn every_scene_in_the_scenes_folder_loads() {
    let mut count = 0;
    let mut entries: Vec<_> = std::fs::read_dir(repo().join("scenes"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    entries.sort();
    for path in entries {
        let scene = Scene::load(&path).unwrap_or_else(|e| panic!("{e}"));
        assert!(!scene.objects.is_empty(), "{}", path.display());
        count += 1;
    }
    assert!(count >= 6, "{count} scenes");
}

#[test]
fn unknown_keys_are_named_with_their_line() {
    let msg = err("[output]\nwidth = 64\nbogus_key = 1\n");
    assert!(msg.contains("bogus_key"), "{msg}");
    assert!(msg.starts_with("test.toml:3:1"), "{msg}");
    assert!(msg.contains("line 3"), "{msg}");

    let msg = err("[[object]]\nmesh = { kind = \"sphere\" }\n[object.material]\nrepeat = 3\n");
    assert!(
        msg.contains("repeat") && msg.starts_with("test.toml:4:"),
        "{msg}"
    );

    let msg = err("[[object]]\nmesh = { kind = \"sphere\", segmnets = 8 }\n");
    assert!(
        msg.contains("segmnets") && msg.starts_with("test.toml:2:"),
        "{msg}"
    );

    let msg = err(
        "[[object]]\nmesh = { kind = \"sphere\" }\n[object.material]\ndiffuse_map = { generate = \"checker\", colour = [1, 1, 1] }\n",
    );
    assert!(
        msg.contains("colour") && msg.starts_with("test.toml:4:"),
        "{msg}"
    );
}

#[test]
fn out_of_range_sizes_are_refused_naming_the_key() {
    let msg = err("[output]\nwidth = 0\n");
    assert!(
        msg.contains("`output.width`") && msg.starts_with("test.toml:2:9"),
        "{msg}"
    );
    let msg = err("[output]\nwidth = 100000\nheight = 100000\n");
    assert!(
        msg.contains("`output.width`") && msg.contains("100000"),
        "{msg}"
    );
    let msg = err("[output]\nwidth = 16384\nheight = 16384\n");
    assert!(
        msg.contains("`output.height`") && msg.contains("pixels"),
        "{msg}"
    );
    let msg = err("[output]\nheight = -3\n");
    assert!(msg.contains("`output.height`"), "{msg}");
    // The largest allowed: 8192 x 8192 = 64 Mi pixels.
    assert!(parse("[output]\nwidth = 8192\nheight = 8192\n").is_ok());
}

#[test]
fn with_resolution_has_the_same_limits() {
    let s = Scene::default_scene().with_resolution(640, 360).unwrap();
    assert_eq!((s.width, s.height), (640, 360));
    let e = Scene::default_scene().with_resolution(0, 10).unwrap_err();
    assert!(e.to_string().contains("`width`"), "{e}");
    let e = Scene::default_scene()
        .with_resolution(100_000, 100_000)
        .unwrap_err();
    assert!(e.to_string().contains("`width`"), "{e}");
    let e = Scene::default_scene()
        .with_resolution(16384, 16384)
        .unwrap_err();
    assert!(e.to_string().contains("pixels"), "{e}");
}

#[test]
fn a_missing_texture_is_named_in_the_error() {
    let msg = err(&format!(
        "{ONE_SPHERE}[object.material]\ndiffuse_map = \"textures/no-such-file.png\"\n"
    ));
    assert!(msg.contains("no-such-file.png"), "{msg}");
    assert!(msg.contains("`object[0].material.diffuse_map`"), "{msg}");
    assert!(msg.starts_with("test.toml:4:15"), "{msg}");
}

#[test]
fn a_corrupt_texture_is_an_error_and_a_real_one_loads() {
    let dir = std::env::temp_dir().join(format!("toon-scene-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("corrupt.png"), b"not a png").unwrap();
    let img = image::RgbaImage::from_fn(4, 2, |x, y| {
        image::Rgba([x as u8 * 60, y as u8 * 200, 7, 255])
    });
    img.save(dir.join("real.png")).unwrap();
    let text = format!("{ONE_SPHERE}[object.material]\ndiffuse_map = \"corrupt.png\"\n");
    let e = Scene::from_toml_str(&text, "t.toml", &dir).unwrap_err();
    assert!(e.to_string().contains("corrupt.png"), "{e}");
    let text = format!(
        "{ONE_SPHERE}[object.material]\ndiffuse_map = \"real.png\"\noutline_thickness_map = \"real.png\"\n"
    );
    let scene = Scene::from_toml_str(&text, "t.toml", &dir).unwrap();
    let maps = &scene.objects[0].maps;
    assert_eq!(maps.diffuse.to_rgba8(), img);
    assert_eq!(maps.diffuse.color_space(), ColorSpace::Srgb);
    assert_eq!(maps.thickness.color_space(), ColorSpace::Linear);
    assert_eq!(maps.thickness.texel(1, 0).x, 60.0 / 255.0);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn every_range_in_the_schema_is_checked() {
    let cases: &[(&str, &str)] = &[
        ("[camera]\nfov_y = 180\n", "camera.fov_y"),
        ("[camera]\nfov_y = 0\n", "camera.fov_y"),
        ("[camera]\nnear = 0\n", "camera.near"),
        ("[camera]\nnear = 1\nfar = 1\n", "camera.far"),
        ("[camera]\nposition = [0, 0, 0]\ntarget = [0, 0, 0]\n", "camera.target"),
        ("[camera]\nposition = [0, 0, 0]\ntarget = [0, 5, 0]\n", "camera.up"),
        ("[light]\ndirection = [0, 0, 0]\n", "light.direction"),
        ("outline_color = [0, 0, 2]\n", "outline_color"),
        ("[output]\nbackground = [0.5, 0.5]\n", "output.background"),
        ("[[object]]\nmesh = { kind = \"blob\" }\n", "object[0].mesh.kind"),
        ("[[object]]\nmesh = { kind = \"sphere\", p = 2 }\n", "object[0].mesh.p"),
        ("[[object]]\nmesh = { kind = \"sphere\", segments = 2 }\n", "object[0].mesh.segments"),
        ("[[object]]\nmesh = { kind = \"sphere\", rings = 5000000000 }\n", "object[0].mesh.rings"),
        ("[[object]]\nmesh = { kind = \"cube\", size = [1, 2, 1] }\n", "object[0].mesh.size"),
        ("[[object]]\nmesh = { kind = \"rounded_box\", size = 1, radius = 0.6 }\n", "object[0].mesh.radius"),
        ("[[object]]\nmesh = { kind = \"torus_knot\", tube = -1 }\n", "object[0].mesh.tube"),
        ("[[object]]\nmesh = { kind = \"gltf\" }\n", "object[0].mesh.path"),
        ("[[object]]\nmesh = { kind = \"cube\" }\nscale = [1, 0, 1]\n", "object[0].scale"),
        ("[[object]]\nmesh = { kind = \"cube\" }\nposition = [1, nan, 1]\n", "object[0].position"),
        (&format!("{ONE_SPHERE}[object.material]\nrepeat_rate = 0\n"), "object[0].material.repeat_rate"),
        (&format!("{ONE_SPHERE}[object.material]\nht_scale = -1\n"), "object[0].material.ht_scale"),
        (&format!("{ONE_SPHERE}[object.material]\nmin_fade = 5\nmax_fade = 4\n"), "object[0].material.max_fade"),
        (&format!("{ONE_SPHERE}[object.material]\noutline_min_offset = 0.5\n"), "object[0].material.outline_max_offset"),
        (&format!("{ONE_SPHERE}[object.material]\nht_color = [0.1, 0.1, 1.5]\n"), "object[0].material.ht_color"),
        (&format!("{ONE_SPHERE}[object.material]\nht_color = [0.1, 0.1, 0.1, 1]\n"), "object[0].material.ht_color"),
        (&format!("{ONE_SPHERE}[object.material]\noutline_color = [-0.1, 0, 0]\n"), "object[0].material.outline_color"),
        (&format!("{ONE_SPHERE}[object.material]\nemission_intensity = -1\n"), "object[0].material.emission_intensity"),
        (&format!("{ONE_SPHERE}[object.material]\nht_pattern_angle = inf\n"), "object[0].material.ht_pattern_angle"),
        (&format!("{ONE_SPHERE}[object.material]\nlight_ramp = {{ generate = \"wave\" }}\n"), "object[0].material.light_ramp.generate"),
        (&format!("{ONE_SPHERE}[object.material]\nlight_ramp = {{ generate = \"ramp3\", cells = [1, 1] }}\n"), "object[0].material.light_ramp.cells"),
        (&format!("{ONE_SPHERE}[object.material]\nlight_ramp = {{ generate = \"ramp3\", steps = [] }}\n"), "object[0].material.light_ramp.steps"),
        (&format!("{ONE_SPHERE}[object.material]\nlight_ramp = {{ generate = \"ramp3\", steps = [0.1, 0.2, 0.3], width = 2 }}\n"), "object[0].material.light_ramp.width"),
        (&format!("{ONE_SPHERE}[object.material]\ndiffuse_map = {{ generate = \"checker\", size = [0, 4] }}\n"), "object[0].material.diffuse_map.size"),
        (&format!("{ONE_SPHERE}[object.material]\ndiffuse_map = {{ generate = \"checker\", size = [100000, 4] }}\n"), "object[0].material.diffuse_map.size"),
        (&format!("{ONE_SPHERE}[object.material]\ndiffuse_map = {{ generate = \"checker\", colors = [[1, 1, 1]] }}\n"), "object[0].material.diffuse_map.colors"),
        (&format!("{ONE_SPHERE}[object.material]\nemission_map = {{ generate = \"stripes\", direction = \"w\" }}\n"), "object[0].material.emission_map.direction"),
        (&format!("{ONE_SPHERE}[object.material]\nemission_map = {{ generate = \"stripes\", duty = 1.5 }}\n"), "object[0].material.emission_map.duty"),
        (&format!("{ONE_SPHERE}[object.material]\nemission_map = \"\"\n"), "object[0].material.emission_map"),
    ];
    for (text, key) in cases {
        let msg = err(text);
        assert!(msg.contains(&format!("`{key}`")), "{key}: {msg}");
        assert!(msg.starts_with("test.toml:"), "{key}: {msg}");
    }
}

#[test]
fn errors_point_at_the_value() {
    let text =
        "[[object]]\nmesh = { kind = \"sphere\" }\n\n[object.material]\n  repeat_rate = -2.0\n";
    let e = parse(text).unwrap_err();
    match &e {
        SceneError::Value { at, key, .. } => {
            assert_eq!((at.line, at.column), (5, 17));
            assert_eq!(key, "object[0].material.repeat_rate");
        }
        other => panic!("{other:?}"),
    }
    // The second object is named by its index.
    let text = format!("{ONE_SPHERE}{ONE_SPHERE}scale = 0\n");
    assert!(err(&text).contains("`object[1].scale`"));
}

#[test]
fn object_keys_become_transform_material_and_maps() {
    let text = r#"
outline_color = [0.5, 0, 0]
[[object]]
name = "a"
mesh = { kind = "rounded_box", size = [2, 1, 1], radius = 0.2, segments = 2 }
position = [1, 2, 3]
rotation = [0, 90, 0]
scale = [2, 2, 2]
[object.material]
ht_pattern_angle = 90
repeat_rate = 40
light_ramp = { generate = "ramp3", steps = [0.1, 0.9], width = 2 }
diffuse_map = { generate = "solid", color = [1, 0, 0] }
[[object]]
mesh = { kind = "torus_knot", p = 3, q = 2, tube_segments = 30, radial_segments = 5 }
[object.material]
outline_color = [0, 0, 1, 1]
"#;
    let scene = parse(text).unwrap();
    let a = &scene.objects[0];
    assert_eq!(a.name, "a");
    let p = a.transform.transform_point3(Vec3::X);
    assert!((p - Vec3::new(1.0, 2.0, 1.0)).length() < 1e-5, "{p}");
    assert!((a.material.ht_pattern_angle - std::f32::consts::FRAC_PI_2).abs() < 1e-6);
    assert_eq!(a.material.repeat_rate, 40.0);
    assert_eq!(a.material.outline_color, Vec4::new(0.5, 0.0, 0.0, 1.0));
    assert_eq!((a.maps.ramp.width(), a.maps.ramp.height()), (2, 1));
    assert_eq!(a.maps.diffuse.texel(0, 0), Vec4::new(1.0, 0.0, 0.0, 1.0));
    assert_eq!(
        scene.objects[1].material.outline_color,
        Vec4::new(0.0, 0.0, 1.0, 1.0)
    );
    assert_eq!(scene.objects[1].mesh.triangle_count(), 30 * 5 * 2);
}

#[test]
fn a_gltf_model_is_loaded_relative_to_the_scene_file() {
    let scene = Scene::load(&repo().join("scenes/gltf-model.toml")).unwrap();
    let model = scene
        .objects
        .iter()
        .find(|o| o.mesh.name.contains(".gltf"))
        .expect("an object from the glTF model");
    assert!(model.mesh.triangle_count() >= 8);
    let msg = err("[[object]]\nmesh = { kind = \"gltf\", path = \"models/none.gltf\" }\n");
    assert!(
        msg.contains("none.gltf") && msg.starts_with("test.toml:2:8"),
        "{msg}"
    );
}

#[test]
fn a_missing_scene_file_is_named() {
    let e = Scene::load(Path::new("/nonexistent/toon/scene.toml")).unwrap_err();
    assert!(
        e.to_string().contains("/nonexistent/toon/scene.toml"),
        "{e}"
    );
}

#[test]
fn syntax_errors_keep_the_toml_readers_position() {
    let msg = err("[output\nwidth = 1\n");
    assert!(msg.starts_with("test.toml:1:"), "{msg}");
    assert!(msg.contains("line 1"), "{msg}");
    let msg = err("[camera]\nfov_y = \"wide\"\n");
    assert!(msg.starts_with("test.toml:2:"), "{msg}");
}

#[test]
fn a_mirroring_scale_reverses_the_winding() {
    let plain = parse("[[object]]\nmesh = { kind = \"cube\" }\n").unwrap();
    let mirrored = parse("[[object]]\nmesh = { kind = \"cube\" }\nscale = [-1, 1, 1]\n").unwrap();
    let (a, b) = (&plain.objects[0].mesh, &mirrored.objects[0].mesh);
    assert_eq!(a.vertices, b.vertices);
    assert_eq!(&a.indices[..3], &[0, 1, 2]);
    assert_eq!(&b.indices[..3], &[0, 2, 1]);
}

/// toon's own program as a library program, the way a crate registers its own.
fn library() -> crate::declare::Library {
    crate::declare::Library::new().with(crate::program::declaration(
        crate::program::effects::Effects::ALL,
        crate::program::numerics::Numerics::default(),
    ))
}

fn parse_with(text: &str) -> Result<Scene, SceneError> {
    Scene::from_toml_str_with(text, "test.toml", Path::new("."), &library())
}

const PROGRAM_MAPS: &str = "maps.diffuse_map = { generate = \"solid\", color = [1.0, 0.5, 0.0] }\n\
    maps.light_ramp = { generate = \"ramp3\", steps = [0.2, 0.55, 1.0] }\n\
    maps.emission_map = { generate = \"solid\", color = [0.0, 0.0, 0.0] }\n\
    maps.outline_thickness_map = { generate = \"solid\", color = [1.0, 1.0, 1.0] }\n";

#[test]
fn an_object_of_a_library_program_takes_its_parameters_and_maps_by_name() {
    let text = format!(
        "[light]\ncolor = [1.0, 0.5, 0.25]\nintensity = 2.0\nambient = [0.1, 0.2, 0.3]\n\
         {ONE_SPHERE}[object.program]\nname = \"toon\"\n\
         parameters = {{ repeat_rate = 40, ht_color = [0.1, 0.2, 0.3] }}\n{PROGRAM_MAPS}"
    );
    let scene = parse_with(&text).unwrap();
    assert_eq!(
        scene.light_color,
        Vec3::new(2.0, 1.0, 0.5),
        "colour times intensity"
    );
    assert_eq!(scene.ambient_color, Vec3::new(0.1, 0.2, 0.3));
    let program = scene.objects[0]
        .program
        .as_ref()
        .expect("drawn by the program");
    assert_eq!(program.program.name(), "toon");
    assert_eq!(program.parameters["repeat_rate"], [40.0]);
    assert_eq!(program.parameters["ht_color"], [0.1, 0.2, 0.3]);
    assert_eq!(program.maps.len(), 4);
    // Each map in the colour space the program declares: the diffuse map sRGB, the
    // ramp linear.
    assert_eq!(program.maps["diffuse_map"].color_space(), ColorSpace::Srgb);
    assert_eq!(program.maps["light_ramp"].color_space(), ColorSpace::Linear);
}

#[test]
fn a_library_program_is_checked_against_its_manifest_at_the_value() {
    let program = |body: &str| format!("{ONE_SPHERE}[object.program]\n{body}");
    let cases = [
        (
            program("name = \"gooch\"\n"),
            vec!["test.toml:4:8", "`gooch`", "the programs are: toon"],
        ),
        (
            program(&format!("name = \"toon\"\nparameters = {{ htcolor = 1.0 }}\n{PROGRAM_MAPS}")),
            vec!["test.toml:5:", "htcolor", "ht_color", "repeat_rate"],
        ),
        (
            program(&format!("name = \"toon\"\nparameters = {{ ht_color = [1.0, 0.5] }}\n{PROGRAM_MAPS}")),
            vec!["test.toml:5:", "2 number(s)", "vec3<f32> of 3"],
        ),
        (
            program("name = \"toon\"\nmaps.diffuse_map = \"albedo.png\"\n"),
            vec!["gives no map for `emission_map`", "light_ramp, outline_thickness_map"],
        ),
        (
            program(&format!("name = \"toon\"\nmaps.albedo = \"a.png\"\n{PROGRAM_MAPS}")),
            vec!["test.toml:5:", "`object[0].program.maps.albedo`", "diffuse_map"],
        ),
        (
            format!("{ONE_SPHERE}[object.material]\nrepeat_rate = 4.0\n[object.program]\nname = \"toon\"\n"),
            vec!["not both"],
        ),
    ];
    for (text, expected) in cases {
        let e = parse_with(&text).expect_err(&text).to_string();
        for word in expected {
            assert!(e.contains(word), "`{word}` missing from `{e}` for:\n{text}");
        }
    }
    // Without a library, the message says how programs are registered.
    let e = parse(&program("name = \"toon\"\n"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("registers its programs"), "{e}");
}

#[test]
fn a_toon_object_gives_every_parameter_and_texture_of_toons_program_by_name() {
    let passes = crate::program::default_program().unwrap();
    let files = crate::export::emit(&passes, &[]).unwrap();
    let manifest: crate::export::Interface =
        serde_json::from_slice(&files.last().unwrap().contents).unwrap();
    let scene = crate::scene::Scene::default_scene();
    let (parameters, textures) = scene.objects[0].inputs();
    crate::bind::check_parameters(manifest.passes.values(), &parameters).unwrap();
    let mut sampled: Vec<&str> = manifest
        .passes
        .values()
        .flat_map(|p| &p.textures)
        .map(|t| t.name.as_str())
        .collect();
    sampled.sort_unstable();
    sampled.dedup();
    let given: Vec<&str> = textures.keys().map(String::as_str).collect();
    assert_eq!(
        given, sampled,
        "every texture the program samples, no other"
    );
    for block in manifest.passes.values().flat_map(|p| &p.uniform_blocks) {
        for member in block.members.iter().filter(|m| m.semantic.is_none()) {
            assert!(parameters.contains_key(&member.name), "{}", member.name);
        }
    }
}
