//! Integrator tests against analytic solutions and published reference values.

use faer::MatMut;

use super::problems::Robertson;
use super::{bdf, dopri5, rk4, simulate, Method, RunSummary, SimOptions, SolveError};
use crate::ode::OdeSystem;

/// `dx/dt = A x` with a dense constant `A`.
struct Linear {
    a: Vec<Vec<f64>>,
}

impl OdeSystem for Linear {
    fn len(&self) -> usize {
        self.a.len()
    }
    fn rhs(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) {
        for (row, d) in self.a.iter().zip(dx.iter_mut()) {
            *d = row.iter().zip(x).map(|(a, x)| a * x).sum();
        }
    }
    fn jacobian(&mut self, _t: f64, _x: &[f64], mut jac: MatMut<'_, f64>) {
        for (i, row) in self.a.iter().enumerate() {
            for (j, &a) in row.iter().enumerate() {
                jac[(i, j)] = a;
            }
        }
    }
}

fn decay() -> Linear {
    Linear {
        a: vec![vec![-1.0]],
    }
}

/// Eigenvalues -1 (eigenvector (1, 1)) and -1000 (eigenvector (1, -1)).
fn stiff_pair() -> Linear {
    Linear {
        a: vec![vec![-500.5, 499.5], vec![499.5, -500.5]],
    }
}

/// `x'' = -x` as `(x, v)`.
fn oscillator() -> Linear {
    Linear {
        a: vec![vec![0.0, 1.0], vec![-1.0, 0.0]],
    }
}

/// `dx/dt = s`, where the switch `s` turns on when `t` crosses 0.3 and off when it
/// crosses 0.8: `x(1) = 0.8 - 0.3 = 0.5`.
struct Switch {
    phase: usize,
}

impl Switch {
    const TIMES: [f64; 2] = [0.3, 0.8];
}

impl OdeSystem for Switch {
    fn len(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, _x: &[f64], dx: &mut [f64]) {
        dx[0] = if self.phase == 1 { 1.0 } else { 0.0 };
    }
    fn jacobian(&mut self, _t: f64, _x: &[f64], mut jac: MatMut<'_, f64>) {
        jac[(0, 0)] = 0.0;
    }
    fn n_events(&self) -> usize {
        1
    }
    fn events(&mut self, t: f64, _x: &[f64], g: &mut [f64]) {
        // After the second switch there is nothing left to trigger.
        g[0] = Switch::TIMES
            .get(self.phase)
            .map_or(-1.0, |t_switch| t - t_switch);
    }
    fn apply_events(
        &mut self,
        _t: f64,
        _x: &mut [f64],
        crossed: &[bool],
        _sample: bool,
    ) -> Result<(), SolveError> {
        if crossed[0] {
            self.phase += 1;
        }
        Ok(())
    }
}

/// `dx/dt = x^2`, `x(0) = 1`: `x = 1/(1 - t)`, infinite at `t = 1`.
struct BlowUp;

impl OdeSystem for BlowUp {
    fn len(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = x[0] * x[0];
    }
    fn jacobian(&mut self, _t: f64, x: &[f64], mut jac: MatMut<'_, f64>) {
        jac[(0, 0)] = 2.0 * x[0];
    }
    fn state_name(&self, i: usize) -> String {
        format!("blow_up.x[{i}]")
    }
}

type Record = Vec<(f64, Vec<f64>)>;

/// Runs `simulate` and collects every recorded `(t, x)`.
fn run<S: OdeSystem>(
    sys: &mut S,
    x0: &[f64],
    options: &SimOptions,
) -> Result<(RunSummary, Record), SolveError> {
    let mut outputs = Vec::new();
    let summary = simulate(sys, x0, options, |_, t, x| outputs.push((t, x.to_vec())))?;
    Ok((summary, outputs))
}

fn options(method: Method, t_stop: f64, dt_out: f64, rtol: f64, atol: f64) -> SimOptions {
    SimOptions {
        t_stop,
        dt_out,
        method,
        rtol,
        atol,
        ..SimOptions::default()
    }
}

