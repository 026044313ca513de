//! The `component!` macro of ae.
//!
//! A component declares parameters, inputs, states, switch states, sample states and
//! outputs, each with its unit and a one-line description, and its equations. At
//! compile time the macro expands vector and matrix expressions element-wise, builds a
//! hash-consed expression graph, differentiates it symbolically with respect to every
//! state, input and sample state, and emits straight-line code for the outputs, the
//! state derivatives, the zero-crossing functions, the switch updates and resets, the
//! sample clock and update, and the Jacobian blocks with their sparsity patterns.
//! The four continuous blocks are accumulated together by vertex elimination on the
//! graph (`eliminate.rs`): cheaper than one forward sweep per state wherever many
//! states reach the outputs through a few intermediates; the sample blocks are
//! forward derivatives. Patterns list entries by column, then row.
//! See the `ae` crate for the syntax and examples.

mod ast;
mod eliminate;
mod expand;
mod flatten;
mod graph;
mod hold;
mod lower;
mod model;
mod shallow;
mod sized;

use proc_macro::TokenStream;

/// Declare a component.
///
/// ```text
/// component! {
///     /// One-line description (doc comments become rustdoc, with tables of the items).
///     pub struct Name {
///         code "XX";                                    // optional EASY5 code
///         parameters { /// doc
///                      k: f64 [N/m] = 2.0 where > 0.0,   // fields of the struct; a range
///                      n: i64 [-] = 2 where in [1, 2, 3], // an integer option
///                      m: [[f64; 3]; 3] [kg*m^2] = 0.0,  // a number broadcasts
///                      cof: Table<18> [-],               // rows [x, y1..y17], set at run time
///                      grid: Table2<2> [-],              // 2 functions of 2 variables
///                      tau: f64 [s] = 0.1, }
///         inputs     { u: [f64; 3] [m/s] = 0.0,          // a default: may stay unconnected
///                      v: f64 [m/s], }                   // no default: must be connected
///         states     { x: f64 [m] = 1.0,                 // initial condition
///                      #[frozen] dist: f64 [m] = 0.0, }  // left out of linear analysis
///         switches   { sw: f64 [-] = 0.0, }
///         samples(tau) { d: f64 [-] = 0.0, }             // sampled every tau (at most one
///                                                        // section; samples(tau, offset))
///         outputs    { y: f64 [N], }
///         equations {
///             let a = m * u + cross(u, [1.0, 0.0, 0.0]);  // vectors expand element-wise
///             let (b, c) = (det(m), solve(m, u)[2]);      // a tuple `let`; m^-1 u
///             der(x) = -k * x + a[0] + lookup(cof, v)[3] + lookup2(grid, v, x)[0];
///             der(dist) = if sw == 1.0 { v } else { 0.0 };
///             y = k * x + d + n * b * c;
///             crossing(sw) = rising(t - 1.0);         // sw changes when this rises through 0
///             update(sw) = sw + 1.0;                  // ... to this value
///             reset(x, sw) = 0.0;                     // ... and x is set to this
///             update(d) = 0.5 * d + v + 0.1 * normal(); // d's value after each sample
///             require(k * tau < 10.0, "k tau must stay below 10"); // checked at instants
///         }
///     }
/// }
/// ```
///
/// Functions: `sin cos tan asin acos atan atan2 sqrt exp ln abs powi powf hypot min max
/// dot cross norm sum transpose qmul det inv solve lookup lookup2` (also as methods,
/// `x.sin()`), with `PI` and the time `t`; random draws `normal() uniform()` (see below);
/// in a [`library!`](macro@library), the library's functions too.
/// The generated type implements `ae_runtime::Component`: outputs, derivatives, zero
/// crossings, switch updates and resets, the sample clock and update, and the exact
/// Jacobian blocks with their sparsity patterns (`META.dfdx` and the others list
/// `(row, column)` by column, then row; `jacobian` writes the values in that order).
///
/// - **`if .. else`** evaluates only the branch taken: what one branch alone needs is
///   computed inside it, in the generated functions and in the Jacobian alike (AT's
///   atmosphere pays for one layer's formula per call, not for all seven; a `sqrt(x)`
///   behind `if x > 0.0` never sees a negative `x`). Values both branches use are
///   computed once, before the `if`.
/// - **Pairs**: for a component whose Jacobian takes 400 arithmetic operations or more,
///   `jacobian_pair` computes the Jacobians of two instances at once, one in each lane
///   of SIMD registers, bit for bit what `jacobian` gives each; a model uses it for
///   neighbouring instances of one type (array elements), which costs about 0.88 of
///   one at a time for B1's airframe. Two instances on different sides of an `if`
///   compute both branches, and each keeps its own (the other lane's value, NaN or
///   not, is dropped); differing at an `if` inside a branch, they are done one at a
///   time.
/// - **Small matrices**: `det(m)`, `inv(m)` and `solve(a, b)` (`inv(a) * b`, for a
///   vector or matrix `b`) of 1x1, 2x2 and 3x3 matrices, written out symbolically
///   (cofactors, the adjugate over the determinant), so their Jacobians are exact.
///   Larger or non-square matrices are a compile error.
/// - **Ranges**: a parameter's default may be followed by `where > a`, `where >= a`,
///   `where < a`, `where <= a`, `where a..=b` (inclusive), `where a..b` (half-open) or,
///   for an `i64`, `where in [a, b, c]`, with number literals. `set_parameter` checks
///   every element and refuses a value outside with `ParameterError::OutOfRange`, whose
///   `allowed` is the range as written back (`"> 0"`, `"1..=12"`, `"one of 1, 2, 3"`);
///   a default outside its own range is a compile error. The range is shown in rustdoc.
/// - **Integer parameters**: `eul: i64 [-] = 6 where 1..=12,` (scalars only) is an `i64`
///   field. `set_parameter` takes it as an f64 that must be an integer (otherwise
///   `OutOfRange` with `allowed` `"an integer ..."`) and `parameter` returns it as an
///   f64. In equations it reads as a number, so `eul == 3` is exact; like every
///   parameter it is never differentiated.
/// - **Tuple `let`**: `let (a, b) = (x + 1.0, 2.0 * y);` binds as many names (or `_`) as
///   the tuple on the right has values, all computed before any is bound (so
///   `let (a, b) = (b, a);` swaps).
/// - **Switches**: `crossing(sw) = g;` fires `sw` when `g` crosses zero either way;
///   `rising(g)` only from below, `falling(g)` only from above (the wrapper takes the
///   whole right side, and a vector switch gives every element that direction).
///   `update(sw) = ...;` is its new value.
/// - **Resets**: `reset(state, sw) = value;` sets the whole continuous `state` (scalar
///   or vector) when the scalar switch `sw` fires. A state may be reset by several
///   switches: when several fire at once the resets apply in the order of the
///   switches' flat indices, the later one winning. At most one reset of a state per
///   switch.
/// - **Sample states**: `samples(tau) { ... }` or `samples(tau, offset) { ... }` declares
///   them like states (`#[frozen]` allowed); `tau` and `offset` are expressions (a
///   parameter, an input, a number). Every sample state needs `update(d) = ...;`, its
///   value after each sample. Sample states can be read in every equation and are
///   differentiated like states (the sample Jacobian blocks `df/dd`, `dy/dd`, `dg/dx`,
///   `dg/dd`, `dg/du`).
/// - **Initial values from parameters**: the default of a state, switch or sample state
///   may be an expression of the parameters instead of a number: numbers, `PI`, the
///   sizes, the functions, `if .. else`, and in a `library!` its functions. A scalar is
///   given to every element, anything else has the item's shape. A quaternion from
///   initial Euler angles:
///
///   ```text
///   parameters { phi0: f64 [rad] = 0.0, theta0: f64 [rad] = 0.05, psi0: f64 [rad] = 0.0, }
///   states {
///       q: [f64; 4] [-] = [
///           cos(phi0 / 2.0) * cos(theta0 / 2.0) * cos(psi0 / 2.0)
///               + sin(phi0 / 2.0) * sin(theta0 / 2.0) * sin(psi0 / 2.0),
///           sin(phi0 / 2.0) * cos(theta0 / 2.0) * cos(psi0 / 2.0)
///               - cos(phi0 / 2.0) * sin(theta0 / 2.0) * sin(psi0 / 2.0),
///           cos(phi0 / 2.0) * sin(theta0 / 2.0) * cos(psi0 / 2.0)
///               + sin(phi0 / 2.0) * cos(theta0 / 2.0) * sin(psi0 / 2.0),
///           cos(phi0 / 2.0) * cos(theta0 / 2.0) * sin(psi0 / 2.0)
///               - sin(phi0 / 2.0) * sin(theta0 / 2.0) * cos(psi0 / 2.0),
///       ],
///       h: f64 [m] = h0 + 10.0 * k,                   // a scalar expression
///       #[frozen] dist: [f64; N] [m] = d0,            // sized: per size, d0 a [f64; N]
///   }
///   switches { mode: f64 [-] = if k > 1.0 { 1.0 } else { 0.0 }, }
///   ```
///
///   The component then implements `Component::initial_values`, which writes every
///   state, then every switch and sample state, from the current parameters; the model
///   calls it when it is built and after every `set_parameter` of the instance (values
///   set by name are kept). `META`'s `state_initial`, `switch_initial` and
///   `sample_initial` hold the values at the parameters' defaults, computed at compile
///   time by the same operations (a value that is not finite there is a compile error).
///   Reading a state, an input, a switch, a sample state, an output or `t` is a compile
///   error on the name (`an initial value can use parameters and numbers only`), and so
///   are a table lookup and a random draw. A component whose defaults are all numbers
///   expands as before (the trait's `initial_values` copies `META`'s).
/// - **Random draws**: `normal()` (standard normal) and `uniform()` (on `[0, 1)`) can
///   only be used in what an `update(d)` of a sample state computes (also through a
///   `let`). Every call site is one draw per sample (a `let` bound to a draw and used
///   twice is one draw, and so is `k * normal()` in every element of a vector `k`); all
///   sites are drawn at each sample, in source order, whatever branches are taken. In
///   the sample Jacobian a draw is a constant at its mean (0 for `normal()`, 1/2 for
///   `uniform()`).
/// - **Lanes**: `normal(k)` and `uniform(k)` draw from lane `k` of the instance's
///   stream (`k` an index known at compile time, 0 to 4095: a number, a size, the
///   index of a `for`): an independent stream whose draws do not depend on the other
///   lanes or on the instance's own stream. A bank of noise sources draws source `i`
///   from lane `i` (`update(w[i]) = rms[i] * normal(i);` in a `for`), so that adding a
///   source or turning one off leaves the others' sequences as they were. An integer
///   parameter named `see` (EASY5's SEE) keys the instance's stream and its lanes too
///   (0: the model's seed and the instance's name alone; see `ae_runtime::random`).
/// - **Requirements**: `require(condition, "message");` (a condition of parameters,
///   inputs, states, sample states or `t`; no draws) is checked at the start of every
///   run and at every instant, before its updates. One that is false stops the run
///   with `SolveError::Requirement`, naming the instance and the time, with the
///   message and the values the condition read (`... (bp = 20, tau = 0.1)`). Use it
///   for rules that join several values, which no single parameter's range can say
///   (BW: `require(bp * tau <= 1.0, "...")`).
/// - Every value an update, reset or sample update computes is taken from the values
///   before the event or sample.
///
/// # Sizes, `for` and elements
///
/// One declaration serves a bank of any size. The struct takes size parameters, each
/// with the inclusive range of the sizes it supports, and `Component` is implemented
/// for every size in the range (for several sizes, every combination, at most 64).
/// Each impl is generated as if the component had been written at that size, so it is
/// straight-line code with exact Jacobians and sparsity patterns, and `META` is a
/// constant:
///
/// ```text
/// component! {
///     /// N first-order lags.
///     pub struct Bank<const N: usize> where N in 1..=12 {    // `<const N: usize, const M:
///                                                           // usize> where N in 1..=4, M in 2..3`
///         parameters { tau: [f64; N] [s] = 1.0 where > 0.0,  // a field `[f64; N]`, default [1.0; N]
///                      k: [[f64; 3]; N] [-] = 0.5,
///                      fun: Table<{N + 1}> [-], }            // rows [x, f1 .. fN]
///         inputs     { u: [f64; N] [-] = 0.0, }
///         states     { x: [f64; N] [-] = 0.0, }
///         samples(0.1) { w: [f64; N] [-] = 0.0, }
///         outputs    { y: [f64; N] [-], mean: f64 [-], ends: [f64; 2] [-], }
///         equations {
///             for i in 0..N {                                // unrolled: `i` is a number
///                 let e = u[i] - x[i] + w[i];                // a `let` of one iteration
///                 der(x[i]) = e / tau[i];                    // an element's equation
///                 y[i] = lookup(fun, x[i])[i] + dot(k[i], [1.0, 0.0, i]);
///                 update(w[i]) = 0.1 * normal();             // one draw per element, in order
///             }
///             mean = sum(x) / N;                             // a size reads as a number
///             ends[0] = x[0];                                // elements outside a `for` too
///             ends[1] = x[N - 1];
///         }
///     }
/// }
/// let bank = Bank::<4>::default();                           // `Bank<4>: Component`
/// ```
///
/// - **Sizes**: `<const N: usize, ...>` after the name, then `where N in a..=b, ...`
///   (or `a..b`, excluding `b`) with integer literals. A size without its range, an
///   empty range or more than 64 combinations is a compile error. The struct is generic
///   over the sizes, with a `Default` for every size; `META.type_name` is `Bank<4>`.
/// - **Lengths** may use the sizes: `[f64; N]`, `[[f64; 3]; N]`, `[[f64; M]; N]`, and
///   for inputs, states, switches, sample states and outputs `{N + 1}` too (`+ - * / %`
///   of sizes and integers in braces). A parameter's array takes a number or a size (it
///   is a field of the generic struct); a table any count, `Table<{N + 1}>`, `Table2<N>`.
///   At `N = 1`, `[f64; N]` is a scalar in equations (and `x[0]` reads it). A sized
///   item's default is one number for every element; a sized table has none (it starts
///   as one row of zeros). An array of tables (`[Table<C>; N]`) is not supported: one
///   table of `N + 1` columns holds N functions of one variable.
/// - **`for i in a..b { ... }`** (or `a..=b`) is unrolled at compile time; its bounds
///   are integers, sizes and indices of enclosing `for`s, with `+ - * /`. `i` is a
///   number in expressions and an index (`x[i]`, `x[i + 1]`, `m[i][j]`; indices are
///   such integer expressions everywhere). A `let` in the body lives for one iteration;
///   every `normal()` or `uniform()` in it is one draw per iteration. A mistake in the
///   body is reported once, with the index at which it was found when it depends on it
///   (`... (with i = 2)`), and a mistake at some sizes only with the size
///   (`... (with N = 1)`).
/// - **Elements**: `y[i] = ...;`, `der(x[i])`, `crossing(sw[i])`, `update(sw[i])`,
///   `update(d[i])` and `reset(x[i], sw[i])` give one element (or matrix row) its
///   equation, in a `for` or not. Every element needs exactly one: a missing one is
///   named (`` `y[1]` and `y[3]` have no equation ``), and so is one given twice. An
///   output can be read once all its elements have their equations.
///
/// # At one instant
///
/// An *instant* is a time at which discrete things happen: the start of a run, a
/// sample falling due, a zero-crossing function crossing zero in its direction. The
/// integrators step exactly onto sample times and locate crossings to a few ulps on
/// their dense output; at the instant `t` the model then does this:
///
/// 0. **Requirements.** Every `require` is checked on the values before the instant
///    (at the start of a run, after the inputs are first evaluated); a false one stops
///    the run there.
/// 1. **One round of updates, all from the values before it.** Every sample due at `t`
///    (`update(d)` of each component whose clock has come) and every switch whose
///    crossing was located at `t` (`update(sw)` and the `reset(x, sw)` it carries) are
///    computed from the states, discrete states and inputs as they were just before
///    the round, then all are written together. A sample update therefore sees the
///    other samplers' old values: two samplers in series delay by two samples, as in
///    EASY5, and `update(y1) = y0` stores the previous `y0`.
/// 2. **Cascades to a fixed point.** The zero-crossing functions are evaluated again
///    and each is compared with its reference (its value before the instant, or after
///    its own last update): one that crossed zero in its direction fires in the next
///    round, which again computes everything from the values the previous round left.
///    Rounds repeat at the same `t` until none fires. A switch still firing after 100
///    rounds chatters: the run stops with an error naming it.
/// 3. **Restart.** If only sample states changed, the state is continuous and only its
///    derivative may jump: Gear keeps its order, step and Jacobian (its history is
///    corrected for the jump) and DOPRI5 its step. If a switch changed or a state was
///    reset, the integrator starts afresh from the new state.
///
/// After the instant a function that fired and was left at zero (or beyond) fires
/// again only once it has left zero and crossed back, so a ball resting on the floor
/// after its last bounce does not bounce again at once. At the start of a run there is
/// no past: a `rising` function already at or above zero fires, a `falling` one at or
/// below zero, an either-way one exactly at zero. Samples fall at `t_start + offset`,
/// then every `tau` (read at each sample, so a `tau` from an input may change); with
/// no offset the first is at `t_start` itself. An output time that coincides with an
/// instant records the values the instant leaves. Random draws come from the
/// instance's own stream (the model's seed and the instance's name, see
/// `ae_runtime::random`), so results do not depend on the order of evaluation.
#[proc_macro]
pub fn component(input: TokenStream) -> TokenStream {
    let source: proc_macro2::TokenStream = input.clone().into();
    let component = syn::parse_macro_input!(input as ast::Component);
    let carrier = flatten::carrier(&component.name, false, &source);
    let mut tokens = if !component.sizes.is_empty() || component.sizes_wrong {
        sized::expand(&component)
    } else {
        match lower::lower(&component) {
            Ok(lowered) => expand::expand(&component, lowered),
            Err(errors) => {
                // Report every error at once, and keep the struct so uses of it do not
                // turn one mistake into many.
                let mut tokens = expand::parameter_struct(&component);
                for error in errors {
                    tokens.extend(error.to_compile_error());
                }
                tokens
            }
        }
    };
    tokens.extend(carrier);
    tokens.into()
}

