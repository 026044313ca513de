use ae::components::{Gust, LinearLongitudinal};

ae::model! {
    #[flatten]
    struct Airframe { ll: LinearLongitudinal, gu: Gust }
    connect { gu.wind => ll.wm; }
}

fn main() {
    let _ = Airframe::default().build();
}
