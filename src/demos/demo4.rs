//! Demo 4, altitude hold on the linear longitudinal airframe (the guide's Example 4):
//! demo 1's airframe and gusts, a rate sensor on the pitch rate, the pitch rate and `W`
//! sampled and integrated to pitch angle and altitude, and Etkin's altitude hold
//! (p. 277) with the guide's gains `KR = -0.84`, `KP = 0.3`, `KALT = -0.0005` driving
//! the elevator through a hydraulic actuator and a rigid control surface, every
//! sampled block at one interval `T05 = 0.05 s` (the Constant `t05`).
//!
//! **Sampling.** The guide samples RC's pitch channel and integrates the sample. At one
//! sample instant every sampled block here sees the values from before it (the
//! `component!` rule), so a Tustin integrator behind a sample-and-hold would
//! integrate one sample late, a delay inside the loop that adds a closed-loop mode per
//! chain (13 instead of the guide's 11). The Tustin integrators therefore read the
//! continuous signals and sample them themselves, at the instants the hold `qm` that
//! feeds the rate term samples: EASY5's "sample, then integrate" in one sample, exact.
//!
//! **Altitude.** LL's `W` is Etkin's body-axis vertical velocity, positive down, and
//! with `TH0 = 0` the axes are level at trim, so the kinematic altitude rate is
//! `h' = U0 theta - W` (Etkin & Reid: `z_E' = -u0 theta + w`). The guide integrates
//! "W with a sign change", `h' = -W`, and so does demo 4 (`hdot`: weight -1 on `W`,
//! 0 on `DT`): only with it are the guide's gains stable. With the kinematic rate
//! (`C2HDOT = 235.92`) no sign of `KALT` is: the transfer function from `DE` to
//! `U0 theta - W` has a zero at +0.00165 1/s (an elevator-only altitude hold at fixed
//! throttle leaves the speed divergent), which traps the root from the altitude
//! integrator between 0 and it (+0.00114 1/s at `KALT = +0.0005`), while the guide's
//! `KALT < 0` is then positive feedback (+0.0031 and +0.036 1/s). What the loop
//! holds is thus `-integral(W) = -U0 integral(alpha)`, not the altitude; the monitor
//! `htrue` (frozen for analysis, in no loop) integrates `U0 DT - W` for the record.
//! In the step the measured altitude reaches the command, while the kinematic
//! altitude first rises 1500 m (the loop lowers `-integral(W)` by pitching up, to
//! 0.27 rad) with the speed falling 65 m/s, a quarter of `U0`, far outside the small
//! perturbations LL assumes, and is -140 m at 300 s: the loop's equilibrium is the
//! trim, whatever the altitude.
//!
//! **Signs of the controller.** In Etkin's convention (LL's `DE` positive trailing
//! edge down, `Cm_de = -1.444`) a nose-up moment needs `DE < 0`. The guide's
//! `KP (theta_c - theta) + KR q`, `KP > 0` on the pitch error and `KR < 0` on the rate,
//! is a pitch-up (trailing-edge-up) command, so the elevator command is
//! `dc = -KP (theta_c - theta) - KR q = 0.3 (theta - theta_c) + 0.84 q` (the weights of
//! `law`), and CS's deflection, which follows `dc`, goes into `DE` unchanged. The
//! outer loop is `theta_c = KALT (h_c - h)`: pitching up raises alpha, `W > 0`, and
//! lowers the measured `-integral(W)`, so `KALT < 0` closes negative feedback. Of the
//! 16 arrangements of the four signs (`DE`, `KP`, `KR`, `KALT`) this is the one stable
//! closed loop (with its mirror, every sign of the pitch path and of `DE` flipped):
//! all 16 checked by the eigenvalues of a continuous model of the loop, this one by
//! those of the sampled model here.
//!
//! **Elevator.** CS: `S = 44 m^2`, `IHH = 42,000 kg m^2`, `EUL = (0, 0, pi/2)` (a
//! horizontal surface), `UVW = (U0, 0, 0)` and `QBR = 8474 Pa` (appendix C case 3) as
//! set inputs. The guide gives no `CPS`. The data sheet's hint, half the root-to-tip
//! (hinge to trailing edge) distance of the 2.4 m chord, is 1.2 m; the guide's
//! `KH = 45,000 N m`, set by its procedure to the moment holding the maximum 5 deg
//! deflection, implies `CPS = KH / (QBR S CDS sin 5 deg) = 1.385 m` (58 % of the
//! chord), which is used, so that the guide's `KH` and `MMX = 67,500 N m` (150 %) are
//! consistent. HY: `KP 100`, `KR 16`, `KI 380`; its open-loop poles with CS are
//! -8.84 and -4.15 +- 5.37i.
//!
//! **Command.** The step from 12,200 m to 11,200 m is -1000 m in the perturbation
//! altitude at t = 1 s (`cmd`), sampled (`hc`) as the measurements are.
//!
//! **Modes** of the sampled closed loop (s = ln z / T05), with demo 1's lateral
//! airframe, RC's roll and yaw channels and the monitor frozen: 11 finite ones, the
//! guide's count, and 4 deadbeat (the held pitch rate, the held command, each Tustin
//! integrator's previous input):
//!
//! ```text
//! 0 (3.9e-12)          neutral: the measured pitch angle has no reference; an
//!                      offset of it held by an offset of the measured altitude
//!                      is an equilibrium (the guide's demo 3 lists such 0.00000)
//! -0.01576 +- 0.03430i from the phugoid and the altitude integration (damping
//! -0.07958             0.42, period 183 s; the two mix as the gains rise)
//! -0.9330 +- 0.8882i   from the short period (-0.372 +- 0.887i)
//! -2.3617 +- 4.4925i   from the actuator and elevator pair (-4.15 +- 5.37i)
//! -7.2802 +- 8.3441i   from the rate sensor (-7.07 +- 7.0721i): it is in the loop
//! -10.773              from the actuator's load pole (-8.84)
//! ```
//!
//! (each followed from the open loop by scaling `KP` and `KR` from 0 to the guide's
//! values on a continuous model of the loop).
//!
//! **Margins** of the exact sampled loops, up to the Nyquist frequency 62.8 rad/s. At
//! the elevator command (every loop open) the magnitude crosses 0 dB five times (the
//! phugoid's resonance): phase margins 104 deg at 0.023 rad/s, 105, 130, 163 and
//! 90 deg at 1.43 rad/s; gain margin 11.2 dB at 5.03 rad/s. The pitch loop alone (the
//! altitude loop open as well): 105, 135, 169 and 90 deg at 0.030, 0.17, 0.55 and
//! 1.44 rad/s, 11.2 dB at 5.04 rad/s. The
//! altitude loop (opened at the altitude error, the pitch loop closed): 59 deg at
//! 0.025 rad/s, 36 dB at 1.34 rad/s.
//!
//! **Runs.** The step (wind off): the measured altitude reaches -1000 m at t = 84 s,
//! overshoots 13.7 % at t = 117 s, is within 5 % from 155 s after the step and at
//! -1007.7 m at 300 s; the load factor peaks at 0.84 at t = 3.7 s and the elevator at
//! -0.230 rad (13 deg) at t = 1.8 s, the moment on its limit for 1.4 s (the command asks
//! up to 800,000 N m: the guide's "need for some smoothing of the step change in
//! altitude command"). Demo 1's vertical gust (command off): the measured altitude
//! peaks at 21 m and is back within 0.21 m at 300 s. Demo 1's lateral gust is off in
//! both runs: it only stirs the uncontrolled lateral airframe.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::components::{
    Constant, ControlSurface, Gain, HydraulicActuator, Integrator, RateSensor, SampleHold,
    ScalarToVector, Step, Summer, TustinIntegrator,
};
use crate::runtime::io::{read_ax, AuxError};
use crate::runtime::linear::{log_frequencies, LinearError, Margins, SampledLinearModel};
use crate::runtime::output::{plot_bode, plot_displays, write_json, Display, TimeHistory};
use crate::runtime::{
    Method, Model, ModelError, Part, SimOptions, Simulation, SimulationError, Stats,
};

