// A range belongs to a parameter (checked by `set_parameter`), not to an input.
use ae::component;

component! {
    pub struct RangeOnInput {
        inputs { u: f64 [-] = 0.5 where 0.0..=1.0 }
        states { x: f64 [-] = 1.0 }
        equations {
            der(x) = u - x;
        }
    }
}

fn main() {}
