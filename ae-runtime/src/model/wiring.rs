//! Wiring: links resolved to input sources, and the evaluation order (direct
//! feedthrough respected, algebraic loops reported).

use super::*;

/// Instance owning each global slot of a kind.
pub(super) fn owners(instances: &[Instance], size: fn(&ComponentMeta) -> usize) -> Vec<usize> {
    instances
        .iter()
        .enumerate()
        .flat_map(|(k, i)| std::iter::repeat_n(k, size(i.meta)))
        .collect()
}

/// One place in the evaluation order, with the slices of the model's vectors the
/// instance reads and writes there: `rhs` walks these front to back and reads no
/// table per instance on the way (a fleet has tens of thousands of instances).
#[derive(Debug, Clone)]
pub(super) struct Visit {
    pub(super) k: usize,
    /// The instance's derivatives are computed here, with its outputs: its inputs
    /// are ready and this is its last place (an instance evaluated twice, in a loop
    /// of instances, gets them at the second).
    pub(super) derive: bool,
    /// Some connected input reads one of the instance's outputs. When none does and
    /// its derivatives are computed here, `rhs` computes them alone: no one needs
    /// its outputs there (a fleet of flattened copies computes no output in `rhs`).
    pub(super) read: bool,
    pub(super) x: std::ops::Range<usize>,
    pub(super) s: std::ops::Range<usize>,
    pub(super) u: std::ops::Range<usize>,
    pub(super) y: std::ops::Range<usize>,
    /// The instance's connected inputs, in [`Schedule::links`].
    links: std::ops::Range<usize>,
    /// The instance's route, in [`Schedule::routes`].
    route: std::ops::Range<usize>,
}

/// The model's evaluations, laid out in the order they run.
#[derive(Debug, Clone, Default)]
pub(super) struct Schedule {
    /// The evaluation order, one visit per place.
    pub(super) visits: Vec<Visit>,
    /// The instances whose inputs are not all ready with their outputs: their
    /// derivatives come once every output is in, in declaration order.
    pub(super) late: Vec<Visit>,
    /// What an `events` call evaluates: the instances whose outputs the
    /// zero-crossing functions need (the sources of the inputs of instances with
    /// switches, and theirs in turn), in evaluation order.
    pub(super) events: Vec<Visit>,
    /// The instances with switches.
    pub(super) switched: Vec<Visit>,
    /// (input, source output) of every connected input, instance after instance.
    links: Vec<(u32, u32)>,
    routes: Vec<Step>,
}

impl Schedule {
    /// Copies `v`'s connected inputs from their sources.
    #[inline]
    pub(super) fn gather(&self, v: &Visit, u: &mut [f64], y: &[f64]) {
        for &(i, from) in &self.links[v.links.clone()] {
            u[i as usize] = y[from as usize];
        }
    }

    /// Copies every connected input from its source.
    pub(super) fn gather_all(&self, u: &mut [f64], y: &[f64]) {
        for &(i, from) in &self.links {
            u[i as usize] = y[from as usize];
        }
    }

    #[inline]
    pub(super) fn route(&self, v: &Visit) -> &[Step] {
        &self.routes[v.route.clone()]
    }
}

/// One end of a link, resolved: the instance, and the port (with one element of it)
/// or `None` for all same-named ports.
pub(super) struct Endpoint<'a> {
    instance: usize,
    port: Option<(&'a str, Option<usize>)>,
}

/// Splits `path` into an instance path known to `by_name` and what follows it: nothing,
/// or a port name with an optional `[element]`.
pub(super) fn endpoint<'a>(
    path: &'a str,
    by_name: &std::collections::HashMap<String, usize>,
) -> Result<Endpoint<'a>, ModelError> {
    if let Some(instance) = get_lowercase(by_name, path) {
        return Ok(Endpoint {
            instance,
            port: None,
        });
    }
    let unknown = || ModelError::UnknownInstance {
        name: path.to_string(),
        hint: did_you_mean(path, by_name.keys().map(String::as_str)),
    };
    let (owner, port) = path.rsplit_once('.').ok_or_else(unknown)?;
    let instance = get_lowercase(by_name, owner).ok_or_else(unknown)?;
    let port = match port.split_once('[') {
        Some((name, rest)) => {
            let element = rest
                .strip_suffix(']')
                .and_then(|e| e.trim().parse::<usize>().ok())
                .ok_or_else(unknown)?;
            (name, Some(element))
        }
        None => (port, None),
    };
    Ok(Endpoint {
        instance,
        port: Some(port),
    })
}

