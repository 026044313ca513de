//! The AE components against their data sheets (the EASY5 AE Library guide, as
//! summarised in each component's doc comment): LL, LD, LO, LA, GU and UN.
//!
//! - Jacobians: the generated exact Jacobian blocks against central differences
//!   (`ae::runtime::check::component_jacobian`) at several operating points.
//! - LL/LD: state derivatives against `A (x + wind) + B u` computed here, by hand,
//!   from the data sheets' equations (Etkin & Reid), and every output against its
//!   definition.
//! - LO/LA: the EZAE0TB1 lookup (interpolation, extrapolation, constant tables).
//! - GU: simulated (1 - cosine) gusts against the analytic profile.
//! - UN: conversion factors from the exact unit definitions and the constants.

use std::f64::consts::PI;

use ae::components::{
    Gust, LateralDerivatives, LinearLateral, LinearLongitudinal, LongitudinalDerivatives, Units,
};
use ae::runtime::check::component_jacobian;
use ae::runtime::io::{read_matrix_file, MatrixFile};
use ae::runtime::{
    Component, ComponentMeta, JacobianBlocks, ParameterError, Port, SimOptions, TableError,
};

const LO_TABLE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/ae_derivatives_lo.V4x18");
const LA_TABLE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/ae_derivatives_la.V4x16");

/// Central differences of smooth functions agree with the exact Jacobian to this.
const JACOBIAN_TOLERANCE: f64 = 1e-6;

// ---------------------------------------------------------------------------------
// Helpers

/// Arbitrary, reproducible operating points (seeded).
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

    fn vec(&mut self, n: usize, lo: f64, hi: f64) -> Vec<f64> {
        (0..n).map(|_| self.range(lo, hi)).collect()
    }
}

fn port(ports: &'static [Port], name: &str) -> &'static Port {
    ports
        .iter()
        .find(|p| p.name == name)
        .unwrap_or_else(|| panic!("no port `{name}`"))
}

/// The flat input vector of `C`: its defaults, with the named inputs set.
fn inputs<C: Component>(set: &[(&str, &[f64])]) -> Vec<f64> {
    let mut u = C::META.input_defaults.to_vec();
    for (name, values) in set {
        set_input::<C>(&mut u, name, values);
    }
    u
}

fn set_input<C: Component>(u: &mut [f64], name: &str, values: &[f64]) {
    let p = port(C::META.inputs, name);
    assert_eq!(values.len(), p.len(), "input `{name}`");
    u[p.offset..p.offset + p.len()].copy_from_slice(values);
}

/// A copy of `u` with one input changed.
fn with_input<C: Component>(u: &[f64], name: &str, values: &[f64]) -> Vec<f64> {
    let mut u = u.to_vec();
    set_input::<C>(&mut u, name, values);
    u
}

fn input<'a, C: Component>(u: &'a [f64], name: &str) -> &'a [f64] {
    let p = port(C::META.inputs, name);
    &u[p.offset..p.offset + p.len()]
}

fn scalar_input<C: Component>(u: &[f64], name: &str) -> f64 {
    input::<C>(u, name)[0]
}

/// Outputs of `c` at `(t, x, s, u)`, with a lookup by name.
struct Outputs<C> {
    y: Vec<f64>,
    _component: std::marker::PhantomData<C>,
}

impl<C: Component> Outputs<C> {
    fn of(c: &C, t: f64, x: &[f64], s: &[f64], u: &[f64]) -> Self {
        let mut y = vec![0.0; C::META.ny()];
        c.outputs(t, x, s, u, &mut y);
        Outputs {
            y,
            _component: std::marker::PhantomData,
        }
    }

    fn get(&self, name: &str) -> &[f64] {
        let p = port(C::META.outputs, name);
        &self.y[p.offset..p.offset + p.len()]
    }

    fn scalar(&self, name: &str) -> f64 {
        self.get(name)[0]
    }
}

fn derivatives<C: Component>(c: &C, t: f64, x: &[f64], s: &[f64], u: &[f64]) -> Vec<f64> {
    let mut dx = vec![0.0; C::META.nx()];
    c.derivatives(t, x, s, u, &mut dx);
    dx
}

/// `|a - b| <= tol max(1, |b|)`, element by element.
fn assert_close(label: &str, computed: &[f64], expected: &[f64], tol: f64) {
    assert_eq!(computed.len(), expected.len(), "{label}: lengths");
    for (k, (&a, &b)) in computed.iter().zip(expected).enumerate() {
        assert!(
            (a - b).abs() <= tol * b.abs().max(1.0),
            "{label}[{k}]: computed {a:e}, expected {b:e}"
        );
    }
}

fn assert_jacobian<C: Component>(label: &str, c: &C, t: f64, x: &[f64], s: &[f64], u: &[f64]) {
    let check = component_jacobian(c, t, x, s, u);
    println!(
        "{label}: max error {:.1e} over {} entries",
        check.max_error, check.entries
    );
    assert!(
        check.max_error < JACOBIAN_TOLERANCE,
        "{label}: max error {:e} at {}",
        check.max_error,
        check.worst
    );
}

/// LL or LD with its `a` and `b` inputs held at zero whatever `u` holds, so that its
/// matrices are always computed from the derivatives.
///
/// At `a = b = 0` the components switch to their supplied matrices as soon as one
/// element moves off zero, so a central difference in an element of `a` or `b` there
/// measures that jump, not a derivative; this wrapper removes those two inputs from
/// the comparison and leaves every other entry of the computed-matrix Jacobian to it.
#[derive(Debug, Clone)]
struct ComputedMatrices<C>(C);

impl<C: Component> ComputedMatrices<C> {
    fn zeroed(u: &[f64]) -> Vec<f64> {
        let mut u = u.to_vec();
        for p in C::META
            .inputs
            .iter()
            .filter(|p| p.name == "a" || p.name == "b")
        {
            u[p.offset..p.offset + p.len()].fill(0.0);
        }
        u
    }
}

