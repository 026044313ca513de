//! Eigenvalues and eigenvectors of A (faer's real nonsymmetric eigensolver), grouped
//! into modes: one per real eigenvalue, one per complex-conjugate pair.

use super::{check_finite, LinearError};
use nalgebra::{Complex, DMatrix};

/// An eigenvalue is taken as real when `|imag| <= REAL_TOL * |lambda| + floor`.
const REAL_TOL: f64 = 1e-9;
/// Two eigenvalues form a pair when `|l1 - conj(l2)| <= PAIR_TOL * |l1| + floor`.
const PAIR_TOL: f64 = 1e-6;
/// The absolute floor of both tolerances is `FLOOR_ULPS * eps * ||A||_F`: the
/// backward error of the eigensolver, below which an eigenvalue is only known to
/// be "near zero".
const FLOOR_ULPS: f64 = 100.0;

/// One mode of the linear model: a real eigenvalue or a complex-conjugate pair.
///
/// `lambda = real ± i imag` with `imag >= 0`; `natural_frequency = |lambda|` and
/// `damping_ratio = -real / |lambda|`, so a real negative root has damping 1 and a
/// real positive one -1. A zero eigenvalue (an integrator) has natural frequency 0
/// and damping ratio 0, as the EASY5 guide prints it (the 12-state lateral model of
/// example 3 lists its two integrators as `0.00000 0.00000 0.00000 0.00000`).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Mode {
    /// Real part of the eigenvalue (1/s).
    pub real: f64,
    /// Imaginary part, >= 0; 0 for a real eigenvalue (rad/s).
    pub imag: f64,
    /// |lambda| (rad/s).
    pub natural_frequency: f64,
    /// -real / |lambda|; 0 when lambda = 0.
    pub damping_ratio: f64,
}

impl Mode {
    /// The mode of eigenvalue `lambda` (and its conjugate): the sign of the
    /// imaginary part is dropped.
    pub fn from_eigenvalue(lambda: Complex<f64>) -> Mode {
        let (real, imag) = (lambda.re, lambda.im.abs());
        let natural_frequency = real.hypot(imag);
        let damping_ratio = if natural_frequency > 0.0 {
            -real / natural_frequency
        } else {
            0.0
        };
        Mode {
            real,
            imag,
            natural_frequency,
            damping_ratio,
        }
    }

    /// True for a complex-conjugate pair (an oscillatory mode).
    pub fn is_oscillatory(&self) -> bool {
        self.imag > 0.0
    }
}

/// Eigenvalues, eigenvectors and modes of A, all in the EASY5 order: modes by
/// |real part| ascending, each pair's eigenvalues with the positive imaginary part
/// first.
#[derive(Debug, Clone, PartialEq)]
pub struct EigenDecomposition {
    /// The n eigenvalues as computed (conjugates are not forced exact).
    pub values: Vec<Complex<f64>>,
    /// The modal matrix: column k is the eigenvector of `values[k]`, scaled so that
    /// its largest component is exactly 1.
    pub vectors: DMatrix<Complex<f64>>,
    /// One entry per real eigenvalue and per conjugate pair.
    pub modes: Vec<Mode>,
}

/// Participation of each state in the eigenvalue `lambda` of `a`: `|v_i w_i|`
/// (v the right and w the left eigenvector), scaled to sum to 1. Unlike the
/// eigenvector alone it does not depend on the states' units, so it says which part
/// of a model an eigenvalue comes from. Both vectors are found by inverse iteration
/// near `lambda`, so only that eigenvalue need be simple: the matrix may be defective
/// elsewhere (a sampled-data model's deadbeat states). `None` if `a` is not square or
/// the iteration breaks down.
pub fn participation_in(a: &DMatrix<f64>, lambda: Complex<f64>) -> Option<Vec<f64>> {
    let n = a.nrows();
    if a.ncols() != n || n == 0 {
        return None;
    }
    // A shift just off the eigenvalue keeps the factorisation regular.
    let scale = a.norm().max(1.0);
    let shift = lambda + Complex::new(1e-10 * scale, 1e-10 * scale);
    let iterate = |m: DMatrix<f64>| -> Option<nalgebra::DVector<Complex<f64>>> {
        let shifted = DMatrix::from_fn(n, n, |i, j| {
            let diagonal = if i == j {
                shift
            } else {
                Complex::new(0.0, 0.0)
            };
            Complex::new(m[(i, j)], 0.0) - diagonal
        });
        let lu = shifted.lu();
        let mut v = nalgebra::DVector::from_element(n, Complex::new(1.0, 0.0));
        for _ in 0..4 {
            v = lu.solve(&v)?;
            let norm = v.norm();
            if !(norm > 0.0 && norm.is_finite()) {
                return None;
            }
            v /= Complex::new(norm, 0.0);
        }
        Some(v)
    };
    let right = iterate(a.clone())?;
    let left = iterate(a.transpose())?;
    let products: Vec<f64> = (0..n).map(|i| (right[i] * left[i]).norm()).collect();
    let total: f64 = products.iter().sum();
    (total > 0.0 && total.is_finite()).then(|| products.iter().map(|p| p / total).collect())
}

/// A mode and the indices of its eigenvalues in the solver's output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ModeGroup {
    pub mode: Mode,
    /// The eigenvalue with imaginary part >= 0 (or the only one).
    pub first: usize,
    /// Its conjugate, for a pair.
    pub second: Option<usize>,
}

