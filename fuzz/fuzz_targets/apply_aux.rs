//! `Model::apply_aux` on demo 1's model: any `.ax` text applies or gives an error,
//! never a panic, an abort or a huge allocation; a refused file changes nothing.
#![no_main]

use std::sync::OnceLock;

use ae::demos::data_dir;
use ae::demos::demo1::{self, Demo1};
use ae::runtime::io::parse_ax;
use ae::runtime::Model;
use libfuzzer_sys::fuzz_target;

fn demo1_model() -> &'static Model<Demo1> {
    static MODEL: OnceLock<Model<Demo1>> = OnceLock::new();
    MODEL.get_or_init(|| demo1::build(&data_dir()).expect("demo 1 builds"))
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(aux) = parse_ax(text, "fuzz.ax") else {
        return;
    };
    let before = demo1_model();
    let mut model = before.clone();
    if model.apply_aux(&aux).is_err() {
        for (instance, name) in [("lo", "cof"), ("la", "cof"), ("ll", "u0"), ("gu", "mag")] {
            assert_eq!(
                model.parameter(instance, name).ok(),
                before.parameter(instance, name).ok()
            );
        }
        assert_eq!(model.initial_state(), before.initial_state());
    }
});
