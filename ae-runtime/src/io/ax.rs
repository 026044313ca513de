//! EASY5 auxiliary input files (`<name>.ax`), as described in the AE Library user
//! guide ("Managing Aerodynamic Data", Figure 5 `Nondimcoefs.ax`).
//!
//! The reader only parses: it returns the assignments in file order and leaves the
//! resolution of names (`QBRLL` = parameter `QBR` of component `LL`) to the caller.
//!
//! # Format
//!
//! - Lines end with CR LF, LF or a lone CR (files from Windows, Unix and old Mac
//!   editors read alike); a UTF-8 byte-order mark at the start is ignored.
//! - A line with `*` in column 1 is a comment, wherever it appears (also between the
//!   rows of an array). A `*` anywhere else is an error.
//! - A group of assignments begins with the key phrase `PARAMETER VALUES`
//!   (case-insensitive, one or more blanks between the words). If more text follows
//!   on the same line the phrase must be followed by a comma: `PARAMETER VALUES, A = 1`.
//!   An assignment before the first key phrase is an error.
//! - A scalar is `NAME = value`, a vector `NAME = v1, v2, v3`. The values of one
//!   assignment are separated by a comma and/or blanks and may continue over the
//!   following lines (Figure 5 puts each row of an array on its own line with no
//!   trailing comma). The list ends at the first thing that is not a number: the next
//!   name, the next `PARAMETER VALUES`, or the end of the file.
//! - `NAME, R(i,j) = ...` loads an array in row order starting at element `(i,j)`
//!   (row `i`, column `j`, both from 1); `NAME, C(i,j) = ...` in column order. The
//!   comma before `R`/`C` may be replaced by blanks. Without `R`/`C` an array is
//!   loaded in column order from `(1,1)` (see [`AuxFile::fill`]).
//! - Several statements may share a line if separated by a comma or by four or more
//!   blanks (a tab counts as four): `QBRLL = 10000,  SLL = 510.98` or
//!   `QBRLL = 10000    SLL = 510.98`.
//! - Names are an ASCII letter followed by letters, digits or `_`; they are
//!   case-insensitive and returned upper-cased.
//! - Numbers are Fortran style: optional sign, digits with an optional decimal point
//!   (`.2`, `5.`, `-1.0792`), optional exponent `E`/`e`/`D`/`d` (`-1.9728E-04`,
//!   `1.5D3`). There are no thousands separators: commas always delimit, so
//!   `-2,114,660` is the three values -2, 114 and 660. `NaN`, `Inf` and values that
//!   overflow are refused.
//!
//! Every malformed input gives an [`AuxError::Parse`] naming the file, the 1-based
//! line and column (in characters) and what was expected, e.g.
//! ``Si3.ax:12:9: expected a number after `=`, found `1.2.3` ``.

use std::fmt;
use std::path::Path;

/// How an assignment's values are laid out.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Order {
    /// `NAME = v`: one value.
    Scalar,
    /// `NAME = v1, v2, ...`: a plain list; into an array it loads in column order
    /// from element (1,1).
    Vector,
    /// `NAME, R(i,j) = ...`: row order, starting at row `start.0`, column `start.1`.
    RowMajor { start: (usize, usize) },
    /// `NAME, C(i,j) = ...`: column order, starting at row `start.0`, column `start.1`.
    ColumnMajor { start: (usize, usize) },
}

/// One `NAME = values` statement.
#[derive(Debug, Clone, PartialEq)]
pub struct Assignment {
    /// Full EASY5 name (parameter followed by component instance), upper-cased.
    pub name: String,
    /// Layout of `values`.
    pub order: Order,
    /// The values in file order; never empty, all finite.
    pub values: Vec<f64>,
    /// 1-based line of the name.
    pub line: usize,
    /// 1-based column (in characters) of the name.
    pub column: usize,
}

/// A parsed auxiliary input file.
#[derive(Debug, Clone, PartialEq)]
pub struct AuxFile {
    /// The file name used in error messages.
    pub file: String,
    /// Assignments in file order (a name may be assigned more than once).
    pub assignments: Vec<Assignment>,
}

/// What the reader saw where it expected something else.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Found {
    /// A piece of text (control characters escaped, long text shortened).
    Text(String),
    /// The end of a line that is not the last one.
    EndOfLine,
    /// The end of the file.
    EndOfFile,
}

impl Found {
    /// `Found::Text` of `text`, escaped and shortened to at most 40 characters.
    pub fn text(text: &str) -> Found {
        Found::Text(clip(text))
    }
}

impl fmt::Display for Found {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Found::Text(text) => write!(f, "`{text}`"),
            Found::EndOfLine => f.write_str("end of line"),
            Found::EndOfFile => f.write_str("end of file"),
        }
    }
}

/// Escapes control characters and shortens `text` to 40 characters for messages.
pub(crate) fn clip(text: &str) -> String {
    const MAX: usize = 40;
    let mut out: String = text
        .chars()
        .take(MAX)
        .flat_map(char::escape_debug)
        .collect();
    if text.chars().nth(MAX).is_some() {
        out.push_str("...");
    }
    out
}

fn after_text(after: &Option<String>) -> String {
    match after {
        Some(after) => format!(" after `{after}`"),
        None => String::new(),
    }
}

