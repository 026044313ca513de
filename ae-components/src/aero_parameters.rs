//! AP: aerodynamic parameters (Mach, alpha, beta, their rates, dynamic pressure).

use ae_macros::component;

component! {
    /// Aerodynamic parameters (EASY5 AE component **AP**): the flight condition that
    /// AF needs, from the body's velocity, the wind and the atmosphere.
    ///
    /// The data sheet gives no equations ("Theory: see component code"). These are
    /// the definitions of Etkin & Reid, *Dynamics of Flight* (3rd ed., 1996), `alpha =
    /// atan(w/u)` (as `atan2`, for every quadrant), `beta = asin(v/V)`, `qbar = rho
    /// V^2/2`, of the velocity relative to the air, with the library's sign for the
    /// wind (B1-fleet.md; GU and LL use the same: a gust adds to the body's velocity,
    /// LL's `alp = (W + WM3)/U0`):
    ///
    /// ```text
    /// UWB = TNB UW                       wind in body axes
    /// UT  = UVW + UWB                    body + wind velocity in body axes
    /// VTA = |UVW|,  VB = |UT|            speed without and with wind
    /// M   = VB/VS                        Mach number
    /// ALP = atan2(UT3, UT1)              angle of attack
    /// BET = asin(UT2/VB)                 angle of sideslip,
    ///     = atan2(UT2, sqrt(UT1^2 + UT3^2))  as computed
    /// QBR = RHO VB^2/2                   dynamic pressure
    /// ALD = (ALP - AAA)/TC,  AAA' = ALD  approximate alpha-dot
    /// BED = (BET - BBB)/TC,  BBB' = BED  approximate beta-dot
    /// ```
    ///
    /// The angle of sideslip is computed as `atan2(UT2, sqrt(UT1^2 + UT3^2))`: the
    /// same angle as Etkin's `asin(v/V)` (`cos(beta) = sqrt(u^2 + w^2)/V >= 0`), and
    /// defined at `VB = 0`, where it and `ALP` are 0 (`asin(0/0)` would be NaN).
    ///
    /// **Approximate differentiation.** `ALD` is `ALP` through `s/(TC s + 1)`, a
    /// differentiator with a first-order lag of time constant `TC`: `AAA` follows
    /// `ALP` with the lag and `ALD` is the rate at which it does. For a ramp
    /// `ALP = k t` from `AAA(0) = 0`, `ALD = k (1 - exp(-t/TC))`. `BED` likewise. The
    /// guide gives no default for `TC`; 0.05 s is B1-fleet.md's value: at the 747's
    /// short-period frequency (0.962 rad/s, appendix C case 3, demo 1's mode 4) the lag
    /// delays alpha-dot by `atan(0.05 x 0.962)` = 2.8 degrees. `TC` is an input, so its
    /// positivity is a requirement checked at the start of a run and at every instant.
    ///
    /// **Units.** Every quantity in the model's system (SI or U.S. common, as UN
    /// selects): nothing is converted.
    ///
    /// Ports: the data sheet's names, lowercase; `tnb` is RB's output `TNB(3,3)`,
    /// rows as RB's: `v_body = TNB v_nonrotating`. Inputs `rho` and `vs` connect by name
    /// from AT, `uvw` and `tnb` from RB; the outputs `alp`, `ald`, `bet`, `bed`, `qbr`,
    /// `vb` connect by name to AF, `m` to LO and LA. Unconnected, `rho` and `vs` are
    /// AT's values at its default altitude (sea level) and `tnb` is the identity.
    pub struct AeroParameters {
        code "AP";
        inputs {
            /// Air density (from AT)
            rho: f64 [kg/m^3|slug/ft^3] = 1.225,
            /// Velocity of sound (from AT)
            vs: f64 [m/s|ft/s] = 340.29,
            /// Wind velocity in the nonrotating frame
            uw: [f64; 3] [m/s|ft/s] = 0.0,
            /// Velocity of the body in body coordinates (from RB)
            uvw: [f64; 3] [m/s|ft/s] = 0.0,
            /// Transformation from the nonrotating to the body frame (from RB)
            tnb: [[f64; 3]; 3] [-] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
            /// Time constant of the approximate differentiation giving ALD and BED
            tc: f64 [s] = 0.05,
        }
        states {
            /// Internal state used in computing ALD (alpha through the lag TC)
            aaa: f64 [rad] = 0.0,
            /// Internal state used in computing BED (beta through the lag TC)
            bbb: f64 [rad] = 0.0,
        }
        outputs {
            /// Mach number
            m: f64 [-],
            /// Angle of attack
            alp: f64 [rad],
            /// Angle of sideslip
            bet: f64 [rad],
            /// Rate of change of angle of attack
            ald: f64 [rad/s],
            /// Rate of change of angle of sideslip
            bed: f64 [rad/s],
            /// Magnitude of velocity without wind
            vta: f64 [m/s|ft/s],
            /// Magnitude of velocity with wind
            vb: f64 [m/s|ft/s],
            /// Dynamic pressure
            qbr: f64 [N/m^2|lb/ft^2],
            /// Wind velocity in the body frame
            uwb: [f64; 3] [m/s|ft/s],
            /// Body + wind velocity in the body frame
            ut: [f64; 3] [m/s|ft/s],
        }
        equations {
            require(tc > 0.0, "the differentiation time constant TC must be positive");
            let wind = tnb * uw;
            let total = uvw + wind;
            let speed = norm(total);
            let alpha = atan2(total[2], total[0]);
            // sqrt of the squares `speed` squares too, not `hypot` (a library call; no
            // airspeed comes near its overflow guard): 10 % of a fleet's derivative.
            let beta = atan2(total[1], sqrt(total[0] * total[0] + total[2] * total[2]));
            let alpha_dot = (alpha - aaa) / tc;
            let beta_dot = (beta - bbb) / tc;
            der(aaa) = alpha_dot;
            der(bbb) = beta_dot;
            m = speed / vs;
            alp = alpha;
            bet = beta;
            ald = alpha_dot;
            bed = beta_dot;
            vta = norm(uvw);
            vb = speed;
            qbr = 0.5 * rho * speed * speed;
            uwb = wind;
            ut = total;
        }
    }
}