impl<C: Component> Component for ComputedMatrices<C> {
    const META: ComponentMeta = C::META;

    fn outputs(&self, t: f64, x: &[f64], s: &[f64], u: &[f64], y: &mut [f64]) {
        self.0.outputs(t, x, s, &Self::zeroed(u), y)
    }
    fn derivatives(&self, t: f64, x: &[f64], s: &[f64], u: &[f64], dx: &mut [f64]) {
        self.0.derivatives(t, x, s, &Self::zeroed(u), dx)
    }
    fn jacobian(&self, t: f64, x: &[f64], s: &[f64], u: &[f64], jac: JacobianBlocks<'_>) {
        self.0.jacobian(t, x, s, &Self::zeroed(u), jac)
    }
    fn zero_crossings(&self, t: f64, x: &[f64], s: &[f64], u: &[f64], z: &mut [f64]) {
        self.0.zero_crossings(t, x, s, &Self::zeroed(u), z)
    }
    fn switch_updates(
        &self,
        fired: &[bool],
        t: f64,
        x: &[f64],
        s: &[f64],
        u: &[f64],
        s_new: &mut [f64],
        x_new: &mut [f64],
    ) {
        self.0
            .switch_updates(fired, t, x, s, &Self::zeroed(u), s_new, x_new)
    }
    fn set_parameter(&mut self, name: &str, values: &[f64]) -> Result<(), ParameterError> {
        self.0.set_parameter(name, values)
    }
    fn parameter(&self, name: &str) -> Option<Vec<f64>> {
        self.0.parameter(name)
    }
}

/// `m x` for a row-major matrix of `x.len()` columns.
fn mat_vec(m: &[f64], x: &[f64]) -> Vec<f64> {
    m.chunks(x.len())
        .map(|row| row.iter().zip(x).map(|(a, b)| a * b).sum())
        .collect()
}

/// `A (x + w) + B c`, the data sheets' equations of motion.
fn linear_rates(a: &[f64], b: &[f64], x: &[f64], wind: &[f64], controls: &[f64]) -> Vec<f64> {
    let relative: Vec<f64> = x.iter().zip(wind).map(|(x, w)| x + w).collect();
    let free = mat_vec(a, &relative);
    let forced = mat_vec(b, controls);
    free.iter().zip(&forced).map(|(f, g)| f + g).collect()
}

// ---------------------------------------------------------------------------------
// LL and LD: operating points and the data sheets' matrices by hand

const LL_DERIVATIVES: [&str; 13] = [
    "cxu", "cxa", "mad", "zad", "czu", "cza", "czq", "cmu", "cma", "cmq", "xde", "zde", "mde",
];
const LD_DERIVATIVES: [&str; 15] = [
    "cyb", "cyp", "cyr", "yda", "ydr", "clb", "clp", "clr", "lda", "ldr", "cnb", "cnp", "cnr",
    "nda", "ndr",
];

/// An operating point: the component (parameters), states and inputs.
struct Point<C> {
    c: C,
    x: Vec<f64>,
    u: Vec<f64>,
}

/// LL with arbitrary 747-like parameters, derivatives, states, wind and controls;
/// `a` and `b` left at zero (computed matrices).
fn ll_point(rng: &mut Points) -> Point<LinearLongitudinal> {
    let c = LinearLongitudinal {
        mas: rng.range(2e5, 3e5),
        u0: rng.range(60.0, 270.0),
        th0: rng.range(-0.3, 0.3),
        g: 9.8,
        s: rng.range(400.0, 600.0),
        cbr: rng.range(6.0, 10.0),
        iyy: rng.range(3e7, 5e7),
    };
    let mut u = inputs::<LinearLongitudinal>(&[
        ("de", &[rng.range(-0.1, 0.1)]),
        ("dp", &[rng.range(-0.5, 0.5)]),
        ("wm", &rng.vec(3, -5.0, 5.0)),
        ("qbr", &[rng.range(2e3, 1.1e4)]),
        ("xdp", &[rng.range(-1e5, 1e5)]),
        ("zdp", &[rng.range(-1e5, 1e5)]),
        ("mdp", &[rng.range(-1e6, 1e6)]),
    ]);
    for name in LL_DERIVATIVES {
        set_input::<LinearLongitudinal>(&mut u, name, &[rng.range(-6.0, 6.0)]);
    }
    let x = vec![
        rng.range(-10.0, 10.0),
        rng.range(-10.0, 10.0),
        rng.range(-0.2, 0.2),
        rng.range(-0.2, 0.2),
    ];
    Point { c, x, u }
}

/// LD likewise.
fn ld_point(rng: &mut Points) -> Point<LinearLateral> {
    let c = LinearLateral {
        mas: rng.range(2e5, 3e5),
        u0: rng.range(60.0, 270.0),
        th0: rng.range(-0.3, 0.3),
        g: 9.8,
        ixx: rng.range(1.5e7, 2.5e7),
        izz: rng.range(5e7, 7e7),
        izx: rng.range(-3e6, 3e6),
        s: rng.range(400.0, 600.0),
        brf: rng.range(50.0, 65.0),
    };
    let mut u = inputs::<LinearLateral>(&[
        ("da", &[rng.range(-0.1, 0.1)]),
        ("dr", &[rng.range(-0.1, 0.1)]),
        ("wm", &rng.vec(3, -5.0, 5.0)),
        ("qbr", &[rng.range(2e3, 1.1e4)]),
    ]);
    for name in LD_DERIVATIVES {
        set_input::<LinearLateral>(&mut u, name, &[rng.range(-1.0, 1.0)]);
    }
    let x = vec![
        rng.range(-10.0, 10.0),
        rng.range(-0.2, 0.2),
        rng.range(-0.2, 0.2),
        rng.range(-0.3, 0.3),
    ];
    Point { c, x, u }
}

