//! Trim (`Model::trim`): steady states by Newton's method on the exact Jacobian, on
//! small nonlinear models written here, each against its closed form:
//!
//! - a pendulum with a torque input: `theta = asin(tq / (m g l))`, and at that angle
//!   the linearised pendulum's eigenvalues `+- i sqrt(g cos(theta) / l)`;
//! - a point-mass longitudinal aircraft (lift `qbar S CLa alpha`, drag
//!   `qbar S (CD0 + k CL^2)`, thrust `T` along the flight path): in level flight
//!   `CL = 2 m g / (rho V^2 S)` and `T = D`, in a climb at `h' = c`
//!   `sin(gamma) = c / V`, `CL = 2 m g cos(gamma) / (rho V^2 S)`, `T = D + m g sin(gamma)`;
//! - a softening spring (force `k x0 atan(x / x0)`), `x = x0 tan(f / (k x0))`, from a
//!   guess where Newton's undamped iteration diverges (the line search is needed);
//! - a hardening spring (force `k x + k3 x^3`), Cardano's root;
//! - least squares (one throttle, two rotors) and minimum norm (two engines, one
//!   thrust condition), solved by hand;
//! - the errors: names with "did you mean", an unknown no condition depends on, a
//!   singular pair, no trim at all (the torque beyond `m g l`), a NaN at the guess,
//!   a broken requirement, the iteration limit.

use ae::component;
use ae::runtime::check::component_jacobian;
use ae::runtime::model::{ConditionKind, TrimMethod, UnknownKind};
use ae::runtime::{Method, SimOptions, Trim, TrimError};

const G: f64 = 9.80665;

component! {
    /// A pendulum driven by a torque: `m l^2 w' = tq - m g l sin(theta) - c w`.
    pub struct Pendulum {
        parameters {
            /// Bob mass
            m: f64 [kg] = 2.0,
            /// Length
            l: f64 [m] = 1.5,
            /// Gravity
            g: f64 [m/s^2] = 9.80665,
            /// Damping
            c: f64 [N*m*s] = 0.0,
        }
        inputs {
            /// Torque at the pivot
            tq: f64 [N*m] = 0.0,
        }
        states {
            /// Angle from the downward vertical
            theta: f64 [rad] = 0.0,
            /// Angular rate
            w: f64 [rad/s] = 0.0,
        }
        outputs {
            /// Height of the bob above its lowest point
            h: f64 [m],
        }
        equations {
            der(theta) = w;
            der(w) = (tq - m * g * l * sin(theta) - c * w) / (m * l * l);
            h = l * (1.0 - cos(theta));
        }
    }
}

component! {
    /// First-order lag engine: thrust follows the throttle with time constant `tce`.
    pub struct LagEngine {
        parameters {
            /// Maximum thrust
            tmx: f64 [N] = 40.0,
            /// Time constant
            tce: f64 [s] = 0.5,
        }
        inputs {
            /// Throttle position
            tp: f64 [-] = 0.2,
        }
        states {
            /// Thrust
            th: f64 [N] = 0.0,
        }
        outputs {
            /// Thrust as a 3-vector along x
            f: [f64; 3] [N],
        }
        equations {
            der(th) = (tp * tmx - th) / tce;
            f = [th, 0.0, 0.0];
        }
    }
}

component! {
    /// A point-mass longitudinal aircraft, thrust along the flight path.
    pub struct PointMass {
        parameters {
            /// Mass
            m: f64 [kg] = 1000.0,
            /// Wing area
            s: f64 [m^2] = 16.0,
            /// Air density
            rho: f64 [kg/m^3] = 1.225,
            /// Gravity
            g: f64 [m/s^2] = 9.80665,
            /// Lift slope
            cla: f64 [1/rad] = 5.0,
            /// Zero-lift drag coefficient
            cd0: f64 [-] = 0.03,
            /// Induced drag factor
            k: f64 [-] = 0.05,
        }
        inputs {
            /// Angle of attack
            alpha: f64 [rad] = 0.0,
            /// Thrust
            thr: f64 [N] = 0.0,
        }
        states {
            /// Airspeed
            v: f64 [m/s] = 100.0,
            /// Flight-path angle
            gamma: f64 [rad] = 0.0,
            /// Altitude
            h: f64 [m] = 1000.0,
        }
        outputs {
            /// Lift coefficient
            cl: f64 [-],
            /// Airspeed
            vb: f64 [m/s],
        }
        equations {
            require(h < 20000.0, "the density is for the troposphere");
            let qbar = 0.5 * rho * v * v;
            let lift_coefficient = cla * alpha;
            let lift = qbar * s * lift_coefficient;
            let drag = qbar * s * (cd0 + k * lift_coefficient * lift_coefficient);
            der(v) = (thr - drag) / m - g * sin(gamma);
            der(gamma) = (lift - m * g * cos(gamma)) / (m * v);
            der(h) = v * sin(gamma);
            cl = lift_coefficient;
            vb = v;
        }
    }
}

