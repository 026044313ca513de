// A size with no range of supported sizes.
use ae::component;

component! {
    pub struct Functions<const N: usize> {
        inputs { x: [f64; N] [-] = 0.0 }
        outputs { y: [f64; N] [-] }
        equations {
            for i in 0..N {
                y[i] = 2.0 * x[i];
            }
        }
    }
}

fn main() {}
