// A tuple `let` binds as many names as the tuple has values; the names are then not
// reported as undeclared where they are used.
use ae::component;

component! {
    pub struct LetTupleArity {
        states { x: f64 [-] = 1.0 }
        equations {
            let (a, b) = (x + 1.0, 2.0 * x, 3.0);
            der(x) = a * b;
        }
    }
}

fn main() {}
