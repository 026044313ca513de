//! The hybrid rules of `events.rs` against closed forms, on hand-written systems:
//! directed crossings and resets (a bouncing ball), cascades at one instant, a
//! chattering switch, and sample times.

use faer::MatMut;

use super::*;
use crate::component::Direction;
use crate::ode::OdeSystem;

const G: f64 = 9.81;
const RESTITUTION: f64 = 0.9;
const DROP_HEIGHT: f64 = 10.0;

/// A ball `h' = v`, `v' = -sign * g`, bouncing (`v <- -e v`) where its crossing function
/// `sign * h` crosses zero in `direction`: `sign = 1` is a ball dropped onto a floor at
/// `h = 0`, `sign = -1` a ball "dropped" upwards onto a ceiling (approached from below).
struct Ball {
    sign: f64,
    direction: Direction,
}

impl OdeSystem for Ball {
    fn len(&self) -> usize {
        2
    }
    fn rhs(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = x[1];
        dx[1] = -self.sign * G;
    }
    fn jacobian(&mut self, _t: f64, _x: &[f64], mut jac: MatMut<'_, f64>) {
        jac.fill(0.0);
        jac[(0, 1)] = 1.0;
    }
    fn n_events(&self) -> usize {
        1
    }
    fn event_directions(&self) -> Vec<Direction> {
        vec![self.direction]
    }
    fn events(&mut self, _t: f64, x: &[f64], g: &mut [f64]) {
        // Written the obvious way: the height itself (the surface is at h = 0).
        g[0] = x[0];
    }
    fn apply_events(
        &mut self,
        _t: f64,
        x: &mut [f64],
        fired: &[bool],
        _sample: bool,
    ) -> Result<(), SolveError> {
        if fired[0] {
            x[1] *= -RESTITUTION;
        }
        Ok(())
    }
}

/// Closed-form impact times of a ball dropped from rest at height `DROP_HEIGHT` under
/// `g`, with restitution `e`: `t1 = sqrt(2 h0 / g)`, then each flight lasts
/// `2 e^k t1` (the rebound speed is `e^k g t1`).
fn impact_times(count: usize) -> Vec<f64> {
    let t1 = (2.0 * DROP_HEIGHT / G).sqrt();
    let mut times = vec![t1];
    for k in 1..count {
        let last = times[k - 1];
        times.push(last + 2.0 * RESTITUTION.powi(k as i32) * t1);
    }
    times
}

#[test]
fn bouncing_ball_matches_the_closed_form_impact_times() {
    // Expected: impacts at the closed-form times to 1e-9 s, for a floor approached from
    // above (falling or either-direction crossing) and a ceiling approached from below
    // (rising or either), under Gear and DOPRI5; the ball never goes through.
    let expected = impact_times(10);
    let t_stop = 0.5 * (expected[9] + expected[9] + 2.0 * RESTITUTION.powi(10) * expected[0]);
    let cases = [
        (1.0, Direction::Falling),
        (1.0, Direction::Either),
        (-1.0, Direction::Rising),
        (-1.0, Direction::Either),
    ];
    for method in [Method::Gear, Method::DormandPrince] {
        for (sign, direction) in cases {
            let mut ball = Ball { sign, direction };
            let opts = SimOptions {
                t_stop,
                dt_out: 0.01,
                method,
                rtol: 1e-12,
                atol: 1e-12,
                ..SimOptions::default()
            };
            let x0 = [sign * DROP_HEIGHT, 0.0];
            let mut lowest = f64::INFINITY;
            let summary = simulate(&mut ball, &x0, &opts, |_, _, x| {
                lowest = lowest.min(sign * x[0]);
            })
            .unwrap();
            let times: Vec<f64> = summary.events.iter().map(|e| e.t).collect();
            let worst = times
                .iter()
                .zip(&expected)
                .map(|(t, e)| (t - e).abs())
                .fold(0.0, f64::max);
            println!(
                "ball {method:?} sign {sign} {direction:?}: {} impacts, worst error {worst:e} s, \
                 {} steps",
                times.len(),
                summary.stats.steps
            );
            assert_eq!(times.len(), 10, "{method:?} {direction:?}: {times:?}");
            assert!(worst < 1e-9, "{method:?} {direction:?}: {times:?}");
            assert!(
                lowest > -1e-9,
                "{method:?} {direction:?}: went through to {lowest}"
            );
        }
    }
}

