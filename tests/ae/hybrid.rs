//! Hybrid models written in the DSL, against closed forms: directed crossings and a
//! state reset (a bouncing ball), a cascade across components, a three-mode state
//! machine driven by a sampled command, sample states against their difference
//! equation, the exact sampled-data linear model, and seeded noise.

use ae::component;
use ae::runtime::{Method, SimOptions, SolveError};
use nalgebra::DMatrix;

fn options(method: Method, t_stop: f64, dt_out: f64) -> SimOptions {
    SimOptions {
        t_stop,
        dt_out,
        method,
        rtol: 1e-11,
        atol: 1e-12,
        ..SimOptions::default()
    }
}

component! {
    /// A ball dropped onto a floor, written the obvious way: it bounces when its
    /// height reaches zero, with restitution `e`.
    pub struct Ball {
        parameters {
            /// Gravity
            g: f64 [m/s^2] = 9.81,
            /// Coefficient of restitution
            e: f64 [-] = 0.9,
        }
        states {
            /// Height above the floor
            h: f64 [m] = 10.0,
            /// Vertical speed, up
            v: f64 [m/s] = 0.0,
        }
        switches {
            /// Bounces so far
            bounces: f64 [-] = 0.0,
        }
        outputs {
            /// Height
            height: f64 [m],
        }
        equations {
            der(h) = v;
            der(v) = -g;
            crossing(bounces) = h;
            update(bounces) = bounces + 1.0;
            reset(v, bounces) = -e * v;
            height = h;
        }
    }
}

component! {
    /// The same ball with the crossing's direction stated: it bounces only when its
    /// height falls through zero.
    pub struct FallingBall {
        parameters {
            /// Gravity
            g: f64 [m/s^2] = 9.81,
            /// Coefficient of restitution
            e: f64 [-] = 0.9,
        }
        states {
            /// Height above the floor
            h: f64 [m] = 10.0,
            /// Vertical speed, up
            v: f64 [m/s] = 0.0,
        }
        switches {
            /// Bounces so far
            bounces: f64 [-] = 0.0,
        }
        outputs {
            /// Height
            height: f64 [m],
        }
        equations {
            der(h) = v;
            der(v) = -g;
            crossing(bounces) = falling(h);
            update(bounces) = bounces + 1.0;
            reset(v, bounces) = -e * v;
            height = h;
        }
    }
}

ae::model! {
    struct Bouncing { ball: Ball }
    connect {}
}

ae::model! {
    struct BouncingDown { ball: FallingBall }
    connect {}
}

/// Closed-form impact times of a ball dropped from rest at 10 m under 9.81 m/s^2 with
/// restitution 0.9: `t1 = sqrt(2 h0 / g)`, then flights of `2 e^k t1`.
fn impact_times(count: usize) -> Vec<f64> {
    let t1 = (2.0 * 10.0 / 9.81_f64).sqrt();
    let mut times = vec![t1];
    for k in 1..count {
        times.push(times[k - 1] + 2.0 * 0.9_f64.powi(k as i32) * t1);
    }
    times
}

fn check_bounces(events: &[f64], lowest: f64, label: &str) {
    let expected = impact_times(10);
    assert_eq!(events.len(), 10, "{label}: {events:?}");
    let worst = events
        .iter()
        .zip(&expected)
        .map(|(t, e)| (t - e).abs())
        .fold(0.0, f64::max);
    println!("{label}: worst impact-time error {worst:e} s, lowest height {lowest:e} m");
    assert!(worst < 1e-9, "{label}: {events:?} vs {expected:?}");
    assert!(
        lowest > -1e-9,
        "{label}: the ball went through the floor to {lowest} m"
    );
}

