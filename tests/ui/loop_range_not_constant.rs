// A `for` whose range is not known at compile time (a parameter).
use ae::component;

component! {
    pub struct Lags<const N: usize> where N in 1..=4 {
        parameters { k: f64 [-] = 2.0 }
        inputs { u: [f64; N] [-] = 0.0 }
        states { x: [f64; N] [-] = 0.0 }
        equations {
            for i in 0..k {
                der(x[i]) = u[i] - x[i];
            }
        }
    }
}

fn main() {}
