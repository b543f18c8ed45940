//! Renders a toon scene file with Bevy, headless, to a PNG, each object drawn by its
//! program through toon-bevy's generic material (toon's own objects by toon's program
//! variant for their effects, `[object.program]` objects by the user programs of
//! `tests/fixtures/user-crate`, `gooch` and `anime`):
//!
//! ```text
//! cargo run --release --manifest-path engines/bevy/Cargo.toml --example render -- \
//!     --scene scenes/default.toml --width 640 --height 360 --out bevy.png \
//!     [--cpu cpu.png] [--then-light X,Y,Z --out2 bevy2.png [--cpu2 cpu2.png]] [--exact]
//! ```
//!
//! The scene is loaded by toon-core (the same TOML `toon render` reads), and its objects
//! bound as the CPU simulator binds them (`sim::program::ScenePrograms`: each object's
//! program passes, parameters by member name and maps by texture name). The camera is a
//! Bevy `Camera3d` at the scene's camera, the light a Bevy `DirectionalLight` with the
//! scene's direction, colour and intensity (`LUX_PER_INTENSITY`), the ambient Bevy's
//! `GlobalAmbientLight`; `--exact` draws from the scene's exact matrices instead
//! (`ExactFrame`). One frame is rendered into an `Rgba8Unorm` image (toon's target: the
//! shader writes display-encoded colour itself), without MSAA, tonemapping or dithering,
//! once every pipeline has compiled, and read back with Bevy's `Screenshot`.
//!
//! `--then-light` moves the Bevy light to a second direction (towards the light) after
//! the first frame, in the same app run, and writes a second frame to `--out2`. `--cpu`
//! and `--cpu2` write the CPU simulator's pictures of the scene under the first and the
//! second light (`toon_core::sim::render`), the references for programs the `toon`
//! binary does not know.

#[path = "../../../tests/fixtures/user-crate/src/programs.rs"]
#[allow(dead_code)]
mod user_programs;

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::Duration;

use bevy::app::{AppExit, ScheduleRunnerPlugin};
use bevy::asset::RenderAssetUsages;
use bevy::camera::RenderTarget;
use bevy::core_pipeline::tonemapping::{DebandDither, Tonemapping};
use bevy::light::GlobalAmbientLight;
use bevy::prelude::*;
use bevy::render::render_resource::{
    Extent3d, PipelineCache, TextureDimension, TextureFormat, TextureUsages,
};
use bevy::render::view::screenshot::{Screenshot, ScreenshotCaptured};
use bevy::render::{Render, RenderApp, RenderPlugin, RenderSystems};
use bevy::window::ExitCondition;
use toon_bevy::{
    image_from_texture, mesh_from_toon, ExactFrame, ProgramMaterial, ProgramMaterial3d,
    ProgramPlugin, ShaderProgram, BRIGHTNESS_PER_AMBIENT, LUX_PER_INTENSITY,
};
use toon_core::declare::Library;
use toon_core::scene::Scene;
use toon_core::sim::program::ScenePrograms;

const USAGE: &str = "usage: render --scene FILE.toml --width W --height H --out FILE.png \
     [--cpu FILE.png] [--then-light X,Y,Z --out2 FILE.png [--cpu2 FILE.png]] [--exact]";

/// Frames in a row with no pipeline left compiling (and, after the light moved, with the
/// new uniforms prepared) before a capture: one to queue the draws, one to specialise,
/// one to draw with every pipeline ready.
const SETTLED_FRAMES: u32 = 3;
/// Frames after which the render gives up (a pipeline that never compiles).
const MAX_FRAMES: u32 = 600;

struct Args {
    scene: PathBuf,
    width: u32,
    height: u32,
    out: PathBuf,
    cpu: Option<PathBuf>,
    then_light: Option<Vec3>,
    out2: Option<PathBuf>,
    cpu2: Option<PathBuf>,
    /// Draw from the scene's exact matrices (`ExactFrame`) instead of Bevy's camera,
    /// transforms and lights.
    exact: bool,
}

