//! Matrix-editor data files, such as the tutorial's `ae_derivatives_lo.V4x18`
//! (4 rows, 18 columns).
//!
//! The AE Library guide only says such files hold "vectors, matrices, and tabular
//! data ... using the format that the matrix editor can read"; the format below is
//! ae's own definition of it.
//!
//! # Format
//!
//! - Lines end with CR LF, LF or a lone CR; a UTF-8 byte-order mark at the start is
//!   ignored (as in `.ax` files).
//! - A line whose first non-blank character is `*` or `#` is a comment; comment
//!   lines may appear anywhere. Blank lines are ignored.
//! - The dimensions come from the file-name suffix `.V<rows>x<cols>` (`V` and `x`
//!   in either case), or from an optional first non-comment line
//!   `ROWS=<rows> COLS=<cols>` (case-insensitive, blanks around `=` and a comma
//!   between the two allowed). If both are present they must agree.
//! - Then come the `rows * cols` values row by row, separated by blanks and/or a
//!   single comma. A row may wrap over several lines and several rows may share a
//!   line: values are simply read in row order until `rows * cols` have been read.
//!   A trailing comma after the last value of a line is allowed.
//! - Values are Fortran-style numbers as in `.ax` files (`.2`, `-1.9728E-04`,
//!   `1.5D3`); `NaN`, `Inf` and overflowing values are refused.
//!
//! Too few values is an error at the end of the file, too many an error at the
//! first extra value; every error names the file, line and column (1-based).

use std::path::Path;

use super::ax::{
    clip, parse_number, read_text, split_lines, AuxError, AuxErrorKind, Found, NumberError,
};

/// A matrix read from a matrix-editor file.
#[derive(Debug, Clone, PartialEq)]
pub struct MatrixFile {
    /// The file name used in error messages.
    pub file: String,
    /// Number of rows.
    pub rows: usize,
    /// Number of columns.
    pub cols: usize,
    /// `rows * cols` values, row by row.
    pub values: Vec<f64>,
}

impl MatrixFile {
    /// Row `row` (from 0), if it exists.
    pub fn row(&self, row: usize) -> Option<&[f64]> {
        let start = row.checked_mul(self.cols)?;
        self.values.get(start..start.checked_add(self.cols)?)
    }

    /// Element at `row`, `col` (both from 0), if it exists.
    pub fn get(&self, row: usize, col: usize) -> Option<f64> {
        if col >= self.cols {
            return None;
        }
        self.row(row).and_then(|r| r.get(col).copied())
    }

    /// The matrix in the format [`parse_matrix_file`] reads: a comment line, a
    /// `ROWS=<rows> COLS=<cols>` line and one line per row, every value written so
    /// that it reads back exactly. The file name in the comment is escaped (`\n`,
    /// `\r`, ...) so that it stays on its line.
    pub fn to_text(&self) -> String {
        let mut out = format!(
            "* {}: {} x {} matrix, values row by row\nROWS={} COLS={}\n",
            self.file.escape_debug(),
            self.rows,
            self.cols,
            self.rows,
            self.cols
        );
        for row in self.values.chunks(self.cols.max(1)) {
            let cells: Vec<String> = row.iter().map(|v| format!("{v:?}")).collect();
            out.push_str(&cells.join(", "));
            out.push('\n');
        }
        out
    }
}

/// `(rows, cols)` from a `.V<rows>x<cols>` suffix of the last component of `file`.
pub fn dimensions_from_name(file: &str) -> Option<(usize, usize)> {
    let base = file.rsplit(['/', '\\']).next().unwrap_or(file);
    let (_, ext) = base.rsplit_once('.')?;
    let (rows, cols) = ext.strip_prefix(['V', 'v'])?.split_once(['x', 'X'])?;
    let all_digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    if !all_digits(rows) || !all_digits(cols) {
        return None;
    }
    Some((rows.parse().ok()?, cols.parse().ok()?))
}

