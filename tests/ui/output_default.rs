// An output takes its value from its equation, not from a default.
use ae::component;

component! {
    pub struct OutputDefault {
        states { x: f64 [m] = 0.0 }
        outputs { y: f64 [m] = 1.0 }
        equations {
            der(x) = -x;
            y = x;
        }
    }
}

fn main() {}
