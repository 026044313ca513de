//! Demo 3, sensor and actuator/surface dynamics: demo 2's loops with a rate sensor
//! (RC) and an accelerometer (AC) at the electronics rack, LOC = (21, 0, -3) m,
//! OME 10 rad/s, ZET 0.707, the roll angle integrated from the measured roll rate by a
//! Tustin integrator, hydraulic actuators driving the aileron and the rudder (HY/CS:
//! aileron KH 9,400, KP 60, KR 5, KI 400; rudder KH 6,000, KP 500, KR 50, KI 1,000)
//! and a 5/(s + 5) lag smoothing the pilot's roll command (frozen for analysis, as the
//! guide freezes it).
//!
//! The surfaces' sizes lived in the guide's lost figures. They follow its procedure
//! (Example 3, steps a-h), run backwards from the gains it printed:
//!
//! - KH is the hinge moment at the maximum deflection, `QBR S CDS CPS sin(dmax)`,
//!   0.035 rad for the rudder and 0.35 rad for the aileron: `S CPS` = 20.2 m^3 and
//!   3.24 m^3. Taken as rudder S = 20 m^2, CPS = 1.0 m (about half the chord) and
//!   ailerons (both sides in one) S = 6.5 m^2, CPS = 0.5 m.
//! - IHH places the test model's load pole and pair: aileron 1,540 kg m^2 puts them
//!   at -16.1 and -7.2 +- 10.0i (the guide's list has -16.1078 and -7.51 +- 10.15i),
//!   rudder 20,000 kg m^2 at -2.3 and -6.3 +- 9.4i (the guide: -2.86, -6.19 +- 9.62i).
//!
//! The accelerometer reads the lateral acceleration `(0, VD, 0)` of the linear model
//! (loaded into a vector as the guide's VX blocks do); only its y channel, and only
//! the rate sensor's roll and yaw channels, take part in the loops: the others are
//! frozen for analysis, so that the closed loop has the guide's 19 eigenvalues.

use std::path::Path;

use crate::runtime::nalgebra::Complex;

use crate::components::{
    Accelerometer, Constant, ControlSurface, HydraulicActuator, Integrator, Lag, Pulse, RateSensor,
    SampleHold, ScalarToVector, TustinIntegrator,
};
use crate::runtime::io::read_ax;
use crate::runtime::linear::{participation_in, SampledLinearModel};
use crate::runtime::{Model, Part};

use super::demo1::Demo1;
use super::demo2::{self, RollController, Sensors, YawDamper};
use super::DemoError;

crate::model! {
    /// The instruments at the electronics rack, their inputs loaded into vectors.
    pub struct Instruments {
        pqr: ScalarToVector,
        wd: ScalarToVector,
        acb: ScalarToVector,
        rc: RateSensor,
        ac: Accelerometer,
    }
    connect {
        pqr.y => rc.pqr;
        pqr.y => ac.pqr;
        wd.y => ac.wd;
        acb.y => ac.acb;
    }
}

crate::model! {
    /// The pilot: the roll command pulse smoothed by 5/(s + 5), sampled; the yaw-rate
    /// command (zero), sampled.
    pub struct Pilot { pulse: Pulse, lag: Lag, phic: SampleHold, rcmd: SampleHold }
    connect {
        pulse.y => lag.u;
        lag.y => phic.u;
    }
}

crate::model! {
    /// Demo 3 (EASY5 `ae_demo3`).
    pub struct Demo3 {
        air: Demo1,
        psi: Integrator,
        t05: Constant,
        inst: Instruments,
        sensors: Sensors,
        phint: TustinIntegrator,
        yaw: YawDamper,
        roll: RollController,
        pilot: Pilot,
        hya: HydraulicActuator,
        csa: ControlSurface,
        hyr: HydraulicActuator,
        csr: ControlSurface,
    }
    connect {
        air.ld.r => psi.u;
        air.ld.p => inst.pqr.u1;
        air.ld.r => inst.pqr.u3;
        air.ld.pd => inst.wd.u1;
        air.ld.rd => inst.wd.u3;
        air.ld.vd => inst.acb.u2;
        inst.rc.s[0] => sensors.p.u;
        inst.rc.s[2] => sensors.r.u;
        inst.ac.s[1] => sensors.vd.u;
        inst.rc.s[0] => phint.u;
        t05.y => sensors.p.tau;
        t05.y => sensors.r.tau;
        t05.y => sensors.phi.tau;
        t05.y => sensors.vd.tau;
        t05.y => phint.tau;
        t05.y => yaw.wo.tau;
        t05.y => pilot.phic.tau;
        t05.y => pilot.rcmd.tau;
        inst.rc.s[2] => yaw.err.u1;
        pilot.rcmd.y => yaw.err.u2;
        yaw.kr.y => hyr.dc;
        hyr => csr;
        csr => hyr;
        csr.d => air.ld.dr;
        phint.y => roll.law.u1;
        pilot.phic.y => roll.law.u2;
        sensors.p.y => roll.law.u3;
        roll.law.y => hya.dc;
        hya => csa;
        csa => hya;
        csa.d => air.ld.da;
    }
}

