//! The general-purpose blocks of `ae::components::blocks`: every block's generated
//! Jacobian against central differences in every mode of its switches, and each block
//! in a small model against its closed form or its difference equation, evaluated by
//! hand here.

use ae::component;
use ae::components::blocks::{
    Constant, Differentiator, DigitalPid, Gain, Integrator, Lag, Limiter, Pulse, SampleHold,
    ScalarToVector, Step, Summer, Switch, TustinIntegrator, VectorSummer, Washout,
};
use ae::runtime::check::component_jacobian;
use ae::runtime::{Component, Method, SimOptions};

const JACOBIAN_TOLERANCE: f64 = 1e-7;

fn with<C: Component + Default>(set: &[(&str, f64)]) -> C {
    let mut c = C::default();
    for (name, value) in set {
        c.set_parameter(name, &[*value]).unwrap();
    }
    c
}

fn assert_jacobian<C: Component>(label: &str, c: &C, t: f64, x: &[f64], s: &[f64], u: &[f64]) {
    let check = component_jacobian(c, t, x, s, u);
    assert!(
        check.max_error < JACOBIAN_TOLERANCE,
        "{label}: max error {:e} at {}",
        check.max_error,
        check.worst
    );
}

fn options(t_stop: f64, dt_out: f64) -> SimOptions {
    SimOptions {
        t_stop,
        dt_out,
        method: Method::Gear,
        rtol: 1e-11,
        atol: 1e-12,
        ..SimOptions::default()
    }
}

#[test]
fn every_block_jacobian_matches_central_differences() {
    // Expected: the generated blocks equal central differences (check::component_jacobian)
    // at points in every mode: the limiter below, inside and above its bounds, the switch
    // passing either input, the step and pulse in each of their states.
    let gain: Gain = with(&[("k", -2.5)]);
    assert_jacobian("gain", &gain, 0.0, &[], &[], &[0.7]);
    let summer: Summer = with(&[("c1", 2.0), ("c2", -3.0), ("c3", 0.5)]);
    assert_jacobian("summer", &summer, 0.0, &[], &[], &[0.1, 0.2, 0.3]);
    let integrator: Integrator = with(&[("x0", 1.5)]);
    assert_jacobian("integrator", &integrator, 0.0, &[0.4], &[], &[-1.2]);
    let lag: Lag = with(&[("k", 2.0), ("tau", 0.3)]);
    assert_jacobian("lag", &lag, 0.0, &[0.4], &[], &[1.1]);
    let limiter: Limiter = with(&[("lo", -1.0), ("hi", 2.0)]);
    for u in [-3.0, 0.5, 4.0] {
        assert_jacobian(&format!("limiter u = {u}"), &limiter, 0.0, &[], &[], &[u]);
    }
    // The sampled blocks' last input is their interval tau (0.1 s here).
    let hold = SampleHold::default();
    assert_jacobian("sample hold", &hold, 0.0, &[], &[0.3], &[0.8, 0.1]);
    let washout: Washout = with(&[("a", 2.0)]);
    assert_jacobian("washout", &washout, 0.0, &[], &[0.3, -0.4], &[0.8, 0.1]);
    let tustin = TustinIntegrator::default();
    assert_jacobian("tustin", &tustin, 0.0, &[], &[0.3, -0.4], &[0.8, 0.1]);
    let pid: DigitalPid = with(&[("kp", 2.0), ("ki", 3.0), ("kd", 0.1)]);
    assert_jacobian("pid", &pid, 0.0, &[], &[0.3, -0.4, 0.2], &[0.8, 0.1]);
    let vsum: VectorSummer = with(&[("c1", 2.0), ("c2", -1.0), ("c3", 0.5)]);
    let u: Vec<f64> = (0..9).map(|k| 0.1 * k as f64 - 0.3).collect();
    assert_jacobian("vector summer", &vsum, 0.0, &[], &[], &u);
    let constant: Constant = with(&[("c", 0.25)]);
    assert_jacobian("constant", &constant, 0.0, &[], &[], &[]);
    let step: Step = with(&[("t0", 0.5), ("a", 3.0)]);
    for on in [0.0, 1.0] {
        assert_jacobian(&format!("step on = {on}"), &step, 0.7, &[], &[on], &[]);
    }
    let pulse: Pulse = with(&[("t0", 0.5), ("width", 1.0)]);
    for sw in [0.0, 1.0, 2.0] {
        assert_jacobian(&format!("pulse sw = {sw}"), &pulse, 1.0, &[], &[sw], &[]);
    }
    let switch: Switch = with(&[("threshold", 0.5)]);
    for (up, c) in [(0.0, 0.2), (1.0, 0.9)] {
        assert_jacobian(
            &format!("switch up = {up}"),
            &switch,
            0.0,
            &[],
            &[up],
            &[1.5, c, -2.5],
        );
    }
    let differentiator: Differentiator = with(&[("tau", 0.05)]);
    assert_jacobian("differentiator", &differentiator, 0.0, &[0.2], &[], &[0.9]);
    assert_jacobian(
        "vector",
        &ScalarToVector::default(),
        0.0,
        &[],
        &[],
        &[0.1, -0.2, 0.3],
    );
    // The entries that are not zero, so the check above is not vacuous: the limiter
    // passes u only inside its bounds (dy/du = 1, one entry) and is constant outside.
    assert_eq!(
        component_jacobian(&limiter, 0.0, &[], &[], &[0.5]).entries,
        1
    );
    assert_eq!(
        component_jacobian(&limiter, 0.0, &[], &[], &[4.0]).entries,
        0
    );
}

