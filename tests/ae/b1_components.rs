//! Benchmark B1's airframe built from RB, EA, AP, AF, EN, XF and GU against the
//! hand-written plain-Rust copy of B1-fleet.md's equations (`HandFleet`): the
//! derivative and the Jacobian agree to 1e-12 at seeded random states.

use ae::demos::b1::{HandFleet, STATES};
use ae::demos::b1_components::{fixed_fleet, flat_fleet, fleet, COPY_STATES, SPEC_TO_COPY};
use ae::runtime::ode::OdeSystem;
use ae::runtime::{Model, Part};
use rand::{Rng, SeedableRng};

/// A random state of copy `i` in B1's order, near the flight condition: a unit
/// quaternion, rates to 0.2 rad/s, velocity 235.92 m/s give or take 20, thrusts around
/// 45,500 N, filter states to 0.1 rad.
fn random_spec_state(rng: &mut rand::rngs::StdRng) -> [f64; STATES] {
    let mut x = [0.0; STATES];
    let q: [f64; 4] = std::array::from_fn(|k| {
        if k == 0 {
            1.0
        } else {
            rng.random_range(-0.3..0.3)
        }
    });
    let norm = q.iter().map(|v| v * v).sum::<f64>().sqrt();
    for k in 0..4 {
        // Off the unit sphere by up to 1e-3, so the stabilising term is exercised.
        x[k] = q[k] / norm * (1.0 + rng.random_range(-1e-3..1e-3));
    }
    for rate in &mut x[4..7] {
        *rate = rng.random_range(-0.2..0.2);
    }
    x[7] = 235.92 + rng.random_range(-20.0..20.0);
    x[8] = rng.random_range(-10.0..10.0);
    x[9] = rng.random_range(-10.0..10.0);
    for position in &mut x[10..13] {
        *position = rng.random_range(-1000.0..1000.0);
    }
    for thrust in &mut x[13..17] {
        *thrust = 45500.0 + rng.random_range(-5000.0..5000.0);
    }
    x[17] = rng.random_range(-0.1..0.1);
    x[18] = rng.random_range(-0.1..0.1);
    x
}

#[test]
fn b1_from_components_has_the_hand_written_derivative_and_jacobian() {
    agrees_with_the_hand_written_copy(fleet(3).unwrap(), 3);
}

/// The same parts flattened at compile time into one component a copy (`#[flatten]`):
/// one graph, one symbolic Jacobian, the same numbers.
#[test]
fn b1_flattened_has_the_hand_written_derivative_and_jacobian() {
    agrees_with_the_hand_written_copy(flat_fleet(3).unwrap(), 3);
}

/// The flattened copy with B1's data fixed at compile time (`fixed { .. }`): numbers
/// in the equations, folded with them, and the same derivative and Jacobian.
#[test]
fn b1_with_its_data_fixed_has_the_hand_written_derivative_and_jacobian() {
    agrees_with_the_hand_written_copy(fixed_fleet(3).unwrap(), 3);
}

/// A fixed item is no longer settable, and saying so names it: a parameter is refused
/// by its path, an input is not one of the model's any more. `parameter` still reads
/// the fixed value.
#[test]
fn fixed_items_are_refused_by_name() {
    let mut model = fixed_fleet(2).unwrap();
    let refused = model
        .set_parameter("copies[1].xf[2]", "loc", &[0.0, 1.0, 0.0])
        .unwrap_err()
        .to_string();
    assert!(
        refused.contains("xf[2].loc") && refused.contains("fixed"),
        "{refused}"
    );
    assert_eq!(
        model.parameter("copies[1].xf[2]", "loc").unwrap(),
        vec![0.0, 12.0, 0.0]
    );
    let refused = model
        .set_input("copies[0].af.cma", &[-1.0])
        .unwrap_err()
        .to_string();
    assert!(
        refused.contains("af.cma") && refused.contains("fixed"),
        "{refused}"
    );
    // The gusts' starts stay settable.
    model.set_input("copies[1].gu.tst", &[3.0]).unwrap();
}

/// One copy built from components with its data fixed, run as `b1_fleet` runs it (Gear
/// at rtol = atol = 1e-11), ends within 1e-6 of the one-component B1 (the spec's
/// equations) run tight (DOPRI5 at 1e-12), by the spec's error rule: the largest
/// relative difference over the final components of magnitude above 1e-3.
#[test]
fn one_fixed_copy_at_rtol_1e11_matches_a_tight_run_of_b1_to_1e6() {
    use crate::b1::{over_100_s, spec_error};
    use ae::runtime::Method;
    let reference = ae::demos::b1::fleet(1)
        .unwrap()
        .simulate(&over_100_s(Method::DormandPrince, 1e-12), &[])
        .unwrap()
        .final_state;
    let fixed = fixed_fleet(1)
        .unwrap()
        .simulate(&over_100_s(Method::Gear, 1e-11), &[])
        .unwrap()
        .final_state;
    let in_spec_order: Vec<f64> = SPEC_TO_COPY.iter().map(|&c| fixed[c]).collect();
    let error = spec_error(&reference, &in_spec_order);
    println!("B1 fixed copy, N = 1, Gear at 1e-11 against B1 by DOPRI5 at 1e-12: {error:e}");
    assert!(error < 1e-6, "{error:e}");
}

