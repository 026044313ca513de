//! The model's exact Jacobian: the chain rule through the connections recorded once
//! as a tape, its sparse rows, and the pattern of df/dx the integrators factor.

use super::*;

/// Where each of the nine Jacobian blocks of an instance starts in its part of the
/// local Jacobian buffer: `dfdx dfdu dydx dydu dfdd dydd dgdx dgdd dgdu`.
pub(super) fn block_starts(m: &ComponentMeta) -> [usize; 10] {
    let sizes = [
        m.dfdx.len(),
        m.dfdu.len(),
        m.dydx.len(),
        m.dydu.len(),
        m.dfdd.len(),
        m.dydd.len(),
        m.dgdx.len(),
        m.dgdd.len(),
        m.dgdu.len(),
    ];
    let mut starts = [0; 10];
    for (i, size) in sizes.iter().enumerate() {
        starts[i + 1] = starts[i] + size;
    }
    starts
}

/// The nine blocks of an instance's local Jacobian buffer, at `starts` ([`block_starts`]).
#[inline]
pub(super) fn split_blocks<'a>(
    mut local: &'a mut [f64],
    starts: &[usize; 10],
) -> [&'a mut [f64]; 9] {
    std::array::from_fn(|i| {
        let (block, rest) = std::mem::take(&mut local).split_at_mut(starts[i + 1] - starts[i]);
        local = rest;
        block
    })
}

/// An instance's continuous blocks at the start of `local` (its local Jacobian
/// storage on), df/dx at the start of `in_place` when given (the instance then
/// writes it straight into the pattern's values).
#[inline]
fn continuous_blocks<'a>(
    local: &'a mut [f64],
    starts: &[usize; 10],
    in_place: Option<&'a mut [f64]>,
) -> JacobianBlocks<'a> {
    let (fx, rest) = local.split_at_mut(starts[1]);
    let (fu, rest) = rest.split_at_mut(starts[2] - starts[1]);
    let (yx, rest) = rest.split_at_mut(starts[3] - starts[2]);
    let yu = &mut rest[..starts[4] - starts[3]];
    JacobianBlocks {
        dfdx: match in_place {
            Some(out) => &mut out[..starts[1]],
            None => fx,
        },
        dfdu: fu,
        dydx: yx,
        dydu: yu,
    }
}

/// Where an instance writes df/dx alone: in place when given, else at the start of
/// its local blocks.
fn dfdx_of<'a>(slot: &Slot, local: &'a mut [f64], out: Option<&'a mut [f64]>) -> &'a mut [f64] {
    let len = slot.starts[1];
    match out {
        Some(out) => &mut out[..len],
        None => &mut local[..len],
    }
}

/// The chain rule along `tape`: `values[dst] += local[op.local] * values[op.src]`, a
/// direct step's `src` being the last entry of `values`, which holds 1 (no branch
/// per step).
fn chain(tape: &[ChainOp], local: &[f64], values: &mut [f64]) {
    for op in tape {
        values[op.dst as usize] += local[op.local as usize] * values[op.src as usize];
    }
}

/// A tape recorded with [`DIRECT`] steps made to read `one`, the entry of `values`
/// that holds 1.
fn direct_reads(tape: &mut [ChainOp], one: usize) {
    for op in tape.iter_mut().filter(|op| op.src == DIRECT) {
        op.src = one as u32;
    }
}

/// One step of the chain rule: `values[dst] += jac[local] * (src ? values[src] : 1)`
/// as recorded ([`DIRECT`] for 1); the tapes that run read 1 from `values` instead.
#[derive(Debug, Clone, Copy)]
pub(super) struct ChainOp {
    pub(super) dst: u32,
    pub(super) local: u32,
    pub(super) src: u32,
}

pub(super) const DIRECT: u32 = u32::MAX;

const NONE: u32 = u32::MAX;

/// Which columns the tape's rows carry (see [`Model::build_tape`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub(super) enum Columns {
    #[default]
    States,
    All,
}

/// The rows of the tape one instance contributes: its outputs, its state
/// derivatives or its sample updates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Pass {
    Outputs,
    States,
    Samples,
}

/// One local Jacobian block of a component type grouped by row: row `r`'s entries
/// are `(column, entry in the model's local buffer)`, counted from the instance
/// whose local block starts at `jac`.
struct ByRow {
    jac: usize,
    start: Vec<usize>,
    items: Vec<(u32, u32)>,
}

