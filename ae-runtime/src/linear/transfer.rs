//! The transfer function of one input-output pair in factored (pole-zero-gain) form,
//! as MATLAB's `zpk` and the EASY5 transfer-function printout give it; the method is
//! described at [`TransferFunction`].

use std::fmt;

use nalgebra::{Complex, DMatrix, DVector, RowDVector};

use super::format::{easy5_number, fortran_g};
use super::modes::{self, group_modes, Mode};
use super::{check_finite, check_shape, LinearError, LinearModel, SampledLinearModel};

/// A Markov parameter `c A^(k-1) b` counts as zero when it is within
/// `MARKOV_ULPS * k * n * eps * (|c| |A|^(k-1) |b|)` of zero: a multiple of the
/// worst-case rounding error of computing it (absolute values taken entry by entry,
/// so that the bound follows the model's own scaling, ft against rad).
const MARKOV_ULPS: f64 = 100.0;

/// A root within `POINT_TOL` times the largest root modulus (or 1 for z) of the
/// point where [`TransferFunction::dc_gain`] is taken counts as lying on it: an
/// integrator's computed eigenvalue is only zero to within the eigensolver's
/// backward error, relative to the size of A, and a double root (a washout behind a
/// differentiating path: two zeros at the origin) only to about `sqrt(eps)`, which
/// splits it into `+-3.5e-8` in demo 2's yaw loop. `1e-6` lies above both and far
/// below any root a flight model puts near the origin on purpose.
const POINT_TOL: f64 = 1e-6;

/// `G = gain * prod(x - zeros) / prod(x - poles)` from `input` to `output`, with `x`
/// the Laplace variable `s` of a continuous model or the `z` of a sampled one
/// (`tau`, the sample interval, is `Some` then).
///
/// Zeros and poles are ordered as the eigenvalue table: by |real part|, each
/// complex pair with the positive imaginary part first.
///
/// ```text
/// G(s) = k (s - z_1) ... (s - z_m) / ((s - p_1) ... (s - p_n))
/// ```
///
/// The poles are all n eigenvalues of A, uncancelled (EASY5 lists every pole: a mode
/// the input cannot reach or the output cannot see appears as a pole and as a zero).
/// The zeros are the invariant zeros of the single-input single-output system
/// `(A, b, c, d)`: the finite `s` at which the system matrix
///
/// ```text
/// [ A - s I   b ]
/// [    c      d ]
/// ```
///
/// loses rank, `m = n - r` of them for relative degree `r`. `k` (the `gain`) is the
/// leading coefficient of the numerator (MATLAB's zpk `k`, the high-frequency gain
/// factor), the first non-zero Markov parameter: `d` when `d != 0` (taken as given:
/// an exact linearisation gives structural zeros exactly), else `c A^(r-1) b` for the
/// first r at which `|c A^(r-1) b|` exceeds `100 r n eps (|c| |A|^(r-1) |b|)`, a
/// multiple of its rounding error (absolute values entry by entry, so that the test
/// follows the model's own scaling).
///
/// The zeros are not found as roots of a numerator polynomial (ill-conditioned beyond
/// a few states), nor as the finite eigenvalues of the full pencil: that would need a
/// threshold to tell its r + 1 infinite eigenvalues (a Jordan block at infinity, whose
/// computed values perturbation theory lets scatter to `|s| ~ eps^(-1/(r+1))`, about
/// 1e4 for r = 3; faer's QZ returned one at 3e13 for an r = 3 test) from a large
/// genuine zero. Instead the r "infinite zeros" are deflated first, as in the
/// reduction of Emami-Naeini and Van Dooren (1982) for one input and one output: the
/// zero dynamics live on `V = ker [c; c A; ...; c A^(r-1)]` (the states whose output
/// and first r - 1 derivatives vanish), and with `N` an orthonormal basis of `V` (from
/// an SVD) they are the finite eigenvalues of the (n - r + 1) pencil
///
/// ```text
/// [ N' A N   N' b ]       [ I  0 ]
/// [ c A^r N   k   ]  - s  [ 0  0 ]
/// ```
///
/// (`x = N xi` in V, `u` the input that holds the r-th output derivative
/// `c A^r x + k u` at zero; for r = 0, `N = I` and the last row is `[c  d]`). That
/// pencil has exactly one infinite eigenvalue, a simple one (k != 0), which the QZ
/// algorithm (faer's generalized eigensolver) returns with `beta` zero or within
/// rounding of it and which is dropped: the count n - r is never lost or doubled, and
/// nothing is divided by k. The basis being orthonormal, the reduction does not
/// amplify errors: a zero at the origin (a washout) comes out within rounding of 0.
/// A repeated zero is, like a repeated eigenvalue, only found to about `sqrt(eps)`.
#[derive(Debug, Clone, PartialEq)]
pub struct TransferFunction {
    pub input: String,
    pub output: String,
    /// The leading coefficient of the numerator (MATLAB's zpk `k`); 0 for a pair with
    /// no path from input to output, which then has no zeros.
    pub gain: f64,
    pub zeros: Vec<Complex<f64>>,
    pub poles: Vec<Complex<f64>>,
    /// `None` for a transfer function in `s`; the sample interval for one in `z`.
    pub tau: Option<f64>,
}

