//! Demo 4 (altitude hold on the linear longitudinal airframe) against the guide's
//! Example 4: its count of 11 eigenvalues, the rate sensor's analytic pair, the 1000 m
//! step and the vertical gust, and the example's JSON report.

use ae::demos::{data_dir, demo4};
use ae::runtime::{Method, SimOptions, Simulation};

/// The rate sensor's pair: -ZET OME +- i OME sqrt(1 - ZET^2), OME = 10, ZET = 0.707.
fn sensor_pair() -> (f64, f64) {
    let (ome, zet): (f64, f64) = (10.0, 0.707);
    (-zet * ome, ome * (1.0 - zet * zet).sqrt())
}

/// The finite s-plane eigenvalues of a sampled linear model.
fn finite(sampled: &ae::runtime::linear::SampledLinearModel) -> Vec<nalgebra::Complex<f64>> {
    sampled
        .s_eigenvalues()
        .into_iter()
        .filter(|s| s.re.is_finite())
        .collect()
}

fn has_pair(eigenvalues: &[nalgebra::Complex<f64>], (re, im): (f64, f64), tol: f64) -> usize {
    eigenvalues
        .iter()
        .filter(|s| (s.re - re).abs() < tol && (s.im.abs() - im).abs() < tol)
        .count()
}

#[test]
fn demo4s_closed_loop_has_the_guides_eleven_modes_and_the_sensor_pair() {
    // Expected (guide, Example 4): "a model with 11 eigenvalues": airframe 4, sensor
    // 2, actuator/control surface 3, altitude integration 1, pitch angle integration
    // 1, with RC's two unused channels frozen. Of the 15 analysed states the other 4
    // are deadbeat, by hand: the held pitch rate and the held command (overwritten at
    // every sample, read by no update) and each Tustin integrator's previous input
    // (its column of F is tau/2 times that of its integral). Stable: every mode in
    // the left half plane but one, exactly neutral, because the measured pitch angle
    // has no reference: an offset of it held by an offset of the measured altitude,
    // theta_m = KALT (h_c - h), with the airframe at trim, is an equilibrium (z = 1
    // to rounding; the guide's demo 3 lists such zeros as 0.00000).
    let mut model = demo4::build(&data_dir()).unwrap();
    let x0 = model.initial_state().to_vec();
    let closed = model.linearize_sampled(0.0, &x0, &[], &[]).unwrap();
    assert_eq!(closed.f.nrows(), 15, "{:?}", closed.state_names);
    let s = finite(&closed);
    assert_eq!(s.len(), 11, "{s:?}");
    assert!(closed.mode_table().contains("and 4 deadbeat"));
    let neutral: Vec<_> = s.iter().filter(|s| s.norm() < 1e-9).collect();
    assert_eq!(neutral.len(), 1, "{s:?}");
    // The slowest of the others is the altitude mode, -0.0158 +- 0.0343i here.
    assert!(s.iter().all(|s| s.norm() < 1e-9 || s.re < -0.015), "{s:?}");
    // The sensor sits inside the pitch loop (the loop feeds back its output), so its
    // pair moves in the closed loop; with every loop opened at the elevator command
    // it is RC's own, analytically.
    let open = model
        .open_loop_sampled(0.0, &x0, demo4::ELEVATOR_LOOP)
        .unwrap();
    assert_eq!(has_pair(&finite(&open), sensor_pair(), 1e-6), 2);
    assert_eq!(has_pair(&s, sensor_pair(), 1e-3), 0, "{s:?}");
    // An unused channel, unfrozen, adds the same analytic pair to the closed loop: it
    // is in no loop (why the guide freezes them).
    model.unfreeze("sensors.rc.inp(1)").unwrap();
    model.unfreeze("sensors.rc.inr(1)").unwrap();
    let unfrozen = model.linearize_sampled(0.0, &x0, &[], &[]).unwrap();
    let s = finite(&unfrozen);
    assert_eq!(s.len(), 13);
    assert_eq!(has_pair(&s, sensor_pair(), 1e-6), 2, "{s:?}");
}

