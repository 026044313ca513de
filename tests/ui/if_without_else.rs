// An `if` in an equation needs a value on both branches.
use ae::component;

component! {
    pub struct IfWithoutElse {
        states { x: f64 [m] = 0.0 }
        equations {
            der(x) = if x > 0.0 { -x };
        }
    }
}

fn main() {}
