//! Names: instances by path (or by the last segment when unique), ports and elements,
//! labels and units, and the setters and getters that go through them.

use super::*;

/// `"; did you mean `x`?"` for the candidate closest to `name` (case-insensitive
/// Damerau-Levenshtein distance at most a third of the name, and at least 1), or "".
pub(super) fn did_you_mean<'c>(name: &str, candidates: impl Iterator<Item = &'c str>) -> String {
    let lower = name.to_ascii_lowercase();
    let limit = (name.len() / 3).max(1);
    candidates
        .map(|c| {
            (
                strsim::damerau_levenshtein(&lower, &c.to_ascii_lowercase()),
                c,
            )
        })
        .filter(|&(d, _)| d <= limit)
        .min_by_key(|&(d, _)| d)
        .map(|(_, c)| format!("; did you mean `{c}`?"))
        .unwrap_or_default()
}

/// `; `port` is an input of lon.ll`: the first instance under the same parent as
/// instance `k` with a `kind` port named `port`, if any.
fn beside(instances: &[Instance], k: usize, kind: &str, port: &str) -> Option<String> {
    let parent = |name: &str| {
        name.rsplit_once('.')
            .map_or("", |(head, _)| head)
            .to_string()
    };
    let home = parent(&instances[k].name);
    let of_kind = |meta: &ComponentMeta| match kind {
        "parameter" => meta.parameters,
        "input" => meta.inputs,
        "output" => meta.outputs,
        "state" => meta.states,
        "switch state" => meta.switches,
        "sample state" => meta.samples,
        _ => &[],
    };
    let other = instances.iter().enumerate().find(|&(j, other)| {
        j != k && parent(&other.name) == home && find_port(of_kind(other.meta), port).is_some()
    })?;
    let article = if kind.starts_with(['a', 'e', 'i', 'o', 'u']) {
        "an"
    } else {
        "a"
    };
    Some(format!(
        "; `{port}` is {article} {kind} of {}",
        other.1.name
    ))
}

/// No instance `name` among `instances`.
pub(super) fn unknown_instance(name: &str, instances: &[Instance]) -> ModelError {
    ModelError::UnknownInstance {
        name: name.to_string(),
        hint: array_hint(name, instances.iter().map(|i| i.name.as_str()))
            .unwrap_or_else(|| did_you_mean(name, instances.iter().map(|i| i.name.as_str()))),
    }
}

/// For a path indexing an array past its end (`pods[1000]`), how long the array is.
pub(super) fn array_hint<'c>(name: &str, names: impl Iterator<Item = &'c str>) -> Option<String> {
    let open = name.find('[')?;
    let prefix = &name[..=open];
    let count = names
        .filter_map(|n| {
            n.get(..prefix.len())
                .filter(|p| p.eq_ignore_ascii_case(prefix))
                .map(|_| n)
        })
        .filter_map(|n| n[prefix.len()..].split(']').next()?.parse::<usize>().ok())
        .max()?
        + 1;
    let index: usize = name[open + 1..].split(']').next()?.parse().ok()?;
    (index >= count).then(|| format!("; `{}` has {count} elements, counted from 0", &name[..open]))
}

/// A list of names for a message: all of them up to 6, else the first 5 and a count.
pub(super) fn some_of(names: &[&str]) -> String {
    if names.len() <= 6 {
        names.join(" or ")
    } else {
        format!("{} or {} more", names[..5].join(", "), names.len() - 5)
    }
}

