//! EN (`ae::components::Engine`, the first-order lag engine) against its data sheet
//! and the closed form of a first-order lag:
//!
//! - the step response `TH(t) = TP TMX + (TH(0) - TP TMX) e^(-t/TC)` simulated;
//! - `F = (TH, 0, 0)`, `FN = (TPN TMX, 0, 0)`, `DF = F - FN`, `TH(0) = TPN TMX`;
//! - the generated Jacobian against central differences at seeded random points;
//! - benchmark B1's four engines on XF mounts at y = (-21, -12, 12, 21) m, summed by two
//!   chains of two vector summers (the guide's example 5), simulated: total force and
//!   moment against the closed forms `sum T_j` and `-sum y_j T_j` about z.

use ae::components::{Engine, ForceTransform, VectorSummer};
use ae::runtime::check::component_jacobian;
use ae::runtime::{Component, Method, ParameterError, SimOptions};
use rand::{Rng, SeedableRng};

/// Benchmark B1's engine: TP = TPN = 0.65, TMX = 70,000 N, TC = 1 s, TH(0) = 45,500 N.
const TMX: f64 = 70000.0;
const TH0: f64 = 45500.0;

/// The closed form of `TH' = (TP TMX - TH)/TC` from `TH(0) = th0`.
fn lag(t: f64, th0: f64, tp: f64, tmx: f64, tc: f64) -> f64 {
    tp * tmx + (th0 - tp * tmx) * (-t / tc).exp()
}

fn tight(t_stop: f64, dt_out: f64) -> SimOptions {
    SimOptions {
        t_stop,
        dt_out,
        method: Method::Gear,
        rtol: 1e-11,
        atol: 1e-8,
        ..SimOptions::default()
    }
}

ae::model! {
    /// One engine alone, its throttle free.
    pub struct OneEngine { en: Engine }
    connect {}
}

#[test]
fn defaults_are_the_guides_and_b1s() {
    // Expected: TMX 70,000 N and TPN 0.65 (the guide's example 5), TP 0.65 and TC 1 s
    // (benchmark B1), so TH(0) = TPN TMX = 45,500 N (B1's T(0)).
    let en = Engine::default();
    assert_eq!(en.parameter("tpn"), Some(vec![0.65]));
    assert_eq!(en.parameter("tmx"), Some(vec![TMX]));
    assert_eq!(en.parameter("tc"), Some(vec![1.0]));
    assert_eq!(Engine::META.input_defaults, &[0.65]);
    assert_eq!(Engine::META.state_initial, &[TH0]);
}

#[test]
fn thrust_starts_at_the_nominal_thrust_of_the_parameters() {
    // Expected: TH(0) = TPN TMX, recomputed whenever TPN or TMX is set (0.4 * 60,000 =
    // 24,000 N), unless TH's initial value was set by name.
    let mut model = OneEngine::default().build().unwrap();
    assert_eq!(model.initial_state(), &[TH0]);
    model.set_parameter("en", "tpn", &[0.4]).unwrap();
    model.set_parameter("en", "tmx", &[60000.0]).unwrap();
    assert_eq!(model.initial_state(), &[24000.0]);
    model.set_initial("en.th", &[1000.0]).unwrap();
    model.set_parameter("en", "tmx", &[50000.0]).unwrap();
    assert_eq!(model.initial_state(), &[1000.0]);
}

