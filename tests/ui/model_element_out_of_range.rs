use ae::components::{Gust, LinearLongitudinal};

ae::model! {
    struct Airframe { ll: LinearLongitudinal, gu: Gust }
    connect { gu.wm[3] => ll.de; }
}

fn main() {
    let _ = Airframe::default().build();
}
