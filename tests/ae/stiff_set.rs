//! The stiff test set (issue 11): Gear on Robertson to 1e11, Van der Pol at mu = 1000,
//! HIRES, Pollution and the Oregonator (`ae::runtime::solve::problems`). Expected final
//! states are the published reference solutions of Mazzia & Magherini, "Test Set for
//! Initial Value Problem Solvers", release 2.4 (the `solut` routines of `rober.f`,
//! `vdpol.f` rescaled to the classic form, `hires.f`, `pollu.f`, `orego.f`), compared
//! with the Test Set's mixed error `max |y - ref| / (|ref| + atol/rtol)`. The Jacobians
//! are checked against central differences of the right-hand sides. The work counts are
//! printed (`--nocapture`) and bounded by today's counts + 30 %, so a change to the
//! integrator that costs work fails here.

use ae::runtime::check::system_jacobian;
use ae::runtime::solve::bdf;
use ae::runtime::solve::problems::{
    mixed_error, Hires, Oregonator, Pollution, Robertson, VanDerPol,
};
use ae::runtime::{LinearSolver, OdeSystem, RunSummary, SimOptions};
use rand::{Rng, SeedableRng};

/// Work measured on this machine when the test was written, at one `rtol`.
struct Today {
    rtol: f64,
    steps: usize,
    rhs_evaluations: usize,
    newton_iterations: usize,
}

/// Work may grow by this factor over [`Today`] before the test fails.
const WORK_MARGIN: f64 = 1.3;

/// Gear on `sys` from `x0` to `t_end` at `rtol`, `atol = rtol * atol_per_rtol`.
fn gear<S: OdeSystem>(
    sys: &mut S,
    x0: &[f64],
    t_end: f64,
    rtol: f64,
    atol_per_rtol: f64,
    linear_solver: LinearSolver,
) -> RunSummary {
    let options = SimOptions {
        t_stop: t_end,
        dt_out: t_end,
        rtol,
        atol: rtol * atol_per_rtol,
        linear_solver,
        ..SimOptions::default()
    };
    bdf(sys, x0, &options, |_, _, _| {}).expect("the run reaches its end")
}

/// Runs `sys` at each of `today`'s tolerances: the final state within
/// `max_error_per_rtol * rtol` of `reference` (mixed error), the work within
/// [`WORK_MARGIN`] of `today`'s.
fn check_runs<S: OdeSystem>(
    name: &str,
    sys: &mut S,
    (x0, t_end, reference): (&[f64], f64, &[f64]),
    atol_per_rtol: f64,
    max_error_per_rtol: f64,
    today: &[Today],
) {
    for today in today {
        let rtol = today.rtol;
        let run = gear(sys, x0, t_end, rtol, atol_per_rtol, LinearSolver::Auto);
        let s = run.stats;
        let error = mixed_error(&run.final_state, reference, atol_per_rtol);
        println!(
            "{name} rtol {rtol:e}: {} steps, {} rejected, {} rhs, {} Jacobians, {} LUs, {} \
             Newton iterations ({:.2} a step), error {error:.2e} ({:.1} rtol)",
            s.steps,
            s.rejected_steps,
            s.rhs_evaluations,
            s.jacobian_evaluations,
            s.factorizations,
            s.newton_iterations,
            s.newton_iterations as f64 / s.steps as f64,
            error / rtol
        );
        assert!(
            error <= max_error_per_rtol * rtol,
            "{name} rtol {rtol:e}: error {error:e}, final {:?}",
            run.final_state
        );
        for (what, count, measured) in [
            ("steps", s.steps, today.steps),
            ("rhs evaluations", s.rhs_evaluations, today.rhs_evaluations),
            (
                "Newton iterations",
                s.newton_iterations,
                today.newton_iterations,
            ),
        ] {
            assert!(
                count as f64 <= WORK_MARGIN * measured as f64,
                "{name} rtol {rtol:e}: {count} {what}, more than {WORK_MARGIN} x {measured}"
            );
        }
        // CVODE's Newton test with the rate remembered (issue 11's target: at most 1.3
        // iterations a step; measured 1.04 .. 1.14 here).
        let per_step = s.newton_iterations as f64 / s.steps as f64;
        assert!(
            per_step <= 1.3,
            "{name} rtol {rtol:e}: {per_step:.2} a step"
        );
    }
}

