//! LD: linear, small-perturbation lateral-directional equations of motion.

use ae_macros::component;

component! {
    /// Linear lateral-directional equations of motion of a rigid body about a flight
    /// condition (EASY5 AE component **LD**; Etkin & Reid, pp. 113, 118, 244).
    ///
    /// With `STA = (V, P, R, PHI)`:
    ///
    /// `d STA/dt = A (STA + (WM2, 0, 0, 0)) + B (DA, DR)`
    ///
    /// If any element of `a` or `b` is non-zero, the supplied matrices are used;
    /// otherwise they are computed from the flight condition, dimensions and
    /// nondimensional derivatives:
    ///
    /// ```text
    /// Yv = QS/U0 Cyb   Lv = QSb/U0 Clb   Nv = QSb/U0 Cnb
    /// Yp = QSb/(2U0) Cyp   Lp = QSb^2/(2U0) Clp   Np = QSb^2/(2U0) Cnp   (r likewise)
    /// Y_d = QS Cy_d   L_d = QSb Cl_d   N_d = QSb Cn_d   (d = aileron, rudder)
    /// I'x = (Ixx Izz - Izx^2)/Izz   I'z = (Ixx Izz - Izx^2)/Ixx   I'zx = Izx/(Ixx Izz - Izx^2)
    /// A = [ Yv/m            Yp/m            Yr/m - U0        g cos th0
    ///       Lv/I'x+I'zx Nv  Lp/I'x+I'zx Np  Lr/I'x+I'zx Nr   0
    ///       I'zx Lv+Nv/I'z  I'zx Lp+Np/I'z  I'zx Lr+Nr/I'z   0
    ///       0               1               tan th0          0 ]
    /// B = [ Y_d/m ; L_d/I'x + I'zx N_d ; I'zx L_d + N_d/I'z ; 0 ]  per control
    /// ```
    ///
    /// Mass, speed, gravity, the moments of inertia, area and span are positive (the
    /// equations divide by them): other values are refused when set. The product of
    /// inertia `izx` and the pitch angle take any sign (appendix C's 747 has
    /// `Izx = -2.1146e6 kg m^2`).
    ///
    /// `bet` is the aerodynamic sideslip `(V + WM2)/U0`; `phd` the roll-angle rate.
    pub struct LinearLateral {
        code "LD";
        parameters {
            /// Mass of body
            mas: f64 [kg] = 288460.0 where > 0.0,
            /// Forward velocity at this flight condition
            u0: f64 [m/s] = 235.92 where > 0.0,
            /// Pitch angle at this flight condition
            th0: f64 [rad] = 0.0,
            /// Gravity
            g: f64 [m/s^2] = 9.8 where > 0.0,
            /// Moment of inertia about x-body
            ixx: f64 [kg*m^2] = 2.4805e7 where > 0.0,
            /// Moment of inertia about z-body
            izz: f64 [kg*m^2] = 6.7368e7 where > 0.0,
            /// Z-X product of inertia
            izx: f64 [kg*m^2] = -2.1146e6,
            /// Aerodynamic reference area
            s: f64 [m^2] = 510.98 where > 0.0,
            /// Aerodynamic reference length (span)
            brf: f64 [m] = 59.644 where > 0.0,
        }
        inputs {
            /// Aileron angle
            da: f64 [rad] = 0.0,
            /// Rudder angle
            dr: f64 [rad] = 0.0,
            /// Wind acting on body
            wm: [f64; 3] [m/s] = 0.0,
            /// Characteristic matrix (all zero: computed from the derivatives)
            a: [[f64; 4]; 4] [-] = 0.0,
            /// Control matrix (all zero: computed from the derivatives)
            b: [[f64; 2]; 4] [-] = 0.0,
            /// Dynamic pressure
            qbr: f64 [N/m^2] = 8474.0,
            /// Cy beta
            cyb: f64 [-] = 0.0,
            /// Cyp
            cyp: f64 [-] = 0.0,
            /// Cyr
            cyr: f64 [-] = 0.0,
            /// Cy delta-aileron
            yda: f64 [-] = 0.0,
            /// Cy delta-rudder
            ydr: f64 [-] = 0.0,
            /// Cl beta
            clb: f64 [-] = 0.0,
            /// Clp
            clp: f64 [-] = 0.0,
            /// Clr
            clr: f64 [-] = 0.0,
            /// Cl delta-aileron
            lda: f64 [-] = 0.0,
            /// Cl delta-rudder
            ldr: f64 [-] = 0.0,
            /// Cn beta
            cnb: f64 [-] = 0.0,
            /// Cnp
            cnp: f64 [-] = 0.0,
            /// Cnr
            cnr: f64 [-] = 0.0,
            /// Cn delta-aileron
            nda: f64 [-] = 0.0,
            /// Cn delta-rudder
            ndr: f64 [-] = 0.0,
        }
        states {
            /// V, P, R, PHI
            sta: [f64; 4] [-] = 0.0,
        }
        outputs {
            /// Velocity in y-body direction
            v: f64 [m/s],
            /// Rate of change of V
            vd: f64 [m/s^2],
            /// Angular velocity about x-body
            p: f64 [rad/s],
            /// Rate of change of P
            pd: f64 [rad/s^2],
            /// Angular velocity about z-body
            r: f64 [rad/s],
            /// Rate of change of R
            rd: f64 [rad/s^2],
            /// Roll angle
            phi: f64 [rad],
            /// Roll-angle rate
            phd: f64 [rad/s],
            /// Angle of sideslip
            bet: f64 [rad],
        }
        equations {
            let qs = qbr * s;
            let qsb = qs * brf;
            let half_b_u0 = 0.5 * brf / u0;
            let yv = qs / u0 * cyb;
            let lv = qsb / u0 * clb;
            let nv = qsb / u0 * cnb;
            let yp = qs * half_b_u0 * cyp;
            let lp = qsb * half_b_u0 * clp;
            let np = qsb * half_b_u0 * cnp;
            let yr = qs * half_b_u0 * cyr;
            let lr = qsb * half_b_u0 * clr;
            let nr = qsb * half_b_u0 * cnr;
            let det = ixx * izz - izx * izx;
            let ixp = det / izz;
            let izp = det / ixx;
            let izxp = izx / det;
            let computed_a = [
                [yv / mas, yp / mas, yr / mas - u0, g * cos(th0)],
                [lv / ixp + izxp * nv, lp / ixp + izxp * np, lr / ixp + izxp * nr, 0.0],
                [izxp * lv + nv / izp, izxp * lp + np / izp, izxp * lr + nr / izp, 0.0],
                [0.0, 1.0, tan(th0), 0.0],
            ];
            let ya = qs * yda;
            let la = qsb * lda;
            let na = qsb * nda;
            let yr_d = qs * ydr;
            let lr_d = qsb * ldr;
            let nr_d = qsb * ndr;
            let computed_b = [
                [ya / mas, yr_d / mas],
                [la / ixp + izxp * na, lr_d / ixp + izxp * nr_d],
                [izxp * la + na / izp, izxp * lr_d + nr_d / izp],
                [0.0, 0.0],
            ];
            let supplied = sum(abs(a)) + sum(abs(b)) > 0.0;
            let am = if supplied { a } else { computed_a };
            let bm = if supplied { b } else { computed_b };
            let relative = [sta[0] + wm[1], sta[1], sta[2], sta[3]];
            let rates = am * relative + bm * [da, dr];
            der(sta) = rates;
            v = sta[0];
            vd = rates[0];
            p = sta[1];
            pd = rates[1];
            r = sta[2];
            rd = rates[2];
            phi = sta[3];
            phd = rates[3];
            bet = relative[0] / u0;
        }
    }
}