/// Largest `|x - exact(t)|` over the outputs, relative to `max(|exact|, floor)`.
fn max_error(outputs: &Record, exact: impl Fn(f64) -> Vec<f64>, floor: f64) -> f64 {
    outputs
        .iter()
        .flat_map(|(t, x)| {
            let e = exact(*t);
            x.iter()
                .zip(e)
                .map(|(xi, ei)| (xi - ei).abs() / ei.abs().max(floor))
                .collect::<Vec<_>>()
        })
        .fold(0.0, f64::max)
}

#[test]
fn exponential_decay_matches_exp_for_all_methods() {
    // Expected: x(t) = exp(-t) exactly. Bounds are a few times the local tolerance
    // (BDF and DOPRI5) or the O(h^4) global error of RK4 with h = 0.01 (about 1e-10).
    let cases = [
        (Method::Gear, 1e-8, 1e-6),
        (Method::DormandPrince, 1e-10, 1e-8),
        (Method::Rk4 { step: 0.01 }, 1e-6, 1e-8),
    ];
    for (method, rtol, bound) in cases {
        let opts = options(method, 5.0, 0.1, rtol, 1e-12);
        let (summary, outputs) = run(&mut decay(), &[1.0], &opts).unwrap();
        let error = max_error(&outputs, |t| vec![(-t).exp()], 1e-3);
        println!(
            "decay {method:?}: max relative error {error:e}, {:?}",
            summary.stats
        );
        assert!(error < bound, "{method:?}: max relative error {error:e}");
        assert!((summary.final_state[0] - (-5.0f64).exp()).abs() < bound * 1e-2);
        assert_eq!(outputs.len(), 51, "{method:?}");
    }
}

/// `x(0) = (2, 0)`: `x = (e^-t + e^-1000t, e^-t - e^-1000t)`.
fn stiff_exact(t: f64) -> Vec<f64> {
    let (slow, fast) = ((-t).exp(), (-1000.0 * t).exp());
    vec![slow + fast, slow - fast]
}

#[test]
fn gear_solves_stiff_linear_system_in_few_steps() {
    // Expected: the analytic solution above. The error is taken relative to
    // max(|x|, 1e-3): relative while the solution is above 1e-3 (through the fast
    // transient and until t = 7.6), absolute (< 1e-9) in the long tail that shows off
    // the stiffness, where x falls far below atol/rtol and relative error is meaningless.
    let gear_opts = options(Method::Gear, 100.0, 0.1, 1e-8, 1e-12);
    let (gear, outputs) = run(&mut stiff_pair(), &[2.0, 0.0], &gear_opts).unwrap();
    let error = max_error(&outputs, stiff_exact, 1e-3);
    println!("stiff 2x2, Gear max error {error:e}");
    assert!(error < 1e-6, "Gear max relative error {error:e}");
    let early: Record = outputs.iter().filter(|(t, _)| *t <= 5.0).cloned().collect();
    let early_error = max_error(&early, stiff_exact, 0.0);
    println!("stiff 2x2, Gear max relative error for t <= 5: {early_error:e}");
    assert!(
        early_error < 1e-6,
        "Gear relative error for t <= 5: {early_error:e}"
    );

    let dopri_opts = SimOptions {
        method: Method::DormandPrince,
        ..gear_opts
    };
    let (dopri, _) = run(&mut stiff_pair(), &[2.0, 0.0], &dopri_opts).unwrap();
    println!("stiff 2x2, Gear:   {:?}", gear.stats);
    println!("stiff 2x2, DOPRI5: {:?}", dopri.stats);
    // DOPRI5's stability region ends near h*lambda = -3.3: with lambda = -1000 it needs
    // at least 100/0.0033 = 30000 steps whatever the tolerance.
    assert!(dopri.stats.steps > 25_000, "{:?}", dopri.stats);
    assert!(
        gear.stats.steps * 10 < dopri.stats.steps,
        "Gear {} steps vs DOPRI5 {}",
        gear.stats.steps,
        dopri.stats.steps
    );
}