impl TransferFunction {
    /// The variable's name: `s`, or `z` for a sampled model.
    fn variable(&self) -> &'static str {
        if self.tau.is_some() {
            "z"
        } else {
            "s"
        }
    }

    /// `G(x)` from the factored form; infinite (or NaN) at a pole.
    pub fn at(&self, x: Complex<f64>) -> Complex<f64> {
        let numerator = self
            .zeros
            .iter()
            .fold(Complex::new(self.gain, 0.0), |g, z| g * (x - z));
        self.poles.iter().fold(numerator, |g, p| g / (x - p))
    }

    /// The steady-state gain: `G(0)` in `s`, `G(1)` in `z`, as the limit there. Roots
    /// on that point (within `1e-6` of the largest root modulus: the rounding of an
    /// integrator's computed eigenvalue, or of a double root) cancel in pairs, a zero against a pole: a
    /// washout in series with an integrator has a finite DC gain. `None` when poles
    /// remain there (the DC gain is infinite); `Some(0.0)` when zeros remain.
    pub fn dc_gain(&self) -> Option<f64> {
        let point = Complex::new(if self.tau.is_some() { 1.0 } else { 0.0 }, 0.0);
        let scale = self.scale();
        let on = |r: &&Complex<f64>| (*r - point).norm() <= POINT_TOL * scale;
        let (zeros_on, poles_on) = (
            self.zeros.iter().filter(on).count(),
            self.poles.iter().filter(on).count(),
        );
        if self.gain == 0.0 || zeros_on > poles_on {
            return Some(0.0);
        }
        if poles_on > zeros_on {
            return None;
        }
        let off = |r: &&Complex<f64>| !on(r);
        let numerator = self
            .zeros
            .iter()
            .filter(off)
            .fold(Complex::new(self.gain, 0.0), |g, z| g * (point - z));
        let g = self
            .poles
            .iter()
            .filter(off)
            .fold(numerator, |g, p| g / (point - p));
        // The roots come in conjugate pairs: the imaginary part is rounding.
        Some(g.re)
    }

    /// Numerator coefficients, highest power first: `gain` times the monic
    /// polynomial with the zeros as roots.
    pub fn numerator(&self) -> Vec<f64> {
        polynomial(&self.zeros)
            .into_iter()
            .map(|a| self.gain * a)
            .collect()
    }

    /// Denominator coefficients, highest power first (monic: the characteristic
    /// polynomial of A).
    pub fn denominator(&self) -> Vec<f64> {
        polynomial(&self.poles)
    }

    /// The largest root modulus (and 1 in z), the scale of "at the origin".
    fn scale(&self) -> f64 {
        let unit = if self.tau.is_some() { 1.0 } else { 0.0 };
        self.zeros
            .iter()
            .chain(&self.poles)
            .fold(unit, |m, r| m.max(r.norm()))
    }

    /// The factors of `roots` as MATLAB's zpk prints them: `s` for a root at the
    /// origin (within `POINT_TOL` of the scale), `(s + 2)` for a real one,
    /// `(s^2 + 0.2 s + 4)` for a complex pair.
    fn factors(&self, roots: &[Complex<f64>]) -> Vec<String> {
        let x = self.variable();
        let scale = self.scale();
        group_modes(roots, scale)
            .iter()
            .map(|group| {
                let mode = group.mode;
                if group.second.is_some() {
                    let wn = mode.natural_frequency;
                    format!(
                        "({x}^2 {} {x} + {})",
                        signed(-2.0 * mode.real),
                        short(wn * wn)
                    )
                } else if mode.real.abs() <= POINT_TOL * scale {
                    x.to_string()
                } else {
                    format!("({x} {})", signed(-mode.real))
                }
            })
            .collect()
    }

    /// `k (s + 2) / ((s + 1) (s + 4))` on one line, numbers as [`short`].
    fn factored(&self) -> String {
        if self.gain == 0.0 {
            return "0".into();
        }
        let mut numerator = vec![short(self.gain)];
        numerator.extend(self.factors(&self.zeros));
        let numerator = numerator.join(" ");
        let denominator = self.factors(&self.poles);
        match denominator.len() {
            0 => numerator,
            1 => format!("{numerator} / {}", denominator.join(" ")),
            _ => format!("{numerator} / ({})", denominator.join(" ")),
        }
    }
}

