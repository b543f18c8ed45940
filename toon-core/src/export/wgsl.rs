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
