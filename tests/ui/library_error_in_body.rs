// A mistake that depends on the arguments is reported in the function's body, and
// the call that made it is shown too.
ae::library! {
    fn along(a, b) = dot(a, b);

    component! {
        pub struct Along {
            inputs { v: [f64; 3] [-] = 0.0, s: f64 [-] = 0.0 }
            outputs { y: f64 [-] }
            equations {
                y = along(v, s);
            }
        }
    }
}

fn main() {}
