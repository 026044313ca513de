//! Variable-step, variable-order (1-5) backward differentiation formulas: EASY5's Gear.
//!
//! The formulation is that of Shampine & Reichelt, "The MATLAB ODE Suite" (1997), as
//! implemented in SciPy's `scipy/integrate/_ivp/bdf.py`: quasi-constant step size, the
//! history kept as the array `D` of backward differences (rescaled when the step size
//! changes), order and step chosen from the error estimates of orders `k-1`, `k`, `k+1`.
//! All `kappa` coefficients are zero, so the formulas are the true BDFs, not the NDFs.
//!
//! The corrector is solved by a simplified Newton iteration on `I - c*J` with the
//! system's exact Jacobian. As in CVODE, `J` is kept until the Newton iteration fails
//! to converge or it is [`JACOBIAN_MAX_AGE`] steps old (or, here, converged slowly:
//! [`SLOW_CONVERGENCE`]), and `I - c*J` is refactorised
//! only after a new `J` or when `c` drifted by more than [`REFACTOR_CHANGE`]. The
//! iteration stops as CVODE's does (see [`Bdf::newton_iterations`]), remembering the
//! convergence rate across steps, so that most steps take one iteration; its
//! convergence coefficient tightens with the order ([`convergence_coefficient`]).
//!
//! Step size and order are chosen as in SciPy, once `order + 1` steps of equal size
//! have been taken, but with CVODE's rules for the ratio: the error estimate is biased
//! ([`ERROR_BIAS`], [`HIGHER_ORDER_BIAS`]) rather than the step scaled by one safety
//! factor, and a proposed increase below [`KEEP_STEP_BELOW`] keeps step and order (and
//! with them the factorised Newton matrix and the difference array as they are).

use super::events::{self, AcceptedStep, AfterStep, InitialStep, Monitor, NonFiniteTrial, Restart};
use super::newton::NewtonMatrix;
use super::{RunSummary, SimOptions, SolveError, Stats};
use crate::ode::OdeSystem;

const MAX_ORDER: usize = 5;
/// Rows of the difference array: the state, `MAX_ORDER` differences, and the two extra
/// differences the order `k+1` error estimate needs.
const DIFFERENCE_ROWS: usize = MAX_ORDER + 3;
/// CVODE's Newton iteration: at most 3 iterations (`NLS_MAXCOR`); converged when the
/// weighted increment times the rate and the error constant is below 0.1 (`NLSCOEF`)
/// at order 1, less at higher orders ([`convergence_coefficient`]); the rate estimate
/// decays by 0.3 a step at most (`CRDOWN`); diverging when an increment is twice the
/// one before (`RDIV`).
const NEWTON_MAX_ITERATIONS: usize = 3;
const CONVERGENCE_COEFFICIENT: f64 = 0.1;
const RATE_MEMORY: f64 = 0.3;
const DIVERGENCE_RATIO: f64 = 2.0;
/// Bias on the error estimate when the next step is chosen from it: the step ratio at
/// order `k` is `1 / (ERROR_BIAS * err)^(1/(k+1))`, aiming every order at the same
/// error, `1/ERROR_BIAS` of the tolerance, where a constant safety factor aims the low
/// orders at far larger errors than the high ones. This is CVODE's rule (`BIAS1`,
/// `BIAS2`), whose bias is 6; with CVODE's Newton test, which leaves the correction and
/// so the error estimate less exact than CVODE's own needs, a bias of 6 .. 20 took
/// several times the rejected steps of the Gear of 32c246a on the stiff set (issue 11).
/// 64 (the old safety factor 0.5 at order 5: `0.5^6 = 1/64`) .. 100 take 0.9 .. 1.2
/// times CVODES's steps at equal error (the Oregonator the most, more with the larger
/// bias). Alone, 80 was the smallest with no more rejected steps than 32c246a in eight
/// of nine slightly perturbed runs (the bias moved by up to 0.4 %); with a new Jacobian
/// after slow convergence ([`SLOW_CONVERGENCE`]), 64 rejects no more than 32c246a in
/// every one of five such runs, in fewer steps (Oregonator 1.11 .. 1.14 times CVODES at
/// equal error, the others 0.82 .. 1.00), with at most 1.28 Newton iterations a step.
const ERROR_BIAS: f64 = 64.0;
/// Extra bias of the order `k+1` estimate, the least reliable of the three (it
/// differences two corrections): CVODE's `BIAS3 / BIAS2 = 10 / 6`. Measured within the
/// noise of the comparison with CVODES, with slightly fewer Newton iterations.
const HIGHER_ORDER_BIAS: f64 = 10.0 / 6.0;
/// A proposed step ratio in `[1, KEEP_STEP_BELOW)` keeps step and order: a small
/// increase does not pay for rescaling the differences, refactorising `I - c*J` (whose
/// convergence rate is then unknown, so the next Newton iteration usually takes two)
/// and the waiting for `order + 1` equal steps that restarts with every change.
/// CVODE's threshold (`ETA_MAX_FX`, formerly `THRESH`) is 1.5, which took about 10 %
/// more steps at equal error on the stiff set; no threshold, 1.1, 1.2 and 1.3 measured
/// alike there, and with 1.2 B1 (N = 100, rtol 1e-6 .. 1e-10) changes its step at 5 %
/// of its steps instead of 18 %.
const KEEP_STEP_BELOW: f64 = 1.2;
/// Bounds of the step ratio chosen after an error test.
const MIN_RATIO: f64 = 0.2;
const MAX_RATIO: f64 = 10.0;
/// Step ratio after the Newton iteration failed even with a fresh Jacobian.
const NON_CONVERGENCE_RATIO: f64 = 0.5;
/// Step ratio after a trial produced non-finite derivatives: such a step was far too
/// long, so shrink faster than for a slow Newton iteration.
const NON_FINITE_RATIO: f64 = 0.25;
/// Accepted steps after which the Jacobian is re-evaluated even if Newton converges.
const JACOBIAN_MAX_AGE: usize = 20;
/// A Newton iteration that converged with a measured rate above this, on a Jacobian
/// that was not new, has the next step start from a new one: the matrix has drifted
/// from the problem, and on the stiff set the steps the controller then chose failed
/// or were short (Oregonator 1.17 -> 1.10 times CVODES's steps at equal error with
/// `ERROR_BIAS` 80; B1 takes 8 % more Jacobians, which cost it under 0.5 %, and 1 %
/// more LUs). 0.3 changed less.
const SLOW_CONVERGENCE: f64 = 0.2;
/// Relative change of `c` beyond which `I - c*J` is refactorised.
const REFACTOR_CHANGE: f64 = 0.3;

