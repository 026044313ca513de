// `where` takes one of the range forms.
use ae::component;

component! {
    pub struct RangeSyntax {
        parameters {
            k: f64 [-] = 1.0 where positive,
        }
        states { x: f64 [-] = 1.0 }
        equations {
            der(x) = -k * x;
        }
    }
}

fn main() {}
