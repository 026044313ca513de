//! Model structure: submodels, instance arrays (fixed and sized at run time),
//! element-wise wiring and paths as names. Expected values: demo 1 flat (the same
//! model, rebuilt with two submodels), closed forms of first-order lags, the cross
//! product of a thrust and its arm.

use ae::component;
use ae::components::{
    Gust, LateralDerivatives, LinearLateral, LinearLongitudinal, LongitudinalDerivatives, Units,
};
use ae::demos::{data_dir, demo1};
use ae::runtime::check::system_jacobian;
use ae::runtime::{Method, SimOptions};

ae::model! {
    /// Demo 1's longitudinal half.
    pub struct Longitudinal { lo: LongitudinalDerivatives, ll: LinearLongitudinal, gu: Gust }
    connect { lo => ll; gu => ll; }
}

ae::model! {
    /// Demo 1's lateral half.
    pub struct Lateral { la: LateralDerivatives, ld: LinearLateral, gu11: Gust }
    connect { la => ld; gu11 => ld; }
}

ae::model! {
    /// Demo 1 as two submodels.
    pub struct Demo1Nested { un: Units, lon: Longitudinal, lat: Lateral }
    connect {}
}

ae::model! {
    /// Demo 1's longitudinal half, flattened into one component.
    #[flatten]
    pub struct LongitudinalFlat { lo: LongitudinalDerivatives, ll: LinearLongitudinal, gu: Gust }
    connect { lo => ll; gu => ll; }
}

ae::model! {
    /// Demo 1's lateral half, flattened into one component.
    #[flatten]
    pub struct LateralFlat { la: LateralDerivatives, ld: LinearLateral, gu11: Gust }
    connect { la => ld; gu11 => ld; }
}

ae::model! {
    /// Demo 1 as two flattened submodels: three instances.
    pub struct Demo1Flattened { un: Units, lon: LongitudinalFlat, lat: LateralFlat }
    connect {}
}

#[test]
fn demo1_built_from_two_submodels_gives_the_flat_numbers() {
    gives_demo1s_numbers(Demo1Nested::default().build().unwrap());
}

/// The same with each submodel flattened (`#[flatten]`): demo 1's `configure` (short
/// names, EASY5 names in its `.ax` files, matrix files) reaches into the flattened
/// parts, and the numbers are those of the flat demo 1.
#[test]
fn demo1_built_from_two_flattened_submodels_gives_the_flat_numbers() {
    gives_demo1s_numbers(Demo1Flattened::default().build().unwrap());
}

/// A flattened model built alone is one instance named `""`: its ports are named by
/// their paths alone (expected: the names of the same parts wired at run time).
#[test]
fn a_lone_flattened_model_names_its_ports_by_their_paths() {
    let mut lone = LongitudinalFlat::default().build().unwrap();
    let wired = Longitudinal::default().build().unwrap();
    let labels = |n: usize, label: &dyn Fn(usize) -> String| (0..n).map(label).collect::<Vec<_>>();
    let n = wired.n_states();
    assert_eq!(
        labels(n, &|i| lone.state_label(i)),
        labels(n, &|i| wired.state_label(i))
    );
    assert_eq!(lone.state_label(0), "ll.st(1)");
    lone.set_input("gu.tst", &[2.0]).unwrap();
    lone.set_parameter("ll", "mas", &[288460.0]).unwrap();
    assert_eq!(lone.parameter("ll", "mas").unwrap(), [288460.0]);
    // Errors name it by its type, as it has no instance name of its own.
    let unknown = lone.set_input("gu.tsx", &[2.0]).unwrap_err().to_string();
    assert!(
        unknown.starts_with("LongitudinalFlat has no input named `gu.tsx`"),
        "{unknown}"
    );
    let refused = lone
        .set_parameter("ll", "mas", &[-1.0])
        .unwrap_err()
        .to_string();
    assert!(
        refused.starts_with("LinearLongitudinal parameter `mas`"),
        "{refused}"
    );
}

