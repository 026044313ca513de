// The default of an `i64` parameter is an integer.
use ae::component;

component! {
    pub struct I64DefaultFraction {
        parameters {
            eul: i64 [-] = 2.5 where 1..=12,
        }
        states { x: f64 [-] = 1.0 }
        equations {
            der(x) = -eul * x;
        }
    }
}

fn main() {}
