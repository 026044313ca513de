// Mistakes with ranges, integer parameters, small matrices and tuple lets: all are
// reported in one compilation, each once.
use ae::component;

component! {
    pub struct SeveralNewErrors {
        parameters {
            axes: [i64; 2] [-] = 1,
            k: f64 [-] = -1.0 where >= 0.0,
            m: [[f64; 2]; 3] [-] = 1.0,
        }
        inputs { u: f64 [-] = 0.0 where < 1.0 }
        states { x: [f64; 2] [-] = 1.0 }
        equations {
            let (a, b) = (x[0], x[1], u);
            der(x) = det(m) * [a, b] + axes * k;
        }
    }
}

fn main() {}
