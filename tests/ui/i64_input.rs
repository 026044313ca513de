// `i64` is for parameters only.
use ae::component;

component! {
    pub struct I64Input {
        inputs { n: i64 [-] = 1 }
        states { x: f64 [-] = 1.0 }
        equations {
            der(x) = -n * x;
        }
    }
}

fn main() {}