use super::demo1::{self, prepare_folders, Demo1, RunError, StagedFiles};
use super::DemoError;

crate::model! {
    /// The sensors (the guide's Figure 32): the pitch rate loaded into a 3-vector
    /// (element 2) for the rate sensor RC; RC's pitch channel sampled (`qm`, for the
    /// rate term) and integrated by Tustin's rule to the pitch angle (`theta`, which
    /// samples it at the same instants); `W` with a sign change (`hdot`, weight -1 on
    /// `W`; its second input, LL's `DT`, has weight 0: `U0` there gives the kinematic
    /// rate) integrated by Tustin's rule to the altitude (`alt`).
    pub struct Sensors {
        pqr: ScalarToVector,
        rc: RateSensor,
        qm: SampleHold,
        theta: TustinIntegrator,
        hdot: Summer,
        alt: TustinIntegrator,
    }
    connect {
        pqr.y => rc.pqr;
        rc.s[1] => qm.u;
        rc.s[1] => theta.u;
        hdot.y => alt.u;
    }
}

crate::model! {
    /// The altitude hold (the guide's Figure 33): the altitude command `cmd`, sampled
    /// (`hc`); the outer loop `theta_c = KALT (h_c - h)`; the inner loop, proportional
    /// plus rate, `KP (theta_c - theta) + KR q`, which with the guide's gains is the
    /// pitch-up elevator command, turned into Etkin's trailing-edge-down deflection by
    /// the weights of `law` (`dc = -KP (theta_c - theta) - KR q`); the hydraulic
    /// actuator HY and the elevator CS.
    pub struct AltitudeHold {
        cmd: Step,
        hc: SampleHold,
        herr: Summer,
        kalt: Gain,
        terr: Summer,
        kp: Gain,
        kr: Gain,
        law: Summer,
        hy: HydraulicActuator,
        cs: ControlSurface,
    }
    connect {
        cmd.y => hc.u;
        hc.y => herr.u1;
        herr.y => kalt.u;
        kalt.y => terr.u1;
        terr.y => kp.u;
        kp.y => law.u1;
        kr.y => law.u2;
        law.y => hy.dc;
        cs => hy;
        hy => cs;
    }
}

