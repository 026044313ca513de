//! AP (`ae::components::AeroParameters`) and AF (`ae::components::AeroForces`).
//!
//! Sources of the expected values:
//! - `shared/benchmarks/B1-fleet.md` ("B1" below): the equations AP and AF compute in
//!   example 5's wiring (`UT = UVW + TNB UW`, `V = |UT|`, `alpha = atan2(UT_z, UT_x)`,
//!   `beta = asin(UT_y/V)`, `qbar = rho V^2/2`, `alpha_dot = (alpha - a_f)/TC`, the
//!   coefficient build-up, `F = qbar S (Cx, Cy, Cz)`, `M = qbar S (b Cl, c Cm, b Cn)`),
//!   written out again here in plain Rust, and its 747 data (Etkin's case 3).
//! - The AF data sheet's equations (guide lines 1092-1172; its "trim condition":
//!   with every perturbation zero the forces are `qbar S (CXO, 0, CZO)`).
//! - Appendix C (`data/etkin_747_appendix_c.json`): nondimensional derivatives and the
//!   dimensional derivatives Etkin's formulas make of them (`Zw = qbar S Cz_alpha/U0`,
//!   ...), printed to five figures.
//! - Etkin & Reid, *Dynamics of Flight* (1996): the body-to-wind rotation, the
//!   resolution of lift and drag into body axes, the alpha derivatives of wind-axis
//!   coefficients in stability axes.
//! - Closed forms: the ramp response of the first-order approximate differentiator;
//!   central differences for the Jacobians.

use std::collections::BTreeMap;

use ae::components::{
    AeroForces, AeroParameters, LateralDerivatives, LongitudinalDerivatives, StandardAtmosphere,
};
use ae::runtime::check::{component_jacobian, system_jacobian};
use ae::runtime::{
    Component, Method, Model, ModelError, OdeSystem, ParameterError, Port, Signal, SimOptions,
    SimulationError, SolveError,
};
use serde::Deserialize;

const APPENDIX: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/data/etkin_747_appendix_c.json"
);
const LO_TABLE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/ae_derivatives_lo.V4x18");
const LA_TABLE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/ae_derivatives_la.V4x16");

// ---------------------------------------------------------------------------------
// Helpers

/// Arbitrary, reproducible points (seeded).
struct Points(rand::rngs::StdRng);

impl Points {
    fn new(seed: u64) -> Points {
        Points(<rand::rngs::StdRng as rand::SeedableRng>::seed_from_u64(
            seed,
        ))
    }

    /// Uniform in [lo, hi).
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        rand::Rng::random_range(&mut self.0, lo..hi)
    }

    fn vec3(&mut self, lo: f64, hi: f64) -> [f64; 3] {
        [self.range(lo, hi), self.range(lo, hi), self.range(lo, hi)]
    }

    /// A random attitude: B1's `R(q)^T` (nonrotating to body) of a random unit
    /// quaternion.
    fn tnb(&mut self) -> [[f64; 3]; 3] {
        let q = [
            self.range(-1.0, 1.0),
            self.range(-1.0, 1.0),
            self.range(-1.0, 1.0),
            self.range(-1.0, 1.0),
        ];
        let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
        transpose(rotation(q.map(|v| v / n)))
    }
}

fn port(ports: &'static [Port], name: &str) -> &'static Port {
    ports
        .iter()
        .find(|p| p.name == name)
        .unwrap_or_else(|| panic!("no port `{name}`"))
}

/// Named values of a component's inputs, flattened in its order (defaults elsewhere).
fn inputs<C: Component>(set: &BTreeMap<&str, Vec<f64>>) -> Vec<f64> {
    let mut u = C::META.input_defaults.to_vec();
    for (name, values) in set {
        let p = port(C::META.inputs, name);
        assert_eq!(values.len(), p.len(), "input `{name}`");
        u[p.offset..p.offset + p.len()].copy_from_slice(values);
    }
    u
}

/// Every output of `c` by name.
fn outputs<C: Component>(c: &C, x: &[f64], u: &[f64]) -> BTreeMap<&'static str, Vec<f64>> {
    let mut y = vec![0.0; C::META.ny()];
    c.outputs(0.0, x, &[], u, &mut y);
    C::META
        .outputs
        .iter()
        .map(|p| (p.name, y[p.offset..p.offset + p.len()].to_vec()))
        .collect()
}

fn derivatives<C: Component>(c: &C, x: &[f64], u: &[f64]) -> Vec<f64> {
    let mut f = vec![0.0; C::META.nx()];
    c.derivatives(0.0, x, &[], u, &mut f);
    f
}

/// `|a - b| <= tol max(1, |b|)`, element by element; the largest `|a - b|/max(1, |b|)`.
fn assert_close(label: &str, computed: &[f64], expected: &[f64], tol: f64) -> f64 {
    assert_eq!(computed.len(), expected.len(), "{label}: lengths");
    let mut worst: f64 = 0.0;
    for (k, (&a, &b)) in computed.iter().zip(expected).enumerate() {
        let error = (a - b).abs() / b.abs().max(1.0);
        assert!(
            error <= tol,
            "{label}[{k}]: computed {a:e}, expected {b:e} (tolerance {tol:e})"
        );
        worst = worst.max(error);
    }
    worst
}

/// A model's signal (an output) at `(0, x)`.
fn signal<C: ae::runtime::Part>(model: &mut Model<C>, x: &[f64], name: &str) -> Vec<f64> {
    let y = model.outputs_at(0.0, x).unwrap().to_vec();
    match model.signal(name).unwrap() {
        Signal::Outputs(indices) => indices.iter().map(|&i| y[i]).collect(),
        _ => panic!("`{name}` is not an output"),
    }
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn mat_vec(m: [[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2])
}

fn transpose(m: [[f64; 3]; 3]) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| m[j][i]))
}

/// B1's `R(q)`, body to nonrotating, of a scalar-first unit quaternion.
fn rotation([q0, q1, q2, q3]: [f64; 4]) -> [[f64; 3]; 3] {
    [
        [
            1.0 - 2.0 * (q2 * q2 + q3 * q3),
            2.0 * (q1 * q2 - q0 * q3),
            2.0 * (q1 * q3 + q0 * q2),
        ],
        [
            2.0 * (q1 * q2 + q0 * q3),
            1.0 - 2.0 * (q1 * q1 + q3 * q3),
            2.0 * (q2 * q3 - q0 * q1),
        ],
        [
            2.0 * (q1 * q3 - q0 * q2),
            2.0 * (q2 * q3 + q0 * q1),
            1.0 - 2.0 * (q1 * q1 + q2 * q2),
        ],
    ]
}

/// Etkin & Reid's wind axes: body to wind axes, rotating by alpha about y, then by beta
/// about the new z (`T (u, v, w) = (V, 0, 0)`).
fn body_to_wind(alpha: f64, beta: f64) -> [[f64; 3]; 3] {
    let (sa, ca, sb, cb) = (alpha.sin(), alpha.cos(), beta.sin(), beta.cos());
    [
        [cb * ca, sb, cb * sa],
        [-sb * ca, cb, -sb * sa],
        [-sa, 0.0, ca],
    ]
}

