//! Demo 2 of the EASY5 AE guide: demo 1's airframe with a digital yaw damper (exact
//! washout) and roll controller, sampled every T05 = 0.05 s. Prints the closed-loop
//! linear model's eigenvalues, the open-loop transfer functions of both loops (opened
//! at the surface commands) with their margins, the closed-loop response from side
//! gust to sampled lateral acceleration at TAU = 0.01 and 0.1 s (the guide's
//! Figure 20), then simulates the gust response and the commanded turn.
//!
//! ```text
//! cargo run --release --example demo2 -- [--out DIR] [--json FILE] [--ax FILE]...
//!     [--t-stop T]
//! ```
//!
//! `--ax` files (EASY5 auxiliary input, repeatable) apply after the shipped data, in
//! order: `CT05 = 0.1` samples every 0.1 s, `KKR = 0` opens the yaw damper.

use std::path::PathBuf;

use ae::demos::data_dir;
use ae::demos::demo1::{prepare_folders, StagedFiles};
use ae::demos::demo2::{
    self, margins_text, run_scenarios, RunReport, Scenario, DISPLAYS, GUST_INPUT,
    LATERAL_ACCELERATION, ROLL_LOOP, SIGNALS, YAW_LOOP,
};
use ae::runtime::io::read_ax;
use ae::runtime::linear::{log_frequencies, Margins};
use ae::runtime::output::{plot_bode, write_json};
use ae::runtime::{Method, SimOptions, Simulation};
use clap::Parser;

#[derive(Parser)]
#[command(about = "Demo 2: yaw damper and roll controller on the linear airframe")]
struct Args {
    /// Folder for the CSVs and the plots.
    #[arg(long, default_value = "out/demo2")]
    out: PathBuf,
    /// Also write eigenvalues, margins, the turn's figures and statistics as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
    /// EASY5 auxiliary input file applied after the shipped data (repeatable).
    #[arg(long)]
    ax: Vec<PathBuf>,
    /// End of both runs, in seconds.
    #[arg(long, default_value_t = 100.0, allow_negative_numbers = true)]
    t_stop: f64,
}

#[derive(serde::Serialize)]
struct LoopReport {
    opened_at: String,
    returned: String,
    /// Of the sampled-data loop, up to the Nyquist frequency.
    margins: Margins,
    /// Of the continuous quick look (samplers as lags).
    continuous_margins: Margins,
}

#[derive(serde::Serialize)]
struct TurnReport {
    /// At the end of the command (t = t0 + width), or at t_stop if sooner.
    t: f64,
    phi_rad: f64,
    r_rad_s: f64,
    /// The coordinated-turn yaw rate g tan(phi) / U0 at that bank angle.
    coordinated_r_rad_s: f64,
    max_abs_beta_rad: f64,
}

#[derive(serde::Serialize)]
struct Report {
    /// Closed loop, sampled-data, s = ln(z)/TAU (deadbeat states left out).
    eigenvalues: Vec<[f64; 2]>,
    yaw_loop: LoopReport,
    roll_loop: LoopReport,
    /// |sampled lateral acceleration / side gust| in dB at `gust_omega`, per TAU.
    gust_omega: Vec<f64>,
    gust_db_tau_0_01: Vec<f64>,
    gust_db_tau_0_1: Vec<f64>,
    turn: TurnReport,
    runs: Vec<RunReport>,
}

fn main() {
    if let Err(e) = run(Args::parse()) {
        eprintln!("demo2: {e}");
        std::process::exit(1);
    }
}