fn agrees_with_the_hand_written_copy<C: Part>(mut model: Model<C>, n: usize) {
    assert_eq!(model.n_states(), n * COPY_STATES);
    let mut rng = rand::rngs::StdRng::seed_from_u64(1919);
    for trial in 0..20 {
        // Before the gusts half the time, inside their windows (from 1, 1.5, 2 s for
        // 5 s) the other half. (After a window `initialize_switches` leaves GU's
        // switch at "during", not "after": a start past two thresholds moves it once.)
        let t = if trial % 2 == 0 {
            rng.random_range(1.0..6.0)
        } else {
            rng.random_range(0.0..1.0)
        };
        let specs: Vec<[f64; STATES]> = (0..n).map(|_| random_spec_state(&mut rng)).collect();
        let mut x = vec![0.0; n * COPY_STATES];
        for (i, spec) in specs.iter().enumerate() {
            for (k, &c) in SPEC_TO_COPY.iter().enumerate() {
                x[i * COPY_STATES + c] = spec[k];
            }
        }
        // The gusts' switches as a run reaching t has them (on inside the window).
        let x = model.initialize_switches(t, &x).unwrap();
        let mut dx = vec![0.0; x.len()];
        model.rhs(t, &x, &mut dx);
        let mut jac = faer::Mat::<f64>::zeros(x.len(), x.len());
        model.jacobian(t, &x, jac.as_mut());
        for (i, spec) in specs.iter().enumerate() {
            let mut hand = [0.0; STATES];
            HandFleet::copy_rhs(i, t, spec, &mut hand);
            let mut hand_jac = [[0.0; STATES]; STATES];
            HandFleet::copy_jacobian(i, t, spec, &mut hand_jac);
            let scale = hand.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (k, &c) in SPEC_TO_COPY.iter().enumerate() {
                let ours = dx[i * COPY_STATES + c];
                assert!(
                    (ours - hand[k]).abs() <= 1e-12 * hand[k].abs().max(1e-3 * scale),
                    "t {t}, copy {i}, state {k}: {ours} against {}",
                    hand[k]
                );
                let row_scale = hand_jac[k].iter().fold(0.0f64, |m, v| m.max(v.abs()));
                for (l, &d) in SPEC_TO_COPY.iter().enumerate() {
                    let ours = jac[(i * COPY_STATES + c, i * COPY_STATES + d)];
                    assert!(
                        (ours - hand_jac[k][l]).abs() <= 1e-12 * row_scale.max(1e-300),
                        "t {t}, copy {i}, d state {k} / d state {l}: {ours} against {}",
                        hand_jac[k][l]
                    );
                }
            }
        }
    }
}

/// Linear analysis reads the flattened copy's full Jacobian (every block, through the
/// parts' outputs): the same names, A, B, C and D as the copy wired at run time, to
/// 1e-12 of each matrix's largest entry.
#[test]
fn b1_flattened_linearises_as_the_wired_copy() {
    let (mut wired, mut flat) = (fleet(2).unwrap(), flat_fleet(2).unwrap());
    let x = wired.initial_state().to_vec();
    assert_eq!(flat.initial_state(), &x[..]);
    let labels = |n: usize, label: &dyn Fn(usize) -> String| (0..n).map(label).collect::<Vec<_>>();
    assert_eq!(
        labels(x.len(), &|i| wired.state_label(i)),
        labels(x.len(), &|i| flat.state_label(i))
    );
    let inputs = ["copies[0].af.cma", "copies[1].en[2].tp"];
    let outputs = ["copies[0].rb.ea", "copies[1].ap.alp", "copies[1].xf[3].mcg"];
    let (t, x) = (3.0, x.iter().map(|v| v * 1.001).collect::<Vec<_>>());
    let a = wired.linearize(t, &x, &inputs, &outputs).unwrap();
    let b = flat.linearize(t, &x, &inputs, &outputs).unwrap();
    assert_eq!(a.state_names, b.state_names);
    assert_eq!(a.output_names, b.output_names);
    for (name, p, q) in [
        ("A", &a.a, &b.a),
        ("B", &a.b, &b.b),
        ("C", &a.c, &b.c),
        ("D", &a.d, &b.d),
    ] {
        let scale = p.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let worst = (p - q).iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(worst <= 1e-12 * scale, "{name}: {worst:e} of {scale:e}");
    }
}

