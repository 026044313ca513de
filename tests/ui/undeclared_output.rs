// An assignment to an output that is not declared.
use ae::component;

component! {
    pub struct UndeclaredOutput {
        states { x: f64 [m] = 0.0 }
        outputs { y: f64 [m] }
        equations {
            der(x) = -x;
            y = x;
            speed = 2.0 * x;
        }
    }
}

fn main() {}
