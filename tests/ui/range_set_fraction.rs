// The values of an `i64` parameter's set are integers.
use ae::component;

component! {
    pub struct RangeSetFraction {
        parameters {
            axs: i64 [-] = 1 where in [1, 2.5, 3],
        }
        states { x: f64 [-] = 1.0 }
        equations {
            der(x) = -axs * x;
        }
    }
}

fn main() {}
