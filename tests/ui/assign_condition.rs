// A condition is not a number.
use ae::component;

component! {
    pub struct AssignCondition {
        states { x: f64 [-] = 0.0 }
        outputs { positive: f64 [-] }
        equations {
            der(x) = -x;
            positive = x > 0.0;
        }
    }
}

fn main() {}
