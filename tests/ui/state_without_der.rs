// A state whose derivative is never given.
use ae::component;

component! {
    pub struct StateWithoutDer {
        states {
            x: f64 [m] = 0.0,
            v: f64 [m/s] = 0.0,
        }
        equations {
            der(x) = v;
        }
    }
}

fn main() {}
