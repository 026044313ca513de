//! Trim: a steady state (or a steady manoeuvre) found by Newton's method on the
//! model's exact Jacobian, as EASY5's steady-state analysis and Simulink's `trim` and
//! `findop` find one.
//!
//! The unknowns are states (their values at the trim point) and free inputs used as
//! controls; the conditions are state derivatives equal to zero or to a given value
//! (a climb rate) and outputs (or states) equal to targets. The Jacobian of the
//! conditions with respect to the unknowns is read from the same chain-rule tape as
//! [`Model::linearize`]'s A, B, C and D: rows of A and B for derivative conditions, of
//! C and D for output conditions, exact, no perturbation.
//!
//! Parameters cannot be unknowns: components are differentiated with respect to their
//! states and inputs only, so no exact Jacobian with respect to a parameter exists.
//! An attitude is trimmed through its state (an Euler-angle or pitch state is an
//! unknown like any other); a parameter that only sets an initial state (an initial
//! pitch angle) is replaced by that state as the unknown.

use super::*;

use crate::linear::easy5_number;
use crate::ode::OdeSystem;
use nalgebra::{DMatrix, DVector};

/// Singular values of the scaled Jacobian below this fraction of the largest are zero.
const RANK_TOLERANCE: f64 = 1e-12;
/// Armijo's sufficient decrease of the merit function `|r|^2 / 2`.
const ARMIJO: f64 = 1e-4;
/// The shortest step the line search tries, as a fraction of the Gauss-Newton step.
const SHORTEST_STEP: f64 = 1e-10;
/// A component of a unit singular vector at least this fraction of its largest names
/// its unknown or condition in a singularity error.
const NAMED_COMPONENT: f64 = 0.1;

/// What an unknown of a trim is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UnknownKind {
    /// A state's value at the trim point.
    State,
    /// A free (unconnected) input, used as a control.
    Input,
}

/// What a condition of a trim sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConditionKind {
    /// A state derivative, `der(name)`, equals its target (zero for a steady state).
    Derivative,
    /// An output (or a state, named as a signal) equals its target.
    Output,
}

/// How the Gauss-Newton steps were solved, from the counts of conditions and unknowns.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrimMethod {
    /// As many conditions as unknowns: Newton's method, `J dz = -r`.
    Newton,
    /// More conditions than unknowns: Gauss-Newton, each step the least-squares
    /// solution of `J dz = -r`; the result minimises the sum of the squared residuals
    /// (each in its SI unit) and the residuals need not vanish.
    LeastSquares,
    /// Fewer conditions than unknowns: each step the minimum-norm solution of
    /// `J dz = -r` in the unknowns scaled by their Jacobian columns' norms (so that
    /// the result does not depend on the unknowns' units: every unknown, weighted by
    /// its effect, moves equally).
    MinimumNorm,
}

/// A trim problem: unknowns, conditions and the solver's settings, built by chaining
/// (`Trim::new().unknown_state("pend.theta").zero_derivative("pend.w")`) and solved by
/// [`Model::trim`].
///
/// Names are the model's: `instance.port`, `instance.port(k)` (elements from 1) or
/// EASY5's `PORTINSTANCE` (`TQ PEND`). A port of several elements names each of them.
#[derive(Debug, Clone, PartialEq)]
pub struct Trim {
    t: f64,
    unknowns: Vec<(UnknownKind, String)>,
    conditions: Vec<(ConditionKind, String, f64)>,
    tolerance: f64,
    max_iterations: usize,
}

impl Default for Trim {
    fn default() -> Self {
        Trim {
            t: 0.0,
            unknowns: Vec::new(),
            conditions: Vec::new(),
            tolerance: 1e-10,
            max_iterations: 50,
        }
    }
}

impl Trim {
    /// No unknowns, no conditions, `t = 0`, tolerance 1e-10, at most 50 iterations.
    pub fn new() -> Self {
        Self::default()
    }

    /// The time at which the model is trimmed (for time-varying models; default 0).
    pub fn at_time(mut self, t: f64) -> Self {
        self.t = t;
        self
    }

    /// A state (or every element of a state port) whose value at the trim point is
    /// unknown; its initial value ([`Model::set_initial`]) is the first guess.
    pub fn unknown_state(mut self, name: &str) -> Self {
        self.unknowns.push((UnknownKind::State, name.to_string()));
        self
    }

    /// A free input (or every element of one) used as a control; its value
    /// ([`Model::set_input`], or its default) is the first guess.
    pub fn unknown_input(mut self, name: &str) -> Self {
        self.unknowns.push((UnknownKind::Input, name.to_string()));
        self
    }

    /// The derivative of a state (of every element of a state port) is zero.
    pub fn zero_derivative(self, state: &str) -> Self {
        self.derivative_equals(state, 0.0)
    }

