//! Bad input through the public API (issue 7): every mistake gets its own error, with
//! the exact message pinned, and nothing the user gave is lost or altered. Demo 1 is
//! the model unless a case needs a wiring mistake of its own.

use ae::component;
use ae::demos::data_dir;
use ae::demos::demo1::{self, Demo1};
use ae::runtime::{Model, ModelError, Signal, SimOptions, SimulationError, SolveError};

fn demo() -> Model<Demo1> {
    demo1::build(&data_dir()).expect("demo 1 builds from the shipped files")
}

fn x0(model: &Model<Demo1>) -> Vec<f64> {
    model.initial_state().to_vec()
}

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
    /// x' = -x v: an input that must be connected.
    pub struct Needy {
        inputs { /// no default
            v: f64 [-], }
        states { /// state
            x: f64 [-] = 1.0, }
        equations { der(x) = -x * v; }
    }
}

component! {
    /// x' = sqrt(1 - t): NaN after t = 1 s, from finite inputs.
    pub struct Root {
        states { /// state
            x: f64 [-] = 0.0, }
        outputs { /// output
            y: f64 [-], }
        equations {
            der(x) = sqrt(1.0 - t);
            y = x;
        }
    }
}

component! {
    /// y = sqrt(1 - t): NaN after t = 1 s.
    pub struct RootOut {
        outputs { /// output
            y: f64 [-], }
        equations { y = sqrt(1.0 - t); }
    }
}

ae::model! {
    /// `root` goes NaN in its own derivative, evaluated before `out` goes NaN too.
    struct TwoRoots { root: Root, out: RootOut }
    connect {}
}

component! {
    /// A ramp of slope 1/len that starts at t = 1 s: 0/0 there when len = 0 (as GU
    /// did with LEN = 0, before LEN got its range).
    pub struct LateRamp {
        parameters { /// ramp length
            len: f64 [s] = 0.0, }
        switches { /// started
            on: f64 [-] = 0.0, }
        outputs { /// output
            y: f64 [-], }
        equations {
            crossing(on) = rising(t - 1.0);
            update(on) = 1.0;
            y = if on > 0.5 { (t - 1.0) / len } else { 0.0 };
        }
    }
}

component! {
    /// x' = u - x.
    pub struct Follower {
        inputs { /// input
            u: f64 [-] = 0.0, }
        states { /// state
            x: f64 [-] = 0.0, }
        equations { der(x) = u - x; }
    }
}

ae::model! {
    /// The ramp feeds the follower.
    struct RampFed { ramp: LateRamp, lag: Follower }
    connect { ramp.y => lag.u; }
}

ae::model! {
    struct Loop { a: Gain, b: Gain }
    connect { a.y => b.u; b.y => a.u; }
}

ae::model! {
    struct Unconnected { needy: Needy }
    connect {}
}

#[test]
fn linearize_refuses_a_state_vector_of_the_wrong_length() {
    // Demo 1 has 10 states (8 analysed, GU's and GU11's DP frozen).
    let mut model = demo();
    let short = model.linearize(0.0, &[0.0; 3], &[], &["ll.q"]).unwrap_err();
    assert_eq!(
        short,
        ModelError::StateLength {
            call: "linearize",
            expected: 10,
            given: 3
        }
    );
    assert_eq!(
        short.to_string(),
        "linearize: x has 3 values but the model has 10 states"
    );
    let long = model
        .linearize(0.0, &[0.0; 11], &[], &["ll.q"])
        .unwrap_err();
    assert_eq!(
        long.to_string(),
        "linearize: x has 11 values but the model has 10 states"
    );
    let sampled = model
        .linearize_sampled(0.0, &[0.0; 3], &[], &[])
        .unwrap_err();
    assert_eq!(
        sampled.to_string(),
        "linearize_sampled: x has 3 values but the model has 10 states"
    );
}

#[test]
fn linearize_refuses_a_non_finite_point_naming_the_state() {
    let mut model = demo();
    let mut x = x0(&model);
    x[1] = f64::NAN;
    let e = model.linearize(0.0, &x, &[], &["ll.q"]).unwrap_err();
    assert!(matches!(e, ModelError::NotFiniteState { .. }), "{e:?}");
    assert_eq!(
        e.to_string(),
        "linearize: state ll.st(2) (x[1]) = NaN is not finite"
    );
    x[1] = 0.0;
    x[5] = f64::INFINITY;
    let e = model.linearize_sampled(0.0, &x, &[], &[]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "linearize_sampled: state ld.sta(2) (x[5]) = inf is not finite"
    );
    let e = model
        .linearize(f64::NAN, &x0(&model), &[], &[])
        .unwrap_err();
    assert_eq!(e.to_string(), "linearize: t = NaN is not finite");
}

