//! Demo 1 (the tutorial model) against the guide's printed linear model and the exact
//! solution of its linear equations.

use ae::demos::data_dir;
use ae::demos::demo1::{self, Demo1, INPUTS, OUTPUTS};
use ae::runtime::check::system_jacobian;
use ae::runtime::io::read_ax;
use ae::runtime::linear::LinearModel;
use ae::runtime::{LinearSolver, Method, Model, SimOptions};
use nalgebra::DMatrix;

fn model() -> Model<Demo1> {
    demo1::build(&data_dir()).expect("demo 1 builds from the shipped files")
}

fn linear(model: &mut Model<Demo1>) -> LinearModel {
    let x0 = model.initial_state().to_vec();
    model
        .linearize(0.0, &x0, &INPUTS, &OUTPUTS)
        .expect("linear model")
}

/// The guide prints its matrices column by column; this turns such columns into a matrix.
fn from_columns(rows: usize, columns: &[&[f64]]) -> DMatrix<f64> {
    DMatrix::from_fn(rows, columns.len(), |i, j| columns[j][i])
}

/// Within `rel` of the printed value, or exactly zero where the guide prints 0.000.
fn assert_matches(name: &str, got: &DMatrix<f64>, printed: &DMatrix<f64>, rel: f64) {
    assert_eq!(got.shape(), printed.shape(), "{name} shape");
    for i in 0..got.nrows() {
        for j in 0..got.ncols() {
            let (g, p) = (got[(i, j)], printed[(i, j)]);
            assert!(
                (g - p).abs() <= rel * p.abs(),
                "{name}({},{}) = {g:e}, the guide prints {p:e}",
                i + 1,
                j + 1
            );
        }
    }
}

#[test]
fn system_and_control_matrices_match_the_tutorial() {
    // The tutorial's SYSTEM MATRIX - A and CONTROL MATRIX - B (Example 1, "Linearized
    // Analysis of the Model"), printed column by column: ST LL(1..4), ST LD(1..4).
    let ll = from_columns(
        4,
        &[
            &[-6.8701e-03, -9.0546e-02, 3.8935e-04, 0.0],
            &[1.3953e-02, -0.3151, -3.3651e-03, 0.0],
            &[0.0, 235.9, -0.4285, 1.0],
            &[-9.8, 0.0, 0.0, 0.0],
        ],
    );
    let ld = from_columns(
        4,
        &[
            &[-5.5798e-02, -1.2649e-02, 3.5595e-03, 0.0],
            &[0.0, -0.4331, -6.1452e-03, 1.0],
            &[-235.9, 0.4125, -0.1456, 0.0],
            &[9.8, 0.0, 0.0, 0.0],
        ],
    );
    let mut a = DMatrix::zeros(8, 8);
    a.view_mut((0, 0), (4, 4)).copy_from(&ll);
    a.view_mut((4, 4), (4, 4)).copy_from(&ld);
    let b = from_columns(
        8,
        &[
            &[-5.7317e-05, -5.512, -1.158, 0.0, 0.0, 0.0, 0.0, 0.0],
            &[0.0; 8],
            &[0.0, 0.0, 0.0, 0.0, 0.0, -0.1446, 3.7831e-03, 0.0],
            &[0.0, 0.0, 0.0, 0.0, 1.720, 0.1140, -0.4853, 0.0],
        ],
    );
    let lin = linear(&mut model());
    // 3 significant figures (the criterion); the agreement is in fact ~1e-4.
    assert_matches("A", &lin.a, &a, 1e-3);
    assert_matches("B", &lin.b, &b, 1e-3);
    // C maps the states to the named outputs: the identity (the tutorial says so).
    assert_matches("C", &lin.c, &DMatrix::identity(8, 8), 0.0);
    assert_eq!(lin.d, DMatrix::zeros(8, 4));
    assert_eq!(lin.state_names[0], "ll.st(1)");
    assert_eq!(lin.input_names, ["ll.de", "ll.dp", "ld.da", "ld.dr"]);
}

#[test]
fn eigenvalues_match_the_five_printed_modes() {
    // The tutorial's eigenvalue table: MODE 1..5, REAL, IMAGINARY.
    let printed = [
        (-3.289695e-03, 6.717886e-02),
        (-7.266407e-03, 0.0),
        (-3.298844e-02, 0.946024),
        (-0.371975, 0.887420),
        (-0.561231, 0.0),
    ];
    let modes = linear(&mut model()).modes();
    assert_eq!(modes.len(), 5);
    for (mode, (re, im)) in modes.iter().zip(printed) {
        // 4 significant figures asked; the printed 7 digits agree to ~1e-6.
        assert!(
            (mode.real - re).abs() <= 1e-4 * re.abs(),
            "real {} vs {re}",
            mode.real
        );
        assert!(
            (mode.imag - im).abs() <= 1e-4 * im.abs(),
            "imaginary {} vs {im}",
            mode.imag
        );
    }
    // Natural frequency and damping of the Dutch roll (mode 3) as printed.
    assert!((modes[2].natural_frequency - 0.946599).abs() < 1e-5);
    assert!((modes[2].damping_ratio - 3.484943e-02).abs() < 1e-6);
}