/// `gamma_k = sum_{j=1..k} 1/j` for k = 0..=MAX_ORDER; with all `kappa = 0` this is
/// also `alpha_k`, the coefficient of the corrector in the order-`k` formula. A table,
/// because the predictor reads it for every state at every step.
const GAMMA: [f64; MAX_ORDER + 1] = [
    0.0,
    1.0,
    1.0 + 1.0 / 2.0,
    1.0 + 1.0 / 2.0 + 1.0 / 3.0,
    1.0 + 1.0 / 2.0 + 1.0 / 3.0 + 1.0 / 4.0,
    1.0 + 1.0 / 2.0 + 1.0 / 3.0 + 1.0 / 4.0 + 1.0 / 5.0,
];

fn gamma(k: usize) -> f64 {
    GAMMA[k]
}

/// How much the order-`k` predictor amplifies independent errors in the last `k+1`
/// solution values: it extrapolates them with the weights `C(k+1, j)`, `j = 1..=k+1`
/// (alternating in sign), whose squares sum to `C(2k+2, k+1) - 1`.
fn predictor_noise_gain(k: usize) -> f64 {
    let central_binomial = (0..=k).fold(1.0, |b, i| b * (2 * k + 2 - i) as f64 / (i + 1) as f64);
    (central_binomial - 1.0).sqrt()
}

/// Newton convergence coefficient at order `k`: CVODE's `NLSCOEF` at order 1, divided
/// by the square root of how much more the order-`k` predictor amplifies what the
/// iteration leaves unconverged ([`predictor_noise_gain`]; 0.1, 0.072, 0.052, 0.038,
/// 0.027 for orders 1 to 5). The correction left in one step's solution enters the
/// history, and the next step's predictor, and with it the error estimate, carry it
/// amplified; at orders 4 and 5 (2.7 and 3.7 times order 1 in this square root) that
/// made the error estimate noisy enough to fail steps the controller had chosen. Only
/// the square root: the full gain (an upper bound, for uncorrelated errors) took up to
/// 1.43 Newton iterations a step at rtol 1e-4. On the stiff set (nine slightly
/// perturbed runs each), 0.1 at every order rejected more steps than the Gear of
/// 32c246a at 7.4 problems and tolerances a run (24 steps more in all); this, at 0.6
/// (under one step).
fn convergence_coefficient(k: usize) -> f64 {
    CONVERGENCE_COEFFICIENT * (predictor_noise_gain(1) / predictor_noise_gain(k)).sqrt()
}

/// The step ratio that the error `error` of a formula of order `k` allows, with the
/// bias `bias` on it and the factor `safety` for the Newton iterations taken.
fn step_ratio(error: f64, k: usize, bias: f64, safety: f64) -> f64 {
    safety * (bias * error).powf(-1.0 / (k + 1) as f64)
}

/// Error constant of the order-`k` BDF: the local error is about this times
/// `D^(k+1) y`.
fn error_constant(k: usize) -> f64 {
    1.0 / (k + 1) as f64
}

