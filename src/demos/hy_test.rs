//! The HY data sheet's actuator/control-surface test model (its Figures 73, 75 and
//! 76): a hydraulic actuator (HY) driving a rigid control surface (CS) at appendix C
//! case 3's dynamic pressure and speed, given a 0.1 rad step command at t = 0, first
//! with the moment unlimited, then with the moment limit MMX = 6,000 N m.
//!
//! **Signs.** The data sheet reads the steady moment off its Figure 75 as "about
//! -4200 N m". At the steady deflection the aerodynamic hinge moment on the surface,
//! `MAE CS`, is `-QBR S CDS CPS sin 0.1 = -4230 N m` (restoring), and the actuator
//! holds it with the opposite moment, `M HY = +4230 N m`. The negative figure is the
//! hinge moment, so [`Summary::steady_moment`] (`steady_moment_Nm` in the JSON) is
//! `MAE`; the actuator's moment is reported beside it.
//!
//! **Files** (see [`run`]): `hy_test.csv` (both cases), `hy_test_displays.svg` (four
//! displays, `D`, `DD`, `M`, `MAE`, each with both cases) in the output folder, and
//! optionally a JSON report holding exactly
//! `{"steady_moment_Nm": .., "limit_case_peak_moment_Nm": .., "t": [..],
//! "signals": {"NAME": [..]}}`: the output times and every recorded signal of both
//! cases, named as in the model ([`SIGNALS`]: `cs.d`, `cs.dd`, `cs.mae`, `hy.m`,
//! `hy.mcmd`, `hy.lim`, `hy.ine`) for the unlimited step and with the prefix
//! `limited.` for the limit case (`limited.cs.d`, ...).

use std::path::{Path, PathBuf};

use crate::components::{ControlSurface, HydraulicActuator, Step};
use crate::runtime::output::{plot_displays, write_json, Display, OutputError, TimeHistory};
use crate::runtime::{Method, Model, ModelError, SimOptions, SimulationError};

use super::demo1::{prepare_folders, RunError, StagedFiles};

crate::model! {
    /// The data sheet's test model (its Figure 73): a step command into HY, HY's
    /// moment into CS, CS's deflection and rate back into HY.
    pub struct HyTest {
        step: Step,
        hy: HydraulicActuator,
        cs: ControlSurface,
    }
    connect {
        step.y => hy.dc;
        cs => hy;
        hy => cs;
    }
}

/// The commanded deflection step, rad (the data sheet's Figure 75).
pub const STEP: f64 = 0.1;
/// Dynamic pressure, Pa (appendix C case 3, as the data sheet takes it).
pub const QBR: f64 = 8474.0;
/// Velocity in body axes, m/s (appendix C case 3).
pub const UVW: [f64; 3] = [236.0, 0.0, 0.0];
/// CS: area (m^2), hinge moment of inertia (kg m^2), hinge to centre of pressure (m),
/// drag coefficient: the data sheet's "large control surface".
pub const S: f64 = 10.0;
pub const IHH: f64 = 75.0;
pub const CPS: f64 = 0.5;
pub const CDS: f64 = 1.0;
/// HY's tuned gains: hydraulic, proportional, rate, integral.
pub const KH: f64 = 80_000.0;
pub const KP: f64 = 1.3;
pub const KR: f64 = 0.045;
pub const KI: f64 = 15.0;
/// The moment limit of the second case, N m (the data sheet's Figure 76).
pub const LIMIT_MMX: f64 = 6000.0;
/// The default length of each run, s: the slowest pole (-10.2/s) has decayed by e^-30.
pub const T_STOP: f64 = 3.0;
/// Output interval, s.
pub const DT_OUT: f64 = 0.002;

/// The signals recorded in each case (outputs of the model's instances).
pub const SIGNALS: [&str; 7] = [
    "cs.d", "cs.dd", "cs.mae", "hy.m", "hy.mcmd", "hy.lim", "hy.ine",
];
/// The prefix of the limit case's signals in the combined history.
pub const LIMITED: &str = "limited.";

