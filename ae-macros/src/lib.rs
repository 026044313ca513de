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

/// Declare a component.
///
/// ```text
/// component! {
///     /// One-line description (doc comments become rustdoc, with tables of the items).
///     pub struct Name {
///         code "XX";                                    // optional EASY5 code
///         parameters { /// doc
///                      k: f64 [N/m] = 2.0,               // fields of the struct
///                      m: [[f64; 3]; 3] [kg*m^2] = 0.0,  // a number broadcasts
///                      cof: Table<18> [-],               // rows [x, y1..y17], set at run time
///                      grid: Table2<2> [-], }            // 2 functions of 2 variables
///         inputs     { u: [f64; 3] [m/s] = 0.0,          // a default: may stay unconnected
///                      v: f64 [m/s], }                   // no default: must be connected
///         states     { x: f64 [m] = 1.0,                 // initial condition
///                      #[frozen] d: f64 [m] = 0.0, }     // left out of linear analysis
///         switches   { sw: f64 [-] = 0.0, }
///         outputs    { y: f64 [N], }
///         equations {
///             let a = m * u + cross(u, [1.0, 0.0, 0.0]);  // vectors expand element-wise
///             der(x) = -k * x + a[0] + lookup(cof, v)[3] + lookup2(grid, v, x)[0];
///             der(d) = if sw == 1.0 { v } else { 0.0 };
///             y = k * x;
///             crossing(sw) = t - 1.0;                 // sw changes when this reaches 0
///             update(sw) = sw + 1.0;                  // ... to this value
///         }
///     }
/// }
/// ```
///
/// Functions: `sin cos tan asin acos atan atan2 sqrt exp ln abs powi powf hypot min max
/// dot cross norm sum transpose qmul lookup lookup2` (also as methods, `x.sin()`), with
/// `PI` and the time `t`. The generated type implements `ae_runtime::Component`:
/// outputs, derivatives, zero crossings and the four exact Jacobian blocks with their
/// sparsity patterns.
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