    /// The derivative of a state (of every element of a state port) equals `value`,
    /// in the state's unit per second: a climb rate, a steady turn rate.
    pub fn derivative_equals(mut self, state: &str, value: f64) -> Self {
        self.conditions
            .push((ConditionKind::Derivative, state.to_string(), value));
        self
    }

    /// An output (every element of an output port), or a state named as a signal,
    /// equals `value` at the trim point.
    pub fn output_equals(mut self, output: &str, value: f64) -> Self {
        self.conditions
            .push((ConditionKind::Output, output.to_string(), value));
        self
    }

    /// A condition is met when its residual is at most `tolerance` in magnitude, in
    /// its SI unit (default 1e-10); for least squares, when no step would change any
    /// residual by more than that. Once every condition is met one more full step is
    /// taken, and kept if it lowers the residuals: Newton's quadratic convergence
    /// usually takes them to round-off there.
    pub fn tolerance(mut self, tolerance: f64) -> Self {
        self.tolerance = tolerance;
        self
    }

    /// At most this many Gauss-Newton steps (default 50) to meet the tolerance, the
    /// final step from within it not counted.
    pub fn max_iterations(mut self, max_iterations: usize) -> Self {
        self.max_iterations = max_iterations;
        self
    }
}

/// One unknown of a solved trim.
#[derive(Debug, Clone, PartialEq)]
pub struct TrimUnknown {
    /// `instance.port(k)`, as [`Model::state_label`] or [`Model::input_label`].
    pub name: String,
    pub kind: UnknownKind,
    pub unit: &'static str,
    /// The first guess.
    pub initial: f64,
    /// The value at the trim point.
    pub value: f64,
}

/// One condition of a solved trim.
#[derive(Debug, Clone, PartialEq)]
pub struct TrimCondition {
    /// `der(instance.port(k))` for a derivative, the output's (or state's) label
    /// otherwise.
    pub name: String,
    pub kind: ConditionKind,
    pub unit: String,
    pub target: f64,
    /// The derivative's or output's value at the trim point.
    pub value: f64,
    /// `value - target`.
    pub residual: f64,
}

/// One Gauss-Newton step of a trim.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrimStep {
    /// Euclidean norm of the residuals before the step.
    pub residual_norm: f64,
    /// The fraction of the Gauss-Newton step the line search took (1 = the full step).
    pub step_length: f64,
}

/// A solved trim: the trim point, every unknown and condition, and how it got there.
/// `Display` prints it as a table.
#[derive(Debug, Clone, PartialEq)]
pub struct TrimReport {
    /// The time of the trim point.
    pub t: f64,
    /// Every state at the trim point (the unknown states trimmed, the others as they
    /// were): `model.linearize(report.t, &report.x, inputs, outputs)` linearises there.
    pub x: Vec<f64>,
    pub unknowns: Vec<TrimUnknown>,
    pub conditions: Vec<TrimCondition>,
    pub method: TrimMethod,
    /// The Gauss-Newton steps taken, in order.
    pub steps: Vec<TrimStep>,
    /// Euclidean norm of the residuals at the trim point.
    pub residual_norm: f64,
}

impl TrimReport {
    /// Number of Gauss-Newton steps taken.
    pub fn iterations(&self) -> usize {
        self.steps.len()
    }

    /// The trimmed value of the unknown `name` (its label, case-insensitive).
    pub fn value(&self, name: &str) -> Option<f64> {
        self.unknowns
            .iter()
            .find(|u| u.name.eq_ignore_ascii_case(name))
            .map(|u| u.value)
    }

    /// The residual of the condition `name` (`der(pend.w)`, or an output's label).
    pub fn residual(&self, name: &str) -> Option<f64> {
        self.conditions
            .iter()
            .find(|c| c.name.eq_ignore_ascii_case(name))
            .map(|c| c.residual)
    }

    /// The largest residual in magnitude.
    pub fn max_residual(&self) -> f64 {
        self.conditions
            .iter()
            .map(|c| c.residual.abs())
            .fold(0.0, f64::max)
    }
}

