//! Integrators: variable-step variable-order BDF ("Gear", the default, as in EASY5),
//! Dormand-Prince 5(4) and fixed-step RK4, all with switch-state events located on
//! their dense output, sample times stepped to exactly, and output at a fixed time
//! increment. The hybrid rules all three share live in [`events`].

mod bdf;
mod blocks;
mod dopri;
pub mod events;
#[cfg(test)]
mod hybrid_tests;
mod newton;
pub mod problems;
mod rk4;
mod team;
#[cfg(test)]
mod tests;

pub use bdf::bdf;
pub use blocks::MAX_BLOCK;
pub use dopri::dopri5;
pub use newton::SPARSE_THRESHOLD;
pub use rk4::{rk4, rk4_step_limit, stability_function, Rk4StepLimit};

use crate::ode::OdeSystem;
pub use crate::ode::{Event, SolveError, Stats};

/// Which integrator to use.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum Method {
    /// Variable-step, variable-order (1-5) backward differences with Newton iterations
    /// on the exact Jacobian (EASY5's "BCS Gear").
    #[default]
    Gear,
    /// Explicit Runge-Kutta 5(4) of Dormand and Prince with error control.
    DormandPrince,
    /// Classical fourth-order Runge-Kutta with a fixed step.
    Rk4 { step: f64 },
}

/// How the implicit integrator solves its Newton systems `(I - c J) d = r`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LinearSolver {
    /// When the system publishes its Jacobian pattern and has at least
    /// [`SPARSE_THRESHOLD`] states: dense LU per block if the pattern falls apart into
    /// independent blocks of at most [`MAX_BLOCK`] states (a fleet of airframes), sparse
    /// LU otherwise. Dense LU for smaller systems and systems without a pattern.
    #[default]
    Auto,
    /// Dense LU, whatever the size.
    Dense,
    /// Sparse LU on the system's pattern (dense if it has none).
    Sparse,
    /// Dense LU per independent block of the system's pattern, whatever the size, if
    /// no block exceeds [`MAX_BLOCK`] states (sparse LU otherwise; dense without a
    /// pattern).
    Blocks,
}

/// Settings of one simulation run.
#[derive(Debug, Clone, PartialEq)]
pub struct SimOptions {
    pub t_start: f64,
    pub t_stop: f64,
    /// Output every `dt_out` seconds (the EASY5 "time increment"), plus the stop time.
    pub dt_out: f64,
    pub method: Method,
    /// Relative and absolute local error tolerances.
    pub rtol: f64,
    pub atol: f64,
    /// Largest step; `None` means unlimited (but `dt_out` for a system with switches
    /// and no continuous state). Zero crossings are looked for at the end of each step:
    /// a crossing function that leaves zero and comes back within one step is not seen,
    /// so a model whose switches watch a signal no state follows (a relay on a source
    /// `sin(t)`) needs `h_max` below the shortest excursion it must catch.
    pub h_max: Option<f64>,
    /// Initial step; `None` chooses one from the derivatives.
    pub h_initial: Option<f64>,
    /// Give up after this many steps.
    pub max_steps: usize,
    /// Dense, sparse or block LU for the implicit integrator.
    pub linear_solver: LinearSolver,
    /// Threads for the implicit integrator's linear algebra: with more than one, the
    /// blocks of a block-diagonal Newton matrix ([`LinearSolver::Blocks`], a fleet) are
    /// factorised and solved side by side. The results are bit for bit those of one
    /// thread. The extra threads spin between the solves (they sleep 2 ms after the
    /// last), so a run takes that many cores for its whole length. It pays for large
    /// blocks in large numbers: B1 at N = 1000 (1000 blocks of 19 states) runs in 0.87
    /// of one thread's time on two, while at N = 100, or for 2000 blocks of 2 states,
    /// the solves are too short to share. 1 by default.
    pub threads: usize,
    /// Refuse, before the first step, a run that would record more output rows than
    /// this ([`SolveError::TooManyOutputs`]): 10 million by default, about 0.5 GiB for
    /// demo 1's 7 signals. A run that means to record more raises it.
    pub max_output_rows: usize,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            t_start: 0.0,
            t_stop: 1.0,
            dt_out: 0.1,
            method: Method::Gear,
            rtol: 1e-6,
            atol: 1e-8,
            h_max: None,
            h_initial: None,
            max_steps: 10_000_000,
            linear_solver: LinearSolver::Auto,
            threads: 1,
            max_output_rows: 10_000_000,
        }
    }
}

impl SimOptions {
    /// How many times a run with these options records at most: `t_start`, every
    /// multiple of `dt_out` before `t_stop`, and `t_stop` (a float: a tiny `dt_out`
    /// gives more than an integer holds).
    pub fn output_rows(&self) -> f64 {
        ((self.t_stop - self.t_start) / self.dt_out).floor() + 2.0
    }
}

/// What a run produced besides the recorded outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    pub stats: Stats,
    pub events: Vec<Event>,
    pub final_state: Vec<f64>,
}

/// Integrate `sys` from `x0` over `[t_start, t_stop]`. `record(sys, t, x)` is called at
/// `t_start`, at every multiple of `dt_out` and at `t_stop`, with the state interpolated
/// on the integrator's dense output.
pub fn simulate<S: OdeSystem>(
    sys: &mut S,
    x0: &[f64],
    options: &SimOptions,
    record: impl FnMut(&mut S, f64, &[f64]),
) -> Result<RunSummary, SolveError> {
    match options.method {
        Method::Gear => bdf(sys, x0, options, record),
        Method::DormandPrince => dopri5(sys, x0, options, record),
        Method::Rk4 { step } => rk4(sys, x0, options, step, record),
    }
}
