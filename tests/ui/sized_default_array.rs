// A sized item's default is one number (for every size), not an array.
use ae::component;

component! {
    pub struct Lags<const N: usize> where N in 1..=4 {
        parameters { tau: [f64; N] [s] = [1.0, 2.0] }
        inputs { u: [f64; N] [-] = 0.0 }
        states { x: [f64; N] [-] = 0.0 }
        equations {
            for i in 0..N {
                der(x[i]) = (u[i] - x[i]) / tau[i];
            }
        }
    }
}

fn main() {}