fn parse_args() -> Result<Args, String> {
    let (mut scene, mut width, mut height, mut out) = (None, None, None, None);
    let (mut cpu, mut then_light, mut out2, mut cpu2) = (None, None, None, None);
    let mut exact = false;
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
            "--cpu" => cpu = Some(PathBuf::from(value()?)),
            "--out2" => out2 = Some(PathBuf::from(value()?)),
            "--cpu2" => cpu2 = Some(PathBuf::from(value()?)),
            "--then-light" => {
                let v = value()?;
                let parts: Vec<f32> = v
                    .split(',')
                    .map(|p| p.trim().parse::<f32>())
                    .collect::<Result<_, _>>()
                    .map_err(|_| format!("--then-light `{v}` is not three numbers X,Y,Z"))?;
                let [x, y, z] = parts[..] else {
                    return Err(format!("--then-light `{v}` is not three numbers X,Y,Z"));
                };
                let d = Vec3::new(x, y, z);
                if !(d.length() > 1e-6 && d.is_finite()) {
                    return Err(format!("--then-light `{v}` has no direction (length 0)"));
                }
                then_light = Some(d);
            }
            "--exact" => exact = true,
            "-h" | "--help" => return Err(USAGE.to_owned()),
            other => return Err(format!("unknown argument `{other}`\n{USAGE}")),
        }
    }
    let missing = |what: &str| format!("missing {what}\n{USAGE}");
    if then_light.is_some() != out2.is_some() {
        return Err(format!("--then-light and --out2 go together\n{USAGE}"));
    }
    if cpu2.is_some() && then_light.is_none() {
        return Err(format!("--cpu2 needs --then-light\n{USAGE}"));
    }
    if exact && then_light.is_some() {
        return Err(format!(
            "--exact draws from the scene's own light, so --then-light cannot move it\n{USAGE}"
        ));
    }
    Ok(Args {
        scene: scene.ok_or_else(|| missing("--scene"))?,
        width: width.ok_or_else(|| missing("--width"))?,
        height: height.ok_or_else(|| missing("--height"))?,
        out: out.ok_or_else(|| missing("--out"))?,
        cpu,
        then_light,
        out2,
        cpu2,
        exact,
    })
}

/// The scene and how to draw it, shared with the startup system.
#[derive(Resource)]
struct SceneFile {
    scene: Scene,
    exact: bool,
}

/// The Bevy light the second frame moves.
#[derive(Component)]
struct SceneLight;

/// The frames to write, and what happened.
#[derive(Resource, Clone)]
struct Capture {
    /// Each frame's file, and the light direction to move to before it (after the first).
    shots: Vec<(PathBuf, Option<Vec3>)>,
    target: Handle<Image>,
    /// The shot asked for and not yet written.
    requested: Option<usize>,
    frames: u32,
    settled: u32,
    /// How many shots are written.
    written: Arc<AtomicUsize>,
    failed: Arc<AtomicBool>,
}

/// Set by the render world each frame: no pipeline is waiting to compile.
#[derive(Resource, Clone, Default)]
struct PipelinesReady(Arc<AtomicBool>);

/// The library of programs scene files name: the user crate's two.
fn library() -> Library {
    Library::new()
        .with(user_programs::gooch::program())
        .with(user_programs::anime::program())
}

fn v3(v: toon_core::dsl::Vec3) -> Vec3 {
    Vec3::new(v.x, v.y, v.z)
}

/// A linear colour times an intensity as Bevy's (colour, intensity): the colour scaled to
/// a largest channel of 1 and the intensity that largest channel, so the product is the
/// scene's value again (within rounding).
fn split(c: toon_core::dsl::Vec3) -> (Color, f32) {
    let k = c.x.max(c.y).max(c.z);
    if k > 0.0 {
        (Color::linear_rgb(c.x / k, c.y / k, c.z / k), k)
    } else {
        (Color::BLACK, 0.0)
    }
}

/// The rotation whose back (+Z) axis is `towards`: a Bevy light shines along its
/// forward (-Z), so this light shines from `towards`.
fn light_rotation(towards: Vec3) -> Quat {
    Quat::from_rotation_arc(Vec3::Z, towards.normalize())
}

