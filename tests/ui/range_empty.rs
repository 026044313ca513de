// A range that holds no value.
use ae::component;

component! {
    pub struct RangeEmpty {
        parameters {
            k: f64 [-] = 1.0 where 1.0..1.0,
        }
        states { x: f64 [-] = 1.0 }
        equations {
            der(x) = -k * x;
        }
    }
}

fn main() {}
