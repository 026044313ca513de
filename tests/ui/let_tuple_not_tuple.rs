// The right side of a tuple `let` is a tuple of values.
use ae::component;

component! {
    pub struct LetTupleNotTuple {
        states { x: [f64; 2] [-] = 1.0 }
        equations {
            let (a, b) = x;
            der(x) = [a, b];
        }
    }
}

fn main() {}