/// Integrates `sys` from `x0` with variable-order BDF under `options` (`rtol`, `atol`,
/// `h_max`, `h_initial`, `max_steps`), calling `record` as described in
/// [`super::simulate`] with states from the BDF interpolating polynomial.
pub fn bdf<S: OdeSystem>(
    sys: &mut S,
    x0: &[f64],
    options: &SimOptions,
    mut record: impl FnMut(&mut S, f64, &[f64]),
) -> Result<RunSummary, SolveError> {
    events::check_adaptive_start(sys, options, x0)?;

    let mut stats = Stats::default();
    let mut gear = Bdf::new(sys, options);
    let mut x_start = x0.to_vec();
    let mut monitor = Monitor::start(sys, options, &mut x_start, &mut stats, &mut record)?;
    gear.start(
        sys,
        options.t_start,
        &x_start,
        options.h_initial,
        &mut stats,
    )?;

    while !events::reached(gear.t, options.t_stop) {
        if stats.steps >= options.max_steps {
            return Err(SolveError::TooManySteps {
                t: gear.t,
                max_steps: options.max_steps,
            });
        }
        let limit = monitor.horizon(sys, options.t_stop);
        gear.step(sys, limit, &mut stats)?;
        stats.steps += 1;
        if sys.next_sample().is_some_and(|ts| ts <= gear.t) {
            // The derivative before the sample, to see how far the sample moves it.
            sys.rhs(gear.t, gear.differences.row(0), &mut gear.f_before);
            stats.rhs_evaluations += 1;
        }

        let interpolant = Interpolant {
            t_new: gear.t,
            h: gear.h,
            order: gear.order,
            differences: &gear.differences,
        };
        let dense = |t: f64, out: &mut [f64]| interpolant.eval(t, out);
        let accepted = AcceptedStep {
            t_old: gear.t_old,
            t_new: gear.t,
            x_new: gear.differences.row(0),
            dense: &dense,
        };
        match monitor.after_step(sys, accepted, &mut gear.x_event, &mut stats, &mut record)? {
            AfterStep::Restart {
                t,
                kind: Restart::Full,
            } => {
                let x_event = std::mem::take(&mut gear.x_event);
                gear.start(sys, t, &x_event, None, &mut stats)?;
                gear.x_event = x_event;
            }
            AfterStep::Restart {
                kind: Restart::AfterSample,
                ..
            } => {
                // The step that landed on the sample chooses the next as any step does.
                gear.choose_order_and_step();
                gear.continue_after_sample(sys, &mut stats)?;
            }
            AfterStep::Continue => gear.choose_order_and_step(),
        }
    }

    let final_state = gear.differences.row(0).to_vec();
    let events = monitor.finish(sys, options.t_stop, &final_state, &mut record);
    Ok(RunSummary {
        stats,
        events,
        final_state,
    })
}

/// Integrator state and workspace, allocated once per run.
struct Bdf {
    n: usize,
    rtol: f64,
    atol: f64,
    h_max: f64,
    t_stop: f64,

    t: f64,
    /// Start of the last accepted step.
    t_old: f64,
    /// Step size the differences are scaled to.
    h: f64,
    /// The step the controller chose, before any shortening to land on a sample or
    /// the stop time: the next interval starts from it, not from the landing step.
    h_wanted: f64,
    order: usize,
    /// Steps taken with the current order and step size; order changes wait for
    /// `order + 1` of them, so the differences reflect the current step size.
    equal_steps: usize,
    differences: Differences,
    newton: NewtonMatrix,
    /// Accepted steps since the Jacobian was evaluated.
    jacobian_age: usize,
    /// The Jacobian was evaluated during the current step; a Newton failure then means
    /// the step is too long, not the Jacobian too old.
    jacobian_fresh: bool,
    /// Convergence rate of the Newton iteration, remembered across steps; 1 after a
    /// factorisation, when nothing is known.
    convergence_rate: f64,
    /// Error norm of the last accepted step, and its step-size safety factor for the
    /// Newton iterations it took.
    error_norm: f64,
    safety: f64,

    y_predict: Vec<f64>,
    psi: Vec<f64>,
    /// Error weights `atol + rtol*|y|`: of the prediction during Newton, of the accepted
    /// state afterwards.
    scale: Vec<f64>,
    y_new: Vec<f64>,
    /// Accumulated Newton correction `y_new - y_predict` (= `D^(k+1)` of the new step).
    correction: Vec<f64>,
    delta: Vec<f64>,
    f: Vec<f64>,
    x_event: Vec<f64>,
    /// `f` at the end of a step that a sample follows.
    f_before: Vec<f64>,
    /// For the history correction after a sample: `J^(j-1) (f_after - f_before)` for
    /// `j = 1..=order`, then the correction's values at the last `order + 1` points.
    jump_powers: Vec<f64>,
    jump_values: Vec<f64>,
}

/// How the corrector iteration of one trial step ended.
enum Corrector {
    Converged {
        iterations: usize,
    },
    /// Did not converge; `Some` when a derivative was non-finite.
    Failed(Option<NonFiniteTrial>),
}

