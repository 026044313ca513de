//! XF: forces in a local frame to forces and moments about the CG.

use ae_macros::library;

library! {
    /// Local-to-body direction cosine matrix `TLB = Ry(e[1])^T Rz(e[0])^T Rx(e[2])^T`
    /// for the local frame reached from the body frame by pitch `e[1]` about y, then
    /// yaw `e[0]` about the new z, then roll `e[2]` about the newest x, each `R` the
    /// frame rotation about its axis (`Rz(a) = [[c, s, 0], [-s, c, 0], [0, 0, 1]]`).
    /// Its columns are the local axes in body components.
    fn local_to_body(e) = [
        [
            cos(e[1]) * cos(e[0]),
            sin(e[1]) * sin(e[2]) - cos(e[1]) * sin(e[0]) * cos(e[2]),
            sin(e[1]) * cos(e[2]) + cos(e[1]) * sin(e[0]) * sin(e[2]),
        ],
        [sin(e[0]), cos(e[0]) * cos(e[2]), -cos(e[0]) * sin(e[2])],
        [
            -sin(e[1]) * cos(e[0]),
            cos(e[1]) * sin(e[2]) + sin(e[1]) * sin(e[0]) * cos(e[2]),
            cos(e[1]) * cos(e[2]) - sin(e[1]) * sin(e[0]) * sin(e[2]),
        ],
    ];

    component! {
        /// Transform forces to the CG frame (EASY5 AE component **XF**): forces given
        /// in a local frame at a point of the body become forces and moments about the
        /// CG, in the CG frame (body axes at the CG).
        ///
        /// Equations (data sheet, "Computation of Forces and Moments"):
        ///
        /// - `FCG = TLB F`
        /// - `MCG = (LOC - CG) x FCG`
        ///
        /// **The local frame** has its origin at the force point `LOC` and its
        /// orientation given by `EUL`. The data sheet: "Euler angles EUL in yaw-pitch-roll
        /// order, that is, begin with the local frame and the body frame axes aligned.
        /// Pitch the local frame, then yaw it, and then roll it to its final
        /// orientation." Its nozzle example sets `EUL = (yaw deflection + yaw
        /// misalignment, pitch deflection, zero)`, so the elements are
        /// `EUL = (yaw, pitch, roll)` and the rotations are applied in the order pitch
        /// `EUL(2)` about the body y axis, yaw `EUL(1)` about the new z, roll `EUL(3)`
        /// about the new x. With `Rx, Ry, Rz` the frame rotations about one axis (body
        /// components to rotated components, as in Etkin's `Lx, Ly, Lz`), the
        /// body-to-local matrix is `Rx(EUL(3)) Rz(EUL(1)) Ry(EUL(2))` and
        ///
        /// ```text
        /// TLB = Ry(th)^T Rz(ps)^T Rx(ph)^T =
        ///   [ cth cps   sth sph - cth sps cph   sth cph + cth sps sph ]
        ///   [ sps       cps cph                 -cps sph              ]
        ///   [ -sth cps  cth sph + sth sps cph   cth cph - sth sps sph ]
        /// ```
        ///
        /// (`ps, th, ph = EUL(1), EUL(2), EUL(3)`). A positive yaw turns local +x to
        /// body +y, a positive pitch turns it to body -z (up): a thrust `(T, 0, 0)`
        /// pitched up by `th` gives `FCG = (T cos th, 0, -T sin th)`.
        ///
        /// **`FXD`**, "fixed orientation (default = 0) or moving (other)", lets EASY5
        /// compute `TLB` once from the initial `EUL` when the orientation is fixed. Here
        /// `TLB` is computed from the current `EUL` in both cases. With a fixed
        /// orientation `EUL` is constant, so the results are the same as EASY5's, and a
        /// fixed `TLB` has no state to keep. (Holding `TLB` at its time-zero value would
        /// need a switch taken at the first instant: the DSL's initial values read
        /// parameters only, and `EUL` is an input.) `FXD` is kept, and read by nothing,
        /// so that data files that set it apply unchanged; an `EUL` driven while `FXD`
        /// is 0 is followed rather than frozen.
        ///
        /// Ports: the data sheet's names, lowercase. `F`, `CG` and `EUL` are inputs (its
        /// diagram's ports: the CG moves as fuel burns, a nozzle swivels); `LOC` and
        /// `FXD`, in the diagram's box, are parameters. The diagram labels the outputs
        /// `FB(3)` and `MB(3)`, its table `FCG(3)` and `MCG(3)`; the table's names are
        /// used (the guide sums XF's outputs in vector summers before RB's `FB` and
        /// `MB`). All defaults are 0, as the data sheet gives none but `FXD`'s.
        pub struct ForceTransform {
            code "XF";
            parameters {
                /// Location at which forces act with respect to body frame
                loc: [f64; 3] [m|ft] = 0.0,
                /// Fixed orientation (0) or moving (other); results do not depend on it
                fxd: f64 [-] = 0.0,
            }
            inputs {
                /// Forces in local frame
                f: [f64; 3] [N|lb] = 0.0,
                /// Location of body CG with respect to body frame
                cg: [f64; 3] [m|ft] = 0.0,
                /// Orientation of local frame with respect to body frame: yaw, pitch,
                /// roll, applied pitch first, then yaw, then roll
                eul: [f64; 3] [rad] = 0.0,
            }
            outputs {
                /// Forces in CG frame
                fcg: [f64; 3] [N|lb],
                /// Moments about CG in CG frame
                mcg: [f64; 3] [N*m|lb*ft],
            }
            equations {
                fcg = local_to_body(eul) * f;
                mcg = cross(loc - cg, fcg);
            }
        }
    }
}
