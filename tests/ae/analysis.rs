//! Linear analyses of models: the root locus. Expected values: the roots of a
//! second-order characteristic polynomial by the quadratic formula.

use ae::component;
use ae::runtime::ModelError;
use nalgebra::Complex;

component! {
    /// x'' + c x' + k x = 0.
    pub struct Spring {
        parameters {
            /// Stiffness per mass
            k: f64 [1/s^2] = 1.0,
            /// Damping per mass
            c: f64 [1/s] = 1.0,
        }
        states {
            /// Position
            x: f64 [m] = 0.0,
            /// Speed
            v: f64 [m/s] = 0.0,
        }
        equations {
            der(x) = v;
            der(v) = -k * x - c * v;
        }
    }
}

ae::model! {
    struct Oscillator { spring: Spring }
    connect {}
}

#[test]
fn a_root_locus_follows_the_quadratic_formula_and_restores_the_parameter() {
    // Expected: s = (-c +- sqrt(c^2 - 4k)) / 2 with c = 1, real below k = 1/4 and a
    // complex pair above it (the double root itself left out: there the eigenvalues
    // are only accurate to sqrt(eps)); to 1e-9.
    let mut model = Oscillator::default().build().unwrap();
    let values = [0.05, 0.1, 0.2, 1.0, 4.0, 16.0];
    let locus = model
        .root_locus("spring", "k", &values, 0.0, &[0.0, 0.0])
        .unwrap();
    assert_eq!(locus.parameter, "spring.k");
    for (&k, eigenvalues) in values.iter().zip(&locus.eigenvalues) {
        let root = Complex::new(1.0 - 4.0 * k, 0.0).sqrt();
        let expected = [(-1.0 + root) / 2.0, (-1.0 - root) / 2.0];
        assert_eq!(eigenvalues.len(), 2);
        for want in expected {
            let nearest = eigenvalues
                .iter()
                .map(|l| (l - want).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(nearest < 1e-9, "k = {k}: {want} not in {eigenvalues:?}");
        }
    }
    // Stable throughout: the largest real part is -0.5 once the pair is complex.
    let largest = locus.largest_real_part();
    assert!((largest[3] + 0.5).abs() < 1e-9);
    assert_eq!(model.parameter("spring", "k").unwrap(), [1.0]);

    // A refused value stops the sweep with its error, and the parameter is restored.
    let e = model
        .root_locus("spring", "k", &[2.0, f64::NAN], 0.0, &[0.0, 0.0])
        .unwrap_err();
    assert!(matches!(e, ModelError::Parameter { .. }), "{e:?}");
    assert_eq!(model.parameter("spring", "k").unwrap(), [1.0]);
    let e = model
        .root_locus("spring", "mass", &[1.0], 0.0, &[0.0, 0.0])
        .unwrap_err();
    assert!(e.to_string().contains("no parameter named `mass`"), "{e}");
}

#[test]
fn a_root_locus_is_drawn() {
    // Expected: an SVG naming the swept parameter at its first and last values.
    let mut model = Oscillator::default().build().unwrap();
    let values: Vec<f64> = (1..=40).map(|k| 0.1 * k as f64).collect();
    let locus = model
        .root_locus("spring", "k", &values, 0.0, &[0.0, 0.0])
        .unwrap();
    let path = std::env::temp_dir().join(format!("ae-locus-{}.svg", std::process::id()));
    ae::runtime::output::plot_root_locus("Spring", &locus, &path).unwrap();
    let svg = std::fs::read_to_string(&path).unwrap();
    let _ = std::fs::remove_file(&path);
    for needle in [
        "Spring",
        "spring.k = 0.1",
        "spring.k = 4",
        "real part (1/s)",
    ] {
        assert!(svg.contains(needle), "missing {needle}");
    }
}

// Transfer functions: poles, zeros and gain of one input-output pair.

use ae::runtime::linear::{zero_order_hold, LinearModel, SampledLinearModel, TransferFunction};
use nalgebra::DMatrix;

/// The coefficients (highest power first) of `p * q`.
fn poly_mul(p: &[f64], q: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; p.len() + q.len() - 1];
    for (i, a) in p.iter().enumerate() {
        for (j, b) in q.iter().enumerate() {
            out[i + j] += a * b;
        }
    }
    out
}

