//! The interface manifest (`interface.json`): what a host must bind to draw each pass,
//! on every target (`reflect` builds it from the IR, the program's declarations and
//! what the back ends wrote).
//! `docs/interface.md` documents every field; the types here are its schema, and they
//! deserialize too, so a Rust host can read the file back typed.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::glsl::{GlslFlavor, GlslOptions};
use super::host::PipelineState;
use super::GENERATOR;

/// The version of the manifest's layout; it changes when a field changes meaning or
/// goes away (new fields may appear without a change).
pub const SCHEMA: u32 = 1;

/// The whole manifest: one entry per pass.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Interface {
    /// [`SCHEMA`].
    pub schema: u32,
    /// The tool that wrote the file, e.g. `toon 0.1.0`.
    pub generator: String,
    /// How the GLSL ES files were written.
    pub glsl: GlslManifest,
    /// The passes by name.
    pub passes: BTreeMap<String, PassInterface>,
}

/// The choices the GLSL ES files were written with, and what they ask of the host.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct GlslManifest {
    /// `gles` or `webgl2`.
    pub flavor: String,
    /// The fragment stage's default float precision: `highp` or `mediump`.
    pub fragment_precision: String,
    /// Whether the vertex stage flips Y (render-to-texture convention, rows read back
    /// top-first); `false` for drawing straight to the screen.
    pub y_flip: bool,
    /// The winding of front faces to give `glFrontFace`: `cw` with the Y flip (which
    /// reverses winding), `ccw` without.
    pub front_face: String,
}

impl GlslManifest {
    fn new(options: &GlslOptions) -> Self {
        GlslManifest {
            flavor: options.flavor.name().to_owned(),
            fragment_precision: options.precision.name().to_owned(),
            y_flip: options.y_flip,
            front_face: if options.y_flip { "cw" } else { "ccw" }.to_owned(),
        }
    }

    /// Whether the files follow WebGL 2's rules.
    pub fn is_webgl2(&self) -> bool {
        self.flavor == GlslFlavor::Webgl2.name()
    }
}

impl Interface {
    pub(crate) fn new(glsl: &GlslOptions) -> Self {
        Interface {
            schema: SCHEMA,
            generator: GENERATOR.to_owned(),
            glsl: GlslManifest::new(glsl),
            passes: BTreeMap::new(),
        }
    }

    /// The manifest as pretty-printed JSON with a final newline.
    pub fn to_json(&self) -> String {
        let mut json = serde_json::to_string_pretty(self).expect("the manifest is plain data");
        json.push('\n');
        json
    }
}

/// What one pass needs from the host.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct PassInterface {
    /// The program variant the pass belongs to.
    pub variant: String,
    /// The `#[shader]` functions the pass was built from.
    pub source_functions: Vec<String>,
    /// Per-vertex inputs of the vertex stage, by location.
    pub vertex_attributes: Vec<VertexAttribute>,
    /// Values the vertex stage hands to the fragment stage, by location.
    pub varyings: Vec<Varying>,
    /// Colour outputs of the fragment stage, by location.
    pub fragment_outputs: Vec<FragmentOutput>,
    /// Uniform buffers, by `(group, binding)`.
    pub uniform_blocks: Vec<UniformBlock>,
    /// Sampled textures, by `(group, binding)`.
    pub textures: Vec<Texture>,
    /// Samplers, by `(group, binding)`.
    pub samplers: Vec<Sampler>,
    /// The entry point names in each target's files.
    pub entry_points: EntryPoints,
    /// The fixed-function state to draw the pass with; `null` when the module was built
    /// without a program that records it.
    pub pipeline: Option<PipelineState>,
}

/// One vertex attribute.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct VertexAttribute {
    /// The name in the IR (the struct member or argument name).
    pub name: String,
    /// The `in` variable of the GLSL vertex file.
    pub glsl_name: String,
    /// `@location` (GLSL `layout(location)`, MSL `[[attribute]]`, Vulkan location).
    pub location: u32,
    /// The wgpu `VertexFormat` name (`float32x3`, `uint32`, ...).
    pub format: String,
    /// The WGSL type.
    #[serde(rename = "type")]
    pub ty: String,
    /// What it means (`POSITION`, `NORMAL`, `TEXCOORD_0`, a custom `_NAME`, ...;
    /// `docs/interface.md`, "Semantics"), if its source declares it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub semantic: Option<String>,
}

