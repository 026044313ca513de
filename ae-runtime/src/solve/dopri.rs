//! Dormand-Prince 5(4) with Hairer's PI step control, first-same-as-last stages and the
//! fourth-order continuous extension for outputs and events (Hairer, Norsett & Wanner,
//! "Solving ODEs I", II.4-II.6, and their code DOPRI5).

use super::events::{self, AcceptedStep, AfterStep, InitialStep, Monitor, NonFiniteTrial, Restart};
use super::{RunSummary, SimOptions, SolveError, Stats};
use crate::ode::OdeSystem;

// Butcher tableau of Dormand & Prince (1980).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
// Fifth-order weights (also the last stage's coefficients: FSAL).
const B1: f64 = 35.0 / 384.0;
const B3: f64 = 500.0 / 1113.0;
const B4: f64 = 125.0 / 192.0;
const B5: f64 = -2187.0 / 6784.0;
const B6: f64 = 11.0 / 84.0;
// Fifth minus fourth order weights: the local error estimate.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Continuous extension (Hairer's `contd5` coefficients).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

// Step control as in DOPRI5: safety factor, PI stabilisation `beta`, step ratio bounds.
const SAFETY: f64 = 0.9;
const BETA: f64 = 0.04;
const EXPONENT: f64 = 0.2 - BETA * 0.75;
const MIN_RATIO: f64 = 0.2;
const MAX_RATIO: f64 = 10.0;
/// Step reduction after a trial step produced a non-finite value.
const NON_FINITE_RATIO: f64 = 0.25;

/// Integrates `sys` from `x0` with the Dormand-Prince 5(4) pair under `options`
/// (`rtol`, `atol`, `h_max`, `h_initial`, `max_steps`), calling `record` as described in
/// [`super::simulate`] with states from the continuous extension.
pub fn dopri5<S: OdeSystem>(
    sys: &mut S,
    x0: &[f64],
    options: &SimOptions,
    mut record: impl FnMut(&mut S, f64, &[f64]),
) -> Result<RunSummary, SolveError> {
    events::check_adaptive_start(sys, options, x0)?;

    let n = x0.len();
    let h_max = events::largest_step(sys, options);
    let mut stats = Stats::default();
    let mut w = Workspace::new(n);
    let mut t = options.t_start;
    w.x.copy_from_slice(x0);
    let mut monitor = Monitor::start(sys, options, &mut w.x, &mut stats, &mut record)?;
    let h_initial = start_or_restart(sys, t, options, &mut w, &mut stats, true)?;
    let mut controller = Controller::new(h_initial, h_max);

    while !events::reached(t, options.t_stop) {
        if stats.steps >= options.max_steps {
            return Err(SolveError::TooManySteps {
                t,
                max_steps: options.max_steps,
            });
        }
        let limit = monitor.horizon(sys, options.t_stop);
        let (h_used, t_new) =
            advance_one_step(sys, t, limit, options, &mut controller, &mut w, &mut stats)?;
        stats.steps += 1;
        w.prepare_dense_output(h_used);

        let continuous = ContinuousExtension {
            t_old: t,
            h: h_used,
            t_new,
            x_new: &w.x_new,
            coefficients: &w.dense,
        };
        let dense = |tau: f64, out: &mut [f64]| continuous.eval(tau, out);
        let accepted = AcceptedStep {
            t_old: t,
            t_new,
            x_new: &w.x_new,
            dense: &dense,
        };
        match monitor.after_step(sys, accepted, &mut w.x_event, &mut stats, &mut record)? {
            AfterStep::Restart {
                t: t_event,
                kind: Restart::Full,
            } => {
                t = t_event;
                w.x.copy_from_slice(&w.x_event);
                let h_restart = start_or_restart(sys, t, options, &mut w, &mut stats, false)?;
                controller = Controller::new(h_restart, h_max);
            }
            AfterStep::Restart {
                t: t_event,
                kind: Restart::AfterSample,
            } => {
                // The state is continuous across a sample: only the first stage is
                // stale, and the step that was working is kept.
                t = t_event;
                w.x.copy_from_slice(&w.x_event);
                sys.rhs(t, &w.x, &mut w.k[0]);
                stats.rhs_evaluations += 1;
                events::ensure_finite(sys, t, &w.k[0])?;
            }
            AfterStep::Continue => {
                t = t_new;
                std::mem::swap(&mut w.x, &mut w.x_new);
                // First same as last: the last stage is the next step's first.
                w.k.swap(0, 6);
            }
        }
    }

    let events = monitor.finish(sys, options.t_stop, &w.x, &mut record);
    Ok(RunSummary {
        stats,
        events,
        final_state: w.x,
    })
}

