// The first column of a table default must be strictly increasing.
use ae::component;

component! {
    pub struct NonMonotoneTable {
        parameters {
            cof: Table<2> [-] = [[0.0, 1.0], [2.0, 3.0], [1.0, 5.0]],
        }
        states { x: f64 [-] = 0.0 }
        equations {
            der(x) = lookup(cof, x);
        }
    }
}

fn main() {}
