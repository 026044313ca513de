//! EASY5-style printing: numbers in Fortran `1PG` form, labelled matrices and the
//! eigenvalue table.
//!
//! EASY5 prints with Fortran `1PGw.d` editing: a number whose magnitude, rounded to
//! d significant figures, lies in [0.1, 10^d) is printed in fixed notation with d
//! significant figures, any other in E notation with d + 1 (the `1P` scale factor puts
//! one digit before the point). Its eigenvalue table uses d = 6 (`-3.289695E-03`,
//! `-0.371975`, `0.00000`), its matrices d = 4 (`-6.8701E-03`, `-0.3151`, `235.9`,
//! `0.000`).

use super::Mode;
use nalgebra::DMatrix;

/// Significant figures of the eigenvalue table.
const TABLE_DIGITS: usize = 6;
/// Significant figures of matrix entries.
const MATRIX_DIGITS: usize = 4;
/// Width of a number column of the eigenvalue table.
const TABLE_WIDTH: usize = 15;
/// Matrix columns printed side by side before the table wraps into another block.
const COLUMNS_PER_BLOCK: usize = 6;

/// A number as EASY5's eigenvalue table prints it (Fortran `1PG.6`):
/// `-3.289695E-03`, `-0.371975`, `-16.1078`, `1.00000`, `0.00000`.
pub fn easy5_number(x: f64) -> String {
    fortran_g(x, TABLE_DIGITS)
}

/// Fortran `1PG` editing with `digits` significant figures (fixed notation) or
/// `digits + 1` (E notation), without padding. NaN and infinities print as `NaN`,
/// `Infinity` and `-Infinity`.
pub fn fortran_g(x: f64, digits: usize) -> String {
    let digits = digits.max(1);
    if x.is_nan() {
        return "NaN".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "Infinity" } else { "-Infinity" }.into();
    }
    if x == 0.0 {
        return format!("{:.*}", digits - 1, 0.0);
    }
    // Decimal exponent of |x| after rounding to `digits` figures: 1.0 <= mantissa < 10.
    let exponent = decimal_exponent(&format!("{:.*e}", digits - 1, x.abs()));
    if (-1..digits as i32).contains(&exponent) {
        let decimals = (digits as i32 - 1 - exponent) as usize;
        // Fortran keeps the point even with no decimals ("999999.").
        let point = if decimals == 0 { "." } else { "" };
        return format!("{x:.decimals$}{point}");
    }
    let e_form = format!("{x:.digits$e}");
    let (mantissa, _) = e_form.split_once('e').unwrap_or((&e_form, "0"));
    let exponent = decimal_exponent(&e_form);
    let sign = if exponent < 0 { '-' } else { '+' };
    format!("{mantissa}E{sign}{:02}", exponent.abs())
}

/// The exponent of Rust's `{:e}` output (`"3.28970e-3"` -> -3).
fn decimal_exponent(e_form: &str) -> i32 {
    e_form
        .split_once('e')
        .and_then(|(_, exp)| exp.parse().ok())
        .unwrap_or(0)
}

/// The eigenvalue table of `modes`: columns MODE, REAL, IMAGINARY, NATURAL FREQ and
/// DAMPING RATIO, one row per mode, numbers as [`easy5_number`].
///
/// (The EASY5 guide prints the same quantities transposed, one column per mode;
/// one row per mode stays readable for models with many states.)
pub fn mode_table_of(modes: &[Mode]) -> String {
    let headings = ["REAL", "IMAGINARY", "NATURAL FREQ", "DAMPING RATIO"];
    let mut out = format!("{:>6}", "MODE");
    for heading in headings {
        out.push_str(&format!("{heading:>TABLE_WIDTH$}"));
    }
    out.push('\n');
    for (k, mode) in modes.iter().enumerate() {
        out.push_str(&format!("{:>6}", k + 1));
        for value in [
            mode.real,
            mode.imag,
            mode.natural_frequency,
            mode.damping_ratio,
        ] {
            out.push_str(&format!("{:>TABLE_WIDTH$}", easy5_number(value)));
        }
        out.push('\n');
    }
    out
}

