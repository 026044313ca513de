//! Compile-fail tests of `component!` (trybuild). Every `tests/ui/*.rs` holds one
//! mistake (`several_errors.rs` several, all reported in one compilation) and its
//! `.stderr` is the compiler output, read and checked: the message names the problem
//! and the caret points at the user's token.
//! Several cases check that one mistake is reported once, with no follow-on errors
//! (`assign_wrong_shape`, `duplicate_across_sections`, `let_cascade`, ...).

#[test]
fn compile_errors() {
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/*.rs");
}