/// What is wrong at a position of an `.ax` or matrix file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AuxErrorKind {
    /// A value is not a number (`after` is the preceding token, if any).
    #[error("expected a number{}, found {found}", after_text(.after))]
    ExpectedNumber { after: Option<String>, found: Found },
    /// `NaN`, `Inf` or a value that overflows.
    #[error("value `{text}` is not a finite number")]
    NotFinite { text: String },
    /// `NAME =` with no value.
    #[error("no values after `=` for `{name}`")]
    EmptyValues { name: String },
    /// An assignment before the first `PARAMETER VALUES`.
    #[error("assignment to `{name}` before any `PARAMETER VALUES` line")]
    OutsideGroup { name: String },
    /// A name (or name and index) not followed by `=`.
    #[error("expected `=` after `{after}`, found {found}")]
    ExpectedEquals { after: String, found: Found },
    /// `NAME,` not followed by `R(i,j)` or `C(i,j)`.
    #[error("expected `R(i,j)` or `C(i,j)` after `{name},`, found {found}")]
    ExpectedIndex { name: String, found: Found },
    /// A malformed `R(i,j)` / `C(i,j)`.
    #[error("expected {expected} in `{convention}(i,j)`, found {found}")]
    BadIndex {
        convention: char,
        expected: &'static str,
        found: Found,
    },
    /// Something that cannot begin a statement.
    #[error("expected a parameter name or `PARAMETER VALUES`, found {found}")]
    ExpectedStatement { found: Found },
    /// Two statements on one line without `,` or four blanks between them.
    #[error("expected `,` or four spaces between statements on one line, found {found}")]
    MissingDelimiter { found: Found },
    /// `PARAMETER VALUES` followed by text without the comma.
    #[error("expected `,` or end of line after `PARAMETER VALUES`, found {found}")]
    ExpectedKeyPhraseComma { found: Found },
    /// An assignment does not fit the array given to [`AuxFile::fill`].
    #[error(
        "`{name}` has {count} values from element ({row},{col}), more than fit in a {rows}x{cols} array"
    )]
    DoesNotFit {
        name: String,
        count: usize,
        row: usize,
        col: usize,
        rows: usize,
        cols: usize,
    },
    /// An assignment starts outside the array given to [`AuxFile::fill`].
    #[error("`{name}` starts at element ({row},{col}), outside a {rows}x{cols} array")]
    OutsideArray {
        name: String,
        row: usize,
        col: usize,
        rows: usize,
        cols: usize,
    },
    /// A row-order piece of a table (whose number of rows is its data's) starts past
    /// the table's end, which would leave the elements between unset.
    #[error(
        "`{name}`, R({row},{col}) starts past the end of a table of {rows} rows: a piece may start at R({next},1) at most",
        next = .rows + 1
    )]
    PastTableEnd {
        name: String,
        row: usize,
        col: usize,
        rows: usize,
    },
    /// A row-order piece that adds rows to a table ends inside a row.
    #[error(
        "`{name}` ends inside a row it adds to the table: ({row},{col}) to ({row},{cols}) would be unset"
    )]
    RowUnfinished {
        name: String,
        row: usize,
        col: usize,
        cols: usize,
    },
    /// A matrix file's shape is not the one of the parameter it is given to.
    #[error("the file holds a {rows}x{cols} matrix, the parameter takes {expected}")]
    WrongShape {
        rows: usize,
        cols: usize,
        /// `a 3x3 matrix` or `rows of 18 columns`.
        expected: String,
    },
    /// The bytes are not UTF-8.
    #[error("file is not valid UTF-8 text")]
    InvalidUtf8,
    /// A matrix file whose dimensions are nowhere given.
    #[error(
        "no matrix dimensions: name the file `<name>.V<rows>x<cols>` or begin it with `ROWS=<rows> COLS=<cols>`"
    )]
    NoDimensions,
    /// A malformed `ROWS=<rows> COLS=<cols>` line.
    #[error("expected `ROWS=<rows> COLS=<cols>`, found {found}")]
    BadHeader { found: Found },
    /// Zero rows or columns, or more elements than memory can address.
    #[error("bad matrix dimensions {rows}x{cols}: {reason}")]
    BadDimensions {
        rows: usize,
        cols: usize,
        reason: &'static str,
    },
    /// The file name suffix and the `ROWS=` line disagree.
    #[error("the file name says {name_rows}x{name_cols} but the `ROWS=` line says {rows}x{cols}")]
    DimensionMismatch {
        name_rows: usize,
        name_cols: usize,
        rows: usize,
        cols: usize,
    },
    /// The matrix file ends before `rows * cols` values.
    #[error("too few values: a {rows}x{cols} matrix needs {expected}, found {found}")]
    TooFewValues {
        rows: usize,
        cols: usize,
        expected: usize,
        found: usize,
    },
    /// The matrix file has a value after the `rows * cols`-th.
    #[error("too many values: a {rows}x{cols} matrix needs {expected}, this is one more")]
    TooManyValues {
        rows: usize,
        cols: usize,
        expected: usize,
    },
}

/// Why an auxiliary input file or matrix file was refused.
#[derive(Debug, thiserror::Error)]
pub enum AuxError {
    /// Malformed content, at a 1-based line and column (in characters).
    #[error("{file}:{line}:{column}: {kind}")]
    Parse {
        file: String,
        line: usize,
        column: usize,
        kind: AuxErrorKind,
    },
    /// The file could not be read.
    #[error("{file}: cannot read: {source}")]
    Io {
        file: String,
        #[source]
        source: std::io::Error,
    },
}

impl AuxError {
    /// A parse error at `(line, column)`.
    pub(crate) fn at(file: &str, (line, column): (usize, usize), kind: AuxErrorKind) -> AuxError {
        AuxError::Parse {
            file: file.to_string(),
            line,
            column,
            kind,
        }
    }

    /// The file the error is about.
    pub fn file(&self) -> &str {
        match self {
            AuxError::Parse { file, .. } | AuxError::Io { file, .. } => file,
        }
    }

    /// 1-based `(line, column)` of a parse error.
    pub fn position(&self) -> Option<(usize, usize)> {
        match self {
            AuxError::Parse { line, column, .. } => Some((*line, *column)),
            AuxError::Io { .. } => None,
        }
    }

    /// What is wrong, for a parse error.
    pub fn kind(&self) -> Option<&AuxErrorKind> {
        match self {
            AuxError::Parse { kind, .. } => Some(kind),
            AuxError::Io { .. } => None,
        }
    }
}

/// Why a token is not a value.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum NumberError {
    Invalid,
    NotFinite,
}

/// Parses a Fortran-style number (`.2`, `5.`, `-1.9728E-04`, `1.5D3`).
pub(crate) fn parse_number(token: &str) -> Result<f64, NumberError> {
    let lower = token.to_ascii_lowercase();
    let unsigned = lower.strip_prefix(['+', '-']).unwrap_or(&lower);
    if matches!(unsigned, "nan" | "inf" | "infinity") {
        return Err(NumberError::NotFinite);
    }
    if !is_fortran_number(lower.as_bytes()) {
        return Err(NumberError::Invalid);
    }
    let value: f64 = lower
        .replace('d', "e")
        .parse()
        .map_err(|_| NumberError::Invalid)?;
    if value.is_finite() {
        Ok(value)
    } else {
        Err(NumberError::NotFinite)
    }
}

/// Digits in `bytes` from `from` on.
fn count_digits(bytes: &[u8], from: usize) -> usize {
    bytes
        .iter()
        .skip(from)
        .take_while(|b| b.is_ascii_digit())
        .count()
}

/// `[+-] digits [. digits] [(e|d) [+-] digits]`, lower-cased, at least one mantissa digit.
fn is_fortran_number(b: &[u8]) -> bool {
    let mut i = usize::from(matches!(b.first(), Some(b'+' | b'-')));
    let int = count_digits(b, i);
    i += int;
    let mut frac = 0;
    if b.get(i) == Some(&b'.') {
        i += 1;
        frac = count_digits(b, i);
        i += frac;
    }
    if int + frac == 0 {
        return false;
    }
    if matches!(b.get(i), Some(b'e' | b'd')) {
        i += 1;
        if matches!(b.get(i), Some(b'+' | b'-')) {
            i += 1;
        }
        let exp = count_digits(b, i);
        if exp == 0 {
            return false;
        }
        i += exp;
    }
    i == b.len()
}

/// The lines of `text` as characters, for both readers: a line ends at `\r\n`, `\r`
/// or `\n` alike, and a leading byte-order mark is not part of the text.
pub(crate) fn split_lines(text: &str) -> Vec<Vec<char>> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut lines = Vec::new();
    let mut line = Vec::new();
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        if c == '\r' || c == '\n' {
            if c == '\r' {
                chars.next_if_eq(&'\n');
            }
            lines.push(std::mem::take(&mut line));
        } else {
            line.push(c);
        }
    }
    lines.push(line);
    lines
}