component! {
    /// A mass on a softening spring, force `k x0 atan(x / x0)`.
    pub struct SoftSpring {
        parameters {
            /// Small-deflection stiffness
            k: f64 [N/m] = 1.0,
            /// Softening length
            x0: f64 [m] = 1.0,
            /// Mass
            m: f64 [kg] = 1.0,
            /// Damping
            c: f64 [N*s/m] = 0.5,
        }
        inputs {
            /// Applied force
            f: f64 [N] = 0.5,
        }
        states {
            /// Deflection
            x: f64 [m] = 0.0,
            /// Speed
            v: f64 [m/s] = 0.0,
        }
        equations {
            der(x) = v;
            der(v) = (f - k * x0 * atan(x / x0) - c * v) / m;
        }
    }
}

component! {
    /// A mass on a hardening spring, force `k x + k3 x^3`.
    pub struct HardSpring {
        parameters {
            /// Linear stiffness
            k: f64 [N/m] = 2.0,
            /// Cubic stiffness
            k3: f64 [N/m^3] = 0.5,
            /// Mass
            m: f64 [kg] = 1.0,
        }
        inputs {
            /// Applied force
            f: f64 [N] = 7.0,
        }
        states {
            /// Deflection
            x: f64 [m] = 0.0,
            /// Speed
            v: f64 [m/s] = 0.0,
        }
        equations {
            der(x) = v;
            der(v) = (f - k * x - k3 * x * x * x) / m;
        }
    }
}

component! {
    /// Two rotors on one throttle, each accelerated by `c_i u^2` against a load `d_i`.
    pub struct TwinRotor {
        parameters {
            /// Throttle effectiveness of rotor 1
            c1: f64 [rad/s^2] = 2.0,
            /// Throttle effectiveness of rotor 2
            c2: f64 [rad/s^2] = 1.0,
            /// Load of rotor 1
            d1: f64 [rad/s^2] = 1.0,
            /// Load of rotor 2
            d2: f64 [rad/s^2] = 1.5,
        }
        inputs {
            /// Throttle
            u: f64 [-] = 1.0,
        }
        states {
            /// Rotor 1 speed
            w1: f64 [rad/s] = 0.0,
            /// Rotor 2 speed
            w2: f64 [rad/s] = 0.0,
        }
        equations {
            der(w1) = c1 * u * u - d1;
            der(w2) = c2 * u * u - d2;
        }
    }
}

component! {
    /// A vehicle pushed by two engines of effectiveness `a1`, `a2` against drag
    /// `cd v^2`.
    pub struct TwinEngine {
        parameters {
            /// Mass
            m: f64 [kg] = 500.0,
            /// Effectiveness of engine 1
            a1: f64 [-] = 1.0,
            /// Effectiveness of engine 2
            a2: f64 [-] = 3.0,
            /// Drag factor
            cd: f64 [kg/m] = 0.4,
        }
        inputs {
            /// Thrust command of engine 1
            t1: f64 [N] = 100.0,
            /// Thrust command of engine 2
            t2: f64 [N] = 50.0,
        }
        states {
            /// Speed
            v: f64 [m/s] = 40.0,
        }
        outputs {
            /// Speed
            vb: f64 [m/s],
        }
        equations {
            der(v) = (a1 * t1 + a2 * t2 - cd * v * v) / m;
            vb = v;
        }
    }
}

component! {
    /// Two states driven only by the sum of two inputs.
    pub struct Mixer {
        inputs {
            /// First input
            u1: f64 [-] = 0.0,
            /// Second input
            u2: f64 [-] = 0.0,
        }
        states {
            /// First state
            x1: f64 [-] = 0.0,
            /// Second state
            x2: f64 [-] = 0.0,
        }
        equations {
            der(x1) = u1 + u2 - 1.0;
            der(x2) = 2.0 * (u1 + u2) - 3.0 + x1;
        }
    }
}

component! {
    /// A zero-order hold of its input, sampled every `tau` seconds.
    pub struct Hold {
        parameters {
            /// Sample interval
            tau: f64 [s] = 0.1,
        }
        inputs {
            /// Signal
            u: f64 [-] = 0.0,
        }
        samples(tau) {
            /// The held sample
            uk: f64 [-] = 0.0,
        }
        outputs {
            /// The held signal
            y: f64 [-],
        }
        equations {
            update(uk) = u;
            y = uk;
        }
    }
}

ae::model! {
    struct Swing { pend: Pendulum }
    connect {}
}

ae::model! {
    struct SwingAndHold { pend: Pendulum, zh: Hold }
    connect {}
}

ae::model! {
    struct SwingAndEngine { pend: Pendulum, en: LagEngine }
    connect {}
}

ae::model! {
    /// The engine's thrust is the pendulum's torque.
    struct Driven { en: LagEngine, pend: Pendulum }
    connect { en.f[0] => pend.tq; }
}

ae::model! {
    struct Glider { ac: PointMass }
    connect {}
}

ae::model! {
    struct Soft { sp: SoftSpring }
    connect {}
}

ae::model! {
    struct Hard { sp: HardSpring }
    connect {}
}

ae::model! {
    struct Rotors { ro: TwinRotor }
    connect {}
}

ae::model! {
    struct Twin { ve: TwinEngine }
    connect {}
}

ae::model! {
    struct Mixed { mx: Mixer }
    connect {}
}

/// `|a - b| <= tol`, with both in the message.
fn close(what: &str, a: f64, b: f64, tol: f64) {
    assert!((a - b).abs() <= tol, "{what}: {a} vs {b} (tolerance {tol})");
}