component! {
    /// u = sin(w t), exact at any time.
    pub struct Sine {
        parameters {
            /// Frequency
            w: f64 [rad/s] = 3.0,
        }
        outputs {
            /// The signal
            u: f64 [-],
        }
        equations {
            u = sin(w * t);
        }
    }
}

ae::model! {
    struct Statics { src: Sine, gain: Gain, sum: Summer, lim: Limiter, vec: ScalarToVector }
    connect {
        src.u => gain.u;
        src.u => sum.u1;
        gain.y => sum.u2;
        src.u => lim.u;
        src.u => vec.u1;
        gain.y => vec.u2;
        lim.y => vec.u3;
    }
}

#[test]
fn static_blocks_compute_their_equations_at_every_output() {
    // Expected: with u = sin(3 t), gain y = -2 u, summer 1 u + 0.5 (-2 u) + 4 * 0.25,
    // limiter clamp(u, -0.5, 0.8), vector [u, -2 u, clamp]: evaluated here, to 1e-15.
    let mut model = Statics::default().build().unwrap();
    model.set_parameter("gain", "k", &[-2.0]).unwrap();
    model.set_parameter("sum", "c2", &[0.5]).unwrap();
    model.set_parameter("sum", "c3", &[4.0]).unwrap();
    model.set_input("sum.u3", &[0.25]).unwrap();
    model.set_parameter("lim", "lo", &[-0.5]).unwrap();
    model.set_parameter("lim", "hi", &[0.8]).unwrap();
    let signals = [
        "gain.y", "sum.y", "lim.y", "vec.y(1)", "vec.y(2)", "vec.y(3)",
    ];
    let run = model.simulate(&options(2.0, 0.01), &signals).unwrap();
    assert_eq!(run.history.len(), 201);
    let (mut below, mut above) = (0, 0);
    for (&t, row) in run.history.time.iter().zip(&run.history.rows) {
        let u = (3.0 * t).sin();
        let clamped = u.clamp(-0.5, 0.8);
        below += usize::from(u < -0.5);
        above += usize::from(u > 0.8);
        let expected = [
            -2.0 * u,
            u + 0.5 * (-2.0 * u) + 1.0,
            clamped,
            u,
            -2.0 * u,
            clamped,
        ];
        for (k, (&got, want)) in row.iter().zip(expected).enumerate() {
            assert!(
                (got - want).abs() < 1e-15,
                "{} at t = {t}: {got} vs {want}",
                signals[k]
            );
        }
    }
    assert!(
        below > 10 && above > 10,
        "both bounds reached: {below}, {above}"
    );
}

ae::model! {
    struct Integrated { integ: Integrator, diff: Differentiator }
    connect { integ.y => diff.u; }
}

