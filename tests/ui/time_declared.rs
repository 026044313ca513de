// `t` is the simulation time; it cannot be declared.
use ae::component;

component! {
    pub struct TimeDeclared {
        inputs { t: f64 [s] = 0.0 }
        states { x: f64 [m] = 0.0 }
        equations {
            der(x) = t;
        }
    }
}

fn main() {}
