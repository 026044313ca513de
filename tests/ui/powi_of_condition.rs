// `powi` of a condition.
use ae::component;

component! {
    pub struct PowiOfCondition {
        states { x: f64 [-] = 0.0 }
        equations {
            der(x) = if powi(x > 0.0, 2) { 1.0 } else { 0.0 };
        }
    }
}

fn main() {}
