// A set of values `where in [...]` is for `i64` parameters.
use ae::component;

component! {
    pub struct RangeSetOnF64 {
        parameters {
            k: f64 [-] = 1.0 where in [1.0, 2.0],
        }
        states { x: f64 [-] = 1.0 }
        equations {
            der(x) = -k * x;
        }
    }
}

fn main() {}
