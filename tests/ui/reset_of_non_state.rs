// `reset(state, switch)` sets a continuous state: an input cannot be reset.
use ae::component;

component! {
    pub struct ResetOfNonState {
        inputs { u: f64 [m] = 0.0 }
        states { x: f64 [m] = 0.0 }
        switches { sw: f64 [-] = 0.0 }
        equations {
            der(x) = u - x;
            crossing(sw) = x - 1.0;
            update(sw) = -sw;
            reset(u, sw) = 0.0;
        }
    }
}

fn main() {}