#[test]
fn harmonic_oscillator_over_ten_periods() {
    // Expected: x = cos t, v = -sin t; absolute error (solution amplitude 1).
    let t_stop = 20.0 * std::f64::consts::PI;
    let exact = |t: f64| vec![t.cos(), -t.sin()];
    for (method, rtol, bound) in [
        (Method::DormandPrince, 1e-12, 1e-9),
        (Method::Gear, 1e-10, 1e-6),
    ] {
        let opts = options(method, t_stop, 0.1, rtol, rtol);
        let (summary, outputs) = run(&mut oscillator(), &[1.0, 0.0], &opts).unwrap();
        let error = max_error(&outputs, exact, 1.0);
        println!(
            "oscillator {method:?}: max error {error:e}, {:?}",
            summary.stats
        );
        assert!(error < bound, "{method:?}: max error {error:e}");
    }
}

#[test]
fn gear_matches_robertson_reference_at_40() {
    // Expected: y(40) = (0.7158, 9.185e-6, 0.2842), Hairer & Wanner, "Solving ODEs II",
    // and the reference solutions of the Test Set for IVP Solvers (Mazzia & Magherini);
    // asserted to 3 significant figures.
    let opts = options(Method::Gear, 40.0, 1.0, 1e-6, 1e-10);
    let (summary, _) = run(&mut Robertson, &[1.0, 0.0, 0.0], &opts).unwrap();
    let y = &summary.final_state;
    println!("Robertson y(40) = {y:?}, {:?}", summary.stats);
    let reference = [0.7158, 9.185e-6, 0.2842];
    for (yi, ri) in y.iter().zip(reference) {
        assert!((yi - ri).abs() / ri < 5e-4, "{yi} vs {ri}");
    }
    assert!(summary.stats.steps < 1000, "{:?}", summary.stats);
}

#[test]
fn switch_events_are_located_exactly_for_all_methods() {
    // Expected: events at 0.3 and 0.8 (g = t - t_switch), x(1) = 0.8 - 0.3 = 0.5; x is
    // 0 before 0.3 and t - 0.3 between the events.
    for method in [
        Method::Gear,
        Method::DormandPrince,
        Method::Rk4 { step: 0.07 },
    ] {
        let opts = options(method, 1.0, 0.1, 1e-8, 1e-10);
        let mut sys = Switch { phase: 0 };
        let (summary, outputs) = run(&mut sys, &[0.0], &opts).unwrap();
        println!(
            "switch {method:?}: events {:?}, x(1) - 0.5 = {:e}",
            summary.events,
            summary.final_state[0] - 0.5
        );
        assert_eq!(summary.events.len(), 2, "{method:?}");
        assert_eq!(summary.stats.events, 2);
        for (event, expected) in summary.events.iter().zip(Switch::TIMES) {
            assert_eq!(event.index, 0);
            assert!(
                (event.t - expected).abs() < 1e-10,
                "{method:?}: event at {}",
                event.t
            );
        }
        assert!(
            (summary.final_state[0] - 0.5).abs() < 1e-10,
            "{method:?}: {:?}",
            summary.final_state
        );
        let exact = |t: f64| (t.clamp(0.3, 0.8) - 0.3).max(0.0);
        for (t, x) in &outputs {
            assert!(
                (x[0] - exact(*t)).abs() < 1e-10,
                "{method:?}: x({t}) = {}",
                x[0]
            );
        }
    }
}

