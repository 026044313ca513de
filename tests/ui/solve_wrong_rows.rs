// `solve(a, b)` needs as many rows in b as a has.
use ae::component;

component! {
    pub struct SolveWrongRows {
        parameters {
            j: [[f64; 3]; 3] [kg*m^2] = [[2.0, 0.0, 0.0], [0.0, 3.0, 0.0], [0.0, 0.0, 4.0]],
        }
        states { w: [f64; 3] [rad/s] = 0.0 }
        equations {
            der(w) = solve(j, [w[0], w[1]]);
        }
    }
}

fn main() {}