impl ByRow {
    /// A pattern (in `Component::jacobian`'s order, whose entry `e` lies at `base + e`
    /// in the local buffer) grouped by its `rows` rows, each row's entries in pattern
    /// order.
    fn new(pattern: &[(u32, u32)], rows: usize, jac: usize, base: usize) -> ByRow {
        let entries = pattern.iter().enumerate();
        let (start, items) = group_by(
            rows,
            entries.map(|(e, &(r, j))| (r as usize, (j, (jac + base + e) as u32))),
        );
        ByRow { jac, start, items }
    }

    /// The x, u and sample-state blocks of `pass` for an instance of `meta` whose
    /// local Jacobian starts at `jac`.
    fn blocks(meta: &ComponentMeta, pass: Pass, jac: usize) -> [ByRow; 3] {
        let b = block_starts(meta);
        let (x, u, d, rows) = match pass {
            Pass::Outputs => (
                (meta.dydx, b[2]),
                (meta.dydu, b[3]),
                (meta.dydd, b[5]),
                meta.ny(),
            ),
            Pass::States => (
                (meta.dfdx, b[0]),
                (meta.dfdu, b[1]),
                (meta.dfdd, b[4]),
                meta.nx(),
            ),
            Pass::Samples => (
                (meta.dgdx, b[6]),
                (meta.dgdu, b[8]),
                (meta.dgdd, b[7]),
                meta.nd(),
            ),
        };
        [x, u, d].map(|(pattern, base)| ByRow::new(pattern, rows, jac, base))
    }

    fn row(&self, r: usize) -> &[(u32, u32)] {
        &self.items[self.start[r]..self.start[r + 1]]
    }
}

/// Sparse rows over the model's columns (states, then free inputs).
#[derive(Debug, Clone, Default)]
pub(super) struct SparseRows {
    pub(super) start: Vec<usize>,
    pub(super) cols: Vec<u32>,
}

impl SparseRows {
    pub(super) fn row(&self, r: usize) -> std::ops::Range<usize> {
        self.start[r]..self.start[r + 1]
    }
}

/// How the integrator's df/dx values (the state pattern, by column) are assembled
/// from the local Jacobians. An entry that is one local entry of an instance's own
/// state columns is copied from it; only entries that sum along connections go
/// through the chain rule, on a tape cut down to them and the output rows they read.
#[derive(Debug, Clone, Default)]
pub(super) struct Assembly {
    /// Runs of copied entries: `len` pattern entries from `out` on are the local
    /// Jacobian entries from `local` on.
    copies: Vec<Run>,
    /// The other pattern entries and their positions in `values`.
    chained: Vec<(usize, usize)>,
    /// The chain-rule steps the chained entries need, in tape order.
    tape: Vec<ChainOp>,
    /// The `values` the tape writes, cleared before it runs.
    written: Vec<u32>,
    /// Whether some input is connected: the outputs must then be evaluated first,
    /// for the local Jacobians read the inputs.
    needs_outputs: bool,
    /// Per instance, where its slices and Jacobian blocks lie, worked out once.
    slots: Vec<Slot>,
    /// Per instance, whether it and the next are two instances of one type whose
    /// Jacobians can be computed as a pair ([`crate::Component::jacobian_pair`]).
    pairs_with_next: Vec<bool>,
}

#[derive(Debug, Clone)]
struct Slot {
    x: std::ops::Range<usize>,
    s: std::ops::Range<usize>,
    u: std::ops::Range<usize>,
    jac: usize,
    starts: [usize; 10],
    /// Where in the pattern's values the instance's df/dx lies, when it is one run
    /// of copies there: the instance then writes it in place.
    in_place: Option<usize>,
    /// Integration reads none of the instance's blocks but df/dx: it computes that
    /// alone ([`crate::Component::state_jacobian`]).
    states_only: bool,
}

impl Slot {
    /// The instance's states, switch and sample states, and inputs.
    fn views<'a>(
        &self,
        x: &'a [f64],
        s: &'a [f64],
        u: &'a [f64],
    ) -> (&'a [f64], &'a [f64], &'a [f64]) {
        (&x[self.x.clone()], &s[self.s.clone()], &u[self.u.clone()])
    }
}

#[derive(Debug, Clone, Copy)]
struct Run {
    out: usize,
    local: usize,
    len: usize,
}

