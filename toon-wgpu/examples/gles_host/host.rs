//! Drawing any program's GLSL ES 3.00 files, as `toon emit` (or a user crate's `toon
//! emit --program NAME`) wrote them, bound only through their `interface.json`: how
//! the files drop into an OpenGL ES 3 app.
//!
//! The steps an app takes, each in its own module:
//!
//! 1. [`ShaderFiles::load`]: read `interface.json` and each pass's `.vert`/`.frag`
//!    (no GL needed, so a bad folder is reported before any context exists);
//! 2. [`egl::Headless`]: a GLES 3 context (an app already has one);
//! 3. [`program::PassProgram::build`]: check that the host can feed every input the
//!    manifest lists ([`feed`]), compile and link each pass, then bind it as the
//!    manifest says: attribute locations, uniform blocks (per stage) to binding
//!    points, combined samplers to texture units, sampler objects with each
//!    sampler's `state`;
//! 4. [`frame::draw`]: per object, upload each pass's vertex data by semantic, its
//!    uniform blocks from the camera, object and light by semantic and from the
//!    object's parameters by name, and its maps by name (sRGB or linear as each
//!    texture's `color_space` says), draw the passes in their `pipeline.order` with
//!    their culling, depth test, depth writes and blending into a framebuffer object,
//!    with `glsl.front_face`, and read the picture back (reversing the rows when the
//!    files were written without the Y flip).
//!
//! The host knows no program: the same code draws toon's program and a user's, and the
//! light it is given ([`Light`]) is what every `LIGHT_*` and `AMBIENT_COLOR` member
//! receives.

mod egl;
mod feed;
mod frame;
mod program;

use std::collections::BTreeMap;
use std::fmt;
use std::marker::PhantomData;
use std::path::{Path, PathBuf};

use glow::HasContext;
use image::RgbaImage;
use toon_core::bind::Frame;
use toon_core::dsl::Vec3;
use toon_core::export::interface::Interface;
use toon_core::scene::Scene;
use toon_core::sim::program::ProgramObject;

use frame::Drawn;
use program::PassProgram;

/// The light a frame is drawn under: what the host feeds the `LIGHT_DIRECTION`,
/// `LIGHT_COLOR` and `AMBIENT_COLOR` members of any program. An app takes it from its
/// own scene every frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    /// Towards the directional light, world space (normalized when written).
    pub direction: Vec3,
    /// The light's colour times its intensity, linear.
    pub color: Vec3,
    /// The ambient light, linear.
    pub ambient: Vec3,
}

/// Why the host could not draw.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum HostError {
    /// No OpenGL ES 3 context could be made on this machine (no EGL library, no
    /// surfaceless display, no GLES 3): nothing here can run.
    NoGles(String),
    /// The shader folder is missing or incomplete, `interface.json` does not parse or
    /// lists an input this host cannot feed, or a shader does not compile or link.
    Shaders(String),
    /// A GL call failed while drawing.
    Gl(String),
    /// The scene file could not be loaded, the resolution is out of range, or an
    /// object does not give what the program needs (a map, a parameter's value) or is
    /// drawn by another program than the folder's.
    Scene(String),
    /// The picture could not be written.
    Output(String),
}

impl fmt::Display for HostError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            HostError::NoGles(why) => write!(
                f,
                "no OpenGL ES 3 context: {why} (install Mesa's EGL and GLES: \
                 `apt-get install libegl1 libegl-mesa0 libgles2`)"
            ),
            HostError::Shaders(why)
            | HostError::Gl(why)
            | HostError::Scene(why)
            | HostError::Output(why) => f.write_str(why),
        }
    }
}

impl std::error::Error for HostError {}

/// The GLSL ES sources of one pass.
#[derive(Debug, Clone)]
pub struct PassSources {
    /// `P.vert` and its text.
    pub vertex: (PathBuf, String),
    /// `P.frag` and its text.
    pub fragment: (PathBuf, String),
}

/// What `toon emit --out DIR` wrote, as read back from `DIR`.
#[derive(Debug, Clone)]
pub struct ShaderFiles {
    /// The folder.
    pub dir: PathBuf,
    /// `interface.json`, typed.
    pub interface: Interface,
    /// Each pass `interface.json` lists, by name.
    pub passes: BTreeMap<String, PassSources>,
}

