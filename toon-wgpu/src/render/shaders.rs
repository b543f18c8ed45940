//! Where the renderer's shaders come from: the naga IR of `toon_core::program`, or the
//! files `toon emit` writes (WGSL text, or SPIR-V binaries, with `interface.json`).
//!
//! Drawing the emitted files themselves, and comparing the frame with the CPU
//! simulator, is what shows that the files a user ships render the same picture as the
//! IR they were written from. The files are read by naga's front ends, never replaced
//! by the IR in memory, and nothing about their bindings is reflected from a module:
//! the manifest is checked against the fixed layout the renderer binds
//! ([`super::pipelines::interface_slots`]), and wgpu checks each compiled stage against
//! that layout when it makes the pipelines.
//!
//! WGSL goes to wgpu as text (`ShaderSource::Wgsl`). SPIR-V goes through naga's SPIR-V
//! front end, the one behind wgpu's `ShaderSource::SpirV`, but with
//! `adjust_coordinate_space` on, and reaches wgpu as the module it read. toon's SPIR-V
//! is written for a Vulkan host: its vertex stages negate Y (docs/interface.md).
//! `ShaderSource::SpirV` keeps that negation, because wgpu expects WebGPU's clip space
//! of every shader, and wgpu's Vulkan viewport flips Y once more, so the frame would
//! come out upside down with reversed winding. Drawing mirrored and flipping the image
//! back is not the same picture either: in a mirrored frame `ddy` changes sign, and the
//! halftone's `length(ddx - ddy)` becomes `length(ddx + ddy)` (on the test scenes 0.7
//! to 4.5 % of pixels then differ from the simulator by more than 2/255, where 0.5 % is
//! allowed). The front end's option undoes exactly the negation the writer added, so
//! everything else in the binary is drawn as it stands.

use std::borrow::Cow;
use std::fmt;
use std::path::{Path, PathBuf};

use toon_core::export::interface::{Interface, PassInterface, StagePair, SCHEMA};
use toon_core::naga;

use crate::gpu::error::error_chain;
use crate::gpu::offscreen::ErrorScope;
use crate::gpu::{Gpu, GpuError};

use super::pipelines::{
    interface_slots, PassStages, Pipelines, Slot, StageModule, VERTEX_ATTRIBUTES,
};
use super::TOON_FRAGMENT_ENTRY;

/// The manifest `toon emit` writes next to the shaders.
pub const INTERFACE_FILE: &str = "interface.json";

use toon_core::program::{OUTLINE_PASS, TOON_PASS};

/// One emitted shader file: its name as `toon emit` writes it, and how errors about
/// compiling it are introduced (wgpu's error type wants a `&'static str`).
#[derive(Clone, Copy, Debug)]
struct ShaderFile {
    name: &'static str,
    during: &'static str,
}

macro_rules! shader_file {
    ($name:literal) => {
        ShaderFile {
            name: $name,
            during: concat!("shader `", $name, "`"),
        }
    };
}

const OUTLINE_WGSL: ShaderFile = shader_file!("outline.wgsl");
const TOON_WGSL: ShaderFile = shader_file!("toon.wgsl");
const OUTLINE_VERT_SPV: ShaderFile = shader_file!("outline.vert.spv");
const OUTLINE_FRAG_SPV: ShaderFile = shader_file!("outline.frag.spv");
const TOON_VERT_SPV: ShaderFile = shader_file!("toon.vert.spv");
const TOON_FRAG_SPV: ShaderFile = shader_file!("toon.frag.spv");

/// An emitted target the renderer can draw with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShaderFormat {
    /// `P.wgsl`: one file per pass, both entry points in it.
    Wgsl,
    /// `P.vert.spv`, `P.frag.spv`: one binary per stage.
    SpirV,
}

