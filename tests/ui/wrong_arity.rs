// `atan2` takes two arguments.
use ae::component;

component! {
    pub struct WrongArity {
        states { x: f64 [rad] = 1.0 }
        equations {
            der(x) = atan2(x);
        }
    }
}

fn main() {}
