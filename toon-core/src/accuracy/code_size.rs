//! What a variant costs in shader code: the SPIR-V instructions of the toon pass's
//! fragment stage after `spirv-opt -O`, counted inside functions.
//!
//! The count is the instructions from the module's first `OpFunction` to its end, what
//! `spirv-dis` lists from the first `OpFunction` line on: the code a driver compiles.
//! The declarations before it (capabilities, names, decorations, types, constants,
//! global variables) are left out, since the debug names and the interface move them
//! without changing the code.

use std::path::Path;

use crate::export::{self, Target};
use crate::ir::demote_f16::{demote_f16, CAPABILITIES};
use crate::program::effects::Effects;
use crate::program::numerics::Numerics;

use super::{Arithmetic, Variant};

/// The number of instructions inside the functions of a SPIR-V binary (from the first
/// `OpFunction` on): [`crate::export::spirv_function_instruction_count`].
pub use crate::export::spirv_function_instruction_count as function_instruction_count;

/// The instructions inside functions ([`function_instruction_count`]) of `spirv` after
/// `spirv-opt -O` ([`crate::export::optimize_spirv`]).
pub fn optimized_function_instruction_count(spirv: &[u8], scratch: &Path) -> Result<usize, String> {
    function_instruction_count(&crate::export::optimize_spirv(spirv, scratch)?)
}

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
        .find(|p| p.name == "toon")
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A module of `body` words after the header.
    fn module(body: &[u32]) -> Vec<u8> {
        [0x0723_0203, 0x0001_0000, 0, 100, 0]
            .iter()
            .chain(body)
            .flat_map(|w| w.to_le_bytes())
            .collect()
    }

    #[test]
    fn only_instructions_from_the_first_op_function_on_are_counted() {
        // OpCapability Shader (2 words), OpFunction (5), OpLabel (2), OpReturn (1),
        // OpFunctionEnd (1).
        let body = [
            2 << 16 | 17,
            1,
            5 << 16 | 54, // OpFunction
            1,
            2,
            0,
            3,
            2 << 16 | 248,
            4,
            1 << 16 | 253,
            1 << 16 | 56,
        ];
        assert_eq!(function_instruction_count(&module(&body)), Ok(4));
        assert_eq!(function_instruction_count(&module(&body[..2])), Ok(0));
        assert!(function_instruction_count(&module(&body[..4])).is_err());
        assert!(function_instruction_count(&module(&[0])).is_err());
        assert!(function_instruction_count(&[1, 2, 3]).is_err());
    }

    #[test]
    fn the_full_program_has_fewer_instructions_inside_functions_than_in_all() {
        let default = super::super::variants().remove(0);
        let spirv = toon_fragment_spirv(&default).unwrap();
        let inside = function_instruction_count(&spirv).unwrap();
        let all = export::spirv_instruction_count(&spirv).unwrap();
        assert!(inside > 100 && inside < all, "{inside} of {all}");
    }
}
