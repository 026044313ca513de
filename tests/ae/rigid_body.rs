//! RB (rigid body dynamics, `ae::components::RigidBody`) against the EASY5 AE Library
//! User Guide's data sheet and appendix B, benchmark B1's equations, and closed forms
//! worked here:
//!
//! - with its defaults, RB's derivatives are B1's rigid-body equations written out;
//! - conservation laws of torque-free and force-free motion (angular momentum in the
//!   nonrotating frame, kinetic energy, `m v`), also with mass, CG, inertia and the
//!   rotating parts all varying;
//! - the twelve Euler sequences: attitude from the initial angles, direction cosines
//!   against appendix B's elementary rotations, angles and rates back;
//! - constant force with constant and with varying mass, gyroscopic precession,
//!   moment and inertia transfer to the CG by hand;
//! - the generated Jacobian against central differences for every sequence.

use ae::component;
use ae::components::RigidBody;
use ae::runtime::check::{component_jacobian, jacobian_values};
use ae::runtime::{Component, Method, Model, Port, SimOptions};
use std::f64::consts::PI;

type M3 = [[f64; 3]; 3];

// ---------------------------------------------------------------------------------
// Small vector algebra, written here so that the checks do not lean on RB's own.

fn mat_vec(m: &M3, v: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2])
}

fn mat_mul(a: &M3, b: &M3) -> M3 {
    std::array::from_fn(|i| std::array::from_fn(|j| (0..3).map(|k| a[i][k] * b[k][j]).sum()))
}

fn transpose(m: &M3) -> M3 {
    std::array::from_fn(|i| std::array::from_fn(|j| m[j][i]))
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| a[i] - b[i])
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| a[i] + b[i])
}

fn scale(k: f64, a: [f64; 3]) -> [f64; 3] {
    a.map(|v| k * v)
}

fn vec3(s: &[f64]) -> [f64; 3] {
    [s[0], s[1], s[2]]
}

fn mat3(s: &[f64]) -> M3 {
    [[s[0], s[1], s[2]], [s[3], s[4], s[5]], [s[6], s[7], s[8]]]
}

/// Benchmark B1's R(q), body to nonrotating, as B1-fleet.md writes it.
fn b1_rotation(q: [f64; 4]) -> M3 {
    let [q0, q1, q2, q3] = q;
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

/// Etkin's inertia tensor of moments and products (`ixy = integral of x y dm`).
fn tensor(ixx: f64, iyy: f64, izz: f64, ixy: f64, ixz: f64, iyz: f64) -> M3 {
    [[ixx, -ixy, -ixz], [-ixy, iyy, -iyz], [-ixz, -iyz, izz]]
}

/// Appendix B's transfer of the body-origin inertia to the CG (Housner and Hudson).
fn tensor_at_cg(ib: [f64; 6], m: f64, c: [f64; 3]) -> M3 {
    let [x, y, z] = c;
    tensor(
        ib[0] - m * (y * y + z * z),
        ib[1] - m * (x * x + z * z),
        ib[2] - m * (x * x + y * y),
        ib[3] - m * x * y,
        ib[4] - m * x * z,
        ib[5] - m * y * z,
    )
}

/// Appendix B's frame rotation about axis `k` (0 x, 1 y, 2 z) through `angle`: the
/// T1 (z), T2 (y), T3 (x) of the yaw-pitch-roll derivation, `1_new = T 1_old`.
fn frame_rotation(k: usize, angle: f64) -> M3 {
    let (s, c) = angle.sin_cos();
    match k {
        0 => [[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]],
        1 => [[c, 0.0, -s], [0.0, 1.0, 0.0], [s, 0.0, c]],
        _ => [[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]],
    }
}

/// The axes (0 x, 1 y, 2 z) of the data sheet's twelve gimbal orders (figure 79).
const ORDERS: [[usize; 3]; 12] = [
    [0, 1, 2], // 1 roll-pitch-yaw
    [0, 2, 1], // 2 roll-yaw-pitch
    [1, 2, 0], // 3 pitch-yaw-roll
    [1, 0, 2], // 4 pitch-roll-yaw
    [2, 0, 1], // 5 yaw-roll-pitch
    [2, 1, 0], // 6 yaw-pitch-roll
    [0, 1, 0], // 7 roll-pitch-roll
    [0, 2, 0], // 8 roll-yaw-roll
    [1, 0, 1], // 9 pitch-roll-pitch
    [1, 2, 1], // 10 pitch-yaw-pitch
    [2, 0, 2], // 11 yaw-roll-yaw
    [2, 1, 2], // 12 yaw-pitch-yaw
];

fn unit(k: usize) -> [f64; 3] {
    std::array::from_fn(|i| if i == k { 1.0 } else { 0.0 })
}

// ---------------------------------------------------------------------------------
// RB at one point: its flat states and inputs, set by name.

/// Arbitrary, reproducible values (seeded).
struct Points(rand::rngs::StdRng);

impl Points {
    fn new(seed: u64) -> Points {
        Points(<rand::rngs::StdRng as rand::SeedableRng>::seed_from_u64(
            seed,
        ))
    }

    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        rand::Rng::random_range(&mut self.0, lo..hi)
    }

    fn vec3(&mut self, lo: f64, hi: f64) -> [f64; 3] {
        std::array::from_fn(|_| self.range(lo, hi))
    }

    /// A random unit quaternion.
    fn attitude(&mut self) -> [f64; 4] {
        let q: [f64; 4] = std::array::from_fn(|_| self.range(-1.0, 1.0));
        let n = q.iter().map(|v| v * v).sum::<f64>().sqrt();
        q.map(|v| v / n)
    }
}

fn port(ports: &'static [Port], name: &str) -> std::ops::Range<usize> {
    let p = ports
        .iter()
        .find(|p| p.name == name)
        .unwrap_or_else(|| panic!("no port `{name}`"));
    p.offset..p.offset + p.len()
}

const META: ae::runtime::ComponentMeta = <RigidBody as Component>::META;

/// RB's states and inputs at one point.
#[derive(Clone)]
struct At {
    x: Vec<f64>,
    u: Vec<f64>,
}

