//! A model: parts (component instances, submodels, arrays of them) wired by port
//! name, flattened into one state vector, one derivative function and one exact,
//! sparse Jacobian.
//!
//! The `model!` macro (in `ae-macros`, re-exported as `ae::model!`) declares the parts
//! as fields of a struct and implements [`Part`] for it, dispatching by route: one
//! `match` per level of nesting, so that `Model<YourModel>::rhs` is one monomorphic
//! function with no trait objects, no allocation per call and O(1) work per instance
//! to reach it. Wiring is checked once, in [`Model::new`].
//!
//! One job per file: `parts` (what a model is made of), `wiring` (links, the
//! evaluation order and the schedule of visits that evaluation walks), `jacobian` (the chain-rule tape), `names` (paths, labels,
//! setters), `discrete` (switches, samples, clocks, random streams), `linearize`,
//! `aux` (EASY5 files), `system` (the integrators' view), `trim` (steady states).

mod aux;
mod discrete;
mod jacobian;
mod linearize;
mod names;
mod parts;
mod system;
mod trim;
mod wiring;

pub use names::Signal;
pub use parts::{checks, join_path, Instance, Link, Part, Step};
pub use trim::{
    ConditionKind, Trim, TrimCondition, TrimError, TrimMethod, TrimReport, TrimStep, TrimUnknown,
    UnknownKind,
};

use discrete::Clock;
use jacobian::{block_starts, Assembly, ChainOp, Columns, SparseRows};
use names::{did_you_mean, unknown_port, Kind, EMPTY_PORT};
use wiring::{evaluation_order, owners, resolve_links, Schedule};

use crate::random::Stream;
use crate::solve::SolveError;

use crate::component::{
    ComponentMeta, Direction, JacobianBlocks, ParameterError, Port, SampleJacobianBlocks,
};

/// `path` with an exposed name replaced by the path it stands for (repeatedly, as a
/// submodel may expose what its own submodel exposes); an element suffix `[k]` or `(k)`
/// is kept.
fn unalias(aliases: &std::collections::HashMap<String, String>, path: &str) -> String {
    let mut path = path.to_string();
    if aliases.is_empty() {
        return path;
    }
    for _ in 0..16 {
        let cut = path
            .rfind(['[', '('])
            .filter(|_| path.ends_with(']') || path.ends_with(')'))
            .filter(|&i| !path[i..].contains('.'))
            .unwrap_or(path.len());
        let (head, suffix) = path.split_at(cut);
        match aliases.get(&head.to_ascii_lowercase()) {
            Some(target) => path = format!("{target}{suffix}"),
            None => break,
        }
    }
    path
}

/// `items` grouped by their key (each below `groups`), each group in the order given
/// (a counting sort): group `g` is `values[start[g]..start[g + 1]]`.
fn group_by<T: Copy + Default>(
    groups: usize,
    items: impl Iterator<Item = (usize, T)> + Clone,
) -> (Vec<usize>, Vec<T>) {
    let mut start = vec![0; groups + 1];
    for (key, _) in items.clone() {
        start[key + 1] += 1;
    }
    for g in 0..groups {
        start[g + 1] += start[g];
    }
    let mut next = start.clone();
    let mut values = vec![T::default(); start[groups]];
    for (key, value) in items {
        values[next[key]] = value;
        next[key] += 1;
    }
    (start, values)
}

/// `name`'s entry in a map keyed by lower-case paths, matched case-insensitively
/// (lower-casing a copy only when `name` has capitals: a fleet looks up many).
fn get_lowercase(map: &std::collections::HashMap<String, usize>, name: &str) -> Option<usize> {
    if name.bytes().any(|b| b.is_ascii_uppercase()) {
        map.get(&name.to_ascii_lowercase()).copied()
    } else {
        map.get(name).copied()
    }
}