crate::model! {
    /// Demo 4 (EASY5 `ae_demo4`): demo 1's airframe and gusts, the sample interval
    /// `t05` wired to every sampled block, the sensors and the altitude hold, the
    /// elevator's deflection into LL, and a monitor of the kinematic altitude
    /// `h' = U0 theta - W` (`kin`, `htrue`: outside every loop, frozen for analysis).
    pub struct Demo4 {
        air: Demo1,
        t05: Constant,
        sensors: Sensors,
        hold: AltitudeHold,
        kin: Summer,
        htrue: Integrator,
    }
    connect {
        air.ll.q => sensors.pqr.u2;
        air.ll.w => sensors.hdot.u1;
        air.ll.dt => sensors.hdot.u2;
        t05.y => sensors.qm.tau;
        t05.y => sensors.theta.tau;
        t05.y => sensors.alt.tau;
        t05.y => hold.hc.tau;
        sensors.alt.y => hold.herr.u2;
        sensors.theta.y => hold.terr.u2;
        sensors.qm.y => hold.kr.u;
        hold.cs.d => air.ll.de;
        air.ll.dt => kin.u1;
        air.ll.w => kin.u2;
        kin.y => htrue.u;
    }
}

/// Where the elevator command enters the actuator: the loops opened there (all of
/// them: the pitch loop with the altitude loop inside it).
pub const ELEVATOR_LOOP: &str = "hold.hy.dc";
/// Where the measured altitude enters the altitude error: the altitude loop opened
/// with the pitch loop closed.
pub const ALTITUDE_LOOP: &str = "hold.herr.u2";

/// Demo 1's lateral airframe, carried along unused: frozen for linear analysis.
pub const LATERAL: &str = "air.ld.sta";
/// RC's roll and yaw channels, unused (the guide freezes `INP(1)`, `INP(3)` and their
/// rates).
pub const UNUSED_SENSOR_CHANNELS: [&str; 4] = [
    "sensors.rc.inp(1)",
    "sensors.rc.inp(3)",
    "sensors.rc.inr(1)",
    "sensors.rc.inr(3)",
];
/// The kinematic altitude monitor, outside every loop: frozen for linear analysis.
pub const MONITOR: &str = "htrue.x";

/// The measured altitude (the loop's `h`), its command, the kinematic altitude.
pub const ALTITUDE: &str = "sensors.alt.y";
pub const COMMAND: &str = "hold.hc.y";
pub const KINEMATIC_ALTITUDE: &str = "htrue.y";

/// Build demo 4: demo 1's data ([`demo1::configure`]), then `demo4.ax` from `data`,
/// and freeze what linear analysis leaves out ([`LATERAL`], the unused sensor
/// channels, the monitor).
pub fn build(data: &Path) -> Result<Model<Demo4>, DemoError> {
    let mut model = Demo4::default().build()?;
    configure(&mut model, data)?;
    model.freeze(LATERAL)?;
    for channel in UNUSED_SENSOR_CHANNELS {
        model.freeze(channel)?;
    }
    model.freeze(MONITOR)?;
    Ok(model)
}

/// Give a model holding demo 4's instances demo 4's data, as [`build`] does.
pub fn configure<C: Part>(model: &mut Model<C>, data: &Path) -> Result<(), DemoError> {
    demo1::configure(model, data)?;
    model.apply_aux(&read_ax(&data.join("demo4.ax"))?)?;
    Ok(())
}

