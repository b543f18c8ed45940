//! Why a module could not be emulated, or a run could not start.

use super::value::ResourceSlot;

/// An emulation that could not be built or run. Every construct the emulator does not
/// handle is reported here, naming the function and the construct; nothing panics.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum EmulateError {
    /// The module did not pass naga's validator (the emulator relies on its types).
    #[error("the module does not validate: {message}")]
    Invalid {
        /// naga's message.
        message: String,
    },
    /// No entry point or function of that name.
    #[error("the module has no entry point or function named `{name}`; it has: {available}")]
    NotFound {
        /// The name asked for.
        name: String,
        /// The names there are, comma-separated.
        available: String,
    },
    /// An IR construct outside what the emulator implements.
    #[error("function `{function}`: {construct} is not supported by the emulator")]
    Unsupported {
        /// The function the construct is in.
        function: String,
        /// What it is.
        construct: String,
    },
    /// The arguments do not fit the function's parameters.
    #[error("function `{function}`: {message}")]
    Arguments {
        /// The function run.
        function: String,
        /// What does not fit.
        message: String,
    },
    /// A resource the function reads is not bound, or is bound as something else.
    #[error("function `{function}` reads {slot}, which {problem}")]
    Binding {
        /// The function run.
        function: String,
        /// The resource.
        slot: ResourceSlot,
        /// What is wrong with it.
        problem: String,
    },
    /// A loop ran past the emulator's iteration limit (the DSL's loops are bounded, so
    /// this is IR from elsewhere).
    #[error("function `{function}`: a loop ran more than {limit} iterations")]
    LoopLimit {
        /// The function run.
        function: String,
        /// The limit.
        limit: u32,
    },
}
