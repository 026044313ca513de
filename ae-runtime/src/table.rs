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
/// One row (or none) means constant values (the data sheets' N = 0 or 1).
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
        let table = Table1 { cols, data };
        for row in 1..table.rows() {
            let (prev, next) = (table.x(row - 1), table.x(row));
            if next <= prev {
                return Err(TableError::NotMonotone {
                    row: row + 1,
                    prev,
                    next,
                });
            }
        }
        Ok(table)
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

    fn y(&self, row: usize, col: usize) -> f64 {
        self.data[row * self.cols + col]
    }

    /// The segment `[row, row + 1]` used at `x`: the one containing it, or the end
    /// segment beyond the table (linear extrapolation).
    fn segment(&self, x: f64) -> usize {
        let rows = self.rows();
        let mut row = 0;
        while row + 2 < rows && x >= self.x(row + 1) {
            row += 1;
        }
        row
    }

    /// The segment in use at `x`, found once and shared by every column's lookup
    /// (generated code looks up all the columns of a table at one argument).
    pub fn locate(&self, x: f64) -> Segment {
        if self.rows() < 2 {
            return Segment {
                row: 0,
                dx: 0.0,
                inv_width: 0.0,
            };
        }
        let row = self.segment(x);
        Segment {
            row,
            dx: x - self.x(row),
            inv_width: 1.0 / (self.x(row + 1) - self.x(row)),
        }
    }

    /// Column `col` at the point `at` was located for.
    pub fn value_at(&self, at: Segment, col: usize) -> f64 {
        if self.rows() < 2 {
            return self.data.get(col).copied().unwrap_or(0.0);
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
        if self.rows() < 2 {
            return self.data.get(col).copied().unwrap_or(0.0);
        }
        let row = self.segment(x);
        self.y(row, col) + self.slope_of(row, col) * (x - self.x(row))
    }

    /// d value / dx: the slope of the segment in use (zero for a constant table).
    pub fn slope(&self, col: usize, x: f64) -> f64 {
        if self.rows() < 2 {
            return 0.0;
        }
        self.slope_of(self.segment(x), col)
    }

    fn slope_of(&self, row: usize, col: usize) -> f64 {
        (self.y(row + 1, col) - self.y(row, col)) / (self.x(row + 1) - self.x(row))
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