#[test]
fn the_test_components_jacobians_match_central_differences() {
    // Expected: each generated Jacobian within 1e-7 of central differences at seeded
    // random points (the trim's Newton steps are only as exact as these).
    use rand::{Rng, SeedableRng};
    let mut rng = rand::rngs::StdRng::seed_from_u64(8);
    for _ in 0..20 {
        let mut draw = |n: usize, lo: f64, hi: f64| -> Vec<f64> {
            (0..n).map(|_| rng.random_range(lo..hi)).collect()
        };
        let checks = [
            component_jacobian(
                &Pendulum::default(),
                0.0,
                &draw(2, -2.0, 2.0),
                &[],
                &draw(1, -30.0, 30.0),
            ),
            component_jacobian(
                &LagEngine::default(),
                0.0,
                &draw(1, 0.0, 40.0),
                &[],
                &draw(1, 0.0, 1.0),
            ),
            component_jacobian(
                &PointMass::default(),
                0.0,
                &[draw(1, 50.0, 200.0)[0], draw(1, -0.3, 0.3)[0], 1000.0],
                &[],
                &[draw(1, -0.1, 0.2)[0], draw(1, 0.0, 5000.0)[0]],
            ),
            component_jacobian(
                &SoftSpring::default(),
                0.0,
                &draw(2, -5.0, 5.0),
                &[],
                &draw(1, -1.0, 1.0),
            ),
            component_jacobian(
                &HardSpring::default(),
                0.0,
                &draw(2, -3.0, 3.0),
                &[],
                &draw(1, -10.0, 10.0),
            ),
            component_jacobian(
                &TwinRotor::default(),
                0.0,
                &draw(2, 0.0, 10.0),
                &[],
                &draw(1, 0.0, 2.0),
            ),
            component_jacobian(
                &TwinEngine::default(),
                0.0,
                &draw(1, 0.0, 60.0),
                &[],
                &draw(2, 0.0, 500.0),
            ),
            component_jacobian(
                &Mixer::default(),
                0.0,
                &draw(2, -1.0, 1.0),
                &[],
                &draw(2, -1.0, 1.0),
            ),
        ];
        for check in checks {
            assert!(check.max_error < 1e-7, "{}", check.worst);
        }
    }
}

#[test]
fn a_pendulum_trims_to_asin_of_torque_over_m_g_l_and_linearises_there() {
    // Expected: theta = asin(tq / (m g l)) with tq = 20 N m, m = 2 kg, l = 1.5 m, w = 0;
    // then A = [0 1; -(g/l) cos(theta) 0], eigenvalues +- i sqrt(g cos(theta) / l).
    let mut model = Swing::default().build().unwrap();
    let (m, l, tq) = (2.0f64, 1.5f64, 20.0f64);
    model.set_input("pend.tq", &[tq]).unwrap();
    model.set_initial("pend.w", &[0.4]).unwrap();
    let trim = model
        .trim(
            &Trim::new()
                .unknown_state("pend.theta")
                .unknown_state("pend.w")
                .zero_derivative("pend.theta")
                .zero_derivative("pend.w"),
        )
        .unwrap();
    let theta = (tq / (m * G * l)).asin();
    assert_eq!(trim.method, TrimMethod::Newton);
    close("theta", trim.value("pend.theta").unwrap(), theta, 1e-10);
    close("w", trim.value("pend.w").unwrap(), 0.0, 1e-10);
    assert!(trim.max_residual() < 1e-12, "{trim}");
    assert!(trim.residual_norm < 1e-12);
    assert_eq!(trim.conditions[1].name, "der(pend.w)");
    assert_eq!(trim.conditions[1].unit, "rad/s/s");
    assert_eq!(trim.unknowns[0].kind, UnknownKind::State);
    assert_eq!(trim.conditions[0].kind, ConditionKind::Derivative);
    assert!(trim.iterations() >= 2 && trim.iterations() <= 8, "{trim}");
    // The model is left at the trim point: its initial state is the trimmed state.
    assert_eq!(model.initial_state(), &trim.x[..]);

    let linear = model
        .linearize(trim.t, &trim.x, &["pend.tq"], &["pend.h"])
        .unwrap();
    let omega = (G * theta.cos() / l).sqrt();
    let eigenvalues = linear.eigenvalues();
    assert_eq!(eigenvalues.len(), 2);
    for lambda in &eigenvalues {
        close("real part", lambda.re, 0.0, 1e-10);
        close("|imaginary part|", lambda.im.abs(), omega, 1e-10);
    }
    // B = [0; 1/(m l^2)], C = [l sin(theta) 0], from the equations.
    close("B(2)", linear.b[(1, 0)], 1.0 / (m * l * l), 1e-12);
    close("C(1)", linear.c[(0, 0)], l * theta.sin(), 1e-12);
}

