//! Exact linearisation: the continuous model (sample states as their continuous
//! equivalents) and the exact sampled-data model.

use super::*;

/// A row of C and D: an output's row of the Jacobian, or a state or sample state
/// itself (a unit entry in its model column).
pub(super) enum OutputRow {
    Row(usize),
    Column(usize),
}

/// What [`Model::linear_blocks`] returns.
pub(super) struct LinearBlocks {
    blocks: crate::linear::SampledBlocks,
    /// Instance and interval of each analysed sample state.
    taus: Vec<(usize, f64)>,
    state_names: Vec<String>,
    input_names: Vec<String>,
    output_names: Vec<String>,
}

impl<C: Part> Model<C> {
    /// States that linear analysis keeps (all but the frozen ones).
    pub fn analysed_states(&self) -> Vec<usize> {
        (0..self.nx)
            .filter(|&i| !self.x_frozen[i] && !self.declared_frozen_state(i))
            .collect()
    }

    /// Sample states that linear analysis keeps (all but the frozen ones).
    pub fn analysed_samples(&self) -> Vec<usize> {
        (0..self.nd)
            .filter(|&j| !self.d_frozen[j] && !self.declared_frozen_sample(j))
            .collect()
    }

    fn declared_frozen_state(&self, i: usize) -> bool {
        self.port_of(i, |o| o.x, |m| m.states)
            .is_none_or(|p| p.frozen)
    }

    fn declared_frozen_sample(&self, j: usize) -> bool {
        self.port_of(j, |o| o.d, |m| m.samples)
            .is_none_or(|p| p.frozen)
    }

    /// Leaves the state or sample state `name` (a port, or one element `name(k)`) out
    /// of linear analysis, as EASY5 freezes a state: it keeps its value at the
    /// operating point and does not appear in A (a pilot-input filter, an unused
    /// sensor channel). Simulation is unchanged. [`Model::unfreeze`] undoes it.
    pub fn freeze(&mut self, name: &str) -> Result<(), ModelError> {
        self.set_frozen(name, true)
    }

    /// Takes a state [`Model::freeze`] left out back into linear analysis (a state
    /// its component declares `#[frozen]` stays out).
    pub fn unfreeze(&mut self, name: &str) -> Result<(), ModelError> {
        self.set_frozen(name, false)
    }

    fn set_frozen(&mut self, name: &str, frozen: bool) -> Result<(), ModelError> {
        match self.resolve(name, Kind::State) {
            Ok(states) => states.iter().for_each(|&i| self.x_frozen[i] = frozen),
            Err(state_error) => match self.resolve(name, Kind::Sample) {
                Ok(samples) => samples.iter().for_each(|&j| self.d_frozen[j] = frozen),
                Err(_) => return Err(state_error),
            },
        }
        Ok(())
    }

    /// The frozen states and sample states, named, with the reason.
    pub(super) fn frozen_names(&self) -> Vec<String> {
        let declared = |name: String| format!("{name} (signal generator, held at its value)");
        let by_user = |name: String| format!("{name} (frozen, held at its value)");
        let states = (0..self.nx).filter_map(|i| {
            if self.declared_frozen_state(i) {
                Some(declared(self.state_label(i)))
            } else {
                self.x_frozen[i].then(|| by_user(self.state_label(i)))
            }
        });
        let samples = (0..self.nd).filter_map(|j| {
            if self.declared_frozen_sample(j) {
                Some(declared(self.sample_label(j)))
            } else {
                self.d_frozen[j].then(|| by_user(self.sample_label(j)))
            }
        });
        states.chain(samples).collect()
    }