/// What is frozen for linear analysis: demo 1's longitudinal airframe, the pilot's
/// lag (the guide freezes it), the sensor channels outside the loops, and demo 2's
/// roll-angle sampler, which demo 3's integrator replaces.
pub const FROZEN: [&str; 9] = [
    "air.ll.st",
    "pilot.lag.x",
    "inst.rc.inp(2)",
    "inst.rc.inr(2)",
    "inst.ac.inp(1)",
    "inst.ac.inr(1)",
    "inst.ac.inp(3)",
    "inst.ac.inr(3)",
    "sensors.phi.d",
];

/// The guide's eigenvalue sources and counts (Example 3's wrap-up): 19 in all.
pub const SOURCES: [(&str, usize); 8] = [
    ("airframe", 4),
    ("rate sensors", 4),
    ("accelerometer", 2),
    ("rudder/actuator", 3),
    ("aileron/actuator", 3),
    ("washout filter", 1),
    ("roll angle integrator", 1),
    ("yaw angle integrator", 1),
];

/// The guide's 19 eigenvalues (real, imaginary >= 0; pairs once), as printed.
pub const GUIDE_EIGENVALUES: [(f64, f64); 12] = [
    (0.0, 0.0),
    (0.0, 0.0),
    (-0.164692, 0.0),
    (-0.210180, 0.696903),
    (-0.725251, 0.392516),
    (-2.86486, 0.0),
    (-5.20165, 5.64594),
    (-6.19213, 9.61528),
    (-6.60649, 6.96047),
    (-7.07000, 7.07214),
    (-7.51464, 10.1548),
    (-16.1078, 0.0),
];

/// Build demo 3: demo 2's data ([`demo2::configure`]), then `demo3.ax` (sensors,
/// actuators, surfaces, the pilot's lag) from `data`, and the analysis freezes.
pub fn build(data: &Path) -> Result<Model<Demo3>, DemoError> {
    let mut model = Demo3::default().build()?;
    configure(&mut model, data)?;
    for name in FROZEN {
        model.freeze(name)?;
    }
    Ok(model)
}

/// Give a model holding demo 3's instances demo 3's data, as [`build`] does.
pub fn configure<C: Part>(model: &mut Model<C>, data: &Path) -> Result<(), DemoError> {
    demo2::configure(model, data)?;
    model.apply_aux(&read_ax(&data.join("demo3.ax"))?)?;
    Ok(())
}

/// The group of a state, by its path, as [`SOURCES`] names the groups.
fn group_of(state: &str) -> &'static str {
    let groups = [
        ("air.", "airframe"),
        ("inst.rc", "rate sensors"),
        ("inst.ac", "accelerometer"),
        ("hyr", "rudder/actuator"),
        ("csr", "rudder/actuator"),
        ("hya", "aileron/actuator"),
        ("csa", "aileron/actuator"),
        ("yaw.wo", "washout filter"),
        ("phint", "roll angle integrator"),
        ("psi", "yaw angle integrator"),
    ];
    groups
        .iter()
        .find(|(prefix, _)| state.starts_with(prefix))
        .map_or("sampling", |(_, group)| group)
}

/// The closed loop's eigenvalues as it runs (the sampled-data model's s-plane
/// eigenvalues, deadbeat states left out), each with the part of the model that
/// dominates it: the group of states with the largest participation in it
/// ([`participation_in`] on the sampled model's F at `z = e^(s tau)`).
pub fn eigenvalue_sources(
    sampled: &SampledLinearModel,
) -> Result<Vec<(Complex<f64>, &'static str)>, DemoError> {
    let mut sources = Vec::new();
    for s in sampled
        .s_eigenvalues()
        .into_iter()
        .filter(|s| s.re.is_finite())
    {
        let z = (s * sampled.tau).exp();
        let participation = participation_in(&sampled.f, z)
            .ok_or_else(|| DemoError::Analysis(format!("no participation factors at s = {s}")))?;
        let mut shares: Vec<(&'static str, f64)> = Vec::new();
        for (name, p) in sampled.state_names.iter().zip(participation) {
            let g = group_of(name);
            match shares.iter_mut().find(|(k, _)| *k == g) {
                Some((_, share)) => *share += p,
                None => shares.push((g, p)),
            }
        }
        let source = shares
            .into_iter()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .map_or("sampling", |(g, _)| g);
        sources.push((s, source));
    }
    Ok(sources)
}

/// The guide's count of eigenvalue sources: per part of the model, the states with
/// dynamics of their own in the sampled closed loop (continuous states, and sample
/// states that read themselves: [`SampledLinearModel::recurrent`]), frozen ones left
/// out. Their total is the number of finite eigenvalues.
///
pub fn source_counts(sampled: &SampledLinearModel) -> Vec<(&'static str, usize)> {
    let mut counts: Vec<(&'static str, usize)> = Vec::new();
    for (name, recurrent) in sampled.state_names.iter().zip(sampled.recurrent()) {
        if !recurrent {
            continue;
        }
        let g = group_of(name);
        match counts.iter_mut().find(|(k, _)| *k == g) {
            Some((_, n)) => *n += 1,
            None => counts.push((g, 1)),
        }
    }
    counts
}
