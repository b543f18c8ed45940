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
//! The rewrite is exact: whole identifiers only, never inside another identifier or
//! after a `.` (a member name). A local of the new name in a function that reads the
//! renamed variable is renamed out of the way; a global of the new name is an error that
//! says which, so a rename never changes which variable an expression reads.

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
    let items = items(text);
    let words = |range: Range<usize>| -> BTreeSet<&str> {
        identifiers(&text[range])
            .filter(|&(_, _, after_dot)| !after_dot)
            .map(|(_, word, _)| word)
            .collect()
    };
    let mut global = BTreeSet::new();
    let mut last = 0;
    for item in &items {
        global.extend(words(last..item.body.start));
        last = item.body.end;
    }
    global.extend(words(last..text.len()));
    for (old, new, what) in renames {
        if old != new && global.contains(new.as_str()) {
            return Err(format!(
                "{what} cannot be named `{new}` in the GLSL file, which already has a global \
                 of that name; rename one of them in the Rust source"
            ));
        }
    }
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
                        .map(|n| format!("{new}_{n}"))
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
}
