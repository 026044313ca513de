// Indices out of range at some sizes only: each reported once, with the first size
// (and the index of the `for`) at which it is out of range.
use ae::component;

component! {
    pub struct Chain<const N: usize> where N in 1..=4 {
        inputs { u: f64 [-] = 0.0 }
        states { x: [f64; N] [-] = 0.0 }
        outputs { y: f64 [-] }
        equations {
            for i in 0..N {
                der(x[i]) = x[i + 1] - x[i] + u;
            }
            y = x[2];
        }
    }
}

fn main() {}
