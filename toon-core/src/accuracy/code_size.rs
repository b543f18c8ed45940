//! What a variant costs in shader code starts from the SPIR-V of the toon pass's
//! fragment stage as the variant runs it; `toon accuracy` and `toon variants` count its
//! instructions after `spirv-opt -O`.

use crate::export::{self, Target};
use crate::ir::demote_f16::{demote_f16, CAPABILITIES};
use crate::program::effects::Effects;
use crate::program::numerics::Numerics;

use super::{Arithmetic, Variant};

/// The SPIR-V of the toon pass's fragment stage of the full program (every effect on)
/// as `variant` runs it: for f32, the file `toon emit` writes for the program built with
/// the variant's numerics (`program::program_with`); for f16, that pass with `toon_fs`
/// demoted to f16 (`ir::demote_f16`, what the GPU runs with `SHADER_F16`), written as
/// SPIR-V 1.3; for `mediump`, the f32 file (the qualifier is GLSL ES's; SPIR-V has no
/// such program). The error says which step failed.
pub fn toon_fragment_spirv(variant: &Variant) -> Result<Vec<u8>, String> {
    match variant.arithmetic {
        Arithmetic::F32 | Arithmetic::Mediump => f32_toon_fragment_spirv(variant.numerics),
        Arithmetic::F16 => f16_toon_fragment_spirv(variant.numerics),
    }
}

fn toon_pass(numerics: Numerics) -> Result<Vec<crate::export::PassModule>, String> {
    crate::program::program_with(Effects::ALL, numerics, "accuracy")
        .map_err(|e| format!("could not build the program ({numerics}): {e}"))
}

fn f32_toon_fragment_spirv(numerics: Numerics) -> Result<Vec<u8>, String> {
    let passes = toon_pass(numerics)?;
    let files = export::emit(&passes, &[Target::Spirv])
        .map_err(|e| format!("could not export the program ({numerics}): {e}"))?;
    files
        .into_iter()
        .find(|f| f.name == "toon.frag.spv")
        .map(|f| f.contents)
        .ok_or_else(|| "the export wrote no toon.frag.spv".to_owned())
}

fn f16_toon_fragment_spirv(numerics: Numerics) -> Result<Vec<u8>, String> {
    let passes = toon_pass(numerics)?;
    let toon = passes
        .iter()
        .find(|p| p.name == crate::program::TOON_PASS)
        .ok_or_else(|| "the program has no toon pass".to_owned())?;
    let demoted = demote_f16(&toon.module, crate::program::toon::toon_fs::NAME)
        .map_err(|e| format!("could not demote toon_fs to f16: {e}"))?;
    let info = crate::ir::validate(&demoted.module, CAPABILITIES).map_err(|e| {
        format!(
            "the f16 module does not validate: {}",
            crate::ir::describe_validation_error(&e)
        )
    })?;
    let options = naga::back::spv::Options {
        // SPIR-V 1.3 folds in SPV_KHR_16bit_storage, which the writer asks for with f16.
        lang_version: (1, 3),
        use_storage_input_output_16: false,
        flags: naga::back::spv::WriterFlags::CLAMP_FRAG_DEPTH,
        ..naga::back::spv::Options::default()
    };
    let pipeline = naga::back::spv::PipelineOptions {
        shader_stage: naga::ShaderStage::Fragment,
        entry_point: demoted.function.clone(),
    };
    let words = naga::back::spv::write_vec(&demoted.module, &info, &options, Some(&pipeline))
        .map_err(|e| format!("could not write the f16 SPIR-V: {e}"))?;
    Ok(words.iter().flat_map(|w| w.to_le_bytes()).collect())
}
