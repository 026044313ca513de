//! XF (`ae::components::ForceTransform`) against its data sheet, `FCG = TLB F` and
//! `MCG = (LOC - CG) x FCG`, with the local frame reached by pitch, then yaw, then
//! roll (`EUL` = yaw, pitch, roll):
//!
//! - 90 degree rotations about each axis, and two in sequence, against FCG and MCG
//!   worked by hand;
//! - at seeded random angles, `TLB` against the product of elementary rotations built
//!   here, `Ry(EUL(2))^T Rz(EUL(1))^T Rx(EUL(3))^T`;
//! - benchmark B1's engine moments `r_j x (T_j, 0, 0)` at y = (-21, -12, 12, 21) m;
//! - FXD fixed (0) and moving (other) giving the same outputs for a constant EUL, alone
//!   and simulated;
//! - the generated Jacobian against central differences at seeded random points.

use std::f64::consts::{FRAC_PI_2, PI};

use ae::components::ForceTransform;
use ae::runtime::check::component_jacobian;
use ae::runtime::{Component, SimOptions};
use rand::{Rng, SeedableRng};

/// Inputs in declaration order: F, CG, EUL.
fn inputs(f: [f64; 3], cg: [f64; 3], eul: [f64; 3]) -> Vec<f64> {
    [f, cg, eul].concat()
}

fn transform(loc: [f64; 3], fxd: f64) -> ForceTransform {
    let mut xf = ForceTransform::default();
    xf.set_parameter("loc", &loc).unwrap();
    xf.set_parameter("fxd", &[fxd]).unwrap();
    xf
}

/// Outputs `(FCG, MCG)` of `xf` for the inputs `u`.
fn outputs(xf: &ForceTransform, u: &[f64]) -> ([f64; 3], [f64; 3]) {
    let mut y = [0.0; 6];
    xf.outputs(0.0, &[], &[], u, &mut y);
    ([y[0], y[1], y[2]], [y[3], y[4], y[5]])
}

fn assert_close(label: &str, computed: &[f64], expected: &[f64], tol: f64) {
    for (k, (a, b)) in computed.iter().zip(expected).enumerate() {
        assert!(
            (a - b).abs() <= tol * b.abs().max(1.0),
            "{label}[{k}]: {a:e} vs {b:e}"
        );
    }
}

#[test]
fn quarter_turns_about_each_axis_move_the_force_as_worked_by_hand() {
    // Expected, for F = (1, 2, 3) in the local frame at LOC = (2, -1, 0.5) with the CG at
    // (0.5, 0, 0), so LOC - CG = r = (1.5, -1, 0.5):
    // - yaw 90 (EUL = (pi/2, 0, 0)): local x is body +y, local y is body -x, so
    //   FCG = (-2, 1, 3); MCG = r x FCG = (-1*3 - 0.5*1, 0.5*(-2) - 1.5*3,
    //   1.5*1 - (-1)(-2)) = (-3.5, -5.5, -0.5);
    // - pitch 90 (EUL = (0, pi/2, 0)): local x is body -z (nose up), local z is body
    //   +x: FCG = (3, 2, -1); MCG = ((-1)(-1) - 0.5*2, 0.5*3 - 1.5*(-1), 1.5*2 -
    //   (-1)*3) = (0, 3, 6);
    // - roll 90 (EUL = (0, 0, pi/2)): local y is body +z, local z is body -y:
    //   FCG = (1, -3, 2); MCG = ((-1)*2 - 0.5*(-3), 0.5*1 - 1.5*2, 1.5*(-3) - (-1)*1)
    //   = (-0.5, -2.5, -3.5).
    // Elements that are cos(pi/2) = 6e-17 in exact arithmetic are compared to 1e-15.
    let xf = transform([2.0, -1.0, 0.5], 0.0);
    let cases = [
        ([FRAC_PI_2, 0.0, 0.0], [-2.0, 1.0, 3.0], [-3.5, -5.5, -0.5]),
        ([0.0, FRAC_PI_2, 0.0], [3.0, 2.0, -1.0], [0.0, 3.0, 6.0]),
        ([0.0, 0.0, FRAC_PI_2], [1.0, -3.0, 2.0], [-0.5, -2.5, -3.5]),
    ];
    for (eul, fcg, mcg) in cases {
        let (f, m) = outputs(&xf, &inputs([1.0, 2.0, 3.0], [0.5, 0.0, 0.0], eul));
        assert_close(&format!("FCG at {eul:?}"), &f, &fcg, 1e-15);
        assert_close(&format!("MCG at {eul:?}"), &m, &mcg, 1e-15);
    }
}

