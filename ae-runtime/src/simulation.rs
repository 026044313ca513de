//! Running a model: consistent switch states at the start, the integrator, and the
//! recorded outputs as a [`TimeHistory`].

use crate::model::{Components, Model, ModelError, Signal};
use crate::ode::OdeSystem;
use crate::output::{OutputError, TimeHistory};
use crate::solve::{simulate, RunSummary, SimOptions, SolveError};

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum SimulationError {
    #[error(transparent)]
    Model(#[from] ModelError),
    #[error(transparent)]
    Solve(#[from] SolveError),
    #[error(transparent)]
    Output(#[from] OutputError),
    #[error("switch states did not settle at t = {t} s: {switch} keeps changing")]
    SwitchesUnsettled { t: f64, switch: String },
}

/// The recorded outputs and what the run cost.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    pub history: TimeHistory,
    pub summary: RunSummary,
}

impl<C: Components> Model<C> {
    /// Bring the switch states in line with the initial state: a switch whose
    /// zero-crossing function is already >= 0 at the start changes, repeatedly, until
    /// every function is negative (a gust starting at t = 0 is on from the start).
    pub fn initialize_switches(&mut self, t: f64, x: &[f64]) -> Result<(), SimulationError> {
        let n = self.n_events();
        let mut g = vec![0.0; n];
        for _ in 0..=4 * n {
            self.events(t, x, &mut g);
            let crossed: Vec<bool> = g.iter().map(|&v| v >= 0.0).collect();
            if !crossed.iter().any(|&c| c) {
                return Ok(());
            }
            self.apply_events(t, x, &crossed);
        }
        let first = g.iter().position(|&v| v >= 0.0).unwrap_or(0);
        Err(SimulationError::SwitchesUnsettled {
            t,
            switch: self.switch_label(first),
        })
    }

    /// Simulate from the initial state and record the named signals
    /// (`instance.port` or `instance.port(k)`, outputs or states) at every output time.
    pub fn simulate(
        &mut self,
        options: &SimOptions,
        record: &[&str],
    ) -> Result<Simulation, SimulationError> {
        let mut signals = Vec::with_capacity(record.len());
        let (mut names, mut units) = (Vec::new(), Vec::new());
        for name in record {
            let signal = self.signal(name)?;
            let labelled = match &signal {
                Signal::Outputs(indices) => indices
                    .iter()
                    .map(|&i| (self.output_label(i), self.output_unit(i)))
                    .collect::<Vec<_>>(),
                Signal::States(indices) => indices
                    .iter()
                    .map(|&i| (self.state_label(i), self.state_unit(i)))
                    .collect(),
            };
            for (label, unit) in labelled {
                names.push(label);
                units.push(unit.to_string());
            }
            signals.push(signal);
        }
        self.reset_switches();
        let x0 = self.initial_state().to_vec();
        self.initialize_switches(options.t_start, &x0)?;
        let mut history = TimeHistory::new(names, units);
        let mut row = Vec::new();
        let mut failure = None;
        let summary = simulate(self, &x0, options, |model, t, x| {
            model.evaluate_outputs(t, x);
            model.read(&signals, x, &mut row);
            if let Err(e) = history.push(t, &row) {
                failure.get_or_insert(e);
            }
        })?;
        if let Some(e) = failure {
            return Err(e.into());
        }
        Ok(Simulation { history, summary })
    }
}
