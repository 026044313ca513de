//! The `.ax` reader: any bytes give assignments or an error, never a panic; what it
//! accepts holds finite values and fills an array or says why not.
#![no_main]

use ae::runtime::io::parse_ax;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(aux) = parse_ax(text, "fuzz.ax") else {
        return;
    };
    for a in &aux.assignments {
        assert!(!a.values.is_empty() && a.values.iter().all(|v| v.is_finite()));
        assert!(a.line >= 1 && a.column >= 1);
        let _ = aux.fill(&a.name, 4, 18, &mut [0.0; 72]);
    }
});
