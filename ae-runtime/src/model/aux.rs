//! EASY5 auxiliary input files applied to a model, whole or not at all.

use super::*;

/// Write an assignment's values into a flat row-major array of `cols` columns, in the
/// file's layout ([`crate::io::ax::fill_one`]). A plain list must give every element
/// (so that `-2,114,660`, three values, is not taken for one); a row-order write past
/// the last row adds rows, since a table's number of rows is its data's (EASY5's
/// variable dimension N).
pub(super) fn place(
    values: &mut Vec<f64>,
    cols: usize,
    assignment: &crate::io::Assignment,
) -> Result<(), ModelError> {
    use crate::io::Order;
    let cols = cols.max(1);
    let given = assignment.values.len();
    if matches!(assignment.order, Order::Scalar | Order::Vector) && given != values.len() {
        return Err(ModelError::WrongLength {
            instance: String::new(),
            name: assignment.name.clone(),
            expected: values.len(),
            given,
        });
    }
    if let Order::RowMajor { start: (r, c) } = assignment.order {
        let end = (r.max(1) - 1) * cols + (c.max(1) - 1) + given;
        if cols > 1 && end > values.len() {
            values.resize(end.div_ceil(cols) * cols, 0.0);
        }
    }
    let rows = values.len() / cols;
    crate::io::ax::fill_one(assignment, rows, cols, values).map_err(ModelError::Layout)
}

impl<C: Part> Model<C> {
    /// Apply an EASY5 auxiliary input file: each name is a parameter, free input or
    /// state (initial condition) followed by the instance name (`QBRLL` = `qbr` of
    /// `ll`). Arrays given in pieces (`R(3,1) = ...`) are assembled before they are
    /// set, so a table is checked once, whole.
    ///
    /// The file applies whole or not at all: on an error the model is left as it was.
    pub fn apply_aux(&mut self, aux: &crate::io::AuxFile) -> Result<(), ModelError> {
        let mut staged = self.clone();
        staged.apply_aux_in_place(aux)?;
        *self = staged;
        Ok(())
    }

    pub(super) fn apply_aux_in_place(
        &mut self,
        aux: &crate::io::AuxFile,
    ) -> Result<(), ModelError> {
        let located = |assignment: &crate::io::Assignment, e: ModelError| ModelError::InFile {
            file: aux.file.clone(),
            line: assignment.line,
            column: assignment.column,
            name: assignment.name.clone(),
            source: Box::new(e),
        };
        // Parameters gather all their pieces first: (instance, name, values, first assignment).
        let mut pending: Vec<(usize, String, Vec<f64>, &crate::io::Assignment)> = Vec::new();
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
            if let Some(current) = self.components.parameter(&self.instances[k].route, &item) {
                let cols = find_port(inst.meta.parameters, &item)
                    .map(|p| p.cols)
                    .unwrap_or(1);
                let slot = match pending.iter().position(|p| p.0 == k && p.1 == item) {
                    Some(i) => i,
                    None => {
                        pending.push((k, item.clone(), current, assignment));
                        pending.len() - 1
                    }
                };
                place(&mut pending[slot].2, cols, assignment).map_err(located)?;
            } else if let Ok(indices) = self.resolve(&full, Kind::Input) {
                let mut values: Vec<f64> = indices.iter().map(|&i| self.u[i]).collect();
                let cols = find_port(inst.meta.inputs, &item)
                    .map(|p| p.cols)
                    .unwrap_or(1);
                place(&mut values, cols, assignment).map_err(located)?;
                self.set_input(&full, &values).map_err(located)?;
            } else {
                let indices = self.resolve(&full, Kind::State).map_err(located)?;
                let mut values: Vec<f64> = indices.iter().map(|&i| self.x_initial[i]).collect();
                let cols = find_port(inst.meta.states, &item)
                    .map(|p| p.cols)
                    .unwrap_or(1);
                place(&mut values, cols, assignment).map_err(located)?;
                self.set_initial(&full, &values).map_err(located)?;
            }
        }
        for (k, item, values, first) in pending {
            self.components
                .set_parameter(&self.instances[k].route, &item, &values)
                .map_err(|source| {
                    let instance = self.instances[k].name.to_string();
                    located(first, ModelError::Parameter { instance, source })
                })?;
            self.refresh_initial_values(k);
        }
        Ok(())
    }

    /// `QBRLL` -> (index of `ll`, `qbr`); the split must be unique.
    pub(super) fn split_easy5_name(
        &self,
        name: &str,
        known: impl Fn(&ComponentMeta, &str) -> bool,
    ) -> Result<(usize, String), ModelError> {
        let upper = name.to_ascii_uppercase();
        let mut found = Vec::new();
        for (k, inst) in self.instances.iter().enumerate() {
            // EASY5 knows the instance by its own name: the last segment of its path.
            let suffix = self.short_name(k).to_ascii_uppercase();
            if let Some(item) = upper.strip_suffix(&suffix) {
                let item = item.to_ascii_lowercase();
                if !item.is_empty() && known(inst.meta, &item) {
                    found.push((k, item));
                }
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
