//! Source locations of DSL code, the errors the IR stage reports with them, and naga's
//! validation with its errors as one message: the one place toon runs naga's validator.

use std::fmt;

/// Where a construct was written in Rust source: every builder call carries one, so an
/// error found while lowering or validating names the line the user wrote.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Loc {
    /// Source file, as `file!()` gives it.
    pub file: &'static str,
    /// 1-based line.
    pub line: u32,
    /// 1-based column.
    pub column: u32,
}

impl Loc {
    /// A location (the macro passes `file!()`, `line!()`, `column!()` spanned at the token).
    pub const fn new(file: &'static str, line: u32, column: u32) -> Self {
        Loc { file, line, column }
    }
}

impl fmt::Display for Loc {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file, self.line, self.column)
    }
}

/// A failure to turn DSL functions into a valid naga module.
#[derive(Debug, Clone, thiserror::Error)]
pub enum IrError {
    /// Lowering met something it cannot express (reported at the Rust construct).
    #[error("{loc}: in shader function `{function}`: {message}")]
    Lowering {
        /// The DSL function being built.
        function: String,
        /// Where the construct was written.
        loc: Loc,
        /// What went wrong and what to write instead.
        message: String,
    },
    /// naga's validator rejected the module; `locations` are the Rust lines of the
    /// expressions and statements the validator pointed at.
    #[error("naga validation failed: {message}{}", fmt_locations(locations))]
    Validation {
        /// The validator's message chain.
        message: String,
        /// Rust source locations with the validator's labels.
        locations: Vec<(Loc, String)>,
    },
}

fn fmt_locations(locations: &[(Loc, String)]) -> String {
    locations
        .iter()
        .map(|(loc, label)| format!("\n  at {loc}: {label}"))
        .collect()
}

/// Runs naga's validator, with every check, over `module` as `capabilities` allow: the one
/// place toon validates a module. The error keeps naga's spans; pass it to
/// [`describe_validation_error`] for a message.
#[allow(
    clippy::result_large_err,
    reason = "naga's own error, returned as naga's validator returns it"
)]
pub fn validate(
    module: &naga::Module,
    capabilities: naga::valid::Capabilities,
) -> Result<naga::valid::ModuleInfo, naga::WithSpan<naga::valid::ValidationError>> {
    on_a_deep_stack(|| {
        naga::valid::Validator::new(naga::valid::ValidationFlags::all(), capabilities)
            .validate(module)
    })
}

/// An error and every cause in its chain, joined by `: `.
pub fn error_chain(err: &dyn std::error::Error) -> String {
    let mut message = err.to_string();
    let mut cause = err.source();
    while let Some(next) = cause {
        message.push_str(": ");
        message.push_str(&next.to_string());
        cause = next.source();
    }
    message
}

/// naga's validation message with every cause in its chain and the labels of its spans.
/// (The module has no source text of its own to point into, so the spans cannot be
/// rendered as source excerpts; their labels name the offending handles.)
pub fn describe_validation_error<E: std::error::Error>(err: &naga::WithSpan<E>) -> String {
    let mut message = error_chain(err.as_inner());
    for (_, label) in err.spans() {
        if !label.is_empty() {
            message.push_str(&format!(" [at {label}]"));
        }
    }
    message
}

/// Runs `f` on a stack with room for naga's passes over a deeply nested module: the
/// validator and the back ends recurse once per nested block (two frames of about 20 KB
/// each in a debug build), and a generated `else if` chain of a thousand branches nests
/// a thousand deep. The stack is reserved, not used, until a deep module needs it; on
/// it, a nested call runs in place.
pub fn on_a_deep_stack<R>(f: impl FnOnce() -> R) -> R {
    /// Enough for 5,000 nested blocks in a debug build.
    const DEEP_STACK: usize = 256 << 20;
    /// What is left when a nested call runs in place rather than on a stack of its own.
    const RED_ZONE: usize = DEEP_STACK / 2;
    stacker::maybe_grow(RED_ZONE, DEEP_STACK, f)
}
