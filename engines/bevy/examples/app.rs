//! A Bevy app that uses toon-bevy as a game would: it reads a toon scene file for its
//! data (meshes, transforms, materials, maps, camera, light) and builds its own world
//! from the public API alone: toon's own program declared per effects set
//! (`toon_core::program::declaration`) as a `ShaderProgram`, each object a
//! `ProgramMaterial` with toon's parameter struct and maps by name, an ordinary
//! `Camera3d` with `Msaa::Off` and a Bevy `DirectionalLight`. Bevy's camera, lights and
//! transforms place and light everything. It renders one frame headless and writes a
//! PNG.
//!
//! ```text
//! cargo run --release --manifest-path engines/bevy/Cargo.toml --example app -- \
//!     --scene scenes/default.toml --width 720 --height 405 --out app.png
//! ```
//!
//! Written apart from the `render` example (which takes every object's program and
//! parameters from the CPU simulator's own scene binding, `ScenePrograms`) to check that
//! a program declared by hand and the public API alone reproduce toon's frame.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, AtomicU8, Ordering};
use std::sync::Arc;
use std::time::Duration;

use bevy::app::{AppExit, ScheduleRunnerPlugin};
use bevy::asset::RenderAssetUsages;
use bevy::camera::RenderTarget;
use bevy::core_pipeline::tonemapping::{DebandDither, Tonemapping};
use bevy::prelude::*;
use bevy::render::render_resource::{
    Extent3d, PipelineCache, TextureDimension, TextureFormat, TextureUsages,
};
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured};
use bevy::render::{Render, RenderApp, RenderPlugin, RenderSystems};
use bevy::window::ExitCondition;
use toon_bevy::{
    image_from_texture, mesh_from_toon, ProgramMaterial, ProgramMaterial3d, ProgramPlugin,
    ShaderProgram, LUX_PER_INTENSITY,
};
use toon_core::program::effects::Effects;
use toon_core::program::numerics::Numerics;
use toon_core::scene::Scene;

const USAGE: &str = "usage: app --scene FILE.toml --width W --height H --out FILE.png";

/// The options, all four required.
struct Options {
    scene: PathBuf,
    width: u32,
    height: u32,
    out: PathBuf,
}

impl Options {
    fn from_args() -> Result<Options, String> {
        let args: Vec<String> = std::env::args().skip(1).collect();
        if args.iter().any(|a| a == "-h" || a == "--help") {
            return Err(USAGE.into());
        }
        if !args.len().is_multiple_of(2) {
            return Err(format!("every option takes one value\n{USAGE}"));
        }
        let (mut scene, mut width, mut height, mut out) = (None, None, None, None);
        for pair in args.chunks(2) {
            let (flag, value) = (pair[0].as_str(), pair[1].clone());
            let pixels = |what: &str| match value.parse::<u32>() {
                Ok(n) if n > 0 => Ok(n),
                _ => Err(format!(
                    "{what} `{value}` is not a positive number of pixels"
                )),
            };
            match flag {
                "--scene" => scene = Some(PathBuf::from(&value)),
                "--width" => width = Some(pixels("--width")?),
                "--height" => height = Some(pixels("--height")?),
                "--out" => out = Some(PathBuf::from(&value)),
                other => return Err(format!("unknown option `{other}`\n{USAGE}")),
            }
        }
        let need = |what: &str| format!("{what} is required\n{USAGE}");
        Ok(Options {
            scene: scene.ok_or_else(|| need("--scene"))?,
            width: width.ok_or_else(|| need("--width"))?,
            height: height.ok_or_else(|| need("--height"))?,
            out: out.ok_or_else(|| need("--out"))?,
        })
    }
}

/// What the startup system builds the world from.
#[derive(Resource)]
struct Level {
    scene: Scene,
    width: u32,
    height: u32,
}

/// The frame being captured: where it goes, and the outcome (0 pending, 1 saved,
/// 2 failed), written by the screenshot observer.
#[derive(Resource)]
struct Frame {
    image: Handle<Image>,
    out: PathBuf,
    updates: u32,
    ready_updates: u32,
    asked: bool,
    outcome: Arc<AtomicU8>,
}

