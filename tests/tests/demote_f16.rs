//! The toon pass with its fragment stage demoted to f16 (`toon_core::ir::demote_f16`)
//! through the real tools: `spirv-val` on the SPIR-V, and lavapipe through wgpu with
//! `Features::SHADER_F16`, against the CPU simulator running the emulated f16 stage
//! (`toon_core::emulate` at `Precision::F16`).

use std::path::Path;
use std::process::Command;

use toon_core::emulate::Precision;
use toon_core::export::{self, Target};
use toon_core::ir::demote_f16::{demote_f16, CAPABILITIES};
use toon_core::naga;
use toon_core::program::effects::Effects;
use toon_core::scene::Scene;
use toon_core::sim::emulated::emulated_toon_fragment;
use toon_core::sim::{render_with, SimOptions};
use toon_tests::compare::{Agreement, MAX_FAR_SHARE};
use toon_wgpu::gpu::test_gpu;
use toon_wgpu::render::{GpuRenderer, RenderOptions, ShaderFormat, ShaderSet};

/// The default program's toon pass module with `toon_fs` demoted.
fn demoted_toon_pass() -> naga::Module {
    let passes = toon_core::program::default_program().expect("the default program builds");
    let toon = passes
        .iter()
        .find(|p| p.name == "toon")
        .expect("a toon pass");
    demote_f16(&toon.module, "toon_fs")
        .expect("toon_fs demotes")
        .module
}

fn info(module: &naga::Module) -> naga::valid::ModuleInfo {
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), CAPABILITIES)
        .validate(module)
        .expect("the demoted module validates")
}

#[test]
fn the_demoted_fragment_stage_passes_spirv_val() {
    let module = demoted_toon_pass();
    let info = info(&module);
    let options = naga::back::spv::Options {
        // SPIR-V 1.3 folds in SPV_KHR_16bit_storage, which the writer asks for with f16.
        lang_version: (1, 3),
        use_storage_input_output_16: false,
        ..Default::default()
    };
    let pipeline = naga::back::spv::PipelineOptions {
        shader_stage: naga::ShaderStage::Fragment,
        entry_point: "toon_fs".to_owned(),
    };
    let words = naga::back::spv::write_vec(&module, &info, &options, Some(&pipeline))
        .expect("SPIR-V is written");
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("demote_f16");
    std::fs::create_dir_all(&dir).expect("a folder");
    let file = dir.join("toon.frag.f16.spv");
    let bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
    std::fs::write(&file, bytes).expect("written");
    // Vulkan 1.1 with VK_KHR_shader_float16_int8 is where f16 arithmetic exists.
    let out = Command::new("spirv-val")
        .args(["--target-env", "vulkan1.1"])
        .arg(&file)
        .output()
        .unwrap_or_else(|e| {
            panic!("cannot run `spirv-val` ({e}); run scripts/test, which installs it (Debian package spirv-tools)")
        });
    assert!(
        out.status.success(),
        "spirv-val {}:\n{}{}",
        file.display(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn the_demoted_toon_pass_renders_on_the_gpu_as_the_f16_emulation_does() {
    let Some(gpu) = test_gpu() else { return };
    let f16 = gpu.device().features().contains(wgpu_f16());
    println!(
        "{} ({:?}): SHADER_F16 {}",
        gpu.adapter_info().name,
        gpu.adapter_info().backend,
        if f16 { "granted" } else { "not available" }
    );
    if !f16 {
        // Nothing to draw with; the notice above says why.
        return;
    }
    let module = demoted_toon_pass();
    let toon = naga::back::wgsl::write_string(
        &module,
        &info(&module),
        naga::back::wgsl::WriterFlags::empty(),
    )
    .expect("WGSL is written");
    assert!(toon.starts_with("enable f16;"));
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("demote_f16_render");
    let _ = std::fs::remove_dir_all(&dir);
    let passes = toon_core::program::default_program().expect("the default program builds");
    let files = export::emit(&passes, &[Target::Wgsl]).expect("the default program exports");
    export::write_files(&files, &dir).expect("the files are written");
    let ShaderSet::WgslText {
        outline, interface, ..
    } = ShaderSet::from_dir(&dir, ShaderFormat::Wgsl).expect("the emitted files")
    else {
        unreachable!("WGSL files give WGSL text")
    };
    let shaders = ShaderSet::WgslText {
        outline,
        toon,
        interface,
    };
    let renderer =
        GpuRenderer::from_shaders(&gpu, &shaders).expect("a renderer with the f16 stage");
    // The files are the full program, so every object gets every effect on both sides.
    let mut scene = Scene::default_scene()
        .with_resolution(640, 360)
        .expect("640x360");
    for object in &mut scene.objects {
        object.effects = Effects::ALL;
    }
    let frame = renderer
        .render(&scene, &RenderOptions { outline: true })
        .expect("the GPU renders")
        .image;
    let emulated = emulated_toon_fragment(Precision::F16).expect("the emulated f16 stage");
    let reference = render_with(&scene, &SimOptions::default(), &emulated.as_fragment())
        .expect("the simulator renders");
    let agreement = Agreement::of(&reference, &frame);
    let single =
        toon_core::sim::render(&scene, &SimOptions::default()).expect("the simulator renders");
    let against_f32 = Agreement::of(&single, &frame);
    println!("f16 on the GPU against the emulated f16 stage: {agreement}");
    println!("f16 on the GPU against the f32 quad twins: {against_f32}");
    // What the GPU computes is the f16 arithmetic: pixels beyond the 8-bit tolerance
    // are fewer than half of those against the f32 stage.
    assert!(
        (1.0 - agreement.within) * 2.0 < 1.0 - against_f32.within,
        "the GPU's f16 frame should be closer to the f16 emulation ({agreement}) than to f32 ({against_f32})"
    );
    // Tolerances: as the agreement tests' for whole-pixel differences (FAR, the same
    // hard edges), but 99 % rather than 99.5 % within 2/255: a GPU's f16 operations
    // need not be the emulator's correctly rounded ones (Vulkan lets a driver fuse
    // multiply-adds and bounds f16 division, square roots and transcendentals by a few
    // ULP), and a binary16 ULP of the halftone's cell phase is 1/51 of a cell at 80
    // cells per screen, so where f16 moves a dot edge, one ULP moves it by a pixel.
    assert!(
        agreement.within >= 0.99 && agreement.far <= MAX_FAR_SHARE,
        "{agreement}"
    );
}

fn wgpu_f16() -> wgpu::Features {
    wgpu::Features::SHADER_F16
}
