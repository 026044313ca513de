//! Frequency response of demo 1's linear 747: pitch rate per elevator and yaw rate per
//! rudder, 0.01 to 10 rad/s, printed at each decade with the transfer function (gain,
//! zeros, poles) and drawn as a Bode plot.
//!
//! `cargo run --release --example bode -- [--out DIR]`

use std::path::PathBuf;

use ae::demos::{data_dir, demo1};
use ae::runtime::linear::log_frequencies;
use ae::runtime::output::plot_bode;
use clap::Parser;

#[derive(Parser)]
#[command(about = "Bode plot of demo 1's linear airframe")]
struct Args {
    /// Folder for bode.svg
    #[arg(long, default_value = "out/bode")]
    out: PathBuf,
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    std::fs::create_dir_all(&args.out)
        .map_err(|e| format!("cannot create {}: {e}", args.out.display()))?;
    let mut model = demo1::build(&data_dir())?;
    let x0 = model.initial_state().to_vec();
    let linear = model.linearize(0.0, &x0, &demo1::INPUTS, &demo1::OUTPUTS)?;
    let omega = log_frequencies(0.01, 10.0, 301);
    let pairs = [("ll.de", "ll.q"), ("ld.dr", "ld.r")];
    let mut responses = Vec::new();
    for (input, output) in pairs {
        let response = linear.frequency_response(input, output, &omega)?;
        let (db, phase) = (response.magnitude_db(), response.phase_deg());
        println!("{output} / {input}:");
        println!("  {:>10}  {:>10}  {:>10}", "rad/s", "dB", "deg");
        for k in (0..omega.len()).step_by(100) {
            println!("  {:>10.3}  {:>10.3}  {:>10.2}", omega[k], db[k], phase[k]);
        }
        let peak = (0..omega.len()).fold(0, |best, k| if db[k] > db[best] { k } else { best });
        println!("  peak {:.3} dB at {:.4} rad/s", db[peak], omega[peak]);
        // The same pair in factored form: the zeros and gain behind the curves.
        println!("{}", linear.transfer_function(input, output)?);
        responses.push(response);
    }
    let path = args.out.join("bode.svg");
    plot_bode("Demo 1: q / de and r / dr", &responses, &path)?;
    println!("wrote {}", path.display());
    Ok(())
}