impl At {
    /// The defaults: RB's initial state and its inputs' defaults.
    fn new() -> At {
        At {
            x: META.state_initial.to_vec(),
            u: META.input_defaults.to_vec(),
        }
    }

    fn state(mut self, name: &str, values: &[f64]) -> At {
        self.x[port(META.states, name)].copy_from_slice(values);
        self
    }

    fn input(mut self, name: &str, values: &[f64]) -> At {
        self.u[port(META.inputs, name)].copy_from_slice(values);
        self
    }

    fn get_u(&self, name: &str) -> &[f64] {
        &self.u[port(META.inputs, name)]
    }

    fn get_x(&self, name: &str) -> &[f64] {
        &self.x[port(META.states, name)]
    }

    fn outputs(&self, rb: &RigidBody) -> Vec<f64> {
        let mut y = vec![0.0; META.ny()];
        rb.outputs(0.0, &self.x, &[], &self.u, &mut y);
        y
    }

    fn derivatives(&self, rb: &RigidBody) -> Vec<f64> {
        let mut dx = vec![0.0; META.nx()];
        rb.derivatives(0.0, &self.x, &[], &self.u, &mut dx);
        dx
    }
}

fn output<'a>(y: &'a [f64], name: &str) -> &'a [f64] {
    &y[port(META.outputs, name)]
}

fn derivative<'a>(dx: &'a [f64], name: &str) -> &'a [f64] {
    &dx[port(META.states, name)]
}

fn rb_with(set: &[(&str, &[f64])]) -> RigidBody {
    let mut rb = RigidBody::default();
    for (name, values) in set {
        rb.set_parameter(name, values).unwrap();
    }
    rb
}

/// The initial state RB computes from its parameters (the quaternion from `eui`).
fn initial_state(rb: &RigidBody) -> Vec<f64> {
    let mut x = vec![0.0; META.nx()];
    rb.initial_values(&mut x, &mut []);
    x
}

/// `|a - b| <= tol max(|b|, floor)`, element by element.
fn assert_close(a: &[f64], b: &[f64], tol: f64, floor: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}");
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= tol * y.abs().max(floor),
            "{what}[{k}]: {x} vs {y} (difference {:e})",
            x - y
        );
    }
}

fn flat(m: &M3) -> Vec<f64> {
    m.iter().flatten().copied().collect()
}

// ---------------------------------------------------------------------------------
// Models.

ae::model! {
    /// RB alone, nothing connected.
    pub struct Body { rb: RigidBody }
    connect {}
}

fn body(inputs: &[(&str, &[f64])], initial: &[(&str, &[f64])]) -> Model<Body> {
    let mut model = Body::default().build().unwrap();
    for (name, v) in inputs {
        model.set_input(&format!("rb.{name}"), v).unwrap();
    }
    for (name, v) in initial {
        model.set_initial(&format!("rb.{name}"), v).unwrap();
    }
    model
}

fn dopri(t_stop: f64, dt_out: f64, tol: f64) -> SimOptions {
    SimOptions {
        t_stop,
        dt_out,
        method: Method::DormandPrince,
        rtol: tol,
        atol: tol,
        ..SimOptions::default()
    }
}

/// The recorded values of `signal` (a vector port, one column per element) in row `k`.
fn row_values(run: &ae::runtime::Simulation, signal: &str, k: usize) -> Vec<f64> {
    let h = &run.history;
    h.names
        .iter()
        .enumerate()
        .filter(|(_, n)| n.starts_with(&format!("{signal}(")) || *n == signal)
        .map(|(j, _)| h.rows[k][j])
        .collect()
}

/// An asymmetric body: I = diag(2, 3, 4)e7 kg m^2 with products ixy = 1e6, ixz =
/// 2e6 kg m^2, mass 1e5 kg, CG at the origin.
const ASYMMETRIC: [(&str, &[f64]); 8] = [
    ("mas", &[1e5]),
    ("ixx", &[2e7]),
    ("iyy", &[3e7]),
    ("izz", &[4e7]),
    ("ixy", &[1e6]),
    ("ixz", &[2e6]),
    ("iyz", &[0.0]),
    ("g", &[0.0, 0.0, 0.0]),
];

fn asymmetric_tensor() -> M3 {
    tensor(2e7, 3e7, 4e7, 1e6, 2e6, 0.0)
}

// ---------------------------------------------------------------------------------
// Benchmark B1.

#[test]
fn with_its_defaults_rb_is_benchmark_b1s_rigid_body() {
    // Expected: B1-fleet.md's equations written out here at seeded states (a
    // quaternion off unit length, rates, velocity, force and moment): dq/dt = 1/2 q (x)
    // (0, w) + (1 - |q|^2) q, dw/dt = J^-1 (M - w x J w) with J's inverse by its 2x2
    // block (as B1's hand-written fleet), dVEL/dt = R F/m + (0, 0, g), UVW = R^T VEL,
    // with m, J and g B1's (= RB's defaults). The same operations in the same order,
    // so dq/dt, dVEL/dt, VEL and TBN are equal bit for bit; dw/dt to 1e-15 relative
    // (RB's 3x3 solve rounds differently from the block inverse; 2.5e-16 measured).
    let rb = RigidBody::default();
    let mut points = Points::new(1);
    let (m, g) = (288460.0, 9.8);
    let (ix, iy, iz, izx) = (2.4805e7, 4.4867e7, 6.7368e7, -2.1146e6);
    for _ in 0..20 {
        let q = points
            .attitude()
            .map(|v| v * (1.0 + 0.01 * points.range(-1.0, 1.0)));
        let w = points.vec3(-0.5, 0.5);
        let vel = add([235.92, 0.0, 0.0], points.vec3(-20.0, 20.0));
        let f = points.vec3(-3e5, 3e5);
        let moment = points.vec3(-3e6, 3e6);
        let at = At::new()
            .state("quat", &q)
            .state("omega", &w)
            .state("vcg", &vel)
            .input("fb", &f)
            .input("mb", &moment);
        let (dx, y) = (at.derivatives(&rb), at.outputs(&rb));

        let [q0, q1, q2, q3] = q;
        let [p, qr, r] = w;
        let e = 1.0 - (q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3);
        let dq = [
            0.5 * (-q1 * p - q2 * qr - q3 * r) + e * q0,
            0.5 * (q0 * p + q2 * r - q3 * qr) + e * q1,
            0.5 * (q0 * qr + q3 * p - q1 * r) + e * q2,
            0.5 * (q0 * r + q1 * qr - q2 * p) + e * q3,
        ];
        let jw = [ix * p - izx * r, iy * qr, iz * r - izx * p];
        let rhs = sub(moment, cross(w, jw));
        let det_xz = ix * iz - izx * izx;
        let dw = [
            (iz * rhs[0] + izx * rhs[2]) / det_xz,
            rhs[1] / iy,
            (izx * rhs[0] + ix * rhs[2]) / det_xz,
        ];
        let rot = b1_rotation(q);
        let dvel = add(mat_vec(&rot, f).map(|v| v / m), [0.0, 0.0, g]);
        let uvw = mat_vec(&transpose(&rot), vel);

        assert_close(derivative(&dx, "quat"), &dq, 0.0, 1.0, "dq/dt");
        assert_close(derivative(&dx, "omega"), &dw, 1e-15, 1e-3, "dw/dt");
        assert_close(derivative(&dx, "vcg"), &dvel, 0.0, 1.0, "dVEL/dt");
        assert_close(output(&y, "uvw"), &uvw, 1e-14, 1.0, "UVW");
        assert_close(output(&y, "vel"), &vel, 0.0, 1.0, "VEL");
        assert_close(output(&y, "tbn"), &flat(&rot), 0.0, 1.0, "TBN");
    }
}

