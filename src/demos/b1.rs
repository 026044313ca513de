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
        let r = [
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
        ];
        let tst = gust_start(i);
        let gust = if t >= tst && t <= tst + 5.0 {
            0.5 * 10.0 * (1.0 - (2.0 * std::f64::consts::PI * (t - tst) / 5.0).cos())
        } else {
            0.0
        };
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