impl std::fmt::Display for TrimReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let method = match self.method {
            TrimMethod::Newton => "Newton",
            TrimMethod::LeastSquares => "Gauss-Newton, least squares",
            TrimMethod::MinimumNorm => "Gauss-Newton, minimum norm",
        };
        writeln!(
            f,
            "TRIM at t = {} ({method}: {}, {}): {}, residual norm {}",
            crate::ode::Compact(self.t),
            count(self.unknowns.len(), "unknown"),
            count(self.conditions.len(), "condition"),
            count(self.iterations(), "iteration"),
            easy5_number(self.residual_norm)
        )?;
        let width = self
            .unknowns
            .iter()
            .map(|u| u.name.len())
            .chain(self.conditions.iter().map(|c| c.name.len()))
            .fold("CONDITION".len(), usize::max);
        const W: usize = 15;
        writeln!(
            f,
            "  {:<width$}{:>W$}{:>W$}  UNIT",
            "UNKNOWN", "INITIAL", "VALUE"
        )?;
        for u in &self.unknowns {
            writeln!(
                f,
                "  {:<width$}{:>W$}{:>W$}  {}",
                u.name,
                easy5_number(u.initial),
                easy5_number(u.value),
                u.unit
            )?;
        }
        writeln!(
            f,
            "  {:<width$}{:>W$}{:>W$}{:>W$}  UNIT",
            "CONDITION", "TARGET", "VALUE", "RESIDUAL"
        )?;
        for c in &self.conditions {
            writeln!(
                f,
                "  {:<width$}{:>W$}{:>W$}{:>W$}  {}",
                c.name,
                easy5_number(c.target),
                easy5_number(c.value),
                easy5_number(c.residual),
                c.unit
            )?;
        }
        Ok(())
    }
}

/// `1 unknown`, `2 unknowns`.
fn count(n: usize, what: &str) -> String {
    format!("{n} {what}{}", if n == 1 { "" } else { "s" })
}

/// `a = 1.5, b = -2` for a message.
fn listing(values: &[(String, f64)]) -> String {
    values
        .iter()
        .map(|(name, value)| format!("{name} = {value}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn singular_detail(unknowns: &[String], conditions: &[String]) -> String {
    let mut parts = Vec::new();
    match unknowns {
        [] => {}
        [one] => parts.push(format!(
            "the unknown {one} changes no condition independently of the other unknowns"
        )),
        many => parts.push(format!(
            "the unknowns {} can move together without changing any condition",
            many.join(", ")
        )),
    }
    match conditions {
        [] => {}
        [one] => parts.push(format!(
            "the condition {one} cannot be moved independently of the others"
        )),
        many => parts.push(format!(
            "the conditions {} cannot be moved independently by these unknowns",
            many.join(", ")
        )),
    }
    parts.join("; ")
}

/// Why a trim failed. On any error the model is left as it was.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrimError {
    /// A name that the model does not know as what it was given for.
    #[error("{role} `{name}`: {source}{hint}")]
    Name {
        /// `unknown state`, `unknown input`, `derivative condition` or `output condition`.
        role: &'static str,
        name: String,
        source: Box<ModelError>,
        /// What the name is instead, when it is something else.
        hint: String,
    },
    /// Two unknowns, or two conditions, on the same scalar.
    #[error("{role} `{name}`: {label} is already {what} (twice would make the trim singular)")]
    Duplicate {
        role: &'static str,
        what: &'static str,
        name: String,
        label: String,
    },
    #[error("a trim needs at least one {0}")]
    Empty(&'static str),
    /// A tolerance, target or time that is not a valid number.
    #[error("{what} = {value} is not valid: {allowed}")]
    Setting {
        what: String,
        value: f64,
        allowed: &'static str,
    },
    /// A condition on something trim holds fixed.
    #[error("condition `{name}`: {reason}")]
    Refused { name: String, reason: String },
    /// The model refused its initial state.
    #[error("trim: {0}")]
    Model(Box<ModelError>),
    /// A condition, or an entry of the Jacobian, is NaN or infinite at an iterate.
    #[error("{what} = {value} is not finite at {}", listing(.at))]
    NotFinite {
        /// `condition der(x)` or `d der(x) / d u`.
        what: String,
        value: f64,
        at: Vec<(String, f64)>,
    },
    /// An unknown whose Jacobian column is zero.
    #[error(
        "no condition depends on {unknown} at iteration {iteration} ({}): drop it as an \
         unknown or add a condition that depends on it",
        listing(.at)
    )]
    NoEffect {
        unknown: String,
        iteration: usize,
        at: Vec<(String, f64)>,
    },
    /// A condition whose Jacobian row is zero.
    #[error(
        "condition {condition} depends on none of the unknowns at iteration {iteration} \
         ({}): add an unknown that moves it or drop it",
        listing(.at)
    )]
    Unreachable {
        condition: String,
        iteration: usize,
        at: Vec<(String, f64)>,
    },
    /// The Jacobian, scaled, is rank-deficient: the unknowns and conditions named span
    /// its singular directions.
    #[error(
        "the trim Jacobian is singular at iteration {iteration} ({}): {}",
        listing(.at),
        singular_detail(.unknowns, .conditions)
    )]
    Singular {
        unknowns: Vec<String>,
        conditions: Vec<String>,
        iteration: usize,
        at: Vec<(String, f64)>,
    },
    /// The iteration limit was reached.
    #[error(
        "trim did not converge in {iterations} iterations: residual norm {}, worst {worst} \
         = {}; last iterate {}",
        easy5_number(*.residual_norm),
        easy5_number(*.worst_residual),
        listing(.last)
    )]
    NotConverged {
        iterations: usize,
        residual_norm: f64,
        worst: String,
        worst_residual: f64,
        last: Vec<(String, f64)>,
    },
    /// No step along the Gauss-Newton direction reduced the residuals.
    #[error(
        "trim stalled after {iterations} iterations: no step along the Gauss-Newton \
         direction reduces the residuals, whose norm has a minimum of about {} near {} \
         (worst {worst} = {}), which is not a trim: there is none near this guess, or the \
         tolerance is below the round-off of the model's equations",
        easy5_number(*.residual_norm),
        listing(.last),
        easy5_number(*.worst_residual)
    )]
    Stalled {
        iterations: usize,
        residual_norm: f64,
        worst: String,
        worst_residual: f64,
        last: Vec<(String, f64)>,
    },
    /// A component's `require` fails at the trim point.
    #[error("the trim point breaks a requirement: {0}")]
    Requirement(String),
}