/// The CPU simulator's picture of `scene`, written to `out`.
fn cpu_reference(scene: &Scene, out: &std::path::Path) -> Result<(), String> {
    let image = toon_core::sim::render(scene, &toon_core::sim::SimOptions::default())
        .map_err(|e| e.to_string())?;
    image
        .save(out)
        .map_err(|e| format!("`{}`: {e}", out.display()))?;
    println!("render: wrote {} (CPU simulator)", out.display());
    Ok(())
}

fn main() -> ExitCode {
    let args = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("render: {e}");
            return ExitCode::from(2);
        }
    };
    let scene = match Scene::load_with(&args.scene, &library())
        .and_then(|s| s.with_resolution(args.width, args.height))
    {
        Ok(s) => s,
        Err(e) => {
            eprintln!("render: scene `{}`: {e}", args.scene.display());
            return ExitCode::from(2);
        }
    };
    for out in [
        Some(&args.out),
        args.out2.as_ref(),
        args.cpu.as_ref(),
        args.cpu2.as_ref(),
    ]
    .into_iter()
    .flatten()
    {
        if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
            if !parent.is_dir() {
                eprintln!(
                    "render: `{}`: the folder `{}` does not exist",
                    out.display(),
                    parent.display()
                );
                return ExitCode::from(2);
            }
        }
    }
    let mut references = Vec::new();
    if let Some(cpu) = &args.cpu {
        references.push((scene.clone(), cpu));
    }
    if let (Some(cpu2), Some(light)) = (&args.cpu2, args.then_light) {
        let mut moved = scene.clone();
        moved.light_direction = toon_core::dsl::Vec3::new(light.x, light.y, light.z);
        references.push((moved, cpu2));
    }
    for (scene, out) in references {
        if let Err(e) = cpu_reference(&scene, out) {
            eprintln!("render: the CPU reference: {e}");
            return ExitCode::FAILURE;
        }
    }

    let mut shots = vec![(args.out.clone(), None)];
    if let (Some(out2), Some(light)) = (&args.out2, args.then_light) {
        shots.push((out2.clone(), Some(light)));
    }
    let written = Arc::new(AtomicUsize::new(0));
    let failed = Arc::new(AtomicBool::new(false));
    let expected = shots.len();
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
    .add_plugins(ProgramPlugin)
    .insert_resource(SceneFile {
        scene,
        exact: args.exact,
    })
    .insert_resource(Capture {
        shots,
        target: Handle::default(),
        requested: None,
        frames: 0,
        settled: 0,
        written: written.clone(),
        failed: failed.clone(),
    })
    .insert_resource(ready.clone())
    .add_systems(Startup, build_world)
    .add_systems(Update, capture_when_ready);
    app.sub_app_mut(RenderApp)
        .insert_resource(ready)
        .add_systems(Render, report_pipelines.after(RenderSystems::Render));
    let exit = app.run();
    let done = written.load(Ordering::SeqCst) == expected && !failed.load(Ordering::SeqCst);
    if exit.is_success() && done {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}

fn report_pipelines(cache: Res<PipelineCache>, ready: Res<PipelinesReady>) {
    let none_waiting = cache.waiting_pipelines().next().is_none();
    ready.0.store(none_waiting, Ordering::SeqCst);
}

