//! The HY data sheet's actuator/control-surface test model: HY driving CS (S = 10 m^2,
//! IHH = 75 kg m^2, CPS = 0.5 m, CDS = 1) at QBR = 8474 Pa, UVW = (236, 0, 0) m/s,
//! with the tuned gains KH = 80,000, KP = 1.3, KR = 0.045, KI = 15, given a 0.1 rad
//! step command at t = 0: first with the moment unlimited (the data sheet's Figure
//! 75), then with the moment limit MMX = 6,000 N m (its Figure 76). Prints the steady
//! moments, the peak moment of the limit case and how long it stayed on the limit;
//! writes `hy_test.csv` and `hy_test_displays.svg` (D, DD, M, MAE, both cases) into the
//! output folder.
//!
//! ```text
//! cargo run --release --example hy_test -- [--json FILE] [--out DIR] [--t-stop T]
//! ```
//!
//! The data sheet's "steady state moment required is about -4200 N m" is the hinge
//! moment: at the steady deflection the aerodynamic hinge moment `MAE CS` is
//! `-QBR S CDS CPS sin 0.1 = -4230 N m` (restoring) and the actuator holds it with
//! `M HY = +4230 N m`. `--json FILE` writes exactly `{"steady_moment_Nm": MAE,
//! "limit_case_peak_moment_Nm": peak |M HY| with the limit, "t": [output times],
//! "signals": {"cs.d": [..], ..., "limited.cs.d": [..], ...}}`: the unlimited case's
//! signals under their model names (`cs.d`, `cs.dd`, `cs.mae`, `hy.m`, `hy.mcmd` the
//! moment before the limit, `hy.lim` the limit indicator, `hy.ine`), the limit case's
//! with the prefix `limited.`. The output folders are checked before the runs, and
//! the files are written only once all of them can be.

use std::path::PathBuf;

use ae::demos::hy_test::{self, Case, LIMIT_MMX, STEP};
use clap::Parser;

#[derive(Parser)]
#[command(about = "HY/CS test model: a 0.1 rad step, unlimited and with MMX = 6000 N m")]
struct Args {
    /// Folder for the CSV and the plots.
    #[arg(long, default_value = "out/hy_test")]
    out: PathBuf,
    /// Also write the steady and peak moments and every signal of both cases as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Length of each run, s.
    #[arg(long, default_value_t = hy_test::T_STOP, allow_negative_numbers = true)]
    t_stop: f64,
}

fn main() {
    if let Err(e) = run(Args::parse()) {
        eprintln!("hy_test: {e}");
        std::process::exit(1);
    }
}

fn describe(case: &Case) -> String {
    format!(
        "final D CS {:.9} rad, hinge moment MAE CS {:.3} N m, actuator moment M HY {:.3} N m, \
         peak |M HY| {:.3} N m",
        case.final_deflection, case.hinge_moment, case.actuator_moment, case.peak_moment
    )
}

fn run(args: Args) -> Result<(), Box<dyn std::error::Error>> {
    let mut progress = |message: &str| eprintln!("hy_test: {message}");
    let (summary, paths) =
        hy_test::run(args.t_stop, &args.out, args.json.as_deref(), &mut progress)?;
    let (step, limited) = (&summary.step, &summary.limited);
    println!("UNLIMITED {STEP} rad step: {}", describe(step));
    println!(
        "  steady moment {:.3} N m: the hinge moment MAE CS (restoring; the data sheet's \
         \"about -4200 N m\"); the actuator holds it with M HY = {:.3} N m",
        summary.steady_moment, step.actuator_moment
    );
    println!("LIMIT CASE, MMX = {LIMIT_MMX} N m: {}", describe(limited));
    for (entered, left) in &limited.limit_intervals {
        match left {
            Some(left) => println!("  on the limit from t = {entered:.6} s to {left:.6} s"),
            None => println!("  on the limit from t = {entered:.6} s to the end of the run"),
        }
    }
    println!(
        "  peak |M HY| {:.3} N m, {:.6} s on the limit in all",
        summary.limit_case_peak_moment, limited.time_on_limit
    );
    for (name, case) in [("unlimited", step), ("limit case", limited)] {
        // Integral action brings D to the command; a short run may not get there.
        if (case.final_deflection - STEP).abs() > 1e-6 {
            eprintln!(
                "hy_test: warning: the {name} run has not settled by t = {} s (D CS = {:.6} \
                 rad, the command {STEP} rad): raise --t-stop",
                args.t_stop, case.final_deflection
            );
        }
    }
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