#[test]
fn step_response_follows_the_closed_form_of_the_lag() {
    // Expected: TH(t) = TP TMX + (TH(0) - TP TMX) e^(-t/TC), the lag's step response,
    // to 1e-8 relative at rtol 1e-11: B1's engine opened from 0.65 to 0.9, and an
    // engine with TPN 0.3, TMX 120,000 N, TC 2.5 s throttled back to 0.1 (TH(0) =
    // 36,000 N). F(1) is TH, F(2) and F(3) are 0, FN stays at TPN TMX and DF = F - FN.
    for (tpn, tmx, tc, tp) in [(0.65, TMX, 1.0, 0.9), (0.3, 120000.0, 2.5, 0.1)] {
        let mut model = OneEngine::default().build().unwrap();
        model.set_parameter("en", "tpn", &[tpn]).unwrap();
        model.set_parameter("en", "tmx", &[tmx]).unwrap();
        model.set_parameter("en", "tc", &[tc]).unwrap();
        model.set_input("en.tp", &[tp]).unwrap();
        let record = [
            "en.th", "en.f(1)", "en.f(2)", "en.f(3)", "en.fn(1)", "en.df(1)",
        ];
        let run = model.simulate(&tight(10.0, 0.25), &record).unwrap();
        let th0 = tpn * tmx;
        let mut worst: f64 = 0.0;
        for (&t, row) in run.history.time.iter().zip(&run.history.rows) {
            let expected = lag(t, th0, tp, tmx, tc);
            worst = worst.max((row[0] - expected).abs() / expected);
            assert!(
                (row[0] - expected).abs() < 1e-8 * expected,
                "TC {tc}, t = {t}: {} vs {expected}",
                row[0]
            );
            assert_eq!(row[1], row[0], "F(1) = TH");
            assert_eq!((row[2], row[3]), (0.0, 0.0), "F(2), F(3)");
            assert_eq!(row[4], th0, "FN(1) = TPN TMX");
            assert_eq!(row[5], row[0] - th0, "DF(1) = F(1) - FN(1)");
        }
        println!("TC {tc}: worst relative error {worst:.1e}");
    }
}

#[test]
fn outputs_are_the_thrust_its_nominal_value_and_their_difference() {
    // Expected (data sheet, "Theory"): F = (TH, 0, 0), FN = (TPN TMX, 0, 0),
    // DF = F - FN, and TH' = (TP TMX - TH)/TC, at seeded random points.
    let mut rng = rand::rngs::StdRng::seed_from_u64(1494);
    for _ in 0..20 {
        let mut en = Engine::default();
        let (tpn, tmx, tc) = (
            rng.random_range(0.0..1.0),
            rng.random_range(0.0..2e5),
            rng.random_range(0.05..5.0),
        );
        en.set_parameter("tpn", &[tpn]).unwrap();
        en.set_parameter("tmx", &[tmx]).unwrap();
        en.set_parameter("tc", &[tc]).unwrap();
        let (th, tp): (f64, f64) = (rng.random_range(0.0..2e5), rng.random_range(0.0..1.0));
        let mut y = [0.0; 9];
        en.outputs(0.0, &[th], &[], &[tp], &mut y);
        let nominal = tpn * tmx;
        assert_eq!(y, [th, 0.0, 0.0, th - nominal, 0.0, 0.0, nominal, 0.0, 0.0]);
        let mut dx = [0.0];
        en.derivatives(0.0, &[th], &[], &[tp], &mut dx);
        let expected = (tp * tmx - th) / tc;
        assert!((dx[0] - expected).abs() <= 1e-12 * expected.abs().max(1.0));
    }
}

#[test]
fn out_of_range_parameters_are_refused() {
    // Expected: TC > 0 (the lag divides by it), TPN in 0..=1 (a throttle position),
    // TMX >= 0 (0 is a dead engine); a refused value leaves the old one.
    let mut en = Engine::default();
    for (name, value) in [
        ("tc", 0.0),
        ("tc", -1.0),
        ("tpn", 1.5),
        ("tpn", -0.1),
        ("tmx", -1.0),
    ] {
        let error = en.set_parameter(name, &[value]).unwrap_err();
        assert!(
            matches!(error, ParameterError::OutOfRange { .. }),
            "{name} = {value}: {error}"
        );
    }
    assert_eq!(en.parameter("tc"), Some(vec![1.0]));
    en.set_parameter("tmx", &[0.0]).unwrap();
}

#[test]
fn jacobian_matches_central_differences() {
    // Expected: the generated blocks equal central differences (check::component_jacobian)
    // at seeded random points. Structural non-zeros: th' on th and on tp (1 each);
    // f(1) and df(1) on th (2); no output on tp (0).
    let mut rng = rand::rngs::StdRng::seed_from_u64(1520);
    let mut worst: f64 = 0.0;
    for _ in 0..20 {
        let mut en = Engine::default();
        en.set_parameter("tpn", &[rng.random_range(0.0..1.0)])
            .unwrap();
        en.set_parameter("tmx", &[rng.random_range(1e3..2e5)])
            .unwrap();
        en.set_parameter("tc", &[rng.random_range(0.05..5.0)])
            .unwrap();
        let (th, tp) = (rng.random_range(0.0..2e5), rng.random_range(0.0..1.0));
        let check = component_jacobian(&en, 0.0, &[th], &[], &[tp]);
        worst = worst.max(check.max_error);
        assert!(check.max_error < 1e-7, "{}", check.worst);
        assert_eq!(check.entries, 4, "th' on th, tp; f(1), df(1) on th");
    }
    println!("EN: worst Jacobian error {worst:.1e}");
}

