//! CS and HY: a rigid control surface and the hydraulic actuator that drives it.

use ae_macros::component;

component! {
    /// Rigid control surface (EASY5 AE component **CS**): a uniform rigid panel on a
    /// hinge line, moved by an actuator moment against its inertia and a single-coefficient
    /// aerodynamic hinge moment.
    ///
    /// **Orientation.** The surface axes start aligned with the body axes and are rotated
    /// by the Euler angles `eul` in yaw-pitch-roll order: first by `eul[0]` about Zcs, then
    /// by `eul[1]` about Ycs, then by `eul[2]` about Xcs, so that the body-to-surface
    /// direction cosine matrix is `T = Rx(eul[2]) Ry(eul[1]) Rz(eul[0])` (each `R` the
    /// usual frame rotation, e.g. `Rz(a) = [[cos a, sin a, 0], [-sin a, cos a, 0],
    /// [0, 0, 1]]`). The hinge line is Zcs and the undeflected surface lies in the
    /// Xcs-Zcs plane. The default `eul = (0, 0, 0)` is a vertical surface hinged along
    /// the body z axis (a rudder); `(0, 0, pi/2)` is a horizontal surface (aileron or
    /// elevator set; `-pi/2` for the other side), hinged along the body y axis, which
    /// feels the body `w` instead of `v`.
    ///
    /// **Equations** (the data sheet's theory section). The velocity in the deflected
    /// surface axes is `(Ucs, Vcs, Wcs) = Rz(d) T uvw`, the deflection `d` being a
    /// further rotation about the hinge line; then
    ///
    /// ```text
    /// F_aero = QBR S CDS
    /// F_ycs  = F_aero Vcs / sqrt(Ucs^2 + Vcs^2 + Wcs^2)      (0 when |uvw| = 0)
    /// M_zcs  = F_ycs CPS
    /// d'' = (M + M_zcs) / IHH,   MAE = M_zcs
    /// ```
    ///
    /// The extracted text of the data sheet shows `W cs` in the numerator of `F_ycs`.
    /// With the hinge along Zcs the surface lies in the Xcs-Zcs plane and its normal is
    /// Ycs: only `Vcs` gives a force normal to the surface with a moment about the hinge
    /// (`Wcs` lies along the hinge, is unchanged by the deflection, and would give a
    /// moment that does not depend on it), so `Vcs` is read there, consistently with
    /// the subscript of `F_ycs`. The sign is then restoring, as a hinge moment must be:
    /// with `uvw = (236, 0, 0)` and `d > 0`, `Vcs = -236 sin d < 0`, so `MAE < 0`, while
    /// a positive actuator moment `M` gives a positive deflection, as the data sheet says.
    /// Linearised about `d = 0` in straight flight, `MAE = -QBR S CDS CPS d`.
    ///
    /// **Ports.** The data sheet's outputs `D` and `DD` are continuous states; the
    /// component's names are unique across kinds, so the states are `delta` and `rate`
    /// and the outputs `d` and `dd` copy them (HY's inputs `d`, `dd` connect by name, and
    /// `hy.m` connects to `cs.m`). The defaults of `s`, `ihh` and `cps` are the data
    /// sheet's test model (a large control surface); `uvw` and `qbr` default to zero
    /// (no air load) and are meant to be connected or set.
    pub struct ControlSurface {
        code "CS";
        parameters {
            /// Euler angles of the surface axes (yaw, pitch, roll: about Zcs, Ycs, Xcs)
            eul: [f64; 3] [rad] = 0.0,
            /// Control surface area
            s: f64 [m^2] = 10.0 where > 0.0,
            /// Moment of inertia about the hinge line
            ihh: f64 [kg*m^2] = 75.0 where > 0.0,
            /// Distance from the hinge line to the centre of pressure
            cps: f64 [m] = 0.5,
            /// Control surface drag coefficient (1 for a flat plate)
            cds: f64 [-] = 1.0,
        }
        inputs {
            /// Applied moment from the actuator
            m: f64 [N*m] = 0.0,
            /// Velocity (including wind) in body axes
            uvw: [f64; 3] [m/s] = 0.0,
            /// Dynamic pressure
            qbr: f64 [Pa] = 0.0,
        }
        states {
            /// Control surface deflection (the data sheet's state `D`)
            delta: f64 [rad] = 0.0,
            /// Control surface deflection rate (the data sheet's state `DD`)
            rate: f64 [rad/s] = 0.0,
        }
        outputs {
            /// Control surface deflection
            d: f64 [rad],
            /// Control surface deflection rate
            dd: f64 [rad/s],
            /// Aerodynamic hinge moment on the surface, `M_zcs`
            mae: f64 [N*m],
        }
        equations {
            let (c0, s0) = (cos(eul[0]), sin(eul[0]));
            let (c1, s1) = (cos(eul[1]), sin(eul[1]));
            let (c2, s2) = (cos(eul[2]), sin(eul[2]));
            let (cd, sd) = (cos(delta), sin(delta));
            let rz = [[c0, s0, 0.0], [-s0, c0, 0.0], [0.0, 0.0, 1.0]];
            let ry = [[c1, 0.0, -s1], [0.0, 1.0, 0.0], [s1, 0.0, c1]];
            let rx = [[1.0, 0.0, 0.0], [0.0, c2, s2], [0.0, -s2, c2]];
            let rd = [[cd, sd, 0.0], [-sd, cd, 0.0], [0.0, 0.0, 1.0]];
            let vcs = rd * (rx * (ry * (rz * uvw)));
            // A rotation keeps the length: |(Ucs, Vcs, Wcs)| = |uvw|.
            let speed = norm(uvw);
            let fycs = if speed > 0.0 { qbr * s * cds * vcs[1] / speed } else { 0.0 };
            let mzcs = fycs * cps;
            der(delta) = rate;
            der(rate) = (m + mzcs) / ihh;
            d = delta;
            dd = rate;
            mae = mzcs;
        }
    }
}