#[test]
fn output_times_are_exact_multiples_plus_stop() {
    // Expected: t_start + k*dt_out (computed, not accumulated) for every value below
    // t_stop, then t_stop itself, bit for bit.
    let t_start = 0.1;
    let t_stop = 1.05;
    let dt_out = 0.1;
    let mut expected: Vec<f64> = (0..)
        .map(|k| t_start + k as f64 * dt_out)
        .take_while(|&t| t < t_stop)
        .collect();
    expected.push(t_stop);
    for method in [
        Method::Gear,
        Method::DormandPrince,
        Method::Rk4 { step: 0.03 },
    ] {
        let opts = SimOptions {
            t_start,
            ..options(method, t_stop, dt_out, 1e-6, 1e-8)
        };
        let (_, outputs) = run(&mut decay(), &[1.0], &opts).unwrap();
        let times: Vec<f64> = outputs.iter().map(|(t, _)| *t).collect();
        assert_eq!(times, expected, "{method:?}");
        for (t, x) in &outputs {
            assert!(
                (x[0] - (t_start - t).exp()).abs() < 1e-5,
                "{method:?} at {t}"
            );
        }
    }
}

#[test]
fn blow_up_reports_the_non_finite_state() {
    // Expected: x = 1/(1 - t) is infinite at t = 1. RK4's fixed steps overshoot the
    // singularity and overflow within a few steps; the error names the state.
    let opts = options(Method::Rk4 { step: 0.01 }, 2.0, 0.1, 1e-6, 1e-8);
    match run(&mut BlowUp, &[1.0], &opts) {
        Err(SolveError::NonFinite { t, state, value }) => {
            assert_eq!(state, "blow_up.x[0]");
            assert!(!value.is_finite());
            assert!((1.0..1.2).contains(&t), "t = {t}");
        }
        other => panic!("expected NonFinite, got {other:?}"),
    }
    // The error-controlled methods follow the singularity with ever smaller steps and
    // never produce an infinite value: they stop at the step-size floor just before
    // t = 1 (before it by the global error of the solution, about 1e-5 here).
    for method in [Method::Gear, Method::DormandPrince] {
        let opts = options(method, 2.0, 0.1, 1e-6, 1e-8);
        let result = run(&mut BlowUp, &[1.0], &opts);
        println!(
            "x' = x^2 with {method:?}: {:?}",
            result.as_ref().map(|r| r.0.stats)
        );
        match result {
            Err(SolveError::StepSizeTooSmall { t, h }) => {
                assert!((t - 1.0).abs() < 1e-3, "{method:?}: t = {t}");
                assert!(h < 1e-13, "{method:?}: h = {h}");
            }
            other => panic!("{method:?}: expected StepSizeTooSmall, got {other:?}"),
        }
    }
}

/// `dx/dt = sqrt(1 - t)`: NaN past `t = 1`, like a model leaving its valid range.
struct RootOfRemainingTime;

impl OdeSystem for RootOfRemainingTime {
    fn len(&self) -> usize {
        1
    }
    fn rhs(&mut self, t: f64, _x: &[f64], dx: &mut [f64]) {
        dx[0] = (1.0 - t).sqrt();
    }
    fn jacobian(&mut self, _t: f64, _x: &[f64], mut jac: MatMut<'_, f64>) {
        jac[(0, 0)] = 0.0;
    }
    fn state_name(&self, i: usize) -> String {
        format!("root.x[{i}]")
    }
}

#[test]
fn non_finite_derivative_is_reported_by_all_methods() {
    // Expected: the derivative is NaN for t > 1, so no method gets past t = 1; the
    // adaptive ones retry shorter steps until the step-size floor, then report the
    // state whose derivative was NaN.
    for method in [
        Method::Gear,
        Method::DormandPrince,
        Method::Rk4 { step: 0.03 },
    ] {
        let opts = options(method, 2.0, 0.1, 1e-6, 1e-8);
        let result = run(&mut RootOfRemainingTime, &[0.0], &opts);
        println!("x' = sqrt(1 - t) with {method:?}: {result:?}");
        match result {
            Err(SolveError::NonFinite { t, state, value }) => {
                assert_eq!(state, "root.x[0]");
                assert!(value.is_nan());
                assert!((1.0..1.05).contains(&t), "{method:?}: t = {t}");
            }
            other => panic!("{method:?}: expected NonFinite, got {other:?}"),
        }
    }
}

