//! LL: linear, small-perturbation longitudinal equations of motion.

use ae_macros::component;

component! {
    /// Linear longitudinal equations of motion of a rigid body about a flight
    /// condition (EASY5 AE component **LL**; Etkin & Reid, pp. 112, 118, 229).
    ///
    /// With `ST = (DU, W, Q, DT)`:
    ///
    /// `d ST/dt = A (ST + (WM1, WM3, 0, 0)) + B (DE, DP)`
    ///
    /// If any element of `a` or `b` is non-zero, the supplied matrices are used;
    /// otherwise A and B are computed from the flight condition, dimensions and
    /// nondimensional derivatives:
    ///
    /// ```text
    /// Xu = QS/U0 Cxu   Zu = QS/U0 Czu   Mu = QSc/U0 Cmu
    /// Xw = QS/U0 Cxa   Zw = QS/U0 Cza   Mw = QSc/U0 Cma
    /// Zq = QSc/(2U0) Czq               Mq = QSc^2/(2U0) Cmq
    /// Zwd = QSc/(2U0^2) Czad           Mwd = QSc^2/(2U0^2) Cmad
    /// Xe = QS Cxde  Ze = QS Czde  Me = QSc Cmde
    /// A = [ Xu/m              Xw/m              0                   -g cos th0
    ///       Zu/(m-Zwd)        Zw/(m-Zwd)        (Zq+mU0)/(m-Zwd)    -mg sin th0/(m-Zwd)
    ///       (Mu+Mwd Zu/(m-Zwd))/Iy  (Mw+Mwd Zw/(m-Zwd))/Iy  (Mq+Mwd(Zq+mU0)/(m-Zwd))/Iy  -Mwd mg sin th0/(Iy(m-Zwd))
    ///       0  0  1  0 ]
    /// B = [ Xe/m  Xp/m ; Ze/(m-Zwd)  Zp/(m-Zwd) ; Me/Iy + Mwd Ze/(Iy(m-Zwd))  Mp/Iy + Mwd Zp/(Iy(m-Zwd)) ; 0 0 ]
    /// ```
    ///
    /// Mass, speed, gravity, area, length and inertia are positive (the equations divide
    /// by them): other values are refused when set. The pitch angle takes any value.
    ///
    /// `alp` is the aerodynamic angle of attack `(W + WM3)/U0`; `nz` the load factor
    /// increment about trim, `(U0 Q - WD)/g` (positive up).
    pub struct LinearLongitudinal {
        code "LL";
        parameters {
            /// Mass of body
            mas: f64 [kg] = 288460.0 where > 0.0,
            /// Forward velocity at this flight condition
            u0: f64 [m/s] = 235.92 where > 0.0,
            /// Pitch angle at this flight condition
            th0: f64 [rad] = 0.0,
            /// Gravity
            g: f64 [m/s^2] = 9.8 where > 0.0,
            /// Aerodynamic reference area
            s: f64 [m^2] = 510.98 where > 0.0,
            /// Aerodynamic reference length (cbar)
            cbr: f64 [m] = 8.3242 where > 0.0,
            /// Pitch moment of inertia
            iyy: f64 [kg*m^2] = 4.4867e7 where > 0.0,
        }
        inputs {
            /// Elevator angle
            de: f64 [rad] = 0.0,
            /// Throttle position
            dp: f64 [-] = 0.0,
            /// Wind acting on body
            wm: [f64; 3] [m/s] = 0.0,
            /// Characteristic matrix (all zero: computed from the derivatives)
            a: [[f64; 4]; 4] [-] = 0.0,
            /// Control matrix (all zero: computed from the derivatives)
            b: [[f64; 2]; 4] [-] = 0.0,
            /// Dynamic pressure
            qbr: f64 [N/m^2] = 8474.0,
            /// Cxu, nondimensional aero derivative
            cxu: f64 [-] = 0.0,
            /// Cx alpha
            cxa: f64 [-] = 0.0,
            /// Cm alpha-dot
            mad: f64 [-] = 0.0,
            /// Cz alpha-dot
            zad: f64 [-] = 0.0,
            /// Czu
            czu: f64 [-] = 0.0,
            /// Cz alpha
            cza: f64 [-] = 0.0,
            /// Czq
            czq: f64 [-] = 0.0,
            /// Cmu
            cmu: f64 [-] = 0.0,
            /// Cm alpha
            cma: f64 [-] = 0.0,
            /// Cmq
            cmq: f64 [-] = 0.0,
            /// Cx delta-elevator
            xde: f64 [-] = 0.0,
            /// Cz delta-elevator
            zde: f64 [-] = 0.0,
            /// Cm delta-elevator
            mde: f64 [-] = 0.0,
            /// Longitudinal propulsion force per unit throttle
            xdp: f64 [N] = 0.0,
            /// Vertical propulsion force per unit throttle
            zdp: f64 [N] = 0.0,
            /// Propulsion moment about y-axis per unit throttle
            mdp: f64 [N*m] = 0.0,
        }
        states {
            /// DU, W, Q, DT
            st: [f64; 4] [-] = 0.0,
        }
        outputs {
            /// Incremental forward velocity (x-body)
            du: f64 [m/s],
            /// Rate of change of DU
            dud: f64 [m/s^2],
            /// Velocity in z-body direction
            w: f64 [m/s],
            /// Rate of change of W
            wd: f64 [m/s^2],
            /// Angle of attack
            alp: f64 [rad],
            /// Pitch rate
            q: f64 [rad/s],
            /// Rate of change of Q
            qd: f64 [rad/s^2],
            /// Incremental pitch angle
            dt: f64 [rad],
            /// Load factor increment about trim
            nz: f64 [-],
        }
        equations {
            let qs = qbr * s;
            let xu = qs / u0 * cxu;
            let zu = qs / u0 * czu;
            let mu = qs * cbr / u0 * cmu;
            let xw = qs / u0 * cxa;
            let zw = qs / u0 * cza;
            let mw = qs * cbr / u0 * cma;
            let zq = 0.5 * qs * cbr / u0 * czq;
            let mq = 0.5 * qs * cbr * cbr / u0 * cmq;
            let zwd = 0.5 * qs * cbr / (u0 * u0) * zad;
            let mwd = 0.5 * qs * cbr * cbr / (u0 * u0) * mad;
            let mz = mas - zwd;
            let zq_mu0 = zq + mas * u0;
            let weight_sin = mas * g * sin(th0);
            let computed_a = [
                [xu / mas, xw / mas, 0.0, -g * cos(th0)],
                [zu / mz, zw / mz, zq_mu0 / mz, -weight_sin / mz],
                [
                    (mu + mwd * zu / mz) / iyy,
                    (mw + mwd * zw / mz) / iyy,
                    (mq + mwd * zq_mu0 / mz) / iyy,
                    -mwd * weight_sin / (iyy * mz),
                ],
                [0.0, 0.0, 1.0, 0.0],
            ];
            let xe = qs * xde;
            let ze = qs * zde;
            let me = qs * cbr * mde;
            let computed_b = [
                [xe / mas, xdp / mas],
                [ze / mz, zdp / mz],
                [me / iyy + mwd * ze / (iyy * mz), mdp / iyy + mwd * zdp / (iyy * mz)],
                [0.0, 0.0],
            ];
            let supplied = sum(abs(a)) + sum(abs(b)) > 0.0;
            let am = if supplied { a } else { computed_a };
            let bm = if supplied { b } else { computed_b };
            let relative = [st[0] + wm[0], st[1] + wm[2], st[2], st[3]];
            let rates = am * relative + bm * [de, dp];
            der(st) = rates;
            du = st[0];
            dud = rates[0];
            w = st[1];
            wd = rates[1];
            alp = relative[1] / u0;
            q = st[2];
            qd = rates[2];
            dt = st[3];
            nz = (u0 * st[2] - rates[1]) / g;
        }
    }
}
