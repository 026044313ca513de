// `inv` (and `det`, `solve`) are written out for matrices up to 3x3.
use ae::component;

component! {
    pub struct Inv4x4 {
        parameters {
            m: [[f64; 4]; 4] [-] = 1.0,
        }
        states { x: [f64; 4] [-] = 1.0 }
        equations {
            der(x) = inv(m) * x;
        }
    }
}

fn main() {}