/// A fixed, well-conditioned, "random-looking" n x n matrix: 2 I plus sines.
fn mixing(n: usize) -> DMatrix<f64> {
    DMatrix::from_fn(n, n, |i, j| {
        let diagonal = if i == j { 2.0 } else { 0.0 };
        diagonal + 0.7 * ((1 + 3 * i + 7 * j * j) as f64).sin()
    })
}

/// `numerator / denominator + d` (both highest power first, the denominator monic of
/// degree n, the numerator of degree below n) in controllable canonical form, then
/// seen through the state transformation `x = T z` by [`mixing`]: A = T^-1 A_c T,
/// b = T^-1 b_c, c = c_c T, so that no entry gives the answer away.
fn realise(numerator: &[f64], denominator: &[f64], d: f64) -> LinearModel {
    let n = denominator.len() - 1;
    assert!((denominator[0] - 1.0).abs() == 0.0 && numerator.len() <= n);
    let mut a = DMatrix::zeros(n, n);
    for i in 0..n - 1 {
        a[(i, i + 1)] = 1.0;
    }
    for j in 0..n {
        a[(n - 1, j)] = -denominator[n - j];
    }
    let mut b = DMatrix::zeros(n, 1);
    b[(n - 1, 0)] = 1.0;
    let mut c = DMatrix::zeros(1, n);
    for (k, &value) in numerator.iter().rev().enumerate() {
        c[(0, k)] = value;
    }
    let t = mixing(n);
    let t_inverse = t.clone().try_inverse().unwrap();
    LinearModel {
        a: &t_inverse * a * &t,
        b: &t_inverse * b,
        c: c * &t,
        d: DMatrix::from_element(1, 1, d),
        state_names: (1..=n).map(|k| format!("z{k}")).collect(),
        input_names: vec!["u".into()],
        output_names: vec!["y".into()],
        frozen_states: Vec::new(),
    }
}

/// The largest distance from a root of `want` to the nearest of `got` (matched one to
/// one: each found root is used once), after checking the counts agree.
fn root_error(got: &[Complex<f64>], want: &[Complex<f64>]) -> f64 {
    assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
    let mut used = vec![false; got.len()];
    let mut worst: f64 = 0.0;
    for w in want {
        let (k, distance) = got
            .iter()
            .enumerate()
            .filter(|(k, _)| !used[*k])
            .map(|(k, g)| (k, (g - w).norm()))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap();
        used[k] = true;
        worst = worst.max(distance);
    }
    worst
}

fn real(values: &[f64]) -> Vec<Complex<f64>> {
    values.iter().map(|&v| Complex::new(v, 0.0)).collect()
}

/// Checks gain, zeros and poles against the factored form, to `tolerance`.
fn check_zpk(
    tf: &TransferFunction,
    gain: f64,
    zeros: &[Complex<f64>],
    poles: &[Complex<f64>],
    tolerance: f64,
) {
    assert!(
        (tf.gain - gain).abs() <= tolerance * gain.abs(),
        "gain {} vs {gain}",
        tf.gain
    );
    let (z, p) = (root_error(&tf.zeros, zeros), root_error(&tf.poles, poles));
    assert!(
        z <= tolerance && p <= tolerance,
        "zeros {z:e}, poles {p:e}\n{tf}"
    );
}

#[test]
fn the_transfer_function_of_a_transformed_realisation_is_the_one_realised() {
    // Expected (by construction): G(s) = 3 (s + 2) / ((s + 1)(s + 4)(s + 5)),
    // denominator s^3 + 10 s^2 + 29 s + 20, realised in controllable canonical form
    // and transformed by a fixed full matrix: gain 3, zero -2, poles -1, -4, -5
    // (relative degree 2), to 1e-9.
    let model = realise(&[3.0, 6.0], &[1.0, 10.0, 29.0, 20.0], 0.0);
    let tf = model.transfer_function("u", "y").unwrap();
    check_zpk(&tf, 3.0, &real(&[-2.0]), &real(&[-1.0, -4.0, -5.0]), 1e-9);
    // G(0) = 3 * 2 / 20, and the polynomials multiply back out.
    assert!((tf.dc_gain().unwrap() - 0.3).abs() < 1e-12);
    let (num, den) = (tf.numerator(), tf.denominator());
    for (got, want) in num
        .iter()
        .zip([3.0, 6.0])
        .chain(den.iter().zip([1.0, 10.0, 29.0, 20.0]))
    {
        assert!((got - want).abs() < 1e-9, "{num:?} / {den:?}");
    }
}