    /// The dense blocks of the exact linearisation at `(t, x)` (see
    /// [`crate::linear::SampledBlocks`]) over the analysed states and sample states,
    /// the named free inputs and the named outputs (or states), with their names and
    /// each analysed sample state's interval.
    pub(super) fn linear_blocks(
        &mut self,
        call: &'static str,
        t: f64,
        x: &[f64],
        inputs: &[&str],
        outputs: &[&str],
    ) -> Result<LinearBlocks, ModelError> {
        self.check_state(call, t, x)?;
        let states = self.analysed_states();
        let samples = self.analysed_samples();
        let mut input_cols = Vec::new();
        let mut input_names = Vec::new();
        for name in inputs {
            for c in self.free_input_columns(name)? {
                input_cols.push(c);
                input_names.push(self.input_label(self.free_inputs[c - self.nx]));
            }
        }
        let mut out_rows: Vec<OutputRow> = Vec::new();
        let mut output_names = Vec::new();
        for name in outputs {
            match self.signal(name)? {
                Signal::Outputs(indices) => {
                    for i in indices {
                        out_rows.push(OutputRow::Row(self.row_of_output[i]));
                        output_names.push(self.output_label(i));
                    }
                }
                Signal::States(indices) => {
                    for i in indices {
                        if !states.contains(&i) {
                            return Err(ModelError::FrozenOutput {
                                name: self.state_label(i),
                            });
                        }
                        out_rows.push(OutputRow::Column(i));
                        output_names.push(self.state_label(i));
                    }
                }
                Signal::Samples(indices) => {
                    for j in indices {
                        if !samples.contains(&j) {
                            return Err(ModelError::FrozenOutput {
                                name: self.sample_label(j),
                            });
                        }
                        out_rows.push(OutputRow::Column(self.first_sample_column + j));
                        output_names.push(self.sample_label(j));
                    }
                }
            }
        }
        let taus = samples
            .iter()
            .map(|&j| {
                let (k, _, _) =
                    self.owner_port(j, |o| o.d, |m| m.samples)
                        .unwrap_or((0, &EMPTY_PORT, 0));
                self.clock_at(k, t, x).map(|[tau, _]| (k, tau))
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| ModelError::Sampling(e.to_string()))?;
        self.evaluate_jacobian(t, x);
        let x_rows: Vec<usize> = states.iter().map(|&i| self.state_row(i)).collect();
        let d_rows: Vec<usize> = samples.iter().map(|&j| self.sample_row(j)).collect();
        let d_cols: Vec<usize> = samples
            .iter()
            .map(|&j| self.first_sample_column + j)
            .collect();
        let dense = |rows: &[usize], columns: &[usize]| self.dense(rows, columns);
        // Output rows of the Jacobian in one pass; a state or sample state asked for as
        // an output is a unit entry in its own column.
        let jacobian_rows: Vec<usize> = out_rows
            .iter()
            .filter_map(|row| match *row {
                OutputRow::Row(row) => Some(row),
                OutputRow::Column(_) => None,
            })
            .collect();
        let output_block = |columns: &[usize]| {
            let from_jacobian = self.dense(&jacobian_rows, columns);
            let mut m = nalgebra::DMatrix::zeros(out_rows.len(), columns.len());
            let mut next = 0;
            for (r, row) in out_rows.iter().enumerate() {
                match *row {
                    OutputRow::Row(_) => {
                        m.row_mut(r).copy_from(&from_jacobian.row(next));
                        next += 1;
                    }
                    OutputRow::Column(c) => {
                        if let Some(j) = columns.iter().position(|&column| column == c) {
                            m[(r, j)] = 1.0;
                        }
                    }
                }
            }
            m
        };
        let blocks = crate::linear::SampledBlocks {
            a: dense(&x_rows, &states),
            a_d: dense(&x_rows, &d_cols),
            b: dense(&x_rows, &input_cols),
            g_x: dense(&d_rows, &states),
            g_d: dense(&d_rows, &d_cols),
            g_w: dense(&d_rows, &input_cols),
            c_x: output_block(&states),
            c_d: output_block(&d_cols),
            d_w: output_block(&input_cols),
        };
        let mut state_names: Vec<String> = states.iter().map(|&i| self.state_label(i)).collect();
        state_names.extend(samples.iter().map(|&j| self.sample_label(j)));
        Ok(LinearBlocks {
            blocks,
            taus,
            state_names,
            input_names,
            output_names,
        })
    }

    /// Exact linear model at `(t, x)` (no perturbation): A over the analysed states,
    /// B for the named free inputs, C and D for the named outputs or states.
    ///
    /// Sample states take part as the continuous equivalent of their difference
    /// equations, `d' = (g(x, d, u) - d) / tau` (the quick look: a sampler or hold
    /// becomes a lag of time constant `tau`, a Tustin integrator an integrator, and
    /// both vanish for dynamics much slower than `1/tau`); for the exact discrete
    /// model use [`Model::linearize_sampled`]. Frozen states (signal generators) are
    /// left out and listed with the reason.
    pub fn linearize(
        &mut self,
        t: f64,
        x: &[f64],
        inputs: &[&str],
        outputs: &[&str],
    ) -> Result<crate::linear::LinearModel, ModelError> {
        let LinearBlocks {
            blocks: b,
            taus,
            state_names,
            input_names,
            output_names,
        } = self.linear_blocks("linearize", t, x, inputs, outputs)?;
        let (n, nd) = (b.a.nrows(), b.g_d.nrows());
        let inverse_tau = nalgebra::DMatrix::from_diagonal(&nalgebra::DVector::from_iterator(
            nd,
            taus.iter().map(|&(_, tau)| 1.0 / tau),
        ));
        let identity = nalgebra::DMatrix::<f64>::identity(nd, nd);
        let mut a = nalgebra::DMatrix::zeros(n + nd, n + nd);
        a.view_mut((0, 0), (n, n)).copy_from(&b.a);
        a.view_mut((0, n), (n, nd)).copy_from(&b.a_d);
        a.view_mut((n, 0), (nd, n))
            .copy_from(&(&inverse_tau * &b.g_x));
        a.view_mut((n, n), (nd, nd))
            .copy_from(&(&inverse_tau * (&b.g_d - identity)));
        let m = b.b.ncols();
        let mut input = nalgebra::DMatrix::zeros(n + nd, m);
        input.view_mut((0, 0), (n, m)).copy_from(&b.b);
        input
            .view_mut((n, 0), (nd, m))
            .copy_from(&(&inverse_tau * &b.g_w));
        let p = b.c_x.nrows();
        let mut c = nalgebra::DMatrix::zeros(p, n + nd);
        c.view_mut((0, 0), (p, n)).copy_from(&b.c_x);
        c.view_mut((0, n), (p, nd)).copy_from(&b.c_d);
        let linear = crate::linear::LinearModel {
            a,
            b: input,
            c,
            d: b.d_w,
            state_names,
            input_names,
            output_names,
            frozen_states: self.frozen_names(),
        };
        // A non-finite entry (a singular inertia, a division by zero at this point) is an
        // error naming the entry, not a matrix to analyse.
        if let Err(e) = linear.check() {
            let named = match e {
                crate::linear::LinearError::NotFinite {
                    matrix,
                    row,
                    col,
                    value,
                } => {
                    let rows = if matrix == "C" || matrix == "D" {
                        &linear.output_names
                    } else {
                        &linear.state_names
                    };
                    let cols = if matrix == "B" || matrix == "D" {
                        &linear.input_names
                    } else {
                        &linear.state_names
                    };
                    let name =
                        |names: &[String], k: usize| names.get(k - 1).cloned().unwrap_or_default();
                    format!(
                        "{matrix}({row}, {col}) = {value}: d {} / d {} is not finite at t = {}",
                        name(rows, row),
                        name(cols, col),
                        crate::ode::Compact(t)
                    )
                }
                other => format!("at t = {}: {other}", crate::ode::Compact(t)),
            };
            return Err(ModelError::OperatingPoint(named));
        }
        Ok(linear)
    }

    /// The exact discrete-time linear model at `(t, x)` of a model with sample states
    /// (see [`crate::linear::SampledLinearModel`]): the continuous part under a
    /// zero-order hold over the sample interval, composed with the sample updates.
    /// Every analysed sample state must run at one interval `tau`; free inputs are
    /// held over each interval; outputs are taken just before each sample.
    pub fn linearize_sampled(
        &mut self,
        t: f64,
        x: &[f64],
        inputs: &[&str],
        outputs: &[&str],
    ) -> Result<crate::linear::SampledLinearModel, ModelError> {
        let LinearBlocks {
            blocks,
            taus,
            state_names,
            input_names,
            output_names,
        } = self.linear_blocks("linearize_sampled", t, x, inputs, outputs)?;
        let Some(&(first, tau)) = taus.first() else {
            return Err(ModelError::Sampling(
                "the model has no (unfrozen) sample states: use `linearize`".to_string(),
            ));
        };
        if let Some(&(other, other_tau)) = taus.iter().find(|&&(_, tau_k)| tau_k != tau) {
            return Err(ModelError::Sampling(format!(
                "{} samples every {tau} s but {} every {other_tau} s; a sampled-data \
                 model needs one interval",
                self.instances[first].name, self.instances[other].name
            )));
        }
        let mut model = crate::linear::SampledLinearModel::from_blocks(&blocks, tau);
        model.state_names = state_names;
        model.input_names = input_names;
        model.output_names = output_names;
        model.frozen_states = self.frozen_names();
        Ok(model)
    }
}

impl<C: Part> Model<C> {
    /// A root locus: the eigenvalues of the linear model at `(t, x)` (as
    /// [`Model::linearize`] makes it) for each of `values` of the scalar parameter
    /// `instance.parameter`. The parameter is set back to its value afterwards, also
    /// when a value is refused (the error names it).
    pub fn root_locus(
        &mut self,
        instance: &str,
        parameter: &str,
        values: &[f64],
        t: f64,
        x: &[f64],
    ) -> Result<crate::linear::RootLocus, ModelError> {
        self.sweep(instance, parameter, values, |model| {
            Ok(model.linearize(t, x, &[], &[])?.eigenvalues())
        })
    }