/// A resolved unknown: a state or global input, and its model column.
struct Unknown {
    kind: UnknownKind,
    name: String,
    unit: &'static str,
    /// State index or global input index.
    slot: usize,
    column: usize,
}

/// What a condition reads.
#[derive(Clone, Copy, PartialEq)]
enum Quantity {
    Derivative(usize),
    Output(usize),
    State(usize),
}

struct Condition {
    kind: ConditionKind,
    name: String,
    unit: String,
    quantity: Quantity,
    target: f64,
}

fn name_error(role: &'static str, name: &str, source: ModelError, hint: &str) -> TrimError {
    TrimError::Name {
        role,
        name: name.to_string(),
        source: Box::new(source),
        hint: hint.to_string(),
    }
}

/// The unit of a state's derivative.
fn per_second(unit: &str) -> String {
    match unit {
        "" | "-" | "none" => "1/s".to_string(),
        unit => format!("{unit}/s"),
    }
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().map(|r| r.abs()).fold(0.0, f64::max)
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|r| r * r).sum::<f64>().sqrt()
}

impl<C: Part> Model<C> {
    /// Finds a trim point: the values of `trim`'s unknowns at which its conditions
    /// hold, by Newton's method with the exact Jacobian (Gauss-Newton, least squares
    /// or minimum norm, when the counts differ: see [`TrimMethod`]), each step
    /// shortened by a backtracking line search (Armijo's rule on `|r|^2 / 2`, with
    /// quadratic interpolation) until it reduces the residuals.
    ///
    /// The first guess is the model as it stands: its initial state and the inputs'
    /// values; switches and sample states are held. On success the model is left at
    /// the trim point: the unknown inputs hold their trimmed values and the unknown
    /// states are set as initial values (as [`Model::set_initial`] sets them), so that
    /// a simulation starts there and `model.linearize(report.t, &report.x, ..)`
    /// linearises there. On an error the model is left as it was.
    pub fn trim(&mut self, trim: &Trim) -> Result<TrimReport, TrimError> {
        check_settings(trim)?;
        let unknowns = self.trim_unknowns(trim)?;
        let conditions = self.trim_conditions(trim)?;
        let mut x = self.x_initial.clone();
        self.check_state("trim", trim.t, &x)
            .map_err(|e| TrimError::Model(Box::new(e)))?;
        let initial: Vec<f64> = unknowns
            .iter()
            .map(|u| match u.kind {
                UnknownKind::State => x[u.slot],
                UnknownKind::Input => self.u[u.slot],
            })
            .collect();
        match self.solve_trim(trim, &unknowns, &conditions, &initial, &mut x) {
            Ok(report) => {
                for u in unknowns.iter().filter(|u| u.kind == UnknownKind::State) {
                    self.x_initial[u.slot] = x[u.slot];
                    self.x_initial_set[u.slot] = true;
                }
                Ok(report)
            }
            Err(e) => {
                self.set_unknowns(&unknowns, &initial, &mut x);
                Err(e)
            }
        }
    }

    fn trim_unknowns(&self, trim: &Trim) -> Result<Vec<Unknown>, TrimError> {
        let mut unknowns: Vec<Unknown> = Vec::new();
        for (kind, name) in &trim.unknowns {
            let (role, resolved) = match kind {
                UnknownKind::State => ("unknown state", self.trim_states(name)?),
                UnknownKind::Input => ("unknown input", self.trim_inputs(name)?),
            };
            for unknown in resolved {
                if unknowns.iter().any(|u| u.column == unknown.column) {
                    return Err(TrimError::Duplicate {
                        role,
                        what: "an unknown",
                        name: name.clone(),
                        label: unknown.name,
                    });
                }
                unknowns.push(unknown);
            }
        }
        if unknowns.is_empty() {
            return Err(TrimError::Empty(
                "unknown (`unknown_state`, `unknown_input`)",
            ));
        }
        Ok(unknowns)
    }

