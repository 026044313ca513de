// An element assignment to an input.
use ae::component;

component! {
    pub struct ElementOfInput {
        inputs { u: [f64; 2] [-] = 0.0 }
        states { x: f64 [-] = 0.0 }
        equations {
            der(x) = u[0] - x;
            u[1] = x;
        }
    }
}

fn main() {}
