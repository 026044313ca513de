//! Demo 5, the guide's Example 5: the nonlinear 747 airframe (RB, EA, AT, AP, AF, four
//! EN/XF engines) at appendix C case 3, as four submodels under UN: aerodynamics
//! (Figure 37), environment (Figure 38), engines (Figure 39) and airframe (Figure 40).
//!
//! **Data** (`data/demo5.ax`). Case 3 of appendix C (Mach 0.8 at 12,192 m): RB's mass
//! and inertia, AF's reference area and lengths and `U0`, EA's initial altitude, the
//! derivatives of LO and LA as one Mach row each (case 3: the guide "added the aero
//! derivatives directly to the LO and LA components", so they do not vary with Mach),
//! `TMX` 70,000 N and the throttle 0.65 (the guide). The engines' positions are not in
//! the guide (its Figure 39 is lost): they are read off the 747 drawing of Etkin and
//! Reid's appendix E as B1 has them, inboard pair at `y = +-12 m`, outboard at
//! `+-21 m`, on the CG's `x` and `z` (their thrust line through the CG, so they give no
//! pitching moment). EN's time constant, absent from the guide, is 1 s.
//!
//! **The speed derivatives.** AF scales its coefficients by the dynamic pressure of the
//! moment, `qbar = rho V^2/2`, so a change of speed changes the force by
//! `rho U0 S C0 + rho U0 S Cu/2` per m/s. Appendix C's dimensional derivatives are
//! `Zu = rho U0 S Czu/2` and `Xu = rho U0 S Cxu/2` exactly (-25945 N s/m and -1981.7
//! at case 3): Etkin's `Czu`, `Cxu` are taken at the trim dynamic pressure and already
//! hold the `2 C0` terms (with thrust balancing drag, the trim `Cx` of aircraft and
//! engines together is 0). Demo 5 therefore gives AF `Cxu - 2 Cxo` and `Czu - 2 Czo`
//! (-0.02197 and -0.1136 at case 3), so that it has appendix C's airframe. With the
//! table's values as they stand the phugoid is at 0.0867 rad/s, 29 % above demo 1's
//! 0.0672 (and twice as damped): the ambiguity of the derivatives, not of the model.
//! `Cmu` needs no change: the trimmed `Cm` is 0.
//!
//! **Trim.** Newton on RB's pitch (the quaternion's scalar and `y` parts), the throttle
//! (the gain's input) and the elevator (AF's `DE`), for zero `u'`, `w'` and `q'` of the
//! centre of mass and a unit quaternion, wings level at `U0` = 235.92 m/s, gusts off.
//!
//! **Linearisation.** At the trim, with EA's position states frozen (as demo 1's
//! linear airframe, the density does not change with altitude) and AP's
//! differentiation states kept; the five modes of demo 1 are matched to the nearest of
//! demo 5's eigenvalues.

use std::path::Path;

use crate::components::{
    AeroForces, AeroParameters, Earth, Engine, ForceTransform, Gain, Gust, LateralDerivatives,
    LongitudinalDerivatives, RigidBody, StandardAtmosphere, Units, VectorSummer,
};
use crate::runtime::io::{read_ax, read_matrix_file, MatrixFile};
use crate::runtime::linear::LinearModel;
use crate::runtime::output::TimeHistory;
use crate::runtime::{Model, SimOptions, Simulation, Trim, TrimReport};

use super::DemoError;

crate::model! {
    /// The aerodynamics submodel (the guide's Figure 37): LO and LA give the
    /// derivatives, AP the flight condition, AF the forces and moments.
    pub struct Aerodynamics {
        lo: LongitudinalDerivatives,
        la: LateralDerivatives,
        ap: AeroParameters,
        af: AeroForces,
    }
    connect {
        lo => af;
        la => af;
        ap => af;
        ap.m => lo.m;
        ap.m => la.m;
    }
}

crate::model! {
    /// The environment submodel (Figure 38): the two gusts of demo 1 summed into the
    /// wind vector, the Earth (EA) and the atmosphere at its altitude (AT).
    pub struct Environment {
        gu: Gust,
        gu11: Gust,
        wind: VectorSummer,
        ea: Earth,
        at: StandardAtmosphere,
    }
    connect {
        gu.wm => wind.u1;
        gu11.wm => wind.u2;
        ea.alt => at.alt;
    }
}

