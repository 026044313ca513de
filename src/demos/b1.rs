//! Benchmark B1 (`shared/benchmarks/B1-fleet.md`): a fleet of N open-loop 747
//! airframes, each with four engines and two gusts, as one model. Until the rigid-body
//! components exist, one copy is one DSL component ([`B1Airframe`]) holding the
//! specification's equations; the fleet is an instance array of it sized at run time
//! ([`Fleet`]). [`HandFleet`] is the same model written in plain Rust, the floor the
//! generated code is measured against.

use crate::component;
use crate::runtime::{Model, ModelError};

component! {
    /// One B1 airframe: the 747 at Etkin's case 3 as a rigid body with constant
    /// nondimensional derivatives, four first-order-lag engines at their arms and a
    /// lateral and a vertical 1 - cosine gust starting at `tst` (spec: B1-fleet.md).
    pub struct B1Airframe {
        parameters {
            /// Gust start time
            tst: f64 [s] = 1.0,
            /// Gust magnitude and length
            mag: f64 [m/s] = 10.0,
            len: f64 [s] = 5.0,
        }
        states {
            /// Attitude quaternion, scalar first
            q: [f64; 4] [-] = [1.0, 0.0, 0.0, 0.0],
            /// Body rates p, q, r
            w: [f64; 3] [rad/s] = 0.0,
            /// Velocity in the nonrotating frame
            vel: [f64; 3] [m/s] = [235.92, 0.0, 0.0],
            /// Position in the nonrotating frame
            pos: [f64; 3] [m] = 0.0,
            /// Engine thrusts
            th: [f64; 4] [N] = 45500.0,
            /// AP's differentiation states for alpha and beta
            af: f64 [rad] = 0.0,
            bf: f64 [rad] = 0.0,
        }
        outputs {
            /// Altitude
            alt: f64 [m],
        }
        equations {
            let m = 288460.0;
            let s = 510.98;
            let b = 59.644;
            let c = 8.3242;
            let ix = 2.4805e7;
            let iy = 4.4867e7;
            let iz = 6.7368e7;
            let izx = -2.1146e6;
            let u0 = 235.92;
            let rho = 2.0 * 8474.0 / (235.92 * 235.92);
            let g = 9.8;
            let tc = 0.05;
            let q0 = q[0];
            let q1 = q[1];
            let q2 = q[2];
            let q3 = q[3];
            let r = [
                [1.0 - 2.0 * (q2 * q2 + q3 * q3), 2.0 * (q1 * q2 - q0 * q3), 2.0 * (q1 * q3 + q0 * q2)],
                [2.0 * (q1 * q2 + q0 * q3), 1.0 - 2.0 * (q1 * q1 + q3 * q3), 2.0 * (q2 * q3 - q0 * q1)],
                [2.0 * (q1 * q3 - q0 * q2), 2.0 * (q2 * q3 + q0 * q1), 1.0 - 2.0 * (q1 * q1 + q2 * q2)],
            ];
            let gust = if t >= tst && t <= tst + len {
                0.5 * mag * (1.0 - cos(2.0 * PI * (t - tst) / len))
            } else {
                0.0
            };
            let rt = transpose(r);
            let ut = rt * vel + rt * [0.0, gust, gust];
            let v = norm(ut);
            let alpha = atan2(ut[2], ut[0]);
            let beta = asin(ut[1] / v);
            let qbar = 0.5 * rho * v * v;
            let alpha_dot = (alpha - af) / tc;
            let beta_dot = (beta - bf) / tc;
            let du = v - u0;
            let kc = c / (2.0 * u0);
            let kb = b / (2.0 * u0);
            let cx = -0.043 - 0.10797 * du / u0 + 0.21928 * alpha;
            let cz = -0.65 - 1.4136 * du / u0 - 4.9199 * alpha + kc * (-5.9215 * w[1] + 5.8947 * alpha_dot);
            let cm = 0.10425 * du / u0 - 1.0233 * alpha + kc * (-23.921 * w[1] - 6.3136 * alpha_dot);
            let cy = -0.87696 * beta;
            let cl = -0.27975 * beta + kb * (-0.32948 * w[0] + 0.30403 * w[2]);
            let cn = 0.19462 * beta + kb * (-0.040735 * w[0] - 0.27367 * w[2]);
            let thrust = th[0] + th[1] + th[2] + th[3];
            let f = qbar * s * [cx, cy, cz] + [thrust, 0.0, 0.0];
            // Engines at (0, y_j, 0), thrust along x: r_j x (T_j, 0, 0) = (0, 0, -y_j T_j).
            let yawing = -(-21.0 * th[0] - 12.0 * th[1] + 12.0 * th[2] + 21.0 * th[3]);
            let moment = qbar * s * [b * cl, c * cm, b * cn] + [0.0, 0.0, yawing];
            // J = [[ix, 0, -izx], [0, iy, 0], [-izx, 0, iz]] and its inverse.
            let jw = [ix * w[0] - izx * w[2], iy * w[1], iz * w[2] - izx * w[0]];
            let rhs = moment - cross(w, jw);
            let det_xz = ix * iz - izx * izx;
            der(q) = 0.5 * qmul(q, [0.0, w[0], w[1], w[2]]) + (1.0 - dot(q, q)) * q;
            der(w) = [
                (iz * rhs[0] + izx * rhs[2]) / det_xz,
                rhs[1] / iy,
                (izx * rhs[0] + ix * rhs[2]) / det_xz,
            ];
            der(vel) = r * f / m + [0.0, 0.0, g];
            der(pos) = vel;
            der(th) = [
                (0.65 * 70000.0 - th[0]) / 1.0,
                (0.65 * 70000.0 - th[1]) / 1.0,
                (0.65 * 70000.0 - th[2]) / 1.0,
                (0.65 * 70000.0 - th[3]) / 1.0,
            ];
            der(af) = alpha_dot;
            der(bf) = beta_dot;
            alt = -pos[2];
        }
    }
}

