//! Compile-fail tests of `component!` (trybuild). Every `tests/ui/*.rs` holds one
//! mistake (`several_errors.rs` several, all reported in one compilation) and its
//! `.stderr` is the compiler output, read and checked: the message names the problem
//! and the caret points at the user's token.
//!
//! `tests/ui/known_bugs/*.rs` are mistakes the macro reports badly today; their
//! `.stderr` files are written by hand with the diagnostics it should give: the current
//! output without the spurious follow-on errors, a macro error instead of a rustc type
//! error in the generated code, or the caret on the offending token. The test is
//! ignored until the macro is fixed.

#[test]
fn compile_errors() {
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/*.rs");
}

#[test]
#[ignore = "component! bugs: (1) an equation whose right side fails is also reported as \
            missing (`x has no equation: add der(x)`), and a failed `let` makes its later \
            uses `not declared`; (2) a name declared twice in one section is emitted twice \
            in the parameter struct (rustc E0124/E0062), and uses of a name declared in two \
            sections are checked against the first; (3) `c[0]` of a condition and `powi` of \
            a condition reach rustc as type errors at the macro call; (4) a 3-D array type \
            is reported at the unit and `#[frozen]` on an input at the name, not at the \
            offending tokens"]
fn compile_errors_known_bugs() {
    let t = trybuild::TestCases::new();
    t.compile_fail("tests/ui/known_bugs/*.rs");
}
