//! EA (`ae::components::Earth`) against closed forms written here independently of the
//! component:
//!
//! - the frames of the data sheet and appendix B, built from their definitions: the
//!   Earth-centred axes (x out of the north pole, y towards 90 deg E, z towards 180
//!   deg), the local north, east and down unit vectors as the derivatives of the
//!   position on the sphere, the nonrotating frame as north and east turned through
//!   the initial heading (RB's data sheet);
//! - gravity: flat (RB's data sheet's 9.8 m/s^2, down), inverse square (Bate, Mueller
//!   & White eq. 1.3-5) and the gradient of the zonal potential `U = mu/r (1 - sum J_n
//!   (R/r)^n P_n(sin phi))` with the Legendre polynomials from Bonnet's recurrence
//!   (Vallado, 4th ed., sec. 8.6.1, where the component uses the expanded brackets);
//! - straight-line motion in the inertial frame, whose latitude, longitude and radius
//!   are `atan`s and `hypot`s of the distance flown;
//! - WGS-84 geodetic to Cartesian coordinates (NIMA TR8350.2 eq. 4-14);
//! - central differences (`check::component_jacobian`) for the Jacobian.

use ae::components::{Earth, Units};
use ae::runtime::check::{component_jacobian, jacobian_values};
use ae::runtime::{Component, Method, ParameterError, SimOptions};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

const META: ae::runtime::ComponentMeta = Earth::META;
const DEG: f64 = std::f64::consts::PI / 180.0;

/// UN's SI constants (Bate, Mueller & White): gravitational parameter, Earth radius,
/// Earth rate.
const KG: f64 = 3.986012e14;
const R0: f64 = 6378145.0;
const WE: f64 = 7.292115856e-5;

/// WGS-84 (NIMA TR8350.2): semi-major axis, flattening, GM, J2 (from the original
/// defining C20 = -484.16685e-6), Earth rate.
const A84: f64 = 6378137.0;
const F84: f64 = 1.0 / 298.257223563;
const GM84: f64 = 3.986004418e14;
const J2_84: f64 = 1.08262998905e-3;
const WE84: f64 = 7.292115e-5;

/// EGM-96 zonals, `J_n = -sqrt(2n + 1) C_n0` of the normalised coefficients
/// C20 = -0.484165371736e-3, C30 = 0.957254173792e-6, C40 = 0.539873863789e-6
/// (Lemoine et al., NASA/TP-1998-206861).
fn egm96_j() -> [f64; 3] {
    [
        5f64.sqrt() * 0.484165371736e-3,
        -(7f64.sqrt()) * 0.957254173792e-6,
        -3.0 * 0.539873863789e-6,
    ]
}

/// One unit in the last place of a coordinate of the size of the Earth's radius
/// (2^-30 m for 4.2e6 to 8.4e6 m): the floor of any double-precision altitude.
const ULP_R: f64 = 9.313225746154785e-10;

fn offset(ports: &[ae::runtime::Port], name: &str) -> usize {
    ports
        .iter()
        .find(|p| p.name == name)
        .unwrap_or_else(|| panic!("EA has no port `{name}`"))
        .offset
}

type V3 = [f64; 3];

fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn scale(k: f64, a: V3) -> V3 {
    [k * a[0], k * a[1], k * a[2]]
}
fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}

/// The local unit vectors at latitude `la`, longitude `lo` in Earth-centred axes:
/// up (the position's direction), north (d up/d la) and east (d up/d lo / cos la).
fn local(la: f64, lo: f64) -> (V3, V3, V3) {
    let up = [la.sin(), la.cos() * lo.sin(), -la.cos() * lo.cos()];
    let north = [la.cos(), -la.sin() * lo.sin(), la.sin() * lo.cos()];
    let east = [0.0, lo.cos(), lo.sin()];
    (up, north, east)
}

/// The nonrotating axes (x, y, z) in Earth-centred components: north and east turned
/// through the heading `hd` about the local vertical, z down.
fn nonrotating(la: f64, lo: f64, hd: f64) -> [V3; 3] {
    let (up, north, east) = local(la, lo);
    [
        add(scale(hd.cos(), north), scale(hd.sin(), east)),
        add(scale(-hd.sin(), north), scale(hd.cos(), east)),
        scale(-1.0, up),
    ]
}

/// A vector's nonrotating components from its Earth-centred ones, and back.
fn to_nr(axes: &[V3; 3], v: V3) -> V3 {
    [dot(axes[0], v), dot(axes[1], v), dot(axes[2], v)]
}
fn from_nr(axes: &[V3; 3], v: V3) -> V3 {
    add(
        add(scale(v[0], axes[0]), scale(v[1], axes[1])),
        scale(v[2], axes[2]),
    )
}

