//! Readable names in the GLSL ES files, in place of naga's generated ones.
//!
//! naga names what a GL host binds after its slot: attributes `_p2vs_location0`,
//! varyings `_vs2fs_location0`, fragment outputs `_fs2p_location0`, resources
//! `_group_0_binding_1_vs` (a different name per stage), and uniform blocks
//! `Material_block_1Vertex` (numbered per file). Engines such as three.js bind attributes
//! and uniforms by name, so the files are rewritten with the names the Rust source gives:
//!
//! - attributes: the vertex input's field or parameter name (`position`, `uv`);
//! - varyings: `v_` and the vertex output's field name (`v_world_position`), the same in
//!   both stages, so they link;
//! - fragment outputs: `frag_` and the output's name, or `frag_color` (`frag_color1`..)
//!   where it has none;
//! - uniform block instances and combined samplers: the entry point's parameter name
//!   (`material`, `diffuse_map`), the same in both stages;
//! - uniform blocks: the struct type's name and `Block` (`MaterialBlock`), since GLSL ES
//!   reserves a block's name from every other use, the struct's included.
//!
//! naga's own namer never sees these names (they replace its slot names after it has
//! written the text), so [`NameTable`] makes them safe itself, once for the whole pass:
//!
//! - a name stays as written where GLSL ES allows it; a non-ASCII one gets the ASCII
//!   form naga's namer gives (`färg` is `f_u00e4_rg`, as a local of that name is), a
//!   reserved word (GLSL keyword, word reserved for future use, built-in function:
//!   `input`, `texture`) gets `_` after it, as naga's namer does, a reserved prefix
//!   (`gl_`, WebGL's `webgl_` and `_webgl_`, naga's `_group`) gets `gen_` before it,
//!   and `__` (reserved in GLSL ES) becomes `_`;
//! - the names are unique across both stages: a uniform block's member is in the
//!   global scope, and a WebGL 2 program refuses two blocks whose members share a name
//!   even when each stage reads only one of them; so are the uniforms and samplers of
//!   the whole program. A name that another host-visible name or any global of either
//!   stage's file already has gets the first free `_1`, `_2`.. suffix, in the
//!   table's order (attributes, varyings, fragment outputs, then resources and blocks
//!   by binding), so the result depends only on the pass.
//!
//! The rewrite is exact: whole identifiers only, never inside another identifier or
//! after a `.` (a member name). A local of the new name in a function that reads the
//! renamed variable is renamed out of the way, so a rename never changes which
//! variable an expression reads.

use std::collections::{BTreeMap, BTreeSet};
use std::ops::Range;

/// `(naga's name, the readable name, what it names)` for one file.
pub(super) type Renames = Vec<(String, String, String)>;

/// `text` with every identifier in `renames` replaced.
///
/// A function that reads a renamed variable and has a local or parameter of the new
/// name keeps it under a fresh name (`position_1`), so that every expression reads what
/// it read before. The error names a new name that a global (a struct, function or
/// other global variable) already has, or two old names given the same new one.
pub(super) fn rename(text: &str, renames: &Renames) -> Result<String, String> {
    let mut seen = BTreeMap::new();
    for (_, new, what) in renames {
        if let Some(other) = seen.insert(new.as_str(), what.as_str()) {
            return Err(format!(
                "{what} and {other} would both be named `{new}` in the GLSL file; rename one \
                 of them in the Rust source"
            ));
        }
    }
    let base: BTreeMap<&str, String> = renames
        .iter()
        .map(|(old, new, _)| (old.as_str(), new.clone()))
        .collect();
    let global = global_identifiers(text);
    for (old, new, what) in renames {
        if old != new && global.contains(new.as_str()) {
            return Err(format!(
                "{what} cannot be named `{new}` in the GLSL file, which already has a global \
                 of that name; rename one of them in the Rust source"
            ));
        }
    }
    let items = items(text);
    let words = |range: Range<usize>| -> BTreeSet<&str> {
        identifiers(&text[range])
            .filter(|&(_, _, after_dot)| !after_dot)
            .map(|(_, word, _)| word)
            .collect()
    };
    let all = words(0..text.len());
    let mut out = String::with_capacity(text.len() + 64);
    let mut last = 0;
    for item in &items {
        out.push_str(&replace(&text[last..item.body.start], &base));
        let mut map = base.clone();
        if item.function {
            let local = words(item.body.clone());
            for (old, new, _) in renames {
                if old != new && local.contains(old.as_str()) && local.contains(new.as_str()) {
                    let fresh = (1..)
                        // No `__` (reserved) after a name ending in `_` (`input_`).
                        .map(|n| format!("{}_{n}", new.trim_end_matches('_')))
                        .find(|f| !all.contains(f.as_str()) && !seen.contains_key(f.as_str()))
                        .expect("some numbered name is free");
                    map.insert(new.as_str(), fresh);
                }
            }
        }
        out.push_str(&replace(&text[item.body.clone()], &map));
        last = item.body.end;
    }
    out.push_str(&replace(&text[last..], &base));
    Ok(out)
}

