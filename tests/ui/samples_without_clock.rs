// A `samples` section names its clock: `samples(tau)` or `samples(tau, offset)`.
use ae::component;

component! {
    pub struct SamplesWithoutClock {
        samples { d: f64 [-] = 0.0 }
        equations {
            update(d) = d + 1.0;
        }
    }
}

fn main() {}
