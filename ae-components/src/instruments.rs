//! AC and RC: the three-axis accelerometer and the three-axis rate sensor.
//!
//! Both are the same sensor machine on a different measured vector: a misalignment
//! rotation from body to sensor axes, a scale factor, and on each sensor axis a
//! second-order filter with an output limit and a slew (output rate) limit, run by a
//! finite-state machine of located zero crossings. The rotation, the dynamics and the
//! machine are written once, as the functions of one `library!`, and each component
//! calls them on its own axes.
//!
//! # The limiting machine of one axis
//!
//! With `f = SCF a_s` the scaled input on the axis (`a_s` the measured quantity in
//! sensor axes), `x = INP` the measured value and `v = INR` its rate, the unlimited
//! dynamics are `x' = v`, `v' = L(x, v)` with
//! `L(x, v) = OME^2 (f - x) - 2 ZET OME v`, i.e.
//! `S/a_s = SCF OME^2/(s^2 + 2 ZET OME s + OME^2)`. The switch state `STA` of the axis
//! takes the data sheet's values, and in each the applied derivatives are:
//!
//! | `STA` | meaning                   | `x'`   | `v'`      | held                      |
//! |-------|---------------------------|--------|-----------|---------------------------|
//! | 0     | linear                    | `v`    | `L(x, v)` |                           |
//! | +1    | on the positive limit     | 0      | 0         | `x = LIM`, `v = 0`        |
//! | -1    | on the negative limit     | 0      | 0         | `x = -LIM`, `v = 0`       |
//! | +2    | on the positive rate limit| `SLM`  | 0         | `v = SLM`                 |
//! | -2    | on the negative rate limit| `-SLM` | 0         | `v = -SLM`                |
//!
//! Transitions, each a located rising crossing of the axis's one crossing function
//! (a different function in each mode, see `limit_watch`); the new mode and the state
//! resets are computed from the values at the crossing (`limit_next`, `reset_output`,
//! `reset_rate`):
//!
//! | from | when (rising through 0)                           | to                          | resets            |
//! |------|---------------------------------------------------|-----------------------------|-------------------|
//! | 0    | `x - LIM`, while `v > 0`                           | +1 if `L(LIM, 0) > 0`, else 0 | `x = LIM`, `v = 0` |
//! | 0    | `-LIM - x`, while `v < 0`                          | -1 if `L(-LIM, 0) < 0`, else 0 | `x = -LIM`, `v = 0` |
//! | 0    | `v - SLM`, while `L(x, v) > 0`                     | +2                          | `v = SLM`         |
//! | 0    | `-SLM - v`, while `L(x, v) < 0`                    | -2                          | `v = -SLM`        |
//! | +1   | `-L(x, 0)`: the dynamics would pull back inside    | 0                           | (`v` stays 0)     |
//! | -1   | `L(x, 0)`                                          | 0                           | (`v` stays 0)     |
//! | +2   | `-L(x, SLM)`: the dynamics would slow the rate     | 0                           | (`v` stays `SLM`) |
//! | +2   | `x - LIM`                                          | +1 (0 if `L(LIM, 0) <= 0`)  | `x = LIM`, `v = 0` |
//! | -2   | `L(x, -SLM)`                                       | 0                           | (`v` stays `-SLM`) |
//! | -2   | `-LIM - x`                                         | -1 (0 if `L(-LIM, 0) >= 0`) | `x = -LIM`, `v = 0` |
//!
//! In the linear mode the four conditions are one function, their maximum; where two
//! hold at one crossing the output limit wins. An output that reaches its limit while
//! the dynamics already pull it back (the overshoot of a step whose target is inside
//! the limit) stays linear and stops there: `x = LIM`, `v = 0`, and it leaves the
//! limit at once. The guards (`while v > 0`, `while L > 0`) make each condition's
//! function `-LIM` or `-SLM`, strictly negative, whenever the axis is not moving
//! towards that limit. After every transition the new mode's crossing function is
//! therefore strictly below zero, so nothing fires again at the instant, nothing
//! chatters, and the next crossing is seen from its first step (the runtime does not
//! fire a function that an instant left at exactly zero until it has gone below and
//! come back). An exact tie, an input equal to the limit at the instant the output
//! reaches it (`L(LIM, 0) = 0`), leaves the axis linear and at rest on the limit;
//! should the input then rise, the output starts outwards with `v > 0`, which is the
//! rising crossing that puts the axis on the limit. (As everywhere in the runtime, a
//! crossing function that rises above zero and falls back within one step is not
//! seen: `SimOptions::h_max` bounds the step.)
//!
//! The data sheet's outputs also list `RBI(3)`, an "internal switch state" it does
//! not explain. This machine needs no second discrete state per axis: which condition
//! fired is read off the states at the crossing, not stored, and the mode alone fixes
//! the derivatives. `RBI` is left out rather than given an invented meaning.

