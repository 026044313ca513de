// A right side of the wrong shape: reported once, not also as a missing equation.
use ae::component;

component! {
    pub struct AssignWrongShape {
        states { v: [f64; 3] [m/s] = 0.0 }
        equations {
            der(v) = 2.0;
        }
    }
}

fn main() {}
