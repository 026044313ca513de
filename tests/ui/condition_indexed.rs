// A condition cannot be indexed.
use ae::component;

component! {
    pub struct ConditionIndexed {
        states { x: f64 [-] = 0.0 }
        outputs { y: f64 [-] }
        equations {
            der(x) = -x;
            let c = x > 0.0;
            y = c[0];
        }
    }
}

fn main() {}