crate::model! {
    /// The engine submodel (Figure 39): one throttle (a gain) for four first-order
    /// engines, each with its force transformation to the CG, summed by two chains of
    /// vector summers (forces, moments).
    pub struct Engines {
        throttle: Gain,
        en: [Engine; 4],
        xf: [ForceTransform; 4],
        fs: VectorSummer,
        fsum: VectorSummer,
        ms: VectorSummer,
        msum: VectorSummer,
    }
    connect {
        throttle.y => en[0].tp;
        throttle.y => en[1].tp;
        throttle.y => en[2].tp;
        throttle.y => en[3].tp;
        en[k] => xf[k];
        xf[0].fcg => fs.u1;
        xf[1].fcg => fs.u2;
        xf[2].fcg => fs.u3;
        fs.y => fsum.u1;
        xf[3].fcg => fsum.u2;
        xf[0].mcg => ms.u1;
        xf[1].mcg => ms.u2;
        xf[2].mcg => ms.u3;
        ms.y => msum.u1;
        xf[3].mcg => msum.u2;
    }
}

crate::model! {
    /// The airframe submodel (Figure 40): RB, with two vector summers adding the
    /// aerodynamic and engine forces and moments.
    pub struct Airframe {
        rb: RigidBody,
        fsum: VectorSummer,
        msum: VectorSummer,
    }
    connect {
        fsum.y => rb.fb;
        msum.y => rb.mb;
    }
}

crate::model! {
    /// Demo 5 (EASY5 `ae_demo5`): UN and the four submodels.
    pub struct Demo5 {
        un: Units,
        aero: Aerodynamics,
        env: Environment,
        engines: Engines,
        airframe: Airframe,
    }
    connect {
        un.kg => env.ea.kg;
        un.r0 => env.ea.r0;
        un.we => env.ea.we;
        un.r0 => env.at.r0;
        airframe.rb.uvw => aero.ap.uvw;
        airframe.rb.tnb => aero.ap.tnb;
        airframe.rb.uvw => aero.af.uvw;
        airframe.rb.pqr => aero.af.pqr;
        env.wind.y => aero.ap.uw;
        env.at.rho => aero.ap.rho;
        env.at.vs => aero.ap.vs;
        airframe.rb.vel => env.ea.vel;
        env.ea.g => airframe.rb.g;
        aero.af.fab => airframe.fsum.u1;
        engines.fsum.y => airframe.fsum.u2;
        aero.af.mab => airframe.msum.u1;
        engines.msum.y => airframe.msum.u2;
    }
}

/// The engines' spanwise positions, m (Etkin and Reid's appendix E drawing, as B1).
pub const ENGINE_Y: [f64; 4] = [-21.0, -12.0, 12.0, 21.0];

/// The trim's unknown states: pitch (the quaternion's scalar and `y` parts), the
/// engines' thrusts and AP's alpha filter; and its unknown inputs: throttle, elevator.
pub const TRIM_STATES: [&str; 7] = [
    "airframe.rb.quat(1)",
    "airframe.rb.quat(3)",
    "engines.en[0].th",
    "engines.en[1].th",
    "engines.en[2].th",
    "engines.en[3].th",
    "aero.ap.aaa",
];
pub const TRIM_INPUTS: [&str; 2] = ["engines.throttle.u", "aero.af.de"];

/// The trim's conditions, derivatives that vanish: no acceleration along `x` and `z`,
/// no pitch acceleration, a unit quaternion (its scalar part steady), steady thrusts
/// and a steady alpha filter.
pub const TRIM_CONDITIONS: [&str; 9] = [
    "airframe.rb.vcg(1)",
    "airframe.rb.vcg(3)",
    "airframe.rb.omega(2)",
    "airframe.rb.quat(1)",
    "engines.en[0].th",
    "engines.en[1].th",
    "engines.en[2].th",
    "engines.en[3].th",
    "aero.ap.aaa",
];