impl<C: Part> Model<C> {
    /// The chain rule through the connections, in evaluation order, recorded once:
    /// rows of every output (in evaluation order), then of every state derivative
    /// (state `i` is row `ny + i`), then of every sample update (sample state `j` is
    /// row `ny + nx + j`), over the columns: states, free inputs, sample states.
    ///
    /// With [`Columns::States`] (how a model is built) the rows carry the state
    /// columns alone and the sample rows are empty: all that integration needs, and
    /// a fraction of the work. Linear analysis and trim ask for [`Columns::All`]
    /// first ([`Model::full_tape`]).
    pub(super) fn build_tape(&mut self, columns: Columns) {
        let instances = &self.instances;
        let width = match columns {
            Columns::States => self.nx,
            Columns::All => self.first_sample_column + self.nd,
        };
        let mut start = vec![0usize];
        let mut cols: Vec<u32> = Vec::new();
        let mut tape = Vec::new();
        let mut row_of_output = vec![usize::MAX; self.ny];
        let mut integration_tape_end: Option<usize> = None;
        let passes = self
            .order
            .iter()
            .map(|&k| (k, Pass::Outputs))
            .chain((0..instances.len()).map(|k| (k, Pass::States)))
            .chain((0..instances.len()).map(|k| (k, Pass::Samples)));
        let mut output_rows = None;
        // A component type's blocks by row, worked out once for all its instances.
        let mut by_row: std::collections::HashMap<(*const ComponentMeta, Pass), [ByRow; 3]> =
            std::collections::HashMap::new();
        // (column, local jacobian entry, source entry or DIRECT) of the row at hand,
        // its distinct columns, and each column's place among them (NONE if absent).
        let mut contributions: Vec<(u32, u32, u32)> = Vec::new();
        let mut row_cols: Vec<u32> = Vec::new();
        let mut place = vec![NONE; width];
        let needed = (columns == Columns::States).then(|| self.outputs_states_read(&mut by_row));
        for (k, pass) in passes {
            if pass != Pass::Outputs {
                output_rows.get_or_insert(start.len() - 1);
            }
            if pass == Pass::Samples {
                integration_tape_end.get_or_insert(tape.len());
            }
            let meta = instances[k].meta;
            let off = &self.offsets[k];
            let count = match pass {
                Pass::Outputs => meta.ny(),
                Pass::States => meta.nx(),
                Pass::Samples => meta.nd(),
            };
            if pass == Pass::Samples && columns == Columns::States {
                start.extend(std::iter::repeat_n(cols.len(), count));
                continue;
            }
            let [by_x, by_u, by_d] = by_row
                .entry((std::ptr::from_ref(meta), pass))
                .or_insert_with(|| ByRow::blocks(meta, pass, off.jac));
            // The cached entries count from the first instance's local block.
            let shift = off.jac as i64 - by_x.jac as i64;
            let local = |e: u32| (e as i64 + shift) as u32;
            for local_row in 0..count {
                if pass == Pass::Outputs && needed.as_ref().is_some_and(|n| !n[off.y + local_row]) {
                    row_of_output[off.y + local_row] = start.len() - 1;
                    start.push(cols.len());
                    continue;
                }
                contributions.clear();
                for &(j, e) in by_x.row(local_row) {
                    contributions.push(((off.x + j as usize) as u32, local(e), DIRECT));
                }
                for &(j, e) in by_d.row(local_row) {
                    let column = self.first_sample_column + off.d + j as usize;
                    if column < width {
                        contributions.push((column as u32, local(e), DIRECT));
                    }
                }
                for &(j, e) in by_u.row(local_row) {
                    let input = off.u + j as usize;
                    match (self.source[input], self.free_column[input]) {
                        (Some(y), _) => {
                            // Evaluation order guarantees the source row exists when the
                            // input feeds through; later rows come after all outputs.
                            let r = row_of_output[y];
                            if r == usize::MAX {
                                continue;
                            }
                            for (entry, &column) in (start[r]..).zip(&cols[start[r]..start[r + 1]])
                            {
                                contributions.push((column, local(e), entry as u32));
                            }
                        }
                        (None, Some(column)) if column < width => {
                            contributions.push((column as u32, local(e), DIRECT));
                        }
                        (None, _) => {}
                    }
                }
                if pass == Pass::Outputs {
                    // An instance evaluated twice (a loop of instances, not of
                    // ports) gets rows again; its consumers after it read these.
                    row_of_output[off.y + local_row] = start.len() - 1;
                }
                // The row's columns in the order first met (the state pattern is
                // sorted by its own counting sort; nothing else needs them sorted).
                row_cols.clear();
                for &(column, _, _) in &contributions {
                    let at = &mut place[column as usize];
                    if *at == NONE {
                        *at = row_cols.len() as u32;
                        row_cols.push(column);
                    }
                }
                let base = cols.len() as u32;
                cols.extend(&row_cols);
                start.push(cols.len());
                tape.extend(contributions.iter().map(|&(column, local, src)| ChainOp {
                    dst: base + place[column as usize],
                    local,
                    src,
                }));
                for &column in &row_cols {
                    place[column as usize] = NONE;
                }
            }
        }
        let integration_tape_end = integration_tape_end.unwrap_or(tape.len());
        // One more entry, holding 1: what direct steps read once the tape runs.
        self.values = vec![0.0; cols.len() + 1];
        self.values[cols.len()] = 1.0;
        // Integration needs only the state columns of the output and state rows.
        // (With the state columns alone, that is the whole tape, and the full one
        // waits for `full_tape`.)
        let integration_tape = match columns {
            Columns::States => tape,
            Columns::All => {
                let part = tape[..integration_tape_end]
                    .iter()
                    .copied()
                    .filter(|op| (cols[op.dst as usize] as usize) < self.nx)
                    .collect();
                self.tape = tape;
                direct_reads(&mut self.tape, cols.len());
                part
            }
        };
        self.tape_columns = columns;
        self.output_rows = output_rows.unwrap_or(start.len() - 1);
        self.rows = SparseRows { start, cols };
        self.row_of_output = row_of_output;
        self.build_state_pattern(integration_tape);
    }