    /// The states `name` names as unknowns.
    fn trim_states(&self, name: &str) -> Result<Vec<Unknown>, TrimError> {
        let states = self.resolve(name, Kind::State).map_err(|e| {
            let hint = if self.resolve(name, Kind::Input).is_ok() {
                "; it is an input: use `unknown_input`"
            } else {
                ""
            };
            name_error("unknown state", name, e, hint)
        })?;
        Ok(states
            .into_iter()
            .map(|i| Unknown {
                kind: UnknownKind::State,
                name: self.state_label(i),
                unit: self.state_unit(i),
                slot: i,
                column: i,
            })
            .collect())
    }

    /// The free inputs `name` names as unknowns.
    fn trim_inputs(&self, name: &str) -> Result<Vec<Unknown>, TrimError> {
        let columns = self.free_input_columns(name).map_err(|e| {
            let hint = match e {
                ModelError::InputConnected { .. } => {
                    "; a connected input follows its source: make what drives the source \
                     the unknown, or `cut` the input first"
                }
                _ if self.resolve(name, Kind::State).is_ok() => {
                    "; it is a state: use `unknown_state`"
                }
                _ => "",
            };
            name_error("unknown input", name, e, hint)
        })?;
        Ok(columns
            .into_iter()
            .map(|c| {
                let i = self.free_inputs[c - self.nx];
                Unknown {
                    kind: UnknownKind::Input,
                    name: self.input_label(i),
                    unit: self
                        .port_of(i, |o| o.u, |m| m.inputs)
                        .map_or("", |p| p.unit),
                    slot: i,
                    column: c,
                }
            })
            .collect())
    }

    fn trim_conditions(&self, trim: &Trim) -> Result<Vec<Condition>, TrimError> {
        let mut conditions: Vec<Condition> = Vec::new();
        for (kind, name, target) in &trim.conditions {
            let role = match kind {
                ConditionKind::Derivative => "derivative condition",
                ConditionKind::Output => "output condition",
            };
            let resolved = match kind {
                ConditionKind::Derivative => self.derivative_conditions(name, *target)?,
                ConditionKind::Output => self.output_conditions(name, *target)?,
            };
            if !target.is_finite() {
                return Err(TrimError::Setting {
                    what: format!("the target of {role} `{name}`"),
                    value: *target,
                    allowed: "a finite number",
                });
            }
            for condition in resolved {
                if conditions.iter().any(|c| c.quantity == condition.quantity) {
                    return Err(TrimError::Duplicate {
                        role,
                        what: "a condition",
                        name: name.clone(),
                        label: condition.name,
                    });
                }
                conditions.push(condition);
            }
        }
        if conditions.is_empty() {
            return Err(TrimError::Empty(
                "condition (`zero_derivative`, `derivative_equals`, `output_equals`)",
            ));
        }
        Ok(conditions)
    }

    /// The derivatives of the states `name` names equal to `target`.
    fn derivative_conditions(&self, name: &str, target: f64) -> Result<Vec<Condition>, TrimError> {
        let states = self.resolve(name, Kind::State).map_err(|e| {
            let hint = if self.resolve(name, Kind::Output).is_ok() {
                "; it is an output: use `output_equals`"
            } else {
                ""
            };
            name_error("derivative condition", name, e, hint)
        })?;
        Ok(states
            .into_iter()
            .map(|i| Condition {
                kind: ConditionKind::Derivative,
                name: format!("der({})", self.state_label(i)),
                unit: per_second(self.state_unit(i)),
                quantity: Quantity::Derivative(i),
                target,
            })
            .collect())
    }

    /// The outputs (or states) `name` names equal to `target`.
    fn output_conditions(&self, name: &str, target: f64) -> Result<Vec<Condition>, TrimError> {
        let condition = |quantity, name, unit: &str| Condition {
            kind: ConditionKind::Output,
            name,
            unit: unit.to_string(),
            quantity,
            target,
        };
        match self
            .signal(name)
            .map_err(|e| name_error("output condition", name, e, ""))?
        {
            Signal::Outputs(outputs) => Ok(outputs
                .into_iter()
                .map(|i| {
                    condition(
                        Quantity::Output(i),
                        self.output_label(i),
                        self.output_unit(i),
                    )
                })
                .collect()),
            Signal::States(states) => Ok(states
                .into_iter()
                .map(|i| condition(Quantity::State(i), self.state_label(i), self.state_unit(i)))
                .collect()),
            Signal::Samples(_) => Err(TrimError::Refused {
                name: name.to_string(),
                reason: "a sample state is held at its value during a trim, so it cannot be \
                         a condition"
                    .to_string(),
            }),
        }
    }