/// Declare a model: a struct of parts (components, submodels, arrays of them) and the
/// connections between them. See `ae_runtime::Part` and the `ae` crate's README.
///
/// ```text
/// ae::model! {
///     pub struct Airframe {
///         lo: LongitudinalDerivatives,    // a component or a submodel (a model)
///         en: [Engine; 4],                // a fixed array of parts
///         fleet: Vec<Airframe2>,          // an array sized at run time
///     }
///     connect {
///         lo => ll;                       // every output of lo into the same-named input of ll
///         gu.wm => ll.wm;                 // one port into one port
///         ap.uvw[2] => x.w;               // one element of a vector port (counted from 0)
///         en[k] => xf[k];                 // element-wise, for every k of `en`
///         lon.ll.q => lat.ld.q;           // paths through submodels
///     }
///     expose { moment = xf.m; }           // optional: `airframe.moment` is `airframe.xf.m`
/// }
/// let model = Airframe::default().build()?;
/// ```
///
/// `#[flatten]` before the `struct` compiles a model of components into one
/// component: one expression graph for all its parts (a connected input is the node of
/// the output feeding it), straight-line derivatives, one symbolic Jacobian, and no
/// run-time wiring between the parts. Ports and parameters keep their paths
/// (`fleet[3].rb.q`, `set_parameter("fleet[3].xf[2]", "loc", ..)`). What happens at
/// an instant is unchanged: every switch update sees the values before the event.
/// Its parts are components without sizes, sample states or draws, in fixed arrays;
/// each input is connected whole or not at all (see `flatten.rs`).
///
/// A flattened model may fix values when it is compiled, as Simulink inlines
/// parameters: they become numbers in its equations and fold with them (a gain of 1
/// vanishes, a branch on a fixed mode is decided, a rotation by fixed angles becomes
/// its direction cosines).
///
/// ```text
///     fixed {
///         af.cma = -1.0233;               // a parameter or an unconnected input
///         xf[0].loc = [0.0, -21.0, 0.0];  // a whole item, of its shape, in its range
///         en[k].tmx = 70000.0;            // every element of an array
///         * except gu.tst, gu11.tst;      // everything else at its default, but these
///     }
/// ```
///
/// A fixed parameter is refused by `set_parameter` (its `parameter` still reads the
/// value) and a fixed input is no longer an input; both errors say it was fixed.
/// Mistakes (an unknown item, a connected input, a value out of range) are compile
/// errors on your token. What stays settable, a flattened model computes from
/// parameters and free inputs alone once, not at every call (`Component::hold`):
/// the model holds those values again after a setting, and the generated code reads
/// them only while the inputs they came from still hold the same values.
///
/// Instances are named by their paths (`lon.ll`, `en[2]`, `fleet[17].gu`), in signals,
/// parameters, files and errors. A link between two component fields whose port is
/// unknown or whose sizes differ, a field the model does not have, and a port with two
/// sources are compile errors on your token; links through submodels are checked when
/// the model is built.
#[proc_macro]
pub fn model(input: TokenStream) -> TokenStream {
    let source: proc_macro2::TokenStream = input.clone().into();
    let model = syn::parse_macro_input!(input as model::ModelDecl);
    if model.flatten {
        return flatten::start(&model, source).into();
    }
    model::expand(&model).into()
}

