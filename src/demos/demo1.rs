//! Demo 1, the tutorial's linear airframe: LL and LD with their derivative tables LO
//! and LA (all four Mach rows of appendix C), two 1 - cosine gusts and the units
//! component, at appendix C case 3 (Mach 0.8, 12,192 m).

use std::path::Path;

use crate::components::{
    Gust, LateralDerivatives, LinearLateral, LinearLongitudinal, LongitudinalDerivatives, Units,
};
use crate::runtime::io::{read_ax, read_matrix_file};
use crate::runtime::{Model, Part};

use super::DemoError;

crate::model! {
    /// The tutorial model (EASY5 `ae_demo1`).
    pub struct Demo1 {
        un: Units,
        lo: LongitudinalDerivatives,
        la: LateralDerivatives,
        ll: LinearLongitudinal,
        ld: LinearLateral,
        gu: Gust,
        gu11: Gust,
    }
    connect {
        lo => ll;
        la => ld;
        gu => ll;
        gu11 => ld;
    }
}

/// Linear-model inputs, in the guide's order.
pub const INPUTS: [&str; 4] = ["ll.de", "ll.dp", "ld.da", "ld.dr"];

/// Linear-model outputs (the states), in the guide's order.
pub const OUTPUTS: [&str; 8] = [
    "ll.du", "ll.w", "ll.q", "ll.dt", "ld.v", "ld.p", "ld.r", "ld.phi",
];

/// The tutorial's six displays: (title, unit label, signals).
pub const DISPLAYS: [(&str, &str, &[&str]); 6] = [
    (
        "Display 1: gust profiles WM2GU(3), WM2GU11(2)",
        "m/s",
        &["gu.wm(3)", "gu11.wm(2)"],
    ),
    (
        "Display 2: Q LL, DT LL, NZ LL",
        "rad/s, rad, -",
        &["ll.q", "ll.dt", "ll.nz"],
    ),
    ("Display 3: DU LL, W LL", "m/s", &["ll.du", "ll.w"]),
    ("Display 4: R LD, PHI LD", "rad/s, rad", &["ld.r", "ld.phi"]),
    (
        "Display 5: V LD, P LD, PD LD",
        "m/s, rad/s, rad/s^2",
        &["ld.v", "ld.p", "ld.pd"],
    ),
    ("Display 6: BET LD, ALP LL", "rad", &["ld.bet", "ll.alp"]),
];

/// Build demo 1 from the shipped files in `data`: the derivative tables from the
/// tutorial's matrix-editor files, the flight condition from `si3.ax`, the gusts of
/// Table 2-4 from `demo1_gusts.ax`.
pub fn build(data: &Path) -> Result<Model<Demo1>, DemoError> {
    let mut model = Demo1::default().build()?;
    configure(&mut model, data)?;
    Ok(model)
}

/// Give any model holding demo 1's instances (`lo`, `la`, `ll`, `ld`, `gu`, `gu11`,
/// under those names) demo 1's data, as [`build`] does: a model that adds to demo 1
/// (a controller, a sensor) starts from the tutorial's airframe this way.
pub fn configure<C: Part>(model: &mut Model<C>, data: &Path) -> Result<(), DemoError> {
    let lo = read_matrix_file(&data.join("ae_derivatives_lo.V4x18"))?;
    model.set_parameter_from_matrix("lo", "cof", &lo)?;
    let la = read_matrix_file(&data.join("ae_derivatives_la.V4x16"))?;
    model.set_parameter_from_matrix("la", "cof", &la)?;
    model.apply_aux(&read_ax(&data.join("si3.ax"))?)?;
    model.apply_aux(&read_ax(&data.join("demo1_gusts.ax"))?)?;
    Ok(())
}
