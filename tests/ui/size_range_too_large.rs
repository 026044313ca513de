// Sizes whose ranges would generate more than 64 impls of `Component`.
use ae::component;

component! {
    pub struct Grid<const N: usize, const M: usize> where N in 1..=12, M in 1..=6 {
        inputs { x: [[f64; M]; N] [-] = 0.0 }
        outputs { y: [[f64; M]; N] [-] }
        equations {
            y = 2.0 * x;
        }
    }
}

fn main() {}