/// WGS-84 geodetic latitude and height to Earth-centred coordinates (TR8350.2 eq.
/// 4-14, with this frame's axes: x polar, the meridian of 0 deg along -z).
fn wgs84_point(la: f64, lo: f64, h: f64) -> V3 {
    let e2 = F84 * (2.0 - F84);
    let n = A84 / (1.0 - e2 * la.sin().powi(2)).sqrt();
    [
        (n * (1.0 - e2) + h) * la.sin(),
        (n + h) * la.cos() * lo.sin(),
        -(n + h) * la.cos() * lo.cos(),
    ]
}

/// An EA with its five parameters: `mode`, then `hdi`, `loi`, `lai` (deg), `ali`.
fn earth(mode: i64, hdi: f64, loi: f64, lai: f64, ali: f64) -> Earth {
    let mut ea = Earth::default();
    ea.set_parameter("mode", &[mode as f64]).unwrap();
    for (name, value) in [("hdi", hdi), ("loi", loi), ("lai", lai), ("ali", ali)] {
        ea.set_parameter(name, &[value]).unwrap();
    }
    ea
}

/// EA's inputs: the defaults (UN's SI constants) and the velocity `vel`.
fn inputs(vel: V3) -> Vec<f64> {
    let mut u = META.input_defaults.to_vec();
    let k = offset(META.inputs, "vel");
    u[k..k + 3].copy_from_slice(&vel);
    u
}

/// EA's outputs at time `t`, position state `pos`, velocity `vel`.
struct Out(Vec<f64>);

impl Out {
    fn at(ea: &Earth, t: f64, pos: V3, vel: V3) -> Out {
        let mut y = vec![0.0; META.ny()];
        ea.outputs(t, &pos, &[], &inputs(vel), &mut y);
        Out(y)
    }
    fn get(&self, name: &str) -> f64 {
        self.0[offset(META.outputs, name)]
    }
    fn g(&self) -> V3 {
        let k = offset(META.outputs, "g");
        [self.0[k], self.0[k + 1], self.0[k + 2]]
    }
}

/// The angle `a` brought into (-pi, pi].
fn wrap(a: f64) -> f64 {
    let w = a.rem_euclid(2.0 * std::f64::consts::PI);
    if w > std::f64::consts::PI {
        w - 2.0 * std::f64::consts::PI
    } else {
        w
    }
}

/// Legendre polynomials P_0..P_4 and their derivatives at `s` (Bonnet's recurrence
/// `(n + 1) P_(n+1) = (2n + 1) s P_n - n P_(n-1)`, `P_n' = n (P_(n-1) - s P_n)/(1 - s^2)`
/// written as the recurrence `P_(n+1)' = P_(n-1)' + (2n + 1) P_n`).
fn legendre(s: f64) -> ([f64; 5], [f64; 5]) {
    let (mut p, mut dp) = ([0.0; 5], [0.0; 5]);
    p[0] = 1.0;
    p[1] = s;
    dp[1] = 1.0;
    for n in 1..4 {
        let nf = n as f64;
        p[n + 1] = ((2.0 * nf + 1.0) * s * p[n] - nf * p[n - 1]) / (nf + 1.0);
        dp[n + 1] = dp[n - 1] + (2.0 * nf + 1.0) * p[n];
    }
    (p, dp)
}

/// Gravity of the zonal potential `U = mu/r (1 - sum_n J_n (R/r)^n P_n(s))`, `s` =
/// r_x/r, as `dU/dr r_hat + (1/r) dU/ds (x_hat - s r_hat)`; `j` = [J2, J3, J4].
fn zonal_gravity(mu: f64, re: f64, j: [f64; 3], r: V3) -> V3 {
    let d = norm(r);
    let s = r[0] / d;
    let (p, dp) = legendre(s);
    let (mut radial, mut tangential) = (1.0, 0.0);
    for n in 2..=4 {
        let k = j[n - 2] * (re / d).powi(n as i32);
        radial -= k * (n as f64 + 1.0) * p[n];
        tangential -= k * dp[n];
    }
    // dU/dr = -mu/r^2 radial, dU/ds = mu/r tangential.
    let r_hat = scale(1.0 / d, r);
    let along = add([1.0, 0.0, 0.0], scale(-s, r_hat));
    add(
        scale(-mu / (d * d) * radial, r_hat),
        scale(mu / (d * d) * tangential, along),
    )
}

/// Relative error of two vectors, against the size of the expected one.
fn relative(got: V3, expected: V3) -> f64 {
    norm(add(got, scale(-1.0, expected))) / norm(expected)
}

/// A random EA configuration: initial point, heading and altitude, position state
/// (within 300 km of the initial point) and velocity.
struct Case {
    hdi: f64,
    loi: f64,
    lai: f64,
    ali: f64,
    pos: V3,
    vel: V3,
}

