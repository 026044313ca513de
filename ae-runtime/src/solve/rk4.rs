//! Classical fourth-order Runge-Kutta with a fixed step, cubic Hermite dense output for
//! outputs and events.

use super::events::{self, AcceptedStep, AfterStep, Monitor};
use super::{RunSummary, SimOptions, SolveError, Stats};
use crate::ode::OdeSystem;
use nalgebra::Complex;

/// A remainder of the span shorter than this fraction of the step is merged into the
/// last step rather than taken as a sliver.
const MERGE_REMAINDER: f64 = 1e-9;

/// RK4's stability function `R(z) = 1 + z + z^2/2 + z^3/6 + z^4/24`: one step of size
/// `h` multiplies the mode `x' = lambda x` by `R(h lambda)`.
pub fn stability_function(z: Complex<f64>) -> Complex<f64> {
    1.0 + z * (1.0 + z * (0.5 + z * (1.0 / 6.0 + z / 24.0)))
}

/// The largest fixed step with which RK4 keeps every decaying or neutral mode of a
/// linear model from growing, and the eigenvalue that sets it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rk4StepLimit {
    /// The eigenvalue with the smallest stable step.
    pub eigenvalue: Complex<f64>,
    /// The largest stable step on it (and so on all), in the time unit of the model.
    pub max_step: f64,
}

/// Along the ray `z = r e^{i arg}`, the stability region `|R(z)| <= 1` ends before
/// `|z| = 8` (there `|z|^4/24` outweighs the lower terms), scanned in this many samples
/// before bisecting the first crossing.
const RAY_END: f64 = 8.0;
const RAY_SAMPLES: usize = 800;

