use super::modes::group_modes;
use super::*;
use nalgebra::{Complex, DMatrix};

fn model(a: DMatrix<f64>, b: DMatrix<f64>, c: DMatrix<f64>) -> LinearModel {
    let d = DMatrix::zeros(c.nrows(), b.ncols());
    LinearModel {
        a,
        b,
        c,
        d,
        state_names: Vec::new(),
        input_names: Vec::new(),
        output_names: Vec::new(),
        frozen_states: Vec::new(),
    }
}

fn autonomous(a: DMatrix<f64>) -> LinearModel {
    let n = a.nrows();
    model(a, DMatrix::zeros(n, 0), DMatrix::identity(n, n))
}

fn block_diag(blocks: &[DMatrix<f64>]) -> DMatrix<f64> {
    let n = blocks.iter().map(|b| b.nrows()).sum();
    let mut out = DMatrix::zeros(n, n);
    let mut at = 0;
    for b in blocks {
        out.view_mut((at, at), b.shape()).copy_from(b);
        at += b.nrows();
    }
    out
}

/// Second-order block with eigenvalues `re +- i im`.
fn oscillator(re: f64, im: f64) -> DMatrix<f64> {
    DMatrix::from_row_slice(2, 2, &[re, im, -im, re])
}

/// Seeded pseudo-random numbers in [-1, 1).
fn uniform(seed: u64, count: usize) -> Vec<f64> {
    use rand::{Rng, SeedableRng};
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    (0..count).map(|_| rng.random_range(-1.0..1.0)).collect()
}

fn assert_modal(a: &DMatrix<f64>, tol: f64) {
    let m = autonomous(a.clone());
    let e = m.eigen_decomposition().unwrap();
    let ac = a.map(|x| Complex::new(x, 0.0));
    let lambda = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(e.values.clone()));
    let residual = &ac * &e.vectors - &e.vectors * lambda;
    let scale = a.norm().max(1.0);
    for z in residual.iter() {
        assert!(z.norm() < tol * scale, "A V - V L entry {z}");
    }
    for column in e.vectors.column_iter() {
        let largest = column.iter().map(|z| z.norm()).fold(0.0, f64::max);
        assert!((largest - 1.0).abs() < 1e-15);
        assert!(column.iter().any(|z| *z == Complex::new(1.0, 0.0)));
    }
}

/// x'' + 0.4 x' + 4 x = 0: s^2 + 2 zeta wn s + wn^2 with wn = 2, zeta = 0.1, so
/// s = -0.2 +- i sqrt(4 - 0.04) = -0.2 +- i sqrt(3.96).
#[test]
fn second_order_roots_frequency_and_damping() {
    let m = autonomous(DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -4.0, -0.4]));
    let values = m.eigenvalues();
    assert_eq!(values.len(), 2);
    let root = 3.96_f64.sqrt();
    assert!((values[0] - Complex::new(-0.2, root)).norm() < 1e-13);
    assert!((values[1] - Complex::new(-0.2, -root)).norm() < 1e-13);
    let modes = m.modes();
    assert_eq!(modes.len(), 1);
    assert!((modes[0].real + 0.2).abs() < 1e-13);
    assert!((modes[0].imag - root).abs() < 1e-13);
    assert!((modes[0].natural_frequency - 2.0).abs() < 1e-13);
    assert!((modes[0].damping_ratio - 0.1).abs() < 1e-13);
    assert!(modes[0].is_oscillatory());
}

/// Upper triangular: the eigenvalues are the diagonal, 0.5, -1, -2 in |real| order;
/// the unstable root has damping ratio -1, the stable ones 1.
#[test]
fn triangular_three_by_three() {
    let a = DMatrix::from_row_slice(3, 3, &[-1.0, 2.0, 3.0, 0.0, -2.0, 4.0, 0.0, 0.0, 0.5]);
    let modes = autonomous(a.clone()).modes();
    let reals: Vec<f64> = modes.iter().map(|m| m.real).collect();
    let expected = [0.5, -1.0, -2.0];
    for (got, want) in reals.iter().zip(expected) {
        assert!((got - want).abs() < 1e-13, "{reals:?}");
    }
    assert_eq!(modes.len(), 3);
    assert!(modes.iter().all(|m| m.imag == 0.0));
    assert_eq!(modes[0].damping_ratio, -1.0);
    assert_eq!(modes[1].damping_ratio, 1.0);
    assert!((modes[2].natural_frequency - 2.0).abs() < 1e-13);
    assert_modal(&a, 1e-12);
}

/// A zero root (an integrator) prints as EASY5 prints it: frequency 0, damping 0.
#[test]
fn zero_eigenvalue_mode() {
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, -3.0]);
    let modes = autonomous(a).modes();
    assert_eq!(modes.len(), 2);
    assert_eq!(modes[0].natural_frequency, 0.0);
    assert_eq!(modes[0].damping_ratio, 0.0);
    assert!((modes[1].real + 3.0).abs() < 1e-13);
}