/// Checks `bytes` are UTF-8, else an error at the first bad byte.
pub(crate) fn decode<'a>(bytes: &'a [u8], file: &str) -> Result<&'a str, AuxError> {
    std::str::from_utf8(bytes).map_err(|e| {
        let good = bytes.get(..e.valid_up_to()).unwrap_or_default();
        let lines = split_lines(&String::from_utf8_lossy(good));
        let column = lines.last().map_or(0, Vec::len) + 1;
        AuxError::at(file, (lines.len(), column), AuxErrorKind::InvalidUtf8)
    })
}

/// Reads `path` as UTF-8 text, naming it as given in errors.
pub(crate) fn read_text(path: &Path) -> Result<(String, String), AuxError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| AuxError::Io {
        file: file.clone(),
        source,
    })?;
    let text = decode(&bytes, &file)?.to_string();
    Ok((file, text))
}

/// Reads and parses the auxiliary input file at `path`.
pub fn read_ax(path: &Path) -> Result<AuxFile, AuxError> {
    let (file, text) = read_text(path)?;
    parse_ax(&text, &file)
}

/// Parses the text of an auxiliary input file; `file` names it in errors.
pub fn parse_ax(text: &str, file: &str) -> Result<AuxFile, AuxError> {
    let assignments = Parser {
        file,
        cur: Cursor::new(text),
    }
    .statements()?;
    Ok(AuxFile {
        file: file.to_string(),
        assignments,
    })
}

impl AuxFile {
    /// The last assignment to `name` (case-insensitive), if any.
    pub fn last(&self, name: &str) -> Option<&Assignment> {
        self.assignments
            .iter()
            .rev()
            .find(|a| a.name.eq_ignore_ascii_case(name))
    }

    /// Writes every assignment to `name` (case-insensitive), in file order, into
    /// `target`, a `rows` x `cols` array stored row by row. Scalars and plain lists
    /// load in column order from (1,1), `R(i,j)` in row order from (i,j), `C(i,j)` in
    /// column order from (i,j). Returns how many assignments were applied; an
    /// assignment that runs past the array is an error at its name.
    ///
    /// # Panics
    ///
    /// If `target.len() != rows * cols`.
    pub fn fill(
        &self,
        name: &str,
        rows: usize,
        cols: usize,
        target: &mut [f64],
    ) -> Result<usize, AuxError> {
        assert_eq!(
            Some(target.len()),
            rows.checked_mul(cols),
            "target is not rows x cols"
        );
        let mut applied = 0;
        for a in self
            .assignments
            .iter()
            .filter(|a| a.name.eq_ignore_ascii_case(name))
        {
            fill_one(a, rows, cols, target)
                .map_err(|kind| AuxError::at(&self.file, (a.line, a.column), kind))?;
            applied += 1;
        }
        Ok(applied)
    }
}

/// Write one assignment into `target`, a `rows` x `cols` array stored row by row, in
/// the layout its order gives (see [`AuxFile::fill`]).
pub fn fill_one(
    a: &Assignment,
    rows: usize,
    cols: usize,
    target: &mut [f64],
) -> Result<(), AuxErrorKind> {
    if rows.checked_mul(cols) != Some(target.len()) {
        return Err(does_not_fit(a, rows, cols));
    }
    for (i, &value) in positions(a, rows, cols)?.zip(&a.values) {
        if let Some(slot) = target.get_mut(i) {
            *slot = value;
        }
    }
    Ok(())
}

/// Where each of `a`'s values goes in a `rows` x `cols` array stored row by row (its
/// index there), in the layout its order gives; an error if they do not all fit.
pub(crate) fn positions(
    a: &Assignment,
    rows: usize,
    cols: usize,
) -> Result<impl Iterator<Item = usize>, AuxErrorKind> {
    let (start, row_order) = match a.order {
        Order::Scalar | Order::Vector => ((1, 1), false),
        Order::RowMajor { start } => (start, true),
        Order::ColumnMajor { start } => (start, false),
    };
    let len = rows
        .checked_mul(cols)
        .ok_or_else(|| does_not_fit(a, rows, cols))?;
    let (r0, c0) = match (start.0.checked_sub(1), start.1.checked_sub(1)) {
        (Some(r0), Some(c0)) if r0 < rows && c0 < cols => (r0, c0),
        _ => {
            return Err(AuxErrorKind::OutsideArray {
                name: a.name.clone(),
                row: start.0,
                col: start.1,
                rows,
                cols,
            })
        }
    };
    // Both below `len`: r0 * cols + c0 < rows * cols, and likewise by columns.
    let first = if row_order {
        r0 * cols + c0
    } else {
        c0 * rows + r0
    };
    match first.checked_add(a.values.len()) {
        Some(end) if end <= len => Ok((first..end).map(move |k| {
            if row_order {
                k
            } else {
                (k % rows) * cols + k / rows
            }
        })),
        _ => Err(does_not_fit(a, rows, cols)),
    }
}

fn does_not_fit(a: &Assignment, rows: usize, cols: usize) -> AuxErrorKind {
    let (row, col) = match a.order {
        Order::Scalar | Order::Vector => (1, 1),
        Order::RowMajor { start } | Order::ColumnMajor { start } => start,
    };
    AuxErrorKind::DoesNotFit {
        name: a.name.clone(),
        count: a.values.len(),
        row,
        col,
        rows,
        cols,
    }
}

/// Whitespace met between two tokens.
#[derive(Debug, Default, Clone, Copy)]
struct Gap {
    newline: bool,
    comma: bool,
    /// Four or more blanks in a row, or a tab.
    wide: bool,
}

impl Gap {
    fn delimits(self) -> bool {
        self.newline || self.comma || self.wide
    }
}

/// Characters that end a token besides whitespace.
fn is_punct(c: char) -> bool {
    matches!(c, ',' | '=' | '(' | ')')
}

fn is_number_start(c: char) -> bool {
    c.is_ascii_digit() || matches!(c, '.' | '+' | '-')
}

fn is_name_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// A position in the text, by lines of characters; comment lines are skipped on entry.
struct Cursor {
    lines: Vec<Vec<char>>,
    line: usize,
    col: usize,
}

impl Cursor {
    fn new(text: &str) -> Cursor {
        let mut cur = Cursor {
            lines: split_lines(text),
            line: 0,
            col: 0,
        };
        cur.skip_comment_lines();
        cur
    }

    fn current(&self) -> &[char] {
        self.lines.get(self.line).map_or(&[], Vec::as_slice)
    }

    fn peek(&self) -> Option<char> {
        self.current().get(self.col).copied()
    }

    fn bump(&mut self) {
        self.col += 1;
    }

    fn is_last_line(&self) -> bool {
        self.line + 1 >= self.lines.len()
    }

    fn pos(&self) -> (usize, usize) {
        (self.line + 1, self.col + 1)
    }