/// True while the render world's pipeline cache has nothing left to compile.
#[derive(Resource, Clone, Default)]
struct Compiled(Arc<AtomicBool>);

fn main() -> ExitCode {
    let options = match Options::from_args() {
        Ok(o) => o,
        Err(e) => {
            eprintln!("app: {e}");
            return ExitCode::from(2);
        }
    };
    let scene = match Scene::load(&options.scene) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("app: `{}`: {e}", options.scene.display());
            return ExitCode::from(2);
        }
    };
    let folder = options.out.parent().filter(|p| !p.as_os_str().is_empty());
    if folder.is_some_and(|f| !f.is_dir()) {
        eprintln!("app: `{}`: no such folder", options.out.display());
        return ExitCode::from(2);
    }

    let outcome = Arc::new(AtomicU8::new(0));
    let compiled = Compiled::default();
    let mut app = App::new();
    app.add_plugins((
        DefaultPlugins
            .set(WindowPlugin {
                primary_window: None,
                exit_condition: ExitCondition::DontExit,
                close_when_requested: false,
                ..default()
            })
            .set(RenderPlugin {
                synchronous_pipeline_compilation: true,
                ..default()
            }),
        ScheduleRunnerPlugin::run_loop(Duration::ZERO),
        ProgramPlugin,
    ))
    .insert_resource(Level {
        scene,
        width: options.width,
        height: options.height,
    })
    .insert_resource(Frame {
        image: Handle::default(),
        out: options.out,
        updates: 0,
        ready_updates: 0,
        asked: false,
        outcome: outcome.clone(),
    })
    .insert_resource(compiled.clone())
    .add_systems(Startup, (spawn_camera, spawn_objects))
    .add_systems(Update, take_screenshot);
    app.sub_app_mut(RenderApp)
        .insert_resource(compiled)
        .add_systems(Render, watch_pipelines.after(RenderSystems::Render));
    let exit = app.run();
    if exit.is_success() && outcome.load(Ordering::SeqCst) == 1 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}

fn v3(v: toon_core::dsl::Vec3) -> Vec3 {
    Vec3::new(v.x, v.y, v.z)
}

/// The camera, drawing into an offscreen `Rgba8Unorm` image: toon's shader writes
/// display-encoded colour itself, so the target must not be sRGB, HDR or tonemapped.
fn spawn_camera(
    mut commands: Commands,
    level: Res<Level>,
    mut frame: ResMut<Frame>,
    mut images: ResMut<Assets<Image>>,
) {
    let mut target = Image::new_fill(
        Extent3d {
            width: level.width,
            height: level.height,
            depth_or_array_layers: 1,
        },
        TextureDimension::D2,
        &[0, 0, 0, 0],
        TextureFormat::Rgba8Unorm,
        RenderAssetUsages::RENDER_WORLD,
    );
    target.texture_descriptor.usage |=
        TextureUsages::RENDER_ATTACHMENT | TextureUsages::COPY_SRC | TextureUsages::TEXTURE_BINDING;
    frame.image = images.add(target);

    let camera = &level.scene.camera;
    let background = level.scene.background;
    let projection = PerspectiveProjection {
        fov: camera.fov_y_degrees.to_radians(),
        aspect_ratio: level.width as f32 / level.height as f32,
        near: camera.near,
        far: camera.far,
        ..default()
    };
    commands.spawn((
        Camera3d::default(),
        Camera {
            // Stored as is in the linear `Rgba8Unorm` target: the file's value.
            clear_color: ClearColorConfig::Custom(Color::linear_rgba(
                background.x,
                background.y,
                background.z,
                background.w,
            )),
            ..default()
        },
        RenderTarget::Image(frame.image.clone().into()),
        Projection::Perspective(projection),
        Msaa::Off,
        Tonemapping::None,
        DebandDither::Disabled,
        Transform::from_translation(v3(camera.position))
            .looking_at(v3(camera.target), v3(camera.up)),
    ));
    // Bevy's own light, shining along its forward (-Z): its back is the direction
    // towards it. toon's program reads only the direction; the colour is toon's
    // default white at intensity 1 (Bevy's default illuminance).
    let towards = v3(level.scene.light_direction).normalize();
    commands.spawn((
        DirectionalLight {
            color: Color::WHITE,
            illuminance: LUX_PER_INTENSITY,
            ..default()
        },
        Transform::from_rotation(Quat::from_rotation_arc(Vec3::Z, towards)),
    ));
}