/// What a host-visible name of a pass is for: the key under which both stages find
/// the same name. Its order is the table's: an earlier slot keeps a contested name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(super) enum Slot {
    /// A vertex attribute, by location.
    Attribute(u32),
    /// A varying (vertex output, fragment input), by location.
    Varying(u32),
    /// A fragment output, by location.
    FragmentOutput(u32),
    /// A uniform block's member or a combined sampler, by (group, binding).
    Resource(u32, u32),
    /// A uniform block's name, by (group, binding).
    Block(u32, u32),
}

/// The GLSL names of a pass's host-visible things, shared by both stages' files.
pub(super) struct NameTable {
    names: BTreeMap<Slot, String>,
}

impl NameTable {
    /// Names every slot of `wanted` (each with the name the Rust source gives it): the
    /// name made safe ([`glsl_identifier`]), with a numbered suffix if an earlier slot
    /// or a global of either stage's file (`texts`, before renaming) already has it.
    /// `replaced` are naga's names that the renames remove, which do not count as
    /// taken.
    pub fn new(wanted: &BTreeMap<Slot, String>, texts: &[&str], replaced: &BTreeSet<&str>) -> Self {
        let mut taken: BTreeSet<String> = texts
            .iter()
            .flat_map(|text| global_identifiers(text))
            .filter(|word| !replaced.contains(word.as_str()))
            .collect();
        let mut names = BTreeMap::new();
        for (&slot, name) in wanted {
            let base = glsl_identifier(name);
            let stem = base.trim_end_matches('_');
            let name = std::iter::once(base.clone())
                .chain((1..).map(|n| format!("{stem}_{n}")))
                .find(|candidate| !taken.contains(candidate))
                .expect("some numbered name is free");
            taken.insert(name.clone());
            names.insert(slot, name);
        }
        NameTable { names }
    }

    /// The name of `slot`, if it was wanted.
    pub fn get(&self, slot: Slot) -> Option<&str> {
        self.names.get(&slot).map(String::as_str)
    }
}

/// The identifiers of a GLSL text declared or used at global scope (outside struct
/// and function bodies, not after a `.`): what a new global name must not be.
fn global_identifiers(text: &str) -> BTreeSet<String> {
    let mut global = BTreeSet::new();
    let mut add = |range: Range<usize>| {
        global.extend(
            identifiers(&text[range])
                .filter(|&(_, _, after_dot)| !after_dot)
                .map(|(_, word, _)| word.to_owned()),
        )
    };
    let mut last = 0;
    for item in items(text) {
        add(last..item.body.start);
        last = item.body.end;
    }
    add(last..text.len());
    global
}

/// `name` as a GLSL ES identifier that no rule reserves, as close to it as the rules
/// allow (see the module docs). Only the name itself is considered; uniqueness is the
/// table's.
pub(super) fn glsl_identifier(name: &str) -> String {
    let ascii = ascii_form(name);
    if is_reserved_word(&ascii) {
        return format!("{ascii}_");
    }
    if NAGA_GLSL_PREFIXES
        .iter()
        .chain(WEBGL_PREFIXES)
        .any(|p| ascii.starts_with(p))
    {
        return format!("gen_{}", ascii.trim_start_matches('_'));
    }
    ascii
}

