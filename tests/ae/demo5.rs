//! Demo 5 (the guide's Example 5): the nonlinear 747 built from RB, EA, AT, AP, AF and
//! four EN/XF engines as four submodels, trimmed and linearised against demo 1; and
//! the evaluation of instances that form a loop while their ports do not.

use ae::components::{Earth, RigidBody};
use ae::demos::{data_dir, demo1, demo5};
use ae::runtime::check::system_jacobian;
use ae::runtime::{Method, SimOptions};

/// The criterion: linearised at its trim, demo 5 has demo 1's five modes
/// (phugoid, spiral, Dutch roll, short period, roll) within 2 %. Measured 0.11 % to
/// 0.64 %: the remaining differences are the AT density at 12,192 m (0.3016 kg/m^3
/// against appendix C's 0.3045), spherical gravity (9.761 m/s^2 against 9.8), the
/// trim's alpha and AP's 0.05 s alpha-dot filter.
#[test]
fn linearised_at_trim_demo5_has_demo1s_modes_within_2_percent() {
    let mut model = demo5::build(&data_dir()).unwrap();
    let trim = demo5::trim(&mut model).unwrap();
    assert!(trim.max_residual() < 1e-12, "{trim}");
    let linear = demo5::linearize(&mut model).unwrap();
    let mut d1 = demo1::build(&data_dir()).unwrap();
    let x1 = d1.initial_state().to_vec();
    let linear1 = d1
        .linearize(0.0, &x1, &demo1::INPUTS, &demo1::OUTPUTS)
        .unwrap();
    let pairs = demo5::match_modes(&demo5::eigenvalues(&linear1), &demo5::eigenvalues(&linear));
    assert_eq!(pairs.len(), 5);
    for (one, five, difference) in pairs {
        assert!(
            difference < 0.02,
            "demo 1 {one:?}, demo 5 {five:?}: {difference}"
        );
    }
}

/// At the trim, in body axes pitched by `theta = 2 asin(q2)` (level flight, the body
/// axes pitched by alpha*): `4 TH + FAB(1) - m g sin(theta) = 0` and
/// `FAB(3) + m g cos(theta) = 0`, with EA's spherical gravity `kg/(r0 + h)^2` (UN's
/// constants) at 12,192 m; the throttle is `TH/TMX`.
#[test]
fn trim_balances_thrust_with_drag_and_lift_with_weight() {
    let mut model = demo5::build(&data_dir()).unwrap();
    let trim = demo5::trim(&mut model).unwrap();
    let x = model.initial_state().to_vec();
    model.outputs_at(0.0, &x).unwrap();
    let value = |m: &mut ae::runtime::Model<demo5::Demo5>, name: &str| {
        let ae::runtime::Signal::Outputs(i) = m.signal(name).unwrap() else {
            panic!("{name} is not an output")
        };
        m.output_values()[i[0]]
    };
    let th = trim.value("engines.en[0].th").unwrap();
    let fx = value(&mut model, "aero.af.fab(1)");
    let fz = value(&mut model, "aero.af.fab(3)");
    let g = 3.986012e14 / (6378145.0f64 + 12192.0).powi(2);
    let theta = 2.0 * trim.value("airframe.rb.quat(3)").unwrap().asin();
    let weight = 288460.0 * g;
    let x_balance = 4.0 * th + fx - weight * theta.sin();
    assert!(x_balance.abs() < 1e-9 * weight, "x: {x_balance} N");
    let z_balance = fz + weight * theta.cos();
    assert!(z_balance.abs() < 1e-9 * weight, "z: {z_balance} N");
    let throttle = trim.value("engines.throttle.u").unwrap();
    assert!((throttle - th / 70000.0).abs() < 1e-12);
}

ae::model! {
    /// RB and EA feeding each other: a loop of instances (RB's velocity into EA, EA's
    /// gravity into RB's accelerations) that is no loop of ports.
    pub struct FreeFall { rb: RigidBody, ea: Earth }
    connect { rb => ea; ea => rb; }
}

/// RB evaluated twice per model evaluation (before and after EA): in EA's flat
/// gravity a body thrown at (100, 0, -20) m/s has `VEL = (100, 0, -20 + 9.8 t)` and
/// `ACC = (0, 0, 9.8)` exactly; EA's altitude above its sphere is then
/// `sqrt((r0 + h0 + 20 t - 4.9 t^2)^2 + (100 t)^2) - r0` (the nonrotating frame is the
/// tangent plane at the start). The model's exact Jacobian matches central differences.
#[test]
fn a_loop_of_instances_that_is_no_loop_of_ports_is_evaluated_in_two_passes() {
    let mut model = FreeFall::default().build().unwrap();
    model.set_parameter("ea", "mode", &[0.0]).unwrap();
    model.set_parameter("ea", "ali", &[5000.0]).unwrap();
    model.set_initial("rb.vcg", &[100.0, 0.0, -20.0]).unwrap();
    let options = SimOptions {
        t_stop: 10.0,
        dt_out: 1.0,
        method: Method::Gear,
        rtol: 1e-10,
        atol: 1e-10,
        ..SimOptions::default()
    };
    let run = model
        .simulate(&options, &["rb.vel", "rb.acc", "ea.alt"])
        .unwrap();
    let last = run.history.rows.last().unwrap();
    let t = 10.0;
    assert!((last[0] - 100.0).abs() < 1e-9);
    assert!((last[2] - (-20.0 + 9.8 * t)).abs() < 1e-8, "{}", last[2]);
    assert!((last[5] - 9.8).abs() < 1e-12, "acc {}", last[5]);
    let r0 = 6378145.0;
    let up = 5000.0 + 20.0 * t - 4.9 * t * t;
    let expected = (r0 + up).hypot(100.0 * t) - r0;
    assert!(
        (last[6] - expected).abs() < 1e-6,
        "alt {} against {expected}",
        last[6]
    );
    let x = run.final_state.clone();
    let check = system_jacobian(&mut model, t, &x);
    assert!(check.max_error < 1e-6, "{}", check.worst);
}