/// A labelled table of `m` under `title`: row labels on the left, column labels on
/// top, entries with 4-5 significant figures as EASY5 prints matrices
/// (`-6.8701E-03`, `-0.3151`, `235.9`). Wide matrices are split into blocks of six
/// columns. Missing labels are replaced by the 1-based index.
/// The four matrices of a state-space model, each titled and labelled as
/// [`format_matrix`] prints it, separated by blank lines: `titles` and `matrices` in
/// the order system, input, output, feedthrough.
pub fn format_state_space(
    titles: [&str; 4],
    matrices: [&DMatrix<f64>; 4],
    states: &[String],
    inputs: &[String],
    outputs: &[String],
) -> String {
    let labels = [
        (states, states),
        (states, inputs),
        (outputs, states),
        (outputs, inputs),
    ];
    let blocks: Vec<String> = titles
        .iter()
        .zip(matrices)
        .zip(labels)
        .map(|((title, m), (rows, cols))| format_matrix(title, m, rows, cols))
        .collect();
    blocks.join("\n")
}

pub fn format_matrix(
    title: &str,
    m: &DMatrix<f64>,
    row_names: &[String],
    col_names: &[String],
) -> String {
    let mut out = format!("{title}\n");
    if m.is_empty() {
        out.push_str(&format!("  (empty, {}x{})\n", m.nrows(), m.ncols()));
        return out;
    }
    let rows = index_labels(row_names, m.nrows());
    let cols = index_labels(col_names, m.ncols());
    let cells = DMatrix::from_fn(m.nrows(), m.ncols(), |i, j| {
        fortran_g(m[(i, j)], MATRIX_DIGITS)
    });
    let label_width = rows.iter().map(|s| s.chars().count()).max().unwrap_or(0);
    let starts = (0..m.ncols()).step_by(COLUMNS_PER_BLOCK);
    for (block, start) in starts.enumerate() {
        if block > 0 {
            out.push('\n');
        }
        let end = (start + COLUMNS_PER_BLOCK).min(m.ncols());
        let width = 2
            + (start..end)
                .map(|j| {
                    let widest_cell = cells.column(j).iter().map(|s| s.len()).max();
                    widest_cell.unwrap_or(0).max(cols[j].chars().count())
                })
                .max()
                .unwrap_or(0);
        out.push_str(&" ".repeat(label_width));
        for label in &cols[start..end] {
            out.push_str(&format!("{label:>width$}"));
        }
        out.push('\n');
        for (i, label) in rows.iter().enumerate() {
            out.push_str(&format!("{label:<label_width$}"));
            for j in start..end {
                out.push_str(&format!("{:>width$}", cells[(i, j)]));
            }
            out.push('\n');
        }
    }
    out
}

