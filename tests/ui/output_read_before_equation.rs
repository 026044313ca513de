// An output can be read only after its equation.
use ae::component;

component! {
    pub struct OutputReadBeforeEquation {
        states { x: f64 [m] = 0.0 }
        outputs { y: f64 [m] }
        equations {
            der(x) = -y;
            y = 2.0 * x;
        }
    }
}

fn main() {}
