// The second argument of `reset` is the switch that carries it, not a sample state.
use ae::component;

component! {
    pub struct ResetByNonSwitch {
        states { x: f64 [m] = 0.0 }
        samples(0.1) { d: f64 [-] = 0.0 }
        equations {
            der(x) = d - x;
            update(d) = x;
            reset(x, d) = 0.0;
        }
    }
}

fn main() {}