fn run(scenario: demo4::Scenario) -> (Simulation, f64) {
    let mut model = demo4::build(&data_dir()).unwrap();
    scenario.apply(&mut model).unwrap();
    let options = SimOptions {
        t_stop: demo4::T_STOP,
        dt_out: demo4::DT_OUT,
        method: Method::Gear,
        rtol: 1e-8,
        atol: 1e-10,
        ..SimOptions::default()
    };
    let mmx = model.parameter("hold.hy", "mmx").unwrap()[0];
    (model.simulate(&options, &demo4::SIGNALS).unwrap(), mmx)
}

#[test]
fn demo4s_altitude_step_reaches_the_command_within_the_moment_limit() {
    // Expected (guide, Example 4, Figure 34): the 12,200 m to 11,200 m step (-1000 m
    // at t = 1 s) is reached: the measured altitude within 2 % of the command at the
    // end of the 300 s run. The moment never exceeds MMX = 67,500 N m (HY's limit),
    // and the limit is reached: just after the step, with the airframe still at
    // trim, the command is dc = -KP KALT (-1000) ... = -0.15 rad and HY asks
    // KH KP 0.15 = 675,000 N m (by hand), ten times MMX (the guide: "the load at the
    // onset of the step command points out the need for some smoothing").
    let (run, mmx) = run(demo4::Scenario::Step);
    assert_eq!(mmx, 67_500.0);
    let h = run.history.column(demo4::ALTITUDE).unwrap();
    let end = *h.last().unwrap();
    assert!((end + 1000.0).abs() < 20.0, "final altitude {end}");
    let command = run.history.column(demo4::COMMAND).unwrap();
    assert_eq!(*command.last().unwrap(), -1000.0);
    let peak = |name: &str| {
        run.history
            .column(name)
            .unwrap()
            .iter()
            .fold(0.0f64, |m, v| m.max(v.abs()))
    };
    let moment = peak("hold.hy.m");
    assert!(moment <= mmx * (1.0 + 1e-12), "peak moment {moment}");
    assert!(
        (moment - mmx).abs() <= 1e-9 * mmx,
        "the limit is reached: {moment}"
    );
    assert!(peak("hold.hy.mcmd") >= 675_000.0 * (1.0 - 1e-9));
}

#[test]
fn demo4s_vertical_gust_is_brought_back_to_the_commanded_altitude() {
    // Expected (guide, Example 4): with demo 1's vertical gust (10 m/s, 1 - cosine,
    // from t = 1 s) and the command off, "the controller did a reasonable job of
    // returning the aircraft to commanded altitude". The measured altitude peaks at
    // about 21 m within seconds, and what is left decays no slower than the slowest
    // closed-loop mode, -0.0158 +- 0.0343i (the test above): 21 m e^(-0.0158 (300 -
    // 7)) = 0.2 m at 300 s. Allowed: 0.5 m, and below 5 % of the peak.
    let (run, _) = run(demo4::Scenario::Gust);
    let h = run.history.column(demo4::ALTITUDE).unwrap();
    let peak = h.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(peak > 10.0 && peak < 40.0, "peak {peak}");
    let end = *h.last().unwrap();
    assert!(
        end.abs() < 0.5 && end.abs() < 0.05 * peak,
        "final {end}, peak {peak}"
    );
    // The airframe is back at trim (what the loop's equilibrium requires).
    for (name, tol) in [("air.ll.du", 0.05), ("air.ll.w", 0.01), ("air.ll.dt", 1e-3)] {
        let last = *run.history.column(name).unwrap().last().unwrap();
        assert!(last.abs() < tol, "{name} {last}");
    }
}

