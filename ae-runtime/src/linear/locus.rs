//! A root locus: the eigenvalues of a linear model as one parameter sweeps.

use nalgebra::Complex;

/// The eigenvalues (in the order [`super::LinearModel::eigenvalues`] gives them) at each
/// value of `parameter`.
#[derive(Debug, Clone, PartialEq)]
pub struct RootLocus {
    /// `instance.parameter`.
    pub parameter: String,
    pub values: Vec<f64>,
    pub eigenvalues: Vec<Vec<Complex<f64>>>,
}

impl RootLocus {
    /// Of every eigenvalue at every value, the largest real part: where the locus
    /// leaves the left half plane it turns positive.
    pub fn largest_real_part(&self) -> Vec<f64> {
        self.eigenvalues
            .iter()
            .map(|set| set.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max))
            .collect()
    }
}
