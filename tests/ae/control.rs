//! Loops opened at a connection (`cut`, `open_loop`, `open_loop_sampled`), states
//! frozen for analysis, deadbeat states of a sampled-data model, and demo 2 (yaw
//! damper and roll controller) against the guide's statements.

use ae::components::blocks::{Gain, Lag, SampleHold};
use ae::demos::{data_dir, demo2};
use ae::runtime::{Method, ModelError, SimOptions};
use nalgebra::Complex;

ae::model! {
    /// A lag `1/(s + 1)` under proportional feedback `u = k y` (k = -2: negative).
    struct Proportional { lag: Lag, k: Gain }
    connect {
        lag.y => k.u;
        k.y => lag.u;
    }
}

ae::model! {
    /// The same loop with the output sampled and held every tau before the gain.
    struct Sampled { lag: Lag, hold: SampleHold, k: Gain }
    connect {
        lag.y => hold.u;
        hold.y => k.u;
        k.y => lag.u;
    }
}

fn tight(t_stop: f64) -> SimOptions {
    SimOptions {
        t_stop,
        dt_out: 0.5,
        method: Method::Gear,
        rtol: 1e-10,
        atol: 1e-12,
        ..SimOptions::default()
    }
}

#[test]
fn a_loop_opened_at_an_input_is_its_analytic_loop_transfer() {
    // Expected (by hand): cut at lag.u, the signal returned there is k.y = -2 y, so
    // G = -2/(s + 1) and L = -G = 2/(s + 1). |L| = 1 at w = sqrt(3) with phase -60
    // degrees: phase margin 120; the phase never reaches -180: no gain margin.
    let mut model = Proportional::default().build().unwrap();
    model.set_parameter("k", "k", &[-2.0]).unwrap();
    let x0 = model.initial_state().to_vec();
    let l = model.open_loop(0.0, &x0, "lag.u").unwrap();
    assert_eq!(
        (l.input_names[0].as_str(), l.output_names[0].as_str()),
        ("lag.u", "k.y")
    );
    let omega = [0.1, 0.5, 2.0, 10.0];
    let response = l.frequency_response("lag.u", "k.y", &omega).unwrap();
    for (&w, g) in omega.iter().zip(&response.response) {
        let expected = Complex::new(2.0, 0.0) / Complex::new(1.0, w);
        assert!((g - expected).norm() < 1e-12, "w = {w}: {g} vs {expected}");
    }
    let margins = l.margins("lag.u", "k.y", 0.01, 100.0).unwrap();
    assert!((margins.gain_crossover.unwrap() - 3f64.sqrt()).abs() < 1e-9);
    assert!((margins.phase_margin_deg.unwrap() - 120.0).abs() < 1e-7);
    assert_eq!(margins.gain_margin_db, None);
    // The link is back: the closed loop decays as e^(-3 t) from x(0) = 1.
    model.set_initial("lag.x", &[1.0]).unwrap();
    let run = model.simulate(&tight(1.0), &["lag.y"]).unwrap();
    let last = run.history.rows.last().unwrap()[0];
    assert!((last - (-3.0f64).exp()).abs() < 1e-8, "{last}");
}

#[test]
fn a_sampled_loop_opened_at_a_held_signal_is_its_exact_discrete_loop_transfer() {
    // Expected (by hand, ZOH of 1/(s + 1) over tau = 0.1): with w held over each
    // interval, y[k+1] = a y[k] + (1 - a) w[k], a = e^(-tau), and the gain returns
    // -2 y[k+1] over the next interval, so L(z) = 2 (1 - a) z / (z (z - a)) after the
    // shift to "held after the sample": L(z) = 2 (1 - a) / (z - a).
    let tau: f64 = 0.1;
    let mut model = Sampled::default().build().unwrap();
    model.set_parameter("k", "k", &[-2.0]).unwrap();
    model.set_input("hold.tau", &[tau]).unwrap();
    let x0 = model.initial_state().to_vec();
    let l = model.open_loop_sampled(0.0, &x0, "lag.u").unwrap();
    let a = (-tau).exp();
    let omega = [0.1, 1.0, 5.0, 20.0];
    let response = l.frequency_response("lag.u", "k.y", &omega).unwrap();
    for (&w, g) in omega.iter().zip(&response.response) {
        let z = Complex::from_polar(1.0, w * tau);
        let expected = Complex::new(2.0 * (1.0 - a), 0.0) / (z - a);
        assert!((g - expected).norm() < 1e-12, "w = {w}: {g} vs {expected}");
    }
    // Cut where the returned signal is continuous (the lag's output into the hold):
    // refused, naming the state it follows.
    let error = model.open_loop_sampled(0.0, &x0, "hold.u").unwrap_err();
    assert!(error.to_string().contains("lag.x"), "{error}");
    // ... but the continuous quick look is defined there: L = -(-2 * 1/(s+1) * hold
    // lag) at w = 0 is 2.
    let quick = model.open_loop(0.0, &x0, "hold.u").unwrap();
    let dc = quick
        .frequency_response("hold.u", "lag.y", &[1e-9])
        .unwrap();
    assert!((dc.response[0].re - 2.0).abs() < 1e-6, "{:?}", dc.response);
}