#[test]
fn demo4s_kinematic_altitude_in_the_loop_is_unstable_for_either_sign_of_kalt() {
    // Expected (by hand, from LL's A and B at case 3): the transfer function from DE
    // to the kinematic altitude rate U0 theta - W has a zero at +0.00165 1/s (holding
    // the altitude with the elevator at fixed throttle leaves a divergent speed mode),
    // so with that altitude in the loop the root from the altitude integrator is
    // trapped between 0 and +0.00165 for the stabilising sign (KALT > 0 here), and the
    // guide's KALT < 0 is positive feedback. Hence demo 4 integrates -W, as the guide.
    let mut model = demo4::build(&data_dir()).unwrap();
    let x0 = model.initial_state().to_vec();
    let u0 = model.parameter("air.ll", "u0").unwrap()[0];
    model.set_parameter("sensors.hdot", "c2", &[u0]).unwrap();
    for kalt in [0.0005, -0.0005] {
        model.set_parameter("hold.kalt", "k", &[kalt]).unwrap();
        let s = finite(&model.linearize_sampled(0.0, &x0, &[], &[]).unwrap());
        let unstable: Vec<_> = s.iter().filter(|s| s.re > 1e-9).collect();
        assert!(!unstable.is_empty(), "KALT {kalt}: {s:?}");
        if kalt > 0.0 {
            assert_eq!(unstable.len(), 1, "{s:?}");
            assert!(unstable[0].im == 0.0 && unstable[0].re < 0.00166, "{s:?}");
        }
    }
}

#[test]
fn demo4s_example_writes_the_eigenvalues_and_the_final_altitude_as_json() {
    // Expected: the example's run (demo4::run, which its main calls) writes its six
    // files and a JSON report whose closed-loop eigenvalues are the 11 of the first
    // test and whose step.final_altitude_m is the measured altitude at the end of the
    // step run, within 2 % of the -1000 m command; the printout says 11 finite
    // eigenvalues. A run length that is not one is refused before anything is written.
    let dir = std::env::temp_dir().join(format!("ae-demo4-json-{}", std::process::id()));
    let json = dir.join("report").join("demo4.json");
    let options = demo4::Options {
        out: dir.join("out"),
        json: Some(json.clone()),
        ax: Vec::new(),
        t_stop: demo4::T_STOP,
    };
    let mut printed = Vec::new();
    let mut messages = Vec::new();
    let report = demo4::run(&options, &mut printed, &mut |m| {
        messages.push(m.to_string())
    })
    .unwrap();
    let printed = String::from_utf8(printed).unwrap();
    assert!(printed.contains("11 finite eigenvalues"), "{printed}");
    assert_eq!(messages.len(), 2, "{messages:?}");
    for file in demo4::FILES {
        assert!(options.out.join(file).is_file(), "{file}");
    }
    let value: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let eigenvalues = value["closed_loop"]["eigenvalues"].as_array().unwrap();
    assert_eq!(eigenvalues.len(), 11);
    let pairs: Vec<[f64; 2]> = eigenvalues
        .iter()
        .map(|e| [e[0].as_f64().unwrap(), e[1].as_f64().unwrap()])
        .collect();
    // serde_json reads back the shortest round-trip form to within an ulp.
    let same = |a: f64, b: f64| (a - b).abs() <= 4.0 * f64::EPSILON * a.abs().max(1e-300);
    assert_eq!(pairs.len(), report.closed_loop.eigenvalues.len());
    for (a, b) in pairs.iter().zip(&report.closed_loop.eigenvalues) {
        assert!(same(a[0], b[0]) && same(a[1], b[1]), "{a:?} vs {b:?}");
    }
    assert_eq!(value["closed_loop"]["deadbeat"].as_u64(), Some(4));
    let end = value["step"]["final_altitude_m"].as_f64().unwrap();
    assert!((end + 1000.0).abs() < 20.0, "{end}");
    assert!(same(end, report.step.final_altitude_m));
    assert_eq!(value["loops"].as_array().unwrap().len(), 3);
    std::fs::remove_dir_all(&dir).unwrap();

    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let options = demo4::Options {
            t_stop: bad,
            ..options.clone()
        };
        let error = demo4::run(&options, &mut Vec::new(), &mut |_| {}).unwrap_err();
        assert!(error.to_string().starts_with("--t-stop"), "{error}");
    }
    assert!(!dir.exists(), "nothing written for a refused run");
}
