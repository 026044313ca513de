//! The `component!` macro of ae.
//!
//! A component declares parameters, inputs, states, switch states and outputs, each
//! with its unit and a one-line description, and its equations. At compile time the
//! macro expands vector and matrix expressions element-wise, builds a hash-consed
//! expression graph, differentiates it symbolically with respect to every state and
//! input, and emits straight-line code for the outputs, the state derivatives, the
//! zero-crossing functions and the four Jacobian blocks with their sparsity patterns.
//! See the `ae` crate for the syntax and examples.

mod ast;
mod expand;
mod graph;
mod lower;

use proc_macro::TokenStream;

/// Declare a component; see the crate documentation of `ae` for the syntax.
#[proc_macro]
pub fn component(input: TokenStream) -> TokenStream {
    let component = syn::parse_macro_input!(input as ast::Component);
    match lower::lower(&component) {
        Ok(lowered) => expand::expand(&component, lowered).into(),
        Err(errors) => {
            // Report every error at once, and keep the struct so uses of it do not
            // turn one mistake into many.
            let mut tokens = expand::parameter_struct(&component);
            for error in errors {
                tokens.extend(error.to_compile_error());
            }
            tokens.into()
        }
    }
}
