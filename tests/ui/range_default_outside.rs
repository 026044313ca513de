// A default outside the parameter's own range.
use ae::component;

component! {
    pub struct RangeDefaultOutside {
        parameters {
            mas: f64 [kg] = 0.0 where > 0.0,
            gains: [f64; 3] [-] = [0.5, 1.5, 0.25] where 0.0..=1.0,
        }
        states { x: f64 [-] = 1.0 }
        equations {
            der(x) = -x / mas + gains[1];
        }
    }
}

fn main() {}
