use ae::components::{Gust, LinearLongitudinal};

ae::model! {
    #[flatten]
    struct Airframe { ll: LinearLongitudinal, gu: Gust, gu2: Gust }
    connect { gu.wm => ll.wm; gu2.wm => ll.wm; }
}

fn main() {
    let _ = Airframe::default().build();
}