impl Bdf {
    fn new<S: OdeSystem>(sys: &S, options: &SimOptions) -> Self {
        let n = sys.len();
        let zeros = || vec![0.0; n];
        let rtol = options.rtol;
        Bdf {
            n,
            rtol,
            atol: options.atol,
            h_max: events::largest_step(sys, options),
            t_stop: options.t_stop,
            t: options.t_start,
            t_old: options.t_start,
            h: 0.0,
            h_wanted: 0.0,
            order: 1,
            equal_steps: 0,
            differences: Differences::new(n),
            newton: NewtonMatrix::new(sys, options.linear_solver, options.threads),
            jacobian_age: 0,
            jacobian_fresh: false,
            convergence_rate: 1.0,
            error_norm: 0.0,
            safety: 1.0,
            y_predict: zeros(),
            psi: zeros(),
            scale: zeros(),
            y_new: zeros(),
            correction: zeros(),
            delta: zeros(),
            f: zeros(),
            x_event: zeros(),
            f_before: zeros(),
            jump_powers: vec![0.0; MAX_ORDER * n],
            jump_values: vec![0.0; (MAX_ORDER + 1) * n],
        }
    }

    /// (Re)starts at `(t, x)` with order 1 and no history: at the beginning of the run
    /// and after every event, where the right-hand side may have jumped.
    fn start<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &[f64],
        h_initial: Option<f64>,
        stats: &mut Stats,
    ) -> Result<(), SolveError> {
        self.t = t;
        self.t_old = t;
        sys.rhs(t, x, &mut self.f);
        stats.rhs_evaluations += 1;
        events::ensure_finite(sys, t, &self.f)?;
        self.evaluate_jacobian(sys, t, x, stats);
        self.h = match h_initial {
            Some(h) => h.min(self.h_max),
            None => {
                let input = InitialStep {
                    t0: t,
                    x0: x,
                    f0: &self.f,
                    t_stop: self.t_stop,
                    h_max: self.h_max,
                    error_order: 1,
                    rtol: self.rtol,
                    atol: self.atol,
                };
                events::initial_step(sys, input, &mut self.y_new, &mut self.delta, stats)
            }
        };
        self.h_wanted = self.h;
        self.differences.reset(x, &self.f, self.h);
        self.order = 1;
        self.equal_steps = 0;
        Ok(())
    }

    /// Goes on after a sample at the end of the last step, which left the state as it
    /// was but may have moved its derivative by `jump = f_after - f_before` (a held
    /// input changed). The order, the step, the Jacobian and the Newton factors are
    /// kept. The history is corrected to the continuation of the new trajectory: for
    /// `x' = f` with `f` jumping by `jump` at `t_n`, the new solution differs from the
    /// old one's continuation by `c(tau) = sum_j tau^j/j! J^(j-1) jump`
    /// (`tau = t - t_n`; exact for a linear system with held inputs, to the order of
    /// the formula), so the interpolating polynomial through the past points gets `c`
    /// added at each of them. The error test judges what remains.
    fn continue_after_sample<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        stats: &mut Stats,
    ) -> Result<(), SolveError> {
        let (n, t, order, h) = (self.n, self.t, self.order, self.h);
        self.y_new.copy_from_slice(self.differences.row(0));
        sys.rhs(t, &self.y_new, &mut self.f);
        stats.rhs_evaluations += 1;
        events::ensure_finite(sys, t, &self.f)?;
        if self.f == self.f_before || n == 0 {
            return Ok(());
        }
        // J^(j-1) jump, j = 1..=order.
        let (first, _) = self.jump_powers.split_at_mut(n);
        for ((p, &after), &before) in first.iter_mut().zip(&self.f).zip(&self.f_before) {
            *p = after - before;
        }
        for j in 1..order {
            let (done, rest) = self.jump_powers.split_at_mut(j * n);
            self.newton
                .multiply_jacobian(&done[(j - 1) * n..], &mut rest[..n]);
        }
        // c at t_n - m h, m = 0..=order (c = 0 at t_n).
        for m in 0..=order {
            let tau = -(m as f64) * h;
            let values = &mut self.jump_values[m * n..(m + 1) * n];
            values.fill(0.0);
            let mut coefficient = 1.0;
            for j in 1..=order {
                coefficient *= tau / j as f64;
                let power = &self.jump_powers[(j - 1) * n..j * n];
                for (v, &p) in values.iter_mut().zip(power) {
                    *v += coefficient * p;
                }
            }
        }
        // Backward differences of those values at t_n, added to the history rows.
        for level in 1..=order {
            for m in 0..=order - level {
                let (low, high) = self.jump_values.split_at_mut((m + 1) * n);
                for (a, &b) in low[m * n..].iter_mut().zip(&high[..n]) {
                    *a -= b;
                }
            }
            let difference = &self.jump_values[..n];
            for (d, &c) in self.differences.row_mut(level).iter_mut().zip(difference) {
                *d += c;
            }
        }
        // The differences above the order, which the order selection reads, span the
        // jump: wait for one step after it.
        self.equal_steps = self.equal_steps.min(order);
        Ok(())
    }

    fn evaluate_jacobian<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &[f64],
        stats: &mut Stats,
    ) {
        self.newton.evaluate(sys, t, x);
        stats.jacobian_evaluations += 1;
        self.jacobian_age = 0;
        self.jacobian_fresh = true;
    }

    /// Factorises `I - c*J`; the convergence rate of older factors says nothing of it.
    fn factor(&mut self, c: f64, stats: &mut Stats) {
        self.newton.factor(c);
        stats.factorizations += 1;
        self.convergence_rate = 1.0;
    }

    /// Changes the step size by `ratio`, rescaling the differences to it; this is the
    /// controller's choice from now on.
    fn rescale_step(&mut self, ratio: f64) {
        self.resize(ratio);
        self.h_wanted = self.h;
        self.equal_steps = 0;
    }

    /// The differences rescaled to the step `h * ratio`, nothing else.
    fn resize(&mut self, ratio: f64) {
        self.differences.rescale(self.order, ratio);
        self.h *= ratio;
    }

    /// Takes one step from `t`, retrying with smaller steps until the corrector
    /// converges and the error test passes; updates `t`, `t_old` and the differences.
    /// Never steps past `limit` (the next sample or the stop time) and lands on it
    /// exactly when it is within reach.
    fn step<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        limit: events::Horizon,
        stats: &mut Stats,
    ) -> Result<(), SolveError> {
        let t = self.t;
        self.jacobian_fresh = false;
        if self.h > self.h_max {
            self.rescale_step(self.h_max / self.h);
        }
        self.h_wanted = self.h_wanted.min(self.h_max);
        // Non-finite values in any trial of this step make that the reported cause if
        // the step size collapses.
        let mut non_finite: Option<NonFiniteTrial> = None;
        loop {
            if self.h < events::min_step(t) {
                return Err(events::step_too_small_error(sys, t, self.h, non_finite));
            }
            let (h, t_new) = events::step_towards(t, self.h_wanted, limit);
            if h != self.h {
                // Shortened to land (or back from a landing): the controller's choice
                // stays what it was. Landing on successive samples changes the step by
                // rounding only, which must not hold back the order and step selection.
                let ratio = h / self.h;
                self.resize(ratio);
                if (ratio - 1.0).abs() >= 1e-9 {
                    self.equal_steps = 0;
                }
            }
            self.predict();
            match self.solve_corrector(sys, t_new, stats) {
                Corrector::Failed(cause) => {
                    stats.rejected_steps += 1;
                    let ratio = match cause {
                        Some(_) => NON_FINITE_RATIO,
                        None => NON_CONVERGENCE_RATIO,
                    };
                    non_finite = cause.or(non_finite);
                    self.rescale_step(ratio);
                }
                Corrector::Converged { iterations } => {
                    // Fewer Newton iterations suggest the step could be a bit longer
                    // (SciPy's factor: 1 after one iteration, 7/9 after three).
                    let max_iterations = NEWTON_MAX_ITERATIONS as f64;
                    let safety =
                        (2.0 * max_iterations + 1.0) / (2.0 * max_iterations + iterations as f64);
                    let error_norm = self.local_error_norm();
                    if error_norm > 1.0 {
                        stats.rejected_steps += 1;
                        let ratio = step_ratio(error_norm, self.order, ERROR_BIAS, safety);
                        self.rescale_step(MIN_RATIO.max(ratio));
                        continue;
                    }
                    self.accept(t, t_new, error_norm, safety);
                    return Ok(());
                }
            }
        }
    }

    /// The predictor (the interpolating polynomial extrapolated to `t + h`), the error
    /// weights at it and `psi`, the history term of the corrector equation.
    fn predict(&mut self) {
        let (atol, rtol) = (self.atol, self.rtol);
        let weight = |y: f64| atol + rtol * y.abs();
        let (y_predict, psi, scale) = (&mut self.y_predict, &mut self.psi, &mut self.scale);
        self.differences
            .predict(self.order, y_predict, psi, scale, weight);
    }

    /// Solves the corrector equation at `t_new`, refreshing the Jacobian once if the
    /// iteration fails with an old one.
    fn solve_corrector<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t_new: f64,
        stats: &mut Stats,
    ) -> Corrector {
        let c = self.h / gamma(self.order);
        loop {
            if !self.jacobian_fresh && self.jacobian_age >= JACOBIAN_MAX_AGE {
                let y_predict = std::mem::take(&mut self.y_predict);
                self.evaluate_jacobian(sys, t_new, &y_predict, stats);
                self.y_predict = y_predict;
            }
            if self.newton.needs_factoring(c, REFACTOR_CHANGE) {
                self.factor(c, stats);
            }
            let outcome = self.newton_iterations(sys, t_new, c, stats);
            if let Corrector::Failed(_) = outcome {
                stats.newton_failures += 1;
                // Factors of an older `c` are the cheaper suspect: refactor with the
                // current one before paying for a new Jacobian (on a linear model the
                // Jacobian is never out of date).
                if self.newton.c_factored != Some(c) {
                    self.factor(c, stats);
                    continue;
                }
                if !self.jacobian_fresh {
                    let y_predict = std::mem::take(&mut self.y_predict);
                    self.evaluate_jacobian(sys, t_new, &y_predict, stats);
                    self.y_predict = y_predict;
                    continue;
                }
            }
            return outcome;
        }
    }

    /// Simplified Newton iteration for `d - c*f(t_new, y_predict + d) + psi = 0` with
    /// CVODE's convergence test (Hindmarsh et al., "SUNDIALS", 2005, section 2.1): the
    /// iteration has converged when the last increment, times the convergence rate and
    /// the error constant, is below [`CONVERGENCE_COEFFICIENT`] in the error norm, i.e.
    /// what is left of the correction moves the error estimate by less than a tenth of
    /// the tolerance. The rate is remembered across steps (reset when `I - c*J` is
    /// factorised), so one iteration suffices while the iteration converges fast.
    fn newton_iterations<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t_new: f64,
        c: f64,
        stats: &mut Stats,
    ) -> Corrector {
        // With `I - c_old*J` factorised for an older `c`, CVODE's scaling of the
        // increment by 2/(1 + c/c_old) compensates most of the mismatch.
        let c_ratio = c / self.newton.c_factored.unwrap_or(c);
        let increment_scale = if c_ratio == 1.0 {
            1.0
        } else {
            2.0 / (1.0 + c_ratio)
        };
        let weight = error_constant(self.order) / convergence_coefficient(self.order);
        let mut previous_norm: Option<f64> = None;
        let n = self.n;
        for k in 0..NEWTON_MAX_ITERATIONS {
            // The first iteration starts from the prediction with no correction yet:
            // it reads them where they are rather than copy them in.
            let first = k == 0;
            let y = if first { &self.y_predict } else { &self.y_new };
            sys.rhs(t_new, y, &mut self.f);
            stats.rhs_evaluations += 1;
            stats.newton_iterations += 1;
            let (f, psi, correction) = (&self.f[..n], &self.psi[..n], &mut self.correction[..n]);
            for (i, delta) in self.delta[..n].iter_mut().enumerate() {
                let residual = c * f[i] - psi[i];
                *delta = if first {
                    residual
                } else {
                    residual - correction[i]
                };
            }
            self.newton.solve(&mut self.delta);
            // One pass: scale the increment, apply it, and take its norm (the scaled
            // increment is not stored back: nothing reads it after this pass).
            let (delta, y_new) = (&self.delta[..n], &mut self.y_new[..n]);
            let (y_predict, scale) = (&self.y_predict[..n], &self.scale[..n]);
            let norm = events::rms(n, |i| {
                let delta = delta[i] * increment_scale;
                if first {
                    y_new[i] = y_predict[i] + delta;
                    correction[i] = delta;
                } else {
                    y_new[i] += delta;
                    correction[i] += delta;
                }
                delta / scale[i]
            });
            if !norm.is_finite() {
                // A non-finite derivative (reported with where it came from) carries
                // through the solve into the norm; otherwise the Newton matrix was
                // singular: treated as divergence.
                return Corrector::Failed(events::non_finite_trial(sys, t_new, &self.f));
            }
            if let Some(previous) = previous_norm {
                self.convergence_rate = (RATE_MEMORY * self.convergence_rate).max(norm / previous);
            }
            if norm * self.convergence_rate.min(1.0) * weight <= 1.0 {
                let measured = previous_norm.is_some();
                if measured && self.convergence_rate > SLOW_CONVERGENCE && !self.jacobian_fresh {
                    self.jacobian_age = JACOBIAN_MAX_AGE;
                }
                return Corrector::Converged { iterations: k + 1 };
            }
            if previous_norm.is_some_and(|previous| norm > DIVERGENCE_RATIO * previous) {
                return Corrector::Failed(None);
            }
            previous_norm = Some(norm);
        }
        Corrector::Failed(None)
    }

    /// RMS norm of the local error estimate `C_k * D^(k+1)`, weighted at the new state;
    /// leaves those weights in `scale` for the order selection.
    fn local_error_norm(&mut self) -> f64 {
        let n = self.n;
        let (scale, y_new, correction) = (
            &mut self.scale[..n],
            &self.y_new[..n],
            &self.correction[..n],
        );
        // One pass: the weights and the norm they weigh (the sums of `events::rms`).
        let norm = events::rms(n, |i| {
            scale[i] = self.atol + self.rtol * y_new[i].abs();
            correction[i] / scale[i]
        });
        error_constant(self.order) * norm
    }

    fn accept(&mut self, t: f64, t_new: f64, error_norm: f64, safety: f64) {
        self.t_old = t;
        self.t = t_new;
        self.error_norm = error_norm;
        self.safety = safety;
        self.differences.absorb_step(self.order, &self.correction);
        self.equal_steps += 1;
        self.jacobian_age += 1;
    }

    /// After `order + 1` steps of equal size, moves to the order (`k-1`, `k` or `k+1`)
    /// allowing the longest next step, and rescales to that step, unless that would
    /// lengthen the step by less than [`KEEP_STEP_BELOW`]: then step and order stay,
    /// and the choice is made again after the next step.
    fn choose_order_and_step(&mut self) {
        let order = self.order;
        if self.equal_steps < order + 1 {
            return;
        }
        let d = &self.differences;
        let weighted = |k: usize, row: usize| {
            let (row, scale) = (d.row(row), &self.scale[..self.n]);
            error_constant(k) * events::rms(self.n, |i| row[i] / scale[i])
        };
        let safety = self.safety;
        let ratio_lower = if order > 1 {
            step_ratio(weighted(order - 1, order), order - 1, ERROR_BIAS, safety)
        } else {
            0.0
        };
        let ratio_higher = if order < MAX_ORDER {
            let bias = ERROR_BIAS * HIGHER_ORDER_BIAS;
            step_ratio(weighted(order + 1, order + 2), order + 1, bias, safety)
        } else {
            0.0
        };
        let ratio_same = step_ratio(self.error_norm, order, ERROR_BIAS, safety);
        let ratios = [ratio_lower, ratio_same, ratio_higher];
        // The first of equal ratios wins, as numpy's argmax in SciPy.
        let (best, best_ratio) =
            ratios
                .iter()
                .copied()
                .enumerate()
                .fold((0, f64::NEG_INFINITY), |best, (i, r)| {
                    if r > best.1 {
                        (i, r)
                    } else {
                        best
                    }
                });
        if (1.0..KEEP_STEP_BELOW).contains(&best_ratio) {
            return;
        }
        self.order = order + best - 1;
        self.rescale_step(MAX_RATIO.min(best_ratio));
    }
}