/// Random supplied matrices: every element non-zero.
fn supply_matrices<C: Component>(point: &mut Point<C>, rng: &mut Points) {
    set_input::<C>(&mut point.u, "a", &rng.vec(16, -2.0, 2.0));
    set_input::<C>(&mut point.u, "b", &rng.vec(8, -2.0, 2.0));
}

/// LL's A and B (row-major) from the data sheet (Etkin pp. 112, 118, 229).
fn ll_matrices(p: &Point<LinearLongitudinal>) -> (Vec<f64>, Vec<f64>) {
    let LinearLongitudinal {
        mas: m,
        u0,
        th0,
        g,
        s,
        cbr: c,
        iyy,
    } = p.c;
    let k = |name| scalar_input::<LinearLongitudinal>(&p.u, name);
    let qs = k("qbr") * s;
    // Dimensional derivatives
    let (xu, zu, mu) = (
        qs / u0 * k("cxu"),
        qs / u0 * k("czu"),
        qs * c / u0 * k("cmu"),
    );
    let (xw, zw, mw) = (
        qs / u0 * k("cxa"),
        qs / u0 * k("cza"),
        qs * c / u0 * k("cma"),
    );
    let (zq, mq) = (
        0.5 * qs * c / u0 * k("czq"),
        0.5 * qs * c * c / u0 * k("cmq"),
    );
    let (zwd, mwd) = (
        0.5 * qs * c / (u0 * u0) * k("zad"),
        0.5 * qs * c * c / (u0 * u0) * k("mad"),
    );
    let (xe, ze, me) = (qs * k("xde"), qs * k("zde"), qs * c * k("mde"));
    let (xp, zp, mp) = (k("xdp"), k("zdp"), k("mdp"));
    let mz = m - zwd;
    let w = m * g * th0.sin();
    #[rustfmt::skip]
    let a = vec![
        xu / m, xw / m, 0.0, -g * th0.cos(),
        zu / mz, zw / mz, (zq + m * u0) / mz, -w / mz,
        (mu + mwd * zu / mz) / iyy, (mw + mwd * zw / mz) / iyy, (mq + mwd * (zq + m * u0) / mz) / iyy, -mwd * w / (iyy * mz),
        0.0, 0.0, 1.0, 0.0,
    ];
    #[rustfmt::skip]
    let b = vec![
        xe / m, xp / m,
        ze / mz, zp / mz,
        me / iyy + mwd * ze / (iyy * mz), mp / iyy + mwd * zp / (iyy * mz),
        0.0, 0.0,
    ];
    (a, b)
}

/// LD's A and B (row-major) from the data sheet (Etkin pp. 113, 118, 244).
fn ld_matrices(p: &Point<LinearLateral>) -> (Vec<f64>, Vec<f64>) {
    let LinearLateral {
        mas: m,
        u0,
        th0,
        g,
        ixx,
        izz,
        izx,
        s,
        brf: b,
    } = p.c;
    let k = |name| scalar_input::<LinearLateral>(&p.u, name);
    let qs = k("qbr") * s;
    let rate = qs * b * b / (2.0 * u0);
    let (yv, lv, nv) = (
        qs / u0 * k("cyb"),
        qs * b / u0 * k("clb"),
        qs * b / u0 * k("cnb"),
    );
    let (yp, lp, np) = (
        qs * b / (2.0 * u0) * k("cyp"),
        rate * k("clp"),
        rate * k("cnp"),
    );
    let (yr, lr, nr) = (
        qs * b / (2.0 * u0) * k("cyr"),
        rate * k("clr"),
        rate * k("cnr"),
    );
    let (ya, la, na) = (qs * k("yda"), qs * b * k("lda"), qs * b * k("nda"));
    let (yd, ld, nd) = (qs * k("ydr"), qs * b * k("ldr"), qs * b * k("ndr"));
    let det = ixx * izz - izx * izx;
    let (ix, iz, izx) = (det / izz, det / ixx, izx / det);
    #[rustfmt::skip]
    let a = vec![
        yv / m, yp / m, yr / m - u0, g * th0.cos(),
        lv / ix + izx * nv, lp / ix + izx * np, lr / ix + izx * nr, 0.0,
        izx * lv + nv / iz, izx * lp + np / iz, izx * lr + nr / iz, 0.0,
        0.0, 1.0, th0.tan(), 0.0,
    ];
    #[rustfmt::skip]
    let bm = vec![
        ya / m, yd / m,
        la / ix + izx * na, ld / ix + izx * nd,
        izx * la + na / iz, izx * ld + nd / iz,
        0.0, 0.0,
    ];
    (a, bm)
}

/// LL's wind on (DU, W, Q, DT): WM(1) on DU, WM(3) on W (data sheet theory).
fn ll_wind(u: &[f64]) -> Vec<f64> {
    let wm = input::<LinearLongitudinal>(u, "wm");
    vec![wm[0], wm[2], 0.0, 0.0]
}

/// LD's wind on (V, P, R, PHI): WM(2) on V.
fn ld_wind(u: &[f64]) -> Vec<f64> {
    let wm = input::<LinearLateral>(u, "wm");
    vec![wm[1], 0.0, 0.0, 0.0]
}

fn ll_rates(p: &Point<LinearLongitudinal>, a: &[f64], b: &[f64]) -> Vec<f64> {
    let controls = [
        scalar_input::<LinearLongitudinal>(&p.u, "de"),
        scalar_input::<LinearLongitudinal>(&p.u, "dp"),
    ];
    linear_rates(a, b, &p.x, &ll_wind(&p.u), &controls)
}

fn ld_rates(p: &Point<LinearLateral>, a: &[f64], b: &[f64]) -> Vec<f64> {
    let controls = [
        scalar_input::<LinearLateral>(&p.u, "da"),
        scalar_input::<LinearLateral>(&p.u, "dr"),
    ];
    linear_rates(a, b, &p.x, &ld_wind(&p.u), &controls)
}