#[test]
fn every_call_taking_a_state_vector_checks_it() {
    let mut model = demo();
    let e = model.initialize_switches(0.0, &[0.0; 2]).unwrap_err();
    assert!(
        matches!(e, SimulationError::Model(ModelError::StateLength { .. })),
        "{e:?}"
    );
    assert_eq!(
        e.to_string(),
        "initialize_switches: x has 2 values but the model has 10 states"
    );
    let e = model
        .reset_discrete(f64::INFINITY, &x0(&model))
        .unwrap_err();
    assert_eq!(e.to_string(), "reset_discrete: t = inf is not finite");
    let e = model.outputs_at(0.0, &[0.0; 12]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "outputs_at: x has 12 values but the model has 10 states"
    );
    let mut out = Vec::new();
    let q = model.signal("ll.q").unwrap();
    let e = model.read(&[q], &[0.0; 1], &mut out).unwrap_err();
    assert_eq!(
        e.to_string(),
        "read: x has 1 values but the model has 10 states"
    );
}

#[test]
fn an_index_past_the_end_is_refused() {
    let mut model = demo();
    let x = x0(&model);
    model.outputs_at(0.0, &x).unwrap();
    let mut out = vec![1.0];
    let e = model
        .read(&[Signal::States(vec![0, 10])], &x, &mut out)
        .unwrap_err();
    assert_eq!(
        e,
        ModelError::IndexOutOfRange {
            kind: "state",
            index: 10,
            len: 10
        }
    );
    assert_eq!(
        e.to_string(),
        "state index 10 is out of range: the model has 10"
    );
    assert_eq!(out, [1.0], "a refused read leaves the buffer as it was");
    let e = model.sample_value(0).unwrap_err();
    assert_eq!(
        e.to_string(),
        "sample state index 0 is out of range: the model has 0"
    );
    let e = model.set_initial("ll.st(5)", &[1.0]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "`ll.st(5)`: ll.st holds 4 values, so element 5 is out of range (elements count \
         from 1)"
    );
}

#[test]
fn unknown_signals_say_what_is_wrong() {
    let mut model = demo();
    let options = SimOptions::default();
    let message = |model: &mut Model<Demo1>, name: &str| {
        model.simulate(&options, &[name]).unwrap_err().to_string()
    };
    assert_eq!(
        message(&mut model, "ll.q(3)"),
        "`ll.q(3)`: ll.q holds 1 value, so element 3 is out of range (elements count from 1)"
    );
    assert_eq!(
        message(&mut model, "ll.st(9)"),
        "`ll.st(9)`: ll.st holds 4 values, so element 9 is out of range (elements count \
         from 1)"
    );
    assert_eq!(
        message(&mut model, "nosuch"),
        "`nosuch` is not an output, a state or a sample state of any instance (write \
         `instance.port`, `instance.port(k)` or EASY5's `PORTINSTANCE`)"
    );
    assert_eq!(
        message(&mut model, "ll.nosuch"),
        "component `ll` (LinearLongitudinal) has no output, state or sample state named \
         `nosuch`"
    );
    assert_eq!(
        message(&mut model, "ll.qq"),
        "component `ll` (LinearLongitudinal) has no output, state or sample state named \
         `qq`; did you mean `q`?"
    );
    assert_eq!(
        message(&mut model, "ll.mas"),
        "component `ll` (LinearLongitudinal) has no output, state or sample state named \
         `mas`; `mas` is a parameter of ll, not a signal"
    );
    assert_eq!(
        message(&mut model, "lll.q"),
        "no component instance named `lll`; did you mean `ll`?"
    );
}

#[test]
fn a_frozen_state_is_not_an_output_of_the_linear_model() {
    // GU's DP is frozen (the FROZEN line of demo 1's report): its row of C would be
    // all zeros.
    let mut model = demo();
    let x = x0(&model);
    let e = model
        .linearize(0.0, &x, &[], &["ll.q", "gu.dp"])
        .unwrap_err();
    assert_eq!(
        e,
        ModelError::FrozenOutput {
            name: "gu.dp".to_string()
        }
    );
    assert_eq!(
        e.to_string(),
        "gu.dp is frozen (signal generator, held at its value): linear analysis leaves it \
         out, so it cannot be an output of the linear model"
    );
}

