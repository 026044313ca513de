//! What sampling costs the Gear integrator: demo 1's airframe alone, then with a
//! digital yaw damper (a washout filter on the yaw rate, sampled every 0.05 s, driving
//! the rudder) written with sample states, and the same filter written with switch
//! states clocked by zero crossings (the only way before sample states existed: every
//! sample is then a full restart). Prints steps, steps per sample interval and median
//! wall times of several runs, side by side.
//!
//! `cargo run --release --example bench_sampling [-- --runs N]`
//!
//! Target (issue 5): with sample states, at most 4 Gear steps per sample interval and
//! at most 3x the unsampled run's wall time.

use std::time::Instant;

use ae::component;
use ae::components::{
    Gust, LateralDerivatives, LinearLateral, LinearLongitudinal, LongitudinalDerivatives, Units,
};
use ae::demos::{data_dir, demo1};
use ae::runtime::{Method, Model, Part, SimOptions, Stats};
use clap::Parser;

component! {
    /// Digital yaw damper: the yaw rate sampled every `tau`, washed out by the exact
    /// discretisation of `s / (s + wo)` (a first-order lag `xw` on the sampled rate,
    /// subtracted from it), times the gain `kr`, to the rudder.
    pub struct YawDamper {
        parameters {
            /// Sample interval
            tau: f64 [s] = 0.05,
            /// Gain
            kr: f64 [s] = 0.5,
            /// Washout break frequency
            wo: f64 [rad/s] = 0.5,
        }
        inputs {
            /// Yaw rate
            r: f64 [rad/s] = 0.0,
        }
        samples(tau) {
            /// Sampled yaw rate
            rk: f64 [rad/s] = 0.0,
            /// Washout lag state
            xw: f64 [rad/s] = 0.0,
        }
        outputs {
            /// Rudder
            dr: f64 [rad],
        }
        equations {
            let decay = exp(-wo * tau);
            update(rk) = r;
            update(xw) = decay * xw + (1.0 - decay) * r;
            dr = kr * (rk - xw);
        }
    }
}

component! {
    /// The same yaw damper with its samples as switch states, clocked by a zero
    /// crossing of `t - next`.
    pub struct SwitchedYawDamper {
        parameters {
            /// Sample interval
            tau: f64 [s] = 0.05,
            /// Gain
            kr: f64 [s] = 0.5,
            /// Washout break frequency
            wo: f64 [rad/s] = 0.5,
        }
        inputs {
            /// Yaw rate
            r: f64 [rad/s] = 0.0,
        }
        switches {
            /// Time of the next sample
            next: f64 [s] = 0.0,
            /// Sampled yaw rate
            rk: f64 [rad/s] = 0.0,
            /// Washout lag state
            xw: f64 [rad/s] = 0.0,
        }
        outputs {
            /// Rudder
            dr: f64 [rad],
        }
        equations {
            let decay = exp(-wo * tau);
            crossing(next) = rising(t - next);
            update(next) = next + tau;
            crossing(rk) = rising(t - next);
            update(rk) = r;
            crossing(xw) = rising(t - next);
            update(xw) = decay * xw + (1.0 - decay) * r;
            dr = kr * (rk - xw);
        }
    }
}

ae::model! {
    /// Demo 1 with the sampled yaw damper on the rudder.
    pub struct Sampled {
        un: Units, lo: LongitudinalDerivatives, la: LateralDerivatives,
        ll: LinearLongitudinal, ld: LinearLateral, gu: Gust, gu11: Gust,
        yd: YawDamper,
    }
    connect { lo => ll; la => ld; gu => ll; gu11 => ld; ld.r => yd.r; yd.dr => ld.dr; }
}

ae::model! {
    /// Demo 1 with the switch-clocked yaw damper on the rudder.
    pub struct Switched {
        un: Units, lo: LongitudinalDerivatives, la: LateralDerivatives,
        ll: LinearLongitudinal, ld: LinearLateral, gu: Gust, gu11: Gust,
        yd: SwitchedYawDamper,
    }
    connect { lo => ll; la => ld; gu => ll; gu11 => ld; ld.r => yd.r; yd.dr => ld.dr; }
}

#[derive(Parser)]
struct Args {
    /// Timed runs per model (the median is printed).
    #[arg(long, default_value_t = 21)]
    runs: usize,
}

fn options() -> SimOptions {
    SimOptions {
        t_stop: 150.0,
        dt_out: 0.1,
        method: Method::Gear,
        rtol: 1e-8,
        atol: 1e-10,
        ..SimOptions::default()
    }
}

/// Median wall time (s) over `runs` runs, the statistics of one, and the final yaw rate.
fn time<C: Part>(model: &mut Model<C>, runs: usize) -> (f64, Stats, f64) {
    let mut walls = Vec::with_capacity(runs);
    let mut last = None;
    for _ in 0..runs {
        let started = Instant::now();
        let run = model.simulate(&options(), &["ld.r"]).expect("run");
        walls.push(started.elapsed().as_secs_f64());
        last = Some(run);
    }
    walls.sort_by(f64::total_cmp);
    let run = last.expect("at least one run");
    let r_final = run.history.rows.last().map_or(f64::NAN, |row| row[0]);
    (walls[walls.len() / 2], run.stats, r_final)
}

fn main() {
    let args = Args::parse();
    let runs = args.runs.max(1);
    let data = data_dir();
    let mut plain = demo1::build(&data).expect("demo 1");
    let mut sampled = Sampled::default().build().expect("sampled model");
    demo1::configure(&mut sampled, &data).expect("demo 1 data");
    let mut switched = Switched::default().build().expect("switched model");
    demo1::configure(&mut switched, &data).expect("demo 1 data");

    let intervals = options().t_stop / 0.05;
    eprintln!("timing {runs} runs of each model (Gear, rtol 1e-8, atol 1e-10, 0-150 s)");
    let (t_plain, s_plain, _) = time(&mut plain, runs);
    let (t_sampled, s_sampled, r_sampled) = time(&mut sampled, runs);
    let (t_switched, s_switched, r_switched) = time(&mut switched, runs);
    println!(
        "{:<38} {:>8} {:>9} {:>10} {:>7} {:>7} {:>10} {:>7}",
        "model", "steps", "rejected", "steps/T05", "jacs", "LUs", "median ms", "ratio"
    );
    let row = |name: &str, wall: f64, stats: &Stats| {
        println!(
            "{:<38} {:>8} {:>9} {:>10.2} {:>7} {:>7} {:>10.3} {:>7.2}",
            name,
            stats.steps,
            stats.rejected_steps,
            stats.steps as f64 / intervals,
            stats.jacobian_evaluations,
            stats.factorizations,
            wall * 1e3,
            wall / t_plain
        );
    };
    row("demo 1 airframe, unsampled", t_plain, &s_plain);
    row("+ yaw damper, sample states", t_sampled, &s_sampled);
    row(
        "+ yaw damper, switch-clocked samples",
        t_switched,
        &s_switched,
    );
    println!(
        "final yaw rate: sample states {r_sampled:.9e}, switch-clocked {r_switched:.9e} rad/s"
    );
}
