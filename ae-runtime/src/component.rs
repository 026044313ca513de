//! The contract between a component written with `component!` and the model that
//! flattens it. A component is plain data (its parameters) plus pure functions of
//! `(t, x, s, u)`: states, discrete states and inputs are owned by the model.
//!
//! The discrete slice `s` of a component holds its switch states first, then its
//! sample states: `s[..META.ns()]` are switches, `s[META.ns()..]` samples.

use crate::table::TableError;

/// One declared item of a component: a parameter, input, state, switch state or output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Port {
    /// Name as declared (lower case in Rust, matched case-insensitively in files).
    pub name: &'static str,
    /// Rows x columns (a scalar is 1 x 1, a 3-vector 3 x 1); values are stored row-major.
    pub rows: usize,
    pub cols: usize,
    /// Offset of the first scalar in the component's flat vector of this kind.
    pub offset: usize,
    /// SI unit, as written in the declaration ("m/s", "rad", "none").
    pub unit: &'static str,
    /// One-line description.
    pub doc: &'static str,
    /// An input without a default: the model refuses to build unless it is connected.
    pub required: bool,
    /// A state that only serves simulation (a gust's penetration distance): frozen,
    /// i.e. left out, in linear analysis, as EASY5 does for BW, GA, GU and WM.
    pub frozen: bool,
}

impl Port {
    pub const fn len(&self) -> usize {
        self.rows * self.cols
    }

    pub const fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Name of scalar element `k` of this port, EASY5 style: `st(2)`, `a(1,3)` (1-based).
    pub fn element_name(&self, k: usize) -> String {
        if self.len() == 1 {
            self.name.to_string()
        } else if self.cols == 1 {
            format!("{}({})", self.name, k + 1)
        } else {
            format!("{}({},{})", self.name, k / self.cols + 1, k % self.cols + 1)
        }
    }
}

/// Which sign changes of a zero-crossing function fire its switch.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Direction {
    /// From below to at-or-above zero, or from above to at-or-below.
    #[default]
    Either,
    /// From below zero to at or above it (`crossing(s) = rising(g)`).
    Rising,
    /// From above zero to at or below it (`crossing(s) = falling(g)`).
    Falling,
}

impl Direction {
    /// `g` went from `from` to `to` across zero in this direction. A function exactly
    /// zero at `from` never counts: a switch that leaves its function at zero is not
    /// triggered again until the function has left zero.
    pub fn crossed(self, from: f64, to: f64) -> bool {
        let rising = from < 0.0 && to >= 0.0;
        let falling = from > 0.0 && to <= 0.0;
        match self {
            Direction::Either => rising || falling,
            Direction::Rising => rising,
            Direction::Falling => falling,
        }
    }
}

/// Everything the model needs to know about a component type, known at compile time.
#[derive(Debug, Clone, Copy)]
pub struct ComponentMeta {
    /// Rust type name, e.g. `LinearLongitudinal`.
    pub type_name: &'static str,
    /// EASY5 code, e.g. `LL` (empty for general-purpose blocks).
    pub code: &'static str,
    pub parameters: &'static [Port],
    pub inputs: &'static [Port],
    pub states: &'static [Port],
    pub switches: &'static [Port],
    /// Sample states, with offsets counted from the first sample state.
    pub samples: &'static [Port],
    pub outputs: &'static [Port],
    /// Defaults of the inputs, flattened (an unconnected input keeps its default).
    pub input_defaults: &'static [f64],
    /// Initial values of the continuous states, flattened.
    pub state_initial: &'static [f64],
    /// Initial values of the switch states, flattened.
    pub switch_initial: &'static [f64],
    /// Initial values of the sample states, flattened.
    pub sample_initial: &'static [f64],
    /// The direction of each switch's zero-crossing function (one per switch scalar).
    pub directions: &'static [Direction],
    /// Structural non-zeros of the four Jacobian blocks as (row, column) pairs;
    /// `Component::jacobian` writes the values in this order (generated components:
    /// by column, then row).
    pub dfdx: &'static [(u32, u32)],
    pub dfdu: &'static [(u32, u32)],
    pub dydx: &'static [(u32, u32)],
    pub dydu: &'static [(u32, u32)],
    /// Patterns over the sample states `d` (column or row = index among the sample
    /// states) and of the sample update `g` (`d+ = g(t, x, s, u)`), in the order
    /// `Component::sample_jacobian` writes them: `df/dd`, `dy/dd`, `dg/dx`, `dg/dd`,
    /// `dg/du`.
    pub dfdd: &'static [(u32, u32)],
    pub dydd: &'static [(u32, u32)],
    pub dgdx: &'static [(u32, u32)],
    pub dgdd: &'static [(u32, u32)],
    pub dgdu: &'static [(u32, u32)],
    /// The messages of the component's `require(condition, "message")`s.
    pub requirements: &'static [&'static str],
    /// The items a flattened model fixed when it was compiled (its `model!`'s `fixed`
    /// block), by path (`xf[2].loc`): no longer parameters to set or inputs to feed.
    pub fixed: &'static [&'static str],
    /// Whether [`Component::jacobian_pair`] or [`Component::state_jacobian_pair`]
    /// computes two instances at once (the model tries them on neighbouring instances
    /// of this type).
    pub pairs: bool,
}

