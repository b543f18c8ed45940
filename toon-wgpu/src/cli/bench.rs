//! `toon bench`: median frame times of the GPU renderer and the CPU simulator on the
//! same scene, measured in the same run, a frame of each in turn.

use std::time::{Duration, Instant};

use anyhow::Context;
use serde::Serialize;
use toon_core::scene::Scene;
use toon_core::sim::{self, SimOptions};

use crate::gpu::Gpu;
use crate::render::{GpuRenderer, RenderOptions};

use super::common::SceneArgs;
use super::progress;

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
    /// Both, a frame of each in turn.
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
    let (gpu_times, cpu_times) = measure(renderer.as_ref(), cpu, &scene, args.frames)?;
    report.gpu_ms = gpu_times.map(|mut t| millis(median(&mut t)));
    report.cpu_ms = cpu_times.map(|mut t| millis(median(&mut t)));
    report.gpu_adapter = renderer.as_ref().map(GpuRenderer::adapter_description);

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

/// One renderer's frame times, in order, or `None` where it was not measured.
type FrameTimes = Option<Vec<Duration>>;

/// `frames` frame times of the GPU renderer (if given) and of the CPU simulator (if
/// `cpu`), measured in turn: a GPU frame, then a CPU frame, and so on. Frame by frame
/// rather than one renderer's frames after the other's, so that both see the same
/// state of the machine: on a shared one the speed drifts by tens of percent within a
/// minute, and one block after the other would put that drift into their ratio.
fn measure(
    renderer: Option<&GpuRenderer>,
    cpu: bool,
    scene: &Scene,
    frames: u32,
) -> anyhow::Result<(FrameTimes, FrameTimes)> {
    let bar = progress::bar(u64::from(frames), "frames");
    let gpu_options = RenderOptions::default();
    let cpu_options = SimOptions::default();
    // One `sim::Renderer` draws every CPU frame, as an application rendering frame
    // after frame would, so that from the second frame on the colour and depth buffers
    // are the previous frame's (the same bytes as `toon render --backend cpu`; see
    // `sim::Renderer`).
    let mut simulator = sim::Renderer::new();
    let result = (|| {
        if let Some(renderer) = renderer {
            // Unmeasured: it uploads the scene and lets the driver finish compiling
            // the pipelines.
            renderer
                .render(scene, &gpu_options)
                .context("the GPU render failed")?;
        }
        let gpu_frame = renderer.map(|renderer| {
            move || -> anyhow::Result<Duration> {
                let frame = renderer
                    .render(scene, &gpu_options)
                    .context("the GPU render failed")?;
                Ok(frame.gpu_time)
            }
        });
        let cpu_frame = cpu.then_some(|| -> anyhow::Result<Duration> {
            let start = Instant::now();
            simulator
                .render(scene, &cpu_options)
                .context("the CPU render failed")?;
            Ok(start.elapsed())
        });
        in_turn(frames, gpu_frame, cpu_frame, || bar.inc(1))
    })();
    bar.finish_and_clear();
    result
}

/// `frames` rounds of `first` then `second` (each where given), their times in two
/// lists; `round_done` after each round. Stops at the first error.
fn in_turn<A, B>(
    frames: u32,
    mut first: Option<A>,
    mut second: Option<B>,
    mut round_done: impl FnMut(),
) -> anyhow::Result<(FrameTimes, FrameTimes)>
where
    A: FnMut() -> anyhow::Result<Duration>,
    B: FnMut() -> anyhow::Result<Duration>,
{
    let capacity = frames as usize;
    let mut first_times = first.as_ref().map(|_| Vec::with_capacity(capacity));
    let mut second_times = second.as_ref().map(|_| Vec::with_capacity(capacity));
    for _ in 0..frames {
        if let (Some(frame), Some(times)) = (&mut first, &mut first_times) {
            times.push(frame()?);
        }
        if let (Some(frame), Some(times)) = (&mut second, &mut second_times) {
            times.push(frame()?);
        }
        round_done();
    }
    Ok((first_times, second_times))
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
    fn both_renderers_are_measured_frame_by_frame_in_turn() {
        let order = std::cell::RefCell::new(String::new());
        let frame = |name: char, ms: u64| {
            let order = &order;
            move || {
                order.borrow_mut().push(name);
                Ok(Duration::from_millis(ms))
            }
        };
        let (g, c) = in_turn(3, Some(frame('g', 2)), Some(frame('c', 5)), || {
            order.borrow_mut().push('|')
        })
        .unwrap();
        assert_eq!(order.borrow().as_str(), "gc|gc|gc|");
        assert_eq!(g.unwrap(), vec![Duration::from_millis(2); 3]);
        assert_eq!(c.unwrap(), vec![Duration::from_millis(5); 3]);
    }

    #[test]
    fn a_renderer_left_out_is_not_run_and_an_error_stops_the_rounds() {
        let calls = std::cell::Cell::new(0);
        let none: Option<fn() -> anyhow::Result<Duration>> = None;
        let failing = || {
            calls.set(calls.get() + 1);
            if calls.get() == 2 {
                anyhow::bail!("the CPU render failed");
            }
            Ok(Duration::from_millis(1))
        };
        let error = in_turn(4, none, Some(failing), || {}).unwrap_err();
        assert_eq!(error.to_string(), "the CPU render failed");
        assert_eq!(calls.get(), 2, "no frame after the failing one");
        let (g, c) = in_turn(2, none, Some(|| Ok(Duration::ZERO)), || {}).unwrap();
        assert!(g.is_none());
        assert_eq!(c.unwrap().len(), 2);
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