    /// The unknowns at `z`: states into `x`, inputs into the model.
    fn set_unknowns(&mut self, unknowns: &[Unknown], z: &[f64], x: &mut [f64]) {
        for (unknown, &value) in unknowns.iter().zip(z) {
            match unknown.kind {
                UnknownKind::State => x[unknown.slot] = value,
                UnknownKind::Input => {
                    self.u[unknown.slot] = value;
                    self.unhold(self.input_owner(unknown.slot));
                }
            }
        }
    }

    /// The residuals `value - target` of `conditions` at `(t, x)` and the inputs as
    /// they stand (the derivatives into `dx`).
    fn trim_residuals(
        &mut self,
        t: f64,
        x: &[f64],
        conditions: &[Condition],
        dx: &mut [f64],
        r: &mut [f64],
    ) {
        self.rhs(t, x, dx);
        // `rhs` leaves the outputs no input reads as they were.
        if conditions
            .iter()
            .any(|c| matches!(c.quantity, Quantity::Output(_)))
        {
            self.evaluate_outputs(t, x);
        }
        for (residual, c) in r.iter_mut().zip(conditions) {
            let value = match c.quantity {
                Quantity::Derivative(i) => dx[i],
                Quantity::Output(i) => self.y[i],
                Quantity::State(i) => x[i],
            };
            *residual = value - c.target;
        }
    }

    /// The exact Jacobian of `conditions` with respect to `unknowns` at `(t, x)`: the
    /// rows of [`Model::linearize`]'s A and B (derivatives) and C and D (outputs) over
    /// the unknowns' columns; a state named as an output is a unit entry in its own
    /// column.
    fn trim_jacobian(
        &mut self,
        t: f64,
        x: &[f64],
        unknowns: &[Unknown],
        conditions: &[Condition],
    ) -> DMatrix<f64> {
        self.evaluate_jacobian(t, x);
        let columns: Vec<usize> = unknowns.iter().map(|u| u.column).collect();
        let rows: Vec<usize> = conditions
            .iter()
            .filter_map(|c| match c.quantity {
                Quantity::Derivative(i) => Some(self.state_row(i)),
                Quantity::Output(i) => Some(self.row_of_output[i]),
                Quantity::State(_) => None,
            })
            .collect();
        let from_tape = self.dense(&rows, &columns);
        let mut jacobian = DMatrix::zeros(conditions.len(), columns.len());
        let mut next = 0;
        for (r, c) in conditions.iter().enumerate() {
            match c.quantity {
                Quantity::State(i) => {
                    if let Some(j) = columns.iter().position(|&column| column == i) {
                        jacobian[(r, j)] = 1.0;
                    }
                }
                _ => {
                    jacobian.row_mut(r).copy_from(&from_tape.row(next));
                    next += 1;
                }
            }
        }
        jacobian
    }

