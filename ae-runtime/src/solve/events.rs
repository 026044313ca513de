//! What the three integrators share: option checks, the error norm, the initial step
//! choice, the output schedule and the switch events (zero crossings) detected after
//! each accepted step and located on that step's dense output.
//!
//! An integrator hands every accepted step to [`Monitor::after_step`] together with a
//! closure evaluating its dense output on `[t_old, t_new]`. The monitor records the
//! output times the step covers and, when a zero-crossing function changed sign, locates
//! the earliest crossing, applies the switch changes and tells the integrator to restart
//! from the event.

use super::{Event, SimOptions, SolveError, Stats};
use crate::ode::OdeSystem;

/// An event time counts as located once its bracket is narrower than this times
/// `max(1, |t|)`.
const EVENT_TIME_TOLERANCE: f64 = 1e-12;
/// Guard on the root finder; Illinois converges superlinearly, so only a pathological
/// zero-crossing function gets anywhere near it.
const MAX_LOCATE_ITERATIONS: usize = 200;
/// A regular output time closer than this fraction of `dt_out` to `t_stop` is taken to be
/// `t_stop` itself, so that rounding in `t_start + k*dt_out` cannot produce two outputs a
/// few ulps apart at the end of the run.
const STOP_OUTPUT_MERGE: f64 = 1e-10;
/// The step controller may stretch the step by this factor to land on `t_stop` instead of
/// leaving a sliver of a step (as Hairer's codes do with 1.01).
const STRETCH_TO_STOP: f64 = 1.01;

/// Checks the options every method uses: the time span and the output increment.
/// Everything an adaptive method checks before its first step.
pub(super) fn check_adaptive_start<S: OdeSystem>(
    sys: &S,
    options: &SimOptions,
    x0: &[f64],
) -> Result<(), SolveError> {
    check_span_and_output(options)?;
    check_tolerances_and_steps(options)?;
    check_initial_state(sys, options.t_start, x0)
}

pub(super) fn check_span_and_output(options: &SimOptions) -> Result<(), SolveError> {
    let bad = |message: String| Err(SolveError::BadOptions(message));
    if !options.t_start.is_finite() {
        return bad(format!("t_start must be finite, got {}", options.t_start));
    }
    if !options.t_stop.is_finite() {
        return bad(format!("t_stop must be finite, got {}", options.t_stop));
    }
    if options.t_stop < options.t_start {
        return bad(format!(
            "t_stop ({}) is before t_start ({})",
            options.t_stop, options.t_start
        ));
    }
    if !(options.dt_out > 0.0 && options.dt_out.is_finite()) {
        return bad(format!(
            "dt_out must be positive and finite, got {}",
            options.dt_out
        ));
    }
    Ok(())
}

/// Checks the options of the error-controlled methods: tolerances and step bounds.
pub(super) fn check_tolerances_and_steps(options: &SimOptions) -> Result<(), SolveError> {
    let bad = |message: String| Err(SolveError::BadOptions(message));
    if !(options.rtol > 0.0 && options.rtol.is_finite()) {
        return bad(format!(
            "rtol must be positive and finite, got {}",
            options.rtol
        ));
    }
    // A zero atol would divide by zero wherever a state passes through zero.
    if !(options.atol > 0.0 && options.atol.is_finite()) {
        return bad(format!(
            "atol must be positive and finite, got {}",
            options.atol
        ));
    }
    if let Some(h_max) = options.h_max {
        // Infinity is allowed: it means "no limit", like `None`.
        if h_max.is_nan() || h_max <= 0.0 {
            return bad(format!("h_max must be positive, got {h_max}"));
        }
    }
    if let Some(h_initial) = options.h_initial {
        if !(h_initial > 0.0 && h_initial.is_finite()) {
            return bad(format!(
                "h_initial must be positive and finite, got {h_initial}"
            ));
        }
    }
    Ok(())
}

