// A switch state needs both `crossing` and `update`.
use ae::component;

component! {
    pub struct SwitchWithoutUpdate {
        states { x: f64 [m] = 0.0 }
        switches { sw: f64 [-] = 0.0 }
        equations {
            der(x) = sw - x;
            crossing(sw) = x - 1.0;
        }
    }
}

fn main() {}
