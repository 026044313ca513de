//! The flattened model as an integrator sees it: one right-hand side, one sparse
//! Jacobian, zero crossings, instants and samples.

use super::*;

use crate::ode::NonFiniteOrigin;
use crate::solve::{Event, Stats};

/// A run's progress as its integrator last reported it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Progress {
    pub(crate) t: f64,
    pub(crate) x: Vec<f64>,
    pub(crate) stats: Stats,
    pub(crate) events: Vec<Event>,
}

impl<C: Part> Model<C> {
    /// Forget the last run's progress (before a new one).
    pub(crate) fn clear_progress(&mut self) {
        self.progress = None;
    }

    /// The progress the integrator last reported, if the run got past its start.
    pub(crate) fn take_progress(&mut self) -> Option<Progress> {
        self.progress.take()
    }
}

impl<C: Part> crate::ode::OdeSystem for Model<C> {
    fn len(&self) -> usize {
        self.nx
    }

    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]) {
        // Outputs in evaluation order; an instance whose inputs are all known by then
        // gets its derivatives in the same call, the others once every input is in.
        self.hold_marked();
        for idx in 0..self.schedule.visits.len() {
            let derive = self.schedule.visits[idx].derive;
            self.visit(Visits::Order, idx, t, x, derive.then_some(&mut *dx));
        }
        for idx in 0..self.schedule.late.len() {
            self.visit(Visits::Late, idx, t, x, Some(&mut *dx));
        }
    }

    fn jacobian(&mut self, t: f64, x: &[f64], mut jac: faer::MatMut<'_, f64>) {
        // The sparse values, scattered (dense Jacobians are for small models).
        let mut values = vec![0.0; self.state_pattern.row_idx.len()];
        self.assemble_state_jacobian(t, x, &mut values);
        jac.fill(0.0);
        let pattern = &self.state_pattern;
        for j in 0..self.nx {
            for e in pattern.col_ptr[j]..pattern.col_ptr[j + 1] {
                jac[(pattern.row_idx[e], j)] = values[e];
            }
        }
    }

    fn jacobian_pattern(&self) -> Option<crate::ode::SparsityPattern> {
        Some(self.state_pattern.clone())
    }

    fn jacobian_values(&mut self, t: f64, x: &[f64], values: &mut [f64]) {
        self.hold_marked();
        self.assemble_state_jacobian(t, x, values);
    }

    fn n_events(&self) -> usize {
        self.nz
    }

    fn event_directions(&self) -> Vec<Direction> {
        self.instances
            .iter()
            .flat_map(|i| i.meta.directions.iter().copied())
            .collect()
    }

    /// Evaluates only the outputs the crossing functions read (through the inputs of
    /// the instances with switches), as `evaluate_outputs` would compute them.
    fn events(&mut self, t: f64, x: &[f64], g: &mut [f64]) {
        for idx in 0..self.schedule.events.len() {
            self.visit(Visits::Events, idx, t, x, None);
        }
        let schedule = &self.schedule;
        for v in &schedule.switched {
            schedule.gather(v, &mut self.u, &self.y);
            let range = self.offsets[v.k].z..self.offsets[v.k + 1].z;
            self.components.zero_crossings(
                schedule.route(v),
                t,
                &x[v.x.clone()],
                &self.s[v.s.clone()],
                &self.u[v.u.clone()],
                &mut g[range],
            );
        }
    }

    /// Every update of the round is computed from the values before it (outputs and
    /// inputs evaluated once, at the pre-instant state), then all are written.
    fn apply_events(
        &mut self,
        t: f64,
        x: &mut [f64],
        fired: &[bool],
        sample: bool,
    ) -> Result<(), SolveError> {
        self.evaluate_outputs(t, x);
        self.check_requirements(t, x)?;
        self.s_new.copy_from_slice(&self.s);
        self.x_new.copy_from_slice(x);
        // Clocks whose samples fall within the smallest step of `t` sample here too:
        // 0.02 * 15 = 0.3 but 0.05 * 6 = 0.30000000000000004, and no step fits between.
        let coincide = crate::solve::events::min_step(t);
        for k in 0..self.instances.len() {
            let meta = self.instances[k].meta;
            let (s, xk, u, _) = self.slices(k, x);
            let xr = self.offsets[k].x..self.offsets[k].x + meta.nx();
            let z = self.offsets[k].z;
            let fired_here = fired.get(z..z + meta.ns()).unwrap_or(&[]);
            if fired_here.iter().any(|&f| f) {
                self.components.switch_updates(
                    &self.instances[k].route,
                    fired_here,
                    t,
                    xk,
                    &self.s[s.clone()],
                    &self.u[u.clone()],
                    &mut self.s_new[s.clone()],
                    &mut self.x_new[xr],
                );
            }
            let due = self.clocks[k].filter(|c| sample && c.next() - t < coincide);
            if let Some(clock) = due {
                self.components.sample_update(
                    &self.instances[k].route,
                    t,
                    xk,
                    &self.s[s.clone()],
                    &self.u[u],
                    self.streams[k]
                        .get_or_insert_with(|| Stream::new(self.seed, &self.instances[k].name)),
                    &mut self.s_new[s],
                );
                // The interval in force at this sample sets the next one.
                let [tau, _] = self.clock_at(k, t, x)?;
                self.clocks[k] = Some(clock.after_sample(t, tau));
            }
        }
        if let Some(i) = crate::solve::events::first_non_finite(&self.x_new) {
            return Err(SolveError::NonFinite {
                t,
                state: format!("{} (reset)", self.state_label(i)),
                value: self.x_new[i],
            });
        }
        if let Some(i) = crate::solve::events::first_non_finite(&self.s_new) {
            return Err(SolveError::NonFinite {
                t,
                state: self.discrete_label(i),
                value: self.s_new[i],
            });
        }
        self.s.copy_from_slice(&self.s_new);
        x.copy_from_slice(&self.x_new);
        self.next_sample = self.earliest_sample();
        Ok(())
    }

    fn next_sample(&self) -> Option<f64> {
        self.next_sample
    }

    fn event_name(&self, i: usize) -> String {
        self.switch_label(i)
    }

    fn state_name(&self, i: usize) -> String {
        self.state_label(i)
    }

    /// The first output, in evaluation order, that the last evaluation left
    /// non-finite, where a NaN entered (an output feeds the components evaluated after
    /// it); `None` when a component's own entry of `values` went non-finite first (its
    /// state then names it).
    fn diagnose_non_finite(&self, values: &[f64]) -> Option<NonFiniteOrigin> {
        let mut first = None;
        for v in &self.schedule.visits {
            let (o, meta) = (&self.offsets[v.k], self.instances[v.k].meta);
            // Outputs no input reads were not evaluated (and feed no one).
            if v.read {
                first = (o.y..o.y + meta.ny()).find(|&i| !self.y[i].is_finite());
            }
            let own = values.get(o.x..o.x + meta.nx()).unwrap_or(&[]);
            if first.is_some() || own.iter().any(|v| !v.is_finite()) {
                break;
            }
        }
        let i = first?;
        let fed: Vec<String> = (0..self.source.len())
            .filter(|&j| self.source[j] == Some(i))
            .map(|j| self.input_label(j))
            .collect();
        Some(NonFiniteOrigin {
            signal: self.output_label(i),
            value: self.y[i],
            feeds: fed.join(", "),
        })
    }

    fn progress(&mut self, t: f64, x: &[f64], stats: &Stats, events: &[Event]) {
        match &mut self.progress {
            Some(p) => {
                p.t = t;
                p.x.clear();
                p.x.extend_from_slice(x);
                p.stats = *stats;
                // Events are only ever appended.
                let known = p.events.len().min(events.len());
                p.events.extend_from_slice(&events[known..]);
            }
            None => {
                self.progress = Some(Progress {
                    t,
                    x: x.to_vec(),
                    stats: *stats,
                    events: events.to_vec(),
                })
            }
        }
    }
}
