// A parameter without a default starts at 0, which must be in its range.
use ae::component;

component! {
    pub struct RangeWithoutDefault {
        parameters {
            mas: f64 [kg] where > 0.0,
            lo: f64 [-] where >= 0.0,
        }
        states { x: f64 [-] = 1.0 }
        equations {
            der(x) = -x / mas + lo;
        }
    }
}

fn main() {}
