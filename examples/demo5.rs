//! Demo 5 of the EASY5 AE guide (Example 5): the nonlinear 747 (RB, EA, AT, AP, AF,
//! four EN/XF engines) as four submodels at appendix C case 3.
//!
//! ```text
//! cargo run --release --example demo5 -- [--ax FILE]... [--t-stop T] [--out DIR] [--json FILE]
//! ```
//!
//! 1. Flies the nominal data (throttle 0.65, no trim) for 200 s with the wind off
//!    (the guide's Figure 41) and prints how far it climbs and speeds up.
//! 2. Trims (pitch, throttle, elevator) and prints the report.
//! 3. Linearises at the trim and prints the modes beside demo 1's.
//! 4. Flies demo 1's two 10 m/s gusts from the trim for `--t-stop` s (150) and plots
//!    the nonlinear and demo 1's linear responses together (Figures 42 and 43).
//!
//! `--ax FILE` (repeatable) is applied after the shipped data; `--json FILE` writes the
//! linear model (A, B, C, D), both sets of eigenvalues, the trim, the gust run's final
//! state and statistics.

use std::path::PathBuf;
use std::time::Instant;

use ae::demos::demo1::{self, prepare_folders, StagedFiles};
use ae::demos::{data_dir, demo5};
use ae::runtime::io::read_ax;
use ae::runtime::output::{plot_displays, write_json, Display};
use ae::runtime::{Method, SimOptions};
use clap::Parser;

#[derive(Parser)]
#[command(about = "Demo 5: the nonlinear 747 (RB, EA, AT, AP, AF, EN, XF) near trim and in gusts")]
struct Args {
    /// An EASY5 auxiliary input file applied after the shipped data (repeatable).
    #[arg(long)]
    ax: Vec<PathBuf>,
    /// Length of the gust run, s.
    #[arg(long, default_value_t = 150.0)]
    t_stop: f64,
    /// Folder for the plots.
    #[arg(long, default_value = "out/demo5")]
    out: PathBuf,
    /// Also write matrices, eigenvalues, trim, final state and statistics as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
}

const NEAR_TRIM: &str = "demo5_near_trim.svg";
const LONGITUDINAL: &str = "demo5_longitudinal.svg";
const LATERAL: &str = "demo5_lateral.svg";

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
    demo1_eigenvalues: Vec<[f64; 2]>,
    trim: Vec<(String, f64)>,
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
        eprintln!("demo5: {e}");
        std::process::exit(1);
    }
}