#[test]
fn bad_options_are_rejected_with_the_option_named() {
    let cases: [(SimOptions, &str); 7] = [
        (
            SimOptions {
                t_stop: -1.0,
                ..SimOptions::default()
            },
            "t_stop",
        ),
        (
            SimOptions {
                dt_out: 0.0,
                ..SimOptions::default()
            },
            "dt_out",
        ),
        (
            SimOptions {
                rtol: -1e-6,
                ..SimOptions::default()
            },
            "rtol",
        ),
        (
            // Below 100 machine epsilons (2.2e-14) the error estimate is rounding noise:
            // one such run took 3 million steps before this check.
            SimOptions {
                rtol: 1e-16,
                ..SimOptions::default()
            },
            "rtol = 1e-16 is below 100 machine epsilons",
        ),
        (
            SimOptions {
                atol: f64::NAN,
                ..SimOptions::default()
            },
            "atol",
        ),
        (
            SimOptions {
                h_max: Some(0.0),
                ..SimOptions::default()
            },
            "h_max",
        ),
        (
            SimOptions {
                h_initial: Some(-1.0),
                ..SimOptions::default()
            },
            "h_initial",
        ),
    ];
    for (opts, name) in cases {
        for method in [Method::Gear, Method::DormandPrince] {
            let opts = SimOptions {
                method,
                ..opts.clone()
            };
            match run(&mut decay(), &[1.0], &opts) {
                Err(SolveError::BadOptions(message)) => {
                    assert!(message.contains(name), "{message}")
                }
                other => panic!("{name} with {method:?}: got {other:?}"),
            }
        }
    }
    for step in [0.0, -0.1, f64::NAN, f64::INFINITY] {
        let opts = SimOptions::default();
        let result = rk4(&mut decay(), &[1.0], &opts, step, |_, _, _| {});
        assert!(matches!(result, Err(SolveError::BadOptions(m)) if m.contains("step")));
    }
    let result = bdf(
        &mut decay(),
        &[1.0, 2.0],
        &SimOptions::default(),
        |_, _, _| {},
    );
    assert!(matches!(result, Err(SolveError::BadOptions(m)) if m.contains("x0")));
}

#[test]
fn too_many_steps_is_reported() {
    let opts = SimOptions {
        max_steps: 5,
        ..options(Method::DormandPrince, 10.0, 0.1, 1e-8, 1e-10)
    };
    let result = dopri5(&mut decay(), &[1.0], &opts, |_, _, _| {});
    assert!(matches!(
        result,
        Err(SolveError::TooManySteps { max_steps: 5, .. })
    ));
}

#[test]
fn zero_length_run_records_start_once() {
    let opts = options(Method::Gear, 0.0, 0.1, 1e-6, 1e-8);
    let (summary, outputs) = run(&mut decay(), &[1.0], &opts).unwrap();
    assert_eq!(outputs, vec![(0.0, vec![1.0])]);
    assert_eq!(summary.stats.steps, 0);
}

/// Van der Pol's oscillator `x'' = mu ((1 - x^2) x' - x)`, stiff for large `mu`.
struct VanDerPol {
    mu: f64,
}

impl OdeSystem for VanDerPol {
    fn len(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) {
        dy[0] = y[1];
        dy[1] = self.mu * ((1.0 - y[0] * y[0]) * y[1] - y[0]);
    }
    fn jacobian(&mut self, _t: f64, y: &[f64], mut jac: MatMut<'_, f64>) {
        jac[(0, 0)] = 0.0;
        jac[(0, 1)] = 1.0;
        jac[(1, 0)] = self.mu * (-2.0 * y[0] * y[1] - 1.0);
        jac[(1, 1)] = self.mu * (1.0 - y[0] * y[0]);
    }
}

