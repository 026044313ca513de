// An initial value is an expression of parameters and numbers: not of a state.
use ae::component;

component! {
    pub struct InitialReadsState {
        parameters { k: f64 [-] = 2.0 }
        states { x: f64 [-] = 1.0, y: f64 [-] = k * x }
        equations {
            der(x) = -x;
            der(y) = -y;
        }
    }
}

fn main() {}