impl ComponentMeta {
    pub const fn nx(&self) -> usize {
        self.state_initial.len()
    }
    pub const fn nu(&self) -> usize {
        self.input_defaults.len()
    }
    /// Number of switch scalars (and of zero-crossing functions).
    pub const fn ns(&self) -> usize {
        self.switch_initial.len()
    }
    /// Number of sample-state scalars.
    pub const fn nd(&self) -> usize {
        self.sample_initial.len()
    }
    pub fn ny(&self) -> usize {
        self.outputs.iter().map(Port::len).sum()
    }

    /// Scalar input `j` feeds scalar output `i` directly (`dy_i/du_j` structurally non-zero).
    pub fn feeds_through(&self, output: usize, input: usize) -> bool {
        self.dydu
            .iter()
            .any(|&(i, j)| i as usize == output && j as usize == input)
    }

    /// The port of `ports` holding flat scalar index `k`, with the element within it.
    pub fn locate(ports: &'static [Port], k: usize) -> Option<(&'static Port, usize)> {
        ports
            .iter()
            .find(|p| k >= p.offset && k < p.offset + p.len())
            .map(|p| (p, k - p.offset))
    }
}

/// Destination of one Jacobian evaluation: values in the order of the patterns of
/// [`ComponentMeta`].
pub struct JacobianBlocks<'a> {
    pub dfdx: &'a mut [f64],
    pub dfdu: &'a mut [f64],
    pub dydx: &'a mut [f64],
    pub dydu: &'a mut [f64],
}

/// Destination of [`Component::sample_jacobian`]: values in the order of the sample
/// patterns of [`ComponentMeta`].
pub struct SampleJacobianBlocks<'a> {
    pub dfdd: &'a mut [f64],
    pub dydd: &'a mut [f64],
    pub dgdx: &'a mut [f64],
    pub dgdd: &'a mut [f64],
    pub dgdu: &'a mut [f64],
}

/// Why a parameter could not be set.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParameterError {
    #[error("`{name}` is not a parameter of {component}")]
    Unknown {
        component: &'static str,
        name: String,
    },
    #[error("{component} parameter `{name}` holds {expected} values, {given} were given")]
    WrongLength {
        component: &'static str,
        name: String,
        expected: usize,
        given: usize,
    },
    #[error("{component} parameter `{name}`: {source}")]
    Table {
        component: &'static str,
        name: String,
        source: TableError,
    },
    #[error("{component} parameter `{name}` = {value} is out of range: {allowed}")]
    OutOfRange {
        component: &'static str,
        name: String,
        value: f64,
        /// The declared range, normalised (`> 0`, `1..=12`, `one of 1, 2, 3`, `an integer`).
        allowed: &'static str,
    },
    #[error(
        "{component} parameter `{name}` is fixed when the model is compiled (its `model!`'s \
         `fixed` block): change it there"
    )]
    Fixed {
        component: &'static str,
        name: String,
    },
    #[error("{component} parameter `{name}` element {index} is not finite ({value})")]
    NotFinite {
        component: &'static str,
        name: String,
        index: usize,
        value: f64,
    },
}