impl Case {
    fn random(rng: &mut StdRng) -> Case {
        let mut v3 = |k: f64| std::array::from_fn(|_| rng.random_range(-k..k));
        let (pos, vel) = (v3(3.0e5), v3(300.0));
        Case {
            hdi: rng.random_range(-180.0..180.0),
            loi: rng.random_range(-180.0..180.0),
            lai: rng.random_range(-85.0..85.0),
            ali: rng.random_range(-500.0..1.0e6),
            pos,
            vel,
        }
    }
    fn earth(&self, mode: i64) -> Earth {
        earth(mode, self.hdi, self.loi, self.lai, self.ali)
    }
    /// The nonrotating axes and the Earth-centred position of the body.
    fn geometry(&self, wgs: bool) -> ([V3; 3], V3) {
        let (la, lo) = (self.lai * DEG, self.loi * DEG);
        let axes = nonrotating(la, lo, self.hdi * DEG);
        let origin = if wgs {
            wgs84_point(la, lo, self.ali)
        } else {
            scale(R0 + self.ali, local(la, lo).0)
        };
        (axes, add(origin, self.pos))
    }
}

#[test]
fn gravity_of_every_model_against_its_closed_form() {
    let mut rng = StdRng::seed_from_u64(0xEA01);
    let mut worst = [0.0f64; 4];
    for _ in 0..200 {
        let case = Case::random(&mut rng);
        for mode in 0..=3 {
            let (axes, r) = case.geometry(mode == 3);
            let expected = match mode {
                // Flat: RB's data sheet's 9.8 m/s^2, down the initial vertical.
                0 => [0.0, 0.0, 9.8],
                // Inverse square, -mu r/|r|^3.
                1 => to_nr(&axes, scale(-KG / norm(r).powi(3), r)),
                // EGM-96 J2, J3, J4 with UN's mu and radius.
                2 => to_nr(&axes, zonal_gravity(KG, R0, egm96_j(), r)),
                // WGS-84 J2 alone.
                _ => to_nr(&axes, zonal_gravity(GM84, A84, [J2_84, 0.0, 0.0], r)),
            };
            let got = Out::at(&case.earth(mode), 0.0, case.pos, case.vel).g();
            let error = relative(got, expected);
            assert!(
                error < 1e-12,
                "mode {mode}: g = {got:?}, closed form {expected:?} ({error:e})"
            );
            worst[mode as usize] = worst[mode as usize].max(error);
        }
    }
    eprintln!("gravity, worst relative error by mode: {worst:?}");
    // The zonal terms are there: J2 moves g by about 1e-3 of its size (so the
    // comparison above resolves it a billion times over), J3 and J4 by about 1e-6.
    let case = Case::random(&mut rng);
    let (axes, r) = case.geometry(false);
    let [j2, j3, j4] = egm96_j();
    let full = to_nr(&axes, zonal_gravity(KG, R0, [j2, j3, j4], r));
    let spherical = to_nr(&axes, scale(-KG / norm(r).powi(3), r));
    let j2_only = to_nr(&axes, zonal_gravity(KG, R0, [j2, 0.0, 0.0], r));
    assert!(relative(spherical, full) > 1e-5 && relative(spherical, full) < 3e-3);
    assert!(relative(j2_only, full) > 1e-9 && relative(j2_only, full) < 1e-5);
}

#[test]
fn gravity_values_at_known_points() {
    // Inverse square at the equator on the surface: mu/R0^2 = 3.986012e14/6378145^2
    // = 9.798280 m/s^2, down. At the initial point the NR z axis is the local down.
    let g = Out::at(&earth(1, 0.0, 0.0, 0.0, 0.0), 0.0, [0.0; 3], [0.0; 3]).g();
    assert!((g[2] - 9.798279537368657).abs() < 1e-12 && g[0] == 0.0 && g[1].abs() < 1e-15);
    // The zonal field on the surface (r = R0) at the equator (s = 0) and the pole (s =
    // 1), from the potential's radial factor 1 - sum_n J_n (n + 1) P_n(s), with P_2(0)
    // = -1/2, P_3(0) = 0, P_4(0) = 3/8 and P_n(1) = 1: down mu/R0^2 (1 + 3/2 J2 - 15/8
    // J4) and mu/R0^2 (1 - 3 J2 - 4 J3 - 5 J4); and at the equator J3 pulls along the
    // polar axis (north) by mu/R0^2 (-J3 P_3'(0)) = 3/2 J3 mu/R0^2.
    let surface = KG / (R0 * R0);
    let [j2, j3, j4] = egm96_j();
    let g = Out::at(&earth(2, 0.0, 0.0, 0.0, 0.0), 0.0, [0.0; 3], [0.0; 3]).g();
    let equator = surface * (1.0 + 1.5 * j2 - 15.0 / 8.0 * j4);
    assert!(
        ((g[2] - equator) / equator).abs() < 1e-14,
        "{} vs {equator}",
        g[2]
    );
    assert!(
        (g[0] - 1.5 * j3 * surface).abs() < 1e-14 * surface,
        "{}",
        g[0]
    );
    let g = Out::at(&earth(2, 0.0, 0.0, 90.0, 0.0), 0.0, [0.0; 3], [0.0; 3]).g();
    let pole = surface * (1.0 - 3.0 * j2 - 4.0 * j3 - 5.0 * j4);
    assert!(((g[2] - pole) / pole).abs() < 1e-14, "{} vs {pole}", g[2]);
}

