//! Benchmark B1 (`shared/benchmarks/B1-fleet.md`): N copies of a 747 airframe as one
//! model, N chosen at run time, integrated 0-100 s by Gear with the exact sparse
//! Jacobian. Prints one line per run and, with `--json FILE`, writes one object per run.
//! Then prints the speed figures at the largest N, measured side by side: the fleet's
//! derivative against the hand-written one, its exact Jacobian against one derivative
//! (copies differentiated two at a time in SIMD lanes, and against one at a time), and
//! the time to build the model (`--no-figures` skips them).
//!
//! `cargo run --release --example b1_fleet -- --n 1,10,100,1000 --rtol 1e-8 --json out/b1.json`
//!
//! Each copy is built from the library's components (`--airframe components`, the
//! default: RB, EA flat, AP, AF, four EN/XF, two GU, `ae::demos::b1_components`, 21
//! states a copy, B1's 19 and the gusts' two) or as one DSL component holding B1's
//! equations (`--airframe dsl`); the final states are reported in B1's order. The speed
//! figures compare both fleets with the hand-written one, the one-component fleet
//! first.

use std::hint::black_box;
use std::time::Instant;

use ae::demos::b1::{self, HandFleet, STATES};
use ae::demos::b1_components::{self, COPY_STATES, SPEC_TO_COPY};
use ae::runtime::{LinearSolver, Model, ModelError, OdeSystem, Part, SimOptions, Simulation};
use clap::Parser;

#[derive(Parser)]
struct Args {
    /// Fleet sizes (comma-separated).
    #[arg(long, value_delimiter = ',', default_values_t = [1, 10, 100])]
    n: Vec<usize>,
    /// Relative (and absolute) tolerances (comma-separated).
    #[arg(long, value_delimiter = ',', default_values_t = [1e-8])]
    rtol: Vec<f64>,
    /// Timed runs per size and tolerance (the median wall time is reported).
    #[arg(long, default_value_t = 3)]
    runs: usize,
    /// Write the runs as a JSON array to this file.
    #[arg(long)]
    json: Option<std::path::PathBuf>,
    /// How each copy is built.
    #[arg(long, value_enum, default_value_t = Airframe::Components)]
    airframe: Airframe,
    /// Threads for Gear's block LU (the copies are factorised and solved side by
    /// side; results bit for bit those of one thread).
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// How Gear solves its Newton systems (auto: dense LU per copy for a fleet).
    #[arg(long, value_enum, default_value_t = Solver::Auto)]
    linear_solver: Solver,
    /// Only the runs: skip the speed figures at the end (for profiles and sittings).
    #[arg(long)]
    no_figures: bool,
}

#[derive(Clone, Copy, PartialEq, clap::ValueEnum)]
enum Solver {
    Auto,
    Dense,
    Sparse,
    Blocks,
}

impl From<Solver> for LinearSolver {
    fn from(solver: Solver) -> LinearSolver {
        match solver {
            Solver::Auto => LinearSolver::Auto,
            Solver::Dense => LinearSolver::Dense,
            Solver::Sparse => LinearSolver::Sparse,
            Solver::Blocks => LinearSolver::Blocks,
        }
    }
}

#[derive(Clone, Copy, PartialEq, clap::ValueEnum)]
enum Airframe {
    /// One DSL component holding B1's equations (19 states a copy)
    Dsl,
    /// RB, EA, AP, AF, four EN/XF and two GU (21 states a copy)
    Components,
    /// The same components, flattened at compile time into one component a copy
    Flat,
    /// Flattened with B1's data fixed when compiled (`fixed`): only the gust starts
    /// stay settable
    Fixed,
}

#[derive(serde::Serialize)]
struct Run {
    n: usize,
    rtol: f64,
    wall_s: f64,
    steps: usize,
    rejected_steps: usize,
    rhs_evaluations: usize,
    jacobian_evaluations: usize,
    lu_factorizations: usize,
    newton_iterations: usize,
    final_copy0: Vec<f64>,
    #[serde(rename = "final_copyN1")]
    final_copy_n1: Vec<f64>,
}

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    values[values.len() / 2]
}

