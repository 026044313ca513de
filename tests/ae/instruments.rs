//! AC (three-axis accelerometer) and RC (three-axis rate sensor) of
//! `ae::components::instruments` against the EASY5 AE Library User Guide's data sheets
//! and closed forms worked here:
//!
//! - the generated Jacobians against central differences in every limiting mode;
//! - the unlimited step response of `OME^2/(s^2 + 2 ZET OME s + OME^2)` (ZET = 0.707,
//!   OME = 10, the guide's example 3), its steady gain SCF and its eigenvalues
//!   `-ZET OME +- i OME sqrt(1 - ZET^2)`;
//! - the lever arm `w x (w x loc) + wd x loc` and the yaw-pitch-roll misalignment,
//!   against cross products and elementary rotations multiplied here;
//! - the limiting machine: its transition table one crossing at a time, then the
//!   output limit and the slew limit in simulations whose event times and held values
//!   come from the closed forms.

use ae::component;
use ae::components::{Accelerometer, RateSensor};
use ae::runtime::check::component_jacobian;
use ae::runtime::{Component, Method, Model, Part, SimOptions};

const JACOBIAN_TOLERANCE: f64 = 1e-7;

/// The sensor of the guide's example 3: OME = 10 rad/s, ZET = 0.707.
const OME: f64 = 10.0;
const ZET: f64 = 0.707;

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

fn with<C: Component + Default>(set: &[(&str, &[f64])]) -> C {
    let mut c = C::default();
    for (name, values) in set {
        c.set_parameter(name, values).unwrap();
    }
    c
}

fn set<C: Part>(model: &mut Model<C>, instance: &str, values: &[(&str, &[f64])]) {
    for (name, v) in values {
        model.set_parameter(instance, name, v).unwrap();
    }
}

// ---------------------------------------------------------------------------------
// Closed forms of `x'' + 2 ZET OME x' + OME^2 x = OME^2 f` from rest (underdamped).

struct SecondOrder {
    ome: f64,
    zet: f64,
    /// Decay rate `ZET OME`.
    sigma: f64,
    /// Damped frequency `OME sqrt(1 - ZET^2)`.
    wd: f64,
}

impl SecondOrder {
    fn new(ome: f64, zet: f64) -> Self {
        SecondOrder {
            ome,
            zet,
            sigma: zet * ome,
            wd: ome * (1.0 - zet * zet).sqrt(),
        }
    }

    /// Unit step response `1 - e^(-sigma t) (cos wd t + sigma/wd sin wd t)`.
    fn step(&self, t: f64) -> f64 {
        let (s, c) = (self.wd * t).sin_cos();
        1.0 - (-self.sigma * t).exp() * (c + self.sigma / self.wd * s)
    }

    /// Its rate, `OME^2/wd e^(-sigma t) sin wd t`.
    fn step_rate(&self, t: f64) -> f64 {
        self.ome * self.ome / self.wd * (-self.sigma * t).exp() * (self.wd * t).sin()
    }

    /// Its second derivative, `OME^2/wd e^(-sigma t) (wd cos wd t - sigma sin wd t)`.
    fn step_accel(&self, t: f64) -> f64 {
        let (s, c) = (self.wd * t).sin_cos();
        self.ome * self.ome / self.wd * (-self.sigma * t).exp() * (self.wd * c - self.sigma * s)
    }

    /// Unit ramp response `t - 2 ZET/OME + e^(-sigma t) (2 ZET/OME cos wd t +
    /// (2 ZET^2 - 1)/wd sin wd t)` (zero value and rate at 0, the integral of `step`).
    fn ramp(&self, t: f64) -> f64 {
        let (s, c) = (self.wd * t).sin_cos();
        let lag = 2.0 * self.zet / self.ome;
        t - lag
            + (-self.sigma * t).exp() * (lag * c + (2.0 * self.zet * self.zet - 1.0) / self.wd * s)
    }

    /// Free response of the error from `e(0) = e0`, `e'(0) = e1`:
    /// `e^(-sigma t) (e0 cos wd t + (e1 + sigma e0)/wd sin wd t)`.
    fn free(&self, t: f64, e0: f64, e1: f64) -> f64 {
        let (s, c) = (self.wd * t).sin_cos();
        (-self.sigma * t).exp() * (e0 * c + (e1 + self.sigma * e0) / self.wd * s)
    }

    /// Its rate, `e^(-sigma t) (e1 cos wd t - (sigma e1 + OME^2 e0)/wd sin wd t)`.
    fn free_rate(&self, t: f64, e0: f64, e1: f64) -> f64 {
        let (s, c) = (self.wd * t).sin_cos();
        (-self.sigma * t).exp()
            * (e1 * c - (self.sigma * e1 + self.ome * self.ome * e0) / self.wd * s)
    }
}

