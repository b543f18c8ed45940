//! The measurements as `accuracy.json` and `accuracy.md`.

use serde::Serialize;
use toon_core::accuracy::{pareto_front, ErrorStats};
use toon_core::scene::Scene;

use super::measure::{Measured, Settings};

/// `accuracy.json` (and `--json`): the documented `variants` list first, then what
/// the figures were measured on.
#[derive(Debug, Serialize)]
pub struct Report {
    /// One entry per variant, the default first.
    pub variants: Vec<VariantReport>,
    /// The scene: a file name, or "the default scene".
    pub scene: String,
    /// Render size.
    pub width: u32,
    /// Render size.
    pub height: u32,
    /// The reference: samples, arithmetic, its choices and how long it took.
    pub reference: ReferenceReport,
    /// Frames per variant, backend and round, and the rounds.
    pub frames: u32,
    /// Rounds over all variants.
    pub rounds: u32,
    /// The GPU adapter, if the GPU was measured.
    pub gpu_adapter: Option<String>,
    /// Which error measure and time the Pareto fronts use.
    pub pareto: &'static str,
}

/// How the reference was made.
#[derive(Debug, Serialize)]
pub struct ReferenceReport {
    /// Samples per pixel along each axis.
    pub samples: u32,
    /// Its arithmetic.
    pub arithmetic: &'static str,
    /// Its numeric choices (`halftone_aa/gamma/ramp_filter`).
    pub numerics: String,
    /// Seconds it took to render.
    pub seconds: f64,
    /// The share of pixels whose samples all fell on one object's toon pass, over
    /// which the main error figures are taken.
    pub interior_share: f64,
    /// The share of pixels that are interior and straddle a halftone dot's edge, over
    /// which `edge_pixels` is taken.
    pub halftone_edge_share: f64,
    /// Whether diffuse and emission maps were flat (`--textureless`).
    pub textureless: bool,
}

/// One variant's line.
#[derive(Debug, Serialize)]
pub struct VariantReport {
    pub name: String,
    pub default: bool,
    pub axis: String,
    pub description: String,
    /// The toon fragment stage's SPIR-V instructions inside functions after
    /// `spirv-opt -O`; null where they could not be counted (see `spirv_note`).
    pub spirv_instructions: Option<usize>,
    /// Why there is no instruction count.
    pub spirv_note: Option<String>,
    /// Median CPU simulator frame time, ms.
    pub cpu_ms: f64,
    /// Median GPU frame time, ms; null where the variant does not run on the GPU.
    pub gpu_ms: Option<f64>,
    /// First and third quartiles of the CPU frame times, ms: the machine's noise.
    pub cpu_ms_quartiles: [f64; 2],
    /// The same for the GPU.
    pub gpu_ms_quartiles: Option<[f64; 2]>,
    /// Whether the CPU time is within the noise of the default's (their interquartile
    /// ranges overlap), so that the medians' order means nothing; null with fewer than
    /// 4 frames a variant (`--frames` x `--rounds`), too few to measure the spread.
    pub cpu_ms_within_noise_of_default: Option<bool>,
    /// The same for the GPU; also null where either has no GPU time.
    pub gpu_ms_within_noise_of_default: Option<bool>,
    /// Error of the CPU frame over the interior pixels: largest channel difference,
    /// in [0, 1].
    pub max_abs: f64,
    /// The same: root mean square over the RGB channels.
    pub rmse: f64,
    /// The same: PSNR in dB (null if the frame equals the reference there).
    pub psnr: Option<f64>,
    /// The same: share of pixels with a channel off by more than 1/255.
    pub over_1_255: f64,
    /// The CPU frame's figures over the interior pixels that straddle a halftone dot's
    /// edge, where the anti-aliasing forms act.
    pub edge_pixels: ErrorReport,
    /// The CPU frame's four figures over every pixel, edges included.
    pub all_pixels: ErrorReport,
    /// The GPU frame's figures over the interior pixels.
    pub gpu_error: Option<ErrorReport>,
    /// The GPU frame's figures over every pixel.
    pub gpu_all_pixels: Option<ErrorReport>,
    /// On the Pareto front of (CPU ms, RMSE).
    pub pareto_cpu: bool,
    /// On the Pareto front of (GPU ms, RMSE); false where there is no GPU time.
    pub pareto_gpu: bool,
    /// What the CPU time measures, where it is not the simulator's own arithmetic.
    pub cpu_note: Option<String>,
    /// Why there is no GPU time, or what it means.
    pub gpu_note: Option<String>,
}

/// Error figures of one frame.
#[derive(Debug, Serialize)]
pub struct ErrorReport {
    pub max_abs: f64,
    pub rmse: f64,
    pub psnr: Option<f64>,
    pub over_1_255: f64,
    /// How many pixels the figures are over.
    pub pixels: usize,
}

impl From<ErrorStats> for ErrorReport {
    fn from(e: ErrorStats) -> Self {
        ErrorReport {
            max_abs: e.max_abs,
            rmse: e.rmse,
            psnr: e.psnr.is_finite().then_some(e.psnr),
            over_1_255: e.over_1_255,
            pixels: e.pixels,
        }
    }
}