/// Why the test model could not be run or its results written.
#[derive(Debug, thiserror::Error)]
pub enum HyTestError {
    #[error(
        "--t-stop {t_stop} is not a run length: it must be a positive, finite number of seconds"
    )]
    BadStop { t_stop: f64 },
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error("the {case} run failed: {source}")]
    Simulation {
        case: &'static str,
        #[source]
        source: Box<SimulationError>,
    },
    #[error("the {case} run recorded no `{signal}`")]
    Missing { case: &'static str, signal: String },
    #[error("the two runs recorded different output times ({first} and {second} rows)")]
    Grid { first: usize, second: usize },
    #[error("cannot write {signal} = {value} at t = {t} as JSON: it is not a finite number")]
    NotFinite { signal: String, t: f64, value: f64 },
    #[error(transparent)]
    Files(#[from] RunError),
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// The test model with the data sheet's data: the step of [`STEP`] at t = 0, CS and HY
/// as listed above (set explicitly, whatever the components' defaults), and the
/// moment limit `mmx` (N m) if given, else none.
pub fn build(mmx: Option<f64>) -> Result<Model<HyTest>, ModelError> {
    let mut model = HyTest::default().build()?;
    model.set_parameter("step", "t0", &[0.0])?;
    model.set_parameter("step", "a", &[STEP])?;
    model.set_input("cs.uvw", &UVW)?;
    model.set_input("cs.qbr", &[QBR])?;
    for (name, value) in [("s", S), ("ihh", IHH), ("cps", CPS), ("cds", CDS)] {
        model.set_parameter("cs", name, &[value])?;
    }
    for (name, value) in [("kh", KH), ("kf", -1.0), ("kp", KP), ("kr", KR), ("ki", KI)] {
        model.set_parameter("hy", name, &[value])?;
    }
    if let Some(mmx) = mmx {
        model.set_parameter("hy", "mmx", &[mmx])?;
    }
    Ok(model)
}

/// Gear with tight tolerances, outputs every [`DT_OUT`] to `t_stop`.
pub fn options(t_stop: f64) -> SimOptions {
    SimOptions {
        t_stop,
        dt_out: DT_OUT,
        method: Method::Gear,
        rtol: 1e-10,
        atol: 1e-12,
        ..SimOptions::default()
    }
}

/// One run of the test model and what it shows.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// [`SIGNALS`] at every output time.
    pub history: TimeHistory,
    /// Final deflection, rad.
    pub final_deflection: f64,
    /// Final aerodynamic hinge moment `MAE CS`, N m.
    pub hinge_moment: f64,
    /// Final actuator moment `M HY`, N m.
    pub actuator_moment: f64,
    /// The largest `|M HY|` over the output times, N m.
    pub peak_moment: f64,
    /// The times the moment limit was entered and left: `(entered, left)`, `left` being
    /// `None` if the run ended on the limit.
    pub limit_intervals: Vec<(f64, Option<f64>)>,
    /// The time spent on the limit, s.
    pub time_on_limit: f64,
}

fn column(
    history: &TimeHistory,
    case: &'static str,
    signal: &str,
) -> Result<Vec<f64>, HyTestError> {
    history.column(signal).ok_or_else(|| HyTestError::Missing {
        case,
        signal: signal.to_string(),
    })
}

/// Runs the test model to `t_stop` with the moment limit `mmx` (`None`: unlimited);
/// `case` names the run in errors.
pub fn simulate(case: &'static str, mmx: Option<f64>, t_stop: f64) -> Result<Case, HyTestError> {
    if !(t_stop > 0.0 && t_stop.is_finite()) {
        return Err(HyTestError::BadStop { t_stop });
    }
    let mut model = build(mmx)?;
    let run = model
        .simulate(&options(t_stop), &SIGNALS)
        .map_err(|source| HyTestError::Simulation {
            case,
            source: Box::new(source),
        })?;
    let history = run.history;
    let last = |signal: &str| -> Result<f64, HyTestError> {
        let values = column(&history, case, signal)?;
        values.last().copied().ok_or_else(|| HyTestError::Missing {
            case,
            signal: signal.to_string(),
        })
    };
    let (final_deflection, hinge_moment, actuator_moment) =
        (last("cs.d")?, last("cs.mae")?, last("hy.m")?);
    let peak_moment = column(&history, case, "hy.m")?
        .iter()
        .fold(0.0, |peak: f64, m| peak.max(m.abs()));
    // Each event of the limit switch enters or leaves the limit: the command is
    // continuous after t = 0 (the step's only edge), so it cannot jump from one limit
    // straight to the other. An instant at which the switch fired twice changed nothing.
    let switch_times: Vec<f64> = run
        .events
        .iter()
        .filter(|e| model.switch_label(e.index) == "hy.mlm")
        .map(|e| e.t)
        .collect();
    let mut limit_intervals = Vec::new();
    let mut entered: Option<f64> = None;
    for (k, &t) in switch_times.iter().enumerate() {
        let first_at_t = k == 0 || switch_times[k - 1] != t;
        if !first_at_t {
            continue;
        }
        let count = switch_times[k..].iter().take_while(|&&s| s == t).count();
        if count % 2 == 1 {
            match entered.take() {
                Some(start) => limit_intervals.push((start, Some(t))),
                None => entered = Some(t),
            }
        }
    }
    if let Some(start) = entered {
        limit_intervals.push((start, None));
    }
    let time_on_limit = limit_intervals
        .iter()
        .map(|&(entered, left)| left.unwrap_or(t_stop) - entered)
        .sum();
    Ok(Case {
        history,
        final_deflection,
        hinge_moment,
        actuator_moment,
        peak_moment,
        limit_intervals,
        time_on_limit,
    })
}

/// Both cases and the figures the data sheet quotes.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// The unlimited step.
    pub step: Case,
    /// The step with the moment limit [`LIMIT_MMX`].
    pub limited: Case,
    /// The steady hinge moment `MAE CS` of the unlimited step, N m (the data sheet's
    /// "about -4200 N m"; the actuator holds `-MAE`).
    pub steady_moment: f64,
    /// The largest `|M HY|` of the limit case, N m.
    pub limit_case_peak_moment: f64,
}