fn supplied<C: Component>(p: &Point<C>) -> (Vec<f64>, Vec<f64>) {
    (
        input::<C>(&p.u, "a").to_vec(),
        input::<C>(&p.u, "b").to_vec(),
    )
}

/// LL's outputs against their definitions (data sheet outputs; doc comment for `alp`
/// and `nz`), given the expected state derivatives.
fn check_ll_outputs(label: &str, p: &Point<LinearLongitudinal>, rates: &[f64]) {
    let y = Outputs::of(&p.c, 0.0, &p.x, &[], &p.u);
    let (x, u0, g) = (&p.x, p.c.u0, p.c.g);
    let wm3 = input::<LinearLongitudinal>(&p.u, "wm")[2];
    let expected = [
        ("du", x[0]),
        ("dud", rates[0]),
        ("w", x[1]),
        ("wd", rates[1]),
        ("alp", (x[1] + wm3) / u0),
        ("q", x[2]),
        ("qd", rates[2]),
        ("dt", x[3]),
        ("nz", (u0 * x[2] - rates[1]) / g),
    ];
    for (name, value) in expected {
        assert_close(&format!("{label} LL.{name}"), y.get(name), &[value], 1e-12);
    }
}

/// LD's outputs against their definitions.
fn check_ld_outputs(label: &str, p: &Point<LinearLateral>, rates: &[f64]) {
    let y = Outputs::of(&p.c, 0.0, &p.x, &[], &p.u);
    let x = &p.x;
    let wm2 = input::<LinearLateral>(&p.u, "wm")[1];
    let expected = [
        ("v", x[0]),
        ("vd", rates[0]),
        ("p", x[1]),
        ("pd", rates[1]),
        ("r", x[2]),
        ("rd", rates[2]),
        ("phi", x[3]),
        ("phd", rates[3]),
        ("bet", (x[0] + wm2) / p.c.u0),
    ];
    for (name, value) in expected {
        assert_close(&format!("{label} LD.{name}"), y.get(name), &[value], 1e-12);
    }
}

// ---------------------------------------------------------------------------------
// LL and LD

/// LL's or LD's Jacobian at random points, with A and B computed from the derivatives
/// (held there by `ComputedMatrices`) and then supplied.
fn assert_airframe_jacobians<C: Component>(
    label: &str,
    seed: u64,
    point: fn(&mut Points) -> Point<C>,
) {
    let mut rng = Points::new(seed);
    for k in 0..4 {
        let mut p = point(&mut rng);
        assert_jacobian(
            &format!("{label} computed #{k}"),
            &ComputedMatrices(p.c.clone()),
            0.0,
            &p.x,
            &[],
            &p.u,
        );
        supply_matrices(&mut p, &mut rng);
        assert_jacobian(
            &format!("{label} supplied #{k}"),
            &p.c,
            0.0,
            &p.x,
            &[],
            &p.u,
        );
    }
}

#[test]
fn ll_jacobian_matches_central_differences() {
    assert_airframe_jacobians("LL", 0x4c4c, ll_point);
}

#[test]
fn ld_jacobian_matches_central_differences() {
    assert_airframe_jacobians("LD", 0x4c44, ld_point);
}

#[test]
fn ll_computes_its_matrices_from_the_derivatives() {
    // A and B all zero: the data sheet's Etkin equations, with th0 != 0 so that the
    // gravity terms (cos, sin) and the Mwd coupling all take part.
    let mut rng = Points::new(11);
    for k in 0..3 {
        let p = ll_point(&mut rng);
        let (a, b) = ll_matrices(&p);
        let expected = ll_rates(&p, &a, &b);
        assert_close(
            &format!("LL computed #{k}"),
            &derivatives(&p.c, 0.0, &p.x, &[], &p.u),
            &expected,
            1e-12,
        );
        check_ll_outputs(&format!("LL computed #{k}"), &p, &expected);
    }
}

#[test]
fn ld_computes_its_matrices_from_the_derivatives() {
    let mut rng = Points::new(12);
    for k in 0..3 {
        let p = ld_point(&mut rng);
        let (a, b) = ld_matrices(&p);
        let expected = ld_rates(&p, &a, &b);
        assert_close(
            &format!("LD computed #{k}"),
            &derivatives(&p.c, 0.0, &p.x, &[], &p.u),
            &expected,
            1e-12,
        );
        check_ld_outputs(&format!("LD computed #{k}"), &p, &expected);
    }
}

/// The supplied-matrix cases: both full, only one element of A, only one of B.
/// "If any element of `a` or `b` is non-zero, the supplied matrices are used" (both
/// of them: an all-zero B then means no control power).
fn supplied_cases<C: Component>(
    mut point: impl FnMut(&mut Points) -> Point<C>,
    seed: u64,
) -> Vec<(String, Point<C>)> {
    let mut rng = Points::new(seed);
    let mut cases = Vec::new();
    for k in 0..2 {
        let mut p = point(&mut rng);
        supply_matrices(&mut p, &mut rng);
        cases.push((format!("full A and B #{k}"), p));
    }
    let mut p = point(&mut rng);
    let mut a = vec![0.0; 16];
    a[6] = 0.7; // A(2,3)
    set_input::<C>(&mut p.u, "a", &a);
    cases.push(("A(2,3) only".to_string(), p));
    let mut p = point(&mut rng);
    let mut b = vec![0.0; 8];
    b[5] = -1.3; // B(3,2)
    set_input::<C>(&mut p.u, "b", &b);
    cases.push(("B(3,2) only".to_string(), p));
    cases
}

#[test]
fn ll_uses_supplied_matrices() {
    for (label, p) in supplied_cases(ll_point, 21) {
        let (a, b) = supplied(&p);
        let expected = ll_rates(&p, &a, &b);
        assert_close(
            &format!("LL {label}"),
            &derivatives(&p.c, 0.0, &p.x, &[], &p.u),
            &expected,
            1e-12,
        );
        check_ll_outputs(&format!("LL {label}"), &p, &expected);
    }
}

