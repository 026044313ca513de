//! What the three integrators share: option checks, the error norm, the initial step
//! choice, the output schedule, and the hybrid rules: switch events (zero crossings)
//! detected after each accepted step and located on its dense output, sample times
//! that steps land on exactly, and the resolution of an instant to a fixed point.
//!
//! An integrator never steps past `Monitor::horizon` (the next sample or the stop
//! time) and hands every accepted step to `Monitor::after_step` together with a
//! closure evaluating its dense output on `[t_old, t_new]`. The monitor records the
//! output times the step covers and, when a zero-crossing function crossed zero in its
//! direction or a sample is due at the step's end, resolves the instant
//! (`Monitor::resolve_instant`, whose rules the rustdoc of `component!` spells out) and tells the integrator how to restart from it.

use super::{Event, SimOptions, SolveError, Stats};
use crate::component::Direction;
use crate::ode::{Compact, NonFiniteOrigin, OdeSystem};

/// An event time counts as located once its bracket is at most this many ulps of `t`
/// wide: the time returned is the bracket's upper end, within a few ulps of the root
/// of the dense output.
const EVENT_TIME_ULPS: f64 = 4.0;
/// Rounds of updates one instant may take before its switches are declared to chatter.
const MAX_INSTANT_ROUNDS: usize = 100;
/// The smallest relative tolerance accepted: below about 100 machine epsilons the
/// error estimates are rounding noise (CVODE and SciPy refuse such tolerances too).
pub const MIN_RTOL: f64 = 100.0 * f64::EPSILON;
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
            Compact(options.t_stop),
            Compact(options.t_start)
        ));
    }
    if !(options.dt_out > 0.0 && options.dt_out.is_finite()) {
        return bad(format!(
            "dt_out must be positive and finite, got {}",
            Compact(options.dt_out)
        ));
    }
    let rows = options.output_rows();
    if rows > options.max_output_rows as f64 {
        return Err(SolveError::TooManyOutputs {
            dt_out: options.dt_out,
            span: options.t_stop - options.t_start,
            rows,
            max_output_rows: options.max_output_rows,
        });
    }
    Ok(())
}