/// `this.f::<K>(args)` with the order `order` as the constant `K` (the state-by-state
/// passes over the differences unroll their loops over the rows at each order).
macro_rules! at_order {
    ($order:expr, $this:ident . $f:ident ($($arg:expr),*)) => {
        match $order {
            1 => $this.$f::<1>($($arg),*),
            2 => $this.$f::<2>($($arg),*),
            3 => $this.$f::<3>($($arg),*),
            4 => $this.$f::<4>($($arg),*),
            _ => $this.$f::<MAX_ORDER>($($arg),*),
        }
    };
}

/// The modified divided differences of Shampine & Reichelt: row 0 is the current state,
/// row `j` the `j`-th backward difference for steps of the current size `h`.
struct Differences {
    n: usize,
    rows: Vec<f64>,
}

impl Differences {
    fn new(n: usize) -> Self {
        Differences {
            n,
            rows: vec![0.0; DIFFERENCE_ROWS * n],
        }
    }

    fn row(&self, j: usize) -> &[f64] {
        &self.rows[j * self.n..(j + 1) * self.n]
    }

    fn row_mut(&mut self, j: usize) -> &mut [f64] {
        &mut self.rows[j * self.n..(j + 1) * self.n]
    }

    /// History of a first-order start: `x` and one Euler step `h*f`.
    fn reset(&mut self, x: &[f64], f: &[f64], h: f64) {
        self.rows.fill(0.0);
        self.row_mut(0).copy_from_slice(x);
        for (d, &fi) in self.row_mut(1).iter_mut().zip(f) {
            *d = h * fi;
        }
    }