#[test]
fn a_failed_run_keeps_its_history_and_names_the_signal_that_went_nan() {
    // A ramp of length 0 divides 0 by 0 at its start, t = 1 s, located as an event.
    let mut model = RampFed::default().build().unwrap();
    let options = SimOptions {
        t_stop: 10.0,
        ..SimOptions::default()
    };
    let e = model.simulate(&options, &["lag.x", "ramp.y"]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "ramp.y became NaN at t = 1 s (feeds lag.u); the derivative of state lag.x became \
         non-finite with it"
    );
    let SimulationError::Failed { error, partial } = e else {
        panic!("a run that started keeps its partial results");
    };
    assert!(matches!(error, SolveError::NonFiniteSignal { t: 1.0, .. }));
    // Outputs every 0.1 s before the failure at 1 s.
    assert_eq!(partial.history.names, ["lag.x", "ramp.y"]);
    assert_eq!(partial.history.len(), 10);
    assert_eq!(partial.history.time.last(), Some(&0.9));
    assert_eq!(partial.t_reached, 1.0);
    // The ramp's start, located before the failure.
    assert_eq!(partial.events.len(), 1);
    assert_eq!(partial.events[0].t, 1.0);
    assert!(partial.stats.steps > 0);
    assert_eq!(partial.final_state, [0.0]);
}

#[test]
fn a_derivative_gone_nan_by_itself_names_its_state() {
    // RK4 steps of 0.25 s: the first stage past t = 1 s is the midpoint at 1.125 s.
    let mut model = TwoRoots::default().build().unwrap();
    let options = SimOptions {
        t_stop: 2.0,
        method: ae::runtime::Method::Rk4 { step: 0.25 },
        ..SimOptions::default()
    };
    let e = model.simulate(&options, &["out.y"]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "state root.x became non-finite (NaN) at t = 1.125 s"
    );
    // Recorded every 0.1 s through the last accepted step, which ends at 1 s.
    assert_eq!(e.partial().map(|p| p.history.len()), Some(11));
    assert_eq!(e.partial().map(|p| p.t_reached), Some(1.0));
}