/// Evaluates the first stage at `(t, w.x)` and chooses a first step: `h_initial` at the
/// start of the run if given, otherwise (and after every event, where the dynamics
/// changed) from the derivatives.
fn start_or_restart<S: OdeSystem>(
    sys: &mut S,
    t: f64,
    options: &SimOptions,
    w: &mut Workspace,
    stats: &mut Stats,
    at_start: bool,
) -> Result<f64, SolveError> {
    sys.rhs(t, &w.x, &mut w.k[0]);
    stats.rhs_evaluations += 1;
    events::ensure_finite(sys, t, &w.k[0])?;
    let h_max = events::largest_step(sys, options);
    if let (true, Some(h)) = (at_start, options.h_initial) {
        return Ok(h.min(h_max));
    }
    let input = InitialStep {
        t0: t,
        x0: &w.x,
        f0: &w.k[0],
        t_stop: options.t_stop,
        h_max,
        error_order: 4,
        rtol: options.rtol,
        atol: options.atol,
    };
    let (probe_x, probe_f) = (&mut w.x_stage, &mut w.x_event);
    Ok(events::initial_step(sys, input, probe_x, probe_f, stats))
}

/// Hairer's PI step-size controller.
struct Controller {
    /// Step to try next.
    h: f64,
    h_max: f64,
    /// Error of the last accepted step (bounded below), for the PI term.
    previous_error: f64,
    /// The last attempt was rejected: the next accepted step must not grow.
    last_rejected: bool,
}

impl Controller {
    fn new(h: f64, h_max: f64) -> Self {
        Controller {
            h,
            h_max,
            previous_error: 1e-4,
            last_rejected: false,
        }
    }

    /// Sets the next step after a step of size `h` with error norm `error` (accepted
    /// when <= 1).
    fn update(&mut self, h: f64, error: f64) {
        let integral = error.powf(EXPONENT);
        if error <= 1.0 {
            let divisor = (integral / self.previous_error.powf(BETA) / SAFETY)
                .clamp(1.0 / MAX_RATIO, 1.0 / MIN_RATIO);
            self.h = (h / divisor).min(self.h_max);
            if self.last_rejected {
                self.h = self.h.min(h);
            }
            self.previous_error = error.max(1e-4);
            self.last_rejected = false;
        } else {
            self.h = h / (integral / SAFETY).min(1.0 / MIN_RATIO);
            self.last_rejected = true;
        }
    }

    /// Shrinks the step after a trial step produced non-finite values.
    fn reject_non_finite(&mut self, h: f64) {
        self.h = h * NON_FINITE_RATIO;
        self.last_rejected = true;
    }
}

/// Attempts steps from `(t, w.x)` until one passes the error test; returns its size and
/// end time, leaves the new state in `w.x_new`, the stages in `w.k` and the next step
/// in the controller.
fn advance_one_step<S: OdeSystem>(
    sys: &mut S,
    t: f64,
    limit: events::Horizon,
    options: &SimOptions,
    controller: &mut Controller,
    w: &mut Workspace,
    stats: &mut Stats,
) -> Result<(f64, f64), SolveError> {
    // Non-finite values of any trial of this step make that the reported cause if the
    // step size collapses.
    let mut non_finite: Option<NonFiniteTrial> = None;
    loop {
        let h = controller.h.min(controller.h_max);
        if h < events::min_step(t) {
            return Err(events::step_too_small_error(sys, t, h, non_finite));
        }
        let (h_try, t_try) = events::step_towards(t, h, limit);
        if let Some(trial) = w.evaluate_stages(sys, t, h_try, stats) {
            non_finite = Some(trial);
            stats.rejected_steps += 1;
            controller.reject_non_finite(h_try);
            continue;
        }
        let error = w.error_norm(h_try, options.rtol, options.atol);
        controller.update(h_try, error);
        if error <= 1.0 {
            return Ok((h_try, t_try));
        }
        stats.rejected_steps += 1;
    }
}

/// Vectors allocated once per run.
struct Workspace {
    x: Vec<f64>,
    x_new: Vec<f64>,
    x_stage: Vec<f64>,
    x_event: Vec<f64>,
    /// Stages k1..k7; k7 = f(t + h, x_new).
    k: [Vec<f64>; 7],
    /// Coefficients r1..r5 of the continuous extension, row after row.
    dense: Vec<f64>,
}

impl Workspace {
    fn new(n: usize) -> Self {
        let zeros = || vec![0.0; n];
        Workspace {
            x: zeros(),
            x_new: zeros(),
            x_stage: zeros(),
            x_event: zeros(),
            k: std::array::from_fn(|_| zeros()),
            dense: vec![0.0; 5 * n],
        }
    }

