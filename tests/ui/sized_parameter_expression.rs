// A parameter's array length that is an expression of a size (a field of the generic
// struct cannot have one); inputs, states and outputs can.
use ae::component;

component! {
    pub struct Knots<const N: usize> where N in 1..=4 {
        parameters { k: [f64; {N + 1}] [-] = 1.0 }
        inputs { u: [f64; {N + 1}] [-] = 0.0 }
        outputs { y: f64 [-] }
        equations {
            y = dot(k, u);
        }
    }
}

fn main() {}
