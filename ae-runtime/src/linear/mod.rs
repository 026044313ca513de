//! Linear models: A, B, C, D at an operating point, eigenvalues, modes, modal matrix,
//! controllability and observability, and the EASY5-style printout of all of them.
//!
//! The model code fills a [`LinearModel`]; this module only analyses it:
//!
//! ```text
//! dx/dt = A x + B u
//!     y = C x + D u
//! ```
//!
//! ```
//! use ae_runtime::linear::LinearModel;
//! use nalgebra::DMatrix;
//!
//! // A damped oscillator: wn = 2 rad/s, zeta = 0.1.
//! let model = LinearModel {
//!     a: DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -4.0, -0.4]),
//!     b: DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
//!     c: DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
//!     d: DMatrix::zeros(1, 1),
//!     state_names: vec!["x".into(), "v".into()],
//!     input_names: vec!["f".into()],
//!     output_names: vec!["x".into()],
//!     frozen_states: Vec::new(),
//! };
//! let modes = model.modes();
//! assert_eq!(modes.len(), 1);
//! assert!((modes[0].natural_frequency - 2.0).abs() < 1e-12);
//! assert!((modes[0].damping_ratio - 0.1).abs() < 1e-12);
//! assert_eq!(model.controllability_rank(), 2);
//! println!("{}", model.report());
//! ```

mod format;
mod frequency;
mod locus;
mod modes;
mod sampled;
mod structure;
mod transfer;

pub use format::{easy5_number, format_matrix, format_state_space, fortran_g, mode_table_of};
pub use frequency::{log_frequencies, FrequencyResponse, Margins};
pub use locus::RootLocus;
pub use modes::{participation_in, EigenDecomposition, Mode};
pub use sampled::{zero_order_hold, SampledBlocks, SampledLinearModel};
pub use structure::{rank, rank_with_tolerance};
pub use transfer::TransferFunction;

use nalgebra::{Complex, DMatrix};

/// Why a linear model could not be analysed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LinearError {
    /// The system matrix A is not square.
    #[error("system matrix A is {rows}x{cols}, not square")]
    NotSquare { rows: usize, cols: usize },
    /// B, C or D does not fit the sizes set by A and the other matrices.
    #[error("matrix {matrix} is {rows}x{cols}, expected {expected_rows}x{expected_cols}")]
    Dimension {
        matrix: &'static str,
        rows: usize,
        cols: usize,
        expected_rows: usize,
        expected_cols: usize,
    },
    /// An entry is NaN or infinite (1-based row and column, as printed).
    #[error("matrix {matrix} entry ({row}, {col}) is not finite ({value})")]
    NotFinite {
        matrix: &'static str,
        row: usize,
        col: usize,
        value: f64,
    },
    /// The eigenvalue iteration failed.
    #[error("eigendecomposition of A failed: {0}")]
    Eigen(String),
    /// A frequency response asked for a signal the model does not have.
    #[error("the linear model has no {kind} named `{name}` (it has: {known})")]
    UnknownSignal {
        kind: &'static str,
        name: String,
        known: String,
    },
    /// A pole lies on the frequency axis at a frequency asked for: the response is
    /// infinite there.
    #[error("the response is infinite at omega = {omega} rad/s: a pole lies there")]
    PoleOnAxis { omega: f64 },
    /// A frequency that is negative or not finite.
    #[error("frequency omega = {omega} rad/s: it must be finite and not negative")]
    BadFrequency { omega: f64 },
}

/// The state-space model `dx/dt = A x + B u`, `y = C x + D u` at an operating point,
/// with the names of the states, inputs and outputs (used as row and column labels).
#[derive(Debug, Clone, PartialEq)]
pub struct LinearModel {
    /// System matrix, n x n.
    pub a: DMatrix<f64>,
    /// Control matrix, n x m.
    pub b: DMatrix<f64>,
    /// Output matrix, p x n.
    pub c: DMatrix<f64>,
    /// Feedthrough matrix, p x m.
    pub d: DMatrix<f64>,
    /// n names; missing names are printed as `x<k>`.
    pub state_names: Vec<String>,
    /// m names; missing names are printed as `u<k>`.
    pub input_names: Vec<String>,
    /// p names; missing names are printed as `y<k>`.
    pub output_names: Vec<String>,
    /// States left out of the analysis, each with the reason (printed in the report).
    pub frozen_states: Vec<String>,
}

