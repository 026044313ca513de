//! Benchmark B1's model (`shared/benchmarks/B1-fleet.md`): the DSL airframe against
//! the hand-written one, its Jacobian against finite differences, and a run against a
//! tight-tolerance run of the same model.

use ae::demos::b1::{self, B1Airframe, HandFleet, STATES};
use ae::runtime::check::{self, system_jacobian};
use ae::runtime::{Component, Method, OdeSystem, SimOptions};

/// A state off trim, different for every copy and component.
fn perturbed(x0: &[f64], scale: f64) -> Vec<f64> {
    x0.iter()
        .enumerate()
        .map(|(i, v)| v + scale * (1.0 + (i % STATES) as f64) * (0.7 * i as f64).sin())
        .collect()
}

#[test]
fn the_dsl_fleet_is_the_hand_written_fleet() {
    // Expected: the hand-written plain-Rust equations of the spec, to rounding (1e-12
    // relative to max(1, |f|)), inside and outside the gusts of copies 0..3.
    let mut model = b1::fleet(4).unwrap();
    let hand = HandFleet { n: 4 };
    let x = perturbed(model.initial_state(), 1e-2);
    for t in [0.5, 1.7, 2.9, 4.0, 8.0] {
        let (mut a, mut b) = (vec![0.0; x.len()], vec![0.0; x.len()]);
        model.rhs(t, &x, &mut a);
        hand.rhs(t, &x, &mut b);
        for i in 0..x.len() {
            let error = (a[i] - b[i]).abs() / a[i].abs().max(1.0);
            assert!(
                error < 1e-12,
                "t = {t}, {}: {} vs {}",
                model.state_label(i),
                a[i],
                b[i]
            );
        }
    }
}

#[test]
fn the_fleet_jacobian_matches_central_differences() {
    // Expected: central differences of the derivative, to 1e-6 relative (the check's
    // rule), during copy 0's gust and before copy 1's.
    let mut model = b1::fleet(2).unwrap();
    let x = perturbed(model.initial_state(), 1e-3);
    for t in [2.0, 3.0] {
        let check = system_jacobian(&mut model, t, &x);
        assert!(check.max_error < 1e-6, "t = {t}: {}", check.worst);
    }
}

#[test]
fn copies_differentiated_in_pairs_are_each_copy_alone() {
    // Expected: each copy's own `Component::jacobian` (with its own gust start), bit
    // for bit: neighbouring copies are differentiated two at a time in SIMD lanes,
    // which must change no bit. At t = 1.2 copy 0 is in its gust and copy 1 not (the
    // pair takes both branches and falls back to one at a time); at 3.2 copies 0..4
    // are in and 5, 6 not; at 0.5 none is.
    let n = 8;
    let mut model = b1::fleet(n).unwrap();
    let x = perturbed(model.initial_state(), 1e-2);
    let pattern = model.jacobian_pattern().unwrap();
    let meta = &<B1Airframe as Component>::META;
    assert!(meta.pairs, "B1Airframe has a pair Jacobian");
    for t in [0.5, 1.2, 3.2] {
        let mut fleet = vec![f64::NAN; pattern.row_idx.len()];
        model.jacobian_values(t, &x, &mut fleet);
        let mut entries = 0;
        for i in 0..n {
            let copy = B1Airframe {
                tst: b1::gust_start(i),
                ..B1Airframe::default()
            };
            let xi = &x[i * STATES..(i + 1) * STATES];
            let [dfdx, ..] = check::jacobian_values(&copy, t, xi, &[], &[]);
            for (&(row, col), value) in meta.dfdx.iter().zip(&dfdx) {
                let (row, col) = (i * STATES + row as usize, i * STATES + col as usize);
                let column = &pattern.row_idx[pattern.col_ptr[col]..pattern.col_ptr[col + 1]];
                let k = pattern.col_ptr[col] + column.binary_search(&row).unwrap();
                assert_eq!(
                    fleet[k].to_bits(),
                    value.to_bits(),
                    "t = {t}, copy {i}, ({row}, {col})"
                );
                entries += 1;
            }
        }
        assert_eq!(entries, pattern.row_idx.len(), "every entry compared");
    }
}