/// One varying (a location-bound vertex output).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Varying {
    /// The name in the IR.
    pub name: String,
    /// The `out` variable of the GLSL vertex file, which is also the `in` variable of
    /// the fragment file (GLSL ES 3.00 links varyings by name).
    pub glsl_name: String,
    /// `@location`.
    pub location: u32,
    /// The WGSL type.
    #[serde(rename = "type")]
    pub ty: String,
    /// `perspective`, `linear` or `flat`.
    pub interpolation: String,
    /// `center`, `centroid`, `sample`, `first` or `either`.
    pub sampling: String,
}

/// One fragment output.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FragmentOutput {
    /// The name in the IR (`location0` where the output has none).
    pub name: String,
    /// The `out` variable of the GLSL fragment file.
    pub glsl_name: String,
    /// `@location`: the colour attachment index.
    pub location: u32,
    /// The WGSL type.
    #[serde(rename = "type")]
    pub ty: String,
}

/// The GLSL name of one resource in each stage's file. A stage that does not use the
/// resource does not declare it, and has no entry; where both declare it, the names
/// are equal (`docs/interface.md`, "GLSL names").
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct StageNames {
    /// The name in the `.vert` file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vertex: Option<String>,
    /// The name in the `.frag` file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fragment: Option<String>,
}

/// An HLSL register and space.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct HlslRegister {
    /// The register number: `bN` for uniform blocks, `tN` for textures; for samplers,
    /// the position in the group's sampler index buffer.
    pub register: u32,
    /// The register space: the WGSL group.
    pub space: u32,
}

/// One uniform buffer.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct UniformBlock {
    /// The global variable's name.
    pub name: String,
    /// The name of its struct type.
    pub type_name: String,
    /// The GLSL uniform block name per stage (for `glGetUniformBlockIndex`).
    pub glsl_name: StageNames,
    /// WGSL `@group` (Vulkan descriptor set).
    pub group: u32,
    /// WGSL `@binding` (Vulkan binding).
    pub binding: u32,
    /// The buffer size in bytes (the struct's span, padding included).
    pub size: u32,
    /// The stages that read it: `vertex`, `fragment`.
    pub stages: Vec<String>,
    /// The MSL `[[buffer(N)]]` slot.
    pub msl_slot: u32,
    /// The HLSL `register(bN, spaceS)`.
    pub hlsl: HlslRegister,
    /// The members at the top level of the struct.
    pub members: Vec<UniformMember>,
}

/// One member of a uniform block, at its byte offset in the WGSL uniform layout (which
/// the std140 blocks of the GLSL files and the other targets' structs reproduce).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct UniformMember {
    /// The member name.
    pub name: String,
    /// Byte offset from the start of the buffer.
    pub offset: u32,
    /// Size in bytes.
    pub size: u32,
    /// The WGSL type.
    #[serde(rename = "type")]
    pub ty: String,
    /// The range the shaders expect every component in, if the member declares one: a
    /// host that writes its own bytes keeps each component in it as `to_bytes` does.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range: Option<MemberContract>,
    /// What the host fills it with (`MODEL`, `LIGHT_DIRECTION`, ...; `docs/interface.md`,
    /// "Semantics"); absent for a material parameter.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub semantic: Option<String>,
    /// For a parameter that is a colour (`#[color]`): the space its components are in,
    /// `linear` or `srgb`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub color_space: Option<String>,
    /// The member's components in the block type's `Default` (column by column for a
    /// matrix), if the type has one and they are finite: what a host starts a material
    /// from.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub default: Option<Vec<serde_json::Number>>,
}

