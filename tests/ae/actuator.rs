//! CS (rigid control surface) and HY (hydraulic actuator): their generated Jacobians in
//! every mode, the HY data sheet's test model against the characteristic polynomial of
//! its linear loop (roots computed here), the steady moment the data sheet quotes, the
//! moment-limit case, the surface orientation worked out by hand, and the example's
//! JSON report.
//!
//! Data (the HY data sheet's test model): S = 10 m^2, IHH = 75 kg m^2, CPS = 0.5 m,
//! CDS = 1, QBR = 8474 Pa, UVW = (236, 0, 0) m/s; KH = 80,000, KF = -1, KP = 1.3,
//! KR = 0.045, KI = 15; a 0.1 rad step command; MMX = 6,000 N m for the limit case.

use ae::components::{ControlSurface, HydraulicActuator, Pulse, Summer};
use ae::demos::hy_test::{self, HyTestError, LIMIT_MMX, STEP};
use ae::runtime::check::{component_jacobian, jacobian_values};
use ae::runtime::{Component, Method, SimOptions};
use std::f64::consts::FRAC_PI_2;

const JACOBIAN_TOLERANCE: f64 = 1e-7;
/// QBR S CDS CPS, N m per rad: the slope of the restoring hinge moment at d = 0.
const AERO_STIFFNESS: f64 = 8474.0 * 10.0 * 1.0 * 0.5;

fn with<C: Component + Default>(set: &[(&str, &[f64])]) -> C {
    let mut c = C::default();
    for (name, value) in set {
        c.set_parameter(name, value).unwrap();
    }
    c
}

fn assert_jacobian<C: Component>(label: &str, c: &C, x: &[f64], s: &[f64], u: &[f64]) -> usize {
    let check = component_jacobian(c, 0.0, x, s, u);
    assert!(
        check.max_error < JACOBIAN_TOLERANCE,
        "{label}: max error {:e} at {}",
        check.max_error,
        check.worst
    );
    check.entries
}

/// CS's outputs `[d, dd, mae]` and derivatives `[d', dd']` at deflection `d`, rate
/// `dd`, actuator moment `m`, body velocity `uvw`, QBR 8474.
fn surface(cs: &ControlSurface, d: f64, dd: f64, m: f64, uvw: [f64; 3]) -> ([f64; 3], [f64; 2]) {
    let (x, u) = ([d, dd], [m, uvw[0], uvw[1], uvw[2], 8474.0]);
    let (mut y, mut f) = ([0.0; 3], [0.0; 2]);
    cs.outputs(0.0, &x, &[], &u, &mut y);
    cs.derivatives(0.0, &x, &[], &u, &mut f);
    (y, f)
}