/// A flattened copy holds what its parameters and free inputs alone give (its engines'
/// direction cosines, the Earth's frame) between calls. Changing an engine's mounting
/// angles, its position or the initial latitude must reach the next derivative and
/// Jacobian: each is checked against the copy wired at run time (which holds nothing)
/// to 1e-12, and against the values before the change (which must move).
#[test]
fn held_values_follow_the_inputs_and_parameters_they_come_from() {
    let (mut wired, mut flat) = (fleet(2).unwrap(), flat_fleet(2).unwrap());
    let mut rng = rand::rngs::StdRng::seed_from_u64(2024);
    let mut x = vec![0.0; 2 * COPY_STATES];
    for i in 0..2 {
        let spec = random_spec_state(&mut rng);
        for (k, &c) in SPEC_TO_COPY.iter().enumerate() {
            x[i * COPY_STATES + c] = spec[k];
        }
    }
    let t = 2.5;
    // The gusts' switches as a run reaching t has them, in both models.
    let x = wired.initialize_switches(t, &x).unwrap();
    assert_eq!(flat.initialize_switches(t, &x).unwrap(), x);
    let evaluate = |model: &mut dyn OdeSystem| {
        let mut dx = vec![0.0; x.len()];
        model.rhs(t, &x, &mut dx);
        let mut jac = faer::Mat::<f64>::zeros(x.len(), x.len());
        model.jacobian(t, &x, jac.as_mut());
        (dx, jac)
    };
    let agree = |what: &str, wired: &mut dyn OdeSystem, flat: &mut dyn OdeSystem| {
        let ((dw, jw), (df, jf)) = (evaluate(wired), evaluate(flat));
        let scale = dw.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for (i, (a, b)) in dw.iter().zip(&df).enumerate() {
            assert!(
                (a - b).abs() <= 1e-12 * scale,
                "{what}: dx[{i}] {b} against {a}"
            );
        }
        let jscale = jw.norm_max();
        assert!((&jw - &jf).norm_max() <= 1e-12 * jscale, "{what}: Jacobian");
        dw
    };
    let before = agree("as configured", &mut wired, &mut flat);
    let change = |model: &mut dyn Set, what: &str| match what {
        "copies[1].xf[2].eul" => model.input(what, &[0.1, 0.05, -0.02]),
        "copies[0].xf[1].loc" => model.parameter("copies[0].xf[1]", "loc", &[1.0, -12.0, 0.5]),
        _ => model.parameter("copies[1].ea", "lai", &[30.0]),
    };
    let changes = [
        "copies[1].xf[2].eul",
        "copies[0].xf[1].loc",
        "copies[1].ea.lai",
    ];
    let mut last = before;
    for what in changes {
        change(&mut wired, what);
        change(&mut flat, what);
        let now = agree(what, &mut wired, &mut flat);
        let moved = now
            .iter()
            .zip(&last)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(
            moved > 1e-6,
            "{what}: the derivative did not change ({moved:e})"
        );
        last = now;
    }
}

/// The held values are read only while the inputs they came from are what they were:
/// a copy held at one mounting angle and called at another (a call the model never
/// makes, since it holds again after every setting) computes them afresh, and gives
/// the derivative of a copy that holds nothing, bit for bit.
#[test]
fn held_values_are_not_read_for_other_inputs() {
    use ae::demos::b1_components::B1CopyFlat;
    use ae::runtime::Component;
    let meta = <B1CopyFlat as Component>::META;
    // (xf[0]: its force reaches the sum at the summers' default gains.)
    let eul = meta
        .inputs
        .iter()
        .find(|p| p.name == "xf[0].eul")
        .unwrap()
        .offset;
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    let spec = random_spec_state(&mut rng);
    let mut x = vec![0.0; COPY_STATES];
    for (k, &c) in SPEC_TO_COPY.iter().enumerate() {
        x[c] = spec[k];
    }
    let (s, held_at) = (meta.switch_initial.to_vec(), meta.input_defaults.to_vec());
    let mut turned = held_at.clone();
    turned[eul..eul + 3].copy_from_slice(&[0.2, -0.1, 0.05]);
    let mut held = B1CopyFlat::default();
    Component::hold(&mut held, &held_at);
    let derivative = |copy: &B1CopyFlat, u: &[f64]| {
        let mut dx = vec![0.0; COPY_STATES];
        Component::derivatives(copy, 1.0, &x, &s, u, &mut dx);
        dx
    };
    let fresh = B1CopyFlat::default();
    assert_eq!(derivative(&held, &held_at), derivative(&fresh, &held_at));
    assert_eq!(derivative(&held, &turned), derivative(&fresh, &turned));
    // The angles turn the thrust: the velocity's derivative moves.
    let moved = derivative(&fresh, &turned)[7..10]
        .iter()
        .zip(&derivative(&fresh, &held_at)[7..10])
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(moved > 1e-6, "{moved:e}");
}

/// The settings the test above makes, on either model.
trait Set: OdeSystem {
    fn input(&mut self, name: &str, values: &[f64]);
    fn parameter(&mut self, instance: &str, name: &str, values: &[f64]);
}

impl<C: Part> Set for Model<C> {
    fn input(&mut self, name: &str, values: &[f64]) {
        self.set_input(name, values).unwrap();
    }
    fn parameter(&mut self, instance: &str, name: &str, values: &[f64]) {
        self.set_parameter(instance, name, values).unwrap();
    }
}
