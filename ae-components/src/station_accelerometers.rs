//! VA: velocity and acceleration at N points of a rigid body.

use ae_macros::component;

component! {
    /// Velocity and acceleration at N measurement points of a rigid body (EASY5 AE
    /// component **VA**), N from 1 to 12.
    ///
    /// Equations (data sheet, "Theory"), for each point `j` with `r = LOC(:, j)`, the
    /// point's location in body axes:
    ///
    /// - `VEM(:, j) = UVW + PQR x r`
    /// - `ACM(:, j) = ABC + WD x r + PQR x (PQR x r)`
    ///
    /// the velocity and acceleration of a point fixed in a rigid body (Housner and
    /// Hudson, the data sheet's reference 1). The extracted data sheet reads
    /// `2PQR x (PQR x LOC)`; a point fixed in the body has no factor 2 on its
    /// centripetal term (the 2 belongs to the Coriolis term `2 w x v_rel`, zero here),
    /// so the kinematics are used, as for AC: `PQR = (0, 0, w)` and `r = (R, 0, 0)` give
    /// the centripetal `-w^2 R` on x.
    ///
    /// **Frames and what is included.** Everything is in body axes. `UVW` and `ABC` are
    /// the velocity and acceleration of the point `LOC` is measured from: RB's, which
    /// connect by name, are those of the CG, so `LOC` is then relative to the CG.
    /// `ABC` is "F/M + G" on the data sheet, so gravity is in `ACM` exactly as it is in
    /// `ABC`: VA adds only the rigid-body terms. `ACM` is the acceleration of the point
    /// as seen in body axes components (the time derivative taken in the nonrotating
    /// frame), not a specific force.
    ///
    /// **Layout.** `LOC`, `VEM` and `ACM` are 3 x N matrices, `[[f64; N]; 3]` (3 rows of
    /// N): column `j` is point `j + 1`, as on the data sheet ("Each column of LOC
    /// represents one measurement point"), and `loc[i][j]` is the data sheet's
    /// `LOC(i+1, j+1)`. Flat values (`set_parameter`, signal names `va.acm(k)`) are row
    /// by row: `(x_1 .. x_N, y_1 .. y_N, z_1 .. z_N)`. An `.ax` file sets `LOC` in the
    /// data sheet's column order with `LOCVA, C(1,1) = x1, y1, z1, x2, ...`.
    ///
    /// Ports: the data sheet's names, lowercase; its mode N is the size `N`. `LOC` is a
    /// parameter (the data sheet marks it as set with the mode), the rest inputs, all
    /// defaulting to 0 (the data sheet gives no defaults).
    pub struct StationAccelerometers<const N: usize> where N in 1..=12 {
        code "VA";
        parameters {
            /// Locations of the measurement points in body axes, one column per point
            loc: [[f64; N]; 3] [m|ft] = 0.0,
        }
        inputs {
            /// Acceleration of body (F/M + G) in body axes
            abc: [f64; 3] [m/s^2|ft/s^2] = 0.0,
            /// Velocity of body in body axes
            uvw: [f64; 3] [m/s|ft/s] = 0.0,
            /// Angular acceleration of body in body axes
            wd: [f64; 3] [rad/s^2] = 0.0,
            /// Angular velocity of body in body axes
            pqr: [f64; 3] [rad/s] = 0.0,
        }
        outputs {
            /// Velocity at the N measurement points, one column per point
            vem: [[f64; N]; 3] [m/s|ft/s],
            /// Acceleration at the N measurement points, one column per point
            acm: [[f64; N]; 3] [m/s^2|ft/s^2],
        }
        equations {
            for j in 0..N {
                let r = [loc[0][j], loc[1][j], loc[2][j]];
                let v = uvw + cross(pqr, r);
                let a = abc + cross(wd, r) + cross(pqr, cross(pqr, r));
                for i in 0..3 {
                    vem[i][j] = v[i];
                    acm[i][j] = a[i];
                }
            }
        }
    }
}