/// Median seconds of one call of `f`, over `repeats` timed batches of `batch` calls.
fn time_call(batch: usize, repeats: usize, mut f: impl FnMut()) -> f64 {
    let samples = (0..repeats)
        .map(|_| {
            let started = Instant::now();
            for _ in 0..batch {
                f();
            }
            started.elapsed().as_secs_f64() / batch as f64
        })
        .collect();
    median(samples)
}

/// Median seconds of one call of each of `CALLS` calls timed side by side: `repeats`
/// rounds, each a timed batch of `batch` calls of `run(0)`, then of `run(1)`, and so
/// on, so that every figure (and every ratio of two) sees the same machine.
fn side_by_side<const CALLS: usize>(
    batch: usize,
    repeats: usize,
    mut run: impl FnMut(usize),
) -> [f64; CALLS] {
    let mut times: [Vec<f64>; CALLS] = std::array::from_fn(|_| Vec::new());
    for _ in 0..repeats {
        for (call, samples) in times.iter_mut().enumerate() {
            samples.push(time_call(batch, 1, || run(call)));
        }
    }
    times.map(median)
}

/// `runs` timed simulations of the fleet `build` makes; the median wall time and the
/// last run.
fn simulate<C: Part>(
    build: impl Fn() -> Result<Model<C>, ModelError>,
    options: &SimOptions,
    runs: usize,
) -> Result<(f64, Simulation), Box<dyn std::error::Error>> {
    let mut walls = Vec::new();
    let mut last = None;
    for _ in 0..runs.max(1) {
        let mut model = build()?;
        let started = Instant::now();
        let run = model.simulate(options, &[])?;
        walls.push(started.elapsed().as_secs_f64());
        last = Some(run);
    }
    Ok((median(walls), last.ok_or("no run")?))
}

fn run_one(n: usize, rtol: f64, args: &Args) -> Result<Run, Box<dyn std::error::Error>> {
    let (runs, airframe) = (args.runs, args.airframe);
    let options = SimOptions {
        t_stop: 100.0,
        dt_out: 100.0,
        rtol,
        atol: rtol,
        linear_solver: args.linear_solver.into(),
        threads: args.threads,
        ..SimOptions::default()
    };
    // Where B1's 19 states of a copy lie: a stride and their places in a copy.
    let (wall_s, run, stride, places) = match airframe {
        Airframe::Dsl => {
            let (wall, run) = simulate(|| b1::fleet(n), &options, runs)?;
            (wall, run, STATES, (0..STATES).collect::<Vec<_>>())
        }
        Airframe::Components => {
            let (wall, run) = simulate(|| b1_components::fleet(n), &options, runs)?;
            (wall, run, COPY_STATES, SPEC_TO_COPY.to_vec())
        }
        Airframe::Flat => {
            let (wall, run) = simulate(|| b1_components::flat_fleet(n), &options, runs)?;
            (wall, run, COPY_STATES, SPEC_TO_COPY.to_vec())
        }
        Airframe::Fixed => {
            let (wall, run) = simulate(|| b1_components::fixed_fleet(n), &options, runs)?;
            (wall, run, COPY_STATES, SPEC_TO_COPY.to_vec())
        }
    };
    let copy =
        |x: &[f64], i: usize| -> Vec<f64> { places.iter().map(|&c| x[i * stride + c]).collect() };
    let stats = run.stats;
    let x = &run.final_state;
    Ok(Run {
        n,
        rtol,
        wall_s,
        steps: stats.steps,
        rejected_steps: stats.rejected_steps,
        rhs_evaluations: stats.rhs_evaluations,
        jacobian_evaluations: stats.jacobian_evaluations,
        lu_factorizations: stats.factorizations,
        newton_iterations: stats.newton_iterations,
        final_copy0: copy(x, 0),
        final_copy_n1: copy(x, n - 1),
    })
}

