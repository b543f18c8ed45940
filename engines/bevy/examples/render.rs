//! Renders a toon scene file with Bevy, headless, to a PNG:
//!
//! ```text
//! cargo run --release --manifest-path engines/bevy/Cargo.toml --example render -- \
//!     --scene scenes/default.toml --width 640 --height 360 --out bevy.png
//! ```
//!
//! The scene is loaded by toon-core (the same TOML `toon render` reads); each object
//! becomes a Bevy entity with a `ToonMaterial3d` and the object's exact uniforms
//! (`Scene::uniforms`), so the frame can be compared with `toon render --backend cpu`.
//! One frame is rendered into an `Rgba8Unorm` image (toon's target: the shader writes
//! display-encoded colour itself), without MSAA, tonemapping or dithering, once every
//! pipeline has compiled, and read back with Bevy's `Screenshot`.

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
    mesh_from_toon, ToonLight, ToonMaterial, ToonMaterial3d, ToonPlugin, ToonSceneUniforms,
};
use toon_core::scene::Scene;

const USAGE: &str =
    "usage: render --scene FILE.toml --width W --height H --out FILE.png [--bevy-camera]";

/// Frames in a row with no pipeline left compiling before the capture: one to queue
/// the draws, one to specialise, one to draw with every pipeline ready.
const SETTLED_FRAMES: u32 = 3;
/// Frames after which the render gives up (a pipeline that never compiles).
const MAX_FRAMES: u32 = 600;

struct Args {
    scene: PathBuf,
    width: u32,
    height: u32,
    out: PathBuf,
    /// Draw from Bevy's camera, transforms and `ToonLight` (what a Bevy app does)
    /// instead of the scene's exact `Scene::uniforms`.
    bevy_camera: bool,
}

fn parse_args() -> Result<Args, String> {
    let mut scene = None;
    let mut width = None;
    let mut height = None;
    let mut out = None;
    let mut bevy_camera = false;
    let mut args = std::env::args().skip(1);
    while let Some(flag) = args.next() {
        let mut value = || {
            args.next()
                .ok_or_else(|| format!("{flag} needs a value\n{USAGE}"))
        };
        let size = |v: String, what: &str| {
            v.parse::<u32>()
                .ok()
                .filter(|&n| n > 0)
                .ok_or_else(|| format!("--{what} `{v}` is not a positive whole number of pixels"))
        };
        match flag.as_str() {
            "--scene" => scene = Some(PathBuf::from(value()?)),
            "--width" => width = Some(size(value()?, "width")?),
            "--height" => height = Some(size(value()?, "height")?),
            "--out" => out = Some(PathBuf::from(value()?)),
            "--bevy-camera" => bevy_camera = true,
            "-h" | "--help" => return Err(USAGE.to_owned()),
            other => return Err(format!("unknown argument `{other}`\n{USAGE}")),
        }
    }
    let missing = |what: &str| format!("missing {what}\n{USAGE}");
    Ok(Args {
        scene: scene.ok_or_else(|| missing("--scene"))?,
        width: width.ok_or_else(|| missing("--width"))?,
        height: height.ok_or_else(|| missing("--height"))?,
        out: out.ok_or_else(|| missing("--out"))?,
        bevy_camera,
    })
}

/// The scene, shared with the startup system.
#[derive(Resource)]
struct SceneFile(Scene, bool);

/// Where the frame goes, and what happened: 0 running, 1 written, 2 failed.
#[derive(Resource, Clone)]
struct Capture {
    out: PathBuf,
    target: Handle<Image>,
    requested: bool,
    frames: u32,
    settled: u32,
    state: Arc<AtomicU8>,
}

/// Set by the render world each frame: no pipeline is waiting to compile.
#[derive(Resource, Clone, Default)]
struct PipelinesReady(Arc<AtomicBool>);

fn main() -> ExitCode {
    let args = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("render: {e}");
            return ExitCode::from(2);
        }
    };
    let scene =
        match Scene::load(&args.scene).and_then(|s| s.with_resolution(args.width, args.height)) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("render: scene `{}`: {e}", args.scene.display());
                return ExitCode::from(2);
            }
        };
    if let Some(parent) = args.out.parent().filter(|p| !p.as_os_str().is_empty()) {
        if !parent.is_dir() {
            eprintln!(
                "render: --out `{}`: the folder `{}` does not exist",
                args.out.display(),
                parent.display()
            );
            return ExitCode::from(2);
        }
    }

    let state = Arc::new(AtomicU8::new(0));
    let ready = PipelinesReady::default();
    let mut app = App::new();
    app.add_plugins(
        DefaultPlugins
            .set(WindowPlugin {
                primary_window: None,
                exit_condition: ExitCondition::DontExit,
                close_when_requested: false,
                ..default()
            })
            .set(RenderPlugin {
                // Compile each pipeline in the frame that asks for it: on lavapipe an
                // asynchronous compile only adds frames.
                synchronous_pipeline_compilation: true,
                ..default()
            }),
    )
    .add_plugins(ScheduleRunnerPlugin::run_loop(Duration::ZERO))
    .add_plugins(ToonPlugin)
    .insert_resource(ToonLight {
        direction: Vec3::new(
            scene.light_direction.x,
            scene.light_direction.y,
            scene.light_direction.z,
        ),
    })
    .insert_resource(SceneFile(scene, args.bevy_camera))
    .insert_resource(Capture {
        out: args.out.clone(),
        target: Handle::default(),
        requested: false,
        frames: 0,
        settled: 0,
        state: state.clone(),
    })
    .insert_resource(ready.clone())
    .add_systems(Startup, build_world)
    .add_systems(Update, capture_when_ready);
    app.sub_app_mut(RenderApp)
        .insert_resource(ready)
        .add_systems(Render, report_pipelines.after(RenderSystems::Render));
    let exit = app.run();
    match (exit, state.load(Ordering::SeqCst)) {
        (AppExit::Success, 1) => ExitCode::SUCCESS,
        _ => ExitCode::FAILURE,
    }
}

