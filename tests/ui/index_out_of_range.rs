// Index 3 of a 3-vector (indices start at 0).
use ae::component;

component! {
    pub struct IndexOutOfRange {
        inputs { w: [f64; 3] [rad/s] = 0.0 }
        states { x: f64 [rad] = 0.0 }
        equations {
            der(x) = w[3];
        }
    }
}

fn main() {}
