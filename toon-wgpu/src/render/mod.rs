//! Whole scenes on the GPU: both passes of the program, every object, one frame.
//!
//! [`GpuRenderer`] builds the outline and toon pipelines once, from the naga IR of
//! `toon_core::program` or from the files `toon emit` wrote ([`ShaderSet`]), and draws
//! a [`Scene`] the way the CPU simulator does: one render pass cleared to the scene's
//! background and a depth of 1.0, then for each object in scene order its outline
//! (front faces culled, depth tested, not written) and its toon pass (back faces
//! culled, depth tested and written), into an `Rgba8Unorm` target, since the toon pass
//! writes display-encoded colour itself.
//!
//! The data flow is the file layout: `shaders.rs` (where the shaders come from) →
//! `pipelines.rs` (the layout and both pipelines) → `upload.rs` (each object's buffers,
//! maps and bind group) → one frame here.
//!
//! Meshes and textures stay on the GPU between frames: rendering the same scene again
//! (a benchmark's frames) only rewrites the two small uniform blocks of each object.

pub mod figure;
pub mod font;
mod pipelines;
pub mod program;
mod shaders;
mod upload;

use std::collections::HashMap;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use image::RgbaImage;
use toon_core::naga;
use toon_core::program::effects::Effects;
use toon_core::program::numerics::Numerics;
use toon_core::program::stages::Stage;
use toon_core::scene::{Object, Scene};

use crate::gpu::offscreen::{padded_row_bytes, ErrorScope, Target};
use crate::gpu::{Gpu, GpuError};

use pipelines::{Pipelines, VariantPipelines};
use upload::ObjectResources;

pub use shaders::{ShaderFileError, ShaderFormat, ShaderSet, INTERFACE_FILE};

/// The colour target's format: the toon pass writes display-encoded colour, so the
/// target stores it as it is.
pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// The toon pass's vertex entry point.
pub const TOON_VERTEX_ENTRY: &str = toon_core::program::toon::toon_vs::NAME;
/// The toon pass's fragment entry point.
pub const TOON_FRAGMENT_ENTRY: &str = toon_core::program::toon::toon_fs::NAME;
/// The outline pass's vertex entry point.
pub const OUTLINE_VERTEX_ENTRY: &str = toon_core::program::outline::outline_vs::NAME;
/// The outline pass's fragment entry point.
pub const OUTLINE_FRAGMENT_ENTRY: &str = toon_core::program::outline::outline_fs::NAME;

/// What to draw of each object.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderOptions {
    /// Whether each object's outline pass is drawn before its toon pass.
    pub outline: bool,
}

impl Default for RenderOptions {
    /// The full look: outline on.
    fn default() -> Self {
        RenderOptions { outline: true }
    }
}

/// One rendered frame.
#[derive(Clone, Debug)]
pub struct Frame {
    /// The target, rows top to bottom, as the shaders wrote it (display-encoded).
    pub image: RgbaImage,
    /// Wall time from queue submit until the read-back buffer was mapped: the GPU's
    /// work and the copy, without uploads or pipeline creation.
    pub gpu_time: Duration,
}

/// The two passes' pipelines on one device, and the GPU copies of the scene last drawn.
pub struct GpuRenderer {
    gpu: Gpu,
    pipelines: Pipelines,
    programs: Programs,
    /// The numeric choices the IR's variants are built with.
    numerics: Numerics,
    cache: Mutex<Cache>,
    /// The programs and pipelines of scenes with `[object.program]` objects, built once.
    programs_of_scenes: Mutex<program::SceneGpuRenderer>,
}

/// Which toon pipeline draws each object.
enum Programs {
    /// Built from `toon_core::program`'s IR: each object's material picks its variant
    /// (`Object::effects`), built when first needed and kept.
    Variants(Mutex<HashMap<Effects, Arc<VariantPipelines>>>),
    /// Emitted files of the full program: every object is drawn with it, which gives
    /// the variant's picture only where the variant's effects are those the material's
    /// parameters can show; an object whose `effects` list turns off more is refused.
    Files,
    /// One fixed fragment program for every object (the technique's stages).
    Fixed,
}

/// What stays on the GPU between frames.
#[derive(Default)]
struct Cache {
    /// The colour and depth targets and the read-back buffer, for the last size drawn.
    target: Option<Target>,
    /// Each object's buffers, textures and bind group, by position in the scene.
    objects: Vec<ObjectResources>,
}

impl std::fmt::Debug for GpuRenderer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GpuRenderer")
            .field("adapter", &self.gpu.adapter_info().name)
            .field("toon_fragment_entry", &self.pipelines.toon_fragment_entry)
            .finish_non_exhaustive()
    }
}

