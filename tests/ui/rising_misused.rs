// `rising(...)` gives the direction of a crossing: it wraps the whole right side of
// `crossing(switch) = ...;` and is nothing elsewhere.
use ae::component;

component! {
    pub struct RisingMisused {
        states { x: f64 [m] = 0.0 }
        switches { sw: f64 [-] = 0.0 }
        equations {
            der(x) = rising(x - 1.0);
            crossing(sw) = 2.0 * falling(x);
            update(sw) = -sw;
        }
    }
}

fn main() {}