#[test]
fn ld_uses_supplied_matrices() {
    for (label, p) in supplied_cases(ld_point, 22) {
        let (a, b) = supplied(&p);
        let expected = ld_rates(&p, &a, &b);
        assert_close(
            &format!("LD {label}"),
            &derivatives(&p.c, 0.0, &p.x, &[], &p.u),
            &expected,
            1e-12,
        );
        check_ld_outputs(&format!("LD {label}"), &p, &expected);
    }
}

#[test]
fn wind_enters_on_the_data_sheet_axes() {
    // LL: d ST/dt = A (ST + (WM1, WM3, 0, 0)) + B u, so a wind WM equals a state shift
    // and WM(2) has no effect; LD: WM(2) on V only.
    let mut rng = Points::new(31);
    let ll = ll_point(&mut rng);
    let ld = ld_point(&mut rng);
    let wm = [1.5, -2.5, 4.0];
    let ll_windy = with_input::<LinearLongitudinal>(&ll.u, "wm", &wm);
    let ll_still = with_input::<LinearLongitudinal>(&ll.u, "wm", &[0.0; 3]);
    let ll_shifted = [ll.x[0] + wm[0], ll.x[1] + wm[2], ll.x[2], ll.x[3]];
    assert_close(
        "LL wind = state shift",
        &derivatives(&ll.c, 0.0, &ll.x, &[], &ll_windy),
        &derivatives(&ll.c, 0.0, &ll_shifted, &[], &ll_still),
        1e-12,
    );
    let ld_windy = with_input::<LinearLateral>(&ld.u, "wm", &wm);
    let ld_still = with_input::<LinearLateral>(&ld.u, "wm", &[0.0; 3]);
    let ld_shifted = [ld.x[0] + wm[1], ld.x[1], ld.x[2], ld.x[3]];
    assert_close(
        "LD wind = state shift",
        &derivatives(&ld.c, 0.0, &ld.x, &[], &ld_windy),
        &derivatives(&ld.c, 0.0, &ld_shifted, &[], &ld_still),
        1e-12,
    );
    // The aerodynamic angles see the wind: alp = (W + WM3)/U0, bet = (V + WM2)/U0.
    let alp = Outputs::of(&ll.c, 0.0, &ll.x, &[], &ll_windy).scalar("alp");
    assert_close("LL alp", &[alp], &[(ll.x[1] + wm[2]) / ll.c.u0], 1e-14);
    let bet = Outputs::of(&ld.c, 0.0, &ld.x, &[], &ld_windy).scalar("bet");
    assert_close("LD bet", &[bet], &[(ld.x[0] + wm[1]) / ld.c.u0], 1e-14);
}

// ---------------------------------------------------------------------------------
// LO and LA

/// Column order of LO's COF (data sheet figure 78) and LA's (figure 15).
const LO_COLUMNS: [&str; 18] = [
    "m", "cxa", "xad", "cxu", "xde", "cza", "zad", "czu", "czq", "zde", "cma", "mad", "cmu", "cmq",
    "mde", "cxo", "czo", "cmo",
];
const LA_COLUMNS: [&str; 16] = [
    "m", "cyb", "cyp", "cyr", "yda", "ydr", "clb", "clp", "clr", "lda", "ldr", "cnb", "cnp", "cnr",
    "nda", "ndr",
];

/// A derivative-table component with its table set, and the table.
fn table_component<C: Component + Default>(file: &str) -> (C, MatrixFile) {
    let table = read_matrix_file(file.as_ref()).unwrap();
    let mut c = C::default();
    c.set_parameter("cof", &table.values).unwrap();
    (c, table)
}

/// The outputs at Mach `m`, each against `expected(column)`, by column name.
fn check_lookup<C: Component>(
    label: &str,
    c: &C,
    columns: &[&str],
    m: f64,
    expected: impl Fn(usize) -> f64,
) {
    let u = inputs::<C>(&[("m", &[m])]);
    let y = Outputs::of(c, 0.0, &[], &[], &u);
    // Every column but M is an output, and every output a column.
    assert_eq!(C::META.outputs.len(), columns.len() - 1, "{label}: outputs");
    for (col, name) in columns.iter().enumerate().skip(1) {
        assert_close(
            &format!("{label} M = {m}: {name}"),
            y.get(name),
            &[expected(col)],
            1e-12,
        );
    }
}

/// Interpolation and extrapolation of EZAE0TB1, row by row of the tutorial's table.
fn check_table<C: Component + Default>(code: &str, file: &str, columns: &[&str]) {
    let (c, t) = table_component::<C>(file);
    let v = |row: usize, col: usize| t.get(row, col).unwrap();
    let mach = |row: usize| v(row, 0);
    let last = t.rows - 1;
    for row in 0..t.rows {
        check_lookup(code, &c, columns, mach(row), |col| v(row, col));
    }
    for row in 0..last {
        let mid = 0.5 * (mach(row) + mach(row + 1));
        check_lookup(code, &c, columns, mid, |col| {
            0.5 * (v(row, col) + v(row + 1, col))
        });
    }
    // Beyond the ends the end segments continue.
    let extrapolate = |m: f64, r0: usize, r1: usize| {
        move |col: usize| {
            v(r0, col) + (v(r1, col) - v(r0, col)) / (mach(r1) - mach(r0)) * (m - mach(r0))
        }
    };
    for m in [1.0, 1.4] {
        check_lookup(code, &c, columns, m, extrapolate(m, last - 1, last));
    }
    for m in [0.05, -0.3] {
        check_lookup(code, &c, columns, m, extrapolate(m, 0, 1));
    }
}

#[test]
fn lo_interpolates_and_extrapolates_its_table() {
    check_table::<LongitudinalDerivatives>("LO", LO_TABLE, &LO_COLUMNS);
}

#[test]
fn la_interpolates_and_extrapolates_its_table() {
    check_table::<LateralDerivatives>("LA", LA_TABLE, &LA_COLUMNS);
}

