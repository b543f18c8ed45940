//! The one error type of the GPU side.
//!
//! Messages are plain strings rather than wrapped wgpu errors so that `GpuError` is
//! `Send + Sync` (wgpu's own error type is not) and converts into `anyhow::Error`.

use toon_core::naga;

/// Why a GPU operation could not be done; each message says what to do about it.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No Vulkan or GL adapter could be opened.
    #[error(
        "no GPU adapter found ({tried}). Install a Vulkan driver: on Debian or Ubuntu \
         `apt-get install mesa-vulkan-drivers libvulkan1` provides a software one \
         (lavapipe) that needs no GPU or display; or run scripts/test, which sets up the \
         test environment"
    )]
    NoAdapter {
        /// Each backend tried and why it gave no adapter.
        tried: String,
    },
    /// An adapter was found but would not open a device.
    #[error("the adapter `{adapter}` would not create a device: {message}")]
    RequestDevice {
        /// The adapter's name.
        adapter: String,
        /// wgpu's reason.
        message: String,
    },
    /// naga's validator rejected the module before it reached wgpu.
    #[error("the naga module does not validate: {0}")]
    InvalidModule(String),
    /// The module has no entry point with the requested name and stage.
    #[error("the module has no {stage:?} entry point named `{name}` (entry points: {available})")]
    MissingEntryPoint {
        /// The stage that was asked for.
        stage: naga::ShaderStage,
        /// The name that was asked for.
        name: String,
        /// The module's entry points, as `name (stage)`.
        available: String,
    },
    /// The entry points use a resource the caller gave no data for.
    #[error(
        "the module uses `{name}` at @group({group}) @binding({binding}) ({declared}), \
         but no binding was given for it"
    )]
    MissingBinding {
        /// Bind group index.
        group: u32,
        /// Binding index within the group.
        binding: u32,
        /// The global variable's name in the module.
        name: String,
        /// What the module declares there.
        declared: String,
    },
    /// A binding was given where the module declares no resource, usually a wrong index.
    #[error(
        "a {given} was given for @group({group}) @binding({binding}), but the module \
         declares no resource there (it declares: {declared})"
    )]
    UnknownBinding {
        /// Bind group index.
        group: u32,
        /// Binding index within the group.
        binding: u32,
        /// What kind of binding was given.
        given: &'static str,
        /// Every (group, binding) the module declares, with names.
        declared: String,
    },
    /// The given binding is of a different kind than the module's global, or its data
    /// does not fit it.
    #[error("`{name}` at @group({group}) @binding({binding}) is {declared}, but {problem}")]
    BindingMismatch {
        /// Bind group index.
        group: u32,
        /// Binding index within the group.
        binding: u32,
        /// The global variable's name in the module.
        name: String,
        /// What the module declares there.
        declared: String,
        /// What is wrong with what was given.
        problem: String,
    },
    /// The caller's draw description is inconsistent in itself.
    #[error("invalid draw: {0}")]
    InvalidDraw(String),
    /// wgpu reported a validation, internal or out-of-memory error.
    #[error("wgpu rejected the {during}: {message}")]
    Wgpu {
        /// What was being done.
        during: &'static str,
        /// wgpu's message.
        message: String,
    },
    /// Waiting for the GPU or mapping the read-back buffer failed.
    #[error("reading the rendered image back failed: {0}")]
    Readback(String),
}

impl GpuError {
    pub(crate) fn from_wgpu(during: &'static str, error: &wgpu::Error) -> Self {
        GpuError::Wgpu {
            during,
            message: error_chain(error),
        }
    }
}

/// An error and its sources on one line, because wgpu and naga keep the useful detail
/// (which binding, which expression) in the sources.
pub(crate) fn error_chain(error: &dyn std::error::Error) -> String {
    let mut text = error.to_string();
    let mut source = error.source();
    while let Some(cause) = source {
        let cause_text = cause.to_string();
        if !text.contains(&cause_text) {
            text.push_str(": ");
            text.push_str(&cause_text);
        }
        source = cause.source();
    }
    text
}