    fn solve_trim(
        &mut self,
        trim: &Trim,
        unknowns: &[Unknown],
        conditions: &[Condition],
        initial: &[f64],
        x: &mut [f64],
    ) -> Result<TrimReport, TrimError> {
        let t = trim.t;
        let method = match conditions.len().cmp(&unknowns.len()) {
            std::cmp::Ordering::Equal => TrimMethod::Newton,
            std::cmp::Ordering::Greater => TrimMethod::LeastSquares,
            std::cmp::Ordering::Less => TrimMethod::MinimumNorm,
        };
        let at = |z: &[f64]| -> Vec<(String, f64)> {
            unknowns
                .iter()
                .zip(z)
                .map(|(u, &v)| (u.name.clone(), v))
                .collect()
        };
        let worst = |r: &[f64]| -> (String, f64) {
            let k = (0..r.len())
                .max_by(|&a, &b| r[a].abs().total_cmp(&r[b].abs()))
                .unwrap_or(0);
            (conditions[k].name.clone(), r[k])
        };
        let mut z = initial.to_vec();
        let mut dx = vec![0.0; self.nx];
        let mut r = vec![0.0; conditions.len()];
        self.set_unknowns(unknowns, &z, x);
        self.trim_residuals(t, x, conditions, &mut dx, &mut r);
        if let Some(k) = r.iter().position(|v| !v.is_finite()) {
            return Err(TrimError::NotFinite {
                what: format!("condition {}", conditions[k].name),
                value: r[k] + conditions[k].target,
                at: at(&z),
            });
        }
        let mut steps = Vec::new();
        let mut trial_z = z.clone();
        let mut trial_r = r.clone();
        loop {
            let iteration = steps.len();
            // Newton converges quadratically: once the conditions are met, one more
            // full step takes the residuals down to round-off. It is kept only if it
            // lowers them, and a failure to compute it leaves the trim as it is.
            let met = max_abs(&r) <= trim.tolerance;
            if met && max_abs(&r) == 0.0 {
                break;
            }
            if !met && iteration == trim.max_iterations {
                let (worst, worst_residual) = worst(&r);
                return Err(TrimError::NotConverged {
                    iterations: iteration,
                    residual_norm: norm(&r),
                    worst,
                    worst_residual,
                    last: at(&z),
                });
            }
            let jacobian = self.trim_jacobian(t, x, unknowns, conditions);
            let step = match gauss_newton_step(&jacobian, &r, unknowns, conditions, iteration) {
                Ok(step) => step,
                Err(_) if met => break,
                Err(e) => return Err(e.at(at(&z))),
            };
            let predicted = &jacobian * &step;
            // Least squares: converged when no step changes a residual by more than the
            // tolerance (the residuals are orthogonal to the range of J).
            if method == TrimMethod::LeastSquares && predicted.amax() <= trim.tolerance {
                break;
            }
            let merit = 0.5 * norm(&r).powi(2);
            let slope: f64 = r.iter().zip(predicted.iter()).map(|(a, b)| a * b).sum();
            let mut length = 1.0;
            let accepted = loop {
                for ((trial, &value), &dz) in trial_z.iter_mut().zip(&z).zip(step.iter()) {
                    *trial = value + length * dz;
                }
                self.set_unknowns(unknowns, &trial_z, x);
                self.trim_residuals(t, x, conditions, &mut dx, &mut trial_r);
                if met {
                    // (false for a NaN)
                    break max_abs(&trial_r) < max_abs(&r);
                }
                let trial_merit = 0.5 * norm(&trial_r).powi(2);
                if trial_merit <= merit + ARMIJO * length * slope {
                    break true;
                }
                // The minimum of the quadratic through merit, slope and trial_merit,
                // kept within [0.1, 0.5] of the step (halved past a NaN).
                let shrink = if trial_merit.is_finite() {
                    -slope * length / (2.0 * (trial_merit - merit - slope * length))
                } else {
                    0.5
                };
                length *= if shrink.is_finite() {
                    shrink.clamp(0.1, 0.5)
                } else {
                    0.5
                };
                if length < SHORTEST_STEP {
                    self.set_unknowns(unknowns, &z, x);
                    let (worst, worst_residual) = worst(&r);
                    return Err(TrimError::Stalled {
                        iterations: iteration,
                        residual_norm: norm(&r),
                        worst,
                        worst_residual,
                        last: at(&z),
                    });
                }
            };
            if accepted {
                steps.push(TrimStep {
                    residual_norm: norm(&r),
                    step_length: length,
                });
                std::mem::swap(&mut z, &mut trial_z);
                std::mem::swap(&mut r, &mut trial_r);
            }
            if met {
                break;
            }
        }
        // The model at the trim point (the last evaluation may have been a trial).
        self.set_unknowns(unknowns, &z, x);
        self.trim_residuals(t, x, conditions, &mut dx, &mut r);
        self.check_requirements(t, x)
            .map_err(|e| TrimError::Requirement(e.to_string()))?;
        Ok(TrimReport {
            t,
            x: x.to_vec(),
            unknowns: unknowns
                .iter()
                .zip(initial)
                .zip(&z)
                .map(|((u, &initial), &value)| TrimUnknown {
                    name: u.name.clone(),
                    kind: u.kind,
                    unit: u.unit,
                    initial,
                    value,
                })
                .collect(),
            conditions: conditions
                .iter()
                .zip(&r)
                .map(|(c, &residual)| TrimCondition {
                    name: c.name.clone(),
                    kind: c.kind,
                    unit: c.unit.clone(),
                    target: c.target,
                    value: residual + c.target,
                    residual,
                })
                .collect(),
            method,
            steps,
            residual_norm: norm(&r),
        })
    }
}

fn check_settings(trim: &Trim) -> Result<(), TrimError> {
    if !(trim.tolerance > 0.0 && trim.tolerance.is_finite()) {
        return Err(TrimError::Setting {
            what: "the trim tolerance".to_string(),
            value: trim.tolerance,
            allowed: "a finite number above 0",
        });
    }
    if !trim.t.is_finite() {
        return Err(TrimError::Setting {
            what: "the trim time".to_string(),
            value: trim.t,
            allowed: "a finite number",
        });
    }
    Ok(())
}