/// `name` in ASCII letters, digits and `_`, without `__`: every other character as
/// `u` and its code point in (at least four) hex digits between `_`s, as naga's namer
/// writes it (naga 30 `proc/namer.rs`, `Namer::sanitize`), so a name reads the same in
/// a host-visible name as in a local or struct member naga names. Runs of `_` become
/// one; an ASCII name without `__` is returned as it is.
fn ascii_form(name: &str) -> String {
    if name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') && !name.contains("__") {
        return name.to_owned();
    }
    let mut out = String::with_capacity(name.len() + 8);
    for c in name.chars() {
        if c.is_ascii_alphanumeric() || c == '_' {
            if !(c == '_' && out.ends_with('_')) {
                out.push(c);
            }
        } else {
            if !out.is_empty() && !out.ends_with('_') {
                out.push('_');
            }
            out.push_str(&format!("u{:04x}_", c as u32));
        }
    }
    let kept = if name.ends_with('_') {
        out.len()
    } else {
        out.trim_end_matches('_').len()
    };
    out.truncate(kept);
    out
}

/// Whether GLSL ES (or naga's GLSL writer) reserves `word` itself.
fn is_reserved_word(word: &str) -> bool {
    static SET: std::sync::LazyLock<BTreeSet<&'static str>> =
        std::sync::LazyLock::new(|| NAGA_GLSL_RESERVED.iter().copied().collect());
    SET.contains(word)
}

/// The set [`NAGA_GLSL_RESERVED`] as a naga keyword set, for naga's namer: naming a
/// module with it gives the names naga's GLSL writer writes.
pub(super) fn naga_keyword_set() -> &'static naga::proc::KeywordSet {
    static SET: std::sync::LazyLock<naga::proc::KeywordSet> =
        std::sync::LazyLock::new(|| naga::proc::KeywordSet::from_iter(NAGA_GLSL_RESERVED));
    &SET
}

/// The prefixes naga's GLSL writer gives its namer (`gl_`: GL's built-ins, which GLSL
/// ES reserves; `_group`, `_immediates_binding_`: naga's names of bound globals), as
/// naga 30 `back/glsl/writer.rs` lists them in `Writer::new`.
pub(super) const NAGA_GLSL_PREFIXES: &[&str] = &["gl_", "_group", "_immediates_binding_"];

/// What WebGL 2 reserves besides naga's prefixes (WebGL 2.0 specification, section 5
/// "Differences between WebGL and OpenGL ES 3.0"): no host-visible name starts with
/// them in either flavour, so that a name does not change with the flavour.
const WEBGL_PREFIXES: &[&str] = &["webgl_", "_webgl_"];

