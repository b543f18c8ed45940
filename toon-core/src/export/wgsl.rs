//! WGSL, for WebGPU and wgpu.

use super::{header, CheckedPass, ExportError};
use naga::valid::Capabilities;

/// Writes the pass as WGSL and reads the text back through naga's front end and
/// validator. The validator does not notice expressions that were never emitted, but the
/// round trip does, so an IR bug surfaces here with a message instead of in a driver.
pub(super) fn write(pass: &CheckedPass<'_>) -> Result<String, ExportError> {
    let body = naga::back::wgsl::write_string(
        pass.module(),
        &pass.info,
        naga::back::wgsl::WriterFlags::empty(),
    )
    .map_err(|e| pass.backend_error("WGSL", e))?;

    // The manifest gives the entry points' IR names as their WGSL names; naga's namer
    // renames one that WGSL reserves (`loop`) or cannot spell (non-ASCII), and a host
    // would then look for a function the file does not have.
    for ep in &pass.module().entry_points {
        if !body.contains(&format!("fn {}(", ep.name)) {
            return Err(pass.backend_error(
                "WGSL",
                format!(
                    "the entry point `{}` cannot keep its name in WGSL (a reserved word or \
                     not ASCII), and the manifest gives that name; rename the Rust function",
                    ep.name
                ),
            ));
        }
    }
    let text = format!("{}{body}", header(pass.pass, "WGSL"));
    let round_trip = |message: String| ExportError::WgslRoundTrip {
        pass: pass.name().to_owned(),
        message,
    };
    let reparsed =
        naga::front::wgsl::parse_str(&text).map_err(|e| round_trip(e.emit_to_string(&text)))?;
    crate::ir::validate(&reparsed, Capabilities::default())
        .map_err(|e| round_trip(e.emit_to_string(&text)))?;
    Ok(text)
}