    /// The outputs some state derivative reads through the connections, directly or
    /// through other outputs: the only output rows integration needs.
    fn outputs_states_read(
        &self,
        by_row: &mut std::collections::HashMap<(*const ComponentMeta, Pass), [ByRow; 3]>,
    ) -> Vec<bool> {
        let mut needed = vec![false; self.ny];
        let mut reached = Vec::new();
        let source = &self.source;
        let reach = |input: usize, needed: &mut [bool], reached: &mut Vec<usize>| {
            if let Some(y) = source[input] {
                if !std::mem::replace(&mut needed[y], true) {
                    reached.push(y);
                }
            }
        };
        for (meta, off) in self.instances.iter().map(|i| i.meta).zip(&self.offsets) {
            for &(_, j) in meta.dfdu {
                reach(off.u + j as usize, &mut needed, &mut reached);
            }
        }
        let owner_of_output = owners(&self.instances, |m| m.ny());
        while let Some(y) = reached.pop() {
            let k = owner_of_output[y];
            let (meta, off) = (self.instances[k].meta, &self.offsets[k]);
            let [_, by_u, _] = by_row
                .entry((std::ptr::from_ref(meta), Pass::Outputs))
                .or_insert_with(|| ByRow::blocks(meta, Pass::Outputs, off.jac));
            for &(j, _) in by_u.row(y - off.y) {
                reach(off.u + j as usize, &mut needed, &mut reached);
            }
        }
        needed
    }

    /// The tape over every column, built now if the model's holds the state columns
    /// alone (linear analysis and trim read the free-input and sample columns and the
    /// sample rows). The integrators' pattern and values do not change.
    pub(super) fn full_tape(&mut self) {
        if self.tape_columns == Columns::States {
            self.build_tape(Columns::All);
        }
    }

    /// The pattern of df/dx by column, from the state rows (by column, then row: a
    /// counting sort, for the rows come in order).
    pub(super) fn build_state_pattern(&mut self, integration_tape: Vec<ChainOp>) {
        let (rows, nx, first_state_row) = (&self.rows, self.nx, self.output_rows);
        let state_entries = || {
            (0..nx).flat_map(move |i| {
                rows.row(first_state_row + i)
                    .map(move |e| (rows.cols[e] as usize, i, e))
                    .filter(move |&(column, _, _)| column < nx)
            })
        };
        let (col_ptr, by_column) = group_by(self.nx, state_entries().map(|(c, i, e)| (c, (i, e))));
        let (row_idx, entry) = by_column.into_iter().unzip();
        self.state_pattern = crate::ode::SparsityPattern {
            n: self.nx,
            col_ptr,
            row_idx,
        };
        self.assembly = self.assembly_of(entry, integration_tape);
    }

