//! Demo 3 (sensor and actuator/surface dynamics in demo 2's loops) against the
//! guide's Example 3: its 19 eigenvalues, their sources, the sensor pair, and the
//! turn it says is "nearly identical" to demo 2's.

use ae::demos::{data_dir, demo2, demo3};
use ae::runtime::nalgebra::Complex;
use ae::runtime::SimOptions;

#[test]
fn demo3_has_the_guides_19_eigenvalues_and_sources() {
    // Expected (guide, wrap-up of Examples 1-3): 19 eigenvalues; sources airframe 4,
    // rate sensors 4, accelerometer 2, rudder/actuator 3, aileron/actuator 3, washout
    // 1, roll angle integrator 1, yaw angle integrator 1. The accelerometer, outside
    // the loops, keeps its own pair -ZET OME +- OME sqrt(1 - ZET^2) = -7.07 +-
    // 7.0721355i (analytic, OME 10, ZET 0.707; the guide prints -7.07000 +- 7.07214i).
    // Every eigenvalue the guide prints has one of ae's within 20 % of its magnitude
    // (0.01 absolute for its two zeros): the surfaces' sizes, lost with its figures,
    // are chosen by its procedure (src/demos/demo3.rs).
    let mut model = demo3::build(&data_dir()).unwrap();
    let x0 = model.initial_state().to_vec();
    let closed = model.linearize_sampled(0.0, &x0, &[], &[]).unwrap();
    let sources = demo3::eigenvalue_sources(&closed).unwrap();
    assert_eq!(sources.len(), 19, "{sources:?}");
    let counts = demo3::source_counts(&closed);
    for (source, guide) in demo3::SOURCES {
        let ours = counts.iter().find(|(s, _)| *s == source).map_or(0, |c| c.1);
        assert_eq!(ours, guide, "{source}: {counts:?}");
    }
    assert_eq!(counts.iter().map(|c| c.1).sum::<usize>(), 19);
    let pair = Complex::new(-7.07, 10.0 * (1.0f64 - 0.707 * 0.707).sqrt());
    assert!(
        sources.iter().any(|(l, _)| (l - pair).norm() < 1e-6),
        "{sources:?}"
    );
    let mut worst: f64 = 0.0;
    for (re, im) in demo3::GUIDE_EIGENVALUES {
        let guide = Complex::new(re, im);
        let nearest = sources
            .iter()
            .map(|(l, _)| (l - guide).norm())
            .fold(f64::INFINITY, f64::min);
        let allowed = (0.2 * guide.norm()).max(0.01);
        assert!(nearest < allowed, "guide's {guide}: nearest at {nearest}");
        worst = worst.max(nearest / guide.norm().max(1.0));
    }
    eprintln!("worst relative distance to the guide's eigenvalues: {worst:.3}");
}

fn turn_at_61_s(r_and_phi: &mut dyn FnMut() -> ae::runtime::Simulation) -> (f64, f64) {
    let run = r_and_phi();
    let at_end = |name: &str| *run.history.column(name).unwrap().last().unwrap();
    (at_end("air.ld.r"), at_end("air.ld.phi"))
}

#[test]
fn demo3s_turn_is_nearly_demo2s() {
    // Expected (guide, Example 3): "the gross behavior of the airplane is nearly
    // identical to that of example 2": at the end of the 60 s command the yaw rate and
    // bank angle within 5 % of demo 2's.
    let options = SimOptions {
        t_stop: 61.0,
        dt_out: 0.5,
        rtol: 1e-8,
        atol: 1e-10,
        ..SimOptions::default()
    };
    let signals = ["air.ld.r", "air.ld.phi"];
    let (r3, phi3) = turn_at_61_s(&mut || {
        let mut model = demo3::build(&data_dir()).unwrap();
        demo2::Scenario::Turn.apply(&mut model).unwrap();
        model.simulate(&options, &signals).unwrap()
    });
    let (r2, phi2) = turn_at_61_s(&mut || {
        let mut model = demo2::build(&data_dir()).unwrap();
        demo2::Scenario::Turn.apply(&mut model).unwrap();
        model.simulate(&options, &signals).unwrap()
    });
    assert!((r3 - r2).abs() < 0.05 * r2.abs(), "r {r3} vs demo 2's {r2}");
    assert!(
        (phi3 - phi2).abs() < 0.05 * phi2.abs(),
        "phi {phi3} vs {phi2}"
    );
}