#[test]
fn a_pendulum_trims_its_torque_for_a_given_angle_and_height() {
    // Expected: tq = m g l sin(theta) for theta = 0.3 rad held (the torque alone
    // unknown); then for a bob height h = 0.2 m, theta = acos(1 - h/l) and the same
    // torque law, with the torque named the EASY5 way (`TQ PEND`).
    let (m, l) = (2.0f64, 1.5f64);
    let mut model = Swing::default().build().unwrap();
    model.set_initial("pend.theta", &[0.3]).unwrap();
    let trim = model
        .trim(
            &Trim::new()
                .unknown_input("pend.tq")
                .zero_derivative("pend.w"),
        )
        .unwrap();
    close(
        "tq",
        trim.value("pend.tq").unwrap(),
        m * G * l * 0.3f64.sin(),
        1e-10,
    );
    assert_eq!(trim.unknowns[0].kind, UnknownKind::Input);
    assert_eq!(trim.unknowns[0].unit, "N*m");
    // Linear in the torque: the first Newton step meets the condition to round-off
    // (a second, polishing step at most follows).
    assert!(trim.iterations() <= 2, "{trim}");
    assert!(
        trim.steps.get(1).is_none_or(|s| s.residual_norm < 1e-14),
        "{trim}"
    );

    let trim = model
        .trim(
            &Trim::new()
                .unknown_state("pend.theta")
                .unknown_input("TQ PEND")
                .zero_derivative("pend.w")
                .output_equals("H PEND", 0.2),
        )
        .unwrap();
    let theta = (1.0 - 0.2 / l).acos();
    close("theta", trim.value("pend.theta").unwrap(), theta, 1e-10);
    close(
        "tq",
        trim.value("pend.tq").unwrap(),
        m * G * l * theta.sin(),
        1e-10,
    );
    assert_eq!(trim.conditions[1].kind, ConditionKind::Output);
    assert_eq!(trim.conditions[1].name, "pend.h");
    close("h", trim.conditions[1].value, 0.2, 1e-12);
    assert!(trim.max_residual() < 1e-12, "{trim}");
    // The trimmed torque is now the model's input value.
    let linear = model.linearize(trim.t, &trim.x, &[], &[]).unwrap();
    let omega = (G * theta.cos() / l).sqrt();
    for lambda in linear.eigenvalues() {
        close("|imaginary part|", lambda.im.abs(), omega, 1e-10);
    }
}

#[test]
fn a_trim_runs_through_connections() {
    // Expected: the engine's thrust is the pendulum's torque (en.f[0] => pend.tq);
    // for a bob height h = 0.5 m: theta = acos(1 - h/l), th = m g l sin(theta) in
    // steady thrust, tp = th / tmx (tmx = 40 N), w = 0.
    let (m, l, tmx) = (2.0f64, 1.5f64, 40.0f64);
    let mut model = Driven::default().build().unwrap();
    // Away from theta = 0, where the height is stationary (dh/dtheta = l sin(theta) = 0).
    model.set_initial("pend.theta", &[0.3]).unwrap();
    let trim = model
        .trim(
            &Trim::new()
                .unknown_input("en.tp")
                .unknown_state("en.th")
                .unknown_state("pend")
                .unknown_state("pend.w")
                .zero_derivative("en.th")
                .zero_derivative("pend.theta")
                .zero_derivative("pend.w")
                .output_equals("pend.h", 0.5),
        )
        .unwrap_err();
    // `pend` is an instance, not a state: the error names it.
    assert!(
        trim.to_string().starts_with("unknown state `pend`"),
        "{trim}"
    );

    let trim = model
        .trim(
            &Trim::new()
                .unknown_input("en.tp")
                .unknown_state("en.th")
                .unknown_state("pend.theta")
                .unknown_state("pend.w")
                .zero_derivative("en.th")
                .zero_derivative("pend.theta")
                .zero_derivative("pend.w")
                .output_equals("pend.h", 0.5),
        )
        .unwrap();
    let theta = (1.0 - 0.5 / l).acos();
    let thrust = m * G * l * theta.sin();
    close("theta", trim.value("pend.theta").unwrap(), theta, 1e-10);
    close("th", trim.value("en.th").unwrap(), thrust, 1e-10);
    close("tp", trim.value("en.tp").unwrap(), thrust / tmx, 1e-10);
    close("w", trim.value("pend.w").unwrap(), 0.0, 1e-10);
    assert!(trim.max_residual() < 1e-12, "{trim}");
}

/// The point mass's level-flight trim at airspeed `v` (closed form): (alpha, thrust).
fn level_flight(v: f64) -> (f64, f64) {
    let (m, s, rho, cla, cd0, k) = (1000.0, 16.0, 1.225, 5.0, 0.03, 0.05);
    let qbar = 0.5 * rho * v * v;
    let cl = m * G / (qbar * s);
    (cl / cla, qbar * s * (cd0 + k * cl * cl))
}

#[test]
fn a_point_mass_aircraft_trims_level_flight_to_the_closed_form() {
    // Expected: CL = 2 m g / (rho V^2 S), alpha = CL / CLa, T = D = qbar S (CD0 + k CL^2)
    // at V = 100 m/s (m = 1000 kg, S = 16 m^2, rho = 1.225 kg/m^3).
    let mut model = Glider::default().build().unwrap();
    let trim = model
        .trim(
            &Trim::new()
                .unknown_input("ac.alpha")
                .unknown_input("ac.thr")
                .zero_derivative("ac.v")
                .zero_derivative("ac.gamma"),
        )
        .unwrap();
    let (alpha, thrust) = level_flight(100.0);
    close("alpha", trim.value("ac.alpha").unwrap(), alpha, 1e-12);
    close("thrust", trim.value("ac.thr").unwrap(), thrust, 1e-9);
    assert!(trim.max_residual() < 1e-12, "{trim}");
    // The model is left at the trim point: a simulation from it stays there (an
    // equilibrium, whose derivatives are below 1e-12) for 20 s.
    let options = SimOptions {
        t_stop: 20.0,
        method: Method::Gear,
        ..SimOptions::default()
    };
    let run = model.simulate(&options, &["ac.v"]).unwrap();
    for (got, want) in run.final_state.iter().zip(&trim.x) {
        close("final state", *got, *want, 1e-9);
    }
    // The report prints as a table naming every unknown and condition.
    let table = trim.to_string();
    for needle in [
        "TRIM at t = 0 (Newton: 2 unknowns, 2 conditions)",
        "UNKNOWN",
        "INITIAL",
        "ac.alpha",
        "ac.thr",
        "CONDITION",
        "RESIDUAL",
        "der(ac.v)",
        "der(ac.gamma)",
        "m/s/s",
    ] {
        assert!(table.contains(needle), "missing {needle} in\n{table}");
    }
}

