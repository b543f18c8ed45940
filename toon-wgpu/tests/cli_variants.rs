//! `toon variants` end to end: the default scene's variants with their instruction
//! counts, and the chapter's literal program's count beside them.

mod common;

use common::*;

#[test]
fn variants_prints_each_variants_count_and_the_literal_programs() {
    let output = toon(&["variants"]);
    assert_success(&output);
    let out = stdout(&output);
    assert!(!out.contains("no SPIR-V instruction counts"), "{out}");
    let paper_line = out
        .lines()
        .find(|l| l.starts_with("the chapter's literal program"))
        .unwrap_or_else(|| panic!("no line for the literal program in\n{out}"));
    let count = |line: &str, at: usize| -> usize {
        line.split_whitespace()
            .nth(at)
            .and_then(|w| w.parse().ok())
            .unwrap_or_else(|| panic!("no count in `{line}`"))
    };
    // "the chapter's literal program (paper/nearest, every effect): N frag SPIR-V ..."
    let paper = count(paper_line, 7);
    // The full program's row: its key lists every effect.
    let full = out
        .lines()
        .find(|l| l.starts_with("outline-halftone-softlight-emission-ramp-gamma "))
        .map(|l| count(l, 1))
        .unwrap_or_else(|| panic!("no row for the full program in\n{out}"));
    assert!(paper > 0 && full > 0);
    assert_ne!(paper, full, "{out}");
}