impl ShaderFormat {
    /// The name `toon emit --target` knows the format by.
    pub const fn target_name(self) -> &'static str {
        match self {
            ShaderFormat::Wgsl => "wgsl",
            ShaderFormat::SpirV => "spirv",
        }
    }

    /// The format's usual name, e.g. `SPIR-V`.
    pub const fn label(self) -> &'static str {
        match self {
            ShaderFormat::Wgsl => "WGSL",
            ShaderFormat::SpirV => "SPIR-V",
        }
    }

    /// The files [`ShaderSet::from_dir`] reads for this format, manifest first.
    pub fn file_names(self) -> Vec<&'static str> {
        let shaders: &[ShaderFile] = match self {
            ShaderFormat::Wgsl => &[OUTLINE_WGSL, TOON_WGSL],
            ShaderFormat::SpirV => &[
                OUTLINE_VERT_SPV,
                OUTLINE_FRAG_SPV,
                TOON_VERT_SPV,
                TOON_FRAG_SPV,
            ],
        };
        std::iter::once(INTERFACE_FILE)
            .chain(shaders.iter().map(|file| file.name))
            .collect()
    }
}

/// The shaders of the renderer's two passes.
#[derive(Clone, PartialEq)]
pub enum ShaderSet {
    /// `toon_core::program`'s naga IR, handed to wgpu as it is (`ShaderSource::Naga`).
    Ir,
    /// Emitted WGSL, compiled from the text by wgpu (`ShaderSource::Wgsl`).
    WgslText {
        /// `outline.wgsl`.
        outline: String,
        /// `toon.wgsl`.
        toon: String,
        /// `interface.json`: entry point names (`entry_points.wgsl`) and bindings.
        interface: Interface,
    },
    /// Emitted SPIR-V, read by naga's SPIR-V front end with the Vulkan Y flip undone.
    SpirV {
        /// `outline.vert.spv`.
        outline_vert: Vec<u32>,
        /// `outline.frag.spv`.
        outline_frag: Vec<u32>,
        /// `toon.vert.spv`.
        toon_vert: Vec<u32>,
        /// `toon.frag.spv`.
        toon_frag: Vec<u32>,
        /// `interface.json`: entry point names (`entry_points.spirv`) and bindings.
        interface: Interface,
    },
}

impl fmt::Debug for ShaderSet {
    /// Sizes rather than whole shaders, which would bury everything else in a message.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ShaderSet::Ir => f.write_str("ShaderSet::Ir"),
            ShaderSet::WgslText { outline, toon, .. } => f
                .debug_struct("ShaderSet::WgslText")
                .field("outline_bytes", &outline.len())
                .field("toon_bytes", &toon.len())
                .finish_non_exhaustive(),
            ShaderSet::SpirV {
                outline_vert,
                outline_frag,
                toon_vert,
                toon_frag,
                ..
            } => f
                .debug_struct("ShaderSet::SpirV")
                .field("outline_vert_words", &outline_vert.len())
                .field("outline_frag_words", &outline_frag.len())
                .field("toon_vert_words", &toon_vert.len())
                .field("toon_frag_words", &toon_frag.len())
                .finish_non_exhaustive(),
        }
    }
}

/// An emitted file that could not be read as what it should be.
#[derive(Debug, thiserror::Error)]
#[error("`{}`: {problem}", path.display())]
pub struct ShaderFileError {
    /// The file.
    pub path: PathBuf,
    /// What is wrong with it, and what to do.
    pub problem: String,
}