#[test]
fn a_point_mass_aircraft_trims_a_climb_and_a_lift_coefficient() {
    // Expected, climb at h' = 5 m/s and V = 100 m/s: sin(gamma) = 5/100,
    // CL = 2 m g cos(gamma) / (rho V^2 S), T = D + m g sin(gamma).
    let (m, s, rho, cla, cd0, k) = (1000.0, 16.0, 1.225, 5.0, 0.03, 0.05);
    let mut model = Glider::default().build().unwrap();
    let trim = model
        .trim(
            &Trim::new()
                .unknown_input("ac.alpha")
                .unknown_input("ac.thr")
                .unknown_state("ac.gamma")
                .zero_derivative("ac.v")
                .zero_derivative("ac.gamma")
                .derivative_equals("ac.h", 5.0),
        )
        .unwrap();
    let gamma = (5.0f64 / 100.0).asin();
    let qbar = 0.5 * rho * 100.0 * 100.0;
    let cl = m * G * gamma.cos() / (qbar * s);
    let thrust = qbar * s * (cd0 + k * cl * cl) + m * G * gamma.sin();
    close("gamma", trim.value("ac.gamma").unwrap(), gamma, 1e-12);
    close("alpha", trim.value("ac.alpha").unwrap(), cl / cla, 1e-12);
    close("thrust", trim.value("ac.thr").unwrap(), thrust, 1e-9);
    close("h'", trim.conditions[2].value, 5.0, 1e-12);
    assert!(trim.max_residual() < 1e-12, "{trim}");

    // Expected, level at CL = 0.5 with the airspeed unknown: V = sqrt(2 m g / (rho S CL)),
    // alpha = 0.5 / CLa, T = m g (CD0 + k CL^2) / CL.
    let mut model = Glider::default().build().unwrap();
    let trim = model
        .trim(
            &Trim::new()
                .unknown_input("ALPHA AC")
                .unknown_input("ac.thr")
                .unknown_state("V AC")
                .zero_derivative("ac.v")
                .zero_derivative("GAMMA AC")
                .output_equals("ac.cl", 0.5),
        )
        .unwrap();
    let v = (2.0 * m * G / (rho * s * 0.5)).sqrt();
    close("V", trim.value("ac.v").unwrap(), v, 1e-10);
    close("alpha", trim.value("ac.alpha").unwrap(), 0.1, 1e-12);
    close(
        "thrust",
        trim.value("ac.thr").unwrap(),
        m * G * (cd0 + k * 0.25) / 0.5,
        1e-9,
    );
    assert!(trim.max_residual() < 1e-12, "{trim}");
    // The airspeed output at the trim point is the trimmed state.
    let y = model.outputs_at(trim.t, &trim.x).unwrap().to_vec();
    close("vb", y[1], v, 1e-12);
}

#[test]
fn a_bad_guess_converges_through_the_line_search() {
    // Expected: x = x0 tan(f / (k x0)) = tan(0.5), v = 0. From x = 3 Newton's undamped
    // iteration on f - k x0 atan(x / x0) diverges (x = 3, -4.49, 34.8, ...: the iterate
    // map x - (atan x - 0.5)(1 + x^2), computed here), so a step must be shortened.
    let mut x = 3.0f64;
    for _ in 0..3 {
        x -= (x.atan() - 0.5) * (1.0 + x * x);
    }
    assert!(x.abs() > 30.0, "undamped Newton should diverge: {x}");

    let mut model = Soft::default().build().unwrap();
    model.set_initial("sp.x", &[3.0]).unwrap();
    let trim = model
        .trim(
            &Trim::new()
                .unknown_state("sp.x")
                .unknown_state("sp.v")
                .zero_derivative("sp.x")
                .zero_derivative("sp.v"),
        )
        .unwrap();
    close("x", trim.value("sp.x").unwrap(), 0.5f64.tan(), 1e-10);
    close("v", trim.value("sp.v").unwrap(), 0.0, 1e-10);
    assert!(trim.max_residual() < 1e-12, "{trim}");
    assert!(
        trim.steps.iter().any(|s| s.step_length < 1.0),
        "no step was shortened: {:?}",
        trim.steps
    );
    // The residual norm decreases at every step (the line search's sufficient decrease).
    for pair in trim.steps.windows(2) {
        assert!(
            pair[1].residual_norm < pair[0].residual_norm,
            "{:?}",
            trim.steps
        );
    }

    // Too few iterations: an error with the residual norm and the last iterate.
    let mut model = Soft::default().build().unwrap();
    model.set_initial("sp.x", &[3.0]).unwrap();
    let e = model
        .trim(
            &Trim::new()
                .unknown_state("sp.x")
                .zero_derivative("sp.v")
                .max_iterations(2),
        )
        .unwrap_err();
    let TrimError::NotConverged {
        iterations,
        residual_norm,
        ref last,
        ..
    } = e
    else {
        panic!("{e:?}")
    };
    assert_eq!(iterations, 2);
    // The residual is der(v) = 0.5 - atan(x) at the last iterate (v = 0, c v = 0).
    close(
        "residual",
        residual_norm,
        (0.5f64 - last[0].1.atan()).abs(),
        1e-15,
    );
    let message = e.to_string();
    assert!(
        message.contains("did not converge in 2 iterations") && message.contains("sp.x = "),
        "{message}"
    );
    // The model is left as it was.
    assert_eq!(model.initial_state(), &[3.0, 0.0]);
}