fn options(t_stop: f64, dt_out: f64) -> SimOptions {
    SimOptions {
        t_stop,
        dt_out,
        method: Method::Gear,
        rtol: 1e-11,
        atol: 1e-12,
        ..SimOptions::default()
    }
}

// ---------------------------------------------------------------------------------
// Appendix C and B1 data

#[derive(Debug, Deserialize)]
struct Appendix {
    cases: BTreeMap<String, Case>,
}

#[derive(Debug, Deserialize)]
struct Case {
    dims_si: Dimensions,
    fc_si: FlightCondition,
    nondim: Nondimensional,
    dim_si: Dimensional,
    trim: Trim,
}

#[derive(Debug, Deserialize)]
struct Dimensions {
    #[serde(rename = "S")]
    s: f64,
    b: f64,
    c: f64,
}

#[derive(Debug, Deserialize)]
#[allow(non_snake_case)]
struct FlightCondition {
    U0: f64,
    Q: f64,
}

/// Columns [u (u/U0), w (alpha), q, wdot (alphadot), delta_e] for the X, Z, M rows and
/// [v (beta), p, r, delta_a, delta_r] for the Y, L, N rows.
#[derive(Debug, Deserialize)]
#[allow(non_snake_case)]
struct Nondimensional {
    Cx: [f64; 5],
    Cz: [f64; 5],
    Cm: [f64; 5],
    Cy: [f64; 5],
    Cl: [f64; 5],
    Cn: [f64; 5],
}

#[derive(Debug, Deserialize)]
#[allow(non_snake_case)]
struct Dimensional {
    X: [f64; 5],
    Z: [f64; 5],
    M: [f64; 5],
    Y: [f64; 5],
    L: [f64; 5],
    N: [f64; 5],
}

#[derive(Debug, Deserialize)]
#[allow(non_snake_case)]
struct Trim {
    Cxo: f64,
    Czo: f64,
    Cmo: f64,
}

fn appendix() -> Appendix {
    let text = std::fs::read_to_string(APPENDIX).expect("read the appendix C json");
    serde_json::from_str(&text).expect("parse the appendix C json")
}

/// AF's derivative inputs (LO's and LA's output names) from an appendix C case.
/// Appendix C has no Cxq (AF has none either, it prints 0) and no beta-dot derivatives.
fn derivative_inputs(n: &Nondimensional, trim: &Trim) -> Vec<(&'static str, f64)> {
    assert_eq!(n.Cx[2], 0.0, "Cxq is 0 in appendix C");
    vec![
        ("cxu", n.Cx[0]),
        ("cxa", n.Cx[1]),
        ("xad", n.Cx[3]),
        ("xde", n.Cx[4]),
        ("czu", n.Cz[0]),
        ("cza", n.Cz[1]),
        ("czq", n.Cz[2]),
        ("zad", n.Cz[3]),
        ("zde", n.Cz[4]),
        ("cmu", n.Cm[0]),
        ("cma", n.Cm[1]),
        ("cmq", n.Cm[2]),
        ("mad", n.Cm[3]),
        ("mde", n.Cm[4]),
        ("cxo", trim.Cxo),
        ("czo", trim.Czo),
        ("cmo", trim.Cmo),
        ("cyb", n.Cy[0]),
        ("cyp", n.Cy[1]),
        ("cyr", n.Cy[2]),
        ("yda", n.Cy[3]),
        ("ydr", n.Cy[4]),
        ("clb", n.Cl[0]),
        ("clp", n.Cl[1]),
        ("clr", n.Cl[2]),
        ("lda", n.Cl[3]),
        ("ldr", n.Cl[4]),
        ("cnb", n.Cn[0]),
        ("cnp", n.Cn[1]),
        ("cnr", n.Cn[2]),
        ("nda", n.Cn[3]),
        ("ndr", n.Cn[4]),
    ]
}

/// AF's geometry and trim speed for a case.
fn af_of(case: &Case, axs: i64) -> AeroForces {
    AeroForces {
        b: case.dims_si.b,
        s: case.dims_si.s,
        cbr: case.dims_si.c,
        u0: case.fc_si.U0,
        axs,
    }
}

// ---------------------------------------------------------------------------------
// The data sheet's equations, written out (the expected values)

/// AF's inputs as named values.
type Values = BTreeMap<&'static str, Vec<f64>>;

fn get(u: &Values, name: &str) -> f64 {
    u.get(name).map_or(0.0, |v| v[0])
}

/// The AF data sheet's equations in the axes of the derivatives, with rates `pqr`
/// in those axes: `(F, M)`.
fn data_sheet_forces(af: &AeroForces, u: &Values, pqr: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let c = |name: &str| get(u, name);
    let (b, s, cbar, u0) = (af.b, af.s, af.cbr, af.u0);
    let [p, q, r] = pqr;
    let (alpha, beta, ald, bed) = (c("alp"), c("bet"), c("ald"), c("bed"));
    let (da, de, dr) = (c("da"), c("de"), c("dr"));
    let qs = c("qbr") * s;
    let du = c("vb") - u0;
    let (kc, kb) = (cbar / (2.0 * u0), b / (2.0 * u0));
    let fx = qs * (c("cxa") * alpha + c("cxu") * du / u0 + c("xde") * de)
        + qs * kc * c("xad") * ald
        + qs * c("cxo");
    let fy = qs * (c("cyb") * beta + c("ydr") * dr + c("yda") * da)
        + qs * kb * (c("cyp") * p + c("cyr") * r + c("ybd") * bed);
    let fz = qs * (c("cza") * alpha + c("czu") * du / u0 + c("zde") * de)
        + qs * kc * (c("czq") * q + c("zad") * ald)
        + qs * c("czo");
    let mx = qs * b * (c("clb") * beta + c("lda") * da + c("ldr") * dr)
        + qs * b * kb * (c("lbd") * bed + c("clp") * p + c("clr") * r);
    let my = qs * cbar * (c("cma") * alpha + c("cmu") * du / u0 + c("mde") * de)
        + qs * cbar * kc * (c("mad") * ald + c("cmq") * q)
        + qs * cbar * c("cmo");
    let mz = qs * b * (c("cnb") * beta + c("nda") * da + c("ndr") * dr)
        + qs * b * kb * (c("nbd") * bed + c("cnp") * p + c("cnr") * r);
    ([fx, fy, fz], [mx, my, mz])
}

fn pqr_of(u: &Values) -> [f64; 3] {
    u.get("pqr").map_or([0.0; 3], |v| [v[0], v[1], v[2]])
}