fn run(args: Args) -> Result<(), Box<dyn std::error::Error>> {
    ae::demos::check_t_stop(args.t_stop)?;
    let files = [
        "demo2_gust.csv",
        "demo2_turn.csv",
        "demo2_gust.svg",
        "demo2_turn.svg",
        "demo2_open_loops.svg",
        "demo2_gust_to_lateral_acceleration.svg",
    ];
    prepare_folders(&args.out, args.json.as_deref(), &files)?;
    let mut model = demo2::build(&data_dir())?;
    for path in &args.ax {
        model.apply_aux(&read_ax(path)?)?;
    }
    let tau = model.parameter("t05", "c")?[0];
    let x0 = model.initial_state().to_vec();

    // The closed loop as it runs: the exact sampled-data model, its modes in the s
    // plane (demo 1's longitudinal airframe, carried along, is frozen).
    let closed = model.linearize_sampled(0.0, &x0, &[], &[])?;
    println!("CLOSED LOOP, sampled every {tau} s (s = ln(z) / TAU)");
    println!("{}", closed.mode_table());

    // Open loops at the surface commands: the exact sampled-data loop transfer.
    let nyquist = std::f64::consts::PI / tau;
    let omega = log_frequencies(0.01, nyquist, 400);
    let mut open = Vec::new();
    let mut loops = Vec::new();
    for (label, at) in [("yaw damper", YAW_LOOP), ("roll controller", ROLL_LOOP)] {
        let l = model.open_loop_sampled(0.0, &x0, at)?;
        let (input, output) = (l.input_names[0].clone(), l.output_names[0].clone());
        let margins = l.margins(&input, &output, 0.01, nyquist)?;
        // The quick look without sampling (samplers as lags of TAU), as the guide's
        // continuous analysis gives it.
        let quick = model.open_loop(0.0, &x0, at)?;
        let continuous = quick.margins(&input, &output, 0.01, 100.0)?;
        println!("OPEN LOOP, {label}: opened at {input}, returned by {output}");
        println!("{}", quick.transfer_function(&input, &output)?);
        println!("  sampled:    {}", margins_text(&margins));
        println!("  continuous: {}", margins_text(&continuous));
        let mut response = l.frequency_response(&input, &output, &omega)?;
        response.output = format!("{output} ({label})");
        open.push(response);
        loops.push(LoopReport {
            opened_at: input,
            returned: output,
            margins,
            continuous_margins: continuous,
        });
    }

    // The guide's Figure 20: side gust to sampled lateral acceleration, loops closed,
    // at 100 Hz and 10 Hz sampling.
    let gust_omega = log_frequencies(0.01, 10.0, 300);
    let mut gust = Vec::new();
    for tau_k in [0.01, 0.1] {
        model.set_parameter("t05", "c", &[tau_k])?;
        let sampled = model.with_cut(0.0, &x0, "air.ld.wm", |model, _| {
            model.linearize_sampled(0.0, &x0, &[GUST_INPUT], &[LATERAL_ACCELERATION])
        })?;
        let mut response =
            sampled.frequency_response(GUST_INPUT, LATERAL_ACCELERATION, &gust_omega)?;
        response.output = format!("{LATERAL_ACCELERATION} (TAU = {tau_k} s)");
        gust.push(response);
    }
    model.set_parameter("t05", "c", &[tau])?;
    println!("CLOSED LOOP, side gust to sampled lateral acceleration (dB):");
    println!("  {:>8}  {:>10}  {:>10}", "rad/s", "TAU 0.01", "TAU 0.1");
    let (db_fast, db_slow) = (gust[0].magnitude_db(), gust[1].magnitude_db());
    for k in (0..gust_omega.len()).step_by(50) {
        println!(
            "  {:>8.3}  {:>10.3}  {:>10.3}",
            gust_omega[k], db_fast[k], db_slow[k]
        );
    }

    // The two runs.
    let options = SimOptions {
        t_stop: args.t_stop,
        dt_out: 0.1,
        method: Method::Gear,
        rtol: 1e-8,
        atol: 1e-10,
        ..SimOptions::default()
    };
    let mut staged = StagedFiles::default();
    let runs = run_scenarios(
        &model,
        &options,
        &SIGNALS,
        &DISPLAYS,
        ("Demo 2", "demo2"),
        &args.out,
        &mut staged,
    )?;
    let mut turn = None;
    for (scenario, run) in &runs {
        if *scenario == Scenario::Turn {
            let end = model.parameter("pilot.pulse", "t0")?[0]
                + model.parameter("pilot.pulse", "width")?[0];
            let report = turn_report(
                run,
                end.min(args.t_stop),
                model.parameter("air.ld", "u0")?[0],
            )?;
            println!(
                "  turn at t = {} s: phi {:.4} rad, r {:.5} rad/s (coordinated {:.5}), max |beta| {:.5} rad",
                report.t, report.phi_rad, report.r_rad_s, report.coordinated_r_rad_s,
                report.max_abs_beta_rad
            );
            turn = Some(report);
        }
    }
    let runs: Vec<RunReport> = runs.iter().map(|(s, run)| RunReport::of(*s, run)).collect();
    staged.write_plot(&args.out.join("demo2_open_loops.svg"), |to| {
        plot_bode(
            "Demo 2: open loops at the rudder and aileron commands",
            &open,
            to,
        )
    })?;
    staged.write_plot(
        &args.out.join("demo2_gust_to_lateral_acceleration.svg"),
        |to| {
            plot_bode(
                "Demo 2 (Figure 20): side gust to sampled lateral acceleration",
                &gust,
                to,
            )
        },
    )?;
    if let Some(path) = &args.json {
        let mut loops = loops.into_iter();
        let (Some(yaw_loop), Some(roll_loop), Some(turn)) = (loops.next(), loops.next(), turn)
        else {
            return Err("internal: a loop or the turn is missing".into());
        };
        let report = Report {
            eigenvalues: closed
                .s_eigenvalues()
                .iter()
                .filter(|l| l.re.is_finite())
                .map(|l| [l.re, l.im])
                .collect(),
            yaw_loop,
            roll_loop,
            gust_omega: gust_omega.clone(),
            gust_db_tau_0_01: db_fast,
            gust_db_tau_0_1: db_slow,
            turn,
            runs,
        };
        staged.write(path, |to| write_json(&report, to))?;
    }
    staged.commit()?;
    println!("wrote {} files into {}", files.len(), args.out.display());
    if let Some(path) = &args.json {
        println!("wrote {}", path.display());
    }
    Ok(())
}

/// The turn at time `t`: bank angle, yaw rate against the coordinated turn's
/// `g tan(phi) / U0`, and the largest sideslip of the run.
fn turn_report(run: &Simulation, t: f64, u0: f64) -> Result<TurnReport, String> {
    let column = |name: &str| {
        run.history
            .column(name)
            .ok_or_else(|| format!("internal: {name} was not recorded"))
    };
    let (time, phi, r, beta) = (
        &run.history.time,
        column("air.ld.phi")?,
        column("air.ld.r")?,
        column("air.ld.bet")?,
    );
    let k = time
        .iter()
        .rposition(|&tk| tk <= t + 1e-9)
        .ok_or("internal: the run recorded nothing")?;
    Ok(TurnReport {
        t: time[k],
        phi_rad: phi[k],
        r_rad_s: r[k],
        coordinated_r_rad_s: 9.8 * phi[k].tan() / u0,
        max_abs_beta_rad: beta[..=k].iter().fold(0.0, |m, b| m.max(b.abs())),
    })
}
