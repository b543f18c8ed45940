//! Everything outside the DSL's Rust subset is a compile error at the offending token
//! that names the construct and says what to write instead; all errors of a function
//! are reported at once. The expected messages are pinned in `tests/ui/*.stderr`.

#[test]
fn unsupported_constructs_are_reported_at_their_tokens() {
    let cases = trybuild::TestCases::new();
    cases.compile_fail("tests/ui/*.rs");
}
