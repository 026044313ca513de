//! AF: aerodynamic forces and moments from nondimensional derivatives.

use ae_macros::library;

library! {
    /// Body-to-wind direction cosine matrix: `v_wind = T v_body`, the body axes rotated
    /// by `alp` about y (to the stability axes), then by `bet` about the new z
    /// (Etkin & Reid, 1996, wind axes): `T UT = (VB, 0, 0)`.
    fn body_to_wind(alp, bet) = [
        [cos(bet) * cos(alp), sin(bet), cos(bet) * sin(alp)],
        [-sin(bet) * cos(alp), cos(bet), -sin(bet) * sin(alp)],
        [-sin(alp), 0.0, cos(alp)],
    ];

    component! {
        /// Aerodynamic forces and moments (EASY5 AE component **AF**) from
        /// nondimensional derivatives, dimensionalised as in Etkin's general case
        /// (Etkin & Reid, 1996, p. 116; the data sheet's equations):
        ///
        /// ```text
        /// FX = Q S (CXA ALP + CXU DU/U0 + XDE DE + CXO) + Q S CBR/(2 U0) XAD ALD
        /// FY = Q S (CYB BET + YDA DA + YDR DR) + Q S B/(2 U0) (CYP P + CYR R + YBD BED)
        /// FZ = Q S (CZA ALP + CZU DU/U0 + ZDE DE + CZO) + Q S CBR/(2 U0) (CZQ Q + ZAD ALD)
        /// MX = Q S B (CLB BET + LDA DA + LDR DR) + Q S B B/(2 U0) (CLP P + CLR R + LBD BED)
        /// MY = Q S CBR (CMA ALP + CMU DU/U0 + MDE DE + CMO) + Q S CBR CBR/(2 U0) (CMQ Q + MAD ALD)
        /// MZ = Q S B (CNB BET + NDA DA + NDR DR) + Q S B B/(2 U0) (CNP P + CNR R + NBD BED)
        /// ```
        ///
        /// with `Q = QBR`, `(P, Q, R)` the body rates `PQR` and `DU = VB - UU0` the
        /// perturbation in forward speed. (The extracted data sheet repeats the Y
        /// terms in `FZ` and the control terms of `MY` in `MZ`; the terms above are the
        /// ones its own lists of derivatives and Etkin's equations give.) The
        /// derivatives are per radian of `ALP`, `BET`, the controls and the
        /// nondimensional rates `P B/(2 U0)`, `R B/(2 U0)`, `Q CBR/(2 U0)`,
        /// `ALD CBR/(2 U0)`, `BED B/(2 U0)`, and per unit `DU/U0`, as appendix C and
        /// LO/LA tabulate them. (The data sheet prints units of 1/(rad/sec) and
        /// 1/(m/sec) for the rate and speed derivatives, which its own equations do
        /// not bear out.) `CXO`, `CZO`, `CMO` are the trim coefficients (the
        /// data sheet's "trim condition"): with every perturbation zero, `FAB = Q S
        /// (CXO, 0, CZO)` and `MAB = (0, Q S CBR CMO, 0)`.
        ///
        /// **Axes** (`AXS`). 0 (the default): the derivatives are in body axes and the
        /// equations give the body-axis forces and moments directly. Any other value:
        /// the derivatives are in wind axes (`CXA` is then `-CD_alpha`, `CZA` is
        /// `-CL_alpha`, and so on). AF forms the body-to-wind transformation `T` from
        /// `ALP` and `BET` (Etkin & Reid's wind axes, the x-axis along the relative wind):
        ///
        /// ```text
        /// T = [  cos(BET) cos(ALP)   sin(BET)   cos(BET) sin(ALP)
        ///       -sin(BET) cos(ALP)   cos(BET)  -sin(BET) sin(ALP)
        ///       -sin(ALP)            0          cos(ALP)          ]
        /// ```
        ///
        /// takes the rates to wind axes, `(P, Q, R)_w = T PQR`, evaluates the
        /// equations with them, and takes the forces and moments back to body axes:
        /// `FAB = T' F_w`, `MAB = T' M_w` (the data sheet's description). `ALP`, `BET`,
        /// their rates, `DU` and the controls are the same in both axis systems. Any
        /// integer is accepted, as the data sheet's "other = wind axes" says.
        ///
        /// **Trim speed** (`UU0`). The data sheet's `UU0` is an internal continuous
        /// state that "captures the initial forward velocity", `DU = VB - UU0`. Here
        /// it is the output `uu0 = U0`, the trim forward velocity: a state that never
        /// changes would add a zero eigenvalue to every linear model, and the
        /// equations cannot read an input in an initial value. For a run started at
        /// trim, as the guide's example 5 and B1-fleet.md's `du = V - U0`, the two are
        /// the same; to measure `DU` from another speed, set `U0` to it.
        ///
        /// The input `UVW` (body velocity, from RB) is on the data sheet and accepted,
        /// but the equations do not read it: the speed, angles and dynamic pressure
        /// come from AP's `VB`, `ALP`, `BET`, `QBR`, which include the wind.
        ///
        /// Ports: the data sheet's names, lowercase. Inputs `alp`, `ald`, `bet`,
        /// `bed`, `qbr`, `vb` connect by name from AP, `pqr` and `uvw` from RB, the
        /// longitudinal derivatives from LO (`cxa` .. `cmo`, all seventeen) and the
        /// lateral ones from LA (fifteen: LA has no beta-dot derivatives, so `ybd`,
        /// `lbd`, `nbd` keep their default 0 unless set). Unconnected, every
        /// derivative is 0 and the flight condition is appendix C case 3 (`QBR` 8474
        /// Pa, `VB` = `U0` = 235.92 m/s), as are the geometry's defaults (the 747 of
        /// appendix C; the data sheet's defaults were lost). The outputs `fab`, `mab`
        /// are in body axes, to be summed with the engines' forces into RB's `fb`,
        /// `mb`.
        pub struct AeroForces {
            code "AF";
            parameters {
                /// Span
                b: f64 [m|ft] = 59.644 where > 0.0,
                /// Aerodynamic reference area
                s: f64 [m^2|ft^2] = 510.98 where > 0.0,
                /// Chord (mean aerodynamic chord)
                cbr: f64 [m|ft] = 8.3242 where > 0.0,
                /// Derivative axis system: 0 body axes, other wind axes
                axs: i64 [-] = 0,
                /// Trim forward velocity
                u0: f64 [m/s|ft/s] = 235.92 where > 0.0,
            }
            inputs {
                /// Angle of attack (from AP)
                alp: f64 [rad] = 0.0,
                /// Rate of change of angle of attack (from AP)
                ald: f64 [rad/s] = 0.0,
                /// Angle of sideslip (from AP)
                bet: f64 [rad] = 0.0,
                /// Rate of change of angle of sideslip (from AP)
                bed: f64 [rad/s] = 0.0,
                /// Dynamic pressure (from AP)
                qbr: f64 [N/m^2|lb/ft^2] = 8474.0,
                /// Body angular velocity in body axes (from RB)
                pqr: [f64; 3] [rad/s] = 0.0,
                /// Body velocity in body axes (from RB; not read, see above)
                uvw: [f64; 3] [m/s|ft/s] = 0.0,
                /// Total velocity (from AP)
                vb: f64 [m/s|ft/s] = 235.92,
                /// Aileron angle
                da: f64 [rad] = 0.0,
                /// Elevator angle
                de: f64 [rad] = 0.0,
                /// Rudder angle
                dr: f64 [rad] = 0.0,
                /// Cy beta: influence of beta on y-force (from LA)
                cyb: f64 [1/rad] = 0.0,
                /// Cy beta-dot, per unit BED B/(2 U0) (not in LA)
                ybd: f64 [1/rad] = 0.0,
                /// Cyp, per unit P B/(2 U0) (from LA)
                cyp: f64 [1/rad] = 0.0,
                /// Cyr, per unit R B/(2 U0) (from LA)
                cyr: f64 [1/rad] = 0.0,
                /// Cy delta-aileron (from LA)
                yda: f64 [1/rad] = 0.0,
                /// Cy delta-rudder (from LA)
                ydr: f64 [1/rad] = 0.0,
                /// Cl beta: influence of beta on rolling moment (from LA)
                clb: f64 [1/rad] = 0.0,
                /// Cl beta-dot, per unit BED B/(2 U0) (not in LA)
                lbd: f64 [1/rad] = 0.0,
                /// Clp, per unit P B/(2 U0) (from LA)
                clp: f64 [1/rad] = 0.0,
                /// Clr, per unit R B/(2 U0) (from LA)
                clr: f64 [1/rad] = 0.0,
                /// Cl delta-aileron (from LA)
                lda: f64 [1/rad] = 0.0,
                /// Cl delta-rudder (from LA)
                ldr: f64 [1/rad] = 0.0,
                /// Cn beta: influence of beta on yawing moment (from LA)
                cnb: f64 [1/rad] = 0.0,
                /// Cn beta-dot, per unit BED B/(2 U0) (not in LA)
                nbd: f64 [1/rad] = 0.0,
                /// Cnp, per unit P B/(2 U0) (from LA)
                cnp: f64 [1/rad] = 0.0,
                /// Cnr, per unit R B/(2 U0) (from LA)
                cnr: f64 [1/rad] = 0.0,
                /// Cn delta-aileron (from LA)
                nda: f64 [1/rad] = 0.0,
                /// Cn delta-rudder (from LA)
                ndr: f64 [1/rad] = 0.0,
                /// Cx alpha: influence of alpha on x-force (from LO)
                cxa: f64 [1/rad] = 0.0,
                /// Cx alpha-dot, per unit ALD CBR/(2 U0) (from LO)
                xad: f64 [1/rad] = 0.0,
                /// Cxu, per unit DU/U0 (from LO)
                cxu: f64 [-] = 0.0,
                /// Cx delta-elevator (from LO)
                xde: f64 [1/rad] = 0.0,
                /// Cz alpha (from LO)
                cza: f64 [1/rad] = 0.0,
                /// Cz alpha-dot, per unit ALD CBR/(2 U0) (from LO)
                zad: f64 [1/rad] = 0.0,
                /// Czu, per unit DU/U0 (from LO)
                czu: f64 [-] = 0.0,
                /// Czq, per unit Q CBR/(2 U0) (from LO)
                czq: f64 [1/rad] = 0.0,
                /// Cz delta-elevator (from LO)
                zde: f64 [1/rad] = 0.0,
                /// Cm alpha (from LO)
                cma: f64 [1/rad] = 0.0,
                /// Cm alpha-dot, per unit ALD CBR/(2 U0) (from LO)
                mad: f64 [1/rad] = 0.0,
                /// Cmu, per unit DU/U0 (from LO)
                cmu: f64 [-] = 0.0,
                /// Cmq, per unit Q CBR/(2 U0) (from LO)
                cmq: f64 [1/rad] = 0.0,
                /// Cm delta-elevator (from LO)
                mde: f64 [1/rad] = 0.0,
                /// Trim x-force coefficient (from LO)
                cxo: f64 [-] = 0.0,
                /// Trim z-force coefficient (from LO)
                czo: f64 [-] = 0.0,
                /// Trim pitching-moment coefficient (from LO)
                cmo: f64 [-] = 0.0,
            }
            outputs {
                /// Aerodynamic moments in body axes
                mab: [f64; 3] [N*m|lb*ft],
                /// Aerodynamic forces in body axes
                fab: [f64; 3] [N|lb],
                /// Perturbation in forward speed, VB - UU0
                du: f64 [m/s|ft/s],
                /// Trim forward speed from which DU is measured (U0; data sheet's state UU0)
                uu0: f64 [m/s|ft/s],
            }
            equations {
                let wind_axes = axs != 0;
                let identity = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
                // Body axes to the axes of the derivatives.
                let to_axes = if wind_axes { body_to_wind(alp, bet) } else { identity };
                let rates = to_axes * pqr;
                let (p, q, r) = (rates[0], rates[1], rates[2]);
                let speed = (vb - u0) / u0;
                let lon = cbr / (2.0 * u0);
                let lat = b / (2.0 * u0);
                let cx = cxa * alp + cxu * speed + xde * de + cxo + lon * xad * ald;
                let cy = cyb * bet + yda * da + ydr * dr + lat * (cyp * p + cyr * r + ybd * bed);
                let cz = cza * alp + czu * speed + zde * de + czo + lon * (czq * q + zad * ald);
                let cl = clb * bet + lda * da + ldr * dr + lat * (clp * p + clr * r + lbd * bed);
                let cm = cma * alp + cmu * speed + mde * de + cmo + lon * (cmq * q + mad * ald);
                let cn = cnb * bet + nda * da + ndr * dr + lat * (cnp * p + cnr * r + nbd * bed);
                let qs = qbr * s;
                let to_body = transpose(to_axes);
                fab = to_body * (qs * [cx, cy, cz]);
                mab = to_body * (qs * [b * cl, cbr * cm, b * cn]);
                du = vb - u0;
                uu0 = u0;
            }
        }
    }
}