#[test]
fn pitch_is_applied_before_yaw_and_roll_last() {
    // Expected (data sheet: "Pitch the local frame, then yaw it, and then roll it"),
    // local axes in body components, worked by hand:
    // - EUL = (pi/2, pi/2, 0): pitch 90 puts local x on body -z and local z on body +x;
    //   the yaw then turns about the new z (body +x) by 90, taking -z to +y. So F =
    //   (1, 0, 0) lands on body +y. (Yaw first, as in the 3-2-1 sequence, would give
    //   body -z instead.)
    // - EUL = (0, pi/2, pi/2): pitch 90 as above, then roll 90 about the new x (body
    //   -z): local y goes from body +y to +x, local z from body +x to -y. So F = (1, 2,
    //   3) gives 1 (0, 0, -1) + 2 (1, 0, 0) + 3 (0, -1, 0) = (2, -3, -1).
    let xf = transform([0.0; 3], 0.0);
    let (f, _) = outputs(
        &xf,
        &inputs([1.0, 0.0, 0.0], [0.0; 3], [FRAC_PI_2, FRAC_PI_2, 0.0]),
    );
    assert_close("pitch then yaw", &f, &[0.0, 1.0, 0.0], 1e-15);
    let (f, _) = outputs(
        &xf,
        &inputs([1.0, 2.0, 3.0], [0.0; 3], [0.0, FRAC_PI_2, FRAC_PI_2]),
    );
    assert_close("pitch then roll", &f, &[2.0, -3.0, -1.0], 1e-15);
}

/// The frame rotation about axis `axis` (0 x, 1 y, 2 z) by `a`: body components to
/// rotated components, e.g. `Rz = [[c, s, 0], [-s, c, 0], [0, 0, 1]]` (Etkin's `L3`).
fn frame_rotation(axis: usize, a: f64) -> [[f64; 3]; 3] {
    let (s, c) = a.sin_cos();
    let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
    let mut r = [[0.0; 3]; 3];
    r[axis][axis] = 1.0;
    r[i][i] = c;
    r[j][j] = c;
    r[i][j] = s;
    r[j][i] = -s;
    r
}

