//! The matrix-file reader: any bytes give a matrix or an error, never a panic; a
//! matrix read writes out (`to_text`) and reads back equal. The bytes before the
//! first NUL, if any, are the file's name (which may give its dimensions).
#![no_main]

use ae::runtime::io::parse_matrix_file;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let (name, body) = match data.iter().position(|&b| b == 0) {
        Some(at) => (&data[..at], &data[at + 1..]),
        None => (&b"fuzz.V2x3"[..], data),
    };
    let (Ok(name), Ok(text)) = (std::str::from_utf8(name), std::str::from_utf8(body)) else {
        return;
    };
    let Ok(m) = parse_matrix_file(text, name) else {
        return;
    };
    assert_eq!(m.values.len(), m.rows * m.cols);
    let again = parse_matrix_file(&m.to_text(), name).expect("to_text reads back");
    assert_eq!(again, m);
});