    /// Moves to the start of the next non-comment line; false at the last line.
    fn next_line(&mut self) -> bool {
        if self.is_last_line() {
            return false;
        }
        self.line += 1;
        self.col = 0;
        self.skip_comment_lines();
        true
    }

    fn skip_comment_lines(&mut self) {
        while self.current().first() == Some(&'*') {
            if self.is_last_line() {
                self.col = self.current().len();
                return;
            }
            self.line += 1;
        }
    }

    /// Skips blanks on the current line; returns the gap they make.
    fn skip_blanks(&mut self) -> Gap {
        let mut gap = Gap::default();
        let mut run = 0;
        while let Some(c) = self.peek().filter(|c| c.is_whitespace()) {
            run += 1;
            gap.wide |= c == '\t' || run >= 4;
            self.bump();
        }
        gap
    }

    /// Skips blanks, line ends, comment lines and (if `allow_comma`) one comma.
    fn scan_gap(&mut self, mut gap: Gap, allow_comma: bool) -> Gap {
        loop {
            let blanks = self.skip_blanks();
            gap.wide |= blanks.wide;
            match self.peek() {
                Some(',') if allow_comma && !gap.comma => {
                    gap.comma = true;
                    self.bump();
                }
                Some(_) => return gap,
                None if self.next_line() => gap.newline = true,
                None => return gap,
            }
        }
    }

    /// Length of the token at the cursor (up to whitespace or `,=()`).
    fn token_len(&self) -> usize {
        self.current()
            .iter()
            .skip(self.col)
            .take_while(|&&c| !c.is_whitespace() && !is_punct(c))
            .count()
    }

    fn token_text(&self) -> String {
        self.current()
            .iter()
            .skip(self.col)
            .take(self.token_len())
            .collect()
    }

    fn take_token(&mut self) -> String {
        let text = self.token_text();
        self.col += text.chars().count();
        text
    }

    fn take_while(&mut self, keep: impl Fn(char) -> bool) -> String {
        let mut out = String::new();
        while let Some(c) = self.peek().filter(|&c| keep(c)) {
            out.push(c);
            self.bump();
        }
        out
    }

    /// What is at the cursor, for error messages.
    fn found(&self) -> Found {
        match self.peek() {
            None if self.is_last_line() => Found::EndOfFile,
            None => Found::EndOfLine,
            Some(c) if is_punct(c) => Found::text(&c.to_string()),
            Some(_) => Found::text(&self.token_text()),
        }
    }

    /// After `PARAMETER`: consumes ` VALUES` (whole word) if it is there.
    fn take_values_word(&mut self) -> bool {
        let save = self.col;
        if self.skip_blanks_count() > 0
            && self.take_while(is_name_char).eq_ignore_ascii_case("VALUES")
        {
            return true;
        }
        self.col = save;
        false
    }

    fn skip_blanks_count(&mut self) -> usize {
        let start = self.col;
        self.skip_blanks();
        self.col - start
    }

    /// `R` or `C` at the cursor followed (after blanks) by `(`.
    fn index_letter(&self) -> Option<char> {
        let line = self.current();
        let letter = line.get(self.col)?.to_ascii_uppercase();
        if letter != 'R' && letter != 'C' {
            return None;
        }
        let next = line
            .get(self.col + 1..)?
            .iter()
            .find(|c| !c.is_whitespace());
        (next == Some(&'(')).then_some(letter)
    }

    /// `nan`, `inf` or `infinity` at the cursor.
    fn nonfinite_word_here(&self) -> bool {
        let word = self.token_text().to_ascii_lowercase();
        matches!(word.as_str(), "nan" | "inf" | "infinity")
    }
}

/// How the name of an assignment was followed.
enum Target {
    Plain,
    Row((usize, usize)),
    Column((usize, usize)),
}

struct Parser<'a> {
    file: &'a str,
    cur: Cursor,
}