/// Decomposes A; see [`EigenDecomposition`].
pub(crate) fn decompose(a: &DMatrix<f64>) -> Result<EigenDecomposition, LinearError> {
    let (values, vectors) = raw_eigen(a)?;
    let groups = group_modes(&values, a.norm());
    let order: Vec<usize> = groups
        .iter()
        .flat_map(|g| std::iter::once(g.first).chain(g.second))
        .collect();
    let n = values.len();
    let mut modal = DMatrix::from_fn(n, n, |i, k| vectors[(i, order[k])]);
    for mut column in modal.column_iter_mut() {
        normalise_largest(column.as_mut_slice());
    }
    Ok(EigenDecomposition {
        values: order.iter().map(|&k| values[k]).collect(),
        vectors: modal,
        modes: groups.iter().map(|g| g.mode).collect(),
    })
}

/// Eigenvalues and the matching eigenvector columns.
type Eigenpairs = (Vec<Complex<f64>>, DMatrix<Complex<f64>>);

/// faer's eigendecomposition of a real square matrix, unordered.
fn raw_eigen(a: &DMatrix<f64>) -> Result<Eigenpairs, LinearError> {
    let n = a.nrows();
    if a.ncols() != n {
        return Err(LinearError::NotSquare {
            rows: n,
            cols: a.ncols(),
        });
    }
    check_finite("A", a)?;
    if n == 0 {
        return Ok((Vec::new(), DMatrix::zeros(0, 0)));
    }
    let matrix = faer::Mat::<f64>::from_fn(n, n, |i, j| a[(i, j)]);
    let evd = matrix
        .eigen()
        .map_err(|e| LinearError::Eigen(format!("{e:?}")))?;
    let s = evd.S().column_vector();
    let u = evd.U();
    let values = (0..n).map(|k| s[k]).collect();
    let vectors = DMatrix::from_fn(n, n, |i, k| u[(i, k)]);
    Ok((values, vectors))
}

/// Groups eigenvalues into modes and sorts them by |real part| ascending (then real
/// part, then imaginary part, so that ties come out in a fixed order).
///
/// An eigenvalue whose imaginary part is within rounding of zero is real. Each
/// complex one is paired with the nearest unpaired eigenvalue of opposite
/// imaginary sign if that is close enough to its conjugate; the pair's mode takes
/// the mean of the two (which are exact conjugates from a real Schur form, and
/// within rounding otherwise). `scale` is a norm of A, setting the absolute floor
/// of the tolerances.
pub(crate) fn group_modes(values: &[Complex<f64>], scale: f64) -> Vec<ModeGroup> {
    let floor = FLOOR_ULPS * f64::EPSILON * scale;
    let is_real = |z: Complex<f64>| z.im.abs() <= REAL_TOL * z.norm() + floor;
    let mut used = vec![false; values.len()];
    let mut groups = Vec::with_capacity(values.len());
    for i in 0..values.len() {
        if used[i] {
            continue;
        }
        used[i] = true;
        let zi = values[i];
        if is_real(zi) {
            groups.push(ModeGroup {
                mode: Mode::from_eigenvalue(Complex::new(zi.re, 0.0)),
                first: i,
                second: None,
            });
            continue;
        }
        let partner = nearest_conjugate(values, &used, i, &is_real)
            .filter(|&j| (values[j] - zi.conj()).norm() <= PAIR_TOL * zi.norm() + floor);
        let group = match partner {
            Some(j) => {
                used[j] = true;
                let zj = values[j];
                let mean = Complex::new(0.5 * (zi.re + zj.re), 0.5 * (zi.im.abs() + zj.im.abs()));
                let (first, second) = if zi.im > 0.0 { (i, j) } else { (j, i) };
                ModeGroup {
                    mode: Mode::from_eigenvalue(mean),
                    first,
                    second: Some(second),
                }
            }
            None => ModeGroup {
                mode: Mode::from_eigenvalue(zi),
                first: i,
                second: None,
            },
        };
        groups.push(group);
    }
    groups.sort_by(|g, h| {
        let (a, b) = (g.mode, h.mode);
        a.real
            .abs()
            .total_cmp(&b.real.abs())
            .then(a.real.total_cmp(&b.real))
            .then(a.imag.total_cmp(&b.imag))
    });
    groups
}

/// The unused, non-real eigenvalue of opposite imaginary sign nearest to conj(values[i]).
fn nearest_conjugate(
    values: &[Complex<f64>],
    used: &[bool],
    i: usize,
    is_real: &impl Fn(Complex<f64>) -> bool,
) -> Option<usize> {
    let target = values[i].conj();
    let sign = values[i].im.signum();
    (0..values.len())
        .filter(|&j| !used[j] && !is_real(values[j]) && values[j].im.signum() != sign)
        .min_by(|&j, &k| {
            let dj = (values[j] - target).norm();
            let dk = (values[k] - target).norm();
            dj.total_cmp(&dk)
        })
}

/// Divides `v` by its component of largest modulus (the first such one), making that
/// component exactly 1. A zero vector is left alone.
fn normalise_largest(v: &mut [Complex<f64>]) {
    let mut largest = 0;
    for (k, z) in v.iter().enumerate() {
        if z.norm() > v[largest].norm() {
            largest = k;
        }
    }
    let Some(&pivot) = v.get(largest) else {
        return;
    };
    if pivot.norm() == 0.0 {
        return;
    }
    for z in v.iter_mut() {
        *z /= pivot;
    }
    v[largest] = Complex::new(1.0, 0.0);
}
