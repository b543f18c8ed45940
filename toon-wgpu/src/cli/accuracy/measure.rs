//! Renders and times every variant, and the reference.

use std::time::{Duration, Instant};

use anyhow::Context;
use image::RgbaImage;
use toon_core::accuracy::{
    error_heat_map, reference_numerics, render_reference, toon_fragment_spirv, variants,
    Arithmetic, FrameError, Reference, Variant, HEAT_MAP_FULL_SCALE,
};
use toon_core::scene::Scene;
use toon_core::sim::{self, SimOptions};

use crate::gpu::Gpu;
use crate::render::{GpuRenderer, RenderOptions};

use super::super::progress;
use super::super::spirv_size::optimized_function_instruction_count;
use super::cpu_stage::{cpu_stage, reference_stage, CpuStage};
use super::key::draw_heat_key;

/// How much to measure.
#[derive(Clone, Copy, Debug)]
pub struct Settings {
    /// Reference samples per pixel along each axis.
    pub samples: u32,
    /// Frames timed per variant, backend and round.
    pub frames: u32,
    /// Rounds over all variants.
    pub rounds: u32,
    /// Whether to measure the GPU too.
    pub gpu: bool,
    /// Whether the scene was given flat diffuse and emission maps
    /// (`toon_core::accuracy::textureless`), for the reference and every variant.
    pub textureless: bool,
}

/// One variant's figures.
pub struct VariantResult {
    /// The variant.
    pub variant: Variant,
    /// Its CPU frame (the first one).
    pub cpu_image: RgbaImage,
    /// The CPU frame against the reference.
    pub cpu_error: FrameError,
    /// Where the CPU frame differs from the reference
    /// (`toon_core::accuracy::error_heat_map`, full scale at 16/255), with its key in
    /// the corner (`key::draw_heat_key`).
    pub heat_map: RgbaImage,
    /// The toon fragment stage's SPIR-V instructions inside functions after
    /// `spirv-opt -O` (`toon_core::accuracy::toon_fragment_spirv`), or why there is no
    /// count.
    pub spirv_instructions: Result<usize, String>,
    /// CPU frame times.
    pub cpu_ms: Times,
    /// The GPU's figures, where the variant runs there.
    pub gpu: Option<GpuResult>,
    /// Why there are no GPU figures, or what they mean.
    pub gpu_note: Option<String>,
    /// What the CPU time measures, where it is not the simulator's own arithmetic.
    pub cpu_note: Option<String>,
}

/// A variant on the GPU.
pub struct GpuResult {
    /// The GPU frame against the reference.
    pub error: FrameError,
    /// GPU frame times (submit to read-back).
    pub ms: Times,
}

/// A variant's frame times on one backend, in ms: the median and the quartiles, which
/// say how far the machine's noise moves them.
#[derive(Clone, Copy, Debug)]
pub struct Times {
    /// The median.
    pub median: f64,
    /// The first and third quartiles.
    pub quartiles: [f64; 2],
    /// How many frames were timed.
    pub frames: usize,
}

/// The fewest frames whose quartiles are taken as the spread of the times: with fewer,
/// the quartiles are a frame or two and say nothing about the noise.
pub const MIN_FRAMES_FOR_SPREAD: usize = 4;

impl Times {
    /// Whether the two medians differ by less than the measured spread: the two
    /// interquartile ranges overlap, so the frames do not say which of the two is
    /// faster. `None` where either has fewer than [`MIN_FRAMES_FOR_SPREAD`] frames, too
    /// few to measure the spread.
    pub fn within_noise_of(&self, other: &Times) -> Option<bool> {
        if self.frames.min(other.frames) < MIN_FRAMES_FOR_SPREAD {
            return None;
        }
        let [a1, a3] = self.quartiles;
        let [b1, b3] = other.quartiles;
        Some(a1 <= b3 && b1 <= a3)
    }