/// Reads and parses the matrix file at `path`; the dimensions may come from its name.
pub fn read_matrix_file(path: &Path) -> Result<MatrixFile, AuxError> {
    let (file, text) = read_text(path)?;
    parse_matrix_file(&text, &file)
}

/// Parses the text of a matrix file; `file` names it in errors and may carry the
/// `.V<rows>x<cols>` suffix.
pub fn parse_matrix_file(text: &str, file: &str) -> Result<MatrixFile, AuxError> {
    let mut reader = Reader {
        file,
        from_name: None,
        dims: None,
        values: Vec::new(),
        after: None,
        comma: false,
    };
    if let Some(dims) = dimensions_from_name(file) {
        reader.from_name = Some(check_dims(file, dims, (1, 1))?);
    }
    let lines = split_lines(text);
    let mut header_allowed = true;
    for (index, line) in lines.iter().enumerate() {
        let Some(first) = line.iter().position(|c| !c.is_whitespace()) else {
            continue;
        };
        if matches!(line.get(first), Some('*' | '#')) {
            continue;
        }
        if std::mem::take(&mut header_allowed)
            && starts_with_rows(line.get(first..).unwrap_or_default())
        {
            reader.header(line, first, index + 1)?;
            continue;
        }
        reader.data_line(line, index + 1)?;
    }
    let end = (lines.len(), lines.last().map_or(0, Vec::len) + 1);
    reader.finish(end)
}

/// Refuses zero dimensions and element counts that overflow.
fn check_dims(
    file: &str,
    (rows, cols): (usize, usize),
    pos: (usize, usize),
) -> Result<(usize, usize), AuxError> {
    let reason = if rows == 0 || cols == 0 {
        "rows and columns must be positive"
    } else if rows.checked_mul(cols).is_none() {
        "too many elements"
    } else {
        return Ok((rows, cols));
    };
    Err(AuxError::at(
        file,
        pos,
        AuxErrorKind::BadDimensions { rows, cols, reason },
    ))
}

fn starts_with_rows(line: &[char]) -> bool {
    let word: String = line
        .iter()
        .take_while(|c| c.is_ascii_alphanumeric())
        .collect();
    word.eq_ignore_ascii_case("ROWS")
}

/// The token at `col` of `line` (up to blanks, `,` or `=`), for messages.
fn found_at(line: &[char], col: usize) -> Found {
    match line.get(col) {
        None => Found::EndOfLine,
        Some(&c) if c == ',' || c == '=' => Found::text(&c.to_string()),
        Some(_) => {
            let text: String = line
                .iter()
                .skip(col)
                .take_while(|&&c| !c.is_whitespace() && c != ',' && c != '=')
                .collect();
            Found::text(&text)
        }
    }
}

/// Reading state of a matrix file.
struct Reader<'a> {
    file: &'a str,
    from_name: Option<(usize, usize)>,
    dims: Option<(usize, usize)>,
    values: Vec<f64>,
    /// The previous value's text.
    after: Option<String>,
    /// A comma was met since the previous value.
    comma: bool,
}