use ae_macros::library;

library! {
    /// Body-to-sensor direction cosine matrix `Rx(e[2]) Ry(e[1]) Rz(e[0])`: from body
    /// axes, yaw `e[0]` about z, then pitch `e[1]` about the new y, then roll `e[2]`
    /// about the new x (each the frame rotation `[[c, s, 0], [-s, c, 0], [0, 0, 1]]`
    /// about its axis).
    fn body_to_sensor(e) = [
        [cos(e[1]) * cos(e[0]), cos(e[1]) * sin(e[0]), -sin(e[1])],
        [
            sin(e[2]) * sin(e[1]) * cos(e[0]) - cos(e[2]) * sin(e[0]),
            sin(e[2]) * sin(e[1]) * sin(e[0]) + cos(e[2]) * cos(e[0]),
            sin(e[2]) * cos(e[1]),
        ],
        [
            cos(e[2]) * sin(e[1]) * cos(e[0]) + sin(e[2]) * sin(e[0]),
            cos(e[2]) * sin(e[1]) * sin(e[0]) - sin(e[2]) * cos(e[0]),
            cos(e[2]) * cos(e[1]),
        ],
    ];

    /// The unlimited sensor's second derivative `L(x, v)` for the scaled input `f`.
    fn linear_accel(f, x, v, ome, zet) = ome * ome * (f - x) - 2.0 * zet * ome * v;

    /// The output rate applied in mode `m`: `v` when linear, `+-SLM` on a rate limit,
    /// 0 on an output limit.
    fn limited_rate(m, v, slm) = if m == 1.0 || m == -1.0 {
        0.0
    } else if m == 2.0 {
        slm
    } else if m == -2.0 {
        -slm
    } else {
        v
    };

    /// The second derivative applied in mode `m`: `L(x, v)` when linear, else 0.
    fn limited_accel(m, f, x, v, ome, zet) = if m == 1.0 || m == -1.0 || m == 2.0 || m == -2.0 {
        0.0
    } else {
        linear_accel(f, x, v, ome, zet)
    };

    /// The crossing function of mode `m`: it rises through zero when the axis must
    /// leave the mode (the transition table in the module documentation).
    fn limit_watch(m, f, x, v, lim, slm, ome, zet) = if m == 1.0 {
        -linear_accel(f, x, 0.0, ome, zet)
    } else if m == -1.0 {
        linear_accel(f, x, 0.0, ome, zet)
    } else if m == 2.0 {
        max(x - lim, -linear_accel(f, x, slm, ome, zet))
    } else if m == -2.0 {
        max(-lim - x, linear_accel(f, x, -slm, ome, zet))
    } else {
        max(
            max(
                if v > 0.0 { x - lim } else { -lim },
                if v < 0.0 { -lim - x } else { -lim },
            ),
            max(
                if linear_accel(f, x, v, ome, zet) > 0.0 { v - slm } else { -slm },
                if linear_accel(f, x, v, ome, zet) < 0.0 { -slm - v } else { -slm },
            ),
        )
    };

    /// Mode after reaching the output limit on side `side` (+1 or -1): on the limit if
    /// the dynamics at rest there push outwards, else linear (stopped at the limit).
    fn limit_entry(f, lim, side, ome, zet) =
        if side * linear_accel(f, side * lim, 0.0, ome, zet) > 0.0 { side } else { 0.0 };

    /// The mode after the crossing of mode `m` fires, from the values at the crossing.
    fn limit_next(m, f, x, v, lim, slm, ome, zet) = if m == 1.0 || m == -1.0 {
        0.0
    } else if m == 2.0 {
        if x >= lim { limit_entry(f, lim, 1.0, ome, zet) } else { 0.0 }
    } else if m == -2.0 {
        if x <= -lim { limit_entry(f, lim, -1.0, ome, zet) } else { 0.0 }
    } else if v > 0.0 && x >= lim {
        limit_entry(f, lim, 1.0, ome, zet)
    } else if v < 0.0 && x <= -lim {
        limit_entry(f, lim, -1.0, ome, zet)
    } else if v >= slm && linear_accel(f, x, v, ome, zet) > 0.0 {
        2.0
    } else if v <= -slm && linear_accel(f, x, v, ome, zet) < 0.0 {
        -2.0
    } else {
        0.0
    };

    /// The measured value after a transition to mode `n`: the limit on an output
    /// limit, else the value clamped to the limits.
    fn reset_output(n, x, lim) = if n == 1.0 {
        lim
    } else if n == -1.0 {
        -lim
    } else {
        min(max(x, -lim), lim)
    };

    /// The rate after a transition to mode `n`: `+-SLM` on a rate limit, 0 on an
    /// output limit or stopped at one, else the rate clamped to the slew limits.
    fn reset_rate(n, x, v, lim, slm) = if n == 2.0 {
        slm
    } else if n == -2.0 {
        -slm
    } else if n == 0.0 && abs(x) < lim {
        min(max(v, -slm), slm)
    } else {
        0.0
    };

    component! {
        /// Three-axis accelerometer (EASY5 AE component **AC**) at a body station,
        /// misaligned, with second-order dynamics, output and slew limits and a scale
        /// factor.
        ///
        /// **Acceleration at the station**, body axes:
        /// `acc = ACB + WD x LOC + PQR x (PQR x LOC)`. The data sheet's extracted text
        /// reads `2w x (w x loc)`; the acceleration of a point fixed in a rigid body has
        /// no factor 2 there (the 2 belongs to the Coriolis term `2 w x v_rel`, zero for
        /// a sensor fixed in the body), so the kinematics are used: `PQR = (0, 0, w)`,
        /// `LOC = (1, 0, 0)` gives the centripetal `-w^2` on x.
        ///
        /// **Misalignment**: the sensor axes are reached from the body axes by yaw
        /// `EUL[0]` about z, then pitch `EUL[1]` about y, then roll `EUL[2]` about x,
        /// as the theory section says ("Yaw through the first Euler angle, pitch through
        /// the second, and roll through the third"); the header's footnote
        /// "pitch-roll-yaw" (and the theory's own label "pitch-yaw-roll") contradict
        /// that sentence and each other, and the sentence is taken. The measured vector
        /// in sensor axes is `a_s = Rx(EUL[2]) Ry(EUL[1]) Rz(EUL[0]) acc`, the standard
        /// body-to-rotated direction cosine matrix: a 90 deg yaw reads body x on
        /// sensor -y.
        ///
        /// **Dynamics**, each sensor axis: `S/a_s = SCF OME^2/(s^2 + 2 ZET OME s +
        /// OME^2)` without limiting, `INP' = INR`,
        /// `INR' = OME^2 (SCF a_s - INP) - 2 ZET OME INR`, `S = INP`. The limits apply
        /// to the output `S` (in its units, those of `a_s` times `SCF`): `LIM` on `S`,
        /// `SLM` on its rate, each axis independently, by the finite-state machine of
        /// switch `STA` described in the [module documentation](self) (0 linear, +-1 on
        /// the positive/negative output limit, +-2 on the positive/negative slew
        /// limit, as on the data sheet). `RT` is the rate of `S` actually applied
        /// (`INR` when linear, `+-SLM` on a slew limit, 0 on an output limit) and `AC`
        /// the second derivative actually applied. `RBI(3)` is left out (see the module
        /// documentation).
        ///
        /// The data sheet gives no defaults for `LIM`, `SLM` and `OME`: the limits
        /// default to 1e30 (effectively off) and `OME` to 10 rad/s, the value the
        /// guide's example 3 settles on (its sensor pair -7.07 +- 7.072i with
        /// `ZET` = 0.707). `LIM`, `SLM`, `OME` and `ZET` must be positive.
        pub struct Accelerometer {
            code "AC";
            parameters {
                /// Location of the sensor in body axes
                loc: [f64; 3] [m] = 0.0,
                /// Sensor misalignment angles: yaw, pitch, roll from body to sensor axes
                eul: [f64; 3] [rad] = 0.0,
                /// Limit on the measured acceleration (units of `s`)
                lim: f64 [m/s^2] = 1e30 where > 0.0,
                /// Slew (output rate) limit (units of `s` per second)
                slm: f64 [m/s^3] = 1e30 where > 0.0,
                /// Undamped natural frequency of the sensor
                ome: f64 [rad/s] = 10.0 where > 0.0,
                /// Damping ratio of the sensor
                zet: f64 [-] = 0.707 where > 0.0,
                /// Scale factor: output units per m/s^2 (typically volts per m/s^2)
                scf: f64 [-] = 1.0,
            }
            inputs {
                /// Acceleration of the CG in body axes
                acb: [f64; 3] [m/s^2] = 0.0,
                /// Angular velocity in body axes
                pqr: [f64; 3] [rad/s] = 0.0,
                /// Angular acceleration in body axes
                wd: [f64; 3] [rad/s^2] = 0.0,
            }
            states {
                /// Measured acceleration in sensor axes (internal continuous state)
                inp: [f64; 3] [m/s^2] = 0.0,
                /// Rate of the measured acceleration (internal continuous state)
                inr: [f64; 3] [m/s^3] = 0.0,
            }
            switches {
                /// Limiting state of each axis: 0 linear, +-1 output limit, +-2 slew limit
                sta: [f64; 3] [-] = 0.0,
            }
            outputs {
                /// Measured acceleration in sensor axes
                s: [f64; 3] [m/s^2],
                /// Slew: the rate of the measured acceleration
                rt: [f64; 3] [m/s^3],
                /// Slew rate: the second derivative of the measured acceleration
                ac: [f64; 3] [m/s^4],
            }
            equations {
                let acc = acb + cross(wd, loc) + cross(pqr, cross(pqr, loc));
                let f = scf * (body_to_sensor(eul) * acc);
                for i in 0..3 {
                    let rate = limited_rate(sta[i], inr[i], slm);
                    let accel = limited_accel(sta[i], f[i], inp[i], inr[i], ome, zet);
                    der(inp[i]) = rate;
                    der(inr[i]) = accel;
                    crossing(sta[i]) =
                        rising(limit_watch(sta[i], f[i], inp[i], inr[i], lim, slm, ome, zet));
                    let next = limit_next(sta[i], f[i], inp[i], inr[i], lim, slm, ome, zet);
                    update(sta[i]) = next;
                    reset(inp[i], sta[i]) = reset_output(next, inp[i], lim);
                    reset(inr[i], sta[i]) = reset_rate(next, inp[i], inr[i], lim, slm);
                    s[i] = inp[i];
                    rt[i] = rate;
                    ac[i] = accel;
                }
            }
        }
    }

    component! {
        /// Three-axis rate sensor (EASY5 AE component **RC**), misaligned, with
        /// second-order dynamics, output and slew limits and a scale factor.
        ///
        /// **Misalignment**: the sensor axes are reached from the body axes by yaw
        /// `EUL[0]` about z, then pitch `EUL[1]` about y, then roll `EUL[2]` about x (the
        /// theory section's yaw-pitch-roll; the header's footnote "pitch-roll-yaw"
        /// contradicts it and is not followed): the measured vector in sensor axes is
        /// `w_s = Rx(EUL[2]) Ry(EUL[1]) Rz(EUL[0]) PQR`.
        ///
        /// **Dynamics**, each sensor axis: `S/w_s = SCF OME^2/(s^2 + 2 ZET OME s +
        /// OME^2)` without limiting, `INP' = INR`,
        /// `INR' = OME^2 (SCF w_s - INP) - 2 ZET OME INR`, `S = INP`, with the output
        /// limit `LIM` and the slew limit `SLM` on `S` (in its units) applied by the
        /// same finite-state machine as AC's, switch `STA` (see the
        /// [module documentation](self)). `RT` is the rate of `S` actually applied and
        /// `AC` its second derivative; `RBI(3)` is left out.
        ///
        /// Defaults as for AC: the limits 1e30 (off), `OME` 10 rad/s, `ZET` 0.707,
        /// `SCF` 1; `LIM`, `SLM`, `OME` and `ZET` must be positive.
        pub struct RateSensor {
            code "RC";
            parameters {
                /// Sensor misalignment angles: yaw, pitch, roll from body to sensor axes
                eul: [f64; 3] [rad] = 0.0,
                /// Limit on the measured angular rate (units of `s`)
                lim: f64 [rad/s] = 1e30 where > 0.0,
                /// Slew (output rate) limit (units of `s` per second)
                slm: f64 [rad/s^2] = 1e30 where > 0.0,
                /// Undamped natural frequency of the sensor
                ome: f64 [rad/s] = 10.0 where > 0.0,
                /// Damping ratio of the sensor
                zet: f64 [-] = 0.707 where > 0.0,
                /// Scale factor: output units per rad/s (typically volts per rad/s)
                scf: f64 [-] = 1.0,
            }
            inputs {
                /// Angular velocity in body axes
                pqr: [f64; 3] [rad/s] = 0.0,
            }
            states {
                /// Measured angular rate in sensor axes (internal continuous state)
                inp: [f64; 3] [rad/s] = 0.0,
                /// Rate of the measured angular rate (internal continuous state)
                inr: [f64; 3] [rad/s^2] = 0.0,
            }
            switches {
                /// Limiting state of each axis: 0 linear, +-1 output limit, +-2 slew limit
                sta: [f64; 3] [-] = 0.0,
            }
            outputs {
                /// Measured angular rates in sensor axes
                s: [f64; 3] [rad/s],
                /// Slew: the rate of the measured angular rate
                rt: [f64; 3] [rad/s^2],
                /// Slew rate: the second derivative of the measured angular rate
                ac: [f64; 3] [rad/s^3],
            }
            equations {
                let f = scf * (body_to_sensor(eul) * pqr);
                for i in 0..3 {
                    let rate = limited_rate(sta[i], inr[i], slm);
                    let accel = limited_accel(sta[i], f[i], inp[i], inr[i], ome, zet);
                    der(inp[i]) = rate;
                    der(inr[i]) = accel;
                    crossing(sta[i]) =
                        rising(limit_watch(sta[i], f[i], inp[i], inr[i], lim, slm, ome, zet));
                    let next = limit_next(sta[i], f[i], inp[i], inr[i], lim, slm, ome, zet);
                    update(sta[i]) = next;
                    reset(inp[i], sta[i]) = reset_output(next, inp[i], lim);
                    reset(inr[i], sta[i]) = reset_rate(next, inp[i], inr[i], lim, slm);
                    s[i] = inp[i];
                    rt[i] = rate;
                    ac[i] = accel;
                }
            }
        }
    }
}
