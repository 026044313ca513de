//! Dense against sparse LU in the Gear (BDF) integrator, on a stiff problem whose
//! Jacobian is sparse: heat conduction by central differences (tridiagonal), with
//! its exact solution. Prints median wall times of several runs, side by side.
//!
//! `cargo run --release --example bench_linear_solver`

use std::time::Instant;

use ae::runtime::solve::problems::Diffusion;
use ae::runtime::{simulate, LinearSolver, Method, SimOptions, Stats};

fn run(n: usize, solver: LinearSolver) -> (f64, Stats, f64) {
    let mut sys = Diffusion { n };
    let x0 = sys.initial();
    let options = SimOptions {
        t_stop: 0.05,
        dt_out: 0.05,
        rtol: 1e-6,
        atol: 1e-8,
        method: Method::Gear,
        linear_solver: solver,
        ..SimOptions::default()
    };
    let started = Instant::now();
    let run = simulate(&mut sys, &x0, &options, |_, _, _| {}).expect("diffusion run");
    let wall = started.elapsed().as_secs_f64();
    let exact = sys.exact(options.t_stop);
    let peak = exact.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let error = run
        .final_state
        .iter()
        .zip(&exact)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
        / peak;
    (wall, run.stats, error)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    println!(
        "{:>6} {:>7} {:>12} {:>7} {:>9} {:>9} {:>10}",
        "n", "solver", "median (s)", "steps", "Jacobians", "LU", "error"
    );
    let mut medians = Vec::new();
    for n in [10, 30, 100, 300, 1000, 3000, 10000] {
        for solver in [LinearSolver::Dense, LinearSolver::Sparse] {
            if solver == LinearSolver::Dense && n > 1000 {
                continue; // O(n^3) per factorisation: minutes
            }
            let repeats = if n >= 1000 { 3 } else { 7 };
            eprintln!("n = {n}, {solver:?}: {repeats} runs ...");
            let runs: Vec<(f64, Stats, f64)> = (0..repeats).map(|_| run(n, solver)).collect();
            let wall = median(runs.iter().map(|r| r.0).collect());
            let (_, stats, error) = runs[0];
            println!(
                "{n:>6} {:>7} {wall:>12.5} {:>7} {:>9} {:>9} {error:>10.2e}",
                format!("{solver:?}"),
                stats.steps,
                stats.jacobian_evaluations,
                stats.factorizations
            );
            medians.push((n, solver, wall));
        }
    }
    println!();
    for &(n, _, dense) in medians.iter().filter(|m| m.1 == LinearSolver::Dense) {
        if let Some(&(_, _, sparse)) = medians
            .iter()
            .find(|m| m.0 == n && m.1 == LinearSolver::Sparse)
        {
            println!("n = {n:>5}: dense / sparse = {:.1}", dense / sparse);
        }
    }
}