/// A state off the trim: every state of `x0` (copies of `stride` states) perturbed
/// differently.
fn off_trim(x0: &[f64], stride: usize) -> Vec<f64> {
    x0.iter()
        .enumerate()
        .map(|(i, v)| v + 1e-3 * (1.0 + (i % stride) as f64) * (0.3 * i as f64).sin())
        .collect()
}

/// The median seconds of five model builds by `build`.
fn median_build<C: Part>(
    build: impl Fn() -> Result<Model<C>, ModelError>,
) -> Result<f64, ModelError> {
    let walls = (0..5)
        .map(|_| {
            let started = Instant::now();
            let model = build();
            let wall = started.elapsed().as_secs_f64();
            black_box(model).map(|_| wall)
        })
        .collect::<Result<Vec<f64>, _>>()?;
    Ok(median(walls))
}

/// The speed figures at fleet size `n`, at a state inside the gusts.
fn figures(n: usize) -> Result<(), Box<dyn std::error::Error>> {
    let build = median_build(|| b1::fleet(n))?;
    let mut model = b1::fleet(n)?;
    let hand = HandFleet { n };
    let x = off_trim(model.initial_state(), STATES);
    let t = 3.0;
    let mut dx = vec![0.0; x.len()];
    let mut dx_hand = vec![0.0; x.len()];
    model.rhs(t, &x, &mut dx);
    hand.rhs(t, &x, &mut dx_hand);
    let agreement = dx
        .iter()
        .zip(&dx_hand)
        .map(|(a, b)| (a - b).abs() / a.abs().max(1.0))
        .fold(0.0, f64::max);
    let repeats = 31;
    let batch = (20_000 / n).max(5);
    let pattern = model.jacobian_pattern().ok_or("no pattern")?;
    let mut values = vec![0.0; pattern.row_idx.len()];
    let mut hand_values = vec![0.0; values.len()];
    // The same Jacobian with every copy differentiated alone, not two at a time in
    // SIMD lanes (bit for bit the same values).
    let mut alone = b1::fleet(n)?;
    alone.set_paired_jacobians(false);
    let mut alone_values = vec![0.0; values.len()];
    let [rhs, hand_rhs, jacobian, hand_jacobian, alone] =
        side_by_side(batch, repeats, |call| match call {
            0 => model.rhs(t, black_box(&x), &mut dx),
            1 => hand.rhs(t, black_box(&x), &mut dx_hand),
            2 => model.jacobian_values(t, black_box(&x), &mut values),
            3 => hand.jacobian_values(t, black_box(&x), &pattern, &mut hand_values),
            _ => alone.jacobian_values(t, black_box(&x), &mut alone_values),
        });
    if values != alone_values {
        return Err("the paired Jacobian differs from one copy at a time".into());
    }
    println!(
        "speed at N = {n} ({} states), medians of {repeats} batches:",
        n * STATES
    );
    println!("  fleet derivative     {:>10.1} us", rhs * 1e6);
    println!(
        "  hand-written         {:>10.1} us   fleet / hand = {:.2}  (agree to {agreement:.1e})",
        hand_rhs * 1e6,
        rhs / hand_rhs
    );
    println!(
        "  exact Jacobian       {:>10.1} us   Jacobian / derivative = {:.2}  ({} entries)",
        jacobian * 1e6,
        jacobian / rhs,
        values.len()
    );
    println!(
        "  one copy at a time   {:>10.1} us   paired / alone = {:.2}",
        alone * 1e6,
        jacobian / alone,
    );
    println!(
        "  hand-written         {:>10.1} us   fleet / hand = {:.2}, hand Jacobian / hand derivative = {:.2}",
        hand_jacobian * 1e6,
        jacobian / hand_jacobian,
        hand_jacobian / hand_rhs
    );
    println!("  model build          {:>10.2} ms", build * 1e3);
    let title = format!("built from components ({} states):", n * COPY_STATES);
    components_figures(&title, || b1_components::fleet(n), &hand, t, batch, repeats)?;
    let title = "the same components flattened (`#[flatten]`, one component a copy):";
    components_figures(
        title,
        || b1_components::flat_fleet(n),
        &hand,
        t,
        batch,
        repeats,
    )?;
    let title = "flattened with B1's data fixed when compiled (`fixed`):";
    components_figures(
        title,
        || b1_components::fixed_fleet(n),
        &hand,
        t,
        batch,
        repeats,
    )
}