#[test]
fn the_bouncing_ball_written_the_obvious_way_bounces_at_the_closed_form_times() {
    // Expected: impacts at the closed-form times (impact_times) to 1e-9 s, ten of them
    // before t_stop, the ball never below the floor; under Gear and DOPRI5, with the
    // crossing in either direction and stated as falling.
    let t_stop = impact_times(11)[10] - 0.05;
    for method in [Method::Gear, Method::DormandPrince] {
        let opts = options(method, t_stop, 0.005);
        let mut model = Bouncing::default().build().unwrap();
        let run = model.simulate(&opts, &["ball.height"]).unwrap();
        let times: Vec<f64> = run.events.iter().map(|e| e.t).collect();
        let lowest = run
            .history
            .rows
            .iter()
            .map(|r| r[0])
            .fold(f64::MAX, f64::min);
        check_bounces(&times, lowest, &format!("{method:?}, either"));
        assert_eq!(model.switch_states(), [10.0]);

        let mut model = BouncingDown::default().build().unwrap();
        let run = model.simulate(&opts, &["ball.height"]).unwrap();
        let times: Vec<f64> = run.events.iter().map(|e| e.t).collect();
        let lowest = run
            .history
            .rows
            .iter()
            .map(|r| r[0])
            .fold(f64::MAX, f64::min);
        check_bounces(&times, lowest, &format!("{method:?}, falling"));
    }
}

component! {
    /// A unit step at `tst`.
    pub struct Step {
        parameters {
            /// Step time
            tst: f64 [s] = 1.0,
        }
        switches {
            /// 0 before the step, 1 after
            s1: f64 [-] = 0.0,
        }
        outputs {
            /// The step
            y: f64 [-],
        }
        equations {
            crossing(s1) = rising(if s1 == 0.0 { t - tst } else { -1.0 });
            update(s1) = 1.0;
            y = s1;
        }
    }
}

component! {
    /// Latches when its input reaches 0.5, and counts the time since.
    pub struct Latch {
        inputs {
            /// Watched signal
            y: f64 [-] = 0.0,
        }
        states {
            /// Time since latching
            x: f64 [s] = 0.0,
        }
        switches {
            /// 1 once latched
            s2: f64 [-] = 0.0,
        }
        outputs {
            /// Latched
            latched: f64 [-],
        }
        equations {
            crossing(s2) = if s2 == 0.0 { y - 0.5 } else { -1.0 };
            update(s2) = 1.0;
            der(x) = s2;
            latched = s2;
        }
    }
}

ae::model! {
    struct StepLatch { step: Step, latch: Latch }
    connect { step => latch; }
}

#[test]
fn a_step_pushes_a_latch_across_its_threshold_at_the_same_instant() {
    // Expected (issue 5, defect 1): the latch fires at t = 1 exactly, in the round after
    // the step's; then x = t - 1, so x(3) = 2 (analytic).
    for method in [
        Method::Gear,
        Method::DormandPrince,
        Method::Rk4 { step: 0.01 },
    ] {
        let mut model = StepLatch::default().build().unwrap();
        let run = model
            .simulate(&options(method, 3.0, 0.5), &["latch.x", "latch.latched"])
            .unwrap();
        let fired: Vec<(usize, f64)> = run.events.iter().map(|e| (e.index, e.t)).collect();
        assert_eq!(fired.len(), 2, "{method:?}: {fired:?}");
        assert_eq!((fired[0].0, fired[1].0), (0, 1));
        assert!((fired[1].1 - 1.0).abs() < 1e-14, "{method:?}: {fired:?}");
        let last = run.history.rows.last().unwrap();
        assert!(
            (last[0] - 2.0).abs() < 1e-9,
            "{method:?}: x(3) = {}",
            last[0]
        );
        assert_eq!(last[1], 1.0);
    }
}

component! {
    /// A ramp of unit slope from zero, no switches.
    pub struct Ramp {
        states {
            /// The ramp
            x: f64 [-] = 0.0,
        }
        outputs {
            /// The ramp
            y: f64 [-],
        }
        equations {
            der(x) = 1.0;
            y = x;
        }
    }
}

ae::model! {
    struct RampLatch { other: Ramp, ramp: Ramp, latch: Latch }
    connect { ramp => latch; }
}