impl LinearModel {
    /// Number of states n (rows of A).
    pub fn n_states(&self) -> usize {
        self.a.nrows()
    }

    /// Checks that A is square, B, C and D have matching sizes and every entry is finite.
    pub fn check(&self) -> Result<(), LinearError> {
        let n = self.a.nrows();
        if self.a.ncols() != n {
            return Err(LinearError::NotSquare {
                rows: n,
                cols: self.a.ncols(),
            });
        }
        let (m, p) = (self.b.ncols(), self.c.nrows());
        check_shape("B", &self.b, n, m)?;
        check_shape("C", &self.c, p, n)?;
        check_shape("D", &self.d, p, m)?;
        for (name, matrix) in [
            ("A", &self.a),
            ("B", &self.b),
            ("C", &self.c),
            ("D", &self.d),
        ] {
            check_finite(name, matrix)?;
        }
        Ok(())
    }

    /// Eigenvalues, eigenvectors and modes of A, in the order EASY5 prints them.
    ///
    /// Fails if A is not square, has a non-finite entry, or the QR iteration fails.
    pub fn eigen_decomposition(&self) -> Result<EigenDecomposition, LinearError> {
        modes::decompose(&self.a)
    }

    /// Eigenvalues of A ordered by |real part| ascending, each complex pair with the
    /// positive imaginary part first.
    ///
    /// Empty if the decomposition fails (see [`LinearModel::eigen_decomposition`]
    /// for the reason).
    pub fn eigenvalues(&self) -> Vec<Complex<f64>> {
        self.eigen_decomposition()
            .map(|e| e.values)
            .unwrap_or_default()
    }

    /// One [`Mode`] per real eigenvalue and per complex-conjugate pair, ordered by
    /// |real part| ascending as in the EASY5 eigenvalue table.
    ///
    /// Empty if the decomposition fails.
    pub fn modes(&self) -> Vec<Mode> {
        self.eigen_decomposition()
            .map(|e| e.modes)
            .unwrap_or_default()
    }

    /// The modal (T) matrix: column k is the eigenvector of `eigenvalues()[k]`,
    /// scaled so that its largest component (in modulus) is exactly 1.
    ///
    /// Empty (0 x 0) if the decomposition fails.
    pub fn modal_matrix(&self) -> DMatrix<Complex<f64>> {
        self.eigen_decomposition()
            .map(|e| e.vectors)
            .unwrap_or_else(|_| DMatrix::zeros(0, 0))
    }

    /// The EASY5 eigenvalue table (MODE, REAL, IMAGINARY, NATURAL FREQ, DAMPING RATIO).
    ///
    /// If the decomposition fails the table is replaced by the reason.
    pub fn mode_table(&self) -> String {
        match self.eigen_decomposition() {
            Ok(e) => mode_table_of(&e.modes),
            Err(err) => format!("no eigenvalues: {err}\n"),
        }
    }

    /// The controllability matrix `[B  AB  A^2 B ... A^(n-1) B]`, n x (n m).
    ///
    /// Empty (0 x 0) if A is not square or B has not n rows.
    pub fn controllability(&self) -> DMatrix<f64> {
        structure::controllability(&self.a, &self.b)
    }

    /// The observability matrix `[C; CA; CA^2; ...; CA^(n-1)]`, (n p) x n.
    ///
    /// Empty (0 x 0) if A is not square or C has not n columns.
    pub fn observability(&self) -> DMatrix<f64> {
        structure::observability(&self.a, &self.c)
    }

