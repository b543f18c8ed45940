//! `toon bench`: median frame times of the GPU renderer and the CPU simulator on the
//! same scene, measured in the same run.

use std::time::{Duration, Instant};

use anyhow::Context;
use serde::Serialize;
use toon_core::scene::Scene;
use toon_core::sim::{self, SimOptions};
use toon_wgpu::gpu::Gpu;
use toon_wgpu::render::{GpuRenderer, RenderOptions};

use super::progress;
use super::render::SceneArgs;

/// Measure frame times: the GPU's from submit until the frame is read back, the CPU's
/// over the whole simulator call; prints the medians and their ratio.
#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    #[command(flatten)]
    pub scene: SceneArgs,

    /// Which renderers to measure.
    #[arg(long, value_enum, default_value_t = BenchBackend::Both)]
    pub backend: BenchBackend,

    /// Frames measured per renderer.
    #[arg(long, value_name = "N", default_value_t = 10,
          value_parser = clap::value_parser!(u32).range(1..=100_000))]
    pub frames: u32,

    /// Print one JSON line instead of the report.
    #[arg(long)]
    pub json: bool,
}

/// The renderers `toon bench` can measure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BenchBackend {
    /// The CPU simulator only.
    Cpu,
    /// The GPU renderer only.
    Gpu,
    /// Both, one after the other.
    Both,
}

/// The `--json` line; a renderer's keys are left out when it was not measured.
#[derive(Debug, Serialize)]
struct Report {
    width: u32,
    height: u32,
    frames: u32,
    #[serde(skip_serializing_if = "Option::is_none")]
    cpu_ms: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    gpu_ms: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    gpu_adapter: Option<String>,
}

pub fn run(args: BenchArgs) -> anyhow::Result<()> {
    let scene = args.scene.load()?;
    let (cpu, gpu) = match args.backend {
        BenchBackend::Cpu => (true, false),
        BenchBackend::Gpu => (false, true),
        BenchBackend::Both => (true, true),
    };
    // Open the GPU first, so that a missing adapter fails before minutes of CPU frames.
    let renderer = if gpu {
        let device = Gpu::new().with_context(|| {
            format!(
                "--backend {} measures the GPU, and no GPU adapter could be opened",
                if cpu { "both" } else { "gpu" }
            )
        })?;
        Some(GpuRenderer::new(&device).context("could not build the GPU pipelines")?)
    } else {
        None
    };

    let mut report = Report {
        width: scene.width,
        height: scene.height,
        frames: args.frames,
        cpu_ms: None,
        gpu_ms: None,
        gpu_adapter: None,
    };
    if let Some(renderer) = &renderer {
        report.gpu_ms = Some(millis(bench_gpu(renderer, &scene, args.frames)?));
        report.gpu_adapter = Some(renderer.adapter_description());
    }
    if cpu {
        report.cpu_ms = Some(millis(bench_cpu(&scene, args.frames)?));
    }

    if args.json {
        println!("{}", serde_json::to_string(&report)?);
        return Ok(());
    }
    println!(
        "{}x{}, median of {} frame{}",
        report.width,
        report.height,
        report.frames,
        if report.frames == 1 { "" } else { "s" }
    );
    if let (Some(ms), Some(adapter)) = (report.gpu_ms, &report.gpu_adapter) {
        println!("gpu: {ms:.3} ms  ({adapter}; submit to read-back)");
    }
    if let Some(ms) = report.cpu_ms {
        println!("cpu: {ms:.3} ms  (the whole simulator call)");
    }
    if let (Some(cpu_ms), Some(gpu_ms)) = (report.cpu_ms, report.gpu_ms) {
        println!("cpu_ms / gpu_ms: {:.2}", cpu_ms / gpu_ms);
    }
    Ok(())
}

/// The median GPU time of `frames` renders, after one unmeasured frame that uploads
/// the scene and lets the driver finish compiling the pipelines.
fn bench_gpu(renderer: &GpuRenderer, scene: &Scene, frames: u32) -> anyhow::Result<Duration> {
    let options = RenderOptions::default();
    let bar = progress::bar(u64::from(frames) + 1, "gpu frames");
    let result = (|| {
        renderer
            .render(scene, &options)
            .context("the GPU render failed")?;
        bar.inc(1);
        let mut times = Vec::with_capacity(frames as usize);
        for _ in 0..frames {
            let frame = renderer
                .render(scene, &options)
                .context("the GPU render failed")?;
            times.push(frame.gpu_time);
            bar.inc(1);
        }
        Ok(median(&mut times))
    })();
    bar.finish_and_clear();
    result
}

/// The median wall time of `frames` calls of the CPU simulator: one `sim::Renderer`
/// drawing every frame, as an application rendering frame after frame would, so that
/// from the second frame on the colour and depth buffers are the previous frame's
/// (the same bytes as `toon render --backend cpu`; see `sim::Renderer`).
fn bench_cpu(scene: &Scene, frames: u32) -> anyhow::Result<Duration> {
    let bar = progress::bar(u64::from(frames), "cpu frames");
    let options = SimOptions::default();
    let mut renderer = sim::Renderer::new();
    let result = (|| {
        let mut times = Vec::with_capacity(frames as usize);
        for _ in 0..frames {
            let start = Instant::now();
            renderer
                .render(scene, &options)
                .context("the CPU render failed")?;
            times.push(start.elapsed());
            bar.inc(1);
        }
        Ok(median(&mut times))
    })();
    bar.finish_and_clear();
    result
}

/// The median; the mean of the middle two for an even count.
fn median(times: &mut [Duration]) -> Duration {
    times.sort_unstable();
    let n = times.len();
    match n {
        0 => Duration::ZERO,
        _ if n % 2 == 1 => times[n / 2],
        _ => (times[n / 2 - 1] + times[n / 2]) / 2,
    }
}

fn millis(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_median_of_an_even_count_is_the_mean_of_the_middle_two() {
        let ms = Duration::from_millis;
        assert_eq!(median(&mut [ms(5), ms(1), ms(3)]), ms(3));
        assert_eq!(median(&mut [ms(4), ms(1), ms(2), ms(100)]), ms(3));
    }

    #[test]
    fn a_renderer_not_run_leaves_its_keys_out() {
        let report = Report {
            width: 64,
            height: 36,
            frames: 2,
            cpu_ms: Some(1.5),
            gpu_ms: None,
            gpu_adapter: None,
        };
        assert_eq!(
            serde_json::to_string(&report).unwrap(),
            r#"{"width":64,"height":36,"frames":2,"cpu_ms":1.5}"#
        );
    }
}