#[test]
fn actuator_and_surface_jacobians_match_central_differences_in_every_mode() {
    // Expected: the generated blocks equal central differences
    // (check::component_jacobian): CS at a skewed orientation, a non-zero deflection and
    // rate and a velocity with all three components; HY within the limit (mlm = 0) and
    // on either limit (mlm = +1, -1), where the moment no longer depends on the inputs.
    let cs: ControlSurface = with(&[("eul", &[0.3, -0.2, 0.4]), ("cps", &[0.6])]);
    let entries = assert_jacobian(
        "CS",
        &cs,
        &[0.05, 0.7],
        &[],
        &[120.0, 236.0, 5.0, -8.0, 8474.0],
    );
    assert!(entries >= 8, "CS compared {entries} entries");
    let aileron: ControlSurface = with(&[("eul", &[0.0, 0.0, FRAC_PI_2])]);
    assert_jacobian(
        "CS aileron",
        &aileron,
        &[-0.1, 0.2],
        &[],
        &[-50.0, 230.0, 3.0, 12.0, 9000.0],
    );
    let hy: HydraulicActuator = with(&[("mmx", &[6000.0])]);
    let (x, u) = ([0.004], [0.03, 0.8, 0.1]);
    let mut counts = Vec::new();
    for mlm in [0.0, 1.0, -1.0] {
        counts.push(assert_jacobian(
            &format!("HY mlm = {mlm}"),
            &hy,
            &x,
            &[mlm],
            &u,
        ));
    }
    // Not vacuous: within the limit M depends on d, dd, dc and INE, on a limit on none.
    let [dfdx, dfdu, dydx, dydu] = jacobian_values(&hy, 0.0, &x, &[0.0], &u);
    let m_row = |pattern: &[(u32, u32)], values: &[f64]| -> Vec<f64> {
        pattern
            .iter()
            .zip(values)
            .filter(|((i, _), _)| *i == 0)
            .map(|(_, &v)| v)
            .collect()
    };
    let meta = HydraulicActuator::META;
    // dM/dINE = KH KI; dM/d(d, dd, dc) = KH (KP KF, KR KF, KP).
    assert_eq!(m_row(meta.dydx, &dydx), [80_000.0 * 15.0]);
    let expected = [-80_000.0 * 1.3, -80_000.0 * 0.045, 80_000.0 * 1.3];
    for (got, want) in m_row(meta.dydu, &dydu).iter().zip(expected) {
        assert!((got - want).abs() <= 1e-9 * want.abs(), "{got} vs {want}");
    }
    // INE' = DC + KF D.
    assert_eq!(dfdx.len(), 0);
    assert_eq!(dfdu, [-1.0, 1.0]);
    let [_, _, dydx_on, dydu_on] = jacobian_values(&hy, 0.0, &x, &[1.0], &u);
    assert!(m_row(meta.dydx, &dydx_on).iter().all(|&v| v == 0.0));
    assert!(m_row(meta.dydu, &dydu_on).iter().all(|&v| v == 0.0));
}

/// The roots of `a s^3 + b s^2 + c s + d` with one real root and a complex pair:
/// Newton's method for the real root, then the quadratic left by synthetic division.
fn cubic_roots(a: f64, b: f64, c: f64, d: f64) -> (f64, (f64, f64)) {
    let p = |s: f64| ((a * s + b) * s + c) * s + d;
    let dp = |s: f64| (3.0 * a * s + 2.0 * b) * s + c;
    let mut s = 0.0;
    for _ in 0..100 {
        let step = p(s) / dp(s);
        s -= step;
        if step.abs() <= 1e-15 * s.abs() {
            break;
        }
    }
    // a s^3 + b s^2 + c s + d = (s - r)(a s^2 + q1 s + q0)
    let (q1, q0) = (b + a * s, c + (b + a * s) * s);
    let discriminant = q1 * q1 - 4.0 * a * q0;
    assert!(discriminant < 0.0, "a complex pair expected");
    (s, (-q1 / (2.0 * a), (-discriminant).sqrt() / (2.0 * a)))
}

ae::model! {
    struct Loop { hy: HydraulicActuator, cs: ControlSurface }
    connect { cs => hy; hy => cs; }
}