fn gives_demo1s_numbers<C: ae::runtime::Part>(mut nested: ae::runtime::Model<C>) {
    // Expected: today's flat demo 1 (which reproduces the guide). Same A and B entry for
    // entry (the states in another order), same eigenvalues, same time histories to
    // the integration tolerance (rtol 1e-8: the state order changes the rounding of the
    // error norm, so the steps differ in the last digits).
    let data = data_dir();
    let mut flat = demo1::build(&data).unwrap();
    demo1::configure(&mut nested, &data).unwrap();
    let names: Vec<String> = (0..nested.n_states())
        .map(|i| nested.state_label(i))
        .collect();
    assert!(names.contains(&"lon.ll.st(3)".to_string()), "{names:?}");

    let outputs = demo1::OUTPUTS;
    let inputs = demo1::INPUTS;
    let (x_flat, x_nested) = (
        flat.initial_state().to_vec(),
        nested.initial_state().to_vec(),
    );
    let linear_flat = flat.linearize(0.0, &x_flat, &inputs, &outputs).unwrap();
    let linear_nested = nested.linearize(0.0, &x_nested, &inputs, &outputs).unwrap();
    // Rows and columns by name: the C matrix (identity on the named states) maps them.
    let position = |names: &[String], name: &str| {
        names
            .iter()
            .position(|n| n.ends_with(name))
            .unwrap_or_else(|| panic!("{name} in {names:?}"))
    };
    for (i, name_i) in linear_flat.state_names.iter().enumerate() {
        let ni = position(&linear_nested.state_names, name_i);
        for (j, name_j) in linear_flat.state_names.iter().enumerate() {
            let nj = position(&linear_nested.state_names, name_j);
            assert_eq!(
                linear_flat.a[(i, j)],
                linear_nested.a[(ni, nj)],
                "A {name_i} {name_j}"
            );
        }
        for j in 0..inputs.len() {
            assert_eq!(
                linear_flat.b[(i, j)],
                linear_nested.b[(ni, j)],
                "B {name_i}"
            );
        }
    }
    let (mut e_flat, mut e_nested) = (linear_flat.eigenvalues(), linear_nested.eigenvalues());
    let by_value = |a: &nalgebra::Complex<f64>, b: &nalgebra::Complex<f64>| {
        a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im))
    };
    e_flat.sort_by(by_value);
    e_nested.sort_by(by_value);
    for (a, b) in e_flat.iter().zip(&e_nested) {
        assert!((a - b).norm() <= 1e-12 * a.norm().max(1e-3), "{a} vs {b}");
    }

    let options = SimOptions {
        t_stop: 150.0,
        dt_out: 0.5,
        method: Method::Gear,
        rtol: 1e-8,
        atol: 1e-10,
        ..SimOptions::default()
    };
    let signals = ["ll.q", "ld.r", "ll.nz", "ld.phi"];
    let a = flat.simulate(&options, &signals).unwrap().history;
    let b = nested.simulate(&options, &signals).unwrap().history;
    assert_eq!(b.names, ["lon.ll.q", "lat.ld.r", "lon.ll.nz", "lat.ld.phi"]);
    for column in 0..signals.len() {
        let peak = a.rows.iter().map(|r| r[column].abs()).fold(0.0, f64::max);
        let worst = a
            .rows
            .iter()
            .zip(&b.rows)
            .map(|(x, y)| (x[column] - y[column]).abs())
            .fold(0.0, f64::max);
        assert!(
            worst <= 1e-6 * peak,
            "{}: {worst:e} of {peak:e}",
            signals[column]
        );
    }
}

component! {
    /// A first-order-lag engine: thrust follows `tp * tmx` with time constant `tce`.
    pub struct Engine {
        parameters {
            /// Maximum thrust
            tmx: f64 [N] = 70000.0,
            /// Time constant
            tce: f64 [s] = 1.0,
        }
        inputs {
            /// Throttle
            tp: f64 [-] = 0.65,
        }
        states {
            /// Thrust
            th: f64 [N] = 45500.0,
        }
        outputs {
            /// Force, body axes
            f: [f64; 3] [N],
        }
        equations {
            der(th) = (tp * tmx - th) / tce;
            f = [th, 0.0, 0.0];
        }
    }
}