    /// Which pattern entries are plain copies, and the tape the others need.
    /// `integration_tape`: the steps into the state columns of the output and state
    /// rows, cut here to those the chained entries need.
    fn assembly_of(&self, entry: Vec<usize>, mut integration_tape: Vec<ChainOp>) -> Assembly {
        let mut ops_into = vec![0u32; self.values.len()];
        const CHAINED: u32 = u32::MAX;
        let mut only_op = vec![CHAINED; self.values.len()];
        for op in &integration_tape {
            ops_into[op.dst as usize] += 1;
            if op.src == DIRECT {
                only_op[op.dst as usize] = op.local;
            }
        }
        let mut copies: Vec<Run> = Vec::new();
        let mut chained = Vec::new();
        // Needed: the chained entries, then (backwards, sources come first) every
        // output entry a needed step reads.
        let mut needed = vec![false; self.values.len()];
        for (out, &e) in entry.iter().enumerate() {
            let local = only_op[e] as usize;
            if ops_into[e] != 1 || only_op[e] == CHAINED {
                chained.push((out, e));
                needed[e] = true;
            } else if let Some(run) = copies
                .last_mut()
                .filter(|run| run.out + run.len == out && run.local + run.len == local)
            {
                run.len += 1;
            } else {
                copies.push(Run { out, local, len: 1 });
            }
        }
        for op in integration_tape.iter().rev() {
            if needed[op.dst as usize] && op.src != DIRECT {
                needed[op.src as usize] = true;
            }
        }
        integration_tape.retain(|op| needed[op.dst as usize]);
        let mut tape = integration_tape;
        direct_reads(&mut tape, self.values.len() - 1);
        let mut is_written = vec![false; self.values.len()];
        for op in &tape {
            is_written[op.dst as usize] = true;
        }
        let written: Vec<u32> = (0..self.values.len() as u32)
            .filter(|&e| is_written[e as usize])
            .collect();
        let mut slots: Vec<Slot> = (0..self.instances.len())
            .map(|k| {
                let (meta, o) = (self.instances[k].meta, &self.offsets[k]);
                Slot {
                    x: o.x..o.x + meta.nx(),
                    s: o.s..o.s + meta.ns() + meta.nd(),
                    u: o.u..o.u + meta.nu(),
                    jac: o.jac,
                    starts: block_starts(meta),
                    in_place: None,
                    states_only: false,
                }
            })
            .collect();
        // A copied entry's local value is read by nothing else: an instance whose
        // df/dx is one whole run writes it straight into the pattern's values.
        let whole_run = |slot: &Slot, run: &Run| {
            run.local == slot.jac && run.len == slot.starts[1] && run.len > 0
        };
        copies.retain(|run| {
            // Slots are in the order of their local blocks.
            let first = slots.partition_point(|slot| slot.jac < run.local);
            let found = slots[first..]
                .iter_mut()
                .take_while(|slot| slot.jac == run.local)
                .find(|slot| whole_run(slot, run));
            match found {
                Some(slot) => {
                    slot.in_place = Some(run.out);
                    false
                }
                None => true,
            }
        });
        let mut local_read = vec![false; self.local_jac.len()];
        for op in &tape {
            local_read[op.local as usize] = true;
        }
        for run in &copies {
            local_read[run.local..run.local + run.len].fill(true);
        }
        for slot in &mut slots {
            let others = slot.jac + slot.starts[1]..slot.jac + slot.starts[4];
            slot.states_only = !local_read[others].contains(&true);
        }
        let pairs_with_next = self.pairs_with_next(&slots);
        Assembly {
            copies,
            chained,
            tape,
            written,
            needs_outputs: self.source.iter().any(Option::is_some),
            slots,
            pairs_with_next,
        }
    }

    /// Whether neighbouring instances of one component type are differentiated two at
    /// a time, in SIMD lanes ([`crate::Component::jacobian_pair`]; on by default). The
    /// Jacobian is the same bit for bit either way: off is for measuring what the
    /// pairs save.
    pub fn set_paired_jacobians(&mut self, on: bool) {
        self.assembly.pairs_with_next = if on {
            self.pairs_with_next(&self.assembly.slots)
        } else {
            vec![false; self.assembly.slots.len()]
        };
    }

