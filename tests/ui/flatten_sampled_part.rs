use ae::components::{LinearLongitudinal, SampleHold};

ae::model! {
    #[flatten]
    struct Airframe { ll: LinearLongitudinal, zoh: SampleHold }
    connect {}
}

fn main() {
    let _ = Airframe::default().build();
}
