// All sample states of a component share one clock: one `samples` section at most.
// The second section's states are still declared, so their uses are not reported.
use ae::component;

component! {
    pub struct TwoSamplesSections {
        inputs { u: f64 [-] = 0.0 }
        samples(0.1) { a: f64 [-] = 0.0 }
        samples(0.2) { b: f64 [-] = 0.0 }
        outputs { y: f64 [-] }
        equations {
            y = a + b;
            update(a) = u;
            update(b) = a;
        }
    }
}

fn main() {}