    /// [`Model::root_locus`] of the exact sampled-data model ([`Model::linearize_sampled`]):
    /// its s-plane eigenvalues `ln(z) / tau`, the deadbeat states (samplers, `z = 0`)
    /// left out.
    pub fn root_locus_sampled(
        &mut self,
        instance: &str,
        parameter: &str,
        values: &[f64],
        t: f64,
        x: &[f64],
    ) -> Result<crate::linear::RootLocus, ModelError> {
        self.sweep(instance, parameter, values, |model| {
            let sampled = model.linearize_sampled(t, x, &[], &[])?;
            Ok(sampled
                .s_eigenvalues()
                .into_iter()
                .filter(|s| s.re.is_finite())
                .collect())
        })
    }

    /// `eigenvalues` at each of `values` of `instance.parameter`, the parameter set
    /// back afterwards.
    fn sweep(
        &mut self,
        instance: &str,
        parameter: &str,
        values: &[f64],
        mut eigenvalues: impl FnMut(&mut Self) -> Result<Vec<nalgebra::Complex<f64>>, ModelError>,
    ) -> Result<crate::linear::RootLocus, ModelError> {
        let original = self.parameter(instance, parameter)?;
        let sweep = values
            .iter()
            .map(|&value| {
                self.set_parameter(instance, parameter, &[value])?;
                eigenvalues(self)
            })
            .collect::<Result<Vec<_>, ModelError>>();
        self.set_parameter(instance, parameter, &original)?;
        Ok(crate::linear::RootLocus {
            parameter: format!("{instance}.{parameter}"),
            values: values.to_vec(),
            eigenvalues: sweep?,
        })
    }
}

impl<C: Part> Model<C> {
    /// The loop broken at input `at` (see [`Model::cut`]), linearised at `(t, x)` as
    /// [`Model::linearize`] does: the loop transfer `L = -G`, where `G` is the response
    /// of the signal that fed `at` to a signal injected at `at` with the loop open. With
    /// that sign a loop closed by negative feedback is stable with the margins of `L`
    /// (`L.margins(input, output, ..)`, its only input and output). The links are
    /// restored before it returns, also on an error.
    pub fn open_loop(
        &mut self,
        t: f64,
        x: &[f64],
        at: &str,
    ) -> Result<crate::linear::LinearModel, ModelError> {
        let mut linear = self.with_cut(t, x, at, |model, returned| {
            model.linearize(t, x, &[at], returned)
        })?;
        linear.c.neg_mut();
        linear.d.neg_mut();
        Ok(linear)
    }