impl Parser<'_> {
    fn err(&self, pos: (usize, usize), kind: AuxErrorKind) -> AuxError {
        AuxError::at(self.file, pos, kind)
    }

    fn err_here(&self, kind: AuxErrorKind) -> AuxError {
        self.err(self.cur.pos(), kind)
    }

    fn statements(&mut self) -> Result<Vec<Assignment>, AuxError> {
        let mut out = Vec::new();
        let mut in_group = false;
        let start = Gap {
            newline: true,
            ..Gap::default()
        };
        let mut gap = self.cur.scan_gap(start, false);
        while let Some(c) = self.cur.peek() {
            if !c.is_ascii_alphabetic() {
                let found = self.cur.found();
                return Err(self.err_here(AuxErrorKind::ExpectedStatement { found }));
            }
            if !gap.delimits() {
                let found = self.cur.found();
                return Err(self.err_here(AuxErrorKind::MissingDelimiter { found }));
            }
            let pos = self.cur.pos();
            let word = self.cur.take_while(is_name_char);
            if word.eq_ignore_ascii_case("PARAMETER") && self.cur.take_values_word() {
                in_group = true;
                gap = self.after_key_phrase()?;
                continue;
            }
            let name = word.to_ascii_uppercase();
            if !in_group {
                return Err(self.err(pos, AuxErrorKind::OutsideGroup { name }));
            }
            let (target, eq_pos) = self.target(&name)?;
            let (values, next) = self.values(&name, eq_pos)?;
            let order = match target {
                Target::Plain if values.len() == 1 => Order::Scalar,
                Target::Plain => Order::Vector,
                Target::Row(start) => Order::RowMajor { start },
                Target::Column(start) => Order::ColumnMajor { start },
            };
            out.push(Assignment {
                name,
                order,
                values,
                line: pos.0,
                column: pos.1,
            });
            gap = next;
        }
        Ok(out)
    }

    /// After `PARAMETER VALUES`: end of line, or a comma and more statements.
    fn after_key_phrase(&mut self) -> Result<Gap, AuxError> {
        self.cur.skip_blanks();
        match self.cur.peek() {
            None => Ok(self.cur.scan_gap(Gap::default(), false)),
            Some(',') => {
                self.cur.bump();
                let gap = Gap {
                    comma: true,
                    ..Gap::default()
                };
                Ok(self.cur.scan_gap(gap, false))
            }
            Some(_) => {
                let found = self.cur.found();
                Err(self.err_here(AuxErrorKind::ExpectedKeyPhraseComma { found }))
            }
        }
    }

    /// After the name: `=`, or `, R(i,j) =` / `, C(i,j) =`. Returns where `=` is.
    fn target(&mut self, name: &str) -> Result<(Target, (usize, usize)), AuxError> {
        self.cur.skip_blanks();
        if self.cur.peek() == Some('=') {
            let pos = self.cur.pos();
            self.cur.bump();
            return Ok((Target::Plain, pos));
        }
        let comma = self.cur.peek() == Some(',');
        if comma {
            self.cur.bump();
            self.cur.skip_blanks();
        }
        match self.cur.index_letter() {
            Some(letter) => self.index(name, letter),
            None => {
                let found = self.cur.found();
                let kind = if comma {
                    AuxErrorKind::ExpectedIndex {
                        name: name.to_string(),
                        found,
                    }
                } else {
                    AuxErrorKind::ExpectedEquals {
                        after: name.to_string(),
                        found,
                    }
                };
                Err(self.err_here(kind))
            }
        }
    }

    /// `R(i,j) =` or `C(i,j) =` (the cursor is on the letter, `(` follows).
    fn index(&mut self, name: &str, letter: char) -> Result<(Target, (usize, usize)), AuxError> {
        self.cur.bump();
        self.cur.skip_blanks();
        self.cur.bump(); // `(`
        self.cur.skip_blanks();
        let row = self.index_number(letter, "a row number (1, 2, ...)")?;
        self.cur.skip_blanks();
        self.expect_index_char(letter, ',', "`,`")?;
        self.cur.skip_blanks();
        let col = self.index_number(letter, "a column number (1, 2, ...)")?;
        self.cur.skip_blanks();
        self.expect_index_char(letter, ')', "`)`")?;
        self.cur.skip_blanks();
        if self.cur.peek() != Some('=') {
            let found = self.cur.found();
            let after = format!("{name}, {letter}({row},{col})");
            return Err(self.err_here(AuxErrorKind::ExpectedEquals { after, found }));
        }
        let pos = self.cur.pos();
        self.cur.bump();
        let target = if letter == 'R' {
            Target::Row((row, col))
        } else {
            Target::Column((row, col))
        };
        Ok((target, pos))
    }

    fn bad_index(&self, convention: char, expected: &'static str, found: Found) -> AuxError {
        self.err_here(AuxErrorKind::BadIndex {
            convention,
            expected,
            found,
        })
    }

    fn expect_index_char(
        &mut self,
        letter: char,
        c: char,
        expected: &'static str,
    ) -> Result<(), AuxError> {
        if self.cur.peek() == Some(c) {
            self.cur.bump();
            Ok(())
        } else {
            Err(self.bad_index(letter, expected, self.cur.found()))
        }
    }

    /// A positive integer of an `R(i,j)` index.
    fn index_number(&mut self, letter: char, expected: &'static str) -> Result<usize, AuxError> {
        let save = self.cur.col;
        let digits = self.cur.take_while(|c| c.is_ascii_digit());
        match digits.parse::<usize>() {
            Ok(n) if n > 0 => Ok(n),
            _ => {
                self.cur.col = save;
                let found = if digits.is_empty() {
                    self.cur.found()
                } else {
                    Found::text(&digits)
                };
                Err(self.bad_index(letter, expected, found))
            }
        }
    }

    /// The values after `=` (at `eq_pos`), and the gap that follows them.
    fn values(&mut self, name: &str, eq_pos: (usize, usize)) -> Result<(Vec<f64>, Gap), AuxError> {
        let mut gap = self.cur.scan_gap(Gap::default(), false);
        let mut values = Vec::new();
        let mut after = "=".to_string();
        while let Some(c) = self.cur.peek() {
            let same_line = !gap.newline;
            let label = Some(if gap.comma {
                ",".to_string()
            } else {
                after.clone()
            });
            if c == ',' {
                let found = self.cur.found();
                return Err(self.err_here(AuxErrorKind::ExpectedNumber {
                    after: label,
                    found,
                }));
            }
            if is_number_start(c) || (same_line && self.cur.nonfinite_word_here()) {
                let pos = self.cur.pos();
                let token = self.cur.take_token();
                values.push(self.value(&token, pos, label)?);
                after = clip(&token);
                gap = self.cur.scan_gap(Gap::default(), true);
                continue;
            }
            if same_line && (values.is_empty() || !c.is_ascii_alphabetic()) {
                let found = self.cur.found();
                return Err(self.err_here(AuxErrorKind::ExpectedNumber {
                    after: label,
                    found,
                }));
            }
            break;
        }
        if values.is_empty() {
            let name = name.to_string();
            return Err(self.err(eq_pos, AuxErrorKind::EmptyValues { name }));
        }
        Ok((values, gap))
    }

    fn value(
        &self,
        token: &str,
        pos: (usize, usize),
        after: Option<String>,
    ) -> Result<f64, AuxError> {
        parse_number(token).map_err(|e| {
            let kind = match e {
                NumberError::NotFinite => AuxErrorKind::NotFinite { text: clip(token) },
                NumberError::Invalid => AuxErrorKind::ExpectedNumber {
                    after,
                    found: Found::text(token),
                },
            };
            self.err(pos, kind)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The first rows of the guide's Figure 5, as laid out in the guide.
    const FIGURE5: &str = "\
* NONDIMENSIONAL DERIVATIVES - MACH = .2 , ALT = 0 (FEET)
PARAMETER VALUES,
COFLA, R(1,1) = .2
-1.0792 , 0 , 0 , 0 , .17945
-.30466 ,-.49536 , .17471 ,-.051224 , .016552
.14062 ,-.24182 ,-.36664 ,-.016024 ,-.11063
* NONDIMENSIONAL DERIVATIVES - MACH = .5 , ALT = 20000 (FEET)
PARAMETER VALUES,
COFLA, R(2,1) = .5
-.90016 , 0 , 0 , 0 , .14351
-.20612 ,-.34142 , .20193 ,-.012635 , .016794
.12467 ,-.082519 ,-.21188 ,-.0041288 ,-.107
* NONDIMENSIONAL DERIVATIVES - MACH = .8 , ALT = 40000 (FEET)
PARAMETER VALUES,
COFLA, R(3,1) = .8
-.87696 , 0 , 0 , 0 , .1146
-.27975 ,-.32948 , .30403 ,-.013859 , .0069713
.19462 ,-.040735 ,-.27367 ,-1.9728E-04 ,-.12567
";

    fn parse(text: &str) -> AuxFile {
        parse_ax(text, "t.ax").unwrap_or_else(|e| panic!("{e}"))
    }

    fn fail(text: &str) -> (usize, usize, AuxErrorKind, String) {
        let err = parse_ax(text, "t.ax").expect_err("should fail");
        let (line, column) = err.position().expect("a parse error");
        (
            line,
            column,
            err.kind().cloned().expect("a kind"),
            err.to_string(),
        )
    }

    fn text(s: &str) -> Found {
        Found::text(s)
    }

    #[test]
    fn figure5_rows_in_row_order() {
        let aux = parse(FIGURE5);
        assert_eq!(aux.file, "t.ax");
        assert_eq!(aux.assignments.len(), 3);
        for (k, a) in aux.assignments.iter().enumerate() {
            assert_eq!(a.name, "COFLA");
            assert_eq!(a.order, Order::RowMajor { start: (k + 1, 1) });
            assert_eq!(a.values.len(), 16);
            assert_eq!(a.column, 1);
        }
        let lines: Vec<usize> = aux.assignments.iter().map(|a| a.line).collect();
        assert_eq!(lines, [3, 9, 15]);
        let m08 = &aux.assignments[2].values;
        assert_eq!(m08[0], 0.8);
        assert_eq!(m08[1], -0.87696);
        assert_eq!(m08[5], 0.1146);
        assert_eq!(m08[14], -1.9728e-4);
        assert_eq!(m08[15], -0.12567);
        assert_eq!(aux.assignments[0].values[10], 0.016552);
    }

    #[test]
    fn figure5_fills_table_rows() {
        let aux = parse(FIGURE5);
        let mut cof = vec![f64::NAN; 4 * 16];
        assert_eq!(aux.fill("cofla", 4, 16, &mut cof).unwrap(), 3);
        assert_eq!(&cof[16..18], &[0.5, -0.90016]);
        assert_eq!(cof[2 * 16 + 13], -0.27367);
        assert!(cof[3 * 16..].iter().all(|v| v.is_nan()));
        let err = aux.fill("COFLA", 2, 16, &mut vec![0.0; 32]).unwrap_err();
        assert_eq!(err.position(), Some((15, 1)));
        assert_eq!(
            err.to_string(),
            "t.ax:15:1: `COFLA` starts at element (3,1), outside a 2x16 array"
        );
        let err = aux.fill("COFLA", 3, 15, &mut vec![0.0; 45]).unwrap_err();
        assert_eq!(
            err.to_string(),
            "t.ax:15:1: `COFLA` has 16 values from element (3,1), more than fit in a 3x15 array"
        );
    }

    #[test]
    fn scalars_and_vectors_on_one_line() {
        let aux = parse(
            "PARAMETER VALUES, QBRLL = 10000, SLL = 510.98\n\
             xyzpq = 12.6, 19.8, 34.2    CBRLL = 8.3242\n\
             U0LL = 235.92\tGLL=9.8,MLO=.8",
        );
        let got: Vec<(&str, Order, &[f64], usize, usize)> = aux
            .assignments
            .iter()
            .map(|a| {
                (
                    a.name.as_str(),
                    a.order,
                    a.values.as_slice(),
                    a.line,
                    a.column,
                )
            })
            .collect();
        assert_eq!(
            got,
            [
                ("QBRLL", Order::Scalar, &[10000.0][..], 1, 19),
                ("SLL", Order::Scalar, &[510.98][..], 1, 34),
                ("XYZPQ", Order::Vector, &[12.6, 19.8, 34.2][..], 2, 1),
                ("CBRLL", Order::Scalar, &[8.3242][..], 2, 29),
                ("U0LL", Order::Scalar, &[235.92][..], 3, 1),
                ("GLL", Order::Scalar, &[9.8][..], 3, 15),
                ("MLO", Order::Scalar, &[0.8][..], 3, 23),
            ]
        );
    }

    #[test]
    fn fortran_numbers() {
        let aux = parse("PARAMETER VALUES\nA = .2, 5., -1.9728E-04, 1.5D3, +2e+2, 7d-1, 0");
        assert_eq!(
            aux.assignments[0].values,
            [0.2, 5.0, -1.9728e-4, 1500.0, 200.0, 0.7, 0.0]
        );
        let aux = parse("PARAMETER VALUES\nIZXLD = -2,114,660");
        assert_eq!(aux.assignments[0].values, [-2.0, 114.0, 660.0]);
        assert_eq!(aux.assignments[0].order, Order::Vector);
        for bad in ["1.2.3", ".", "-", "1e", "E5", "1e+", "0x10", "1,5e"] {
            assert!(parse_number(bad).is_err(), "{bad}");
        }
        assert_eq!(parse_number("1e999"), Err(NumberError::NotFinite));
        assert_eq!(parse_number("-Inf"), Err(NumberError::NotFinite));
    }

    #[test]
    fn comments_only_in_column_one() {
        let aux = parse(
            "* header\n*PARAMETER VALUES,\nPARAMETER VALUES\n* between\nA = 1,\n* inside\n2\n\n   \nB = 3\n*",
        );
        assert_eq!(aux.assignments.len(), 2);
        assert_eq!(aux.assignments[0].values, [1.0, 2.0]);
        assert_eq!(aux.assignments[1].line, 10);
        let (line, col, kind, _) = fail("PARAMETER VALUES\n  * not a comment\n");
        assert_eq!((line, col), (2, 3));
        assert_eq!(kind, AuxErrorKind::ExpectedStatement { found: text("*") });
        assert!(parse("").assignments.is_empty());
        assert!(parse("* only\n* comments").assignments.is_empty());
    }

    #[test]
    fn key_phrase_forms() {
        let aux =
            parse("parameter   values,A=1\nParameter Values  \nB = 2\nPARAMETER VALUES,\nC = 3");
        let names: Vec<&str> = aux.assignments.iter().map(|a| a.name.as_str()).collect();
        assert_eq!(names, ["A", "B", "C"]);
        let (line, col, kind, msg) = fail("PARAMETER VALUES A = 1");
        assert_eq!((line, col), (1, 18));
        assert_eq!(
            kind,
            AuxErrorKind::ExpectedKeyPhraseComma { found: text("A") }
        );
        assert_eq!(
            msg,
            "t.ax:1:18: expected `,` or end of line after `PARAMETER VALUES`, found `A`"
        );
        let (line, col, kind, _) = fail("PARAMETER VALUES,, A = 1");
        assert_eq!((line, col), (1, 18));
        assert_eq!(kind, AuxErrorKind::ExpectedStatement { found: text(",") });
    }

    #[test]
    fn row_and_column_order() {
        let aux =
            parse("PARAMETER VALUES\nM, R(2,1) = 1, 2, 3, 4\nN C ( 1 , 2 ) = 5, 6, 7\nP = 8, 9");
        assert_eq!(aux.assignments[0].order, Order::RowMajor { start: (2, 1) });
        assert_eq!(
            aux.assignments[1].order,
            Order::ColumnMajor { start: (1, 2) }
        );
        assert_eq!(aux.assignments[2].order, Order::Vector);
        // 3x3 arrays stored row by row.
        let mut m = vec![0.0; 9];
        aux.fill("M", 3, 3, &mut m).unwrap();
        assert_eq!(m, [0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 4.0, 0.0, 0.0]);
        let mut n = vec![0.0; 9];
        aux.fill("N", 3, 3, &mut n).unwrap();
        assert_eq!(n, [0.0, 5.0, 0.0, 0.0, 6.0, 0.0, 0.0, 7.0, 0.0]);
        let mut p = vec![0.0; 4];
        aux.fill("p", 2, 2, &mut p).unwrap();
        assert_eq!(p, [8.0, 0.0, 9.0, 0.0]);
        assert_eq!(aux.fill("absent", 2, 2, &mut p).unwrap(), 0);
        assert_eq!(aux.last("m").map(|a| a.line), Some(2));
    }

    #[test]
    fn error_expected_number() {
        let (line, col, kind, msg) = fail("PARAMETER VALUES\n* c\nQBRLL = 1.2.3");
        assert_eq!((line, col), (3, 9));
        assert_eq!(
            kind,
            AuxErrorKind::ExpectedNumber {
                after: Some("=".into()),
                found: text("1.2.3")
            }
        );
        assert_eq!(msg, "t.ax:3:9: expected a number after `=`, found `1.2.3`");
        let err = parse_ax("PARAMETER VALUES\nQBRLL = 1.2.3", "Si3.ax").unwrap_err();
        assert_eq!(
            err.to_string(),
            "Si3.ax:2:9: expected a number after `=`, found `1.2.3`"
        );
        let (line, col, _, msg) = fail("PARAMETER VALUES\nA = 1, 2,, 3");
        assert_eq!((line, col), (2, 10));
        assert_eq!(msg, "t.ax:2:10: expected a number after `,`, found `,`");
        let (line, col, _, msg) = fail("PARAMETER VALUES\nA = 1 2 ... ETC");
        assert_eq!((line, col), (2, 9));
        assert_eq!(msg, "t.ax:2:9: expected a number after `2`, found `...`");
        let (line, col, _, msg) = fail("PARAMETER VALUES\nA = 1 = 2");
        assert_eq!((line, col), (2, 7));
        assert_eq!(msg, "t.ax:2:7: expected a number after `1`, found `=`");
        let (line, col, _, msg) = fail("PARAMETER VALUES\nA = B = 2");
        assert_eq!((line, col), (2, 5));
        assert_eq!(msg, "t.ax:2:5: expected a number after `=`, found `B`");
        let (_, _, _, msg) = fail("PARAMETER VALUES\nA = -2,114,660x");
        assert_eq!(msg, "t.ax:2:12: expected a number after `,`, found `660x`");
    }

    #[test]
    fn error_not_finite() {
        let (line, col, kind, msg) = fail("PARAMETER VALUES\nA = 1, 1e999");
        assert_eq!((line, col), (2, 8));
        assert_eq!(
            kind,
            AuxErrorKind::NotFinite {
                text: "1e999".into()
            }
        );
        assert_eq!(msg, "t.ax:2:8: value `1e999` is not a finite number");
        let (line, col, _, msg) = fail("PARAMETER VALUES\nA = 1, NaN");
        assert_eq!((line, col), (2, 8));
        assert_eq!(msg, "t.ax:2:8: value `NaN` is not a finite number");
        let (line, col, ..) = fail("PARAMETER VALUES\nA = -inf");
        assert_eq!((line, col), (2, 5));
    }

    #[test]
    fn error_empty_values() {
        let (line, col, kind, msg) = fail("PARAMETER VALUES\nQBRLL =\nSLL = 3");
        assert_eq!((line, col), (2, 7));
        assert_eq!(
            kind,
            AuxErrorKind::EmptyValues {
                name: "QBRLL".into()
            }
        );
        assert_eq!(msg, "t.ax:2:7: no values after `=` for `QBRLL`");
        let (line, col, ..) = fail("PARAMETER VALUES\nCOFLA, R(1,1) =   ");
        assert_eq!((line, col), (2, 15));
        let (line, col, kind, _) = fail("PARAMETER VALUES\nA = ,1");
        assert_eq!((line, col), (2, 5));
        assert_eq!(
            kind,
            AuxErrorKind::ExpectedNumber {
                after: Some("=".into()),
                found: text(",")
            }
        );
    }

    #[test]
    fn error_outside_group() {
        let (line, col, kind, msg) = fail("* no key phrase\n  QBRLL = 10000\n");
        assert_eq!((line, col), (2, 3));
        assert_eq!(
            kind,
            AuxErrorKind::OutsideGroup {
                name: "QBRLL".into()
            }
        );
        assert_eq!(
            msg,
            "t.ax:2:3: assignment to `QBRLL` before any `PARAMETER VALUES` line"
        );
        let (line, col, ..) = fail("PARAMETERVALUES, A = 1");
        assert_eq!((line, col), (1, 1));
    }

    #[test]
    fn error_expected_equals_and_index() {
        let (line, col, kind, msg) = fail("PARAMETER VALUES\nQBRLL 10000");
        assert_eq!((line, col), (2, 7));
        assert_eq!(
            kind,
            AuxErrorKind::ExpectedEquals {
                after: "QBRLL".into(),
                found: text("10000")
            }
        );
        assert_eq!(msg, "t.ax:2:7: expected `=` after `QBRLL`, found `10000`");
        let (line, col, _, msg) = fail("PARAMETER VALUES\nCOFLA, R(1,1) 3");
        assert_eq!((line, col), (2, 15));
        assert_eq!(
            msg,
            "t.ax:2:15: expected `=` after `COFLA, R(1,1)`, found `3`"
        );
        let (line, col, _, msg) = fail("PARAMETER VALUES\nQBRLL");
        assert_eq!((line, col), (2, 6));
        assert_eq!(
            msg,
            "t.ax:2:6: expected `=` after `QBRLL`, found end of file"
        );
        let (line, col, _, msg) = fail("PARAMETER VALUES\nQBRLL\n= 3");
        assert_eq!((line, col), (2, 6));
        assert_eq!(
            msg,
            "t.ax:2:6: expected `=` after `QBRLL`, found end of line"
        );
        let (line, col, kind, msg) = fail("PARAMETER VALUES\nCOFLA, X(1,1) = 1");
        assert_eq!((line, col), (2, 8));
        assert_eq!(
            kind,
            AuxErrorKind::ExpectedIndex {
                name: "COFLA".into(),
                found: text("X")
            }
        );
        assert_eq!(
            msg,
            "t.ax:2:8: expected `R(i,j)` or `C(i,j)` after `COFLA,`, found `X`"
        );
    }

    #[test]
    fn error_bad_index() {
        let cases = [
            ("A, R(0,1) = 1", (2, 6), "a row number (1, 2, ...)", "0"),
            ("A, R(,1) = 1", (2, 6), "a row number (1, 2, ...)", ","),
            ("A, r(1 1) = 1", (2, 8), "`,`", "1"),
            ("A, C(1,x) = 1", (2, 8), "a column number (1, 2, ...)", "x"),
            (
                "A, R(1,99999999999999999999999) = 1",
                (2, 8),
                "a column number (1, 2, ...)",
                "99999999999999999999999",
            ),
            ("A, R(1,2 = 1", (2, 10), "`)`", "="),
        ];
        for (line, pos, expected, found) in cases {
            let (l, c, kind, _) = fail(&format!("PARAMETER VALUES\n{line}"));
            assert_eq!((l, c), pos, "{line}");
            let convention = if line.contains('C') { 'C' } else { 'R' };
            assert_eq!(
                kind,
                AuxErrorKind::BadIndex {
                    convention,
                    expected,
                    found: text(found)
                },
                "{line}"
            );
        }
        let (.., msg) = fail("PARAMETER VALUES\nA, R(0,1) = 1");
        assert_eq!(
            msg,
            "t.ax:2:6: expected a row number (1, 2, ...) in `R(i,j)`, found `0`"
        );
    }

    #[test]
    fn error_missing_delimiter() {
        let (line, col, kind, msg) = fail("PARAMETER VALUES\nQBRLL = 10000   SLL = 510.98");
        assert_eq!((line, col), (2, 17));
        assert_eq!(kind, AuxErrorKind::MissingDelimiter { found: text("SLL") });
        assert_eq!(
            msg,
            "t.ax:2:17: expected `,` or four spaces between statements on one line, found `SLL`"
        );
        assert_eq!(
            parse("PARAMETER VALUES\nQBRLL = 10000    SLL = 510.98")
                .assignments
                .len(),
            2
        );
    }

    #[test]
    fn error_statement_start() {
        let (line, col, kind, _) = fail("PARAMETER VALUES\nA = 1\n= 2");
        assert_eq!((line, col), (3, 1));
        assert_eq!(kind, AuxErrorKind::ExpectedStatement { found: text("=") });
        let (line, col, _, msg) = fail("PARAMETER VALUES\n\u{e9}t\u{e9} = 1");
        assert_eq!((line, col), (2, 1));
        assert_eq!(
            msg,
            "t.ax:2:1: expected a parameter name or `PARAMETER VALUES`, found `\u{e9}t\u{e9}`"
        );
        let (.., msg) = fail("PARAMETER VALUES\n\u{1}\u{7f}");
        assert_eq!(
            msg,
            "t.ax:2:1: expected a parameter name or `PARAMETER VALUES`, found `\\u{1}\\u{7f}`"
        );
    }

    #[test]
    fn crlf_and_utf8() {
        let aux = parse("PARAMETER VALUES,\r\nA = 1,\r\n 2\r\n");
        assert_eq!(aux.assignments[0].values, [1.0, 2.0]);
        // CR alone ends a line too, and a byte-order mark is not text.
        let aux = parse("\u{feff}* c\rPARAMETER VALUES\r\n\nA = 1,\r 2\rB = 3");
        let got: Vec<(&str, usize, usize)> = aux
            .assignments
            .iter()
            .map(|a| (a.name.as_str(), a.line, a.column))
            .collect();
        assert_eq!(got, [("A", 4, 1), ("B", 6, 1)]);
        assert_eq!(
            split_lines("a\r\nb\n\rc\r"),
            [vec!['a'], vec!['b'], vec![], vec!['c'], vec![]]
        );
        let err = decode(b"\xef\xbb\xbfA\rB = 1\xff", "b.ax").unwrap_err();
        assert_eq!(err.to_string(), "b.ax:2:6: file is not valid UTF-8 text");
        let err = decode(b"PARAMETER VALUES\nA = 1\xff", "b.ax").unwrap_err();
        assert_eq!(err.to_string(), "b.ax:2:6: file is not valid UTF-8 text");
        assert!(matches!(
            read_ax(Path::new("/nonexistent/x.ax")),
            Err(AuxError::Io { .. })
        ));
    }

    fn data(name: &str) -> std::path::PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../data")
            .join(name)
    }

    #[test]
    fn nondimcoefs_data_file() {
        let aux = read_ax(&data("nondimcoefs.ax")).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(aux.assignments.len(), 8);
        let mut la = vec![f64::NAN; 4 * 16];
        let mut lo = vec![f64::NAN; 4 * 18];
        assert_eq!(aux.fill("COFLA", 4, 16, &mut la).unwrap(), 4);
        assert_eq!(aux.fill("COFLO", 4, 18, &mut lo).unwrap(), 4);
        assert!(la.iter().chain(&lo).all(|v| v.is_finite()));
        let machs: Vec<f64> = (0..4).map(|r| lo[r * 18]).collect();
        assert_eq!(machs, [0.2, 0.5, 0.8, 0.9]);
        assert_eq!(lo[2 * 18 + 13], -23.921); // CMQ, Mach .8
        assert_eq!(lo[5], -6.2088); // CZA, Mach .2
        assert_eq!(lo[2 * 18 + 4], -3.8182e-6); // XDE, Mach .8
        assert_eq!(lo[3 * 18 + 17], -0.0087); // CMO, Mach .9
        assert_eq!(la[2 * 16 + 14], -1.9728e-4); // NDA, Mach .8
        assert_eq!(la[3 * 16 + 11], 0.20665); // CNB, Mach .9
        assert_eq!(la[16 + 5], 0.14351); // YDR, Mach .5
    }

    #[test]
    fn si3_data_file() {
        let aux = read_ax(&data("si3.ax")).unwrap_or_else(|e| panic!("{e}"));
        let expected = [
            ("MASLL", 288460.0),
            ("U0LL", 235.92),
            ("TH0LL", 0.0),
            ("GLL", 9.8),
            ("SLL", 511.0),
            ("CBRLL", 8.3242),
            ("QBRLL", 8474.0),
            ("IYYLL", 4.4867e7),
            ("MASLD", 288460.0),
            ("U0LD", 235.92),
            ("TH0LD", 0.0),
            ("GLD", 9.8),
            ("IXXLD", 2.4805e7),
            ("IZZLD", 6.7368e7),
            ("IZXLD", -2.1146e6),
            ("SLD", 510.98),
            ("BRFLD", 59.644),
            ("QBRLD", 8474.0),
            ("MLO", 0.8),
            ("MLA", 0.8),
        ];
        let got: Vec<(&str, f64)> = aux
            .assignments
            .iter()
            .map(|a| {
                assert_eq!(a.order, Order::Scalar, "{}", a.name);
                (a.name.as_str(), a.values[0])
            })
            .collect();
        assert_eq!(got, expected);
    }

    #[test]
    fn never_panics() {
        // Every truncation of a valid file.
        for (k, _) in FIGURE5.char_indices() {
            let _ = parse_ax(&FIGURE5[..k], "t.ax");
        }
        // Random byte strings biased towards the format's own characters.
        const ALPHABET: &[u8] = b"*,= \t\n\r().+-0123456789eEdDRCrcABQ_PARAMETER VALUES";
        let mut rng =
            <rand::rngs::StdRng as rand::SeedableRng>::seed_from_u64(0x9e37_79b9_7f4a_7c15);
        for _ in 0..20_000 {
            let bytes = crate::io::random_text(&mut rng, ALPHABET, 80);
            let _ = decode(&bytes, "r.ax");
            let text = String::from_utf8_lossy(&bytes);
            let _ = parse_ax(&text, "r.ax");
            let _ = parse_ax(&format!("PARAMETER VALUES,\n{text}"), "r.ax");
            if let Ok(aux) = parse_ax(&format!("PARAMETER VALUES\n{text}"), "r.ax") {
                for a in &aux.assignments {
                    assert!(!a.values.is_empty() && a.values.iter().all(|v| v.is_finite()));
                    let _ = aux.fill(&a.name, 2, 3, &mut [0.0; 6]);
                }
            }
        }
        // Random single-byte mutations of the valid file.
        let base = FIGURE5.as_bytes();
        for _ in 0..5_000 {
            let mut bytes = base.to_vec();
            let at = rand::Rng::random_range(&mut rng, 0..bytes.len());
            bytes[at] = ALPHABET[rand::Rng::random_range(&mut rng, 0..ALPHABET.len())];
            let _ = parse_ax(&String::from_utf8_lossy(&bytes), "m.ax");
        }
    }
}
