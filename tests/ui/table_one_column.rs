// A table needs an independent variable and at least one value column.
use ae::component;

component! {
    pub struct TableOneColumn {
        parameters { cof: Table<1> [-] }
        states { x: f64 [m] = 0.0 }
        equations {
            der(x) = -x;
        }
    }
}

fn main() {}