#[test]
fn initial_point_is_reproduced_at_t_0_in_every_mode() {
    // At t = 0 (pos = 0) the outputs are the initial latitude, longitudes, altitude,
    // and the heading of a velocity along NR x is the initial heading: to 1e-12 rad,
    // and the altitude to 4 ulp of the radius.
    let mut rng = StdRng::seed_from_u64(0xEA02);
    let mut worst: [f64; 2] = [0.0; 2];
    for _ in 0..500 {
        let case = Case::random(&mut rng);
        for mode in 0..=3 {
            let ea = case.earth(mode);
            let speed = 50.0 + 300.0 * rng.random::<f64>();
            let climb = rng.random_range(-20.0..20.0);
            let y = Out::at(&ea, 0.0, [0.0; 3], [speed, 0.0, -climb]);
            let angles = [
                ("lat", y.get("lat"), case.lai * DEG),
                ("lnr", y.get("lnr"), case.loi * DEG),
                ("lon", y.get("lon"), case.loi * DEG),
                ("hd", y.get("hd"), wrap(case.hdi * DEG)),
            ];
            for (name, got, expected) in angles {
                let error = wrap(got - expected).abs();
                assert!(
                    error < 1e-12,
                    "mode {mode}: {name} = {got}, expected {expected}"
                );
                worst[0] = worst[0].max(error);
            }
            let error = (y.get("alt") - case.ali).abs();
            assert!(
                error < 4.0 * ULP_R,
                "mode {mode}: alt {} vs {}",
                y.get("alt"),
                case.ali
            );
            worst[1] = worst[1].max(error);
            assert!((y.get("roc") - climb).abs() < 1e-12, "mode {mode}: roc");
        }
    }
    eprintln!(
        "initial point: worst angle error {:e} rad, altitude {:e} m",
        worst[0], worst[1]
    );
}

/// The position state after `t` s of the velocity `vel` (NR) held constant:
/// `vel t` in Earth-centred axes.
fn flown(axes: &[V3; 3], vel: V3, t: f64) -> V3 {
    scale(t, from_nr(axes, vel))
}

#[test]
fn due_east_on_the_equator() {
    // A straight line east from (0 deg, 30 deg E) at 10 km, 250 m/s, heading 90: in the
    // equatorial plane at distance D = R0 + h from the centre, after s = V t metres the
    // longitude has grown by atan(s/D), the radius is hypot(D, s), the latitude stays
    // 0, the velocity is still horizontal-east turned down by atan(s/D), so HD = 90 deg
    // and ROC = V sin(atan(s/D)). The Earth-fixed longitude is lnr - we t.
    let (lo0, h0, v) = (30.0 * DEG, 10_000.0, 250.0);
    let ea = earth(1, 90.0, 30.0, 0.0, h0);
    let axes = nonrotating(0.0, lo0, 90.0 * DEG);
    let vel = [v, 0.0, 0.0];
    let d = R0 + h0;
    for t in [0.0, 1.0, 10.0, 100.0, 1000.0] {
        let y = Out::at(&ea, t, flown(&axes, vel, t), vel);
        let s = v * t;
        let lnr = lo0 + (s / d).atan();
        let checks = [
            ("lat", y.get("lat"), 0.0, 1e-15),
            ("lnr", y.get("lnr"), lnr, 1e-15),
            ("lon", y.get("lon"), wrap(lnr - WE * t), 1e-15),
            ("hd", y.get("hd"), 90.0 * DEG, 1e-14),
            ("alt", y.get("alt"), d.hypot(s) - R0, 2.0 * ULP_R),
            ("roc", y.get("roc"), v * s / d.hypot(s), 1e-12),
        ];
        for (name, got, expected, tolerance) in checks {
            assert!(
                (got - expected).abs() <= tolerance,
                "t = {t}: {name} = {got}, closed form {expected}"
            );
        }
    }
    // The rates at t = 0 by central differences (step 1 s; the truncation error,
    // (V/D)^3 h^2/3 ~ 1e-14 of the rate, is below the rounding): dLNR/dt = V/D and
    // dLON/dt = V/D - we, the Earth turning under the body.
    let rate = |name: &str| {
        let at = |t: f64| Out::at(&ea, t, flown(&axes, vel, t), vel).get(name);
        (at(1.0) - at(-1.0)) / 2.0
    };
    let (inertial, earth_fixed) = (v / d, v / d - WE);
    assert!(
        (rate("lnr") / inertial - 1.0).abs() < 1e-9,
        "{}",
        rate("lnr")
    );
    assert!(
        (rate("lon") / earth_fixed - 1.0).abs() < 1e-9,
        "{}",
        rate("lon")
    );
    assert!(rate("lat").abs() < 1e-18);
}