crate::model! {
    /// The fleet: as many airframes as the vector holds.
    pub struct Fleet { copies: Vec<B1Airframe> }
    connect {}
}

/// Gust start of copy `i`: `1 + 0.5 (i mod 7)` s.
pub fn gust_start(i: usize) -> f64 {
    1.0 + 0.5 * (i % 7) as f64
}

/// The fleet of `n` copies, each with its gust start.
pub fn fleet(n: usize) -> Result<Model<Fleet>, ModelError> {
    let copies = (0..n)
        .map(|i| B1Airframe {
            tst: gust_start(i),
            ..B1Airframe::default()
        })
        .collect();
    Fleet { copies }.build()
}

/// States per copy.
pub const STATES: usize = 19;

/// Body to nonrotating frame from the attitude quaternion (scalar first).
fn rotation(q0: f64, q1: f64, q2: f64, q3: f64) -> [[f64; 3]; 3] {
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

/// Copy `i`'s 1 - cosine gust (10 m/s over 5 s from its start) at `t`.
fn gust_at(i: usize, t: f64) -> f64 {
    let tst = gust_start(i);
    if t >= tst && t <= tst + 5.0 {
        0.5 * 10.0 * (1.0 - (2.0 * std::f64::consts::PI * (t - tst) / 5.0).cos())
    } else {
        0.0
    }
}

/// The same fleet written by hand in plain Rust: the floor for the derivative. The
/// states of copy `i` are `x[19 i .. 19 i + 19]` in the specification's order
/// (q, w, VEL, POS, T1..T4, a_f, b_f), as in [`Fleet`].
#[derive(Debug, Clone)]
pub struct HandFleet {
    pub n: usize,
}

impl HandFleet {
    /// `dx = f(t, x)` of copy `i`.
    pub fn copy_rhs(i: usize, t: f64, x: &[f64], dx: &mut [f64]) {
        let (m, s, b, c) = (288460.0, 510.98, 59.644, 8.3242);
        let (ix, iy, iz, izx) = (2.4805e7, 4.4867e7, 6.7368e7, -2.1146e6);
        let u0 = 235.92;
        let rho = 2.0 * 8474.0 / (235.92 * 235.92);
        let (g, tc) = (9.8, 0.05);
        let (q0, q1, q2, q3) = (x[0], x[1], x[2], x[3]);
        let (p, qr, rr) = (x[4], x[5], x[6]);
        let vel = [x[7], x[8], x[9]];
        let th = [x[13], x[14], x[15], x[16]];
        let (af, bf) = (x[17], x[18]);
        let r = rotation(q0, q1, q2, q3);
        let gust = gust_at(i, t);
        let wind = [vel[0], vel[1] + gust, vel[2] + gust];
        let ut: [f64; 3] =
            std::array::from_fn(|k| r[0][k] * wind[0] + r[1][k] * wind[1] + r[2][k] * wind[2]);
        let v = (ut[0] * ut[0] + ut[1] * ut[1] + ut[2] * ut[2]).sqrt();
        let alpha = ut[2].atan2(ut[0]);
        let beta = (ut[1] / v).asin();
        let qbar = 0.5 * rho * v * v;
        let alpha_dot = (alpha - af) / tc;
        let beta_dot = (beta - bf) / tc;
        let du = v - u0;
        let (kc, kb) = (c / (2.0 * u0), b / (2.0 * u0));
        let cx = -0.043 - 0.10797 * du / u0 + 0.21928 * alpha;
        let cz =
            -0.65 - 1.4136 * du / u0 - 4.9199 * alpha + kc * (-5.9215 * qr + 5.8947 * alpha_dot);
        let cm = 0.10425 * du / u0 - 1.0233 * alpha + kc * (-23.921 * qr - 6.3136 * alpha_dot);
        let cy = -0.87696 * beta;
        let cl = -0.27975 * beta + kb * (-0.32948 * p + 0.30403 * rr);
        let cn = 0.19462 * beta + kb * (-0.040735 * p - 0.27367 * rr);
        let thrust = th[0] + th[1] + th[2] + th[3];
        let f = [qbar * s * cx + thrust, qbar * s * cy, qbar * s * cz];
        let yawing = 21.0 * th[0] + 12.0 * th[1] - 12.0 * th[2] - 21.0 * th[3];
        let moment = [
            qbar * s * b * cl,
            qbar * s * c * cm,
            qbar * s * b * cn + yawing,
        ];
        let jw = [ix * p - izx * rr, iy * qr, iz * rr - izx * p];
        let rhs = [
            moment[0] - (qr * jw[2] - rr * jw[1]),
            moment[1] - (rr * jw[0] - p * jw[2]),
            moment[2] - (p * jw[1] - qr * jw[0]),
        ];
        let det_xz = ix * iz - izx * izx;
        let norm_error = 1.0 - (q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3);
        dx[0] = 0.5 * (-q1 * p - q2 * qr - q3 * rr) + norm_error * q0;
        dx[1] = 0.5 * (q0 * p + q2 * rr - q3 * qr) + norm_error * q1;
        dx[2] = 0.5 * (q0 * qr + q3 * p - q1 * rr) + norm_error * q2;
        dx[3] = 0.5 * (q0 * rr + q1 * qr - q2 * p) + norm_error * q3;
        dx[4] = (iz * rhs[0] + izx * rhs[2]) / det_xz;
        dx[5] = rhs[1] / iy;
        dx[6] = (izx * rhs[0] + ix * rhs[2]) / det_xz;
        for k in 0..3 {
            dx[7 + k] = (r[k][0] * f[0] + r[k][1] * f[1] + r[k][2] * f[2]) / m;
            dx[10 + k] = vel[k];
        }
        dx[9] += g;
        for j in 0..4 {
            dx[13 + j] = 0.65 * 70000.0 - th[j];
        }
        dx[17] = alpha_dot;
        dx[18] = beta_dot;
    }

    /// `jac[row][col] = d f_row / d x_col` of copy `i`, by the chain rule written out:
    /// the quaternion and the velocity reach the forces only through the air-relative
    /// velocity `ut`, so their columns are carried as gradients over those seven
    /// states (`q0..q3`, `VEL`) through `ut`, `V`, alpha and beta; every other column
    /// is a partial read off the equations. Writes every entry that can be non-zero and
    /// leaves the others as they are: zero the block once.
    pub fn copy_jacobian(i: usize, t: f64, x: &[f64], jac: &mut [[f64; STATES]; STATES]) {
        let (m, s, b, c) = (288460.0, 510.98, 59.644, 8.3242);
        let (ix, iy, iz, izx) = (2.4805e7, 4.4867e7, 6.7368e7, -2.1146e6);
        let u0 = 235.92;
        let rho = 2.0 * 8474.0 / (235.92 * 235.92);
        let tc = 0.05;
        let (q0, q1, q2, q3) = (x[0], x[1], x[2], x[3]);
        let (p, qr, rr) = (x[4], x[5], x[6]);
        let vel = [x[7], x[8], x[9]];
        let af = x[17];
        let r = rotation(q0, q1, q2, q3);
        // d r / d q_a, a = 0..3
        let dr = [
            [
                [0.0, -2.0 * q3, 2.0 * q2],
                [2.0 * q3, 0.0, -2.0 * q1],
                [-2.0 * q2, 2.0 * q1, 0.0],
            ],
            [
                [0.0, 2.0 * q2, 2.0 * q3],
                [2.0 * q2, -4.0 * q1, -2.0 * q0],
                [2.0 * q3, 2.0 * q0, -4.0 * q1],
            ],
            [
                [-4.0 * q2, 2.0 * q1, 2.0 * q0],
                [2.0 * q1, 0.0, 2.0 * q3],
                [-2.0 * q0, 2.0 * q3, -4.0 * q2],
            ],
            [
                [-4.0 * q3, -2.0 * q0, 2.0 * q1],
                [2.0 * q0, -4.0 * q3, 2.0 * q2],
                [2.0 * q1, 2.0 * q2, 0.0],
            ],
        ];
        let gust = gust_at(i, t);
        let wind = [vel[0], vel[1] + gust, vel[2] + gust];
        let ut: [f64; 3] =
            std::array::from_fn(|k| r[0][k] * wind[0] + r[1][k] * wind[1] + r[2][k] * wind[2]);
        // Gradients over the funnel states FUNNEL[n]: ut first, then what ut makes.
        const FUNNEL: [usize; 7] = [0, 1, 2, 3, 7, 8, 9];
        // The columns the force and moment depend on: all but the position and b_f.
        const ACTIVE: [usize; 15] = [0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 13, 14, 15, 16, 17];
        let dut: [[f64; 7]; 3] = std::array::from_fn(|k| {
            std::array::from_fn(|n| match n {
                0..=3 => dr[n][0][k] * wind[0] + dr[n][1][k] * wind[1] + dr[n][2][k] * wind[2],
                _ => r[n - 4][k],
            })
        });
        let through_ut = |weights: [f64; 3]| -> [f64; 7] {
            std::array::from_fn(|n| {
                weights[0] * dut[0][n] + weights[1] * dut[1][n] + weights[2] * dut[2][n]
            })
        };
        let v = (ut[0] * ut[0] + ut[1] * ut[1] + ut[2] * ut[2]).sqrt();
        let alpha = ut[2].atan2(ut[0]);
        let sine_beta = ut[1] / v;
        let beta = sine_beta.asin();
        let dv = through_ut([ut[0] / v, ut[1] / v, ut[2] / v]);
        let h = ut[0] * ut[0] + ut[2] * ut[2];
        let dalpha = through_ut([-ut[2] / h, 0.0, ut[0] / h]);
        // beta = asin(ut1 / V): (e1 - sin(beta) dV/dut) / (V cos(beta))
        let k_beta = 1.0 / (v * (1.0 - sine_beta * sine_beta).sqrt());
        let dbeta = through_ut([
            -sine_beta * ut[0] / v * k_beta,
            (1.0 - sine_beta * ut[1] / v) * k_beta,
            -sine_beta * ut[2] / v * k_beta,
        ]);
        let qbar = 0.5 * rho * v * v;
        let qs = qbar * s;
        let dqs_dv = rho * v * s;
        let alpha_dot = (alpha - af) / tc;
        let du = v - u0;
        let (kc, kb) = (c / (2.0 * u0), b / (2.0 * u0));
        let cx = -0.043 - 0.10797 * du / u0 + 0.21928 * alpha;
        let cz =
            -0.65 - 1.4136 * du / u0 - 4.9199 * alpha + kc * (-5.9215 * qr + 5.8947 * alpha_dot);
        let cm = 0.10425 * du / u0 - 1.0233 * alpha + kc * (-23.921 * qr - 6.3136 * alpha_dot);
        let cy = -0.87696 * beta;
        let cl = -0.27975 * beta + kb * (-0.32948 * p + 0.30403 * rr);
        let cn = 0.19462 * beta + kb * (-0.040735 * p - 0.27367 * rr);
        let f = [qs * cx + x[13] + x[14] + x[15] + x[16], qs * cy, qs * cz];
        // Partials of the force and moment by V, alpha and beta, and the direct ones.
        let f_v = [
            dqs_dv * cx - qs * 0.10797 / u0,
            dqs_dv * cy,
            dqs_dv * cz - qs * 1.4136 / u0,
        ];
        let f_alpha = [qs * 0.21928, 0.0, qs * (-4.9199 + kc * 5.8947 / tc)];
        let f_beta = [0.0, -qs * 0.87696, 0.0];
        let m_v = [
            dqs_dv * b * cl,
            dqs_dv * c * cm + qs * c * 0.10425 / u0,
            dqs_dv * b * cn,
        ];
        let m_alpha = [0.0, qs * c * (-1.0233 - kc * 6.3136 / tc), 0.0];
        let m_beta = [qs * b * -0.27975, 0.0, qs * b * 0.19462];
        let mut df = [[0.0; STATES]; 3];
        let mut dm = [[0.0; STATES]; 3];
        for k in 0..3 {
            for (n, &col) in FUNNEL.iter().enumerate() {
                df[k][col] = f_v[k] * dv[n] + f_alpha[k] * dalpha[n] + f_beta[k] * dbeta[n];
                dm[k][col] = m_v[k] * dv[n] + m_alpha[k] * dalpha[n] + m_beta[k] * dbeta[n];
            }
        }
        df[0][13..17].fill(1.0);
        df[2][5] = qs * kc * -5.9215;
        df[2][17] = qs * kc * -5.8947 / tc;
        dm[0][4] = qs * b * kb * -0.32948;
        dm[0][6] = qs * b * kb * 0.30403;
        dm[1][5] = qs * c * kc * -23.921;
        dm[1][17] = qs * c * kc * 6.3136 / tc;
        dm[2][4] = qs * b * kb * -0.040735;
        dm[2][6] = qs * b * kb * -0.27367;
        for (j, arm) in [(13, 21.0), (14, 12.0), (15, -12.0), (16, -21.0)] {
            dm[2][j] = arm;
        }
        // rhs = M - w x (J w): its partials by the rates, on top of dM.
        let mut drhs = dm;
        drhs[0][4] += qr * izx;
        drhs[0][5] += -(iz * rr - izx * p) + iy * rr;
        drhs[0][6] += -qr * iz + iy * qr;
        drhs[1][4] += -rr * ix + iz * rr - 2.0 * izx * p;
        drhs[1][6] += -ix * p + 2.0 * izx * rr + iz * p;
        drhs[2][4] += -iy * qr + ix * qr;
        drhs[2][5] += -iy * p + ix * p - izx * rr;
        drhs[2][6] += -qr * izx;
        // der(q) = 0.5 Omega(w) q + (1 - |q|^2) q
        let q = [q0, q1, q2, q3];
        let omega = [
            [0.0, -p, -qr, -rr],
            [p, 0.0, rr, -qr],
            [qr, -rr, 0.0, p],
            [rr, qr, -p, 0.0],
        ];
        let norm_error = 1.0 - (q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3);
        let by_rates = [[-q1, -q2, -q3], [q0, -q3, q2], [q3, q0, -q1], [-q2, q1, q0]];
        for a in 0..4 {
            for n in 0..4 {
                let own = if a == n { norm_error } else { 0.0 };
                jac[a][n] = 0.5 * omega[a][n] + own - 2.0 * q[n] * q[a];
            }
            for k in 0..3 {
                jac[a][4 + k] = 0.5 * by_rates[a][k];
            }
        }
        // der(w) = J^-1 rhs (J's x-z block inverted by its determinant)
        let det_xz = ix * iz - izx * izx;
        for col in ACTIVE {
            jac[4][col] = (iz * drhs[0][col] + izx * drhs[2][col]) / det_xz;
            jac[5][col] = drhs[1][col] / iy;
            jac[6][col] = (izx * drhs[0][col] + ix * drhs[2][col]) / det_xz;
        }
        // der(VEL) = r f / m: r's own dependence on q, then the force's
        for k in 0..3 {
            for col in ACTIVE {
                jac[7 + k][col] =
                    (r[k][0] * df[0][col] + r[k][1] * df[1][col] + r[k][2] * df[2][col]) / m;
            }
            for (a, dr_a) in dr.iter().enumerate() {
                jac[7 + k][a] += (dr_a[k][0] * f[0] + dr_a[k][1] * f[1] + dr_a[k][2] * f[2]) / m;
            }
            jac[10 + k][7 + k] = 1.0;
        }
        for (j, row) in jac.iter_mut().enumerate().take(17).skip(13) {
            row[j] = -1.0;
        }
        // der(a_f) = (alpha - a_f) / tc, der(b_f) = (beta - b_f) / tc
        for (n, &col) in FUNNEL.iter().enumerate() {
            jac[17][col] = dalpha[n] / tc;
            jac[18][col] = dbeta[n] / tc;
        }
        jac[17][17] = -1.0 / tc;
        jac[18][18] = -1.0 / tc;
    }

    /// The fleet's df/dx in the order of `pattern` (the model's compressed columns):
    /// each copy's dense block by [`HandFleet::copy_jacobian`], read at its entries
    /// (every copy's block has copy 0's layout, one run of the values).
    pub fn jacobian_values(
        &self,
        t: f64,
        x: &[f64],
        pattern: &crate::runtime::SparsityPattern,
        values: &mut [f64],
    ) {
        // Where each of a copy's pattern entries lies in its row-major block.
        let mut layout: Vec<usize> = Vec::new();
        for (col, bounds) in pattern.col_ptr[..=STATES].windows(2).enumerate() {
            for &row in &pattern.row_idx[bounds[0]..bounds[1]] {
                layout.push(row * STATES + col);
            }
        }
        let mut block = [[0.0; STATES]; STATES];
        for (i, xi) in x.chunks_exact(STATES).enumerate().take(self.n) {
            Self::copy_jacobian(i, t, xi, &mut block);
            let flat = block.as_flattened();
            let start = pattern.col_ptr[i * STATES];
            for (value, &k) in values[start..start + layout.len()].iter_mut().zip(&layout) {
                *value = flat[k];
            }
        }
    }

    /// `dx = f(t, x)` of the whole fleet.
    pub fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        for (i, (xi, dxi)) in x
            .chunks_exact(STATES)
            .zip(dx.chunks_exact_mut(STATES))
            .enumerate()
            .take(self.n)
        {
            Self::copy_rhs(i, t, xi, dxi);
        }
    }
}