/// The words naga's GLSL writer keeps its names off: GLSL 4.60 and GLSL ES 3.20
/// keywords and words reserved for future use, built-in types, functions and
/// variables, `main`, and naga's helper names. Copied from naga 30
/// `src/back/glsl/keywords.rs` (`RESERVED_KEYWORDS`), which naga does not export; the
/// helper constants there are written out (`naga_modf`, `naga_frexp`,
/// `naga_vs_first_instance`). A test compares this copy with the naga source the build
/// uses.
#[rustfmt::skip]
const NAGA_GLSL_RESERVED: &[&str] = &[
    "const", "uniform", "buffer", "shared", "attribute", "varying", "coherent", "volatile",
    "restrict", "readonly", "writeonly", "atomic_uint", "layout", "centroid", "flat",
    "smooth", "noperspective", "patch", "sample", "invariant", "precise", "break",
    "continue", "do", "for", "while", "switch", "case", "default", "if", "else",
    "subroutine", "in", "out", "inout", "int", "void", "bool", "true", "false", "float",
    "double", "discard", "return", "vec2", "vec3", "vec4", "ivec2", "ivec3", "ivec4",
    "bvec2", "bvec3", "bvec4", "uint", "uvec2", "uvec3", "uvec4", "dvec2", "dvec3", "dvec4",
    "mat2", "mat3", "mat4", "mat2x2", "mat2x3", "mat2x4", "mat3x2", "mat3x3", "mat3x4",
    "mat4x2", "mat4x3", "mat4x4", "dmat2", "dmat3", "dmat4", "dmat2x2", "dmat2x3",
    "dmat2x4", "dmat3x2", "dmat3x3", "dmat3x4", "dmat4x2", "dmat4x3", "dmat4x4", "lowp",
    "mediump", "highp", "precision", "sampler1D", "sampler1DShadow", "sampler1DArray",
    "sampler1DArrayShadow", "isampler1D", "isampler1DArray", "usampler1D",
    "usampler1DArray", "sampler2D", "sampler2DShadow", "sampler2DArray",
    "sampler2DArrayShadow", "isampler2D", "isampler2DArray", "usampler2D",
    "usampler2DArray", "sampler2DRect", "sampler2DRectShadow", "isampler2DRect",
    "usampler2DRect", "sampler2DMS", "isampler2DMS", "usampler2DMS", "sampler2DMSArray",
    "isampler2DMSArray", "usampler2DMSArray", "sampler3D", "isampler3D", "usampler3D",
    "samplerCube", "samplerCubeShadow", "isamplerCube", "usamplerCube", "samplerCubeArray",
    "samplerCubeArrayShadow", "isamplerCubeArray", "usamplerCubeArray", "samplerBuffer",
    "isamplerBuffer", "usamplerBuffer", "image1D", "iimage1D", "uimage1D", "image1DArray",
    "iimage1DArray", "uimage1DArray", "image2D", "iimage2D", "uimage2D", "image2DArray",
    "iimage2DArray", "uimage2DArray", "image2DRect", "iimage2DRect", "uimage2DRect",
    "image2DMS", "iimage2DMS", "uimage2DMS", "image2DMSArray", "iimage2DMSArray",
    "uimage2DMSArray", "image3D", "iimage3D", "uimage3D", "imageCube", "iimageCube",
    "uimageCube", "imageCubeArray", "iimageCubeArray", "uimageCubeArray", "imageBuffer",
    "iimageBuffer", "uimageBuffer", "struct", "texture1D", "texture1DArray", "itexture1D",
    "itexture1DArray", "utexture1D", "utexture1DArray", "texture2D", "texture2DArray",
    "itexture2D", "itexture2DArray", "utexture2D", "utexture2DArray", "texture2DRect",
    "itexture2DRect", "utexture2DRect", "texture2DMS", "itexture2DMS", "utexture2DMS",
    "texture2DMSArray", "itexture2DMSArray", "utexture2DMSArray", "texture3D", "itexture3D",
    "utexture3D", "textureCube", "itextureCube", "utextureCube", "textureCubeArray",
    "itextureCubeArray", "utextureCubeArray", "textureBuffer", "itextureBuffer",
    "utextureBuffer", "sampler", "samplerShadow", "subpassInput", "isubpassInput",
    "usubpassInput", "subpassInputMS", "isubpassInputMS", "usubpassInputMS", "common",
    "partition", "active", "asm", "class", "union", "enum", "typedef", "template", "this",
    "resource", "goto", "inline", "noinline", "public", "static", "extern", "external",
    "interface", "long", "short", "half", "fixed", "unsigned", "superp", "input", "output",
    "hvec2", "hvec3", "hvec4", "fvec2", "fvec3", "fvec4", "filter", "sizeof", "cast",
    "namespace", "using", "sampler3DRect", "image1DArrayShadow", "image1DShadow",
    "image2DArrayShadow", "image2DShadow", "packed", "row_major", "radians", "degrees",
    "sin", "cos", "tan", "asin", "acos", "atan", "sinh", "cosh", "tanh", "asinh", "acosh",
    "atanh", "pow", "exp", "log", "exp2", "log2", "sqrt", "inversesqrt", "abs", "sign",
    "floor", "trunc", "round", "roundEven", "ceil", "fract", "mod", "modf", "min", "max",
    "clamp", "mix", "step", "smoothstep", "isnan", "isinf", "floatBitsToInt",
    "floatBitsToUint", "intBitsToFloat", "uintBitsToFloat", "fma", "frexp", "ldexp",
    "packUnorm2x16", "packSnorm2x16", "packUnorm4x8", "packSnorm4x8", "unpackUnorm2x16",
    "unpackSnorm2x16", "unpackUnorm4x8", "unpackSnorm4x8", "packHalf2x16", "unpackHalf2x16",
    "packDouble2x32", "unpackDouble2x32", "length", "distance", "dot", "cross", "normalize",
    "ftransform", "faceforward", "reflect", "refract", "matrixCompMult", "outerProduct",
    "transpose", "determinant", "inverse", "lessThan", "lessThanEqual", "greaterThan",
    "greaterThanEqual", "equal", "notEqual", "any", "all", "not", "uaddCarry", "usubBorrow",
    "umulExtended", "imulExtended", "bitfieldExtract", "bitfieldInsert", "bitfieldReverse",
    "bitCount", "findLSB", "findMSB", "textureSize", "textureQueryLod",
    "textureQueryLevels", "textureSamples", "texture", "textureProj", "textureLod",
    "textureOffset", "texelFetch", "texelFetchOffset", "textureProjOffset",
    "textureLodOffset", "textureProjLod", "textureProjLodOffset", "textureGrad",
    "textureGradOffset", "textureProjGrad", "textureProjGradOffset", "textureGather",
    "textureGatherOffset", "textureGatherOffsets", "texture1DProj", "texture1DLod",
    "texture1DProjLod", "texture2DProj", "texture2DLod", "texture2DProjLod",
    "texture3DProj", "texture3DLod", "texture3DProjLod", "textureCubeLod", "shadow1D",
    "shadow2D", "shadow1DProj", "shadow2DProj", "shadow1DLod", "shadow2DLod",
    "shadow1DProjLod", "shadow2DProjLod", "atomicCounterIncrement",
    "atomicCounterDecrement", "atomicCounter", "atomicCounterAdd", "atomicCounterSubtract",
    "atomicCounterMin", "atomicCounterMax", "atomicCounterAnd", "atomicCounterOr",
    "atomicCounterXor", "atomicCounterExchange", "atomicCounterCompSwap", "atomicAdd",
    "atomicMin", "atomicMax", "atomicAnd", "atomicOr", "atomicXor", "atomicExchange",
    "atomicCompSwap", "imageSize", "imageSamples", "imageLoad", "imageStore",
    "imageAtomicAdd", "imageAtomicMin", "imageAtomicMax", "imageAtomicAnd", "imageAtomicOr",
    "imageAtomicXor", "imageAtomicExchange", "imageAtomicCompSwap", "EmitStreamVertex",
    "EndStreamPrimitive", "EmitVertex", "EndPrimitive", "dFdx", "dFdy", "dFdxFine",
    "dFdyFine", "dFdxCoarse", "dFdyCoarse", "fwidth", "fwidthFine", "fwidthCoarse",
    "interpolateAtCentroid", "interpolateAtSample", "interpolateAtOffset", "noise1",
    "noise2", "noise3", "noise4", "barrier", "memoryBarrier", "memoryBarrierAtomicCounter",
    "memoryBarrierBuffer", "memoryBarrierShared", "memoryBarrierImage",
    "groupMemoryBarrier", "subpassLoad", "anyInvocation", "allInvocations",
    "allInvocationsEqual", "main", "naga_modf", "naga_frexp", "naga_vs_first_instance",
];