/// Checks that `x0` fits the system and is finite.
pub(super) fn check_initial_state<S: OdeSystem>(
    sys: &S,
    t: f64,
    x0: &[f64],
) -> Result<(), SolveError> {
    if x0.len() != sys.len() {
        return Err(SolveError::BadOptions(format!(
            "x0 has {} values but the system has {} states",
            x0.len(),
            sys.len()
        )));
    }
    ensure_finite(sys, t, x0)
}

/// `Err(NonFinite)` naming the first state whose entry in `values` (a state vector or
/// its derivative) is NaN or infinite.
pub(super) fn ensure_finite<S: OdeSystem>(
    sys: &S,
    t: f64,
    values: &[f64],
) -> Result<(), SolveError> {
    match first_non_finite(values) {
        Some(i) => Err(non_finite_error(sys, t, i, values[i])),
        None => Ok(()),
    }
}

/// Index of the first NaN or infinite entry.
pub(super) fn first_non_finite(values: &[f64]) -> Option<usize> {
    values.iter().position(|v| !v.is_finite())
}

/// The `NonFinite` error for state `i`.
pub(super) fn non_finite_error<S: OdeSystem>(sys: &S, t: f64, i: usize, value: f64) -> SolveError {
    SolveError::NonFinite {
        t,
        state: sys.state_name(i),
        value,
    }
}

/// Where and what the last non-finite value of a rejected trial step was, so that a run
/// that cannot get past it reports the state instead of a bare step-size failure.
#[derive(Debug, Clone, Copy)]
pub(super) struct NonFiniteTrial {
    pub t: f64,
    pub index: usize,
    pub value: f64,
}

/// The error for a step size that fell below [`min_step`]: `NonFinite` when non-finite
/// values are what kept shrinking it, `StepSizeTooSmall` otherwise.
pub(super) fn step_too_small_error<S: OdeSystem>(
    sys: &S,
    t: f64,
    h: f64,
    cause: Option<NonFiniteTrial>,
) -> SolveError {
    match cause {
        Some(trial) => non_finite_error(sys, trial.t, trial.index, trial.value),
        None => SolveError::StepSizeTooSmall { t, h },
    }
}

/// Smallest step the error-controlled methods take at `t`: below it `t + h` no longer
/// carries enough digits of `h` for the error estimate to mean anything.
pub(super) fn min_step(t: f64) -> f64 {
    let ulp = (t.abs() * f64::EPSILON).max(f64::MIN_POSITIVE);
    (1e-14 * t.abs()).max(10.0 * ulp)
}

/// The step to take from `t` when the controller proposes `h`, and where it ends: `h`,
/// or the rest of the span when that is less than (or barely more than) `h`, in which
/// case the step ends exactly on `t_stop`.
pub(super) fn step_towards_stop(t: f64, h: f64, t_stop: f64) -> (f64, f64) {
    if t + STRETCH_TO_STOP * h >= t_stop {
        (t_stop - t, t_stop)
    } else {
        (h, t + h)
    }
}

/// Root mean square of `term(i)` over `i < n`; zero for an empty system.
pub(super) fn rms(n: usize, term: impl Fn(usize) -> f64) -> f64 {
    if n == 0 {
        return 0.0;
    }
    let sum: f64 = (0..n).map(|i| term(i).powi(2)).sum();
    (sum / n as f64).sqrt()
}

/// Workspace and inputs of [`initial_step`].
pub(super) struct InitialStep<'a> {
    pub t0: f64,
    pub x0: &'a [f64],
    pub f0: &'a [f64],
    pub t_stop: f64,
    pub h_max: f64,
    /// Order of the method's error estimator (the local error is `O(h^(order+1))`).
    pub error_order: u32,
    pub rtol: f64,
    pub atol: f64,
}

