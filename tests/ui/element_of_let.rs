// An element assignment to a `let` value, which is not a declared item.
use ae::component;

component! {
    pub struct ElementOfLet {
        states { x: [f64; 2] [-] = 0.0 }
        outputs { y: f64 [-] }
        equations {
            let a = [x[0], x[1]];
            a[0] = 1.0;
            der(x) = -x;
            y = a[1];
        }
    }
}

fn main() {}