/// The same figures for a fleet built from components (`--airframe components`, or
/// flattened, `flat`, or flattened with its data fixed, `fixed`), beside the
/// hand-written fleet of the same airframe.
fn components_figures<C: Part>(
    title: &str,
    fleet: impl Fn() -> Result<Model<C>, ModelError>,
    hand: &HandFleet,
    t: f64,
    batch: usize,
    repeats: usize,
) -> Result<(), Box<dyn std::error::Error>> {
    let n = hand.n;
    let build = median_build(&fleet)?;
    let mut model = fleet()?;
    let x = off_trim(model.initial_state(), COPY_STATES);
    let x_hand: Vec<f64> = (0..n)
        .flat_map(|i| SPEC_TO_COPY.iter().map(move |&c| i * COPY_STATES + c))
        .map(|c| x[c])
        .collect();
    let mut dx = vec![0.0; x.len()];
    let mut dx_hand = vec![0.0; x_hand.len()];
    let pattern = model.jacobian_pattern().ok_or("no pattern")?;
    let mut values = vec![0.0; pattern.row_idx.len()];
    let [rhs, hand_rhs, jacobian] = side_by_side(batch, repeats, |call| match call {
        0 => model.rhs(t, black_box(&x), &mut dx),
        1 => hand.rhs(t, black_box(&x_hand), &mut dx_hand),
        _ => model.jacobian_values(t, black_box(&x), &mut values),
    });
    println!("{title}");
    println!(
        "  fleet derivative     {:>10.1} us   fleet / hand = {:.2}  (hand-written {:.1} us beside it)",
        rhs * 1e6,
        rhs / hand_rhs,
        hand_rhs * 1e6
    );
    println!(
        "  exact Jacobian       {:>10.1} us   Jacobian / derivative = {:.2}  ({} entries)",
        jacobian * 1e6,
        jacobian / rhs,
        values.len()
    );
    println!("  model build          {:>10.2} ms", build * 1e3);
    Ok(())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    if args.n.contains(&0) {
        return Err("--n: a fleet has at least one copy".into());
    }
    let mut runs = Vec::new();
    println!(
        "{:>6} {:>8} {:>10} {:>7} {:>9} {:>7} {:>7} {:>9}",
        "N", "rtol", "wall s", "steps", "rhs", "jacs", "LUs", "newton"
    );
    for &n in &args.n {
        for &rtol in &args.rtol {
            eprintln!("running N = {n}, rtol = {rtol:e} ({} runs) ...", args.runs);
            let run = run_one(n, rtol, &args)?;
            println!(
                "{:>6} {:>8.0e} {:>10.4} {:>7} {:>9} {:>7} {:>7} {:>9}",
                run.n,
                run.rtol,
                run.wall_s,
                run.steps,
                run.rhs_evaluations,
                run.jacobian_evaluations,
                run.lu_factorizations,
                run.newton_iterations
            );
            runs.push(run);
        }
    }
    if let Some(path) = &args.json {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)?;
        }
        std::fs::write(path, serde_json::to_string_pretty(&runs)?)?;
        println!("wrote {}", path.display());
    }
    if args.no_figures {
        return Ok(());
    }
    let largest = args.n.iter().copied().max().unwrap_or(1);
    eprintln!("measuring the speed figures at N = {largest} ...");
    figures(largest)
}