#[test]
fn a_crossing_reads_an_output_of_an_instance_without_switches() {
    // Expected (analytic): the ramp reaches 0.5 at t = 0.5, the latch fires then and
    // x = t - 0.5, so x(3) = 2.5. The crossing reads its input from an instance with no
    // switches of its own (an event evaluation computes that instance's outputs and no
    // other's, here not `other`'s).
    for method in [Method::Gear, Method::DormandPrince] {
        let mut model = RampLatch::default().build().unwrap();
        let run = model
            .simulate(&options(method, 3.0, 0.5), &["latch.x", "other.y"])
            .unwrap();
        let fired: Vec<f64> = run.events.iter().map(|e| e.t).collect();
        assert_eq!(fired.len(), 1, "{method:?}: {fired:?}");
        assert!((fired[0] - 0.5).abs() < 1e-9, "{method:?}: {fired:?}");
        let last = run.history.rows.last().unwrap();
        assert!(
            (last[0] - 2.5).abs() < 1e-9,
            "{method:?}: x(3) = {}",
            last[0]
        );
        assert!(
            (last[1] - 3.0).abs() < 1e-9,
            "{method:?}: other.y(3) = {}",
            last[1]
        );
    }
}

component! {
    /// An actuator with three modes, the data sheets' state machine in miniature:
    /// free (`sta` 0, first-order lag on the command), rate-limited (1, moving at
    /// `rmax`) and position-limited (2, held at `xmax`). Its command is sampled every
    /// `tau` from a step at `tst`.
    pub struct LimitedActuator {
        parameters {
            /// Sample interval of the command
            tau: f64 [s] = 0.1,
            /// Command step time and size
            tst: f64 [s] = 0.5,
            cst: f64 [-] = 1.0,
            /// Lag time constant
            ta: f64 [s] = 0.1,
            /// Rate limit
            rmax: f64 [1/s] = 2.0,
            /// Position limit
            xmax: f64 [-] = 0.9,
        }
        states {
            /// Position
            x: f64 [-] = 0.0,
        }
        switches {
            /// Mode: 0 free, 1 rate limit, 2 position limit
            sta: f64 [-] = 0.0,
        }
        samples(tau) {
            /// The sampled command
            cmd: f64 [-] = 0.0,
        }
        outputs {
            /// Position
            pos: f64 [-],
        }
        equations {
            let demand = (cmd - x) / ta;
            update(cmd) = if t >= tst { cst } else { 0.0 };
            der(x) = if sta == 1.0 { rmax } else { if sta == 2.0 { 0.0 } else { demand } };
            crossing(sta) = rising(if sta == 0.0 {
                max(demand - rmax, x - xmax)
            } else {
                if sta == 1.0 { max(x - xmax, rmax - demand) } else { -demand }
            });
            update(sta) = if x >= xmax { 2.0 } else { if sta == 0.0 && demand >= rmax { 1.0 } else { 0.0 } };
            pos = x;
        }
    }
}

ae::model! {
    struct Actuated { act: LimitedActuator }
    connect {}
}

#[test]
fn a_three_mode_actuator_follows_its_piecewise_closed_form() {
    // Expected (analytic, tau = 0.1, step of 1 at 0.5, ta = 0.1, rmax = 2, xmax = 0.9):
    // - the sample at t = 0.5 takes the step; the demand (1 - 0)/0.1 = 10 > rmax
    //   cascades the mode to 1 at the same instant;
    // - x = 2 (t - 0.5) until the demand falls to rmax at x = 0.8, t = 0.9 (mode 0);
    // - x = 1 - 0.2 exp(-(t - 0.9)/0.1) until x = 0.9 at t = 0.9 + 0.1 ln 2 (mode 2);
    // - then x = 0.9.
    let t_limit = 0.9 + 0.1 * std::f64::consts::LN_2;
    let exact = |t: f64| {
        if t <= 0.5 {
            0.0
        } else if t <= 0.9 {
            2.0 * (t - 0.5)
        } else if t <= t_limit {
            1.0 - 0.2 * (-(t - 0.9) / 0.1).exp()
        } else {
            0.9
        }
    };
    for method in [Method::Gear, Method::DormandPrince] {
        let mut model = Actuated::default().build().unwrap();
        let run = model
            .simulate(&options(method, 1.5, 0.01), &["act.pos"])
            .unwrap();
        let modes: Vec<f64> = run.events.iter().map(|e| e.t).collect();
        assert_eq!(modes.len(), 3, "{method:?}: {modes:?}");
        assert!((modes[0] - 0.5).abs() < 1e-15, "{method:?}: {modes:?}");
        assert!((modes[1] - 0.9).abs() < 1e-9, "{method:?}: {modes:?}");
        assert!((modes[2] - t_limit).abs() < 1e-9, "{method:?}: {modes:?}");
        let worst = run
            .history
            .time
            .iter()
            .zip(&run.history.rows)
            .map(|(&t, row)| (row[0] - exact(t)).abs())
            .fold(0.0, f64::max);
        println!("actuator {method:?}: worst |x - exact| = {worst:e}");
        assert!(worst < 1e-8, "{method:?}: {worst:e}");
        assert_eq!(model.switch_states(), [2.0], "final mode");
        assert_eq!(model.sample_states(), [1.0], "final command");
    }
}