/// What a host must do to a uniform member's components before uploading them
/// (`#[range]` on the member, `ir::MemberRange`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MemberContract {
    /// The least value; smaller values and `-inf` are uploaded as this (unless `wrap`).
    pub min: f32,
    /// The greatest value; larger values and `+inf` are uploaded as this (unless `wrap`).
    pub max: f32,
    /// What NaN is uploaded as; with `wrap`, ±inf too.
    pub nan: f32,
    /// Whether values outside `[min, max]` are uploaded moved by whole periods
    /// (`max - min`) into it, as angles are, rather than clamped; ±inf then upload as
    /// `nan`. Left out of `interface.json` when false.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub wrap: bool,
}

/// The bounds come from `MemberRange`s, which are compile-time constants and never NaN.
impl Eq for MemberContract {}

impl MemberContract {
    /// `x` as the host uploads it.
    pub fn keep(&self, x: f32) -> f32 {
        if self.wrap {
            crate::dsl::stable::wrap_stable(x, self.min, self.max, self.nan)
        } else {
            crate::dsl::stable::sanitize(x, self.min, self.max, self.nan)
        }
    }
}

impl UniformBlock {
    /// Keeps every member of `bytes` (this block's contents, as a host wrote them) in the
    /// range `interface.json` states for it, component by component, as the program's own
    /// `to_bytes` does: what a host that fills its buffers itself runs before uploading.
    ///
    /// Only the float components of a member are touched, never the padding inside a
    /// `mat3x3<f32>`; a member whose type has no float components, or that lies past the
    /// end of `bytes`, is left as it is (the block's size is `self.size`).
    pub fn keep_in_range(&self, bytes: &mut [u8]) {
        for member in &self.members {
            let Some(contract) = member.range else {
                continue;
            };
            for at in float_component_offsets(&member.ty, member.size) {
                let start = (member.offset + at) as usize;
                let Some(word) = bytes.get_mut(start..start + 4) else {
                    continue;
                };
                let x = f32::from_le_bytes([word[0], word[1], word[2], word[3]]);
                word.copy_from_slice(&contract.keep(x).to_le_bytes());
            }
        }
    }
}

/// The byte offsets of a member's `f32` components inside it, by its WGSL type: a
/// `matCxR<f32>` has `C` columns of `R` floats, each column at a multiple of its
/// alignment (16 bytes for three or four rows, 8 for two).
fn float_component_offsets(ty: &str, size: u32) -> Vec<u32> {
    let Some(inner) = ty.strip_suffix("<f32>") else {
        return if ty == "f32" { vec![0] } else { Vec::new() };
    };
    let digit = |c: Option<char>| c.and_then(|c| c.to_digit(10));
    if let Some(n) = inner
        .strip_prefix("vec")
        .and_then(|n| digit(n.chars().next()))
    {
        return (0..n).map(|i| 4 * i).collect();
    }
    if let Some(shape) = inner.strip_prefix("mat") {
        let mut chars = shape.chars();
        let (Some(columns), Some('x'), Some(rows)) =
            (digit(chars.next()), chars.next(), digit(chars.next()))
        else {
            return Vec::new();
        };
        let stride = if rows == 2 { 8 } else { 16 };
        return (0..columns)
            .flat_map(|c| (0..rows).map(move |r| c * stride + 4 * r))
            .filter(|&at| at + 4 <= size)
            .collect();
    }
    Vec::new()
}

/// One sampled texture.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Texture {
    /// The global variable's name.
    pub name: String,
    /// The GLSL combined-sampler uniform per stage (for `glGetUniformLocation`).
    pub glsl_name: StageNames,
    /// WGSL `@group`.
    pub group: u32,
    /// WGSL `@binding`.
    pub binding: u32,
    /// The GL texture unit: the texture's index among the pass's textures in
    /// `(group, binding)` order.
    pub unit: u32,
    /// The sampler GLSL combines it with (a [`Sampler::name`]); `None` for a texture
    /// that is only loaded, never sampled.
    pub sampler: Option<String>,
    /// The view dimension in wgpu's spelling: `1d`, `2d`, `2d-array`, `3d`, `cube`,
    /// `cube-array`.
    pub dimension: String,
    /// `float`, `sint`, `uint` or `depth`.
    pub sample_type: String,
    /// Whether it is multisampled.
    pub multisampled: bool,
    /// How its texels are encoded: `srgb` (upload as `Rgba8UnormSrgb` /
    /// `GL_SRGB8_ALPHA8`, so sampling decodes to linear) or `linear`; `null` when not
    /// recorded.
    pub color_space: Option<String>,
    /// The stages that read it.
    pub stages: Vec<String>,
    /// The MSL `[[texture(N)]]` slot.
    pub msl_slot: u32,
    /// The HLSL `register(tN, spaceS)`.
    pub hlsl: HlslRegister,
}