/// The guide's two runs: the altitude step with the wind off (its Figures 34 and 35),
/// and demo 1's vertical gust with the command off.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Scenario {
    Step,
    Gust,
}

impl Scenario {
    pub fn name(self) -> &'static str {
        match self {
            Scenario::Step => "step",
            Scenario::Gust => "gust",
        }
    }

    /// Turns off what this run does without: both gusts for the step, the command
    /// for the gust run (and, in both, demo 1's lateral gust, which only stirs the
    /// uncontrolled lateral airframe). Run it on a copy to keep the model as it was.
    pub fn apply<C: Part>(self, model: &mut Model<C>) -> Result<(), DemoError> {
        model.set_input("air.gu11.mag", &[0.0])?;
        match self {
            Scenario::Step => model.set_input("air.gu.mag", &[0.0])?,
            Scenario::Gust => model.set_parameter("hold.cmd", "a", &[0.0])?,
        }
        Ok(())
    }
}

/// The signals each run records.
pub const SIGNALS: [&str; 18] = [
    "air.ll.du",
    "air.ll.w",
    "air.ll.q",
    "air.ll.dt",
    "air.ll.nz",
    "air.ll.alp",
    "sensors.qm.y",
    "sensors.theta.y",
    ALTITUDE,
    COMMAND,
    "hold.kalt.y",
    "hold.law.y",
    "hold.cs.d",
    "hold.hy.m",
    "hold.hy.mcmd",
    "hold.hy.lim",
    KINEMATIC_ALTITUDE,
    "air.gu.wm(3)",
];

/// The plots of each run: (title, unit label, signals).
pub const DISPLAYS: [(&str, &str, &[&str]); 5] = [
    (
        "Altitude: measured, commanded, kinematic (U0 theta - W)",
        "m",
        &[ALTITUDE, COMMAND, KINEMATIC_ALTITUDE],
    ),
    (
        "Pitch: DT LL, measured and commanded pitch angle",
        "rad",
        &["air.ll.dt", "sensors.theta.y", "hold.kalt.y"],
    ),
    (
        "Speeds: DU LL, W LL, vertical gust",
        "m/s",
        &["air.ll.du", "air.ll.w", "air.gu.wm(3)"],
    ),
    (
        "Elevator: command DC HY, deflection D CS; load factor NZ LL",
        "rad, -",
        &["hold.law.y", "hold.cs.d", "air.ll.nz"],
    ),
    ("Actuator moment M HY", "N m", &["hold.hy.m"]),
];

/// Every loop whose margins demo 4 reports: (name, where it is opened, a loop also
/// opened for it).
pub const LOOPS: [(&str, &str, Option<&str>); 3] = [
    ("elevator command, every loop open", ELEVATOR_LOOP, None),
    (
        "pitch loop at the elevator command, altitude loop open",
        ELEVATOR_LOOP,
        Some(ALTITUDE_LOOP),
    ),
    ("altitude loop, pitch loop closed", ALTITUDE_LOOP, None),
];

/// The default length of both runs, s.
pub const T_STOP: f64 = 300.0;
/// Output interval of both runs, s.
pub const DT_OUT: f64 = 0.1;
/// The window of the onset plots (the guide's Figure 35), s.
pub const ONSET: (f64, f64) = (0.0, 20.0);
/// The lowest frequency of the loop analyses, rad/s (the highest is the Nyquist
/// frequency `pi / T05`).
pub const OMEGA_MIN: f64 = 0.001;

/// The files a run writes into its output folder.
pub const FILES: [&str; 6] = [
    "demo4_step.csv",
    "demo4_gust.csv",
    "demo4_step.svg",
    "demo4_step_onset.svg",
    "demo4_gust.svg",
    "demo4_open_loops.svg",
];

/// The onset plots of the step (the guide's Figure 35): (title, unit label, signals).
pub const ONSET_DISPLAYS: [(&str, &str, &[&str]); 3] = [
    (
        "Elevator: command DC HY, deflection D CS",
        "rad",
        &["hold.law.y", "hold.cs.d"],
    ),
    ("Load factor NZ LL", "-", &["air.ll.nz"]),
    ("Actuator moment M HY", "N m", &["hold.hy.m"]),
];

/// What a run of the example does (its command line).
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Folder for the CSVs and the plots.
    pub out: PathBuf,
    /// Where to write the JSON report, if anywhere.
    pub json: Option<PathBuf>,
    /// EASY5 auxiliary input files applied after the shipped data, in order.
    pub ax: Vec<PathBuf>,
    /// End of both runs, s.
    pub t_stop: f64,
}

