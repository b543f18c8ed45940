//! Drawing toon scenes with the GLSL ES 3.00 files of `toon emit`, bound only through
//! their `interface.json`: how the files drop into an OpenGL ES 3 app.
//!
//! The steps an app takes, each in its own module:
//!
//! 1. [`ShaderFiles::load`]: read `interface.json` and each pass's `.vert`/`.frag`
//!    (no GL needed, so a bad folder is reported before any context exists);
//! 2. [`egl::Headless`]: a GLES 3 context (an app already has one);
//! 3. [`program::PassProgram::build`]: compile and link each pass, then bind it as the
//!    manifest says: attribute locations, uniform blocks (per stage) to binding
//!    points, combined samplers to texture units, sampler objects with each
//!    sampler's `state`;
//! 4. [`frame::draw`]: per object, upload the mesh, the four maps (sRGB or linear as
//!    each texture's `color_space` says) and the two uniform blocks, draw the passes
//!    in their `pipeline.order` with their culling and depth writes into a framebuffer
//!    object, with `glsl.front_face`, and read the picture back (reversing the rows
//!    when the files were written without the Y flip).
//!
//! What the manifest cannot say, because it is the app's data, is in [`feed`]: which
//! bytes go to which block, which map to which texture, and where each attribute sits
//! in the vertex buffer.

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
use toon_core::export::interface::Interface;
use toon_core::scene::Scene;

pub use frame::RenderOptions;
use program::PassProgram;

/// The passes a toon frame draws, in the order each object draws them.
pub const PASSES: [&str; 2] = ["outline", "toon"];

/// Why the host could not draw.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum HostError {
    /// No OpenGL ES 3 context could be made on this machine (no EGL library, no
    /// surfaceless display, no GLES 3): nothing here can run.
    NoGles(String),
    /// The shader folder is missing or incomplete, `interface.json` does not parse or
    /// does not fit this host, or a shader does not compile or link.
    Shaders(String),
    /// A GL call failed while drawing.
    Gl(String),
    /// The scene file could not be loaded, or the resolution is out of range.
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
    /// Each of [`PASSES`], by name.
    pub passes: BTreeMap<String, PassSources>,
}

impl ShaderFiles {
    /// Reads `dir/interface.json` and `dir/P.vert`, `dir/P.frag` for each of [`PASSES`].
    pub fn load(dir: &Path) -> Result<ShaderFiles, HostError> {
        let shaders = |why: String| HostError::Shaders(why);
        if !dir.is_dir() {
            return Err(shaders(format!(
                "the shader folder `{}` does not exist; write it with \
                 `toon emit --out {}`",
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
        let mut passes = BTreeMap::new();
        for pass in PASSES {
            if !interface.passes.contains_key(pass) {
                return Err(shaders(format!(
                    "`{}` has no pass `{pass}` (it has: {}); a toon frame draws `outline` \
                     and `toon`",
                    path.display(),
                    interface
                        .passes
                        .keys()
                        .map(String::as_str)
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            }
            let sources = PassSources {
                vertex: read(&format!("{pass}.vert"))?,
                fragment: read(&format!("{pass}.frag"))?,
            };
            passes.insert(pass.to_owned(), sources);
        }
        Ok(ShaderFiles {
            dir: dir.to_owned(),
            interface,
            passes,
        })
    }
}

/// A GLES 3 context with both passes compiled, linked and bound.
pub struct Host {
    // Field order is drop order: GL objects go before the context they live in.
    gl: glow::Context,
    outline: PassProgram,
    toon: PassProgram,
    samplers: feed::SamplerObjects,
    conventions: frame::Conventions,
    renderer: String,
    context: egl::Headless,
    /// A GL context is current on one thread only; this keeps `Host` on the thread that
    /// made it (`*const ()` is neither `Send` nor `Sync`).
    _one_thread: PhantomData<*const ()>,
}

impl Host {
    /// Reads the shader folder, opens a context and builds both passes.
    pub fn new(dir: &Path) -> Result<Host, HostError> {
        Host::from_files(&ShaderFiles::load(dir)?)
    }

    /// Opens a context and builds both passes of `files`.
    pub fn from_files(files: &ShaderFiles) -> Result<Host, HostError> {
        let (context, gl) = egl::Headless::new()?;
        // SAFETY: `gl` is current on this thread, and every object made here is
        // deleted in `drop` while it still is.
        unsafe {
            let version = gl.get_parameter_string(glow::VERSION);
            let renderer = gl.get_parameter_string(glow::RENDERER);
            if !version.starts_with("OpenGL ES 3") {
                return Err(HostError::NoGles(format!(
                    "the context is `{version}`, not OpenGL ES 3"
                )));
            }
            let build = |pass: &str| {
                PassProgram::build(
                    &gl,
                    pass,
                    &files.interface.passes[pass],
                    &files.passes[pass],
                )
            };
            let outline = build("outline")?;
            let toon = match build("toon") {
                Ok(toon) => toon,
                Err(e) => {
                    outline.delete(&gl);
                    return Err(e);
                }
            };
            let states: Vec<_> = [&outline, &toon]
                .iter()
                .flat_map(|pass| pass.samplers.iter().copied())
                .collect();
            let conventions = match frame::Conventions::from_manifest(&files.interface.glsl) {
                Ok(conventions) => conventions,
                Err(e) => {
                    outline.delete(&gl);
                    toon.delete(&gl);
                    return Err(e);
                }
            };
            let samplers = match feed::SamplerObjects::new(&gl, &states) {
                Ok(samplers) => samplers,
                Err(e) => {
                    outline.delete(&gl);
                    toon.delete(&gl);
                    return Err(e);
                }
            };
            Ok(Host {
                outline,
                toon,
                samplers,
                conventions,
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

    /// Draws `scene` at its resolution; rows top to bottom, as the shaders wrote them
    /// (display-encoded colour).
    /// An object drawn with options (`halftone_anchor`, `outline_width`,
    /// `outline_depth_offset`, `outline_fade_width`) is refused: the host draws the
    /// full program's files, which do not hold them.
    pub fn render(&self, scene: &Scene, options: &RenderOptions) -> Result<RgbaImage, HostError> {
        if let Some(object) = scene
            .objects
            .iter()
            .find(|o| !o.effects.options().is_empty())
        {
            return Err(HostError::Scene(format!(
                "object `{}` is drawn with the options `{}`, which the full program's files \
                 this host draws do not hold",
                object.name,
                object.effects.options()
            )));
        }
        self.context.make_current()?;
        // SAFETY: the context was just made current on this thread, the one that made
        // it: a `Host` never leaves it.
        unsafe {
            let programs = frame::Programs {
                outline: &self.outline,
                toon: &self.toon,
                samplers: &self.samplers,
                conventions: &self.conventions,
            };
            frame::draw(&self.gl, &programs, scene, options)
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
            self.outline.delete(&self.gl);
            self.toon.delete(&self.gl);
            self.samplers.delete(&self.gl);
        }
    }
}