#[test]
fn due_north_and_straight_up() {
    // Due north from (20 deg N, 45 deg W) at 3 km, 200 m/s, heading 0: the line stays in
    // the meridian plane, so the latitude grows by atan(V t/D), longitude stays, the
    // heading stays 0; its rate at t = 0 is V/D.
    let (la0, lo0, h0, v) = (20.0 * DEG, -45.0 * DEG, 3000.0, 200.0);
    let ea = earth(1, 0.0, -45.0, 20.0, h0);
    let axes = nonrotating(la0, lo0, 0.0);
    let vel = [v, 0.0, 0.0];
    let d = R0 + h0;
    for t in [0.0, 5.0, 50.0, 500.0] {
        let y = Out::at(&ea, t, flown(&axes, vel, t), vel);
        let s = v * t;
        let checks = [
            ("lat", y.get("lat"), la0 + (s / d).atan(), 1e-15),
            ("lnr", y.get("lnr"), lo0, 1e-15),
            ("lon", y.get("lon"), wrap(lo0 - WE * t), 1e-15),
            ("hd", y.get("hd"), 0.0, 1e-14),
            ("alt", y.get("alt"), d.hypot(s) - R0, 2.0 * ULP_R),
        ];
        for (name, got, expected, tolerance) in checks {
            assert!(
                (got - expected).abs() <= tolerance,
                "t = {t}: {name} = {got}, closed form {expected}"
            );
        }
    }
    let lat = |t: f64| Out::at(&ea, t, flown(&axes, vel, t), vel).get("lat");
    let rate = (lat(1.0) - lat(-1.0)) / 2.0;
    assert!((rate / (v / d) - 1.0).abs() < 1e-9, "dLAT/dt = {rate}");

    // Straight up (NR z is down at t = 0): the body climbs the radius, so alt = h0 +
    // climb t exactly and ROC = climb; latitude and longitude stay.
    let climb = 120.0;
    let vel = [0.0, 0.0, -climb];
    for t in [0.0, 10.0, 100.0, 1000.0] {
        let y = Out::at(&ea, t, flown(&axes, vel, t), vel);
        assert!(
            (y.get("alt") - (h0 + climb * t)).abs() <= 2.0 * ULP_R,
            "t = {t}: alt"
        );
        assert!((y.get("roc") - climb).abs() < 1e-12, "t = {t}: roc");
        assert!((y.get("lat") - la0).abs() < 1e-15 && (y.get("lnr") - lo0).abs() < 1e-15);
    }
}

#[test]
fn heading_and_climb_from_the_velocity_direction() {
    // At t = 0 a velocity V (cos psi, sin psi, 0) + w z_NR has the heading hdi + psi
    // (east of north) and ROC = -w, at any initial point and in every mode.
    let mut rng = StdRng::seed_from_u64(0xEA03);
    for _ in 0..200 {
        let case = Case::random(&mut rng);
        let psi: f64 = rng.random_range(-3.0..3.0);
        let w = rng.random_range(-50.0..50.0);
        let vel = [150.0 * psi.cos(), 150.0 * psi.sin(), w];
        for mode in 0..=3 {
            let y = Out::at(&case.earth(mode), 0.0, [0.0; 3], vel);
            let expected = wrap(case.hdi * DEG + psi);
            assert!(
                wrap(y.get("hd") - expected).abs() < 1e-12,
                "mode {mode}: hd {} vs {expected}",
                y.get("hd")
            );
            assert!((y.get("roc") + w).abs() < 1e-12, "mode {mode}: roc");
        }
    }
    // Later, away from the initial point: the heading is that of the velocity in the
    // local north-east frame of the present position (built here from its definition).
    for _ in 0..200 {
        let case = Case::random(&mut rng);
        let (axes, r) = case.geometry(false);
        let (la, lo) = ((r[0] / norm(r)).asin(), r[1].atan2(-r[2]));
        let (up, north, east) = local(la, lo);
        let v = from_nr(&axes, case.vel);
        let y = Out::at(&case.earth(1), 0.0, case.pos, case.vel);
        let expected = dot(v, east).atan2(dot(v, north));
        assert!(wrap(y.get("hd") - expected).abs() < 1e-12);
        assert!((y.get("roc") - dot(v, up)).abs() < 1e-10);
    }
}

