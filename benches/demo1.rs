//! Demo 1's flattened model: time of one derivative evaluation, one Jacobian
//! evaluation, and one whole Gear (BDF) run 0-150 s (with its statistics printed).
//!
//! `cargo bench --bench demo1`

use std::hint::black_box;

use ae::demos::{data_dir, demo1};
use ae::runtime::{Method, OdeSystem, SimOptions};
use criterion::{criterion_group, criterion_main, Criterion};

fn options() -> SimOptions {
    SimOptions {
        t_start: 0.0,
        t_stop: 150.0,
        dt_out: 0.1,
        method: Method::Gear,
        rtol: 1e-8,
        atol: 1e-10,
        ..SimOptions::default()
    }
}

fn bench(c: &mut Criterion) {
    let mut model = demo1::build(&data_dir()).expect("demo 1 builds");
    let n = model.len();
    // Inside the gusts, with every state non-zero.
    let x: Vec<f64> = (0..n).map(|i| 0.1 * (1.0 + i as f64).sin()).collect();
    model.initialize_switches(3.0, &x).expect("switches");
    let mut dx = vec![0.0; n];
    c.bench_function("demo1 derivative evaluation", |b| {
        b.iter(|| {
            model.rhs(black_box(3.0), black_box(&x), &mut dx);
            black_box(&dx);
        })
    });
    let mut jac = faer::Mat::<f64>::zeros(n, n);
    c.bench_function("demo1 Jacobian evaluation", |b| {
        b.iter(|| {
            model.jacobian(black_box(3.0), black_box(&x), jac.as_mut());
            black_box(&jac);
        })
    });
    let run = model.simulate(&options(), &["ll.q"]).expect("simulation");
    eprintln!(
        "demo1 Gear run statistics (rtol 1e-8, atol 1e-10): {:?}",
        run.stats
    );
    c.bench_function("demo1 Gear run 0-150 s", |b| {
        b.iter(|| black_box(model.simulate(&options(), &["ll.q"]).expect("simulation")))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
