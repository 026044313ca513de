// A reset sets the whole state: a 3-vector state needs a 3-vector value.
use ae::component;

component! {
    pub struct ResetWrongShape {
        states { v: [f64; 3] [m/s] = 0.0 }
        switches { sw: f64 [-] = 0.0 }
        equations {
            der(v) = [1.0, 0.0, 0.0];
            crossing(sw) = v[0] - 1.0;
            update(sw) = -sw;
            reset(v, sw) = 0.0;
        }
    }
}

fn main() {}