/// Why a run of demo 4 was refused or failed.
#[derive(Debug, thiserror::Error)]
pub enum Demo4Error {
    #[error(
        "--t-stop {t_stop} is not a run length: it must be a positive, finite number of seconds"
    )]
    BadStop { t_stop: f64 },
    #[error(transparent)]
    Demo(#[from] DemoError),
    #[error(transparent)]
    File(#[from] AuxError),
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error(transparent)]
    Linear(#[from] LinearError),
    #[error("the {scenario} run failed: {source}")]
    Simulation {
        scenario: &'static str,
        #[source]
        source: Box<SimulationError>,
    },
    #[error("internal: the {scenario} run recorded no `{signal}`")]
    Missing {
        scenario: &'static str,
        signal: String,
    },
    #[error(transparent)]
    Files(#[from] RunError),
    #[error("cannot write the printout: {0}")]
    Print(#[from] std::io::Error),
}

/// One crossing of an open loop: its frequency and the margin there (the phase margin
/// in degrees at a gain crossover, the gain margin in dB at a phase crossover).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Crossing {
    pub omega: f64,
    pub margin: f64,
}

/// An open loop of the sampled closed loop ([`Model::open_loop_sampled`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LoopReport {
    pub name: &'static str,
    pub opened_at: String,
    pub returned: String,
    /// The loop opened as well for this one, if any.
    pub also_opened: Option<&'static str>,
    /// At the lowest crossings, as [`SampledLinearModel::margins`] gives them.
    pub margins: Margins,
    /// Every gain crossover up to the Nyquist frequency, with its phase margin.
    pub gain_crossovers: Vec<Crossing>,
    /// Every phase crossover up to the Nyquist frequency, with its gain margin.
    pub phase_crossovers: Vec<Crossing>,
}

/// The closed loop's modes.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ClosedLoop {
    pub tau_s: f64,
    /// The finite s-plane eigenvalues `ln(z) / tau`, `[re, im]`, both of each pair.
    pub eigenvalues: Vec<[f64; 2]>,
    /// The deadbeat states (z = 0), which have no s-plane eigenvalue.
    pub deadbeat: usize,
    /// The states left out, with the reason.
    pub frozen: Vec<String>,
}

/// The figures of one run. Altitudes are perturbations from the trim altitude
/// (12,200 m): the step's command is -1000 m.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Response {
    pub scenario: &'static str,
    /// The altitude command after the step, m (0 for the gust run).
    pub command_m: f64,
    /// The measured altitude `sensors.alt.y` (the loop's `h`) at the end, m.
    pub final_altitude_m: f64,
    /// The measured altitude farthest from zero, m, and when.
    pub extreme_altitude_m: f64,
    pub extreme_altitude_t: f64,
    /// The overshoot of the measured altitude past the command, % of the command
    /// (`None` without a command).
    pub overshoot_percent: Option<f64>,
    /// From the command's step to the last time the measured altitude was more than
    /// 5 % of the command away from it, s (`None` without a command, or if it was
    /// still outside at the end).
    pub time_within_5_percent_s: Option<f64>,
    /// The load factor increment `air.ll.nz` of largest magnitude (signed), and when.
    pub peak_load_factor: f64,
    pub peak_load_factor_t: f64,
    /// The elevator deflection `hold.cs.d` of largest magnitude (signed), and when.
    pub peak_elevator_rad: f64,
    pub peak_elevator_t: f64,
    /// The largest |actuator moment| and |commanded moment|, N m, the limit MMX, and
    /// the time spent on the limit (counted on the output grid), s.
    pub peak_moment_nm: f64,
    pub peak_moment_command_nm: f64,
    pub moment_limit_nm: f64,
    pub moment_limited_s: f64,
    /// The speed change `air.ll.du` of largest magnitude (signed), m/s.
    pub extreme_speed_change_m_s: f64,
    /// The kinematic altitude `htrue.y` (integral of `U0 theta - W`) at the end and
    /// farthest from zero, m.
    pub final_kinematic_altitude_m: f64,
    pub extreme_kinematic_altitude_m: f64,
    pub final_state: Vec<f64>,
    pub stats: Stats,
}

/// Everything a run of the example computes; its JSON report.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Report {
    pub closed_loop: ClosedLoop,
    pub loops: Vec<LoopReport>,
    pub step: Response,
    pub gust: Response,
}

