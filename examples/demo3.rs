//! Demo 3 of the EASY5 AE guide: demo 2's yaw damper and roll controller with rate
//! sensor and accelerometer dynamics (AC, RC at the electronics rack), the roll angle
//! from a Tustin integrator of the measured roll rate, and hydraulic actuators on the
//! aileron and the rudder (HY/CS). Prints the 19 closed-loop eigenvalues with their
//! sources beside the guide's, the open-loop margins of both loops, the root locus on
//! the accelerometer's natural frequency (sensors at the body origin, as the guide
//! takes it), then simulates the side-gust response and the commanded turn.
//!
//! ```text
//! cargo run --release --example demo3 -- [--out DIR] [--json FILE] [--ax FILE]...
//!     [--t-stop T]
//! ```

use std::path::PathBuf;

use ae::demos::data_dir;
use ae::demos::demo1::{prepare_folders, StagedFiles};
use ae::demos::demo2::{margins_text, run_scenarios, RunReport};
use ae::demos::demo3::{self, GUIDE_EIGENVALUES, SOURCES};
use ae::runtime::io::read_ax;
use ae::runtime::linear::{log_frequencies, Margins, Mode};
use ae::runtime::output::{plot_bode, plot_root_locus, write_json};
use ae::runtime::{Method, SimOptions};
use clap::Parser;

#[derive(Parser)]
#[command(about = "Demo 3: sensor and actuator/surface dynamics in demo 2's loops")]
struct Args {
    /// Folder for the CSVs and the plots.
    #[arg(long, default_value = "out/demo3")]
    out: PathBuf,
    /// Also write eigenvalues with sources, margins, the locus and statistics as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
    /// EASY5 auxiliary input file applied after the shipped data (repeatable).
    #[arg(long)]
    ax: Vec<PathBuf>,
    /// End of both runs, in seconds.
    #[arg(long, default_value_t = 100.0, allow_negative_numbers = true)]
    t_stop: f64,
}

/// Signals of each run: airframe, measurements, surfaces and actuator moments.
const SIGNALS: [&str; 14] = [
    "air.ld.p",
    "air.ld.r",
    "air.ld.phi",
    "air.ld.bet",
    "air.ld.vd",
    "inst.rc.s(1)",
    "inst.rc.s(3)",
    "inst.ac.s(2)",
    "phint.y",
    "pilot.phic.y",
    "csa.d",
    "csr.d",
    "hya.m",
    "hyr.m",
];

const DISPLAYS: [(&str, &str, &[&str]); 5] = [
    (
        "Roll rate: actual P LD, measured S(1) RC",
        "rad/s",
        &["air.ld.p", "inst.rc.s(1)"],
    ),
    (
        "Roll angle: actual PHI LD, integrated, commanded",
        "rad",
        &["air.ld.phi", "phint.y", "pilot.phic.y"],
    ),
    (
        "Yaw rate and lateral acceleration: R LD, S(3) RC, VD LD, S(2) AC",
        "rad/s, m/s^2",
        &["air.ld.r", "inst.rc.s(3)", "air.ld.vd", "inst.ac.s(2)"],
    ),
    (
        "Surfaces: D CSA (aileron), D CSR (rudder)",
        "rad",
        &["csa.d", "csr.d"],
    ),
    ("Actuator moments: M HYA, M HYR", "N m", &["hya.m", "hyr.m"]),
];

#[derive(serde::Serialize)]
struct Eigenvalue {
    real: f64,
    imag: f64,
    source: &'static str,
}

#[derive(serde::Serialize)]
struct LoopReport {
    opened_at: String,
    margins: Margins,
}

