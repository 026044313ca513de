//! Benchmark B1's airframe built from the library's components (B1-fleet.md: RB, EA
//! flat, AP, AF with constant derivatives, four EN/XF engines, two GU gusts), the
//! same equations as [`super::b1::HandFleet`] copy by copy. Each copy has 21 states:
//! B1's 19 and the two gusts' frozen states.

use crate::components::{
    AeroForces, AeroParameters, Earth, Engine, ForceTransform, Gust, RigidBody, VectorSummer,
};
use crate::runtime::{Model, ModelError, Part};

use super::b1::gust_start;
use super::demo5::ENGINE_Y;

/// One B1 airframe's parts and wiring, declared once for both forms of the copy.
macro_rules! b1_copy {
    ($(#[$attr:meta])* $name:ident $($fixed:tt)*) => {
        crate::model! {
            $(#[$attr])*
            pub struct $name {
                rb: RigidBody,
                ea: Earth,
                ap: AeroParameters,
                af: AeroForces,
                en: [Engine; 4],
                xf: [ForceTransform; 4],
                gu: Gust,
                gu11: Gust,
                wind: VectorSummer,
                fs: VectorSummer,
                fsum: VectorSummer,
                ms: VectorSummer,
                msum: VectorSummer,
                ftot: VectorSummer,
                mtot: VectorSummer,
            }
            connect {
                rb => ea;
                ea => rb;
                rb.uvw => ap.uvw;
                rb.tnb => ap.tnb;
                rb.uvw => af.uvw;
                rb.pqr => af.pqr;
                ap => af;
                gu.wm => wind.u1;
                gu11.wm => wind.u2;
                wind.y => ap.uw;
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
                af.fab => ftot.u1;
                fsum.y => ftot.u2;
                ftot.y => rb.fb;
                af.mab => mtot.u1;
                msum.y => mtot.u2;
                mtot.y => rb.mb;
            }
            $($fixed)*
        }
    };
}

b1_copy!(
    /// One B1 airframe from components: 21 instances, wired by the model at run time.
    B1Copy
);

b1_copy!(
    /// The same airframe flattened at compile time into one component (`#[flatten]`):
    /// one expression graph for the 21 parts, one symbolic Jacobian.
    #[flatten]
    B1CopyFlat
);

b1_copy!(
    /// The flattened airframe with B1's data fixed when it is compiled (`fixed`, as
    /// Simulink inlines parameters): the derivatives, AP's density, the engines'
    /// places and every other parameter and free input at B1's value or the
    /// component's default are numbers in the equations, folded with them. Only the
    /// gusts' start times stay settable.
    #[flatten]
    B1CopyFixed
    fixed {
        af.cxo = -0.043;
        af.cxu = -0.10797;
        af.cxa = 0.21928;
        af.czo = -0.65;
        af.czu = -1.4136;
        af.cza = -4.9199;
        af.czq = -5.9215;
        af.zad = 5.8947;
        af.cmo = 0.0;
        af.cmu = 0.10425;
        af.cma = -1.0233;
        af.cmq = -23.921;
        af.mad = -6.3136;
        af.cyb = -0.87696;
        af.clb = -0.27975;
        af.clp = -0.32948;
        af.clr = 0.30403;
        af.cnb = 0.19462;
        af.cnp = -0.040735;
        af.cnr = -0.27367;
        // 2 * 8474 / 235.92^2, as `configure` computes it.
        ap.rho = 0.30450114935708794;
        ea.mode = 0;
        xf[0].loc = [0.0, -21.0, 0.0];
        xf[1].loc = [0.0, -12.0, 0.0];
        xf[2].loc = [0.0, 12.0, 0.0];
        xf[3].loc = [0.0, 21.0, 0.0];
        fs.c3 = 1.0;
        ms.c3 = 1.0;
        gu.axs = 2.0;
        gu11.axs = 3.0;
        gu.len = 5.0;
        gu11.len = 5.0;
        gu.mag = 10.0;
        gu11.mag = 10.0;
        * except gu.tst, gu11.tst;
    }
);

crate::model! {
    /// The fleet from components.
    pub struct ComponentFleet { copies: Vec<B1Copy> }
    connect {}
}

crate::model! {
    /// The fleet of flattened copies.
    pub struct FlatFleet { copies: Vec<B1CopyFlat> }
    connect {}
}

crate::model! {
    /// The fleet of flattened copies with B1's data fixed.
    pub struct FixedFleet { copies: Vec<B1CopyFixed> }
    connect {}
}

/// B1's nondimensional derivatives as AF's inputs (B1-fleet.md's tables; controls
/// held at zero, Cm1 = 0).
pub const DERIVATIVES: [(&str, f64); 20] = [
    ("cxo", -0.043),
    ("cxu", -0.10797),
    ("cxa", 0.21928),
    ("czo", -0.65),
    ("czu", -1.4136),
    ("cza", -4.9199),
    ("czq", -5.9215),
    ("zad", 5.8947),
    ("cmo", 0.0),
    ("cmu", 0.10425),
    ("cma", -1.0233),
    ("cmq", -23.921),
    ("mad", -6.3136),
    ("cyb", -0.87696),
    ("clb", -0.27975),
    ("clp", -0.32948),
    ("clr", 0.30403),
    ("cnb", 0.19462),
    ("cnp", -0.040735),
    ("cnr", -0.27367),
];

/// The fleet of `n` component-built copies, each with B1's data and its gust start.
pub fn fleet(n: usize) -> Result<Model<ComponentFleet>, ModelError> {
    let copies = vec![B1Copy::default(); n];
    each_copy(ComponentFleet { copies }.build()?, n, configure)
}

/// The fleet of `n` flattened copies, each with B1's data and its gust start.
pub fn flat_fleet(n: usize) -> Result<Model<FlatFleet>, ModelError> {
    let copies = vec![B1CopyFlat::default(); n];
    each_copy(FlatFleet { copies }.build()?, n, configure)
}

/// The fleet of `n` flattened copies with B1's data fixed, each with its gust start.
pub fn fixed_fleet(n: usize) -> Result<Model<FixedFleet>, ModelError> {
    let copies = vec![B1CopyFixed::default(); n];
    each_copy(FixedFleet { copies }.build()?, n, start_gusts)
}

/// `set(model, "copies[i].", gust start of copy i)` for each copy.
fn each_copy<C: Part>(
    mut model: Model<C>,
    n: usize,
    set: fn(&mut Model<C>, &str, f64) -> Result<(), ModelError>,
) -> Result<Model<C>, ModelError> {
    for i in 0..n {
        set(&mut model, &format!("copies[{i}]."), gust_start(i))?;
    }
    Ok(model)
}

/// Starts the gusts of the copy under `prefix` at `tst`.
fn start_gusts<C: Part>(model: &mut Model<C>, prefix: &str, tst: f64) -> Result<(), ModelError> {
    for gust in ["gu", "gu11"] {
        model.set_input(&format!("{prefix}{gust}.tst"), &[tst])?;
    }
    Ok(())
}

/// Gives the copy under `prefix` (`"copies[3]."`, or `""` for a lone copy) B1's data.
pub fn configure<C: Part>(model: &mut Model<C>, prefix: &str, tst: f64) -> Result<(), ModelError> {
    let path = |item: &str| format!("{prefix}{item}");
    for (name, value) in DERIVATIVES {
        model.set_input(&path(&format!("af.{name}")), &[value])?;
    }
    model.set_input(&path("ap.rho"), &[2.0 * 8474.0 / (235.92 * 235.92)])?;
    model.set_parameter(&path("ea"), "mode", &[0.0])?;
    for (k, y) in ENGINE_Y.iter().enumerate() {
        model.set_parameter(&path(&format!("xf[{k}]")), "loc", &[0.0, *y, 0.0])?;
    }
    for summer in ["fs", "ms"] {
        model.set_parameter(&path(summer), "c3", &[1.0])?;
    }
    for (gust, axis) in [("gu", 2.0), ("gu11", 3.0)] {
        model.set_parameter(&path(gust), "axs", &[axis])?;
        model.set_parameter(&path(gust), "len", &[5.0])?;
        model.set_input(&path(&format!("{gust}.mag")), &[10.0])?;
    }
    start_gusts(model, prefix, tst)
}

/// Where B1's 19 states of a copy (q, w, VEL, POS, T1..T4, a_f, b_f) lie among the
/// copy's 21 (rb's quat, omega, vcg; ea's pos; ap's aaa, bbb; the engines; the gusts).
pub const SPEC_TO_COPY: [usize; 19] = [
    0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 15, 16, 17, 18, 13, 14,
];

/// States per component-built copy.
pub const COPY_STATES: usize = 21;
