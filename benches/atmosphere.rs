//! AT's built-in U.S. Standard Atmosphere 1976: one evaluation of its outputs, at 173
//! altitudes from 0 to 86 km (every layer). Each `if` of its equations evaluates only
//! the branch taken, so one call pays for one layer's formula, not for all of them.
//!
//! `cargo bench --bench atmosphere`

use std::hint::black_box;

use ae::components::StandardAtmosphere;
use ae::runtime::Component;
use criterion::{criterion_group, criterion_main, Criterion};

fn bench(c: &mut Criterion) {
    let at = StandardAtmosphere::default();
    let meta = StandardAtmosphere::META;
    let alt = meta
        .inputs
        .iter()
        .find(|p| p.name == "alt")
        .map(|p| p.offset)
        .expect("AT has the input `alt`");
    let mut u = meta.input_defaults.to_vec();
    let mut y = vec![0.0; meta.ny()];
    c.bench_function("AT outputs at 173 altitudes, 0 to 86 km", |b| {
        b.iter(|| {
            for k in 0..173 {
                u[alt] = 500.0 * k as f64;
                at.outputs(0.0, &[], &[], black_box(&u), &mut y);
                black_box(&y);
            }
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