#[test]
fn derivative_tables_from_the_aux_file_equal_the_matrix_files() {
    // nondimcoefs.ax (the guide's Figure 5 layout) and the tutorial's matrix-editor
    // files carry the same appendix C data.
    let from_matrix_files = model();
    let mut from_aux = model();
    from_aux.set_parameter("lo", "cof", &[0.0; 18]).unwrap();
    from_aux.set_parameter("la", "cof", &[0.0; 16]).unwrap();
    from_aux
        .apply_aux(&read_ax(&data_dir().join("nondimcoefs.ax")).unwrap())
        .unwrap();
    for (instance, cols) in [("lo", 18), ("la", 16)] {
        let a = from_matrix_files.parameter(instance, "cof").unwrap();
        let b = from_aux.parameter(instance, "cof").unwrap();
        assert_eq!(a.len(), 4 * cols, "{instance}: four Mach rows");
        assert_eq!(a, b, "{instance}.cof");
    }
}

#[test]
fn flattened_jacobian_agrees_with_finite_differences() {
    let mut model = model();
    // Before, during and after the gusts, at perturbed states.
    for (t, scale) in [(0.5, 0.1), (3.0, 1.0), (4.2, -2.0), (20.0, 0.5)] {
        let x: Vec<f64> = (0..model.n_states())
            .map(|i| scale * (0.3 + 0.17 * i as f64).sin())
            .collect();
        model.reset_switches();
        model.initialize_switches(t, &x).unwrap();
        let check = system_jacobian(&mut model, t, &x);
        assert!(check.max_error < 1e-7, "t = {t}: {}", check.worst);
        assert!(
            check.entries >= 20,
            "the airframe couples its states: {} entries",
            check.entries
        );
    }
}

/// The exact response of the linear equations of LL and LD to the two gusts,
/// `x' = A x + A e g(t)` (the data sheets' `A (x + wind)`), with
/// `g(t) = MAG/2 (1 - cos(2 pi (t - TST)/LEN))` on `[TST, TST + LEN]`: on each interval
/// the gust is generated by a linear system, so the solution is a matrix exponential.
fn exact_response(a: &DMatrix<f64>, times: &[f64]) -> Vec<Vec<f64>> {
    let (mag, tst, len) = (10.0, 1.0, 5.0);
    let omega = 2.0 * std::f64::consts::PI / len;
    // Gust input columns: LL's W (state 2) takes WM(3), LD's V (state 5) takes WM(2).
    let gust_column: Vec<f64> = (0..8).map(|i| a[(i, 1)] + a[(i, 4)]).collect();
    // Augmented state (x, cos, sin, 1) during the gust.
    let mut m = DMatrix::zeros(11, 11);
    m.view_mut((0, 0), (8, 8)).copy_from(a);
    for (i, &b) in gust_column.iter().enumerate() {
        m[(i, 10)] = 0.5 * mag * b;
        m[(i, 8)] = -0.5 * mag * b;
    }
    m[(8, 9)] = -omega;
    m[(9, 8)] = omega;
    let mut z_start = nalgebra::DVector::zeros(11);
    z_start[8] = 1.0;
    z_start[10] = 1.0;
    let z_end = (m.clone() * len).exp() * &z_start;
    let x_end = z_end.rows(0, 8).into_owned();
    times
        .iter()
        .map(|&t| {
            if t <= tst {
                vec![0.0; 8]
            } else if t <= tst + len {
                let z = (m.clone() * (t - tst)).exp() * &z_start;
                z.rows(0, 8).iter().copied().collect()
            } else {
                ((a.clone() * (t - tst - len)).exp() * &x_end)
                    .iter()
                    .copied()
                    .collect()
            }
        })
        .collect()
}