#[test]
fn transfer_functions_of_relative_degree_zero_and_three() {
    // Expected (by construction, as above):
    // relative degree 0: G = 2 (s + 1)(s + 0.5) / ((s + 2)(s + 3))
    //   = 2 + (-7 s - 11) / (s^2 + 5 s + 6): gain d = 2, zeros -1, -0.5;
    let model = realise(&[-7.0, -11.0], &[1.0, 5.0, 6.0], 2.0);
    let tf = model.transfer_function("u", "y").unwrap();
    check_zpk(&tf, 2.0, &real(&[-1.0, -0.5]), &real(&[-2.0, -3.0]), 1e-9);
    // relative degree 3: G = 5 (s + 3)(s + 0.5) / ((s + 1)(s + 2)(s + 4)(s^2 + 2 s + 5)),
    // poles -1, -2, -4, -1 +- 2j.
    let numerator = poly_mul(&[5.0, 15.0], &[1.0, 0.5]);
    let denominator = poly_mul(
        &poly_mul(&poly_mul(&[1.0, 1.0], &[1.0, 2.0]), &[1.0, 4.0]),
        &[1.0, 2.0, 5.0],
    );
    let tf = realise(&numerator, &denominator, 0.0)
        .transfer_function("u", "y")
        .unwrap();
    let mut poles = real(&[-1.0, -2.0, -4.0]);
    poles.extend([Complex::new(-1.0, 2.0), Complex::new(-1.0, -2.0)]);
    check_zpk(&tf, 5.0, &real(&[-3.0, -0.5]), &poles, 1e-9);
}

#[test]
fn a_complex_zero_pair_and_a_washout_zero_at_the_origin() {
    // Expected (by construction): G = 4 (s^2 + 0.2 s + 4) / ((s + 1)(s + 2)(s^2 + 1.4 s + 9)),
    // zeros -0.1 +- j sqrt(3.99), poles -1, -2, -0.7 +- j sqrt(8.51) (relative degree 2).
    let denominator = poly_mul(&poly_mul(&[1.0, 1.0], &[1.0, 2.0]), &[1.0, 1.4, 9.0]);
    let tf = realise(&[4.0, 0.8, 16.0], &denominator, 0.0)
        .transfer_function("u", "y")
        .unwrap();
    let (wz, wp) = (3.99f64.sqrt(), 8.51f64.sqrt());
    let zeros = [Complex::new(-0.1, wz), Complex::new(-0.1, -wz)];
    let mut poles = real(&[-1.0, -2.0]);
    poles.extend([Complex::new(-0.7, wp), Complex::new(-0.7, -wp)]);
    check_zpk(&tf, 4.0, &zeros, &poles, 1e-9);
    // The pair is listed positive imaginary part first, as the eigenvalue table.
    assert!(tf.zeros[0].im > 0.0 && tf.zeros[1] == tf.zeros[0].conj());

    // A washout s / (s + 0.5) (w = u - 0.5 x1, x1' = -0.5 x1 + u) in series with a lag
    // 1 / (s + 1) (x2' = -x2 + w, y = x2): G = s / ((s + 0.5)(s + 1)), gain 1, one zero
    // exactly at the origin (to 1e-12), DC gain 0.
    let series = LinearModel {
        a: DMatrix::from_row_slice(2, 2, &[-0.5, 0.0, -0.5, -1.0]),
        b: DMatrix::from_row_slice(2, 1, &[1.0, 1.0]),
        c: DMatrix::from_row_slice(1, 2, &[0.0, 1.0]),
        d: DMatrix::zeros(1, 1),
        state_names: vec!["washout".into(), "lag".into()],
        input_names: vec!["u".into()],
        output_names: vec!["y".into()],
        frozen_states: Vec::new(),
    };
    let transformed = realise(&[1.0, 0.0], &[1.0, 1.5, 0.5], 0.0);
    for model in [&series, &transformed] {
        let tf = model.transfer_function("u", "y").unwrap();
        check_zpk(&tf, 1.0, &real(&[0.0]), &real(&[-0.5, -1.0]), 1e-12);
        assert_eq!(tf.dc_gain(), Some(0.0));
    }
    let shown = series.transfer_function("u", "y").unwrap().to_string();
    assert!(
        shown.contains("G(s) = 1 s / ((s + 0.5) (s + 1))"),
        "{shown}"
    );

    // Unknown names are errors, by name.
    let e = series.transfer_function("u", "v").unwrap_err();
    assert_eq!(
        e.to_string(),
        "the linear model has no output named `v` (it has: y)"
    );
}