/// Why a model could not be built or addressed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    #[error(
        "the model has {} unit specifications ({}): a model holds one UN at most (none \
         means SI, UN's default)",
        paths.len(),
        paths.join(", ")
    )]
    TwoUnitSystems { paths: Vec<String> },
    #[error("no component instance named `{name}`{hint}")]
    UnknownInstance { name: String, hint: String },
    #[error(
        "{} has no {kind} named `{port}`{hint}",
        component_name(instance, type_name)
    )]
    UnknownPort {
        instance: String,
        type_name: &'static str,
        kind: &'static str,
        port: String,
        /// `; did you mean ...?` when a name is close.
        hint: String,
    },
    #[error("cannot connect {from} ({from_len} values) to {to} ({to_len} values)")]
    SizeMismatch {
        from: String,
        from_len: usize,
        to: String,
        to_len: usize,
    },
    #[error("input {input} has two sources: {first} and {second}")]
    TwoSources {
        input: String,
        first: String,
        second: String,
    },
    #[error(
        "`{from} => {to}` connects nothing: no output of {from} has the name of an input of {to}"
    )]
    NothingInCommon { from: String, to: String },
    #[error("input {input} has no default and is not connected")]
    Unconnected { input: String },
    #[error("algebraic loop: {path}")]
    AlgebraicLoop { path: String },
    #[error("input {input} is connected to {source_port}; a value set for it would be ignored")]
    InputConnected { input: String, source_port: String },
    #[error("input {input} is not connected: there is no link to cut")]
    NotConnected { input: String },
    #[error("input {input} was not cut: there is no link to restore")]
    NotCut { input: String },
    #[error("`{name}` names no parameter, free input or state of any instance{hint}")]
    UnknownName { name: String, hint: String },
    #[error("`{name}` is not an output, a state or a sample state of any instance{hint}")]
    UnknownSignal { name: String, hint: String },
    /// An element `(k)` past the end of a port (elements count from 1).
    #[error(
        "`{name}`: {port} holds {len} value{}, so element {element} is out of range \
         (elements count from 1)",
        if *.len == 1 { "" } else { "s" }
    )]
    ElementOutOfRange {
        name: String,
        port: String,
        element: usize,
        len: usize,
    },
    #[error("{instance}.{name} holds {expected} values, {given} were given")]
    WrongLength {
        instance: String,
        name: String,
        expected: usize,
        given: usize,
    },
    #[error("{}{source}", instance_prefix(instance))]
    Parameter {
        instance: String,
        source: ParameterError,
    },
    #[error("value {value} for {name} is not finite")]
    NotFinite { name: String, value: f64 },
    /// A state vector given to `call` does not fit the model.
    #[error("{call}: x has {given} values but the model has {expected} states")]
    StateLength {
        call: &'static str,
        expected: usize,
        given: usize,
    },
    /// A time or a state given to `call` is NaN or infinite: `name` is `t` or
    /// `state instance.port(k) (x[i])`.
    #[error("{call}: {name} = {value} is not finite")]
    NotFiniteState {
        call: &'static str,
        name: String,
        value: f64,
    },
    /// A signal index (of a [`Signal`] or a sample state) past the model's end.
    #[error("{kind} index {index} is out of range: the model has {len}")]
    IndexOutOfRange {
        kind: &'static str,
        index: usize,
        len: usize,
    },
    #[error("{0}")]
    Layout(crate::io::AuxErrorKind),
    #[error("sample states: {0}")]
    Sampling(String),
    /// A frozen state or sample state (a signal generator's) asked for as an output of
    /// a linear model, which leaves it out.
    #[error(
        "{name} is frozen (signal generator, held at its value): linear analysis leaves \
         it out, so it cannot be an output of the linear model"
    )]
    FrozenOutput { name: String },
    #[error("linearisation point: {0}")]
    OperatingPoint(String),
    #[error("{file}:{line}:{column}: {name}: {source}")]
    InFile {
        file: String,
        line: usize,
        column: usize,
        name: String,
        source: Box<ModelError>,
    },
}

/// The lists of [`Schedule`] that [`Model::visit`] walks.
#[derive(Debug, Clone, Copy)]
pub(super) enum Visits {
    Order,
    Late,
    Events,
}

