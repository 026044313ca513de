//! A zero-order hold written with switch states: a clock `next` and the held value,
//! both changing when `t - next` reaches zero. Sample states (`samples(tau)`, see
//! `hybrid.rs`) are the direct way; this checks that switch-clocked sampling, as a
//! user may still write it, stays exact.

use ae::component;
use ae::runtime::{Method, SimOptions};

component! {
    /// Zero-order hold of its input, sampled every `tau` seconds from t = 0.
    pub struct Sampler {
        parameters {
            /// Sampling interval
            tau: f64 [s] = 0.05,
        }
        inputs {
            /// Signal to sample
            u: f64 [-] = 0.0,
        }
        switches {
            /// Time of the next sample
            next: f64 [s] = 0.0,
            /// The held sample
            held: f64 [-] = 0.0,
        }
        outputs {
            /// Held value
            y: f64 [-],
        }
        equations {
            crossing(next) = rising(t - next);
            update(next) = next + tau;
            crossing(held) = rising(t - next);
            update(held) = u;
            y = held;
        }
    }
}

component! {
    /// x = sin(t), as a state: x' = w, w' = -x.
    pub struct Sine {
        states {
            /// sin(t)
            x: f64 [-] = 0.0,
            /// cos(t)
            w: f64 [-] = 1.0,
        }
        outputs {
            /// sin(t)
            u: f64 [-],
        }
        equations {
            der(x) = w;
            der(w) = -x;
            u = x;
        }
    }
}

ae::model! {
    struct Sampled { sine: Sine, hold: Sampler }
    connect { sine => hold; }
}

#[test]
fn a_zero_order_hold_holds_the_sample_taken_at_each_tau() {
    let mut model = Sampled::default().build().unwrap();
    let options = SimOptions {
        t_stop: 1.0,
        dt_out: 0.01,
        rtol: 1e-10,
        atol: 1e-12,
        method: Method::Gear,
        ..SimOptions::default()
    };
    let run = model.simulate(&options, &["hold.y"]).unwrap();
    let tau = 0.05;
    for (t, row) in run.history.time.iter().zip(&run.history.rows) {
        // The sample in force at t was taken at the last multiple of tau (analytic:
        // sin of that time); output times that are themselves sample times may see
        // either side of the jump, so they are skipped.
        let k = (t / tau + 1e-9).floor();
        if (t / tau - k).abs() < 1e-6 {
            continue;
        }
        assert!(
            (row[0] - (k * tau).sin()).abs() < 1e-8,
            "t = {t}: held {} vs sin({})",
            row[0],
            k * tau
        );
    }
    // The ticks: at the start instant t = 0, then 0.05 .. 0.95, each located at its
    // multiple of tau. (The clock accumulates `next + tau`, so its twentieth tick
    // falls a rounding error after t_stop = 1; sample states count their ticks.)
    let ticks: Vec<f64> = run
        .events
        .iter()
        .filter(|e| e.index == 0)
        .map(|e| e.t)
        .collect();
    assert_eq!(ticks.len(), 20, "{ticks:?}");
    for (k, t) in ticks.iter().enumerate() {
        assert!((t - k as f64 * tau).abs() < 1e-10, "tick {k} at {t}");
    }
}
