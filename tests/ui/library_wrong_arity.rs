// A library function called with the wrong number of arguments.
ae::library! {
    /// Saturation of `x` to [lo, hi].
    fn sat(x, lo, hi) = min(max(x, lo), hi);

    component! {
        pub struct Limited {
            inputs { u: f64 [-] = 0.0 }
            outputs { y: f64 [-] }
            equations {
                y = sat(u, 1.0);
            }
        }
    }
}

fn main() {}
