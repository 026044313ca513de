// An undeclared name in a `let`: the `let` itself exists, so later uses of it must
// not be reported as undeclared too.
use ae::component;

component! {
    pub struct LetCascade {
        states { x: f64 [-] = 0.0 }
        equations {
            let a = x + speed;
            der(x) = a;
        }
    }
}

fn main() {}