/// `+ 2` or `- 2`, the number as [`short`] prints it.
fn signed(value: f64) -> String {
    let sign = if value < 0.0 { '-' } else { '+' };
    format!("{sign} {}", short(value.abs()))
}

/// Fortran `1PG` with five significant figures (six in E notation), without trailing
/// zeros (`2`, `0.2`, `7.26641E-03`, `1E-04`), for the factored form.
fn short(value: f64) -> String {
    let text = fortran_g(value, 5);
    let (mantissa, exponent) = match text.split_once('E') {
        Some((m, e)) => (m, format!("E{e}")),
        None => (text.as_str(), String::new()),
    };
    if !mantissa.contains('.') {
        return text;
    }
    let trimmed = mantissa.trim_end_matches('0').trim_end_matches('.');
    format!("{trimmed}{exponent}")
}

/// The monic polynomial with `roots`, highest power first. Expanded in complex
/// arithmetic; the roots come in conjugate pairs, so the real parts are kept.
fn polynomial(roots: &[Complex<f64>]) -> Vec<f64> {
    let mut coefficients = vec![Complex::new(1.0, 0.0)];
    for &root in roots {
        // (x - root) * p(x): shift up one power, subtract root * p.
        let mut next = coefficients.clone();
        next.push(Complex::new(0.0, 0.0));
        for (k, &a) in coefficients.iter().enumerate() {
            next[k + 1] -= root * a;
        }
        coefficients = next;
    }
    coefficients.into_iter().map(|a| a.re).collect()
}