#[test]
fn an_integrator_of_a_constant_is_a_ramp_and_its_pseudo_derivative_a_lag() {
    // Expected (analytic): u = 2, x0 = 1.5 gives y = 1.5 + 2 t; the pseudo-derivative
    // of that ramp from x(0) = 0: x' = (1.5 + 2 t - x)/tau gives
    // y = (u - x)/tau = 2 + (1.5/tau - 2) e^(-t/tau), tau = 0.2.
    let mut model = Integrated::default().build().unwrap();
    model.set_parameter("integ", "x0", &[1.5]).unwrap();
    model.set_input("integ.u", &[2.0]).unwrap();
    model.set_parameter("diff", "tau", &[0.2]).unwrap();
    let run = model
        .simulate(&options(2.0, 0.05), &["integ.y", "diff.y"])
        .unwrap();
    for (&t, row) in run.history.time.iter().zip(&run.history.rows) {
        let ramp = 1.5 + 2.0 * t;
        let rate = 2.0 + (1.5 / 0.2 - 2.0) * (-t / 0.2).exp();
        assert!(
            (row[0] - ramp).abs() < 1e-9,
            "ramp at t = {t}: {} vs {ramp}",
            row[0]
        );
        assert!(
            (row[1] - rate).abs() < 1e-6,
            "rate at t = {t}: {} vs {rate}",
            row[1]
        );
    }
}

ae::model! {
    struct StepLag { step: Step, lag: Lag }
    connect { step.y => lag.u; }
}

#[test]
fn a_lag_follows_its_step_response_from_the_located_edge() {
    // Expected (analytic): a step of 1.5 at t0 = 0.3 into k = 2, tau = 0.5:
    // y = 0 before t0, y = 3 (1 - e^(-(t - t0)/tau)) after; the step's one event at t0.
    let mut model = StepLag::default().build().unwrap();
    model.set_parameter("step", "t0", &[0.3]).unwrap();
    model.set_parameter("step", "a", &[1.5]).unwrap();
    model.set_parameter("lag", "k", &[2.0]).unwrap();
    model.set_parameter("lag", "tau", &[0.5]).unwrap();
    let run = model
        .simulate(&options(3.0, 0.01), &["step.y", "lag.y"])
        .unwrap();
    let times: Vec<f64> = run.events.iter().map(|e| e.t).collect();
    assert_eq!(times.len(), 1, "{times:?}");
    assert!((times[0] - 0.3).abs() < 1e-12, "edge at {}", times[0]);
    for (&t, row) in run.history.time.iter().zip(&run.history.rows) {
        let (step, lag) = if t < 0.3 {
            (0.0, 0.0)
        } else {
            (1.5, 3.0 * (1.0 - (-(t - 0.3) / 0.5).exp()))
        };
        if (t - 0.3).abs() > 1e-9 {
            assert_eq!(row[0], step, "step at t = {t}");
        }
        assert!(
            (row[1] - lag).abs() < 1e-6,
            "lag at t = {t}: {} vs {lag}",
            row[1]
        );
    }
}

ae::model! {
    struct Pulsed { pulse: Pulse }
    connect {}
}

#[test]
fn a_pulse_has_its_edges_at_t0_and_t0_plus_width() {
    // Expected: a = 3 from t0 = 0.25 to t0 + width = 0.75, zero elsewhere; two events,
    // located at exactly those times (to 1e-12).
    let mut model = Pulsed::default().build().unwrap();
    model.set_parameter("pulse", "t0", &[0.25]).unwrap();
    model.set_parameter("pulse", "width", &[0.5]).unwrap();
    model.set_parameter("pulse", "a", &[3.0]).unwrap();
    let run = model.simulate(&options(1.5, 0.01), &["pulse.y"]).unwrap();
    let times: Vec<f64> = run.events.iter().map(|e| e.t).collect();
    assert_eq!(times.len(), 2, "{times:?}");
    assert!(
        (times[0] - 0.25).abs() < 1e-12,
        "rising edge at {}",
        times[0]
    );
    assert!(
        (times[1] - 0.75).abs() < 1e-12,
        "falling edge at {}",
        times[1]
    );
    for (&t, row) in run.history.time.iter().zip(&run.history.rows) {
        if (t - 0.25).abs() < 1e-9 || (t - 0.75).abs() < 1e-9 {
            continue;
        }
        let expected = if t > 0.25 && t < 0.75 { 3.0 } else { 0.0 };
        assert_eq!(row[0], expected, "t = {t}");
    }
}

