// A 3-vector plus a scalar (no broadcasting for `+`).
use ae::component;

component! {
    pub struct ShapeMismatchAdd {
        states { v: [f64; 3] [m/s] = 0.0 }
        equations {
            der(v) = v + 1.0;
        }
    }
}

fn main() {}