    fn of(times: &mut [Duration]) -> Times {
        times.sort_unstable();
        let at = |q: usize| {
            times
                .get(times.len() * q / 4)
                .map_or(f64::NAN, |t| t.as_secs_f64() * 1e3)
        };
        Times {
            median: at(2),
            quartiles: [at(1), at(3)],
            frames: times.len(),
        }
    }
}

/// Everything measured.
pub struct Measured {
    /// The reference picture.
    pub reference: Reference,
    /// How long the reference took to render.
    pub reference_seconds: f64,
    /// One per variant, the default first.
    pub variants: Vec<VariantResult>,
    /// The GPU adapter, when the GPU was measured.
    pub gpu_adapter: Option<String>,
}

/// A variant's renderers.
struct Runner {
    variant: Variant,
    cpu: CpuStage,
    cpu_note: Option<String>,
    gpu: Option<GpuRenderer>,
    gpu_note: Option<String>,
}

pub fn run(scene: &Scene, settings: &Settings) -> anyhow::Result<Measured> {
    // Open the GPU first, so that a missing adapter fails before the reference.
    let gpu = if settings.gpu {
        Some(Gpu::new().context(
            "toon accuracy measures the GPU too, and no GPU adapter could be opened; \
             install Mesa's lavapipe (see README) or pass --cpu-only",
        )?)
    } else {
        None
    };
    let mut runners = Vec::new();
    for variant in variants() {
        let (cpu, cpu_note) = cpu_stage(&variant)?;
        let (renderer, gpu_note) = match &gpu {
            Some(gpu) => gpu_renderer(gpu, &variant)?,
            None => (None, Some("not measured (--cpu-only)".to_owned())),
        };
        runners.push(Runner {
            variant,
            cpu,
            cpu_note,
            gpu: renderer,
            gpu_note,
        });
    }

    let started = Instant::now();
    let frames = settings.samples * settings.samples;
    let bar = progress::bar(u64::from(frames), "reference frames");
    let reference = render_reference(
        scene,
        &SimOptions::default(),
        settings.samples,
        &*reference_stage(reference_numerics())?,
        &|done, _| bar.set_position(u64::from(done)),
    );
    bar.finish_and_clear();
    let reference = reference.context("the reference render failed")?;
    let reference_seconds = started.elapsed().as_secs_f64();

    // The pictures and their errors, then the timing rounds.
    // One simulator renderer for every CPU frame, as `toon bench` draws its frames: from
    // the second frame on, no buffer is allocated, so the times are the frames' work.
    let mut simulator = sim::Renderer::new();
    let mut results = Vec::new();
    for r in &runners {
        let frame = cpu_frame(scene, r, &mut simulator)?;
        let cpu_image = RgbaImage::from_raw(frame.width(), frame.height(), frame.color().to_vec())
            .context("a CPU frame of the wrong size")?;
        let cpu_error = error(&cpu_image, &reference)?;
        let mut heat_map = error_heat_map(&cpu_image, &reference, HEAT_MAP_FULL_SCALE)
            .context("a frame and the reference differ in size")?;
        draw_heat_key(&mut heat_map, (HEAT_MAP_FULL_SCALE * 255.0).round() as u32);
        let gpu = match &r.gpu {
            Some(renderer) => Some(error(&gpu_frame(scene, renderer)?.image, &reference)?),
            None => None,
        };
        results.push((cpu_image, cpu_error, heat_map, gpu));
    }
    let mut cpu_times = vec![Vec::new(); runners.len()];
    let mut gpu_times = vec![Vec::new(); runners.len()];
    let steps = u64::from(settings.rounds) * u64::from(settings.frames);
    let bar = progress::bar(steps, "timing rounds");
    for round in 0..settings.rounds {
        // Every other round runs the variants in reverse, so that no variant always
        // follows the same one.
        let mut order: Vec<usize> = (0..runners.len()).collect();
        if round % 2 == 1 {
            order.reverse();
        }
        // One frame of each variant in turn, so a drift in the machine's speed (other
        // work, clocks) moves every variant alike rather than whichever ran then; each
        // backend's frames apart from the other's, since the simulator's threads and
        // llvmpipe's share the cores and each would time the other's caches and
        // wake-ups.
        for _ in 0..settings.frames {
            for &i in &order {
                let start = Instant::now();
                cpu_frame(scene, &runners[i], &mut simulator)?;
                cpu_times[i].push(start.elapsed());
            }
            for &i in &order {
                if let Some(renderer) = &runners[i].gpu {
                    gpu_times[i].push(gpu_frame(scene, renderer)?.gpu_time);
                }
            }
            bar.inc(1);
        }
    }
    bar.finish_and_clear();

    let gpu_adapter = runners
        .iter()
        .find_map(|r| r.gpu.as_ref())
        .map(GpuRenderer::adapter_description);
    let variants = runners
        .into_iter()
        .zip(results)
        .zip(cpu_times.iter_mut().zip(gpu_times.iter_mut()))
        .map(
            |((r, (cpu_image, cpu_error, heat_map, gpu_error)), (cpu_t, gpu_t))| VariantResult {
                spirv_instructions: spirv_instructions(&r.variant),
                cpu_ms: Times::of(cpu_t),
                gpu: gpu_error.map(|error| GpuResult {
                    error,
                    ms: Times::of(gpu_t),
                }),
                variant: r.variant,
                cpu_image,
                cpu_error,
                heat_map,
                gpu_note: r.gpu_note,
                cpu_note: r.cpu_note,
            },
        )
        .collect();
    Ok(Measured {
        reference,
        reference_seconds,
        variants,
        gpu_adapter,
    })
}