component! {
    /// Hydraulic actuator with its controller and moment limit (EASY5 AE component
    /// **HY**), meant to drive a [`ControlSurface`] (CS): `cs => hy` gives it the
    /// deflection and rate, `hy => cs` the moment.
    ///
    /// **Law.** The data sheet gives no equations, only its gains' roles (KF multiplies
    /// the actual position and opens the loop when 0, KH converts the controller's
    /// error signal to hydraulic force, KP, KR and KI are the proportional, rate and
    /// integral gains) and the figures of its tuning example. This reading:
    ///
    /// ```text
    /// e     = DC + KF D                        (KF = -1: the position error)
    /// INE'  = e
    /// M_cmd = KH (KP e + KR KF DD + KI INE)
    /// M     = M_cmd while MLM = 0,  MLM MMX while MLM = +-1
    /// ```
    ///
    /// reproduces every figure the guide quotes: with CS the linear loop's
    /// characteristic polynomial is `IHH s^3 + KH KR s^2 + (KH KP + QBR S CDS CPS) s +
    /// KH KI`. The preliminary gains (KH = KP = 1, KR = KI = 0) give a real pole at 0, an
    /// undamped pair and a very low gain, as the data sheet says; its tuned gains (KH
    /// 80,000, KP 1.3, KR 0.045, KI 15, with its S 10, IHH 75, CPS 0.5, QBR 8474) give a
    /// real pole at -10.2/s (time constant 0.098 s: its "about 0.1 s") and a pair at
    /// 39.6 rad/s (6.3 Hz) with damping 0.48 (its criteria "crossover about 5 Hz" and
    /// "damping greater than 0.5", which its own gains meet roughly), and the step of
    /// 0.1 rad settles (integral action) at a hinge moment of `-QBR S CDS CPS sin 0.1 =
    /// -4230 N m` (its "about -4200 N m").
    ///
    /// **Moment limit.** The switch `mlm` is 0 within the limit, +1 on `+MMX`, -1 on
    /// `-MMX`. From 0 it moves to the sign of `M_cmd` when `|M_cmd|` rises through `MMX`;
    /// from +-1 it moves on when `MLM M_cmd` falls back to `MMX`, to 0, or straight to the
    /// other limit if `M_cmd` is already beyond it (an input that jumps at an instant).
    /// Each mode watches one rising function of its own, and the new mode is chosen from
    /// `M_cmd` at the instant (entering at `|M_cmd| = MMX` itself, leaving only strictly
    /// inside), so the new mode's function starts at or below zero: no entry or exit is
    /// missed and nothing re-fires at once. (The one exception is a command that just
    /// touches `MMX` and turns back with `M_cmd = MMX` to the last bit at the located
    /// instant: the runtime then takes the new mode's function, exactly zero, as having
    /// fired already.) The integral `INE` keeps integrating while the moment is
    /// limited: the data sheet mentions no anti-windup. The default `MMX` of 1e30 N m
    /// leaves the moment unlimited.
    ///
    /// **Ports.** `lim` is the switch `mlm` as an output (a switch state cannot be
    /// recorded), `mcmd` the moment before the limit. The gains' defaults are the data
    /// sheet's tuned test-model values, so `HY` with `CS` at their defaults is its test
    /// model. The data sheet gives KH in N/rad; as `M` is a moment, KH is in N m per rad
    /// of controller signal here.
    pub struct HydraulicActuator {
        code "HY";
        parameters {
            /// Hydraulic gain: moment per unit of controller signal
            kh: f64 [N*m/rad] = 80000.0,
            /// Feedback gain on the actual position (0 opens the loop)
            kf: f64 [-] = -1.0,
            /// Proportional gain
            kp: f64 [-] = 1.3,
            /// Damping (rate) gain
            kr: f64 [s] = 0.045,
            /// Integral error gain
            ki: f64 [1/s] = 15.0,
            /// Maximum actuator moment (1e30: unlimited)
            mmx: f64 [N*m] = 1e30 where > 0.0,
        }
        inputs {
            /// Position of the actuated surface
            d: f64 [rad] = 0.0,
            /// Rate of the actuated surface
            dd: f64 [rad/s] = 0.0,
            /// Commanded surface position
            dc: f64 [rad] = 0.0,
        }
        states {
            /// Integral of the position error
            ine: f64 [rad*s] = 0.0,
        }
        switches {
            /// Moment limit indicator: 0 within the limit, +1 on +MMX, -1 on -MMX
            mlm: f64 [-] = 0.0,
        }
        outputs {
            /// Actuator moment applied to the surface
            m: f64 [N*m],
            /// Moment limit indicator (the switch `mlm`)
            lim: f64 [-],
            /// Commanded moment before the limit
            mcmd: f64 [N*m],
        }
        equations {
            let e = dc + kf * d;
            let mc = kh * (kp * e + kr * kf * dd + ki * ine);
            der(ine) = e;
            m = if mlm == 0.0 { mc } else { mlm * mmx };
            lim = mlm;
            mcmd = mc;
            // Within the limit: |M_cmd| reaching MMX; on a limit: M_cmd back at it.
            crossing(mlm) = rising(if mlm == 0.0 { abs(mc) - mmx } else { mmx - mlm * mc });
            // Entering at |M_cmd| = MMX itself, leaving only strictly inside: the function
            // of the mode the instant leaves starts at or below zero.
            update(mlm) = if mlm == 0.0 {
                if mc >= mmx { 1.0 } else { if mc <= -mmx { -1.0 } else { 0.0 } }
            } else {
                if mc > mmx { 1.0 } else { if mc < -mmx { -1.0 } else { 0.0 } }
            };
        }
    }
}
