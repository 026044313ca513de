//! EASY5 auxiliary input files and matrix-editor files applied to a model, whole or
//! not at all.

use super::*;
use crate::io::ax::{fill_one, positions};
use crate::io::{Assignment, AuxErrorKind, AuxFile, MatrixFile, Order};
use crate::table::TableError;

/// Write an assignment's values into `values`, the flat row-major values of `port`
/// (`item` of `instance`), in the file's layout ([`fill_one`]); returns the index each
/// value went to. A plain list must give every element (so that `-2,114,660`, three
/// values, is not taken for one). Only a table (a port of no fixed rows: its number
/// of rows is its data's, EASY5's dimension N) grows, by a row-order piece past its
/// last row ([`grow_table`]); every index is checked against the real shape first.
fn place(
    values: &mut Vec<f64>,
    port: Option<&Port>,
    (instance, item): (&str, &str),
    assignment: &Assignment,
) -> Result<Vec<usize>, ModelError> {
    let cols = port.map_or(1, |p| p.cols).max(1);
    let given = assignment.values.len();
    if matches!(assignment.order, Order::Scalar | Order::Vector) && given != values.len() {
        return Err(ModelError::WrongLength {
            instance: instance.to_string(),
            name: item.to_string(),
            expected: values.len(),
            given,
        });
    }
    if let (Some(Port { rows: 0, .. }), Order::RowMajor { start }) = (port, assignment.order) {
        grow_table(values, cols, assignment, start)?;
    }
    let rows = values.len() / cols;
    fill_one(assignment, rows, cols, values).map_err(ModelError::Layout)?;
    let at = positions(assignment, rows, cols).map_err(ModelError::Layout)?;
    Ok(at.collect())
}

/// Adds the rows a row-order piece starting at `(row, col)` writes past the end of a
/// table of `cols` columns. The piece must start inside the table or at the first
/// element after it, and a row it adds must end with it: no element is left unset.
/// A column past the last is left for [`fill_one`] to refuse.
fn grow_table(
    values: &mut Vec<f64>,
    cols: usize,
    assignment: &Assignment,
    (row, col): (usize, usize),
) -> Result<(), ModelError> {
    if col == 0 || col > cols {
        return Ok(());
    }
    let rows = values.len() / cols;
    let first = row
        .checked_sub(1)
        .and_then(|r| r.checked_mul(cols))
        .map(|e| e + (col - 1));
    let first = match first {
        Some(first) if first <= values.len() => first,
        _ => {
            let name = assignment.name.clone();
            let kind = AuxErrorKind::PastTableEnd {
                name,
                row,
                col,
                rows,
            };
            return Err(ModelError::Layout(kind));
        }
    };
    // `first` is at most the length of a vector, `given` that of another: no overflow.
    let end = first + assignment.values.len();
    if end > values.len() {
        if !end.is_multiple_of(cols) {
            let kind = AuxErrorKind::RowUnfinished {
                name: assignment.name.clone(),
                row: end / cols + 1,
                col: end % cols + 1,
                cols,
            };
            return Err(ModelError::Layout(kind));
        }
        values.resize(end, 0.0);
    }
    Ok(())
}

/// A parameter being assembled from the pieces of an `.ax` file.
struct Pending<'a> {
    instance: usize,
    item: String,
    cols: usize,
    values: Vec<f64>,
    /// The piece that wrote each element last (`None`: the value before the file).
    writers: Vec<Option<&'a Assignment>>,
    /// The last piece.
    last: &'a Assignment,
}

impl<'a> Pending<'a> {
    /// The piece to blame for `error`: the one that wrote the element it names (for a
    /// table out of order, the row it names or the row before), else the last piece.
    fn blame(&self, error: &ParameterError) -> &'a Assignment {
        let writer = |element: usize| self.writers.get(element).copied().flatten();
        let row_start = |row: usize| row.checked_sub(1).map(|r| r * self.cols);
        let named = match error {
            ParameterError::NotFinite { index, .. } => writer(*index),
            ParameterError::Table {
                source: TableError::NotMonotone { row, .. },
                ..
            } => row_start(*row)
                .and_then(writer)
                .or_else(|| row_start(row.saturating_sub(1)).and_then(writer)),
            _ => None,
        };
        named.unwrap_or(self.last)
    }
}

impl<C: Part> Model<C> {
    /// Apply an EASY5 auxiliary input file: each name is a parameter, free input or
    /// state (initial condition) followed by the instance name (`QBRLL` = `qbr` of
    /// `ll`). Arrays given in pieces (`R(3,1) = ...`) are assembled before they are
    /// set, so a table is checked once, whole; an error in it names the piece that
    /// gave the offending value.
    ///
    /// The file applies whole or not at all: on an error the model is left as it was.
    pub fn apply_aux(&mut self, aux: &AuxFile) -> Result<(), ModelError> {
        let mut staged = self.clone();
        staged.apply_aux_in_place(aux)?;
        *self = staged;
        Ok(())
    }

