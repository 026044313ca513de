// Only f64 scalars, vectors, matrices (and tables for parameters) are supported.
use ae::component;

component! {
    pub struct UnknownType {
        states { x: f32 [m] = 0.0 }
        equations {
            der(x) = -x;
        }
    }
}

fn main() {}
