// A library function reads its arguments only: a name of a component is not one.
ae::library! {
    /// Dynamic pressure.
    fn qbar(rho, v) = 0.5 * rho * v * vel;

    component! {
        pub struct Pressure {
            inputs { vel: f64 [m/s] = 0.0 }
            outputs { q: f64 [Pa] }
            equations {
                q = qbar(1.225, vel);
            }
        }
    }
}

fn main() {}