    fn pairs_with_next(&self, slots: &[Slot]) -> Vec<bool> {
        (0..slots.len())
            .map(|k| k + 1 < slots.len() && self.pairable(slots, k))
            .collect()
    }

    /// Whether instances `k` and `k + 1` can be differentiated as a pair: routes
    /// through the same fields (so one type), of a type with a pair Jacobian, and
    /// blocks (local and in place) in order one after the other.
    fn pairable(&self, slots: &[Slot], k: usize) -> bool {
        let (a, b) = (&self.instances[k], &self.instances[k + 1]);
        let same_fields = a.route.len() == b.route.len()
            && a.route
                .iter()
                .zip(&b.route)
                .all(|(p, q)| p.field == q.field);
        let (sa, sb) = (&slots[k], &slots[k + 1]);
        let in_order = match (sa.in_place, sb.in_place) {
            (None, None) => true,
            (Some(pa), Some(pb)) => pa + sa.starts[1] <= pb,
            _ => false,
        };
        a.meta.pairs && same_fields && in_order && sa.jac + sa.starts[9] <= sb.jac
    }

    /// Every instance's local Jacobian blocks at `(t, x)` (the inputs as they stand),
    /// the sample blocks too with `samples`. Given `in_place`, an instance whose df/dx
    /// is one run of the state pattern writes it there instead of in `local_jac`.
    fn local_jacobians(
        &mut self,
        t: f64,
        x: &[f64],
        mut in_place: Option<&mut [f64]>,
        samples: bool,
    ) {
        // Integration (given `in_place`) needs no block but df/dx of some instances.
        let integrating = in_place.is_some();
        let mut k = 0;
        while k < self.assembly.slots.len() {
            if integrating && self.assembly.slots[k].states_only {
                let pair =
                    self.assembly.pairs_with_next[k] && self.assembly.slots[k + 1].states_only;
                if self.state_jacobian(k, pair, t, x, in_place.as_deref_mut()) {
                    k += 1 + usize::from(pair);
                    continue;
                }
            }
            let slots = &self.assembly.slots;
            let (a, instance) = (&slots[k], &self.instances[k]);
            let paired = self.assembly.pairs_with_next[k] && {
                let b = &slots[k + 1];
                let (first, second) = self.local_jac.split_at_mut(b.jac);
                let outs = match (in_place.as_deref_mut(), a.in_place, b.in_place) {
                    (Some(out), Some(pa), Some(pb)) => {
                        let (first, second) = out.split_at_mut(pb);
                        [Some(&mut first[pa..]), Some(second)]
                    }
                    _ => [None, None],
                };
                let [out_a, out_b] = outs;
                let (xa, sa, ua) = a.views(x, &self.s, &self.u);
                let (xb, sb, ub) = b.views(x, &self.s, &self.u);
                self.components.jacobian_pair(
                    &self.components,
                    [&instance.route, &self.instances[k + 1].route],
                    t,
                    [xa, xb],
                    [sa, sb],
                    [ua, ub],
                    [
                        continuous_blocks(&mut first[a.jac..], &a.starts, out_a),
                        continuous_blocks(second, &b.starts, out_b),
                    ],
                )
            };
            if !paired {
                let out = match (a.in_place, in_place.as_deref_mut()) {
                    (Some(start), Some(out)) => Some(&mut out[start..]),
                    _ => None,
                };
                let blocks = continuous_blocks(&mut self.local_jac[a.jac..], &a.starts, out);
                let (xk, s, u) = a.views(x, &self.s, &self.u);
                self.components
                    .jacobian(&instance.route, t, xk, s, u, blocks);
            }
            let count = if paired { 2 } else { 1 };
            if samples {
                for (slot, instance) in slots[k..k + count].iter().zip(&self.instances[k..]) {
                    if instance.meta.nd() == 0 {
                        continue;
                    }
                    let local = &mut self.local_jac[slot.jac..slot.jac + slot.starts[9]];
                    let [_, _, _, _, fd, yd, gx, gd, gu] = split_blocks(local, &slot.starts);
                    let blocks = SampleJacobianBlocks {
                        dfdd: fd,
                        dydd: yd,
                        dgdx: gx,
                        dgdd: gd,
                        dgdu: gu,
                    };
                    let (xk, s, u) = slot.views(x, &self.s, &self.u);
                    self.components
                        .sample_jacobian(&instance.route, t, xk, s, u, blocks);
                }
            }
            k += count;
        }
    }

