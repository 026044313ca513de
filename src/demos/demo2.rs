//! Demo 2, closed-loop control of the linear airframe: demo 1's airframe with a
//! digital yaw damper (exact washout) and a digital roll controller (proportional
//! plus rate), every feedback signal sampled at one interval `T05`.
//!
//! The guide's gains lived in lost figures. They are chosen here by its procedure
//! (Etkin & Reid's yaw damper and roll controller, by root locus on the lateral model
//! of case 3):
//!
//! - yaw damper `dr = KR s/(s + A) (r - r_c)`: the washout break `A = 0.27 rad/s`
//!   sits well below the Dutch roll (0.95 rad/s, 0.15 Hz) so that a steady turn's yaw
//!   rate is washed out, and `KR = 1.9 rad/(rad/s)` raises the Dutch roll damping
//!   from 0.035 to about 0.28;
//! - roll controller `da = KPHI (phi - phi_c) + KP p` (the aileron's roll moment is
//!   negative, so positive gains close negative feedback): `KPHI = 2.0`,
//!   `KP = 1.5 s`, a well-damped roll response (about 0.83 rad/s, damping 0.88) and
//!   the spiral mode moved to about -0.17 1/s.
//!
//! With them the sampled closed loop's airframe modes are -0.167, -0.208 +- 0.696i
//! and -0.748 +- 0.393i: within 1.5 %, 0.3 % and 3 % of the -0.1647, -0.2102 +-
//! 0.6969i and -0.7253 +- 0.3925i the guide prints for demo 3 (the same loops with
//! sensor and actuator dynamics added), which is how these values were checked. The
//! yaw loop has no gain crossover problem (no phase crossover: gain margin infinite)
//! and a phase margin of 77 degrees (the guide: infinite, about 90); the turn settles
//! at phi = 0.246 rad with r = 0.0101 rad/s (the guide: "a steady 0.01 rad/sec") and
//! |beta| below 0.0105 rad.
//!
//! At one sample instant every sampled block sees the values from before it
//! (`component!`'s rule): a digital filter fed by a sampler of the same rate would
//! see the previous sample, one sample late. The washout therefore samples the yaw
//! rate itself (its input is the continuous `r - r_c`), which is what EASY5's
//! sampler-then-filter chain computes; the yaw-rate sampler stays for the displays.

use std::path::Path;

use crate::components::{Constant, Gain, Integrator, Pulse, SampleHold, Summer, Washout};
use crate::runtime::io::read_ax;
use crate::runtime::{Model, Part};

use super::demo1::{self, Demo1};
use super::DemoError;

crate::model! {
    /// The sensors: the feedback signals and the lateral acceleration, each sampled
    /// and held every `T05`.
    pub struct Sensors { p: SampleHold, r: SampleHold, phi: SampleHold, vd: SampleHold }
    connect {}
}

crate::model! {
    /// Yaw damper: `dr = KR washout(r - r_c)`, the washout sampling its input.
    pub struct YawDamper { err: Summer, wo: Washout, kr: Gain }
    connect {
        err.y => wo.u;
        wo.y => kr.u;
    }
}

crate::model! {
    /// Roll controller: `da = KPHI phi - KPHI phi_c + KP p` (one weighted summer).
    pub struct RollController { law: Summer }
    connect {}
}

crate::model! {
    /// The pilot's inputs, sampled as the sensors are: a roll-angle command pulse and
    /// a yaw-rate command (zero).
    pub struct Pilot { pulse: Pulse, phic: SampleHold, rc: SampleHold }
    connect {
        pulse.y => phic.u;
    }
}

