//! Model assembly: wiring by name, evaluation order, the chain-rule Jacobian, and the
//! errors a user meets when the wiring or the data is wrong.

use ae::component;
use ae::components::{Gust, LinearLongitudinal, Units};
use ae::runtime::check::system_jacobian;
use ae::runtime::io::parse_ax;
use ae::runtime::{Method, ModelError, SimOptions};

component! {
    /// y = k u (direct feedthrough).
    pub struct Gain {
        parameters { /// gain
            k: f64 [-] = 2.0, }
        inputs { /// input
            u: f64 [-] = 0.0, }
        outputs { /// output
            y: f64 [-], }
        equations { y = k * u; }
    }
}

component! {
    /// First-order lag x' = (u - x)/tau, y = x (no feedthrough).
    pub struct Lag {
        parameters { /// time constant
            tau: f64 [s] = 1.0, }
        inputs { /// input
            u: f64 [-] = 0.0, }
        states { /// state
            x: f64 [-] = 1.0, }
        outputs { /// output
            y: f64 [-], }
        equations {
            der(x) = (u - x) / tau;
            y = x;
        }
    }
}

component! {
    /// A nonlinear block with a vector input that must be connected.
    pub struct Needy {
        inputs { /// no default: must be connected
            v: [f64; 3] [m/s], }
        states { /// state
            z: f64 [-] = 0.5, }
        outputs { /// output
            y: f64 [-], }
        equations {
            der(z) = -sin(z) * v[0] + v[2] * v[2];
            y = z * v[1];
        }
    }
}

ae::model! {
    /// Declared out of order: the first gain needs the last one's output.
    struct Chain { g3: Gain, g2: Gain, g1: Gain, lag: Lag }
    connect { lag.y => g1.u; g1.y => g2.u; g2.y => g3.u; }
}

ae::model! {
    /// Plant -> controller -> plant: x' = (u - x)/tau with u = -k x.
    struct Feedback { plant: Lag, controller: Gain }
    connect { plant.y => controller.u; controller.y => plant.u; }
}

ae::model! {
    struct Loop { a: Gain, b: Gain }
    connect { a.y => b.u; b.y => a.u; }
}

ae::model! {
    struct Unconnected { needy: Needy }
    connect {}
}

ae::model! {
    struct TwoGusts { ll: LinearLongitudinal, g1: Gust, g2: Gust }
    connect { g1 => ll; g2 => ll; }
}

ae::model! {
    struct NoCommonPorts { un: Units, ll: LinearLongitudinal }
    connect { un => ll; }
}

// Links between two component fields are checked at compile time (tests/ui/model_*);
// links through a submodel are checked when the model is built.
ae::model! {
    struct LagInside { lag: Lag }
    connect {}
}

ae::model! {
    struct WrongSize { inner: LagInside, needy: Needy }
    connect { inner.lag.y => needy.v; }
}

ae::model! {
    struct UnknownPort { inner: LagInside, gain: Gain }
    connect { inner.lag.z => gain.u; }
}

ae::model! {
    struct UnknownInstance { inner: LagInside, gain: Gain }
    connect { inner.nobody => gain; }
}

ae::model! {
    /// A gust into a nonlinear block, through a gain with feedthrough.
    struct Mixed { gu: Gust, lag: Lag, gain: Gain, needy: Needy }
    connect { gu.wm => needy.v; lag.y => gain.u; gain.y => lag.u; }
}

#[test]
fn evaluation_order_follows_the_data_not_the_declaration() {
    // y3 = k3 k2 k1 x with every k = 2 and x(0) = 1: 8 at t = 0.
    let mut model = Chain::default().build().unwrap();
    let x0 = model.initial_state().to_vec();
    model.outputs_at(0.0, &x0).unwrap();
    let sig = model.signal("g3.y").unwrap();
    let mut out = Vec::new();
    model.read(&[sig], &x0, &mut out).unwrap();
    assert_eq!(out, [8.0]);
}

#[test]
fn a_feedback_loop_through_a_stateful_plant_simulates_exactly() {
    // x' = (k x - x)/tau: x(t) = exp(-3 t) for k = -2, tau = 1.
    let mut model = Feedback::default().build().unwrap();
    model.set_parameter("controller", "k", &[-2.0]).unwrap();
    let options = SimOptions {
        t_stop: 2.0,
        rtol: 1e-10,
        atol: 1e-12,
        method: Method::Gear,
        ..SimOptions::default()
    };
    let run = model
        .simulate(&options, &["plant.y", "controller.y"])
        .unwrap();
    for (t, row) in run.history.time.iter().zip(&run.history.rows) {
        let exact = (-3.0 * t).exp();
        assert!(
            (row[0] - exact).abs() < 1e-8,
            "t = {t}: {} vs {exact}",
            row[0]
        );
        assert!((row[1] + 2.0 * exact).abs() < 2e-8);
    }
    // Linearisation through the loop: A = (k - 1)/tau exactly.
    let x0 = model.initial_state().to_vec();
    let lin = model.linearize(0.0, &x0, &[], &["controller.y"]).unwrap();
    assert_eq!(lin.a[(0, 0)], -3.0);
    assert_eq!(lin.c[(0, 0)], -2.0);
}

#[test]
fn chain_rule_jacobian_matches_finite_differences() {
    let mut model = Mixed::default().build().unwrap();
    model.set_parameter("gu", "axs", &[3.0]).unwrap();
    model.set_input("gu.mag", &[4.0]).unwrap();
    for t in [0.0, 0.3, 0.35, 2.0] {
        let x = [0.7, -1.3, 0.4];
        model.reset_switches();
        model.initialize_switches(t, &x).unwrap();
        let check = system_jacobian(&mut model, t, &x);
        assert!(check.max_error < 1e-7, "t = {t}: {}", check.worst);
    }
}