#[allow(clippy::too_many_arguments)]
fn build_world(
    mut commands: Commands,
    file: Res<SceneFile>,
    mut capture: ResMut<Capture>,
    mut images: ResMut<Assets<Image>>,
    mut meshes: ResMut<Assets<Mesh>>,
    mut materials: ResMut<Assets<ProgramMaterial>>,
    mut exit: MessageWriter<AppExit>,
) {
    let scene = &file.scene;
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
        Transform::from_translation(v3(cam.position)).looking_at(v3(cam.target), v3(cam.up)),
    ));
    // The scene's light as Bevy's: its colour times its intensity is the scene's
    // `LIGHT_COLOR`, at `LUX_PER_INTENSITY` lux per unit of intensity.
    let (color, intensity) = split(scene.light_color);
    commands.spawn((
        SceneLight,
        DirectionalLight {
            color,
            illuminance: intensity * LUX_PER_INTENSITY,
            ..default()
        },
        Transform::from_rotation(light_rotation(v3(scene.light_direction))),
    ));
    let (color, brightness) = split(scene.ambient_color);
    commands.insert_resource(GlobalAmbientLight {
        color,
        brightness: brightness * BRIGHTNESS_PER_AMBIENT,
        ..default()
    });

    // Every object bound as the CPU simulator binds it: its program's passes, its
    // parameters by member name and its maps by texture name.
    let bound = match ScenePrograms::of(scene, Default::default(), true) {
        Ok(b) => b,
        Err(e) => {
            eprintln!("render: the scene's programs: {e}");
            capture.failed.store(true, Ordering::SeqCst);
            exit.write(AppExit::error());
            return;
        }
    };
    let mut programs = Vec::new();
    for (index, passes) in bound.programs.into_iter().enumerate() {
        match ShaderProgram::from_passes(&format!("scene program {index}"), passes) {
            Ok(p) => programs.push(Arc::new(p)),
            Err(e) => {
                eprintln!("render: {e}");
                capture.failed.store(true, Ordering::SeqCst);
                exit.write(AppExit::error());
                return;
            }
        }
    }
    for (object, drawn) in scene.objects.iter().zip(&bound.objects) {
        let mut material = ProgramMaterial::new(&programs[drawn.program]);
        material.parameters = drawn.parameters.clone();
        // `ScenePrograms` hands a toon object all its maps; a variant samples only those
        // of its effects, and a material gives exactly its program's maps.
        let sampled = programs[drawn.program].map_names();
        for (name, texture) in &drawn.textures {
            if sampled.contains(name) {
                material = material.with_map(name, images.add(image_from_texture(texture)));
            }
        }
        let mut entity = commands.spawn((
            Name::new(object.name.clone()),
            Mesh3d(meshes.add(mesh_from_toon(&object.mesh))),
            ProgramMaterial3d(materials.add(material)),
            Transform::from_matrix(Mat4::from_cols_array(&object.transform.to_cols_array())),
        ));
        if file.exact {
            entity.insert(ExactFrame(scene.frame(object)));
        }
    }
}

fn capture_when_ready(
    mut commands: Commands,
    mut capture: ResMut<Capture>,
    ready: Res<PipelinesReady>,
    mut lights: Query<&mut Transform, With<SceneLight>>,
    mut exit: MessageWriter<AppExit>,
) {
    capture.frames += 1;
    if capture.failed.load(Ordering::SeqCst) {
        exit.write(AppExit::error());
        return;
    }
    let written = capture.written.load(Ordering::SeqCst);
    if written == capture.shots.len() {
        exit.write(AppExit::Success);
        return;
    }
    if capture.frames > MAX_FRAMES {
        eprintln!("render: no frame after {MAX_FRAMES} updates (a pipeline never compiled?)");
        exit.write(AppExit::error());
        return;
    }
    match capture.requested {
        Some(shot) if shot >= written => return,
        Some(_) => {
            // The last shot is written: move the light for the next one, then let the
            // new uniforms reach the GPU before it is taken.
            capture.requested = None;
            capture.settled = 0;
            if let Some(towards) = capture.shots[written].1 {
                for mut transform in &mut lights {
                    transform.rotation = light_rotation(towards);
                }
            }
            return;
        }
        None => {}
    }
    if ready.0.load(Ordering::SeqCst) {
        capture.settled += 1;
    } else {
        capture.settled = 0;
    }
    if capture.settled < SETTLED_FRAMES {
        return;
    }
    capture.requested = Some(written);
    let out = capture.shots[written].0.clone();
    let (done, failed) = (capture.written.clone(), capture.failed.clone());
    commands
        .spawn(Screenshot::image(capture.target.clone()))
        .observe(
            move |captured: On<ScreenshotCaptured>| match write_png(&captured.image, &out) {
                Ok(()) => {
                    done.fetch_add(1, Ordering::SeqCst);
                }
                Err(e) => {
                    eprintln!("render: `{}`: {e}", out.display());
                    failed.store(true, Ordering::SeqCst);
                }
            },
        );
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
