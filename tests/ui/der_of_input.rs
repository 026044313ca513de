// `der` of an input.
use ae::component;

component! {
    pub struct DerOfInput {
        inputs { u: f64 [m] = 0.0 }
        states { x: f64 [m] = 0.0 }
        equations {
            der(x) = u - x;
            der(u) = 1.0;
        }
    }
}

fn main() {}
