//! What a host must set up for a pass that the IR cannot say: how each texture's texels
//! are encoded, each sampler's filtering and addressing, and the pipeline state the
//! pass is drawn with. The program that builds a pass records it here
//! ([`PassModule::host`](super::PassModule::host)); `interface.json` writes it out, so
//! a host can bind everything from the manifest alone.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::dsl::texture::{AddressMode, ColorSpace, Filter, Sampler};
use crate::ir::declare::{Declarations, Semantic, StructDecl};

/// The host-side set-up of one pass: what its program declared besides the IR. A
/// program declared with [`crate::declare::Program`] fills it from the source's
/// attributes; it is empty (the default) for a module one wraps oneself with
/// [`PassModule::new`](super::PassModule::new), and the manifest then says `null` where
/// it would describe the set-up.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct HostSetup {
    /// Per resource binding `(group, binding)`.
    pub bindings: BTreeMap<(u32, u32), BindingSetup>,
    /// How the pass is drawn.
    pub pipeline: Option<PipelineState>,
    /// What each DSL struct type declares of its members (semantics, `#[range]`
    /// contracts, colour spaces) and, for a uniform block type with a `Default`, its
    /// default bytes, by type name.
    pub structs: BTreeMap<String, StructDecl>,
    /// The semantics of location-bound entry point parameters, by (entry point,
    /// parameter).
    pub inputs: BTreeMap<(String, String), Semantic>,
}

impl HostSetup {
    /// The set-up a module's source declared ([`crate::ir::ModuleBuilder::declarations`]),
    /// drawn with `pipeline`.
    pub fn declared(declarations: Declarations, pipeline: Option<PipelineState>) -> Self {
        HostSetup {
            bindings: declarations.bindings,
            pipeline,
            structs: declarations.structs,
            inputs: declarations.inputs,
        }
    }

    /// The declared range of member `member` of uniform struct `ty`, if any: what
    /// `UniformBlock::to_bytes` keeps it in, and a host writing its own bytes must.
    pub fn member_range(&self, ty: &str, member: &str) -> Option<crate::ir::MemberRange> {
        self.member(ty, member)?.range
    }

    /// What member `member` of struct type `ty` declares, if the struct was declared to
    /// the DSL.
    pub fn member(&self, ty: &str, member: &str) -> Option<&crate::ir::declare::MemberDecl> {
        self.structs
            .get(ty)?
            .members
            .iter()
            .find(|m| m.name == member)
    }

    /// The colour space a texture binding expects, if recorded.
    pub fn color_space(&self, group: u32, binding: u32) -> Option<ColorSpace> {
        match self.bindings.get(&(group, binding)) {
            Some(BindingSetup::Texture { color_space }) => Some(*color_space),
            _ => None,
        }
    }

    /// The state a sampler binding must have, if recorded.
    pub fn sampler(&self, group: u32, binding: u32) -> Option<Sampler> {
        match self.bindings.get(&(group, binding)) {
            Some(BindingSetup::Sampler(sampler)) => Some(*sampler),
            _ => None,
        }
    }
}

pub use crate::ir::declare::BindingSetup;

/// Which faces a pass culls (its front faces are counter-clockwise on screen, WebGPU's
/// default).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CullFace {
    /// Nothing is culled.
    None,
    /// Front faces are culled (the inverted hull of an outline pass).
    Front,
    /// Back faces are culled.
    Back,
}

/// How a pass's colour meets what is already in the target.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Blend {
    /// The colour is written as it is (every pass of the chapter's program).
    #[default]
    Replace,
    /// Blended by its alpha `a`: colour `src * a + dst * (1 - a)`, alpha
    /// `a + dst_alpha * (1 - a)` (WebGPU's `SrcAlpha, OneMinusSrcAlpha` for colour and
    /// `One, OneMinusSrcAlpha` for alpha), so an opaque target stays opaque.
    Alpha,
}

impl Blend {
    /// Whether this is [`Blend::Replace`] (left out of `interface.json`).
    pub fn is_replace(&self) -> bool {
        *self == Blend::Replace
    }
}

/// The fixed-function state a pass is drawn with.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct PipelineState {
    /// The pass's place in the frame: passes are drawn per object in increasing order.
    pub order: u32,
    /// Faces culled.
    pub cull: CullFace,
    /// The depth comparison (`less`, `less-equal`, ..., wgpu's spelling), or `None`
    /// without a depth test.
    pub depth_compare: Option<String>,
    /// Whether the pass writes depth.
    pub depth_write: bool,
    /// The colour target's format in wgpu's spelling (e.g. `rgba8unorm`).
    pub color_format: String,
    /// What the fragment stage writes: `display` when the shader already encodes for
    /// display (then the target must not be an sRGB format, or the curve is applied
    /// twice), `linear` when the target should encode.
    pub color_encoding: String,
    /// How the colour is blended; absent from `interface.json` when it is written as is.
    #[serde(default, skip_serializing_if = "Blend::is_replace")]
    pub blend: Blend,
}

/// The manifest's spelling of a colour space.
pub(crate) fn color_space_name(space: ColorSpace) -> &'static str {
    match space {
        ColorSpace::Srgb => "srgb",
        ColorSpace::Linear => "linear",
    }
}

/// The manifest's spelling of a filter (wgpu's `FilterMode`).
pub(crate) fn filter_name(filter: Filter) -> &'static str {
    match filter {
        Filter::Nearest => "nearest",
        Filter::Linear => "linear",
    }
}

/// The manifest's spelling of an address mode (wgpu's `AddressMode`).
pub(crate) fn address_name(address: AddressMode) -> &'static str {
    match address {
        AddressMode::Repeat => "repeat",
        AddressMode::ClampToEdge => "clamp-to-edge",
    }
}
