//! Table lookup with linear interpolation and linear extrapolation (EASY5's EZAE0TB1):
//! several dependent variables share one independent variable.

/// Why a table was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TableError {
    #[error("table has {len} values, not a whole number of rows of {cols} columns")]
    Ragged { len: usize, cols: usize },
    #[error("independent variable not strictly increasing at row {row}: {prev} then {next}")]
    NotMonotone { row: usize, prev: f64, next: f64 },
    #[error("table value at row {row}, column {col} is not finite ({value})")]
    NotFinite { row: usize, col: usize, value: f64 },
    #[error("value {index} of a 2-D table is a grid size, a positive whole number, not {value}")]
    BadGridSize { index: usize, value: f64 },
    #[error("a 2-D table of this grid needs {expected} values, {given} were given")]
    WrongLength { expected: usize, given: usize },
    #[error("table has no rows: it needs at least one row of {cols} values (one row is constant)")]
    Empty { cols: usize },
    #[error(
        "independent variable at rows {} and {row} ({prev:?} then {next:?}): the spacing {:?} \
         or its reciprocal is not a finite number, so the table cannot be interpolated",
        row - 1, next - prev
    )]
    Spacing { row: usize, prev: f64, next: f64 },
    #[error(
        "column {col} from row {} to row {row} ({prev:?} then {next:?}): the slope overflows",
        row - 1
    )]
    Slope {
        row: usize,
        col: usize,
        prev: f64,
        next: f64,
    },
    #[error(
        "grid point {index} of independent variable {axis} ({prev:?} then {next:?}): the \
         spacing {:?} or its reciprocal is not a finite number, so the table cannot be \
         interpolated",
        next - prev
    )]
    GridSpacing {
        axis: usize,
        index: usize,
        prev: f64,
        next: f64,
    },
    #[error(
        "a 2-D table of {n1} x {n2} points for {functions} functions needs more values than \
         can be counted"
    )]
    TooLarge {
        n1: usize,
        n2: usize,
        functions: usize,
    },
}

/// Whether linear interpolation between `prev` and `next` is representable: the width
/// and its reciprocal are finite (1e308 to -1e308 overflows, a subnormal width has an
/// infinite reciprocal).
fn spacing_ok(prev: f64, next: f64) -> bool {
    let width = next - prev;
    width.is_finite() && (1.0 / width).is_finite()
}

/// Where a lookup falls in a [`Table1`]: the segment and the offset into it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    row: usize,
    dx: f64,
    inv_width: f64,
}

/// Rows of `[x, y_1, ..., y_n]`, x strictly increasing (the LO/LA `COF` layout).
///
/// One row means constant values (the data sheets' N = 0 or 1, where the array collapses
/// to one row); a table of no rows is refused, as is one whose breakpoints are too close
/// or too far apart to interpolate between in floating point.
#[derive(Debug, Clone, PartialEq)]
pub struct Table1 {
    cols: usize,
    data: Vec<f64>,
}

impl Table1 {
    /// `cols` is the number of columns including the independent variable.
    pub fn new(cols: usize, data: Vec<f64>) -> Result<Table1, TableError> {
        if cols == 0 || !data.len().is_multiple_of(cols) {
            return Err(TableError::Ragged {
                len: data.len(),
                cols,
            });
        }
        for (k, &value) in data.iter().enumerate() {
            if !value.is_finite() {
                return Err(TableError::NotFinite {
                    row: k / cols + 1,
                    col: k % cols + 1,
                    value,
                });
            }
        }
        if data.is_empty() {
            return Err(TableError::Empty { cols });
        }
        let rows: Vec<&[f64]> = data.chunks(cols).collect();
        for (k, pair) in rows.windows(2).enumerate() {
            let (above, below, row) = (pair[0], pair[1], k + 2);
            let (prev, next) = (above[0], below[0]);
            if next <= prev {
                return Err(TableError::NotMonotone { row, prev, next });
            }
            if !spacing_ok(prev, next) {
                return Err(TableError::Spacing { row, prev, next });
            }
            let inv_width = 1.0 / (next - prev);
            for col in 1..cols {
                let (prev, next) = (above[col], below[col]);
                if !((next - prev) * inv_width).is_finite() {
                    return Err(TableError::Slope {
                        row,
                        col: col + 1,
                        prev,
                        next,
                    });
                }
            }
        }
        Ok(Table1 { cols, data })
    }

