//! RB: rigid body dynamics, with variable mass, a moving centre of gravity, a varying
//! inertia tensor and rotating parts, and the Euler angles of any of the twelve
//! gimbal orders.

use ae_macros::library;

library! {
    /// The gimbal frame of a sequence whose first two rotation axes are `e1` and
    /// `e2`: the rotation matrix `P` whose rows are `e1`, `e2` and `e1 x e2`. In it
    /// every sequence is x-y-(+-z) or x-y-x.
    fn gimbal_frame(e1, e2) = [e1, e2, cross(e1, e2)];

    /// The vector `v` seen in the gimbal frame `P` of the axes `e1, e2, e3`, `P v`
    /// (row 0), followed by the three axes (rows 1-3).
    fn seen_in_frame(e1, e2, e3, v) = [gimbal_frame(e1, e2) * v, e1, e2, e3];

    /// The data sheet's table of gimbal orders (figure 79, "EUL and gimbal order"),
    /// each with the unit vectors of its first, second and third rotation axes, and
    /// the vector `v` seen in the sequence's gimbal frame: `seen_in_frame` of those
    /// axes, a 4x3 matrix. The axes are written out in every branch, so that `P v`
    /// is worked out at compile time into a signed permutation of the elements of
    /// `v`: at run time the choice of the sequence costs one select per element, not
    /// a product (and the one table serves the initial attitude too).
    fn gimbal(eul, v) = if eul == 1.0 {
        // 1 roll-pitch-yaw
        seen_in_frame([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], v)
    } else if eul == 2.0 {
        // 2 roll-yaw-pitch
        seen_in_frame([1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0], v)
    } else if eul == 3.0 {
        // 3 pitch-yaw-roll
        seen_in_frame([0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0], v)
    } else if eul == 4.0 {
        // 4 pitch-roll-yaw
        seen_in_frame([0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0], v)
    } else if eul == 5.0 {
        // 5 yaw-roll-pitch
        seen_in_frame([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], v)
    } else if eul == 6.0 {
        // 6 yaw-pitch-roll
        seen_in_frame([0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0], v)
    } else if eul == 7.0 {
        // 7 roll-pitch-roll
        seen_in_frame([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0], v)
    } else if eul == 8.0 {
        // 8 roll-yaw-roll
        seen_in_frame([1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0], v)
    } else if eul == 9.0 {
        // 9 pitch-roll-pitch
        seen_in_frame([0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], v)
    } else if eul == 10.0 {
        // 10 pitch-yaw-pitch
        seen_in_frame([0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0], v)
    } else if eul == 11.0 {
        // 11 yaw-roll-yaw
        seen_in_frame([0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0], v)
    } else {
        // 12 yaw-pitch-yaw
        seen_in_frame([0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], v)
    };

    /// The axes of the three rotations of sequence `eul` (rows).
    fn gimbal_axes(eul) = [
        gimbal(eul, [0.0, 0.0, 0.0])[1],
        gimbal(eul, [0.0, 0.0, 0.0])[2],
        gimbal(eul, [0.0, 0.0, 0.0])[3],
    ];

    /// The unit quaternion (scalar first) of a rotation by `angle` about the unit
    /// vector `axis`: `(cos(angle/2), sin(angle/2) axis)`.
    fn axis_quaternion(angle, axis) = [
        cos(0.5 * angle),
        sin(0.5 * angle) * axis[0],
        sin(0.5 * angle) * axis[1],
        sin(0.5 * angle) * axis[2],
    ];

    /// The quaternion of the body turned from the nonrotating frame through the
    /// angles `e` about the `axes` of a sequence, each about the axis as the previous
    /// rotations left it: `q_1(e0) (x) q_2(e1) (x) q_3(e2)`, whose R(q) is
    /// `R_1(e0) R_2(e1) R_3(e2)` (body to nonrotating).
    fn euler_quaternion(axes, e) = qmul(
        qmul(axis_quaternion(e[0], axes[0]), axis_quaternion(e[1], axes[1])),
        axis_quaternion(e[2], axes[2]),
    );

    /// The direction cosine matrix body -> nonrotating of the scalar-first
    /// quaternion `q` (D290-10279-1 sec. 5.2.3.1; the matrix of benchmark B1):
    /// `v_nr = R(q) v_b`. Not normalised: `q` is held at unit length by the
    /// stabilisation term of its derivative.
    fn body_to_nonrotating(q) = [
        [
            1.0 - 2.0 * (q[2] * q[2] + q[3] * q[3]),
            2.0 * (q[1] * q[2] - q[0] * q[3]),
            2.0 * (q[1] * q[3] + q[0] * q[2]),
        ],
        [
            2.0 * (q[1] * q[2] + q[0] * q[3]),
            1.0 - 2.0 * (q[1] * q[1] + q[3] * q[3]),
            2.0 * (q[2] * q[3] - q[0] * q[1]),
        ],
        [
            2.0 * (q[1] * q[3] - q[0] * q[2]),
            2.0 * (q[2] * q[3] + q[0] * q[1]),
            1.0 - 2.0 * (q[1] * q[1] + q[2] * q[2]),
        ],
    ];

    /// The cosine of the middle angle `b` of an attitude `r = Rx(a) Ry(b) Rz(c)`, or
    /// its sine for `r = Rx(a) Ry(b) Rx(c)` (`symmetric`): `h = sqrt(r00^2 + r01^2)`
    /// or `sqrt(r02^2 + r01^2)`, never negative (`b` in [-pi/2, pi/2] or [0, pi]).
    /// `h = 0` is the gimbal lock.
    fn gimbal_h(r, symmetric) =
        sqrt(r[0][1] * r[0][1] + powi(if symmetric { r[0][2] } else { r[0][0] }, 2));

    /// The angles `(a, b, c)` of the attitude `r` in the gimbal frame as pairs `[y,
    /// x]`, `atan2(y, x)` being the angle (Wertz, appendix E, the 1-2-3 and 1-2-1
    /// sequences; each pair is a sine and a cosine times one positive factor):
    ///
    /// | form              | a            | b          | c            |
    /// |-------------------|--------------|------------|--------------|
    /// | Rx(a) Ry(b) Rz(c) | (-r12, r22)  | (r02, h)   | (-r01, r00)  |
    /// | Rx(a) Ry(b) Rx(c) | (r10, -r20)  | (h, r00)   | (r01, r02)   |
    ///
    /// with `h` of `gimbal_h` (the pairs of `a` and `c` carry the factor `h`). These
    /// are Wertz's `asin(r02)`, `acos(r00)` written as `atan2`: accurate near the
    /// lock and never out of their domain. At the lock (`locked`, `h` = 0) only `a +
    /// c` or `a - c` is defined: `c = 0` and `a` from `(r21, r11)`.
    fn gimbal_pairs(r, h, symmetric, locked) = [
        if locked {
            [r[2][1], r[1][1]]
        } else if symmetric {
            [r[1][0], -r[2][0]]
        } else {
            [-r[1][2], r[2][2]]
        },
        if symmetric { [h, r[0][0]] } else { [r[0][2], h] },
        if locked {
            [0.0, 1.0]
        } else if symmetric {
            [r[0][1], r[0][2]]
        } else {
            [-r[0][1], r[0][0]]
        },
    ];

    /// The rates of the angles of `Rx(a) Ry(b) Rz(c)` for the body rates `w`, from
    /// the sines and cosines of `b` and `c` (the inverse of `w = a' Rz(c)^T Ry(b)^T x
    /// + b' Rz(c)^T y + c' z`, Wertz appendix E): `a' = (w0 cos c - w1 sin c)/cos b`,
    /// `b' = w0 sin c + w1 cos c`, `c' = w2 - a' sin b`.
    fn xyz_rates(sb, cb, sc, cc, w) = [
        (w[0] * cc - w[1] * sc) / cb,
        w[0] * sc + w[1] * cc,
        w[2] - (w[0] * cc - w[1] * sc) / cb * sb,
    ];

    /// The rates of the angles of `Rx(a) Ry(b) Rx(c)` for the body rates `w` (the
    /// inverse of `w = a' Rx(c)^T Ry(b)^T x + b' Rx(c)^T y + c' x`, Wertz appendix E):
    /// `a' = (w1 sin c + w2 cos c)/sin b`, `b' = w1 cos c - w2 sin c`, `c' = w0 - a'
    /// cos b`.
    fn xyx_rates(sb, cb, sc, cc, w) = [
        (w[1] * sc + w[2] * cc) / sb,
        w[1] * cc - w[2] * sc,
        w[0] - (w[1] * sc + w[2] * cc) / sb * cb,
    ];

    /// The rates of the angles of `gimbal_pairs` for the body rates `w` in the
    /// gimbal frame: the sines and cosines are the pairs, those of `c` divided by `h`.
    /// At the lock (`c = 0` held there) `c' = 0`, `b' = w1` and `a'` carries the rate
    /// about the first axis, `w2 sin b` (Tait-Bryan) or `w0 cos b` (symmetric); the
    /// rate about the lost axis would need infinite angle rates and is not seen.
    fn gimbal_rates(pairs, h, w, symmetric, locked) = if locked {
        [if symmetric { w[0] * pairs[1][1] } else { w[2] * pairs[1][0] }, w[1], 0.0]
    } else if symmetric {
        xyx_rates(pairs[1][0], pairs[1][1], pairs[2][0] / h, pairs[2][1] / h, w)
    } else {
        xyz_rates(pairs[1][0], pairs[1][1], pairs[2][0] / h, pairs[2][1] / h, w)
    };

    /// The inertia tensor of the moments `ixx, iyy, izz` and the products `ixy, ixz,
    /// iyz` (`ixy = integral of x y dm`, Etkin's sign): `[[ixx, -ixy, -ixz], [-ixy,
    /// iyy, -iyz], [-ixz, -iyz, izz]]`.
    fn inertia_tensor(ixx, iyy, izz, ixy, ixz, iyz) =
        [[ixx, -ixy, -ixz], [-ixy, iyy, -iyz], [-ixz, -iyz, izz]];

    /// The inertia tensor about the CG of a body of mass `m` whose moments and
    /// products about the body origin are `ib = (ixx, iyy, izz, ixy, ixz, iyz)` and
    /// whose CG is at `c` (appendix B, Housner and Hudson p. 153): `Ixxcg = Ixxb -
    /// m (Ycg^2 + Zcg^2)`, ..., `Ixycg = Ixyb - m Xcg Ycg`, ...
    fn inertia_about_cg(ib, m, c) = inertia_tensor(
        ib[0] - m * (c[1] * c[1] + c[2] * c[2]),
        ib[1] - m * (c[0] * c[0] + c[2] * c[2]),
        ib[2] - m * (c[0] * c[0] + c[1] * c[1]),
        ib[3] - m * (c[0] * c[1]),
        ib[4] - m * (c[0] * c[2]),
        ib[5] - m * (c[1] * c[2]),
    );

    /// The time derivative of `inertia_about_cg` for the rates `db` of the body
    /// moments and products, `dm` of the mass and `dc` of the CG location: e.g.
    /// `dIxxcg/dt = DXX - DM (Ycg^2 + Zcg^2) - 2 m (Ycg DCGy + Zcg DCGz)` and
    /// `dIxycg/dt = DXY - DM Xcg Ycg - m (DCGx Ycg + Xcg DCGy)`.
    fn inertia_rate_about_cg(db, m, dm, c, dc) = inertia_tensor(
        db[0] - dm * (c[1] * c[1] + c[2] * c[2]) - 2.0 * m * (c[1] * dc[1] + c[2] * dc[2]),
        db[1] - dm * (c[0] * c[0] + c[2] * c[2]) - 2.0 * m * (c[0] * dc[0] + c[2] * dc[2]),
        db[2] - dm * (c[0] * c[0] + c[1] * c[1]) - 2.0 * m * (c[0] * dc[0] + c[1] * dc[1]),
        db[3] - dm * (c[0] * c[1]) - m * (dc[0] * c[1] + c[0] * dc[1]),
        db[4] - dm * (c[0] * c[2]) - m * (dc[0] * c[2] + c[0] * dc[2]),
        db[5] - dm * (c[1] * c[2]) - m * (dc[1] * c[2] + c[1] * dc[2]),
    );

    component! {
        /// Rigid body dynamics (EASY5 AE component **RB**): the equations of motion
        /// of a general rigid body, with the angular momentum of rotating parts, a
        /// moving centre of gravity, varying mass and a varying inertia tensor; its
        /// attitude as a quaternion, direction cosines and the Euler angles and
        /// rates of any of the twelve gimbal orders. With its defaults it computes
        /// exactly the rigid body of benchmark B1 (`shared/benchmarks/B1-fleet.md`).
        ///
        /// **Frames** (data sheet "Coordinate Systems", appendix B). The *body* frame
        /// has its origin at a reference point of the body, x out of the nose, y to
        /// the right, z down; forces `fb`, moments `mb`, the CG location `cg` and
        /// the inertia are given in it, moments and inertia about its origin. The
        /// *CG* frame is parallel to it at the instantaneous centre of mass. The
        /// *nonrotating* frame is fixed in direction at time zero (the body starts
        /// aligned with it and is then turned through the Euler angles `eui`).
        ///
        /// **Rotational dynamics** (data sheet "Theory", Etkin p. 101). In the CG
        /// frame, with `I` the inertia tensor about the CG and `Hr` the angular
        /// momentum of the rotating parts:
        ///
        /// ```text
        /// I      = inertia about the body origin transferred to the CG (appendix B):
        ///          Ixxcg = IXX - MAS (Ycg^2 + Zcg^2)   Ixycg = IXY - MAS Xcg Ycg
        ///          Iyycg = IYY - MAS (Xcg^2 + Zcg^2)   Ixzcg = IXZ - MAS Xcg Zcg
        ///          Izzcg = IZZ - MAS (Xcg^2 + Ycg^2)   Iyzcg = IYZ - MAS Ycg Zcg
        ///          tensor [[Ixx, -Ixy, -Ixz], [-Ixy, Iyy, -Iyz], [-Ixz, -Iyz, Izz]]
        /// dI/dt  = the time derivative of that transfer, from DXX..DYZ, DM and DCG
        /// Mcg    = MB - CG x FB                         (appendix B, figure 3)
        /// H      = I w + HR
        /// Mcg    = dH/dt + w x H = dI/dt w + I dw/dt + DHR + w x (I w + HR)
        /// dw/dt  = I^-1 (Mcg - dI/dt w - DHR - w x (I w + HR))
        /// ```
        ///
        /// `w = (P, Q, R)` are the body rates (the same in the body and CG frames,
        /// whose axes are parallel). `HR` and `DHR` are in body axes, which is also
        /// their value in the CG frame: the spin angular momentum of a part turning
        /// relative to the body does not depend on the point it is taken about (the
        /// data sheet's "transform ... to the CG frame" is the identity). The solve
        /// `I^-1 (...)` is written out symbolically (`solve`), so the Jacobian through
        /// a varying inertia is exact.
        ///
        /// **Attitude** (data sheet; Tietze's stabilisation). The quaternion `q =
        /// (q0, q1, q2, q3)`, scalar first, turns body vectors into nonrotating ones,
        /// `v_nr = R(q) v_b`, with `TBN = R(q)` the matrix of `body_to_nonrotating`
        /// (D290-10279-1 sec. 5.2.3.1) and `TNB = TBN^T`:
        ///
        /// ```text
        /// dq/dt = 1/2 q (x) (0, w) + KQ (1 - |q|^2) q
        /// ```
        ///
        /// The first term is the data sheet's matrix `1/2 [[0, -P, -Q, -R], [P, 0, R,
        /// -Q], [Q, -R, 0, P], [R, Q, -P, 0]] q`. The second holds `|q| = 1`: a
        /// deviation `e = |q|^2 - 1` decays as `de/dt = -2 KQ (1 + e) e`, at the rate
        /// 2 `KQ` for small `e`, while the rotation is untouched (it only scales `q`).
        /// The data sheet credits the stabilisation to Tietze without its gain. Its
        /// list of inputs has `DUL` where its table has `EUL`: the same item
        /// misprinted, not a gain. The gain is therefore the parameter `kq`, 1 1/s by
        /// default (benchmark B1's).
        ///
        /// **Translational dynamics** (data sheet "Translation Dynamics"). In body
        /// axes `dv/dt = F/m - (v/m) dm/dt`, with `v = TNB VCG` the CG's velocity,
        /// then transformed and gravity added:
        ///
        /// ```text
        /// d VCG/dt = TBN (FB - DM TNB VCG) / MAS + G      (= ACC)
        /// VEL      = VCG - TBN (DCG + w x CG)
        /// UVW      = TNB VEL
        /// ```
        ///
        /// `VCG` (the state `vcg`) is the velocity of the centre of mass in
        /// nonrotating axes: the data sheet integrates the acceleration "to form the
        /// velocities with respect to the center of mass". `VEL` is the velocity of
        /// the body origin: the data sheet forms it by transforming `DCG` and adding;
        /// here it follows from the kinematics of a point at `-CG` from the CG in a
        /// body turning at `w` (Housner and Hudson), which gives the minus sign and the
        /// `w x CG` term the data sheet's sentence leaves out. With the CG at the body
        /// origin (the default) `VEL = VCG` and `UVW = TNB VCG`. The variable-mass
        /// term is the data sheet's: it makes `d(MAS VCG)/dt = TBN FB + MAS G`, as for
        /// mass that leaves (or joins) the body at rest in the nonrotating frame.
        ///
        /// **Euler angles** (data sheet "Selecting the Euler Angle Sequence"; Wertz,
        /// pp. 764-5). `EA = (a, b, c)` are the angles of the sequence `eul`, in its
        /// order: the body, starting aligned with the nonrotating frame, turns by `a`
        /// about the sequence's first axis, then by `b` about the second as the first
        /// rotation left it, then by `c` about the third, so that `TBN = R_1(a)
        /// R_2(b) R_3(c)` and (appendix B for `eul` = 6, yaw-pitch-roll) `TNB = T3(c)
        /// T2(b) T1(a)`. For the default, `EA = (psi, theta, phi)`. The angles come
        /// from the direction cosines, not from integration (appendix B's note).
        /// Each sequence is brought to one of two forms in its gimbal frame `P`
        /// (rows: the first axis, the second axis, their cross product):
        /// `P TBN P^T = Rx(a) Ry(b) Rz(+-c)` for the six Tait-Bryan orders 1-6 (`-`
        /// where the three axes are in a left-handed order: 2, 4, 6) and `Rx(a) Ry(b)
        /// Rx(c)` for the six symmetric orders 7-12. `P TBN P^T` is `R` of the
        /// quaternion `(q0, P (q1, q2, q3))`, and the body rates in that frame are `P
        /// w`; `P` is a signed permutation, so each branch of the sequence's table
        /// folds at compile time and choosing `eul` costs one select per element.
        /// The two forms' angles are Wertz's 1-2-3 and 1-2-1 formulas written with
        /// `atan2` (his `asin` and `acos` lose accuracy near the lock and leave their
        /// domain when `|q|` is not exactly 1):
        ///
        /// ```text
        /// Rx(a) Ry(b) Rz(c):  a = atan2(-r12, r22)  b = atan2(r02, h)   c = atan2(-r01, r00)  h = sqrt(r00^2 + r01^2)
        /// Rx(a) Ry(b) Rx(c):  a = atan2(r10, -r20)  b = atan2(h, r00)   c = atan2(r01, r02)   h = sqrt(r01^2 + r02^2)
        /// ```
        ///
        /// in Wertz's ranges: `a, c` in (-pi, pi], `b` in [-pi/2, pi/2] (orders 1-6)
        /// or [0, pi] (7-12). `DEA = d EA/dt` inverts Wertz's kinematic relation
        /// `w = a' R3(c)^T R2(b)^T e1 + b' R3(c)^T e2 + c' e3`:
        ///
        /// ```text
        /// Rx(a) Ry(b) Rz(c):  a' = (w0 cos c - w1 sin c)/cos b   b' = w0 sin c + w1 cos c   c' = w2 - a' sin b
        /// Rx(a) Ry(b) Rx(c):  a' = (w1 sin c + w2 cos c)/sin b   b' = w1 cos c - w2 sin c   c' = w0 - a' cos b
        /// ```
        ///
        /// with the sines and cosines read off the direction cosines (no
        /// trigonometric calls). At the gimbal lock of a sequence (`b = +-pi/2` for
        /// 1-6, `b = 0` or `pi` for 7-12, where only `a + c` or `a - c` is defined)
        /// met exactly, as at the aligned start of orders 7-12, RB sets `c = 0` and
        /// puts the whole rotation in `a`, with `c' = 0`, `b' = w1` and `a' = w2 sin
        /// b` (1-6) or `w0 cos b` (7-12); the body rate about the lost axis would
        /// need infinite angle rates and is not seen in `DEA`. Near the lock the
        /// rates grow as `1/cos b` (`1/sin b`), as they must.
        ///
        /// **Initial attitude.** The quaternion starts as `q_1(eui0) (x) q_2(eui1) (x)
        /// q_3(eui2)` (`q_k(e) = (cos(e/2), sin(e/2) axis_k)`), computed again when
        /// `eul` or `eui` is set. The data sheet's initial heading `HD0` belongs to the
        /// nonrotating frame (EA).
        ///
        /// **Outputs.** `ACC = d VCG/dt`, the acceleration of the centre of mass in
        /// nonrotating axes, gravity included; `ABC = TNB ACC`, VA's "F/M + G in body
        /// axes" (the data sheet's table writes `ACB`, its figure `ABC`, VA's input
        /// is `ABC`); `FMB = FB/MAS`; `WD = dw/dt`; `PQR = w`; `Q = q`. With the CG
        /// off the body origin, `ACC` and `ABC` are the CG's and `VEL`, `UVW` the
        /// origin's (VA adds its lever arms to both).
        ///
        /// **Names.** The data sheet's states `Q(4)`, `PQR(3)` and `VEL(3)` are also
        /// its outputs. A component's names must be unique, and links join outputs,
        /// so the outputs keep the data sheet's names (`q`, `pqr`, `vel`, which
        /// connect by name to EA and the force components) and the states are
        /// `quat`, `omega` and `vcg` (set their initial values by those names:
        /// `set_initial("rb.vcg", ...)`). `EUL` and `EUI` are parameters (the
        /// initial attitude depends on them); everything else the data sheet lists
        /// is an input, so that mass, CG and inertia may be connected or left at
        /// their defaults.
        ///
        /// **Defaults.** The data sheet gives none for mass, inertia or the
        /// velocity: they are the Boeing 747 of appendix C, case 3 (Etkin, Mach 0.8 at
        /// 12,192 m), as in benchmark B1: `MAS` 288460 kg, `IXX, IYY, IZZ` 2.4805e7,
        /// 4.4867e7, 6.7368e7 kg m^2, `IXZ` -2.1146e6 kg m^2 (B1's value; appendix C
        /// prints -2114600 and -2,114,660), the initial `VCG` (235.92, 0, 0) m/s
        /// (appendix C's U0; the data sheet: `VEL(1)` must never start at zero).
        /// `G` is the data sheet's (0, 0, 9.8) m/s^2, flat Earth.
        ///
        /// The mass and the inertia about the CG must stay positive (definite): a
        /// requirement checks them at the start of a run and at every instant.
        pub struct RigidBody {
            code "RB";
            parameters {
                /// Euler angle sequence (the gimbal orders above; 6 = yaw-pitch-roll)
                eul: i64 [-] = 6 where 1..=12,
                /// Initial values of the Euler angles, in the order of the sequence
                eui: [f64; 3] [rad] = 0.0,
                /// Quaternion stabilisation gain (Tietze; not in the data sheet)
                kq: f64 [1/s] = 1.0 where >= 0.0,
            }
            inputs {
                /// Sum of external forces, in body coordinates
                fb: [f64; 3] [N|lb] = 0.0,
                /// Sum of external moments about body axes (about the body origin)
                mb: [f64; 3] [N*m|lb*ft] = 0.0,
                /// Acceleration of gravity, in nonrotating coordinates
                g: [f64; 3] [m/s^2|ft/s^2] = [0.0, 0.0, 9.8],
                /// Location of the center of gravity with respect to the body system
                cg: [f64; 3] [m|ft] = 0.0,
                /// Rate of change of the location of the center of gravity
                dcg: [f64; 3] [m/s|ft/s] = 0.0,
                /// Mass of body
                mas: f64 [kg|slug] = 288460.0,
                /// Rate of change of mass
                dm: f64 [kg/s|slug/s] = 0.0,
                /// Moment of inertia about the body x axis (about the body origin)
                ixx: f64 [kg*m^2|slug*ft^2] = 2.4805e7,
                /// Moment of inertia about the body y axis
                iyy: f64 [kg*m^2|slug*ft^2] = 4.4867e7,
                /// Moment of inertia about the body z axis
                izz: f64 [kg*m^2|slug*ft^2] = 6.7368e7,
                /// Product of inertia, integral of x y dm
                ixy: f64 [kg*m^2|slug*ft^2] = 0.0,
                /// Product of inertia, integral of x z dm
                ixz: f64 [kg*m^2|slug*ft^2] = -2.1146e6,
                /// Product of inertia, integral of y z dm
                iyz: f64 [kg*m^2|slug*ft^2] = 0.0,
                /// Rate of change of IXX
                dxx: f64 [kg*m^2/s|slug*ft^2/s] = 0.0,
                /// Rate of change of IYY
                dyy: f64 [kg*m^2/s|slug*ft^2/s] = 0.0,
                /// Rate of change of IZZ
                dzz: f64 [kg*m^2/s|slug*ft^2/s] = 0.0,
                /// Rate of change of IXY
                dxy: f64 [kg*m^2/s|slug*ft^2/s] = 0.0,
                /// Rate of change of IXZ
                dxz: f64 [kg*m^2/s|slug*ft^2/s] = 0.0,
                /// Rate of change of IYZ
                dyz: f64 [kg*m^2/s|slug*ft^2/s] = 0.0,
                /// Angular momentum of rotating parts, in body axes
                hr: [f64; 3] [kg*m^2/s|slug*ft^2/s] = 0.0,
                /// Rate of change of the angular momentum of rotating parts
                dhr: [f64; 3] [kg*m^2/s^2|slug*ft^2/s^2] = 0.0,
            }
            states {
                /// Quaternion (scalar first) of the body's orientation (data sheet Q)
                quat: [f64; 4] [-] = euler_quaternion(gimbal_axes(eul), eui),
                /// Angular velocity of the body about body axes (data sheet PQR)
                omega: [f64; 3] [rad/s] = 0.0,
                /// Velocity of the center of mass in nonrotating coordinates (data sheet VEL)
                vcg: [f64; 3] [m/s|ft/s] = [235.92, 0.0, 0.0],
            }
            outputs {
                /// Quaternion used to compute body orientation
                q: [f64; 4] [-],
                /// Euler angles in the sequence specified by EUL
                ea: [f64; 3] [rad],
                /// Rate of change of the Euler angles
                dea: [f64; 3] [rad/s],
                /// Acceleration of the center of mass in nonrotating coordinates
                acc: [f64; 3] [m/s^2|ft/s^2],
                /// Acceleration of the center of mass in body coordinates
                abc: [f64; 3] [m/s^2|ft/s^2],
                /// F/M in body coordinates
                fmb: [f64; 3] [m/s^2|ft/s^2],
                /// Velocity of the body origin in nonrotating coordinates
                vel: [f64; 3] [m/s|ft/s],
                /// Velocity of the body origin in body coordinates (U, V, W)
                uvw: [f64; 3] [m/s|ft/s],
                /// Angular acceleration of the body about body axes
                wd: [f64; 3] [rad/s^2],
                /// Angular velocity of the body about body axes (P, Q, R)
                pqr: [f64; 3] [rad/s],
                /// Transformation from the body to the nonrotating frame
                tbn: [[f64; 3]; 3] [-],
                /// Transformation from the nonrotating to the body frame
                tnb: [[f64; 3]; 3] [-],
            }
            equations {
                let body_to_nr = body_to_nonrotating(quat);
                let nr_to_body = transpose(body_to_nr);

                // Rotation, in the CG frame.
                let inertia_b = [ixx, iyy, izz, ixy, ixz, iyz];
                let inertia = inertia_about_cg(inertia_b, mas, cg);
                let inertia_rate = inertia_rate_about_cg(
                    [dxx, dyy, dzz, dxy, dxz, dyz], mas, dm, cg, dcg);
                let moment_cg = mb - cross(cg, fb);
                let momentum = inertia * omega + hr;
                let omega_dot = solve(
                    inertia,
                    moment_cg - inertia_rate * omega - dhr - cross(omega, momentum),
                );
                require(
                    mas > 0.0 && inertia[0][0] > 0.0
                        && inertia[0][0] * inertia[1][1] - inertia[0][1] * inertia[1][0] > 0.0
                        && det(inertia) > 0.0,
                    "the mass and the inertia about the CG must be positive (definite)"
                );

                // Translation, in the nonrotating frame.
                let accel = body_to_nr * (fb - dm * (nr_to_body * vcg)) / mas + g;
                let velocity = vcg - body_to_nr * (dcg + cross(omega, cg));

                der(quat) = 0.5 * qmul(quat, [0.0, omega[0], omega[1], omega[2]])
                    + kq * (1.0 - dot(quat, quat)) * quat;
                der(omega) = omega_dot;
                der(vcg) = accel;

                // Euler angles and rates in the gimbal frame of the sequence.
                // The attitude in the gimbal frame P: the quaternion (q0, P (q1, q2, q3))
                // gives P TBN P^T (R(q) is quadratic in the vector part).
                let view = gimbal(eul, [quat[1], quat[2], quat[3]]);
                let attitude = body_to_nonrotating([quat[0], view[0][0], view[0][1], view[0][2]]);
                let axes = [view[1], view[2], view[3]];
                let rates = gimbal(eul, omega)[0];
                let symmetric = eul >= 7.0;
                let h = gimbal_h(attitude, symmetric);
                let locked = h == 0.0;
                // At the lock (h = 0) the branches not taken must see neither the
                // infinite derivative of h nor a division by it: there h is 0 in the
                // pairs and the divisor of the rates is 1.
                let pairs = gimbal_pairs(attitude, if locked { 0.0 } else { h }, symmetric, locked);
                let angles = [
                    atan2(pairs[0][0], pairs[0][1]),
                    atan2(pairs[1][0], pairs[1][1]),
                    atan2(pairs[2][0], pairs[2][1]),
                ];
                let angle_rates = gimbal_rates(pairs, if locked { 1.0 } else { h }, rates, symmetric, locked);
                // The third angle of the left-handed Tait-Bryan orders (2, 4, 6) turns
                // about minus the frame's z axis.
                let third = if symmetric { 1.0 } else { dot(cross(axes[0], axes[1]), axes[2]) };

                q = quat;
                ea = [angles[0], angles[1], third * angles[2]];
                dea = [angle_rates[0], angle_rates[1], third * angle_rates[2]];
                acc = accel;
                abc = nr_to_body * accel;
                fmb = fb / mas;
                vel = velocity;
                uvw = nr_to_body * velocity;
                wd = omega_dot;
                pqr = omega;
                tbn = body_to_nr;
                tnb = nr_to_body;
            }
        }
    }
}