/// Largest error of each state over the run, relative to that state's largest magnitude.
fn worst_relative_error(
    model: &mut Model<Demo1>,
    method: Method,
    rtol: f64,
    atol: f64,
) -> (f64, ae::runtime::Stats) {
    let lin = linear(model);
    let options = SimOptions {
        t_start: 0.0,
        t_stop: 150.0,
        dt_out: 0.1,
        method,
        rtol,
        atol,
        ..SimOptions::default()
    };
    let run = model.simulate(&options, &OUTPUTS).expect("simulation");
    let exact = exact_response(&lin.a, &run.history.time);
    let mut worst: f64 = 0.0;
    for state in 0..8 {
        let peak = exact.iter().map(|x| x[state].abs()).fold(0.0, f64::max);
        let error = run
            .history
            .rows
            .iter()
            .zip(&exact)
            .map(|(r, x)| (r[state] - x[state]).abs())
            .fold(0.0, f64::max);
        worst = worst.max(error / peak);
    }
    (worst, run.stats)
}

#[test]
fn gear_time_history_matches_the_exact_solution() {
    // Issue criterion: the BDF history of demo 1 matches the exact solution to 1e-6.
    let (error, stats) = worst_relative_error(&mut model(), Method::Gear, 1e-10, 1e-12);
    eprintln!("Gear rtol 1e-10: worst relative error {error:e}, {stats:?}");
    assert!(
        error < 1e-6,
        "Gear: worst relative error {error:e} ({stats:?})"
    );
    assert!(
        stats.jacobian_evaluations < stats.steps,
        "Jacobians are reused across steps: {stats:?}"
    );
    let (error, stats) = worst_relative_error(&mut model(), Method::DormandPrince, 1e-12, 1e-14);
    eprintln!("Dormand-Prince rtol 1e-12: worst relative error {error:e}, {stats:?}");
    assert!(
        error < 1e-8,
        "Dormand-Prince at 1e-12: worst relative error {error:e}"
    );
}

#[test]
fn the_gusts_switch_on_and_off_at_the_located_times() {
    // Table 2-4: both gusts start at TST = 1 s and last LEN = 5 s.
    let mut model = model();
    let options = SimOptions {
        t_stop: 10.0,
        ..SimOptions::default()
    };
    let run = model
        .simulate(&options, &["gu.wm(3)", "gu11.wm(2)"])
        .unwrap();
    let times: Vec<f64> = run.events.iter().map(|e| e.t).collect();
    assert_eq!(times.len(), 4, "two switches on and two off: {times:?}");
    for t in times {
        assert!(
            (t - 1.0).abs() < 1e-9 || (t - 6.0).abs() < 1e-9,
            "event at {t}"
        );
    }
    // Peak of the 1 - cosine gust, 10 m/s at TST + LEN/2 = 3.5 s.
    let k = run
        .history
        .time
        .iter()
        .position(|&t| (t - 3.5).abs() < 1e-9)
        .unwrap();
    assert!((run.history.rows[k][0] - 10.0).abs() < 1e-12);
    assert!((run.history.rows[k][1] - 10.0).abs() < 1e-12);
}

#[test]
fn sparse_and_dense_newton_solves_give_the_same_run() {
    // The flattened model publishes its Jacobian pattern; forcing the sparse LU on
    // it must change nothing but the linear algebra.
    let run = |solver| {
        let options = SimOptions {
            t_stop: 30.0,
            linear_solver: solver,
            ..SimOptions::default()
        };
        model().simulate(&options, &OUTPUTS).unwrap()
    };
    let (sparse, dense) = (run(LinearSolver::Sparse), run(LinearSolver::Dense));
    assert_eq!(sparse.stats.steps, dense.stats.steps);
    for (s, d) in sparse.history.rows.iter().zip(&dense.history.rows) {
        for (a, b) in s.iter().zip(d) {
            assert!((a - b).abs() <= 1e-9 * (1.0 + b.abs()), "{a} vs {b}");
        }
    }
}

#[test]
fn signals_can_be_named_as_in_easy5() {
    // The tutorial's plot variables and linear-model inputs: `Q LL`, `PHILD`, `DE LL`.
    let mut model = model();
    let x0 = model.initial_state().to_vec();
    let by_easy5 = model
        .linearize(0.0, &x0, &["DE LL", "DR LD"], &["Q LL", "PHILD"])
        .unwrap();
    let by_path = model
        .linearize(0.0, &x0, &["ll.de", "ld.dr"], &["ll.q", "ld.phi"])
        .unwrap();
    assert_eq!(by_easy5.b, by_path.b);
    assert_eq!(by_easy5.c, by_path.c);
    assert_eq!(by_easy5.output_names, ["ll.q", "ld.phi"]);
    assert_eq!(
        model.signal("QXX").unwrap_err().to_string(),
        "`QXX` is not an output, a state or a sample state of any instance (write \
         `instance.port`, `instance.port(k)` or EASY5's `PORTINSTANCE`)"
    );
}