impl Summary {
    /// Both cases' signals in one history, the limit case's prefixed with [`LIMITED`].
    pub fn combined(&self) -> Result<TimeHistory, HyTestError> {
        let (a, b) = (&self.step.history, &self.limited.history);
        if a.time != b.time {
            return Err(HyTestError::Grid {
                first: a.len(),
                second: b.len(),
            });
        }
        let names = a
            .names
            .iter()
            .cloned()
            .chain(b.names.iter().map(|n| format!("{LIMITED}{n}")));
        let units = a.units.iter().chain(&b.units).cloned();
        let mut combined = TimeHistory::new(names, units);
        for ((&t, x), y) in a.time.iter().zip(&a.rows).zip(&b.rows) {
            let row: Vec<f64> = x.iter().chain(y).copied().collect();
            combined.push(t, &row)?;
        }
        Ok(combined)
    }
}

/// Runs both cases to `t_stop`, telling `progress` what it is doing.
pub fn simulate_both(t_stop: f64, progress: &mut dyn FnMut(&str)) -> Result<Summary, HyTestError> {
    progress(&format!(
        "simulating the {STEP} rad step, moment unlimited, 0-{t_stop} s (Gear) ..."
    ));
    let step = simulate("unlimited", None, t_stop)?;
    progress(&format!(
        "simulating the {STEP} rad step with MMX = {LIMIT_MMX} N m, 0-{t_stop} s (Gear) ..."
    ));
    let limited = simulate("limit case", Some(LIMIT_MMX), t_stop)?;
    Ok(Summary {
        steady_moment: step.hinge_moment,
        limit_case_peak_moment: limited.peak_moment,
        step,
        limited,
    })
}

/// The files of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct OutputPaths {
    pub csv: PathBuf,
    pub plot: PathBuf,
    pub json: Option<PathBuf>,
}

/// Creates the output folder and the JSON file's folder and checks that the files can
/// be written there, before anything is simulated.
pub fn prepare_outputs(out: &Path, json: Option<&Path>) -> Result<OutputPaths, RunError> {
    let (csv, plot) = ("hy_test.csv", "hy_test_displays.svg");
    prepare_folders(out, json, &[csv, plot])?;
    Ok(OutputPaths {
        csv: out.join(csv),
        plot: out.join(plot),
        json: json.map(Path::to_path_buf),
    })
}

