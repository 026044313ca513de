// `powi` takes an integer literal exponent (use `powf` otherwise).
use ae::component;

component! {
    pub struct PowiNonInteger {
        states { x: f64 [-] = 1.0 }
        equations {
            der(x) = powi(x, 2.5);
        }
    }
}

fn main() {}