/// What a flattened model computed from its parameters and free inputs alone, kept
/// between calls: a fleet's copies turn their engines' mounting angles into
/// direction cosines once, not at every derivative. [`Component::hold`] fills it.
/// The generated code reads it only while the inputs it was computed from hold bit
/// for bit the values it was computed with (one straight-line test), and computes
/// afresh otherwise: a value not held costs time, never correctness. Setting a
/// parameter of the model empties it.
#[doc(hidden)]
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Held {
    inputs: Vec<f64>,
    values: Vec<f64>,
}

impl Held {
    /// `values`, computed from the inputs of `u` at the indices `inputs`.
    pub fn new(u: &[f64], inputs: &[usize], values: &[f64]) -> Held {
        Held {
            inputs: inputs.iter().map(|&i| u[i]).collect(),
            values: values.to_vec(),
        }
    }

    /// The values of the `M` inputs they were computed from, and the `N` values;
    /// `None` when nothing of that size is held.
    #[inline]
    pub fn get<const M: usize, const N: usize>(&self) -> Option<(&[f64; M], &[f64; N])> {
        Some((
            self.inputs.as_slice().try_into().ok()?,
            self.values.as_slice().try_into().ok()?,
        ))
    }
}

/// A component generated by `component!`.
///
/// Slices are flat: `x` the component's states, `s` its switch states, `u` its inputs,
/// `y` its outputs, in the order of [`ComponentMeta`]. The model guarantees the lengths.
pub trait Component: Clone {
    const META: ComponentMeta;

