//! Discrete states: switches and sample states, the sample clocks, the seeded
//! random streams, and what a model does at an instant (see `crate::solve::events`).

use super::*;

/// The sample clock of one instance: samples at `anchor + count * tau`. Re-anchored
/// when `tau` changes, so that a constant interval accumulates no rounding.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Clock {
    pub(super) anchor: f64,
    pub(super) count: u64,
    pub(super) tau: f64,
}

impl Clock {
    /// The clock after a sample at `t` with the interval `tau` then in force.
    pub(super) fn after_sample(self, t: f64, tau: f64) -> Clock {
        if tau == self.tau {
            Clock {
                count: self.count + 1,
                ..self
            }
        } else {
            Clock {
                anchor: t,
                count: 1,
                tau,
            }
        }
    }

    pub(super) fn next(&self) -> f64 {
        self.anchor + self.count as f64 * self.tau
    }
}

impl<C: Part> Model<C> {
    /// Current discrete states: per instance, its switches then its sample states.
    pub fn discrete_states(&self) -> &[f64] {
        &self.s
    }

    /// Current switch states, in the order of the zero-crossing functions (an
    /// [`crate::solve::Event`]'s `index` is a position here; names by
    /// [`Model::switch_label`]).
    pub fn switch_states(&self) -> Vec<f64> {
        (0..self.instances.len())
            .flat_map(|k| {
                let start = self.offsets[k].s;
                self.s[start..start + self.instances[k].meta.ns()]
                    .iter()
                    .copied()
            })
            .collect()
    }

    /// Current sample states (names by [`Model::sample_label`]).
    pub fn sample_states(&self) -> Vec<f64> {
        (0..self.nd).map(|j| self.s[self.sample_slot(j)]).collect()
    }

    /// Where switch scalar `i` lives in the discrete vector.
    pub(super) fn switch_slot(&self, i: usize) -> usize {
        let (k, _, _) = self
            .owner_port(i, |o| o.z, |m| m.switches)
            .unwrap_or((0, &EMPTY_PORT, 0));
        self.offsets[k].s + i - self.offsets[k].z
    }

    /// Number of switch scalars (zero-crossing functions).
    pub fn n_switches(&self) -> usize {
        self.nz
    }

    /// Restore the discrete states to their initial values (before a new run).
    pub fn reset_switches(&mut self) {
        self.s.copy_from_slice(&self.s_initial);
    }

    /// The seed of the model's random streams (0 unless set). Each instance draws
    /// from its own stream, derived from this seed, its name and its integer parameter
    /// `see` if it has one (EASY5's SEE of GA, BW and WM; see
    /// [`crate::random::Stream`]), restarted at the beginning of every run.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Set the seed of the model's random streams.
    pub fn set_seed(&mut self, seed: u64) {
        self.seed = seed;
    }

    /// [`Model::reset_discrete`] at a state already checked.
    pub(crate) fn reset_discrete_at(&mut self, t: f64, x: &[f64]) -> Result<(), SolveError> {
        self.reset_switches();
        for (stream, inst) in self.streams.iter_mut().zip(&self.instances) {
            if inst.meta.nd() == 0 {
                continue; // draws nothing
            }
            // EASY5's SEE: an instance's own seed parameter, when it has one.
            let see = self
                .components
                .parameter(&inst.route, "see")
                .and_then(|v| v.first().copied())
                .map_or(0, |see| see as i64 as u64);
            *stream = Some(Stream::with_see(self.seed, &inst.name, see));
        }
        self.evaluate_outputs(t, x);
        self.check_requirements(t, x)?;
        for k in 0..self.instances.len() {
            self.clocks[k] = None;
            if self.instances[k].meta.nd() == 0 {
                continue;
            }
            let [tau, offset] = self.clock_at(k, t, x)?;
            self.clocks[k] = Some(Clock {
                anchor: t + offset,
                count: 0,
                tau,
            });
        }
        self.next_sample = self.earliest_sample();
        Ok(())
    }

    /// Every instance's `require`s at `(t, x)`, the outputs evaluated there: the first
    /// that fails, as an error naming the instance.
    pub(super) fn check_requirements(&self, t: f64, x: &[f64]) -> Result<(), SolveError> {
        for (k, inst) in self.instances.iter().enumerate() {
            if inst.meta.requirements.is_empty() {
                continue;
            }
            let (s, xk, u, _) = self.slices(k, x);
            let broken = self
                .components
                .requirement(&inst.route, t, xk, &self.s[s], &self.u[u]);
            if let Some(message) = broken {
                return Err(SolveError::Requirement {
                    t,
                    instance: inst.name.to_string(),
                    message,
                });
            }
        }
        Ok(())
    }

    /// The `[tau, offset]` of instance `k`'s clock at `(t, x)`, checked.
    pub(super) fn clock_at(&self, k: usize, t: f64, x: &[f64]) -> Result<[f64; 2], SolveError> {
        let (s, xk, u, _) = self.slices(k, x);
        let [tau, offset] =
            self.components
                .sample_clock(&self.instances[k].route, t, xk, &self.s[s], &self.u[u]);
        if !(tau > 0.0 && tau.is_finite() && offset.is_finite()) {
            return Err(SolveError::SampleInterval {
                t,
                instance: self.instances[k].name.to_string(),
                tau: if offset.is_finite() { tau } else { offset },
            });
        }
        Ok([tau, offset])
    }

    pub(super) fn earliest_sample(&self) -> Option<f64> {
        self.clocks
            .iter()
            .flatten()
            .map(Clock::next)
            .min_by(f64::total_cmp)
    }

    /// Current value of sample-state scalar `j` (names by [`Model::sample_label`]).
    pub fn sample_value(&self, j: usize) -> Result<f64, ModelError> {
        if j >= self.nd {
            return Err(ModelError::IndexOutOfRange {
                kind: "sample state",
                index: j,
                len: self.nd,
            });
        }
        Ok(self.s[self.sample_slot(j)])
    }

    /// Where sample-state scalar `j` lives in the discrete vector.
    pub(super) fn sample_slot(&self, j: usize) -> usize {
        let (k, _, _) = self
            .owner_port(j, |o| o.d, |m| m.samples)
            .unwrap_or((0, &EMPTY_PORT, 0));
        let o = &self.offsets[k];
        o.s + self.instances[k].meta.ns() + j - o.d
    }
}