/// A step at `t = 1` (switch 0) feeding a latch (switch 1) whose function is
/// `y - 0.5` while unlatched, with `y` the step's output (0, then 1): the step's update
/// pushes the latch's function across zero at the same instant.
struct StepAndLatch {
    stepped: bool,
    latched: bool,
    latch_time: Option<f64>,
}

impl OdeSystem for StepAndLatch {
    fn len(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, _x: &[f64], dx: &mut [f64]) {
        dx[0] = if self.latched { 1.0 } else { 0.0 };
    }
    fn jacobian(&mut self, _t: f64, _x: &[f64], mut jac: MatMut<'_, f64>) {
        jac[(0, 0)] = 0.0;
    }
    fn n_events(&self) -> usize {
        2
    }
    fn events(&mut self, t: f64, _x: &[f64], g: &mut [f64]) {
        let y = if self.stepped { 1.0 } else { 0.0 };
        g[0] = if self.stepped { -1.0 } else { t - 1.0 };
        g[1] = if self.latched { -1.0 } else { y - 0.5 };
    }
    fn apply_events(
        &mut self,
        t: f64,
        _x: &mut [f64],
        fired: &[bool],
        _sample: bool,
    ) -> Result<(), SolveError> {
        self.stepped |= fired[0];
        if fired[1] {
            self.latched = true;
            self.latch_time = Some(t);
        }
        Ok(())
    }
}

#[test]
fn a_crossing_pushed_across_zero_by_another_update_fires_at_the_same_instant() {
    // Expected (issue 5, defect 1): the latch fires at t = 1 exactly, in the round
    // after the step's, so x = t - 1 afterwards: x(3) = 2.
    for method in [
        Method::Gear,
        Method::DormandPrince,
        Method::Rk4 { step: 0.01 },
    ] {
        let mut sys = StepAndLatch {
            stepped: false,
            latched: false,
            latch_time: None,
        };
        let opts = SimOptions {
            t_stop: 3.0,
            method,
            rtol: 1e-10,
            atol: 1e-12,
            ..SimOptions::default()
        };
        let summary = simulate(&mut sys, &[0.0], &opts, |_, _, _| {}).unwrap();
        let latch = sys.latch_time.expect("the latch never fired");
        assert!(
            (latch - 1.0).abs() < 1e-14,
            "{method:?}: latched at {latch}"
        );
        assert_eq!(summary.events.len(), 2, "{method:?}");
        assert_eq!(summary.events[0].t, summary.events[1].t);
        assert_eq!(summary.stats.events, 1, "one instant, two rounds");
        assert!(
            (summary.final_state[0] - 2.0).abs() < 1e-9,
            "{method:?}: x(3) = {}",
            summary.final_state[0]
        );
    }
}

/// Two relays that keep re-arming each other: relay `a` fires at `t = 0.5`; every
/// firing of one pushes the other's function across zero, so the instant never settles.
struct Chatter {
    fired_a: u32,
    fired_b: u32,
}

impl OdeSystem for Chatter {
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
        let (a, b) = (self.fired_a, self.fired_b);
        g[0] = match (a, b) {
            (0, 0) => t - 0.5,
            _ if a == b => 1.0,
            _ => -1.0,
        };
        g[1] = if a > b { 1.0 } else { -1.0 };
    }
    fn apply_events(
        &mut self,
        _t: f64,
        _x: &mut [f64],
        fired: &[bool],
        _sample: bool,
    ) -> Result<(), SolveError> {
        self.fired_a += u32::from(fired[0]);
        self.fired_b += u32::from(fired[1]);
        Ok(())
    }
    fn event_name(&self, i: usize) -> String {
        ["relay.a", "relay.b"][i].to_string()
    }
}

#[test]
fn a_chattering_switch_is_an_error_naming_it() {
    // Expected: at t = 0.5 the relays fire alternately, one per round, until the
    // bound of 100 rounds; round 101 would fire relay a again (rounds 1, 3, ... are a's).
    let opts = SimOptions {
        t_stop: 1.0,
        ..SimOptions::default()
    };
    let mut sys = Chatter {
        fired_a: 0,
        fired_b: 0,
    };
    let err = simulate(&mut sys, &[0.0], &opts, |_, _, _| {}).unwrap_err();
    match err {
        SolveError::Chattering { t, switch, rounds } => {
            assert!((t - 0.5).abs() < 1e-12, "t = {t}");
            assert_eq!(switch, "relay.a");
            assert_eq!(rounds, 100);
        }
        other => panic!("expected Chattering, got {other:?}"),
    }
    assert_eq!((sys.fired_a, sys.fired_b), (50, 50));
}