fn report_pipelines(cache: Res<PipelineCache>, ready: Res<PipelinesReady>) {
    let none_waiting = cache.waiting_pipelines().next().is_none();
    ready.0.store(none_waiting, Ordering::SeqCst);
}

fn build_world(
    mut commands: Commands,
    scene: Res<SceneFile>,
    mut capture: ResMut<Capture>,
    mut images: ResMut<Assets<Image>>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut toon_materials: ResMut<Assets<ToonMaterial>>,
) {
    let (scene, bevy_camera) = (&scene.0, scene.1);
    let size = Extent3d {
        width: scene.width,
        height: scene.height,
        depth_or_array_layers: 1,
    };
    // toon's target: `Rgba8Unorm`, display-encoded by the shader's own gamma.
    let mut target = Image::new_fill(
        size,
        TextureDimension::D2,
        &[0; 4],
        TextureFormat::Rgba8Unorm,
        RenderAssetUsages::RENDER_WORLD,
    );
    target.texture_descriptor.usage =
        TextureUsages::RENDER_ATTACHMENT | TextureUsages::COPY_SRC | TextureUsages::TEXTURE_BINDING;
    let target = images.add(target);
    capture.target = target.clone();

    let cam = &scene.camera;
    let v = |v: toon_core::dsl::Vec3| Vec3::new(v.x, v.y, v.z);
    let bg = scene.background;
    commands.spawn((
        Camera3d::default(),
        Camera {
            // The background is the pixel value itself; the main texture is the
            // `Rgba8Unorm` target, so a linear clear colour is stored unchanged.
            clear_color: ClearColorConfig::Custom(Color::LinearRgba(LinearRgba::new(
                bg.x, bg.y, bg.z, bg.w,
            ))),
            ..default()
        },
        RenderTarget::Image(target.into()),
        Msaa::Off,
        Tonemapping::None,
        DebandDither::Disabled,
        Projection::Perspective(PerspectiveProjection {
            fov: cam.fov_y_degrees.to_radians(),
            aspect_ratio: scene.width as f32 / scene.height as f32,
            near: cam.near,
            far: cam.far,
            ..default()
        }),
        Transform::from_translation(v(cam.position)).looking_at(v(cam.target), v(cam.up)),
    ));

    for object in &scene.objects {
        let mesh = meshes.add(mesh_from_toon(&object.mesh));
        let material = toon_materials.add(ToonMaterial::from_object(object, &mut images));
        let mut entity = commands.spawn((
            Name::new(object.name.clone()),
            Mesh3d(mesh),
            ToonMaterial3d(material),
            Transform::from_matrix(Mat4::from_cols_array(&object.transform.to_cols_array())),
        ));
        if !bevy_camera {
            entity.insert(ToonSceneUniforms(scene.uniforms(object)));
        }
    }
}

fn capture_when_ready(
    mut commands: Commands,
    mut capture: ResMut<Capture>,
    ready: Res<PipelinesReady>,
    mut exit: MessageWriter<AppExit>,
) {
    capture.frames += 1;
    match capture.state.load(Ordering::SeqCst) {
        1 => {
            exit.write(AppExit::Success);
            return;
        }
        2 => {
            exit.write(AppExit::error());
            return;
        }
        _ => {}
    }
    if capture.frames > MAX_FRAMES {
        eprintln!("render: no frame after {MAX_FRAMES} updates (a pipeline never compiled?)");
        exit.write(AppExit::error());
        return;
    }
    if capture.requested {
        return;
    }
    if ready.0.load(Ordering::SeqCst) {
        capture.settled += 1;
    } else {
        capture.settled = 0;
    }
    if capture.settled < SETTLED_FRAMES {
        return;
    }
    capture.requested = true;
    let (out, state) = (capture.out.clone(), capture.state.clone());
    commands
        .spawn(Screenshot::image(capture.target.clone()))
        .observe(move |captured: On<ScreenshotCaptured>| {
            let result = write_png(&captured.image, &out);
            if let Err(e) = &result {
                eprintln!("render: --out `{}`: {e}", out.display());
            }
            state.store(if result.is_ok() { 1 } else { 2 }, Ordering::SeqCst);
        });
}

fn write_png(image: &Image, out: &std::path::Path) -> Result<(), String> {
    let (w, h) = (image.width(), image.height());
    let data = image
        .data
        .clone()
        .ok_or_else(|| "the captured frame has no data".to_owned())?;
    let rgba = image::RgbaImage::from_raw(w, h, data)
        .ok_or_else(|| format!("the captured frame is not {w}x{h} RGBA8"))?;
    rgba.save(out).map_err(|e| e.to_string())?;
    println!("render: wrote {} ({w}x{h})", out.display());
    Ok(())
}
