//! Source locations of DSL code and the errors the IR stage reports with them.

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
