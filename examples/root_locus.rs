//! Root locus of demo 1's linear 747 on one scalar parameter, swept from `--from` to
//! `--to` times its value (default: LL's pitch inertia IYY, half to double), printed at
//! both ends and drawn in the complex plane.
//!
//! `cargo run --release --example root_locus -- [--instance ll --parameter iyy --from 0.5 --to 2 --points 40 --out DIR]`

use std::path::PathBuf;

use ae::demos::{data_dir, demo1};
use ae::runtime::output::plot_root_locus;
use clap::Parser;

#[derive(Parser)]
#[command(about = "Root locus of demo 1's linear airframe on one parameter")]
struct Args {
    #[arg(long, default_value = "ll")]
    instance: String,
    #[arg(long, default_value = "iyy")]
    parameter: String,
    /// First value, as a multiple of the parameter's value
    #[arg(long, default_value_t = 0.5)]
    from: f64,
    /// Last value, as a multiple of the parameter's value
    #[arg(long, default_value_t = 2.0)]
    to: f64,
    #[arg(long, default_value_t = 40)]
    points: usize,
    /// Folder for root_locus.svg
    #[arg(long, default_value = "out/root_locus")]
    out: PathBuf,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    if args.points < 2 || !(args.from.is_finite() && args.to.is_finite()) {
        return Err("--points must be at least 2 and --from, --to finite".into());
    }
    std::fs::create_dir_all(&args.out)
        .map_err(|e| format!("cannot create {}: {e}", args.out.display()))?;
    let mut model = demo1::build(&data_dir())?;
    let nominal = match model.parameter(&args.instance, &args.parameter)?[..] {
        [value] => value,
        _ => return Err(format!("{}.{} is not a scalar", args.instance, args.parameter).into()),
    };
    let values: Vec<f64> = (0..args.points)
        .map(|k| {
            let f = k as f64 / (args.points - 1) as f64;
            nominal * (args.from + f * (args.to - args.from))
        })
        .collect();
    let x0 = model.initial_state().to_vec();
    let locus = model.root_locus(&args.instance, &args.parameter, &values, 0.0, &x0)?;
    for k in [0, values.len() - 1] {
        println!("{} = {}:", locus.parameter, values[k]);
        for l in &locus.eigenvalues[k] {
            println!("  {:>12.6} {:+.6}i", l.re, l.im);
        }
    }
    let path = args.out.join("root_locus.svg");
    let title = format!("Demo 1: root locus on {}", locus.parameter);
    plot_root_locus(&title, &locus, &path)?;
    println!("wrote {}", path.display());
    Ok(())
}