    /// [`Model::open_loop`] for the exact sampled-data model ([`Model::linearize_sampled`]):
    /// the injected signal is held between samples, as the signal it replaces is, and
    /// the output is the returned signal as held after each sample, so that closing
    /// the loop (`w[k]` = the returned value over the same interval) is exact. The
    /// returned signal must therefore be held: read from sample states only, never
    /// directly from continuous states (cut after a sampler, a digital controller or
    /// a hold).
    pub fn open_loop_sampled(
        &mut self,
        t: f64,
        x: &[f64],
        at: &str,
    ) -> Result<crate::linear::SampledLinearModel, ModelError> {
        let mut sampled = self.with_cut(t, x, at, |model, returned| {
            model.linearize_sampled(t, x, &[at], returned)
        })?;
        let continuous = sampled.continuous_states;
        if let Some((row, state)) = (0..sampled.c.nrows())
            .flat_map(|r| (0..continuous).map(move |j| (r, j)))
            .find(|&(r, j)| sampled.c[(r, j)] != 0.0)
        {
            return Err(ModelError::Sampling(format!(
                "the loop at {at} returns {}, which follows the continuous state {} \
                 between samples; a sampled loop must be cut where the returned signal \
                 is held (after a sampler or a digital controller), or use `open_loop`",
                sampled.output_names[row], sampled.state_names[state]
            )));
        }
        // The returned value over [t_k, t_k+1) is C z[k+1] = C F z[k] + C G w[k].
        let after = &sampled.c * &sampled.f;
        sampled.d = -(&sampled.c * &sampled.g);
        sampled.c = -after;
        Ok(sampled)
    }

    /// Runs `analysis` with input `at` cut ([`Model::cut`], its value that of its
    /// source at `(t, x)`), given the names of the signals that fed it, then
    /// reconnects it, also when the analysis fails: a closed-loop response from a
    /// connected input (a gust into the airframe), or a loop analysed with another
    /// loop open.
    pub fn with_cut<R>(
        &mut self,
        t: f64,
        x: &[f64],
        at: &str,
        analysis: impl FnOnce(&mut Self, &[&str]) -> Result<R, ModelError>,
    ) -> Result<R, ModelError> {
        self.outputs_at(t, x)?;
        let returned = self.cut(at)?;
        let names: Vec<&str> = returned.iter().map(String::as_str).collect();
        let result = analysis(self, &names);
        self.reconnect(at)?;
        result
    }
}