    /// Rescales rows `0..=order` from step `h` to `ratio*h`: SciPy's `change_D`,
    /// `D <- (R(ratio) U)^T D` with the matrices of Shampine & Reichelt.
    fn rescale(&mut self, order: usize, ratio: f64) {
        let weights = rescale_weights(order, ratio);
        at_order!(order, self.rescale_of(&weights))
    }

    /// [`Self::rescale`] at order `K`, state by state, in place: each row read and
    /// written once (a pass per new row reads every old row again).
    fn rescale_of<const K: usize>(&mut self, weights: &SmallMatrix) {
        let n = self.n;
        let rows = &mut self.rows[..(K + 1) * n];
        for i in 0..n {
            let mut old = [0.0; MAX_ORDER + 1];
            for (k, value) in old.iter_mut().enumerate().take(K + 1) {
                *value = rows[k * n + i];
            }
            for j in 0..=K {
                // Summed in the order of the old rows, from zero.
                let terms = weights.iter().zip(&old).take(K + 1);
                rows[j * n + i] = terms.fold(0.0, |sum, (w, &d)| sum + w[j] * d);
            }
        }
    }

    /// Updates the differences with the accepted step's correction `d = D^(k+1) y_new`:
    /// `D^(j+1) y_n = D^j y_n - D^j y_(n-1)` rearranged, as in SciPy.
    fn absorb_step(&mut self, order: usize, correction: &[f64]) {
        let n = self.n;
        for states in chunks(n) {
            let (head, tail) = self.rows.split_at_mut((order + 2) * n);
            // One pass: the new top difference, and the correction in the row below it.
            let top = &mut head[(order + 1) * n..][states.clone()];
            let new_top = &mut tail[states.clone()];
            for ((new_top, previous_top), &d) in
                new_top.iter_mut().zip(top).zip(&correction[states.clone()])
            {
                *new_top = d - *previous_top;
                *previous_top = d;
            }
            for j in (0..=order).rev() {
                let (lower, upper) = self.rows.split_at_mut((j + 1) * n);
                add_assign(&mut lower[j * n..][states.clone()], &upper[states.clone()]);
            }
        }
    }

