//! EASY5 file formats: auxiliary input files (`.ax`) and matrix-editor files
//! (`<name>.V<rows>x<cols>`).
//!
//! - [`ax`] reads auxiliary input files: `PARAMETER VALUES` groups of scalar,
//!   vector and array assignments (`QBRLL = 10000`, `COFLA, R(1,1) = .2, ...`), as
//!   the AE Library guide describes them. It parses only; names are returned as
//!   written (upper-cased), not resolved to components.
//! - [`matrix_file`] reads the matrix-editor data files the tutorial loads, such as
//!   `ae_derivatives_lo.V4x18`; their format is ae's own definition (see the module).
//!
//! Both report every malformed input as an [`AuxError`] carrying the file, the
//! 1-based line and column and what was expected.

// The readers take whatever a file holds: no index here may panic.
#![cfg_attr(not(test), deny(clippy::indexing_slicing))]

pub mod ax;
pub mod matrix_file;

pub use ax::{parse_ax, read_ax, Assignment, AuxError, AuxErrorKind, AuxFile, Found, Order};
pub use matrix_file::{dimensions_from_name, parse_matrix_file, read_matrix_file, MatrixFile};

/// Random text for the no-panic tests of the readers: mostly characters of the
/// format's own alphabet, one byte in eight arbitrary.
#[cfg(test)]
pub(crate) fn random_text(rng: &mut impl rand::Rng, alphabet: &[u8], max_len: usize) -> Vec<u8> {
    let len = rng.random_range(0..max_len);
    (0..len)
        .map(|_| {
            if rng.random_ratio(1, 8) {
                rng.random()
            } else {
                alphabet[rng.random_range(0..alphabet.len())]
            }
        })
        .collect()
}