/// Every crossing of the loop `input -> output` of `l` over `[from, to]` rad/s: the
/// runtime's margins (which give the lowest crossing) asked again just above each one
/// found. Returns (gain crossovers with their phase margins, phase crossovers with
/// their gain margins).
pub fn crossings(
    l: &SampledLinearModel,
    input: &str,
    output: &str,
    from: f64,
    to: f64,
) -> Result<(Vec<Crossing>, Vec<Crossing>), LinearError> {
    let next = 1.0 + 1e-6;
    let mut gain = Vec::new();
    let mut start = from;
    while start < to && gain.len() < 64 {
        let m = l.margins(input, output, start, to)?;
        let (Some(omega), Some(margin)) = (m.gain_crossover, m.phase_margin_deg) else {
            break;
        };
        gain.push(Crossing { omega, margin });
        start = omega * next;
    }
    let mut phase = Vec::new();
    let mut start = from;
    while start < to && phase.len() < 64 {
        let m = l.margins(input, output, start, to)?;
        let (Some(omega), Some(margin)) = (m.phase_crossover, m.gain_margin_db) else {
            break;
        };
        phase.push(Crossing { omega, margin });
        start = omega * next;
    }
    Ok((gain, phase))
}

/// The loop `(name, at, also)` of [`LOOPS`] at `(0, x0)`: its open-loop model and report.
fn open_loop<C: Part>(
    model: &mut Model<C>,
    x0: &[f64],
    (name, at, also): (&'static str, &str, Option<&'static str>),
    nyquist: f64,
) -> Result<(SampledLinearModel, LoopReport), Demo4Error> {
    let l = match also {
        Some(also) => model.with_cut(0.0, x0, also, |model, _| {
            model.open_loop_sampled(0.0, x0, at)
        })?,
        None => model.open_loop_sampled(0.0, x0, at)?,
    };
    let (input, output) = match (l.input_names.first(), l.output_names.first()) {
        (Some(i), Some(o)) => (i.clone(), o.clone()),
        _ => {
            return Err(ModelError::UnknownName {
                name: at.to_string(),
                hint: " as a loop".to_string(),
            }
            .into())
        }
    };
    let margins = l.margins(&input, &output, OMEGA_MIN, nyquist)?;
    let (gain_crossovers, phase_crossovers) = crossings(&l, &input, &output, OMEGA_MIN, nyquist)?;
    let report = LoopReport {
        name,
        opened_at: input,
        returned: output,
        also_opened: also,
        margins,
        gain_crossovers,
        phase_crossovers,
    };
    Ok((l, report))
}

/// The sample of largest magnitude of `values` (signed) and its index.
fn extreme(values: &[f64]) -> (f64, usize) {
    values
        .iter()
        .enumerate()
        .fold((0.0, 0), |(best, at), (k, &v)| {
            if v.abs() > best.abs() {
                (v, k)
            } else {
                (best, at)
            }
        })
}

/// The figures of `run`, a run of `scenario` on `model`.
pub fn response<C: Part>(
    scenario: Scenario,
    run: &Simulation,
    model: &Model<C>,
) -> Result<Response, Demo4Error> {
    let name = scenario.name();
    let history = &run.history;
    let column = |signal: &str| {
        history.column(signal).ok_or_else(|| Demo4Error::Missing {
            scenario: name,
            signal: signal.to_string(),
        })
    };
    let time = &history.time;
    let at = |k: usize| time.get(k).copied().unwrap_or(f64::NAN);
    let last = |values: &[f64]| values.last().copied().unwrap_or(f64::NAN);
    let (h, nz, d) = (
        column(ALTITUDE)?,
        column("air.ll.nz")?,
        column("hold.cs.d")?,
    );
    let (m, mcmd, du) = (
        column("hold.hy.m")?,
        column("hold.hy.mcmd")?,
        column("air.ll.du")?,
    );
    let (lim, kinematic) = (column("hold.hy.lim")?, column(KINEMATIC_ALTITUDE)?);
    let command = model.parameter("hold.cmd", "a")?[0];
    let t0 = model.parameter("hold.cmd", "t0")?[0];
    let mmx = model.parameter("hold.hy", "mmx")?[0];
    let (extreme_h, k_h) = extreme(&h);
    let (overshoot_percent, time_within_5_percent_s) = if command == 0.0 {
        (None, None)
    } else {
        let past = h
            .iter()
            .map(|&v| (v - command) / command)
            .fold(0.0f64, f64::max);
        let outside = h
            .iter()
            .rposition(|&v| (v - command).abs() > 0.05 * command.abs());
        let settled = match outside {
            Some(k) if k + 1 < h.len() => Some(at(k + 1) - t0),
            Some(_) => None,
            None => Some(0.0),
        };
        (Some(100.0 * past), settled)
    };
    let (peak_nz, k_nz) = extreme(&nz);
    let (peak_d, k_d) = extreme(&d);
    let limited = lim.iter().filter(|&&v| v != 0.0).count() as f64 * DT_OUT;
    Ok(Response {
        scenario: name,
        command_m: command,
        final_altitude_m: last(&h),
        extreme_altitude_m: extreme_h,
        extreme_altitude_t: at(k_h),
        overshoot_percent,
        time_within_5_percent_s,
        peak_load_factor: peak_nz,
        peak_load_factor_t: at(k_nz),
        peak_elevator_rad: peak_d,
        peak_elevator_t: at(k_d),
        peak_moment_nm: extreme(&m).0.abs(),
        peak_moment_command_nm: extreme(&mcmd).0.abs(),
        moment_limit_nm: mmx,
        moment_limited_s: limited,
        extreme_speed_change_m_s: extreme(&du).0,
        final_kinematic_altitude_m: last(&kinematic),
        extreme_kinematic_altitude_m: extreme(&kinematic).0,
        final_state: run.final_state.clone(),
        stats: run.stats,
    })
}