#[test]
fn actuator_loop_eigenvalues_are_the_roots_of_its_characteristic_polynomial() {
    // Expected: HY + CS linearised at d = 0 has the characteristic polynomial
    // IHH s^3 + KH KR s^2 + (KH KP + QBR S CDS CPS) s + KH KI (HY's law with the aero
    // moment -QBR S CDS CPS d), i.e. 75 s^3 + 3600 s^2 + 146,370 s + 1,200,000, whose
    // roots are found here by Newton and the quadratic formula: -10.2206 and
    // -18.8897 +- 34.7657 i (39.566 rad/s, damping 0.4774). The model's eigenvalues (its
    // exact Jacobian) agree to 1e-9 relative. The data sheet's criteria are met roughly:
    // "real pole time constant about 0.1 s" (0.098 s), "crossover about 5 Hz" (the pair
    // at 6.3 Hz), "damping greater than 0.5" (0.477).
    let mut model = Loop::default().build().unwrap();
    model.set_input("cs.uvw", &hy_test::UVW).unwrap();
    model.set_input("cs.qbr", &[hy_test::QBR]).unwrap();
    let x0 = model.initial_state().to_vec();
    let linear = model.linearize(0.0, &x0, &["hy.dc"], &["cs.d"]).unwrap();
    assert_eq!(linear.n_states(), 3);
    let (kh, kp, kr, ki, ihh) = (80_000.0, 1.3, 0.045, 15.0, 75.0);
    let (real, (re, im)) = cubic_roots(ihh, kh * kr, kh * kp + AERO_STIFFNESS, kh * ki);
    let mut eigenvalues = linear.eigenvalues();
    eigenvalues.sort_by(|a, b| a.im.total_cmp(&b.im));
    let expected = [(re, -im), (real, 0.0), (re, im)];
    for (got, (want_re, want_im)) in eigenvalues.iter().zip(expected) {
        let size = want_re.hypot(want_im);
        let error = (got.re - want_re).hypot(got.im - want_im);
        assert!(
            error <= 1e-9 * size,
            "eigenvalue {got} vs {want_re} + {want_im} i"
        );
    }
    // The figures quoted above, to the digits given.
    assert!((real + 10.2206).abs() < 1e-4, "real pole {real}");
    let omega = re.hypot(im);
    assert!((omega - 39.566).abs() < 1e-3, "natural frequency {omega}");
    assert!(
        (-re / omega - 0.4774).abs() < 1e-4,
        "damping {}",
        -re / omega
    );
    // Unit DC gain from the command to the deflection (integral action): D(0) = 1, as
    // the closed loop's constant terms are both KH KI.
    let b = &linear.b;
    let gain = -(linear.c.clone() * linear.a.clone().try_inverse().unwrap() * b)[(0, 0)];
    assert!((gain - 1.0).abs() < 1e-12, "DC gain {gain}");
}

#[test]
fn actuator_test_model_settles_at_the_data_sheet_steady_moment() {
    // Expected: integral action brings D to the 0.1 rad command (1e-6 by 3 s: the slowest
    // pole, -10.2/s, has decayed by e^-30). The aero hinge moment is then
    // MAE = -QBR S CDS CPS sin(0.1) = -4229.94 N m (CS's law at Vcs = -236 sin 0.1), to
    // 1e-4, and within 5 % of the data sheet's "steady state moment required is about
    // -4200 N m"; the actuator holds it, M = -MAE (1e-6 relative).
    let case = hy_test::simulate("unlimited", None, hy_test::T_STOP).unwrap();
    assert!(
        (case.final_deflection - STEP).abs() < 1e-6,
        "D = {}",
        case.final_deflection
    );
    let closed_form = -AERO_STIFFNESS * STEP.sin();
    assert!(
        (case.hinge_moment - closed_form).abs() <= 1e-4 * closed_form.abs(),
        "MAE {} vs {closed_form}",
        case.hinge_moment
    );
    assert!(
        (case.hinge_moment + 4200.0).abs() <= 0.05 * 4200.0,
        "MAE {} vs the guide's -4200",
        case.hinge_moment
    );
    assert!(
        (case.actuator_moment + case.hinge_moment).abs() <= 1e-6 * closed_form.abs(),
        "M {} vs -MAE {}",
        case.actuator_moment,
        -case.hinge_moment
    );
    // No limit: the moment limit switch never fired, and the peak moment is the first,
    // KH KP 0.1 = 10,400 N m, at t = 0 (the rate feedback lowers it at once).
    assert!(case.limit_intervals.is_empty());
    assert!((case.peak_moment - 10_400.0).abs() <= 1e-9 * 10_400.0);
}