#[test]
fn gear_agrees_with_dopri5_on_van_der_pol() {
    // Expected: DOPRI5 at rtol 1e-12, an independent method, as the reference over about
    // six relaxation periods of about 1.6 each; the solution has a sharp jump every half
    // period, so the comparison covers step rejections, order changes and Jacobian
    // reuse along with the smooth phases. The bound is from a tolerance study: the
    // largest difference is 7.5e-4, 4.6e-5, 7.3e-6, 8.6e-7, 9.3e-8 at rtol 1e-6 ... 1e-10
    // (global error proportional to the tolerance, as it should be; 6.1e-6 at 1e-8 with
    // issue 11's step control), so at rtol 1e-8 it must stay below 1e-4.
    let t_stop = 10.0;
    let mu = 100.0;
    let reference_opts = options(Method::DormandPrince, t_stop, 0.25, 1e-12, 1e-12);
    let (_, reference) = run(&mut VanDerPol { mu }, &[2.0, 0.0], &reference_opts).unwrap();
    let gear_opts = options(Method::Gear, t_stop, 0.25, 1e-8, 1e-10);
    let (gear, outputs) = run(&mut VanDerPol { mu }, &[2.0, 0.0], &gear_opts).unwrap();
    let worst = reference
        .iter()
        .zip(&outputs)
        .map(|((_, a), (_, b))| (a[0] - b[0]).abs())
        .fold(0.0, f64::max);
    println!(
        "Van der Pol, Gear: max |x - x_ref| = {worst:e}, {:?}",
        gear.stats
    );
    assert!(worst < 1e-4, "max |x - x_ref| = {worst:e}");
    // CVODE's Newton test with the rate remembered: about one iteration a step (1.02
    // measured, with issue 11's step control; the target is at most 1.3).
    let per_step = gear.stats.newton_iterations as f64 / gear.stats.steps as f64;
    assert!(per_step < 1.1, "{per_step} Newton iterations a step");
}

/// `dx/dt = x` until `x` reaches 2 (at `t = ln 2`), then `dx/dt = -x`:
/// `x(1) = 2 exp(ln 2 - 1) = 4/e`.
struct GrowThenDecay {
    decaying: bool,
}

impl GrowThenDecay {
    fn rate(&self) -> f64 {
        if self.decaying {
            -1.0
        } else {
            1.0
        }
    }
}

impl OdeSystem for GrowThenDecay {
    fn len(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = self.rate() * x[0];
    }
    fn jacobian(&mut self, _t: f64, _x: &[f64], mut jac: MatMut<'_, f64>) {
        jac[(0, 0)] = self.rate();
    }
    fn n_events(&self) -> usize {
        1
    }
    fn events(&mut self, _t: f64, x: &[f64], g: &mut [f64]) {
        g[0] = if self.decaying { -1.0 } else { x[0] - 2.0 };
    }
    fn apply_events(
        &mut self,
        _t: f64,
        _x: &mut [f64],
        crossed: &[bool],
        _sample: bool,
    ) -> Result<(), SolveError> {
        self.decaying |= crossed[0];
        Ok(())
    }
}

#[test]
fn state_event_is_located_on_the_dense_output() {
    // Expected: the event at t = ln 2 and x(1) = 4/e (analytic). The event time is only
    // as exact as the interpolated state, so the bound is about the tolerance.
    let ln2 = std::f64::consts::LN_2;
    for method in [
        Method::Gear,
        Method::DormandPrince,
        Method::Rk4 { step: 0.01 },
    ] {
        let opts = options(method, 1.0, 0.1, 1e-9, 1e-12);
        let mut sys = GrowThenDecay { decaying: false };
        let (summary, _) = run(&mut sys, &[1.0], &opts).unwrap();
        assert_eq!(summary.events.len(), 1, "{method:?}");
        let event = summary.events[0];
        println!(
            "state event {method:?}: t - ln 2 = {:e}, x(1) - 4/e = {:e}",
            event.t - ln2,
            summary.final_state[0] - 4.0 / std::f64::consts::E
        );
        assert!(
            (event.t - ln2).abs() < 1e-7,
            "{method:?}: event at {}",
            event.t
        );
        let x1 = summary.final_state[0];
        let expected = 4.0 / std::f64::consts::E;
        assert!(
            (x1 - expected).abs() / expected < 1e-6,
            "{method:?}: x(1) = {x1}"
        );
    }
}