component! {
    /// The moment of a force applied at `r` from the centre of gravity.
    pub struct Mount {
        parameters {
            /// Point of application
            r: [f64; 3] [m] = 0.0,
        }
        inputs {
            /// Force
            f: [f64; 3] [N] = 0.0,
        }
        outputs {
            /// Moment about the centre of gravity
            m: [f64; 3] [N*m],
        }
        equations {
            m = cross(r, f);
        }
    }
}

component! {
    /// y = k u.
    pub struct Probe {
        parameters { /// gain
            k: f64 [-] = 1.0, }
        inputs { /// input
            u: f64 [-] = 0.0, }
        outputs { /// output
            y: f64 [-], }
        equations { y = k * u; }
    }
}

ae::model! {
    /// Four engines, each on its mount; the first engine's thrust also into a probe.
    pub struct EngineBank { en: [Engine; 4], xf: [Mount; 4], probe: Probe }
    connect {
        en[k] => xf[k];
        en[0].f[0] => probe.u;
    }
}

/// Closed form of the lag `th' = (tp tmx - th)/tce` from `th0`.
fn thrust(t: f64, tmx: f64, tce: f64) -> f64 {
    let target = 0.65 * tmx;
    target + (45500.0 - target) * (-t / tce).exp()
}

#[test]
fn an_engine_bank_as_an_instance_array() {
    // Expected: each engine follows its own lag (closed form), with the parameters set
    // per element; each mount's moment is r x f = (0, 0, -y T) for r = (0, y, 0); the
    // probe sees engine 0's thrust through one element of its force port.
    let mut model = EngineBank::default().build().unwrap();
    let arms = [-21.0, -12.0, 12.0, 21.0];
    let maxima = [70000.0, 60000.0, 65000.0, 70000.0];
    for k in 0..4 {
        model
            .set_parameter(&format!("xf[{k}]"), "r", &[0.0, arms[k], 0.0])
            .unwrap();
        model
            .set_parameter(&format!("en[{k}]"), "tmx", &[maxima[k]])
            .unwrap();
    }
    model.set_parameter("en[3]", "tce", &[2.0]).unwrap();
    let names: Vec<String> = (0..4).map(|i| model.state_label(i)).collect();
    assert_eq!(names, ["en[0].th", "en[1].th", "en[2].th", "en[3].th"]);

    let x = [50000.0, 40000.0, 42000.0, 47000.0];
    let check = system_jacobian(&mut model, 0.0, &x);
    assert!(check.max_error < 1e-7, "{}", check.worst);

    let options = SimOptions {
        t_stop: 3.0,
        dt_out: 0.5,
        rtol: 1e-10,
        atol: 1e-8,
        ..SimOptions::default()
    };
    let record = [
        "xf[0].m(3)",
        "xf[1].m(3)",
        "xf[2].m(3)",
        "xf[3].m(3)",
        "probe.y",
    ];
    let run = model.simulate(&options, &record).unwrap();
    for (&t, row) in run.history.time.iter().zip(&run.history.rows) {
        for k in 0..4 {
            let tce = if k == 3 { 2.0 } else { 1.0 };
            let expected = -arms[k] * thrust(t, maxima[k], tce);
            assert!(
                (row[k] - expected).abs() < 1e-6 * expected.abs(),
                "t = {t}, mount {k}: {} vs {expected}",
                row[k]
            );
        }
        assert!((row[4] - thrust(t, maxima[0], 1.0)).abs() < 1e-6 * row[4].abs());
    }
}

ae::model! {
    /// One engine on its mount: the element of a fleet.
    pub struct Pod { en: Engine, xf: Mount }
    connect { en => xf; }
}

ae::model! {
    /// Pods, as many as the vector holds when the model is built.
    pub struct Fleet { pods: Vec<Pod> }
    connect {}
}