/// Instance `inst` has no `kind` named `port` among `ports`.
/// Instance `k` (of `instances`) has no `kind` port `port` among `ports`. The hint
/// names, in this order of preference: the same name as another kind of item of the
/// instance, a close name of this kind, or an instance beside it (under the same
/// parent) that has a `kind` port of this name (`lo.de` when `ll` has `de`).
pub(super) fn unknown_port(
    instances: &[Instance],
    k: usize,
    kind: &'static str,
    port: &str,
    ports: &'static [Port],
) -> ModelError {
    let inst = &instances[k];
    let m = inst.meta;
    let kinds = [
        ("a parameter", m.parameters, "set_parameter"),
        ("an input", m.inputs, "set_input"),
        ("an output", m.outputs, ""),
        ("a state", m.states, "set_initial"),
        ("a switch state", m.switches, "set_initial"),
        ("a sample state", m.samples, "set_initial"),
    ];
    let other = kinds
        .iter()
        .find(|(_, list, _)| !std::ptr::eq(*list, ports) && find_port(list, port).is_some());
    let fixed = m.fixed.iter().any(|f| f.eq_ignore_ascii_case(port));
    let hint = match other {
        _ if fixed => format!(
            "; `{port}` was fixed when {} was compiled (its `model!`'s `fixed` block): \
             change it there",
            m.type_name
        ),
        Some((what, _, "")) => format!("; `{port}` is {what} of {}", inst.name),
        Some((what, _, setter)) => {
            format!(
                "; `{port}` is {what} of {} (set it with `{setter}`)",
                inst.name
            )
        }
        None => {
            let close = did_you_mean(port, ports.iter().map(|p| p.name));
            match close.is_empty() {
                true => beside(instances, k, kind, port).unwrap_or_default(),
                false => close,
            }
        }
    };
    ModelError::UnknownPort {
        instance: inst.name.clone(),
        type_name: inst.meta.type_name,
        kind,
        port: port.to_string(),
        hint,
    }
}

pub(super) const EMPTY_PORT: Port = Port {
    name: "",
    rows: 0,
    cols: 0,
    offset: 0,
    unit: "",
    doc: "",
    required: false,
    frozen: false,
};

#[derive(Clone, Copy)]
pub(super) enum Kind {
    Output,
    State,
    Input,
    Sample,
    Switch,
}

pub(super) fn split_element(name: &str) -> (&str, Option<usize>) {
    if let (Some(open), true) = (name.find('('), name.ends_with(')')) {
        if let Ok(e) = name[open + 1..name.len() - 1].trim().parse::<usize>() {
            return (&name[..open], Some(e));
        }
    }
    (name, None)
}

pub(super) fn check_length(
    name: &str,
    indices: &[usize],
    values: &[f64],
) -> Result<(), ModelError> {
    if indices.len() == values.len() {
        return Ok(());
    }
    let (instance, item) = name.split_once('.').unwrap_or(("", name));
    Err(ModelError::WrongLength {
        instance: instance.to_string(),
        name: item.to_string(),
        expected: indices.len(),
        given: values.len(),
    })
}

pub(super) fn finite(name: &str, value: f64) -> Result<(), ModelError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(ModelError::NotFinite {
            name: name.to_string(),
            value,
        })
    }
}

/// A recorded quantity: some global outputs, states or sample states.
#[derive(Debug, Clone, PartialEq)]
pub enum Signal {
    Outputs(Vec<usize>),
    States(Vec<usize>),
    Samples(Vec<usize>),
}

impl<C: Part> Model<C> {
    /// Name of a state, `instance.port(k)`.
    pub fn state_label(&self, i: usize) -> String {
        self.label(i, |o| o.x, |m| m.states)
    }

    /// Name of a global input, `instance.port(k)`.
    pub fn input_label(&self, i: usize) -> String {
        self.label(i, |o| o.u, |m| m.inputs)
    }

    /// Name of a global output, `instance.port(k)`.
    pub fn output_label(&self, i: usize) -> String {
        self.label(i, |o| o.y, |m| m.outputs)
    }

    /// Name of switch scalar `i` (also zero-crossing function `i`), `instance.port(k)`.
    pub fn switch_label(&self, i: usize) -> String {
        self.label(i, |o| o.z, |m| m.switches)
    }

    /// Name of sample-state scalar `j` (counted over the model's sample states).
    pub fn sample_label(&self, j: usize) -> String {
        self.label(j, |o| o.d, |m| m.samples)
    }

    /// Name of entry `i` of the discrete vector ([`Self::switch_states`]).
    pub(super) fn discrete_label(&self, i: usize) -> String {
        let k = self.offsets.partition_point(|o| o.s <= i).saturating_sub(1);
        let meta = self.instances[k].meta;
        let local = i - self.offsets[k].s;
        if local < meta.ns() {
            self.switch_label(self.offsets[k].z + local)
        } else {
            self.sample_label(self.offsets[k].d + local - meta.ns())
        }
    }

    /// Number of sample-state scalars.
    pub fn n_samples(&self) -> usize {
        self.nd
    }

