//! Controllability and observability matrices and numerical rank.

use nalgebra::DMatrix;

/// `[B  AB  A^2 B ... A^(n-1) B]`; 0 x 0 if the sizes do not fit.
pub(crate) fn controllability(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    if a.ncols() != n || b.nrows() != n {
        return DMatrix::zeros(0, 0);
    }
    let m = b.ncols();
    let mut out = DMatrix::zeros(n, n * m);
    let mut block = b.clone();
    for k in 0..n {
        out.columns_mut(k * m, m).copy_from(&block);
        if k + 1 < n {
            block = a * &block;
        }
    }
    out
}

/// `[C; CA; CA^2; ...; CA^(n-1)]`; 0 x 0 if the sizes do not fit.
pub(crate) fn observability(a: &DMatrix<f64>, c: &DMatrix<f64>) -> DMatrix<f64> {
    let n = a.nrows();
    if a.ncols() != n || c.ncols() != n {
        return DMatrix::zeros(0, 0);
    }
    let p = c.nrows();
    let mut out = DMatrix::zeros(n * p, n);
    let mut block = c.clone();
    for k in 0..n {
        out.rows_mut(k * p, p).copy_from(&block);
        if k + 1 < n {
            block = &block * a;
        }
    }
    out
}

/// Numerical rank: the number of singular values above
/// `max(rows, cols) * eps * sigma_max` (the LAPACK / NumPy default).
///
/// 0 for an empty matrix, a zero matrix, or one with a non-finite entry (whose rank
/// is not defined).
pub fn rank(m: &DMatrix<f64>) -> usize {
    let size = m.nrows().max(m.ncols()) as f64;
    rank_with_tolerance(m, size * f64::EPSILON)
}

/// The number of singular values above `relative_tolerance * sigma_max`.
///
/// 0 for an empty matrix, a zero matrix, or one with a non-finite entry.
pub fn rank_with_tolerance(m: &DMatrix<f64>, relative_tolerance: f64) -> usize {
    if m.is_empty() || m.iter().any(|x| !x.is_finite()) {
        return 0;
    }
    let Some(svd) = m.clone().try_svd(false, false, f64::EPSILON, 10_000) else {
        return 0;
    };
    let sigma = &svd.singular_values;
    let largest = sigma.max();
    if largest <= 0.0 {
        return 0;
    }
    sigma
        .iter()
        .filter(|&&s| s > relative_tolerance * largest)
        .count()
}

/// Rank after scaling every non-zero column to unit length (rank-preserving in
/// exact arithmetic; it evens out the growth of `A^k B` with k).
pub(crate) fn column_scaled_rank(m: &DMatrix<f64>) -> usize {
    let mut scaled = m.clone();
    for mut column in scaled.column_iter_mut() {
        let norm = column.norm();
        if norm > 0.0 && norm.is_finite() {
            column /= norm;
        }
    }
    rank(&scaled)
}
