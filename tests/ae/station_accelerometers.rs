//! VA (`ae::components::StationAccelerometers<N>`) against the kinematics of points
//! fixed in a rigid body (data sheet "Theory", without the extracted text's factor 2):
//! `VEM(:, j) = UVW + PQR x r_j`, `ACM(:, j) = ABC + WD x r_j + PQR x (PQR x r_j)`.
//!
//! - N = 1, 3 and 12 at seeded random states against those formulas written out here,
//!   component by component (1e-12);
//! - a centripetal and a tangential case worked by hand;
//! - the 3 x N layout: one column per point, flat values row by row;
//! - the generated Jacobian against central differences for every N from 1 to 12.

use ae::components::StationAccelerometers;
use ae::runtime::check::component_jacobian;
use ae::runtime::Component;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// Inputs in declaration order: ABC, UVW, WD, PQR.
fn inputs(abc: [f64; 3], uvw: [f64; 3], wd: [f64; 3], pqr: [f64; 3]) -> Vec<f64> {
    [abc, uvw, wd, pqr].concat()
}

/// VA with the points `points` (one `[x, y, z]` each), set as the 3 x N matrix `LOC`
/// row by row.
fn with_points<const N: usize>(points: &[[f64; 3]; N]) -> StationAccelerometers<N>
where
    StationAccelerometers<N>: Component + Default,
{
    let mut va = StationAccelerometers::<N>::default();
    let rows: Vec<f64> = (0..3)
        .flat_map(|i| points.iter().map(move |p| p[i]))
        .collect();
    va.set_parameter("loc", &rows).unwrap();
    va
}

/// `(VEM, ACM)` of point `j`, read from the flat outputs (row by row, N columns).
fn point<const N: usize>(y: &[f64], j: usize) -> ([f64; 3], [f64; 3]) {
    (
        std::array::from_fn(|i| y[i * N + j]),
        std::array::from_fn(|i| y[3 * N + i * N + j]),
    )
}

fn outputs<const N: usize>(va: &StationAccelerometers<N>, u: &[f64]) -> Vec<f64>
where
    StationAccelerometers<N>: Component,
{
    let mut y = vec![0.0; 6 * N];
    va.outputs(0.0, &[], &[], u, &mut y);
    y
}

fn random3(rng: &mut StdRng, scale: f64) -> [f64; 3] {
    std::array::from_fn(|_| rng.random_range(-scale..scale))
}

/// Seeded random states against the kinematics written out here, point by point.
fn check_random_states<const N: usize>(seed: u64)
where
    StationAccelerometers<N>: Component + Default,
{
    let mut rng = StdRng::seed_from_u64(seed);
    for _ in 0..20 {
        let points: [[f64; 3]; N] = std::array::from_fn(|_| random3(&mut rng, 40.0));
        let va = with_points(&points);
        let (abc, uvw, wd, pqr) = (
            random3(&mut rng, 20.0),
            random3(&mut rng, 300.0),
            random3(&mut rng, 2.0),
            random3(&mut rng, 1.0),
        );
        let y = outputs(&va, &inputs(abc, uvw, wd, pqr));
        let [p, q, r] = pqr;
        let [pd, qd, rd] = wd;
        for (j, &[x, yy, z]) in points.iter().enumerate() {
            // v = UVW + (q z - r y, r x - p z, p y - q x)
            let v = [
                uvw[0] + q * z - r * yy,
                uvw[1] + r * x - p * z,
                uvw[2] + p * yy - q * x,
            ];
            // w x (w x r) = w (w . r) - r |w|^2, and wd x r as v's cross product
            let dot = p * x + q * yy + r * z;
            let w2 = p * p + q * q + r * r;
            let a = [
                abc[0] + qd * z - rd * yy + p * dot - x * w2,
                abc[1] + rd * x - pd * z + q * dot - yy * w2,
                abc[2] + pd * yy - qd * x + r * dot - z * w2,
            ];
            let (vem, acm) = point::<N>(&y, j);
            for i in 0..3 {
                assert!(
                    (vem[i] - v[i]).abs() <= 1e-12 * v[i].abs().max(1.0),
                    "N = {N}, point {j}: VEM({}) {} vs {}",
                    i + 1,
                    vem[i],
                    v[i]
                );
                assert!(
                    (acm[i] - a[i]).abs() <= 1e-12 * a[i].abs().max(1.0),
                    "N = {N}, point {j}: ACM({}) {} vs {}",
                    i + 1,
                    acm[i],
                    a[i]
                );
            }
        }
    }
}

#[test]
fn one_three_and_twelve_points_follow_rigid_body_kinematics() {
    // Expected: VEM = UVW + PQR x r and ACM = ABC + WD x r + PQR x (PQR x r) per
    // point, written out here component by component (the centripetal term as
    // w (w . r) - r |w|^2), to 1e-12 relative.
    check_random_states::<1>(2338);
    check_random_states::<3>(2339);
    check_random_states::<12>(2340);
}