/// One entity per scene object: its mesh, material and transform.
fn spawn_objects(
    mut commands: Commands,
    level: Res<Level>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut images: ResMut<Assets<Image>>,
    mut materials: ResMut<Assets<ProgramMaterial>>,
) {
    // toon's program, one per effects set the scene uses.
    let mut programs: std::collections::HashMap<Effects, Arc<ShaderProgram>> = Default::default();
    for object in &level.scene.objects {
        let effects = object.effects.normalized();
        let program = match programs.get(&effects) {
            Some(p) => p.clone(),
            None => {
                let declared = toon_core::program::declaration(effects, Numerics::default());
                match ShaderProgram::new(&declared) {
                    Ok(p) => programs.entry(effects).or_insert(Arc::new(p)).clone(),
                    Err(e) => {
                        error!("app: object `{}`: {e}", object.name);
                        continue;
                    }
                }
            }
        };
        let mut material = ProgramMaterial::new(&program).with_parameters(&object.material);
        let maps = &object.maps;
        for (name, texture) in [
            ("diffuse_map", &maps.diffuse),
            ("light_ramp", &maps.ramp),
            ("emission_map", &maps.emission),
            ("outline_thickness_map", &maps.thickness),
        ] {
            // A variant samples only the maps of its effects.
            if program.map_names().iter().any(|m| m == name) {
                material = material.with_map(name, images.add(image_from_texture(texture)));
            }
        }

        let (scale, rotation, translation) =
            Mat4::from_cols_array(&object.transform.to_cols_array())
                .to_scale_rotation_translation();
        commands.spawn((
            Name::new(object.name.clone()),
            Mesh3d(meshes.add(mesh_from_toon(&object.mesh))),
            ProgramMaterial3d(materials.add(material)),
            Transform {
                translation,
                rotation,
                scale,
            },
        ));
    }
}

fn watch_pipelines(cache: Res<PipelineCache>, compiled: Res<Compiled>) {
    let idle = cache.waiting_pipelines().next().is_none();
    compiled.0.store(idle, Ordering::SeqCst);
}

/// Asks for the screenshot once the pipelines have stayed compiled for a few updates,
/// and exits once it is saved (or after too many updates).
fn take_screenshot(
    mut commands: Commands,
    mut frame: ResMut<Frame>,
    compiled: Res<Compiled>,
    mut exit: MessageWriter<AppExit>,
) {
    frame.updates += 1;
    match frame.outcome.load(Ordering::SeqCst) {
        1 => {
            exit.write(AppExit::Success);
            return;
        }
        2 => {
            exit.write(AppExit::error());
            return;
        }
        _ if frame.updates > 600 => {
            eprintln!("app: no frame after 600 updates");
            exit.write(AppExit::error());
            return;
        }
        _ if frame.asked => return,
        _ => {}
    }
    frame.ready_updates = if compiled.0.load(Ordering::SeqCst) {
        frame.ready_updates + 1
    } else {
        0
    };
    if frame.ready_updates < 3 {
        return;
    }
    frame.asked = true;
    let out = frame.out.clone();
    let outcome = frame.outcome.clone();
    commands
        .spawn(Screenshot::image(frame.image.clone()))
        .observe(move |captured: On<ScreenshotCaptured>| {
            let image = &captured.image;
            let saved = image
                .data
                .clone()
                .and_then(|rgba| image::RgbaImage::from_raw(image.width(), image.height(), rgba))
                .ok_or_else(|| "the captured frame is not RGBA8".to_owned())
                .and_then(|rgba| rgba.save(&out).map_err(|e| e.to_string()));
            match saved {
                Ok(()) => {
                    println!("app: wrote {}", out.display());
                    outcome.store(1, Ordering::SeqCst);
                }
                Err(e) => {
                    eprintln!("app: `{}`: {e}", out.display());
                    outcome.store(2, Ordering::SeqCst);
                }
            }
        });
}
