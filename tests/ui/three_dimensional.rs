// Arrays of more than two dimensions are not supported.
use ae::component;

component! {
    pub struct ThreeDimensional {
        parameters { m: [[[f64; 2]; 2]; 2] [-] = 0.0 }
        states { x: f64 [-] = 0.0 }
        equations {
            der(x) = -x;
        }
    }
}

fn main() {}
