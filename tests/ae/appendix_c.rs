//! Appendix C of the AE Library guide (Boeing 747-100, from Etkin & Reid appendix E):
//! LL and LD, given each flight condition's SI data, rebuild the printed SI
//! characteristic (A) and control (B) matrices.
//!
//! Expected values: `printed_si` of `data/etkin_747_appendix_c.json`, the guide's
//! printed SI matrices. They are printed to five significant figures from inputs
//! (flight condition, nondimensional derivatives) that are themselves rounded to five,
//! so agreement is required to three significant figures of the element, with an
//! absolute floor for elements that print as zero or nearly so.
//!
//! Typos: no printed SI element disagrees beyond print rounding (the worst element,
//! case3_appE, differs by 7.4e-5 relative), so no element is excluded here. The
//! defects listed in the json's `known_text_defects` are all in the U.S.-common data
//! (case 1 US mass and X_w, Z_w; signs of three US B-matrix elements), which these
//! tests do not use; the one SI remark, case 2's dynamic pressure 8314.4 Pa being
//! 2.09 % above the US 170.02 lb/ft^2, is a defect of the source's flight condition
//! that the printed SI matrices share, so they still match LL/LD fed with 8314.4 Pa.

use std::collections::BTreeMap;

use ae::components::{
    LateralDerivatives, LinearLateral, LinearLongitudinal, LongitudinalDerivatives,
};
use ae::runtime::io::read_matrix_file;
use ae::runtime::linear::LinearModel;
use ae::runtime::{Model, Part};
use nalgebra::DMatrix;
use serde::Deserialize;

const APPENDIX: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/data/etkin_747_appendix_c.json"
);
const LO_TABLE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/ae_derivatives_lo.V4x18");
const LA_TABLE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/ae_derivatives_la.V4x16");

/// Gravity used throughout appendix C (its A matrices print -g = -9.8).
const G: f64 = 9.8;

/// Relative tolerance: three significant figures of the element.
const REL: f64 = 2e-3;
/// Absolute floor, as a fraction of the largest element of the row (print rounding of
/// elements near zero).
const FLOOR: f64 = 1e-6;

ae::model! {
    /// LL and LD side by side, fed directly with the nondimensional derivatives.
    struct Airframe {
        ll: LinearLongitudinal,
        ld: LinearLateral,
    }
    connect {}
}

ae::model! {
    /// The tutorial's chain: derivative tables looked up at the case's Mach.
    struct TabulatedAirframe {
        lo: LongitudinalDerivatives,
        la: LateralDerivatives,
        ll: LinearLongitudinal,
        ld: LinearLateral,
    }
    connect {
        lo => ll;
        la => ld;
    }
}

#[derive(Debug, Deserialize)]
struct Appendix {
    cases: BTreeMap<String, Case>,
}

#[derive(Debug, Deserialize)]
struct Case {
    dims_si: Dimensions,
    fc_si: FlightCondition,
    nondim: Nondimensional,
    printed_si: Printed,
}

#[derive(Debug, Deserialize)]
struct Dimensions {
    #[serde(rename = "S")]
    s: f64,
    b: f64,
    c: f64,
}

#[derive(Debug, Deserialize)]
#[allow(non_snake_case)]
struct FlightCondition {
    mach: f64,
    U0: f64,
    m: f64,
    Ix: f64,
    Iy: f64,
    Iz: f64,
    Izx: f64,
    Q: f64,
}

/// Columns [u, alpha, q, alphadot, delta_e] for Cx, Cz, Cm and
/// [beta, p, r, delta_a, delta_r] for Cy, Cl, Cn.
#[derive(Debug, Deserialize)]
#[allow(non_snake_case)]
struct Nondimensional {
    Cx: [f64; 5],
    Cz: [f64; 5],
    Cm: [f64; 5],
    Cy: [f64; 5],
    Cl: [f64; 5],
    Cn: [f64; 5],
}

#[derive(Debug, Deserialize)]
#[allow(non_snake_case)]
struct Printed {
    A_long: [[f64; 4]; 4],
    B_long: [[f64; 2]; 4],
    A_lat: [[f64; 4]; 4],
    B_lat: [[f64; 2]; 4],
}