/// Each input's source output, from the links; `by_name` maps lower-case instance
/// paths to instances.
pub(super) fn resolve_links(
    instances: &[Instance],
    by_name: &std::collections::HashMap<String, usize>,
    offsets: &[Offsets],
    nu: usize,
    links: &[Link],
) -> Result<Vec<Option<usize>>, ModelError> {
    let mut source: Vec<Option<usize>> = vec![None; nu];
    let mut resolved = Vec::with_capacity(links.len());
    for link in links {
        resolved.push((
            link,
            endpoint(&link.from, by_name)?,
            endpoint(&link.to, by_name)?,
        ));
    }
    // Explicit port links first, so that a same-name link into an input one of them
    // already feeds is reported as the second source.
    resolved.sort_by_key(|(_, _, to)| to.port.is_none());
    for (link, from, to) in resolved {
        let (a, b) = (from.instance, to.instance);
        let (ma, mb) = (instances[a].meta, instances[b].meta);
        // (output port, element or all; input port, element or all)
        type Side<'p> = (&'p Port, Option<usize>);
        let pairs: Vec<(Side, Side)> = match (from.port, to.port) {
            (None, None) => {
                let pairs: Vec<_> = mb
                    .inputs
                    .iter()
                    .filter_map(|input| {
                        find_port(ma.outputs, input.name).map(|out| ((out, None), (input, None)))
                    })
                    .collect();
                if pairs.is_empty() {
                    return Err(ModelError::NothingInCommon {
                        from: link.from.clone(),
                        to: link.to.clone(),
                    });
                }
                pairs
            }
            (from_port, to_port) => {
                let unknown = |kind, port: &str, k: usize| {
                    let meta = instances[k].meta;
                    let ports = if kind == "output" {
                        meta.outputs
                    } else {
                        meta.inputs
                    };
                    unknown_port(instances, k, kind, port, ports)
                };
                // A port on one side only: the same-named port on the other.
                let (out_name, out_element) = from_port.or(to_port).unwrap_or(("", None));
                let (in_name, in_element) = to_port.or(from_port).unwrap_or(("", None));
                let (out_element, in_element) = match (from_port, to_port) {
                    (Some(_), Some(_)) => (out_element, in_element),
                    (Some(_), None) => (out_element, None),
                    _ => (None, in_element),
                };
                let out = find_port(ma.outputs, out_name)
                    .ok_or_else(|| unknown("output", out_name, a))?;
                let input =
                    find_port(mb.inputs, in_name).ok_or_else(|| unknown("input", in_name, b))?;
                vec![((out, out_element), (input, in_element))]
            }
        };
        for ((out, out_element), (input, in_element)) in pairs {
            let side_name = |k: usize, port: &Port, element: Option<usize>| match element {
                Some(e) => format!("{}.{}[{e}]", instances[k].name, port.name),
                None => port_name(&instances[k].name, port, None),
            };
            // Named only for an error: a fleet's links are many.
            let from_name = || side_name(a, out, out_element);
            let to_name = || side_name(b, input, in_element);
            let range = |port: &Port, element: Option<usize>, k: usize, name: &str| match element {
                Some(e) if e < port.len() => Ok((port.offset + e, 1)),
                Some(e) => Err(ModelError::UnknownName {
                    name: name.to_string(),
                    hint: format!(
                        " (element {e} of {}.{}, which has {} values, counted from 0)",
                        instances[k].name,
                        port.name,
                        port.len()
                    ),
                }),
                None => Ok((port.offset, port.len())),
            };
            let (y_start, y_len) = range(out, out_element, a, &link.from)?;
            let (u_start, u_len) = range(input, in_element, b, &link.to)?;
            if y_len != u_len {
                return Err(ModelError::SizeMismatch {
                    from: from_name(),
                    from_len: y_len,
                    to: to_name(),
                    to_len: u_len,
                });
            }
            let u0 = offsets[b].u + u_start;
            let y0 = offsets[a].y + y_start;
            if let Some(existing) = source[u0] {
                let first_k = owners(instances, |m| m.ny())[existing];
                let first_port = ComponentMeta::locate(
                    instances[first_k].meta.outputs,
                    existing - offsets[first_k].y,
                )
                .map(|(p, _)| port_name(&instances[first_k].name, p, None))
                .unwrap_or_default();
                return Err(ModelError::TwoSources {
                    input: to_name(),
                    first: first_port,
                    second: from_name(),
                });
            }
            for e in 0..u_len {
                source[u0 + e] = Some(y0 + e);
            }
        }
    }
    Ok(source)
}