#[test]
fn actuator_moment_limit_holds_the_moment_at_mmx_while_the_indicator_is_set() {
    // Expected: with MMX = 6000 N m the command at t = 0+ is KH KP 0.1 = 10,400 N m
    // > 6000 (d = dd = INE = 0 after the step), so the limit is entered at the start
    // instant (t = 0 exactly) with MLM = +1; while MLM != 0, M = MLM MMX = +-6000
    // (1e-9) at every output, and |M_cmd| >= MMX; while MLM = 0, M = M_cmd with
    // |M_cmd| <= MMX. The rate feedback brings M_cmd back under MMX within 0.1 s, the
    // limit is left, and the run still settles at D = 0.1 (1e-6).
    let t_stop = hy_test::T_STOP;
    let case = hy_test::simulate("limit case", Some(LIMIT_MMX), t_stop).unwrap();
    let h = &case.history;
    let col = |name: &str| h.column(name).unwrap();
    let (m, lim, mcmd) = (col("hy.m"), col("hy.lim"), col("hy.mcmd"));
    assert!(
        (mcmd[0] - 10_400.0).abs() <= 1e-9 * 10_400.0,
        "M_cmd(0) {}",
        mcmd[0]
    );
    assert_eq!(lim[0], 1.0);
    let (mut on, mut off) = (0, 0);
    for (k, &t) in h.time.iter().enumerate() {
        if lim[k] != 0.0 {
            on += 1;
            assert!(lim[k] == 1.0 || lim[k] == -1.0, "MLM {} at t = {t}", lim[k]);
            assert!(
                (m[k] - lim[k] * LIMIT_MMX).abs() <= 1e-9 * LIMIT_MMX,
                "M {} at t = {t}",
                m[k]
            );
            assert!(
                lim[k] * mcmd[k] >= LIMIT_MMX * (1.0 - 1e-9),
                "M_cmd {}",
                mcmd[k]
            );
        } else {
            off += 1;
            assert_eq!(m[k], mcmd[k], "t = {t}");
            assert!(
                mcmd[k].abs() <= LIMIT_MMX * (1.0 + 1e-9),
                "M_cmd {}",
                mcmd[k]
            );
        }
        // The sample lies on the limit exactly when it is inside one of the intervals.
        let inside = case
            .limit_intervals
            .iter()
            .any(|&(a, b)| t >= a && b.is_none_or(|b| t < b));
        assert_eq!(inside, lim[k] != 0.0, "t = {t}");
    }
    assert!(on >= 3 && off > on, "{on} samples on the limit, {off} off");
    let (entered, left) = case.limit_intervals[0];
    assert_eq!(entered, 0.0);
    let left = left.expect("the limit is left");
    assert!(left > 0.0 && left < 0.1, "left at {left}");
    assert!(case.time_on_limit > 0.0 && case.time_on_limit < 0.1);
    assert!((case.peak_moment - LIMIT_MMX).abs() <= 1e-9 * LIMIT_MMX);
    assert!(
        (case.final_deflection - STEP).abs() < 1e-6,
        "D = {}",
        case.final_deflection
    );
}