fn transpose_times(a: [[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| (0..3).map(|k| a[k][i] * v[k]).sum())
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[test]
fn random_orientations_match_the_product_of_elementary_rotations() {
    // Expected: body-to-local is Rx(roll) Rz(yaw) Ry(pitch) (pitch first), so
    // FCG = TLB F = Ry(pitch)^T (Rz(yaw)^T (Rx(roll)^T F)), applied here one rotation at
    // a time, and MCG = (LOC - CG) x FCG, at seeded random angles in (-pi, pi), forces,
    // locations and CGs; to 1e-12 relative to the force.
    let mut rng = rand::rngs::StdRng::seed_from_u64(2472);
    let mut vec3 =
        |lo: f64, hi: f64| -> [f64; 3] { std::array::from_fn(|_| rng.random_range(lo..hi)) };
    for _ in 0..100 {
        let (eul, f, loc, cg) = (
            vec3(-PI, PI),
            vec3(-1e5, 1e5),
            vec3(-30.0, 30.0),
            vec3(-2.0, 2.0),
        );
        let xf = transform(loc, 0.0);
        let (fcg, mcg) = outputs(&xf, &inputs(f, cg, eul));
        let rolled = transpose_times(frame_rotation(0, eul[2]), f);
        let yawed = transpose_times(frame_rotation(2, eul[0]), rolled);
        let expected = transpose_times(frame_rotation(1, eul[1]), yawed);
        let scale = f.iter().map(|v| v.abs()).fold(0.0, f64::max);
        assert_close("FCG", &fcg, &expected, 1e-12 * scale);
        let arm = [loc[0] - cg[0], loc[1] - cg[1], loc[2] - cg[2]];
        assert_close("MCG", &mcg, &cross(arm, fcg), 1e-12 * scale * 30.0);
        // |FCG| = |F|: TLB is a rotation.
        let norm = |v: [f64; 3]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!((norm(fcg) - norm(f)).abs() < 1e-12 * norm(f));
    }
}

#[test]
fn b1_engine_moments_are_r_cross_thrust() {
    // Expected (benchmark B1): engine j at r_j = (0, y_j, 0), y = (-21, -12, 12, 21) m,
    // thrust (T_j, 0, 0) along body x (EUL = 0), CG at the origin: FCG = (T_j, 0, 0)
    // and MCG = r_j x (T_j, 0, 0) = (y_j*0 - 0*0, 0*T_j - 0*0, 0*0 - y_j T_j) =
    // (0, 0, -y_j T_j): the port engines (y < 0) yaw the nose right. Exact.
    let thrust = [45500.0, 52000.0, 39000.0, 0.0];
    for (y, th) in [-21.0, -12.0, 12.0, 21.0].into_iter().zip(thrust) {
        let xf = transform([0.0, y, 0.0], 0.0);
        let (f, m) = outputs(&xf, &inputs([th, 0.0, 0.0], [0.0; 3], [0.0; 3]));
        assert_eq!(f, [th, 0.0, 0.0]);
        assert_eq!(m, [0.0, 0.0, -y * th], "y = {y}");
    }
}

#[test]
fn fixed_and_moving_orientations_give_the_same_outputs_for_a_constant_eul() {
    // Expected (data sheet: FXD = 0 fixed, other moving): with EUL constant the
    // transformation from the initial EUL is the transformation from the current EUL,
    // so FXD = 0, 1 and -2.5 give the same bits, outputs and Jacobians, at seeded random
    // points.
    let mut rng = rand::rngs::StdRng::seed_from_u64(2520);
    for _ in 0..20 {
        let u: Vec<f64> = (0..9).map(|_| rng.random_range(-3.0..3.0)).collect();
        let loc: [f64; 3] = std::array::from_fn(|_| rng.random_range(-10.0..10.0));
        let fixed = transform(loc, 0.0);
        let reference = outputs(&fixed, &u);
        let reference_jacobian = ae::runtime::check::jacobian_values(&fixed, 0.0, &[], &[], &u);
        for fxd in [1.0, -2.5] {
            let moving = transform(loc, fxd);
            assert_eq!(outputs(&moving, &u), reference, "FXD = {fxd}");
            let jacobian = ae::runtime::check::jacobian_values(&moving, 0.0, &[], &[], &u);
            assert_eq!(jacobian, reference_jacobian, "FXD = {fxd}");
        }
    }
}

ae::model! {
    /// One XF, its inputs free.
    pub struct OneMount { xf: ForceTransform }
    connect {}
}

#[test]
fn fixed_and_moving_simulate_alike() {
    // Expected: a run with FXD = 0 and one with FXD = 1 record the same values at every
    // output time for a constant EUL = (0.1, -0.2, 0.3) and F = (1000, 200, -50) at
    // LOC = (-5, 12, 1), CG (0.3, 0, -0.1): the closed form TLB F checked against the
    // elementary rotations above, here only their equality over a run.
    let run = |fxd: f64| {
        let mut model = OneMount::default().build().unwrap();
        model.set_parameter("xf", "fxd", &[fxd]).unwrap();
        model
            .set_parameter("xf", "loc", &[-5.0, 12.0, 1.0])
            .unwrap();
        model.set_input("xf.eul", &[0.1, -0.2, 0.3]).unwrap();
        model.set_input("xf.f", &[1000.0, 200.0, -50.0]).unwrap();
        model.set_input("xf.cg", &[0.3, 0.0, -0.1]).unwrap();
        let options = SimOptions {
            t_stop: 1.0,
            dt_out: 0.5,
            ..SimOptions::default()
        };
        let record = [
            "xf.fcg(1)",
            "xf.fcg(2)",
            "xf.fcg(3)",
            "xf.mcg(1)",
            "xf.mcg(2)",
            "xf.mcg(3)",
        ];
        model.simulate(&options, &record).unwrap().history.rows
    };
    let (fixed, moving) = (run(0.0), run(1.0));
    assert_eq!(fixed.len(), 3);
    assert_eq!(fixed, moving);
    let f = transpose_times(
        frame_rotation(1, -0.2),
        transpose_times(
            frame_rotation(2, 0.1),
            transpose_times(frame_rotation(0, 0.3), [1000.0, 200.0, -50.0]),
        ),
    );
    assert_close("FCG", &fixed[0][..3], &f, 1e-12 * 1000.0);
}

#[test]
fn jacobian_matches_central_differences() {
    // Expected: the generated blocks equal central differences (check::component_jacobian)
    // at seeded random points. Structural non-zeros (dy/du only, XF has no state):
    // FCG(1) and FCG(3) on the 3 forces and 3 angles, FCG(2) = sps F1 + cps cph F2 -
    // cps sph F3 on the forces, yaw and roll (6 + 5 + 6 = 17); each MCG element on two CG
    // components and on two FCG elements, which together read all 6 forces and angles
    // (3 x (2 + 6) = 24).
    let mut rng = rand::rngs::StdRng::seed_from_u64(2473);
    let mut worst: f64 = 0.0;
    for _ in 0..50 {
        let loc: [f64; 3] = std::array::from_fn(|_| rng.random_range(-30.0..30.0));
        let xf = transform(loc, 0.0);
        let f: [f64; 3] = std::array::from_fn(|_| rng.random_range(-1e3..1e3));
        let cg: [f64; 3] = std::array::from_fn(|_| rng.random_range(-2.0..2.0));
        let eul: [f64; 3] = std::array::from_fn(|_| rng.random_range(-PI..PI));
        let check = component_jacobian(&xf, 0.0, &[], &[], &inputs(f, cg, eul));
        worst = worst.max(check.max_error);
        assert!(check.max_error < 1e-6, "{}", check.worst);
        assert_eq!(check.entries, 41);
    }
    println!("XF: worst Jacobian error {worst:.1e}");
}