    /// A table of zeros with one row: constant outputs of 0.
    pub fn zeros(cols: usize) -> Table1 {
        Table1 {
            cols,
            data: vec![0.0; cols],
        }
    }

    pub fn rows(&self) -> usize {
        self.data.len() / self.cols
    }

    pub fn cols(&self) -> usize {
        self.cols
    }

    /// Row-major values.
    pub fn data(&self) -> &[f64] {
        &self.data
    }

    fn x(&self, row: usize) -> f64 {
        self.data[row * self.cols]
    }

    /// NaN for a column the table does not have (never a panic).
    fn y(&self, row: usize, col: usize) -> f64 {
        if col >= self.cols {
            return f64::NAN;
        }
        self.data
            .get(row * self.cols + col)
            .copied()
            .unwrap_or(f64::NAN)
    }

    /// The segment in use at `x`, found once and shared by every column's lookup
    /// (generated code looks up all the columns of a table at one argument).
    pub fn locate(&self, x: f64) -> Segment {
        locate_on(self.rows(), |row| self.x(row), x)
    }

    /// Column `col` at the point `at` was located for.
    pub fn value_at(&self, at: Segment, col: usize) -> f64 {
        if self.rows() < 2 {
            return self.y(0, col);
        }
        self.y(at.row, col) + self.slope_at(at, col) * at.dx
    }

    /// d column `col` / dx at the point `at` was located for.
    pub fn slope_at(&self, at: Segment, col: usize) -> f64 {
        if self.rows() < 2 {
            return 0.0;
        }
        (self.y(at.row + 1, col) - self.y(at.row, col)) * at.inv_width
    }

    /// Dependent variable `col` (1-based as in the data sheets: column 1 is x) at `x`.
    pub fn value(&self, col: usize, x: f64) -> f64 {
        self.value_at(self.locate(x), col)
    }

    /// d value / dx: the slope of the segment in use (zero for a constant table).
    pub fn slope(&self, col: usize, x: f64) -> f64 {
        self.slope_at(self.locate(x), col)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table() -> Table1 {
        // y1 = 2x + 1 on [0, 1], then slope 4 on [1, 3]
        Table1::new(2, vec![0.0, 1.0, 1.0, 3.0, 3.0, 11.0]).unwrap()
    }

    #[test]
    fn interpolates_and_extrapolates_linearly() {
        let t = table();
        assert!((t.value(1, 0.5) - 2.0).abs() < 1e-15);
        assert!((t.value(1, 2.0) - 7.0).abs() < 1e-15);
        // beyond the ends: the end segments continue (EZAE0TB1 extrapolates)
        assert!((t.value(1, -1.0) - -1.0).abs() < 1e-15);
        assert!((t.value(1, 4.0) - 15.0).abs() < 1e-15);
        assert_eq!(t.slope(1, 0.5), 2.0);
        // A column the table does not have is NaN, not a panic.
        assert!(t.value(2, 0.5).is_nan() && t.slope(7, 0.5).is_nan());
        let at = t.locate(2.0);
        assert!((t.value_at(at, 1) - 7.0).abs() < 1e-15);
        assert_eq!(t.slope_at(at, 1), 4.0);
        assert_eq!(t.slope(1, 5.0), 4.0);
    }

    #[test]
    fn one_row_is_constant() {
        let t = Table1::new(3, vec![0.8, -0.5, 2.0]).unwrap();
        assert_eq!(t.value(2, 123.0), 2.0);
        assert_eq!(t.slope(2, 123.0), 0.0);
    }

    #[test]
    fn refuses_bad_tables() {
        assert_eq!(
            Table1::new(2, vec![0.0, 1.0, 0.0, 2.0]),
            Err(TableError::NotMonotone {
                row: 2,
                prev: 0.0,
                next: 0.0
            })
        );
        assert!(matches!(
            Table1::new(2, vec![0.0, 1.0, 2.0]),
            Err(TableError::Ragged { .. })
        ));
        assert!(matches!(
            Table1::new(2, vec![0.0, f64::NAN]),
            Err(TableError::NotFinite { row: 1, col: 2, .. })
        ));
    }
}

/// Where a lookup falls in a [`Table2`]: a segment on each independent variable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment2 {
    first: Segment,
    second: Segment,
}

