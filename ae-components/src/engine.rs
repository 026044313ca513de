//! EN: first-order lag engine.

use ae_macros::component;

component! {
    /// First-order lag engine (EASY5 AE component **EN**): a source of thrust that
    /// follows the throttle with a first-order lag, the EASY5 general-purpose lag the
    /// guide says EN is based on.
    ///
    /// Equations (data sheet, "Theory"; the lag is `TMX/(TC s + 1)` from `TP` to `TH`):
    ///
    /// - `TH' = (TP TMX - TH)/TC`, with `TH(0) = TPN TMX`: the engine starts at its
    ///   nominal thrust, as the guide's example 5 starts near trim by setting only
    ///   `TMX` and `TPN`. Its step response from `TH(0)` is
    ///   `TH(t) = TP TMX + (TH(0) - TP TMX) e^(-t/TC)`.
    /// - `F = (TH, 0, 0)`: the thrust acts along the local +x axis; elements 2 and 3 are
    ///   identically zero so that `F` connects to XF's input `f` by name.
    /// - `FN = (TPN TMX, 0, 0)`: the nominal thrust, "from the nominal throttle setting
    ///   and time-zero maximum thrust".
    /// - `DF = F - FN`: the incremental thrust.
    ///
    /// **`TMX` is a parameter.** The data sheet allows `TMX` to be driven (the guide's
    /// example 6 drives engine 4's through a lag to fail it). A driven `TMX` would need
    /// its time-zero value for `TH(0)` and `FN`, and the DSL's initial values can read
    /// parameters only (reading an input is the compile error `an initial value can
    /// use parameters and numbers only`). Nothing is lost: `TMX` enters the dynamics
    /// only through `TP TMX`, so a time-varying maximum thrust `TMX(t)` is exactly
    /// `TP(t) TMX(t)/TMX(0)` on the input `tp` with `tmx = TMX(0)`, with the same `F`,
    /// `FN` and `DF`. `TMX` is also the time-zero value the data sheet's `FN` asks for.
    ///
    /// Defaults: the data sheet gives none. `TMX` = 70,000 N and `TPN` = 0.65 are the
    /// guide's example 5 ("Maximum engine thrust was set to 70,000 N and the nominal
    /// throttle position to 0.65"); `TP` = 0.65 and `TC` = 1 s are benchmark B1's, so
    /// that `TH(0)` = 45,500 N and an unconnected engine stays at its nominal thrust.
    /// `TPN` is a throttle position, from 0 to 1; `TMX` may be 0 (a dead engine) but not
    /// negative; `TC` must be positive (the lag divides by it). `TP` is an input and not
    /// limited: the data sheet's "(0-1)" describes it, and a throttle beyond is the
    /// caller's to prevent.
    ///
    /// Ports: the data sheet's names, lowercase; `tc` is the time constant (`t` is the
    /// time). Only `tp` is an input; `TPN`, `TMX` and `TC`, in the box of the data
    /// sheet's diagram, are parameters.
    pub struct Engine {
        code "EN";
        parameters {
            /// Nominal throttle position (0-1)
            tpn: f64 [-] = 0.65 where 0.0..=1.0,
            /// Maximum engine thrust
            tmx: f64 [N|lb] = 70000.0 where >= 0.0,
            /// Engine time constant
            tc: f64 [s] = 1.0 where > 0.0,
        }
        inputs {
            /// Throttle position (0-1)
            tp: f64 [-] = 0.65,
        }
        states {
            /// Thrust (starts at the nominal thrust `tpn tmx`)
            th: f64 [N|lb] = tpn * tmx,
        }
        outputs {
            /// Engine force in local coordinates, `(th, 0, 0)`
            f: [f64; 3] [N|lb],
            /// Incremental force in local coordinates, `f - fn`
            df: [f64; 3] [N|lb],
            /// Nominal force in local coordinates, `(tpn tmx, 0, 0)`
            r#fn: [f64; 3] [N|lb],
        }
        equations {
            der(th) = (tp * tmx - th) / tc;
            f = [th, 0.0, 0.0];
            r#fn = [tpn * tmx, 0.0, 0.0];
            df = f - r#fn;
        }
    }
}
