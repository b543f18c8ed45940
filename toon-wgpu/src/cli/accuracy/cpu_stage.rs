//! Which stage runs each variant: on the CPU, the simulator's own quad twins for f32
//! and the naga IR emulator (`toon_core::emulate`) for f16, mediump and the f64
//! reference; on the GPU, the renderer built with the variant's numerics, or for f16
//! the toon pass with its fragment stage demoted to f16 (`toon_core::ir::demote_f16`).

use anyhow::Context;
use toon_core::accuracy::{Arithmetic, Variant};
use toon_core::emulate::Precision;
use toon_core::ir::demote_f16::demote_f16;
use toon_core::program::effects::Effects;
use toon_core::program::numerics::Numerics;
use toon_core::sim::emulated::emulated_toon_fragment_with;
use toon_core::sim::ToonFragment;

use crate::gpu::Gpu;
use crate::render::GpuRenderer;

/// How the CPU runs a variant's toon fragment stage.
pub enum CpuStage {
    /// `sim::render` with the variant's numerics: the quad twins, compiled.
    Simulator,
    /// The IR emulator at the variant's precision.
    Emulated(Box<ToonFragment<'static>>),
}

/// The CPU stage of `variant`, and what its time means where that is not the
/// simulator's.
pub fn cpu_stage(variant: &Variant) -> anyhow::Result<(CpuStage, Option<String>)> {
    let precision = match variant.arithmetic {
        Arithmetic::F32 => return Ok((CpuStage::Simulator, None)),
        Arithmetic::F16 => Precision::F16,
        Arithmetic::Mediump => Precision::Mediump,
    };
    let note = "binary16 emulated in software by the IR emulator (every result rounded to \
                f16): the picture is f16's, the time is the emulation's, not what f16 \
                hardware costs";
    Ok((
        CpuStage::Emulated(emulated(precision, variant.numerics)?),
        Some(note.to_owned()),
    ))
}

/// The reference's fragment stage: the IR emulated in f64.
pub fn reference_stage(numerics: Numerics) -> anyhow::Result<Box<ToonFragment<'static>>> {
    emulated(Precision::F64, numerics)
}

fn emulated(
    precision: Precision,
    numerics: Numerics,
) -> anyhow::Result<Box<ToonFragment<'static>>> {
    let toon = emulated_toon_fragment_with(precision, numerics)
        .with_context(|| format!("could not build the {precision:?} emulation of the toon pass"))?;
    Ok(Box::new(move |cx, v| toon.shade(cx, v)))
}

/// The GPU renderer of the f16 variant: the full program's toon pass with `toon_fs`
/// demoted to f16, for every object (the variants of the default scene's materials draw
/// the same pictures as the full program). `None`, with the reason, where the device
/// has no `SHADER_F16`.
pub fn gpu_f16(
    gpu: &Gpu,
    variant: &Variant,
) -> anyhow::Result<(Option<GpuRenderer>, Option<String>)> {
    if !gpu.device().features().contains(wgpu::Features::SHADER_F16) {
        return Ok((
            None,
            Some(format!(
                "the adapter ({}) has no SHADER_F16",
                gpu.adapter_info().name
            )),
        ));
    }
    let module = toon_core::program::toon_module_with(Effects::ALL, variant.numerics)
        .context("could not build the toon pass")?;
    let demoted = demote_f16(&module, toon_core::program::toon::toon_fs::NAME)
        .context("could not demote toon_fs to f16")?;
    let renderer = GpuRenderer::with_toon_module(gpu, demoted.module, &demoted.function)
        .context("could not build the GPU pipelines of the f16 variant")?;
    Ok((
        Some(renderer),
        Some("WGSL/SPIR-V f16 arithmetic with wgpu's SHADER_F16".to_owned()),
    ))
}
