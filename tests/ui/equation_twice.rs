// Two equations for one state.
use ae::component;

component! {
    pub struct EquationTwice {
        states { x: f64 [m] = 0.0 }
        equations {
            der(x) = -x;
            der(x) = 2.0 * x;
        }
    }
}

fn main() {}