ae::model! {
    struct Switched { src: Sine, sel: Switch }
    connect { src.u => sel.c; }
}

#[test]
fn a_switch_changes_input_where_the_control_crosses_its_threshold() {
    // Expected (analytic): c = sin(2 t) reaches 0.5 rising at t = pi/12 and falling at
    // t = 5 pi/12 (and rising again at 13 pi/12 > t_stop 2); y = u1 = 1 between them,
    // u2 = -1 elsewhere.
    let mut model = Switched::default().build().unwrap();
    model.set_parameter("src", "w", &[2.0]).unwrap();
    model.set_parameter("sel", "threshold", &[0.5]).unwrap();
    model.set_input("sel.u1", &[1.0]).unwrap();
    model.set_input("sel.u2", &[-1.0]).unwrap();
    let run = model.simulate(&options(2.0, 0.01), &["sel.y"]).unwrap();
    let pi = std::f64::consts::PI;
    let times: Vec<f64> = run.events.iter().map(|e| e.t).collect();
    assert_eq!(times.len(), 2, "{times:?}");
    assert!(
        (times[0] - pi / 12.0).abs() < 1e-10,
        "to u1 at {}",
        times[0]
    );
    assert!(
        (times[1] - 5.0 * pi / 12.0).abs() < 1e-10,
        "to u2 at {}",
        times[1]
    );
    for (&t, row) in run.history.time.iter().zip(&run.history.rows) {
        let expected = if t > pi / 12.0 && t < 5.0 * pi / 12.0 {
            1.0
        } else {
            -1.0
        };
        assert_eq!(row[0], expected, "t = {t}");
    }
}

#[test]
fn a_switch_whose_control_starts_above_the_threshold_passes_u1_at_once() {
    // Expected: the control is the constant 0.9 >= 0.5, so the rising crossing fires at
    // the start instant (no past) and u1 = 1 is passed from t = 0; one event, at 0.
    ae::model! {
        struct HighControl { sel: Switch }
        connect {}
    }
    let mut model = HighControl::default().build().unwrap();
    model.set_parameter("sel", "threshold", &[0.5]).unwrap();
    model.set_input("sel.c", &[0.9]).unwrap();
    model.set_input("sel.u1", &[1.0]).unwrap();
    model.set_input("sel.u2", &[-1.0]).unwrap();
    let run = model.simulate(&options(0.5, 0.1), &["sel.y"]).unwrap();
    assert!(run.history.rows.iter().all(|row| row[0] == 1.0));
    let times: Vec<f64> = run.events.iter().map(|e| e.t).collect();
    assert_eq!(times, [0.0]);
}

ae::model! {
    struct Digital {
        src: Sine,
        hold: SampleHold,
        wash: Washout,
        tustin: TustinIntegrator,
        pid: DigitalPid,
        p: DigitalPid,
    }
    connect {
        src.u => hold.u;
        src.u => wash.u;
        src.u => tustin.u;
        src.u => pid.u;
        src.u => p.u;
    }
}

