// An `i64` parameter is a scalar; its uses as a vector are not reported too.
use ae::component;

component! {
    pub struct I64Vector {
        parameters {
            axes: [i64; 3] [-] = [1, 2, 3],
        }
        states { x: f64 [-] = 1.0 }
        equations {
            der(x) = -axes[2] * x;
        }
    }
}

fn main() {}
