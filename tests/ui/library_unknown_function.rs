// A call of a function neither built in nor in the library: the library's functions
// are named, the closest suggested.
ae::library! {
    /// Saturation of `x` to [lo, hi].
    fn sat(x, lo, hi) = min(max(x, lo), hi);
    /// Dynamic pressure.
    fn qbar(rho, v) = 0.5 * rho * v * v;

    component! {
        pub struct Limited {
            inputs { u: f64 [-] = 0.0 }
            outputs { y: f64 [-] }
            equations {
                y = sta(u, -1.0, 1.0);
            }
        }
    }
}

fn main() {}