impl Report {
    pub fn new(scene_name: &str, scene: &Scene, settings: &Settings, m: &Measured) -> Report {
        let cpu_points: Vec<_> = m
            .variants
            .iter()
            .map(|v| Some((v.cpu_ms.median, v.cpu_error.interior.rmse)))
            .collect();
        // The GPU front uses the GPU's own frames, whose error can differ from the
        // CPU's (f16 on the device).
        let gpu_points: Vec<_> = m
            .variants
            .iter()
            .map(|v| v.gpu.as_ref().map(|g| (g.ms.median, g.error.interior.rmse)))
            .collect();
        let default = m.variants.iter().find(|v| v.variant.is_default());
        let cpu_front = pareto_front(&cpu_points);
        let gpu_front = pareto_front(&gpu_points);
        let variants = m
            .variants
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let e = ErrorReport::from(v.cpu_error.interior);
                VariantReport {
                    name: v.variant.name.clone(),
                    default: v.variant.is_default(),
                    axis: v.variant.axis.to_string(),
                    description: v.variant.description.clone(),
                    cpu_ms: v.cpu_ms.median,
                    gpu_ms: v.gpu.as_ref().map(|g| g.ms.median),
                    cpu_ms_quartiles: v.cpu_ms.quartiles,
                    gpu_ms_quartiles: v.gpu.as_ref().map(|g| g.ms.quartiles),
                    cpu_ms_within_noise_of_default: default
                        .and_then(|d| v.cpu_ms.within_noise_of(&d.cpu_ms)),
                    gpu_ms_within_noise_of_default: v
                        .gpu
                        .as_ref()
                        .zip(default.and_then(|d| d.gpu.as_ref()))
                        .and_then(|(g, d)| g.ms.within_noise_of(&d.ms)),
                    spirv_instructions: v.spirv_instructions.as_ref().ok().copied(),
                    spirv_note: v.spirv_instructions.as_ref().err().cloned(),
                    edge_pixels: v.cpu_error.halftone_edge.into(),
                    max_abs: e.max_abs,
                    rmse: e.rmse,
                    psnr: e.psnr,
                    over_1_255: e.over_1_255,
                    all_pixels: v.cpu_error.all.into(),
                    gpu_error: v.gpu.as_ref().map(|g| g.error.interior.into()),
                    gpu_all_pixels: v.gpu.as_ref().map(|g| g.error.all.into()),
                    pareto_cpu: cpu_front[i],
                    pareto_gpu: gpu_front[i],
                    cpu_note: v.cpu_note.clone(),
                    gpu_note: v.gpu_note.clone(),
                }
            })
            .collect();
        Report {
            variants,
            scene: scene_name.to_owned(),
            width: scene.width,
            height: scene.height,
            reference: ReferenceReport {
                samples: m.reference.samples,
                arithmetic: "f64",
                numerics: toon_core::accuracy::reference_numerics().to_string(),
                seconds: m.reference_seconds,
                interior_share: m.reference.interior_share(),
                halftone_edge_share: m.reference.halftone_edge_share(),
                textureless: settings.textureless,
            },
            frames: settings.frames,
            rounds: settings.rounds,
            gpu_adapter: m.gpu_adapter.clone(),
            pareto: "time (median ms) against the interior RMSE; a variant is on the front when \
                     no other is at least as fast and at least as accurate, and better in one",
        }
    }

    /// The table of `accuracy.md`, with what it was measured on.
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        s.push_str(&format!(
            "# toon accuracy: {} at {}x{}{}\n\n\
             Reference: {}x{} samples a pixel, {} arithmetic, `{}`, {:.1} s. \
             Times are medians of {} frames x {} rounds, each backend's frames timed in a \
             run of their own, with the quartiles under them; GPU: {}.\n\
             Errors are of the CPU frame against the reference, over the RGB channels of \
             the {:.1} % of pixels whose samples all fell on one object (silhouettes, \
             outlines and background left out: every variant aliases them alike); \
             `max` and `rmse` in 1/255 steps, `all rmse` over every pixel; `edge max` and \
             `edge rmse` over the {:.1} % of pixels (interior ones) whose samples straddle \
             a halftone dot's edge, where the anti-aliasing forms act. `SPIR-V` is the toon \
             fragment stage's instructions inside functions after `spirv-opt -O`. A time \
             marked ≈ is within the noise of the default's (their quartile ranges overlap): \
             the medians' order means nothing there. `front` marks the Pareto fronts of \
             (time, RMSE): c = CPU, g = GPU.\n\n",
            self.scene,
            self.width,
            self.height,
            if self.reference.textureless {
                ", textureless (flat diffuse and emission maps)"
            } else {
                ""
            },
            self.reference.samples,
            self.reference.samples,
            self.reference.arithmetic,
            self.reference.numerics,
            self.reference.seconds,
            self.frames,
            self.rounds,
            self.gpu_adapter.as_deref().unwrap_or("not measured"),
            self.reference.interior_share * 100.0,
            self.reference.halftone_edge_share * 100.0,
        ));
        s.push_str(
            "| variant | what | SPIR-V | CPU ms | GPU ms | max | rmse | edge max | edge rmse | PSNR dB | > 1/255 | GPU rmse | all rmse | front |\n\
             |---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n",
        );
        for v in &self.variants {
            let front = match (v.pareto_cpu, v.pareto_gpu) {
                (true, true) => "c g",
                (true, false) => "c",
                (false, true) => "g",
                (false, false) => "",
            };
            let noise = |within: Option<bool>| {
                if within == Some(true) && !v.default {
                    "≈ "
                } else {
                    ""
                }
            };
            s.push_str(&format!(
                "| {}{} | {} | {} | {}{} | {} | {:.2} | {:.3} | {:.2} | {:.3} | {} | {:.3} % | {} | {:.3} | {} |\n",
                v.name,
                if v.default { " (default)" } else { "" },
                v.description.replace('|', "\\|"),
                v.spirv_instructions
                    .map_or("–".to_owned(), |n| n.to_string()),
                noise(v.cpu_ms_within_noise_of_default),
                with_quartiles(v.cpu_ms, v.cpu_ms_quartiles),
                v.gpu_ms.zip(v.gpu_ms_quartiles).map_or("–".to_owned(), |(ms, q)| {
                    format!(
                        "{}{}",
                        noise(v.gpu_ms_within_noise_of_default),
                        with_quartiles(ms, q)
                    )
                }),
                v.max_abs * 255.0,
                v.rmse * 255.0,
                v.edge_pixels.max_abs * 255.0,
                v.edge_pixels.rmse * 255.0,
                v.psnr.map_or("∞".to_owned(), |p| format!("{p:.2}")),
                v.over_1_255 * 100.0,
                v.gpu_error
                    .as_ref()
                    .map_or("–".to_owned(), |e| format!("{:.3}", e.rmse * 255.0)),
                v.all_pixels.rmse * 255.0,
                front,
            ));
        }
        let mut notes: Vec<String> = self.time_notes();
        notes.extend(self.variants.iter().filter_map(|v| {
            v.spirv_note
                .as_ref()
                .map(|n| format!("- {} (SPIR-V): {n}", v.name))
        }));
        notes.extend(
            self.variants
                .iter()
                .flat_map(|v| {
                    [
                        v.cpu_note
                            .as_ref()
                            .map(|n| format!("- {} (CPU): {n}", v.name)),
                        v.gpu_note
                            .as_ref()
                            .map(|n| format!("- {} (GPU): {n}", v.name)),
                    ]
                })
                .flatten(),
        );
        if !notes.is_empty() {
            s.push_str("\nNotes:\n");
            for n in notes {
                s.push_str(&n);
                s.push('\n');
            }
        }
        s
    }
}