/// The root of `f` in `[lo, hi]` (`f(lo) < 0 <= f(hi)`), by bisection to the ulp.
fn bisect(f: impl Fn(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    assert!(
        f(lo) < 0.0 && f(hi) >= 0.0,
        "no sign change in [{lo}, {hi}]"
    );
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if f(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi
}

/// The first time on `[0, t_max]` at which `f` rises through 0 (scanned in 1e-3 s,
/// then bisected).
fn first_rise(f: impl Fn(f64) -> f64, t_max: f64) -> f64 {
    let mut t = 0.0;
    while t < t_max {
        let next = t + 1e-3;
        if f(t) < 0.0 && f(next) >= 0.0 {
            return bisect(&f, t, next);
        }
        t = next;
    }
    panic!("f does not rise through 0 before {t_max}");
}

// ---------------------------------------------------------------------------------
// Hand-made rotations and cross products, independent of the component's DCM.

type M3 = [[f64; 3]; 3];

fn mat_mul(a: &M3, b: &M3) -> M3 {
    let mut m = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            m[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    m
}

fn mat_vec(a: &M3, v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| (0..3).map(|k| a[i][k] * v[k]).sum())
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Frame rotations about x, y and z by `a` (vector components in the rotated frame).
fn rx(a: f64) -> M3 {
    let (s, c) = a.sin_cos();
    [[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]]
}

fn ry(a: f64) -> M3 {
    let (s, c) = a.sin_cos();
    [[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]]
}

fn rz(a: f64) -> M3 {
    let (s, c) = a.sin_cos();
    [[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]]
}

/// Body to sensor: yaw `e[0]` about z, then pitch `e[1]` about y, then roll `e[2]`
/// about x: `Rx(e2) Ry(e1) Rz(e0)`.
fn body_to_sensor(e: [f64; 3]) -> M3 {
    mat_mul(&rx(e[2]), &mat_mul(&ry(e[1]), &rz(e[0])))
}

// ---------------------------------------------------------------------------------
// 1. Jacobians

/// A sensor with every effect on: limits, misalignment, scale factor (and for AC the
/// guide's station LOC = (21, 0, -3) m).
fn jacobian_parameters() -> Vec<(&'static str, &'static [f64])> {
    vec![
        ("eul", &[0.1, -0.2, 0.3][..]),
        ("lim", &[1.5][..]),
        ("slm", &[2.0][..]),
        ("ome", &[OME][..]),
        ("zet", &[ZET][..]),
        ("scf", &[1.3][..]),
    ]
}

#[test]
fn both_jacobians_match_central_differences_in_every_mode() {
    // Expected: the generated blocks equal central differences (check::component_jacobian)
    // with every axis in each of the five modes somewhere, at a generic point with
    // misalignment and lever arm. The structurally non-zero entries are counted by hand
    // from the equations, per linear axis i (f = SCF R acc, every f_i depending on all
    // nine inputs of AC, all three of RC, at a generic point):
    //   df/dx: inp_i' = inr_i (1), inr_i' on inp_i and inr_i (2);
    //   df/du: inr_i' on every input (9 AC, 3 RC);
    //   dy/dx: s = inp on every axis (3 in all), rt_i = inr_i (1), ac_i (2);
    //   dy/du: ac_i on every input (9 AC, 3 RC).
    // So AC has 3 + 1*(3 + 9 + 3 + 9) per linear axis, i.e. 75 with three linear axes,
    // 27 with one, 3 with none; RC 3 + 12 per linear axis: 39, 15, 3.
    let mut ac_params = jacobian_parameters();
    ac_params.push(("loc", &[21.0, 0.0, -3.0]));
    let ac: Accelerometer = with(&ac_params);
    let rc: RateSensor = with(&jacobian_parameters());
    let x = [0.4, -0.7, 1.1, 0.9, -1.3, 0.6];
    let u_ac = [1.0, 2.0, -9.81, 0.1, 0.2, -0.3, 0.5, -0.4, 0.2];
    let u_rc = [0.1, 0.2, -0.3];
    let modes: [([f64; 3], usize, usize); 5] = [
        ([0.0, 0.0, 0.0], 75, 39),
        ([1.0, -1.0, 2.0], 3, 3),
        ([-2.0, 0.0, 1.0], 27, 15),
        ([2.0, -2.0, -1.0], 3, 3),
        ([0.0, 2.0, -2.0], 27, 15),
    ];
    for (sta, ac_entries, rc_entries) in modes {
        for (label, check, entries) in [
            (
                "AC",
                component_jacobian(&ac, 0.0, &x, &sta, &u_ac),
                ac_entries,
            ),
            (
                "RC",
                component_jacobian(&rc, 0.0, &x, &sta, &u_rc),
                rc_entries,
            ),
        ] {
            println!(
                "{label} sta = {sta:?}: max error {:e}, {} entries",
                check.max_error, check.entries
            );
            assert!(
                check.max_error < JACOBIAN_TOLERANCE,
                "{label} sta = {sta:?}: max error {:e} at {}",
                check.max_error,
                check.worst
            );
            assert_eq!(check.entries, entries, "{label} sta = {sta:?}");
        }
    }
}

// ---------------------------------------------------------------------------------
// 2. and 3. Unlimited dynamics

ae::model! {
    struct OneAc { ac: Accelerometer }
    connect {}
}

ae::model! {
    struct OneRc { rc: RateSensor }
    connect {}
}

#[test]
fn an_unlimited_axis_follows_the_second_order_step_response() {
    // Expected (analytic): a constant ACB = (0, 1.5, 0) from rest through
    // OME^2/(s^2 + 2 ZET OME s + OME^2), OME = 10, ZET = 0.707 (the defaults): on axis 2
    // S = 1.5 step(t), RT = 1.5 step'(t), AC = 1.5 step''(t) (SecondOrder); axes 1 and 3
    // stay 0; no event (the limits are off). To 1e-6 (value), 1e-5 (rate), 1e-4
    // (second derivative, 100 times larger).
    let mut model = OneAc::default().build().unwrap();
    model.set_input("ac.acb", &[0.0, 1.5, 0.0]).unwrap();
    let signals = ["ac.s(1)", "ac.s(2)", "ac.s(3)", "ac.rt(2)", "ac.ac(2)"];
    let run = model.simulate(&options(2.0, 0.01), &signals).unwrap();
    let sensor = SecondOrder::new(OME, ZET);
    let mut worst = [0.0_f64; 3];
    for (&t, row) in run.history.time.iter().zip(&run.history.rows) {
        assert_eq!(row[0], 0.0, "axis 1 at t = {t}");
        assert_eq!(row[2], 0.0, "axis 3 at t = {t}");
        let want = [
            1.5 * sensor.step(t),
            1.5 * sensor.step_rate(t),
            1.5 * sensor.step_accel(t),
        ];
        for (k, (got, want)) in [row[1], row[3], row[4]].iter().zip(want).enumerate() {
            worst[k] = worst[k].max((got - want).abs());
        }
    }
    println!("step response: worst errors (s, rt, ac) {worst:?}");
    assert!(worst[0] < 1e-6, "s: {:e}", worst[0]);
    assert!(worst[1] < 1e-5, "rt: {:e}", worst[1]);
    assert!(worst[2] < 1e-4, "ac: {:e}", worst[2]);
    // The overshoot of ZET = 0.707, e^(-pi ZET/sqrt(1 - ZET^2)) = 4.33 %, is there.
    let peak = run.history.rows.iter().map(|r| r[1]).fold(0.0, f64::max);
    assert!((peak / 1.5 - 1.0433).abs() < 1e-3, "peak {peak}");
    assert!(run.events.is_empty(), "{:?}", run.events);
}

#[test]
fn the_steady_gain_is_scf_and_the_poles_are_the_sensor_pair() {
    // Expected (analytic): with SCF = 2 the steady output is 2 ACB (DC gain of
    // SCF OME^2/(s^2 + 2 ZET OME s + OME^2)): the linear model's -C A^-1 B + D = 2 I to
    // 1e-12, and the simulated output at 4 s (transient e^(-28.3) ~ 5e-13) to 1e-9.
    // Poles -ZET OME +- i OME sqrt(1 - ZET^2) = -7.07 +- 7.072135i on each of the three
    // axes (the guide's example 3 table prints -7.07000 +- 7.07214i for the
    // accelerometer), to 1e-9; and -1.2 +- 3.8158i for OME = 4, ZET = 0.3.
    let mut model = OneAc::default().build().unwrap();
    set(&mut model, "ac", &[("scf", &[2.0])]);
    let x0 = model.initial_state().to_vec();
    let lin = model.linearize(0.0, &x0, &["ac.acb"], &["ac.s"]).unwrap();
    let gain = &lin.d - &lin.c * lin.a.clone().try_inverse().unwrap() * &lin.b;
    for i in 0..3 {
        for j in 0..3 {
            let want = if i == j { 2.0 } else { 0.0 };
            assert!(
                (gain[(i, j)] - want).abs() < 1e-12,
                "gain({i},{j}) = {}",
                gain[(i, j)]
            );
        }
    }
    let gain_error = (0..9)
        .map(|k| (gain[(k / 3, k % 3)] - if k % 4 == 0 { 2.0 } else { 0.0 }).abs())
        .fold(0.0, f64::max);
    println!("DC gain: worst error {gain_error:e} against 2 I");
    let acb = [0.3, -0.4, 0.5];
    model.set_input("ac.acb", &acb).unwrap();
    let run = model
        .simulate(&options(4.0, 1.0), &["ac.s(1)", "ac.s(2)", "ac.s(3)"])
        .unwrap();
    let last = run.history.rows.last().unwrap();
    for k in 0..3 {
        assert!(
            (last[k] - 2.0 * acb[k]).abs() < 1e-9,
            "s({}) = {}",
            k + 1,
            last[k]
        );
    }

    for (ome, zet, printed) in [(OME, ZET, Some((-7.07, 7.07214))), (4.0, 0.3, None)] {
        for which in ["AC", "RC"] {
            let eigenvalues = if which == "AC" {
                let mut m = OneAc::default().build().unwrap();
                set(&mut m, "ac", &[("ome", &[ome]), ("zet", &[zet])]);
                let x0 = m.initial_state().to_vec();
                m.linearize(0.0, &x0, &[], &[]).unwrap().eigenvalues()
            } else {
                let mut m = OneRc::default().build().unwrap();
                set(&mut m, "rc", &[("ome", &[ome]), ("zet", &[zet])]);
                let x0 = m.initial_state().to_vec();
                m.linearize(0.0, &x0, &[], &[]).unwrap().eigenvalues()
            };
            assert_eq!(eigenvalues.len(), 6, "{which}");
            let (re, im) = (-zet * ome, ome * (1.0 - zet * zet).sqrt());
            let (mut upper, mut lower) = (0, 0);
            for e in &eigenvalues {
                assert!((e.re - re).abs() < 1e-9, "{which} OME {ome}: {e}");
                assert!((e.im.abs() - im).abs() < 1e-9, "{which} OME {ome}: {e}");
                upper += usize::from(e.im > 0.0);
                lower += usize::from(e.im < 0.0);
                if let Some((pre, pim)) = printed {
                    // The guide's table, to its printed digits.
                    assert!((e.re - pre).abs() < 5e-6 && (e.im.abs() - pim).abs() < 5e-6);
                }
            }
            assert_eq!((upper, lower), (3, 3), "{which}: {eigenvalues:?}");
            let worst = eigenvalues
                .iter()
                .map(|e| (e.re - re).abs().max((e.im.abs() - im).abs()))
                .fold(0.0, f64::max);
            println!(
                "{which} OME {ome} ZET {zet}: {re} +- {im}i, worst eigenvalue error {worst:e}"
            );
        }
    }
}

// ---------------------------------------------------------------------------------
// 4. Lever arm and misalignment

/// Run `model` with constant inputs and check every sensor axis against
/// `f_i step(t)` (from rest, unlimited) to 1e-6 max(1, |f_i|).
fn check_steady_axes<C: Part>(model: &mut Model<C>, instance: &str, f: [f64; 3], label: &str) {
    let signals: Vec<String> = (1..=3).map(|k| format!("{instance}.s({k})")).collect();
    let names: Vec<&str> = signals.iter().map(String::as_str).collect();
    let run = model.simulate(&options(1.5, 0.05), &names).unwrap();
    let sensor = SecondOrder::new(OME, ZET);
    for (&t, row) in run.history.time.iter().zip(&run.history.rows) {
        for k in 0..3 {
            let want = f[k] * sensor.step(t);
            assert!(
                (row[k] - want).abs() < 1e-6 * f[k].abs().max(1.0),
                "{label}: s({}) at t = {t}: {} vs {want}",
                k + 1,
                row[k]
            );
        }
    }
    let last = run.history.rows.last().unwrap();
    println!("{label}: s(1.5 s) = {last:?}, steady {f:?}");
}

#[test]
fn the_station_acceleration_has_the_rigid_body_lever_arm_terms() {
    // Expected (rigid-body kinematics, worked by hand): PQR = (0, 0, 2) rad/s,
    // WD = (0, 0, 3) rad/s^2, LOC = (1, 0, 0) m, ACB = (0, 0, -9.81):
    // w x (w x loc) = (0, 0, 2) x (0, 2, 0) = (-4, 0, 0) (centripetal -w^2 on x, not
    // the -8 of the data sheet's "2w x (w x loc)"), wd x loc = (0, 3, 0), so the
    // steady reading is (-4, 3, -9.81).
    let mut model = OneAc::default().build().unwrap();
    set(&mut model, "ac", &[("loc", &[1.0, 0.0, 0.0])]);
    model.set_input("ac.pqr", &[0.0, 0.0, 2.0]).unwrap();
    model.set_input("ac.wd", &[0.0, 0.0, 3.0]).unwrap();
    model.set_input("ac.acb", &[0.0, 0.0, -9.81]).unwrap();
    check_steady_axes(&mut model, "ac", [-4.0, 3.0, -9.81], "lever arm");

    // Expected: the guide's station LOC = (21, 0, -3) m with generic rates and a
    // misalignment and scale factor: SCF Rx(e2) Ry(e1) Rz(e0) (acb + wd x loc +
    // w x (w x loc)), the rotations and cross products multiplied here.
    let (loc, pqr, wd, acb) = (
        [21.0, 0.0, -3.0],
        [0.1, 0.2, -0.3],
        [0.5, -0.4, 0.2],
        [1.0, 2.0, -9.81],
    );
    let eul = [0.1, -0.2, 0.3];
    let mut acc = acb;
    for (k, (a, b)) in cross(wd, loc)
        .iter()
        .zip(cross(pqr, cross(pqr, loc)))
        .enumerate()
    {
        acc[k] += a + b;
    }
    let f = mat_vec(&body_to_sensor(eul), acc).map(|v| 1.5 * v);
    let mut model = OneAc::default().build().unwrap();
    set(
        &mut model,
        "ac",
        &[("loc", &loc), ("eul", &eul), ("scf", &[1.5])],
    );
    model.set_input("ac.pqr", &pqr).unwrap();
    model.set_input("ac.wd", &wd).unwrap();
    model.set_input("ac.acb", &acb).unwrap();
    check_steady_axes(&mut model, "ac", f, "guide station, misaligned");
}

#[test]
fn misalignment_is_yaw_then_pitch_then_roll_from_body_to_sensor_axes() {
    // Expected (elementary frame rotations, by hand):
    // - 90 deg yaw: Rz(90) (1, 0, 0) = (0, -1, 0): body x reads on sensor -y;
    // - 90 deg yaw then 90 deg pitch: Ry(90) Rz(90) (1, 0, 2) = Ry(90) (0, -1, 2)
    //   = (-2, -1, 0) (pitch first would give Rz(90) Ry(90) (1, 0, 2) = (0, 2, 1));
    // - RC, 90 deg roll: Rx(90) (0, 1, 0) = (0, 0, -1): body y reads on sensor -z.
    let half_pi = std::f64::consts::FRAC_PI_2;
    let mut model = OneAc::default().build().unwrap();
    set(&mut model, "ac", &[("eul", &[half_pi, 0.0, 0.0])]);
    model.set_input("ac.acb", &[1.0, 0.0, 0.0]).unwrap();
    check_steady_axes(&mut model, "ac", [0.0, -1.0, 0.0], "90 deg yaw");

    let mut model = OneAc::default().build().unwrap();
    set(&mut model, "ac", &[("eul", &[half_pi, half_pi, 0.0])]);
    model.set_input("ac.acb", &[1.0, 0.0, 2.0]).unwrap();
    check_steady_axes(&mut model, "ac", [-2.0, -1.0, 0.0], "yaw then pitch");

    let mut model = OneRc::default().build().unwrap();
    set(&mut model, "rc", &[("eul", &[0.0, 0.0, half_pi])]);
    model.set_input("rc.pqr", &[0.0, 1.0, 0.0]).unwrap();
    check_steady_axes(&mut model, "rc", [0.0, 0.0, -1.0], "RC 90 deg roll");

    // Expected: a generic misalignment of RC, Rx(0.3) Ry(-0.2) Rz(0.1) pqr, multiplied
    // here, with SCF = 0.5 (volts per rad/s, say).
    let (eul, pqr) = ([0.1, -0.2, 0.3], [0.4, -0.25, 0.6]);
    let f = mat_vec(&body_to_sensor(eul), pqr).map(|v| 0.5 * v);
    let mut model = OneRc::default().build().unwrap();
    set(&mut model, "rc", &[("eul", &eul), ("scf", &[0.5])]);
    model.set_input("rc.pqr", &pqr).unwrap();
    check_steady_axes(&mut model, "rc", f, "RC generic");
}

// ---------------------------------------------------------------------------------
// The machine, one transition at a time

/// Switch updates of one component when switch `k` fires: (new sta, new x).
fn fire<C: Component>(c: &C, k: usize, x: &[f64], s: &[f64], u: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let mut fired = vec![false; s.len()];
    fired[k] = true;
    let (mut s_new, mut x_new) = (s.to_vec(), x.to_vec());
    c.switch_updates(&fired, 0.0, x, s, u, &mut s_new, &mut x_new);
    (s_new, x_new)
}

fn crossings<C: Component>(c: &C, x: &[f64], s: &[f64], u: &[f64]) -> Vec<f64> {
    let mut z = vec![0.0; s.len()];
    c.zero_crossings(0.0, x, s, u, &mut z);
    z
}

/// One row of the transition table: axis 1 in mode `sta` at `before = (inp, inr)` with
/// the scaled input `f`, expected to go to mode `to` with the states `after`.
struct Transition {
    label: &'static str,
    sta: f64,
    before: [f64; 2],
    f: f64,
    to: f64,
    after: [f64; 2],
}

fn t(
    label: &'static str,
    sta: f64,
    before: [f64; 2],
    f: f64,
    to: f64,
    after: [f64; 2],
) -> Transition {
    Transition {
        label,
        sta,
        before,
        f,
        to,
        after,
    }
}

#[test]
fn every_transition_of_the_table_goes_where_the_data_sheet_says_and_rearms() {
    // Expected: the transition table of the module documentation, for RC's axis 1 with
    // LIM = 1, SLM = 2, OME = 10, ZET = 0.707, SCF = 1 (so f = pqr[0]), at a state just
    // past each crossing (L(x, v) = 100 (f - x) - 14.14 v):
    //   case                               before           after
    //   0, x rising through LIM, f = 3     (1 + 1e-12, 0.5)  +1, x = 1, v = 0
    //   0, x rising through LIM, f = 0.9   (overshoot)       0, x = 1, v = 0 (stopped)
    //   0, x falling through -LIM, f = -3  (-1 - 1e-12, -0.5) -1, x = -1, v = 0
    //   0, v rising through SLM, f = 3     (0.2, 2 + 1e-12)  +2, v = 2
    //   0, v falling through -SLM, f = -3  (-0.2, -2 - 1e-12) -2, v = -2
    //   +1, f falls to 1 - 1e-12           (1, 0)            0, (1, 0)
    //   -1, f rises to -1 + 1e-12          (-1, 0)           0, (-1, 0)
    //   +2, L(x, 2) falls through 0, f = 0.5 (just past 0.5 - 4 ZET/OME, 2)  0, unchanged
    //   +2, x reaches LIM, f = 3           (1 + 1e-12, 2)    +1, x = 1, v = 0
    //   -2, x reaches -LIM, f = -3         (-1 - 1e-12, -2)  -1, x = -1, v = 0
    // Before: the mode's crossing function is >= 0 (it has fired). After: the new
    // mode's function is strictly negative (re-armed, nothing fires again at the
    // instant), checked on the value the runtime would see.
    let rc: RateSensor = with(&[("lim", &[1.0]), ("slm", &[2.0])]);
    // L(x, 2) = 100 (0.5 - x) - 2 ZET OME 2 is zero at x = 0.5 - 4 ZET/OME.
    let exit_x = 0.5 - 4.0 * ZET / OME;
    let cases = [
        // (label, mode, (inp, inr) before, f, mode after, (inp, inr) after)
        t("0 -> +1", 0.0, [1.0 + 1e-12, 0.5], 3.0, 1.0, [1.0, 0.0]),
        t(
            "0 -> 0 at LIM",
            0.0,
            [1.0 + 1e-12, 0.5],
            0.9,
            0.0,
            [1.0, 0.0],
        ),
        t(
            "0 -> -1",
            0.0,
            [-1.0 - 1e-12, -0.5],
            -3.0,
            -1.0,
            [-1.0, 0.0],
        ),
        t("0 -> +2", 0.0, [0.2, 2.0 + 1e-12], 3.0, 2.0, [0.2, 2.0]),
        t(
            "0 -> -2",
            0.0,
            [-0.2, -2.0 - 1e-12],
            -3.0,
            -2.0,
            [-0.2, -2.0],
        ),
        t("+1 -> 0", 1.0, [1.0, 0.0], 1.0 - 1e-12, 0.0, [1.0, 0.0]),
        t("-1 -> 0", -1.0, [-1.0, 0.0], -1.0 + 1e-12, 0.0, [-1.0, 0.0]),
        t(
            "+2 -> 0",
            2.0,
            [exit_x + 1e-12, 2.0],
            0.5,
            0.0,
            [exit_x + 1e-12, 2.0],
        ),
        t("+2 -> +1", 2.0, [1.0 + 1e-12, 2.0], 3.0, 1.0, [1.0, 0.0]),
        t(
            "-2 -> -1",
            -2.0,
            [-1.0 - 1e-12, -2.0],
            -3.0,
            -1.0,
            [-1.0, 0.0],
        ),
    ];
    for Transition {
        label,
        sta,
        before: [inp, inr],
        f,
        to,
        after,
    } in cases
    {
        let x = [inp, 0.0, 0.0, inr, 0.0, 0.0];
        let s = [sta, 0.0, 0.0];
        let u = [f, 0.0, 0.0];
        let before = crossings(&rc, &x, &s, &u);
        assert!(
            before[0] >= 0.0,
            "{label}: crossing function {} before",
            before[0]
        );
        let (s_new, x_new) = fire(&rc, 0, &x, &s, &u);
        assert_eq!(s_new, [to, 0.0, 0.0], "{label}");
        assert_eq!([x_new[0], x_new[3]], after, "{label}");
        let after = crossings(&rc, &x_new, &s_new, &u);
        assert!(
            after[0] < 0.0,
            "{label}: crossing function {} after",
            after[0]
        );
    }
}

// ---------------------------------------------------------------------------------
// 5. The output limit

component! {
    /// A vector ramp `y = a - k t`.
    pub struct Ramp {
        parameters {
            /// Value at t = 0
            a: [f64; 3] [-] = 0.0,
            /// Slope (down)
            k: [f64; 3] [1/s] = 0.0,
        }
        outputs {
            /// The ramp
            y: [f64; 3] [-],
        }
        equations {
            y = a - k * t;
        }
    }
}

component! {
    /// A vector stepping from `a` to `b` at `t0`, a located crossing.
    pub struct VectorStep {
        parameters {
            /// Before the step
            a: [f64; 3] [-] = 0.0,
            /// After the step
            b: [f64; 3] [-] = 0.0,
            /// Time of the step
            t0: f64 [s] = 1.0,
        }
        switches {
            /// 0 before, 1 after
            on: f64 [-] = 0.0,
        }
        outputs {
            /// The step
            y: [f64; 3] [-],
        }
        equations {
            crossing(on) = rising(if on == 0.0 { t - t0 } else { -1.0 });
            update(on) = 1.0;
            y = if on == 1.0 { b } else { a };
        }
    }
}

ae::model! {
    struct RampedAc { src: Ramp, ac: Accelerometer }
    connect { src.y => ac.acb; }
}

ae::model! {
    struct SteppedRc { src: VectorStep, rc: RateSensor }
    connect { src.y => rc.pqr; }
}

/// The events of `run` on the switches named, as (label, time).
fn events<C: Part>(model: &Model<C>, run: &ae::runtime::Simulation) -> Vec<(String, f64)> {
    run.events
        .iter()
        .map(|e| (model.switch_label(e.index), e.t))
        .collect()
}

#[test]
fn the_output_limit_holds_lim_from_the_closed_form_crossing_until_the_input_returns() {
    // Expected (analytic): ACB x = 2 - 0.5 t from rest, LIM = 1.5. Unlimited,
    // S = 2 step(t) - 0.5 ramp(t) (SecondOrder), which rises through 1.5 at t1 (root
    // found here); the input is then above the limit, so sta(1) goes to +1 and S = 1.5
    // exactly (1e-9), RT = AC = 0. It leaves when the dynamics at the limit,
    // 100 (f - 1.5), turn negative: f = 1.5 at t = 1 exactly. From the limit at rest at
    // equilibrium, S = 1.5 - 0.5 ramp(t - 1), which falls through -1.5 at t3 (root),
    // with the input below -1.5: sta(1) = -1 and S = -1.5 to the end. Three events,
    // at t1, 1 and t3, to 1e-6 (1e-9 for the exit, which depends on t alone).
    let mut model = RampedAc::default().build().unwrap();
    set(
        &mut model,
        "src",
        &[("a", &[2.0, 0.0, 0.0]), ("k", &[0.5, 0.0, 0.0])],
    );
    set(&mut model, "ac", &[("lim", &[1.5])]);
    let sensor = SecondOrder::new(OME, ZET);
    let t1 = first_rise(|t| 2.0 * sensor.step(t) - 0.5 * sensor.ramp(t) - 1.5, 1.0);
    let t3 = 1.0 + first_rise(|t| -1.5 - (1.5 - 0.5 * sensor.ramp(t)), 8.0);
    println!("closed form: enters +1 at {t1}, leaves at 1, enters -1 at {t3}");
    let signals = ["ac.s(1)", "ac.rt(1)", "ac.ac(1)"];
    let run = model.simulate(&options(8.0, 0.01), &signals).unwrap();
    let got = events(&model, &run);
    println!("events: {got:?}");
    assert_eq!(got.len(), 3, "{got:?}");
    assert!(got.iter().all(|(name, _)| name == "ac.sta(1)"), "{got:?}");
    assert!((got[0].1 - t1).abs() < 1e-6, "entry {} vs {t1}", got[0].1);
    assert!((got[1].1 - 1.0).abs() < 1e-9, "exit {}", got[1].1);
    assert!(
        (got[2].1 - t3).abs() < 1e-6,
        "negative entry {} vs {t3}",
        got[2].1
    );
    assert_eq!(model.switch_states(), [-1.0, 0.0, 0.0]);
    let (mut held, mut worst) = (0, 0.0_f64);
    for (&t, row) in run.history.time.iter().zip(&run.history.rows) {
        let near = |te: f64| (t - te).abs() < 1e-6;
        if near(t1) || near(1.0) || near(t3) {
            continue;
        }
        if (t > t1 && t < 1.0) || t > t3 {
            let lim = if t < 1.0 { 1.5 } else { -1.5 };
            assert!((row[0] - lim).abs() < 1e-9, "held at t = {t}: {}", row[0]);
            assert_eq!(
                [row[1], row[2]],
                [0.0, 0.0],
                "rates on the limit at t = {t}"
            );
            held += 1;
        } else {
            let want = if t < t1 {
                2.0 * sensor.step(t) - 0.5 * sensor.ramp(t)
            } else {
                1.5 - 0.5 * sensor.ramp(t - 1.0)
            };
            worst = worst.max((row[0] - want).abs());
        }
    }
    println!("output limit: {held} rows held, worst linear error {worst:e}");
    assert!(worst < 1e-6, "linear stretches: {worst:e}");
    assert!(held > 150, "{held} rows on the limits");
}

#[test]
fn a_step_back_inside_the_limit_releases_it_at_the_step() {
    // Expected (analytic): RC axis 3, PQR z = 2 from rest, then 0.5 from t = 0.5 (a
    // located step), LIM = 1. S = 2 step(t) reaches 1 at t1 (root of step(t) = 1/2),
    // with the input above the limit: +1, S = 1. At 0.5 the input falls inside, so the
    // dynamics at the limit, 100 (0.5 - 1), turn negative at that instant: sta(3)
    // returns to 0 at t = 0.5 exactly, and from rest at 1,
    // S = 0.5 + 0.5 (1 - step(t - 0.5)). Events: the source's at 0.5, RC's at t1 and
    // 0.5.
    let mut model = SteppedRc::default().build().unwrap();
    set(
        &mut model,
        "src",
        &[
            ("a", &[0.0, 0.0, 2.0]),
            ("b", &[0.0, 0.0, 0.5]),
            ("t0", &[0.5]),
        ],
    );
    set(&mut model, "rc", &[("lim", &[1.0])]);
    let sensor = SecondOrder::new(OME, ZET);
    let t1 = first_rise(|t| sensor.step(t) - 0.5, 0.5);
    let run = model
        .simulate(&options(2.0, 0.01), &["rc.s(3)", "rc.rt(3)"])
        .unwrap();
    let got = events(&model, &run);
    println!("events: {got:?}, closed-form entry {t1}");
    assert_eq!(got.len(), 3, "{got:?}");
    assert_eq!(got[0].0, "rc.sta(3)");
    assert!((got[0].1 - t1).abs() < 1e-6, "entry {} vs {t1}", got[0].1);
    let at_step: Vec<&str> = got[1..].iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(at_step, ["src.on", "rc.sta(3)"]);
    assert!(
        got[1..].iter().all(|(_, t)| (t - 0.5).abs() < 1e-12),
        "{got:?}"
    );
    assert_eq!(model.switch_states(), [1.0, 0.0, 0.0, 0.0]);
    let mut worst = 0.0_f64;
    for (&t, row) in run.history.time.iter().zip(&run.history.rows) {
        let want = if t < t1 {
            2.0 * sensor.step(t)
        } else if t < 0.5 {
            1.0
        } else {
            0.5 + 0.5 * (1.0 - sensor.step(t - 0.5))
        };
        if (t - t1).abs() > 1e-6 {
            worst = worst.max((row[0] - want).abs());
        }
        if t > t1 + 1e-6 && t < 0.5 {
            assert!((row[0] - 1.0).abs() < 1e-9, "held at t = {t}: {}", row[0]);
            assert_eq!(row[1], 0.0);
        }
    }
    println!("step back: worst error {worst:e}");
    assert!(worst < 1e-6, "{worst:e}");
}

// ---------------------------------------------------------------------------------
// 6. The slew limit

ae::model! {
    struct Slewing { free: Accelerometer, capped: Accelerometer, rc: RateSensor }
    connect {}
}

#[test]
fn the_slew_limit_ramps_at_slm_from_where_the_unlimited_rate_passes_it() {
    // Expected (analytic), unit steps from rest with SLM = 2:
    // - `free` (AC x, +1): the unlimited rate step'(t) rises through 2 at te (root on
    //   [0, t_peak], t_peak = acos(ZET)/wd where the rate peaks at 4.56); then sta(1) =
    //   +2 and S = step(te) + 2 (t - te), slope exactly SLM (1e-9 between rows), RT = 2,
    //   AC = 0. It leaves when L(S, 2) = 100 (1 - S) - 2 ZET OME 2 falls through 0, at
    //   S = 1 - 4 ZET/OME: tx = te + (1 - 4 ZET/OME - step(te))/2; then from
    //   (S, RT) = (1 - 4 ZET/OME, 2), S = 1 + free(t - tx; -4 ZET/OME, 2).
    // - `capped` (AC z, +1, LIM = 0.5): the same ramp until S = 0.5 at
    //   te + (0.5 - step(te))/2, where +2 -> +1 (the input 1 is beyond the limit), and
    //   S = 0.5 after.
    // - `rc` (RC y, -1): the mirror image of `free`, through -2 and back to 0.
    let mut model = Slewing::default().build().unwrap();
    for instance in ["free", "capped", "rc"] {
        set(&mut model, instance, &[("slm", &[2.0])]);
    }
    set(&mut model, "capped", &[("lim", &[0.5])]);
    model.set_input("free.acb", &[1.0, 0.0, 0.0]).unwrap();
    model.set_input("capped.acb", &[0.0, 0.0, 1.0]).unwrap();
    model.set_input("rc.pqr", &[0.0, -1.0, 0.0]).unwrap();
    let sensor = SecondOrder::new(OME, ZET);
    let t_peak = ZET.acos() / sensor.wd;
    let te = bisect(|t| sensor.step_rate(t) - 2.0, 0.0, t_peak);
    let s_e = sensor.step(te);
    let exit_s = 1.0 - 4.0 * ZET / OME;
    let tx = te + (exit_s - s_e) / 2.0;
    let tl = te + (0.5 - s_e) / 2.0;
    println!(
        "closed form: peak unlimited rate {:.4} at {t_peak:.5}; enters +2 at {te}, \
         leaves at {tx}; capped reaches LIM at {tl}",
        sensor.step_rate(t_peak)
    );
    let signals = [
        "free.s(1)",
        "free.rt(1)",
        "free.ac(1)",
        "capped.s(3)",
        "capped.rt(3)",
        "rc.s(2)",
        "rc.rt(2)",
    ];
    let run = model.simulate(&options(1.5, 0.001), &signals).unwrap();
    let got = events(&model, &run);
    println!("events: {got:?}");
    let at = |name: &str| -> Vec<f64> {
        got.iter()
            .filter(|(n, _)| n == name)
            .map(|&(_, t)| t)
            .collect()
    };
    for (name, want) in [
        ("free.sta(1)", [te, tx]),
        ("capped.sta(3)", [te, tl]),
        ("rc.sta(2)", [te, tx]),
    ] {
        let times = at(name);
        assert_eq!(times.len(), 2, "{name}: {times:?}");
        for (t, w) in times.iter().zip(want) {
            assert!((t - w).abs() < 1e-6, "{name}: {t} vs {w}");
        }
    }
    assert_eq!(got.len(), 6, "{got:?}");
    assert_eq!(
        model.switch_states(),
        [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
    );

    let rows = &run.history.rows;
    let time = &run.history.time;
    let mut ramp_rows = 0;
    let mut worst = 0.0_f64;
    for (k, (&t, row)) in time.iter().zip(rows).enumerate() {
        let near = |e: f64| (t - e).abs() < 1e-6;
        if near(te) || near(tx) || near(tl) {
            continue;
        }
        // free and rc
        let (want, rate) = if t < te {
            (sensor.step(t), sensor.step_rate(t))
        } else if t < tx {
            (s_e + 2.0 * (t - te), 2.0)
        } else {
            let tau = t - tx;
            (
                1.0 + sensor.free(tau, exit_s - 1.0, 2.0),
                sensor.free_rate(tau, exit_s - 1.0, 2.0),
            )
        };
        worst = worst.max((row[0] - want).abs()).max((row[5] + want).abs());
        worst = worst
            .max(1e-1 * (row[1] - rate).abs())
            .max(1e-1 * (row[6] + rate).abs());
        // capped
        let capped = if t < te {
            sensor.step(t)
        } else if t < tl {
            s_e + 2.0 * (t - te)
        } else {
            0.5
        };
        worst = worst.max((row[3] - capped).abs());
        if t > tl {
            assert!((row[3] - 0.5).abs() < 1e-9, "capped at t = {t}: {}", row[3]);
            assert_eq!(row[4], 0.0);
        }
        // On the ramp: RT = SLM exactly, AC = 0, and the slope between rows is SLM.
        if t > te && t < tx {
            assert_eq!([row[1], row[2], row[6]], [2.0, 0.0, -2.0], "t = {t}");
            if k > 0 && time[k - 1] > te + 1e-6 {
                let dt = t - time[k - 1];
                let slope = (row[0] - rows[k - 1][0]) / dt;
                let mirrored = (row[5] - rows[k - 1][5]) / dt;
                assert!((slope - 2.0).abs() < 1e-9, "slope {slope} at t = {t}");
                assert!((mirrored + 2.0).abs() < 1e-9, "slope {mirrored} at t = {t}");
                ramp_rows += 1;
            }
        }
    }
    println!("slew limit: {ramp_rows} ramp rows, worst error {worst:e}");
    assert!(ramp_rows > 5, "{ramp_rows}");
    assert!(worst < 1e-6, "{worst:e}");
}

// ---------------------------------------------------------------------------------
// Every mode in turn

component! {
    /// A sine on the second axis, `y = (0, a sin(w t), 0)`.
    pub struct SineY {
        parameters {
            /// Amplitude
            a: f64 [-] = 1.0,
            /// Frequency
            w: f64 [rad/s] = 1.0,
        }
        outputs {
            /// The signal
            y: [f64; 3] [-],
        }
        equations {
            y = [0.0, a * sin(w * t), 0.0];
        }
    }
}

ae::model! {
    struct Cycling { src: SineY, ac: Accelerometer }
    connect { src.y => ac.acb; }
}

#[test]
fn a_large_sine_cycles_through_every_mode_and_leaves_each_output_limit_on_time() {
    // Expected: ACB y = 3 sin(2 t), LIM = 1, SLM = 5 (the input's rate reaches 6, its
    // value 3): over 10 s the output never leaves [-1, 1] nor its rate [-5, 5] (the data
    // sheet's limits; 1e-9), both output limits and both slew limits are visited, and
    // no switch chatters. On the positive limit the exit condition 100 (f - 1) < 0
    // depends on the input alone: the axis leaves it when 3 sin(2 t) falls through 1,
    // t = (pi - asin(1/3))/2 + k pi, and the negative limit when it rises through -1,
    // t = pi - asin(1/3)/2 + k pi: an event at each of those times (1e-9), in [0.5, 10]
    // (the first half-cycle starts from rest).
    let mut model = Cycling::default().build().unwrap();
    set(&mut model, "src", &[("a", &[3.0]), ("w", &[2.0])]);
    set(&mut model, "ac", &[("lim", &[1.0]), ("slm", &[5.0])]);
    let run = model
        .simulate(&options(10.0, 0.001), &["ac.s(2)", "ac.rt(2)"])
        .unwrap();
    let got = events(&model, &run);
    assert!(got.iter().all(|(n, _)| n == "ac.sta(2)"), "{got:?}");
    let pi = std::f64::consts::PI;
    let third = (1.0_f64 / 3.0).asin();
    let mut exits = Vec::new();
    for k in 0..4 {
        let k = f64::from(k);
        exits.push((pi - third) / 2.0 + k * pi);
        exits.push(pi - third / 2.0 + k * pi);
    }
    exits.retain(|&t| (0.5..10.0).contains(&t));
    for t in &exits {
        let nearest = got
            .iter()
            .map(|(_, te)| (te - t).abs())
            .fold(f64::MAX, f64::min);
        assert!(
            nearest < 1e-9,
            "no event at the exit time {t}: nearest {nearest:e}"
        );
    }
    let (mut on_limit, mut on_slew) = ([0, 0], [0, 0]);
    for (&t, row) in run.history.time.iter().zip(&run.history.rows) {
        assert!(row[0].abs() <= 1.0 + 1e-9, "s = {} at t = {t}", row[0]);
        assert!(row[1].abs() <= 5.0 + 1e-9, "rt = {} at t = {t}", row[1]);
        on_limit[0] += usize::from(row[0] == 1.0);
        on_limit[1] += usize::from(row[0] == -1.0);
        on_slew[0] += usize::from(row[1] == 5.0);
        on_slew[1] += usize::from(row[1] == -5.0);
    }
    println!(
        "sine: {} events, {} closed-form exits matched; rows on +-LIM {on_limit:?}, on +-SLM \
         {on_slew:?}",
        got.len(),
        exits.len()
    );
    assert_eq!(exits.len(), 6);
    assert!(
        on_limit.iter().chain(&on_slew).all(|&n| n > 10),
        "{on_limit:?} {on_slew:?}"
    );
}

// ---------------------------------------------------------------------------------

#[test]
fn parameter_ranges_and_defaults_are_those_documented() {
    // Expected: the data sheet's defaults ZET = 0.707, SCF = 1, and the chosen ones
    // (OME = 10 rad/s, limits 1e30); OME, ZET, LIM and SLM must be positive.
    let (ac, rc) = (Accelerometer::default(), RateSensor::default());
    for (name, value) in [
        ("ome", 10.0),
        ("zet", 0.707),
        ("scf", 1.0),
        ("lim", 1e30),
        ("slm", 1e30),
    ] {
        assert_eq!(
            Component::parameter(&ac, name),
            Some(vec![value]),
            "AC {name}"
        );
        assert_eq!(
            Component::parameter(&rc, name),
            Some(vec![value]),
            "RC {name}"
        );
    }
    assert_eq!(<Accelerometer as Component>::META.code, "AC");
    assert_eq!(<RateSensor as Component>::META.code, "RC");
    for name in ["ome", "zet", "lim", "slm"] {
        let mut ac = Accelerometer::default();
        let mut rc = RateSensor::default();
        assert!(
            Component::set_parameter(&mut ac, name, &[0.0]).is_err(),
            "{name}"
        );
        assert!(
            Component::set_parameter(&mut rc, name, &[-1.0]).is_err(),
            "{name}"
        );
        assert!(
            Component::set_parameter(&mut rc, name, &[1e-3]).is_ok(),
            "{name}"
        );
    }
    let mut ac = Accelerometer::default();
    assert!(Component::set_parameter(&mut ac, "scf", &[-2.0]).is_ok());
}