fn margins_text(m: &Margins) -> String {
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

fn crossings_text(crossings: &[Crossing], unit: &str) -> String {
    if crossings.is_empty() {
        return "none".to_string();
    }
    crossings
        .iter()
        .map(|c| format!("{:.4} rad/s ({:.2} {unit})", c.omega, c.margin))
        .collect::<Vec<_>>()
        .join(", ")
}

fn option_text(value: Option<f64>, unit: &str) -> String {
    value.map_or_else(|| "-".to_string(), |v| format!("{v:.2} {unit}"))
}

fn displays(
    prefix: &str,
    list: &[(&str, &str, &[&str])],
    zoom: Option<(f64, f64)>,
) -> Vec<Display> {
    list.iter()
        .map(|(title, unit, series)| {
            let display = Display::new(format!("{prefix}: {title}"), *unit, series.iter().copied());
            match zoom {
                Some((start, end)) => display.zoomed(start, end),
                None => display,
            }
        })
        .collect()
}

/// Demo 4 as the example runs it: builds the model (the shipped data, then
/// `options.ax`), prints the sampled closed loop's modes and the margins of
/// [`LOOPS`] to `print`, simulates the step and the gust run (progress to
/// `progress`), writes [`FILES`] into `options.out` and the [`Report`] as JSON to
/// `options.json` if given, and returns the report. The options and the folders are
/// checked before anything is computed; the files are moved into place together, at
/// the end.
pub fn run(
    options: &Options,
    print: &mut dyn Write,
    progress: &mut dyn FnMut(&str),
) -> Result<Report, Demo4Error> {
    if !(options.t_stop > 0.0 && options.t_stop.is_finite()) {
        return Err(Demo4Error::BadStop {
            t_stop: options.t_stop,
        });
    }
    prepare_folders(&options.out, options.json.as_deref(), &FILES)?;
    let mut model = build(&super::data_dir())?;
    for path in &options.ax {
        model.apply_aux(&read_ax(path)?)?;
    }
    let tau = model.parameter("t05", "c")?[0];
    let x0 = model.initial_state().to_vec();

    // The closed loop as it runs: the exact sampled-data model, its s-plane modes.
    let closed = model.linearize_sampled(0.0, &x0, &[], &[])?;
    let eigenvalues: Vec<[f64; 2]> = closed
        .s_eigenvalues()
        .iter()
        .filter(|s| s.re.is_finite())
        .map(|s| [s.re, s.im])
        .collect();
    let deadbeat = closed.f.nrows() - eigenvalues.len();
    writeln!(
        print,
        "CLOSED LOOP, sampled every {tau} s (s = ln(z) / TAU): {} finite eigenvalues",
        eigenvalues.len()
    )?;
    write!(print, "{}", closed.mode_table())?;
    writeln!(print, "FROZEN: {}", closed.frozen_states.join(", "))?;

    // The loops, each opened where a held signal enters.
    let nyquist = std::f64::consts::PI / tau;
    // The plots stop short of the Nyquist frequency, where the Tustin integrators'
    // zero at z = -1 sends the altitude loop's magnitude to -infinity dB.
    let omega = log_frequencies(OMEGA_MIN, 0.9 * nyquist, 400);
    let mut loops = Vec::new();
    let mut bode = Vec::new();
    for spec in LOOPS {
        let (l, report) = open_loop(&mut model, &x0, spec, nyquist)?;
        writeln!(
            print,
            "OPEN LOOP, {}: opened at {}, returned by {}",
            report.name, report.opened_at, report.returned
        )?;
        writeln!(
            print,
            "  lowest crossings: {}",
            margins_text(&report.margins)
        )?;
        writeln!(
            print,
            "  gain crossovers (phase margin): {}",
            crossings_text(&report.gain_crossovers, "deg")
        )?;
        writeln!(
            print,
            "  phase crossovers (gain margin): {}",
            crossings_text(&report.phase_crossovers, "dB")
        )?;
        let mut response = l.frequency_response(&report.opened_at, &report.returned, &omega)?;
        response.output = format!("{} ({})", report.returned, report.name);
        bode.push(response);
        loops.push(report);
    }

    // The two runs.
    let sim = SimOptions {
        t_stop: options.t_stop,
        dt_out: DT_OUT,
        method: Method::Gear,
        rtol: 1e-8,
        atol: 1e-10,
        ..SimOptions::default()
    };
    let mut staged = StagedFiles::default();
    let mut responses = Vec::new();
    for scenario in [Scenario::Step, Scenario::Gust] {
        let name = scenario.name();
        let mut copy = model.clone();
        scenario.apply(&mut copy)?;
        progress(&format!(
            "simulating the {name} run, 0-{} s ...",
            options.t_stop
        ));
        let run = copy
            .simulate(&sim, &SIGNALS)
            .map_err(|source| Demo4Error::Simulation {
                scenario: name,
                source: Box::new(source),
            })?;
        let r = response(scenario, &run, &copy)?;
        writeln!(
            print,
            "RUN {name}: {} steps ({} rejected), {} samples, {} events",
            r.stats.steps, r.stats.rejected_steps, r.stats.samples, r.stats.events
        )?;
        let settling = match (r.overshoot_percent, r.time_within_5_percent_s) {
            (None, _) => String::new(),
            (overshoot, within) => format!(
                ", overshoot {}, within 5 % {} after the step",
                option_text(overshoot, "%"),
                option_text(within, "s")
            ),
        };
        writeln!(
            print,
            "  measured altitude: final {:.2} m (command {} m), extreme {:.2} m at {:.1} s{settling}",
            r.final_altitude_m, r.command_m, r.extreme_altitude_m, r.extreme_altitude_t,
        )?;
        writeln!(
            print,
            "  peak load factor {:.4} at {:.1} s, peak elevator {:.4} rad at {:.1} s",
            r.peak_load_factor, r.peak_load_factor_t, r.peak_elevator_rad, r.peak_elevator_t
        )?;
        writeln!(
            print,
            "  actuator moment: peak {:.0} N m (limit {:.0}, commanded up to {:.0}), {:.1} s on \
             the limit",
            r.peak_moment_nm, r.moment_limit_nm, r.peak_moment_command_nm, r.moment_limited_s
        )?;
        writeln!(
            print,
            "  kinematic altitude (U0 theta - W integrated): final {:.2} m, extreme {:.2} m; \
             largest speed change {:.2} m/s",
            r.final_kinematic_altitude_m,
            r.extreme_kinematic_altitude_m,
            r.extreme_speed_change_m_s
        )?;
        let history: &TimeHistory = &run.history;
        staged.write(&options.out.join(format!("demo4_{name}.csv")), |to| {
            history.write_csv(to)
        })?;
        let full = displays(&format!("Demo 4, {name}"), &DISPLAYS, None);
        staged.write_plot(&options.out.join(format!("demo4_{name}.svg")), |to| {
            plot_displays(history, &full, to)
        })?;
        if scenario == Scenario::Step {
            let onset = displays(
                "Demo 4, step onset (Figure 35)",
                &ONSET_DISPLAYS,
                Some(ONSET),
            );
            staged.write_plot(&options.out.join("demo4_step_onset.svg"), |to| {
                plot_displays(history, &onset, to)
            })?;
        }
        responses.push(r);
    }
    staged.write_plot(&options.out.join("demo4_open_loops.svg"), |to| {
        plot_bode("Demo 4: open loops (sampled, exact)", &bode, to)
    })?;
    let mut responses = responses.into_iter();
    let (Some(step), Some(gust)) = (responses.next(), responses.next()) else {
        return Err(Demo4Error::Missing {
            scenario: "step",
            signal: "(the run itself)".to_string(),
        });
    };
    let report = Report {
        closed_loop: ClosedLoop {
            tau_s: tau,
            eigenvalues,
            deadbeat,
            frozen: closed.frozen_states.clone(),
        },
        loops,
        step,
        gust,
    };
    if let Some(path) = &options.json {
        staged.write(path, |to| write_json(&report, to))?;
    }
    staged.commit()?;
    Ok(report)
}
