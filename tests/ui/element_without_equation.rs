// Elements of outputs and states left without equations, named.
use ae::component;

component! {
    pub struct Partial {
        states { x: [f64; 3] [-] = 0.0 }
        outputs { y: [f64; 4] [-], m: [[f64; 2]; 2] [-] }
        equations {
            der(x[1]) = -x[1];
            y[0] = x[0];
            y[2] = x[2];
            m[0][1] = x[0];
            m[1] = [x[1], x[2]];
        }
    }
}

fn main() {}