    /// Rank of the controllability matrix; n means fully controllable.
    ///
    /// Each column is scaled to unit length before the SVD (this leaves the rank
    /// unchanged in exact arithmetic and keeps the powers of A from swamping B).
    pub fn controllability_rank(&self) -> usize {
        structure::column_scaled_rank(&self.controllability())
    }

    /// Rank of the observability matrix; n means fully observable (rows are scaled
    /// to unit length first, as for [`LinearModel::controllability_rank`]).
    pub fn observability_rank(&self) -> usize {
        structure::column_scaled_rank(&self.observability().transpose())
    }

    /// A printout of A, B, C, D with their labels, the eigenvalue table and the
    /// controllability and observability ranks.
    pub fn report(&self) -> String {
        let n = self.a.nrows();
        let (m, p) = (self.b.ncols(), self.c.nrows());
        let states = labels(&self.state_names, n, "x");
        let inputs = labels(&self.input_names, m, "u");
        let outputs = labels(&self.output_names, p, "y");
        let mut out = format!("LINEAR MODEL: {n} states, {m} inputs, {p} outputs\n");
        if let Err(err) = self.check() {
            out.push_str(&format!("WARNING: {err}\n"));
        }
        if !self.frozen_states.is_empty() {
            out.push_str(&format!("FROZEN: {}\n", self.frozen_states.join(", ")));
        }
        out.push('\n');
        out.push_str(&format_state_space(
            [
                "SYSTEM MATRIX - A",
                "CONTROL MATRIX - B",
                "OUTPUT MATRIX - C",
                "FEEDTHROUGH MATRIX - D",
            ],
            [&self.a, &self.b, &self.c, &self.d],
            &states,
            &inputs,
            &outputs,
        ));
        out.push_str("\nSYSTEM EIGENVALUES\n");
        out.push_str(&self.mode_table());
        let modal = self.modal_matrix();
        if modal.ncols() == n {
            // Column k is the eigenvector of eigenvalue k in `eigenvalues()` order.
            let columns: Vec<String> = (1..=n).map(|k| format!("EIG {k}")).collect();
            out.push('\n');
            out.push_str(&format_matrix(
                "MODAL MATRIX - T (REAL PARTS)",
                &modal.map(|z| z.re),
                &states,
                &columns,
            ));
            out.push('\n');
            out.push_str(&format_matrix(
                "MODAL MATRIX - T (IMAGINARY PARTS)",
                &modal.map(|z| z.im),
                &states,
                &columns,
            ));
        }
        out.push_str(&format!(
            "\nCONTROLLABILITY MATRIX RANK: {} of {n}\n",
            self.controllability_rank()
        ));
        out.push_str(&format!(
            "OBSERVABILITY MATRIX RANK: {} of {n}\n",
            self.observability_rank()
        ));
        out
    }
}

/// `names` padded to `len` with `<prefix><k>` (1-based) where a name is missing.
fn labels(names: &[String], len: usize, prefix: &str) -> Vec<String> {
    (0..len)
        .map(|k| {
            names
                .get(k)
                .cloned()
                .unwrap_or_else(|| format!("{prefix}{}", k + 1))
        })
        .collect()
}

fn check_shape(
    matrix: &'static str,
    m: &DMatrix<f64>,
    expected_rows: usize,
    expected_cols: usize,
) -> Result<(), LinearError> {
    if m.shape() == (expected_rows, expected_cols) {
        return Ok(());
    }
    Err(LinearError::Dimension {
        matrix,
        rows: m.nrows(),
        cols: m.ncols(),
        expected_rows,
        expected_cols,
    })
}

fn check_finite(matrix: &'static str, m: &DMatrix<f64>) -> Result<(), LinearError> {
    for row in 0..m.nrows() {
        for col in 0..m.ncols() {
            let value = m[(row, col)];
            if !value.is_finite() {
                return Err(LinearError::NotFinite {
                    matrix,
                    row: row + 1,
                    col: col + 1,
                    value,
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests;