/// Several functions of the same two independent variables (EASY5's EZAE0TB2),
/// bilinear between grid points and linearly extrapolated beyond the grid.
///
/// Flat layout, as given to `set_parameter` or an `.ax` file:
/// `[n1, n2, x1 (n1 values), x2 (n2 values), f1 (n1 x n2, row i = x1[i]), f2, ...]`.
/// A grid of one point in a direction is constant in that direction.
#[derive(Debug, Clone, PartialEq)]
pub struct Table2 {
    functions: usize,
    x1: Vec<f64>,
    x2: Vec<f64>,
    values: Vec<f64>,
}

impl Table2 {
    /// A 1 x 1 grid of zeros: every function is 0.
    pub fn zeros(functions: usize) -> Table2 {
        Table2 {
            functions,
            x1: vec![0.0],
            x2: vec![0.0],
            values: vec![0.0; functions],
        }
    }

    /// Read the flat layout (see the type's documentation) for `functions` functions.
    pub fn from_flat(functions: usize, flat: &[f64]) -> Result<Table2, TableError> {
        let size = |k: usize| -> Result<usize, TableError> {
            let v = flat.get(k).copied().unwrap_or(0.0);
            if v >= 1.0 && v.fract() == 0.0 && v < 1e9 {
                Ok(v as usize)
            } else {
                Err(TableError::BadGridSize {
                    index: k + 1,
                    value: v,
                })
            }
        };
        let (n1, n2) = (size(0)?, size(1)?);
        let expected = functions
            .checked_mul(n1)
            .and_then(|v| v.checked_mul(n2))
            .and_then(|v| v.checked_add(2 + n1 + n2))
            .ok_or(TableError::TooLarge { n1, n2, functions })?;
        if flat.len() != expected {
            return Err(TableError::WrongLength {
                expected,
                given: flat.len(),
            });
        }
        if let Some(k) = flat.iter().position(|v| !v.is_finite()) {
            return Err(TableError::NotFinite {
                row: k + 1,
                col: 1,
                value: flat[k],
            });
        }
        let x1 = flat[2..2 + n1].to_vec();
        let x2 = flat[2 + n1..2 + n1 + n2].to_vec();
        for (number, axis) in [(1, &x1), (2, &x2)] {
            for (i, w) in axis.windows(2).enumerate() {
                let (prev, next) = (w[0], w[1]);
                if next <= prev {
                    return Err(TableError::NotMonotone {
                        row: i + 2,
                        prev,
                        next,
                    });
                }
                if !spacing_ok(prev, next) {
                    return Err(TableError::GridSpacing {
                        axis: number,
                        index: i + 2,
                        prev,
                        next,
                    });
                }
            }
        }
        Ok(Table2 {
            functions,
            x1,
            x2,
            values: flat[2 + n1 + n2..].to_vec(),
        })
    }

    /// The flat layout of this table.
    pub fn to_flat(&self) -> Vec<f64> {
        let mut flat = vec![self.x1.len() as f64, self.x2.len() as f64];
        flat.extend(&self.x1);
        flat.extend(&self.x2);
        flat.extend(&self.values);
        flat
    }

    /// The grid cell in use at `(x1, x2)`, shared by every function's lookup.
    pub fn locate(&self, x1: f64, x2: f64) -> Segment2 {
        Segment2 {
            first: locate_on(self.x1.len(), |i| self.x1[i], x1),
            second: locate_on(self.x2.len(), |i| self.x2[i], x2),
        }
    }

    /// NaN for a function the table does not have (never a panic).
    fn at(&self, function: usize, i: usize, j: usize) -> f64 {
        let (n1, n2) = (self.x1.len(), self.x2.len());
        let (i, j) = (i.min(n1 - 1), j.min(n2 - 1));
        if function >= self.functions {
            return f64::NAN;
        }
        self.values
            .get((function * n1 + i) * n2 + j)
            .copied()
            .unwrap_or(f64::NAN)
    }

    /// The four corner values of the cell, (i, j), (i+1, j), (i, j+1), (i+1, j+1).
    fn corners(&self, at: Segment2, function: usize) -> [f64; 4] {
        let (i, j) = (at.first.row, at.second.row);
        [
            self.at(function, i, j),
            self.at(function, i + 1, j),
            self.at(function, i, j + 1),
            self.at(function, i + 1, j + 1),
        ]
    }

