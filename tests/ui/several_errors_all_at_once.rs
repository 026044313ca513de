// Four independent mistakes: all are reported in one compilation.
use ae::component;

component! {
    pub struct SeveralErrors {
        inputs { u: f64 [m] = 0.0 }
        states {
            x: f64 [m] = 0.0,
            v: [f64; 3] [m/s] = 0.0,
        }
        outputs { y: f64 [m] }
        equations {
            der(x) = gain * x;
            der(u) = 0.0;
            y = v;
        }
    }
}

fn main() {}
