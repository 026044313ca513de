// A range of sizes with no size in it.
use ae::component;

component! {
    pub struct Functions<const N: usize> where N in 3..=1 {
        inputs { x: [f64; N] [-] = 0.0 }
        outputs { y: [f64; N] [-] }
        equations {
            y = 2.0 * x;
        }
    }
}

fn main() {}