#[derive(serde::Serialize)]
struct Report {
    eigenvalues: Vec<Eigenvalue>,
    /// Per part of the model, its states with dynamics of their own (the guide's count).
    source_counts: Vec<(&'static str, usize)>,
    yaw_loop: LoopReport,
    roll_loop: LoopReport,
    /// `inst.ac.ome` and `inst.rc.ome`: for each, the modes at each value.
    locus_parameters: Vec<String>,
    locus_values: Vec<f64>,
    locus_modes: Vec<Vec<Vec<Mode>>>,
    runs: Vec<RunReport>,
}

fn main() {
    if let Err(e) = run(Args::parse()) {
        eprintln!("demo3: {e}");
        std::process::exit(1);
    }
}

fn run(args: Args) -> Result<(), Box<dyn std::error::Error>> {
    ae::demos::check_t_stop(args.t_stop)?;
    let files = [
        "demo3_gust.csv",
        "demo3_turn.csv",
        "demo3_gust.svg",
        "demo3_turn.svg",
        "demo3_open_loops.svg",
        "demo3_root_locus_ome_ac.svg",
        "demo3_root_locus_ome_rc.svg",
    ];
    prepare_folders(&args.out, args.json.as_deref(), &files)?;
    let mut model = demo3::build(&data_dir())?;
    for path in &args.ax {
        model.apply_aux(&read_ax(path)?)?;
    }
    let tau = model.parameter("t05", "c")?[0];
    let x0 = model.initial_state().to_vec();

    // The 19 eigenvalues of the sampled closed loop, with their sources.
    let closed = model.linearize_sampled(0.0, &x0, &[], &[])?;
    let sources = demo3::eigenvalue_sources(&closed)?;
    println!(
        "CLOSED LOOP, sampled every {tau} s: {} eigenvalues (s = ln(z) / TAU; deadbeat \
         sampler states left out)",
        sources.len()
    );
    println!(
        "  {:>3}  {:>12}  {:>12}   {:<22}",
        "", "REAL", "IMAGINARY", "DOMINANT PART"
    );
    let mut ordered = sources.clone();
    ordered.sort_by(|a, b| {
        (b.0.re, a.0.im)
            .partial_cmp(&(a.0.re, b.0.im))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    for (k, (l, source)) in ordered.iter().enumerate() {
        println!("  {:>3}  {:>12.6}  {:>12.6}   {source}", k + 1, l.re, l.im);
    }
    let counts = demo3::source_counts(&closed);
    println!("  sources, states with dynamics of their own (ae / guide):");
    for (source, guide) in SOURCES {
        let ours = counts.iter().find(|(s, _)| *s == source).map_or(0, |c| c.1);
        println!("    {source:<22} {ours} / {guide}");
    }
    for (source, n) in counts
        .iter()
        .filter(|(s, _)| !SOURCES.iter().any(|(g, _)| g == s))
    {
        println!("    {source:<22} {n} / 0");
    }
    println!("  the guide's list (pairs once):");
    for (re, im) in GUIDE_EIGENVALUES {
        println!("       {re:>12.6}  {im:>12.6}");
    }

    // Open loops at the actuator commands (held signals behind the digital laws).
    let nyquist = std::f64::consts::PI / tau;
    let omega = log_frequencies(0.01, nyquist, 400);
    let mut responses = Vec::new();
    let mut loops = Vec::new();
    for (label, at) in [("yaw damper", "hyr.dc"), ("roll controller", "hya.dc")] {
        let l = model.open_loop_sampled(0.0, &x0, at)?;
        let (input, output) = (l.input_names[0].clone(), l.output_names[0].clone());
        let margins = l.margins(&input, &output, 0.01, nyquist)?;
        println!("OPEN LOOP, {label}, at {input}: {}", margins_text(&margins));
        let mut response = l.frequency_response(&input, &output, &omega)?;
        response.output = format!("{output} ({label})");
        responses.push(response);
        loops.push(LoopReport {
            opened_at: input,
            margins,
        });
    }

    // Root loci on the sensors' natural frequencies, the sensors at the body origin
    // (the guide's Figure 23 and the RC locus it describes).
    let mut at_origin = model.clone();
    at_origin.set_parameter("inst.ac", "loc", &[0.0, 0.0, 0.0])?;
    let values: Vec<f64> = (1..=40).map(|k| 0.5 * k as f64).collect();
    let mut loci = Vec::new();
    for sensor in ["inst.ac", "inst.rc"] {
        eprintln!("root locus on {sensor}.ome, {} values ...", values.len());
        loci.push(at_origin.root_locus_sampled(sensor, "ome", &values, 0.0, &x0)?);
    }
    let locus_modes: Vec<Vec<Vec<Mode>>> = loci
        .iter()
        .map(|locus| {
            locus
                .eigenvalues
                .iter()
                .map(|set| {
                    set.iter()
                        .filter(|l| l.im >= 0.0)
                        .map(|&l| Mode::from_eigenvalue(l))
                        .collect()
                })
                .collect()
        })
        .collect();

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
        ("Demo 3", "demo3"),
        &args.out,
        &mut staged,
    )?;
    for (scenario, run) in &runs {
        let peak = |name: &str| {
            run.history
                .column(name)
                .unwrap_or_default()
                .iter()
                .fold(0.0f64, |m, v| m.max(v.abs()))
        };
        println!(
            "  {}: peak |M HYA| {:.0} N m, peak |M HYR| {:.0} N m",
            scenario.name(),
            peak("hya.m"),
            peak("hyr.m")
        );
    }
    let runs: Vec<RunReport> = runs.iter().map(|(s, run)| RunReport::of(*s, run)).collect();
    staged.write_plot(&args.out.join("demo3_open_loops.svg"), |to| {
        plot_bode(
            "Demo 3: open loops at the actuator commands",
            &responses,
            to,
        )
    })?;
    for (locus, file) in loci
        .iter()
        .zip(["demo3_root_locus_ome_ac.svg", "demo3_root_locus_ome_rc.svg"])
    {
        let title = format!(
            "Demo 3: root locus on {}, 0.5 to 20 rad/s, sensors at the origin",
            locus.parameter
        );
        staged.write_plot(&args.out.join(file), |to| {
            plot_root_locus(&title, locus, to)
        })?;
    }
    if let Some(path) = &args.json {
        let mut loops = loops.into_iter();
        let (Some(yaw_loop), Some(roll_loop)) = (loops.next(), loops.next()) else {
            return Err("internal: a loop is missing".into());
        };
        let report = Report {
            eigenvalues: sources
                .iter()
                .map(|&(l, source)| Eigenvalue {
                    real: l.re,
                    imag: l.im,
                    source,
                })
                .collect(),
            source_counts: counts,
            yaw_loop,
            roll_loop,
            locus_parameters: loci.iter().map(|l| l.parameter.clone()).collect(),
            locus_values: values.clone(),
            locus_modes,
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