/// Build demo 5 from the shipped files in `data`: case 3 from `demo5.ax`, the case 3
/// rows of the derivative tables, and demo 1's gusts (`demo1_gusts.ax`), off.
pub fn build(data: &Path) -> Result<Model<Demo5>, DemoError> {
    let mut model = Demo5::default().build()?;
    // The Mach 0.8 row of each table: constant derivatives, as the guide enters them.
    let case3 = |file: &str| -> Result<MatrixFile, DemoError> {
        let table = read_matrix_file(&data.join(file))?;
        let row = (0..table.rows)
            .filter_map(|r| table.row(r))
            .find(|row| row[0] == 0.8)
            .ok_or_else(|| DemoError::Analysis(format!("{} has no Mach 0.8 row", table.file)))?
            .to_vec();
        Ok(MatrixFile {
            file: table.file.clone(),
            rows: 1,
            cols: table.cols,
            values: row,
        })
    };
    let mut lo = case3("ae_derivatives_lo.V4x18")?;
    // Columns M CXA XAD CXU XDE CZA ZAD CZU CZQ ZDE CMA MAD CMU CMQ MDE CXO CZO CMO.
    let (cxu, czu, cxo, czo) = (3, 7, 15, 16);
    lo.values[cxu] -= 2.0 * lo.values[cxo];
    lo.values[czu] -= 2.0 * lo.values[czo];
    model.set_parameter_from_matrix("aero.lo", "cof", &lo)?;
    model.set_parameter_from_matrix("aero.la", "cof", &case3("ae_derivatives_la.V4x16")?)?;
    model.apply_aux(&read_ax(&data.join("demo1_gusts.ax"))?)?;
    model.apply_aux(&read_ax(&data.join("demo5.ax"))?)?;
    for (k, y) in ENGINE_Y.iter().enumerate() {
        let en = format!("engines.en[{k}]");
        model.set_parameter(&en, "tmx", &[70000.0])?;
        model.set_parameter(&en, "tpn", &[0.65])?;
        model.set_parameter(&format!("engines.xf[{k}]"), "loc", &[0.0, *y, 0.0])?;
    }
    // The first summer of each chain adds all three of its inputs.
    model.set_parameter("engines.fs", "c3", &[1.0])?;
    model.set_parameter("engines.ms", "c3", &[1.0])?;
    Ok(model)
}

/// Trims `model` at its present flight condition (see the module's doc) and leaves it
/// there: the trimmed states become the initial ones, the controls its inputs.
pub fn trim(model: &mut Model<Demo5>) -> Result<TrimReport, DemoError> {
    let mut trim = Trim::new();
    for state in TRIM_STATES {
        trim = trim.unknown_state(state);
    }
    for input in TRIM_INPUTS {
        trim = trim.unknown_input(input);
    }
    for condition in TRIM_CONDITIONS {
        trim = trim.zero_derivative(condition);
    }
    Ok(model.trim(&trim)?)
}

/// The linear model at the present initial state, EA's position frozen.
pub fn linearize(model: &mut Model<Demo5>) -> Result<LinearModel, DemoError> {
    model.freeze("env.ea.pos")?;
    let x0 = model.initial_state().to_vec();
    let linear = model.linearize(
        0.0,
        &x0,
        &["aero.af.de", "aero.af.da", "aero.af.dr"],
        &["airframe.rb.uvw", "airframe.rb.pqr", "airframe.rb.ea"],
    );
    model.unfreeze("env.ea.pos")?;
    Ok(linear?)
}

/// An eigenvalue as `(re, im)`, 1/s.
pub type Eigenvalue = (f64, f64);

/// One of demo 1's modes beside the nearest eigenvalue of demo 5: `(demo 1, demo 5,
/// |demo 5 - demo 1| / |demo 1|)`, eigenvalues as `(re, im)` with `im >= 0`.
pub type ModePair = ((f64, f64), (f64, f64), f64);