    /// df/dx alone of instance `k`, and of `k + 1` with it (`pair`: the two pair and
    /// need df/dx alone too), each in place or in its local blocks; `false`, having
    /// written nothing, when the component does not provide it.
    fn state_jacobian(
        &mut self,
        k: usize,
        pair: bool,
        t: f64,
        x: &[f64],
        in_place: Option<&mut [f64]>,
    ) -> bool {
        let slots = &self.assembly.slots;
        let a = &slots[k];
        if pair {
            let b = &slots[k + 1];
            let (first, second) = self.local_jac.split_at_mut(b.jac);
            let [out_a, out_b] = match (in_place, a.in_place, b.in_place) {
                (Some(out), Some(pa), Some(pb)) => {
                    let (first, second) = out.split_at_mut(pb);
                    [Some(&mut first[pa..]), Some(second)]
                }
                _ => [None, None],
            };
            let (xa, sa, ua) = a.views(x, &self.s, &self.u);
            let (xb, sb, ub) = b.views(x, &self.s, &self.u);
            return self.components.state_jacobian_pair(
                &self.components,
                [&self.instances[k].route, &self.instances[k + 1].route],
                t,
                [xa, xb],
                [sa, sb],
                [ua, ub],
                [
                    dfdx_of(a, &mut first[a.jac..], out_a),
                    dfdx_of(b, second, out_b),
                ],
            );
        }
        let out = match (a.in_place, in_place) {
            (Some(start), Some(out)) => Some(&mut out[start..]),
            _ => None,
        };
        let (xk, s, u) = a.views(x, &self.s, &self.u);
        let dfdx = dfdx_of(a, &mut self.local_jac[a.jac..], out);
        self.components
            .state_jacobian(&self.instances[k].route, t, xk, s, u, dfdx)
    }

    /// The integrator's df/dx values at `(t, x)`, in the order of the state pattern.
    pub(super) fn assemble_state_jacobian(&mut self, t: f64, x: &[f64], out: &mut [f64]) {
        if self.assembly.needs_outputs {
            self.evaluate_outputs(t, x);
        }
        self.local_jacobians(t, x, Some(&mut *out), false);
        let assembly = &self.assembly;
        for &e in &assembly.written {
            self.values[e as usize] = 0.0;
        }
        chain(&assembly.tape, &self.local_jac, &mut self.values);
        for run in &assembly.copies {
            out[run.out..run.out + run.len]
                .copy_from_slice(&self.local_jac[run.local..run.local + run.len]);
        }
        for &(position, e) in &assembly.chained {
            out[position] = self.values[e];
        }
    }

    /// The flattened Jacobian at `(t, x)`: every row (outputs, states, sample
    /// updates) over every column (states, free inputs, sample states).
    pub(super) fn evaluate_jacobian(&mut self, t: f64, x: &[f64]) {
        self.full_tape();
        self.evaluate_outputs(t, x);
        self.local_jacobians(t, x, None, true);
        let one = self.values.len() - 1;
        self.values[..one].fill(0.0);
        chain(&self.tape, &self.local_jac, &mut self.values);
    }

    pub(super) fn state_row(&self, i: usize) -> usize {
        self.output_rows + i
    }

    /// The tape's row of sample update `j`.
    pub(super) fn sample_row(&self, j: usize) -> usize {
        self.output_rows + self.nx + j
    }

    /// Entries `(rows, columns)` of the last full Jacobian evaluation, dense.
    pub(super) fn dense(&self, rows: &[usize], columns: &[usize]) -> nalgebra::DMatrix<f64> {
        let mut m = nalgebra::DMatrix::zeros(rows.len(), columns.len());
        let width = self.first_sample_column + self.nd;
        let mut position = vec![None; width];
        for (j, &c) in columns.iter().enumerate() {
            position[c] = Some(j);
        }
        for (r, &row) in rows.iter().enumerate() {
            for e in self.rows.row(row) {
                if let Some(j) = position[self.rows.cols[e] as usize] {
                    m[(r, j)] = self.values[e];
                }
            }
        }
        m
    }
}