/// Where each instance's slices start in the model's flat vectors.
#[derive(Debug, Clone, Default)]
struct Offsets {
    x: usize,
    u: usize,
    y: usize,
    /// Discrete slice: the instance's switches, then its sample states.
    s: usize,
    /// Zero-crossing functions (= switch scalars).
    z: usize,
    /// Sample states, counted over the model's sample states alone.
    d: usize,
    jac: usize,
}

/// A flattened model, ready to simulate and linearise.
#[derive(Debug, Clone)]
pub struct Model<C: Part> {
    /// The model's parts, as declared. Their parameters may be changed through
    /// [`Model::set_parameter`] or directly; the lengths of their arrays must not
    /// change after the model is built.
    pub components: C,
    /// Every component instance, in declaration order (arrays element by element,
    /// submodels depth first).
    instances: Vec<Instance>,
    /// Each instance's full path, lowercased, to its index: a fleet of a thousand
    /// copies is configured by name without a scan per name.
    instance_by_path: std::collections::HashMap<String, usize>,
    /// Where each instance's slices begin, and one more entry: the totals (so that
    /// instance `k`'s end is `offsets[k + 1]`, with no sum over its ports per call).
    offsets: Vec<Offsets>,
    /// Instances in output evaluation order (direct feedthrough respected).
    order: Vec<usize>,
    /// Source output (global) of each global input, if connected.
    source: Vec<Option<usize>>,
    /// Inputs cut open for analysis ([`Model::cut`]), with the sources they had.
    cuts: Vec<(usize, usize)>,
    /// The evaluations of `rhs`, the outputs and the events, in the order they run.
    schedule: Schedule,
    /// Model column of each free (unconnected) input, by global input index.
    free_column: Vec<Option<usize>>,
    free_inputs: Vec<usize>,
    u: Vec<f64>,
    y: Vec<f64>,
    s: Vec<f64>,
    s_initial: Vec<f64>,
    /// Workspace of an instant: the discrete states and states after its updates.
    s_new: Vec<f64>,
    x_new: Vec<f64>,
    clocks: Vec<Option<Clock>>,
    next_sample: Option<f64>,
    seed: u64,
    /// Each instance's random stream, if it has sample states (which alone draw).
    streams: Vec<Option<Stream>>,
    x_initial: Vec<f64>,
    /// Exposed port names of submodels, lower case, to the paths they stand for.
    aliases: std::collections::HashMap<String, String>,
    /// Initial values the user set by name: a parameter change that moves an instance's
    /// computed initial values leaves these as they are.
    x_initial_set: Vec<bool>,
    s_initial_set: Vec<bool>,
    /// States and sample states the user froze for linear analysis ([`Model::freeze`]).
    x_frozen: Vec<bool>,
    d_frozen: Vec<bool>,
    local_jac: Vec<f64>,
    /// Rows of dy/d(columns) for every global output, then of df/d(columns) for
    /// every state: one sparse structure, filled by `tape`.
    rows: SparseRows,
    values: Vec<f64>,
    tape: Vec<ChainOp>,
    /// The columns `rows` and `tape` carry: the state columns alone until linear
    /// analysis or trim asks for them all.
    tape_columns: Columns,
    row_of_output: Vec<usize>,
    /// Rows of outputs on the tape: one per output, more where an instance is
    /// evaluated twice (see `wiring::order_through_instance_loops`).
    output_rows: usize,
    /// df/dx by column (the integrator's sparse pattern), and how its values are
    /// assembled from the local Jacobians.
    state_pattern: crate::ode::SparsityPattern,
    assembly: Assembly,
    nx: usize,
    ny: usize,
    /// Zero-crossing functions and sample-state scalars.
    nz: usize,
    nd: usize,
    /// Rows of the sample updates start here (after outputs and states), and their
    /// columns after the free inputs.
    first_sample_column: usize,
    /// How far the current (or last) run got, as its integrator reported it: what a
    /// failed run returns.
    progress: Option<system::Progress>,
    /// Instances whose held values ([`crate::Held`]) are to be computed again before
    /// the next evaluation: their parameters or free inputs changed since.
    unheld: Vec<bool>,
    /// Some entry of `unheld` is set.
    any_unheld: bool,
}