/// The largest of `|x0_i|` and `|reference_i|`: a typical size of each state.
fn sizes(x0: &[f64], reference: &[f64]) -> Vec<f64> {
    x0.iter()
        .zip(reference)
        .map(|(a, b)| a.abs().max(b.abs()))
        .collect()
}

/// The exact Jacobian against central differences at the initial state, the reference
/// state and three seeded random states whose components are `sizes_i` times a uniform
/// factor in `[0.5, 1.5]`. (States far larger than the problem's own make its fast
/// rates so large that the differences lose the small entries to rounding.)
fn check_jacobian<S: OdeSystem>(
    name: &str,
    sys: &mut S,
    x0: &[f64],
    reference: &[f64],
    sizes: &[f64],
) {
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    let mut points = vec![x0.to_vec(), reference.to_vec()];
    for _ in 0..3 {
        points.push(
            sizes
                .iter()
                .map(|s| s * rng.random_range(0.5..1.5))
                .collect(),
        );
    }
    for x in &points {
        let check = system_jacobian(sys, 0.0, x);
        assert!(check.max_error < 1e-6, "{name} at {x:?}: {check:?}");
    }
}

#[test]
fn robertson_to_1e11_matches_the_test_set() {
    // Reference: rober.f's solut, y(1e11). Measured: error 0.23 rtol at 1e-6 and 0.014 rtol
    // at 1e-8 (y1 = 2e-8 at the end, under relative control with atol/rtol = 1e-10).
    let mut sys = Robertson;
    let (x0, reference) = (sys.initial(), sys.reference());
    // y2 at the size of its peak, about 3.6e-5 (Hairer & Wanner IV.1), not its end value.
    check_jacobian("robertson", &mut sys, &x0, &reference, &[1.0, 3.6e-5, 1.0]);
    // Today's measured counts + 30 % bound the work (re-measured with issue 11's step
    // control and its new Jacobian after slow convergence).
    let today = [
        Today {
            rtol: 1e-6,
            steps: 1346,
            rhs_evaluations: 1438,
            newton_iterations: 1436,
        },
        Today {
            rtol: 1e-8,
            steps: 2692,
            rhs_evaluations: 2827,
            newton_iterations: 2825,
        },
    ];
    let problem = (x0.as_slice(), sys.t_end(), reference.as_slice());
    check_runs(
        "robertson",
        &mut sys,
        problem,
        Robertson::ATOL_PER_RTOL,
        30.0,
        &today,
    );
}

#[test]
fn van_der_pol_at_mu_1000_matches_the_test_set() {
    // Reference: vdpol.f's solut z(2) in scaled time s = t/mu, z2 = mu y2, eps = 1/mu^2
    // = 1e-6. That rescaling maps the classic form onto vdpol.f's exactly: checked here
    // on the right-hand sides at random states (dz1/ds = mu y1', dz2/ds = mu^2 y2').
    // Measured: error 0.52 rtol at 1e-6 and 0.59 rtol at 1e-8.
    let mut sys = VanDerPol { mu: 1000.0 };
    let eps = 1e-6;
    let mut rng = rand::rngs::StdRng::seed_from_u64(1000);
    for _ in 0..5 {
        let y = [rng.random_range(-2.5..2.5), rng.random_range(-1.0..1.0)];
        let mut dy = [0.0; 2];
        sys.rhs(0.0, &y, &mut dy);
        let z = [y[0], sys.mu * y[1]];
        let dz_test_set = [z[1], ((1.0 - z[0] * z[0]) * z[1] - z[0]) / eps];
        let dz_here = [sys.mu * dy[0], sys.mu * sys.mu * dy[1]];
        for (a, b) in dz_here.iter().zip(dz_test_set) {
            assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{a} vs {b}");
        }
    }
    assert!(VanDerPol { mu: 10.0 }.reference().is_none());
    let (x0, reference) = (sys.initial(), sys.reference().expect("mu = 1000"));
    assert_eq!(sys.t_end(), 2000.0);
    check_jacobian(
        "vdp1000",
        &mut sys,
        &x0,
        &reference,
        &sizes(&x0, &reference),
    );
    // Today's measured counts + 30 % bound the work (re-measured with issue 11's step
    // control and its new Jacobian after slow convergence).
    let today = [
        Today {
            rtol: 1e-6,
            steps: 1968,
            rhs_evaluations: 2229,
            newton_iterations: 2227,
        },
        Today {
            rtol: 1e-8,
            steps: 4171,
            rhs_evaluations: 4430,
            newton_iterations: 4428,
        },
    ];
    let problem = (x0.as_slice(), sys.t_end(), reference.as_slice());
    check_runs(
        "vdp1000",
        &mut sys,
        problem,
        VanDerPol::ATOL_PER_RTOL,
        30.0,
        &today,
    );
}