/// Order instances so that every instance's feedthrough inputs are computed before it
/// (Kahn's algorithm); a cycle is an algebraic loop, reported with its ports.
pub(super) fn evaluation_order(
    instances: &[Instance],
    offsets: &[Offsets],
    source: &[Option<usize>],
    owner_of_output: &[usize],
) -> Result<Vec<usize>, ModelError> {
    let n = instances.len();
    // edges[a] = instances that need a's outputs before their own, with the ports;
    // `needs[b]` counts the distinct instances b waits for.
    let mut edges: Vec<Vec<(usize, usize, usize)>> = vec![Vec::new(); n];
    let mut needs = vec![0usize; n];
    // The last instance b for which instance a was counted (linear, not n^2, memory).
    let mut counted_for = vec![usize::MAX; n];
    let feeds = feeds(instances, offsets, source);
    for feed in &feeds {
        let (a, b) = (owner_of_output[feed.y], owner_of_output[feed.reader]);
        if counted_for[a] != b {
            counted_for[a] = b;
            needs[b] += 1;
        }
        // One edge per input (an input feeds several outputs: consecutive feeds).
        if edges[a].last().map(|edge| edge.2) != Some(feed.input) {
            edges[a].push((b, feed.y, feed.input));
        }
    }
    // Kahn's algorithm, first come first served (declaration order among equals).
    let mut order = Vec::with_capacity(n);
    let mut ready: std::collections::VecDeque<usize> = (0..n).filter(|&k| needs[k] == 0).collect();
    let mut released_by = vec![usize::MAX; n];
    while let Some(a) = ready.pop_front() {
        order.push(a);
        for &(b, _, _) in &edges[a] {
            if released_by[b] == a {
                continue;
            }
            released_by[b] = a;
            needs[b] -= 1;
            if needs[b] == 0 {
                ready.push_back(b);
            }
        }
    }
    if order.len() == n {
        return Ok(unconnected_apart(order, offsets, source, owner_of_output));
    }
    if let Some(order) = order_through_instance_loops(instances, offsets, &feeds, owner_of_output) {
        return Ok(unconnected_apart(order, offsets, source, owner_of_output));
    }
    // Walk the loop among the instances left, naming the ports on the way.
    let left: Vec<usize> = (0..n).filter(|k| !order.contains(k)).collect();
    let mut path = Vec::new();
    let mut at = left[0];
    let mut visited = Vec::new();
    while !visited.contains(&at) {
        visited.push(at);
        let Some(&(b, y, u)) = edges[at].iter().find(|(b, _, _)| left.contains(b)) else {
            break;
        };
        let out = ComponentMeta::locate(instances[at].meta.outputs, y - offsets[at].y);
        let inp = ComponentMeta::locate(instances[b].meta.inputs, u - offsets[b].u);
        if let (Some((op, _)), Some((ip, _))) = (out, inp) {
            path.push(format!(
                "{} -> {}",
                port_name(&instances[at].name, op, None),
                port_name(&instances[b].name, ip, None)
            ));
        }
        at = b;
    }
    Err(ModelError::AlgebraicLoop {
        path: format!(
            "{} (each input feeds its component's outputs directly); break the loop with \
             a state on one of these signals (a lag or an integrator) or a sample state \
             (a unit delay)",
            path.join(", ")
        ),
    })
}