#[test]
fn a_run_that_would_fill_the_memory_is_refused_before_it_starts() {
    // 150 s every 1e-9 s: 1.5e11 rows of 48 bytes (the time, a vector, 2 values).
    let mut model = demo();
    let options = SimOptions {
        t_stop: 150.0,
        dt_out: 1e-9,
        ..SimOptions::default()
    };
    let e = model.simulate(&options, &["ll.q", "ll.w"]).unwrap_err();
    assert!(
        matches!(
            e,
            SimulationError::TooManyOutputs {
                max_output_rows: 10_000_000,
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(
        e.to_string(),
        "recording 2 values every 1e-9 s over 150 s takes 150000000002 rows, about 7200 GB; \
         that is more than SimOptions::max_output_rows = 10000000 (raise it, or dt_out)"
    );
    // Raised, the same run is only refused by the solver's own guard on rows.
    let solver = ae::runtime::simulate(&mut model, &x0(&demo()), &options, |_, _, _| {});
    assert_eq!(
        solver.unwrap_err().to_string(),
        "dt_out = 1e-9 s over 150 s gives 150000000002 output rows, more than \
         max_output_rows = 10000000 (a field of SimOptions: raise it, or dt_out)"
    );
}

#[test]
fn solver_errors_print_times_in_few_digits() {
    let tiny = SolveError::StepSizeTooSmall {
        t: 1e-300,
        h: 1e-310,
    };
    assert_eq!(
        tiny.to_string(),
        "step size 1e-310 too small at t = 1e-300 s"
    );
    let plain = SolveError::TooManySteps {
        t: 0.1 + 0.2,
        max_steps: 5,
    };
    assert_eq!(
        plain.to_string(),
        "more than 5 steps before t = 0.30000000000000004 s"
    );
}

#[test]
fn unknown_parameters_and_instances_are_refused_with_a_suggestion() {
    let mut model = demo();
    let e = model.set_parameter("ll", "mass", &[1.0]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "component `ll` (LinearLongitudinal) has no parameter named `mass`; did you mean \
         `mas`?"
    );
    let e = model.set_parameter("ll", "qbr", &[1.0]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "component `ll` (LinearLongitudinal) has no parameter named `qbr`; `qbr` is an \
         input of ll (set it with `set_input`)"
    );
    let e = model.parameter("lll", "qbr").unwrap_err();
    assert!(matches!(e, ModelError::UnknownInstance { .. }), "{e:?}");
}

#[test]
fn vectors_of_the_wrong_length_are_refused_and_change_nothing() {
    let mut model = demo();
    let cof = model.parameter("lo", "cof").unwrap();
    let e = model.set_parameter("lo", "cof", &[1.0, 2.0]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "lo: LongitudinalDerivatives parameter `cof`: table has 2 values, not a whole \
         number of rows of 18 columns"
    );
    assert_eq!(model.parameter("lo", "cof").unwrap(), cof);
    let e = model.set_initial("ll.st", &[1.0, 2.0]).unwrap_err();
    assert_eq!(e.to_string(), "ll.st holds 4 values, 2 were given");
    let e = model.set_input("ll.de", &[]).unwrap_err();
    assert_eq!(e.to_string(), "ll.de holds 1 values, 0 were given");
}

#[test]
fn non_finite_values_are_refused_and_change_nothing() {
    let mut model = demo();
    let mas = model.parameter("ll", "mas").unwrap();
    let e = model.set_parameter("ll", "mas", &[f64::NAN]).unwrap_err();
    assert!(matches!(e, ModelError::Parameter { .. }), "{e:?}");
    assert_eq!(
        e.to_string(),
        "ll: LinearLongitudinal parameter `mas` element 0 is not finite (NaN)"
    );
    let e = model
        .set_parameter("ll", "mas", &[f64::NEG_INFINITY])
        .unwrap_err();
    assert_eq!(
        e.to_string(),
        "ll: LinearLongitudinal parameter `mas` element 0 is not finite (-inf)"
    );
    assert_eq!(model.parameter("ll", "mas").unwrap(), mas);
    let e = model.set_input("ll.de", &[f64::INFINITY]).unwrap_err();
    assert_eq!(e.to_string(), "value inf for ll.de is not finite");
    let e = model
        .set_initial("ll.st", &[0.0, f64::NAN, 0.0, 0.0])
        .unwrap_err();
    assert_eq!(e.to_string(), "value NaN for ll.st is not finite");
    assert_eq!(model.initial_state(), x0(&demo()));
}

#[test]
fn an_input_with_a_source_cannot_be_set() {
    let mut model = demo();
    let e = model.set_input("ll.wm", &[0.0, 0.0, 1.0]).unwrap_err();
    assert_eq!(
        e.to_string(),
        "input ll.wm(1) is connected to gu.wm(1); a value set for it would be ignored"
    );
}

#[test]
fn wiring_mistakes_made_at_run_time_are_refused() {
    let e = Loop::default().build().unwrap_err();
    assert!(matches!(e, ModelError::AlgebraicLoop { .. }), "{e:?}");
    assert_eq!(
        e.to_string(),
        "algebraic loop: a.y -> b.u, b.y -> a.u (each input feeds its component's outputs \
         directly); break the loop with a state on one of these signals (a lag or an \
         integrator) or a sample state (a unit delay)"
    );
    let e = Unconnected::default().build().unwrap_err();
    assert_eq!(
        e,
        ModelError::Unconnected {
            input: "needy.v".to_string()
        }
    );
    assert_eq!(
        e.to_string(),
        "input needy.v has no default and is not connected"
    );
}

ae::model! {
    /// A submodel that brings its own UN.
    struct WithUnits { un: ae::components::Units, gain: Gain }
    connect {}
}

ae::model! {
    /// Demo 1's UN beside a submodel's: two unit systems.
    struct TwoUnits { un: ae::components::Units, inner: WithUnits }
    connect {}
}

#[test]
fn a_second_unit_specification_is_refused_and_none_means_si() {
    // The guide (Units): every model with AE components holds exactly one UN. Two are
    // refused, naming both; with none the model is SI, UN's default (nothing in ae
    // reads UN's factors unless wired to them).
    let e = TwoUnits::default().build().unwrap_err();
    assert_eq!(
        e.to_string(),
        "the model has 2 unit specifications (un, inner.un): a model holds one UN at most \
         (none means SI, UN's default)"
    );
    assert!(matches!(e, ModelError::TwoUnitSystems { ref paths } if paths.len() == 2));
    // One UN: its factors in SI (meters to feet first, 1/0.3048 exactly).
    let mut one = WithUnits::default().build().unwrap();
    assert_eq!(one.outputs_at(0.0, &[]).unwrap()[0], 1.0 / 0.3048);
    // None: the model builds.
    assert!(NoUnits::default().build().is_ok());
}

ae::model! {
    /// No UN at all.
    struct NoUnits { gain: Gain }
    connect {}
}