fn port_name(instance: &str, port: &Port, element: Option<usize>) -> String {
    let port = match element {
        Some(k) if port.len() > 1 => port.element_name(k),
        _ => port.name.to_string(),
    };
    // A model that is one component (a lone flattened model) names its ports alone.
    join_path(instance, &port)
}

/// How an error names an instance: `component `copies[3]` (B1CopyFlat)`, or the type
/// alone for a model that is one component (a lone flattened model, instance `""`).
fn component_name(instance: &str, type_name: &str) -> String {
    if instance.is_empty() {
        type_name.to_string()
    } else {
        format!("component `{instance}` ({type_name})")
    }
}

/// `copies[3]: ` before a message about that instance; nothing for a lone model.
fn instance_prefix(instance: &str) -> String {
    if instance.is_empty() {
        String::new()
    } else {
        format!("{instance}: ")
    }
}

fn find_port(ports: &'static [Port], name: &str) -> Option<&'static Port> {
    ports.iter().find(|p| p.name.eq_ignore_ascii_case(name))
}

impl<C: Part> Model<C> {
    /// Wire and flatten. Errors name the instances and ports concerned.
    pub fn new(components: C) -> Result<Model<C>, ModelError> {
        let mut instances = Vec::new();
        components.instances("", &mut Vec::new(), &mut instances);
        let mut links = Vec::new();
        components.links("", &mut links);
        let mut exposed = Vec::new();
        components.exposed("", &mut exposed);
        let aliases: std::collections::HashMap<String, String> = exposed
            .into_iter()
            .map(|(alias, target)| (alias.to_ascii_lowercase(), target))
            .collect();
        for link in &mut links {
            link.from = unalias(&aliases, &link.from);
            link.to = unalias(&aliases, &link.to);
        }
        let units: Vec<String> = instances
            .iter()
            .filter(|inst| inst.meta.code == "UN")
            .map(|inst| inst.name.to_string())
            .collect();
        if units.len() > 1 {
            return Err(ModelError::TwoUnitSystems { paths: units });
        }
        let mut offsets = Vec::with_capacity(instances.len());
        let mut total = Offsets::default();
        for inst in &instances {
            offsets.push(total.clone());
            total.x += inst.meta.nx();
            total.u += inst.meta.nu();
            total.y += inst.meta.ny();
            total.s += inst.meta.ns() + inst.meta.nd();
            total.z += inst.meta.ns();
            total.d += inst.meta.nd();
            total.jac += block_starts(inst.meta)[9];
        }
        // The totals last: instance k's slices end where instance k + 1's begin.
        offsets.push(total.clone());
        let mut instance_by_path = std::collections::HashMap::new();
        for (k, instance) in instances.iter().enumerate() {
            // The first of equal paths, as a scan would find.
            instance_by_path
                .entry(instance.name.to_ascii_lowercase())
                .or_insert(k);
        }
        let source = resolve_links(&instances, &instance_by_path, &offsets, total.u, &links)?;
        for (k, inst) in instances.iter().enumerate() {
            for port in inst.meta.inputs.iter().filter(|p| p.required) {
                if source[offsets[k].u + port.offset].is_none() {
                    return Err(ModelError::Unconnected {
                        input: port_name(&inst.name, port, None),
                    });
                }
            }
        }
        let owner_of_output = owners(&instances, |m| m.ny());
        let order = evaluation_order(&instances, &offsets, &source, &owner_of_output)?;
        let defaults = |f: fn(&ComponentMeta) -> &'static [f64]| -> Vec<f64> {
            instances
                .iter()
                .flat_map(|i| f(i.meta).iter().copied())
                .collect()
        };
        let discrete_initial: Vec<f64> = instances
            .iter()
            .flat_map(|i| i.meta.switch_initial.iter().chain(i.meta.sample_initial))
            .copied()
            .collect();
        let (input_defaults, state_initial) = (
            defaults(|m| m.input_defaults),
            defaults(|m| m.state_initial),
        );
        let total_instances = instances.len();
        let clocks = vec![None; instances.len()];
        // Streams for the instances with sample states, made when a run starts.
        let streams = vec![None; instances.len()];
        let mut model = Model {
            components,
            instances,
            instance_by_path,
            offsets,
            order,
            source,
            cuts: Vec::new(),
            schedule: Schedule::default(),
            free_column: Vec::new(),
            free_inputs: Vec::new(),
            u: input_defaults,
            y: vec![0.0; total.y],
            s: discrete_initial.clone(),
            s_new: discrete_initial.clone(),
            s_initial: discrete_initial,
            x_new: vec![0.0; total.x],
            clocks,
            next_sample: None,
            seed: 0,
            streams,
            x_initial: state_initial,
            aliases,
            x_initial_set: vec![false; total.x],
            s_initial_set: vec![false; total.s],
            x_frozen: vec![false; total.x],
            d_frozen: vec![false; total.d],
            local_jac: vec![0.0; total.jac],
            rows: SparseRows::default(),
            values: Vec::new(),
            tape: Vec::new(),
            tape_columns: Columns::States,
            row_of_output: Vec::new(),
            output_rows: 0,
            state_pattern: crate::ode::SparsityPattern {
                n: total.x,
                col_ptr: Vec::new(),
                row_idx: Vec::new(),
            },
            assembly: Assembly::default(),
            nx: total.x,
            ny: total.y,
            nz: total.z,
            nd: total.d,
            first_sample_column: 0,
            progress: None,
            unheld: vec![true; total_instances],
            any_unheld: true,
        };
        for k in 0..model.instances.len() {
            model.refresh_initial_values(k);
        }
        model.s.copy_from_slice(&model.s_initial);
        model.wire();
        Ok(model)
    }

    /// Instance `k`'s values computed from its parameters and inputs alone are to be
    /// held again ([`crate::Component::hold`]) before the next evaluation. Until then
    /// the instance computes them afresh: the mark costs no correctness, only time,
    /// and a fleet's set-up (thirty settings a copy) holds each copy once.
    fn unhold(&mut self, k: usize) {
        self.unheld[k] = true;
        self.any_unheld = true;
    }

    /// Holds the values of every instance marked by [`Model::unhold`].
    #[inline]
    pub(super) fn hold_marked(&mut self) {
        if !self.any_unheld {
            return;
        }
        for k in 0..self.instances.len() {
            if std::mem::take(&mut self.unheld[k]) {
                let u = self.offsets[k].u..self.offsets[k + 1].u;
                self.components.hold(&self.instances[k].route, &self.u[u]);
            }
        }
        self.any_unheld = false;
    }

    /// The instance owning input slot `i`.
    fn input_owner(&self, i: usize) -> usize {
        self.offsets[..self.instances.len()].partition_point(|o| o.u <= i) - 1
    }

    /// Instance `k`'s initial values from its parameters, except those set by name.
    fn refresh_initial_values(&mut self, k: usize) {
        let meta = self.instances[k].meta;
        let (o, nd) = (&self.offsets[k], meta.ns() + meta.nd());
        let (xr, sr) = (o.x..o.x + meta.nx(), o.s..o.s + nd);
        let (mut x, mut s) = (vec![0.0; meta.nx()], vec![0.0; nd]);
        self.components
            .initial_values(&self.instances[k].route, &mut x, &mut s);
        for (i, v) in xr.zip(x) {
            if !self.x_initial_set[i] {
                self.x_initial[i] = v;
            }
        }
        for (i, v) in sr.zip(s) {
            if !self.s_initial_set[i] {
                self.s_initial[i] = v;
            }
        }
    }

    pub fn n_states(&self) -> usize {
        self.nx
    }

    /// Initial continuous states (from the declarations, or set by name).
    pub fn initial_state(&self) -> &[f64] {
        &self.x_initial
    }

    #[inline]
    fn slices<'a>(
        &self,
        k: usize,
        x: &'a [f64],
    ) -> (
        std::ops::Range<usize>,
        &'a [f64],
        std::ops::Range<usize>,
        std::ops::Range<usize>,
    ) {
        let (o, end) = (&self.offsets[k], &self.offsets[k + 1]);
        (o.s..end.s, &x[o.x..end.x], o.u..end.u, o.y..end.y)
    }

    /// `t` and `x` fit the model and are finite; `call` names the caller in the error.
    pub(crate) fn check_state(
        &self,
        call: &'static str,
        t: f64,
        x: &[f64],
    ) -> Result<(), ModelError> {
        if x.len() != self.nx {
            return Err(ModelError::StateLength {
                call,
                expected: self.nx,
                given: x.len(),
            });
        }
        if !t.is_finite() {
            return Err(ModelError::NotFiniteState {
                call,
                name: "t".to_string(),
                value: t,
            });
        }
        match x.iter().position(|v| !v.is_finite()) {
            Some(i) => Err(ModelError::NotFiniteState {
                call,
                name: format!("state {} (x[{i}])", self.state_label(i)),
                value: x[i],
            }),
            None => Ok(()),
        }
    }

    /// Every output at `(t, x)`, checked, in evaluation order (then every input
    /// gathered): the values, in the order of [`Model::output_label`].
    pub fn outputs_at(&mut self, t: f64, x: &[f64]) -> Result<&[f64], ModelError> {
        self.check_state("outputs_at", t, x)?;
        self.evaluate_outputs(t, x);
        Ok(&self.y)
    }

    /// [`Model::outputs_at`] for a state the caller has checked (the integrators').
    pub(crate) fn evaluate_outputs(&mut self, t: f64, x: &[f64]) {
        self.hold_marked();
        for idx in 0..self.schedule.visits.len() {
            self.visit(Visits::Order, idx, t, x, None);
        }
        // Inputs without feedthrough may come from instances evaluated later.
        self.schedule.gather_all(&mut self.u, &self.y);
    }

    /// Visit `idx` of `list`: its inputs gathered, then its outputs, or (given `dx`)
    /// its outputs and derivatives, or (`Visits::Late`, or given `dx` for an instance
    /// whose outputs no input reads) its derivatives alone.
    #[inline]
    pub(super) fn visit(
        &mut self,
        list: Visits,
        idx: usize,
        t: f64,
        x: &[f64],
        dx: Option<&mut [f64]>,
    ) {
        let Model {
            components,
            schedule,
            s,
            u,
            y,
            ..
        } = self;
        let v = match list {
            Visits::Order => &schedule.visits[idx],
            Visits::Late => &schedule.late[idx],
            Visits::Events => &schedule.events[idx],
        };
        schedule.gather(v, u, y);
        let (route, xk, sk, uk) = (
            schedule.route(v),
            &x[v.x.clone()],
            &s[v.s.clone()],
            &u[v.u.clone()],
        );
        match (list, dx) {
            (Visits::Late, Some(dx)) => {
                components.derivatives(route, t, xk, sk, uk, &mut dx[v.x.clone()])
            }
            (Visits::Order, Some(dx)) if !v.read => {
                components.derivatives(route, t, xk, sk, uk, &mut dx[v.x.clone()])
            }
            (_, Some(dx)) => components.outputs_and_derivatives(
                route,
                t,
                xk,
                sk,
                uk,
                &mut y[v.y.clone()],
                &mut dx[v.x.clone()],
            ),
            (_, None) => components.outputs(route, t, xk, sk, uk, &mut y[v.y.clone()]),
        }
    }

    /// Values of all outputs after the last evaluation.
    pub fn output_values(&self) -> &[f64] {
        &self.y
    }
}