/// An evaluation order for instances that form a loop while their ports do not, as in
/// a six-degree-of-freedom model: RB's velocity (from its states) feeds EA, and EA's
/// gravity feeds RB's accelerations; RB's body velocity feeds AP and AF, whose forces
/// feed RB's accelerations again. An instance in such a loop is evaluated more than
/// once: first for the outputs that the inputs already known determine, again when
/// the rest are in, so an instance can appear in the order twice or more. Every
/// evaluation computes all of an instance's outputs; an output counts from the first
/// evaluation after the outputs it reads (through the component's feedthrough pattern)
/// are final, and later evaluations give it the same value. `None` when the outputs
/// themselves form a loop: a true algebraic loop.
///
/// Work is linear in the ports and links: a worklist of outputs whose reads are all
/// final, an instance taken first when all its outputs can be final at once, else one
/// where some can.
/// One direct feedthrough across a link: `input`, fed by output `y`, feeds output
/// `reader` of its own instance (an entry of that instance's dy/du).
#[derive(Debug, Clone, Copy)]
struct Feed {
    y: usize,
    input: usize,
    reader: usize,
}

/// Every direct feedthrough across a link, instance by instance and input by input
/// (each type's dy/du grouped by input once, so that a free input costs nothing).
fn feeds(instances: &[Instance], offsets: &[Offsets], source: &[Option<usize>]) -> Vec<Feed> {
    type ByInput = (Vec<usize>, Vec<u32>);
    let mut by_input: std::collections::HashMap<*const ComponentMeta, ByInput> =
        std::collections::HashMap::new();
    let mut feeds = Vec::new();
    for (instance, o) in instances.iter().zip(offsets) {
        let meta = instance.meta;
        let (start, rows) = by_input.entry(std::ptr::from_ref(meta)).or_insert_with(|| {
            group_by(meta.nu(), meta.dydu.iter().map(|&(r, j)| (j as usize, r)))
        });
        for j in 0..meta.nu() {
            let Some(y) = source[o.u + j] else { continue };
            for &r in &rows[start[j]..start[j + 1]] {
                feeds.push(Feed {
                    y,
                    input: o.u + j,
                    reader: o.y + r as usize,
                });
            }
        }
    }
    feeds
}

/// `order` with the instances no link joins apart, group after group (each group in
/// declaration order of its first instance; within a group, `order`'s order). Links
/// run within a group, so the order stays valid; a fleet is then evaluated copy
/// after copy, and the Jacobian's tape works on one copy's values at a time.
fn unconnected_apart(
    order: Vec<usize>,
    offsets: &[Offsets],
    source: &[Option<usize>],
    owner_of_output: &[usize],
) -> Vec<usize> {
    let n = offsets.len() - 1;
    // Union-find over the links, each group named by its smallest instance.
    let mut group: Vec<usize> = (0..n).collect();
    fn root(group: &mut [usize], mut k: usize) -> usize {
        while group[k] != k {
            group[k] = group[group[k]];
            k = group[k];
        }
        k
    }
    let mut reader = 0;
    for (input, from) in source.iter().enumerate() {
        let Some(y) = *from else { continue };
        while offsets[reader + 1].u <= input {
            reader += 1;
        }
        let (a, b) = (
            root(&mut group, reader),
            root(&mut group, owner_of_output[y]),
        );
        group[a.max(b)] = a.min(b);
    }
    let keys: Vec<usize> = (0..n).map(|k| root(&mut group, k)).collect();
    let mut order = order;
    order.sort_by_key(|&k| keys[k]); // stable: each group keeps its order
    order
}