#[test]
fn a_fleet_sized_at_run_time() {
    // Expected: n pods named pods[i].en / pods[i].xf, each wired inside itself; pod i
    // with tce = 1 + i follows its own closed-form lag.
    for n in [1, 3, 7] {
        let fleet = Fleet {
            pods: vec![Pod::default(); n],
        };
        let mut model = fleet.build().unwrap();
        assert_eq!(model.n_states(), n);
        for i in 0..n {
            let pod = format!("pods[{i}]");
            model
                .set_parameter(&format!("{pod}.en"), "tce", &[1.0 + i as f64])
                .unwrap();
            model
                .set_parameter(&format!("{pod}.xf"), "r", &[0.0, 10.0, 0.0])
                .unwrap();
        }
        assert_eq!(model.state_label(n - 1), format!("pods[{}].en.th", n - 1));
        let options = SimOptions {
            t_stop: 2.0,
            dt_out: 1.0,
            rtol: 1e-10,
            atol: 1e-8,
            ..SimOptions::default()
        };
        let last = format!("pods[{}].xf.m(3)", n - 1);
        let run = model.simulate(&options, &[last.as_str()]).unwrap();
        let final_moment = run.history.rows.last().unwrap()[0];
        let expected = -10.0 * thrust(2.0, 70000.0, n as f64);
        assert!(
            (final_moment - expected).abs() < 1e-6 * expected.abs(),
            "n = {n}: {final_moment} vs {expected}"
        );
    }
}

#[test]
fn an_ambiguous_short_name_is_refused_with_the_candidates() {
    // Two pods both end in `en`: the short name must not pick one silently.
    let mut model = Fleet {
        pods: vec![Pod::default(); 2],
    }
    .build()
    .unwrap();
    let error = model.set_parameter("en", "tmx", &[1.0]).unwrap_err();
    assert_eq!(
        error.to_string(),
        "`en` names no parameter, free input or state of any instance unambiguously: it \
         could be pods[0].en or pods[1].en"
    );
}

#[test]
fn a_typo_in_a_name_gets_a_suggestion() {
    let mut model = EngineBank::default().build().unwrap();
    let error = model.set_parameter("en[1]", "tmxx", &[1.0]).unwrap_err();
    assert_eq!(
        error.to_string(),
        "component `en[1]` (Engine) has no parameter named `tmxx`; did you mean `tmx`?"
    );
    let error = model.signal("xf[2].mm").unwrap_err();
    assert_eq!(
        error.to_string(),
        "component `xf[2]` (Mount) has no output, state or sample state named `mm`; did \
         you mean `m`?"
    );
}

#[test]
fn switch_initial_values_are_set_per_instance() {
    // Expected: demo 1's gusts (TST = 1 s, LEN = 5 s, demo1_gusts.ax). The longitudinal
    // one, its switch set to 1 (during the gust), blows from t = 0 and ends at
    // TST + LEN = 6 s, with no start event; the lateral one, untouched, starts at 1 s.
    let mut model = Demo1Nested::default().build().unwrap();
    demo1::configure(&mut model, &data_dir()).unwrap();
    model.set_initial("lon.gu.sw", &[1.0]).unwrap();
    let options = SimOptions {
        t_stop: 8.0,
        dt_out: 0.5,
        ..SimOptions::default()
    };
    let run = model
        .simulate(&options, &["lon.gu.wm(3)", "lat.gu11.wm(2)"])
        .unwrap();
    let first = &run.history.rows[0];
    assert!(
        first[0] != 0.0,
        "the longitudinal gust is on from the start: {first:?}"
    );
    assert_eq!(first[1], 0.0, "the lateral gust waits for its start");
    let events: Vec<(String, f64)> = run
        .events
        .iter()
        .map(|e| (model.switch_label(e.index), e.t))
        .collect();
    let expect = |name: &str, t: f64| {
        events
            .iter()
            .filter(|(n, _)| n == name)
            .map(|(_, te)| *te)
            .any(|te| (te - t).abs() < 1e-9)
    };
    assert!(
        expect("lon.gu.sw", 6.0) && !expect("lon.gu.sw", 1.0),
        "{events:?}"
    );
    assert!(
        expect("lat.gu11.sw", 1.0) && expect("lat.gu11.sw", 6.0),
        "{events:?}"
    );
}