    /// Stages k2..k7 of a step of size `h` from `(t, x)`, given k1 = f(t, x), and
    /// `x_new`, the fifth-order solution. Returns the first non-finite stage derivative
    /// or new state, diagnosed as it is found.
    fn evaluate_stages<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        h: f64,
        stats: &mut Stats,
    ) -> Option<NonFiniteTrial> {
        let rows: [(f64, &[f64]); 5] = [
            (C2, &[A21]),
            (C3, &[A31, A32]),
            (C4, &[A41, A42, A43]),
            (C5, &[A51, A52, A53, A54]),
            (1.0, &[A61, A62, A63, A64, A65]),
        ];
        let mut non_finite = None;
        for (stage, (c, a)) in rows.iter().enumerate() {
            let (done, rest) = self.k.split_at_mut(stage + 1);
            for (i, (stage_x, &x)) in self.x_stage.iter_mut().zip(&self.x).enumerate() {
                let increment: f64 = a.iter().zip(done.iter()).map(|(aj, kj)| aj * kj[i]).sum();
                *stage_x = x + h * increment;
            }
            sys.rhs(t + c * h, &self.x_stage, &mut rest[0]);
            if non_finite.is_none() {
                non_finite = events::non_finite_trial(sys, t + c * h, &rest[0]);
            }
        }
        let k = &self.k;
        for (i, (x_new, &x)) in self.x_new.iter_mut().zip(&self.x).enumerate() {
            *x_new =
                x + h * (B1 * k[0][i] + B3 * k[2][i] + B4 * k[3][i] + B5 * k[4][i] + B6 * k[5][i]);
        }
        if non_finite.is_none() {
            // Finite stages and a non-finite state: the state itself overflowed.
            non_finite = events::first_non_finite(&self.x_new).map(|index| NonFiniteTrial {
                t: t + h,
                index,
                value: self.x_new[index],
                origin: None,
            });
        }
        let (_, last) = self.k.split_at_mut(6);
        sys.rhs(t + h, &self.x_new, &mut last[0]);
        stats.rhs_evaluations += 6;
        non_finite.or_else(|| events::non_finite_trial(sys, t + h, &last[0]))
    }

    /// RMS of the embedded error estimate relative to `atol + rtol * max(|x|, |x_new|)`.
    fn error_norm(&self, h: f64, rtol: f64, atol: f64) -> f64 {
        let k = &self.k;
        events::rms(self.x.len(), |i| {
            let error = h
                * (E1 * k[0][i]
                    + E3 * k[2][i]
                    + E4 * k[3][i]
                    + E5 * k[4][i]
                    + E6 * k[5][i]
                    + E7 * k[6][i]);
            error / (atol + rtol * self.x[i].abs().max(self.x_new[i].abs()))
        })
    }

    /// The continuous extension's coefficients for the accepted step of size `h`.
    fn prepare_dense_output(&mut self, h: f64) {
        let n = self.x.len();
        let k = &self.k;
        let (r1, rest) = self.dense.split_at_mut(n);
        let (r2, rest) = rest.split_at_mut(n);
        let (r3, rest) = rest.split_at_mut(n);
        let (r4, r5) = rest.split_at_mut(n);
        for i in 0..n {
            let change = self.x_new[i] - self.x[i];
            let euler_defect = h * k[0][i] - change;
            r1[i] = self.x[i];
            r2[i] = change;
            r3[i] = euler_defect;
            r4[i] = change - h * k[6][i] - euler_defect;
            r5[i] = h
                * (D1 * k[0][i]
                    + D3 * k[2][i]
                    + D4 * k[3][i]
                    + D5 * k[4][i]
                    + D6 * k[5][i]
                    + D7 * k[6][i]);
        }
    }
}

/// Hairer's fourth-order interpolant of an accepted step.
struct ContinuousExtension<'a> {
    t_old: f64,
    h: f64,
    t_new: f64,
    x_new: &'a [f64],
    coefficients: &'a [f64],
}

impl ContinuousExtension<'_> {
    fn eval(&self, t: f64, out: &mut [f64]) {
        if t == self.t_new {
            out.copy_from_slice(self.x_new);
            return;
        }
        let n = out.len();
        let r = |j: usize, i: usize| self.coefficients[j * n + i];
        let theta = (t - self.t_old) / self.h;
        let theta1 = 1.0 - theta;
        for (i, o) in out.iter_mut().enumerate() {
            *o = r(0, i)
                + theta * (r(1, i) + theta1 * (r(2, i) + theta * (r(3, i) + theta1 * r(4, i))));
        }
    }
}