ae::model! {
    /// Benchmark B1's four engines, each on an XF mount, the forces and the moments each
    /// summed by two vector summers in a chain (the first adds three engines, the second
    /// the first's sum and the fourth engine), as the guide's example 5 sums them.
    pub struct FourEngines {
        en: [Engine; 4],
        xf: [ForceTransform; 4],
        force: [VectorSummer; 2],
        moment: [VectorSummer; 2],
    }
    connect {
        en[k] => xf[k];
        xf[0].fcg => force[0].u1;
        xf[1].fcg => force[0].u2;
        xf[2].fcg => force[0].u3;
        force[0].y => force[1].u1;
        xf[3].fcg => force[1].u2;
        xf[0].mcg => moment[0].u1;
        xf[1].mcg => moment[0].u2;
        xf[2].mcg => moment[0].u3;
        moment[0].y => moment[1].u1;
        xf[3].mcg => moment[1].u2;
    }
}

#[test]
fn four_engines_sum_to_the_closed_form_force_and_moment() {
    // Expected (benchmark B1): engine j at r_j = (0, y_j, 0), y = (-21, -12, 12, 21) m,
    // thrust (T_j, 0, 0) with T_j(t) the lag's closed form from 45,500 N; total force
    // (sum T_j, 0, 0) and moment sum r_j x (T_j, 0, 0) = (0, 0, -sum y_j T_j). The
    // throttles differ (0.65, 0.8, 0.5, 0: the outboard starboard engine cut at t = 0,
    // as in the guide's example 6) so that the yawing moment, 0 at t = 0 by symmetry,
    // grows; checked at t = 0 and t = 5 s (and every 0.5 s between).
    let arms = [-21.0, -12.0, 12.0, 21.0];
    let throttles = [0.65, 0.8, 0.5, 0.0];
    let mut model = FourEngines::default().build().unwrap();
    for k in 0..4 {
        model
            .set_parameter(&format!("xf[{k}]"), "loc", &[0.0, arms[k], 0.0])
            .unwrap();
        model
            .set_input(&format!("en[{k}].tp"), &[throttles[k]])
            .unwrap();
    }
    model.set_parameter("force[0]", "c3", &[1.0]).unwrap();
    model.set_parameter("moment[0]", "c3", &[1.0]).unwrap();
    let record = [
        "force[1].y(1)",
        "force[1].y(2)",
        "force[1].y(3)",
        "moment[1].y(1)",
        "moment[1].y(2)",
        "moment[1].y(3)",
    ];
    let run = model.simulate(&tight(5.0, 0.5), &record).unwrap();
    assert_eq!(run.history.time.first(), Some(&0.0));
    assert_eq!(run.history.time.last(), Some(&5.0));
    for (&t, row) in run.history.time.iter().zip(&run.history.rows) {
        let thrust: Vec<f64> = throttles
            .iter()
            .map(|&tp| lag(t, TH0, tp, TMX, 1.0))
            .collect();
        let force: f64 = thrust.iter().sum();
        let yawing: f64 = -arms.iter().zip(&thrust).map(|(y, th)| y * th).sum::<f64>();
        assert!(
            (row[0] - force).abs() < 1e-8 * force,
            "t = {t}: X {} vs {force}",
            row[0]
        );
        // The yawing moment is a difference of terms of 1e6 N m: compared to them.
        assert!(
            (row[5] - yawing).abs() < 1e-8 * 21.0 * 4.0 * TH0,
            "t = {t}: N {} vs {yawing}",
            row[5]
        );
        assert_eq!(
            (row[1], row[2], row[3], row[4]),
            (0.0, 0.0, 0.0, 0.0),
            "t = {t}"
        );
        if t == 0.0 {
            assert_eq!(force, 4.0 * TH0);
            assert!(row[5].abs() < 1e-6, "symmetric at t = 0: {}", row[5]);
        }
        if t == 5.0 {
            println!("t = 5 s: X = {} N, N = {} N m", row[0], row[5]);
        }
    }
}