/// Geodetic latitude and altitude of an Earth-centred point, by EA in mode 3: the
/// point as EA's position state relative to an initial point at (0, 0, 0).
fn geodetic(r: V3) -> (f64, f64) {
    let ea = earth(3, 0.0, 0.0, 0.0, 0.0);
    let origin = wgs84_point(0.0, 0.0, 0.0); // [0, 0, -a]
    let pos = [r[0] - origin[0], r[1] - origin[1], r[2] - origin[2]];
    let y = Out::at(&ea, 0.0, pos, [1.0, 0.0, 0.0]);
    (y.get("lat"), y.get("alt"))
}

#[test]
fn wgs84_geodetic_latitude_and_altitude() {
    let b = A84 * (1.0 - F84);
    // At the poles the height is the distance beyond the semi-minor axis b, on the
    // equator beyond a; the latitude is +-90 deg and 0 (TR8350.2: b = 6356752.3142 m).
    assert!((b - 6356752.3142).abs() < 1e-4);
    for (r, lat, alt) in [
        ([b + 1000.0, 0.0, 0.0], 90.0 * DEG, 1000.0),
        ([-(b + 250.0), 0.0, 0.0], -90.0 * DEG, 250.0),
        ([b, 0.0, 0.0], 90.0 * DEG, 0.0),
        ([0.0, 0.0, -(A84 + 10_000.0)], 0.0, 10_000.0),
        ([0.0, A84 - 400.0, 0.0], 0.0, -400.0),
        ([0.0, 0.0, A84], 0.0, 0.0),
    ] {
        let (got_lat, got_alt) = geodetic(r);
        assert!(
            (got_lat - lat).abs() < 1e-12,
            "{r:?}: lat {got_lat}, expected {lat}"
        );
        assert!(
            (got_alt - alt).abs() < 1e-9,
            "{r:?}: alt {got_alt}, expected {alt}"
        );
    }
    // Both ways: geodetic (TR8350.2 eq. 4-14) to Cartesian and back through EA, at
    // Greenwich-ish mid latitude (51.4779 N, 1 km) and at seeded random points from
    // -1 km to 1000 km: latitude to 1e-12 rad, altitude to 4 ulp of the coordinates
    // (3.7e-9 m; one ulp, 9.3e-10 m, is the resolution of the Cartesian point itself).
    let (lat, alt) = geodetic(wgs84_point(51.4779 * DEG, -0.0015 * DEG, 1000.0));
    assert!((lat - 51.4779 * DEG).abs() < 1e-12 && (alt - 1000.0).abs() < 4.0 * ULP_R);
    let mut rng = StdRng::seed_from_u64(0xEA04);
    let (mut worst_lat, mut worst_alt): (f64, f64) = (0.0, 0.0);
    for _ in 0..2000 {
        let (la, lo) = (
            rng.random_range(-90.0..90.0) * DEG,
            rng.random_range(-3.2..3.2),
        );
        let h = rng.random_range(-1000.0..1.0e6);
        let (got_lat, got_alt) = geodetic(wgs84_point(la, lo, h));
        worst_lat = worst_lat.max((got_lat - la).abs());
        worst_alt = worst_alt.max((got_alt - h).abs());
    }
    eprintln!("WGS-84 round trip: worst {worst_lat:e} rad, {worst_alt:e} m");
    assert!(worst_lat < 1e-12 && worst_alt < 4.0 * ULP_R);
    // The geodetic latitude is not the geocentric one: at 45 deg geodetic on the
    // surface, geocentric = atan((1 - e^2) tan 45 deg) = 44.8076 deg.
    let r = wgs84_point(45.0 * DEG, 0.0, 0.0);
    let geocentric = (r[0] / norm(r)).asin();
    let e2 = F84 * (2.0 - F84);
    assert!((geocentric - (1.0 - e2).atan()).abs() < 1e-15);
    assert!((geodetic(r).0 - 45.0 * DEG).abs() < 1e-12);
    // Mode 3's Earth-fixed longitude turns with WGS-84's rate.
    let y = Out::at(
        &earth(3, 0.0, 10.0, 0.0, 0.0),
        1000.0,
        [0.0; 3],
        [1.0, 0.0, 0.0],
    );
    assert!((y.get("lon") - (10.0 * DEG - WE84 * 1000.0)).abs() < 1e-15);
}

