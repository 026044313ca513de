// Four independent mistakes: all are reported in one compilation.
use ae::component;

component! {
    pub struct SeveralErrors {
        inputs { u: f64 [m] = 0.0 }
        states {
            x: f64 [m] = 0.0,
            v: f64 [m/s] = 0.0,
        }
        outputs {
            y: f64 [m],
            z: f64 [m],
        }
        equations {
            der(x) = u - x;
            der(u) = 0.0;
            y = x;
            speed = 2.0 * x;
        }
    }
}

fn main() {}