/// One sampler.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Sampler {
    /// The global variable's name.
    pub name: String,
    /// WGSL `@group`.
    pub group: u32,
    /// WGSL `@binding`.
    pub binding: u32,
    /// Whether it is a comparison sampler.
    pub comparison: bool,
    /// The filtering and addressing to create it with; `null` when not recorded.
    pub state: Option<SamplerState>,
    /// The stages that use it.
    pub stages: Vec<String>,
    /// The MSL `[[sampler(N)]]` slot.
    pub msl_slot: u32,
    /// The position in `nagaGroup<group>SamplerIndexArray` of the HLSL file.
    pub hlsl: HlslRegister,
}

/// A sampler's filtering and addressing, in wgpu's spelling.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SamplerState {
    /// `nearest` or `linear`, for magnification and minification alike (the textures
    /// have one level, so there is no mipmap filter).
    pub filter: String,
    /// `repeat` or `clamp-to-edge`, horizontally (GL's S).
    pub address_u: String,
    /// The same, vertically (GL's T).
    pub address_v: String,
}

/// A vertex and a fragment entry point name.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct StagePair {
    /// The vertex stage's entry point.
    pub vertex: String,
    /// The fragment stage's entry point.
    pub fragment: String,
}

/// Entry point names per target.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct EntryPoints {
    /// In the `.wgsl` file.
    pub wgsl: StagePair,
    /// In the `.vert` / `.frag` files: always `main`.
    pub glsl: StagePair,
    /// The `OpEntryPoint` names of the `.spv` files.
    pub spirv: StagePair,
    /// In the `.metal` file.
    pub msl: StagePair,
    /// In the `.hlsl` file.
    pub hlsl: StagePair,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keep_in_range_applies_each_members_contract_and_skips_padding() {
        let contract = MemberContract {
            min: 0.0,
            max: 1.0,
            nan: 0.5,
            wrap: false,
        };
        let member = |name: &str, offset, size, ty: &str| UniformMember {
            name: name.into(),
            offset,
            size,
            ty: ty.into(),
            range: Some(contract),
            semantic: None,
            color_space: None,
            default: None,
        };
        let block = UniformBlock {
            name: "b".into(),
            type_name: "B".into(),
            glsl_name: StageNames {
                vertex: None,
                fragment: None,
            },
            group: 0,
            binding: 0,
            size: 64,
            stages: vec![],
            msl_slot: 0,
            hlsl: HlslRegister {
                register: 0,
                space: 0,
            },
            members: vec![member("m", 0, 48, "mat3x3<f32>"), member("x", 48, 4, "f32")],
        };
        let mut words = [7.0f32; 16];
        words[1] = f32::NAN;
        words[2] = -3.0;
        words[12] = f32::INFINITY;
        let mut bytes: Vec<u8> = words.iter().flat_map(|w| w.to_le_bytes()).collect();
        block.keep_in_range(&mut bytes);
        let kept: Vec<f32> = bytes
            .chunks_exact(4)
            .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
            .collect();
        assert_eq!(
            &kept[..4],
            &[1.0, 0.5, 0.0, 7.0],
            "column 0, then its padding word"
        );
        assert_eq!(&kept[4..8], &[1.0, 1.0, 1.0, 7.0]);
        assert_eq!(kept[12], 1.0, "the scalar after the matrix");
        assert_eq!(&kept[13..], &[7.0, 7.0, 7.0], "bytes past the members");
    }
}
