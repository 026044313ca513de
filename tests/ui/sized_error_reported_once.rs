// A mistake that does not depend on the size is reported once, as it is, however
// many sizes (and iterations of a `for`) meet it.
use ae::component;

component! {
    pub struct Lags<const N: usize> where N in 1..=12 {
        inputs { u: [f64; N] [-] = 0.0 }
        states { x: [f64; N] [-] = 0.0 }
        equations {
            for i in 0..N {
                der(x[i]) = sigmoid(u[i]) - x[i];
            }
        }
    }
}

fn main() {}