#[test]
fn a_hardening_spring_trims_to_cardanos_root() {
    // Expected: k3 x^3 + k x - f = 0 with k = 2, k3 = 0.5, f = 7: the one real root
    // x = cbrt(q/2 + sqrt(q^2/4 + p^3/27)) + cbrt(q/2 - sqrt(...)), p = k/k3, q = f/k3.
    let (k, k3, f) = (2.0f64, 0.5f64, 7.0f64);
    let (p, q) = (k / k3, f / k3);
    let root = (q * q / 4.0 + p.powi(3) / 27.0).sqrt();
    let x = (q / 2.0 + root).cbrt() + (q / 2.0 - root).cbrt();
    let mut model = Hard::default().build().unwrap();
    model.set_initial("sp.x", &[10.0]).unwrap();
    let trim = model
        .trim(&Trim::new().unknown_state("sp.x").zero_derivative("sp.v"))
        .unwrap();
    close("x", trim.value("sp.x").unwrap(), x, 1e-10);
    assert!(trim.max_residual() < 1e-12, "{trim}");
    // The force that holds the spring at x = 1 m: f = k + k3.
    let trim = model
        .trim(
            &Trim::new()
                .unknown_input("sp.f")
                .unknown_state("sp.x")
                .zero_derivative("sp.v")
                .output_equals("sp.x", 1.0),
        )
        .unwrap();
    close("f", trim.value("sp.f").unwrap(), k + k3, 1e-12);
}

#[test]
fn more_conditions_than_unknowns_give_the_least_squares_trim() {
    // Expected: one throttle u for two rotors, residuals r_i = c_i u^2 - d_i; the sum
    // of squares is least at s = u^2 = (c1 d1 + c2 d2) / (c1^2 + c2^2) = 3.5 / 5 with
    // c = (2, 1), d = (1, 1.5): u = sqrt(0.7), r = (0.4, -0.8).
    let mut model = Rotors::default().build().unwrap();
    let trim = model
        .trim(
            &Trim::new()
                .unknown_input("ro.u")
                .zero_derivative("ro.w1")
                .zero_derivative("ro.w2"),
        )
        .unwrap();
    assert_eq!(trim.method, TrimMethod::LeastSquares);
    close("u", trim.value("ro.u").unwrap(), 0.7f64.sqrt(), 1e-10);
    close("r1", trim.residual("der(ro.w1)").unwrap(), 0.4, 1e-10);
    close("r2", trim.residual("der(ro.w2)").unwrap(), -0.8, 1e-10);
    close("norm", trim.residual_norm, 0.8f64.hypot(0.4), 1e-10);
    assert!(trim.to_string().contains("least squares"), "{trim}");
    println!("{trim}");
}

#[test]
fn fewer_conditions_than_unknowns_give_the_minimum_norm_trim() {
    // Expected: two engines, one condition v' = (a1 t1 + a2 t2 - cd v^2) / m = 0 at
    // v = 40 m/s (drag 640 N). Minimum norm in the unknowns scaled by their effects
    // a_i / m: each engine makes up half the missing force from the guess (t1, t2) =
    // (100, 50) N, a = (1, 3): a_i dt_i = (640 - 250) / 2, so t1 = 295, t2 = 115.
    let mut model = Twin::default().build().unwrap();
    let trim = model
        .trim(
            &Trim::new()
                .unknown_input("ve.t1")
                .unknown_input("ve.t2")
                .zero_derivative("ve.v"),
        )
        .unwrap();
    assert_eq!(trim.method, TrimMethod::MinimumNorm);
    close("t1", trim.value("ve.t1").unwrap(), 295.0, 1e-10);
    close("t2", trim.value("ve.t2").unwrap(), 115.0, 1e-10);
    assert!(trim.max_residual() < 1e-12, "{trim}");
    // The same trim with the engines' units changed (t2 in units of 1/3): the scaled
    // minimum norm does not depend on them, each still makes up half.
    model.set_parameter("ve", "a2", &[1.0]).unwrap();
    model.set_input("ve.t2", &[150.0]).unwrap();
    model.set_input("ve.t1", &[100.0]).unwrap();
    let trim = model
        .trim(
            &Trim::new()
                .unknown_input("ve.t1")
                .unknown_input("ve.t2")
                .zero_derivative("ve.v"),
        )
        .unwrap();
    close("t1", trim.value("ve.t1").unwrap(), 295.0, 1e-10);
    close("t2", trim.value("ve.t2").unwrap(), 345.0, 1e-10);
}

