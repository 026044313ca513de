// Library functions are inlined: one calling itself, or two calling each other, is an
// error where the cycle closes (and the calls of them say nothing more).
ae::library! {
    fn fact(n) = n * fact(n - 1.0);
    fn even(n) = if n == 0.0 { 1.0 } else { odd(n - 1.0) };
    fn odd(n) = if n == 0.0 { 0.0 } else { even(n - 1.0) };

    component! {
        pub struct Recursive {
            inputs { u: f64 [-] = 0.0 }
            outputs { y: f64 [-], z: f64 [-] }
            equations {
                y = fact(u);
                z = odd(u);
            }
        }
    }
}

fn main() {}
