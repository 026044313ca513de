// Every sample state needs `update(...)`: its value after each sample.
use ae::component;

component! {
    pub struct SampleWithoutUpdate {
        parameters { tau: f64 [s] = 0.1 }
        inputs { u: f64 [-] = 0.0 }
        samples(tau) { held: f64 [-] = 0.0, last: f64 [-] = 0.0 }
        outputs { y: f64 [-] }
        equations {
            y = held;
            update(last) = u;
        }
    }
}

fn main() {}