#[test]
fn simultaneous_crossings_are_reported_together() {
    // Expected: two functions crossing at the same time t = 0.3 give one event (one
    // apply_events call) with both flagged.
    struct Twin {
        applied: Vec<Vec<bool>>,
    }
    impl OdeSystem for Twin {
        fn len(&self) -> usize {
            1
        }
        fn rhs(&mut self, _t: f64, _x: &[f64], dx: &mut [f64]) {
            dx[0] = 1.0;
        }
        fn jacobian(&mut self, _t: f64, _x: &[f64], mut jac: MatMut<'_, f64>) {
            jac[(0, 0)] = 0.0;
        }
        fn n_events(&self) -> usize {
            2
        }
        fn events(&mut self, t: f64, _x: &[f64], g: &mut [f64]) {
            let fired = !self.applied.is_empty();
            g[0] = if fired { 1.0 } else { t - 0.3 };
            g[1] = if fired { -1.0 } else { 0.3 - t };
        }
        fn apply_events(
            &mut self,
            _t: f64,
            _x: &mut [f64],
            crossed: &[bool],
            _sample: bool,
        ) -> Result<(), SolveError> {
            self.applied.push(crossed.to_vec());
            Ok(())
        }
    }
    for method in [
        Method::Gear,
        Method::DormandPrince,
        Method::Rk4 { step: 0.1 },
    ] {
        let mut sys = Twin {
            applied: Vec::new(),
        };
        let opts = options(method, 1.0, 0.1, 1e-6, 1e-8);
        let (summary, _) = run(&mut sys, &[0.0], &opts).unwrap();
        assert_eq!(sys.applied, vec![vec![true, true]], "{method:?}");
        assert_eq!(summary.stats.events, 1);
        let indices: Vec<usize> = summary.events.iter().map(|e| e.index).collect();
        assert_eq!(indices, vec![0, 1]);
        assert!((summary.events[0].t - 0.3).abs() < 1e-10);
    }
}

mod sparse {
    use super::super::problems::Diffusion;
    use super::super::{simulate, LinearSolver, Method, SimOptions};

    fn run(n: usize, solver: LinearSolver) -> (Vec<f64>, super::super::Stats) {
        let mut sys = Diffusion { n };
        let x0 = sys.initial();
        let options = SimOptions {
            t_stop: 0.05,
            dt_out: 0.05,
            rtol: 1e-8,
            atol: 1e-10,
            method: Method::Gear,
            linear_solver: solver,
            ..SimOptions::default()
        };
        let run = simulate(&mut sys, &x0, &options, |_, _, _| {}).unwrap();
        (run.final_state, run.stats)
    }

    #[test]
    fn sparse_and_dense_newton_solves_agree_with_the_exact_solution() {
        // Diffusion's exact solution: two modes decaying at the discrete Laplacian's
        // eigenvalues.
        let n = 150;
        let exact = Diffusion { n }.exact(0.05);
        let peak = exact.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let (sparse, sparse_stats) = run(n, LinearSolver::Sparse);
        let (dense, dense_stats) = run(n, LinearSolver::Dense);
        for ((s, d), e) in sparse.iter().zip(&dense).zip(&exact) {
            assert!((s - e).abs() < 1e-6 * peak, "sparse {s} vs exact {e}");
            assert!((s - d).abs() < 1e-10 * peak, "sparse {s} vs dense {d}");
        }
        // The same steps: the linear solver changes how, not what, is solved.
        assert_eq!(sparse_stats.steps, dense_stats.steps);
        assert_eq!(sparse_stats.factorizations, dense_stats.factorizations);
    }
}