fn run(args: Args) -> Result<(), Box<dyn std::error::Error>> {
    ae::demos::check_t_stop(args.t_stop)?;
    prepare_folders(
        &args.out,
        args.json.as_deref(),
        &[NEAR_TRIM, LONGITUDINAL, LATERAL],
    )?;
    let mut model = demo5::build(&data_dir())?;
    for path in &args.ax {
        model.apply_aux(&read_ax(path)?)?;
    }
    let options = |t_stop: f64| SimOptions {
        t_stop,
        dt_out: 0.1,
        method: Method::Gear,
        rtol: 1e-8,
        atol: 1e-10,
        ..SimOptions::default()
    };

    // 1. The nominal data, untrimmed, wind off (Figure 41).
    eprintln!("simulating the nominal data 0-200 s, wind off ...");
    let near = demo5::simulate(&mut model.clone(), &options(200.0))?;
    let at = |name: &str, row: &[f64]| {
        near.history
            .names
            .iter()
            .position(|n| n == name)
            .map_or(f64::NAN, |c| row[c])
    };
    let (first, last) = (
        &near.history.rows[0],
        near.history.rows.last().unwrap_or(&near.history.rows[0]),
    );
    println!(
        "NEAR TRIM (nominal data, 200 s): altitude {:+.2} m, speed {:+.3} m/s, alpha {:.5} -> {:.5} rad",
        at("env.ea.alt", last) - at("env.ea.alt", first),
        at("aero.ap.vta", last) - at("aero.ap.vta", first),
        at("aero.ap.alp", first),
        at("aero.ap.alp", last)
    );

    // 2. Trim.
    let trim = demo5::trim(&mut model)?;
    println!("{trim}");

    // 3. Modes at the trim beside demo 1's.
    let linear = demo5::linearize(&mut model)?;
    let mut d1 = demo1::build(&data_dir())?;
    let x1 = d1.initial_state().to_vec();
    let linear1 = d1.linearize(0.0, &x1, &demo1::INPUTS, &demo1::OUTPUTS)?;
    println!("{}", linear.mode_table());
    println!("DEMO 1's MODES AND THE NEAREST OF DEMO 5's EIGENVALUES");
    println!("{:>26} {:>26} {:>11}", "demo 1", "demo 5", "difference");
    for ((r1, i1), (r5, i5), diff) in
        demo5::match_modes(&demo5::eigenvalues(&linear1), &demo5::eigenvalues(&linear))
    {
        println!(
            "{r1:>12.6} {i1:>+12.6}i {r5:>12.6} {i5:>+12.6}i {:>10.3}%",
            100.0 * diff
        );
    }

    // 4. Demo 1's gusts from the trim, beside demo 1's linear response.
    model.apply_aux(&read_ax(&data_dir().join("demo1_gusts.ax"))?)?;
    eprintln!("simulating the gust response 0-{} s ...", args.t_stop);
    let started = Instant::now();
    let gusts = demo5::simulate(&mut model, &options(args.t_stop))?;
    let wall = started.elapsed().as_secs_f64();
    let s = gusts.stats;
    println!(
        "GUST RUN 0-{} s, Gear: {wall:.3} s wall, {} steps ({} rejected), {} derivative evaluations, {} Jacobians, {} factorisations",
        args.t_stop, s.steps, s.rejected_steps, s.rhs_evaluations, s.jacobian_evaluations, s.factorizations
    );
    let linear_run = d1.simulate(
        &options(args.t_stop),
        &[
            "ll.du", "ll.w", "ll.q", "ll.dt", "ld.v", "ld.p", "ld.r", "ld.phi",
        ],
    )?;
    let both = demo5::perturbations(&gusts.history, &linear_run.history);
    let pair = |label: &str| [format!("demo5 {label}"), format!("demo1 {label}")];
    let displays = |labels: [(&str, &str); 4]| -> Vec<Display> {
        labels
            .iter()
            .map(|(l, unit)| {
                Display::new(
                    format!("{l}: demo 5 (nonlinear) and demo 1 (linear)"),
                    *unit,
                    pair(l),
                )
            })
            .collect()
    };
    let mut files = StagedFiles::default();
    let near_displays = [
        Display::new("Figure 41: altitude", "m", ["env.ea.alt"]),
        Display::new("Figure 41: airspeed", "m/s", ["aero.ap.vta"]),
        Display::new("Figure 41: pitch angle", "rad", ["airframe.rb.ea(2)"]),
    ];
    files.write_plot(&args.out.join(NEAR_TRIM), |to| {
        plot_displays(&near.history, &near_displays, to)
    })?;
    let long = displays([("U", "m/s"), ("W", "m/s"), ("Q", "rad/s"), ("THETA", "rad")]);
    files.write_plot(&args.out.join(LONGITUDINAL), |to| {
        plot_displays(&both, &long, to)
    })?;
    let lat = displays([("V", "m/s"), ("P", "rad/s"), ("R", "rad/s"), ("PHI", "rad")]);
    files.write_plot(&args.out.join(LATERAL), |to| plot_displays(&both, &lat, to))?;
    if let Some(path) = &args.json {
        let report = Report {
            states: linear.state_names.clone(),
            inputs: linear.input_names.clone(),
            outputs: linear.output_names.clone(),
            a: rows(&linear.a),
            b: rows(&linear.b),
            c: rows(&linear.c),
            d: rows(&linear.d),
            eigenvalues: demo5::eigenvalues(&linear)
                .iter()
                .map(|l| [l.0, l.1])
                .collect(),
            demo1_eigenvalues: demo5::eigenvalues(&linear1)
                .iter()
                .map(|l| [l.0, l.1])
                .collect(),
            trim: trim
                .unknowns
                .iter()
                .map(|u| (u.name.clone(), u.value))
                .collect(),
            final_state: gusts.final_state.clone(),
            final_time: args.t_stop,
            stats: s,
            wall_time_s: wall,
        };
        files.write(path, |to| write_json(&report, to))?;
    }
    files.commit()?;
    for plot in [NEAR_TRIM, LONGITUDINAL, LATERAL] {
        println!("wrote {}", args.out.join(plot).display());
    }
    if let Some(path) = &args.json {
        println!("wrote {}", path.display());
    }
    Ok(())
}