/// One row per root (a pair as two rows): REAL, IMAGINARY, then NATURAL FREQ and
/// DAMPING RATIO in s or |Z| in z, numbers as the eigenvalue table prints them.
fn root_table(roots: &[Complex<f64>], sampled: bool) -> String {
    let headings: &[&str] = if sampled {
        &["REAL", "IMAGINARY", "|Z|"]
    } else {
        &["REAL", "IMAGINARY", "NATURAL FREQ", "DAMPING RATIO"]
    };
    let row = |values: &[f64]| -> String {
        let cells: String = values
            .iter()
            .map(|&v| format!("{:>15}", easy5_number(v)))
            .collect();
        format!("  {cells}\n")
    };
    let mut out = format!(
        "  {}\n",
        headings
            .iter()
            .map(|h| format!("{h:>15}"))
            .collect::<String>()
    );
    for r in roots {
        if sampled {
            out.push_str(&row(&[r.re, r.im, r.norm()]));
        } else {
            let mode = Mode::from_eigenvalue(*r);
            out.push_str(&row(&[
                r.re,
                r.im,
                mode.natural_frequency,
                mode.damping_ratio,
            ]));
        }
    }
    out
}

impl fmt::Display for TransferFunction {
    /// The factored form on one line, the gain, the DC gain, and the tables of the
    /// zeros and of the poles (every root listed).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let variable = match self.tau {
            Some(tau) => format!("z, TAU = {tau}"),
            None => "s".into(),
        };
        writeln!(
            f,
            "TRANSFER FUNCTION {} / {}  ({variable})",
            self.output, self.input
        )?;
        writeln!(f, "  G({}) = {}", self.variable(), self.factored())?;
        writeln!(f, "  GAIN    = {}", easy5_number(self.gain))?;
        let dc = self.dc_gain().map_or("Infinity".into(), easy5_number);
        writeln!(f, "  DC GAIN = {dc}")?;
        for (title, roots) in [("ZEROS", &self.zeros), ("POLES", &self.poles)] {
            writeln!(f, "\n  {title} ({})", roots.len())?;
            f.write_str(&root_table(roots, self.tau.is_some()))?;
        }
        Ok(())
    }
}

/// The position of `name` (case-insensitive, as in frequency responses) among the
/// `count` signals `names` labels.
fn index_of(
    names: &[String],
    count: usize,
    name: &str,
    kind: &'static str,
) -> Result<usize, LinearError> {
    names
        .iter()
        .take(count)
        .position(|n| n.eq_ignore_ascii_case(name))
        .ok_or_else(|| LinearError::UnknownSignal {
            kind,
            name: name.to_string(),
            known: names.join(", "),
        })
}

/// Column `input` of `b`, row `output` of `c` and entry of `d`.
fn siso(
    (b, c, d): (&DMatrix<f64>, &DMatrix<f64>, &DMatrix<f64>),
    (inputs, outputs): (&[String], &[String]),
    (input, output): (&str, &str),
) -> Result<(DVector<f64>, RowDVector<f64>, f64), LinearError> {
    let j = index_of(inputs, b.ncols(), input, "input")?;
    let i = index_of(outputs, c.nrows(), output, "output")?;
    Ok((b.column(j).into_owned(), c.row(i).into_owned(), d[(i, j)]))
}

/// The gain and the invariant zeros of `(a, b, c, d)`, by the deflation described at
/// [`TransferFunction`]; `a` is square with the sizes of `b` and `c`, all finite.
fn gain_and_zeros(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    c: &RowDVector<f64>,
    d: f64,
) -> Result<(f64, Vec<Complex<f64>>), LinearError> {
    let n = a.nrows();
    // `d` is data, not computed here: any non-zero value is a feedthrough (an exact
    // linearisation gives structural zeros exactly).
    let (r, gain, output_rows, constraint) = if d != 0.0 {
        (0, d, Vec::new(), c.clone())
    } else {
        match relative_degree(a, b, c) {
            Some(found) => found,
            // No path from input to output: G = 0.
            None => return Ok((0.0, Vec::new())),
        }
    };
    if r == n {
        return Ok((gain, Vec::new()));
    }
    let basis = if r == 0 {
        DMatrix::identity(n, n)
    } else {
        null_space(&output_rows, n)?
    };
    let m = n - r;
    // The pencil (P, E) of the zero dynamics, (m + 1) x (m + 1).
    let mut p = DMatrix::zeros(m + 1, m + 1);
    p.view_mut((0, 0), (m, m))
        .copy_from(&(basis.transpose() * a * &basis));
    p.view_mut((0, m), (m, 1))
        .copy_from(&(basis.transpose() * b));
    p.view_mut((m, 0), (1, m))
        .copy_from(&(&constraint * &basis));
    p[(m, m)] = gain;
    let finite = finite_eigenvalues(&p, m)?;
    let order: Vec<Complex<f64>> = group_modes(&finite, p.norm())
        .iter()
        .flat_map(|g| std::iter::once(g.first).chain(g.second))
        .map(|k| finite[k])
        .collect();
    Ok((gain, order))
}