    /// The predictor of order `order` from the differences (`y = sum_j D^j`), the
    /// corrector's history term (`psi = sum_j gamma_j D^j / alpha`) and `weight(y)`.
    fn predict(
        &self,
        order: usize,
        y_predict: &mut [f64],
        psi: &mut [f64],
        scale: &mut [f64],
        weight: impl Fn(f64) -> f64,
    ) {
        at_order!(order, self.predict_of(y_predict, psi, scale, weight))
    }

    /// [`Self::predict`] at order `K`, state by state: one pass that reads each row
    /// once and writes each output once, where a pass per row reads and writes the
    /// outputs `K` times (a large state's outputs do not stay in the cache).
    fn predict_of<const K: usize>(
        &self,
        y_predict: &mut [f64],
        psi: &mut [f64],
        scale: &mut [f64],
        weight: impl Fn(f64) -> f64,
    ) {
        let rows: [&[f64]; MAX_ORDER + 1] = std::array::from_fn(|j| self.row(j));
        let alpha = gamma(K);
        let outputs = y_predict.iter_mut().zip(psi).zip(scale);
        for (i, ((y, psi), scale)) in outputs.enumerate() {
            // The sums in the order of the rows, as a pass per row would add them.
            let (mut sum, mut history) = (rows[0][i], 0.0);
            for (j, row) in rows.iter().enumerate().take(K + 1).skip(1) {
                sum += row[i];
                history += GAMMA[j] * row[i];
            }
            *y = sum;
            *psi = history / alpha;
            *scale = weight(sum);
        }
    }
}