impl GpuRenderer {
    /// The default program: `toon_core::program`'s outline and toon passes, from their
    /// naga IR ([`ShaderSet::Ir`]).
    pub fn new(gpu: &Gpu) -> Result<GpuRenderer, GpuError> {
        GpuRenderer::from_shaders(gpu, &ShaderSet::Ir)
    }

    /// The default program from `shaders`: the IR, or the emitted WGSL or SPIR-V files
    /// (see [`ShaderSet::from_dir`]).
    ///
    /// For emitted files, `interface.json` is checked against the bindings, vertex
    /// buffer and colour target the renderer provides, each file is read by naga's
    /// front end for its format (a file that does not compile is an error naming it),
    /// and the entry points are the manifest's names for that target.
    pub fn from_shaders(gpu: &Gpu, shaders: &ShaderSet) -> Result<GpuRenderer, GpuError> {
        // From the IR, every pipeline is a variant's, built when an object needs it.
        let (programs, pipelines) = match shaders {
            ShaderSet::Ir => (
                Programs::Variants(Mutex::new(HashMap::new())),
                Pipelines::bare(gpu)?,
            ),
            _ => (Programs::Files, shaders.pipelines(gpu)?),
        };
        Ok(GpuRenderer {
            gpu: gpu.clone(),
            pipelines,
            programs,
            numerics: Numerics::default(),
            cache: Mutex::new(Cache::default()),
            programs_of_scenes: Mutex::new(program::SceneGpuRenderer::new(gpu)),
        })
    }

    /// The program from its IR built with other numeric choices than the technique's
    /// (`toon_core::program::numerics`): the anti-aliasing form and display curve in
    /// the toon pass, and the ramp sampler's filter. Each object's material still picks
    /// its effects.
    pub fn with_numerics(gpu: &Gpu, numerics: Numerics) -> Result<GpuRenderer, GpuError> {
        Ok(GpuRenderer {
            gpu: gpu.clone(),
            pipelines: Pipelines::bare_with(gpu, &numerics.ramp_sampler_state())?,
            programs: Programs::Variants(Mutex::new(HashMap::new())),
            numerics,
            cache: Mutex::new(Cache::default()),
            programs_of_scenes: Mutex::new(program::SceneGpuRenderer::new(gpu)),
        })
    }

    /// The pipelines of `object`'s program variant; `None` for this renderer's own.
    fn variant_of(&self, object: &Object) -> Result<Option<Arc<VariantPipelines>>, GpuError> {
        match &self.programs {
            Programs::Fixed => Ok(None),
            // The files are the full program, which is what an object with every
            // effect on asks for.
            Programs::Files if object.effects == Effects::ALL => Ok(None),
            Programs::Variants(built) => {
                let mut built = built.lock().unwrap_or_else(PoisonError::into_inner);
                if let Some(pipeline) = built.get(&object.effects) {
                    return Ok(Some(pipeline.clone()));
                }
                let pipeline = Arc::new(self.pipelines.variant(
                    &self.gpu,
                    object.effects,
                    self.numerics,
                )?);
                built.insert(object.effects, pipeline.clone());
                Ok(Some(pipeline))
            }
            Programs::Files => {
                let shown = Effects::of_material(
                    &object.material,
                    &object.maps.ramp,
                    &object.maps.emission,
                );
                let options = object.effects.options();
                if !options.is_empty() {
                    Err(GpuError::InvalidDraw(format!(
                        "object `{}` is drawn with the options `{}` (its material's \
                         `halftone_anchor`, `outline_width` or `outline_depth_offset`), which \
                         the shader files of the full program do not hold; render from the IR \
                         (without --shaders)",
                        object.name,
                        options
                            .list()
                            .iter()
                            .filter_map(|o| o.name())
                            .collect::<Vec<_>>()
                            .join(", ")
                    )))
                } else if object.effects == shown {
                    Ok(None)
                } else {
                    Err(GpuError::InvalidDraw(format!(
                        "object `{}` is drawn with the effects `{}` (its material's `effects` \
                         list), but the shader files hold the full program, which would show \
                         `{shown}`; render from the IR (without --shaders), or drop the list",
                        object.name, object.effects
                    )))
                }
            }
        }
    }

    /// How many program variants this renderer has built pipelines for (from the IR,
    /// one per distinct feature set among the objects drawn so far).
    pub fn variant_pipelines(&self) -> usize {
        match &self.programs {
            Programs::Variants(built) => built.lock().unwrap_or_else(PoisonError::into_inner).len(),
            _ => 0,
        }
    }

