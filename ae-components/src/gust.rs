//! GU: discrete (1 - cosine) single-axis gust.

use ae_macros::component;

component! {
    /// Discrete (1 - cosine) single-axis gust (EASY5 AE component **GU**; Hoblit).
    ///
    /// `g = MAG/2 (1 - cos(2 pi phase))` while the gust is on, where the phase is
    /// `(t - TST)/LEN` in time mode (`mod` = 1) or `DP/LEN` in distance mode, `DP` being
    /// the distance penetrated into the gust (the integral of the body's x velocity
    /// `u[0]` since `TST`). The gust adds to the turbulence input on axis `AXS`
    /// (1 = X, 2 = Y, 3 = Z): `wm = wm_in + g e_axs`. (The data sheet's extracted text
    /// reads "default = 1 [Y], 0 [X], or 2 [Z]", which contradicts the tutorial's
    /// Table 2-4, "AXS = 3 (3=Z)" with "AXS=2" for the lateral (Y) gust; the tutorial's
    /// 1-based numbering is taken, with the data sheet's default of 1.)
    ///
    /// The switch state `sw` is 0 before, 1 during and 2 after the gust; it changes
    /// exactly at `t = TST` and at the end of the gust (a located zero crossing).
    /// `flg` other than 1 turns the gust off. `dp` is frozen in linear analysis.
    ///
    /// `LEN` and `AXS` are parameters here, not inputs as on the data sheet, so that
    /// their ranges are checked when they are set: a length of zero or less has no
    /// phase, and an axis other than 1, 2 or 3 would silently apply no gust.
    ///
    /// Ports: the data sheet's input `WM` (port 1) is `wm_in`, its output `WM`
    /// (port 2, shown as `WM2GU` in EASY5's plots) is `wm`, so that GU's output
    /// connects by name to the `wm` input of LL or LD. Defaults of `tst`, `len` and
    /// `mag` are the data sheet's typical gust (figure 10: a half-second gust beginning
    /// at 0.1 s), with a magnitude of 1 m/s.
    pub struct Gust {
        code "GU";
        parameters {
            /// Length of gust: a time (mode 1) or a distance
            len: f64 [s|m] = 0.5 where > 0.0,
            /// Wind axis: 1 X, 2 Y, 3 Z
            axs: i64 [-] = 1 where in [1, 2, 3],
        }
        inputs {
            /// On/off flag: 1 on, other off
            flg: f64 [-] = 1.0,
            /// Time at which the gust begins
            tst: f64 [s] = 0.1,
            /// Mode: 1 time, other distance
            r#mod: f64 [-] = 1.0,
            /// Body velocity vector
            u: [f64; 3] [m/s] = 0.0,
            /// Peak magnitude of gust
            mag: f64 [m/s] = 1.0,
            /// Turbulence input (data sheet port 1 `WM`)
            wm_in: [f64; 3] [m/s] = 0.0,
        }
        states {
            /// Distance the aircraft has penetrated the gust (distance mode only)
            #[frozen]
            dp: f64 [m] = 0.0,
        }
        switches {
            /// Gust status: 0 before, 1 during, 2 after
            sw: f64 [-] = 0.0,
        }
        outputs {
            /// Turbulence plus gust (data sheet port 2 `WM`)
            wm: [f64; 3] [m/s],
        }
        equations {
            let on = flg == 1.0;
            let time_mode = r#mod == 1.0;
            let during = sw == 1.0;
            let phase = if time_mode { (t - tst) / len } else { dp / len };
            let g = if during && on { 0.5 * mag * (1.0 - cos(2.0 * PI * phase)) } else { 0.0 };
            let axis = [
                if axs == 1 { 1.0 } else { 0.0 },
                if axs == 2 { 1.0 } else { 0.0 },
                if axs == 3 { 1.0 } else { 0.0 },
            ];
            wm = wm_in + axis * g;
            der(dp) = if during && !time_mode { u[0] } else { 0.0 };
            // Negative while the status holds; rising to zero moves it on (at the start of
            // a run, a status whose threshold is already passed moves on at once).
            let end = if time_mode { t - tst - len } else { dp - len };
            crossing(sw) = rising(if sw == 0.0 { t - tst } else { if during { end } else { -1.0 } });
            update(sw) = sw + 1.0;
        }
    }
}
