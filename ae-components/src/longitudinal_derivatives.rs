//! LO: longitudinal aerodynamic derivatives as functions of Mach.

use ae_macros::component;

component! {
    /// Longitudinal aerodynamic derivatives looked up against Mach number (EASY5 AE
    /// component **LO**), with the table lookup of EZAE0TB1: linear interpolation
    /// between rows, linear extrapolation beyond the first and last rows. With one row
    /// (the data sheet's N = 0 or 1) the derivatives are constant.
    ///
    /// `cof` has N rows of 18 columns:
    /// `M CXA XAD CXU XDE CZA ZAD CZU CZQ ZDE CMA MAD CMU CMQ MDE CXO CZO CMO`.
    /// Its outputs connect by name to the inputs of LL.
    pub struct LongitudinalDerivatives {
        code "LO";
        parameters {
            /// Array of aerodynamic derivatives, one row per Mach number
            cof: Table<18> [-],
        }
        inputs {
            /// Mach number
            m: f64 [-] = 0.0,
        }
        outputs {
            /// Cx alpha: influence of alpha on x-force
            cxa: f64 [1/rad],
            /// Cx alpha-dot
            xad: f64 [1/(rad/s)],
            /// Cxu: influence of forward speed perturbation on x-force
            cxu: f64 [-],
            /// Cx delta-elevator
            xde: f64 [1/rad],
            /// Cz alpha
            cza: f64 [1/rad],
            /// Cz alpha-dot
            zad: f64 [1/(rad/s)],
            /// Czu
            czu: f64 [-],
            /// Czq
            czq: f64 [1/(rad/s)],
            /// Cz delta-elevator
            zde: f64 [1/rad],
            /// Cm alpha
            cma: f64 [1/rad],
            /// Cm alpha-dot
            mad: f64 [1/(rad/s)],
            /// Cmu
            cmu: f64 [-],
            /// Cmq
            cmq: f64 [1/(rad/s)],
            /// Cm delta-elevator
            mde: f64 [1/rad],
            /// Trim x-force coefficient
            cxo: f64 [-],
            /// Trim z-force coefficient
            czo: f64 [-],
            /// Trim pitching-moment coefficient
            cmo: f64 [-],
        }
        equations {
            let c = lookup(cof, m);
            cxa = c[0];
            xad = c[1];
            cxu = c[2];
            xde = c[3];
            cza = c[4];
            zad = c[5];
            czu = c[6];
            czq = c[7];
            zde = c[8];
            cma = c[9];
            mad = c[10];
            cmu = c[11];
            cmq = c[12];
            mde = c[13];
            cxo = c[14];
            czo = c[15];
            cmo = c[16];
        }
    }
}