    /// The default outline pass, and a toon pass whose fragment stage is `fs_entry` of
    /// `module`: another fragment program over the same bindings (group 0, as in
    /// `toon_core::program::interface::bindings`) and the same inputs (`ToonVaryings`),
    /// such as one of the technique's intermediate stages.
    ///
    /// The vertex stage is `module`'s `toon_vs` where it has one, otherwise the default
    /// toon pass's. The module is validated and the entry point's resources checked
    /// against the program's bindings before anything is created on the device.
    pub fn with_toon_module(
        gpu: &Gpu,
        module: naga::Module,
        fs_entry: &str,
    ) -> Result<GpuRenderer, GpuError> {
        let pipelines = Pipelines::new(gpu, module, fs_entry)?;
        Ok(GpuRenderer {
            gpu: gpu.clone(),
            pipelines,
            programs: Programs::Fixed,
            numerics: Numerics::default(),
            cache: Mutex::new(Cache::default()),
            programs_of_scenes: Mutex::new(program::SceneGpuRenderer::new(gpu)),
        })
    }

    /// The device this renderer draws with.
    pub fn gpu(&self) -> &Gpu {
        &self.gpu
    }

    /// The adapter in words, e.g. `llvmpipe (LLVM 15.0.6, 256 bits), Vulkan`.
    pub fn adapter_description(&self) -> String {
        adapter_description(&self.gpu)
    }

    /// Checks that a `width` x `height` frame fits this device (texture side and
    /// read-back buffer size), without allocating anything.
    pub fn check_size(&self, width: u32, height: u32) -> Result<(), GpuError> {
        check_size(&self.gpu, width, height)
    }

    /// Draws `scene` at its resolution and reads the frame back.
    ///
    /// Meshes and textures of objects already uploaded by an earlier call (same mesh
    /// and maps at the same position in the scene) are reused; the uniform blocks are
    /// written afresh every frame.
    pub fn render(&self, scene: &Scene, options: &RenderOptions) -> Result<Frame, GpuError> {
        self.check_size(scene.width, scene.height)?;
        if scene.objects.iter().any(|o| o.program.is_some()) {
            // Objects of other programs: every object through the generic path, as the
            // CPU simulator draws such a scene. Its pipelines are made for the frame, so
            // the time is the whole call's.
            if !matches!(self.programs, Programs::Variants(_)) {
                return Err(GpuError::InvalidDraw(
                    "the scene has objects of programs of their own, which the emitted \
                     files of toon's program do not draw; render it from the IR"
                        .to_owned(),
                ));
            }
            let start = std::time::Instant::now();
            let image = self
                .programs_of_scenes
                .lock()
                .unwrap_or_else(PoisonError::into_inner)
                .render(scene, options.outline)?;
            return Ok(Frame {
                image,
                gpu_time: start.elapsed(),
            });
        }
        let mut cache = self.cache.lock().unwrap_or_else(PoisonError::into_inner);
        let result = self.render_cached(&mut cache, scene, options);
        if result.is_err() {
            // A failed frame may leave the read-back buffer mapped or objects half
            // uploaded; start from nothing next time.
            *cache = Cache::default();
        }
        result
    }