    /// Unit of a sample-state scalar.
    pub fn sample_unit(&self, j: usize) -> &'static str {
        self.port_of(j, |o| o.d, |m| m.samples)
            .map_or("", |p| p.unit)
    }

    /// Unit of a global output.
    pub fn output_unit(&self, i: usize) -> &'static str {
        self.port_of(i, |o| o.y, |m| m.outputs)
            .map_or("", |p| p.unit)
    }

    /// Unit of a state.
    pub fn state_unit(&self, i: usize) -> &'static str {
        self.port_of(i, |o| o.x, |m| m.states)
            .map_or("", |p| p.unit)
    }

    /// The instance owning global slot `i` of a kind whose offsets `start` reads, and
    /// the port and element of it there (binary search: offsets ascend).
    pub(super) fn owner_port(
        &self,
        i: usize,
        start: fn(&Offsets) -> usize,
        ports: fn(&ComponentMeta) -> &'static [Port],
    ) -> Option<(usize, &'static Port, usize)> {
        // The last instance starting at or before i: instances of size 0 before the
        // owner share its start, and ones after it start beyond i.
        let k = self
            .offsets
            .partition_point(|o| start(o) <= i)
            .checked_sub(1)?;
        let (port, element) =
            ComponentMeta::locate(ports(self.instances[k].meta), i - start(&self.offsets[k]))?;
        Some((k, port, element))
    }

    pub(super) fn port_of(
        &self,
        i: usize,
        start: fn(&Offsets) -> usize,
        ports: fn(&ComponentMeta) -> &'static [Port],
    ) -> Option<&'static Port> {
        self.owner_port(i, start, ports).map(|(_, p, _)| p)
    }

    pub(super) fn label(
        &self,
        i: usize,
        start: fn(&Offsets) -> usize,
        ports: fn(&ComponentMeta) -> &'static [Port],
    ) -> String {
        match self.owner_port(i, start, ports) {
            Some((k, port, e)) => port_name(&self.instances[k].name, port, Some(e)),
            None => format!("#{i}"),
        }
    }

    /// The instance named by its path (`lon.ll`, `en[2]`), or by the last segment of
    /// its path (`ll`) when no other instance ends the same way.
    pub(super) fn instance_index(&self, name: &str) -> Result<usize, ModelError> {
        if let Some(k) = super::get_lowercase(&self.instance_by_path, name) {
            return Ok(k);
        }
        let ending: Vec<usize> = (0..self.instances.len())
            .filter(|&k| self.short_name(k).eq_ignore_ascii_case(name))
            .collect();
        match ending[..] {
            [k] => Ok(k),
            [] => Err(unknown_instance(name, &self.instances)),
            _ => Err(ModelError::UnknownName {
                name: name.to_string(),
                hint: format!(
                    " unambiguously: it could be {}",
                    some_of(
                        &ending
                            .iter()
                            .map(|&k| self.instances[k].name.as_str())
                            .collect::<Vec<_>>()
                    )
                ),
            }),
        }
    }

    /// `instance.port` split where the instance's path ends: at the last dot, or, for
    /// a port of a flattened model, whose names are paths themselves
    /// (`copies[3].rb.quat`: instance `copies[3]`, port `rb.quat`), at an earlier one;
    /// then by the instance's last segment (`ll.q` for `lon.ll.q`).
    pub(super) fn split_instance(&self, path: &str) -> Result<(usize, String), ModelError> {
        if let Some((k, port)) = self.split_exact(path) {
            return Ok((k, port.to_string()));
        }
        match path.rsplit_once('.') {
            Some((instance, port)) => {
                let (k, prefix) = self.part_index(instance)?;
                Ok((k, format!("{prefix}{port}")))
            }
            None => Err(unknown_instance(path, &self.instances)),
        }
    }

    /// The parts of the flattened instances: every distinct prefix of an instance's
    /// port names (`rb` of `rb.q`, `en[2]` of `en[2].tmx`), with the instance.
    pub(super) fn flattened_parts(&self) -> Vec<(usize, &'static str)> {
        let mut parts = Vec::new();
        let mut seen = std::collections::HashSet::new();
        for (k, inst) in self.instances.iter().enumerate() {
            let m = inst.meta;
            let ports = (m.parameters.iter())
                .chain(m.inputs)
                .chain(m.states)
                .chain(m.switches)
                .chain(m.samples)
                .chain(m.outputs);
            for port in ports {
                if let Some((prefix, _)) = port.name.rsplit_once('.') {
                    if seen.insert((k, prefix)) {
                        parts.push((k, prefix));
                    }
                }
            }
        }
        parts
    }

    /// An instance ([`Self::instance_index`]), or a part of a flattened instance by its
    /// path (`lon.ll`) or, when no other part or instance is so called, its own name
    /// (`ll`): the instance and the prefix its part's ports carry (`"ll."`; `""` for
    /// an instance).
    pub(super) fn part_index(&self, name: &str) -> Result<(usize, String), ModelError> {
        let not_an_instance = match self.instance_index(name) {
            Ok(k) => return Ok((k, String::new())),
            Err(e) => e,
        };
        let parts = self.flattened_parts();
        let by_path = |&&(k, p): &&(usize, &str)| {
            join_path(&self.instances[k].name, p).eq_ignore_ascii_case(name)
        };
        let by_name = |&&(_, p): &&(usize, &str)| p.eq_ignore_ascii_case(name);
        for matches in [&by_path as &dyn Fn(&&(usize, &str)) -> bool, &by_name] {
            let found: Vec<&(usize, &str)> = parts.iter().filter(matches).collect();
            if let [&(k, p)] = found[..] {
                return Ok((k, format!("{p}.")));
            }
        }
        Err(not_an_instance)
    }

    /// [`Self::split_instance`] by full paths alone, the longest instance first (map
    /// look-ups, no error made: a fleet's set-up resolves tens of thousands of
    /// names). A lone flattened model is one instance named `""`, all of `path` its
    /// port.
    fn split_exact<'p>(&self, path: &'p str) -> Option<(usize, &'p str)> {
        for (i, _) in path.rmatch_indices('.') {
            if let Some(k) = super::get_lowercase(&self.instance_by_path, &path[..i]) {
                return Some((k, &path[i + 1..]));
            }
        }
        self.instance_by_path.get("").map(|&k| (k, path))
    }

    /// The last segment of instance `k`'s path.
    pub(super) fn short_name(&self, k: usize) -> &str {
        let name = &self.instances[k].name;
        name.rsplit('.').next().unwrap_or(name)
    }

    /// Resolve `instance.port` or `instance.port(k)` (1-based element) among `kind`.
    pub(super) fn resolve(&self, name: &str, kind: Kind) -> Result<Vec<usize>, ModelError> {
        let unaliased = super::unalias(&self.aliases, name);
        let (path, element) = split_element(&unaliased);
        let ports_of = |meta: &ComponentMeta| match kind {
            Kind::Output => meta.outputs,
            Kind::State => meta.states,
            Kind::Input => meta.inputs,
            Kind::Sample => meta.samples,
            Kind::Switch => meta.switches,
        };
        let (k, port_name) = match path.rsplit_once('.') {
            Some(_) => self.split_instance(path)?,
            // EASY5's names: the port followed by the instance, `QLL` or `Q LL`.
            None => {
                let joined: String = path.split_whitespace().collect();
                self.split_easy5_name(&joined, |meta, item| {
                    find_port(ports_of(meta), item).is_some()
                })
                .map_err(|_| ModelError::UnknownName {
                    name: name.to_string(),
                    hint: " (write `instance.port`, `instance.port(k)` or EASY5's `PORTINSTANCE`)"
                        .to_string(),
                })?
            }
        };
        let port_name = port_name.as_str();
        let inst = &self.instances[k];
        let (ports, kind_name) = (
            ports_of(inst.meta),
            match kind {
                Kind::Output => "output",
                Kind::State => "state",
                Kind::Input => "input",
                Kind::Sample => "sample state",
                Kind::Switch => "switch state",
            },
        );
        let base = match kind {
            Kind::Output => self.offsets[k].y,
            Kind::State => self.offsets[k].x,
            Kind::Input => self.offsets[k].u,
            Kind::Sample => self.offsets[k].d,
            Kind::Switch => self.offsets[k].z,
        };
        let port = find_port(ports, port_name)
            .ok_or_else(|| unknown_port(&self.instances, k, kind_name, port_name, ports))?;
        let indices: Vec<usize> = (0..port.len()).map(|e| base + port.offset + e).collect();
        match element {
            None => Ok(indices),
            Some(e) if e >= 1 && e <= indices.len() => Ok(vec![indices[e - 1]]),
            Some(e) => Err(ModelError::ElementOutOfRange {
                name: name.to_string(),
                port: format!("{}.{}", inst.name, port.name),
                element: e,
                len: indices.len(),
            }),
        }
    }

    /// Set a free input (an unconnected input acts as a parameter, as in EASY5).
    pub fn set_input(&mut self, name: &str, values: &[f64]) -> Result<(), ModelError> {
        let indices = self.resolve(name, Kind::Input)?;
        check_length(name, &indices, values)?;
        // Check every element before writing any: a refused call changes nothing.
        for (&i, &v) in indices.iter().zip(values) {
            if let Some(y) = self.source[i] {
                return Err(ModelError::InputConnected {
                    input: self.input_label(i),
                    source_port: self.output_label(y),
                });
            }
            finite(name, v)?;
        }
        for (&i, &v) in indices.iter().zip(values) {
            self.u[i] = v;
        }
        if let Some(&i) = indices.first() {
            self.unhold(self.input_owner(i));
        }
        Ok(())
    }

    /// Set initial conditions of a state port.
    pub fn set_initial(&mut self, name: &str, values: &[f64]) -> Result<(), ModelError> {
        let indices = match self.resolve(name, Kind::State) {
            Ok(indices) => indices,
            Err(state_error) => {
                // Discrete states: the slots of sample states, then of switches.
                let slots: Vec<usize> = match (
                    self.resolve(name, Kind::Sample),
                    self.resolve(name, Kind::Switch),
                ) {
                    (Ok(samples), _) => samples.iter().map(|&j| self.sample_slot(j)).collect(),
                    (_, Ok(switches)) => switches.iter().map(|&i| self.switch_slot(i)).collect(),
                    _ => return Err(state_error),
                };
                check_length(name, &slots, values)?;
                values.iter().try_for_each(|&v| finite(name, v))?;
                for (&slot, &v) in slots.iter().zip(values) {
                    self.s_initial[slot] = v;
                    self.s_initial_set[slot] = true;
                }
                return Ok(());
            }
        };
        check_length(name, &indices, values)?;
        values.iter().try_for_each(|&v| finite(name, v))?;
        for (&i, &v) in indices.iter().zip(values) {
            self.x_initial[i] = v;
            self.x_initial_set[i] = true;
        }
        Ok(())
    }

    /// The instance holding parameter `name` of `instance`, and the parameter's name
    /// there: `instance` itself, or, inside a flattened model, the flattened model's
    /// instance with the rest of the path before the name (`copies[3].xf[2]`, `loc`:
    /// `copies[3]`, `xf[2].loc`).
    pub(super) fn parameter_owner(
        &self,
        instance: &str,
        name: &str,
    ) -> Result<(usize, String), ModelError> {
        if let Some(k) = super::get_lowercase(&self.instance_by_path, instance) {
            return Ok((k, name.to_string()));
        }
        let path = join_path(instance, name);
        match self.split_exact(&path) {
            Some((k, rest)) if rest.len() > name.len() => Ok((k, rest.to_string())),
            _ => {
                let (k, prefix) = self.part_index(instance)?;
                Ok((k, format!("{prefix}{name}")))
            }
        }
    }

    /// Set a parameter of an instance: `set_parameter("ll", "qbr", &[8474.0])`.
    pub fn set_parameter(
        &mut self,
        instance: &str,
        name: &str,
        values: &[f64],
    ) -> Result<(), ModelError> {
        let (k, name) = self.parameter_owner(instance, name)?;
        let name = name.as_str();
        let inst = &self.instances[k];
        self.components
            .set_parameter(&inst.route, name, values)
            .map_err(|source| match source {
                ParameterError::Unknown { .. } => {
                    unknown_port(&self.instances, k, "parameter", name, inst.meta.parameters)
                }
                source => ModelError::Parameter {
                    instance: inst.name.to_string(),
                    source,
                },
            })?;
        self.refresh_initial_values(k);
        self.unhold(k);
        Ok(())
    }

    /// A parameter's flat values.
    pub fn parameter(&self, instance: &str, name: &str) -> Result<Vec<f64>, ModelError> {
        let (k, name) = self.parameter_owner(instance, name)?;
        let name = name.as_str();
        self.components
            .parameter(&self.instances[k].route, name)
            .ok_or_else(|| {
                let meta = self.instances[k].meta;
                unknown_port(&self.instances, k, "parameter", name, meta.parameters)
            })
    }

    /// Indices of outputs, states or sample states (tried in that order) by name, for
    /// recording and C/D.
    pub fn signal(&self, name: &str) -> Result<Signal, ModelError> {
        for kind in [Kind::Output, Kind::State, Kind::Sample] {
            match self.resolve(name, kind) {
                Ok(indices) => {
                    return Ok(match kind {
                        Kind::Output => Signal::Outputs(indices),
                        Kind::State => Signal::States(indices),
                        _ => Signal::Samples(indices),
                    })
                }
                // Not a port of this kind: try the next.
                Err(ModelError::UnknownPort { .. }) => {}
                Err(ModelError::UnknownName { hint, .. })
                    if !hint.starts_with(" unambiguously") => {}
                // An unknown or ambiguous instance, an element past the port's end.
                Err(e) => return Err(e),
            }
        }
        let unaliased = super::unalias(&self.aliases, name);
        let (path, _) = split_element(&unaliased);
        if let Some((instance, port)) = path.rsplit_once('.') {
            let inst = &self.instances[self.instance_index(instance)?];
            let m = inst.meta;
            let signals = [m.outputs, m.states, m.samples].into_iter().flatten();
            let mut hint = did_you_mean(port, signals.map(|p| p.name));
            if hint.is_empty() {
                let other = [("a parameter", m.parameters), ("an input", m.inputs)]
                    .into_iter()
                    .chain([("a switch state", m.switches)])
                    .find(|(_, ports)| find_port(ports, port).is_some());
                if let Some((what, _)) = other {
                    hint = format!("; `{port}` is {what} of {}, not a signal", inst.name);
                }
            }
            return Err(ModelError::UnknownPort {
                instance: inst.name.clone(),
                type_name: m.type_name,
                kind: "output, state or sample state",
                port: port.to_string(),
                hint,
            });
        }
        let signals: Vec<String> = self
            .instances
            .iter()
            .flat_map(|inst| {
                let m = inst.meta;
                [m.outputs, m.states, m.samples]
                    .into_iter()
                    .flatten()
                    .map(move |p| format!("{}.{}", inst.name, p.name))
            })
            .collect();
        let hint = match did_you_mean(path, signals.iter().map(String::as_str)) {
            hint if hint.is_empty() => {
                " (write `instance.port`, `instance.port(k)` or EASY5's `PORTINSTANCE`)".to_string()
            }
            hint => hint,
        };
        Err(ModelError::UnknownSignal {
            name: name.to_string(),
            hint,
        })
    }

    /// Free inputs by name, for B and D.
    pub fn free_input_columns(&self, name: &str) -> Result<Vec<usize>, ModelError> {
        let indices = self.resolve(name, Kind::Input)?;
        indices
            .iter()
            .map(|&i| match (self.free_column[i], self.source[i]) {
                (Some(c), _) => Ok(c),
                (None, Some(y)) => Err(ModelError::InputConnected {
                    input: self.input_label(i),
                    source_port: self.output_label(y),
                }),
                (None, None) => Err(ModelError::UnknownName {
                    name: name.to_string(),
                    hint: String::new(),
                }),
            })
            .collect()
    }

    /// Values of recorded signals at the current evaluation (outputs) and state `x`.
    pub fn read(
        &self,
        signals: &[Signal],
        x: &[f64],
        out: &mut Vec<f64>,
    ) -> Result<(), ModelError> {
        if x.len() != self.nx {
            return Err(ModelError::StateLength {
                call: "read",
                expected: self.nx,
                given: x.len(),
            });
        }
        let check = |kind: &'static str, indices: &[usize], len: usize| match indices
            .iter()
            .find(|&&i| i >= len)
        {
            Some(&index) => Err(ModelError::IndexOutOfRange { kind, index, len }),
            None => Ok(()),
        };
        for signal in signals {
            match signal {
                Signal::Outputs(i) => check("output", i, self.ny)?,
                Signal::States(i) => check("state", i, self.nx)?,
                Signal::Samples(j) => check("sample state", j, self.nd)?,
            }
        }
        out.clear();
        for signal in signals {
            match signal {
                Signal::Outputs(i) => out.extend(i.iter().map(|&i| self.y[i])),
                Signal::States(i) => out.extend(i.iter().map(|&i| x[i])),
                Signal::Samples(j) => out.extend(j.iter().map(|&j| self.s[self.sample_slot(j)])),
            }
        }
        Ok(())
    }
}
