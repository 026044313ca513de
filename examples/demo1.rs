//! Demo 1 of the EASY5 AE guide: the tutorial's linear 747 airframe at appendix C
//! case 3 (Mach 0.8, 12,192 m). Prints the linear model (A, B, C, D, eigenvalues,
//! modal matrix, controllability and observability ranks),
//! simulates 0-150 s through the two 10 m/s, 5 s gusts with the Gear (BDF)
//! integrator, and writes the time histories (CSV) and the tutorial's six displays
//! (SVG) into an output folder.
//!
//! ```text
//! cargo run --release --example demo1 -- [--out DIR] [--json FILE] [--method gear|dopri|rk4]
//!     [--rtol R] [--atol A] [--step H] [--force]
//! ```
//!
//! Everything is checked before the run: the output folders are created and must be
//! writable, `--step` is only for RK4 and the tolerances only for Gear and Dopri, and
//! an RK4 step beyond the stability limit of the linear model is refused unless
//! `--force`. The files are written only once all of them can be.

use std::path::PathBuf;
use std::time::Instant;

use ae::demos::data_dir;
use ae::demos::demo1::{self, StagedFiles, DISPLAYS, INPUTS, OUTPUTS};
use ae::runtime::output::{plot_displays, write_json, Display};
use ae::runtime::{Method, SimOptions};
use clap::Parser;

#[derive(Parser)]
#[command(about = "Demo 1: the tutorial's linear airframe (LL, LD, LO, LA, GU, UN)")]
struct Args {
    /// Folder for the CSV and the plots.
    #[arg(long, default_value = "out/demo1")]
    out: PathBuf,
    /// Also write A, B, C, D, eigenvalues, final state and statistics as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Relative tolerance of Gear and Dopri [default: 1e-8].
    #[arg(long)]
    rtol: Option<f64>,
    /// Absolute tolerance of Gear and Dopri [default: 1e-10].
    #[arg(long)]
    atol: Option<f64>,
    /// Integrator.
    #[arg(long, value_enum, default_value_t = Integrator::Gear)]
    method: Integrator,
    /// Step of the fixed-step RK4 method, in seconds [default: 0.01].
    #[arg(long)]
    step: Option<f64>,
    /// Run an RK4 step beyond the stability limit anyway (with a warning).
    #[arg(long)]
    force: bool,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum Integrator {
    /// Variable-step variable-order BDF (EASY5's default)
    Gear,
    /// Dormand-Prince 5(4)
    Dopri,
    /// Fixed-step classical Runge-Kutta (see --step)
    Rk4,
}

fn method(args: &Args) -> Result<Method, demo1::RunError> {
    let method = match args.method {
        Integrator::Gear => Method::Gear,
        Integrator::Dopri => Method::DormandPrince,
        Integrator::Rk4 => Method::Rk4 {
            step: demo1::RK4_STEP,
        },
    };
    demo1::method(method, args.step, args.rtol, args.atol)
}

#[derive(serde::Serialize)]
struct Report {
    states: Vec<String>,
    inputs: Vec<String>,
    outputs: Vec<String>,
    a: Vec<Vec<f64>>,
    b: Vec<Vec<f64>>,
    c: Vec<Vec<f64>>,
    d: Vec<Vec<f64>>,
    eigenvalues: Vec<[f64; 2]>,
    final_state: Vec<f64>,
    final_time: f64,
    stats: ae::runtime::Stats,
    wall_time_s: f64,
}

fn rows(m: &nalgebra::DMatrix<f64>) -> Vec<Vec<f64>> {
    m.row_iter().map(|r| r.iter().copied().collect()).collect()
}

fn main() {
    if let Err(e) = run(Args::parse()) {
        eprintln!("demo1: {e}");
        std::process::exit(1);
    }
}

fn run(args: Args) -> Result<(), Box<dyn std::error::Error>> {
    let method = method(&args)?;
    let paths = demo1::prepare_outputs(&args.out, args.json.as_deref())?;
    let mut model = demo1::build(&data_dir())?;

    // Linear model at the flight condition (all perturbations zero), from the exact
    // Jacobian of the flattened model.
    let x0 = model.initial_state().to_vec();
    let linear = model.linearize(0.0, &x0, &INPUTS, &OUTPUTS)?;
    println!("{}", linear.report());
    match demo1::check_rk4_step(&linear, method) {
        Err(e) if args.force => eprintln!("demo1: warning: {e}"),
        checked => checked?,
    }

    let (rtol, atol) = (args.rtol.unwrap_or(1e-8), args.atol.unwrap_or(1e-10));
    let options = SimOptions {
        t_start: 0.0,
        t_stop: 150.0,
        dt_out: 0.1,
        method,
        rtol,
        atol,
        ..SimOptions::default()
    };
    let signals: Vec<&str> = DISPLAYS.iter().flat_map(|d| d.2.iter().copied()).collect();
    eprintln!(
        "simulating 0-150 s with {:?} (rtol {:e}, atol {:e}) ...",
        options.method, rtol, atol
    );
    let started = Instant::now();
    let run = model.simulate(&options, &signals)?;
    let wall = started.elapsed().as_secs_f64();
    let s = run.stats;
    println!(
        "SIMULATION 0-150 s, {:?}: {wall:.4} s wall, {} steps ({} rejected), {} derivative evaluations, \
         {} Jacobian evaluations, {} factorisations, {} switch events at t = {:?}",
        options.method,
        s.steps,
        s.rejected_steps,
        s.rhs_evaluations,
        s.jacobian_evaluations,
        s.factorizations,
        s.events,
        run.events.iter().map(|e| e.t).collect::<Vec<_>>()
    );

    let mut files = StagedFiles::default();
    files.write(&paths.csv, |to| run.history.write_csv(to))?;
    let displays: Vec<Display> = DISPLAYS
        .iter()
        .map(|(title, unit, series)| {
            let names = series.iter().map(|s| s.to_string());
            let display = Display::new(*title, *unit, names);
            // The tutorial zooms the gust profile (Figure 2) to the first seconds.
            if series[0].starts_with("gu") {
                display.zoomed(0.0, 10.0)
            } else {
                display
            }
        })
        .collect();
    files.write(&paths.plot, |to| plot_displays(&run.history, &displays, to))?;

    if let Some(path) = &paths.json {
        let final_state = run.final_state.clone();
        let report = Report {
            states: linear.state_names.clone(),
            inputs: linear.input_names.clone(),
            outputs: linear.output_names.clone(),
            a: rows(&linear.a),
            b: rows(&linear.b),
            c: rows(&linear.c),
            d: rows(&linear.d),
            eigenvalues: linear.eigenvalues().iter().map(|l| [l.re, l.im]).collect(),
            final_state: model
                .analysed_states()
                .iter()
                .map(|&i| final_state[i])
                .collect(),
            final_time: options.t_stop,
            stats: s,
            wall_time_s: wall,
        };
        files.write(path, |to| write_json(&report, to))?;
    }
    files.commit()?;
    println!(
        "wrote {} and {} (folder {})",
        paths.csv.display(),
        paths.plot.display(),
        args.out.display()
    );
    if let Some(path) = &paths.json {
        println!("wrote {}", path.display());
    }
    Ok(())
}