const CASES: [&str; 4] = ["case1", "case2", "case3_indicated", "case3_appE"];

fn appendix() -> Appendix {
    let text = std::fs::read_to_string(APPENDIX).expect("read the appendix C json");
    serde_json::from_str(&text).expect("parse the appendix C json")
}

/// LL's nondimensional-derivative inputs from the case's columns.
fn longitudinal_derivatives(n: &Nondimensional) -> [(&'static str, f64); 13] {
    // LL has no Cxq or Cx-alphadot input (nor has the data sheet's A matrix those
    // terms); appendix C prints both as 0 for every case.
    assert_eq!(
        (n.Cx[2], n.Cx[3]),
        (0.0, 0.0),
        "Cxq and Cx-alphadot are 0 in appendix C"
    );
    [
        ("cxu", n.Cx[0]),
        ("cxa", n.Cx[1]),
        ("xde", n.Cx[4]),
        ("czu", n.Cz[0]),
        ("cza", n.Cz[1]),
        ("czq", n.Cz[2]),
        ("zad", n.Cz[3]),
        ("zde", n.Cz[4]),
        ("cmu", n.Cm[0]),
        ("cma", n.Cm[1]),
        ("cmq", n.Cm[2]),
        ("mad", n.Cm[3]),
        ("mde", n.Cm[4]),
    ]
}

/// LD's nondimensional-derivative inputs from the case's columns.
fn lateral_derivatives(n: &Nondimensional) -> [(&'static str, f64); 15] {
    [
        ("cyb", n.Cy[0]),
        ("cyp", n.Cy[1]),
        ("cyr", n.Cy[2]),
        ("yda", n.Cy[3]),
        ("ydr", n.Cy[4]),
        ("clb", n.Cl[0]),
        ("clp", n.Cl[1]),
        ("clr", n.Cl[2]),
        ("lda", n.Cl[3]),
        ("ldr", n.Cl[4]),
        ("cnb", n.Cn[0]),
        ("cnp", n.Cn[1]),
        ("cnr", n.Cn[2]),
        ("nda", n.Cn[3]),
        ("ndr", n.Cn[4]),
    ]
}

/// Flight condition, dimensions and dynamic pressure of LL and LD (instances `ll`, `ld`).
fn set_flight_condition<C: Part>(model: &mut Model<C>, case: &Case) {
    let (fc, dims) = (&case.fc_si, &case.dims_si);
    let ll = [
        ("mas", fc.m),
        ("u0", fc.U0),
        ("th0", 0.0),
        ("g", G),
        ("s", dims.s),
        ("cbr", dims.c),
        ("iyy", fc.Iy),
    ];
    let ld = [
        ("mas", fc.m),
        ("u0", fc.U0),
        ("th0", 0.0),
        ("g", G),
        ("s", dims.s),
        ("brf", dims.b),
        ("ixx", fc.Ix),
        ("izz", fc.Iz),
        ("izx", fc.Izx),
    ];
    for (instance, values) in [("ll", &ll[..]), ("ld", &ld[..])] {
        for &(name, value) in values {
            model.set_parameter(instance, name, &[value]).unwrap();
        }
        model
            .set_input(&format!("{instance}.qbr"), &[fc.Q])
            .unwrap();
    }
}

/// A over (ll.st, ld.sta) and B over (ll.de, ll.dp, ld.da, ld.dr) at the trim point.
fn linear_model<C: Part>(model: &mut Model<C>) -> LinearModel {
    let x0 = model.initial_state().to_vec();
    let lin = model
        .linearize(0.0, &x0, &["ll.de", "ll.dp", "ld.da", "ld.dr"], &[])
        .unwrap();
    let states: Vec<String> = (1..=4)
        .map(|k| format!("ll.st({k})"))
        .chain((1..=4).map(|k| format!("ld.sta({k})")))
        .collect();
    assert_eq!(lin.state_names, states);
    lin
}

/// Check every element of one block of `computed`, whose top-left corner is at
/// `corner`, against its printed value; returns the worst relative discrepancy.
fn compare_block<const N: usize>(
    case: &str,
    block: &str,
    computed: &DMatrix<f64>,
    corner: (usize, usize),
    printed: &[[f64; N]; 4],
) -> f64 {
    let mut worst: f64 = 0.0;
    for (i, row) in printed.iter().enumerate() {
        let row_max = row.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for (j, &expected) in row.iter().enumerate() {
            let value = computed[(corner.0 + i, corner.1 + j)];
            let error = (value - expected).abs();
            assert!(
                error <= REL * expected.abs() + FLOOR * row_max,
                "{case} {block}({},{}): computed {value:e}, printed {expected:e}",
                i + 1,
                j + 1
            );
            if expected != 0.0 {
                worst = worst.max(error / expected.abs());
            }
        }
    }
    // Outside the block, on its rows, everything is exactly zero: the linear
    // longitudinal and lateral equations do not couple.
    for i in corner.0..corner.0 + 4 {
        for j in (0..computed.ncols()).filter(|j| !(corner.1..corner.1 + N).contains(j)) {
            assert_eq!(
                computed[(i, j)],
                0.0,
                "{case} {block}: coupling element ({i},{j})"
            );
        }
    }
    worst
}

/// Compare the four printed matrices; returns the worst relative discrepancy.
fn compare_case(name: &str, case: &Case, lin: &LinearModel) -> f64 {
    let p = &case.printed_si;
    [
        compare_block(name, "A_long", &lin.a, (0, 0), &p.A_long),
        compare_block(name, "A_lat", &lin.a, (4, 4), &p.A_lat),
        compare_block(name, "B_long", &lin.b, (0, 0), &p.B_long),
        compare_block(name, "B_lat", &lin.b, (4, 2), &p.B_lat),
    ]
    .into_iter()
    .fold(0.0, f64::max)
}

#[test]
fn ll_and_ld_rebuild_the_printed_si_matrices() {
    let appendix = appendix();
    for name in CASES {
        let case = &appendix.cases[name];
        let mut model = Airframe::default().build().unwrap();
        set_flight_condition(&mut model, case);
        for (input, value) in longitudinal_derivatives(&case.nondim) {
            model.set_input(&format!("ll.{input}"), &[value]).unwrap();
        }
        for (input, value) in lateral_derivatives(&case.nondim) {
            model.set_input(&format!("ld.{input}"), &[value]).unwrap();
        }
        let worst = compare_case(name, case, &linear_model(&mut model));
        println!("{name}: largest relative discrepancy from the printed SI matrices {worst:.2e}");
        // Print rounding of five-figure data: measured 3.4e-5 (case 1) to 7.4e-5
        // (case3_appE); anything near 1e-3 would mean a formula error.
        assert!(worst < 1e-4, "{name}: worst relative discrepancy {worst:e}");
    }
}

#[test]
fn derivative_tables_at_each_case_mach_rebuild_the_printed_si_matrices() {
    // The tutorial's files hold one row per appendix C case (Mach .2, .5, .8, .9):
    // LO and LA looked up at the case's Mach must give the same matrices.
    let appendix = appendix();
    let lo = read_matrix_file(LO_TABLE.as_ref()).unwrap();
    let la = read_matrix_file(LA_TABLE.as_ref()).unwrap();
    for name in CASES {
        let case = &appendix.cases[name];
        let mut model = TabulatedAirframe::default().build().unwrap();
        model.set_parameter("lo", "cof", &lo.values).unwrap();
        model.set_parameter("la", "cof", &la.values).unwrap();
        model.set_input("lo.m", &[case.fc_si.mach]).unwrap();
        model.set_input("la.m", &[case.fc_si.mach]).unwrap();
        set_flight_condition(&mut model, case);
        let worst = compare_case(name, case, &linear_model(&mut model));
        assert!(
            worst < 1e-4,
            "{name} via LO/LA: worst relative discrepancy {worst:e}"
        );
    }
}