// ---------------------------------------------------------------------------------
// Conservation laws.

#[test]
fn a_torque_free_asymmetric_body_keeps_its_angular_momentum_and_energy() {
    // Expected (Euler's equations without moment): the angular momentum in the
    // nonrotating frame, the vector TBN I w, and the kinetic energy w.I w/2 are
    // constant. I = diag(2, 3, 4)e7 + products (ASYMMETRIC), w0 = (0.3, 0.1, -0.2)
    // rad/s, 1000 s (about 17 turns of the fastest axis). DOPRI5 at rtol = atol = 1e-12
    // holds both to 1e-9 relative (Gear needs more steps for the same).
    let w0 = [0.3, 0.1, -0.2];
    let mut model = body(&ASYMMETRIC, &[("omega", &w0)]);
    let run = model
        .simulate(&dopri(1000.0, 10.0, 1e-12), &["rb.tbn", "rb.pqr"])
        .unwrap();
    let inertia = asymmetric_tensor();
    let momentum = |k: usize| {
        let r = mat3(&row_values(&run, "rb.tbn", k));
        let w = vec3(&row_values(&run, "rb.pqr", k));
        (
            mat_vec(&r, mat_vec(&inertia, w)),
            0.5 * dot(w, mat_vec(&inertia, w)),
        )
    };
    let (h0, e0) = momentum(0);
    let (mut worst_h, mut worst_e) = (0.0f64, 0.0f64);
    for k in 1..run.history.len() {
        let (h, e) = momentum(k);
        worst_h = worst_h.max(norm(sub(h, h0)) / norm(h0));
        worst_e = worst_e.max((e - e0).abs() / e0);
    }
    assert_eq!(run.history.time.last(), Some(&1000.0));
    assert!(worst_h < 1e-9, "angular momentum drifts by {worst_h:e}");
    assert!(worst_e < 1e-9, "kinetic energy drifts by {worst_e:e}");
}

