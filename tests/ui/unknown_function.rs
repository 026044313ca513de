// A function the DSL does not have.
use ae::component;

component! {
    pub struct UnknownFunction {
        states { x: f64 [-] = 0.0 }
        equations {
            der(x) = sinh(x);
        }
    }
}

fn main() {}