/// One row (the data sheets' N = 0 or 1): constant derivatives at any Mach.
fn check_single_row<C: Component + Default>(code: &str, file: &str, columns: &[&str]) {
    let (_, t) = table_component::<C>(file);
    let row = t.row(2).unwrap();
    let mut c = C::default();
    c.set_parameter("cof", row).unwrap();
    for m in [0.0, 0.3, row[0], 2.5] {
        check_lookup(&format!("{code} one row"), &c, columns, m, |col| row[col]);
    }
}

#[test]
fn single_row_tables_give_constant_derivatives() {
    check_single_row::<LongitudinalDerivatives>("LO", LO_TABLE, &LO_COLUMNS);
    check_single_row::<LateralDerivatives>("LA", LA_TABLE, &LA_COLUMNS);
}

/// A Mach column that is not strictly increasing is refused, naming the row.
fn check_non_monotone<C: Component + Default>(file: &str) {
    let (mut c, t) = table_component::<C>(file);
    let cols = t.cols;
    // Rows 2 and 3 swapped (Mach .2, .8, .5, .9), then row 3 repeating row 2's Mach.
    let mut swapped = t.values.clone();
    for k in 0..cols {
        swapped.swap(cols + k, 2 * cols + k);
    }
    let mut repeated = t.values.clone();
    repeated[2 * cols] = repeated[cols];
    for (values, next) in [(&swapped, 0.5), (&repeated, 0.5)] {
        let error = c.set_parameter("cof", values).unwrap_err();
        match error {
            ParameterError::Table {
                source: TableError::NotMonotone { row, next: n, .. },
                ..
            } => {
                assert_eq!((row, n), (3, next), "{}: {error}", C::META.code)
            }
            other => panic!("{}: expected a Table error, got {other:?}", C::META.code),
        }
    }
    // Nor is a table that is not a whole number of rows.
    let error = c
        .set_parameter("cof", &t.values[..2 * cols - 1])
        .unwrap_err();
    assert!(
        matches!(error, ParameterError::Table { source: TableError::Ragged { len, cols: c }, .. } if len == 2 * cols - 1 && c == cols),
        "{error:?}"
    );
    // The refused tables left the good one in place.
    assert_eq!(c.parameter("cof").unwrap(), t.values);
}

#[test]
fn non_monotone_mach_is_refused() {
    check_non_monotone::<LongitudinalDerivatives>(LO_TABLE);
    check_non_monotone::<LateralDerivatives>(LA_TABLE);
}

#[test]
fn derivative_table_jacobians_match_central_differences() {
    // Mach inside segments, below the first row and beyond the last, and a single row.
    let machs = [0.05, 0.35, 0.65, 0.86, 1.3];
    let (lo, lo_table) = table_component::<LongitudinalDerivatives>(LO_TABLE);
    let (la, la_table) = table_component::<LateralDerivatives>(LA_TABLE);
    for m in machs {
        assert_jacobian(&format!("LO M = {m}"), &lo, 0.0, &[], &[], &[m]);
        assert_jacobian(&format!("LA M = {m}"), &la, 0.0, &[], &[], &[m]);
    }
    let mut lo1 = LongitudinalDerivatives::default();
    lo1.set_parameter("cof", lo_table.row(1).unwrap()).unwrap();
    let mut la1 = LateralDerivatives::default();
    la1.set_parameter("cof", la_table.row(1).unwrap()).unwrap();
    for m in [0.3, 0.9, 1.7] {
        assert_jacobian(&format!("LO one row M = {m}"), &lo1, 0.0, &[], &[], &[m]);
        assert_jacobian(&format!("LA one row M = {m}"), &la1, 0.0, &[], &[], &[m]);
    }
    // The Mach slopes are really there (the check is not comparing zeros): one
    // non-zero dy/dM per column that differs between the rows around M = 0.35.
    let varying = (1..lo_table.cols)
        .filter(|&col| lo_table.get(0, col) != lo_table.get(1, col))
        .count();
    assert_eq!(
        component_jacobian(&lo, 0.0, &[], &[], &[0.35]).entries,
        varying,
        "LO"
    );
}

// ---------------------------------------------------------------------------------
// GU

ae::model! {
    struct OneGust {
        gu: Gust,
    }
    connect {}
}

/// `MAG/2 (1 - cos(2 pi phase))` for phase in [0, 1], 0 outside.
fn one_minus_cosine(mag: f64, phase: f64) -> f64 {
    if (0.0..=1.0).contains(&phase) {
        0.5 * mag * (1.0 - (2.0 * PI * phase).cos())
    } else {
        0.0
    }
}

/// A recorded gust run.
struct GustRun {
    t: Vec<f64>,
    /// wm(1), wm(2), wm(3) at every output time.
    wm: [Vec<f64>; 3],
    dp: Vec<f64>,
    events: Vec<f64>,
}

fn run_gust(set: &[(&str, &[f64])], options: &SimOptions) -> GustRun {
    let mut model = OneGust::default().build().unwrap();
    for (name, values) in set {
        // LEN and AXS are parameters (with ranges), the others inputs.
        if ["len", "axs"].contains(name) {
            model.set_parameter("gu", name, values).unwrap();
        } else {
            model.set_input(&format!("gu.{name}"), values).unwrap();
        }
    }
    let sim = model.simulate(options, &["gu.wm", "gu.dp"]).unwrap();
    let h = &sim.history;
    let column = |name: &str| {
        h.column(name)
            .unwrap_or_else(|| panic!("{name} not recorded: {:?}", h.names))
    };
    GustRun {
        t: h.time.clone(),
        wm: [column("gu.wm(1)"), column("gu.wm(2)"), column("gu.wm(3)")],
        dp: column("gu.dp"),
        events: sim.events.iter().map(|e| e.t).collect(),
    }
}

fn eight_seconds() -> SimOptions {
    SimOptions {
        t_stop: 8.0,
        dt_out: 0.1,
        ..SimOptions::default()
    }
}

