// A `for` over something that is not a range.
use ae::component;

component! {
    pub struct Lags {
        inputs { u: [f64; 3] [-] = 0.0 }
        states { x: [f64; 3] [-] = 0.0 }
        equations {
            for i in u {
                der(x[i]) = u[i] - x[i];
            }
        }
    }
}

fn main() {}