#[test]
fn an_unknown_no_condition_depends_on_is_named() {
    // Expected: the engine's throttle moves nothing the pendulum's conditions read.
    let mut model = SwingAndEngine::default().build().unwrap();
    let e = model
        .trim(
            &Trim::new()
                .unknown_state("pend.theta")
                .unknown_input("en.tp")
                .zero_derivative("pend.w")
                .output_equals("pend.h", 0.1),
        )
        .unwrap_err();
    assert!(
        matches!(&e, TrimError::NoEffect { unknown, iteration: 0, .. } if unknown == "en.tp"),
        "{e:?}"
    );
    assert!(
        e.to_string().starts_with(
            "no condition depends on en.tp at iteration 0 (pend.theta = 0, en.tp = 0.2)"
        ),
        "{e}"
    );
    // And a condition no unknown moves.
    let e = model
        .trim(
            &Trim::new()
                .unknown_state("pend.theta")
                .zero_derivative("pend.w")
                .zero_derivative("en.th"),
        )
        .unwrap_err();
    assert!(
        e.to_string()
            .starts_with("condition der(en.th) depends on none of the unknowns"),
        "{e}"
    );
}

#[test]
fn a_singular_trim_names_the_unknowns_and_conditions_of_its_singular_direction() {
    // Expected: x1' = u1 + u2 - 1 and x2' = 2 (u1 + u2) - 3 + x1 see the inputs only
    // through their sum: J = [1 1; 2 2], singular, its null direction (1, -1) over
    // both inputs and its left null direction (2, -1) over both conditions.
    let mut model = Mixed::default().build().unwrap();
    let e = model
        .trim(
            &Trim::new()
                .unknown_input("mx.u1")
                .unknown_input("mx.u2")
                .zero_derivative("mx.x1")
                .zero_derivative("mx.x2"),
        )
        .unwrap_err();
    let TrimError::Singular {
        unknowns,
        conditions,
        ..
    } = &e
    else {
        panic!("{e:?}")
    };
    assert_eq!(unknowns, &["mx.u1", "mx.u2"]);
    assert_eq!(conditions, &["der(mx.x1)", "der(mx.x2)"]);
    assert!(
        e.to_string()
            .contains("the unknowns mx.u1, mx.u2 can move together without changing any condition"),
        "{e}"
    );
    // With u2 held at 0 and x1 an unknown instead, the trim is square and regular:
    // x1' = 0 gives u1 = 1, x2' = 0 gives x1 = 3 - 2 = 1.
    let trim = model
        .trim(
            &Trim::new()
                .unknown_input("mx.u1")
                .unknown_state("mx.x1")
                .zero_derivative("mx.x1")
                .zero_derivative("mx.x2"),
        )
        .unwrap();
    close("u1", trim.value("mx.u1").unwrap(), 1.0, 1e-12);
    close("x1", trim.value("mx.x1").unwrap(), 1.0, 1e-12);
}

#[test]
fn a_torque_beyond_m_g_l_has_no_trim_and_the_error_says_where_it_stalled() {
    // Expected: with tq = 40 N m > m g l = 29.42 N m, w' = (tq - m g l sin(theta)) /
    // (m l^2) never vanishes; its magnitude is least at theta = pi/2, where it is
    // (tq - m g l) / (m l^2). The iteration stalls there.
    let (m, l, tq) = (2.0f64, 1.5f64, 40.0f64);
    let mut model = Swing::default().build().unwrap();
    model.set_input("pend.tq", &[tq]).unwrap();
    model.set_initial("pend.theta", &[0.5]).unwrap();
    let e = model
        .trim(
            &Trim::new()
                .unknown_state("pend.theta")
                .zero_derivative("pend.w"),
        )
        .unwrap_err();
    let TrimError::Stalled {
        residual_norm,
        ref last,
        ref worst,
        ..
    } = e
    else {
        panic!("{e:?}")
    };
    close(
        "residual norm",
        residual_norm,
        (tq - m * G * l) / (m * l * l),
        1e-6,
    );
    assert_eq!(last[0].0, "pend.theta");
    close("theta", last[0].1, std::f64::consts::FRAC_PI_2, 1e-3);
    assert_eq!(worst, "der(pend.w)");
    assert!(e.to_string().contains("which is not a trim"), "{e}");
    println!("{e}");
    assert_eq!(model.initial_state(), &[0.5, 0.0]);
}