impl Reader<'_> {
    fn err(&self, pos: (usize, usize), kind: AuxErrorKind) -> AuxError {
        AuxError::at(self.file, pos, kind)
    }

    /// `ROWS=<rows> COLS=<cols>` on line `number`, starting at char `first`.
    fn header(&mut self, line: &[char], first: usize, number: usize) -> Result<(), AuxError> {
        let mut col = first;
        let mut fields = [0usize; 2];
        for (k, (word, field)) in ["ROWS", "COLS"].into_iter().zip(&mut fields).enumerate() {
            skip(line, &mut col, |c| {
                c.is_whitespace() || (k == 1 && c == ',')
            });
            let here = col;
            let text: String = take(line, &mut col, |c| c.is_ascii_alphanumeric());
            if !text.eq_ignore_ascii_case(word) {
                return Err(self.bad_header(line, here, number));
            }
            skip(line, &mut col, char::is_whitespace);
            if line.get(col) != Some(&'=') {
                return Err(self.bad_header(line, col, number));
            }
            col += 1;
            skip(line, &mut col, char::is_whitespace);
            let here = col;
            let digits = take(line, &mut col, |c| c.is_ascii_digit());
            let at_end = !matches!(line.get(col), Some(&c) if !c.is_whitespace() && c != ',');
            match digits.parse::<usize>() {
                Ok(n) if at_end => *field = n,
                _ => return Err(self.bad_header(line, here, number)),
            }
        }
        skip(line, &mut col, char::is_whitespace);
        if col < line.len() {
            return Err(self.bad_header(line, col, number));
        }
        let dims = check_dims(self.file, (fields[0], fields[1]), (number, first + 1))?;
        if let Some((name_rows, name_cols)) = self.from_name.filter(|&d| d != dims) {
            let kind = AuxErrorKind::DimensionMismatch {
                name_rows,
                name_cols,
                rows: dims.0,
                cols: dims.1,
            };
            return Err(self.err((number, first + 1), kind));
        }
        self.dims = Some(dims);
        Ok(())
    }

    fn bad_header(&self, line: &[char], col: usize, number: usize) -> AuxError {
        let found = found_at(line, col);
        self.err((number, col + 1), AuxErrorKind::BadHeader { found })
    }

    /// The dimensions for the first value at `pos`.
    fn dims(&mut self, pos: (usize, usize)) -> Result<(usize, usize), AuxError> {
        if let Some(dims) = self.dims.or(self.from_name) {
            self.dims = Some(dims);
            return Ok(dims);
        }
        Err(self.err(pos, AuxErrorKind::NoDimensions))
    }

    /// Values of one data line (line `number`).
    fn data_line(&mut self, line: &[char], number: usize) -> Result<(), AuxError> {
        let mut col = 0;
        while let Some(&c) = line.get(col) {
            let pos = (number, col + 1);
            if c.is_whitespace() {
                col += 1;
                continue;
            }
            if c == ',' {
                if self.comma || self.after.is_none() {
                    let after = self.comma.then(|| ",".to_string());
                    return Err(self.err(
                        pos,
                        AuxErrorKind::ExpectedNumber {
                            after,
                            found: Found::text(","),
                        },
                    ));
                }
                self.comma = true;
                col += 1;
                continue;
            }
            let (rows, cols) = self.dims(pos)?;
            let token: String = take(line, &mut col, |c| !c.is_whitespace() && c != ',');
            let value = self.value(&token, pos)?;
            if self.values.len() == rows * cols {
                let kind = AuxErrorKind::TooManyValues {
                    rows,
                    cols,
                    expected: rows * cols,
                };
                return Err(self.err(pos, kind));
            }
            self.values.push(value);
            self.after = Some(clip(&token));
            self.comma = false;
        }
        Ok(())
    }

    fn value(&self, token: &str, pos: (usize, usize)) -> Result<f64, AuxError> {
        parse_number(token).map_err(|e| {
            let kind = match e {
                NumberError::NotFinite => AuxErrorKind::NotFinite { text: clip(token) },
                NumberError::Invalid => AuxErrorKind::ExpectedNumber {
                    after: if self.comma {
                        Some(",".to_string())
                    } else {
                        self.after.clone()
                    },
                    found: Found::text(token),
                },
            };
            self.err(pos, kind)
        })
    }

    /// Checks the count at the end of the file (`end`).
    fn finish(self, end: (usize, usize)) -> Result<MatrixFile, AuxError> {
        let Some((rows, cols)) = self.dims.or(self.from_name) else {
            return Err(self.err((1, 1), AuxErrorKind::NoDimensions));
        };
        let expected = rows * cols;
        if self.values.len() < expected {
            let kind = AuxErrorKind::TooFewValues {
                rows,
                cols,
                expected,
                found: self.values.len(),
            };
            return Err(self.err(end, kind));
        }
        Ok(MatrixFile {
            file: self.file.to_string(),
            rows,
            cols,
            values: self.values,
        })
    }
}

fn skip(line: &[char], col: &mut usize, skip_it: impl Fn(char) -> bool) {
    while line.get(*col).is_some_and(|&c| skip_it(c)) {
        *col += 1;
    }
}