/// `x' = -x + u` with `u` held, and the difference equation `u[k+1] = 0.5 u[k] + 1`
/// sampled every `TAU` from `t = 0` (the sample at `t = 0` included).
struct SampledLag {
    u: f64,
    taken: u32,
    samples: Vec<(f64, f64)>,
}

const TAU: f64 = 0.1;

impl OdeSystem for SampledLag {
    fn len(&self) -> usize {
        1
    }
    fn rhs(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) {
        dx[0] = -x[0] + self.u;
    }
    fn jacobian(&mut self, _t: f64, _x: &[f64], mut jac: MatMut<'_, f64>) {
        jac[(0, 0)] = -1.0;
    }
    fn apply_events(
        &mut self,
        t: f64,
        x: &mut [f64],
        _fired: &[bool],
        sample: bool,
    ) -> Result<(), SolveError> {
        if sample && f64::from(self.taken) * TAU <= t {
            self.samples.push((t, x[0]));
            self.u = 0.5 * self.u + 1.0;
            self.taken += 1;
        }
        Ok(())
    }
    fn next_sample(&self) -> Option<f64> {
        Some(f64::from(self.taken) * TAU)
    }
}

#[test]
fn samples_land_exactly_and_the_state_matches_the_exact_discretisation() {
    // Expected (closed form): with u held over each interval,
    // x[k+1] = e^-TAU x[k] + (1 - e^-TAU) u[k+1], u[k+1] = 0.5 u[k] + 1, u[-1] = 0.
    for method in [
        Method::Gear,
        Method::DormandPrince,
        Method::Rk4 { step: 0.01 },
    ] {
        let mut sys = SampledLag {
            u: 0.0,
            taken: 0,
            samples: Vec::new(),
        };
        let opts = SimOptions {
            t_stop: 2.0,
            method,
            rtol: 1e-10,
            atol: 1e-12,
            ..SimOptions::default()
        };
        let summary = simulate(&mut sys, &[0.0], &opts, |_, _, _| {}).unwrap();
        // Samples at 0, 0.1, ..., 2.0 (the one at t_stop included).
        assert_eq!(sys.samples.len(), 21, "{method:?}");
        assert_eq!(summary.stats.samples, 21);
        let (mut x, mut u) = (0.0, 0.0);
        let decay = (-TAU).exp();
        let mut worst: f64 = 0.0;
        for (k, &(t, x_sim)) in sys.samples.iter().enumerate() {
            assert_eq!(t, k as f64 * TAU, "{method:?}: sample {k} at {t}");
            worst = worst.max((x_sim - x).abs());
            u = 0.5 * u + 1.0;
            x = decay * x + (1.0 - decay) * u;
        }
        let tolerance = if let Method::Rk4 { .. } = method {
            1e-9
        } else {
            1e-8
        };
        println!(
            "sampled lag {method:?}: worst {worst:e}, {} steps",
            summary.stats.steps
        );
        assert!(worst < tolerance, "{method:?}: {worst:e}");
    }
}

/// `x' = 1`: its crossing function `x - c` crosses at `t = c`, exactly representable.
struct Ramp {
    c: f64,
}

impl OdeSystem for Ramp {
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
        1
    }
    fn events(&mut self, _t: f64, x: &[f64], g: &mut [f64]) {
        g[0] = x[0] - self.c;
    }
}

#[test]
fn crossings_are_located_to_a_few_ulps() {
    // Expected: the root of the dense output (exact for x = t) at t = c, to at most
    // 4 ulps of c (issue 5: the bracket's far end used to be 1e-12 relative away).
    for method in [
        Method::Gear,
        Method::DormandPrince,
        Method::Rk4 { step: 0.07 },
    ] {
        for c in [0.3, 1.7, 123.456] {
            let opts = SimOptions {
                t_stop: 2.0 * c,
                method,
                ..SimOptions::default()
            };
            let summary = simulate(&mut Ramp { c }, &[0.0], &opts, |_, _, _| {}).unwrap();
            let t = summary.events[0].t;
            let ulps = (t - c).abs() / (c * f64::EPSILON);
            assert!(ulps <= 4.0, "{method:?}, c = {c}: t = {t} ({ulps} ulps)");
        }
    }
}