    /// Outputs `y = g(t, x, s, u)`.
    fn outputs(&self, t: f64, x: &[f64], s: &[f64], u: &[f64], y: &mut [f64]);
    /// State derivatives `dx = f(t, x, s, u)`.
    fn derivatives(&self, t: f64, x: &[f64], s: &[f64], u: &[f64], dx: &mut [f64]);
    /// Outputs and derivatives together: what the model calls when all of a
    /// component's inputs are known before its outputs. `component!` generates it with
    /// the two sharing their common subexpressions; by default it calls both.
    fn outputs_and_derivatives(
        &self,
        t: f64,
        x: &[f64],
        s: &[f64],
        u: &[f64],
        y: &mut [f64],
        dx: &mut [f64],
    ) {
        self.outputs(t, x, s, u, y);
        self.derivatives(t, x, s, u, dx);
    }
    /// Exact (symbolic) Jacobian blocks at `(t, x, s, u)`.
    fn jacobian(&self, t: f64, x: &[f64], s: &[f64], u: &[f64], jac: JacobianBlocks<'_>);
    /// The Jacobian blocks of two instances of this type at once, `self` at
    /// `(t, x[0], s[0], u[0])` into `jac[0]` and `other` at the second of each into
    /// `jac[1]`, each bit for bit what [`Component::jacobian`] writes. `component!`
    /// generates it for components with large Jacobians (400 arithmetic operations or
    /// more), computing the two in the two lanes of SIMD registers ([`crate::lanes`]); where
    /// the two take different branches of an `if`, both branches are computed and
    /// each lane keeps its own. It returns `false`, having written nothing, when the
    /// two differ at an `if` that holds another `if` (or, by default, when the type
    /// has no such code), and the model then calls `jacobian` for each.
    #[allow(clippy::too_many_arguments)]
    fn jacobian_pair(
        &self,
        other: &Self,
        t: f64,
        x: [&[f64]; 2],
        s: [&[f64]; 2],
        u: [&[f64]; 2],
        jac: [JacobianBlocks<'_>; 2],
    ) -> bool {
        let _ = (other, t, x, s, u, jac);
        false
    }
    /// The block df/dx alone, in the order of `META.dfdx`: all a model's integration
    /// needs of an instance none of whose inputs is connected and none of whose
    /// outputs a state derivative reads (a flattened copy in a fleet). `component!`
    /// generates it; by default it returns `false`, having written nothing, and the
    /// model calls [`Component::jacobian`].
    fn state_jacobian(&self, t: f64, x: &[f64], s: &[f64], u: &[f64], dfdx: &mut [f64]) -> bool {
        let _ = (t, x, s, u, dfdx);
        false
    }
    /// [`Component::state_jacobian`] of two instances at once, in SIMD lanes, as
    /// [`Component::jacobian_pair`] does for all the blocks.
    #[allow(clippy::too_many_arguments)]
    fn state_jacobian_pair(
        &self,
        other: &Self,
        t: f64,
        x: [&[f64]; 2],
        s: [&[f64]; 2],
        u: [&[f64]; 2],
        dfdx: [&mut [f64]; 2],
    ) -> bool {
        let _ = (other, t, x, s, u, dfdx);
        false
    }
    /// Computes, for the calls to come, what depends on the parameters and the
    /// inputs `u` alone ([`Held`]). A flattened model generates it; by default it
    /// does nothing. The model calls it when it is built and when a parameter or
    /// free input changes; a call it misses costs time, never correctness.
    fn hold(&mut self, u: &[f64]) {
        let _ = u;
    }
    /// One zero-crossing function per switch scalar (`z.len() == META.ns()`); the
    /// switch fires when its function crosses zero in its [`Direction`].
    fn zero_crossings(&self, t: f64, x: &[f64], s: &[f64], u: &[f64], z: &mut [f64]);
    /// At an event where switch scalar `k` fired for every `fired[k]`: writes the new
    /// values of those switches into `s_new[k]` and the resets they carry into
    /// `x_new`, all computed from the values before the event `(x, s, u)`. Entries not
    /// updated are left as they are (the model fills `s_new`, `x_new` with `s`, `x`).
    #[allow(clippy::too_many_arguments)]
    fn switch_updates(
        &self,
        fired: &[bool],
        t: f64,
        x: &[f64],
        s: &[f64],
        u: &[f64],
        s_new: &mut [f64],
        x_new: &mut [f64],
    );
    /// The initial values of the states (`x`) and of the discrete states (`s`: switches,
    /// then sample states) under the current parameters. The declaration's literals
    /// by default; a declaration whose initial values are expressions of parameters
    /// computes them here.
    fn initial_values(&self, x: &mut [f64], s: &mut [f64]) {
        let m = Self::META;
        x.copy_from_slice(m.state_initial);
        let (switches, samples) = s.split_at_mut(m.ns());
        switches.copy_from_slice(m.switch_initial);
        samples.copy_from_slice(m.sample_initial);
    }
    /// Period and offset `[tau, offset]` of the component's sample clock at `(t, x, s,
    /// u)` (samples at `t_start + offset`, then every `tau`); `[inf, 0]` without
    /// sample states.
    fn sample_clock(&self, t: f64, x: &[f64], s: &[f64], u: &[f64]) -> [f64; 2] {
        let _ = (t, x, s, u);
        [f64::INFINITY, 0.0]
    }
    /// At a sample: writes the new sample states into `s_new[META.ns()..]`, computed
    /// from the values before the sample and the draws of `rng`.
    fn sample_update(
        &self,
        t: f64,
        x: &[f64],
        s: &[f64],
        u: &[f64],
        rng: &mut crate::random::Stream,
        s_new: &mut [f64],
    ) {
        let _ = (t, x, s, u, rng, s_new);
    }
    /// Exact Jacobian blocks with respect to the sample states, and of the sample
    /// update, at `(t, x, s, u)` (random draws count as constants).
    fn sample_jacobian(
        &self,
        t: f64,
        x: &[f64],
        s: &[f64],
        u: &[f64],
        jac: SampleJacobianBlocks<'_>,
    ) {
        let _ = (t, x, s, u, jac);
    }
    /// The first requirement (`require(condition, "message")`) that `(t, x, s, u)`
    /// breaks, as its message with the values it read; `None` when all hold. The model
    /// checks them at the start of a run and after every instant.
    fn requirement(&self, t: f64, x: &[f64], s: &[f64], u: &[f64]) -> Option<String> {
        let _ = (t, x, s, u);
        None
    }
    /// Set a parameter by name (case-insensitive) from its flat, row-major values.
    fn set_parameter(&mut self, name: &str, values: &[f64]) -> Result<(), ParameterError>;
    /// The flat, row-major values of a parameter, by name (case-insensitive).
    fn parameter(&self, name: &str) -> Option<Vec<f64>>;
}

/// Check the values given for a parameter of `expected` scalars (used by generated code).
pub fn check_values(
    component: &'static str,
    name: &str,
    values: &[f64],
    expected: usize,
) -> Result<(), ParameterError> {
    if values.len() != expected {
        return Err(ParameterError::WrongLength {
            component,
            name: name.to_string(),
            expected,
            given: values.len(),
        });
    }
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(ParameterError::NotFinite {
            component,
            name: name.to_string(),
            index,
            value: values[index],
        }),
        None => Ok(()),
    }
}