ae::model! {
    /// A pod that shows only its moment and its throttle.
    pub struct SealedPod { en: Engine, xf: Mount }
    connect { en => xf; }
    expose { moment = xf.m; throttle = en.tp; }
}

ae::model! {
    /// Two sealed pods; the second's throttle follows a probe of the first's moment.
    pub struct TwoPods { left: SealedPod, right: SealedPod, probe: Probe }
    connect {
        left.moment[2] => probe.u;
    }
}

#[test]
fn a_submodel_exposes_ports_under_its_own_names() {
    // Expected: `left.moment` is `left.xf.m` (r x f = (0, 0, -y T) with r = (0, 5, 0) and
    // T = 45500 N at t = 0: -227500 N m), in links and in signals; `right.throttle` is
    // `right.en.tp`, settable by its exposed name.
    let mut model = TwoPods::default().build().unwrap();
    model
        .set_parameter("left.xf", "r", &[0.0, 5.0, 0.0])
        .unwrap();
    model.set_input("right.throttle", &[0.5]).unwrap();
    let options = SimOptions {
        t_stop: 1.0,
        dt_out: 1.0,
        rtol: 1e-10,
        atol: 1e-8,
        ..SimOptions::default()
    };
    let run = model
        .simulate(&options, &["left.moment(3)", "probe.y", "right.en.th"])
        .unwrap();
    assert_eq!(
        run.history.names,
        ["left.xf.m(3)", "probe.y", "right.en.th"]
    );
    assert_eq!(run.history.rows[0], [-227500.0, -227500.0, 45500.0]);
    // th(1) = 0.5 * 70000 + (45500 - 35000) e^-1 (closed form of the lag).
    let th = 35000.0 + 10500.0 * (-1.0_f64).exp();
    assert!((run.history.rows[1][2] - th).abs() < 1e-5 * th);
}

ae::model! {
    /// A same-name link and an explicit one into the same input.
    pub struct TwoGustsIntoOne { ll: LinearLongitudinal, gu: Gust, gu2: Gust }
    connect { gu => ll; gu2.wm => ll.wm; }
}

#[test]
fn names_that_are_close_or_of_another_kind_or_past_an_array_say_so() {
    // Two sources, one by name and one explicit: refused (it used to let the explicit
    // link win, silently cutting the other).
    let error = TwoGustsIntoOne::default().build().unwrap_err();
    assert_eq!(
        error.to_string(),
        "input ll.wm has two sources: gu2.wm and gu.wm"
    );
    // A parameter that is an input, an index past the end of an array, an ambiguous
    // short name asked for as a signal.
    let mut model = Fleet {
        pods: vec![Pod::default(); 7],
    }
    .build()
    .unwrap();
    let error = model.set_parameter("pods[3].en", "tp", &[0.5]).unwrap_err();
    assert_eq!(
        error.to_string(),
        "component `pods[3].en` (Engine) has no parameter named `tp`; `tp` is an input of \
         pods[3].en (set it with `set_input`)"
    );
    let error = model
        .set_parameter("pods[7].en", "tmx", &[1.0])
        .unwrap_err();
    assert_eq!(
        error.to_string(),
        "no component instance named `pods[7].en`; `pods` has 7 elements, counted from 0"
    );
    let error = model.signal("en.th").unwrap_err();
    assert!(
        error.to_string().contains(
            "it could be pods[0].en, pods[1].en, pods[2].en, pods[3].en, pods[4].en or 2 more"
        ),
        "{error}"
    );
}

#[test]
fn a_recorded_signal_is_found_by_the_shorter_name_it_was_asked_for() {
    let mut model = Demo1Nested::default().build().unwrap();
    demo1::configure(&mut model, &data_dir()).unwrap();
    let options = SimOptions {
        t_stop: 1.0,
        ..SimOptions::default()
    };
    let run = model.simulate(&options, &["ll.q", "gu11.wm(2)"]).unwrap();
    assert_eq!(run.history.column("ll.q"), run.history.column("lon.ll.q"));
    assert!(run.history.column("gu11.wm(2)").is_some());
}

