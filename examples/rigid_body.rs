//! RB and EA alone, no aerodynamics: a test bed for the rigid body and the Earth.
//! Every RB and EA parameter and initial value can be set from `.ax` files; the
//! outputs of both are written on the time grid as JSON.
//!
//! ```text
//! cargo run --release --example rigid_body -- [--ax FILE]... [--t-stop T] [--dt D]
//!     [--rtol R] [--atol A] [--json FILE]
//! ```
//!
//! The instances are `rb` (RB) and `ea` (EA), so an `.ax` file names their items in
//! EASY5's spelling: `EULRB = 6`, `EUIRB(2) = 0.1`, `MASRB = 1000`, `IXXRB = 500`,
//! `FBRB(1) = 100` (an unconnected input is set like a parameter), `MODEEA = 2`,
//! `ALIEA = 10000`, and initial values of states, `QUATRB`, `OMEGARB(1) = 0.5`,
//! `VCGRB(1) = 200`, `POSEA`. Files are applied in order, later values winning.
//!
//! The JSON is `{"t": [..], "NAME": [[..], ..], ..}`: one entry per output of RB and EA
//! under its EASY5 name (`PQR RB`, `Q RB`, `EA RB`, `TNB RB`, `ALT EA`, `G EA`), each a
//! list of rows, one per time, a matrix output's row holding its elements row by row.
//! EA's states `POS EA` are written too (the data sheet's output POS is a state here).

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

use ae::components::{Earth, RigidBody};
use ae::runtime::io::read_ax;
use ae::runtime::output::write_json;
use ae::runtime::{Component, Method, SimOptions};
use clap::Parser;

ae::model! {
    /// RB and EA: the rigid body flies in EA's gravity, EA follows it.
    pub struct RigidBodyTest { rb: RigidBody, ea: Earth }
    connect {
        rb => ea;   // vel
        ea => rb;   // g
    }
}

#[derive(Parser)]
#[command(about = "RB and EA alone: outputs of both on a time grid, as JSON")]
struct Args {
    /// An EASY5 auxiliary input file (repeatable, applied in order).
    #[arg(long)]
    ax: Vec<PathBuf>,
    /// End of the run, s.
    #[arg(long, default_value_t = 10.0)]
    t_stop: f64,
    /// Output interval, s.
    #[arg(long, default_value_t = 0.1)]
    dt: f64,
    /// Relative tolerance (Gear).
    #[arg(long, default_value_t = 1e-10)]
    rtol: f64,
    /// Absolute tolerance (Gear).
    #[arg(long, default_value_t = 1e-12)]
    atol: f64,
    /// Where to write the outputs.
    #[arg(long)]
    json: Option<PathBuf>,
}

fn main() {
    if let Err(e) = run(Args::parse()) {
        eprintln!("rigid_body: {e}");
        std::process::exit(1);
    }
}

/// `(instance, port, rows x cols)` of every recorded signal: the outputs of RB and
/// EA, and EA's position states.
fn signals() -> Vec<(&'static str, &'static str, usize)> {
    let rb = RigidBody::META
        .outputs
        .iter()
        .map(|p| ("rb", p.name, p.rows * p.cols));
    let ea = Earth::META
        .outputs
        .iter()
        .map(|p| ("ea", p.name, p.rows * p.cols));
    let pos = Earth::META
        .states
        .iter()
        .map(|p| ("ea", p.name, p.rows * p.cols));
    rb.chain(ea).chain(pos).collect()
}

fn run(args: Args) -> Result<(), Box<dyn std::error::Error>> {
    ae::demos::check_t_stop(args.t_stop)?;
    if !(args.dt > 0.0 && args.dt <= args.t_stop) {
        return Err(format!("--dt {} must be positive and at most --t-stop", args.dt).into());
    }
    let mut model = RigidBodyTest::default().build()?;
    for path in &args.ax {
        model.apply_aux(&read_ax(path)?)?;
    }
    let signals = signals();
    let names: Vec<String> = signals.iter().map(|(i, p, _)| format!("{i}.{p}")).collect();
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let options = SimOptions {
        t_stop: args.t_stop,
        dt_out: args.dt,
        method: Method::Gear,
        rtol: args.rtol,
        atol: args.atol,
        ..SimOptions::default()
    };
    eprintln!(
        "simulating 0-{} s (Gear, rtol {:e}) ...",
        args.t_stop, args.rtol
    );
    let started = Instant::now();
    let run = model.simulate(&options, &names)?;
    let s = run.stats;
    println!(
        "RB + EA, 0-{} s: {:.3} s wall, {} steps, {} derivative evaluations, {} Jacobians",
        args.t_stop,
        started.elapsed().as_secs_f64(),
        s.steps,
        s.rhs_evaluations,
        s.jacobian_evaluations
    );

    // Columns of the history, signal by signal, in the order recorded.
    let mut json: BTreeMap<String, serde_json::Value> = BTreeMap::new();
    json.insert("t".into(), serde_json::json!(run.history.time));
    let mut column = 0;
    for (instance, port, width) in &signals {
        let rows: Vec<&[f64]> = run
            .history
            .rows
            .iter()
            .map(|r| &r[column..column + width])
            .collect();
        json.insert(
            format!("{} {}", port.to_uppercase(), instance.to_uppercase()),
            serde_json::json!(rows),
        );
        column += width;
    }
    if let Some(last) = run.history.rows.last() {
        let find = |name: &str| names.iter().position(|n| *n == name);
        let start = |name: &str| -> usize {
            let k = find(name).unwrap_or(0);
            signals[..k].iter().map(|s| s.2).sum()
        };
        let (ea, alt, pqr) = (start("rb.ea"), start("ea.alt"), start("rb.pqr"));
        println!(
            "at {} s: EA RB = ({:.6}, {:.6}, {:.6}) rad, PQR RB = ({:.6}, {:.6}, {:.6}) rad/s, ALT EA = {:.3}",
            args.t_stop, last[ea], last[ea + 1], last[ea + 2], last[pqr], last[pqr + 1], last[pqr + 2], last[alt]
        );
    }
    if let Some(path) = &args.json {
        write_json(&json, path)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
