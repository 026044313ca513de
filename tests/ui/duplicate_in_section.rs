// The same name declared twice in one section.
use ae::component;

component! {
    pub struct DuplicateInSection {
        parameters {
            k: f64 [1/s] = 1.0,
            k: f64 [1/s] = 2.0,
        }
        states { x: f64 [m] = 0.0 }
        equations {
            der(x) = -k * x;
        }
    }
}

fn main() {}