ae::component! {
    /// u = sin(w t), exact at any time.
    struct Sine {
        parameters {
            /// Frequency
            w: f64 [rad/s] = 2.0,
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
    struct Swept { src: Sine, hy: HydraulicActuator }
    connect { src.u => hy.dc; }
}

ae::model! {
    struct Jumped { pulse: Pulse, sum: Summer, hy: HydraulicActuator }
    connect { pulse.y => sum.u1; sum.y => hy.dc; }
}

/// HY as a pure limiter of its command: M_cmd = DC (KH = KP = 1, KF = KR = KI = 0).
fn as_limiter<C: ae::runtime::Part>(model: &mut ae::runtime::Model<C>, mmx: f64) {
    for (name, value) in [
        ("kh", 1.0),
        ("kp", 1.0),
        ("kf", 0.0),
        ("kr", 0.0),
        ("ki", 0.0),
    ] {
        model.set_parameter("hy", name, &[value]).unwrap();
    }
    model.set_parameter("hy", "mmx", &[mmx]).unwrap();
}

fn limiter_options(t_stop: f64) -> SimOptions {
    SimOptions {
        t_stop,
        dt_out: 0.01,
        method: Method::Gear,
        rtol: 1e-11,
        atol: 1e-12,
        h_max: Some(0.05),
        ..SimOptions::default()
    }
}

#[test]
fn actuator_limit_is_entered_and_left_on_both_sides_and_jumps_between_limits() {
    // Expected (analytic): with M_cmd = DC = sin(2 t) and MMX = 0.5, M = clamp(sin 2t,
    // -0.5, 0.5): the limit switch fires where sin(2 t) = +-0.5, at t = pi/12 (onto +MMX),
    // 5 pi/12 (off), 7 pi/12 (onto -MMX), 11 pi/12 (off), 13 pi/12 (onto +MMX) before
    // t = 4, located to 1e-10; every re-entry is caught, nothing chatters. Then a
    // command that jumps across both limits at once, DC = 1 - 2 pulse (1, then -1 on
    // [0.5, 1.5), then 1), moves the switch straight from +1 to -1 and back at the
    // jumps, so M = 0.5, -0.5, 0.5; the switch fires at t = 0 (start instant, |DC| = 1
    // >= MMX), 0.5 and 1.5.
    let pi = std::f64::consts::PI;
    let mut model = Swept::default().build().unwrap();
    as_limiter(&mut model, 0.5);
    let run = model
        .simulate(&limiter_options(4.0), &["hy.m", "hy.lim"])
        .unwrap();
    let times: Vec<f64> = run.events.iter().map(|e| e.t).collect();
    let expected = [1.0, 5.0, 7.0, 11.0, 13.0].map(|k| k * pi / 12.0);
    assert_eq!(times.len(), expected.len(), "{times:?}");
    for (got, want) in times.iter().zip(expected) {
        assert!(
            (got - want).abs() < 1e-10,
            "event at {got}, expected {want}"
        );
    }
    for (&t, row) in run.history.time.iter().zip(&run.history.rows) {
        if expected.iter().any(|&e| (t - e).abs() < 1e-9) {
            continue;
        }
        let command = (2.0 * t).sin();
        let lim = if command > 0.5 {
            1.0
        } else if command < -0.5 {
            -1.0
        } else {
            0.0
        };
        assert_eq!(row[1], lim, "MLM at t = {t}");
        assert!(
            (row[0] - command.clamp(-0.5, 0.5)).abs() < 1e-12,
            "M at t = {t}"
        );
    }

    let mut model = Jumped::default().build().unwrap();
    as_limiter(&mut model, 0.5);
    model.set_parameter("pulse", "t0", &[0.5]).unwrap();
    model.set_parameter("pulse", "width", &[1.0]).unwrap();
    model.set_parameter("sum", "c1", &[-2.0]).unwrap();
    model.set_input("sum.u2", &[1.0]).unwrap();
    let run = model
        .simulate(&limiter_options(2.0), &["hy.m", "hy.lim"])
        .unwrap();
    let switch_times: Vec<f64> = run
        .events
        .iter()
        .filter(|e| model.switch_label(e.index) == "hy.mlm")
        .map(|e| e.t)
        .collect();
    assert_eq!(switch_times, [0.0, 0.5, 1.5]);
    for (&t, row) in run.history.time.iter().zip(&run.history.rows) {
        let lim = if (0.5..1.5).contains(&t) { -1.0 } else { 1.0 };
        assert_eq!((row[0], row[1]), (0.5 * lim, lim), "t = {t}");
    }
}

#[test]
fn actuator_surface_orientation_selects_the_velocity_component() {
    // Expected (by hand): T = Rx(eul3) Ry(eul2) Rz(eul1). For EUL = (0, 0, pi/2)
    // (aileron) Rx(pi/2) (u, v, w) = (u, w, -v): at d = 0, Vcs = w, so a body w of 10 m/s
    // gives MAE = QBR S CDS CPS 10 / |uvw| and a body v gives none (Vcs = v cos(pi/2),
    // 1e-16 of it). The default EUL (rudder) is the other way round. EUL = (0, 0, -pi/2)
    // (the other side) gives Vcs = -w. A yaw EUL(1) = 0.2 is a deflection of 0.2 about
    // the same axis: MAE(eul1 = 0.2, d = 0) = MAE(0, d = 0.2) = -K 236 sin 0.2 / 236,
    // and zero at d = -0.2.
    let k = AERO_STIFFNESS;
    let aileron: ControlSurface = with(&[("eul", &[0.0, 0.0, FRAC_PI_2])]);
    let other: ControlSurface = with(&[("eul", &[0.0, 0.0, -FRAC_PI_2])]);
    let rudder = ControlSurface::default();
    let speed = 236f64.hypot(10.0);
    let by_w = k * 10.0 / speed;
    let close = |got: f64, want: f64, what: &str| {
        assert!((got - want).abs() <= 1e-12 * k, "{what}: {got} vs {want}");
    };
    close(
        surface(&aileron, 0.0, 0.0, 0.0, [236.0, 0.0, 10.0]).0[2],
        by_w,
        "aileron, w",
    );
    close(
        surface(&aileron, 0.0, 0.0, 0.0, [236.0, 10.0, 0.0]).0[2],
        0.0,
        "aileron, v",
    );
    close(
        surface(&other, 0.0, 0.0, 0.0, [236.0, 0.0, 10.0]).0[2],
        -by_w,
        "other side, w",
    );
    close(
        surface(&rudder, 0.0, 0.0, 0.0, [236.0, 10.0, 0.0]).0[2],
        by_w,
        "rudder, v",
    );
    close(
        surface(&rudder, 0.0, 0.0, 0.0, [236.0, 0.0, 10.0]).0[2],
        0.0,
        "rudder, w",
    );
    // Restoring for either orientation: d > 0 in straight flight gives MAE < 0.
    let restoring = -k * 0.2f64.sin();
    close(
        surface(&rudder, 0.2, 0.0, 0.0, [236.0, 0.0, 0.0]).0[2],
        restoring,
        "rudder d",
    );
    close(
        surface(&aileron, 0.2, 0.0, 0.0, [236.0, 0.0, 0.0]).0[2],
        restoring,
        "aileron d",
    );
    let yawed: ControlSurface = with(&[("eul", &[0.2, 0.0, 0.0])]);
    close(
        surface(&yawed, 0.0, 0.0, 0.0, [236.0, 0.0, 0.0]).0[2],
        restoring,
        "yawed",
    );
    close(
        surface(&yawed, -0.2, 0.0, 0.0, [236.0, 0.0, 0.0]).0[2],
        0.0,
        "yawed back",
    );
    // The equations of motion: d' = dd, dd' = (M + MAE)/IHH; outputs d, dd.
    let (y, f) = surface(&rudder, 0.2, -1.5, 3000.0, [236.0, 0.0, 0.0]);
    assert_eq!([y[0], y[1]], [0.2, -1.5]);
    assert_eq!(f[0], -1.5);
    close(f[1] * 75.0, 3000.0 + restoring, "dd'");
    // No air: |uvw| = 0 gives no force (guarded, no NaN), in the Jacobian too.
    let (y, f) = surface(&rudder, 0.2, 0.0, 75.0, [0.0; 3]);
    assert_eq!((y[2], f[1]), (0.0, 1.0));
    let blocks = jacobian_values(
        &rudder,
        0.0,
        &[0.2, 0.0],
        &[],
        &[75.0, 0.0, 0.0, 0.0, 8474.0],
    );
    assert!(blocks.iter().flatten().all(|v| v.is_finite()), "{blocks:?}");
}

#[test]
fn actuator_example_json_holds_the_steady_and_peak_moments_and_both_cases() {
    // Expected: the example's run (hy_test::run, which its main calls) writes the CSV,
    // the SVG and a JSON with exactly the keys steady_moment_Nm (MAE, -4229.94 N m,
    // the closed form above, 1e-4), limit_case_peak_moment_Nm (6000, 1e-9), t and
    // signals, each signal as long as t, both cases' (unprefixed and `limited.`).
    let dir = std::env::temp_dir().join(format!("ae-actuator-json-{}", std::process::id()));
    let json = dir.join("report").join("hy_test.json");
    let mut messages = Vec::new();
    let (summary, paths) = hy_test::run(hy_test::T_STOP, &dir.join("out"), Some(&json), &mut |m| {
        messages.push(m.to_string())
    })
    .unwrap();
    assert_eq!(messages.len(), 2, "{messages:?}");
    assert!(paths.csv.is_file() && paths.plot.is_file());
    let text = std::fs::read_to_string(&json).unwrap();
    let value: serde_json::Value = serde_json::from_str(&text).unwrap();
    let object = value.as_object().unwrap();
    let mut keys: Vec<&str> = object.keys().map(String::as_str).collect();
    keys.sort_unstable();
    assert_eq!(
        keys,
        [
            "limit_case_peak_moment_Nm",
            "signals",
            "steady_moment_Nm",
            "t"
        ]
    );
    let steady = object["steady_moment_Nm"].as_f64().unwrap();
    let closed_form = -AERO_STIFFNESS * STEP.sin();
    assert!(
        (steady - closed_form).abs() <= 1e-4 * closed_form.abs(),
        "{steady}"
    );
    // serde_json reads back the shortest round-trip form to within an ulp.
    let same = |a: f64, b: f64| (a - b).abs() <= 4.0 * f64::EPSILON * a.abs();
    assert!(same(steady, summary.steady_moment));
    let peak = object["limit_case_peak_moment_Nm"].as_f64().unwrap();
    assert!((peak - LIMIT_MMX).abs() <= 1e-9 * LIMIT_MMX, "{peak}");
    let t = object["t"].as_array().unwrap();
    assert_eq!(t.len(), summary.step.history.len());
    assert_eq!(t.last().unwrap().as_f64(), Some(hy_test::T_STOP));
    let signals = object["signals"].as_object().unwrap();
    for name in hy_test::SIGNALS {
        for key in [name.to_string(), format!("limited.{name}")] {
            let values = signals[&key].as_array().unwrap();
            assert_eq!(values.len(), t.len(), "{key}");
        }
    }
    assert_eq!(signals.len(), 2 * hy_test::SIGNALS.len());
    let last = |key: &str| {
        signals[key]
            .as_array()
            .unwrap()
            .last()
            .unwrap()
            .as_f64()
            .unwrap()
    };
    assert!((last("cs.d") - STEP).abs() < 1e-6);
    assert!((last("limited.cs.d") - STEP).abs() < 1e-6);
    assert!(same(last("cs.mae"), steady));
    // The values round-trip: the JSON holds the simulated numbers exactly.
    let d = summary.limited.history.column("cs.d").unwrap();
    let from_json: Vec<f64> = signals["limited.cs.d"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    assert_eq!(from_json.len(), d.len());
    assert!(from_json.iter().zip(&d).all(|(&a, &b)| same(b, a)));
    std::fs::remove_dir_all(&dir).unwrap();

    // A run length that is not one is an error naming the option, not a panic.
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let error = hy_test::run(bad, &dir, None, &mut |_| {}).unwrap_err();
        assert!(matches!(error, HyTestError::BadStop { .. }), "{error}");
        assert!(error.to_string().starts_with("--t-stop"), "{error}");
    }
    assert!(!dir.exists(), "nothing written for a refused run");
}