/// r, `c A^(r-1) b`, the rows `c, c A, ..., c A^(r-1)` and the row `c A^r`.
type Degree = (usize, f64, Vec<RowDVector<f64>>, RowDVector<f64>);

/// Relative degree r (the first k with `c A^(k-1) b` not zero within rounding), that
/// Markov parameter, the rows `c, c A, ..., c A^(r-1)` and `c A^r`; `None` if all n
/// Markov parameters vanish (then G = 0: the numerator has degree below 0).
fn relative_degree(a: &DMatrix<f64>, b: &DVector<f64>, c: &RowDVector<f64>) -> Option<Degree> {
    let n = a.nrows();
    let (a_abs, b_abs) = (a.abs(), b.abs());
    let (mut row, mut row_abs) = (c.clone(), c.abs());
    let mut rows = Vec::with_capacity(n);
    for k in 1..=n {
        let markov = row.dot(&b.transpose());
        let bound = row_abs.dot(&b_abs.transpose());
        let tolerance = MARKOV_ULPS * (k * n) as f64 * f64::EPSILON * bound;
        let next = &row * a;
        rows.push(row);
        if markov.abs() > tolerance {
            return Some((k, markov, rows, next));
        }
        row = next;
        row_abs = &row_abs * &a_abs;
    }
    None
}

/// An orthonormal basis (n x (n - r)) of the vectors orthogonal to the r `rows`, from
/// the SVD (the rows scaled to unit length first: the kernel is unchanged and the
/// powers of A no longer swamp c).
fn null_space(rows: &[RowDVector<f64>], n: usize) -> Result<DMatrix<f64>, LinearError> {
    let r = rows.len();
    let scaled = faer::Mat::<f64>::from_fn(r, n, |i, j| {
        let norm = rows[i].norm();
        if norm > 0.0 {
            rows[i][j] / norm
        } else {
            0.0
        }
    });
    let svd = scaled
        .svd()
        .map_err(|e| LinearError::Eigen(format!("SVD of the output rows: {e:?}")))?;
    // Singular values come in nonincreasing order: the last n - r right singular
    // vectors span the kernel of a rank-r matrix.
    let v = svd.V();
    Ok(DMatrix::from_fn(n, n - r, |i, k| v[(i, r + k)]))
}

/// The `m` finite generalized eigenvalues of `(p, diag(I_m, 0))`: all but the one
/// nearest infinity (smallest `|beta| / |(alpha, beta)|`), which the pencil has
/// exactly once.
fn finite_eigenvalues(p: &DMatrix<f64>, m: usize) -> Result<Vec<Complex<f64>>, LinearError> {
    let size = m + 1;
    let pencil = faer::Mat::<f64>::from_fn(size, size, |i, j| p[(i, j)]);
    let e = faer::Mat::<f64>::from_fn(size, size, |i, j| if i == j && i < m { 1.0 } else { 0.0 });
    let gevd = pencil
        .generalized_eigen(&e)
        .map_err(|err| LinearError::Eigen(format!("QZ of the zero pencil: {err:?}")))?;
    let (alpha, beta) = (gevd.S_a().column_vector(), gevd.S_b().column_vector());
    let finiteness = |k: usize| {
        let (a, b) = (alpha[k].norm(), beta[k].norm());
        let size = a.hypot(b);
        if size > 0.0 {
            b / size
        } else {
            0.0
        }
    };
    let infinite = (0..size)
        .min_by(|&j, &k| finiteness(j).total_cmp(&finiteness(k)))
        .unwrap_or(0);
    let zeros: Vec<Complex<f64>> = (0..size)
        .filter(|&k| k != infinite)
        .map(|k| alpha[k] / beta[k])
        .collect();
    if let Some(bad) = zeros.iter().find(|z| !z.is_finite()) {
        return Err(LinearError::Eigen(format!(
            "the zero pencil has more than one infinite eigenvalue ({bad})"
        )));
    }
    Ok(zeros)
}