    fn render_cached(
        &self,
        cache: &mut Cache,
        scene: &Scene,
        options: &RenderOptions,
    ) -> Result<Frame, GpuError> {
        let device = self.gpu.device();
        let queue = self.gpu.queue();
        let limits = device.limits();

        let scope = ErrorScope::push(device);
        let size = (scene.width, scene.height);
        if cache.target.as_ref().map(Target::size) != Some(size) {
            cache.target = None;
            cache.target = Some(Target::new(
                device,
                scene.width,
                scene.height,
                COLOR_FORMAT,
                true,
            ));
        }
        cache.objects.truncate(scene.objects.len());
        let mut variants = Vec::with_capacity(scene.objects.len());
        for (index, object) in scene.objects.iter().enumerate() {
            variants.push(self.variant_of(object)?);
            let reusable = cache
                .objects
                .get(index)
                .is_some_and(|cached| cached.holds(object));
            if !reusable {
                let uploaded =
                    ObjectResources::upload(device, queue, &limits, &self.pipelines, object)?;
                if index < cache.objects.len() {
                    cache.objects[index] = uploaded;
                } else {
                    cache.objects.push(uploaded);
                }
            }
            let variant = variants[index].as_deref();
            cache.objects[index].write_uniforms(
                queue,
                scene,
                object,
                variant.and_then(|v| v.scene_block.as_ref()),
                variant.and_then(|v| v.material_block.as_ref()),
            );
        }
        scope.pop("upload of the scene")?;

        let target = cache.target.as_ref().expect("the target was just created");
        let scope = ErrorScope::push(device);
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("toon scene"),
        });
        {
            let background = scene.background;
            let mut pass = target.begin_frame(
                &mut encoder,
                "toon scene pass",
                wgpu::Color {
                    r: f64::from(background.x),
                    g: f64::from(background.y),
                    b: f64::from(background.z),
                    a: f64::from(background.w),
                },
            );
            for ((object, uploaded), variant) in
                scene.objects.iter().zip(&cache.objects).zip(&variants)
            {
                let Some(geometry) = &uploaded.geometry else {
                    continue;
                };
                pass.set_bind_group(0, &uploaded.bind_group, &[]);
                pass.set_vertex_buffer(0, geometry.vertices.slice(..));
                pass.set_index_buffer(geometry.indices.slice(..), wgpu::IndexFormat::Uint32);
                // No outline pass for a material without an outline.
                let (outline, toon) = match variant {
                    Some(v) => (v.outline.as_ref(), &v.toon),
                    None => (
                        self.pipelines
                            .outline
                            .as_ref()
                            .filter(|_| object.effects.contains(Effects::OUTLINE)),
                        self.pipelines
                            .toon
                            .as_ref()
                            .expect("a fixed program's renderer has its pipelines"),
                    ),
                };
                if let (true, Some(outline)) = (options.outline, outline) {
                    pass.set_pipeline(outline);
                    pass.draw_indexed(0..geometry.index_count, 0, 0..1);
                }
                pass.set_pipeline(toon);
                pass.draw_indexed(0..geometry.index_count, 0, 0..1);
            }
        }
        target.copy_to_readback(&mut encoder);

        let start = Instant::now();
        let submission = queue.submit([encoder.finish()]);
        let mapping = target.request_map();
        scope.pop("scene render")?;
        mapping.wait(device, submission)?;
        let gpu_time = start.elapsed();
        let image = target.read_image()?;
        Ok(Frame { image, gpu_time })
    }
}

/// The technique's stages of `scene` (the chapter's Figure 3.4), in the figure's
/// order; see [`render_stage`].
pub fn render_stages(gpu: &Gpu, scene: &Scene) -> Result<Vec<(Stage, Frame)>, GpuError> {
    check_size(gpu, scene.width, scene.height)?;
    let module = stages_module()?;
    Stage::ALL
        .into_iter()
        .map(|stage| Ok((stage, render_stage(gpu, &module, scene, stage)?)))
        .collect()
}

/// `toon_core::program::stages::module()`, the toon pass with one fragment entry point
/// per stage.
pub fn stages_module() -> Result<naga::Module, GpuError> {
    toon_core::program::stages::module()
        .map_err(|e| GpuError::InvalidModule(format!("the stages module: {e}")))
}

/// One stage of `scene`: drawn by the stage's fragment entry point of `module` (from
/// [`stages_module`]) in place of the toon pass, with the outline pass where the stage
/// shows it.
pub fn render_stage(
    gpu: &Gpu,
    module: &naga::Module,
    scene: &Scene,
    stage: Stage,
) -> Result<Frame, GpuError> {
    let renderer = GpuRenderer::with_toon_module(gpu, module.clone(), stage.fragment_entry())?;
    let options = RenderOptions {
        outline: stage.outline(),
    };
    renderer.render(scene, &options)
}

/// An adapter in words: its name and backend, e.g. `llvmpipe (LLVM 15.0.6, 256 bits),
/// Vulkan`.
pub fn adapter_description(gpu: &Gpu) -> String {
    let info = gpu.adapter_info();
    format!("{}, {:?}", info.name, info.backend)
}

/// Checks that a `width` x `height` RGBA8 frame with a depth buffer fits `gpu`: both
/// sides at least 1 and at most the largest 2D texture side, and the read-back buffer
/// within the largest buffer size. Nothing is allocated.
pub fn check_size(gpu: &Gpu, width: u32, height: u32) -> Result<(), GpuError> {
    if width == 0 || height == 0 {
        return Err(GpuError::InvalidDraw(format!(
            "the frame is {width}x{height} pixels; both sides must be at least 1"
        )));
    }
    let limits = gpu.device().limits();
    let side = limits.max_texture_dimension_2d;
    if width > side || height > side {
        return Err(GpuError::InvalidDraw(format!(
            "a {width}x{height} frame does not fit the adapter `{}`, whose render targets \
             are at most {side}x{side} pixels; render at a smaller resolution",
            gpu.adapter_info().name
        )));
    }
    let bytes = padded_row_bytes(width) * u64::from(height);
    if bytes > limits.max_buffer_size {
        return Err(GpuError::InvalidDraw(format!(
            "reading a {width}x{height} frame back needs a {bytes}-byte buffer, more than \
             the adapter `{}` allows ({} bytes); render at a smaller resolution",
            gpu.adapter_info().name,
            limits.max_buffer_size
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests;
