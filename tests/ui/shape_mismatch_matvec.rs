// A 3x3 matrix times a 2-vector.
use ae::component;

component! {
    pub struct ShapeMismatchMatVec {
        parameters { a: [[f64; 3]; 3] [-] = 0.0 }
        inputs { w: [f64; 2] [-] = 0.0 }
        states { v: [f64; 3] [-] = 0.0 }
        equations {
            der(v) = a * w;
        }
    }
}

fn main() {}
