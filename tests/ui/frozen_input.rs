// `#[frozen]` applies to states only.
use ae::component;

component! {
    pub struct FrozenInput {
        inputs {
            #[frozen]
            u: f64 [m] = 0.0,
        }
        states { x: f64 [m] = 0.0 }
        equations {
            der(x) = u - x;
        }
    }
}

fn main() {}