    /// Function `function` (1-based, as the columns of [`Table1`]) at the located point.
    pub fn value_at(&self, at: Segment2, function: usize) -> f64 {
        let [f00, f10, f01, f11] = self.corners(at, function.wrapping_sub(1));
        let (s, r) = (
            at.first.dx * at.first.inv_width,
            at.second.dx * at.second.inv_width,
        );
        f00 + (f10 - f00) * s + (f01 - f00) * r + (f11 - f10 - f01 + f00) * s * r
    }

    /// d function / d x1 at the located point.
    pub fn slope1_at(&self, at: Segment2, function: usize) -> f64 {
        let [f00, f10, f01, f11] = self.corners(at, function.wrapping_sub(1));
        let r = at.second.dx * at.second.inv_width;
        ((f10 - f00) + (f11 - f10 - f01 + f00) * r) * at.first.inv_width
    }

    /// d function / d x2 at the located point.
    pub fn slope2_at(&self, at: Segment2, function: usize) -> f64 {
        let [f00, f10, f01, f11] = self.corners(at, function.wrapping_sub(1));
        let s = at.first.dx * at.first.inv_width;
        ((f01 - f00) + (f11 - f10 - f01 + f00) * s) * at.second.inv_width
    }
}

/// The segment `[row, row + 1]` of a strictly increasing grid of `len` points used at
/// `x`: the one containing it, or the end one beyond the grid (linear extrapolation).
/// A one-point grid is constant (zero width factor).
fn locate_on(len: usize, grid: impl Fn(usize) -> f64, x: f64) -> Segment {
    if len < 2 {
        return Segment {
            row: 0,
            dx: 0.0,
            inv_width: 0.0,
        };
    }
    let mut row = 0;
    while row + 2 < len && x >= grid(row + 1) {
        row += 1;
    }
    Segment {
        row,
        dx: x - grid(row),
        inv_width: 1.0 / (grid(row + 1) - grid(row)),
    }
}

#[cfg(test)]
mod table2_tests {
    use super::*;

    /// f(x1, x2) = 1 + 2 x1 + 3 x2 + 4 x1 x2 sampled on a 3 x 2 grid: bilinear
    /// interpolation reproduces it everywhere, extrapolation included.
    fn table() -> Table2 {
        let (x1, x2) = ([0.0, 1.0, 3.0], [-1.0, 2.0]);
        let f = |a: f64, b: f64| 1.0 + 2.0 * a + 3.0 * b + 4.0 * a * b;
        let mut flat = vec![3.0, 2.0];
        flat.extend(x1);
        flat.extend(x2);
        for a in x1 {
            for b in x2 {
                flat.push(f(a, b));
            }
        }
        Table2::from_flat(1, &flat).unwrap()
    }

    #[test]
    fn reproduces_a_bilinear_function_and_its_slopes() {
        let t = table();
        for (a, b) in [(0.5, 0.0), (2.0, 1.5), (-1.0, 3.0), (4.0, -2.0)] {
            let at = t.locate(a, b);
            assert!((t.value_at(at, 1) - (1.0 + 2.0 * a + 3.0 * b + 4.0 * a * b)).abs() < 1e-12);
            assert!((t.slope1_at(at, 1) - (2.0 + 4.0 * b)).abs() < 1e-12);
            assert!((t.slope2_at(at, 1) - (3.0 + 4.0 * a)).abs() < 1e-12);
        }
        assert_eq!(Table2::from_flat(1, &t.to_flat()).unwrap(), t);
        let at = t.locate(0.5, 0.0);
        assert!(t.value_at(at, 0).is_nan() && t.slope1_at(at, 2).is_nan());
    }

    #[test]
    fn refuses_malformed_tables() {
        assert!(matches!(
            Table2::from_flat(1, &[2.5, 1.0]),
            Err(TableError::BadGridSize { index: 1, .. })
        ));
        assert!(matches!(
            Table2::from_flat(1, &[1.0, 1.0, 0.0, 0.0]),
            Err(TableError::WrongLength {
                expected: 5,
                given: 4
            })
        ));
        assert!(matches!(
            Table2::from_flat(1, &[2.0, 1.0, 1.0, 1.0, 0.0, 5.0, 6.0]),
            Err(TableError::NotMonotone { .. })
        ));
        assert_eq!(
            Table2::zeros(2).value_at(Table2::zeros(2).locate(3.0, 4.0), 2),
            0.0
        );
    }
}