/// Modes come out by |real part| ascending whatever the order of the blocks.
#[test]
fn modes_ordered_by_absolute_real_part() {
    let a = block_diag(&[
        oscillator(-0.371975, 0.887420),
        DMatrix::from_element(1, 1, -0.561231),
        oscillator(-3.298844e-2, 0.946024),
        DMatrix::from_element(1, 1, -7.266407e-3),
        oscillator(-3.289695e-3, 6.717886e-2),
    ]);
    let modes = autonomous(a.clone()).modes();
    let expected = [
        (-3.289695e-3, 6.717886e-2),
        (-7.266407e-3, 0.0),
        (-3.298844e-2, 0.946024),
        (-0.371975, 0.887420),
        (-0.561231, 0.0),
    ];
    assert_eq!(modes.len(), expected.len());
    for (mode, (re, im)) in modes.iter().zip(expected) {
        assert!((mode.real - re).abs() < 1e-12, "{modes:?}");
        assert!((mode.imag - im).abs() < 1e-12, "{modes:?}");
    }
    assert_modal(&a, 1e-12);
}

/// Conjugates that are only conjugate to rounding still pair, each with its own
/// partner, and a root with a rounding-level imaginary part is real.
#[test]
fn pairing_is_robust_to_rounding() {
    let values = [
        Complex::new(-1.0, 2.0),
        Complex::new(-1.0 + 3e-15, 1.0),
        Complex::new(-3.0, 4e-16),
        Complex::new(-1.0 - 2e-15, -2.0 + 5e-15),
        Complex::new(-1.0, -1.0 - 4e-15),
        Complex::new(0.5, 0.0),
    ];
    let groups = group_modes(&values, 5.0);
    assert_eq!(groups.len(), 4);
    let pairs: Vec<(usize, Option<usize>)> = groups.iter().map(|g| (g.first, g.second)).collect();
    // Order: 0.5, the pair at -1 +- i (|real| a rounding below 1), -1 +- 2i, -3.
    assert_eq!(pairs, [(5, None), (1, Some(4)), (0, Some(3)), (2, None)]);
    assert_eq!(groups[3].mode.imag, 0.0);
    assert!((groups[2].mode.imag - 2.0).abs() < 1e-14);
    assert!((groups[2].mode.real + 1.0).abs() < 1e-14);
}

/// A complex root with no conjugate anywhere near is a mode of its own.
#[test]
fn unpaired_complex_root_is_its_own_mode() {
    let values = [Complex::new(-1.0, 2.0), Complex::new(-1.0, -3.0)];
    let groups = group_modes(&values, 3.0);
    assert_eq!(groups.len(), 2);
    assert!(groups.iter().all(|g| g.second.is_none()));
    assert!((groups[1].mode.imag - 3.0).abs() < 1e-15);
}

/// A V = V Lambda for a dense seeded random 12x12 (real and complex roots mixed).
#[test]
fn modal_matrix_satisfies_eigen_equation() {
    let a = DMatrix::from_vec(12, 12, uniform(7, 144));
    assert_modal(&a, 1e-10);
    let values = autonomous(a).eigenvalues();
    let conjugates = values.iter().filter(|z| z.im != 0.0).count();
    assert!(conjugates > 0 && conjugates % 2 == 0);
}

/// A = [[0, 1], [-2, -3]] has eigenvalues -1, -2; B = (1, -1) is the eigenvector of
/// -1, so AB = -B and the -2 mode cannot be reached; C = (1, 1) is orthogonal to that
/// eigenvector, so CA = -2C and the -1 mode cannot be seen.
#[test]
fn controllability_and_observability_of_a_degenerate_pair() {
    let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -2.0, -3.0]);
    let b = DMatrix::from_row_slice(2, 1, &[1.0, -1.0]);
    let c = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
    let m = model(a.clone(), b, c);
    assert_eq!(
        m.controllability(),
        DMatrix::from_row_slice(2, 2, &[1.0, -1.0, -1.0, 1.0])
    );
    assert_eq!(
        m.observability(),
        DMatrix::from_row_slice(2, 2, &[1.0, 1.0, -2.0, -2.0])
    );
    assert_eq!(m.controllability_rank(), 1);
    assert_eq!(m.observability_rank(), 1);
    let full = model(
        a,
        DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
        DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
    );
    assert_eq!(full.controllability_rank(), 2);
    assert_eq!(full.observability_rank(), 2);
}

#[test]
fn rank_uses_a_relative_tolerance() {
    let tiny = DMatrix::from_row_slice(2, 2, &[1e-30, 2e-30, 2e-30, 4e-30]);
    assert_eq!(rank(&tiny), 1);
    let nearly = DMatrix::from_row_slice(2, 2, &[1.0, 1.0, 1.0, 1.0 + 1e-17]);
    assert_eq!(rank(&nearly), 1);
    assert_eq!(rank(&DMatrix::identity(3, 3)), 3);
    assert_eq!(rank(&DMatrix::zeros(3, 2)), 0);
    assert_eq!(rank(&DMatrix::from_element(1, 1, f64::NAN)), 0);
    assert_eq!(
        rank_with_tolerance(&DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 1e-6]), 1e-5),
        1
    );
}

