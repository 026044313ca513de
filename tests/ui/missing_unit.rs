// A declaration without its unit.
use ae::component;

component! {
    pub struct MissingUnit {
        parameters { k: f64 = 2.0 }
        states { x: f64 [m] = 0.0 }
        equations {
            der(x) = -k * x;
        }
    }
}

fn main() {}