#[test]
fn a_nan_at_the_guess_and_a_broken_requirement_are_errors() {
    // Expected: at V = 0, gamma' = (L - m g cos(gamma)) / (m V) is -infinity.
    let mut model = Glider::default().build().unwrap();
    model.set_initial("ac.v", &[0.0]).unwrap();
    let e = model
        .trim(
            &Trim::new()
                .unknown_input("ac.alpha")
                .unknown_input("ac.thr")
                .zero_derivative("ac.v")
                .zero_derivative("ac.gamma"),
        )
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "condition der(ac.gamma) = -inf is not finite at ac.alpha = 0, ac.thr = 0"
    );
    // At h = 25 km the trim exists but breaks the component's requirement.
    model.set_initial("ac.v", &[100.0]).unwrap();
    model.set_initial("ac.h", &[25000.0]).unwrap();
    let e = model
        .trim(
            &Trim::new()
                .unknown_input("ac.alpha")
                .unknown_input("ac.thr")
                .zero_derivative("ac.v")
                .zero_derivative("ac.gamma"),
        )
        .unwrap_err();
    assert!(
        matches!(&e, TrimError::Requirement(m) if m.contains("the density is for the troposphere")),
        "{e}"
    );
    // Nothing applied: the inputs are as they were.
    model.set_initial("ac.h", &[1000.0]).unwrap();
    let trim = model
        .trim(
            &Trim::new()
                .unknown_input("ac.alpha")
                .unknown_input("ac.thr")
                .zero_derivative("ac.v")
                .zero_derivative("ac.gamma"),
        )
        .unwrap();
    assert_eq!(trim.unknowns[0].initial, 0.0);
    assert_eq!(trim.unknowns[1].initial, 0.0);
}

#[test]
fn bad_names_and_settings_are_refused_with_the_name_and_a_hint() {
    let mut model = Driven::default().build().unwrap();
    let refuse = |model: &mut ae::runtime::Model<Driven>, trim: Trim| {
        model.trim(&trim).unwrap_err().to_string()
    };
    let e = refuse(
        &mut model,
        Trim::new()
            .unknown_state("pend.thet")
            .zero_derivative("pend.w"),
    );
    assert_eq!(
        e,
        "unknown state `pend.thet`: component `pend` (Pendulum) has no state named `thet`; \
         did you mean `theta`?"
    );
    let e = refuse(
        &mut model,
        Trim::new().unknown_state("en.tp").zero_derivative("en.th"),
    );
    assert!(e.ends_with("; it is an input: use `unknown_input`"), "{e}");
    let e = refuse(
        &mut model,
        Trim::new().unknown_input("en.th").zero_derivative("en.th"),
    );
    assert!(e.ends_with("; it is a state: use `unknown_state`"), "{e}");
    let e = refuse(
        &mut model,
        Trim::new()
            .unknown_input("pend.tq")
            .zero_derivative("pend.w"),
    );
    assert!(
        e.starts_with("unknown input `pend.tq`: input pend.tq is connected to en.f(1)")
            && e.contains("`cut` the input first"),
        "{e}"
    );
    let e = refuse(
        &mut model,
        Trim::new().unknown_input("en.tp").zero_derivative("pend.h"),
    );
    assert!(
        e.starts_with("derivative condition `pend.h`") && e.ends_with("use `output_equals`"),
        "{e}"
    );
    let e = refuse(
        &mut model,
        Trim::new()
            .unknown_input("en.tp")
            .output_equals("pend.hh", 1.0),
    );
    assert!(
        e.starts_with("output condition `pend.hh`") && e.contains("did you mean `h`"),
        "{e}"
    );
    let e = refuse(
        &mut model,
        Trim::new()
            .unknown_state("pend.theta")
            .unknown_state("PEND.THETA")
            .zero_derivative("pend.w"),
    );
    assert!(e.contains("pend.theta is already an unknown"), "{e}");
    let e = refuse(
        &mut model,
        Trim::new()
            .unknown_state("pend.theta")
            .zero_derivative("pend.w")
            .output_equals("pend.w", 0.0)
            .zero_derivative("pend.w"),
    );
    assert!(e.contains("der(pend.w) is already a condition"), "{e}");
    let e = refuse(&mut model, Trim::new().zero_derivative("pend.w"));
    assert!(e.starts_with("a trim needs at least one unknown"), "{e}");
    let e = refuse(&mut model, Trim::new().unknown_state("pend.theta"));
    assert!(e.starts_with("a trim needs at least one condition"), "{e}");
    let e = refuse(
        &mut model,
        Trim::new()
            .unknown_state("pend.theta")
            .zero_derivative("pend.w")
            .tolerance(0.0),
    );
    assert_eq!(
        e,
        "the trim tolerance = 0 is not valid: a finite number above 0"
    );
    let e = refuse(
        &mut model,
        Trim::new()
            .unknown_state("pend.theta")
            .derivative_equals("pend.w", f64::NAN),
    );
    assert!(
        e.starts_with("the target of derivative condition `pend.w` = NaN"),
        "{e}"
    );
    let e = refuse(
        &mut model,
        Trim::new()
            .unknown_state("pend.theta(2)")
            .zero_derivative("pend.w"),
    );
    assert!(e.contains("element 2 is out of range"), "{e}");
    // A sample state is held during a trim: not a condition.
    let mut held = SwingAndHold::default().build().unwrap();
    let e = held
        .trim(
            &Trim::new()
                .unknown_state("pend.theta")
                .output_equals("zh.uk", 0.0),
        )
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "condition `zh.uk`: a sample state is held at its value during a trim, so it cannot \
         be a condition"
    );
    // Sizes of ports: each element of a 3-vector output is a condition of its own.
    let trim = Trim::new()
        .unknown_input("en.tp")
        .unknown_state("en.th")
        .zero_derivative("en.th")
        .output_equals("en.f", 1.0);
    let e = model.trim(&trim).unwrap_err();
    // f(2) and f(3) are zero whatever the throttle and thrust: rows no unknown moves.
    assert!(
        e.to_string()
            .starts_with("condition en.f(2) depends on none"),
        "{e}"
    );
}