#[test]
fn hires_matches_the_test_set() {
    // Reference: hires.f's solut, y(321.8122). Measured: error 0.47 rtol at 1e-6 and 0.047 rtol
    // at 1e-8.
    let mut sys = Hires;
    let (x0, reference) = (sys.initial(), sys.reference());
    check_jacobian("hires", &mut sys, &x0, &reference, &sizes(&x0, &reference));
    // Today's measured counts + 30 % bound the work (re-measured with issue 11's step
    // control and its new Jacobian after slow convergence).
    let today = [
        Today {
            rtol: 1e-6,
            steps: 633,
            rhs_evaluations: 704,
            newton_iterations: 702,
        },
        Today {
            rtol: 1e-8,
            steps: 1116,
            rhs_evaluations: 1179,
            newton_iterations: 1177,
        },
    ];
    let problem = (x0.as_slice(), sys.t_end(), reference.as_slice());
    check_runs(
        "hires",
        &mut sys,
        problem,
        Hires::ATOL_PER_RTOL,
        30.0,
        &today,
    );
}

/// The structural non-zeros of pollu.f's `jeval`, (row, column) from 1, row by row.
#[rustfmt::skip]
const POLLU_JEVAL: [(usize, usize); 82] = [
    (1, 1), (1, 11), (1, 6), (1, 4), (1, 19), (1, 2), (1, 13), (1, 20), (1, 5), (1, 10),
    (2, 4), (2, 5), (2, 11), (2, 10), (2, 19), (2, 1), (2, 2),
    (3, 1), (3, 4), (3, 16), (3, 19), (3, 3),
    (4, 4), (4, 2), (4, 1), (4, 3),
    (5, 5), (5, 2), (5, 7), (5, 6), (5, 9), (5, 14), (5, 17),
    (6, 6), (6, 7), (6, 9), (6, 1), (6, 17), (6, 2), (6, 5), (6, 16),
    (7, 7), (7, 6), (7, 14),
    (8, 7), (8, 6), (8, 9),
    (9, 9), (9, 6),
    (10, 10), (10, 2), (10, 9), (10, 11),
    (11, 11), (11, 2), (11, 1), (11, 9), (11, 6), (11, 13),
    (12, 11), (12, 2),
    (13, 13), (13, 11), (13, 1),
    (14, 14), (14, 10), (14, 2),
    (15, 1), (15, 6),
    (16, 16), (16, 4),
    (17, 17), (17, 6),
    (18, 17), (18, 6),
    (19, 19), (19, 1), (19, 4), (19, 20),
    (20, 20), (20, 1), (20, 19),
];

