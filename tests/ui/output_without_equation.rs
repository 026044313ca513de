// An output declared but never given an equation.
use ae::component;

component! {
    pub struct OutputWithoutEquation {
        states { x: f64 [m] = 0.0 }
        outputs {
            y: f64 [m],
            speed: f64 [m/s],
        }
        equations {
            der(x) = -x;
            y = x;
        }
    }
}

fn main() {}
