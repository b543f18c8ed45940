//! What a SPIR-V stage costs in code: its instructions after `spirv-opt -O`, counted
//! inside functions. `toon variants` and `toon accuracy` report this count.
//!
//! The count is the instructions from the module's first `OpFunction` to its end, what
//! `spirv-dis` lists from the first `OpFunction` line on: the code a driver compiles.
//! The declarations before it (capabilities, names, decorations, types, constants,
//! global variables) are left out, since debug names and the interface move them without
//! changing the code.

use std::path::Path;

/// `OpFunction`'s opcode.
const OP_FUNCTION: u16 = 54;

/// The instructions inside functions ([`function_instruction_count`]) of `spirv` after
/// `spirv-opt -O` ([`optimize`]), working in the folder `scratch`. The error says what
/// went wrong, e.g. that `spirv-opt` is not installed.
pub fn optimized_function_instruction_count(spirv: &[u8], scratch: &Path) -> Result<usize, String> {
    function_instruction_count(&optimize(spirv, scratch)?)
}

/// The number of instructions inside the functions of a SPIR-V binary (little-endian
/// words, as `toon emit` writes them): from the first `OpFunction` to the end (0 for a
/// module without functions). The error says what is malformed.
pub fn function_instruction_count(bytes: &[u8]) -> Result<usize, String> {
    let opcodes = opcodes(bytes)?;
    Ok(opcodes
        .iter()
        .position(|&op| op == OP_FUNCTION)
        .map_or(0, |first| opcodes.len() - first))
}

/// The opcode of each instruction of a SPIR-V binary, after its five-word header: each
/// instruction's first word holds its length in words in its high 16 bits and its opcode
/// in the low 16. The error says what is malformed.
fn opcodes(bytes: &[u8]) -> Result<Vec<u16>, String> {
    if !bytes.len().is_multiple_of(4) || bytes.len() < 20 {
        return Err("not a SPIR-V binary (its length is not a whole number of words)".to_owned());
    }
    let words: Vec<u32> = bytes
        .chunks_exact(4)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    if words[0] != 0x0723_0203 {
        return Err("not a SPIR-V binary (no magic number)".to_owned());
    }
    let mut at = 5;
    let mut opcodes = Vec::new();
    while at < words.len() {
        let length = (words[at] >> 16) as usize;
        if length == 0 {
            return Err(format!("a SPIR-V instruction of length 0 at word {at}"));
        }
        opcodes.push((words[at] & 0xffff) as u16);
        at += length;
    }
    if at != words.len() {
        return Err("the last SPIR-V instruction runs past the end".to_owned());
    }
    Ok(opcodes)
}

/// `spirv` after `spirv-opt -O` (SPIRV-Tools, which must be on the `PATH`), working in
/// the folder `scratch`. The error says what went wrong, e.g. that `spirv-opt` is not
/// installed.
fn optimize(spirv: &[u8], scratch: &Path) -> Result<Vec<u8>, String> {
    std::fs::create_dir_all(scratch)
        .map_err(|e| format!("cannot create {}: {e}", scratch.display()))?;
    let input = scratch.join("in.spv");
    let output = scratch.join("out.spv");
    std::fs::write(&input, spirv).map_err(|e| format!("cannot write {}: {e}", input.display()))?;
    let run = std::process::Command::new("spirv-opt")
        .arg("-O")
        .arg(&input)
        .arg("-o")
        .arg(&output)
        .output()
        .map_err(|e| {
            format!("cannot run spirv-opt ({e}); install SPIRV-Tools (Debian: spirv-tools)")
        })?;
    if !run.status.success() {
        return Err(format!(
            "spirv-opt -O failed: {}",
            String::from_utf8_lossy(&run.stderr).trim()
        ));
    }
    std::fs::read(&output).map_err(|e| format!("cannot read {}: {e}", output.display()))
}

#[cfg(test)]
mod tests {
    use super::*;
    use toon_core::export::{emit, Target};
    use toon_core::program::effects::Effects;
    use toon_core::program::TOON_PASS;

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

    /// The toon pass's fragment stage of the program with `effects`, as `toon emit`
    /// writes it.
    fn toon_fragment(effects: Effects) -> Vec<u8> {
        let passes = toon_core::program::program_for(effects, "x").unwrap();
        let toon = format!("{TOON_PASS}.frag.spv");
        emit(&passes, &[Target::Spirv])
            .unwrap()
            .into_iter()
            .find(|f| f.name == toon)
            .unwrap()
            .contents
    }

    #[test]
    fn the_full_program_has_fewer_instructions_inside_functions_than_in_all() {
        let spirv = toon_fragment(Effects::ALL);
        let inside = function_instruction_count(&spirv).unwrap();
        let all = opcodes(&spirv).unwrap().len();
        assert!(inside > 100 && inside < all, "{inside} of {all}");
    }

    #[test]
    fn removing_an_effect_shrinks_the_optimised_fragment_shader() {
        let scratch = std::env::temp_dir().join(format!("toon-spirv-size-{}", std::process::id()));
        let instructions = |effects: Effects| {
            optimized_function_instruction_count(&toon_fragment(effects), &scratch)
                .unwrap_or_else(|e| panic!("{e}; scripts/test installs spirv-tools"))
        };
        let full = instructions(Effects::ALL);
        for effect in Effects::EACH {
            if effect == Effects::OUTLINE {
                continue; // a pass of its own: the saving is the whole outline pass
            }
            let without = instructions(Effects::ALL.without(effect));
            println!("without {effect}: {without} instructions (full program {full})");
            assert!(without < full, "without {effect}: {without} >= {full}");
        }
        let _ = std::fs::remove_dir_all(&scratch);
    }
}