fn order_through_instance_loops(
    instances: &[Instance],
    offsets: &[Offsets],
    feeds: &[Feed],
    owner_of_output: &[usize],
) -> Option<Vec<usize>> {
    let n = instances.len();
    let ny = owner_of_output.len();
    // pending[y]: the outputs y reads that are not final yet; readers(y): who reads
    // y, as one list cut by `first_reader` (one allocation, not one per output).
    let mut pending = vec![0usize; ny];
    for feed in feeds {
        pending[feed.reader] += 1;
    }
    let (first_reader, reader_list) = group_by(ny, feeds.iter().map(|f| (f.y, f.reader)));
    let readers = |y: usize| &reader_list[first_reader[y]..first_reader[y + 1]];
    let outputs = |k: usize| offsets[k].y..offsets[k].y + instances[k].meta.ny();
    let mut left: Vec<usize> = (0..n).map(|k| instances[k].meta.ny()).collect();
    let mut ready: Vec<usize> = (0..n)
        .map(|k| outputs(k).filter(|&y| pending[y] == 0).count())
        .collect();
    let mut done = vec![false; ny];
    let mut complete = vec![false; n];
    let mut whole: std::collections::VecDeque<usize> =
        (0..n).filter(|&k| ready[k] == left[k]).collect();
    let mut partial: std::collections::VecDeque<usize> = (0..n)
        .filter(|&k| ready[k] > 0 && ready[k] < left[k])
        .collect();
    let mut order = Vec::new();
    let mut now = Vec::new();
    let mut finished = 0;
    while finished < n {
        let k = loop {
            if let Some(k) = whole.pop_front() {
                if !complete[k] && ready[k] == left[k] {
                    break k;
                }
            } else if let Some(k) = partial.pop_front() {
                if !complete[k] && ready[k] > 0 {
                    break k;
                }
            } else {
                return None;
            }
        };
        order.push(k);
        now.clear();
        now.extend(outputs(k).filter(|&y| !done[y] && pending[y] == 0));
        left[k] -= now.len();
        ready[k] -= now.len();
        if left[k] == 0 {
            complete[k] = true;
            finished += 1;
        }
        for &y in &now {
            done[y] = true;
            for &z in readers(y) {
                pending[z] -= 1;
                if pending[z] == 0 {
                    let owner = owner_of_output[z];
                    ready[owner] += 1;
                    if ready[owner] == left[owner] {
                        whole.push_back(owner);
                    } else {
                        partial.push_back(owner);
                    }
                }
            }
        }
    }
    Some(order)
}

impl<C: Part> Model<C> {
    /// Everything that follows from `source` and the evaluation order: the copies
    /// from outputs to inputs, which instances have their inputs ready with their
    /// outputs, the columns of the free inputs, and the chain-rule tape. Run when the
    /// model is built and after a link is cut or restored.
    pub(super) fn wire(&mut self) {
        let instances = &self.instances;
        let source = &self.source;
        let inputs_of = |k: usize| self.offsets[k].u..self.offsets[k].u + instances[k].meta.nu();
        let mut links = Vec::new();
        let mut first_link = vec![0];
        for k in 0..instances.len() {
            links.extend(inputs_of(k).filter_map(|i| source[i].map(|y| (i as u32, y as u32))));
            first_link.push(links.len());
        }
        let mut routes = Vec::new();
        let mut first_step = vec![0];
        for instance in instances {
            routes.extend_from_slice(&instance.route);
            first_step.push(routes.len());
        }
        let mut position = vec![0; instances.len()];
        for (at, &k) in self.order.iter().enumerate() {
            position[k] = at;
        }
        let owner_of_output = owners(instances, |m| m.ny());
        let inputs_ready: Vec<bool> = (0..instances.len())
            .map(|k| {
                inputs_of(k)
                    .filter_map(|i| source[i])
                    .all(|y| position[owner_of_output[y]] < position[k])
            })
            .collect();
        let switched: Vec<usize> = (0..instances.len())
            .filter(|&k| instances[k].meta.ns() > 0)
            .collect();
        let mut feeds_events = vec![false; instances.len()];
        let mut reached = switched.clone();
        while let Some(k) = reached.pop() {
            for &(_, y) in &links[first_link[k]..first_link[k + 1]] {
                let from = owner_of_output[y as usize];
                if !std::mem::replace(&mut feeds_events[from], true) {
                    reached.push(from);
                }
            }
        }
        let mut read = vec![false; instances.len()];
        for &(_, y) in &links {
            read[owner_of_output[y as usize]] = true;
        }
        let (offsets, order) = (&self.offsets, &self.order);
        let visit = |k: usize, derive: bool| {
            let (o, end) = (&offsets[k], &offsets[k + 1]);
            Visit {
                k,
                derive,
                read: read[k],
                x: o.x..end.x,
                s: o.s..end.s,
                u: o.u..end.u,
                y: o.y..end.y,
                links: first_link[k]..first_link[k + 1],
                route: first_step[k]..first_step[k + 1],
            }
        };
        self.schedule = Schedule {
            visits: (order.iter().enumerate())
                .map(|(at, &k)| visit(k, inputs_ready[k] && position[k] == at))
                .collect(),
            late: (0..instances.len())
                .filter(|&k| !inputs_ready[k])
                .map(|k| visit(k, false))
                .collect(),
            events: (order.iter().copied())
                .filter(|&k| feeds_events[k])
                .map(|k| visit(k, false))
                .collect(),
            switched: switched.into_iter().map(|k| visit(k, false)).collect(),
            links,
            routes,
        };
        self.free_column = vec![None; source.len()];
        self.free_inputs.clear();
        for (i, from) in source.iter().enumerate() {
            if from.is_none() {
                self.free_column[i] = Some(self.nx + self.free_inputs.len());
                self.free_inputs.push(i);
            }
        }
        self.first_sample_column = self.nx + self.free_inputs.len();
        self.build_tape(Columns::States);
    }