#[test]
fn cutting_and_reconnecting_are_checked_and_leave_the_model_as_it_was() {
    // Expected: a cut input is free (settable, an input of B), an unconnected input or
    // one not cut is refused by name, and after `reconnect` a run is bit for bit the
    // run before the cut.
    let mut model = Proportional::default().build().unwrap();
    model.set_parameter("k", "k", &[-2.0]).unwrap();
    model.set_initial("lag.x", &[1.0]).unwrap();
    let before = model.simulate(&tight(2.0), &["lag.y"]).unwrap();
    assert_eq!(model.cut("lag.u").unwrap(), ["k.y"]);
    let error = model.cut("lag.u").unwrap_err();
    assert_eq!(
        error,
        ModelError::NotConnected {
            input: "lag.u".into()
        }
    );
    model.set_input("lag.u", &[0.0]).unwrap();
    let open = model.simulate(&tight(2.0), &["lag.y"]).unwrap();
    // Open loop: the lag alone decays as e^-t.
    let last = open.history.rows.last().unwrap()[0];
    assert!((last - (-2.0f64).exp()).abs() < 1e-8, "{last}");
    model.reconnect("lag.u").unwrap();
    assert_eq!(
        model.reconnect("lag.u").unwrap_err().to_string(),
        "input lag.u was not cut: there is no link to restore"
    );
    let after = model.simulate(&tight(2.0), &["lag.y"]).unwrap();
    assert_eq!(before.history.rows, after.history.rows);
}

ae::model! {
    /// A lag sampled twice in a chain (a sampler and a delay behind it), open loop.
    struct Chain { lag: Lag, h1: SampleHold, h2: SampleHold }
    connect {
        lag.y => h1.u;
        h1.y => h2.u;
    }
}

#[test]
fn a_chain_of_samplers_is_deadbeat_and_has_no_s_plane_mode() {
    // Expected: F = [[a, 0, 0], [1, 0, 0], [0, 1, 0]] (a = e^(-tau)), a Jordan block
    // of size 2 at z = 0 behind the lag: eigenvalues a, 0, 0 exactly; the only s-plane
    // mode is the lag's -1.
    let mut model = Chain::default().build().unwrap();
    let x0 = model.initial_state().to_vec();
    let sampled = model.linearize_sampled(0.0, &x0, &[], &[]).unwrap();
    let z = sampled.z_eigenvalues();
    assert_eq!(z.iter().filter(|z| z.norm() == 0.0).count(), 2, "{z:?}");
    let modes = sampled.modes();
    assert_eq!(modes.len(), 1);
    assert!((modes[0].real + 1.0).abs() < 1e-12, "{modes:?}");
    assert!(sampled.mode_table().contains("and 2 deadbeat"));
    // The lag has dynamics of its own; the samplers, overwritten, do not.
    assert_eq!(sampled.recurrent(), [true, false, false]);
}

#[test]
fn participation_factors_name_the_state_an_eigenvalue_belongs_to() {
    // Expected (by hand): A = [[-1, 1], [0, -2]]. For -1 the right eigenvector is
    // (1, 0) and the left (1, 1): participation (1, 0). For -2 the right is (1, -1),
    // the left (0, 1): participation (0, 1). Exact however the states are scaled.
    let a = ae::runtime::nalgebra::DMatrix::from_row_slice(2, 2, &[-1.0, 1.0, 0.0, -2.0]);
    let p1 = ae::runtime::linear::participation_in(&a, Complex::new(-1.0, 0.0)).unwrap();
    let p2 = ae::runtime::linear::participation_in(&a, Complex::new(-2.0, 0.0)).unwrap();
    assert!((p1[0] - 1.0).abs() < 1e-9 && p1[1].abs() < 1e-9, "{p1:?}");
    assert!(p2[0].abs() < 1e-9 && (p2[1] - 1.0).abs() < 1e-9, "{p2:?}");
    // Scaling the second state by 1000 changes nothing.
    let scaled = ae::runtime::nalgebra::DMatrix::from_row_slice(2, 2, &[-1.0, 1e-3, 0.0, -2.0]);
    let q1 = ae::runtime::linear::participation_in(&scaled, Complex::new(-1.0, 0.0)).unwrap();
    assert!((q1[0] - 1.0).abs() < 1e-9, "{q1:?}");
}