ae::model! {
    /// A loop through feedthrough: the lead engine's thrust, as a moment on its mount
    /// and through a probe, throttles the follower, whose thrust throttles the lead.
    pub struct ThrottleLoop { lead: Engine, mount: Mount, probe: Probe, follower: Engine, back: Probe }
    connect {
        lead => mount;
        mount.m[2] => probe.u;
        probe.y => follower.tp;
        follower.f[0] => back.u;
        back.y => lead.tp;
    }
}

/// The integrator's sparse df/dx (pattern and values, assembled from copies of local
/// entries and the chain rule) against the dense Jacobian, entry by entry; the dense
/// one is zero off the pattern.
fn assert_sparse_jacobian_is_the_dense_one<S: ae::runtime::OdeSystem>(sys: &mut S, x: &[f64]) {
    let n = sys.len();
    let pattern = sys
        .jacobian_pattern()
        .expect("models publish their pattern");
    let mut values = vec![f64::NAN; pattern.row_idx.len()];
    sys.jacobian_values(0.3, x, &mut values);
    let mut dense = faer::Mat::<f64>::zeros(n, n);
    sys.jacobian(0.3, x, dense.as_mut());
    let mut on_pattern = vec![vec![false; n]; n];
    for j in 0..n {
        let entries = pattern.col_ptr[j]..pattern.col_ptr[j + 1];
        for (&i, &value) in pattern.row_idx[entries.clone()]
            .iter()
            .zip(&values[entries])
        {
            on_pattern[i][j] = true;
            assert_eq!(value, dense[(i, j)], "entry ({i}, {j})");
        }
    }
    for (i, row) in on_pattern.iter().enumerate() {
        for (j, &on) in row.iter().enumerate() {
            assert!(on || dense[(i, j)] == 0.0, "({i}, {j}) off the pattern");
        }
    }
}

#[test]
fn the_sparse_jacobian_is_the_dense_one_through_connections_and_copies() {
    // Expected: the same numbers exactly (the same sums in the same order), and the
    // loop's two chained entries by hand (below), in a loop, in demo 1 and in a fleet.
    let mut lp = ThrottleLoop::default();
    lp.mount.r = [0.0, -2.0, 0.0];
    lp.probe.k = 1e-5;
    lp.back.k = 1e-5;
    let mut model = lp.build().unwrap();
    let x = vec![40000.0, 52000.0];
    assert_sparse_jacobian_is_the_dense_one(&mut model, &x);
    // lead th -> mount m_z = -r_y th = 2 th -> probe 1e-5 -> follower tp: tmx/tce 2e-5.
    let mut dense = faer::Mat::<f64>::zeros(2, 2);
    ae::runtime::OdeSystem::jacobian(&mut model, 0.3, &x, dense.as_mut());
    assert!(
        (dense[(1, 0)] - 70000.0 * 2e-5).abs() < 1e-12,
        "{}",
        dense[(1, 0)]
    );
    assert!(
        (dense[(0, 1)] - 70000.0 * 1e-5).abs() < 1e-12,
        "{}",
        dense[(0, 1)]
    );
    assert!(system_jacobian(&mut model, 0.3, &x).max_error < 1e-7);

    let mut demo = demo1::build(&data_dir()).unwrap();
    let x: Vec<f64> = (0..demo.n_states())
        .map(|i| 0.01 * (i as f64 + 1.0).sin())
        .collect();
    assert_sparse_jacobian_is_the_dense_one(&mut demo, &x);

    let mut fleet = ae::demos::b1::fleet(3).unwrap();
    let x: Vec<f64> = fleet
        .initial_state()
        .iter()
        .enumerate()
        .map(|(i, v)| v + 1e-3 * (0.3 * i as f64).sin())
        .collect();
    assert_sparse_jacobian_is_the_dense_one(&mut fleet, &x);
}
