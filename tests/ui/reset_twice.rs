// One switch resets a state at most once (another switch may reset it too).
use ae::component;

component! {
    pub struct ResetTwice {
        states { x: f64 [m] = 0.0 }
        switches { sw: f64 [-] = 0.0, other: f64 [-] = 0.0 }
        equations {
            der(x) = 1.0;
            crossing(sw) = x - 1.0;
            update(sw) = -sw;
            crossing(other) = x - 2.0;
            update(other) = -other;
            reset(x, sw) = 0.0;
            reset(x, other) = 0.5;
            reset(x, sw) = 1.0;
        }
    }
}

fn main() {}