/// The steps of a `#[flatten]` model (see `flatten.rs`): not for direct use.
#[doc(hidden)]
#[proc_macro]
pub fn __flatten(input: TokenStream) -> TokenStream {
    flatten::step(input.into()).into()
}

mod library;

/// Declare functions of the equation language once, with the components that use them.
///
/// ```text
/// ae::library! {
///     /// Saturation of `x` to [lo, hi] (element by element for a vector `x`).
///     fn sat(x, lo, hi) = min(max(x, lo), hi);
///     /// Dynamic pressure.
///     fn qbar(rho, v) = 0.5 * rho * v * v;
///     /// A function of functions (defined in any order).
///     fn qbar_limited(rho, v, qmax) = sat(qbar(rho, norm(v)), 0.0, qmax);
///
///     component! {
///         /// A saturated lag.
///         pub struct Limiter {
///             parameters { lim: f64 [-] = 1.0, }
///             inputs     { u: [f64; 3] [-] = 0.0, }
///             states     { x: f64 [-] = sat(2.0 * lim, 0.0, 1.5), } // an initial value
///             outputs    { y: [f64; 3] [-], m: f64 [-], }
///             equations {
///                 der(x) = sat(u[0] - x, -lim, lim);
///                 y = sat(u * x, -lim, lim);                      // a vector argument
///                 m = u[1].sat(-0.5, 0.5);                        // as a method
///             }
///         }
///     }
///     component! {
///         /// A drag lag on the dynamic pressure.
///         pub struct Drag {
///             parameters { rho: f64 [kg/m^3] = 1.225, cd: f64 [-] = 0.3,
///                          qmax: f64 [Pa] = 500.0, }
///             inputs     { v: [f64; 3] [m/s] = 0.0, }
///             states     { d: f64 [N] = 0.0, }
///             outputs    { q: f64 [Pa], }
///             equations {
///                 der(d) = cd * qbar(rho, v[0]) - d;
///                 q = qbar_limited(rho, v, qmax);
///             }
///         }
///     }
/// }
/// ```
///
/// - **Functions**: `fn name(a, b, ...) = expression;`, with doc comments. The body is
///   one expression of the equation language that reads its arguments, numbers and `PI`
///   only: not the items of a component, `t`, the sizes or a table (pass values as
///   arguments; call `lookup` in the component and pass what it gives). It may call the
///   built-in functions and the library's others, defined before or after it.
/// - **Shapes**: an argument has no type; it takes the value passed, a scalar, a vector,
///   a matrix or a condition, and the body is lowered with those values, so one
///   function serves every shape its body allows (`sat(u * x, -lim, lim)` saturates
///   each element). A mistake that depends on them (`dot` of a vector and a scalar) is
///   reported in the body, with the call that made it.
/// - **Inlined**: every call is expanded symbolically into the component's expression
///   graph, as if the body were written out with the arguments in place: Jacobians stay
///   exact, sparsity patterns are those of the written-out equations, and
///   subexpressions are shared with the rest of the component (the generated code is
///   the same). A `normal()` or `uniform()` in a function is one draw per call.
/// - **Where**: in equations, as methods (`u.sat(lo, hi)`), in the sample clock and in
///   initial values. Each `component!` inside expands exactly as a standalone
///   `component!` would, with the functions; components outside the `library!` do not
///   see them.
/// - **Errors**, at compile time on your token: a function named as a built-in one or
///   defined twice, an argument named twice, a body reading a name that is not an
///   argument, calling an unknown function or another with the wrong number of
///   arguments, or reading a table, and recursion (`f` calling itself, or `f -> g ->
///   f`), all on the definition (calls of such a function report nothing more); a call
///   of an unknown function (the library's functions are listed, the closest one
///   suggested) or with the wrong number of arguments (`` `sat(x, lo, hi)` takes 3
///   arguments, 2 given ``).
#[proc_macro]
pub fn library(input: TokenStream) -> TokenStream {
    library::expand(input.into()).into()
}