#[test]
fn jacobians_against_central_differences_in_every_mode() {
    // component_jacobian: every entry of the four blocks against central differences
    // (errors relative to max(1, |entry|)). As most entries are far below 1 (dg/dpos
    // ~ 1.5e-6 1/s^2), also a directional check relative to each output's own change:
    // J d against (y(x + d) - y(x - d))/2 for a random step d of all states and inputs.
    let mut rng = StdRng::seed_from_u64(0xEA05);
    let (nx, nu, ny) = (META.nx(), META.nu(), META.ny());
    for mode in 0..=3 {
        let (mut worst, mut worst_directional): (f64, f64) = (0.0, 0.0);
        for _ in 0..50 {
            let mut case = Case::random(&mut rng);
            // component_jacobian steps each value by 1e-6 of its size (at least
            // 1e-6): position components of 1e5 m or more keep its step of the
            // altitude, 0.1 m or more, well above the altitude's rounding (1e-9 m).
            case.pos = case.pos.map(|p| p.signum() * (1.0e5 + p.abs() / 1.5));
            let ea = case.earth(mode);
            let t = rng.random_range(0.0..1000.0);
            let u = inputs(case.vel);
            let check = component_jacobian(&ea, t, &case.pos, &[], &u);
            assert!(check.max_error < 1e-6, "mode {mode}: {}", check.worst);
            assert!(check.entries > 0);
            worst = worst.max(check.max_error);

            // Steps: 1 m in position, 0.01 m/s in velocity, 1e-7 of each constant.
            let dx: Vec<f64> = (0..nx).map(|_| rng.random_range(-1.0..1.0)).collect();
            let du: Vec<f64> = (0..nu)
                .map(|j| rng.random_range(-1.0..1.0) * if j < 3 { 0.01 } else { 1e-7 * u[j] })
                .collect();
            let [_, _, dydx, dydu] = jacobian_values(&ea, t, &case.pos, &[], &u);
            let mut analytic = vec![0.0; ny];
            for (&(i, j), &value) in META.dydx.iter().zip(&dydx) {
                analytic[i as usize] += value * dx[j as usize];
            }
            for (&(i, j), &value) in META.dydu.iter().zip(&dydu) {
                analytic[i as usize] += value * du[j as usize];
            }
            let shifted = |sign: f64| {
                let x: Vec<f64> = (0..nx).map(|k| case.pos[k] + sign * dx[k]).collect();
                let v: Vec<f64> = (0..nu).map(|k| u[k] + sign * du[k]).collect();
                let mut y = vec![0.0; ny];
                ea.outputs(t, &x, &[], &v, &mut y);
                y
            };
            let (up, down) = (shifted(1.0), shifted(-1.0));
            let y0 = Out::at(&ea, t, case.pos, case.vel).0;
            for i in 0..ny {
                let fd = (up[i] - down[i]) / 2.0;
                let floor = 1e-12 * y0[i].abs().max(1.0);
                let error = (analytic[i] - fd).abs() / analytic[i].abs().max(floor);
                assert!(
                    error < 1e-5,
                    "mode {mode}: output {} changes by {:e}, central difference {fd:e}",
                    META.outputs
                        .iter()
                        .find(|p| p.offset <= i && i < p.offset + p.len())
                        .unwrap()
                        .name,
                    analytic[i]
                );
                worst_directional = worst_directional.max(error);
            }
        }
        eprintln!(
            "mode {mode}: Jacobian worst {worst:e} (component_jacobian), \
             {worst_directional:e} (directional, relative)"
        );
    }
}

#[test]
fn on_the_equator_the_geodetic_jacobian_is_finite() {
    // Heikkinen's sqrt(c^2 + 2c) has an infinite derivative at c = 0, on the
    // equator; EA's rewriting keeps the Jacobian finite there, as a flight crossing
    // the equator (or starting on it, as here) needs. Checked against central
    // differences of 1 m in each position component (the altitude's rounding, 1e-9
    // m, over 2 m is 5e-10; component_jacobian's 1e-6 m step at pos = 0 would be
    // all rounding).
    let ea = earth(3, 45.0, 0.0, 0.0, 5000.0);
    let u = inputs([200.0, 0.0, 0.0]);
    let values = jacobian_values(&ea, 0.0, &[0.0; 3], &[], &u);
    assert!(values.iter().flatten().all(|v| v.is_finite()));
    let [_, _, dydx, _] = values;
    let y = |pos: V3| Out::at(&ea, 0.0, pos, [200.0, 0.0, 0.0]).0;
    for (&(i, j), &analytic) in META.dydx.iter().zip(&dydx) {
        let (mut up, mut down) = ([0.0; 3], [0.0; 3]);
        up[j as usize] = 1.0;
        down[j as usize] = -1.0;
        let fd = (y(up)[i as usize] - y(down)[i as usize]) / 2.0;
        let scale = analytic
            .abs()
            .max(1e-12 * y([0.0; 3])[i as usize].abs().max(1.0));
        assert!(
            (analytic - fd).abs() < 1e-6 * scale,
            "dy/dx({i},{j}): analytic {analytic:e}, central difference {fd:e}"
        );
    }
}

