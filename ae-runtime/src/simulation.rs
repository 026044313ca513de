//! Running a model: consistent switch states at the start, the integrator, and the
//! recorded outputs as a [`TimeHistory`].

use crate::model::{Model, ModelError, Part, Signal};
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
}

/// The recorded outputs and what the run did: its statistics, its switch events and
/// its final continuous state (the final discrete states stay in the model:
/// [`Model::switch_states`], [`Model::sample_states`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    pub history: TimeHistory,
    /// Steps, evaluations, factorisations, instants.
    pub stats: crate::solve::Stats,
    /// The switch events, in time order (`index` names a switch: [`Model::switch_label`]).
    pub events: Vec<crate::solve::Event>,
    pub final_state: Vec<f64>,
}

impl<C: Part> Model<C> {
    /// Bring the discrete states in line with the state `x` at `t`, as a run starting
    /// there does: everything discrete restarts ([`Model::reset_discrete`]), then the
    /// start instant is resolved (samples due at `t`, and every switch whose function
    /// is already past its threshold, cascading; see [`crate::solve::events`]).
    /// Returns the state after the instant's resets (`x` itself when none applies).
    pub fn initialize_switches(&mut self, t: f64, x: &[f64]) -> Result<Vec<f64>, SimulationError> {
        self.reset_discrete(t, x)?;
        let mut x = x.to_vec();
        crate::solve::events::resolve_start(self, t, &mut x)?;
        Ok(x)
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
                Signal::Samples(indices) => indices
                    .iter()
                    .map(|&j| (self.sample_label(j), self.sample_unit(j)))
                    .collect(),
            };
            for (label, unit) in labelled {
                names.push(label);
                units.push(unit.to_string());
            }
            signals.push(signal);
        }
        let x0 = self.initial_state().to_vec();
        self.reset_discrete(options.t_start, &x0)?;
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
        let RunSummary {
            stats,
            events,
            final_state,
        } = summary;
        Ok(Simulation {
            history,
            stats,
            events,
            final_state,
        })
    }
}