#[test]
fn the_fleet_jacobian_is_the_hand_written_one() {
    // Expected: the chain rule written out by hand (`HandFleet::copy_jacobian`), on
    // every entry of the model's pattern, to 1e-10 relative to max(1, |J|) (two exact
    // Jacobians, differently associated), inside and outside the gusts of copies 0..3;
    // and the hand one against central differences of the hand derivative (1e-6).
    let mut model = b1::fleet(4).unwrap();
    let hand = HandFleet { n: 4 };
    let x = perturbed(model.initial_state(), 1e-2);
    let pattern = model.jacobian_pattern().unwrap();
    for t in [0.5, 1.7, 2.9, 4.0] {
        let mut generated = vec![0.0; pattern.row_idx.len()];
        let mut by_hand = vec![f64::NAN; pattern.row_idx.len()];
        model.jacobian_values(t, &x, &mut generated);
        hand.jacobian_values(t, &x, &pattern, &mut by_hand);
        for (e, (a, b)) in generated.iter().zip(&by_hand).enumerate() {
            assert!(
                (a - b).abs() <= 1e-10 * a.abs().max(1.0),
                "t = {t}, entry {e}: {a} vs {b}"
            );
        }
    }
    let (t, x0) = (2.9, &x[..STATES]);
    let mut block = [[0.0; STATES]; STATES];
    HandFleet::copy_jacobian(0, t, x0, &mut block);
    for col in 0..STATES {
        let step = 1e-6 * x0[col].abs().max(1.0);
        let (mut up, mut down) = (x0.to_vec(), x0.to_vec());
        up[col] += step;
        down[col] -= step;
        let (mut f_up, mut f_down) = (vec![0.0; STATES], vec![0.0; STATES]);
        HandFleet::copy_rhs(0, t, &up, &mut f_up);
        HandFleet::copy_rhs(0, t, &down, &mut f_down);
        for (row, (u, d)) in f_up.iter().zip(&f_down).enumerate() {
            let fd = (u - d) / (2.0 * step);
            let exact = block[row][col];
            assert!(
                (fd - exact).abs() <= 1e-6 * exact.abs().max(1.0),
                "({row}, {col}): {exact} vs {fd}"
            );
        }
    }
}

/// B1's run, 0 to 100 s, its final state alone, at rtol = atol = `rtol`.
pub fn over_100_s(method: Method, rtol: f64) -> SimOptions {
    SimOptions {
        t_stop: 100.0,
        dt_out: 100.0,
        method,
        rtol,
        atol: rtol,
        ..SimOptions::default()
    }
}

/// B1-fleet.md's error of a run: the largest relative difference from the reference
/// over the components whose reference magnitude exceeds 1e-3 (both in B1's order).
pub fn spec_error(reference: &[f64], run: &[f64]) -> f64 {
    reference
        .iter()
        .zip(run)
        .filter(|(r, _)| r.abs() > 1e-3)
        .map(|(r, g)| (r - g).abs() / r.abs())
        .fold(0.0, f64::max)
}

#[test]
fn one_copy_at_rtol_1e11_matches_a_tight_run_to_1e6() {
    // Expected: the same model at rtol = atol = 1e-12 (DOPRI5, itself within 2e-10 of a
    // 1e-13 run); the error rule of the spec: largest relative difference over the
    // components of magnitude above 1e-3. Gear's global error over these 100 s is about
    // 1e4 times its tolerance (1.3e-4 at 1e-8, 2.5e-6 at 1e-10, 3.5e-7 at 1e-11): the
    // speed issue takes that up.
    let run = |method, rtol| {
        let mut model = b1::fleet(1).unwrap();
        model
            .simulate(&over_100_s(method, rtol), &[])
            .unwrap()
            .final_state
    };
    let reference = run(Method::DormandPrince, 1e-12);
    let gear = run(Method::Gear, 1e-11);
    let error = spec_error(&reference, &gear);
    println!("B1, N = 1, Gear at 1e-11 against DOPRI5 at 1e-12: error {error:e}");
    assert!(error < 1e-6, "{error:e}: {gear:?} vs {reference:?}");
}