impl Report {
    /// Per backend, which variants' times are within the noise of the default's and
    /// which are measurably slower or faster.
    fn time_notes(&self) -> Vec<String> {
        let Some(default) = self.variants.iter().find(|v| v.default) else {
            return Vec::new();
        };
        let mut notes = Vec::new();
        let cpu: Vec<_> = self
            .variants
            .iter()
            .filter(|v| !v.default)
            .map(|v| (v, Some(v.cpu_ms), v.cpu_ms_within_noise_of_default))
            .collect();
        let gpu: Vec<_> = self
            .variants
            .iter()
            .filter(|v| !v.default)
            .map(|v| (v, v.gpu_ms, v.gpu_ms_within_noise_of_default))
            .collect();
        for (backend, rows, base) in [
            ("CPU", cpu, Some(default.cpu_ms)),
            ("GPU", gpu, default.gpu_ms),
        ] {
            let Some(base) = base else { continue };
            if rows
                .iter()
                .all(|(_, ms, within)| ms.is_some() && within.is_none())
            {
                notes.push(format!(
                    "- {backend} times: too few frames a variant to measure their spread \
                     (fewer than {}); the medians' order may be noise",
                    super::measure::MIN_FRAMES_FOR_SPREAD
                ));
                continue;
            }
            let (mut same, mut slower, mut faster) = (Vec::new(), Vec::new(), Vec::new());
            for (v, ms, within) in rows {
                let (Some(ms), Some(within)) = (ms, within) else {
                    continue;
                };
                let name = v.name.as_str();
                if within {
                    same.push(name);
                } else if ms > base {
                    slower.push(name);
                } else {
                    faster.push(name);
                }
            }
            let list = |names: &[&str]| {
                if names.is_empty() {
                    "none".to_owned()
                } else {
                    names.join(", ")
                }
            };
            notes.push(format!(
                "- {backend} time against the default's: within the noise (≈) {}; measurably slower {}; measurably faster {}",
                list(&same),
                list(&slower),
                list(&faster)
            ));
        }
        notes
    }
}

/// `7.68 <sub>7.60–7.80</sub>`: a median with its quartiles under it.
fn with_quartiles(median: f64, [q1, q3]: [f64; 2]) -> String {
    format!("{median:.2} <sub>{q1:.2}–{q3:.2}</sub>")
}