#[test]
fn the_stabilised_quaternion_keeps_unit_length_over_1e5_seconds() {
    // Expected: |q| = 1 (Tietze's term KQ (1 - |q|^2) q, KQ = 1 1/s, pulls any
    // deviation back at the rate 2 KQ): | |q| - 1 | < 1e-9 over 1e5 s of torque-free
    // spin of the asymmetric body, under DOPRI5 at rtol = atol = 1e-10.
    let w0 = [0.3, 0.1, -0.2];
    let mut model = body(&ASYMMETRIC, &[("omega", &w0)]);
    let run = model.simulate(&dopri(1e5, 50.0, 1e-10), &["rb.q"]).unwrap();
    let worst = run
        .history
        .rows
        .iter()
        .map(|q| ((q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt() - 1.0).abs())
        .fold(0.0, f64::max);
    assert_eq!(run.history.len(), 2001);
    assert!(worst < 1e-9, "| |q| - 1 | reaches {worst:e}");
}

component! {
    /// Every variable-mass input of RB as a ramp `base + rate t`: mass, CG, the six
    /// inertia elements and the momentum of the rotating parts, with their rates
    /// (test driver; slots: mas, cg(3), ixx, iyy, izz, ixy, ixz, iyz, hr(3)).
    pub struct Varying {
        parameters {
            base: [f64; 13] [-] = [1000.0, 0.3, -0.2, 0.1, 5000.0, 8000.0, 9000.0,
                                    100.0, -300.0, 50.0, 400.0, 0.0, -200.0],
            rate: [f64; 13] [-] = [-4.0, 0.01, -0.005, 0.002, -20.0, 15.0, -10.0,
                                    3.0, -2.0, 1.0, 5.0, -3.0, 2.0],
        }
        outputs {
            mas: f64 [kg], dm: f64 [kg/s],
            cg: [f64; 3] [m], dcg: [f64; 3] [m/s],
            ixx: f64 [-], iyy: f64 [-], izz: f64 [-],
            ixy: f64 [-], ixz: f64 [-], iyz: f64 [-],
            dxx: f64 [-], dyy: f64 [-], dzz: f64 [-],
            dxy: f64 [-], dxz: f64 [-], dyz: f64 [-],
            hr: [f64; 3] [-], dhr: [f64; 3] [-],
        }
        equations {
            let v = base + rate * t;
            mas = v[0];
            dm = rate[0];
            cg = [v[1], v[2], v[3]];
            dcg = [rate[1], rate[2], rate[3]];
            ixx = v[4];
            iyy = v[5];
            izz = v[6];
            ixy = v[7];
            ixz = v[8];
            iyz = v[9];
            dxx = rate[4];
            dyy = rate[5];
            dzz = rate[6];
            dxy = rate[7];
            dxz = rate[8];
            dyz = rate[9];
            hr = [v[10], v[11], v[12]];
            dhr = [rate[10], rate[11], rate[12]];
        }
    }
}

ae::model! {
    /// RB with all its variable-mass inputs driven.
    pub struct VaryingBody { drive: Varying, rb: RigidBody }
    connect { drive => rb; }
}

#[test]
fn with_mass_cg_inertia_and_rotor_all_varying_momentum_is_conserved() {
    // Expected: with no force and no moment, d/dt (TBN (I w + HR)) = TBN (dI/dt w +
    // I dw/dt + DHR + w x (I w + HR)) = 0 (the data sheet's rotational equation), so
    // the angular momentum about the CG in the nonrotating frame is constant while the
    // mass, the CG, the inertia and HR all change (I about the CG by appendix B's
    // transfer of the driver's values, computed here); and d(m VCG)/dt = F = 0 (the
    // data sheet's translational equation without gravity), so m VCG is constant.
    // 50 s, DOPRI5 at 1e-12; both to 1e-9 relative.
    let mut model = VaryingBody::default().build().unwrap();
    model.set_input("rb.g", &[0.0, 0.0, 0.0]).unwrap();
    model.set_initial("rb.omega", &[0.4, -0.3, 0.25]).unwrap();
    model.set_initial("rb.vcg", &[50.0, -10.0, 5.0]).unwrap();
    let run = model
        .simulate(&dopri(50.0, 1.0, 1e-12), &["rb.tbn", "rb.pqr", "rb.vcg"])
        .unwrap();
    let drive = Varying::default();
    let conserved = |k: usize| {
        let t = run.history.time[k];
        let v: Vec<f64> = (0..13).map(|i| drive.base[i] + drive.rate[i] * t).collect();
        let inertia = tensor_at_cg([v[4], v[5], v[6], v[7], v[8], v[9]], v[0], vec3(&v[1..4]));
        let r = mat3(&row_values(&run, "rb.tbn", k));
        let w = vec3(&row_values(&run, "rb.pqr", k));
        let momentum = mat_vec(&r, add(mat_vec(&inertia, w), vec3(&v[10..13])));
        (momentum, scale(v[0], vec3(&row_values(&run, "rb.vcg", k))))
    };
    let (h0, p0) = conserved(0);
    for k in 1..run.history.len() {
        let (h, p) = conserved(k);
        let t = run.history.time[k];
        assert!(
            norm(sub(h, h0)) < 1e-9 * norm(h0),
            "t = {t}: H {h:?} vs {h0:?}"
        );
        assert!(
            norm(sub(p, p0)) < 1e-9 * norm(p0),
            "t = {t}: m v {p:?} vs {p0:?}"
        );
    }
    // The mass and the CG did move: 1000 -> 800 kg, 0.5 m along x.
    assert_eq!(run.history.time.last(), Some(&50.0));
}

// ---------------------------------------------------------------------------------
// The twelve Euler sequences.

/// `TNB` of sequence `order` through the angles `e`: appendix B's product of frame
/// rotations, `T3(e2) T2(e1) T1(e0)` about the sequence's axes.
fn sequence_tnb(order: [usize; 3], e: [f64; 3]) -> M3 {
    let t1 = frame_rotation(order[0], e[0]);
    let t2 = frame_rotation(order[1], e[1]);
    let t3 = frame_rotation(order[2], e[2]);
    mat_mul(&t3, &mat_mul(&t2, &t1))
}

/// The body rates of Euler rates `de` at the angles `e` (Wertz, appendix E, the
/// kinematic relation): `w = de0 T3 T2 e_1 + de1 T3 e_2 + de2 e_3`, each rate about its
/// axis as the later rotations carry it into body axes.
fn body_rates(order: [usize; 3], e: [f64; 3], de: [f64; 3]) -> [f64; 3] {
    let t2 = frame_rotation(order[1], e[1]);
    let t3 = frame_rotation(order[2], e[2]);
    let first = mat_vec(&t3, mat_vec(&t2, unit(order[0])));
    let second = mat_vec(&t3, unit(order[1]));
    add(
        add(scale(de[0], first), scale(de[1], second)),
        scale(de[2], unit(order[2])),
    )
}

/// Random angles of sequence `eul` away from its gimbal lock: the middle angle in
/// (-1.4, 1.4) rad for the Tait-Bryan orders 1-6, in (0.15, pi - 0.15) for 7-12.
fn angles(points: &mut Points, eul: usize) -> [f64; 3] {
    let middle = if eul <= 6 {
        points.range(-1.4, 1.4)
    } else {
        points.range(0.15, PI - 0.15)
    };
    [points.range(-3.1, 3.1), middle, points.range(-3.1, 3.1)]
}

#[test]
fn every_euler_sequence_goes_to_the_attitude_and_back() {
    // Expected, for EUL = 1..12 at random angles away from each sequence's gimbal
    // lock: the initial quaternion from EUI has unit length; TNB equals appendix B's
    // product of elementary frame rotations about the sequence's axes (T3 T2 T1 for
    // yaw-pitch-roll, the same construction for the others) and TBN its transpose;
    // EA returns the angles; DEA returns random Euler rates from the body rates that
    // Wertz's kinematic relation gives for them (the analytic inverse: `body_rates`
    // here, DEA in RB). All to 1e-12.
    let mut points = Points::new(2);
    for (k, order) in ORDERS.iter().enumerate() {
        let eul = k + 1;
        for _ in 0..25 {
            let e = angles(&mut points, eul);
            let de = points.vec3(-1.0, 1.0);
            let rb = rb_with(&[("eul", &[eul as f64]), ("eui", &e)]);
            let x = initial_state(&rb);
            let quat = &x[port(META.states, "quat")];
            let length = quat.iter().map(|v| v * v).sum::<f64>().sqrt();
            assert!((length - 1.0).abs() < 1e-15, "eul {eul}: |q| = {length}");
            let w = body_rates(*order, e, de);
            let at = At {
                x,
                u: META.input_defaults.to_vec(),
            }
            .state("omega", &w);
            let y = at.outputs(&rb);
            let tnb = sequence_tnb(*order, e);
            let what = format!("eul {eul}, angles {e:?}");
            assert_close(
                output(&y, "tnb"),
                &flat(&tnb),
                1e-12,
                1.0,
                &format!("{what}: TNB"),
            );
            assert_close(
                output(&y, "tbn"),
                &flat(&transpose(&tnb)),
                1e-12,
                1.0,
                &format!("{what}: TBN"),
            );
            assert_close(output(&y, "ea"), &e, 1e-12, 1.0, &format!("{what}: EA"));
            assert_close(output(&y, "dea"), &de, 1e-12, 1.0, &format!("{what}: DEA"));
        }
    }
}

#[test]
fn at_a_gimbal_lock_the_whole_rotation_is_in_the_first_angle() {
    // Expected (RB's convention where only a + c or a - c is defined, exactly at the
    // lock): c = 0 and c' = 0, the rotation and its rate in a.
    // (1) The aligned start of every symmetric order 7-12: EA = 0, and a body rate
    // about the first axis is all a': DEA = (w_first, 0, 0).
    for (k, order) in ORDERS.iter().enumerate().skip(6) {
        let eul = (k + 1) as f64;
        let rb = rb_with(&[("eul", &[eul])]);
        let w = scale(0.3, unit(order[0]));
        let y = At::new().state("omega", &w).outputs(&rb);
        assert_close(
            output(&y, "ea"),
            &[0.0; 3],
            0.0,
            1e-300,
            &format!("eul {eul}: EA"),
        );
        assert_close(
            output(&y, "dea"),
            &[0.3, 0.0, 0.0],
            0.0,
            1e-300,
            &format!("eul {eul}: DEA"),
        );
    }
    // (2) Yaw-roll-yaw (11) after a pure yaw of 0.7 + 0.4 rad: EA = (1.1, 0, 0), the
    // yaw rate r all in a'.
    let rb = rb_with(&[("eul", &[11.0]), ("eui", &[0.7, 0.0, 0.4])]);
    let at = At {
        x: initial_state(&rb),
        u: META.input_defaults.to_vec(),
    }
    .state("omega", &[0.0, 0.0, 0.2]);
    let y = at.outputs(&rb);
    assert_close(output(&y, "ea"), &[1.1, 0.0, 0.0], 1e-15, 1.0, "eul 11: EA");
    assert_close(
        output(&y, "dea"),
        &[0.2, 0.0, 0.0],
        1e-15,
        1.0,
        "eul 11: DEA",
    );
    // (3) Roll-pitch-yaw (1) at pitch +90 deg exactly: q = (1, 1, 1, 1)/2 is the turn
    // of 120 deg about (1, 1, 1), TBN = [[0, 0, 1], [1, 0, 0], [0, 1, 0]] = Rx(90)
    // Ry(90): EA = (pi/2, pi/2, 0). There w = a' (0, 0, 1) + b' (0, 1, 0) + c' (0, 0,
    // 1) (body_rates at b = 90 deg, c = 0), so w = (0, 0.2, 0.3) is a' = 0.3, b' = 0.2.
    let rb = rb_with(&[("eul", &[1.0])]);
    let at = At::new()
        .state("quat", &[0.5, 0.5, 0.5, 0.5])
        .state("omega", &[0.0, 0.2, 0.3]);
    let y = at.outputs(&rb);
    assert_close(
        output(&y, "ea"),
        &[PI / 2.0, PI / 2.0, 0.0],
        1e-15,
        1.0,
        "eul 1: EA",
    );
    assert_close(
        output(&y, "dea"),
        &[0.3, 0.2, 0.0],
        1e-15,
        1.0,
        "eul 1: DEA",
    );
    let wertz = body_rates([0, 1, 2], [PI / 2.0, PI / 2.0, 0.0], [0.3, 0.2, 0.0]);
    assert_close(
        &wertz,
        &[0.0, 0.2, 0.3],
        1e-15,
        1.0,
        "Wertz's relation at the lock",
    );
    // (4) The Jacobian stays finite there (EA is not differentiable at a lock, so
    // there is nothing to compare with; the lock's branch holds h without its
    // infinite derivative): the aligned start of all twelve orders, and the lock of (3).
    for eul in 1..=12 {
        let rb = rb_with(&[("eul", &[eul as f64])]);
        for at in [At::new(), At::new().state("quat", &[0.5, 0.5, 0.5, 0.5])] {
            for (b, block) in jacobian_values(&rb, 0.0, &at.x, &[], &at.u)
                .iter()
                .enumerate()
            {
                let pats = [META.dfdx, META.dfdu, META.dydx, META.dydu];
                let bad: Vec<_> = block
                    .iter()
                    .zip(pats[b])
                    .filter(|(v, _)| !v.is_finite())
                    .map(|(v, p)| (*p, *v))
                    .collect();
                assert!(bad.is_empty(), "eul {eul} block {b}: {bad:?}");
            }
        }
    }
}

#[test]
fn eul_outside_1_to_12_is_refused() {
    // Expected: the data sheet's table has twelve orders; 0, 13 and 6.5 are refused
    // naming the parameter and the range, and leave the parameter as it was; a
    // negative stabilisation gain is refused too.
    let mut rb = RigidBody::default();
    for bad in [13.0, 0.0, 6.5] {
        let error = rb.set_parameter("eul", &[bad]).unwrap_err().to_string();
        assert!(
            error.contains("`eul`") && error.contains("1..=12"),
            "{error}"
        );
    }
    assert_eq!(rb.eul, 6);
    let error = rb.set_parameter("kq", &[-1.0]).unwrap_err().to_string();
    assert!(error.contains("`kq`") && error.contains(">= 0"), "{error}");
}

// ---------------------------------------------------------------------------------
// Translation.

#[test]
fn a_constant_force_without_rotation_gives_vel_f_t_over_m_plus_g_t() {
    // Expected: with w = 0 and the body aligned, TBN = I for ever and dVEL/dt = F/m +
    // g is constant, so VEL = VEL0 + (F/m + g) t and UVW = VEL, to 1e-12 relative
    // (any integrator is exact on a line; the check is RB's equations).
    let f = [2.0e5, -1.0e5, 5.0e4];
    let m = 288460.0;
    let v0 = [235.92, 0.0, 0.0];
    let mut model = body(&[("fb", &f)], &[]);
    let run = model
        .simulate(&dopri(20.0, 1.0, 1e-10), &["rb.vel", "rb.uvw", "rb.q"])
        .unwrap();
    for (k, &t) in run.history.time.iter().enumerate() {
        let expected: Vec<f64> = (0..3)
            .map(|i| v0[i] + (f[i] / m + [0.0, 0.0, 9.8][i]) * t)
            .collect();
        let what = format!("t = {t}");
        assert_close(&row_values(&run, "rb.vel", k), &expected, 1e-12, 1.0, &what);
        assert_close(&row_values(&run, "rb.uvw", k), &expected, 1e-12, 1.0, &what);
        assert_close(
            &row_values(&run, "rb.q", k),
            &[1.0, 0.0, 0.0, 0.0],
            0.0,
            1.0,
            &what,
        );
    }
}

component! {
    /// Mass `m0 + rate t` and its rate (test driver).
    pub struct MassFlow {
        parameters { m0: f64 [kg] = 288460.0, rate: f64 [kg/s] = -1000.0, }
        outputs { mas: f64 [kg], dm: f64 [kg/s], }
        equations { mas = m0 + rate * t; dm = rate; }
    }
}

ae::model! {
    /// RB burning mass.
    pub struct Burning { flow: MassFlow, rb: RigidBody }
    connect { flow => rb; }
}

#[test]
fn a_body_losing_mass_follows_the_data_sheets_translation_equation() {
    // Expected: the data sheet's dv/dt = F/m - (v/m) dm/dt with gravity, without
    // rotation: d(m v)/dt = F + m g, so with m = m0 + mdot t, m v = m0 v0 + F t + g (m0
    // t + mdot t^2/2). 1000 kg/s for 100 s (288460 -> 188460 kg); DOPRI5 at 1e-12;
    // 1e-10 relative.
    let f = [2.0e5, -1.0e5, 5.0e4];
    let (m0, mdot) = (288460.0, -1000.0);
    let v0 = [235.92, 0.0, 0.0];
    let mut model = Burning::default().build().unwrap();
    model.set_input("rb.fb", &f).unwrap();
    let run = model
        .simulate(&dopri(100.0, 5.0, 1e-12), &["rb.vel"])
        .unwrap();
    for (k, &t) in run.history.time.iter().enumerate() {
        let m = m0 + mdot * t;
        let g = [0.0, 0.0, 9.8];
        let expected: Vec<f64> = (0..3)
            .map(|i| (m0 * v0[i] + f[i] * t + g[i] * (m0 * t + 0.5 * mdot * t * t)) / m)
            .collect();
        assert_close(
            &row_values(&run, "rb.vel", k),
            &expected,
            1e-10,
            1.0,
            &format!("t = {t}"),
        );
    }
    assert_eq!(run.history.time.last(), Some(&100.0));
}

// ---------------------------------------------------------------------------------
// Rotating parts.

#[test]
fn a_constant_rotor_momentum_makes_the_body_rates_precess() {
    // Expected: for a body of isotropic inertia J (1e6 kg m^2) and constant HR with no
    // moment, J dw/dt = -w x (J w + HR) = HR x w, so w turns about HR at the rate
    // |HR|/J: with HR = (2e5, 0, 0), w(t) = (wx0, wy0 cos(0.2 t) - wz0 sin(0.2 t), wy0
    // sin(0.2 t) + wz0 cos(0.2 t)). 100 s (3.2 turns); DOPRI5 at 1e-12; 1e-9 of |w0|.
    let j = 1e6;
    let hr = [2e5, 0.0, 0.0];
    let w0 = [0.05, 0.1, -0.03];
    let inertia = [
        ("ixx", &[j][..]),
        ("iyy", &[j]),
        ("izz", &[j]),
        ("ixz", &[0.0]),
        ("hr", &hr),
    ];
    let mut model = body(&inertia, &[("omega", &w0)]);
    let run = model
        .simulate(&dopri(100.0, 2.0, 1e-12), &["rb.pqr"])
        .unwrap();
    let rate = 2e5 / j;
    for (k, &t) in run.history.time.iter().enumerate() {
        let (s, c) = (rate * t).sin_cos();
        let expected = [w0[0], w0[1] * c - w0[2] * s, w0[1] * s + w0[2] * c];
        let w = vec3(&row_values(&run, "rb.pqr", k));
        assert!(
            norm(sub(w, expected)) < 1e-9 * norm(w0),
            "t = {t}: {w:?} vs {expected:?}"
        );
    }
}

#[test]
fn a_rotor_spinning_up_alone_gives_i_dw_dt_minus_dhr() {
    // Expected: at rest (w = 0, HR = 0) the data sheet's equation leaves I dw/dt =
    // -DHR: the body reacts to the rotor's spin-up. B1's inertia with its product.
    let rb = RigidBody::default();
    let dhr = [120.0, -250.0, 330.0];
    let y = At::new()
        .state("omega", &[0.0; 3])
        .input("dhr", &dhr)
        .outputs(&rb);
    let inertia = tensor(2.4805e7, 4.4867e7, 6.7368e7, 0.0, -2.1146e6, 0.0);
    let i_wd = mat_vec(&inertia, vec3(output(&y, "wd")));
    assert_close(&i_wd, &dhr.map(|v| -v), 1e-13, 1.0, "I WD");
}

// ---------------------------------------------------------------------------------
// CG offset: moment and inertia transfer.

#[test]
fn an_offset_cg_transfers_moment_and_inertia_as_appendix_b_does() {
    // Expected, by hand: FB = (1000, 200, -3000) N, MB = (10, 20, 30) N m, CG = (1.0,
    // 0.5, -0.2) m, MAS = 1000 kg; moments and products about the body origin 5000,
    // 8000, 9000 and IXY 100, IXZ -300, IYZ 50 kg m^2. CG x F = (0.5 (-3000) - (-0.2)
    // 200, (-0.2) 1000 - 1.0 (-3000), 1.0 200 - 0.5 1000) = (-1460, 2800, -300), so
    // Mcg = MB - CG x F = (1470, -2780, 330). Appendix B: Ixxcg = 5000 - 1000 (0.25 +
    // 0.04) = 4710, Iyycg = 8000 - 1000 (1 + 0.04) = 6960, Izzcg = 9000 - 1000 (1 +
    // 0.25) = 7750, Ixycg = 100 - 1000 (0.5) = -400, Ixzcg = -300 - 1000 (-0.2) = -100,
    // Iyzcg = 50 - 1000 (-0.1) = 150. At rest (no w x H, no rates) I_cg WD = Mcg.
    let rb = RigidBody::default();
    let at = At::new()
        .state("omega", &[0.0; 3])
        .input("fb", &[1000.0, 200.0, -3000.0])
        .input("mb", &[10.0, 20.0, 30.0])
        .input("cg", &[1.0, 0.5, -0.2])
        .input("mas", &[1000.0])
        .input("ixx", &[5000.0])
        .input("iyy", &[8000.0])
        .input("izz", &[9000.0])
        .input("ixy", &[100.0])
        .input("ixz", &[-300.0])
        .input("iyz", &[50.0]);
    let y = at.outputs(&rb);
    let by_hand = [
        [4710.0, 400.0, 100.0],
        [400.0, 6960.0, -150.0],
        [100.0, -150.0, 7750.0],
    ];
    let moment = mat_vec(&by_hand, vec3(output(&y, "wd")));
    assert_close(&moment, &[1470.0, -2780.0, 330.0], 1e-13, 1.0, "I_cg WD");
    // The same tensor from this file's appendix B transfer.
    let transfer = tensor_at_cg(
        [5000.0, 8000.0, 9000.0, 100.0, -300.0, 50.0],
        1000.0,
        [1.0, 0.5, -0.2],
    );
    assert_close(&flat(&transfer), &flat(&by_hand), 1e-15, 1.0, "transfer");
}

/// A random point with every input non-zero: 747-like mass and inertia, a CG off the
/// origin and moving, mass and inertia changing, a rotor, forces and moments.
fn random_point(points: &mut Points) -> At {
    let quat = points.attitude();
    At::new()
        .state(
            "quat",
            &quat.map(|v| v * (1.0 + 0.003 * points.range(-1.0, 1.0))),
        )
        .state("omega", &points.vec3(-0.5, 0.5))
        .state("vcg", &add([235.0, 0.0, 0.0], points.vec3(-30.0, 30.0)))
        .input("fb", &points.vec3(-3e5, 3e5))
        .input("mb", &points.vec3(-3e6, 3e6))
        .input("g", &add([0.0, 0.0, 9.8], points.vec3(-0.5, 0.5)))
        .input("cg", &points.vec3(-1.0, 1.0))
        .input("dcg", &points.vec3(-0.05, 0.05))
        .input("mas", &[points.range(2e5, 3e5)])
        .input("dm", &[points.range(-80.0, -10.0)])
        .input("ixx", &[points.range(2e7, 3e7)])
        .input("iyy", &[points.range(4e7, 5e7)])
        .input("izz", &[points.range(6e7, 7e7)])
        .input("ixy", &[points.range(-1e6, 1e6)])
        .input("ixz", &[points.range(-3e6, 3e6)])
        .input("iyz", &[points.range(-1e6, 1e6)])
        .input("dxx", &[points.range(-2e4, 2e4)])
        .input("dyy", &[points.range(-2e4, 2e4)])
        .input("dzz", &[points.range(-2e4, 2e4)])
        .input("dxy", &[points.range(-2e3, 2e3)])
        .input("dxz", &[points.range(-2e3, 2e3)])
        .input("dyz", &[points.range(-2e3, 2e3)])
        .input("hr", &points.vec3(-2e5, 2e5))
        .input("dhr", &points.vec3(-2e4, 2e4))
}

#[test]
fn outputs_follow_the_data_sheets_relations_at_random_states() {
    // Expected, at seeded states with every input non-zero (the data sheet's output
    // table and translation equations, TBN = B1's R(q)): FMB = FB/MAS; ACC = TBN (FB -
    // DM TNB VCG)/MAS + G = dVCG/dt; ABC = TNB ACC; VEL = VCG - TBN (DCG + w x CG); UVW
    // = TNB VEL; TNB = TBN^T; Q, PQR the states; WD = dw/dt, and I_cg WD = Mcg - dI/dt
    // w - DHR - w x (I_cg w + HR) with appendix B's transfer and its time derivative
    // (written here by the product rule). 1e-12 relative.
    let mut points = Points::new(3);
    for eul in 1..=12 {
        let rb = rb_with(&[("eul", &[eul as f64])]);
        let at = random_point(&mut points);
        let (y, dx) = (at.outputs(&rb), at.derivatives(&rb));
        let u = |name: &str| at.get_u(name).to_vec();
        let (mas, dm) = (u("mas")[0], u("dm")[0]);
        let (fb, cg, dcg) = (vec3(&u("fb")), vec3(&u("cg")), vec3(&u("dcg")));
        let quat = at.get_x("quat");
        let (w, vcg) = (vec3(at.get_x("omega")), vec3(at.get_x("vcg")));
        let tbn = b1_rotation([quat[0], quat[1], quat[2], quat[3]]);
        let tnb = transpose(&tbn);
        let acc = add(
            scale(
                1.0 / mas,
                mat_vec(&tbn, sub(fb, scale(dm, mat_vec(&tnb, vcg)))),
            ),
            vec3(&u("g")),
        );
        let vel = sub(vcg, mat_vec(&tbn, add(dcg, cross(w, cg))));
        let what = format!("eul {eul}");
        assert_close(output(&y, "fmb"), &scale(1.0 / mas, fb), 1e-15, 1e-3, &what);
        assert_close(output(&y, "acc"), &acc, 1e-12, 1.0, &format!("{what}: ACC"));
        assert_close(
            derivative(&dx, "vcg"),
            &acc,
            1e-12,
            1.0,
            &format!("{what}: dVCG"),
        );
        assert_close(
            output(&y, "abc"),
            &mat_vec(&tnb, acc),
            1e-12,
            1.0,
            &format!("{what}: ABC"),
        );
        assert_close(output(&y, "vel"), &vel, 1e-12, 1.0, &format!("{what}: VEL"));
        assert_close(
            output(&y, "uvw"),
            &mat_vec(&tnb, vel),
            1e-12,
            1.0,
            &format!("{what}: UVW"),
        );
        assert_close(
            output(&y, "tbn"),
            &flat(&tbn),
            1e-15,
            1.0,
            &format!("{what}: TBN"),
        );
        assert_close(
            output(&y, "tnb"),
            &flat(&tnb),
            1e-15,
            1.0,
            &format!("{what}: TNB"),
        );
        assert_close(output(&y, "q"), quat, 0.0, 1.0, &format!("{what}: Q"));
        assert_close(output(&y, "pqr"), &w, 0.0, 1.0, &format!("{what}: PQR"));
        assert_close(
            output(&y, "wd"),
            derivative(&dx, "omega"),
            0.0,
            1.0,
            &format!("{what}: WD"),
        );

        let ib = ["ixx", "iyy", "izz", "ixy", "ixz", "iyz"].map(|n| u(n)[0]);
        let db = ["dxx", "dyy", "dzz", "dxy", "dxz", "dyz"].map(|n| u(n)[0]);
        let inertia = tensor_at_cg(ib, mas, cg);
        // d/dt of the transfer: each element's product rule.
        let [x, yy, z] = cg;
        let [dx_, dy_, dz_] = dcg;
        let rate = tensor(
            db[0] - dm * (yy * yy + z * z) - 2.0 * mas * (yy * dy_ + z * dz_),
            db[1] - dm * (x * x + z * z) - 2.0 * mas * (x * dx_ + z * dz_),
            db[2] - dm * (x * x + yy * yy) - 2.0 * mas * (x * dx_ + yy * dy_),
            db[3] - dm * x * yy - mas * (dx_ * yy + x * dy_),
            db[4] - dm * x * z - mas * (dx_ * z + x * dz_),
            db[5] - dm * yy * z - mas * (dy_ * z + yy * dz_),
        );
        let hr = vec3(&u("hr"));
        let moment_cg = sub(vec3(&u("mb")), cross(cg, fb));
        let rhs = sub(
            sub(sub(moment_cg, mat_vec(&rate, w)), vec3(&u("dhr"))),
            cross(w, add(mat_vec(&inertia, w), hr)),
        );
        let i_wd = mat_vec(&inertia, vec3(output(&y, "wd")));
        assert_close(&i_wd, &rhs, 1e-11, norm(rhs), &format!("{what}: I WD"));
    }
}

// ---------------------------------------------------------------------------------
// Jacobian.

#[test]
fn the_jacobian_matches_central_differences_for_every_sequence() {
    // Expected: the generated blocks df/dx, df/du, dy/dx, dy/du equal central
    // differences (check::component_jacobian, 1e-6 relative to max(1, |J|)) at seeded
    // random states with every variable-mass input non-zero, for EUL = 1..12, and at
    // the defaults (the aligned start, B1's initial state).
    let mut points = Points::new(4);
    for eul in 1..=12 {
        let rb = rb_with(&[("eul", &[eul as f64])]);
        for _ in 0..4 {
            let at = random_point(&mut points);
            let check = component_jacobian(&rb, 0.0, &at.x, &[], &at.u);
            assert!(check.max_error < 1e-6, "eul {eul}: {}", check.worst);
            assert!(check.entries > 500, "eul {eul}: {} entries", check.entries);
        }
    }
    let rb = RigidBody::default();
    let at = At::new();
    let check = component_jacobian(&rb, 0.0, &at.x, &[], &at.u);
    assert!(check.max_error < 1e-6, "defaults: {}", check.worst);
}

// ---------------------------------------------------------------------------------
// A model.

#[test]
fn a_constant_roll_rate_turns_only_the_roll_angle() {
    // Expected: yaw-pitch-roll (EUL = 6) from EUI = (0.5, 0.2, 0.1) rad with a body
    // rate p = 0.15 rad/s about x, a principal axis (IXZ = 0): Euler's equations keep w
    // = (p, 0, 0), so TBN(t) = Rz(0.5) Ry(0.2) Rx(0.1 + p t): EA = (0.5, 0.2, 0.1 + p t)
    // and DEA = (0, 0, p), over 20 s (roll 0.1 -> 3.1 rad). Gear at rtol = atol =
    // 1e-10; 1e-8. The initial quaternion is set through the model's set_parameter.
    let p = 0.15;
    let mut model = body(&[("ixz", &[0.0])], &[]);
    model.set_parameter("rb", "eui", &[0.5, 0.2, 0.1]).unwrap();
    model.set_initial("rb.omega", &[p, 0.0, 0.0]).unwrap();
    let options = SimOptions {
        t_stop: 20.0,
        dt_out: 0.5,
        method: Method::Gear,
        rtol: 1e-10,
        atol: 1e-10,
        ..SimOptions::default()
    };
    let run = model.simulate(&options, &["rb.ea", "rb.dea"]).unwrap();
    assert_eq!(run.history.len(), 41);
    for (k, &t) in run.history.time.iter().enumerate() {
        let what = format!("t = {t}");
        let ea = row_values(&run, "rb.ea", k);
        assert_close(&ea, &[0.5, 0.2, 0.1 + p * t], 1e-8, 1.0, &what);
        assert_close(
            &row_values(&run, "rb.dea", k),
            &[0.0, 0.0, p],
            1e-8,
            1.0,
            &what,
        );
    }
}

#[test]
fn a_mass_or_an_inertia_that_is_not_positive_stops_the_run() {
    // Expected: RB's requirement (mass > 0, inertia about the CG positive definite)
    // stops the run at its start, naming RB; with the CG 20 m off the origin of a
    // body whose IXX is 2.4805e7 kg m^2, Ixxcg = 2.4805e7 - 288460 (20^2) < 0.
    let options = SimOptions {
        t_stop: 1.0,
        ..SimOptions::default()
    };
    for (name, value) in [("mas", &[0.0][..]), ("cg", &[0.0, 20.0, 0.0])] {
        let mut model = body(&[(name, value)], &[]);
        let error = model.simulate(&options, &["rb.q"]).unwrap_err().to_string();
        assert!(
            error.starts_with(
                "rb at t = 0 s: the mass and the inertia about the CG must be positive"
            ),
            "{name}: {error}"
        );
    }
}