/// Checks the options of the error-controlled methods: tolerances and step bounds.
pub(super) fn check_tolerances_and_steps(options: &SimOptions) -> Result<(), SolveError> {
    let bad = |message: String| Err(SolveError::BadOptions(message));
    if !(options.rtol > 0.0 && options.rtol.is_finite()) {
        return bad(format!(
            "rtol must be positive and finite, got {}",
            Compact(options.rtol)
        ));
    }
    if options.rtol < MIN_RTOL {
        return bad(format!(
            "rtol = {:e} is below 100 machine epsilons ({MIN_RTOL:e}): the error estimate \
             would be rounding noise; use rtol >= {MIN_RTOL:e}",
            options.rtol
        ));
    }
    // A zero atol would divide by zero wherever a state passes through zero.
    if !(options.atol > 0.0 && options.atol.is_finite()) {
        return bad(format!(
            "atol must be positive and finite, got {}",
            Compact(options.atol)
        ));
    }
    if let Some(h_max) = options.h_max {
        // Infinity is allowed: it means "no limit", like `None`.
        if h_max.is_nan() || h_max <= 0.0 {
            return bad(format!("h_max must be positive, got {}", Compact(h_max)));
        }
    }
    if let Some(h_initial) = options.h_initial {
        if !(h_initial > 0.0 && h_initial.is_finite()) {
            return bad(format!(
                "h_initial must be positive and finite, got {}",
                Compact(h_initial)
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
    match first_non_finite(x0) {
        Some(i) => Err(SolveError::NonFinite {
            t,
            state: sys.state_name(i),
            value: x0[i],
        }),
        None => Ok(()),
    }
}

/// `Err` naming the first state whose entry in `values` (a state vector or its
/// derivative, just evaluated) is NaN or infinite, and the signal behind it if the
/// system can tell ([`OdeSystem::diagnose_non_finite`]).
pub(super) fn ensure_finite<S: OdeSystem>(
    sys: &S,
    t: f64,
    values: &[f64],
) -> Result<(), SolveError> {
    match non_finite_trial(sys, t, values) {
        Some(trial) => Err(non_finite_error(sys, trial)),
        None => Ok(()),
    }
}

/// Index of the first NaN or infinite entry.
pub(crate) fn first_non_finite(values: &[f64]) -> Option<usize> {
    values.iter().position(|v| !v.is_finite())
}

/// The first non-finite entry of `values` (just evaluated at `t`) with its diagnosis,
/// taken now, while the system still holds that evaluation.
pub(super) fn non_finite_trial<S: OdeSystem>(
    sys: &S,
    t: f64,
    values: &[f64],
) -> Option<NonFiniteTrial> {
    first_non_finite(values).map(|index| NonFiniteTrial {
        t,
        index,
        value: values[index],
        origin: sys.diagnose_non_finite(values),
    })
}

/// The error for a non-finite trial: the signal behind it when known, else the state.
pub(super) fn non_finite_error<S: OdeSystem>(sys: &S, trial: NonFiniteTrial) -> SolveError {
    let state = sys.state_name(trial.index);
    match trial.origin {
        Some(origin) => SolveError::NonFiniteSignal {
            t: trial.t,
            origin,
            state,
        },
        None => SolveError::NonFinite {
            t: trial.t,
            state,
            value: trial.value,
        },
    }
}

/// Where and what the last non-finite value of a rejected trial step was, so that a run
/// that cannot get past it reports the state instead of a bare step-size failure.
#[derive(Debug, Clone)]
pub(super) struct NonFiniteTrial {
    pub t: f64,
    pub index: usize,
    pub value: f64,
    pub origin: Option<NonFiniteOrigin>,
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
        Some(trial) => non_finite_error(sys, trial),
        None => SolveError::StepSizeTooSmall { t, h },
    }
}

/// Smallest step the error-controlled methods take at `t`: below it `t + h` no longer
/// carries enough digits of `h` for the error estimate to mean anything.
pub(crate) fn min_step(t: f64) -> f64 {
    let ulp = (t.abs() * f64::EPSILON).max(f64::MIN_POSITIVE);
    (1e-14 * t.abs()).max(10.0 * ulp)
}

/// The run has reached `t_stop` from `t`: what is left is less than the smallest step
/// (an instant a rounding error before `t_stop` leaves such a sliver), so the state at
/// `t` stands for the state at `t_stop`.
pub(super) fn reached(t: f64, t_stop: f64) -> bool {
    t_stop - t < min_step(t)
}

/// The largest step of a run: `h_max`, or unlimited. A system with zero-crossing
/// functions but no continuous state gives the step controller nothing to measure, so
/// its steps are held to `dt_out`: a crossing function that leaves zero and comes back
/// within one step is not seen (as in CVODE and Simulink), and only the steps' length
/// bounds that.
pub(super) fn largest_step<S: OdeSystem>(sys: &S, options: &SimOptions) -> f64 {
    let h_max = options.h_max.unwrap_or(f64::INFINITY);
    if sys.is_empty() && sys.n_events() > 0 {
        h_max.min(options.dt_out)
    } else {
        h_max
    }
}

/// Where the next step may end at the latest, and whether that is a sample time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Horizon {
    pub t: f64,
    pub sample: bool,
}

/// The step to take from `t` when the controller proposes `h`, and where it ends: `h`,
/// or the rest of the way to the horizon when that is less than (or barely more than)
/// `h`, in which case the step ends exactly on it. Towards a sample the way is split
/// into equal steps no longer than `h`, so that the step that lands is not a sliver
/// and the next interval starts from the step that was working.
pub(super) fn step_towards(t: f64, h: f64, horizon: Horizon) -> (f64, f64) {
    let rest = horizon.t - t;
    if t + STRETCH_TO_STOP * h >= horizon.t {
        (rest, horizon.t)
    } else if horizon.sample {
        // As in landing, a step may stretch by 1 %: so that rounding in `rest` cannot
        // turn n equal steps into n + 1.
        // (Here rest > 1.01 h, so there are at least two pieces.)
        let h_even = rest / (rest / (STRETCH_TO_STOP * h)).ceil();
        (h_even, t + h_even)
    } else {
        (h, t + h)
    }
}

/// Root mean square of `term(i)` over `i < n`; zero for an empty system.
pub(super) fn rms(n: usize, mut term: impl FnMut(usize) -> f64) -> f64 {
    if n == 0 {
        return 0.0;
    }
    // Four partial sums: one running sum is a chain of dependent additions, four
    // independent chains take a quarter of the time on a long state.
    let mut partial = [0.0; 4];
    let whole = n - n % 4;
    for i in (0..whole).step_by(4) {
        for (lane, sum) in partial.iter_mut().enumerate() {
            *sum += term(i + lane).powi(2);
        }
    }
    for i in whole..n {
        partial[0] += term(i).powi(2);
    }
    let sum = (partial[0] + partial[1]) + (partial[2] + partial[3]);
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

/// Which end of the bracket the last root-finding iteration kept.
#[derive(Clone, Copy, PartialEq)]
enum Kept {
    Low,
    High,
}

/// Zero-crossing function values and the root finder's workspace.
struct ZeroCrossings {
    directions: Vec<Direction>,
    /// At the start of the current step (after any instant resolved there).
    g_start: Vec<f64>,
    /// At the end of the current step.
    g_end: Vec<f64>,
    g_low: Vec<f64>,
    g_high: Vec<f64>,
    g_probe: Vec<f64>,
    /// During an instant: each function's reference value, against which its sign
    /// change is judged (its value before the instant, or after its own last update).
    g_ref: Vec<f64>,
    /// The functions firing in the current round of an instant.
    fired: Vec<bool>,
    /// The sign each function came from when it last fired in this instant (0: it
    /// did not fire).
    came_from: Vec<f64>,
}

impl ZeroCrossings {
    fn new(directions: Vec<Direction>) -> Self {
        let n = directions.len();
        ZeroCrossings {
            directions,
            g_start: vec![0.0; n],
            g_end: vec![0.0; n],
            g_low: vec![0.0; n],
            g_high: vec![0.0; n],
            g_probe: vec![0.0; n],
            g_ref: vec![0.0; n],
            fired: vec![false; n],
            came_from: vec![0.0; n],
        }
    }

    fn any_crossed(&self, from: &[f64], to: &[f64]) -> bool {
        (0..from.len()).any(|i| self.directions[i].crossed(from[i], to[i]))
    }

    /// Earliest secant (regula falsi) estimate over the functions that crossed within
    /// `[t_low, t_high]`, with the Illinois weights on the two ends' values.
    fn secant_guess(&self, t_low: f64, t_high: f64, w_low: f64, w_high: f64) -> f64 {
        let mut guess = t_high;
        for i in 0..self.g_start.len() {
            if self.directions[i].crossed(self.g_start[i], self.g_high[i]) {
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
    /// Illinois method on the dense output, to a few ulps. Returns the upper end of
    /// the final bracket, where the crossing functions already have their new sign;
    /// leaves the values just before it in `g_low` and flags in `fired` the functions
    /// that crossed.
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
            let tolerance = (EVENT_TIME_ULPS * f64::EPSILON * t_high.abs()).max(f64::MIN_POSITIVE);
            if t_high - t_low <= tolerance {
                break;
            }
            // Staying half a tolerance inside the bracket guarantees progress when the
            // secant lands on an end, and lets a final probe just left of the root close
            // the bracket.
            let t_probe = self
                .secant_guess(t_low, t_high, w_low, w_high)
                .clamp(t_low + 0.5 * tolerance, t_high - 0.5 * tolerance);
            if !(t_probe > t_low && t_probe < t_high) {
                break;
            }
            dense(t_probe, x_buf);
            sys.events(t_probe, x_buf, &mut self.g_probe);
            if self.any_crossed(&self.g_start, &self.g_probe) {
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
        for i in 0..self.fired.len() {
            self.fired[i] = self.directions[i].crossed(self.g_low[i], self.g_high[i]);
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

/// How an integrator restarts after an instant.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Restart {
    /// Only sample states changed: the state is continuous and only its derivative may
    /// have jumped, so the integrator keeps what is still valid (step, order, Jacobian).
    AfterSample,
    /// Switches changed or states were reset: start afresh from the new state.
    Full,
}

/// What the integrator does after an accepted step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum AfterStep {
    /// Go on from the step's end.
    Continue,
    /// An instant was resolved at `t`: go on from there with the state left in
    /// `x_event`.
    Restart { t: f64, kind: Restart },
}

/// Records outputs, and detects, locates and resolves instants for one run.
pub(super) struct Monitor {
    schedule: OutputSchedule,
    zero_crossings: Option<ZeroCrossings>,
    x_buf: Vec<f64>,
    x_before: Vec<f64>,
    events: Vec<Event>,
}

impl Monitor {
    /// Sets up the run's monitor and resolves the instant `t_start` (samples due then,
    /// switches already past their threshold), which may change `x`; records the
    /// output at `t_start` after it.
    pub(super) fn start<S: OdeSystem>(
        sys: &mut S,
        options: &SimOptions,
        x: &mut [f64],
        stats: &mut Stats,
        record: &mut impl FnMut(&mut S, f64, &[f64]),
    ) -> Result<Self, SolveError> {
        let mut monitor = Monitor::new(sys, options, x.len());
        monitor.start_instant(sys, options.t_start, x, stats)?;
        let no_dense = |_: f64, _: &mut [f64]| {};
        monitor.schedule.record_through(
            sys,
            options.t_start,
            x,
            &no_dense,
            &mut monitor.x_buf,
            record,
        );
        sys.progress(options.t_start, x, stats, &monitor.events);
        Ok(monitor)
    }

    fn new<S: OdeSystem>(sys: &S, options: &SimOptions, n: usize) -> Self {
        let n_events = sys.n_events();
        Monitor {
            schedule: OutputSchedule::new(options),
            zero_crossings: (n_events > 0).then(|| ZeroCrossings::new(sys.event_directions())),
            x_buf: vec![0.0; n],
            x_before: vec![0.0; n],
            events: Vec::new(),
        }
    }

    /// The instant at the start of a run. Without a past, a function fires when it is
    /// already at or past its threshold: at or above zero (rising), at or below
    /// (falling), exactly zero (either direction).
    fn start_instant<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &mut [f64],
        stats: &mut Stats,
    ) -> Result<Option<Restart>, SolveError> {
        if let Some(zc) = &mut self.zero_crossings {
            sys.events(t, x, &mut zc.g_start);
            zc.g_ref.copy_from_slice(&zc.g_start);
            for (i, fired) in zc.fired.iter_mut().enumerate() {
                let g = zc.g_start[i];
                *fired = match zc.directions[i] {
                    Direction::Rising => g >= 0.0,
                    Direction::Falling => g <= 0.0,
                    Direction::Either => g == 0.0,
                };
                // A function that fires is taken to come from the side before its
                // threshold; the others are judged against their value now.
                zc.g_ref[i] = match (*fired, zc.directions[i]) {
                    (false, _) => g,
                    (true, Direction::Falling) => 1.0,
                    (true, _) => -1.0,
                };
            }
        }
        let sample = sys.next_sample().is_some_and(|ts| ts <= t);
        self.resolve_instant(sys, t, x, sample, stats)
    }

    /// The latest time the next step may reach: the next sample or `t_stop`.
    pub(super) fn horizon<S: OdeSystem>(&self, sys: &S, t_stop: f64) -> Horizon {
        match sys.next_sample() {
            Some(ts) if ts < t_stop => Horizon {
                t: ts,
                sample: true,
            },
            _ => Horizon {
                t: t_stop,
                sample: false,
            },
        }
    }

    /// Handles an accepted step: records the output times it covers, looks for zero
    /// crossings in it and for a sample due at its end. On either it records the
    /// outputs before the instant, writes the state there into `x_event`, resolves the
    /// instant and returns how the integrator must restart from it. An output time at
    /// the instant itself is recorded after it, with the values it leaves.
    pub(super) fn after_step<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        step: AcceptedStep<'_>,
        x_event: &mut [f64],
        stats: &mut Stats,
        record: &mut impl FnMut(&mut S, f64, &[f64]),
    ) -> Result<AfterStep, SolveError> {
        let AcceptedStep {
            t_old,
            t_new,
            x_new,
            dense,
        } = step;
        let sample_due = sys.next_sample().is_some_and(|ts| ts <= t_new);
        if let Some(zc) = &mut self.zero_crossings {
            sys.events(t_new, x_new, &mut zc.g_end);
            if zc.any_crossed(&zc.g_start, &zc.g_end) {
                let t_event = zc.locate(sys, t_old, t_new, dense, &mut self.x_buf);
                self.schedule
                    .record_before(sys, t_event, dense, &mut self.x_buf, record);
                if t_event == t_new {
                    x_event.copy_from_slice(x_new);
                } else {
                    dense(t_event, x_event);
                }
                zc.g_ref.copy_from_slice(&zc.g_low);
                let sample = sample_due && t_event == t_new;
                let kind = self.resolve_instant(sys, t_event, x_event, sample, stats)?;
                let kind = kind.unwrap_or(Restart::Full);
                sys.progress(t_event, x_event, stats, &self.events);
                return Ok(AfterStep::Restart { t: t_event, kind });
            }
            std::mem::swap(&mut zc.g_start, &mut zc.g_end);
        }
        if sample_due {
            self.schedule
                .record_before(sys, t_new, dense, &mut self.x_buf, record);
            x_event.copy_from_slice(x_new);
            if let Some(zc) = &mut self.zero_crossings {
                zc.g_ref.copy_from_slice(&zc.g_start);
                zc.fired.fill(false);
            }
            let kind = self.resolve_instant(sys, t_new, x_event, true, stats)?;
            let kind = kind.unwrap_or(Restart::AfterSample);
            sys.progress(t_new, x_event, stats, &self.events);
            return Ok(AfterStep::Restart { t: t_new, kind });
        }
        self.schedule
            .record_through(sys, t_new, x_new, dense, &mut self.x_buf, record);
        sys.progress(t_new, x_new, stats, &self.events);
        Ok(AfterStep::Continue)
    }

    /// Resolves the instant `t` to a fixed point. The first round applies the switches
    /// flagged in `fired` (with the state resets they carry) and, if `sample`, every
    /// sample due, all computed from the values before the instant. Then the
    /// zero-crossing functions are evaluated again and compared with their reference
    /// (their value before the instant, or after their own last update): those that
    /// crossed in their direction fire in the next round, and so on until a round
    /// fires nothing. A switch still firing after [`MAX_INSTANT_ROUNDS`] rounds
    /// chatters, which is an error naming it.
    ///
    /// The reference for the next step is each function's value after the instant,
    /// except that a function that fired and was left at zero or beyond it starts from
    /// zero, so that it fires again only after it has left zero and crossed back.
    /// Returns `None` when nothing happened, else how the integrator must restart.
    fn resolve_instant<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        x: &mut [f64],
        mut sample: bool,
        stats: &mut Stats,
    ) -> Result<Option<Restart>, SolveError> {
        self.x_before.copy_from_slice(x);
        let none: &mut [bool] = &mut [];
        let mut switched = false;
        let mut happened = false;
        if let Some(zc) = &mut self.zero_crossings {
            zc.came_from.fill(0.0);
        }
        for round in 0.. {
            let fired = match &mut self.zero_crossings {
                Some(zc) => &mut zc.fired[..],
                None => &mut *none,
            };
            let any_fired = fired.iter().any(|&f| f);
            if !any_fired && !sample {
                break;
            }
            if round == MAX_INSTANT_ROUNDS {
                let i = fired.iter().position(|&f| f).unwrap_or(0);
                return Err(SolveError::Chattering {
                    t,
                    switch: sys.event_name(i),
                    rounds: MAX_INSTANT_ROUNDS,
                });
            }
            sys.apply_events(t, x, fired, sample)?;
            happened = true;
            if sample {
                stats.samples += 1;
            }
            sample = false;
            let Some(zc) = &mut self.zero_crossings else {
                continue;
            };
            if any_fired {
                if !switched {
                    stats.events += 1;
                }
                switched = true;
                let fired_now = zc.fired.iter().enumerate().filter(|(_, &f)| f);
                self.events
                    .extend(fired_now.map(|(index, _)| Event { t, index }));
            }
            sys.events(t, x, &mut zc.g_probe);
            for i in 0..zc.fired.len() {
                if zc.fired[i] {
                    zc.came_from[i] = zc.g_ref[i].signum();
                    zc.g_ref[i] = zc.g_probe[i];
                }
            }
            for i in 0..zc.fired.len() {
                zc.fired[i] = zc.directions[i].crossed(zc.g_ref[i], zc.g_probe[i]);
            }
        }
        if let Some(zc) = &mut self.zero_crossings {
            if happened {
                zc.g_start.copy_from_slice(&zc.g_probe);
            }
            for i in 0..zc.g_start.len() {
                if zc.came_from[i] != 0.0 && zc.g_start[i] * zc.came_from[i] <= 0.0 {
                    zc.g_start[i] = 0.0;
                }
            }
        }
        if !happened {
            return Ok(None);
        }
        let reset = x != &self.x_before[..];
        Ok(Some(if switched || reset {
            Restart::Full
        } else {
            Restart::AfterSample
        }))
    }

    /// Records `t_stop` if it is still pending (when the run ended on an instant there)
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

/// Resolves the instant at the start of a run on `sys` at `(t, x)`, as every run does
/// before its first step, without integrating: what a model does to bring its discrete
/// states in line with its initial state before a linearisation.
pub fn resolve_start<S: OdeSystem>(
    sys: &mut S,
    t: f64,
    x: &mut [f64],
) -> Result<Stats, SolveError> {
    let options = SimOptions {
        t_start: t,
        t_stop: t,
        ..SimOptions::default()
    };
    let mut stats = Stats::default();
    let mut monitor = Monitor::new(sys, &options, x.len());
    monitor.start_instant(sys, t, x, &mut stats)?;
    Ok(stats)
}
