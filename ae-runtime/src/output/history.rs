//! A time history: named variables sampled at output times, written as CSV.

use super::OutputError;
use std::path::Path;

/// Values of named variables at a sequence of times: `rows[k][j]` is variable
/// `names[j]` (in `units[j]`) at `time[k]`.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct TimeHistory {
    /// Variable names (`"theta"`, `"LL.Q"`, ...).
    pub names: Vec<String>,
    /// One unit per name (`"rad"`); empty when dimensionless or unknown.
    pub units: Vec<String>,
    /// Output times, s.
    pub time: Vec<f64>,
    /// One row per output time, one value per variable.
    pub rows: Vec<Vec<f64>>,
}

impl<'a> IntoIterator for &'a TimeHistory {
    type Item = (f64, &'a [f64]);
    type IntoIter = Box<dyn Iterator<Item = (f64, &'a [f64])> + 'a>;

    fn into_iter(self) -> Self::IntoIter {
        Box::new(self.iter())
    }
}

impl TimeHistory {
    /// An empty history of the variables `names` with their `units`; missing units
    /// are left empty and surplus ones dropped.
    pub fn new<N, U>(names: N, units: U) -> TimeHistory
    where
        N: IntoIterator,
        N::Item: Into<String>,
        U: IntoIterator,
        U::Item: Into<String>,
    {
        let names: Vec<String> = names.into_iter().map(Into::into).collect();
        let mut units: Vec<String> = units.into_iter().map(Into::into).collect();
        units.resize(names.len(), String::new());
        TimeHistory {
            names,
            units,
            time: Vec::new(),
            rows: Vec::new(),
        }
    }

    /// Appends the values of every variable at time `t`; refused (and nothing
    /// appended) unless there is exactly one value per variable.
    pub fn push(&mut self, t: f64, values: &[f64]) -> Result<(), OutputError> {
        if values.len() != self.names.len() {
            return Err(OutputError::RowLength {
                time: t,
                expected: self.names.len(),
                got: values.len(),
            });
        }
        self.time.push(t);
        self.rows.push(values.to_vec());
        Ok(())
    }

    /// Memory one row of `signals` values takes in a history: its time, the row's
    /// vector and its values (what [`crate::SimOptions::max_output_rows`] guards).
    pub fn bytes_per_row(signals: usize) -> usize {
        let f64_size = std::mem::size_of::<f64>();
        f64_size + std::mem::size_of::<Vec<f64>>() + signals * f64_size
    }

    /// Number of output times.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// True when nothing has been pushed.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// The rows with their times, in time order: `for (t, row) in history.iter()`.
    pub fn iter(&self) -> impl Iterator<Item = (f64, &[f64])> + '_ {
        self.time
            .iter()
            .copied()
            .zip(self.rows.iter().map(Vec::as_slice))
    }

    /// The variables, each with its values at every output time:
    /// `for (name, values) in history.signals()`.
    pub fn signals(&self) -> impl Iterator<Item = (&str, Vec<f64>)> + '_ {
        self.names.iter().enumerate().map(|(j, name)| {
            let values = self
                .rows
                .iter()
                .map(|row| row.get(j).copied().unwrap_or(f64::NAN))
                .collect();
            (name.as_str(), values)
        })
    }

    /// Index of variable `name`, if there is one: its full name (`lon.ll.q`), or the end
    /// of one after a `.` when only one name ends so (`ll.q`), as a signal may be asked
    /// for by a shorter path than the one recorded.
    pub fn index_of(&self, name: &str) -> Option<usize> {
        if let Some(j) = self.names.iter().position(|n| n == name) {
            return Some(j);
        }
        let ending = format!(".{name}");
        let mut matches = (0..self.names.len()).filter(|&j| self.names[j].ends_with(&ending));
        match (matches.next(), matches.next()) {
            (Some(j), None) => Some(j),
            _ => None,
        }
    }