/// Every axis at every output time against `expected(axis, t)` (axis 0..3).
fn check_gust(label: &str, run: &GustRun, tol: f64, expected: impl Fn(usize, f64) -> f64) {
    assert_eq!(run.t.len(), 81, "{label}: 0..8 s every 0.1 s");
    for (k, &t) in run.t.iter().enumerate() {
        assert!(
            (t - 0.1 * k as f64).abs() < 1e-9,
            "{label}: output time {t}"
        );
        for axis in 0..3 {
            let (value, want) = (run.wm[axis][k], expected(axis, t));
            assert!(
                (value - want).abs() <= tol,
                "{label}: wm({}) at t = {t}: {value}, expected {want}",
                axis + 1
            );
        }
    }
}

fn assert_events(label: &str, run: &GustRun, expected: &[f64]) {
    assert_eq!(
        run.events.len(),
        expected.len(),
        "{label}: events {:?}",
        run.events
    );
    for (&t, &want) in run.events.iter().zip(expected) {
        assert!(
            (t - want).abs() < 1e-9,
            "{label}: event at {t}, expected {want}"
        );
    }
}

#[test]
fn time_mode_gust_follows_one_minus_cosine() {
    // mag 10, tst 1, len 5 s, Z axis: on at 1 s, off at 6 s.
    let set: [(&str, &[f64]); 4] = [
        ("mag", &[10.0]),
        ("tst", &[1.0]),
        ("len", &[5.0]),
        ("axs", &[3.0]),
    ];
    let run = run_gust(&set, &eight_seconds());
    check_gust("time mode", &run, 1e-9, |axis, t| {
        if axis == 2 {
            one_minus_cosine(10.0, (t - 1.0) / 5.0)
        } else {
            0.0
        }
    });
    assert_events("time mode", &run, &[1.0, 6.0]);
    // The peak, MAG, at the middle of the gust (t = 3.5 s).
    assert!((run.wm[2][35] - 10.0).abs() < 1e-9);
}

#[test]
fn gust_axis_selects_the_wind_component() {
    // AXS 1 = X, 2 = Y, 3 = Z (tutorial table 2-4).
    for axs in [1usize, 2, 3] {
        let set: [(&str, &[f64]); 4] = [
            ("mag", &[-3.0]),
            ("tst", &[0.5]),
            ("len", &[2.0]),
            ("axs", &[axs as f64]),
        ];
        let run = run_gust(&set, &eight_seconds());
        check_gust(&format!("axs {axs}"), &run, 1e-9, |axis, t| {
            if axis + 1 == axs {
                one_minus_cosine(-3.0, (t - 0.5) / 2.0)
            } else {
                0.0
            }
        });
        assert_events(&format!("axs {axs}"), &run, &[0.5, 2.5]);
    }
}

#[test]
fn gust_off_flag_gives_no_gust() {
    // FLG other than 1 is off: only the turbulence input passes.
    for flg in [0.0, 2.0] {
        let set: [(&str, &[f64]); 5] = [
            ("flg", &[flg]),
            ("mag", &[10.0]),
            ("tst", &[1.0]),
            ("len", &[5.0]),
            ("wm_in", &[0.25, -0.5, 0.75]),
        ];
        let run = run_gust(&set, &eight_seconds());
        check_gust(&format!("flg {flg}"), &run, 0.0, |axis, _| {
            [0.25, -0.5, 0.75][axis]
        });
    }
}

#[test]
fn gust_adds_to_the_turbulence_input() {
    let wm_in = [0.5, -1.5, 2.0];
    let set: [(&str, &[f64]); 5] = [
        ("mag", &[10.0]),
        ("tst", &[1.0]),
        ("len", &[5.0]),
        ("axs", &[3.0]),
        ("wm_in", &wm_in),
    ];
    let run = run_gust(&set, &eight_seconds());
    check_gust("wm_in", &run, 1e-9, |axis, t| {
        wm_in[axis]
            + if axis == 2 {
                one_minus_cosine(10.0, (t - 1.0) / 5.0)
            } else {
                0.0
            }
    });
}

#[test]
fn distance_mode_gust_lasts_its_length_at_the_body_speed() {
    // MOD 0: LEN = 100 m at U = 50 m/s is a 2 s gust, here from 1 s to 3 s; the
    // penetration DP = 50 (t - 1) while it lasts, then stays at LEN.
    let set: [(&str, &[f64]); 6] = [
        ("mod", &[0.0]),
        ("u", &[50.0, 0.0, 0.0]),
        ("len", &[100.0]),
        ("mag", &[10.0]),
        ("tst", &[1.0]),
        ("axs", &[3.0]),
    ];
    let run = run_gust(&set, &eight_seconds());
    assert_events("distance mode", &run, &[1.0, 3.0]);
    check_gust("distance mode", &run, 1e-9, |axis, t| {
        if axis == 2 {
            one_minus_cosine(10.0, 50.0 * (t - 1.0) / 100.0)
        } else {
            0.0
        }
    });
    for (&t, &dp) in run.t.iter().zip(&run.dp) {
        let want = (50.0 * (t - 1.0)).clamp(0.0, 100.0);
        assert!(
            (dp - want).abs() < 1e-9,
            "DP at t = {t}: {dp}, expected {want}"
        );
    }
}

#[test]
fn default_gust_is_the_data_sheet_figure() {
    // Figure 10: a half-second gust beginning at 0.1 s (magnitude 1 m/s, axis 1 = X).
    let options = SimOptions {
        t_stop: 1.0,
        dt_out: 0.05,
        ..SimOptions::default()
    };
    let run = run_gust(&[], &options);
    assert_events("default", &run, &[0.1, 0.6]);
    for (k, &t) in run.t.iter().enumerate() {
        let want = [one_minus_cosine(1.0, (t - 0.1) / 0.5), 0.0, 0.0];
        let got = [run.wm[0][k], run.wm[1][k], run.wm[2][k]];
        assert_close(&format!("default gust at t = {t}"), &got, &want, 1e-9);
    }
    assert!(
        (run.wm[0][7] - 1.0).abs() < 1e-9,
        "peak of 1 m/s at t = 0.35 s"
    );
}