/// The four displays: `D`, `DD`, `M`, `MAE`, each with both cases, zoomed to the
/// first second (the transient; the slowest pole has decayed by e^-10 there) when the
/// run of `t_stop` seconds is longer.
pub fn displays(t_stop: f64) -> Vec<Display> {
    [
        ("Surface deflection D CS", "rad", "cs.d"),
        ("Surface rate DD CS", "rad/s", "cs.dd"),
        ("Actuator moment M HY", "N m", "hy.m"),
        ("Aerodynamic hinge moment MAE CS", "N m", "cs.mae"),
    ]
    .into_iter()
    .map(|(title, unit, signal)| {
        let display = Display::new(
            format!("{title}: {STEP} rad step, unlimited and with MMX = {LIMIT_MMX} N m"),
            unit,
            [signal.to_string(), format!("{LIMITED}{signal}")],
        );
        if t_stop > 1.0 {
            display.zoomed(0.0, 1.0)
        } else {
            display
        }
    })
    .collect()
}

/// The JSON report: exactly the keys `steady_moment_Nm`, `limit_case_peak_moment_Nm`,
/// `t` and `signals` (every signal of [`Summary::combined`] by name).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[allow(non_snake_case)]
pub struct JsonReport {
    pub steady_moment_Nm: f64,
    pub limit_case_peak_moment_Nm: f64,
    pub t: Vec<f64>,
    pub signals: std::collections::BTreeMap<String, Vec<f64>>,
}

/// The report of `summary`; a value that is not finite is refused, naming the signal
/// and the time (JSON has no NaN).
pub fn json_report(summary: &Summary) -> Result<JsonReport, HyTestError> {
    let combined = summary.combined()?;
    let times = &combined.time;
    let finite =
        |signal: &str, values: &[f64]| match values.iter().zip(times).find(|(v, _)| !v.is_finite())
        {
            Some((&value, &t)) => Err(HyTestError::NotFinite {
                signal: signal.to_string(),
                t,
                value,
            }),
            None => Ok(()),
        };
    let mut signals = std::collections::BTreeMap::new();
    for (name, values) in combined.signals() {
        finite(name, &values)?;
        signals.insert(name.to_string(), values);
    }
    let end = times.last().copied().unwrap_or(0.0);
    for (name, value) in [
        ("steady_moment_Nm", summary.steady_moment),
        ("limit_case_peak_moment_Nm", summary.limit_case_peak_moment),
    ] {
        if !value.is_finite() {
            return Err(HyTestError::NotFinite {
                signal: name.to_string(),
                t: end,
                value,
            });
        }
    }
    Ok(JsonReport {
        steady_moment_Nm: summary.steady_moment,
        limit_case_peak_moment_Nm: summary.limit_case_peak_moment,
        t: times.clone(),
        signals,
    })
}

/// Writes the CSV, the plot and, if asked for, the JSON report of `summary` to
/// `paths`, all or none.
pub fn write_outputs(summary: &Summary, paths: &OutputPaths) -> Result<(), HyTestError> {
    let t_stop = summary.step.history.time.last().copied().unwrap_or(0.0);
    let combined = summary.combined()?;
    let mut files = StagedFiles::default();
    files.write(&paths.csv, |to| combined.write_csv(to))?;
    files.write_plot(&paths.plot, |to| {
        plot_displays(&combined, &displays(t_stop), to)
    })?;
    if let Some(path) = &paths.json {
        let report = json_report(summary)?;
        files.write(path, |to| write_json(&report, to))?;
    }
    files.commit()?;
    Ok(())
}

/// The example's whole run: checks `t_stop` and the output paths, simulates both cases
/// ([`simulate_both`]) and writes the files ([`write_outputs`]).
pub fn run(
    t_stop: f64,
    out: &Path,
    json: Option<&Path>,
    progress: &mut dyn FnMut(&str),
) -> Result<(Summary, OutputPaths), HyTestError> {
    if !(t_stop > 0.0 && t_stop.is_finite()) {
        return Err(HyTestError::BadStop { t_stop });
    }
    let paths = prepare_outputs(out, json)?;
    let summary = simulate_both(t_stop, progress)?;
    write_outputs(&summary, &paths)?;
    Ok((summary, paths))
}
