//! Demo 4 of the EASY5 AE guide (its Example 4): altitude hold on demo 1's linear
//! longitudinal airframe, with a rate sensor, sampled measurements integrated to pitch
//! angle and altitude, the guide's gains (KR = -0.84, KP = 0.3, KALT = -0.0005) and a
//! hydraulic actuator driving the elevator, every sampler at T05 = 0.05 s. Prints the
//! sampled closed loop's modes (11 finite ones, the guide's count) and the margins of
//! the loops opened at the elevator command and at the altitude error, then simulates
//! the 1000 m altitude step (the guide's Figures 34 and 35) and demo 1's vertical gust.
//!
//! ```text
//! cargo run --release --example demo4 -- [--out DIR] [--json FILE] [--ax FILE]...
//!     [--t-stop T]
//! ```
//!
//! Writes `demo4_step.csv`, `demo4_gust.csv`, `demo4_step.svg`, `demo4_gust.svg`,
//! `demo4_step_onset.svg` (elevator, load factor and moment over the first 20 s) and
//! `demo4_open_loops.svg` into the output folder; `--json FILE` the report
//! ([`ae::demos::demo4::Report`]: the closed-loop eigenvalues, the loops' crossings,
//! each run's figures such as `step.final_altitude_m`). `--ax` files (EASY5 auxiliary
//! input, repeatable) apply after the shipped data, in order: `ACMD = -500` halves
//! the step, `C2HDOT = 235.92` feeds the kinematic altitude rate `U0 theta - W` to
//! the loop instead of the guide's `-W` (see `src/demos/demo4.rs`: then no sign of
//! KALT is stable).

use std::path::PathBuf;

use ae::demos::demo4::{self, Options};
use clap::Parser;

#[derive(Parser)]
#[command(about = "Demo 4: altitude hold on the linear longitudinal airframe")]
struct Args {
    /// Folder for the CSVs and the plots.
    #[arg(long, default_value = "out/demo4")]
    out: PathBuf,
    /// Also write the eigenvalues, the loops' margins and both runs' figures as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
    /// EASY5 auxiliary input file applied after the shipped data (repeatable).
    #[arg(long)]
    ax: Vec<PathBuf>,
    /// End of both runs, in seconds.
    #[arg(long, default_value_t = demo4::T_STOP, allow_negative_numbers = true)]
    t_stop: f64,
}

fn main() {
    let args = Args::parse();
    let options = Options {
        out: args.out,
        json: args.json,
        ax: args.ax,
        t_stop: args.t_stop,
    };
    let mut progress = |message: &str| eprintln!("demo4: {message}");
    match demo4::run(&options, &mut std::io::stdout(), &mut progress) {
        Ok(_) => {
            println!(
                "wrote {} files into {}",
                demo4::FILES.len(),
                options.out.display()
            );
            if let Some(path) = &options.json {
                println!("wrote {}", path.display());
            }
        }
        Err(e) => {
            eprintln!("demo4: {e}");
            std::process::exit(1);
        }
    }
}
