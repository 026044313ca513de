//! EA: the Earth. Gravity in the nonrotating frame and navigation (altitude, latitude,
//! longitude, heading, rate of climb) from the position it integrates.
//!
//! # Frames
//!
//! - **Earth-centred (EC)**, fixed at t = 0 and not rotating with the Earth (data sheet
//!   theory, appendix B "Inertial coordinates", its figure 8): `x` from the centre out
//!   of the north pole, `y` in the equatorial plane towards 90 deg E, `z` in the
//!   equatorial plane towards 180 deg (so the meridian of 0 deg lies along `-z`). A
//!   point at latitude `la`, longitude `lo` and distance `r` from the centre is
//!   `r [sin la, cos la sin lo, -cos la cos lo]`.
//! - **Inertial**: the EC axes with their origin moved to the body at t = 0. The
//!   states `pos` are the body's position in it (appendix B; data sheet: "continuous
//!   states POS(3) are the position of the body with respect to the initial
//!   position").
//! - **Nonrotating (NR)** (RB's data sheet, appendix B "Nonrotating coordinates"):
//!   origin at the body, axes fixed at t = 0: `x` north turned through the initial
//!   heading `hdi` about the local vertical, `z` down, `x`-`y` the local horizontal at
//!   t = 0. RB integrates its velocity `vel` in this frame; EA takes it and gives RB
//!   its gravity `g` in the same frame.
//! - **Local north-east-down (NED)** at the body's present position.
//!
//! # Transformations (appendix B)
//!
//! A vector's EC components go to the NED components at latitude `la` and longitude
//! `lo` by `T2(la) T1(lo)`, `T1` the rotation through `lo` about `x_EC`, `T2` through
//! `la` about the new `y` (east):
//!
//! ```text
//!             | cos la   -sin la sin lo   sin la cos lo |   north
//! N(la, lo) = |   0         cos lo           sin lo     |   east
//!             | -sin la  -cos la sin lo   cos la cos lo |   down
//! ```
//!
//! (the appendix's matrices lost their signs in extraction; these are the ones for
//! which its rows are north, east and down, as its figures 9 to 11 describe). The NR
//! frame is the NED frame of the initial point turned through the heading,
//! `T_ECNR = T3(hdi) N(lai, loi)` with `T3(h) = [[cos h, sin h, 0], [-sin h, cos h, 0],
//! [0, 0, 1]]`, and a point's NR and EC coordinates are related by appendix B's
//! `1_NR = T_ECNR 1_EC + [0, 0, R0 + h0]`.
//!
//! # Equations (the data sheet's computation sequence)
//!
//! - At t = 0 the body is at `r_0 = (R0 + ali) u(lai, loi)` in EC, `u` the unit vector
//!   above, `R0` UN's Earth radius `r0` (for `mode` = 3, the WGS-84 point below).
//! - `der(pos) = T_ECNR^T vel`, and the EC position is `r = r_0 + pos`.
//! - Latitude `lat = atan2(r_x, rho)`, `rho = hypot(r_y, r_z)` the distance from the
//!   polar axis; longitude with respect to the nonrotating Earth `lnr = atan2(r_y,
//!   -r_z)`; with respect to the rotating Earth `lon = lnr - we t`, computed as the
//!   `atan2` of the position turned back through `we t` about the pole, so that it
//!   stays in (-pi, pi]; altitude `alt = |r| - R0`. At t = 0, `lon = lnr = loi`: the
//!   Earth-fixed meridians and the inertial ones coincide then.
//! - The velocity in NED, `v_NED = N(lat, lnr) T_ECNR^T vel`, gives the heading `hd =
//!   atan2(v_E, v_N)` (positive east of north) and the rate of climb `roc = -v_D`.
//!   This is the velocity `vel` as RB gives it, with respect to the nonrotating frame
//!   (the data sheet transforms "the given velocity"); no Earth rotation is taken out.
//! - Gravity `g_EC(r)` by the model `mode` selects, then `g = T_ECNR g_EC` (the data
//!   sheet goes through NED and back; the product is the same rotation).
//!
//! # Gravity models
//!
//! - `mode` = 0, **flat**: `g = [0, 0, g_flat]` in NR, constant, down along the initial
//!   vertical. The EA data sheet gives no value; `g_flat` is RB's data sheet's
//!   flat-Earth gravity, 9.8 m/s^2 (32.2 ft/s^2 in U.S.-common units), so a model
//!   with EA in flat mode gets the gravity RB's default `G` would give.
//! - `mode` = 1, **spherical** (default): inverse square, `g_EC = -mu r/|r|^3`, `mu`
//!   UN's `kg` (Bate, Mueller & White, eq. 1.3-5).
//! - `mode` = 2, **zonal harmonics J2, J3, J4**: the gradient of
//!   `U = (mu/r) (1 - sum_n J_n (R0/r)^n P_n(s))`, `s = r_x/r` the sine of the
//!   geocentric latitude, `P_n` the Legendre polynomials (Vallado, *Fundamentals of
//!   Astrodynamics and Applications*, 4th ed., sec. 8.6.1; Bate, Mueller & White ch.
//!   1). With `q` either equatorial component (`r_y` or `r_z`) and `k = R0/r`:
//!
//!   ```text
//!   g_q = -mu q/r^3 [1 - 3/2 J2 k^2 (5 s^2 - 1) - 5/2 J3 k^3 (7 s^3 - 3 s)
//!                      - 15/8 J4 k^4 (21 s^4 - 14 s^2 + 1)]
//!   g_x = -mu/r^2 [s - 3/2 J2 k^2 s (5 s^2 - 3) - 1/2 J3 k^3 (35 s^4 - 30 s^2 + 3)
//!                    - 5/8 J4 k^4 s (63 s^4 - 70 s^2 + 15)]
//!   ```
//!
//!   (the polar component written without Vallado's `r/z` term, so that it is
//!   defined on the equator). The data sheet's reference, Tietze's unpublished note,
//!   and its coefficients are not at hand: the coefficients are EGM-96's zonals
//!   (Lemoine et al., NASA/TP-1998-206861, fully normalised `C20` = -0.484165371736e-3,
//!   `C30` = 0.957254173792e-6, `C40` = 0.539873863789e-6, `J_n = -sqrt(2n + 1) C_n0`):
//!   `J2` = 1.0826266835531513e-3, `J3` = -2.5326564853322355e-6, `J4` =
//!   -1.619621591367e-6, with UN's `kg` and `r0` as `mu` and the reference radius.
//! - `mode` = 3, **WGS-84 rotating ellipsoid** (beyond the data sheet): the J2 field
//!   above (J3 = J4 = 0) with WGS-84's own constants, and geodetic navigation on the
//!   ellipsoid. The constants are NIMA TR8350.2 (3rd ed., 2000, tables 3.1 to 3.3):
//!   `a` = 6378137 m, `f` = 1/298.257223563, `GM` = 3.986004418e14 m^3/s^2, Earth rate
//!   `we` = 7.292115e-5 rad/s, and `J2 = -sqrt(5) C20` = 1.08262998905e-3 from
//!   WGS 84's original defining `C20` = -484.16685e-6 (the value SGP4 and most
//!   WGS-84 orbit codes use). In this mode UN's `kg`, `r0` and `we` are not used; the
//!   lengths follow the model's units (feet when UN's `r0` is in feet, as AT decides).
//!
//! # Geodetic latitude and altitude (`mode` = 3)
//!
//! The initial point is the geodetic one: `r_0 = [(N (1 - e^2) + ali) sin lai,
//! (N + ali) cos lai sin loi, -(N + ali) cos lai cos loi]`, `N = a/sqrt(1 - e^2
//! sin^2 lai)`, `e^2 = f (2 - f)` (TR8350.2 eq. 4-14), and the NR frame's local
//! horizontal at t = 0 is the ellipsoid's tangent plane (`N(lai, loi)` with the
//! geodetic latitude). From the position, latitude and altitude are Heikkinen's exact
//! closed form (M. Heikkinen, "Geschlossene Formeln zur Berechnung räumlicher
//! geodätischer Koordinaten aus rechtwinkligen Koordinaten", Z. Vermess. 107, 1982;
//! the same as J. Zhu, IEEE Trans. AES 30, 1994), no iteration: with `p = rho` and `Z
//! = r_x`, `b = a (1 - f)`, `e'^2 = e^2/(1 - e^2)`,
//!
//! ```text
//! F = 54 b^2 Z^2,  G = p^2 + (1 - e^2) Z^2 - e^2 (a^2 - b^2),  c = e^4 F p^2/G^3
//! S = cbrt(1 + c + sqrt(c^2 + 2c)),  P = F/(3 (S + 1/S + 1)^2 G^2),  Q = sqrt(1 + 2 e^4 P)
//! p0 = -P e^2 p/(1 + Q) + sqrt(a^2/2 (1 + 1/Q) - P (1 - e^2) Z^2/(Q (1 + Q)) - P p^2/2)
//! U = sqrt((p - e^2 p0)^2 + Z^2),  V = sqrt((p - e^2 p0)^2 + (1 - e^2) Z^2)
//! alt = U (1 - b^2/(a V)),  lat = atan2(Z + e'^2 b^2 Z/(a V), p)
//! ```
//!
//! Two rewritings keep it and its Jacobian finite where the textbook form is not:
//! `sqrt(c^2 + 2c)` is `|w| sqrt(c + 2)` with `w = e^2 b Z p sqrt(54/G^3)` (`c = w^2`),
//! whose derivative is finite on the equator, where `c` = 0; and the square root in
//! `p0`, zero at the poles in exact arithmetic, is of its argument clamped at 0 (a
//! rounding below zero there would give NaN). The form holds wherever `G > 0`, i.e.
//! outside about 43 km of the Earth's centre. The round trip is good to a few ulp of
//! the coordinates (`tests/ae/earth.rs`).
//!
//! # Units, names and limits
//!
//! Lengths, `vel` and `g` are in the model's units: UN's `kg`, `r0` and `we` (inputs
//! of the same names, defaulting to UN's SI values) set them, and `un => ea`
//! connects them. Angles in are in degrees (the data sheet's `hdi`, `loi`, `lai`),
//! angles out in radians. The data sheet's `MOD` is `mode` (`mod` is a Rust keyword).
//! Its rate of climb is listed as `ROC` in the component's summary and as `ALR` ("rate
//! of change of altitude") in its output table: the output is `roc`. `pos` is a state
//! (the data sheet's POS(3), states and output at once): record it, or set its initial
//! value to place a body relative to the origin, by the name `ea.pos`.
//!
//! On the polar axis the longitudes are undefined (`atan2(0, 0)` = 0 is returned) and
//! the Jacobian is not finite; a heading of a purely vertical velocity is 0 likewise.