#[test]
fn gust_starting_at_time_zero_is_on_from_the_start() {
    let set: [(&str, &[f64]); 4] = [
        ("mag", &[4.0]),
        ("tst", &[0.0]),
        ("len", &[2.0]),
        ("axs", &[3.0]),
    ];
    let run = run_gust(&set, &eight_seconds());
    check_gust("tst 0", &run, 1e-9, |axis, t| {
        if axis == 2 {
            one_minus_cosine(4.0, t / 2.0)
        } else {
            0.0
        }
    });
    // The start is an instant too: the gust switches on there (its rising function
    // is already at zero), and off at the end, 2 s.
    assert_events("tst 0", &run, &[0.0, 2.0]);
    assert!(
        (run.wm[2][5] - 2.0).abs() < 1e-9,
        "quarter-way through: MAG/2"
    );
}

#[test]
fn gust_jacobian_matches_central_differences() {
    // u: flg tst mod u(3) mag wm_in(3); x: dp; s: sw; LEN and AXS are parameters.
    let u_of = |mode: f64| {
        inputs::<Gust>(&[
            ("tst", &[1.2]),
            ("mod", &[mode]),
            ("u", &[55.0, -3.0, 2.0]),
            ("mag", &[7.5]),
            ("wm_in", &[0.3, -0.2, 0.9]),
        ])
    };
    let gust = |mode: f64, axs: f64| {
        let mut g = Gust::default();
        let len = if mode == 1.0 { 2.5 } else { 120.0 };
        g.set_parameter("len", &[len]).unwrap();
        g.set_parameter("axs", &[axs]).unwrap();
        g
    };
    for (mode, name) in [(1.0, "time"), (0.0, "distance")] {
        for axs in [1.0, 2.0, 3.0] {
            let (g, u) = (gust(mode, axs), u_of(mode));
            // (t, dp, sw): before, during (t and dp inside the gust) and after.
            for (t, dp, sw) in [
                (0.7, 0.0, 0.0),
                (2.1, 47.0, 1.0),
                (3.3, 88.0, 1.0),
                (5.0, 120.0, 2.0),
            ] {
                assert_jacobian(
                    &format!("GU {name} axs {axs} sw {sw} t {t}"),
                    &g,
                    t,
                    &[dp],
                    &[sw],
                    &u,
                );
            }
        }
    }
    // During the gust the Jacobian is not trivially zero: wm(axs) depends on the
    // phase (time: tst; distance: dp), and der(dp) = u(1).
    let during =
        |mode| component_jacobian(&gust(mode, 3.0), 2.1, &[47.0], &[1.0], &u_of(mode)).entries;
    assert_eq!(
        during(1.0),
        5,
        "time mode: wm(k) by wm_in(k); wm(3) by mag and tst"
    );
    assert_eq!(
        during(0.0),
        6,
        "distance mode: wm(k) by wm_in(k); wm(3) by mag and dp; der(dp) by u(1)"
    );
}

// ---------------------------------------------------------------------------------
// UN

/// 1 ft = 0.3048 m and 1 lb = 4.4482216152605 N exactly (international definitions);
/// 1 slug = 1 lb s^2/ft.
const FT: f64 = 0.3048;
const LB: f64 = 4.4482216152605;

#[test]
fn units_give_conversion_factors_and_constants() {
    let slug = LB / FT;
    for (un, us) in [(0.0, false), (1.0, true), (-2.5, true)] {
        let y = Outputs::of(&Units::default(), 0.0, &[], &[], &[un]);
        let label = |name: &str| format!("UN un = {un}: {name}");
        // Conversion factors are the same in both systems (SI to U.S.-common).
        assert_close(&label("mtf"), y.get("mtf"), &[1.0 / FT], 1e-15);
        assert_close(&label("kts"), y.get("kts"), &[1.0 / slug], 1e-15);
        assert_close(&label("ntp"), y.get("ntp"), &[1.0 / LB], 1e-15);
        assert_close(&label("ktr"), y.get("ktr"), &[1.8], 1e-15);
        // 1 Pa = 0.020885434 lb/ft^2 and 1 kg/m^3 = 0.0019403203 slug/ft^3 (CRC).
        assert_close(&label("press"), y.get("press"), &[FT * FT / LB], 1e-15);
        assert!((y.scalar("press") - 0.020885434).abs() < 1e-9);
        assert_close(&label("dens"), y.get("dens"), &[FT.powi(3) / slug], 1e-15);
        assert!((y.scalar("dens") - 0.0019403203).abs() < 1e-10);
        // Bate, Mueller & White: mu = 3.986012e5 km^3/s^2, r0 = 6378.145 km,
        // we = 7.292115856e-5 rad/s; in feet when U.S. units are selected
        // (mu = 1.4076468533e16 ft^3/s^2, r0 = 20925672.57 ft).
        let (mu, r0) = if us {
            (3.986012e14 / FT.powi(3), 6378145.0 / FT)
        } else {
            (3.986012e14, 6378145.0)
        };
        assert!((y.scalar("kg") / mu - 1.0).abs() < 1e-15, "{}", label("kg"));
        assert!((y.scalar("r0") / r0 - 1.0).abs() < 1e-15, "{}", label("r0"));
        assert_eq!(y.scalar("we"), 7.292115856e-5, "{}", label("we"));
        if us {
            assert!((y.scalar("kg") / 1.4076468533e16 - 1.0).abs() < 1e-10);
            assert!((y.scalar("r0") - 20925672.57).abs() < 0.01);
        }
        assert_jacobian(&label("jacobian"), &Units::default(), 0.0, &[], &[], &[un]);
    }
}
