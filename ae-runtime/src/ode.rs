//! What an integrator sees of a model: a first-order system with an exact Jacobian,
//! switch (zero-crossing) events and sample (time) events.

use faer::MatMut;

use crate::component::Direction;

/// The structural non-zeros of a sparse `df/dx`, compressed by column: the rows of
/// column `j` are `row_idx[col_ptr[j]..col_ptr[j + 1]]`, strictly increasing.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SparsityPattern {
    pub n: usize,
    pub col_ptr: Vec<usize>,
    pub row_idx: Vec<usize>,
}

/// `dx/dt = f(t, x)`, with its Jacobian and discrete events.
pub trait OdeSystem {
    /// Number of continuous states.
    fn len(&self) -> usize;
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// `dx = f(t, x)`.
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]);
    /// `jac = df/dx (t, x)`, dense, every entry written.
    fn jacobian(&mut self, t: f64, x: &[f64], jac: MatMut<'_, f64>);
    /// The pattern of `df/dx`, if the system knows it; large systems with a pattern
    /// are integrated with a sparse LU (see [`crate::solve::LinearSolver`]).
    fn jacobian_pattern(&self) -> Option<SparsityPattern> {
        None
    }
    /// The values of `df/dx` at `(t, x)` in the order of [`Self::jacobian_pattern`].
    /// Only called on systems that return a pattern.
    fn jacobian_values(&mut self, _t: f64, _x: &[f64], values: &mut [f64]) {
        values.fill(f64::NAN);
    }
    /// Number of zero-crossing functions (one per switch state).
    fn n_events(&self) -> usize {
        0
    }
    /// The direction in which each zero-crossing function fires.
    fn event_directions(&self) -> Vec<Direction> {
        vec![Direction::Either; self.n_events()]
    }
    /// Zero-crossing functions at `(t, x)` under the current discrete states.
    fn events(&mut self, _t: f64, _x: &[f64], _g: &mut [f64]) {}
    /// One round of updates at the instant `t`, all computed from the values before
    /// it and then applied together: the switches flagged in `fired`, the state resets
    /// they carry (written into `x`), and, when `sample` is true, every sample whose
    /// time has come. After it returns the right-hand side may be discontinuous at `t`.
    fn apply_events(
        &mut self,
        _t: f64,
        _x: &mut [f64],
        _fired: &[bool],
        _sample: bool,
    ) -> Result<(), SolveError> {
        Ok(())
    }
    /// The time of the next sample (a time event), if the system samples.
    fn next_sample(&self) -> Option<f64> {
        None
    }
    /// Human-readable name of zero-crossing function `i` (its switch), for errors.
    fn event_name(&self, i: usize) -> String {
        format!("event {i}")
    }
    /// Human-readable name of state `i` (component and port), for error messages.
    fn state_name(&self, i: usize) -> String {
        format!("x[{i}]")
    }
}

/// Why a run stopped early.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    #[error("step size {h:e} too small at t = {t} s")]
    StepSizeTooSmall { t: f64, h: f64 },
    #[error("state {state} became non-finite ({value}) at t = {t} s")]
    NonFinite { t: f64, state: String, value: f64 },
    #[error("more than {max_steps} steps before t = {t} s")]
    TooManySteps { t: f64, max_steps: usize },
    #[error("invalid options: {0}")]
    BadOptions(String),
    #[error(
        "switch {switch} chatters at t = {t} s: it still fires after {rounds} rounds of \
         updates at that instant"
    )]
    Chattering {
        t: f64,
        switch: String,
        rounds: usize,
    },
    #[error(
        "{instance}: sample interval tau = {tau} at t = {t} s; it must be positive and finite"
    )]
    SampleInterval { t: f64, instance: String, tau: f64 },
}
