// A `let` may not reuse a declared name.
use ae::component;

component! {
    pub struct LetRedeclares {
        parameters { k: f64 [1/s] = 1.0 }
        states { x: f64 [m] = 0.0 }
        equations {
            let k = 2.0;
            der(x) = -k * x;
        }
    }
}

fn main() {}
