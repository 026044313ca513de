// A section name that does not exist.
use ae::component;

component! {
    pub struct UnknownSection {
        constants { c: f64 [-] = 1.0 }
        states { x: f64 [m] = 0.0 }
        equations {
            der(x) = -x;
        }
    }
}

fn main() {}
