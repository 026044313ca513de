use ae::components::{Gust, LinearLongitudinal};

ae::model! {
    #[flatten]
    struct Airframe { ll: LinearLongitudinal, gu: Gust }
    connect { gu.wm => ll.de; }
}

fn main() {
    let _ = Airframe::default().build();
}
