use ae::components::{Gust, LinearLongitudinal};

ae::model! {
    struct Airframe { ll: LinearLongitudinal, gu: Gust }
    connect { ll.q => gu.wm; }
}

fn main() {
    let _ = Airframe::default().build();
}
