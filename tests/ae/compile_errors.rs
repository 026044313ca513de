//! Compile-fail tests of `component!` (trybuild). Every `tests/ui/*.rs` holds one
//! mistake (`several_errors.rs` several, all reported in one compilation) and its
//! `.stderr` is the compiler output, read and checked: the message names the problem
//! and the caret points at the user's token.
//!
//! `tests/ui/known_bugs/*.rs` are mistakes the macro reports badly today; their
//! `.stderr` files are written by hand with the diagnostics it should give (the current
//! output with the spurious errors removed, or a macro error instead of a rustc type
//! error in the generated code). The test is ignored until the macro is fixed.

#[test]
fn compile_errors() {
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/*.rs");
}

#[test]
#[ignore = "component! bugs: an equation whose right side fails is also reported as \
            missing (`x has no equation: add der(x)`), a failed `let` makes its later uses \
            `not declared`, a duplicate's uses are reported against the first declaration; \
            `c[0]` of a condition and `powi` of a condition reach rustc as type errors at \
            the macro call; a 3-D array type is reported at the unit, not the type"]
fn compile_errors_known_bugs() {
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/known_bugs/*.rs");
}