/// The case-3 derivatives with a perturbed state: every term of the equations live
/// (beta-dot derivatives chosen, as appendix C has none).
fn perturbed_case_3(case: &Case) -> Values {
    let mut u: Values = derivative_inputs(&case.nondim, &case.trim)
        .into_iter()
        .map(|(k, v)| (k, vec![v]))
        .collect();
    for (name, value) in [("ybd", 0.11), ("lbd", -0.031), ("nbd", 0.047)] {
        u.insert(name, vec![value]);
    }
    let state: [(&'static str, Vec<f64>); 10] = [
        ("qbr", vec![case.fc_si.Q]),
        ("vb", vec![case.fc_si.U0 + 3.7]),
        ("alp", vec![0.021]),
        ("ald", vec![-0.013]),
        ("bet", vec![-0.032]),
        ("bed", vec![0.0061]),
        ("pqr", vec![0.012, -0.021, 0.017]),
        ("da", vec![0.015]),
        ("de", vec![-0.024]),
        ("dr", vec![0.033]),
    ];
    u.extend(state);
    u
}

// ---------------------------------------------------------------------------------
// AP

/// AP's outputs and derivatives by B1's equations at inputs `u`, states `(a_f, b_f)`.
fn ap_expected(u: &Values, a_f: f64, b_f: f64) -> (Values, [f64; 2]) {
    let v3 = |name: &str| -> [f64; 3] {
        let v = &u[name];
        [v[0], v[1], v[2]]
    };
    let t = &u["tnb"];
    let tnb = [[t[0], t[1], t[2]], [t[3], t[4], t[5]], [t[6], t[7], t[8]]];
    let (rho, vs, tc) = (get(u, "rho"), get(u, "vs"), get(u, "tc"));
    let uvw = v3("uvw");
    let uwb = mat_vec(tnb, v3("uw"));
    let ut: [f64; 3] = std::array::from_fn(|i| uvw[i] + uwb[i]);
    let v = norm(ut);
    let alpha = ut[2].atan2(ut[0]);
    let beta = (ut[1] / v).asin();
    let ald = (alpha - a_f) / tc;
    let bed = (beta - b_f) / tc;
    let y: Values = [
        ("m", vec![v / vs]),
        ("alp", vec![alpha]),
        ("bet", vec![beta]),
        ("ald", vec![ald]),
        ("bed", vec![bed]),
        ("vta", vec![norm(uvw)]),
        ("vb", vec![v]),
        ("qbr", vec![0.5 * rho * v * v]),
        ("uwb", uwb.to_vec()),
        ("ut", ut.to_vec()),
    ]
    .into_iter()
    .collect();
    (y, [ald, bed])
}

/// A random AP operating point: air from sea level to 15 km, a forward speed with
/// wind of up to 30 m/s per axis at any attitude, TC from 0.01 to 0.5 s.
fn ap_point(points: &mut Points) -> (Values, [f64; 2]) {
    let tnb = points.tnb();
    let uvw = [
        points.range(60.0, 300.0),
        points.range(-40.0, 40.0),
        points.range(-40.0, 40.0),
    ];
    let u: Values = [
        ("rho", vec![points.range(0.19, 1.3)]),
        ("vs", vec![points.range(290.0, 341.0)]),
        ("uw", points.vec3(-30.0, 30.0).to_vec()),
        ("uvw", uvw.to_vec()),
        ("tnb", tnb.concat()),
        ("tc", vec![points.range(0.01, 0.5)]),
    ]
    .into_iter()
    .collect();
    (u, [points.range(-0.3, 0.3), points.range(-0.3, 0.3)])
}

#[test]
fn ap_is_b1s_closed_forms_at_random_states() {
    // Expected: B1's equations written out above (Mach = VB/VS, UWB = TNB UW, ...), at
    // 500 seeded random points, to 1e-12 relative to max(1, |value|).
    let ap = AeroParameters::default();
    let mut points = Points::new(0xA9);
    let mut worst: f64 = 0.0;
    for k in 0..500 {
        let (u, x) = ap_point(&mut points);
        let flat = inputs::<AeroParameters>(&u);
        let y = outputs(&ap, &x, &flat);
        let (want, want_f) = ap_expected(&u, x[0], x[1]);
        for (name, value) in &want {
            let error = assert_close(&format!("point {k}: {name}"), &y[name], value, 1e-12);
            worst = worst.max(error);
        }
        assert_eq!(y.len(), want.len(), "every output checked");
        let error = assert_close(
            &format!("point {k}: AAA', BBB'"),
            &derivatives(&ap, &x, &flat),
            &want_f,
            1e-12,
        );
        worst = worst.max(error);
    }
    println!("AP against B1's closed forms: worst {worst:.1e}");
}

#[test]
fn ap_sees_a_north_wind_from_the_left_of_a_body_heading_east() {
    // Expected (by hand): heading east (yaw 90 degrees, TNB = Rz frame rotation
    // [[0, 1, 0], [-1, 0, 0], [0, 0, 1]]) at 200 m/s, a 20 m/s wind along north, with
    // the library's body + wind sign, is UWB = (0, -20, 0) in body axes: UT = (200,
    // -20, 0), VB = sqrt(40400), beta = asin(-20/VB) = -0.09967 rad, alpha = 0, and VTA
    // = 200 (without the wind); qbar = 1.225 VB^2/2 = 24745 Pa; M = VB/340.29.
    let ap = AeroParameters::default();
    let u: Values = [
        ("uw", vec![20.0, 0.0, 0.0]),
        ("uvw", vec![200.0, 0.0, 0.0]),
        ("tnb", vec![0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0]),
    ]
    .into_iter()
    .collect();
    let y = outputs(&ap, &[0.0, 0.0], &inputs::<AeroParameters>(&u));
    let vb = 40400.0_f64.sqrt();
    assert_close("uwb", &y["uwb"], &[0.0, -20.0, 0.0], 1e-15);
    assert_close("ut", &y["ut"], &[200.0, -20.0, 0.0], 1e-15);
    assert_close("vb", &y["vb"], &[vb], 1e-15);
    assert_close("vta", &y["vta"], &[200.0], 1e-15);
    assert_close("bet", &y["bet"], &[(-20.0 / vb).asin()], 1e-15);
    assert!((y["bet"][0] + 0.09967).abs() < 1e-5, "beta {}", y["bet"][0]);
    assert_eq!(y["alp"][0], 0.0);
    assert!((y["qbr"][0] - 24745.0).abs() < 1e-9, "qbar {}", y["qbr"][0]);
    assert_close("m", &y["m"], &[vb / 340.29], 1e-15);
    // Approximate differentiation from AAA = BBB = 0: ALD = 0, BED = beta/TC.
    assert_close("bed", &y["bed"], &[(-20.0 / vb).asin() / 0.05], 1e-13);
}

#[test]
fn ap_at_rest_gives_zero_angles_not_nan() {
    // Expected: with no velocity and no wind every output is 0 (beta is computed as
    // atan2(v, sqrt(u^2 + w^2)), equal to asin(v/V) where V > 0, and 0 at V = 0).
    let ap = AeroParameters::default();
    let y = outputs(&ap, &[0.0, 0.0], AeroParameters::META.input_defaults);
    for (name, value) in &y {
        assert!(value.iter().all(|v| *v == 0.0), "{name} = {value:?}");
    }
}

/// A source of body velocity whose angle of attack and sideslip ramp from zero:
/// `UVW = V (cos(beta) cos(alpha), sin(beta), cos(beta) sin(alpha))`, alpha = KA t,
/// beta = KB t.
mod ramp {
    ae::component! {
        /// Velocity with ramps in alpha and beta.
        pub struct Ramp {
            parameters {
                /// Speed
                v: f64 [m/s] = 230.0,
                /// Alpha rate
                ka: f64 [rad/s] = 0.2,
                /// Beta rate
                kb: f64 [rad/s] = -0.1,
            }
            outputs {
                /// Body velocity
                uvw: [f64; 3] [m/s],
            }
            equations {
                let (alpha, beta) = (ka * t, kb * t);
                uvw = v * [cos(beta) * cos(alpha), sin(beta), cos(beta) * sin(alpha)];
            }
        }
    }
}

ae::model! {
    struct RampedAp { src: ramp::Ramp, ap: AeroParameters }
    connect { src => ap; }
}

#[test]
fn ap_differentiates_a_ramp_with_the_lag_tc() {
    // Expected (closed form of the data sheet's first-order approximate
    // differentiation, ALD = (ALP - AAA)/TC, AAA' = ALD, AAA(0) = 0): for ALP = k t,
    // ALD = k (1 - exp(-t/TC)) and AAA = k (t - TC (1 - exp(-t/TC))); likewise BED and
    // BBB for BET = kb t. Simulated under Gear at rtol 1e-11, checked every 0.01 s for
    // 0.6 s (12 TC) to 1e-8 of k; at the end ALD is the slope to exp(-12) = 6e-6.
    let mut model = RampedAp::default().build().unwrap();
    let (ka, kb, tc) = (0.2, -0.1, 0.05);
    let signals = ["ap.alp", "ap.ald", "ap.aaa", "ap.bet", "ap.bed", "ap.bbb"];
    let run = model.simulate(&options(0.6, 0.01), &signals).unwrap();
    assert_eq!(run.history.rows.len(), 61);
    let mut worst: f64 = 0.0;
    for (&t, row) in run.history.time.iter().zip(&run.history.rows) {
        let lag = 1.0 - (-t / tc).exp();
        let want = [
            ka * t,
            ka * lag,
            ka * (t - tc * lag),
            kb * t,
            kb * lag,
            kb * (t - tc * lag),
        ];
        for (k, name) in signals.iter().enumerate() {
            let scale = if k < 3 { ka } else { kb.abs() };
            worst = worst.max((row[k] - want[k]).abs() / scale);
            assert!(
                (row[k] - want[k]).abs() <= 1e-8 * scale,
                "t = {t}: {name} = {:e}, expected {:e}",
                row[k],
                want[k]
            );
        }
    }
    println!("ramp: worst error {worst:.1e} of the slope");
    let last = run.history.rows.last().unwrap();
    assert!(
        (last[1] - ka).abs() < 1e-5 * ka,
        "ALD at 0.6 s: {}",
        last[1]
    );
}

ae::model! {
    struct OneAp { ap: AeroParameters }
    connect {}
}

#[test]
fn ap_refuses_a_time_constant_of_zero_or_less() {
    // Expected: TC divides ALP - AAA; TC <= 0 stops the run at its start naming AP
    // and TC (a requirement, TC being an input), 0.05 runs.
    let mut model = OneAp::default().build().unwrap();
    model.set_input("ap.uvw", &[200.0, 0.0, 10.0]).unwrap();
    for tc in [0.0, -0.05] {
        model.set_input("ap.tc", &[tc]).unwrap();
        let error = model
            .simulate(&options(0.1, 0.05), &["ap.ald"])
            .unwrap_err();
        let message = error.to_string();
        assert!(
            matches!(
                &error,
                SimulationError::Solve(SolveError::Requirement { t, instance, .. })
                    if *t == 0.0 && instance == "ap"
            ),
            "{message}"
        );
        assert!(message.contains("TC must be positive"), "{message}");
        assert!(message.contains(&format!("tc = {tc}")), "{message}");
    }
    model.set_input("ap.tc", &[0.05]).unwrap();
    assert!(model.simulate(&options(0.1, 0.05), &["ap.ald"]).is_ok());
}

#[test]
fn ap_jacobian_matches_central_differences() {
    // Expected: the generated blocks equal central differences to 1e-6 (the check's
    // rule, relative to max(1, |J|)) at 200 seeded random points. The density is
    // scaled to 1e-5..1e-4 so that qbar is of order 1: the differences' rounding,
    // eps |qbar|/h with h = 1e-6, would otherwise reach 5e-6 at 6e4 Pa (measured:
    // 2.7e-6 on dQBR/dTNB). Density enters only as the factor of qbar.
    let ap = AeroParameters::default();
    let mut points = Points::new(0xA10);
    let mut worst: f64 = 0.0;
    for _ in 0..200 {
        let (mut u, x) = ap_point(&mut points);
        u.insert("rho", vec![points.range(1e-5, 1e-4)]);
        let check = component_jacobian(&ap, 0.0, &x, &[], &inputs::<AeroParameters>(&u));
        assert!(check.max_error < 1e-6, "{}", check.worst);
        worst = worst.max(check.max_error);
    }
    println!("AP Jacobian: worst {worst:.1e}");
}

// ---------------------------------------------------------------------------------
// AF

#[test]
fn af_body_axes_at_case_3_is_the_data_sheets_equations() {
    // Expected: the AF data sheet's equations (written out above) with appendix C case
    // 3's derivatives and trim coefficients (Mach 0.8, 12,192 m: the case of example 5
    // and B1), qbar = 8474 Pa, at a perturbed state in which every term is live; to
    // 1e-12 relative. DU = VB - U0 = 3.7 m/s, UU0 = U0.
    let appendix = appendix();
    let case = &appendix.cases["case3_indicated"];
    let af = af_of(case, 0);
    let u = perturbed_case_3(case);
    let y = outputs(&af, &[], &inputs::<AeroForces>(&u));
    let (f, m) = data_sheet_forces(&af, &u, pqr_of(&u));
    assert_close("fab", &y["fab"], &f, 1e-12);
    assert_close("mab", &y["mab"], &m, 1e-12);
    assert_close("du", &y["du"], &[3.7], 1e-12);
    assert_close("uu0", &y["uu0"], &[235.92], 0.0);
    println!(
        "case 3 perturbed: FAB = {:?} N, MAB = {:?} N m",
        y["fab"], y["mab"]
    );
}

#[test]
fn af_at_trim_gives_the_trim_forces() {
    // Expected (AF data sheet, trim condition): with every perturbation zero (ALP, BET,
    // their rates, rates, controls 0, VB = U0), FAB = qbar S (CXO, 0, CZO) and MAB =
    // (0, qbar S c CMO, 0): with case 3's CXO = -0.043, CZO = -0.65, CMO = 0.0087,
    // qbar S = 8474 x 510.98 = 4,330,044.5 N, FAB = (-186,191.9, 0, -2,814,528.9) N,
    // MAB = (0, 313,584.2, 0) N m (to 0.1). In both axis systems (at alpha = beta = 0
    // the wind axes are the body axes).
    let appendix = appendix();
    let case = &appendix.cases["case3_indicated"];
    let mut u: Values = derivative_inputs(&case.nondim, &case.trim)
        .into_iter()
        .map(|(k, v)| (k, vec![v]))
        .collect();
    u.insert("qbr", vec![8474.0]);
    u.insert("vb", vec![235.92]);
    for axs in [0, 1] {
        let y = outputs(&af_of(case, axs), &[], &inputs::<AeroForces>(&u));
        let qs = 8474.0 * 510.98;
        assert_close("fab", &y["fab"], &[qs * -0.043, 0.0, qs * -0.65], 1e-15);
        assert_close("mab", &y["mab"], &[0.0, qs * 8.3242 * 0.0087, 0.0], 1e-15);
        for (k, printed) in [-186_191.9, 0.0, -2_814_528.9].iter().enumerate() {
            assert!(
                (y["fab"][k] - printed).abs() < 0.1,
                "FAB({k}) = {}",
                y["fab"][k]
            );
        }
        assert!(
            (y["mab"][1] - 313_584.2).abs() < 0.1,
            "MAB(2) = {}",
            y["mab"][1]
        );
        assert_eq!(y["du"], [0.0]);
    }
    // AF's own defaults: VB = U0 and qbar of case 3, all derivatives zero: no force.
    let y = outputs(&AeroForces::default(), &[], AeroForces::META.input_defaults);
    assert_eq!(
        (y["fab"].clone(), y["mab"].clone()),
        (vec![0.0; 3], vec![0.0; 3])
    );
}

/// A random AF operating point: derivatives of the 747's sizes (up to 2 per rad, 30
/// for the rate derivatives), trim coefficients, a flight condition off trim.
fn af_point(points: &mut Points) -> Values {
    let mut u: Values = BTreeMap::new();
    for p in AeroForces::META.inputs {
        let value = match p.name {
            "pqr" => points.vec3(-0.3, 0.3).to_vec(),
            "uvw" => vec![points.range(150.0, 300.0), 5.0, -3.0],
            "qbr" => vec![points.range(2000.0, 15000.0)],
            "vb" => vec![points.range(150.0, 300.0)],
            "alp" | "bet" => vec![points.range(-0.4, 0.4)],
            "ald" | "bed" => vec![points.range(-0.5, 0.5)],
            "da" | "de" | "dr" => vec![points.range(-0.3, 0.3)],
            "czq" | "cmq" | "clp" | "cnr" | "zad" | "mad" => vec![points.range(-30.0, 30.0)],
            _ => vec![points.range(-2.0, 2.0)],
        };
        u.insert(p.name, value);
    }
    u
}

fn af_random(points: &mut Points, axs: i64) -> AeroForces {
    AeroForces {
        b: points.range(5.0, 70.0),
        s: points.range(10.0, 600.0),
        cbr: points.range(1.0, 10.0),
        u0: points.range(100.0, 300.0),
        axs,
    }
}

#[test]
fn af_wind_axes_is_the_body_axes_result_rotated_by_alpha_and_beta() {
    // Expected (Etkin & Reid's wind axes, the data sheet's description of wind axes): AF in
    // wind axes at a state equals T' (the data sheet's equations at the same state with
    // the rates taken to wind axes, T PQR), T the body-to-wind rotation by alpha and
    // beta; both sides also against AF in body axes fed T PQR and rotated back. At 300
    // seeded random points, to 1e-12 relative to max(1, |value|) of the largest
    // element. Any non-zero AXS is wind axes (data sheet: "other"), bit for bit.
    let mut points = Points::new(0xAF);
    let mut worst: f64 = 0.0;
    for k in 0..300 {
        let mut af = af_random(&mut points, 1);
        let u = af_point(&mut points);
        let t = body_to_wind(get(&u, "alp"), get(&u, "bet"));
        let wind_rates = mat_vec(t, pqr_of(&u));
        let y = outputs(&af, &[], &inputs::<AeroForces>(&u));
        let (f_w, m_w) = data_sheet_forces(&af, &u, wind_rates);
        let (f, m) = (mat_vec(transpose(t), f_w), mat_vec(transpose(t), m_w));
        let scale = |v: [f64; 3]| v.iter().fold(1.0_f64, |a, b| a.max(b.abs()));
        let tol_f = 1e-12 * scale(f);
        let tol_m = 1e-12 * scale(m);
        for i in 0..3 {
            assert!(
                (y["fab"][i] - f[i]).abs() <= tol_f,
                "{k}: FAB({i}) {} vs {}",
                y["fab"][i],
                f[i]
            );
            assert!(
                (y["mab"][i] - m[i]).abs() <= tol_m,
                "{k}: MAB({i}) {} vs {}",
                y["mab"][i],
                m[i]
            );
            worst = worst
                .max((y["fab"][i] - f[i]).abs() / scale(f))
                .max((y["mab"][i] - m[i]).abs() / scale(m));
        }
        // The body-axes component, fed the wind-axis rates and rotated back.
        af.axs = 0;
        let mut u_body = u.clone();
        u_body.insert("pqr", wind_rates.to_vec());
        let yb = outputs(&af, &[], &inputs::<AeroForces>(&u_body));
        let fb = mat_vec(transpose(t), [yb["fab"][0], yb["fab"][1], yb["fab"][2]]);
        let mb = mat_vec(transpose(t), [yb["mab"][0], yb["mab"][1], yb["mab"][2]]);
        for i in 0..3 {
            assert!(
                (y["fab"][i] - fb[i]).abs() <= tol_f,
                "{k}: FAB({i}) vs body axes"
            );
            assert!(
                (y["mab"][i] - mb[i]).abs() <= tol_m,
                "{k}: MAB({i}) vs body axes"
            );
        }
        for other in [2, -1, 7] {
            af.axs = other;
            let yo = outputs(&af, &[], &inputs::<AeroForces>(&u));
            assert_eq!(
                (&yo["fab"], &yo["mab"]),
                (&y["fab"], &y["mab"]),
                "AXS = {other}"
            );
        }
    }
    println!("AF wind axes against the rotated equations: worst {worst:.1e}");
}

#[test]
fn af_wind_axes_resolves_lift_and_drag_into_body_axes() {
    // Expected (Etkin & Reid, lift and drag resolved into body axes): wind-axis
    // coefficients CX = -CD, CZ = -CL (here as trim coefficients CXO = -0.03, CZO =
    // -0.5, no other derivative) give in body axes at alpha = 0.1, beta = 0
    // X = L sin(alpha) - D cos(alpha), Z = -L cos(alpha) - D sin(alpha), Y = 0; at
    // beta = 0.05, alpha = 0, the drag lies along the relative wind, (cos(beta),
    // sin(beta), 0) in body axes, and the lift along body -z: F = (-D cos(beta),
    // -D sin(beta), -L). To 1e-12 of qbar S.
    let qs = 8474.0 * 510.98;
    let (cd, cl) = (0.03, 0.5);
    let (lift, drag) = (qs * cl, qs * cd);
    let mut af = AeroForces {
        axs: 1,
        ..AeroForces::default()
    };
    let mut u: Values = [("cxo", vec![-cd]), ("czo", vec![-cl]), ("alp", vec![0.1])]
        .into_iter()
        .collect();
    let y = outputs(&af, &[], &inputs::<AeroForces>(&u));
    let a: f64 = 0.1;
    let want = [
        lift * a.sin() - drag * a.cos(),
        0.0,
        -lift * a.cos() - drag * a.sin(),
    ];
    assert_close(
        "fab / qS",
        &y["fab"].iter().map(|v| v / qs).collect::<Vec<_>>(),
        &want.map(|v| v / qs),
        1e-12,
    );
    // Sideslip alone: drag along the relative wind, lift along body -z.
    u.insert("alp", vec![0.0]);
    u.insert("bet", vec![0.05]);
    let y = outputs(&af, &[], &inputs::<AeroForces>(&u));
    let b: f64 = 0.05;
    let want = [-drag * b.cos(), -drag * b.sin(), -lift];
    assert_close(
        "fab / qS (beta)",
        &y["fab"].iter().map(|v| v / qs).collect::<Vec<_>>(),
        &want.map(|v| v / qs),
        1e-12,
    );
    // In body axes the same coefficients are body-axis forces whatever alpha.
    af.axs = 0;
    let y = outputs(&af, &[], &inputs::<AeroForces>(&u));
    assert_close("fab body axes", &y["fab"], &[-drag, 0.0, -lift], 1e-15);
}

ae::model! {
    struct OneAf { af: AeroForces }
    connect {}
}

/// Linear-model inputs: the AF inputs a perturbation moves (the longitudinal and
/// lateral state and control columns of appendix C).
const LINEAR_INPUTS: [&str; 10] = [
    "af.vb",
    "af.alp",
    "af.pqr(2)",
    "af.ald",
    "af.de",
    "af.bet",
    "af.pqr(1)",
    "af.pqr(3)",
    "af.da",
    "af.dr",
];
const LINEAR_OUTPUTS: [&str; 6] = [
    "af.fab(1)",
    "af.fab(2)",
    "af.fab(3)",
    "af.mab(1)",
    "af.mab(2)",
    "af.mab(3)",
];

/// Dimensional derivatives [X, Z, M, Y, L, N] x 5 columns of appendix C from AF's
/// linear model: per w = per alpha / U0 (alpha = w/U0), per wdot = per alpha-dot / U0,
/// per v = per beta / U0; u, q, p, r and controls directly.
fn dimensional_from(d: &nalgebra::DMatrix<f64>, u0: f64) -> [[f64; 5]; 6] {
    let row = |out: usize, cols: [usize; 5], per_speed: [bool; 5]| -> [f64; 5] {
        std::array::from_fn(|k| d[(out, cols[k])] / if per_speed[k] { u0 } else { 1.0 })
    };
    let lon = [0, 1, 2, 3, 4];
    let lon_speed = [false, true, false, true, false];
    let lat = [5, 6, 7, 8, 9];
    let lat_speed = [true, false, false, false, false];
    [
        row(0, lon, lon_speed),
        row(2, lon, lon_speed),
        row(4, lon, lon_speed),
        row(1, lat, lat_speed),
        row(3, lat, lat_speed),
        row(5, lat, lat_speed),
    ]
}

#[test]
fn af_linearises_to_appendix_cs_dimensional_derivatives() {
    // Expected (Etkin's dimensional derivatives, the formulas appendix C's SI matrices
    // are built with, as LL's doc lists them): Xu = qS Cxu/U0, Xw = qS Cxa/U0,
    // Xq = qS c/(2U0) Cxq, Xwd = qS c/(2U0^2) Cxad, Xde = qS Cxde; Z likewise; M with
    // one more c; Yv = qS Cyb/U0, Yp = qS b/(2U0) Cyp, Yr, Yda = qS Cyda, Ydr; L and N
    // with one more b. AF's exact linear model (Model::linearize, D over AF's inputs)
    // against these formulas from the json's nondimensional data to 1e-6 relative, and
    // against the json's printed dimensional derivatives to print rounding (5 figures:
    // 1e-3 relative, or 1e-6 of the row's largest). Every case, body axes.
    let appendix = appendix();
    for (name, case) in &appendix.cases {
        let mut model = OneAf::default().build().unwrap();
        let (fc, dims) = (&case.fc_si, &case.dims_si);
        for (p, v) in [("b", dims.b), ("s", dims.s), ("cbr", dims.c), ("u0", fc.U0)] {
            model.set_parameter("af", p, &[v]).unwrap();
        }
        for (input, value) in derivative_inputs(&case.nondim, &case.trim) {
            model.set_input(&format!("af.{input}"), &[value]).unwrap();
        }
        model.set_input("af.qbr", &[fc.Q]).unwrap();
        model.set_input("af.vb", &[fc.U0]).unwrap();
        let lin = model
            .linearize(0.0, &[], &LINEAR_INPUTS, &LINEAR_OUTPUTS)
            .unwrap();
        let got = dimensional_from(&lin.d, fc.U0);
        let n = &case.nondim;
        let qs = fc.Q * dims.s;
        let (c, b, u0) = (dims.c, dims.b, fc.U0);
        let lon = |k: [f64; 5], arm: f64| {
            [
                qs * arm * k[0] / u0,
                qs * arm * k[1] / u0,
                qs * arm * c / (2.0 * u0) * k[2],
                qs * arm * c / (2.0 * u0 * u0) * k[3],
                qs * arm * k[4],
            ]
        };
        let lat = |k: [f64; 5], arm: f64| {
            [
                qs * arm * k[0] / u0,
                qs * arm * b / (2.0 * u0) * k[1],
                qs * arm * b / (2.0 * u0) * k[2],
                qs * arm * k[3],
                qs * arm * k[4],
            ]
        };
        let formulas = [
            lon(n.Cx, 1.0),
            lon(n.Cz, 1.0),
            lon(n.Cm, c),
            lat(n.Cy, 1.0),
            lat(n.Cl, b),
            lat(n.Cn, b),
        ];
        let d = &case.dim_si;
        let printed = [d.X, d.Z, d.M, d.Y, d.L, d.N];
        let (mut worst, mut worst_formula): (f64, f64) = (0.0, 0.0);
        for (i, label) in ["X", "Z", "M", "Y", "L", "N"].iter().enumerate() {
            let row_max = printed[i].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            for k in 0..5 {
                let (value, formula) = (got[i][k], formulas[i][k]);
                assert!(
                    (value - formula).abs() <= 1e-6 * formula.abs(),
                    "{name} {label}[{k}]: {value:e} vs formula {formula:e}"
                );
                if formula != 0.0 {
                    worst_formula = worst_formula.max((value - formula).abs() / formula.abs());
                }
                let error = (value - printed[i][k]).abs();
                assert!(
                    error <= 1e-3 * printed[i][k].abs() + 1e-6 * row_max,
                    "{name} {label}[{k}]: {value:e} vs printed {:e}",
                    printed[i][k]
                );
                if printed[i][k] != 0.0 {
                    worst = worst.max(error / printed[i][k].abs());
                }
            }
        }
        println!(
            "{name}: AF's dimensional derivatives within {worst_formula:.1e} of the formulas, \
             {worst:.1e} of the printed ones"
        );
    }
}

#[test]
fn af_wind_axes_linearise_to_etkins_stability_axis_alpha_derivatives() {
    // Expected (Etkin & Reid ch. 5: with wind-axis coefficients CX = -CD, CZ = -CL, the
    // body-axis force coefficients at alpha = 0 have Cx_alpha = CL - CD_alpha and
    // Cz_alpha = -(CL_alpha + CD)): AF in wind axes at case 3, per alpha,
    // dFX/dalpha = qS (CXA - CZO), dFZ/dalpha = qS (CZA + CXO), and the beta
    // derivatives pick up the drag too, dFY/dbeta = qS (CYB + CXO). To 1e-9 relative.
    let appendix = appendix();
    let case = &appendix.cases["case3_indicated"];
    let mut model = OneAf::default().build().unwrap();
    model.set_parameter("af", "axs", &[1.0]).unwrap();
    for (input, value) in derivative_inputs(&case.nondim, &case.trim) {
        model.set_input(&format!("af.{input}"), &[value]).unwrap();
    }
    let lin = model
        .linearize(0.0, &[], &LINEAR_INPUTS, &LINEAR_OUTPUTS)
        .unwrap();
    let qs = 8474.0 * 510.98;
    let (n, trim) = (&case.nondim, &case.trim);
    let checks = [
        ("dFX/dalpha", lin.d[(0, 1)], qs * (n.Cx[1] - trim.Czo)),
        ("dFZ/dalpha", lin.d[(2, 1)], qs * (n.Cz[1] + trim.Cxo)),
        ("dFY/dbeta", lin.d[(1, 5)], qs * (n.Cy[0] + trim.Cxo)),
    ];
    for (label, value, want) in checks {
        assert!(
            (value - want).abs() <= 1e-9 * want.abs(),
            "{label}: {value:e} vs {want:e}"
        );
    }
}

#[test]
fn af_jacobian_matches_central_differences_in_both_axis_systems() {
    // Expected: the generated blocks equal central differences to 1e-6 (the check's
    // rule, relative to max(1, |J|)) at 100 seeded random points per axis system.
    // qbar and S are scaled to 0.5..2 so that the forces are of order 10 to 1e3: at
    // 1e4 Pa and 500 m^2 the differences' rounding, eps |F|/h, reaches 1e-3
    // (measured: 4.8e-4 on a derivative of 311). They enter only as the factor qbar S.
    let mut points = Points::new(0xAF2);
    for axs in [0, 1] {
        let mut worst: f64 = 0.0;
        for _ in 0..100 {
            let mut af = af_random(&mut points, axs);
            af.s = points.range(0.5, 2.0);
            let mut u = af_point(&mut points);
            u.insert("qbr", vec![points.range(0.5, 2.0)]);
            let u = inputs::<AeroForces>(&u);
            let check = component_jacobian(&af, 0.0, &[], &[], &u);
            assert!(check.max_error < 1e-6, "AXS = {axs}: {}", check.worst);
            worst = worst.max(check.max_error);
        }
        println!("AF Jacobian, AXS = {axs}: worst {worst:.1e}");
    }
}

#[test]
fn af_refuses_a_non_integer_axis_and_non_positive_sizes() {
    // Data sheet: AXS 0 = body axes, other = wind axes, so every integer is an axis
    // system and no range refuses one; a value that is not an integer names none and is
    // refused. B, S, CBR and U0 divide or scale every term: 0 is refused.
    let mut model = OneAf::default().build().unwrap();
    let refused = |model: &mut Model<OneAf>, name: &str, value: f64| match model.set_parameter(
        "af",
        name,
        &[value],
    ) {
        Err(ModelError::Parameter { source, .. }) => source,
        other => panic!("{name} = {value}: {other:?}"),
    };
    assert!(matches!(
        refused(&mut model, "axs", 0.5),
        ParameterError::OutOfRange { ref name, .. } if name == "axs"
    ));
    for name in ["b", "s", "cbr", "u0"] {
        assert!(matches!(
            refused(&mut model, name, 0.0),
            ParameterError::OutOfRange { .. }
        ));
    }
    for axs in [0.0, 1.0, 2.0, -4.0] {
        assert_eq!(model.set_parameter("af", "axs", &[axs]), Ok(()));
        assert_eq!(model.parameter("af", "axs").unwrap(), [axs]);
    }
}

// ---------------------------------------------------------------------------------
// The chain: AT => AP => LO, LA; LO, LA, AP => AF (example 5's aerodynamics submodel)

ae::model! {
    struct Aerodynamics {
        at: StandardAtmosphere,
        ap: AeroParameters,
        lo: LongitudinalDerivatives,
        la: LateralDerivatives,
        af: AeroForces,
    }
    connect {
        at => ap;
        ap => lo;
        ap => la;
        ap => af;
        lo => af;
        la => af;
    }
}

ae::model! {
    /// B1's wiring with constant derivatives and constant air (no AT).
    struct B1Aerodynamics {
        ap: AeroParameters,
        lo: LongitudinalDerivatives,
        la: LateralDerivatives,
        af: AeroForces,
    }
    connect {
        ap => lo;
        ap => la;
        ap => af;
        lo => af;
        la => af;
    }
}

#[test]
fn lo_and_la_connect_every_derivative_of_af_by_name() {
    // Expected: `lo => af; la => af;` links each of LO's 17 outputs and LA's 15 into
    // AF's same-named input (setting one is refused as connected, naming the source);
    // AF's inputs not on LO or LA are the three beta-dot derivatives, the controls and
    // RB's pqr and uvw; AP's alp, ald, bet, bed, qbr, vb reach AF, its m LO and LA,
    // AT's rho and vs reach AP.
    let mut model = Aerodynamics::default().build().unwrap();
    let mut from = Vec::new();
    for (source, meta) in [
        ("lo", LongitudinalDerivatives::META),
        ("la", LateralDerivatives::META),
        ("ap", AeroParameters::META),
    ] {
        for p in meta.outputs {
            if AeroForces::META.inputs.iter().any(|i| i.name == p.name) {
                from.push((p.name, source));
            }
        }
    }
    assert_eq!(from.len(), 17 + 15 + 6);
    for (name, source) in &from {
        match model.set_input(&format!("af.{name}"), &[0.0]) {
            Err(ModelError::InputConnected { source_port, .. }) => {
                assert_eq!(source_port, format!("{source}.{name}"))
            }
            other => panic!("af.{name}: {other:?}"),
        }
    }
    let free: Vec<&str> = AeroForces::META
        .inputs
        .iter()
        .map(|p| p.name)
        .filter(|n| !from.iter().any(|(f, _)| f == n))
        .collect();
    assert_eq!(free, ["pqr", "uvw", "da", "de", "dr", "ybd", "lbd", "nbd"]);
    for input in ["lo.m", "la.m", "ap.rho", "ap.vs"] {
        assert!(
            matches!(
                model.set_input(input, &[0.0]),
                Err(ModelError::InputConnected { .. })
            ),
            "{input}"
        );
    }
}

#[test]
fn the_chain_at_mach_0_8_gives_case_3s_forces_from_the_tables() {
    // Expected: AT at 11,000 m geometric (USSA76 Table I: a = 295.15 m/s, rho = 0.36480
    // kg/m^3, to 1e-4), the body at 236.12 m/s along x (Mach 0.8 there), the shipped LO
    // and LA tables (a row at Mach 0.8: appendix C case 3's derivatives and trim),
    // alpha = beta = 0 at the start (AAA = BBB = 0): FAB = qbar S (CXO, 0, CZO), MAB =
    // (0, qbar S c CMO, 0) with the json's case 3 trim and qbar = rho V^2/2.
    let mut model = Aerodynamics::default().build().unwrap();
    let lo = ae::runtime::io::read_matrix_file(LO_TABLE.as_ref()).unwrap();
    let la = ae::runtime::io::read_matrix_file(LA_TABLE.as_ref()).unwrap();
    model.set_parameter("lo", "cof", &lo.values).unwrap();
    model.set_parameter("la", "cof", &la.values).unwrap();
    model.set_input("at.alt", &[11000.0]).unwrap();
    let v = 0.8 * 295.15;
    model.set_input("ap.uvw", &[v, 0.0, 0.0]).unwrap();
    // Trim at this speed: DU = 0.
    model.set_parameter("af", "u0", &[v]).unwrap();
    let x = model.initial_state().to_vec();
    let mach = signal(&mut model, &x, "ap.m")[0];
    assert!((mach - 0.8).abs() < 1e-4, "Mach {mach}");
    let qbar = signal(&mut model, &x, "ap.qbr")[0];
    assert!(
        (qbar / (0.5 * 0.36480 * v * v) - 1.0).abs() < 1e-4,
        "qbar {qbar}"
    );
    let appendix = appendix();
    let trim = &appendix.cases["case3_indicated"].trim;
    let qs = qbar * 510.98;
    // The lookup sits within 1e-4 of Mach 0.8 (AT's a against Table I's five
    // figures), where the steepest trim slope of the table, dCMO/dM = -0.174 (rows .8
    // to .9), keeps every coefficient within 2e-5 of case 3's.
    let fab = signal(&mut model, &x, "af.fab");
    let mab = signal(&mut model, &x, "af.mab");
    assert_close(
        "fab / qS",
        &fab.iter().map(|f| f / qs).collect::<Vec<_>>(),
        &[trim.Cxo, 0.0, trim.Czo],
        2e-5,
    );
    assert_close(
        "mab / qSc",
        &mab.iter().map(|m| m / (qs * 8.3242)).collect::<Vec<_>>(),
        &[0.0, trim.Cmo, 0.0],
        2e-5,
    );
}

/// B1's derivative tables (one row each: constant derivatives), columns as LO's
/// `M CXA XAD CXU XDE CZA ZAD CZU CZQ ZDE CMA MAD CMU CMQ MDE CXO CZO CMO` and LA's
/// `M CYB CYP CYR YDA YDR CLB CLP CLR LDA LDR CNB CNP CNR NDA NDR`.
const B1_LO: [f64; 18] = [
    0.8, 0.21928, 0.0, -0.10797, 0.0, -4.9199, 5.8947, -1.4136, -5.9215, 0.0, -1.0233, -6.3136,
    0.10425, -23.921, 0.0, -0.043, -0.65, 0.0,
];
const B1_LA: [f64; 16] = [
    0.8, -0.87696, 0.0, 0.0, 0.0, 0.0, -0.27975, -0.32948, 0.30403, 0.0, 0.0, 0.19462, -0.040735,
    -0.27367, 0.0, 0.0,
];

#[test]
fn ap_and_af_in_b1s_wiring_compute_b1s_forces_and_moments() {
    // Expected: B1-fleet.md's equations, written out here literally (its table of
    // derivatives, rho = 2 x 8474/235.92^2, TC = 0.05, UT = R^T VEL + R^T UW, ...) at
    // 50 seeded random states (attitude, VEL, gusts up to 10 m/s, rates, a_f, b_f):
    // F = qbar S (Cx, Cy, Cz), M = qbar S (b Cl, c Cm, b Cn), to 1e-12 relative to the
    // largest element; and AP's state derivatives a_f' = alpha_dot, b_f' = beta_dot
    // (1e-12), the model's df/dx against central differences (1e-6).
    let mut model = B1Aerodynamics::default().build().unwrap();
    model.set_parameter("lo", "cof", &B1_LO).unwrap();
    model.set_parameter("la", "cof", &B1_LA).unwrap();
    let rho = 2.0 * 8474.0 / (235.92 * 235.92);
    model.set_input("ap.rho", &[rho]).unwrap();
    let (s, b, c, u0, tc) = (510.98, 59.644, 8.3242, 235.92, 0.05);
    let mut points = Points::new(0xB1);
    let mut worst: f64 = 0.0;
    for k in 0..50 {
        let tnb = points.tnb();
        let r = transpose(tnb);
        let vel = mat_vec(
            r,
            [
                points.range(200.0, 270.0),
                points.range(-10.0, 10.0),
                points.range(-15.0, 15.0),
            ],
        );
        let gust = points.range(0.0, 10.0);
        let uw = [0.0, gust, gust];
        let w = points.vec3(-0.1, 0.1);
        let (a_f, b_f) = (points.range(-0.1, 0.1), points.range(-0.1, 0.1));
        // B1: UVW = R^T VEL, UT = UVW + R^T UW.
        let uvw = mat_vec(tnb, vel);
        model.set_input("ap.uvw", &uvw).unwrap();
        model.set_input("ap.tnb", &tnb.concat()).unwrap();
        model.set_input("ap.uw", &uw).unwrap();
        model.set_input("af.pqr", &w).unwrap();
        let wind = mat_vec(tnb, uw);
        let ut: [f64; 3] = std::array::from_fn(|i| uvw[i] + wind[i]);
        let v = norm(ut);
        let alpha = ut[2].atan2(ut[0]);
        let beta = (ut[1] / v).asin();
        let qbar = rho * v * v / 2.0;
        let alpha_dot = (alpha - a_f) / tc;
        let beta_dot = (beta - b_f) / tc;
        let du = v - u0;
        let (kc, kb) = (c / (2.0 * u0), b / (2.0 * u0));
        let cx = -0.043 - 0.10797 * du / u0 + 0.21928 * alpha;
        let cz =
            -0.65 - 1.4136 * du / u0 - 4.9199 * alpha + kc * (-5.9215 * w[1] + 5.8947 * alpha_dot);
        let cm = 0.10425 * du / u0 - 1.0233 * alpha + kc * (-23.921 * w[1] - 6.3136 * alpha_dot);
        let cy = -0.87696 * beta;
        let cl = -0.27975 * beta + kb * (-0.32948 * w[0] + 0.30403 * w[2]);
        let cn = 0.19462 * beta + kb * (-0.040735 * w[0] - 0.27367 * w[2]);
        let f = [qbar * s * cx, qbar * s * cy, qbar * s * cz];
        let m = [qbar * s * b * cl, qbar * s * c * cm, qbar * s * b * cn];
        let x = [a_f, b_f];
        let scale = |v: &[f64]| v.iter().fold(1.0_f64, |a, b| a.max(b.abs()));
        let fab = signal(&mut model, &x, "af.fab");
        let mab = signal(&mut model, &x, "af.mab");
        for i in 0..3 {
            assert!(
                (fab[i] - f[i]).abs() <= 1e-12 * scale(&f),
                "{k}: F({i}) {} vs {}",
                fab[i],
                f[i]
            );
            assert!(
                (mab[i] - m[i]).abs() <= 1e-12 * scale(&m),
                "{k}: M({i}) {} vs {}",
                mab[i],
                m[i]
            );
            worst = worst
                .max((fab[i] - f[i]).abs() / scale(&f))
                .max((mab[i] - m[i]).abs() / scale(&m));
        }
        let mut dx = [0.0; 2];
        model.rhs(0.0, &x, &mut dx);
        assert_close(
            &format!("{k}: a_f', b_f'"),
            &dx,
            &[alpha_dot, beta_dot],
            1e-12,
        );
        // The model's Jacobian (AP's states through LO, LA, AF) against differences.
        let check = system_jacobian(&mut model, 0.0, &x);
        assert!(check.max_error < 1e-6, "{k}: {}", check.worst);
    }
    println!("B1's wiring against B1's equations: worst {worst:.1e}");
}
