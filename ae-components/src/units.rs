//! UN: the unit system of a model, with conversion factors and physical constants.

use ae_macros::component;

component! {
    /// Units specification (EASY5 AE component **UN**): SI (`un` = 0, the default) or
    /// U.S.-common units (any other value) for the whole model.
    ///
    /// Conversion factors from SI to U.S.-common units (CRC handbook; exact where the
    /// definitions are exact: 1 ft = 0.3048 m, 1 lb = 4.4482216152605 N,
    /// 1 slug = 14.593902937 kg):
    /// `mtf` meters to feet, `kts` kilograms to slugs, `ntp` newtons to pounds,
    /// `ktr` kelvin to rankine, `press` N/m^2 to lb/ft^2, `dens` kg/m^3 to slug/ft^3.
    ///
    /// Physical constants in the selected units (Bate, Mueller & White):
    /// `kg` the Earth's gravitational constant (3.986012e14 m^3/s^2), `r0` the Earth's
    /// equatorial radius (6378.145 km), `we` the Earth's rotation rate
    /// (7.292115856e-5 rad/s).
    pub struct Units {
        code "UN";
        inputs {
            /// Unit system selector: 0 SI, other U.S. common
            un: f64 [-] = 0.0,
        }
        outputs {
            /// Meters to feet
            mtf: f64 [ft/m],
            /// Kilograms to slugs
            kts: f64 [slug/kg],
            /// Newtons to pounds
            ntp: f64 [lb/N],
            /// Kelvin to Rankine
            ktr: f64 [R/K],
            /// N/m^2 to lb/ft^2
            press: f64 [-],
            /// kg/m^3 to slug/ft^3
            dens: f64 [-],
            /// Earth gravitational constant
            kg: f64 [m^3/s^2|ft^3/s^2],
            /// Earth equatorial radius
            r0: f64 [m|ft],
            /// Earth rotation rate
            we: f64 [rad/s],
        }
        equations {
            let m_to_ft = 1.0 / 0.3048;
            let kg_to_slug = 1.0 / 14.593902937206364;
            let n_to_lb = 1.0 / 4.4482216152605;
            mtf = m_to_ft;
            kts = kg_to_slug;
            ntp = n_to_lb;
            ktr = 1.8;
            press = n_to_lb / (m_to_ft * m_to_ft);
            dens = kg_to_slug / (m_to_ft * m_to_ft * m_to_ft);
            let us = un != 0.0;
            kg = if us { 3.986012e14 * m_to_ft * m_to_ft * m_to_ft } else { 3.986012e14 };
            r0 = if us { 6378145.0 * m_to_ft } else { 6378145.0 };
            we = 7.292115856e-5;
        }
    }
}
