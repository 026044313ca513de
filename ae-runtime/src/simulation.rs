//! Running a model: consistent switch states at the start, the integrator, and the
//! recorded outputs as a [`TimeHistory`].

use crate::model::{Model, ModelError, Part, Signal};
use crate::ode::Compact;
use crate::output::{OutputError, TimeHistory};
use crate::solve::{simulate, RunSummary, SimOptions, SolveError};

/// Why a run failed.
#[derive(Debug, thiserror::Error)]
pub enum SimulationError {
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The run stopped before it got past its start (its options, its initial state,
    /// the instant at `t_start`): nothing was recorded.
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// The run started and stopped early with `error`. `partial` holds what it did up
    /// to there: the outputs recorded, the statistics and events up to the last
    /// accepted step, and the state there (`partial.final_state`; its time is
    /// `partial.t_reached`).
    #[error("{error}")]
    Failed {
        error: SolveError,
        partial: Box<Simulation>,
    },
    /// The run would record more rows than [`SimOptions::max_output_rows`]; refused
    /// before it started.
    #[error(
        "recording {signals} values every {} s over {} s takes {} rows, about {}; \
         that is more than SimOptions::max_output_rows = {max_output_rows} (raise it, \
         or dt_out)",
        Compact(*.dt_out), Compact(*.span), Compact(*.rows), memory(*.bytes)
    )]
    TooManyOutputs {
        signals: usize,
        dt_out: f64,
        span: f64,
        rows: f64,
        bytes: f64,
        max_output_rows: usize,
    },
    #[error(transparent)]
    Output(#[from] OutputError),
}

/// `bytes` in MB or GB, to a tenth.
fn memory(bytes: f64) -> String {
    let (value, unit) = if bytes >= 1e9 {
        (bytes / 1e9, "GB")
    } else {
        (bytes / 1e6, "MB")
    };
    format!("{} {unit}", Compact((value * 10.0).round() / 10.0))
}

impl SimulationError {
    /// The partial results of a run that started and failed.
    pub fn partial(&self) -> Option<&Simulation> {
        match self {
            SimulationError::Failed { partial, .. } => Some(partial),
            _ => None,
        }
    }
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
    /// The time of `final_state`: `t_stop`, or for a failed run the end of its last
    /// accepted step.
    pub t_reached: f64,
}

impl<C: Part> Model<C> {
    /// Everything discrete back to the start of a run at `(t, x)`: the discrete
    /// states to their initial values, the random streams to their first draw, and
    /// each sample clock to its first sample at `t + offset`.
    pub fn reset_discrete(&mut self, t: f64, x: &[f64]) -> Result<(), SimulationError> {
        self.check_state("reset_discrete", t, x)?;
        Ok(self.reset_discrete_at(t, x)?)
    }

    /// Bring the discrete states in line with the state `x` at `t`, as a run starting
    /// there does: everything discrete restarts ([`Model::reset_discrete`]), then the
    /// start instant is resolved (samples due at `t`, and every switch whose function
    /// is already past its threshold, cascading; see [`crate::solve::events`]).
    /// Returns the state after the instant's resets (`x` itself when none applies).
    pub fn initialize_switches(&mut self, t: f64, x: &[f64]) -> Result<Vec<f64>, SimulationError> {
        self.check_state("initialize_switches", t, x)?;
        self.reset_discrete(t, x)?;
        let mut x = x.to_vec();
        crate::solve::events::resolve_start(self, t, &mut x)?;
        Ok(x)
    }

    /// Simulate from the initial state and record the named signals
    /// (`instance.port` or `instance.port(k)`, outputs or states) at every output time.
    ///
    /// A run that fails once started returns [`SimulationError::Failed`], which keeps
    /// what was recorded up to the failure.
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
        let rows = options.output_rows();
        if rows > options.max_output_rows as f64 {
            return Err(SimulationError::TooManyOutputs {
                signals: names.len(),
                dt_out: options.dt_out,
                span: options.t_stop - options.t_start,
                rows,
                bytes: rows * TimeHistory::bytes_per_row(names.len()) as f64,
                max_output_rows: options.max_output_rows,
            });
        }
        let x0 = self.initial_state().to_vec();
        self.reset_discrete(options.t_start, &x0)?;
        let mut history = TimeHistory::new(names, units);
        let mut row = Vec::new();
        let mut failure: Option<SimulationError> = None;
        self.clear_progress();
        let result = simulate(self, &x0, options, |model, t, x| {
            model.evaluate_outputs(t, x);
            let pushed = model
                .read(&signals, x, &mut row)
                .map_err(SimulationError::from)
                .and_then(|()| history.push(t, &row).map_err(SimulationError::from));
            if let Err(e) = pushed {
                failure.get_or_insert(e);
            }
        });
        if let Some(e) = failure {
            return Err(e);
        }
        match result {
            Ok(RunSummary {
                stats,
                events,
                final_state,
            }) => Ok(Simulation {
                history,
                stats,
                events,
                final_state,
                t_reached: options.t_stop,
            }),
            Err(error) => Err(match self.take_progress() {
                Some(progress) => SimulationError::Failed {
                    error,
                    partial: Box::new(Simulation {
                        history,
                        stats: progress.stats,
                        events: progress.events,
                        final_state: progress.x,
                        t_reached: progress.t,
                    }),
                },
                None => SimulationError::Solve(error),
            }),
        }
    }
}
