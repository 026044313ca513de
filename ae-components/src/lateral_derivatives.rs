//! LA: lateral aerodynamic derivatives as functions of Mach.

use ae_macros::component;

component! {
    /// Lateral aerodynamic derivatives looked up against Mach number (EASY5 AE
    /// component **LA**), with the table lookup of EZAE0TB1 (linear interpolation,
    /// linear extrapolation; one row = constant derivatives).
    ///
    /// `cof` has N rows of 16 columns:
    /// `M CYB CYP CYR YDA YDR CLB CLP CLR LDA LDR CNB CNP CNR NDA NDR`.
    /// Its outputs connect by name to the inputs of LD.
    pub struct LateralDerivatives {
        code "LA";
        parameters {
            /// Array of aerodynamic derivatives, one row per Mach number
            cof: Table<16> [-],
        }
        inputs {
            /// Mach number
            m: f64 [-] = 0.0,
        }
        outputs {
            /// Cy beta
            cyb: f64 [1/rad],
            /// Cyp
            cyp: f64 [1/(rad/s)],
            /// Cyr
            cyr: f64 [1/(rad/s)],
            /// Cy delta-aileron
            yda: f64 [1/rad],
            /// Cy delta-rudder
            ydr: f64 [1/rad],
            /// Cl beta
            clb: f64 [1/rad],
            /// Clp
            clp: f64 [1/(rad/s)],
            /// Clr
            clr: f64 [1/(rad/s)],
            /// Cl delta-aileron
            lda: f64 [1/rad],
            /// Cl delta-rudder
            ldr: f64 [1/rad],
            /// Cn beta
            cnb: f64 [1/rad],
            /// Cnp
            cnp: f64 [1/(rad/s)],
            /// Cnr
            cnr: f64 [1/(rad/s)],
            /// Cn delta-aileron
            nda: f64 [1/rad],
            /// Cn delta-rudder
            ndr: f64 [1/rad],
        }
        equations {
            let c = lookup(cof, m);
            cyb = c[0];
            cyp = c[1];
            cyr = c[2];
            yda = c[3];
            ydr = c[4];
            clb = c[5];
            clp = c[6];
            clr = c[7];
            lda = c[8];
            ldr = c[9];
            cnb = c[10];
            cnp = c[11];
            cnr = c[12];
            nda = c[13];
            ndr = c[14];
        }
    }
}