/// First step size, as SciPy's `select_initial_step` (Hairer, Norsett & Wanner, I.4):
/// a step at which an Euler step's change is a small fraction of the state, refined by a
/// second-derivative estimate from one extra right-hand side evaluation. `x1`, `f1` are
/// scratch vectors of the system's length.
pub(super) fn initial_step<S: OdeSystem>(
    sys: &mut S,
    input: InitialStep<'_>,
    x1: &mut [f64],
    f1: &mut [f64],
    stats: &mut Stats,
) -> f64 {
    let InitialStep {
        t0,
        x0,
        f0,
        t_stop,
        h_max,
        error_order,
        rtol,
        atol,
    } = input;
    let n = x0.len();
    let span = t_stop - t0;
    if span <= 0.0 {
        return 0.0;
    }
    let scale = |i: usize| atol + rtol * x0[i].abs();
    let d0 = rms(n, |i| x0[i] / scale(i));
    let d1 = rms(n, |i| f0[i] / scale(i));
    let h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    }
    .min(span);
    for i in 0..n {
        x1[i] = x0[i] + h0 * f0[i];
    }
    sys.rhs(t0 + h0, x1, f1);
    stats.rhs_evaluations += 1;
    let d2 = rms(n, |i| (f1[i] - f0[i]) / scale(i)) / h0;
    let h1 = if !d2.is_finite() {
        // The probe hit a non-finite derivative: start cautiously and let the step
        // controller find its way.
        1e-3 * h0
    } else if d1 <= 1e-15 && d2 <= 1e-15 {
        (1e-3 * h0).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(1.0 / f64::from(error_order + 1))
    };
    (100.0 * h0).min(h1).min(span).min(h_max)
}

/// The output times: `t_start + k*dt_out` for every `k` with that time before `t_stop`,
/// then `t_stop`.
struct OutputSchedule {
    t_start: f64,
    dt_out: f64,
    t_stop: f64,
    /// `k` of the next regular output time.
    next: usize,
    stop_recorded: bool,
}

impl OutputSchedule {
    fn new(options: &SimOptions) -> Self {
        OutputSchedule {
            t_start: options.t_start,
            dt_out: options.dt_out,
            t_stop: options.t_stop,
            next: 0,
            stop_recorded: false,
        }
    }

    /// The next time to record, `None` once `t_stop` is recorded. Regular times are
    /// computed from `k`, not accumulated, so they carry no drift.
    fn pending(&self) -> Option<f64> {
        if self.stop_recorded {
            return None;
        }
        let t = self.t_start + self.next as f64 * self.dt_out;
        if t < self.t_stop - STOP_OUTPUT_MERGE * self.dt_out {
            Some(t)
        } else {
            Some(self.t_stop)
        }
    }

    fn advance(&mut self) {
        if self.pending() == Some(self.t_stop) {
            self.stop_recorded = true;
        } else {
            self.next += 1;
        }
    }

    /// Records every pending time strictly before `t_limit` from the dense output.
    fn record_before<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t_limit: f64,
        dense: &dyn Fn(f64, &mut [f64]),
        x_buf: &mut [f64],
        record: &mut impl FnMut(&mut S, f64, &[f64]),
    ) {
        while let Some(t) = self.pending().filter(|&t| t < t_limit) {
            dense(t, x_buf);
            record(sys, t, x_buf);
            self.advance();
        }
    }

    /// Records every pending time up to and including `t_end`, using `x_end` itself at
    /// `t_end` (exact, rather than the interpolant's rounding of it).
    fn record_through<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t_end: f64,
        x_end: &[f64],
        dense: &dyn Fn(f64, &mut [f64]),
        x_buf: &mut [f64],
        record: &mut impl FnMut(&mut S, f64, &[f64]),
    ) {
        self.record_before(sys, t_end, dense, x_buf, record);
        if self.pending() == Some(t_end) {
            record(sys, t_end, x_end);
            self.advance();
        }
    }
}

/// `g` crossed zero going from `g_from` to `g_to`: strictly left its sign, reaching zero
/// or the other side. A function exactly zero at the start never counts, so a switch
/// that leaves its function at zero is not triggered again.
fn crossed(g_from: f64, g_to: f64) -> bool {
    (g_from < 0.0 && g_to >= 0.0) || (g_from > 0.0 && g_to <= 0.0)
}