crate::model! {
    /// Demo 2 (EASY5 `ae_demo2`): demo 1's airframe and gusts, a yaw-angle integrator,
    /// the sample interval `t05` wired to every sampled block, sensors, yaw damper,
    /// roll controller and pilot.
    pub struct Demo2 {
        air: Demo1,
        psi: Integrator,
        t05: Constant,
        sensors: Sensors,
        yaw: YawDamper,
        roll: RollController,
        pilot: Pilot,
    }
    connect {
        air.ld.r => psi.u;
        air.ld.p => sensors.p.u;
        air.ld.r => sensors.r.u;
        air.ld.phi => sensors.phi.u;
        air.ld.vd => sensors.vd.u;
        t05.y => sensors.p.tau;
        t05.y => sensors.r.tau;
        t05.y => sensors.phi.tau;
        t05.y => sensors.vd.tau;
        t05.y => yaw.wo.tau;
        t05.y => pilot.phic.tau;
        t05.y => pilot.rc.tau;
        air.ld.r => yaw.err.u1;
        pilot.rc.y => yaw.err.u2;
        yaw.kr.y => air.ld.dr;
        sensors.phi.y => roll.law.u1;
        pilot.phic.y => roll.law.u2;
        sensors.p.y => roll.law.u3;
        roll.law.y => air.ld.da;
    }
}

/// Where the loops are opened for their transfer functions: at the surface commands.
pub const YAW_LOOP: &str = "air.ld.dr";
pub const ROLL_LOOP: &str = "air.ld.da";

/// The gust input of the lateral airframe (its side-gust element) and the sampled
/// lateral acceleration: the guide's Figure 20 pair.
pub const GUST_INPUT: &str = "air.ld.wm(2)";
pub const LATERAL_ACCELERATION: &str = "sensors.vd.y";

/// Demo 1's longitudinal airframe, which demo 2 carries along unused: frozen for
/// linear analysis, so that the eigenvalues are the lateral loop's.
pub const LONGITUDINAL: &str = "air.ll.st";

/// Build demo 2: demo 1's data ([`demo1::configure`]), then `demo2.ax` (the sample
/// interval, the gains and the pilot's roll command) from `data`.
pub fn build(data: &Path) -> Result<Model<Demo2>, DemoError> {
    let mut model = Demo2::default().build()?;
    configure(&mut model, data)?;
    model.freeze(LONGITUDINAL)?;
    Ok(model)
}

/// Give a model holding demo 2's instances demo 2's data, as [`build`] does.
pub fn configure<C: Part>(model: &mut Model<C>, data: &Path) -> Result<(), DemoError> {
    demo1::configure(model, data)?;
    model.apply_aux(&read_ax(&data.join("demo2.ax"))?)?;
    Ok(())
}

/// The two runs of the guide: the gust response with the pilot's command off
/// (`sim_yaw_damper`), and the commanded turn with the wind off (`sim_roll_cntrl`,
/// its `wind_off` settings).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scenario {
    Gust,
    Turn,
}

impl Scenario {
    pub fn name(self) -> &'static str {
        match self {
            Scenario::Gust => "gust",
            Scenario::Turn => "turn",
        }
    }

    /// Turns off what this run does without: the pilot's command for the gust
    /// response, both gusts for the turn. Run it on a copy (`model.clone()`) to keep
    /// the model as it was.
    pub fn apply<C: Part>(self, model: &mut Model<C>) -> Result<(), DemoError> {
        match self {
            Scenario::Gust => model.set_parameter("pilot.pulse", "a", &[0.0])?,
            Scenario::Turn => {
                model.set_input("air.gu.mag", &[0.0])?;
                model.set_input("air.gu11.mag", &[0.0])?;
            }
        }
        Ok(())
    }
}

/// The signals each run records: airframe states and rates, surfaces, commands,
/// sampled measurements.
pub const SIGNALS: [&str; 12] = [
    "air.ld.v",
    "air.ld.p",
    "air.ld.r",
    "air.ld.phi",
    "air.ld.bet",
    "air.ld.vd",
    "psi.y",
    "roll.law.y",
    "yaw.kr.y",
    "pilot.phic.y",
    "sensors.vd.y",
    "air.gu11.wm(2)",
];