use ae_macros::library;

library! {
    /// Unit vector of latitude `la`, longitude `lo` in the Earth-centred frame.
    fn up(la, lo) = [sin(la), cos(la) * sin(lo), -cos(la) * cos(lo)];

    /// Earth-centred to local north-east-down at latitude `la`, longitude `lo`:
    /// appendix B's `T2(la) T1(lo)`.
    fn ec_to_ned(la, lo) = [
        [cos(la), -sin(la) * sin(lo), sin(la) * cos(lo)],
        [0.0, cos(lo), sin(lo)],
        [-sin(la), -cos(la) * sin(lo), cos(la) * cos(lo)],
    ];

    /// Rotation through the heading `h` about the vertical: appendix B's `T3(h)`.
    fn turn(h) = [[cos(h), sin(h), 0.0], [-sin(h), cos(h), 0.0], [0.0, 0.0, 1.0]];

    /// The bracket of the equatorial components of the zonal field, at `s` the sine
    /// of the geocentric latitude and `k = R/r` (Vallado sec. 8.6.1).
    fn equatorial(s, k, j2, j3, j4) = 1.0
        - 1.5 * j2 * k * k * (5.0 * s * s - 1.0)
        - 2.5 * j3 * powi(k, 3) * (7.0 * powi(s, 3) - 3.0 * s)
        - 1.875 * j4 * powi(k, 4) * (21.0 * powi(s, 4) - 14.0 * s * s + 1.0);

    /// The bracket of the polar component, `s` less the zonal terms.
    fn polar(s, k, j2, j3, j4) = s
        - 1.5 * j2 * k * k * s * (5.0 * s * s - 3.0)
        - 0.5 * j3 * powi(k, 3) * (35.0 * powi(s, 4) - 30.0 * s * s + 3.0)
        - 0.625 * j4 * powi(k, 4) * s * (63.0 * powi(s, 4) - 70.0 * s * s + 15.0);

    /// Zonal gravity at `r` (Earth-centred, polar axis `x`), distance `d = |r|`.
    fn zonal_at(mu, re, j2, j3, j4, r, d) = [
        -mu / (d * d) * polar(r[0] / d, re / d, j2, j3, j4),
        -mu * r[1] / powi(d, 3) * equatorial(r[0] / d, re / d, j2, j3, j4),
        -mu * r[2] / powi(d, 3) * equatorial(r[0] / d, re / d, j2, j3, j4),
    ];

    component! {
        /// Earth (EASY5 AE component **EA**): gravity in the nonrotating frame for a
        /// flat (`mode` 0), spherical (1, default), zonal-harmonic J2-J4 (2) or
        /// WGS-84 J2 ellipsoidal (3) Earth, and navigation: altitude, latitude,
        /// longitude (rotating and nonrotating Earth), heading and rate of climb, from
        /// the position `pos` it integrates from RB's velocity `vel`. The frames,
        /// every equation and their sources are in the module documentation
        /// ([`crate::earth`] in the source; summarised here).
        ///
        /// Frames: Earth-centred `x` north pole, `y` 90 deg E, `z` 180 deg, fixed at
        /// t = 0; `pos` in those axes from the body's initial point; `vel` and `g` in
        /// RB's nonrotating frame, the local north-east-down frame at t = 0 turned
        /// through `hdi`, `T_ECNR = T3(hdi) N(lai, loi)` (appendix B).
        ///
        /// - `der(pos) = T_ECNR^T vel`; `r = r_0 + pos`, `r_0 = (r0 + ali) [sin lai,
        ///   cos lai sin loi, -cos lai cos loi]` (geodetic on WGS-84 for `mode` 3).
        /// - `lat = atan2(r_x, hypot(r_y, r_z))`, `lnr = atan2(r_y, -r_z)`, `lon =
        ///   lnr - we t`, `alt = |r| - r0` (geodetic, Heikkinen's closed form, for
        ///   `mode` 3).
        /// - `v = N(lat, lnr) T_ECNR^T vel` (NED): `hd = atan2(v_E, v_N)`, `roc = -v_D`.
        /// - `g = T_ECNR g_EC`: flat `[0, 0, 9.8]` m/s^2 in NR (RB's data sheet's
        ///   value; 32.2 ft/s^2), spherical `-kg r/|r|^3`, zonal EGM-96 J2, J3, J4
        ///   (Vallado sec. 8.6.1), WGS-84 J2 (NIMA TR8350.2: a = 6378137 m, f =
        ///   1/298.257223563, GM = 3.986004418e14 m^3/s^2, J2 = 1.08262998905e-3,
        ///   we = 7.292115e-5 rad/s).
        ///
        /// Names: the data sheet's `MOD` is `mode`, its `ROC`/`ALR` is `roc`; `pos`
        /// is the state POS(3). `un => ea` connects `kg`, `r0`, `we`.
        pub struct Earth {
            code "EA";
            parameters {
                /// Gravity model: 0 flat, 1 spherical, 2 zonal harmonic, 3 WGS-84 ellipsoid
                mode: i64 [-] = 1 where in [0, 1, 2, 3],
                /// Initial heading, positive east of north
                hdi: f64 [deg] = 0.0,
                /// Initial longitude, positive east of zero
                loi: f64 [deg] = 0.0,
                /// Initial latitude, positive north of the equator (geodetic for mode 3)
                lai: f64 [deg] = 0.0 where -90.0..=90.0,
                /// Initial altitude
                ali: f64 [m|ft] = 0.0,
            }
            inputs {
                /// Velocity of the body in the nonrotating frame (from RB)
                vel: [f64; 3] [m/s|ft/s] = 0.0,
                /// Earth gravitational constant (from UN)
                kg: f64 [m^3/s^2|ft^3/s^2] = 3.986012e14,
                /// Earth equatorial radius (from UN)
                r0: f64 [m|ft] = 6378145.0,
                /// Earth rotation rate (from UN)
                we: f64 [rad/s] = 7.292115856e-5,
            }
            states {
                /// Position of the body in the inertial frame, from its initial point
                pos: [f64; 3] [m|ft] = 0.0,
            }
            outputs {
                /// Acceleration of gravity in the nonrotating frame
                g: [f64; 3] [m/s^2|ft/s^2],
                /// Altitude (geodetic for mode 3)
                alt: f64 [m|ft],
                /// Heading of the velocity, positive east of north
                hd: f64 [rad],
                /// Rate of change of altitude (data sheet ROC, ALR)
                roc: f64 [m/s|ft/s],
                /// Latitude, positive north of the equator (geocentric; geodetic for mode 3)
                lat: f64 [rad],
                /// Longitude with respect to a nonrotating Earth
                lnr: f64 [rad],
                /// Longitude with respect to the rotating Earth
                lon: f64 [rad],
            }
            equations {
                let deg = PI / 180.0;
                let (la0, lo0, hd0) = (lai * deg, loi * deg, hdi * deg);
                let wgs = mode == 3;
                // U.S.-common units when UN's Earth radius is in feet (as AT decides).
                let us = r0 > 2.0 * 6378145.0;
                let metre = if us { 1.0 / 0.3048 } else { 1.0 };

                // WGS-84 (NIMA TR8350.2), lengths in the model's unit.
                let a = 6378137.0 * metre;
                let flattening = 1.0 / 298.257223563;
                let b = a * (1.0 - flattening);
                let e2 = flattening * (2.0 - flattening);
                let gm = 3.986004418e14 * powi(metre, 3);

                // The body at t = 0 in the Earth-centred frame, and T_ECNR.
                let n0 = a / sqrt(1.0 - e2 * sin(la0) * sin(la0));
                let geodetic0 = [
                    (n0 * (1.0 - e2) + ali) * sin(la0),
                    (n0 + ali) * cos(la0) * sin(lo0),
                    -(n0 + ali) * cos(la0) * cos(lo0),
                ];
                let origin = if wgs { geodetic0 } else { (r0 + ali) * up(la0, lo0) };
                let tecnr = turn(hd0) * ec_to_ned(la0, lo0);
                let vel_ec = transpose(tecnr) * vel;
                der(pos) = vel_ec;

                // Position, distance from the centre and from the polar axis.
                let r = origin + pos;
                let d = norm(r);
                let p = hypot(r[1], r[2]);

                // Geodetic latitude and altitude: Heikkinen's closed form.
                let z = r[0];
                let gh = p * p + (1.0 - e2) * z * z - e2 * (a * a - b * b);
                let w = e2 * b * z * p * sqrt(54.0 / powi(gh, 3));
                let c = w * w;
                let cube = powf(1.0 + c + abs(w) * sqrt(c + 2.0), 1.0 / 3.0);
                let big_p = 54.0 * b * b * z * z / (3.0 * powi(cube + 1.0 / cube + 1.0, 2) * gh * gh);
                let big_q = sqrt(1.0 + 2.0 * e2 * e2 * big_p);
                let foot = -big_p * e2 * p / (1.0 + big_q)
                    + sqrt(max(
                        0.5 * a * a * (1.0 + 1.0 / big_q)
                            - big_p * (1.0 - e2) * z * z / (big_q * (1.0 + big_q))
                            - 0.5 * big_p * p * p,
                        0.0,
                    ));
                let u = hypot(p - e2 * foot, z);
                let v = sqrt((p - e2 * foot) * (p - e2 * foot) + (1.0 - e2) * z * z);
                let h_geodetic = u * (1.0 - b * b / (a * v));
                let lat_geodetic = atan2(z + e2 / (1.0 - e2) * b * b * z / (a * v), p);

                alt = if wgs { h_geodetic } else { d - r0 };
                lat = if wgs { lat_geodetic } else { atan2(z, p) };
                lnr = atan2(r[1], -r[2]);
                // Earth-fixed longitude: the position turned back through we t.
                let spin = (if wgs { 7.292115e-5 } else { we }) * t;
                lon = atan2(
                    r[1] * cos(spin) + r[2] * sin(spin),
                    -r[2] * cos(spin) + r[1] * sin(spin),
                );

                let vel_ned = ec_to_ned(lat, lnr) * vel_ec;
                hd = atan2(vel_ned[1], vel_ned[0]);
                roc = -vel_ned[2];

                let g_flat = if us { 32.2 } else { 9.8 };
                let g_ec = if mode == 1 {
                    -kg / powi(d, 3) * r
                } else if mode == 2 {
                    zonal_at(kg, r0, 1.0826266835531513e-3, -2.5326564853322355e-6,
                             -1.619621591367e-6, r, d)
                } else {
                    zonal_at(gm, a, 1.08262998905e-3, 0.0, 0.0, r, d)
                };
                g = if mode == 0 { [0.0, 0.0, g_flat] } else { tecnr * g_ec };
            }
        }
    }
}