component! {
    /// u = sin(w t), exact at any time (no state).
    pub struct SineSource {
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

component! {
    /// The second-order difference equation y[k+1] = a1 y[k] + a2 y[k-1] + b u[k],
    /// sampled every `tau`.
    pub struct SecondOrderFilter {
        parameters {
            /// Sample interval
            tau: f64 [s] = 0.05,
            a1: f64 [-] = 1.5,
            a2: f64 [-] = -0.7,
            b: f64 [-] = 0.2,
        }
        inputs {
            /// Filtered signal
            u: f64 [-] = 0.0,
        }
        samples(tau) {
            /// y[k]
            y0: f64 [-] = 0.1,
            /// y[k-1]
            y1: f64 [-] = -0.2,
        }
        outputs {
            /// The filter's output
            y: f64 [-],
        }
        equations {
            update(y0) = a1 * y0 + a2 * y1 + b * u;
            update(y1) = y0;
            y = y0;
        }
    }
}

ae::model! {
    struct Filtered { src: SineSource, filter: SecondOrderFilter }
    connect { src => filter; }
}

#[test]
fn a_sampled_filter_matches_its_difference_equation_at_every_sample() {
    // Expected: the difference equation iterated by hand with u[k] = sin(3 k tau); the
    // output recorded at each sample time is the value the sample leaves (y[k+1]);
    // both updates see the values before the sample (update(y1) = y0 takes the old y0).
    let tau = 0.05;
    for method in [
        Method::Gear,
        Method::DormandPrince,
        Method::Rk4 { step: 0.01 },
    ] {
        let mut model = Filtered::default().build().unwrap();
        let run = model
            .simulate(&options(method, 2.0, tau), &["filter.y"])
            .unwrap();
        let (mut y0, mut y1) = (0.1, -0.2);
        assert_eq!(run.history.len(), 41);
        assert_eq!(run.stats.samples, 41, "{method:?}");
        for (k, (&t, row)) in run.history.time.iter().zip(&run.history.rows).enumerate() {
            let u = (3.0 * k as f64 * tau).sin();
            (y0, y1) = (1.5 * y0 - 0.7 * y1 + 0.2 * u, y0);
            assert!(
                (row[0] - y0).abs() < 1e-12,
                "{method:?} sample {k} at t = {t}: {} vs {y0}",
                row[0]
            );
            let _ = y1;
        }
    }
}

#[test]
fn the_discrete_model_of_a_filter_has_its_z_domain_poles() {
    // Expected: F = [[a1, a2], [1, 0]] (the difference equation), whose eigenvalues are
    // the roots of z^2 - 1.5 z + 0.7: 0.75 +- i sqrt(0.7 - 0.5625); in s, ln(z)/tau.
    let mut model = Filtered::default().build().unwrap();
    let x = model.initial_state().to_vec();
    let sampled = model
        .linearize_sampled(0.0, &x, &[], &["filter.y"])
        .unwrap();
    assert_eq!(sampled.tau, 0.05);
    let expected_f = DMatrix::from_row_slice(2, 2, &[1.5, -0.7, 1.0, 0.0]);
    assert!(
        (&sampled.f - &expected_f).abs().max() < 1e-15,
        "{}",
        sampled.f
    );
    assert_eq!(sampled.c, DMatrix::from_row_slice(1, 2, &[1.0, 0.0]));
    let im = (0.7_f64 - 0.5625).sqrt();
    let mut z = sampled.z_eigenvalues();
    z.sort_by(|a, b| a.im.total_cmp(&b.im));
    assert!(
        (z[1].re - 0.75).abs() < 1e-10 && (z[1].im - im).abs() < 1e-10,
        "{z:?}"
    );
    assert!(
        (z[0].re - 0.75).abs() < 1e-10 && (z[0].im + im).abs() < 1e-10,
        "{z:?}"
    );
    let s = sampled.s_eigenvalues();
    let expected_s = nalgebra::Complex::new(0.75, im).ln() / 0.05;
    assert!(
        s.iter().any(|v| (v - expected_s).norm() < 1e-9),
        "{s:?} vs {expected_s}"
    );
}

component! {
    /// A damped oscillator x'' + 2 zeta wn x' + wn^2 x = wn^2 u.
    pub struct Oscillator {
        parameters {
            wn: f64 [rad/s] = 2.0,
            zeta: f64 [-] = 0.3,
        }
        inputs {
            /// Forcing
            u: f64 [-] = 0.0,
        }
        states {
            /// Position and rate
            q: f64 [-] = 0.0,
            qd: f64 [1/s] = 0.0,
        }
        outputs {
            /// Position
            pos: f64 [-],
        }
        equations {
            der(q) = qd;
            der(qd) = wn * wn * (u - q) - 2.0 * zeta * wn * qd;
            pos = q;
        }
    }
}

component! {
    /// Sample and hold of a free command `w` every `tau`.
    pub struct Hold {
        parameters {
            /// Sample interval
            tau: f64 [s] = 0.1,
        }
        inputs {
            /// Command
            w: f64 [-] = 0.0,
        }
        samples(tau) {
            /// Held command
            held: f64 [-] = 0.0,
        }
        outputs {
            /// Held command
            u: f64 [-],
        }
        equations {
            update(held) = w;
            u = held;
        }
    }
}

ae::model! {
    struct HeldPlant { hold: Hold, plant: Oscillator }
    connect { hold => plant; }
}

#[test]
fn the_sampled_data_model_of_a_plant_behind_a_hold_is_the_zoh_discretisation() {
    // Expected: with A = [[0, 1], [-wn^2, -2 zeta wn]], the plant's input column
    // b = [0, wn^2] from the held value, and the held value d+ = w:
    // expm([[A, b], [0, 0]] tau) = [[Phi, Gam], [0, 1]] (computed here independently
    // with nalgebra's Pade expm), F = [[Phi, 0], [0, 0]] + [[Gam], [1]] [0 0 0]... i.e.
    // x[k+1] = Phi x[k] + Gam d[k+1], d[k+1] = w[k]:
    // F = [[Phi, 0], [0, 0]], G = [[Gam], [1]].
    let (wn, zeta, tau) = (2.0, 0.3, 0.1);
    let mut augmented = DMatrix::zeros(3, 3);
    augmented[(0, 1)] = 1.0;
    augmented[(1, 0)] = -wn * wn;
    augmented[(1, 1)] = -2.0 * zeta * wn;
    augmented[(1, 2)] = wn * wn;
    let e = (augmented * tau).exp();
    let mut expected_f = DMatrix::zeros(3, 3);
    expected_f
        .view_mut((0, 0), (2, 2))
        .copy_from(&e.view((0, 0), (2, 2)));
    let expected_g = DMatrix::from_column_slice(3, 1, &[e[(0, 2)], e[(1, 2)], 1.0]);

    let mut model = HeldPlant::default().build().unwrap();
    let x = model.initial_state().to_vec();
    let sampled = model
        .linearize_sampled(0.0, &x, &["hold.w"], &["plant.pos", "hold.u"])
        .unwrap();
    assert_eq!(
        sampled.state_names,
        ["plant.q", "plant.qd", "hold.held"].map(String::from)
    );
    assert!(
        (&sampled.f - &expected_f).abs().max() < 1e-10,
        "{}",
        sampled.f
    );
    assert!(
        (&sampled.g - &expected_g).abs().max() < 1e-10,
        "{}",
        sampled.g
    );
    // Outputs just before a sample: the plant's position and the held value.
    let expected_c = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
    assert_eq!(sampled.c, expected_c);
    // The held value is overwritten at every sample: its z eigenvalue is exactly 0
    // (deadbeat), and it has no s-plane mode.
    let z = sampled.z_eigenvalues();
    assert_eq!(z.iter().filter(|z| z.norm() == 0.0).count(), 1, "{z:?}");
    assert_eq!(sampled.modes().len(), 1, "the oscillator's pair only");

    // The quick look keeps the sampled output's row of C (issue 5: it was zero).
    let quick = model.linearize(0.0, &x, &["hold.w"], &["hold.u"]).unwrap();
    assert_eq!(quick.c, DMatrix::from_row_slice(1, 3, &[0.0, 0.0, 1.0]));
    // ... and the hold as the lag (w - d)/tau.
    assert_eq!(quick.a[(2, 2)], -1.0 / tau);
    assert_eq!(quick.b[(2, 0)], 1.0 / tau);
}

component! {
    /// White noise of RMS `sigma`, sampled every `tau`.
    pub struct Noise {
        parameters {
            tau: f64 [s] = 0.01,
            sigma: f64 [-] = 2.0,
        }
        samples(tau) {
            /// The current sample
            w: f64 [-] = 0.0,
        }
        outputs {
            /// Noise
            n: f64 [-],
        }
        equations {
            update(w) = sigma * normal();
            n = w;
        }
    }
}

ae::model! {
    struct TwoNoises { first: Noise, second: Noise }
    connect {}
}

ae::model! {
    /// The same instances declared the other way round.
    struct TwoNoisesSwapped { second: Noise, first: Noise }
    connect {}
}

#[test]
fn seeded_noise_is_reproducible_and_independent_of_declaration_order() {
    // Expected: equal seeds give bit-identical histories, across runs and whatever the
    // order in which the instances are declared (streams follow the names); another
    // seed gives other draws; each stream's RMS over 10^4 samples is sigma = 2 within
    // 4 standard errors (sigma^2 sqrt(2/n) on the variance).
    let opts = SimOptions {
        t_stop: 99.99,
        dt_out: 0.01,
        ..SimOptions::default()
    };
    let record = ["first.n", "second.n"];
    let run = |seed: u64| {
        let mut model = TwoNoises::default().build().unwrap();
        model.set_seed(seed);
        model.simulate(&opts, &record).unwrap().history
    };
    let (a, b) = (run(42), run(42));
    assert_eq!(a.rows, b.rows);
    let mut swapped = TwoNoisesSwapped::default().build().unwrap();
    swapped.set_seed(42);
    let c = swapped.simulate(&opts, &record).unwrap().history;
    assert_eq!(a.rows, c.rows);
    let other = run(43);
    assert_ne!(a.rows, other.rows);
    for column in 0..2 {
        let values: Vec<f64> = a.rows.iter().map(|r| r[column]).collect();
        assert_eq!(values.len(), 10_000);
        let n = values.len() as f64;
        let variance = values.iter().map(|v| v * v).sum::<f64>() / n;
        assert!(
            (variance - 4.0).abs() < 4.0 * 4.0 * (2.0 / n).sqrt(),
            "stream {column}: variance {variance}"
        );
    }
    assert_ne!(a.column("first.n"), a.column("second.n"));
}

component! {
    /// A sample interval that the user set to zero.
    pub struct BadClock {
        parameters {
            tau: f64 [s] = 0.0,
        }
        samples(tau) {
            d: f64 [-] = 0.0,
        }
        outputs {
            y: f64 [-],
        }
        equations {
            update(d) = d + 1.0;
            y = d;
        }
    }
}

ae::model! {
    struct Clocked { clock: BadClock }
    connect {}
}

#[test]
fn a_sample_interval_that_is_not_positive_is_an_error_naming_the_instance() {
    let mut model = Clocked::default().build().unwrap();
    let err = model
        .simulate(&SimOptions::default(), &["clock.y"])
        .unwrap_err();
    let message = err.to_string();
    assert!(
        matches!(
            err,
            ae::runtime::SimulationError::Solve(SolveError::SampleInterval { .. })
        ),
        "{message}"
    );
    assert_eq!(
        message,
        "clock: sample interval tau = 0 at t = 0 s; it must be positive and finite"
    );
}

component! {
    /// A relay with hysteresis on a source that no state follows: on when
    /// `u = sin t` rises through `hi`, off when it falls through `lo`.
    pub struct Relay {
        parameters {
            hi: f64 [-] = 0.5,
            lo: f64 [-] = -0.5,
        }
        switches {
            /// 1 when on
            on: f64 [-] = 0.0,
        }
        outputs {
            /// The relay's state
            y: f64 [-],
        }
        equations {
            let u = sin(t);
            crossing(on) = rising(if on == 0.0 { u - hi } else { lo - u });
            update(on) = 1.0 - on;
            y = on;
        }
    }
}

ae::model! {
    struct Relayed { relay: Relay }
    connect {}
}

#[test]
fn a_relay_without_states_sees_every_crossing() {
    // Expected (closed form): on at pi/6 and 13 pi/6 (sin t rising through 0.5), off
    // at 7 pi/6 and 19 pi/6 (falling through -0.5). With no state to control the step,
    // steps are held to dt_out (0.1 s here), shorter than each excursion.
    use std::f64::consts::PI;
    let expected = [PI / 6.0, 7.0 * PI / 6.0, 13.0 * PI / 6.0, 19.0 * PI / 6.0];
    for method in [Method::Gear, Method::DormandPrince] {
        let mut model = Relayed::default().build().unwrap();
        let run = model
            .simulate(&options(method, 10.5, 0.1), &["relay.y"])
            .unwrap();
        let times: Vec<f64> = run.events.iter().map(|e| e.t).collect();
        assert_eq!(times.len(), 4, "{method:?}: {times:?}");
        for (t, e) in times.iter().zip(expected) {
            assert!((t - e).abs() < 1e-12, "{method:?}: {times:?}");
        }
    }
}

#[test]
fn sample_states_are_signals_with_settable_initial_values() {
    // Expected: the hold's sample state is recorded like an output, under its path;
    // its initial value, set by name, is what the first sample overwrites (the sample
    // at t = 0 takes w = 0.25), so the record at t = 0 shows 0.25 (after the instant).
    let mut model = HeldPlant::default().build().unwrap();
    model.set_initial("hold.held", &[3.0]).unwrap();
    model.set_input("hold.w", &[0.25]).unwrap();
    let run = model
        .simulate(&options(Method::Gear, 0.2, 0.1), &["hold.held"])
        .unwrap();
    assert_eq!(run.history.names, ["hold.held"]);
    assert_eq!(run.history.rows[0], [0.25]);
    let error = model.signal("hold.nothing").unwrap_err();
    assert_eq!(
        error.to_string(),
        "component `hold` (Hold) has no output, state or sample state named `nothing`"
    );
}

component! {
    /// Counts its samples, every `tau`, and integrates a constant (so that there is a
    /// continuous state to step).
    pub struct Counter {
        parameters {
            /// Sample interval
            tau: f64 [s] = 0.02,
        }
        states {
            /// The time, integrated
            clock: f64 [s] = 0.0,
        }
        samples(tau) {
            /// Samples taken
            n: f64 [-] = 0.0,
        }
        equations {
            der(clock) = 1.0;
            update(n) = n + 1.0;
        }
    }
}

ae::model! {
    /// Two counters at 0.02 and 0.05 s: their samples coincide every 0.1 s, where
    /// 0.02 k and 0.05 j may differ by an ulp (0.02 * 15 = 0.3, but 0.05 * 6 =
    /// 0.30000000000000004).
    pub struct TwoRates { fast: Counter, slow: Counter }
    connect {}
}

#[test]
fn samplers_at_commensurate_rates_sample_together_where_their_times_round_apart() {
    // Expected: over 0..20 s, 20/0.02 + 1 = 1001 samples of the fast counter and
    // 20/0.05 + 1 = 401 of the slow one (the first at t = 0), under every method; the
    // instants where both sample are one instant (1001 + 401 - 201 = 1201 in all), not
    // two an ulp apart with no step between them (the run used to stop with "step size
    // 5.6e-17 too small at t = 0.30000000000000004 s").
    for method in [
        Method::Gear,
        Method::DormandPrince,
        Method::Rk4 { step: 0.01 },
    ] {
        let mut model = TwoRates::default().build().unwrap();
        model.set_parameter("slow", "tau", &[0.05]).unwrap();
        let run = model
            .simulate(&options(method, 20.0, 0.1), &["fast.n", "slow.n"])
            .unwrap();
        let last = run.history.rows.last().unwrap();
        assert_eq!(last, &[1001.0, 401.0], "{method:?}");
        assert_eq!(run.stats.samples, 1201, "{method:?}");
    }
}