    /// Opens the links into input `name` (a port, or one element `name(k)`) for
    /// analysis, as EASY5 opens a loop at a connection: the input becomes free,
    /// holding the value its source had at the last evaluation (call
    /// [`Model::outputs_at`] first to choose the point), and can be named as an input
    /// of [`Model::linearize`] and [`Model::linearize_sampled`] or set with
    /// [`Model::set_input`]. The linear model from the cut input to its former source
    /// (named by [`Model::cut`]'s result) is then the loop's transfer with the loop
    /// open; [`Model::reconnect`] restores the links. Returns the source of each
    /// element cut, in order. An input that is not connected is an error.
    pub fn cut(&mut self, name: &str) -> Result<Vec<String>, ModelError> {
        let inputs = self.resolve(name, Kind::Input)?;
        let mut sources = Vec::with_capacity(inputs.len());
        for &i in &inputs {
            if self.source[i].is_none() {
                return Err(ModelError::NotConnected {
                    input: self.input_label(i),
                });
            }
        }
        for &i in &inputs {
            if let Some(y) = self.source[i].take() {
                self.cuts.push((i, y));
                sources.push(self.output_label(y));
            }
        }
        self.wire();
        Ok(sources)
    }

    /// Restores the links [`Model::cut`] opened into input `name` (all cut inputs for
    /// `"*"`); the input follows its source again at the next evaluation.
    pub fn reconnect(&mut self, name: &str) -> Result<(), ModelError> {
        let inputs = if name == "*" {
            self.cuts.iter().map(|&(i, _)| i).collect()
        } else {
            self.resolve(name, Kind::Input)?
        };
        for &i in &inputs {
            let Some(at) = self.cuts.iter().position(|&(cut, _)| cut == i) else {
                return Err(ModelError::NotCut {
                    input: self.input_label(i),
                });
            };
            let (_, y) = self.cuts.swap_remove(at);
            self.source[i] = Some(y);
        }
        self.wire();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `n` instances of one input and one output each: instance `k`'s input is
    /// input `k`, its output output `k`.
    fn one_port_each(n: usize) -> Vec<Offsets> {
        (0..=n)
            .map(|k| Offsets {
                u: k,
                y: k,
                ..Offsets::default()
            })
            .collect()
    }

    #[test]
    fn instances_no_link_joins_are_evaluated_group_after_group() {
        // Two copies of a chain of two (0 -> 1 and 2 -> 3), ordered level by level
        // as Kahn's algorithm finds them: [0, 2, 1, 3]. Copy after copy instead.
        let offsets = one_port_each(4);
        let source = [None, Some(0), None, Some(2)];
        let owner_of_output = [0, 1, 2, 3];
        let order = unconnected_apart(vec![0, 2, 1, 3], &offsets, &source, &owner_of_output);
        assert_eq!(order, [0, 1, 2, 3]);
        // Copies declared interleaved (0 -> 2 and 1 -> 3), one instance visited
        // twice (as in a loop of instances): groups {0, 2} then {1, 3}, each in the
        // order given.
        let source = [None, None, Some(0), Some(1)];
        let order = unconnected_apart(vec![0, 1, 2, 3, 2], &offsets, &source, &owner_of_output);
        assert_eq!(order, [0, 2, 2, 1, 3]);
    }
}