/// Boeing 747 case 3 (Mach 0.8, 12 192 m) A matrices of appendix C, longitudinal and
/// lateral blocks together as in the guide's example 1, against the guide's
/// eigenvalue table (p. "Linearized Analysis of the Model":
/// -3.289695E-03 +- 6.717886E-02i, -7.266407E-03, -3.298844E-02 +- 0.946024i,
/// -0.371975 +- 0.887420i, -0.561231). The appendix prints A to five figures,
/// so agreement is to about 1e-4 relative (largest: the Dutch roll damping,
/// 3.48531E-02 here against 3.484943E-02).
#[test]
fn boeing_747_modes_match_the_guide() {
    let a_long = DMatrix::from_row_slice(
        4,
        4,
        &[
            -0.0068699, 0.013952, 0.0, -9.8, //
            -0.090542, -0.31512, 235.91, 0.0, //
            0.00038932, -0.003365, -0.4285, 0.0, //
            0.0, 0.0, 1.0, 0.0,
        ],
    );
    let a_lat = DMatrix::from_row_slice(
        4,
        4,
        &[
            -0.0558, 0.0, -235.92, 9.8, //
            -0.012649, -0.4331, 0.41255, 0.0, //
            0.0035595, -0.0061449, -0.14557, 0.0, //
            0.0, 1.0, 0.0, 0.0,
        ],
    );
    let a = block_diag(&[a_long, a_lat]);
    let modes = autonomous(a.clone()).modes();
    let guide = [
        (-3.289695e-3, 6.717886e-2, 6.725936e-2, 4.891058e-2),
        (-7.266407e-3, 0.0, 7.266407e-3, 1.0),
        (-3.298844e-2, 0.946024, 0.946599, 3.484943e-2),
        (-0.371975, 0.887420, 0.962226, 0.386578),
        (-0.561231, 0.0, 0.561231, 1.0),
    ];
    assert_eq!(modes.len(), guide.len(), "{modes:?}");
    for (mode, (re, im, wn, zeta)) in modes.iter().zip(guide) {
        let close = |got: f64, want: f64| (got - want).abs() <= 2e-4 * want.abs().max(1e-3);
        assert!(close(mode.real, re), "{mode:?} vs {re}");
        assert!(close(mode.imag, im), "{mode:?} vs {im}");
        assert!(close(mode.natural_frequency, wn), "{mode:?} vs {wn}");
        assert!(close(mode.damping_ratio, zeta), "{mode:?} vs {zeta}");
    }
    assert_modal(&a, 1e-10);
}

#[test]
fn bad_input_is_reported_not_panicked_on() {
    let not_square = autonomous(DMatrix::zeros(2, 3));
    assert!(matches!(
        not_square.check(),
        Err(LinearError::NotSquare { rows: 2, cols: 3 })
    ));
    assert!(not_square.eigenvalues().is_empty());
    assert!(not_square.modes().is_empty());
    assert_eq!(not_square.modal_matrix().shape(), (0, 0));
    assert_eq!(not_square.controllability_rank(), 0);
    assert!(not_square.report().contains("not square"));

    let mut nan = autonomous(DMatrix::identity(2, 2));
    nan.a[(1, 0)] = f64::NAN;
    assert!(matches!(
        nan.eigen_decomposition(),
        Err(LinearError::NotFinite {
            matrix: "A",
            row: 2,
            col: 1,
            ..
        })
    ));
    assert!(nan.mode_table().contains("not finite"));

    let mut wrong_d = model(
        DMatrix::identity(2, 2),
        DMatrix::zeros(2, 1),
        DMatrix::zeros(3, 2),
    );
    wrong_d.d = DMatrix::zeros(1, 1);
    assert!(matches!(
        wrong_d.check(),
        Err(LinearError::Dimension {
            matrix: "D",
            expected_rows: 3,
            expected_cols: 1,
            ..
        })
    ));
    let empty = autonomous(DMatrix::zeros(0, 0));
    assert!(empty.eigenvalues().is_empty());
    assert!(empty.report().contains("0 states"));
}

#[test]
fn report_has_every_section_and_the_names() {
    let mut m = model(
        DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -4.0, -0.4]),
        DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
        DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
    );
    m.state_names = vec!["X".into(), "XDOT".into()];
    m.input_names = vec!["F".into()];
    let report = m.report();
    for needle in [
        "SYSTEM MATRIX - A",
        "CONTROL MATRIX - B",
        "OUTPUT MATRIX - C",
        "FEEDTHROUGH MATRIX - D",
        "SYSTEM EIGENVALUES",
        "DAMPING RATIO",
        "-0.200000",
        "0.100000",
        "CONTROLLABILITY MATRIX RANK: 2 of 2",
        "OBSERVABILITY MATRIX RANK: 2 of 2",
        "XDOT",
        "y1",
        "-0.4000",
    ] {
        assert!(report.contains(needle), "missing {needle} in\n{report}");
    }
}
