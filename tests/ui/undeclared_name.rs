// A name used in an equation that is declared nowhere.
use ae::component;

component! {
    pub struct UndeclaredName {
        states { x: f64 [m] = 0.0 }
        outputs { y: f64 [m] }
        equations {
            der(x) = -x;
            y = x + speed;
        }
    }
}

fn main() {}
