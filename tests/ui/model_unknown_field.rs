use ae::components::{Gust, LinearLongitudinal};

ae::model! {
    struct Airframe { ll: LinearLongitudinal, gu: Gust }
    connect { gust => ll; }
}

fn main() {
    let _ = Airframe::default().build();
}
