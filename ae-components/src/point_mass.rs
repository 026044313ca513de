//! PM: point mass driven by gravity and external forces.

use ae_macros::component;

component! {
    /// Point mass (EASY5 AE component **PM**): a body driven by gravity and external
    /// forces, its orientation taken as always along its velocity, so that only its
    /// translation is integrated.
    ///
    /// Equations of motion (data sheet, "Theory"), in the nonrotating frame:
    ///
    /// - `AC = G + F/MAS`
    /// - `VE = integral of AC dt`, i.e. `VE' = AC`.
    ///
    /// **The nonrotating frame** is defined at time zero: `Xnr` and `Ynr` lie in the
    /// local horizontal plane, `Xnr` along the trace of the velocity on it, `Ynr` to
    /// the right and `Znr` down (the data sheet, as for SD). `F` and `G` are in that
    /// frame; gravity's default `(0, 0, 9.8)` points down.
    ///
    /// **The state is `vel`, the output `ve`.** The data sheet's `VE` is both a
    /// continuous state and an output; in the DSL a name is declared once and only
    /// outputs connect, so the state is `vel` (B1's name for the same velocity) and the
    /// output `ve = vel` connects by name. Set the initial velocity on `vel`.
    ///
    /// Choices where the data sheet is silent: `vel` starts at rest (0, 0, 0), to be set
    /// with the initial state (along `Xnr` by the frame's definition); `MAS` defaults
    /// to benchmark B1's 747, 288,460 kg (the mass LL uses), and must be positive (the
    /// equation divides by it). `MAS`, in the box of the data sheet's diagram, is a
    /// parameter; `F` and `G`, its ports, are inputs. Position is left to EA, which
    /// "PM connects automatically with", as the data sheet says.
    pub struct PointMass {
        code "PM";
        parameters {
            /// Mass of body
            mas: f64 [kg|slug] = 288460.0 where > 0.0,
        }
        inputs {
            /// External forces applied to body (nonrotating frame)
            f: [f64; 3] [N|lb] = 0.0,
            /// Acceleration caused by gravity (nonrotating frame)
            g: [f64; 3] [m/s^2|ft/s^2] = [0.0, 0.0, 9.8],
        }
        states {
            /// Velocity of body in nonrotating coordinates (the state behind `ve`)
            vel: [f64; 3] [m/s|ft/s] = 0.0,
        }
        outputs {
            /// Velocity of body in nonrotating coordinates
            ve: [f64; 3] [m/s|ft/s],
            /// Acceleration of body in nonrotating coordinates
            ac: [f64; 3] [m/s^2|ft/s^2],
        }
        equations {
            ac = g + f / mas;
            der(vel) = ac;
            ve = vel;
        }
    }
}
