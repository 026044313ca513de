// A statement that is none of the equation forms.
use ae::component;

component! {
    pub struct NotAnEquation {
        states { x: f64 [m] = 0.0 }
        equations {
            der(x) = -x;
            der(x) += 1.0;
        }
    }
}

fn main() {}