/// The GPU renderer of `variant`, or why there is none.
fn gpu_renderer(
    gpu: &Gpu,
    variant: &Variant,
) -> anyhow::Result<(Option<GpuRenderer>, Option<String>)> {
    let build = |what: &str| format!("could not build the GPU pipelines of the {what} variant");
    match variant.arithmetic {
        Arithmetic::F32 => Ok((
            Some(
                GpuRenderer::with_numerics(gpu, variant.numerics)
                    .with_context(|| build(&variant.name))?,
            ),
            None,
        )),
        Arithmetic::F16 => super::cpu_stage::gpu_f16(gpu, variant),
        Arithmetic::Mediump => Ok((
            None,
            Some(
                "mediump is a GLSL ES qualifier; the GL drivers here (llvmpipe) compute it \
                 at 32 bits, so neither its cost nor its error shows on this machine"
                    .to_owned(),
            ),
        )),
    }
}

fn cpu_frame<'s>(
    scene: &Scene,
    r: &Runner,
    simulator: &'s mut sim::Renderer,
) -> anyhow::Result<&'s sim::Target> {
    let options = SimOptions {
        numerics: r.variant.numerics,
        ..SimOptions::default()
    };
    match &r.cpu {
        // The simulator's own call, so the fragment stage is inlined as in `toon render`.
        CpuStage::Simulator => simulator.render(scene, &options),
        CpuStage::Emulated(stage) => simulator.render_with(scene, &options, &**stage),
    }
    .with_context(|| format!("the CPU render of the {} variant failed", r.variant.name))
}

fn gpu_frame(scene: &Scene, renderer: &GpuRenderer) -> anyhow::Result<crate::render::Frame> {
    renderer
        .render(scene, &RenderOptions::default())
        .context("the GPU render failed")
}

/// The variant's toon fragment stage's SPIR-V instructions after `spirv-opt -O`.
fn spirv_instructions(variant: &Variant) -> Result<usize, String> {
    let spirv = toon_fragment_spirv(variant)?;
    let scratch = std::env::temp_dir().join(format!(
        "toon-accuracy-{}-{}",
        std::process::id(),
        variant.name
    ));
    let count = optimized_function_instruction_count(&spirv, &scratch);
    let _ = std::fs::remove_dir_all(&scratch);
    count
}

fn error(image: &RgbaImage, reference: &Reference) -> anyhow::Result<FrameError> {
    FrameError::of(image, reference).context("a frame and the reference differ in size")
}