    /// The values of variable `name` at every output time; `"time"` (unless a
    /// variable has that name) gives the times. `None` for an unknown name.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        match self.index_of(name) {
            Some(j) => Some(
                self.rows
                    .iter()
                    .map(|row| row.get(j).copied().unwrap_or(f64::NAN))
                    .collect(),
            ),
            None if name == "time" => Some(self.time.clone()),
            None => None,
        }
    }

    /// The CSV header: `time`, then `name [unit]` per variable (just `name` when the
    /// unit is empty).
    pub fn header(&self) -> Vec<String> {
        let variables = self.names.iter().enumerate().map(|(j, name)| {
            match self.units.get(j).map(|u| u.trim()) {
                Some(unit) if !unit.is_empty() => format!("{name} [{unit}]"),
                _ => name.clone(),
            }
        });
        std::iter::once("time".to_string())
            .chain(variables)
            .collect()
    }

    /// Writes the history to `path` as CSV: the [header](TimeHistory::header), then
    /// one line per output time. Numbers are written in Rust's shortest round-trip
    /// form, so reading them back gives the same `f64`s.
    pub fn write_csv(&self, path: impl AsRef<Path>) -> Result<(), OutputError> {
        let path = path.as_ref();
        let csv_error = |source| OutputError::Csv {
            path: path.to_path_buf(),
            source,
        };
        let mut writer = csv::Writer::from_path(path).map_err(csv_error)?;
        writer.write_record(self.header()).map_err(csv_error)?;
        for (t, row) in self.time.iter().zip(&self.rows) {
            let record = std::iter::once(t).chain(row).map(|x| format!("{x:?}"));
            writer.write_record(record).map_err(csv_error)?;
        }
        writer.flush().map_err(|source| OutputError::Io {
            path: path.to_path_buf(),
            source,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::super::tests::scratch_dir;
    use super::*;

    fn sample() -> TimeHistory {
        let mut h = TimeHistory::new(["theta", "q", "mach"], ["rad", "rad/s"]);
        let rows = [
            (0.0, [0.0, 1.0, 0.8]),
            (
                0.1,
                [0.099_833_416_646_828_15, 0.995_004_165_278_025_8, 0.8],
            ),
            (
                0.2,
                [1.234_567_890_123_456_7e-7, -3.5e12, 0.800_000_000_000_1],
            ),
            (0.30000000000000004, [-1e-300, f64::MAX, 0.8]),
        ];
        for (t, values) in rows {
            h.push(t, &values).unwrap();
        }
        h
    }

    #[test]
    fn csv_round_trip() {
        let history = sample();
        let dir = scratch_dir("csv");
        let path = dir.join("history.csv");
        history.write_csv(&path).unwrap();

        let mut reader = csv::Reader::from_path(&path).unwrap();
        let header: Vec<String> = reader
            .headers()
            .unwrap()
            .iter()
            .map(str::to_string)
            .collect();
        assert_eq!(header, ["time", "theta [rad]", "q [rad/s]", "mach"]);
        let mut count = 0;
        for (k, record) in reader.records().enumerate() {
            let values: Vec<f64> = record.unwrap().iter().map(|s| s.parse().unwrap()).collect();
            assert_eq!(values.len(), 4);
            assert!((values[0] - history.time[k]).abs() <= 1e-12);
            for (got, want) in values[1..].iter().zip(&history.rows[k]) {
                assert!(
                    (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                    "{got} {want}"
                );
            }
            count += 1;
        }
        assert_eq!(count, history.len());
    }

    #[test]
    fn columns_by_name() {
        let history = sample();
        assert_eq!(history.column("mach").unwrap()[1], 0.8);
        assert_eq!(history.column("q").unwrap()[0], 1.0);
        assert_eq!(history.column("time").unwrap()[2], 0.2);
        assert!(history.column("alpha").is_none());
        assert_eq!(history.units[2], "");
    }

    #[test]
    fn wrong_row_length_is_refused() {
        let mut history = sample();
        let err = history.push(0.4, &[1.0]).unwrap_err();
        assert!(matches!(
            err,
            OutputError::RowLength {
                expected: 3,
                got: 1,
                ..
            }
        ));
        assert_eq!(history.len(), 4);
    }

    #[test]
    fn csv_error_names_the_path() {
        let dir = scratch_dir("csv-error");
        let path = dir.join("no-such-dir").join("h.csv");
        let err = sample().write_csv(&path).unwrap_err();
        assert!(err.to_string().contains("h.csv"), "{err}");
    }
}