impl LinearModel {
    /// The transfer function from `input` to `output` (names as in the model): all
    /// eigenvalues of A as poles, the invariant zeros of the pair and the gain (see
    /// [`TransferFunction`] for the method).
    pub fn transfer_function(
        &self,
        input: &str,
        output: &str,
    ) -> Result<TransferFunction, LinearError> {
        self.check()?;
        let (b, c, d) = siso(
            (&self.b, &self.c, &self.d),
            (&self.input_names, &self.output_names),
            (input, output),
        )?;
        let poles = self.eigen_decomposition()?.values;
        let (gain, zeros) = gain_and_zeros(&self.a, &b, &c, d)?;
        Ok(TransferFunction {
            input: input.to_string(),
            output: output.to_string(),
            gain,
            zeros,
            poles,
            tau: None,
        })
    }
}

impl SampledLinearModel {
    /// The transfer function in `z` from `input` to `output`: the eigenvalues of F as
    /// poles (deadbeat ones exactly 0, as [`SampledLinearModel::z_eigenvalues`] gives
    /// them), the invariant zeros of `(F, g, c, d)` and the gain.
    pub fn transfer_function(
        &self,
        input: &str,
        output: &str,
    ) -> Result<TransferFunction, LinearError> {
        let n = self.f.nrows();
        if self.f.ncols() != n {
            return Err(LinearError::NotSquare {
                rows: n,
                cols: self.f.ncols(),
            });
        }
        let (m, p) = (self.g.ncols(), self.c.nrows());
        check_shape("G", &self.g, n, m)?;
        check_shape("C", &self.c, p, n)?;
        check_shape("D", &self.d, p, m)?;
        for (name, matrix) in [
            ("F", &self.f),
            ("G", &self.g),
            ("C", &self.c),
            ("D", &self.d),
        ] {
            check_finite(name, matrix)?;
        }
        let (g, c, d) = siso(
            (&self.g, &self.c, &self.d),
            (&self.input_names, &self.output_names),
            (input, output),
        )?;
        let poles = self.z_eigenvalues();
        if poles.len() != n {
            // z_eigenvalues hides why the eigensolver failed; ask it again.
            modes::decompose(&self.f)?;
            return Err(LinearError::Eigen("no eigenvalues of F".into()));
        }
        let (gain, zeros) = gain_and_zeros(&self.f, &g, &c, d)?;
        Ok(TransferFunction {
            input: input.to_string(),
            output: output.to_string(),
            gain,
            zeros,
            poles,
            tau: Some(self.tau),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(a: &[f64], b: &[f64], c: &[f64], d: f64) -> LinearModel {
        let n = b.len();
        LinearModel {
            a: DMatrix::from_row_slice(n, n, a),
            b: DMatrix::from_row_slice(n, 1, b),
            c: DMatrix::from_row_slice(1, n, c),
            d: DMatrix::from_element(1, 1, d),
            state_names: (0..n).map(|k| format!("x{k}")).collect(),
            input_names: vec!["u".into()],
            output_names: vec!["y".into()],
            frozen_states: Vec::new(),
        }
    }

    fn tf(gain: f64, zeros: &[f64], poles: &[f64], tau: Option<f64>) -> TransferFunction {
        let complex = |v: &[f64]| v.iter().map(|&x| Complex::new(x, 0.0)).collect();
        TransferFunction {
            input: "u".into(),
            output: "y".into(),
            gain,
            zeros: complex(zeros),
            poles: complex(poles),
            tau,
        }
    }

    #[test]
    fn a_mode_the_input_cannot_reach_is_a_pole_and_a_zero() {
        // Expected (by hand): x1' = -x1 + u, x2' = -2 x2, y = x1 + x2: G = 1 / (s + 1),
        // listed with every pole as (s + 2) / ((s + 1)(s + 2)): zero -2, gain c b = 1.
        let m = model(&[-1.0, 0.0, 0.0, -2.0], &[1.0, 0.0], &[1.0, 1.0], 0.0);
        let g = m.transfer_function("u", "y").unwrap();
        assert_eq!(g.gain, 1.0);
        assert_eq!(g.zeros.len(), 1);
        assert!((g.zeros[0] - Complex::new(-2.0, 0.0)).norm() < 1e-15);
        assert_eq!(g.poles.len(), 2);
        assert!((g.dc_gain().unwrap() - 1.0).abs() < 1e-15);
    }

    #[test]
    fn no_path_from_input_to_output_is_a_zero_gain() {
        // Expected: y = x2 sees nothing of u (every Markov parameter is exactly 0), so
        // G = 0: gain 0, no zeros, both poles kept, DC gain 0.
        let m = model(&[-1.0, 0.0, 0.0, -2.0], &[1.0, 0.0], &[0.0, 1.0], 0.0);
        let g = m.transfer_function("u", "y").unwrap();
        assert_eq!((g.gain, g.zeros.len(), g.poles.len()), (0.0, 0, 2));
        assert_eq!(g.dc_gain(), Some(0.0));
        assert!(g.to_string().contains("G(s) = 0\n"), "{g}");
        assert_eq!(g.numerator(), vec![0.0]);
    }

    #[test]
    fn a_chain_of_lags_has_no_zeros() {
        // Expected: three unit lags in series, G = 2 / (s + 1)^3 (relative degree 3 = n):
        // gain c A^2 b = 2, no zeros, denominator s^3 + 3 s^2 + 3 s + 1.
        let m = model(
            &[-1.0, 0.0, 0.0, 1.0, -1.0, 0.0, 0.0, 1.0, -1.0],
            &[1.0, 0.0, 0.0],
            &[0.0, 0.0, 2.0],
            0.0,
        );
        let g = m.transfer_function("u", "y").unwrap();
        assert_eq!(g.gain, 2.0);
        assert!(g.zeros.is_empty());
        // A triple eigenvalue: the solver finds it to about eps^(1/3).
        for (got, want) in g.denominator().iter().zip([1.0, 3.0, 3.0, 1.0]) {
            assert!((got - want).abs() < 1e-9, "{:?}", g.denominator());
        }
        assert!((g.dc_gain().unwrap() - 2.0).abs() < 1e-9);
    }

    #[test]
    fn dc_gain_is_the_limit_at_the_origin() {
        // Expected (by hand): 1/s is infinite at 0; s / (s (s + 1)) tends to 1;
        // s / (s + 1) is 0 there; 3 (s + 2) / ((s + 1)(s + 3)) is 2; in z the point is
        // z = 1: 0.1 / (z - 1) is infinite, 0.1 / (z - 0.9) is 1.
        assert_eq!(tf(1.0, &[], &[0.0], None).dc_gain(), None);
        assert_eq!(tf(1.0, &[0.0], &[0.0, -1.0], None).dc_gain(), Some(1.0));
        assert_eq!(tf(1.0, &[0.0], &[-1.0], None).dc_gain(), Some(0.0));
        assert_eq!(tf(3.0, &[-2.0], &[-1.0, -3.0], None).dc_gain(), Some(2.0));
        assert_eq!(tf(0.1, &[], &[1.0], Some(0.1)).dc_gain(), None);
        let g = tf(0.1, &[], &[0.9], Some(0.1)).dc_gain().unwrap();
        assert!((g - 1.0).abs() < 1e-15);
        // An integrator's eigenvalue within rounding of 0 is still on the origin.
        assert_eq!(tf(1.0, &[], &[1e-17, -1.0], None).dc_gain(), None);
        // G(s) itself, from the factors.
        let g = tf(3.0, &[-2.0], &[-1.0, -3.0], None).at(Complex::new(0.0, 1.0));
        let want: Complex<f64> =
            3.0 * Complex::new(2.0, 1.0) / (Complex::new(1.0, 1.0) * Complex::new(3.0, 1.0));
        assert!((g - want).norm() < 1e-15);
    }

    #[test]
    fn the_polynomials_and_the_printout() {
        // Expected (by hand): 2 (s + 1)(s^2 + 2 s + 5) = 2 s^3 + 6 s^2 + 14 s + 10, and
        // (s + 2) s = s^2 + 2 s.
        let mut g = tf(2.0, &[-1.0], &[0.0, -2.0], None);
        g.zeros
            .extend([Complex::new(-1.0, 2.0), Complex::new(-1.0, -2.0)]);
        assert_eq!(g.numerator(), vec![2.0, 6.0, 14.0, 10.0]);
        assert_eq!(g.denominator(), vec![1.0, 2.0, 0.0]);
        let shown = g.to_string();
        assert!(
            shown.contains("G(s) = 2 (s + 1) (s^2 + 2 s + 5) / (s (s + 2))"),
            "{shown}"
        );
        assert!(shown.contains("DC GAIN = Infinity"), "{shown}");
        assert!(
            shown.contains("ZEROS (3)") && shown.contains("POLES (2)"),
            "{shown}"
        );
        assert_eq!(short(1e-4), "1E-04");
        assert_eq!(short(-0.25), "-0.25");
        assert_eq!(short(400.0), "400");
        assert_eq!(signed(-7.266407e-3), "- 7.26641E-03");
    }

    #[test]
    fn a_sampled_delay_has_its_deadbeat_pole_exactly_at_zero() {
        // Expected (by hand, as in the margins test of `frequency`): an integrator held
        // over tau behind one sample of delay, L(z) = tau / (z (z - 1)): gain tau (c F g,
        // relative degree 2), no zeros, poles 0 (exactly, deadbeat) and 1, DC gain
        // infinite.
        let tau = 0.1;
        let sampled = super::super::frequency::delayed_integrator(tau);
        let g = sampled.transfer_function("u", "y").unwrap();
        assert_eq!(g.gain, tau);
        assert!(g.zeros.is_empty());
        assert!(g.poles.contains(&Complex::new(0.0, 0.0)), "{:?}", g.poles);
        assert!(g.poles.iter().any(|p| (p - 1.0).norm() < 1e-15));
        assert_eq!(g.dc_gain(), None);
        assert!(g.to_string().contains("G(z) = 0.1 / (z (z - 1))"), "{g}");
        let e = sampled.transfer_function("w", "y").unwrap_err();
        assert!(matches!(
            e,
            LinearError::UnknownSignal { kind: "input", .. }
        ));
    }

    #[test]
    fn bad_models_are_errors() {
        let mut m = model(&[-1.0], &[1.0], &[1.0], 0.0);
        m.a[(0, 0)] = f64::NAN;
        assert!(matches!(
            m.transfer_function("u", "y"),
            Err(LinearError::NotFinite { matrix: "A", .. })
        ));
        let m = model(&[-1.0], &[1.0], &[1.0], 0.0);
        let e = m.transfer_function("U", "z").unwrap_err();
        assert_eq!(
            e.to_string(),
            "the linear model has no output named `z` (it has: y)"
        );
    }
}