/// The plots of each run: (title, unit label, signals).
pub const DISPLAYS: [(&str, &str, &[&str]); 4] = [
    (
        "Roll: P LD, PHI LD, commanded PHI",
        "rad/s, rad",
        &["air.ld.p", "air.ld.phi", "pilot.phic.y"],
    ),
    (
        "Yaw: R LD, yaw angle, sideslip BET LD",
        "rad/s, rad",
        &["air.ld.r", "psi.y", "air.ld.bet"],
    ),
    (
        "Surfaces: DA (roll controller), DR (yaw damper)",
        "rad",
        &["roll.law.y", "yaw.kr.y"],
    ),
    (
        "Lateral: side gust, VD LD, sampled VD",
        "m/s, m/s^2",
        &["air.gu11.wm(2)", "air.ld.vd", "sensors.vd.y"],
    ),
];

/// A run of one [`Scenario`], as the demos report it.
#[derive(Debug, Clone, serde::Serialize)]
pub struct RunReport {
    pub scenario: &'static str,
    pub final_state: Vec<f64>,
    pub stats: crate::runtime::Stats,
}

/// Runs the gust and turn scenarios on copies of `model`, recording `signals`; stages
/// each run's CSV and plot (`{prefix}_{scenario}.csv` and `.svg` in `out`, the
/// `displays` titled with `title` and the scenario) and prints its statistics.
/// Returns the runs, gust first.
#[allow(clippy::too_many_arguments)]
pub fn run_scenarios<C: Part>(
    model: &Model<C>,
    options: &crate::runtime::SimOptions,
    signals: &[&str],
    displays: &[(&str, &str, &[&str])],
    (title, prefix): (&str, &str),
    out: &Path,
    staged: &mut super::demo1::StagedFiles,
) -> Result<Vec<(Scenario, crate::runtime::Simulation)>, Box<dyn std::error::Error>> {
    let mut runs = Vec::new();
    for scenario in [Scenario::Gust, Scenario::Turn] {
        let name = scenario.name();
        let mut copy = model.clone();
        scenario.apply(&mut copy)?;
        eprintln!("simulating the {name} run, 0-{} s ...", options.t_stop);
        let run = copy.simulate(options, signals)?;
        let s = run.stats;
        println!(
            "RUN {name}: {} steps ({} rejected), {} samples, {} events",
            s.steps, s.rejected_steps, s.samples, s.events
        );
        staged.write(&out.join(format!("{prefix}_{name}.csv")), |to| {
            run.history.write_csv(to)
        })?;
        let plots: Vec<crate::runtime::output::Display> = displays
            .iter()
            .map(|(display, unit, series)| {
                crate::runtime::output::Display::new(
                    format!("{title}, {name}: {display}"),
                    *unit,
                    series.iter().copied(),
                )
            })
            .collect();
        staged.write_plot(&out.join(format!("{prefix}_{name}.svg")), |to| {
            crate::runtime::output::plot_displays(&run.history, &plots, to)
        })?;
        runs.push((scenario, run));
    }
    Ok(runs)
}

impl RunReport {
    pub fn of(scenario: Scenario, run: &crate::runtime::Simulation) -> RunReport {
        RunReport {
            scenario: scenario.name(),
            final_state: run.final_state.clone(),
            stats: run.stats,
        }
    }
}

/// A loop's margins in words: "gain margin 13.2 dB at 5.8 rad/s; phase margin ...".
pub fn margins_text(m: &crate::runtime::linear::Margins) -> String {
    let gain = match (m.gain_margin_db, m.phase_crossover) {
        (Some(db), Some(w)) => format!("gain margin {db:.2} dB at {w:.4} rad/s"),
        _ => "gain margin infinite (no phase crossover)".to_string(),
    };
    let phase = match (m.phase_margin_deg, m.gain_crossover) {
        (Some(deg), Some(w)) => format!("phase margin {deg:.1} deg at {w:.4} rad/s"),
        _ => "phase margin infinite (no gain crossover)".to_string(),
    };
    format!("{gain}; {phase}")
}