#[test]
fn a_frozen_state_leaves_the_linear_model_and_comes_back() {
    // Expected: demo 2 has demo 1's 8 airframe states, the yaw integrator and its
    // sample states; freezing the longitudinal 4 (as `demo2::build` does) leaves them
    // out of A, listed as frozen, and unfreezing brings them back.
    let mut model = demo2::build(&data_dir()).unwrap();
    let x0 = model.initial_state().to_vec();
    let frozen = model.linearize(0.0, &x0, &[], &[]).unwrap();
    assert!(frozen
        .frozen_states
        .iter()
        .any(|s| s == "air.ll.st(1) (frozen, held at its value)"));
    model.unfreeze(demo2::LONGITUDINAL).unwrap();
    let all = model.linearize(0.0, &x0, &[], &[]).unwrap();
    assert_eq!(all.n_states(), frozen.n_states() + 4);
    assert!(model.freeze("air.ll.nope").is_err());
}

/// Demo 2 at its shipped data: the commanded turn (wind off).
fn turn() -> ae::runtime::Simulation {
    let mut model = demo2::build(&data_dir()).unwrap();
    demo2::Scenario::Turn.apply(&mut model).unwrap();
    let options = SimOptions {
        t_stop: 61.0,
        dt_out: 0.5,
        rtol: 1e-8,
        atol: 1e-10,
        ..SimOptions::default()
    };
    model.simulate(&options, &demo2::SIGNALS).unwrap()
}

#[test]
fn demo2s_turn_is_coordinated_as_the_guide_says() {
    // Expected (guide, Example 2, Figure 19): for a 0.25 rad roll command the roll
    // angle settles very close to the command, the yaw rate near 0.01 rad/s, the
    // sideslip small. Checked against the coordinated turn, r = g tan(phi) / U0
    // (Etkin & Reid), within 5 %; the guide's 0.01 within 10 %; phi within 0.01 rad
    // of the command; |beta| below 1 degree.
    let run = turn();
    let at_end = |name: &str| *run.history.column(name).unwrap().last().unwrap();
    let (phi, r) = (at_end("air.ld.phi"), at_end("air.ld.r"));
    let coordinated = 9.8 * phi.tan() / 235.92;
    assert!(
        (r - coordinated).abs() < 0.05 * coordinated,
        "r {r} vs {coordinated}"
    );
    assert!((r - 0.01).abs() < 0.001, "r {r}");
    assert!((phi - 0.25).abs() < 0.01, "phi {phi}");
    let beta = run.history.column("air.ld.bet").unwrap();
    let worst = beta.iter().fold(0.0f64, |m, b| m.max(b.abs()));
    assert!(worst < 1f64.to_radians(), "max |beta| {worst}");
}

#[test]
fn demo2s_loops_have_the_guides_margins_and_sampling_changes_little() {
    // Expected (guide, Example 2): the yaw damper's open loop has an infinite gain
    // margin and a phase margin of about 90 degrees (77 here, within 15), the roll
    // loop "acceptable" margins (above 45 degrees); the closed-loop response from
    // side gust to sampled lateral acceleration changes little from 100 Hz to 10 Hz
    // sampling (Figure 20): within 1 dB below 1 rad/s (0.59 dB at most, at the Dutch
    // roll).
    let mut model = demo2::build(&data_dir()).unwrap();
    let x0 = model.initial_state().to_vec();
    let yaw = model.open_loop_sampled(0.0, &x0, demo2::YAW_LOOP).unwrap();
    let m = yaw
        .margins("air.ld.dr", "yaw.kr.y", 0.01, std::f64::consts::PI / 0.05)
        .unwrap();
    let pm = m.phase_margin_deg.unwrap();
    assert!((pm - 90.0).abs() < 15.0, "yaw phase margin {pm}");
    assert_eq!(m.gain_margin_db, None, "{m:?}");
    let roll = model.open_loop_sampled(0.0, &x0, demo2::ROLL_LOOP).unwrap();
    let m = roll
        .margins("air.ld.da", "roll.law.y", 0.01, std::f64::consts::PI / 0.05)
        .unwrap();
    assert!(m.phase_margin_deg.unwrap() > 45.0, "{m:?}");
    let omega = ae::runtime::linear::log_frequencies(0.01, 1.0, 50);
    let mut db = Vec::new();
    for tau in [0.01, 0.1] {
        model.set_parameter("t05", "c", &[tau]).unwrap();
        model.outputs_at(0.0, &x0).unwrap();
        model.cut("air.ld.wm").unwrap();
        let sampled = model
            .linearize_sampled(
                0.0,
                &x0,
                &[demo2::GUST_INPUT],
                &[demo2::LATERAL_ACCELERATION],
            )
            .unwrap();
        model.reconnect("air.ld.wm").unwrap();
        let response = sampled
            .frequency_response(demo2::GUST_INPUT, demo2::LATERAL_ACCELERATION, &omega)
            .unwrap();
        db.push(response.magnitude_db());
    }
    let worst = (0..omega.len())
        .map(|k| (db[0][k] - db[1][k]).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1.0, "largest change {worst} dB");
}