/// Which end of the bracket the last root-finding iteration kept.
#[derive(Clone, Copy, PartialEq)]
enum Kept {
    Low,
    High,
}

/// Zero-crossing function values and the root finder's workspace.
struct ZeroCrossings {
    /// At the start of the current step (after any event applied there).
    g_start: Vec<f64>,
    /// At the end of the current step.
    g_end: Vec<f64>,
    g_low: Vec<f64>,
    g_high: Vec<f64>,
    g_probe: Vec<f64>,
    /// Which functions crossed at the located event.
    crossed: Vec<bool>,
}

impl ZeroCrossings {
    fn new(n_events: usize) -> Self {
        ZeroCrossings {
            g_start: vec![0.0; n_events],
            g_end: vec![0.0; n_events],
            g_low: vec![0.0; n_events],
            g_high: vec![0.0; n_events],
            g_probe: vec![0.0; n_events],
            crossed: vec![false; n_events],
        }
    }

    fn any_crossed(g_start: &[f64], g: &[f64]) -> bool {
        g_start.iter().zip(g).any(|(&a, &b)| crossed(a, b))
    }

    /// Earliest secant (regula falsi) estimate over the functions that crossed within
    /// `[t_low, t_high]`, with the Illinois weights on the two ends' values.
    fn secant_guess(&self, t_low: f64, t_high: f64, w_low: f64, w_high: f64) -> f64 {
        let mut guess = t_high;
        for i in 0..self.g_start.len() {
            if crossed(self.g_start[i], self.g_high[i]) {
                // g_low has g_start's strict sign and g_high the other or zero, so the
                // fraction lies in (0, 1].
                let low = w_low * self.g_low[i];
                let high = w_high * self.g_high[i];
                let fraction = low / (low - high);
                guess = guess.min(t_low + fraction * (t_high - t_low));
            }
        }
        guess
    }

    /// Locates the earliest crossing in `[t_old, t_new]` (known to hold one) with the
    /// Illinois method on the dense output; returns the upper end of the final bracket,
    /// where the crossing functions already have their new sign, and sets `crossed`.
    fn locate<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t_old: f64,
        t_new: f64,
        dense: &dyn Fn(f64, &mut [f64]),
        x_buf: &mut [f64],
    ) -> f64 {
        let (mut t_low, mut t_high) = (t_old, t_new);
        self.g_low.copy_from_slice(&self.g_start);
        self.g_high.copy_from_slice(&self.g_end);
        let (mut w_low, mut w_high) = (1.0, 1.0);
        let mut last_kept: Option<Kept> = None;
        for _ in 0..MAX_LOCATE_ITERATIONS {
            let tolerance = EVENT_TIME_TOLERANCE * t_high.abs().max(1.0);
            if t_high - t_low <= tolerance {
                break;
            }
            // Staying half a tolerance inside the bracket guarantees progress when the
            // secant lands on an end, and lets a final probe just left of the root close
            // the bracket.
            let t_probe = self
                .secant_guess(t_low, t_high, w_low, w_high)
                .clamp(t_low + 0.5 * tolerance, t_high - 0.5 * tolerance);
            dense(t_probe, x_buf);
            sys.events(t_probe, x_buf, &mut self.g_probe);
            if Self::any_crossed(&self.g_start, &self.g_probe) {
                t_high = t_probe;
                std::mem::swap(&mut self.g_high, &mut self.g_probe);
                w_high = 1.0;
                // Illinois: an end kept twice in a row has its value halved, which
                // stops regula falsi from creeping towards the root from one side.
                if last_kept == Some(Kept::Low) {
                    w_low *= 0.5;
                }
                last_kept = Some(Kept::Low);
            } else {
                t_low = t_probe;
                std::mem::swap(&mut self.g_low, &mut self.g_probe);
                w_low = 1.0;
                if last_kept == Some(Kept::High) {
                    w_high *= 0.5;
                }
                last_kept = Some(Kept::High);
            }
        }
        for i in 0..self.crossed.len() {
            self.crossed[i] = crossed(self.g_start[i], self.g_high[i]);
        }
        t_high
    }
}

