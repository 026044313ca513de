// A reset is carried by one scalar switch, not by a vector of them.
use ae::component;

component! {
    pub struct ResetByVectorSwitch {
        states { x: f64 [m] = 0.0 }
        switches { sw: [f64; 2] [-] = 0.0 }
        equations {
            der(x) = 1.0;
            crossing(sw) = [x - 1.0, x - 2.0];
            update(sw) = [-sw[0], -sw[1]];
            reset(x, sw) = 0.0;
        }
    }
}

fn main() {}