fn error_of<T: std::fmt::Debug>(result: Result<T, ModelError>) -> ModelError {
    result.expect_err("the model must be refused")
}

#[test]
fn wiring_mistakes_are_refused_with_names() {
    let e = error_of(Loop::default().build());
    assert!(matches!(e, ModelError::AlgebraicLoop { .. }));
    let text = e.to_string();
    assert!(
        text.contains("a.y -> b.u") && text.contains("b.y -> a.u"),
        "{text}"
    );

    let e = error_of(Unconnected::default().build());
    assert_eq!(
        e.to_string(),
        "input needy.v has no default and is not connected"
    );

    let e = error_of(TwoGusts::default().build());
    assert_eq!(
        e.to_string(),
        "input ll.wm has two sources: g1.wm and g2.wm"
    );

    let e = error_of(NoCommonPorts::default().build());
    assert!(matches!(e, ModelError::NothingInCommon { .. }), "{e}");

    let e = error_of(WrongSize::default().build());
    assert_eq!(
        e.to_string(),
        "cannot connect inner.lag.y (1 values) to needy.v (3 values)"
    );

    let e = error_of(UnknownPort::default().build());
    assert_eq!(
        e.to_string(),
        "component `inner.lag` (Lag) has no output named `z`; did you mean `y`?"
    );

    let e = error_of(UnknownInstance::default().build());
    assert_eq!(e.to_string(), "no component instance named `inner.nobody`");
}

#[test]
fn values_for_connected_or_unknown_names_are_refused() {
    let mut model = Feedback::default().build().unwrap();
    let e = model.set_input("plant.u", &[1.0]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "input plant.u is connected to controller.y; a value set for it would be ignored"
    );
    assert!(
        model.set_input("controller.k", &[1.0]).is_err(),
        "k is a parameter, not an input"
    );
    assert!(matches!(
        model.set_parameter("controller", "k", &[f64::NAN]),
        Err(ModelError::Parameter { .. })
    ));
    assert!(matches!(
        model.set_initial("plant.x", &[1.0, 2.0]),
        Err(ModelError::WrongLength { .. })
    ));
}

#[test]
fn aux_files_set_parameters_inputs_and_initial_conditions_by_easy5_name() {
    let mut model = Feedback::default().build().unwrap();
    let aux = parse_ax(
        "PARAMETER VALUES,\nKCONTROLLER = 4.5,    TAUPLANT = 0.25\nXPLANT = 3\n",
        "test.ax",
    )
    .unwrap();
    model.apply_aux(&aux).unwrap();
    assert_eq!(model.parameter("controller", "k").unwrap(), [4.5]);
    assert_eq!(model.parameter("plant", "tau").unwrap(), [0.25]);
    assert_eq!(model.initial_state(), [3.0]);

    // An unknown name is an error naming the file, line and column, and nothing after
    // it is applied silently.
    let bad = parse_ax(
        "PARAMETER VALUES,\nTAUPLANT = 0.5\nKKONTROLLER = 1\n",
        "bad.ax",
    )
    .unwrap();
    let e = model.apply_aux(&bad).unwrap_err().to_string();
    assert!(e.contains("bad.ax:3:1: KKONTROLLER"), "{e}");
}

#[test]
fn a_state_going_non_finite_is_named_with_the_time() {
    // tau = 0 makes x' = (u - x)/0 infinite at once: the error names the state.
    let mut model = Feedback::default().build().unwrap();
    model.set_parameter("plant", "tau", &[0.0]).unwrap();
    let e = model
        .simulate(&SimOptions::default(), &["plant.y"])
        .unwrap_err()
        .to_string();
    assert!(e.contains("plant.x") && e.contains("t = 0"), "{e}");
}

ae::model! {
    struct Stateless { un: Units }
    connect {}
}

#[test]
fn a_model_without_states_still_simulates_and_linearises() {
    // UN has no states: its outputs are constants (1 m = 1/0.3048 ft).
    let mut model = Stateless::default().build().unwrap();
    for method in [
        Method::Gear,
        Method::DormandPrince,
        Method::Rk4 { step: 0.1 },
    ] {
        let options = SimOptions {
            t_stop: 1.0,
            method,
            ..SimOptions::default()
        };
        let run = model.simulate(&options, &["un.mtf"]).unwrap();
        assert_eq!(run.history.len(), 11, "{method:?}");
        assert!(run
            .history
            .rows
            .iter()
            .all(|r| (r[0] - 1.0 / 0.3048).abs() < 1e-12));
    }
    let lin = model.linearize(0.0, &[], &["un.un"], &["un.kg"]).unwrap();
    assert_eq!(lin.a.shape(), (0, 0));
    // kg = 3.986012e14 m^3/s^2 in SI whatever the selector's small change: D = 0.
    assert_eq!(lin.d[(0, 0)], 0.0);
}

ae::model! {
    /// Demo 1's LO and LL, where the elevator `de` is an input of LL alone.
    struct LoLl { lo: ae::components::LongitudinalDerivatives, ll: LinearLongitudinal }
    connect { lo => ll; }
}

#[test]
fn an_unknown_port_names_the_instance_beside_it_that_has_one() {
    // A new user's slip (stop 23): `lo.de` for `ll.de`. No name of LO's is close to
    // `de`, so the hint is the instance under the same parent that has the input.
    let mut model = LoLl::default().build().unwrap();
    let e = model.set_input("lo.de", &[0.1]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "component `lo` (LongitudinalDerivatives) has no input named `de`; `de` is an input \
         of ll"
    );
    // A close name of the instance's own still comes first.
    let e = model.set_input("ll.dee", &[0.1]).unwrap_err();
    assert!(e.to_string().ends_with("did you mean `de`?"), "{e}");
}