/// Each of `reference`'s modes (upper half-plane) with the nearest of `eigenvalues`.
pub fn match_modes(reference: &[Eigenvalue], eigenvalues: &[Eigenvalue]) -> Vec<ModePair> {
    let upper = |l: &&Eigenvalue| l.1 >= 0.0;
    reference
        .iter()
        .filter(upper)
        .map(|&(re, im)| {
            let nearest = eigenvalues
                .iter()
                .filter(upper)
                .min_by(|a, b| {
                    let d = |l: &&Eigenvalue| (l.0 - re).hypot(l.1 - im);
                    d(a).total_cmp(&d(b))
                })
                .copied()
                .unwrap_or((f64::NAN, f64::NAN));
            let difference = (nearest.0 - re).hypot(nearest.1 - im) / re.hypot(im);
            ((re, im), nearest, difference)
        })
        .collect()
}

/// The eigenvalues of `linear` as `(re, im)`.
pub fn eigenvalues(linear: &LinearModel) -> Vec<Eigenvalue> {
    linear.eigenvalues().iter().map(|l| (l.re, l.im)).collect()
}

/// The signals the gust comparison plots: demo 5's body velocities, rates and Euler
/// angles.
pub const RESPONSE: [&str; 3] = ["airframe.rb.uvw", "airframe.rb.pqr", "airframe.rb.ea"];

/// Simulates `model` from its initial state with `options`, recording [`RESPONSE`]
/// and the flight path (`env.ea.alt`, `aero.ap.vta`).
pub fn simulate(model: &mut Model<Demo5>, options: &SimOptions) -> Result<Simulation, DemoError> {
    let mut signals = RESPONSE.to_vec();
    signals.extend(["env.ea.alt", "aero.ap.vta", "aero.ap.alp", "aero.ap.bet"]);
    model
        .simulate(options, &signals)
        .map_err(|e| DemoError::Simulation(Box::new(e)))
}

/// Demo 5's gust response as perturbations from the trim, beside demo 1's, on demo 1's
/// time grid: `U - U*`, `W - W*`, `Q`, `THETA - THETA*`, `V`, `P`, `R`, `PHI` (body
/// axes; demo 1's are stability axes, `alpha*` = 0.02 deg apart), each under the names
/// `demo5 X` and `demo1 X`.
pub fn perturbations(nonlinear: &TimeHistory, linear: &TimeHistory) -> TimeHistory {
    let column = |h: &TimeHistory, name: &str| h.names.iter().position(|n| n == name);
    // (label, unit, demo 5 column, demo 1 signal)
    let pairs = [
        ("U", "m/s", "airframe.rb.uvw(1)", "ll.du"),
        ("W", "m/s", "airframe.rb.uvw(3)", "ll.w"),
        ("Q", "rad/s", "airframe.rb.pqr(2)", "ll.q"),
        ("THETA", "rad", "airframe.rb.ea(2)", "ll.dt"),
        ("V", "m/s", "airframe.rb.uvw(2)", "ld.v"),
        ("P", "rad/s", "airframe.rb.pqr(1)", "ld.p"),
        ("R", "rad/s", "airframe.rb.pqr(3)", "ld.r"),
        ("PHI", "rad", "airframe.rb.ea(3)", "ld.phi"),
    ];
    let mut names = Vec::new();
    let mut units = Vec::new();
    for (label, unit, _, _) in pairs {
        names.extend([format!("demo5 {label}"), format!("demo1 {label}")]);
        units.extend([unit, unit]);
    }
    let mut out = TimeHistory::new(names, units);
    let first = nonlinear.rows.first().cloned().unwrap_or_default();
    for (k, (&t, row)) in nonlinear.time.iter().zip(&nonlinear.rows).enumerate() {
        let Some(linear_row) = linear.rows.get(k) else {
            break;
        };
        let mut values = Vec::new();
        for (label, _, nl, l) in pairs {
            let n = column(nonlinear, nl).map_or(f64::NAN, |c| row[c]);
            // Rates and lateral quantities start at 0; U, W, THETA from the trim.
            let base = match label {
                "U" | "W" | "THETA" => column(nonlinear, nl).map_or(0.0, |c| first[c]),
                _ => 0.0,
            };
            values.push(n - base);
            values.push(column(linear, l).map_or(f64::NAN, |c| linear_row[c]));
        }
        // Both runs use the same output grid; a failed push only means a NaN.
        let _ = out.push(t, &values);
    }
    out
}