/// `names` padded to `len` with the 1-based index where a name is missing.
fn index_labels(names: &[String], len: usize) -> Vec<String> {
    (0..len)
        .map(|k| names.get(k).cloned().unwrap_or_else(|| (k + 1).to_string()))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every number of the 747 eigenvalue table in the EASY5 Aerospace guide
    /// (example 1, linear model generation), printed from its value.
    #[test]
    fn eigenvalue_table_numbers_as_the_guide_prints_them() {
        let printed = [
            (-3.289695e-3, "-3.289695E-03"),
            (-7.266407e-3, "-7.266407E-03"),
            (-3.298844e-2, "-3.298844E-02"),
            (-0.371975, "-0.371975"),
            (-0.561231, "-0.561231"),
            (6.717886e-2, "6.717886E-02"),
            (0.0, "0.00000"),
            (0.946024, "0.946024"),
            (0.887420, "0.887420"),
            (6.725936e-2, "6.725936E-02"),
            (0.946599, "0.946599"),
            (0.962226, "0.962226"),
            (4.891058e-2, "4.891058E-02"),
            (1.0, "1.00000"),
            (3.484943e-2, "3.484943E-02"),
            (0.386578, "0.386578"),
        ];
        for (value, text) in printed {
            assert_eq!(easy5_number(value), text, "{value}");
        }
        // Example 3's table: larger magnitudes keep six figures in fixed notation.
        assert_eq!(easy5_number(-16.1078), "-16.1078");
        assert_eq!(easy5_number(10.0), "10.0000");
        assert_eq!(easy5_number(-2.86486), "-2.86486");
    }

    #[test]
    fn fixed_or_exponent_is_decided_after_rounding() {
        // 0.09999999 rounds to 0.100000: fixed, as Fortran G does.
        assert_eq!(easy5_number(0.099_999_999), "0.100000");
        assert_eq!(easy5_number(0.099_99), "9.999000E-02");
        assert_eq!(easy5_number(999_999.4), "999999.");
        assert_eq!(easy5_number(999_999.6), "9.999996E+05");
        assert_eq!(easy5_number(1_000_000.0), "1.000000E+06");
        assert_eq!(easy5_number(-1.5e-120), "-1.500000E-120");
        assert_eq!(easy5_number(-0.0), "0.00000");
        assert_eq!(easy5_number(f64::NAN), "NaN");
        assert_eq!(easy5_number(f64::NEG_INFINITY), "-Infinity");
    }

    /// Entries of the guide's SYSTEM MATRIX - A (example 1) at 4 figures.
    #[test]
    fn matrix_numbers_as_the_guide_prints_them() {
        let printed = [
            (-6.8701e-3, "-6.8701E-03"),
            (-0.3151, "-0.3151"),
            (235.9, "235.9"),
            (0.0, "0.000"),
            (1.0, "1.000"),
            (-9.8, "-9.800"),
            (3.7831e-3, "3.7831E-03"),
            (-5.512, "-5.512"),
        ];
        for (value, text) in printed {
            assert_eq!(fortran_g(value, 4), text, "{value}");
        }
    }

    #[test]
    fn matrix_table_has_labels_and_blocks() {
        let m = DMatrix::from_fn(2, 8, |i, j| (i * 8 + j) as f64 + 0.5);
        let rows = vec!["ST LL(1)".to_string(), "ST LL(2)".to_string()];
        let cols: Vec<String> = (0..7).map(|j| format!("c{j}")).collect();
        let text = format_matrix("SYSTEM MATRIX - A", &m, &rows, &cols);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], "SYSTEM MATRIX - A");
        assert!(lines[1].trim_start().starts_with("c0"));
        assert!(lines[2].starts_with("ST LL(1)") && lines[2].ends_with("5.500"));
        // Second block: columns 7 and 8, the last labelled by its index.
        assert_eq!(lines[4], "");
        assert!(lines[5].contains("c6") && lines[5].trim_end().ends_with('8'));
        assert!(lines[7].starts_with("ST LL(2)") && lines[7].ends_with("15.50"));
        assert!(format_matrix("D", &DMatrix::zeros(0, 2), &[], &[]).contains("empty"));
    }

    #[test]
    fn mode_table_layout() {
        // -0.2 +- i sqrt(3.96): wn = 2, zeta = 0.1.
        let modes = [Mode::from_eigenvalue(nalgebra::Complex::new(
            -0.2,
            3.96_f64.sqrt(),
        ))];
        let table = mode_table_of(&modes);
        let lines: Vec<&str> = table.lines().collect();
        let heading: Vec<&str> = lines[0].split("  ").filter(|s| !s.is_empty()).collect();
        let heading: Vec<&str> = heading.iter().map(|s| s.trim()).collect();
        assert_eq!(
            heading,
            ["MODE", "REAL", "IMAGINARY", "NATURAL FREQ", "DAMPING RATIO"]
        );
        let row: Vec<&str> = lines[1].split_whitespace().collect();
        assert_eq!(row, ["1", "-0.200000", "1.98997", "2.00000", "0.100000"]);
    }
}
