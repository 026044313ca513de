//! Compile-fail tests of `component!`: every mistake in `tests/ui/*.rs` must be
//! reported at the user's token with a helpful message (the `.stderr` next to each file
//! is the expected compiler output, checked by reading it).

#[test]
fn compile_errors() {
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/*.rs");
}