impl TrimError {
    /// The error with the iterate it happened at.
    fn at(mut self, iterate: Vec<(String, f64)>) -> Self {
        match &mut self {
            TrimError::NotFinite { at, .. }
            | TrimError::NoEffect { at, .. }
            | TrimError::Unreachable { at, .. }
            | TrimError::Singular { at, .. } => *at = iterate,
            _ => {}
        }
        self
    }
}

/// The Gauss-Newton step `dz` solving `J dz = -r` (least squares when overdetermined,
/// minimum norm in the column-scaled unknowns when underdetermined), or the error
/// naming why there is none: a non-finite entry, a zero column or row, or a singular
/// direction of `J` equilibrated by its row and column norms (so that the test does
/// not depend on the unknowns' and conditions' units).
fn gauss_newton_step(
    jacobian: &DMatrix<f64>,
    r: &[f64],
    unknowns: &[Unknown],
    conditions: &[Condition],
    iteration: usize,
) -> Result<DVector<f64>, TrimError> {
    let (rows, cols) = jacobian.shape();
    for j in 0..cols {
        for i in 0..rows {
            if !jacobian[(i, j)].is_finite() {
                return Err(TrimError::NotFinite {
                    what: format!("d {} / d {}", conditions[i].name, unknowns[j].name),
                    value: jacobian[(i, j)],
                    at: Vec::new(),
                });
            }
        }
    }
    let column_norms: Vec<f64> = (0..cols).map(|j| jacobian.column(j).norm()).collect();
    let row_norms: Vec<f64> = (0..rows).map(|i| jacobian.row(i).norm()).collect();
    if let Some(j) = column_norms.iter().position(|&n| n == 0.0) {
        return Err(TrimError::NoEffect {
            unknown: unknowns[j].name.clone(),
            iteration,
            at: Vec::new(),
        });
    }
    if let Some(i) = row_norms.iter().position(|&n| n == 0.0) {
        return Err(TrimError::Unreachable {
            condition: conditions[i].name.clone(),
            iteration,
            at: Vec::new(),
        });
    }
    let equilibrated = DMatrix::from_fn(rows, cols, |i, j| {
        jacobian[(i, j)] / (row_norms[i] * column_norms[j])
    });
    let svd = equilibrated.svd(true, true);
    let threshold = svd.singular_values.max() * RANK_TOLERANCE;
    // Adds to `out` the names of the large components of the unit vector `v`.
    let name_large = |v: Vec<f64>, names: &dyn Fn(usize) -> String, out: &mut Vec<String>| {
        let largest = v.iter().map(|c| c.abs()).fold(0.0, f64::max);
        for k in (0..v.len()).filter(|&k| v[k].abs() >= NAMED_COMPONENT * largest) {
            let name = names(k);
            if !out.contains(&name) {
                out.push(name);
            }
        }
    };
    let singular = |svd: &nalgebra::SVD<f64, nalgebra::Dyn, nalgebra::Dyn>| {
        let (mut bad_unknowns, mut bad_conditions) = (Vec::new(), Vec::new());
        for (k, &sigma) in svd.singular_values.iter().enumerate() {
            if sigma > threshold {
                continue;
            }
            // Only a square Jacobian's singular vectors are unique both ways: an
            // underdetermined one has a null space anyway, an overdetermined one
            // conditions no step can reach.
            if let (Some(v_t), true) = (&svd.v_t, rows >= cols) {
                let v = v_t.row(k).iter().copied().collect();
                name_large(v, &|j| unknowns[j].name.clone(), &mut bad_unknowns);
            }
            if let (Some(u), true) = (&svd.u, rows <= cols) {
                let v = u.column(k).iter().copied().collect();
                name_large(v, &|i| conditions[i].name.clone(), &mut bad_conditions);
            }
        }
        TrimError::Singular {
            unknowns: bad_unknowns,
            conditions: bad_conditions,
            iteration,
            at: Vec::new(),
        }
    };
    if svd.singular_values.iter().any(|&sigma| sigma <= threshold) {
        return Err(singular(&svd));
    }
    let scaled_step = if rows <= cols {
        // The equations hold exactly: row scaling leaves the solution as it is.
        let rhs = DVector::from_iterator(rows, r.iter().zip(&row_norms).map(|(v, n)| -v / n));
        svd.solve(&rhs, threshold)
    } else {
        // Least squares of the residuals as they are, in their units.
        let a = DMatrix::from_fn(rows, cols, |i, j| jacobian[(i, j)] / column_norms[j]);
        let rhs = DVector::from_iterator(rows, r.iter().map(|v| -v));
        a.svd(true, true).solve(&rhs, 0.0)
    };
    let scaled_step = scaled_step.map_err(|_| singular(&svd))?;
    Ok(DVector::from_iterator(
        cols,
        scaled_step.iter().zip(&column_norms).map(|(w, n)| w / n),
    ))
}