impl ShaderSet {
    /// Reads the files `toon emit --target wgsl` (or `spirv`) wrote into `dir`, with
    /// `interface.json`. Only reading and decoding happen here; compiling and checking
    /// the manifest against the renderer happen in
    /// [`GpuRenderer::from_shaders`](super::GpuRenderer::from_shaders).
    pub fn from_dir(dir: impl AsRef<Path>, format: ShaderFormat) -> Result<Self, ShaderFileError> {
        let dir = dir.as_ref();
        let read = |name: &str| -> Result<(PathBuf, Vec<u8>), ShaderFileError> {
            let path = dir.join(name);
            match std::fs::read(&path) {
                Ok(bytes) => Ok((path, bytes)),
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => Err(ShaderFileError {
                    problem: format!(
                        "no such file; `toon emit --target {} --out {}` writes the {} files \
                         ({})",
                        format.target_name(),
                        dir.display(),
                        format.label(),
                        format.file_names().join(", ")
                    ),
                    path,
                }),
                Err(e) => Err(ShaderFileError {
                    problem: format!("could not be read: {e}"),
                    path,
                }),
            }
        };
        let (path, bytes) = read(INTERFACE_FILE)?;
        let interface =
            serde_json::from_slice::<Interface>(&bytes).map_err(|e| ShaderFileError {
                problem: format!("not an interface manifest as `toon emit` writes it: {e}"),
                path,
            })?;
        let text = |file: ShaderFile| {
            let (path, bytes) = read(file.name)?;
            String::from_utf8(bytes).map_err(|e| ShaderFileError {
                problem: format!("not UTF-8 text, so not WGSL: {e}"),
                path,
            })
        };
        let words = |file: ShaderFile| {
            let (path, bytes) = read(file.name)?;
            spirv_words(&bytes).map_err(|problem| ShaderFileError { path, problem })
        };
        Ok(match format {
            ShaderFormat::Wgsl => ShaderSet::WgslText {
                outline: text(OUTLINE_WGSL)?,
                toon: text(TOON_WGSL)?,
                interface,
            },
            ShaderFormat::SpirV => ShaderSet::SpirV {
                outline_vert: words(OUTLINE_VERT_SPV)?,
                outline_frag: words(OUTLINE_FRAG_SPV)?,
                toon_vert: words(TOON_VERT_SPV)?,
                toon_frag: words(TOON_FRAG_SPV)?,
                interface,
            },
        })
    }

    /// The emitted format, or `None` for the IR.
    pub fn format(&self) -> Option<ShaderFormat> {
        match self {
            ShaderSet::Ir => None,
            ShaderSet::WgslText { .. } => Some(ShaderFormat::Wgsl),
            ShaderSet::SpirV { .. } => Some(ShaderFormat::SpirV),
        }
    }

    /// What the shaders are, in words: `naga IR`, `WGSL text`, `SPIR-V binaries`.
    pub fn describe(&self) -> &'static str {
        match self {
            ShaderSet::Ir => "naga IR",
            ShaderSet::WgslText { .. } => "WGSL text",
            ShaderSet::SpirV { .. } => "SPIR-V binaries",
        }
    }

    /// Compiles the shaders on `gpu` and makes the two passes' pipelines.
    pub(super) fn pipelines(&self, gpu: &Gpu) -> Result<Pipelines, GpuError> {
        let stages = match self {
            ShaderSet::Ir => {
                let toon = toon_core::program::toon_module()
                    .map_err(|e| GpuError::InvalidModule(format!("the toon pass: {e}")))?;
                return Pipelines::new(gpu, toon, TOON_FRAGMENT_ENTRY);
            }
            ShaderSet::WgslText {
                outline,
                toon,
                interface,
            } => {
                let (outline_names, toon_names) =
                    check_interface(interface, |entries| &entries.wgsl)?;
                let outline = compile(gpu, OUTLINE_WGSL, wgsl(outline))?;
                let toon = compile(gpu, TOON_WGSL, wgsl(toon))?;
                PassStages {
                    outline_vertex: stage(&outline, &outline_names.vertex),
                    outline_fragment: stage(&outline, &outline_names.fragment),
                    toon_vertex: stage(&toon, &toon_names.vertex),
                    toon_fragment: stage(&toon, &toon_names.fragment),
                }
            }
            ShaderSet::SpirV {
                outline_vert,
                outline_frag,
                toon_vert,
                toon_frag,
                interface,
            } => {
                let (outline_names, toon_names) =
                    check_interface(interface, |entries| &entries.spirv)?;
                let binary = |file, words: &[u32], entry: &str| {
                    compile(gpu, file, spirv(file, words, entry)?)
                };
                let outline_vert = binary(OUTLINE_VERT_SPV, outline_vert, &outline_names.vertex)?;
                let outline_frag = binary(OUTLINE_FRAG_SPV, outline_frag, &outline_names.fragment)?;
                let toon_vert = binary(TOON_VERT_SPV, toon_vert, &toon_names.vertex)?;
                let toon_frag = binary(TOON_FRAG_SPV, toon_frag, &toon_names.fragment)?;
                PassStages {
                    outline_vertex: stage(&outline_vert, &outline_names.vertex),
                    outline_fragment: stage(&outline_frag, &outline_names.fragment),
                    toon_vertex: stage(&toon_vert, &toon_names.vertex),
                    toon_fragment: stage(&toon_frag, &toon_names.fragment),
                }
            }
        };
        Pipelines::build(gpu, stages)
    }
}