/// `text` with each identifier that `map` names replaced (whole identifiers outside
/// comments, never after a `.`).
fn replace(text: &str, map: &BTreeMap<&str, String>) -> String {
    let mut out = String::with_capacity(text.len());
    let mut last = 0;
    for (at, word, after_dot) in identifiers(text) {
        if after_dot {
            continue;
        }
        if let Some(new) = map.get(word) {
            out.push_str(&text[last..at]);
            out.push_str(new);
            last = at + word.len();
        }
    }
    out.push_str(&text[last..]);
    out
}

/// A struct or function of a GLSL file: its scope (`body`), and whether it is a
/// function. What comes before the scope on the first line (the name) is global.
struct Item {
    function: bool,
    body: Range<usize>,
}

/// The file's structs and functions. naga starts each at column 0 with a line ending
/// in `{` and closes it with `}` or `};` at column 0; everything else at column 0 is a
/// global declaration. A function's parameters are on its first line but in its scope,
/// so a function's scope starts at its `(`; a struct's starts on its second line.
fn items(text: &str) -> Vec<Item> {
    let mut items = Vec::new();
    let mut offset = 0;
    let mut open: Option<Item> = None;
    for line in text.split_inclusive('\n') {
        let start = offset;
        offset += line.len();
        let trimmed = line.trim_end();
        match &mut open {
            None if !trimmed.starts_with(char::is_whitespace) && trimmed.ends_with('{') => {
                let function = !trimmed.starts_with("struct ");
                let scope_start = match (function, line.find('(')) {
                    (true, Some(paren)) => start + paren,
                    _ => offset,
                };
                open = Some(Item {
                    function,
                    body: scope_start..offset,
                });
            }
            None => {}
            Some(item) => {
                item.body.end = offset;
                if trimmed == "}" || trimmed == "};" {
                    items.extend(open.take());
                }
            }
        }
    }
    items
}