/// States [`Differences::absorb_step`] updates at a time, every row's part of them
/// before the next states: the parts (at most 8 rows of 2 KB) stay in a core's 32 KB
/// L1 cache from one row to the next, where whole rows of a large state do not (152 KB
/// each for B1 at N = 1000). Each state's arithmetic is as in a pass per row.
const CHUNK: usize = 256;

/// `sum += terms`, element by element. Not inlined: as a function of its own its two
/// slices are known not to overlap, and the loop is vectorised without the run-time
/// overlap test that, inlined into [`Differences::absorb_step`], sent it down the
/// scalar loop.
#[inline(never)]
fn add_assign(sum: &mut [f64], terms: &[f64]) {
    for (sum, &term) in sum.iter_mut().zip(terms) {
        *sum += term;
    }
}

/// `0..n` in pieces of [`CHUNK`] states.
fn chunks(n: usize) -> impl Iterator<Item = std::ops::Range<usize>> {
    (0..n)
        .step_by(CHUNK)
        .map(move |start| start..(start + CHUNK).min(n))
}

type SmallMatrix = [[f64; MAX_ORDER + 1]; MAX_ORDER + 1];

/// Shampine & Reichelt's matrix `R`, `(order+1)` square, for a step ratio `ratio`
/// (SciPy's `compute_R`): `R[i][j] = prod_{m=1..i} (m - 1 - ratio*j) / m`, with row 0
/// all ones and column 0 zero below it.
fn rescale_matrix(order: usize, ratio: f64) -> SmallMatrix {
    let mut r = [[0.0; MAX_ORDER + 1]; MAX_ORDER + 1];
    r[0][..=order].fill(1.0);
    for i in 1..=order {
        let (above, below) = r.split_at_mut(i);
        let previous = &above[i - 1];
        let row = below[0].iter_mut().zip(previous).enumerate();
        for (j, (value, &prev)) in row.take(order + 1).skip(1) {
            *value = prev * (i as f64 - 1.0 - ratio * j as f64) / i as f64;
        }
    }
    r
}

/// `W = R(ratio) U` with `U = R(1)`; rescaling maps `D` to `W^T D`. (`U` is its own
/// inverse, which is why the product changes the step of the differences.)
fn rescale_weights(order: usize, ratio: f64) -> SmallMatrix {
    let r = rescale_matrix(order, ratio);
    let u = rescale_matrix(order, 1.0);
    let mut w = [[0.0; MAX_ORDER + 1]; MAX_ORDER + 1];
    for (w_row, r_row) in w.iter_mut().zip(&r).take(order + 1) {
        for (&r_jk, u_row) in r_row.iter().zip(&u).take(order + 1) {
            for (w_ji, &u_ki) in w_row.iter_mut().zip(u_row).take(order + 1) {
                *w_ji += r_jk * u_ki;
            }
        }
    }
    w
}

/// The polynomial interpolating the last `order + 1` solution values (SciPy's
/// `BdfDenseOutput`), valid on the last step.
struct Interpolant<'a> {
    t_new: f64,
    h: f64,
    order: usize,
    differences: &'a Differences,
}

impl Interpolant<'_> {
    fn eval(&self, t: f64, out: &mut [f64]) {
        out.copy_from_slice(self.differences.row(0));
        let mut product = 1.0;
        for j in 0..self.order {
            product *= (t - (self.t_new - self.h * j as f64)) / (self.h * (j + 1) as f64);
            for (o, &d) in out.iter_mut().zip(self.differences.row(j + 1)) {
                *o += product * d;
            }
        }
    }
}
