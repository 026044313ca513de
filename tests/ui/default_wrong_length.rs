// A vector default with the wrong number of elements.
use ae::component;

component! {
    pub struct DefaultWrongLength {
        states { v: [f64; 3] [m/s] = [1.0, 2.0] }
        equations {
            der(v) = -v;
        }
    }
}

fn main() {}