fn wgsl(text: &str) -> wgpu::ShaderSource<'_> {
    wgpu::ShaderSource::Wgsl(Cow::Borrowed(text))
}

/// `file`'s binary as naga reads it for wgpu, with the Y negation of Vulkan's clip space
/// undone (see the module's documentation). naga's SPIR-V front end is built because
/// wgpu's `spirv` feature needs it too.
///
/// A binary cut short can still parse: the entry point is declared at the start of the
/// module, and naga drops one whose function is missing. So the module must hold
/// `entry` as well, or the file is reported here rather than by pipeline creation,
/// which cannot name it.
fn spirv(
    file: ShaderFile,
    words: &[u32],
    entry: &str,
) -> Result<wgpu::ShaderSource<'static>, GpuError> {
    let options = naga::front::spv::Options {
        adjust_coordinate_space: true,
        // As wgpu's `ShaderSource::SpirV` reads binaries.
        strict_capabilities: true,
        block_ctx_dump_prefix: None,
    };
    let module = naga::front::spv::Frontend::new(words.iter().copied(), &options)
        .parse()
        .map_err(|e| GpuError::Wgpu {
            during: file.during,
            message: format!(
                "naga's SPIR-V front end cannot read it: {}",
                error_chain(&e)
            ),
        })?;
    if !module.entry_points.iter().any(|e| e.name == entry) {
        return Err(GpuError::Wgpu {
            during: file.during,
            message: format!(
                "naga's SPIR-V front end found no entry point `{entry}` in it (is the file \
                 complete?); emit it again with `toon emit --target spirv`"
            ),
        });
    }
    Ok(wgpu::ShaderSource::Naga(Cow::Owned(module)))
}

fn stage(module: &wgpu::ShaderModule, entry: &str) -> StageModule {
    StageModule {
        module: module.clone(),
        entry: entry.to_owned(),
    }
}

/// One file through wgpu's front end for its format, labelled with the file's name so
/// that wgpu's diagnostics (line and column in the text) name it too.
fn compile(
    gpu: &Gpu,
    file: ShaderFile,
    source: wgpu::ShaderSource<'_>,
) -> Result<wgpu::ShaderModule, GpuError> {
    let device = gpu.device();
    let scope = ErrorScope::push(device);
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(file.name),
        source,
    });
    scope.pop(file.during)?;
    Ok(module)
}

/// A `.spv` file's words: a whole number of little- or big-endian words that start with
/// SPIR-V's magic number.
fn spirv_words(bytes: &[u8]) -> Result<Vec<u32>, String> {
    const MAGIC: u32 = 0x0723_0203;
    if bytes.len() < 20 || !bytes.len().is_multiple_of(4) {
        return Err(format!(
            "{} bytes is not a SPIR-V binary (a header of five 4-byte words, then whole \
             words); emit it again with `toon emit --target spirv`",
            bytes.len()
        ));
    }
    let little: Vec<u32> = bytes
        .chunks_exact(4)
        .map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]]))
        .collect();
    match little[0] {
        MAGIC => Ok(little),
        swapped if swapped.swap_bytes() == MAGIC => {
            Ok(little.into_iter().map(u32::swap_bytes).collect())
        }
        other => Err(format!(
            "starts with {other:#010x}, not SPIR-V's magic number {MAGIC:#010x}; emit it \
             again with `toon emit --target spirv`"
        )),
    }
}

