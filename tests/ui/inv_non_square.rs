// `inv` and `det` need a square matrix.
use ae::component;

component! {
    pub struct InvNonSquare {
        parameters {
            m: [[f64; 3]; 2] [-] = 1.0,
        }
        states { x: f64 [-] = 1.0 }
        outputs { y: [[f64; 2]; 3] [-], d: f64 [-] }
        equations {
            der(x) = -x;
            y = inv(m);
            d = det([x, 2.0 * x]);
        }
    }
}

fn main() {}