#[test]
fn a_spinning_body_gives_the_centripetal_and_tangential_accelerations() {
    // Expected, by hand, for a body yawing at w = 2 rad/s and accelerating its yaw at
    // 0.5 rad/s^2, flying at UVW = (100, 0, 0) with ABC = (0, 0, 9.8):
    // - point 1 at r = (3, 0, 0): VEM = (100, w 3, 0) = (100, 6, 0); ACM = ABC +
    //   (0, 0.5*3, 0) + (-w^2 3, 0, 0) = (-12, 1.5, 9.8), the centripetal -w^2 r towards
    //   the axis (the extracted data sheet's factor 2 would give -24);
    // - point 2 at r = (0, -4, 0): VEM = (100 + w 4, 0, 0) = (108, 0, 0); ACM =
    //   (0.5*4, 0, 9.8) + (0, w^2 4, 0) = (2, 16, 9.8);
    // - point 3 at r = (0, 0, 5), on the spin axis: VEM = UVW and ACM = ABC.
    let va = with_points(&[[3.0, 0.0, 0.0], [0.0, -4.0, 0.0], [0.0, 0.0, 5.0]]);
    let y = outputs(
        &va,
        &inputs(
            [0.0, 0.0, 9.8],
            [100.0, 0.0, 0.0],
            [0.0, 0.0, 0.5],
            [0.0, 0.0, 2.0],
        ),
    );
    let expected = [
        ([100.0, 6.0, 0.0], [-12.0, 1.5, 9.8]),
        ([108.0, 0.0, 0.0], [2.0, 16.0, 9.8]),
        ([100.0, 0.0, 0.0], [0.0, 0.0, 9.8]),
    ];
    for (j, (vem, acm)) in expected.into_iter().enumerate() {
        assert_eq!(point::<3>(&y, j), (vem, acm), "point {}", j + 1);
    }
}

#[test]
fn loc_vem_and_acm_are_3_by_n_with_one_column_per_point() {
    // Expected (data sheet: "Each column of LOC represents one measurement point"):
    // LOC, VEM and ACM are 3 x N; VEM's element (i, j) is component i of point j, named
    // `vem(i,j)`; flat values run row by row. Points 1 and 2 at (1, 2, 3) and (4, 5, 6)
    // with only UVW = (10, 20, 30) give VEM = UVW in every column; with PQR = (1, 0, 0)
    // and no UVW, VEM(:, j) = (0, -z_j, y_j): rows (0, 0), (-3, -6), (2, 5).
    let meta = <StationAccelerometers<2> as Component>::META;
    for port in [&meta.parameters[0], &meta.outputs[0], &meta.outputs[1]] {
        assert_eq!((port.rows, port.cols), (3, 2), "{}", port.name);
    }
    assert_eq!(meta.outputs[0].element_name(1), "vem(1,2)");
    assert_eq!(meta.outputs[1].element_name(4), "acm(3,1)");
    let va = with_points(&[[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]]);
    assert_eq!(
        va.parameter("loc"),
        Some(vec![1.0, 4.0, 2.0, 5.0, 3.0, 6.0])
    );
    let y = outputs(
        &va,
        &inputs([0.0; 3], [10.0, 20.0, 30.0], [0.0; 3], [0.0; 3]),
    );
    assert_eq!(&y[..6], &[10.0, 10.0, 20.0, 20.0, 30.0, 30.0]);
    let y = outputs(&va, &inputs([0.0; 3], [0.0; 3], [0.0; 3], [1.0, 0.0, 0.0]));
    assert_eq!(&y[..6], &[0.0, 0.0, -3.0, -6.0, 2.0, 5.0]);
}

/// The generated Jacobian of `StationAccelerometers<N>` against central differences
/// at seeded random points.
fn check_jacobian<const N: usize>(seed: u64)
where
    StationAccelerometers<N>: Component + Default,
{
    let mut rng = StdRng::seed_from_u64(seed);
    let mut worst: f64 = 0.0;
    for _ in 0..10 {
        let points: [[f64; 3]; N] = std::array::from_fn(|_| random3(&mut rng, 40.0));
        let va = with_points(&points);
        // ABC, UVW and WD of a few units, PQR within 1 rad/s.
        let u: Vec<f64> = (0..12)
            .map(|k| rng.random_range(if k < 9 { -5.0..5.0 } else { -1.0..1.0 }))
            .collect();
        let check = component_jacobian(&va, 0.0, &[], &[], &u);
        worst = worst.max(check.max_error);
        assert!(check.max_error < 1e-7, "N = {N}: {}", check.worst);
        // Per point (at generic locations): VEM(i) on UVW(i) and the two other PQR
        // components (3), ACM(i) on ABC(i), the two other WD components and all three
        // of PQR (6): 3 (3 + 6) = 27.
        assert_eq!(check.entries, 27 * N, "N = {N}");
    }
    println!("VA<{N}>: worst Jacobian error {worst:.1e}");
}

#[test]
fn jacobian_matches_central_differences_for_every_size() {
    // Expected: the generated blocks equal central differences
    // (check::component_jacobian) for N = 1 to 12, each at seeded random points.
    check_jacobian::<1>(1);
    check_jacobian::<2>(2);
    check_jacobian::<3>(3);
    check_jacobian::<4>(4);
    check_jacobian::<5>(5);
    check_jacobian::<6>(6);
    check_jacobian::<7>(7);
    check_jacobian::<8>(8);
    check_jacobian::<9>(9);
    check_jacobian::<10>(10);
    check_jacobian::<11>(11);
    check_jacobian::<12>(12);
}
