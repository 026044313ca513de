//! PM (`ae::components::PointMass`) against its data sheet, `AC = G + F/MAS`,
//! `VE = integral of AC dt`:
//!
//! - free fall from a horizontal velocity and a constant force, simulated, against
//!   `VE(t) = VE(0) + (G + F/MAS) t`;
//! - the data sheet's default gravity `(0, 0, 9.8)` and the refusal of a mass <= 0;
//! - the generated Jacobian against central differences at seeded random points.

use ae::components::PointMass;
use ae::runtime::check::component_jacobian;
use ae::runtime::{Component, Method, ParameterError, SimOptions};
use rand::{Rng, SeedableRng};

ae::model! {
    /// One point mass, its force and gravity free.
    pub struct OneMass { pm: PointMass }
    connect {}
}

/// Runs PM from `ve0` under `f` and `g` for 10 s and checks `VE` and `AC` against the
/// closed form of constant acceleration.
fn check_constant_acceleration(mas: f64, f: [f64; 3], g: Option<[f64; 3]>, ve0: [f64; 3]) {
    let mut model = OneMass::default().build().unwrap();
    model.set_parameter("pm", "mas", &[mas]).unwrap();
    model.set_input("pm.f", &f).unwrap();
    if let Some(g) = g {
        model.set_input("pm.g", &g).unwrap();
    }
    model.set_initial("pm.vel", &ve0).unwrap();
    let g = g.unwrap_or([0.0, 0.0, 9.8]);
    let ac: [f64; 3] = std::array::from_fn(|i| g[i] + f[i] / mas);
    let options = SimOptions {
        t_stop: 10.0,
        dt_out: 0.5,
        method: Method::Gear,
        rtol: 1e-10,
        atol: 1e-10,
        ..SimOptions::default()
    };
    let record = [
        "pm.ve(1)", "pm.ve(2)", "pm.ve(3)", "pm.ac(1)", "pm.ac(2)", "pm.ac(3)",
    ];
    let run = model.simulate(&options, &record).unwrap();
    assert_eq!(run.history.len(), 21);
    for (&t, row) in run.history.time.iter().zip(&run.history.rows) {
        for i in 0..3 {
            let ve = ve0[i] + ac[i] * t;
            assert!(
                (row[i] - ve).abs() < 1e-9 * ve.abs().max(1.0),
                "t = {t}: VE({}) {} vs {ve}",
                i + 1,
                row[i]
            );
            assert!(
                (row[3 + i] - ac[i]).abs() <= 1e-15 * ac[i].abs().max(1.0),
                "AC({})",
                i + 1
            );
        }
    }
}

#[test]
fn free_fall_gains_g_t_downwards() {
    // Expected: with F = 0 and the default G = (0, 0, 9.8) (data sheet), a body thrown
    // along Xnr at 235.92 m/s (the frame's x along the velocity's trace) and 5 m/s up
    // has VE(t) = (235.92, 0, -5 + 9.8 t) and AC = (0, 0, 9.8): at t = 10 s, VE(3) =
    // 93 m/s down.
    check_constant_acceleration(288460.0, [0.0; 3], None, [235.92, 0.0, -5.0]);
}

#[test]
fn a_constant_force_adds_f_over_m() {
    // Expected: AC = G + F/MAS, VE(t) = VE(0) + AC t: a 500 kg body under F = (1000,
    // -2000, 500) N and G = (0, 0, 9.8) accelerates at (2, -4, 10.8) m/s^2; on a body
    // with a non-standard gravity (0.3, 0, 1.62) m/s^2 (a tilted lunar field), 20 N on
    // 4 kg along Ynr gives (0.3, 5, 1.62).
    check_constant_acceleration(
        500.0,
        [1000.0, -2000.0, 500.0],
        Some([0.0, 0.0, 9.8]),
        [10.0, 0.0, 0.0],
    );
    check_constant_acceleration(4.0, [0.0, 20.0, 0.0], Some([0.3, 0.0, 1.62]), [0.0; 3]);
}

#[test]
fn defaults_and_ranges() {
    // Expected: G defaults to (0, 0, 9.8) and F to 0 (data sheet); VE starts at rest;
    // MAS defaults to B1's 288,460 kg and must be positive (AC divides by it).
    assert_eq!(
        PointMass::META.input_defaults,
        &[0.0, 0.0, 0.0, 0.0, 0.0, 9.8]
    );
    assert_eq!(PointMass::META.state_initial, &[0.0; 3]);
    let mut pm = PointMass::default();
    assert_eq!(pm.parameter("mas"), Some(vec![288460.0]));
    for mas in [0.0, -1.0] {
        assert!(matches!(
            pm.set_parameter("mas", &[mas]),
            Err(ParameterError::OutOfRange { .. })
        ));
    }
}

#[test]
fn outputs_and_derivatives_at_random_points() {
    // Expected: VE = the state, AC = G + F/MAS and VE' = AC at seeded random points.
    let mut rng = rand::rngs::StdRng::seed_from_u64(2072);
    for _ in 0..20 {
        let mut pm = PointMass::default();
        let mas = rng.random_range(1.0..1e6);
        pm.set_parameter("mas", &[mas]).unwrap();
        let x: Vec<f64> = (0..3).map(|_| rng.random_range(-300.0..300.0)).collect();
        let u: Vec<f64> = (0..6).map(|_| rng.random_range(-1e5..1e5)).collect();
        let (mut y, mut dx) = ([0.0; 6], [0.0; 3]);
        pm.outputs(0.0, &x, &[], &u, &mut y);
        pm.derivatives(0.0, &x, &[], &u, &mut dx);
        for i in 0..3 {
            let ac = u[3 + i] + u[i] / mas;
            assert_eq!(y[i], x[i]);
            assert!((y[3 + i] - ac).abs() <= 1e-15 * ac.abs().max(1.0));
            assert_eq!(dx[i], y[3 + i]);
        }
    }
}

#[test]
fn jacobian_matches_central_differences() {
    // Expected: the generated blocks equal central differences (check::component_jacobian)
    // at seeded random points. Structural non-zeros: VE' on F and G element-wise (6), VE on
    // the state (3), AC on F and G element-wise (6): 15.
    let mut rng = rand::rngs::StdRng::seed_from_u64(2100);
    let mut worst: f64 = 0.0;
    for _ in 0..20 {
        let mut pm = PointMass::default();
        pm.set_parameter("mas", &[rng.random_range(0.5..1e3)])
            .unwrap();
        let x: Vec<f64> = (0..3).map(|_| rng.random_range(-300.0..300.0)).collect();
        let u: Vec<f64> = (0..6).map(|_| rng.random_range(-1e3..1e3)).collect();
        let check = component_jacobian(&pm, 0.0, &x, &[], &u);
        worst = worst.max(check.max_error);
        assert!(check.max_error < 1e-7, "{}", check.worst);
        assert_eq!(check.entries, 15);
    }
    println!("PM: worst Jacobian error {worst:.1e}");
}
