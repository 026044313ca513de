use ae::components::{Engine, ForceTransform};

// Three mistakes in one `fixed` block, each reported on its own token: an item the
// part does not have, an input that is connected, a value outside the item's range.
ae::model! {
    #[flatten]
    struct Pod { en: Engine, xf: ForceTransform }
    connect { en => xf; }
    fixed {
        xf.lox = [0.0, 1.0, 0.0];
        xf.f = 0.0;
        en.tmx = -5.0;
    }
}

// `fixed` compiles values into a flattened model's equations; a wired model sets them.
ae::model! {
    struct Wired { en: Engine, xf: ForceTransform }
    connect { en => xf; }
    fixed { en.tmx = 1000.0; }
}

fn main() {
    let _ = Pod::default().build();
    let _ = Wired::default().build();
}