fn take(line: &[char], col: &mut usize, keep: impl Fn(char) -> bool) -> String {
    let start = *col;
    skip(line, col, keep);
    line.iter().take(*col).skip(start).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fail(text: &str, file: &str) -> ((usize, usize), AuxErrorKind, String) {
        let err = parse_matrix_file(text, file).expect_err("should fail");
        (
            err.position().expect("a parse error"),
            err.kind().cloned().expect("a kind"),
            err.to_string(),
        )
    }

    #[test]
    fn dimensions_from_suffix() {
        assert_eq!(
            dimensions_from_name("ae_derivatives_lo.V4x18"),
            Some((4, 18))
        );
        assert_eq!(dimensions_from_name("dir.V9x9/a.v2X3"), Some((2, 3)));
        assert_eq!(dimensions_from_name("c:\\x\\a.V1x16"), Some((1, 16)));
        assert_eq!(dimensions_from_name("a.V4x"), None);
        assert_eq!(dimensions_from_name("a.dat"), None);
        assert_eq!(dimensions_from_name("V4x18"), None);
        assert_eq!(dimensions_from_name("a.V4x18.txt"), None);
    }

    #[test]
    fn rows_wrap_and_mix_separators() {
        let text = "* comment\n# another\n1 2,3\n  4, 5\n\n6 ,\n* between rows\n.7 -8E-1 9D0\n";
        let m = parse_matrix_file(text, "m.V3x3").unwrap();
        assert_eq!((m.rows, m.cols), (3, 3));
        assert_eq!(m.values, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 0.7, -0.8, 9.0]);
        assert_eq!(m.row(1), Some(&[4.0, 5.0, 6.0][..]));
        assert_eq!(m.get(2, 1), Some(-0.8));
        assert_eq!(m.get(1, 3), None);
        assert_eq!(m.row(3), None);
    }

    #[test]
    fn header_gives_dimensions() {
        let m = parse_matrix_file("* c\nrows = 2, cols=3\n1 2 3 4 5 6", "plain.txt").unwrap();
        assert_eq!((m.rows, m.cols), (2, 3));
        let m = parse_matrix_file("ROWS=2 COLS=1\n1\n2", "a.V2x1").unwrap();
        assert_eq!(m.values, [1.0, 2.0]);
    }

    #[test]
    fn round_trip() {
        let m = MatrixFile {
            file: "x.V2x3".to_string(),
            rows: 2,
            cols: 3,
            values: vec![-23.921, 0.0, 1e-7, -1.9728e-4, 288460.0, 0.1 + 0.2],
        };
        let text = m.to_text();
        assert!(text.starts_with("* x.V2x3: 2 x 3 matrix"), "{text}");
        assert_eq!(parse_matrix_file(&text, "x.V2x3").unwrap(), m);
        let renamed = parse_matrix_file(&text, "x.txt").unwrap();
        assert_eq!(renamed.values, m.values);
        // A name with line ends stays on the comment line.
        let odd = MatrixFile {
            file: "a\nb\rc\u{feff}.V2x3".to_string(),
            ..m
        };
        assert_eq!(parse_matrix_file(&odd.to_text(), &odd.file).unwrap(), odd);
    }

    #[test]
    fn line_ends_and_byte_order_mark() {
        let m = parse_matrix_file("\u{feff}# c\rROWS=1 COLS=2\r\n1\r\r2", "m").unwrap();
        assert_eq!(m.values, [1.0, 2.0]);
        let (pos, ..) = fail("\u{feff}1\r2\r\n3\rx", "m.V2x2");
        assert_eq!(pos, (4, 1));
    }

    #[test]
    fn too_few_values_at_end_of_file() {
        let (pos, kind, msg) = fail("1 2 3\n4 5", "m.V2x3");
        assert_eq!(pos, (2, 4));
        assert_eq!(
            kind,
            AuxErrorKind::TooFewValues {
                rows: 2,
                cols: 3,
                expected: 6,
                found: 5
            }
        );
        assert_eq!(
            msg,
            "m.V2x3:2:4: too few values: a 2x3 matrix needs 6, found 5"
        );
        let (pos, ..) = fail("1 2 3\n4 5\n", "m.V2x3");
        assert_eq!(pos, (3, 1));
        let (pos, ..) = fail("", "m.V2x3");
        assert_eq!(pos, (1, 1));
    }

    #[test]
    fn too_many_values_at_the_extra_value() {
        let (pos, kind, msg) = fail("1 2 3\n4 5 6\n  7", "m.V2x3");
        assert_eq!(pos, (3, 3));
        assert_eq!(
            kind,
            AuxErrorKind::TooManyValues {
                rows: 2,
                cols: 3,
                expected: 6
            }
        );
        assert_eq!(
            msg,
            "m.V2x3:3:3: too many values: a 2x3 matrix needs 6, this is one more"
        );
    }

    #[test]
    fn value_errors() {
        let (pos, _, msg) = fail("1, 2\n3 4.5.6", "m.V2x2");
        assert_eq!(pos, (2, 3));
        assert_eq!(
            msg,
            "m.V2x2:2:3: expected a number after `3`, found `4.5.6`"
        );
        let (pos, _, msg) = fail("1,, 2", "m.V1x2");
        assert_eq!(pos, (1, 3));
        assert_eq!(msg, "m.V1x2:1:3: expected a number after `,`, found `,`");
        let (pos, _, msg) = fail("  , 2", "m.V1x2");
        assert_eq!(pos, (1, 3));
        assert_eq!(msg, "m.V1x2:1:3: expected a number, found `,`");
        let (pos, kind, _) = fail("1 inf", "m.V1x2");
        assert_eq!(pos, (1, 3));
        assert_eq!(kind, AuxErrorKind::NotFinite { text: "inf".into() });
        let (pos, _, msg) = fail("1 2 # trailing", "m.V1x3");
        assert_eq!(pos, (1, 5));
        assert_eq!(msg, "m.V1x3:1:5: expected a number after `2`, found `#`");
    }

    #[test]
    fn dimension_errors() {
        let (pos, kind, msg) = fail("* c\n1 2", "m.dat");
        assert_eq!(pos, (2, 1));
        assert_eq!(kind, AuxErrorKind::NoDimensions);
        assert!(msg.starts_with("m.dat:2:1: no matrix dimensions"), "{msg}");
        let (pos, ..) = fail("* only a comment", "m.dat");
        assert_eq!(pos, (1, 1));
        let (pos, _, msg) = fail("ROWS=2 COLS=3\n", "m.V4x18");
        assert_eq!(pos, (1, 1));
        assert_eq!(
            msg,
            "m.V4x18:1:1: the file name says 4x18 but the `ROWS=` line says 2x3"
        );
        let (pos, _, msg) = fail("ROWS=2 COLUMNS=3\n1", "m");
        assert_eq!(pos, (1, 8));
        assert_eq!(
            msg,
            "m:1:8: expected `ROWS=<rows> COLS=<cols>`, found `COLUMNS`"
        );
        let (pos, _, msg) = fail(" ROWS=2x COLS=3", "m");
        assert_eq!(pos, (1, 7));
        assert_eq!(msg, "m:1:7: expected `ROWS=<rows> COLS=<cols>`, found `2x`");
        let (pos, _, _) = fail("ROWS 2 COLS=3", "m");
        assert_eq!(pos, (1, 6));
        let (pos, _, _) = fail("ROWS=2 COLS=3 4", "m");
        assert_eq!(pos, (1, 15));
        let (pos, _, msg) = fail("ROWS=0 COLS=3", "m");
        assert_eq!(pos, (1, 1));
        assert_eq!(
            msg,
            "m:1:1: bad matrix dimensions 0x3: rows and columns must be positive"
        );
        let (pos, kind, _) = fail("1", "m.V99999999999x99999999999");
        assert_eq!(pos, (1, 1));
        assert!(matches!(
            kind,
            AuxErrorKind::BadDimensions {
                reason: "too many elements",
                ..
            }
        ));
        let (pos, _, msg) = fail("* c\n1\nROWS=1 COLS=1", "m.V1x1");
        assert_eq!(pos, (3, 1));
        assert_eq!(
            msg,
            "m.V1x1:3:1: expected a number after `1`, found `ROWS=1`"
        );
    }

    fn data(name: &str) -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../data")
            .join(name)
    }

    #[test]
    fn lo_data_file() {
        let m =
            read_matrix_file(&data("ae_derivatives_lo.V4x18")).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((m.rows, m.cols), (4, 18));
        assert!(m.file.ends_with("ae_derivatives_lo.V4x18"));
        let machs: Vec<f64> = (0..4).map(|r| m.values[r * 18]).collect();
        assert_eq!(machs, [0.2, 0.5, 0.8, 0.9]);
        assert_eq!(m.get(2, 13), Some(-23.921)); // CMQ, Mach .8
        assert_eq!(m.get(2, 1), Some(0.21928)); // CXA
        assert_eq!(m.get(2, 2), Some(0.0)); // XAD
        assert_eq!(m.get(2, 3), Some(-0.10797)); // CXU
        assert_eq!(m.get(2, 6), Some(5.8947)); // ZAD
        assert_eq!(m.get(2, 8), Some(-5.9215)); // CZQ
        assert_eq!(m.get(2, 11), Some(-6.3136)); // MAD
        assert_eq!(m.get(0, 15), Some(-0.263)); // CXO, Mach .2
        assert_eq!(m.get(1, 16), Some(-0.665)); // CZO, Mach .5
        assert_eq!(m.get(2, 17), Some(0.0087)); // CMO, Mach .8
    }

    #[test]
    fn la_data_file() {
        let m =
            read_matrix_file(&data("ae_derivatives_la.V4x16")).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((m.rows, m.cols), (4, 16));
        assert_eq!(
            m.row(0).map(|r| &r[..6]),
            Some(&[0.2, -1.0792, 0.0, 0.0, 0.0, 0.17945][..])
        );
        assert_eq!(m.get(2, 14), Some(-1.9728e-4)); // NDA, Mach .8
        assert_eq!(m.get(3, 7), Some(-0.31032)); // CLP, Mach .9
        assert_eq!(m.get(1, 15), Some(-0.107)); // NDR, Mach .5
    }

    /// The matrix files and `nondimcoefs.ax` hold the same tables.
    #[test]
    fn data_files_agree_with_nondimcoefs() {
        let aux = crate::io::read_ax(&data("nondimcoefs.ax")).unwrap();
        for (name, file) in [
            ("COFLO", "ae_derivatives_lo.V4x18"),
            ("COFLA", "ae_derivatives_la.V4x16"),
        ] {
            let m = read_matrix_file(&data(file)).unwrap();
            let mut table = vec![f64::NAN; m.rows * m.cols];
            aux.fill(name, m.rows, m.cols, &mut table).unwrap();
            assert_eq!(table, m.values, "{name}");
        }
    }

    #[test]
    fn never_panics() {
        let valid = "* c\nROWS=2 COLS=3\n1, 2, 3\n4 5 6\n";
        for (k, _) in valid.char_indices() {
            let _ = parse_matrix_file(&valid[..k], "t.V2x3");
            let _ = parse_matrix_file(&valid[..k], "t");
        }
        const ALPHABET: &[u8] = b"*#,= \t\n\r.+-0123456789eEdDROWSCLrowscl";
        let names = ["r.V2x3", "r", "r.V0x1", "r.Vx", "r.V3X2"];
        let mut rng =
            <rand::rngs::StdRng as rand::SeedableRng>::seed_from_u64(0x2545_f491_4f6c_dd1d);
        for n in 0..20_000 {
            let bytes = crate::io::random_text(&mut rng, ALPHABET, 60);
            let text = String::from_utf8_lossy(&bytes);
            if let Ok(m) = parse_matrix_file(&text, names[n % names.len()]) {
                assert_eq!(m.values.len(), m.rows * m.cols);
            }
        }
    }
}
