// A `Table<C>` can only be a parameter.
use ae::component;

component! {
    pub struct TableOutsideParameters {
        inputs { cof: Table<3> [-] }
        states { x: f64 [-] = 0.0 }
        equations {
            der(x) = -x;
        }
    }
}

fn main() {}
