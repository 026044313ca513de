// A length that names a size the component does not declare.
use ae::component;

component! {
    pub struct Unsized {
        inputs { x: [f64; N] [-] = 0.0 }
        outputs { y: f64 [-] }
        equations {
            y = x;
        }
    }
}

fn main() {}