/// An accepted step as the integrator hands it over.
pub(super) struct AcceptedStep<'a> {
    pub t_old: f64,
    pub t_new: f64,
    pub x_new: &'a [f64],
    /// Evaluates the step's dense output at a time in `[t_old, t_new]`.
    pub dense: &'a dyn Fn(f64, &mut [f64]),
}

/// Records outputs and detects, locates and applies events for one run.
pub(super) struct Monitor {
    schedule: OutputSchedule,
    zero_crossings: Option<ZeroCrossings>,
    x_buf: Vec<f64>,
    events: Vec<Event>,
}

impl Monitor {
    /// Sets up the run's monitor, records the output at `t_start` and evaluates the
    /// zero-crossing functions there.
    pub(super) fn start<S: OdeSystem>(
        sys: &mut S,
        options: &SimOptions,
        x0: &[f64],
        record: &mut impl FnMut(&mut S, f64, &[f64]),
    ) -> Self {
        let n_events = sys.n_events();
        let mut monitor = Monitor {
            schedule: OutputSchedule::new(options),
            zero_crossings: (n_events > 0).then(|| ZeroCrossings::new(n_events)),
            x_buf: vec![0.0; x0.len()],
            events: Vec::new(),
        };
        if let Some(zc) = &mut monitor.zero_crossings {
            sys.events(options.t_start, x0, &mut zc.g_start);
        }
        let no_dense = |_: f64, _: &mut [f64]| {};
        monitor.schedule.record_through(
            sys,
            options.t_start,
            x0,
            &no_dense,
            &mut monitor.x_buf,
            record,
        );
        monitor
    }

    /// Handles an accepted step: records the output times it covers and looks for zero
    /// crossings. On a crossing it records the outputs before it, writes the state at
    /// the event into `x_event`, applies the switch changes and returns the event time,
    /// from which the integrator must restart with `x_event`.
    pub(super) fn after_step<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        step: AcceptedStep<'_>,
        x_event: &mut [f64],
        stats: &mut Stats,
        record: &mut impl FnMut(&mut S, f64, &[f64]),
    ) -> Option<f64> {
        let AcceptedStep {
            t_old,
            t_new,
            x_new,
            dense,
        } = step;
        if let Some(zc) = &mut self.zero_crossings {
            sys.events(t_new, x_new, &mut zc.g_end);
            if ZeroCrossings::any_crossed(&zc.g_start, &zc.g_end) {
                let t_event = zc.locate(sys, t_old, t_new, dense, &mut self.x_buf);
                self.schedule
                    .record_before(sys, t_event, dense, &mut self.x_buf, record);
                if t_event == t_new {
                    x_event.copy_from_slice(x_new);
                } else {
                    dense(t_event, x_event);
                }
                sys.apply_events(t_event, x_event, &zc.crossed);
                stats.events += 1;
                let crossed_now = zc.crossed.iter().enumerate().filter(|(_, &c)| c);
                self.events
                    .extend(crossed_now.map(|(index, _)| Event { t: t_event, index }));
                // The switch changes move the functions off zero; evaluating them again
                // makes the new values the reference, so this crossing is not found
                // again on the next step.
                sys.events(t_event, x_event, &mut zc.g_start);
                return Some(t_event);
            }
            std::mem::swap(&mut zc.g_start, &mut zc.g_end);
        }
        self.schedule
            .record_through(sys, t_new, x_new, dense, &mut self.x_buf, record);
        None
    }

    /// Records `t_stop` if it is still pending (when the run ended on an event there)
    /// and returns the located events.
    pub(super) fn finish<S: OdeSystem>(
        mut self,
        sys: &mut S,
        t_stop: f64,
        x_stop: &[f64],
        record: &mut impl FnMut(&mut S, f64, &[f64]),
    ) -> Vec<Event> {
        let no_dense = |_: f64, _: &mut [f64]| {};
        self.schedule
            .record_through(sys, t_stop, x_stop, &no_dense, &mut self.x_buf, record);
        self.events
    }
}