#[test]
fn sampled_blocks_match_their_difference_equations_at_every_sample() {
    // Expected: the difference equations iterated by hand with u[k] = sin(3 k tau),
    // tau = 0.05 (each block's default). The output recorded at t_k = k tau is the value
    // the sample at t_k leaves (y[k]):
    //   hold    y[k] = u[k]
    //   washout y[k] = e^(-a tau) y[k-1] + u[k] - u[k-1], a = 2
    //   tustin  y[k] = y[k-1] + tau/2 (u[k] + u[k-1]), y[-1] = 0.4
    //   pid     i[k] = i[k-1] + ki tau/2 (u[k] + u[k-1]),
    //           y[k] = kp u[k] + i[k] + kd (u[k] - u[k-1])/tau, kp 2, ki 3, kd 0.1
    //   p       (ki = kd = 0) y[k] = 1.5 u[k]
    // with u[-1] = i[-1] = y[-1] = 0 unless given.
    let tau: f64 = 0.05;
    let mut model = Digital::default().build().unwrap();
    model.set_parameter("wash", "a", &[2.0]).unwrap();
    model.set_parameter("tustin", "y0", &[0.4]).unwrap();
    model.set_parameter("pid", "kp", &[2.0]).unwrap();
    model.set_parameter("pid", "ki", &[3.0]).unwrap();
    model.set_parameter("pid", "kd", &[0.1]).unwrap();
    model.set_parameter("p", "kp", &[1.5]).unwrap();
    let signals = ["hold.y", "wash.y", "tustin.y", "pid.y", "p.y"];
    let run = model.simulate(&options(2.0, tau), &signals).unwrap();
    assert_eq!(run.history.len(), 41);
    assert_eq!(run.stats.samples, 41);
    let decay = (-2.0 * tau).exp();
    let (mut up, mut wash, mut tustin, mut integral) = (0.0, 0.0, 0.4, 0.0);
    for (k, (&t, row)) in run.history.time.iter().zip(&run.history.rows).enumerate() {
        let u = (3.0 * k as f64 * tau).sin();
        wash = decay * wash + u - up;
        tustin += tau / 2.0 * (u + up);
        integral += 3.0 * tau / 2.0 * (u + up);
        let pid = 2.0 * u + integral + 0.1 * (u - up) / tau;
        up = u;
        let expected = [u, wash, tustin, pid, 1.5 * u];
        for (j, (&got, want)) in row.iter().zip(expected).enumerate() {
            assert!(
                (got - want).abs() < 1e-12,
                "{} sample {k} at t = {t}: {got} vs {want}",
                signals[j]
            );
        }
    }
}

#[test]
fn parameter_ranges_the_physics_implies_are_checked() {
    // Expected: a time constant, sample interval or pulse width of zero or less, and a
    // negative washout break frequency, are refused; the limits themselves are accepted.
    assert!(Lag::default().set_parameter("tau", &[0.0]).is_err());
    assert!(Differentiator::default()
        .set_parameter("tau", &[-0.1])
        .is_err());
    assert!(Washout::default().set_parameter("a", &[-1.0]).is_err());
    assert!(Washout::default().set_parameter("a", &[0.0]).is_ok());
    assert!(Pulse::default().set_parameter("width", &[0.0]).is_err());
    assert!(Lag::default().set_parameter("tau", &[1e-6]).is_ok());
}

ae::model! {
    struct Clocked {
        src: Sine,
        t05: Constant,
        hold: SampleHold,
        wash: Washout,
        pid: DigitalPid,
    }
    connect {
        src.u => hold.u;
        src.u => wash.u;
        src.u => pid.u;
        t05.y => hold.tau;
        t05.y => wash.tau;
        t05.y => pid.tau;
    }
}

#[test]
fn one_constant_sets_the_interval_of_every_sampled_block() {
    // Expected: with the clock's c = 0.1 s every block samples at t = 0, 0.1, .., 2
    // (21 instants, the sample counter counts instants); the hold's output at each is
    // u[k] = sin(3 k 0.1) (its difference equation). An interval of 0 is refused at
    // the start, naming a block it drives.
    let mut model = Clocked::default().build().unwrap();
    model.set_parameter("t05", "c", &[0.1]).unwrap();
    let run = model.simulate(&options(2.0, 0.1), &["hold.y"]).unwrap();
    assert_eq!(run.stats.samples, 21);
    for (k, row) in run.history.rows.iter().enumerate() {
        let u = (3.0 * k as f64 * 0.1).sin();
        assert!((row[0] - u).abs() < 1e-12, "sample {k}: {} vs {u}", row[0]);
    }
    model.set_parameter("t05", "c", &[0.0]).unwrap();
    let error = model.simulate(&options(2.0, 0.1), &["hold.y"]).unwrap_err();
    assert!(error.to_string().contains("hold"), "{error}");
}

#[test]
fn a_vector_summer_weighs_each_element() {
    // Expected (by hand): 2 (1, 2, 3) - (0.5, -1, 4) + 0.5 (2, 2, 2) = (2.5, 6, 3).
    let vsum: VectorSummer = with(&[("c1", 2.0), ("c2", -1.0), ("c3", 0.5)]);
    let u = [1.0, 2.0, 3.0, 0.5, -1.0, 4.0, 2.0, 2.0, 2.0];
    let mut y = [0.0; 3];
    ae::runtime::Component::outputs(&vsum, 0.0, &[], &[], &u, &mut y);
    assert_eq!(y, [2.5, 6.0, 3.0]);
}
