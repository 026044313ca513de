// The same name declared in two sections.
use ae::component;

component! {
    pub struct DuplicateAcrossSections {
        parameters { x: f64 [m] = 1.0 }
        states { x: f64 [m] = 0.0 }
        equations {
            der(x) = -x;
        }
    }
}

fn main() {}
