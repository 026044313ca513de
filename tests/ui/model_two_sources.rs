use ae::components::{Gust, LinearLongitudinal};

ae::model! {
    struct Airframe { ll: LinearLongitudinal, g1: Gust, g2: Gust }
    connect { g1.wm => ll.wm; g2.wm => ll.wm; }
}

fn main() {
    let _ = Airframe::default().build();
}
