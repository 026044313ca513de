// One element given two equations: once directly, once by a `for`.
use ae::component;

component! {
    pub struct Twice {
        states { x: [f64; 3] [-] = 0.0 }
        outputs { y: [f64; 3] [-] }
        equations {
            y[1] = x[1];
            for i in 0..3 {
                der(x[i]) = -x[i];
                y[i] = 2.0 * x[i];
            }
        }
    }
}

fn main() {}