/// The largest `r` with `|R(r e^{i arg})| <= 1` from the origin on: the first crossing
/// of the boundary, scanned then bisected to full precision.
fn stable_radius(direction: Complex<f64>) -> f64 {
    let stable = |r: f64| stability_function(direction * r).norm() <= 1.0;
    let mut lo = 0.0;
    let mut hi = RAY_END;
    for k in 1..=RAY_SAMPLES {
        let r = RAY_END * k as f64 / RAY_SAMPLES as f64;
        if !stable(r) {
            hi = r;
            break;
        }
        lo = r;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if stable(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// The stability limit of fixed-step RK4 on a linear model with these eigenvalues:
/// `h` is stable iff `|R(h lambda)| <= 1` for every `lambda`, found by bisection along
/// each eigenvalue's ray (on the real axis `h |lambda| <= 2.785`, on the imaginary axis
/// `2 sqrt 2`). A growing mode (`Re lambda > 0`) grows whatever the step: its
/// oscillation, `i Im lambda`, is what limits the step (a real one limits nothing, nor
/// does a zero eigenvalue, neutral at any step; so an undamped mode computed with a
/// real part of +1e-17 is not missed). `None` when no eigenvalue limits the step;
/// eigenvalues that are not finite are left out.
///
/// ```
/// use ae_runtime::solve::rk4_step_limit;
/// use nalgebra::Complex;
/// // x' = -10 x: stable for h <= 0.2785 s
/// let limit = rk4_step_limit(&[Complex::new(-10.0, 0.0)]).unwrap();
/// assert!((limit.max_step - 0.27853).abs() < 1e-5);
/// ```
pub fn rk4_step_limit(eigenvalues: &[Complex<f64>]) -> Option<Rk4StepLimit> {
    let mut worst: Option<Rk4StepLimit> = None;
    for &eigenvalue in eigenvalues {
        let ray = Complex::new(eigenvalue.re.min(0.0), eigenvalue.im);
        let size = ray.norm();
        if !size.is_finite() || size == 0.0 {
            continue;
        }
        let max_step = stable_radius(ray / size) / size;
        if worst.is_none_or(|w| max_step < w.max_step) {
            worst = Some(Rk4StepLimit {
                eigenvalue,
                max_step,
            });
        }
    }
    worst
}

/// Integrates `sys` from `x0` with fixed steps of `step` seconds (the last one, and the
/// one before an event, shortened to land exactly on `t_stop` or the event).
///
/// The step grid restarts at each event. `record` is called as described in
/// [`super::simulate`]; output times are interpolated with cubic Hermite polynomials.
pub fn rk4<S: OdeSystem>(
    sys: &mut S,
    x0: &[f64],
    options: &SimOptions,
    step: f64,
    mut record: impl FnMut(&mut S, f64, &[f64]),
) -> Result<RunSummary, SolveError> {
    events::check_span_and_output(options)?;
    if !(step > 0.0 && step.is_finite()) {
        return Err(SolveError::BadOptions(format!(
            "RK4 step must be positive and finite, got {step}"
        )));
    }
    events::check_initial_state(sys, options.t_start, x0)?;

    let n = x0.len();
    let mut stats = Stats::default();
    let mut w = Workspace::new(n);
    w.x.copy_from_slice(x0);
    let mut t = options.t_start;
    let mut monitor = Monitor::start(sys, options, &mut w.x, &mut stats, &mut record)?;
    evaluate_rhs(sys, t, &w.x, &mut w.f, &mut stats)?;

    // Grid times are `grid_start + k*step`, computed rather than accumulated.
    let mut grid_start = t;
    let mut k = 0usize;
    while !events::reached(t, options.t_stop) {
        if stats.steps >= options.max_steps {
            return Err(SolveError::TooManySteps {
                t,
                max_steps: options.max_steps,
            });
        }
        let t_next = next_grid_time(grid_start, k, step, monitor.horizon(sys, options.t_stop).t);
        take_step(sys, t, t_next - t, &mut w, &mut stats)?;
        stats.steps += 1;

        let hermite = CubicHermite {
            t0: t,
            t1: t_next,
            x0: &w.x,
            f0: &w.f,
            x1: &w.x_new,
            f1: &w.f_new,
        };
        let dense = |tau: f64, out: &mut [f64]| hermite.eval(tau, out);
        let accepted = AcceptedStep {
            t_old: t,
            t_new: t_next,
            x_new: &w.x_new,
            dense: &dense,
        };
        match monitor.after_step(sys, accepted, &mut w.x_event, &mut stats, &mut record)? {
            AfterStep::Restart { t: t_event, .. } => {
                t = t_event;
                w.x.copy_from_slice(&w.x_event);
                // The instant's updates make the old derivative stale.
                evaluate_rhs(sys, t, &w.x, &mut w.f, &mut stats)?;
                grid_start = t;
                k = 0;
            }
            AfterStep::Continue => {
                t = t_next;
                std::mem::swap(&mut w.x, &mut w.x_new);
                std::mem::swap(&mut w.f, &mut w.f_new);
                k += 1;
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

/// End of step `k + 1` of the grid, or `t_stop` when that is (nearly) reached.
fn next_grid_time(grid_start: f64, k: usize, step: f64, t_stop: f64) -> f64 {
    let t_next = grid_start + (k + 1) as f64 * step;
    if t_next >= t_stop - MERGE_REMAINDER * step {
        t_stop
    } else {
        t_next
    }
}

/// Vectors allocated once per run.
struct Workspace {
    x: Vec<f64>,
    f: Vec<f64>,
    x_new: Vec<f64>,
    f_new: Vec<f64>,
    x_stage: Vec<f64>,
    k2: Vec<f64>,
    k3: Vec<f64>,
    k4: Vec<f64>,
    x_event: Vec<f64>,
}

impl Workspace {
    fn new(n: usize) -> Self {
        let zeros = || vec![0.0; n];
        Workspace {
            x: zeros(),
            f: zeros(),
            x_new: zeros(),
            f_new: zeros(),
            x_stage: zeros(),
            k2: zeros(),
            k3: zeros(),
            k4: zeros(),
            x_event: zeros(),
        }
    }
}

/// `dx = f(t, x)`, counted, with non-finite derivatives reported as errors (a fixed
/// step cannot be retried smaller).
fn evaluate_rhs<S: OdeSystem>(
    sys: &mut S,
    t: f64,
    x: &[f64],
    dx: &mut [f64],
    stats: &mut Stats,
) -> Result<(), SolveError> {
    sys.rhs(t, x, dx);
    stats.rhs_evaluations += 1;
    events::ensure_finite(sys, t, dx)
}

/// `out = x + a * k`.
fn offset(out: &mut [f64], x: &[f64], a: f64, k: &[f64]) {
    for ((o, &xi), &ki) in out.iter_mut().zip(x).zip(k) {
        *o = xi + a * ki;
    }
}

/// One RK4 step of size `h` from `(t, w.x)` with `w.f = f(t, w.x)`; leaves the result in
/// `w.x_new` and its derivative (the next step's first stage) in `w.f_new`.
fn take_step<S: OdeSystem>(
    sys: &mut S,
    t: f64,
    h: f64,
    w: &mut Workspace,
    stats: &mut Stats,
) -> Result<(), SolveError> {
    offset(&mut w.x_stage, &w.x, 0.5 * h, &w.f);
    evaluate_rhs(sys, t + 0.5 * h, &w.x_stage, &mut w.k2, stats)?;
    offset(&mut w.x_stage, &w.x, 0.5 * h, &w.k2);
    evaluate_rhs(sys, t + 0.5 * h, &w.x_stage, &mut w.k3, stats)?;
    offset(&mut w.x_stage, &w.x, h, &w.k3);
    evaluate_rhs(sys, t + h, &w.x_stage, &mut w.k4, stats)?;
    for i in 0..w.x.len() {
        w.x_new[i] = w.x[i] + h / 6.0 * (w.f[i] + 2.0 * (w.k2[i] + w.k3[i]) + w.k4[i]);
    }
    events::ensure_finite(sys, t + h, &w.x_new)?;
    evaluate_rhs(sys, t + h, &w.x_new, &mut w.f_new, stats)
}

/// The cubic through `(t0, x0)` and `(t1, x1)` with slopes `f0` and `f1`: third order,
/// one order below RK4 itself, and continuous with continuous slope across steps.
struct CubicHermite<'a> {
    t0: f64,
    t1: f64,
    x0: &'a [f64],
    f0: &'a [f64],
    x1: &'a [f64],
    f1: &'a [f64],
}

impl CubicHermite<'_> {
    fn eval(&self, t: f64, out: &mut [f64]) {
        let h = self.t1 - self.t0;
        let s = (t - self.t0) / h;
        // Hermite basis functions on s in [0, 1].
        let h00 = (1.0 + 2.0 * s) * (1.0 - s) * (1.0 - s);
        let h10 = s * (1.0 - s) * (1.0 - s);
        let h01 = s * s * (3.0 - 2.0 * s);
        let h11 = s * s * (s - 1.0);
        for (i, o) in out.iter_mut().enumerate() {
            *o = h00 * self.x0[i] + h * h10 * self.f0[i] + h01 * self.x1[i] + h * h11 * self.f1[i];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_limit_on_the_real_and_imaginary_axes() {
        // Real axis: |R(z)| = 1 where R(z) = 1 away from 0, the real root of
        // z^3/24 + z^2/6 + z/2 + 1 = 0, z = -2.7852935634052813 (Hairer & Wanner II,
        // section IV.2, fig. 2.1).
        for lambda in [-1.0, -0.561231, -250.0] {
            let limit = rk4_step_limit(&[Complex::new(lambda, 0.0)]).unwrap();
            let z = limit.max_step * lambda;
            assert!((z + 2.7852935634052813).abs() < 1e-12, "z = {z}");
        }
        // Imaginary axis: |R(iy)|^2 = 1 - y^6/72 + y^8/576, 1 at y^2 = 8.
        let limit = rk4_step_limit(&[Complex::new(0.0, 2.0), Complex::new(0.0, -2.0)]).unwrap();
        assert!((2.0 * limit.max_step - 8f64.sqrt()).abs() < 1e-12);
        // Nor is it missed when the real part comes out a rounding error above zero.
        let limit = rk4_step_limit(&[Complex::new(1e-17, 2.0)]).unwrap();
        assert!((2.0 * limit.max_step - 8f64.sqrt()).abs() < 1e-12);
        // The smallest limit wins; a growing mode is limited by its oscillation alone
        // (2 sqrt 2 here), real growing and zero eigenvalues set none.
        let eigenvalues = [
            Complex::new(0.3, 1.0),
            Complex::new(0.0, 0.0),
            Complex::new(-1.0, 0.0),
            Complex::new(-4.0, 0.0),
        ];
        let limit = rk4_step_limit(&eigenvalues).unwrap();
        assert_eq!(limit.eigenvalue, Complex::new(-4.0, 0.0));
        assert!((limit.max_step - 2.7852935634052813 / 4.0).abs() < 1e-12);
        assert_eq!(rk4_step_limit(&[Complex::new(1.0, 0.0)]), None);
        // Just inside and just outside the limit, R itself.
        let z = |h: f64| Complex::new(-4.0 * h, 0.0);
        assert!(stability_function(z(limit.max_step * (1.0 - 1e-9))).norm() <= 1.0);
        assert!(stability_function(z(limit.max_step * (1.0 + 1e-9))).norm() > 1.0);
    }
}