impl ShaderFiles {
    /// Reads `dir/interface.json`, then `dir/P.vert` and `dir/P.frag` for each pass `P`
    /// it lists.
    pub fn load(dir: &Path) -> Result<ShaderFiles, HostError> {
        let shaders = |why: String| HostError::Shaders(why);
        if !dir.is_dir() {
            return Err(shaders(format!(
                "the shader folder `{}` does not exist; write it with \
                 `toon emit --out {}` (a program of your own: your crate's \
                 `toon emit --program NAME --out {}`)",
                dir.display(),
                dir.display(),
                dir.display()
            )));
        }
        let read = |name: &str| {
            let path = dir.join(name);
            std::fs::read_to_string(&path)
                .map(|text| (path.clone(), text))
                .map_err(|e| {
                    shaders(format!(
                        "cannot read `{}`: {e}; `toon emit --target glsl-es --out {}` \
                         writes it",
                        path.display(),
                        dir.display()
                    ))
                })
        };
        let (path, json) = read("interface.json")?;
        let interface: Interface = serde_json::from_str(&json)
            .map_err(|e| shaders(format!("`{}` is not a toon manifest: {e}", path.display())))?;
        if interface.schema != toon_core::export::interface::SCHEMA {
            return Err(shaders(format!(
                "`{}` has manifest schema {}, but this host reads schema {}; emit the \
                 shaders again with this version of toon",
                path.display(),
                interface.schema,
                toon_core::export::interface::SCHEMA
            )));
        }
        if interface.passes.is_empty() {
            return Err(shaders(format!(
                "`{}` lists no passes, so there is nothing to draw; emit a program into \
                 the folder",
                path.display()
            )));
        }
        let mut passes = BTreeMap::new();
        for pass in interface.passes.keys() {
            let sources = PassSources {
                vertex: read(&format!("{pass}.vert"))?,
                fragment: read(&format!("{pass}.frag"))?,
            };
            passes.insert(pass.clone(), sources);
        }
        Ok(ShaderFiles {
            dir: dir.to_owned(),
            interface,
            passes,
        })
    }
}

/// A GLES 3 context with every pass of one program compiled, linked and bound.
pub struct Host {
    // Field order is drop order: GL objects go before the context they live in.
    gl: glow::Context,
    /// The passes, in their `pipeline.order`.
    passes: Vec<PassProgram>,
    samplers: feed::SamplerObjects,
    conventions: frame::Conventions,
    dir: PathBuf,
    renderer: String,
    context: egl::Headless,
    /// A GL context is current on one thread only; this keeps `Host` on the thread that
    /// made it (`*const ()` is neither `Send` nor `Sync`).
    _one_thread: PhantomData<*const ()>,
}

impl Host {
    /// Reads the shader folder, opens a context and builds every pass.
    pub fn new(dir: &Path) -> Result<Host, HostError> {
        Host::from_files(&ShaderFiles::load(dir)?)
    }

    /// Opens a context and builds every pass of `files`.
    pub fn from_files(files: &ShaderFiles) -> Result<Host, HostError> {
        let (context, gl) = egl::Headless::new()?;
        // SAFETY: `gl` is current on this thread, and every object made here is
        // deleted on the way out of an error, or in `drop` while it still is current.
        unsafe {
            let version = gl.get_parameter_string(glow::VERSION);
            let renderer = gl.get_parameter_string(glow::RENDERER);
            if !version.starts_with("OpenGL ES 3") {
                return Err(HostError::NoGles(format!(
                    "the context is `{version}`, not OpenGL ES 3"
                )));
            }
            let mut passes: Vec<PassProgram> = Vec::new();
            let built = (|| {
                for (name, pass) in &files.interface.passes {
                    passes.push(PassProgram::build(&gl, name, pass, &files.passes[name])?);
                }
                passes.sort_by_key(|p| p.order);
                let states: Vec<_> = passes
                    .iter()
                    .flat_map(|pass| pass.samplers.iter().copied())
                    .collect();
                let conventions = frame::Conventions::from_manifest(&files.interface.glsl)?;
                let samplers = feed::SamplerObjects::new(&gl, &states)?;
                Ok((conventions, samplers))
            })();
            let (conventions, samplers) = match built {
                Ok(made) => made,
                Err(e) => {
                    for pass in &passes {
                        pass.delete(&gl);
                    }
                    return Err(e);
                }
            };
            Ok(Host {
                passes,
                samplers,
                conventions,
                dir: files.dir.clone(),
                renderer: format!("{renderer}, {version}"),
                context,
                gl,
                _one_thread: PhantomData,
            })
        }
    }

    /// The GL renderer and version, e.g. `llvmpipe (LLVM 15.0.6, 256 bits), OpenGL ES
    /// 3.2 Mesa 23.2.1`.
    pub fn renderer(&self) -> &str {
        &self.renderer
    }

    /// The passes' names, in the order each object draws them.
    pub fn passes(&self) -> Vec<&str> {
        self.passes.iter().map(|p| p.name.as_str()).collect()
    }