    pub(super) fn apply_aux_in_place(&mut self, aux: &AuxFile) -> Result<(), ModelError> {
        let located = |assignment: &Assignment, e: ModelError| ModelError::InFile {
            file: aux.file.clone(),
            line: assignment.line,
            column: assignment.column,
            name: assignment.name.clone(),
            source: Box::new(e),
        };
        let mut pending: Vec<Pending> = Vec::new();
        for assignment in &aux.assignments {
            let located = |e| located(assignment, e);
            let settable = |meta: &ComponentMeta, item: &str| {
                [meta.parameters, meta.inputs, meta.states]
                    .iter()
                    .any(|ports| find_port(ports, item).is_some())
            };
            let (k, item) = self
                .split_easy5_name(&assignment.name, settable)
                .map_err(located)?;
            let inst = &self.instances[k];
            let full = format!("{}.{}", inst.name, item);
            if let Some(current) = self.components.parameter(&inst.route, &item) {
                let port = find_port(inst.meta.parameters, &item);
                let slot = match pending
                    .iter()
                    .position(|p| p.instance == k && p.item == item)
                {
                    Some(i) => i,
                    None => {
                        pending.push(Pending {
                            instance: k,
                            item: item.clone(),
                            cols: port.map_or(1, |p| p.cols).max(1),
                            writers: vec![None; current.len()],
                            values: current,
                            last: assignment,
                        });
                        pending.len() - 1
                    }
                };
                let p = &mut pending[slot];
                let at =
                    place(&mut p.values, port, (&inst.name, &item), assignment).map_err(located)?;
                p.writers.resize(p.values.len(), None);
                for i in at {
                    if let Some(w) = p.writers.get_mut(i) {
                        *w = Some(assignment);
                    }
                }
                p.last = assignment;
            } else if let Ok(indices) = self.resolve(&full, Kind::Input) {
                let mut values: Vec<f64> = indices.iter().map(|&i| self.u[i]).collect();
                let port = find_port(inst.meta.inputs, &item);
                place(&mut values, port, (&inst.name, &item), assignment).map_err(located)?;
                self.set_input(&full, &values).map_err(located)?;
            } else {
                let indices = self.resolve(&full, Kind::State).map_err(located)?;
                let mut values: Vec<f64> = indices.iter().map(|&i| self.x_initial[i]).collect();
                let port = find_port(inst.meta.states, &item);
                place(&mut values, port, (&inst.name, &item), assignment).map_err(located)?;
                self.set_initial(&full, &values).map_err(located)?;
            }
        }
        for p in pending {
            let k = p.instance;
            self.components
                .set_parameter(&self.instances[k].route, &p.item, &p.values)
                .map_err(|source| {
                    let instance = self.instances[k].name.to_string();
                    located(p.blame(&source), ModelError::Parameter { instance, source })
                })?;
            self.refresh_initial_values(k);
        }
        Ok(())
    }

    /// Set a parameter from a matrix-editor file (`model.set_parameter_from_matrix("lo",
    /// "cof", &read_matrix_file(path)?)`). The file's shape must be the parameter's: a
    /// table (`Table<C>`) takes any number of rows of its `C` columns, any other
    /// parameter its own rows and columns; else the error names both shapes.
    pub fn set_parameter_from_matrix(
        &mut self,
        instance: &str,
        name: &str,
        matrix: &MatrixFile,
    ) -> Result<(), ModelError> {
        let (k, name) = self.parameter_owner(instance, name)?;
        let name = name.as_str();
        let inst = &self.instances[k];
        if let Some(port) = find_port(inst.meta.parameters, name) {
            let (table, rows, cols) = (port.rows == 0, port.rows, port.cols);
            if matrix.cols != cols || !(table || matrix.rows == rows) {
                let expected = if table {
                    format!("rows of {cols} columns")
                } else {
                    format!("a {rows}x{cols} matrix")
                };
                let kind = AuxErrorKind::WrongShape {
                    rows: matrix.rows,
                    cols: matrix.cols,
                    expected,
                };
                return Err(ModelError::InFile {
                    file: matrix.file.clone(),
                    line: 1,
                    column: 1,
                    name: format!("{}.{}", inst.name, port.name),
                    source: Box::new(ModelError::Layout(kind)),
                });
            }
        }
        let owner = inst.name.clone();
        self.set_parameter(&owner, name, &matrix.values)
    }

    /// `QBRLL` -> (index of `ll`, `qbr`); the split must be unique.
    pub(super) fn split_easy5_name(
        &self,
        name: &str,
        known: impl Fn(&ComponentMeta, &str) -> bool,
    ) -> Result<(usize, String), ModelError> {
        let upper = name.to_ascii_uppercase();
        let mut found = Vec::new();
        // EASY5 knows an instance by its own name, the last segment of its path, and
        // so a flattened instance's part by the part's (`QLL`: `lon`'s `ll.q`).
        let instances = (0..self.instances.len()).map(|k| (k, self.short_name(k), ""));
        let parts = self.flattened_parts().into_iter().map(|(k, p)| (k, p, p));
        for (k, own_name, prefix) in instances.chain(parts) {
            let suffix = own_name.to_ascii_uppercase();
            let Some(item) = upper.strip_suffix(&suffix).filter(|i| !i.is_empty()) else {
                continue;
            };
            let item = match prefix {
                "" => item.to_ascii_lowercase(),
                _ => format!("{prefix}.{}", item.to_ascii_lowercase()),
            };
            if known(self.instances[k].meta, &item) {
                found.push((k, item));
            }
        }
        match found.len() {
            1 => Ok(found.remove(0)),
            0 => Err(ModelError::UnknownName {
                name: name.to_string(),
                hint: String::new(),
            }),
            _ => Err(ModelError::UnknownName {
                name: name.to_string(),
                hint: format!(
                    " unambiguously: it could be {}",
                    found
                        .iter()
                        .map(|(k, i)| format!("{}.{}", self.instances[*k].name, i))
                        .collect::<Vec<_>>()
                        .join(" or ")
                ),
            }),
        }
    }
}