#[test]
fn the_transfer_functions_of_demo1_give_its_frequency_responses() {
    // Expected: gain * prod(jw - z) / prod(jw - p) equals C (jw I - A)^-1 B + D as
    // `frequency_response` solves it, at frequencies across the 747's modes, to 1e-9
    // relative, for the guide's pairs q / de and r / dr of the 8-state model; the
    // poles are all 8 eigenvalues of A and the zero count is 8 minus the relative
    // degree 1 (the surfaces act on the rates directly).
    use ae::demos::{data_dir, demo1};
    let mut model = demo1::build(&data_dir()).unwrap();
    let x0 = model.initial_state().to_vec();
    let linear = model
        .linearize(0.0, &x0, &demo1::INPUTS, &demo1::OUTPUTS)
        .unwrap();
    let omega = [0.003, 0.01, 0.07, 0.3, 1.0, 1.3, 3.0, 10.0, 100.0];
    for (input, output) in [("ll.de", "ll.q"), ("ld.dr", "ld.r")] {
        let tf = linear.transfer_function(input, output).unwrap();
        assert_eq!(tf.poles, linear.eigenvalues());
        assert_eq!(tf.zeros.len(), 7, "{tf}");
        let response = linear.frequency_response(input, output, &omega).unwrap();
        for (&w, want) in omega.iter().zip(&response.response) {
            let got = tf.at(Complex::new(0.0, w));
            assert!(
                (got - want).norm() <= 1e-9 * want.norm(),
                "{output} / {input} at w = {w}: {got} vs {want}"
            );
        }
    }
}

#[test]
fn the_sampled_transfer_function_of_a_held_lag() {
    // Expected: the zero-order hold of 1 / (s + 1) over tau = 0.1 s is
    // (1 - e^-0.1) / (z - e^-0.1) (Franklin, Powell and Workman, Digital Control of
    // Dynamic Systems, table of ZOH equivalents): gain 1 - e^-0.1, no zero, pole
    // e^-0.1, to 1e-12; the DC gain G(1) is 1.
    let tau = 0.1;
    let a = DMatrix::from_element(1, 1, -1.0);
    let (phi, _, gamma) = zero_order_hold(
        &a,
        &DMatrix::zeros(1, 0),
        &DMatrix::from_element(1, 1, 1.0),
        tau,
    );
    let sampled = SampledLinearModel {
        tau,
        f: phi,
        g: gamma,
        c: DMatrix::from_element(1, 1, 1.0),
        d: DMatrix::zeros(1, 1),
        continuous_states: 1,
        state_names: vec!["x".into()],
        input_names: vec!["u".into()],
        output_names: vec!["y".into()],
        frozen_states: Vec::new(),
    };
    let tf = sampled.transfer_function("u", "y").unwrap();
    let pole = (-tau).exp();
    assert!((tf.gain - (1.0 - pole)).abs() < 1e-12, "{}", tf.gain);
    assert!(tf.zeros.is_empty());
    assert_eq!(tf.poles.len(), 1);
    assert!((tf.poles[0] - pole).norm() < 1e-12);
    assert_eq!(tf.tau, Some(tau));
    assert!((tf.dc_gain().unwrap() - 1.0).abs() < 1e-12);
    assert!(tf.to_string().contains("(z, TAU = 0.1)"), "{tf}");
}