    /// Draws `scene` at its resolution under its own light (`[light]`); rows top to
    /// bottom, as the shaders wrote them (display-encoded colour).
    ///
    /// Every object must be drawn by the folder's program: an `[object.program]` object
    /// by a program of the folder's passes, an object with toon's material by toon's
    /// program without options (the halftone anchor, outline width, depth offset and
    /// fade options need a variant's files). The error names the object and what to
    /// emit.
    pub fn render(&self, scene: &Scene) -> Result<RgbaImage, HostError> {
        self.render_scene(scene, None)
    }

    /// [`Host::render`], the camera and objects as the scene has them and lit by `light`
    /// instead of its own: what an app does each frame with the light of its own scene.
    pub fn render_lit(&self, scene: &Scene, light: &Light) -> Result<RgbaImage, HostError> {
        self.render_scene(scene, Some(light))
    }

    fn render_scene(&self, scene: &Scene, light: Option<&Light>) -> Result<RgbaImage, HostError> {
        let held = self.passes();
        let mut sorted = held.clone();
        sorted.sort_unstable();
        let mut objects = Vec::new();
        for object in &scene.objects {
            match &object.program {
                Some(material) => {
                    let program = material.program.name();
                    let mut wanted: Vec<&str> =
                        material.program.passes().iter().map(|p| p.name()).collect();
                    wanted.sort_unstable();
                    if wanted != sorted {
                        return Err(HostError::Scene(format!(
                            "object `{}` is drawn by the program `{program}` (passes: {}), \
                             but `{}` holds the passes {}; emit `{program}` into a folder \
                             and draw the scene from there",
                            object.name,
                            wanted.join(", "),
                            self.dir.display(),
                            held.join(", ")
                        )));
                    }
                }
                None if !object.effects.options().is_empty() => {
                    return Err(HostError::Scene(format!(
                        "object `{}` is drawn with the options `{}`, which the full \
                         program's files this host draws do not hold; leave them out of \
                         its material, or draw it with `toon render`, which builds the \
                         variant",
                        object.name,
                        object.effects.options()
                    )));
                }
                None => {}
            }
            let (parameters, textures) = object.inputs();
            let mut drawn = ProgramObject::new(&object.mesh).placed(object.transform);
            drawn.parameters = parameters;
            drawn.textures = textures;
            objects.push(drawn);
        }
        // The camera and target are the scene's; each object's model matrix replaces
        // the frame's when it is drawn.
        let frame = match scene.objects.first() {
            Some(first) => scene.frame(first),
            None => Frame::looking_at(
                scene.camera.position,
                scene.camera.target,
                scene.camera.fov_y_degrees,
                (scene.width, scene.height),
            ),
        };
        let frame = Frame {
            viewport: (scene.width, scene.height),
            ..frame
        };
        let frame = match light {
            Some(light) => frame.with_lights(light.direction, light.color, light.ambient),
            None => frame,
        };
        let names: Vec<&str> = scene.objects.iter().map(|o| o.name.as_str()).collect();
        self.draw(&frame, scene.background.to_array(), &objects, &names)
    }

    /// Draws `objects` (each with every pass, in order) over a `frame.viewport`-sized
    /// target cleared to `background` (display-encoded RGBA), `frame`'s `model` replaced
    /// by each object's: what the generic renderers of toon draw from the same objects
    /// (`sim::program::ProgramRenderer`, the wgpu `ProgramGpuRenderer`).
    pub fn render_objects(
        &self,
        frame: &Frame,
        background: [f32; 4],
        objects: &[ProgramObject<'_>],
    ) -> Result<RgbaImage, HostError> {
        let names: Vec<String> = (0..objects.len()).map(|i| i.to_string()).collect();
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        self.draw(frame, background, objects, &names)
    }

    fn draw(
        &self,
        frame: &Frame,
        background: [f32; 4],
        objects: &[ProgramObject<'_>],
        names: &[&str],
    ) -> Result<RgbaImage, HostError> {
        let drawn: Vec<Drawn<'_, '_>> = objects
            .iter()
            .zip(names)
            .map(|(object, name)| Drawn { name, object })
            .collect();
        self.context.make_current()?;
        // SAFETY: the context was just made current on this thread, the one that made
        // it: a `Host` never leaves it.
        unsafe {
            let programs = frame::Programs {
                passes: &self.passes,
                samplers: &self.samplers,
                conventions: &self.conventions,
            };
            frame::draw(&self.gl, &programs, frame, background, &drawn)
        }
    }
}

impl Drop for Host {
    fn drop(&mut self) {
        if self.context.make_current().is_err() {
            // The context is gone; so are the objects in it.
            return;
        }
        // SAFETY: the context is current on this thread; it is released after this,
        // when `context` drops.
        unsafe {
            for pass in &self.passes {
                pass.delete(&self.gl);
            }
            self.samplers.delete(&self.gl);
        }
    }
}