/// Every identifier of a GLSL text outside comments: its byte offset, the identifier,
/// and whether a `.` comes right before it (a member or swizzle).
fn identifiers(text: &str) -> impl Iterator<Item = (usize, &str, bool)> {
    let bytes = text.as_bytes();
    let mut at = 0;
    std::iter::from_fn(move || {
        while at < bytes.len() {
            let c = bytes[at];
            if c == b'/' && bytes.get(at + 1) == Some(&b'/') {
                while at < bytes.len() && bytes[at] != b'\n' {
                    at += 1;
                }
                continue;
            }
            let word = |b: u8| b.is_ascii_alphanumeric() || b == b'_';
            if c.is_ascii_digit() {
                // A number, with any suffix or exponent letters it carries (`1e-5`,
                // `2u`): not an identifier.
                while at < bytes.len() && (word(bytes[at]) || bytes[at] == b'.') {
                    at += 1;
                }
                continue;
            }
            if c.is_ascii_alphabetic() || c == b'_' {
                let start = at;
                while at < bytes.len() && word(bytes[at]) {
                    at += 1;
                }
                let after_dot = text[..start].trim_end_matches([' ', '\t']).ends_with('.');
                return Some((start, &text[start..at], after_dot));
            }
            at += 1;
        }
        None
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::{Path, PathBuf};

    fn renames(pairs: &[(&str, &str)]) -> Renames {
        pairs
            .iter()
            .map(|(o, n)| (o.to_string(), n.to_string(), format!("`{o}`")))
            .collect()
    }

    #[test]
    fn only_whole_identifiers_outside_members_and_comments_are_renamed() {
        let text = "// _a stays in a comment\nin vec3 _a;\nvec3 x = _a + _ab + s._a + 1e_a;\n";
        let out = rename(text, &renames(&[("_a", "position")])).unwrap();
        assert_eq!(
            out,
            "// _a stays in a comment\nin vec3 position;\nvec3 x = position + _ab + s._a + 1e_a;\n"
        );
    }

    #[test]
    fn a_local_of_the_new_name_moves_aside_and_a_global_of_it_is_an_error() {
        let text = "in vec3 _a;\nfloat f(float position) {\n    return position;\n}\n\
                    void main() {\n    vec3 position = _a;\n    gl_Position = vec4(position, 1.0);\n}\n";
        let out = rename(text, &renames(&[("_a", "position")])).unwrap();
        assert_eq!(
            out,
            "in vec3 position;\nfloat f(float position) {\n    return position;\n}\n\
             void main() {\n    vec3 position_1 = position;\n    gl_Position = vec4(position_1, 1.0);\n}\n"
        );
        // A local moved aside from a name ending in `_` gets no `__`.
        let text = "in vec3 _a;\nvoid main() {\n    vec3 input_ = _a;\n}\n";
        let out = rename(text, &renames(&[("_a", "input_")])).unwrap();
        assert!(out.contains("vec3 input_1 = input_;"), "{out}");
        // A struct member of that name is not a collision; a struct or global is.
        let text = "struct S {\n    vec3 position;\n};\nin vec3 _a;\n";
        assert!(rename(text, &renames(&[("_a", "position")])).is_ok());
        let text = "struct position {\n    vec3 p;\n};\nin vec3 _a;\n";
        let err = rename(text, &renames(&[("_a", "position")])).unwrap_err();
        assert!(err.contains("global"), "{err}");
    }

    #[test]
    fn two_old_names_given_one_new_name_is_an_error() {
        let err = rename(
            "in vec3 _a; in vec3 _b;",
            &renames(&[("_a", "p"), ("_b", "p")]),
        )
        .unwrap_err();
        assert!(err.contains("`p`"), "{err}");
    }

    /// A file of the source this build compiles of `package`: the registry's copy of
    /// the version Cargo.lock holds. The test fails (rather than skips) without it.
    fn naga_source(package: &str, file: &str) -> String {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
        let lock = std::fs::read_to_string(root.join("Cargo.lock")).unwrap();
        let version = lock
            .split("[[package]]")
            .find(|p| p.contains(&format!("\nname = \"{package}\"\n")))
            .and_then(|p| p.split("version = \"").nth(1))
            .and_then(|v| v.split('"').next())
            .unwrap_or_else(|| panic!("Cargo.lock lists {package}"));
        let home = std::env::var_os("CARGO_HOME")
            .map(PathBuf::from)
            .unwrap_or_else(|| PathBuf::from(std::env::var_os("HOME").unwrap()).join(".cargo"));
        let registry = home.join("registry/src");
        let dirs = std::fs::read_dir(&registry)
            .unwrap_or_else(|e| panic!("cannot read {}: {e}", registry.display()));
        for dir in dirs.flatten() {
            let path = dir.path().join(format!("{package}-{version}/src/{file}"));
            if let Ok(text) = std::fs::read_to_string(&path) {
                return text;
            }
        }
        panic!(
            "{package} {version}'s source is not under {}",
            registry.display()
        )
    }

    #[test]
    fn the_reserved_words_are_nagas() {
        let source = naga_source("naga", "back/glsl/keywords.rs");
        let list = source
            .split("pub const RESERVED_KEYWORDS: &[&str] = &[")
            .nth(1)
            .and_then(|rest| rest.split("\n];").next())
            .expect("naga's GLSL keywords.rs has RESERVED_KEYWORDS");
        let mut words: Vec<&str> = Vec::new();
        let mut constants = 0;
        for line in list.lines().map(str::trim) {
            if let Some(word) = line.strip_prefix('"').and_then(|l| l.strip_suffix("\",")) {
                if !words.contains(&word) {
                    words.push(word);
                }
            } else if line.starts_with("super::") {
                constants += 1;
            }
        }
        // naga's three helper names are constants there, written out here.
        assert_eq!(constants, 3, "naga's list has other constants now:\n{list}");
        let helpers = ["naga_modf", "naga_frexp", "naga_vs_first_instance"];
        let copy: Vec<&str> = NAGA_GLSL_RESERVED
            .iter()
            .copied()
            .filter(|w| !helpers.contains(w))
            .collect();
        assert_eq!(copy, words);
        let glsl_mod =
            naga_source("naga", "back/glsl/mod.rs") + &naga_source("naga-types", "glsl.rs");
        for helper in helpers {
            assert!(glsl_mod.contains(&format!("\"{helper}\"")), "{helper}");
        }
    }

    #[test]
    fn names_are_made_ascii_unreserved_and_unique_across_the_pass() {
        assert_eq!(glsl_identifier("position"), "position");
        assert_eq!(glsl_identifier("input"), "input_");
        assert_eq!(glsl_identifier("texture"), "texture_");
        assert_eq!(glsl_identifier("färg"), "f_u00e4_rg");
        assert_eq!(glsl_identifier("π"), "u03c0");
        assert_eq!(glsl_identifier("v_π"), "v_u03c0");
        assert_eq!(glsl_identifier("a__b"), "a_b");
        assert_eq!(glsl_identifier("gl_x"), "gen_gl_x");
        assert_eq!(glsl_identifier("webgl_x"), "gen_webgl_x");
        assert_eq!(glsl_identifier("_webgl_x"), "gen_webgl_x");
        assert_eq!(glsl_identifier("trailing_"), "trailing_");

        // Two resources wanting `ol`, one in each stage; a function of the vertex file
        // named `uv`; naga's slot names do not count as taken.
        let wanted: BTreeMap<Slot, String> = [
            (Slot::Attribute(0), "uv".to_owned()),
            (Slot::Resource(0, 0), "ol".to_owned()),
            (Slot::Resource(0, 1), "ol".to_owned()),
            (Slot::Block(0, 0), "OutlineBlock".to_owned()),
            (Slot::Block(0, 1), "OutlineBlock".to_owned()),
        ]
        .into_iter()
        .collect();
        let vertex = "in vec2 _p2vs_location0;\nfloat uv(float x) {\n    return x;\n}\n";
        let fragment = "uniform Outline_block_0Fragment { Outline _group_0_binding_1_fs; };\n";
        let replaced: BTreeSet<&str> = ["_p2vs_location0", "_group_0_binding_1_fs"]
            .into_iter()
            .collect();
        let table = NameTable::new(&wanted, &[vertex, fragment], &replaced);
        assert_eq!(table.get(Slot::Attribute(0)), Some("uv_1"));
        assert_eq!(table.get(Slot::Resource(0, 0)), Some("ol"));
        assert_eq!(table.get(Slot::Resource(0, 1)), Some("ol_1"));
        assert_eq!(table.get(Slot::Block(0, 0)), Some("OutlineBlock"));
        assert_eq!(table.get(Slot::Block(0, 1)), Some("OutlineBlock_1"));
        assert_eq!(table.get(Slot::Varying(0)), None);
    }
}