#[test]
fn a_mode_outside_0_to_3_is_refused() {
    let mut ea = Earth::default();
    let error = ea.set_parameter("mode", &[7.0]).unwrap_err();
    assert!(
        matches!(
            error,
            ParameterError::OutOfRange { ref name, value, allowed, .. }
                if name == "mode" && value == 7.0 && allowed == "one of 0, 1, 2, 3"
        ),
        "{error:?}"
    );
    assert_eq!(
        error.to_string(),
        "Earth parameter `mode` = 7 is out of range: one of 0, 1, 2, 3"
    );
    assert_eq!(ea.parameter("mode"), Some(vec![1.0]), "the default stays");
    assert!(ea.set_parameter("lai", &[91.0]).is_err());
}

ae::model! {
    /// EA alone, its velocity an unconnected input.
    pub struct Coasting { ea: Earth }
    connect {}
}

ae::model! {
    /// UN and EA connected by name: `kg`, `r0`, `we`.
    pub struct Placed { un: Units, ea: Earth }
    connect { un => ea; }
}

#[test]
fn coasting_for_100_seconds() {
    // From (0, 0) at 1000 m, heading 0: there the NR axes are the Earth-centred ones
    // (north = x, east = y, down = z), so a constant vel = (100, 50, -10) m/s gives
    // pos = vel t = (10000, 5000, -1000) m at 100 s, and the body is at
    // (10000, 5000, -(R0 + 1000 + 1000)) from the centre:
    // alt = sqrt(10000^2 + 5000^2 + 6380145^2) - 6378145 = 2009.7960080874514 m.
    let mut model = Coasting::default().build().unwrap();
    model.set_parameter("ea", "ali", &[1000.0]).unwrap();
    model.set_input("ea.vel", &[100.0, 50.0, -10.0]).unwrap();
    let options = SimOptions {
        t_stop: 100.0,
        dt_out: 10.0,
        method: Method::Gear,
        ..SimOptions::default()
    };
    let run = model
        .simulate(&options, &["ea.pos", "ea.alt", "ea.lat", "ea.lnr"])
        .unwrap();
    let last = run.history.rows.last().unwrap();
    assert_eq!(*run.history.time.last().unwrap(), 100.0);
    for (k, expected) in [10000.0, 5000.0, -1000.0].into_iter().enumerate() {
        assert!(
            (last[k] - expected).abs() < 1e-6,
            "pos({}) = {}",
            k + 1,
            last[k]
        );
    }
    assert!(
        (last[3] - 2009.7960080874514).abs() < 1e-6,
        "alt = {}",
        last[3]
    );
    // lat = atan2(10000, hypot(5000, 6380145)), lnr = atan2(5000, 6380145).
    assert!((last[4] - 10000f64.atan2(5000f64.hypot(6380145.0))).abs() < 1e-12);
    assert!((last[5] - 5000f64.atan2(6380145.0)).abs() < 1e-12);
}

#[test]
fn units_reach_ea_by_name() {
    // Through UN in U.S.-common units: lengths in feet, so at the surface the
    // spherical gravity is kg/r0^2 in ft/s^2 (9.798280 m/s^2 / 0.3048), the flat one
    // RB's 32.2 ft/s^2, and WGS-84 altitudes are in feet (an initial 1000 ft stays
    // 1000 ft at t = 0).
    let mut model = Placed::default().build().unwrap();
    model.set_input("un.un", &[1.0]).unwrap();
    let read = |model: &mut ae::runtime::Model<Placed>, name: &str| -> Vec<f64> {
        let x0 = model.initial_state().to_vec();
        let ae::runtime::Signal::Outputs(indices) = model.signal(name).unwrap() else {
            panic!("{name} is an output")
        };
        let y = model.outputs_at(0.0, &x0).unwrap();
        indices.iter().map(|&i| y[i]).collect()
    };
    let g = read(&mut model, "ea.g");
    assert!(
        (g[2] - 9.798279537368657 / 0.3048).abs() < 1e-12,
        "g = {g:?}"
    );
    model.set_parameter("ea", "mode", &[0.0]).unwrap();
    assert_eq!(read(&mut model, "ea.g"), [0.0, 0.0, 32.2]);
    model.set_parameter("ea", "mode", &[3.0]).unwrap();
    model.set_parameter("ea", "lai", &[40.0]).unwrap();
    model.set_parameter("ea", "ali", &[1000.0]).unwrap();
    let alt = read(&mut model, "ea.alt")[0];
    assert!(
        (alt - 1000.0).abs() < 4.0 * ULP_R / 0.3048,
        "alt = {alt} ft"
    );
    // In SI (UN's default) the same model gives what EA's defaults give.
    model.set_input("un.un", &[0.0]).unwrap();
    let alt = read(&mut model, "ea.alt")[0];
    assert!((alt - 1000.0).abs() < 4.0 * ULP_R, "alt = {alt} m");
}