/// Checks `interface` against what the renderer binds and feeds (group 0 as
/// [`interface_slots`], the vertex buffer as `VERTEX_ATTRIBUTES`, one RGBA colour
/// output), and returns the outline and toon passes' entry point names for one target.
fn check_interface(
    interface: &Interface,
    target: impl Fn(&toon_core::export::interface::EntryPoints) -> &StagePair,
) -> Result<(StagePair, StagePair), GpuError> {
    if interface.schema != SCHEMA {
        return Err(GpuError::InvalidDraw(format!(
            "{INTERFACE_FILE} has schema {}, and this renderer reads schema {SCHEMA}; emit \
             the shaders again with this version of toon",
            interface.schema
        )));
    }
    let mut names = Vec::new();
    for pass_name in [OUTLINE_PASS, TOON_PASS] {
        let pass = interface.passes.get(pass_name).ok_or_else(|| {
            GpuError::InvalidDraw(format!(
                "{INTERFACE_FILE} has no pass `{pass_name}` (it has: {}); the renderer \
                 draws the passes `{OUTLINE_PASS}` and `{TOON_PASS}`",
                interface
                    .passes
                    .keys()
                    .map(String::as_str)
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        })?;
        check_pass(pass_name, pass)?;
        names.push(target(&pass.entry_points).clone());
    }
    let toon = names.pop().expect("two passes");
    let outline = names.pop().expect("two passes");
    Ok((outline, toon))
}

fn check_pass(pass_name: &str, pass: &PassInterface) -> Result<(), GpuError> {
    let slots = interface_slots();
    let slot_at = |group: u32, binding: u32| {
        slots
            .iter()
            .find(|&&(b, _)| group == 0 && b == binding)
            .map(|&(_, slot)| slot)
    };
    let mismatch =
        |name: &str, group, binding, declared: String, problem: String| GpuError::BindingMismatch {
            group,
            binding,
            name: name.to_owned(),
            declared: format!("{declared} in {INTERFACE_FILE}'s pass `{pass_name}`"),
            problem,
        };
    let binds = |slot: Option<Slot>| match slot {
        None => "the renderer binds nothing there".to_owned(),
        Some(Slot::Uniform { size }) => {
            format!("the renderer binds a uniform block of {size} bytes there")
        }
        Some(Slot::Texture) => {
            "the renderer binds a filterable, single-sampled 2d float texture there".to_owned()
        }
        Some(Slot::Sampler) => "the renderer binds a filtering sampler there".to_owned(),
    };
    for block in &pass.uniform_blocks {
        let slot = slot_at(block.group, block.binding);
        if slot != Some(Slot::Uniform { size: block.size }) {
            return Err(mismatch(
                &block.name,
                block.group,
                block.binding,
                format!(
                    "a uniform block `{}` of {} bytes",
                    block.type_name, block.size
                ),
                binds(slot),
            ));
        }
    }
    for texture in &pass.textures {
        let slot = slot_at(texture.group, texture.binding);
        let fits = slot == Some(Slot::Texture)
            && texture.dimension == "2d"
            && texture.sample_type == "float"
            && !texture.multisampled;
        if !fits {
            return Err(mismatch(
                &texture.name,
                texture.group,
                texture.binding,
                format!(
                    "a {}{} {} texture",
                    if texture.multisampled {
                        "multisampled "
                    } else {
                        ""
                    },
                    texture.dimension,
                    texture.sample_type
                ),
                binds(slot),
            ));
        }
    }
    for sampler in &pass.samplers {
        let slot = slot_at(sampler.group, sampler.binding);
        if slot != Some(Slot::Sampler) || sampler.comparison {
            return Err(mismatch(
                &sampler.name,
                sampler.group,
                sampler.binding,
                if sampler.comparison {
                    "a comparison sampler".to_owned()
                } else {
                    "a sampler".to_owned()
                },
                binds(slot),
            ));
        }
    }
    for attribute in &pass.vertex_attributes {
        let fed = VERTEX_ATTRIBUTES
            .iter()
            .find(|a| a.shader_location == attribute.location)
            .map(|a| vertex_format_name(a.format));
        if fed != Some(attribute.format.as_str()) {
            return Err(GpuError::InvalidDraw(format!(
                "{INTERFACE_FILE}'s pass `{pass_name}` reads the vertex attribute `{}` at \
                 @location({}) as {}, but the renderer's vertex buffer {}",
                attribute.name,
                attribute.location,
                attribute.format,
                match fed {
                    Some(format) => format!("holds {format} there"),
                    None => "has nothing at that location".to_owned(),
                }
            )));
        }
    }
    let outputs: Vec<(u32, &str)> = pass
        .fragment_outputs
        .iter()
        .map(|o| (o.location, o.ty.as_str()))
        .collect();
    if outputs != [(0, "vec4<f32>")] {
        return Err(GpuError::InvalidDraw(format!(
            "{INTERFACE_FILE}'s pass `{pass_name}` writes the colour outputs {outputs:?} \
             (location, type), but the renderer has one RGBA target at location 0, written \
             as vec4<f32>"
        )));
    }
    Ok(())
}

/// The manifest's spelling of a vertex format (wgpu's serde names).
fn vertex_format_name(format: wgpu::VertexFormat) -> &'static str {
    match format {
        wgpu::VertexFormat::Float32 => "float32",
        wgpu::VertexFormat::Float32x2 => "float32x2",
        wgpu::VertexFormat::Float32x3 => "float32x3",
        wgpu::VertexFormat::Float32x4 => "float32x4",
        _ => "another format",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn emitted_interface() -> Interface {
        let passes = toon_core::program::default_program().unwrap();
        let files = toon_core::export::emit(&passes, &[toon_core::export::Target::Wgsl]).unwrap();
        let manifest = files.iter().find(|f| f.name == INTERFACE_FILE).unwrap();
        serde_json::from_slice(&manifest.contents).unwrap()
    }

    #[test]
    fn the_emitted_interface_fits_the_renderer() {
        let interface = emitted_interface();
        let (outline, toon) = check_interface(&interface, |e| &e.spirv).unwrap();
        assert_eq!(
            (outline.vertex.as_str(), outline.fragment.as_str()),
            (
                super::super::OUTLINE_VERTEX_ENTRY,
                super::super::OUTLINE_FRAGMENT_ENTRY
            )
        );
        assert_eq!(
            (toon.vertex.as_str(), toon.fragment.as_str()),
            (super::super::TOON_VERTEX_ENTRY, TOON_FRAGMENT_ENTRY)
        );
    }

    #[test]
    fn a_manifest_that_does_not_fit_is_refused_by_name() {
        let mut interface = emitted_interface();
        let toon = interface.passes.get_mut(TOON_PASS).unwrap();
        toon.textures[0].dimension = "3d".into();
        let name = toon.textures[0].name.clone();
        let err = check_interface(&interface, |e| &e.wgsl)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains(&name) && err.contains("3d") && err.contains("`toon`"),
            "{err}"
        );

        let mut interface = emitted_interface();
        let outline = interface.passes.get_mut(OUTLINE_PASS).unwrap();
        outline.uniform_blocks[1].size += 16;
        let err = check_interface(&interface, |e| &e.wgsl)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("96 bytes") && err.contains("80 bytes"),
            "{err}"
        );

        let mut interface = emitted_interface();
        interface.passes.remove(TOON_PASS);
        let err = check_interface(&interface, |e| &e.wgsl)
            .unwrap_err()
            .to_string();
        assert!(err.contains("no pass `toon`"), "{err}");
    }

    #[test]
    fn spirv_words_are_checked_before_wgpu_sees_them() {
        let header = [0x0723_0203u32, 0x0001_0000, 0, 1, 0];
        let bytes: Vec<u8> = header.iter().flat_map(|w| w.to_le_bytes()).collect();
        assert_eq!(spirv_words(&bytes).unwrap(), header);
        let swapped: Vec<u8> = header.iter().flat_map(|w| w.to_be_bytes()).collect();
        assert_eq!(spirv_words(&swapped).unwrap(), header);
        assert!(spirv_words(&bytes[..19]).unwrap_err().contains("19 bytes"));
        let text = b"// Generated by toon, not a binary at all";
        assert!(spirv_words(&text[..40]).unwrap_err().contains("magic"));
    }
}
