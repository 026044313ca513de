// `normal()` and `uniform()` draw random numbers: only what an `update(...)` of a
// sample state computes may use them, also through a `let`. Each equation that draws
// is reported once on its right side, and an output that draws is not reported again
// where it is read.
use ae::component;

component! {
    pub struct RandomOutsideSampleUpdate {
        states { x: f64 [m] = 0.0 }
        samples(1.0) { d: f64 [-] = 0.0 }
        outputs { y: f64 [-] }
        equations {
            let r = uniform();
            der(x) = -x + normal();
            y = d + r;
            update(d) = y + normal();
        }
    }
}

fn main() {}