#[test]
fn pollution_matches_the_test_set() {
    // Reference: pollu.f's solut, y(60); the Jacobian's structure is pollu.f's jeval's.
    // Measured: error 0.023 rtol at 1e-6 and 0.055 rtol at 1e-8.
    let mut sys = Pollution::new();
    let (x0, reference) = (sys.initial(), sys.reference());
    check_jacobian(
        "pollution",
        &mut sys,
        &x0,
        &reference,
        &sizes(&x0, &reference),
    );

    // The published pattern is jeval's, and its values are the dense Jacobian's.
    let pattern = sys.jacobian_pattern().expect("a pattern");
    let mut entries: Vec<(usize, usize)> = (0..pattern.n)
        .flat_map(|j| {
            let rows = &pattern.row_idx[pattern.col_ptr[j]..pattern.col_ptr[j + 1]];
            rows.iter().map(move |&i| (i + 1, j + 1))
        })
        .collect();
    entries.sort();
    let mut expected = POLLU_JEVAL.to_vec();
    expected.sort();
    assert_eq!(entries, expected);
    let y = &reference;
    let mut values = vec![f64::NAN; pattern.row_idx.len()];
    sys.jacobian_values(0.0, y, &mut values);
    let mut dense = faer::Mat::<f64>::zeros(20, 20);
    sys.jacobian(0.0, y, dense.as_mut());
    // The values put back in place: the dense Jacobian, zero outside the pattern.
    let mut scattered = faer::Mat::<f64>::zeros(20, 20);
    for (j, column) in pattern.col_ptr.windows(2).enumerate() {
        for e in column[0]..column[1] {
            scattered[(pattern.row_idx[e], j)] = values[e];
        }
    }
    for i in 0..20 {
        for j in 0..20 {
            assert_eq!(scattered[(i, j)], dense[(i, j)], "({i}, {j})");
        }
    }

    // Today's measured counts + 30 % bound the work (re-measured with issue 11's step
    // control and its new Jacobian after slow convergence).
    let today = [
        Today {
            rtol: 1e-6,
            steps: 561,
            rhs_evaluations: 593,
            newton_iterations: 591,
        },
        Today {
            rtol: 1e-8,
            steps: 1034,
            rhs_evaluations: 1077,
            newton_iterations: 1075,
        },
    ];
    let problem = (x0.as_slice(), sys.t_end(), reference.as_slice());
    check_runs(
        "pollution",
        &mut sys,
        problem,
        Pollution::ATOL_PER_RTOL,
        30.0,
        &today,
    );

    // The sparse LU (on the pattern) solves the same Newton systems as the dense one, to
    // rounding. A rounding difference can move one step-size decision (at rtol 1e-6 the
    // sparse run takes 562 steps to the dense run's 561), so the two final states agree
    // to a small part of the tolerance rather than to rounding.
    let t_end = sys.t_end();
    let factor = Pollution::ATOL_PER_RTOL;
    let dense_run = gear(&mut sys, &x0, t_end, 1e-6, factor, LinearSolver::Dense);
    let sparse_run = gear(&mut sys, &x0, t_end, 1e-6, factor, LinearSolver::Sparse);
    let difference = mixed_error(&sparse_run.final_state, &dense_run.final_state, factor);
    println!(
        "pollution rtol 1e-6, sparse LU: {:?}; final state {difference:.1e} from the dense LU's",
        sparse_run.stats
    );
    assert!(difference < 0.01 * 1e-6, "{difference:e}");
    let sparse_error = mixed_error(&sparse_run.final_state, &sys.reference(), factor);
    assert!(sparse_error < 30.0 * 1e-6, "{sparse_error:e}");
}

#[test]
fn oregonator_matches_the_test_set() {
    // Reference: orego.f's solut, y(360). Measured: error 1.6 rtol at 1e-6 and 0.57 rtol
    // at 1e-8 (with SciPy's looser step safety of 0.9 it was 59 and 124: over a period whose
    // spikes rise five orders of magnitude, the global error grows past the local
    // tolerance); bounded at 30 rtol as the others.
    let mut sys = Oregonator;
    let (x0, reference) = (sys.initial(), sys.reference());
    check_jacobian(
        "oregonator",
        &mut sys,
        &x0,
        &reference,
        &sizes(&x0, &reference),
    );
    // Today's measured counts + 30 % bound the work (re-measured with issue 11's step
    // control and its new Jacobian after slow convergence).
    let today = [
        Today {
            rtol: 1e-6,
            steps: 2581,
            rhs_evaluations: 2968,
            newton_iterations: 2966,
        },
        Today {
            rtol: 1e-8,
            steps: 5241,
            rhs_evaluations: 5605,
            newton_iterations: 5603,
        },
    ];
    let problem = (x0.as_slice(), sys.t_end(), reference.as_slice());
    check_runs(
        "oregonator",
        &mut sys,
        problem,
        Oregonator::ATOL_PER_RTOL,
        30.0,
        &today,
    );
}
