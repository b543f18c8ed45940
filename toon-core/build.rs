//! Generates the swizzle methods of the lane vectors (`Vec2xN`, `Vec3xN`, `Vec4xN`) into
//! `$OUT_DIR/swizzles.rs`: every 2-, 3- and 4-letter combination of the components with
//! glam's names and results, plus glam's `with_*` setters, so that a shader body that
//! swizzles a `Vec3` still compiles when the value is lanes of any width.

use std::fmt::Write as _;
use std::path::Path;

/// (lane type, glam type, components) of each lane vector.
const VECTORS: [(&str, &str, &[char]); 3] = [
    ("Vec2xN", "Vec2", &['x', 'y']),
    ("Vec3xN", "Vec3", &['x', 'y', 'z']),
    ("Vec4xN", "Vec4", &['x', 'y', 'z', 'w']),
];

/// The lane vector type with `n` components.
fn lane_type(n: usize) -> &'static str {
    VECTORS[n - 2].0
}

/// All sequences of `len` letters from `comps`, in glam's order (lexicographic in
/// component order).
fn combinations(comps: &[char], len: usize) -> Vec<Vec<char>> {
    let mut out = vec![Vec::new()];
    for _ in 0..len {
        out = out
            .into_iter()
            .flat_map(|prefix| {
                comps.iter().map(move |&c| {
                    let mut next = prefix.clone();
                    next.push(c);
                    next
                })
            })
            .collect();
    }
    out
}

fn generate() -> String {
    let mut out = String::new();
    for (lanes, glam, comps) in VECTORS {
        writeln!(out, "impl<const W: usize> {lanes}<W> {{").unwrap();
        for len in 2..=4 {
            for combo in combinations(comps, len) {
                let name: String = combo.iter().collect();
                let result = lane_type(len);
                let fields: Vec<String> = combo
                    .iter()
                    .zip(['x', 'y', 'z', 'w'])
                    .map(|(src, dst)| format!("{dst}: self.{src}"))
                    .collect();
                writeln!(
                    out,
                    "    /// Lane by lane, glam's `{glam}::{name}`.\n    #[inline]\n    pub fn {name}(self) -> {result}<W> {{\n        {result} {{ {} }}\n    }}\n",
                    fields.join(", ")
                )
                .unwrap();

                // glam's setters: strictly fewer components than the vector, no repeats.
                let distinct = combo
                    .iter()
                    .enumerate()
                    .all(|(i, c)| !combo[..i].contains(c));
                if len < comps.len() && distinct {
                    let assigns: Vec<String> = combo
                        .iter()
                        .zip(['x', 'y', 'z', 'w'])
                        .map(|(dst, src)| format!("{dst}: rhs.{src}"))
                        .collect();
                    writeln!(
                        out,
                        "    /// Lane by lane, glam's `{glam}::with_{name}`: `self` with its `{name}` components replaced by `rhs`.\n    #[inline]\n    pub fn with_{name}(self, rhs: impl Into<{result}<W>>) -> Self {{\n        let rhs: {result}<W> = rhs.into();\n        Self {{ {}, ..self }}\n    }}\n",
                        assigns.join(", ")
                    )
                    .unwrap();
                }
            }
        }
        writeln!(out, "}}\n").unwrap();
    }
    out
}

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    let out_dir = std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR for build scripts");
    let path = Path::new(&out_dir).join("swizzles.rs");
    std::fs::write(&path, generate())
        .unwrap_or_else(|e| panic!("cannot write {}: {e}", path.display()));
}
