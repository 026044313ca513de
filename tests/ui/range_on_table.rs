// A table parameter takes no range.
use ae::component;

component! {
    pub struct RangeOnTable {
        parameters {
            cof: Table<2> [-] = [[0.0, 1.0], [1.0, 2.0]] where > 0.0,
        }
        states { x: f64 [-] = 1.0 }
        equations {
            der(x) = lookup(cof, x)[0];
        }
    }
}

fn main() {}
