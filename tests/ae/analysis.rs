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
