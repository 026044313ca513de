//! `I - c*J` for a Jacobian whose pattern falls apart into independent blocks (a fleet
//! of airframes that do not see each other): each block is eliminated in its own order
//! with diagonal pivots, following a list of multiply-adds worked out once for its
//! pattern and shared by all blocks of that pattern, in storage allocated once. A
//! pivot too small for its column (threshold partial pivoting) sends that block, for
//! that factorisation, to a dense LU with row interchanges.

use super::team::Team;
use crate::ode::SparsityPattern;

/// Largest block: past it the dense fallback's O(m^3) and the elimination lists lose to
/// a general sparse LU with a fill-reducing order.
pub const MAX_BLOCK: usize = 64;

/// The blocks of a pattern: `states[offset[b]..offset[b + 1]]` are the states of block
/// `b`, increasing; no entry of the pattern links two blocks.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) struct Partition {
    pub(super) states: Vec<usize>,
    pub(super) offset: Vec<usize>,
}

impl Partition {
    /// The connected components of the pattern's graph (an entry `(i, j)` joins states
    /// `i` and `j`), in the order of their first state; `None` if the pattern is
    /// malformed.
    pub(super) fn of(pattern: &SparsityPattern) -> Option<Partition> {
        let n = pattern.n;
        if pattern.col_ptr.len() != n + 1 || pattern.col_ptr.last() != Some(&pattern.row_idx.len())
        {
            return None;
        }
        let mut parent: Vec<usize> = (0..n).collect();
        fn root(parent: &mut [usize], mut i: usize) -> usize {
            while parent[i] != i {
                parent[i] = parent[parent[i]];
                i = parent[i];
            }
            i
        }
        for j in 0..n {
            for &i in &pattern.row_idx[pattern.col_ptr[j]..pattern.col_ptr[j + 1]] {
                if i >= n {
                    return None;
                }
                let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                // The smaller index becomes the root, so a block is named by its first state.
                parent[a.max(b)] = a.min(b);
            }
        }
        let mut block_of_root = vec![usize::MAX; n];
        let mut members: Vec<Vec<usize>> = Vec::new();
        for i in 0..n {
            let r = root(&mut parent, i);
            if block_of_root[r] == usize::MAX {
                block_of_root[r] = members.len();
                members.push(Vec::new());
            }
            members[block_of_root[r]].push(i);
        }
        let mut offset = vec![0];
        let mut states = Vec::with_capacity(n);
        for block in members {
            states.extend(block);
            offset.push(states.len());
        }
        Some(Partition { states, offset })
    }

    pub(super) fn len(&self) -> usize {
        self.offset.len() - 1
    }

    /// The states of block `b`.
    pub(super) fn block(&self, b: usize) -> &[usize] {
        &self.states[self.offset[b]..self.offset[b + 1]]
    }

    pub(super) fn largest(&self) -> usize {
        self.offset
            .windows(2)
            .map(|w| w[1] - w[0])
            .max()
            .unwrap_or(0)
    }
}

/// Elimination of one block's pattern with diagonal pivots in an order that keeps the
/// fill small ([`markowitz_order`]), worked out once and shared by every block of the
/// same pattern (all the copies of a fleet): where the fill goes, and the list of
/// multiply-adds a factorisation performs. The factors live in a compact array, `nnz`
/// values a block, in column-major order of the filled pattern; rows and columns are
/// numbered by elimination step.
struct Symbolic {
    m: usize,
    nnz: usize,
    /// The elimination step of each of the block's states (local index).
    position: Vec<usize>,
    /// Place of `(k, k)`.
    diagonal: Vec<u32>,
    /// `L` below the diagonal by column: `(row, place)`, column `k` from `lower_start[k]`.
    lower: Vec<(u32, u32)>,
    lower_start: Vec<usize>,
    /// `U` right of the diagonal by row: `(column, place)`, row `k` from `upper_start[k]`.
    upper: Vec<(u32, u32)>,
    upper_start: Vec<usize>,
    /// Step `k`'s updates `a[target] -= a[l] * a[u]`, from `update_start[k]`.
    updates: Vec<[u32; 3]>,
    update_start: Vec<usize>,
}

impl Symbolic {
    /// From the block's structural non-zeros `(row, column)`, local, the diagonal included.
    fn new(m: usize, entries: &[(usize, usize)]) -> Symbolic {
        let mut position = vec![0; m];
        for (step, k) in markowitz_order(m, entries).into_iter().enumerate() {
            position[k] = step;
        }
        let mut filled = vec![false; m * m];
        for &(i, j) in entries {
            filled[position[j] * m + position[i]] = true;
        }
        for k in 0..m {
            filled[k * m + k] = true;
        }
        for k in 0..m {
            for i in k + 1..m {
                if filled[k * m + i] {
                    for j in k + 1..m {
                        if filled[j * m + k] {
                            filled[j * m + i] = true;
                        }
                    }
                }
            }
        }
        let mut place = vec![u32::MAX; m * m];
        let mut nnz = 0;
        for (p, &f) in place.iter_mut().zip(&filled) {
            if f {
                *p = nnz;
                nnz += 1;
            }
        }
        let at = |i: usize, j: usize| place[j * m + i];
        let mut symbolic = Symbolic {
            m,
            nnz: nnz as usize,
            position,
            diagonal: (0..m).map(|k| at(k, k)).collect(),
            lower: Vec::new(),
            lower_start: Vec::with_capacity(m + 1),
            upper: Vec::new(),
            upper_start: Vec::with_capacity(m + 1),
            updates: Vec::new(),
            update_start: Vec::with_capacity(m + 1),
        };
        for k in 0..m {
            symbolic.lower_start.push(symbolic.lower.len());
            symbolic.upper_start.push(symbolic.upper.len());
            symbolic.update_start.push(symbolic.updates.len());
            let rows: Vec<usize> = (k + 1..m).filter(|&i| filled[k * m + i]).collect();
            let columns: Vec<usize> = (k + 1..m).filter(|&j| filled[j * m + k]).collect();
            symbolic
                .lower
                .extend(rows.iter().map(|&i| (i as u32, at(i, k))));
            symbolic
                .upper
                .extend(columns.iter().map(|&j| (j as u32, at(k, j))));
            for &j in &columns {
                for &i in &rows {
                    symbolic.updates.push([at(i, j), at(i, k), at(k, j)]);
                }
            }
        }
        symbolic.lower_start.push(symbolic.lower.len());
        symbolic.upper_start.push(symbolic.upper.len());
        symbolic.update_start.push(symbolic.updates.len());
        symbolic
    }

    /// Place of `(i, j)` (local indices) of the filled pattern among the block's values.
    fn place(&self, i: usize, j: usize) -> usize {
        let (i, j) = (self.position[i], self.position[j]);
        let found = if i == j {
            Some(self.diagonal[j])
        } else if i > j {
            let column = &self.lower[self.lower_start[j]..self.lower_start[j + 1]];
            column.iter().find(|e| e.0 as usize == i).map(|e| e.1)
        } else {
            let row = &self.upper[self.upper_start[i]..self.upper_start[i + 1]];
            row.iter().find(|e| e.0 as usize == j).map(|e| e.1)
        };
        // Every entry of the pattern is in the filled pattern.
        found.map_or(usize::MAX, |p| p as usize)
    }

    /// Factorises `LANES` blocks of this pattern at once, `a` their compact values lane
    /// by lane, in place with diagonal pivots; each diagonal place ends holding the
    /// reciprocal of its pivot. A lane whose pivot falls below
    /// [`PIVOT_THRESHOLD`] times the largest entry below it (or is zero or NaN) needs row
    /// interchanges: it comes back `false`, its values meaningless.
    fn factor(&self, a: &mut [Lanes]) -> [bool; LANES] {
        let mut good = [true; LANES];
        for k in 0..self.m {
            let pivot = a[self.diagonal[k] as usize];
            let lower = &self.lower[self.lower_start[k]..self.lower_start[k + 1]];
            let mut largest = [0.0f64; LANES];
            for &(_, p) in lower {
                for (l, v) in largest.iter_mut().zip(&a[p as usize]) {
                    *l = l.max(v.abs());
                }
            }
            let mut inverse = [0.0; LANES];
            for lane in 0..LANES {
                // Written to refuse NaN too.
                good[lane] &=
                    pivot[lane].abs() >= PIVOT_THRESHOLD * largest[lane] && pivot[lane] != 0.0;
                inverse[lane] = 1.0 / pivot[lane];
            }
            // Nothing after step k reads the pivot: its place keeps the reciprocal, so
            // that the solves multiply.
            a[self.diagonal[k] as usize] = inverse;
            for &(_, p) in lower {
                for (v, inv) in a[p as usize].iter_mut().zip(&inverse) {
                    *v *= inv;
                }
            }
            for &[target, l, u] in &self.updates[self.update_start[k]..self.update_start[k + 1]] {
                let (l, u) = (a[l as usize], a[u as usize]);
                for ((t, l), u) in a[target as usize].iter_mut().zip(&l).zip(&u) {
                    *t -= l * u;
                }
            }
        }
        good
    }

    /// Solves `LANES` systems at once with the factors of [`Self::factor`], in place;
    /// `x[step]` is the value of the state eliminated at `step`.
    fn solve(&self, a: &[Lanes], x: &mut [Lanes]) {
        for k in 0..self.m {
            let xk = x[k];
            for &(i, p) in &self.lower[self.lower_start[k]..self.lower_start[k + 1]] {
                for ((v, l), xk) in x[i as usize].iter_mut().zip(&a[p as usize]).zip(&xk) {
                    *v -= l * xk;
                }
            }
        }
        for k in (0..self.m).rev() {
            let mut sum = [0.0; LANES];
            for &(j, p) in &self.upper[self.upper_start[k]..self.upper_start[k + 1]] {
                for ((s, u), xj) in sum.iter_mut().zip(&a[p as usize]).zip(&x[j as usize]) {
                    *s += u * xj;
                }
            }
            let reciprocal = a[self.diagonal[k] as usize];
            for ((v, s), r) in x[k].iter_mut().zip(&sum).zip(&reciprocal) {
                *v = (*v - s) * r;
            }
        }
    }
}

/// An elimination order of a block with structural non-zeros `entries` (local
/// `(row, column)`): at each step the state whose remaining row and column would make
/// the fewest multiply-adds (Markowitz's rule, ties to the lowest index), the fill it
/// makes counted for the steps after. A B1 airframe's 19 states: 132 factor entries and
/// 193 multiply-adds, against 176 and 423 in their natural order. Pivots stay on the
/// diagonal; the threshold test guards their size.
fn markowitz_order(m: usize, entries: &[(usize, usize)]) -> Vec<usize> {
    let mut filled = vec![false; m * m];
    for &(i, j) in entries {
        filled[j * m + i] = true;
    }
    let mut remaining: Vec<usize> = (0..m).collect();
    let mut order = Vec::with_capacity(m);
    loop {
        let below = |k: usize, filled: &[bool], remaining: &[usize]| -> (Vec<usize>, Vec<usize>) {
            let others = remaining.iter().copied().filter(|&i| i != k);
            let rows = others.clone().filter(|&i| filled[k * m + i]).collect();
            let columns = others.filter(|&j| filled[j * m + k]).collect();
            (rows, columns)
        };
        let cheapest = remaining.iter().enumerate().min_by_key(|&(_, &k)| {
            let (rows, columns) = below(k, &filled, &remaining);
            rows.len() * columns.len()
        });
        let Some((at, &k)) = cheapest else {
            return order;
        };
        let (rows, columns) = below(k, &filled, &remaining);
        for &j in &columns {
            for &i in &rows {
                filled[j * m + i] = true;
            }
        }
        remaining.remove(at);
        order.push(k);
    }
}

/// A diagonal pivot is kept if it is at least this fraction of the largest entry below
/// it in its column (threshold partial pivoting, UMFPACK's default); otherwise the
/// block is factorised again with row interchanges.
const PIVOT_THRESHOLD: f64 = 0.1;

/// Blocks of one pattern are factorised and solved this many at a time, one per lane
/// of every operation: a block alone is a chain of dependent operations that leaves
/// the processor waiting; `LANES` independent chains keep it busy (and vectorise).
const LANES: usize = 8;
type Lanes = [f64; LANES];

/// Up to `LANES` blocks of one pattern; lanes past `blocks.len()` hold the identity.
struct Group {
    symbolic: usize,
    /// Where the group's values start in `Blocks::values`.
    values: usize,
    blocks: Vec<usize>,
    /// The group's part of `Blocks::scatter` and of `Blocks::diagonals`.
    scatter: std::ops::Range<usize>,
    diagonals: std::ops::Range<usize>,
}

/// Dense factors with partial pivoting, column-major `m x m`.
struct Pivoted {
    lu: Vec<f64>,
    pivot: Vec<usize>,
}

/// The Newton matrix as independent blocks.
pub(super) struct Blocks {
    pub(super) pattern: SparsityPattern,
    /// `J` in the pattern's order.
    pub(super) jacobian: Vec<f64>,
    partition: Partition,
    symbolics: Vec<Symbolic>,
    groups: Vec<Group>,
    /// Group after group, each pattern entry of the group's blocks and its place in the
    /// group's values (flattened).
    scatter: Vec<(u32, u32)>,
    /// Group after group, the places of the group's diagonal entries (empty lanes too).
    diagonals: Vec<u32>,
    /// Every group's compact values: `I - c*J`, then its factors.
    values: Vec<Lanes>,
    /// Factors with row interchanges of the blocks whose diagonal pivots would not do,
    /// at the last factorisation.
    pivoted: Vec<Option<Pivoted>>,
    /// A block was exactly singular at the last factorisation.
    singular: bool,
    /// Every group's right-hand side and solution, group after group.
    solutions: Vec<Lanes>,
    dense_scratch: Vec<f64>,
    /// Threads that factorise and solve groups side by side (`None`: this thread).
    pool: Option<Team>,
    /// With a pool, part `i` of each region is the groups `chunks[i]..chunks[i + 1]`.
    chunks: Vec<usize>,
}

impl Blocks {
    /// With `threads > 1`, groups are factorised and solved on that many threads; the
    /// results are bit for bit those of one thread, for no group reads another's.
    pub(super) fn new(pattern: &SparsityPattern, partition: Partition, threads: usize) -> Blocks {
        let n = pattern.n;
        let mut local = vec![0; n];
        for b in 0..partition.len() {
            for (k, &i) in partition.block(b).iter().enumerate() {
                local[i] = k;
            }
        }
        let mut symbolics: Vec<Symbolic> = Vec::new();
        let mut known: std::collections::HashMap<Vec<(usize, usize)>, usize> = Default::default();
        let mut symbolic_of = Vec::with_capacity(partition.len());
        for b in 0..partition.len() {
            let states = partition.block(b);
            let mut entries = Vec::new();
            for &j in states {
                for &i in &pattern.row_idx[pattern.col_ptr[j]..pattern.col_ptr[j + 1]] {
                    entries.push((local[i], local[j]));
                }
            }
            let index = *known.entry(entries).or_insert_with_key(|entries| {
                symbolics.push(Symbolic::new(states.len(), entries));
                symbolics.len() - 1
            });
            symbolic_of.push(index);
        }
        // Groups of blocks of one pattern, LANES at most, the blocks of each pattern
        // in order. Not only consecutive ones: a fleet whose copies each hold states
        // of their own (a gust's frozen switch state, a 1 x 1 block) alternates
        // patterns, and groups of one block fill one lane of eight (B1 with its data
        // fixed: 2.3-3.7 s against 0.85-1.08 s).
        let mut order: Vec<usize> = (0..partition.len()).collect();
        order.sort_by_key(|&b| symbolic_of[b]);
        let mut groups: Vec<Group> = Vec::new();
        let mut size = 0;
        for b in order {
            let symbolic = symbolic_of[b];
            match groups.last_mut() {
                Some(g) if g.symbolic == symbolic && g.blocks.len() < LANES => g.blocks.push(b),
                _ => {
                    groups.push(Group {
                        symbolic,
                        values: size,
                        blocks: vec![b],
                        scatter: 0..0,
                        diagonals: 0..0,
                    });
                    size += symbolics[symbolic].nnz;
                }
            }
        }
        let (mut scatter, mut diagonals) = (Vec::new(), Vec::with_capacity(n));
        for group in &mut groups {
            let symbolic = &symbolics[group.symbolic];
            let (scatter_start, diagonals_start) = (scatter.len(), diagonals.len());
            let flat = |place: usize, lane: usize| (place * LANES + lane) as u32;
            for lane in 0..LANES {
                let Some(&b) = group.blocks.get(lane) else {
                    // An empty lane: the identity, so that it factorises and solves.
                    diagonals.extend((0..symbolic.m).map(|k| flat(symbolic.place(k, k), lane)));
                    continue;
                };
                for &j in partition.block(b) {
                    for e in pattern.col_ptr[j]..pattern.col_ptr[j + 1] {
                        let place = symbolic.place(local[pattern.row_idx[e]], local[j]);
                        scatter.push((e as u32, flat(place, lane)));
                    }
                    diagonals.push(flat(symbolic.place(local[j], local[j]), lane));
                }
            }
            group.scatter = scatter_start..scatter.len();
            group.diagonals = diagonals_start..diagonals.len();
        }
        let pool = (threads > 1).then(|| Team::new(threads));
        // Runs of groups of about equal work, one for each thread.
        let work = |g: &Group| symbolics[g.symbolic].updates.len() + symbolics[g.symbolic].nnz;
        let total: usize = groups.iter().map(work).sum();
        let parts = pool.as_ref().map_or(1, Team::members);
        let mut chunks = vec![0];
        let mut done = 0;
        for (g, group) in groups.iter().enumerate() {
            done += work(group);
            if done * parts >= total * chunks.len() && chunks.len() < parts {
                chunks.push(g + 1);
            }
        }
        chunks.resize(parts + 1, groups.len());
        Blocks {
            pattern: pattern.clone(),
            jacobian: vec![0.0; pattern.row_idx.len()],
            scatter,
            diagonals,
            values: vec![[0.0; LANES]; size],
            pivoted: (0..partition.len()).map(|_| None).collect(),
            singular: false,
            solutions: vec![[0.0; LANES]; groups.iter().map(|g| symbolics[g.symbolic].m).sum()],
            dense_scratch: vec![0.0; partition.largest()],
            pool,
            chunks,
            partition,
            symbolics,
            groups,
        }
    }

    /// Factorise every block of `I - c*J`.
    pub(super) fn factor(&mut self, c: f64) {
        self.singular = false;
        self.pivoted.iter_mut().for_each(|p| *p = None);
        // Each group's values, and the lanes whose diagonal pivots would not do.
        let mut rest = self.values.as_mut_slice();
        let mut work = Vec::with_capacity(self.groups.len());
        for group in &self.groups {
            let (values, after) = rest.split_at_mut(self.symbolics[group.symbolic].nnz);
            work.push((group, values, [true; LANES]));
            rest = after;
        }
        let (symbolics, jacobian) = (&self.symbolics, &self.jacobian);
        let (scatter, diagonals) = (&self.scatter, &self.diagonals);
        // A group's `I - c*J` is written and factorised while it is in the cache.
        let factor = |(group, values, good): &mut (&Group, &mut [Lanes], [bool; LANES])| {
            values.fill([0.0; LANES]);
            let flat = values.as_flattened_mut();
            for &(e, place) in &scatter[group.scatter.clone()] {
                flat[place as usize] = -c * jacobian[e as usize];
            }
            for &place in &diagonals[group.diagonals.clone()] {
                flat[place as usize] += 1.0;
            }
            *good = symbolics[group.symbolic].factor(values);
        };
        for_each_in_chunks(self.pool.as_ref(), &self.chunks, &mut work, factor);
        let failed: Vec<usize> = work
            .iter()
            .flat_map(|(group, _, good)| group.blocks.iter().zip(good).filter(|g| !*g.1))
            .map(|(&b, _)| b)
            .collect();
        for b in failed {
            match self.factor_pivoted(b, c) {
                Some(p) => self.pivoted[b] = Some(p),
                None => self.singular = true,
            }
        }
    }

    /// Block `b` of `I - c*J` factorised densely with row interchanges; `None` if it is
    /// singular.
    fn factor_pivoted(&self, b: usize, c: f64) -> Option<Pivoted> {
        let states = self.partition.block(b);
        let m = states.len();
        let mut lu = vec![0.0; m * m];
        for (k, &j) in states.iter().enumerate() {
            lu[k * m + k] = 1.0;
            for e in self.pattern.col_ptr[j]..self.pattern.col_ptr[j + 1] {
                let row = states.binary_search(&self.pattern.row_idx[e]).ok()?;
                lu[k * m + row] -= c * self.jacobian[e];
            }
        }
        let mut pivot = vec![0; m];
        factor_dense(&mut lu, m, &mut pivot).then_some(Pivoted { lu, pivot })
    }

    /// Overwrite `rhs` with `(I - c*J)^-1 rhs`; NaN if a block was singular.
    pub(super) fn solve(&mut self, rhs: &mut [f64]) {
        if self.singular {
            rhs.fill(f64::NAN);
            return;
        }
        let (symbolics, partition, values) = (&self.symbolics, &self.partition, &self.values);
        let pivoted = &self.pivoted;
        let mut rest = self.solutions.as_mut_slice();
        let mut work = Vec::with_capacity(self.groups.len());
        for group in &self.groups {
            let (x, after) = rest.split_at_mut(symbolics[group.symbolic].m);
            work.push((group, x));
            rest = after;
        }
        // A group's right-hand sides in, its solutions out: lanes of blocks that need
        // row interchanges are left for the dense solve after.
        let gather_and_solve = |group: &Group, x: &mut [Lanes], source: &[f64]| {
            x.fill([0.0; LANES]);
            let symbolic = &symbolics[group.symbolic];
            for (lane, &b) in group.blocks.iter().enumerate() {
                for (&step, &i) in symbolic.position.iter().zip(partition.block(b)) {
                    x[step][lane] = source[i];
                }
            }
            symbolic.solve(&values[group.values..][..symbolic.nnz], x);
        };
        let scatter = |group: &Group, x: &[Lanes], rhs: &mut [f64]| {
            let position = &symbolics[group.symbolic].position;
            for (lane, &b) in group.blocks.iter().enumerate() {
                if pivoted[b].is_none() {
                    for (&step, &i) in position.iter().zip(partition.block(b)) {
                        rhs[i] = x[step][lane];
                    }
                }
            }
        };
        match &self.pool {
            Some(pool) => {
                let source: &[f64] = rhs;
                let solve =
                    |(group, x): &mut (&Group, &mut [Lanes])| gather_and_solve(group, x, source);
                for_each_in_chunks(Some(pool), &self.chunks, &mut work, solve);
                for (group, x) in &work {
                    scatter(group, x, rhs);
                }
            }
            // One thread: each group's solution goes back while it is in the cache.
            None => {
                for (group, x) in &mut work {
                    gather_and_solve(group, x, rhs);
                    scatter(group, x, rhs);
                }
            }
        }
        for (b, p) in pivoted.iter().enumerate() {
            let Some(p) = p else { continue };
            let states = partition.block(b);
            let y = &mut self.dense_scratch[..states.len()];
            for (y, &i) in y.iter_mut().zip(states) {
                *y = rhs[i];
            }
            solve_dense(&p.lu, states.len(), &p.pivot, y);
            for (&y, &i) in y.iter().zip(states) {
                rhs[i] = y;
            }
        }
    }
}

/// Runs `task` on every item of `work`: here, or on the threads of `pool`, part `i`
/// being the items `chunks[i]..chunks[i + 1]`; the same thread takes the same part
/// while the team keeps pace, and finds the groups it factorised in its cache when it
/// solves them.
fn for_each_in_chunks<W: Send>(
    pool: Option<&Team>,
    chunks: &[usize],
    work: &mut [W],
    task: impl Fn(&mut W) + Sync,
) {
    let Some(pool) = pool else {
        work.iter_mut().for_each(task);
        return;
    };
    let mut rest = work;
    let mut parts = Vec::with_capacity(chunks.len());
    for run in chunks.windows(2) {
        let (part, after) = std::mem::take(&mut rest).split_at_mut(run[1] - run[0]);
        parts.push(std::sync::Mutex::new(part));
        rest = after;
    }
    pool.run(&|index| {
        if let Some(part) = parts.get(index) {
            let mut part = part
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            part.iter_mut().for_each(&task);
        }
    });
}

/// LU with partial pivoting of the column-major `m x m` matrix `a`, in place; `false` if
/// a pivot is exactly zero. Right-looking, one column at a time, so the inner loop runs
/// down a contiguous column.
fn factor_dense(a: &mut [f64], m: usize, pivot: &mut [usize]) -> bool {
    for k in 0..m {
        let column = &a[k * m..(k + 1) * m];
        let p = (k..m)
            .max_by(|&x, &y| column[x].abs().total_cmp(&column[y].abs()))
            .unwrap_or(k);
        pivot[k] = p;
        if a[k * m + p] == 0.0 {
            return false;
        }
        if p != k {
            for j in 0..m {
                a.swap(j * m + k, j * m + p);
            }
        }
        let inverse = 1.0 / a[k * m + k];
        for v in &mut a[k * m + k + 1..(k + 1) * m] {
            *v *= inverse;
        }
        let (left, right) = a.split_at_mut((k + 1) * m);
        let multipliers = &left[k * m + k + 1..];
        for column in right.chunks_exact_mut(m) {
            let factor = column[k];
            if factor != 0.0 {
                for (v, &l) in column[k + 1..].iter_mut().zip(multipliers) {
                    *v -= l * factor;
                }
            }
        }
    }
    true
}

/// Solves `A x = b` in place with the factors of [`factor_dense`].
fn solve_dense(lu: &[f64], m: usize, pivot: &[usize], x: &mut [f64]) {
    for (k, &p) in pivot.iter().enumerate().take(m) {
        x.swap(k, p);
    }
    for k in 0..m {
        let xk = x[k];
        if xk != 0.0 {
            for (v, &l) in x[k + 1..].iter_mut().zip(&lu[k * m + k + 1..(k + 1) * m]) {
                *v -= l * xk;
            }
        }
    }
    for k in (0..m).rev() {
        x[k] /= lu[k * m + k];
        let xk = x[k];
        if xk != 0.0 {
            for (v, &u) in x[..k].iter_mut().zip(&lu[k * m..k * m + k]) {
                *v -= u * xk;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two blocks, {0, 2} and {1}, and a singleton {3} with no entries at all.
    fn pattern() -> SparsityPattern {
        SparsityPattern {
            n: 4,
            col_ptr: vec![0, 2, 3, 5, 5],
            row_idx: vec![0, 2, 1, 0, 2],
        }
    }

    #[test]
    fn partition_finds_independent_blocks() {
        let partition = Partition::of(&pattern()).unwrap();
        assert_eq!(partition.states, vec![0, 2, 1, 3]);
        assert_eq!(partition.offset, vec![0, 2, 3, 4]);
        assert_eq!(partition.largest(), 2);
    }

    #[test]
    fn block_solve_matches_the_closed_form() {
        // J = [[1, ., 2, .], [., 3, ., .], [4, ., 5, .], [., ., ., .]], c = 0.5:
        // I - cJ = [[0.5, 0, -1, 0], [0, -0.5, 0, 0], [-2, 0, -1.5, 0], [0, 0, 0, 1]].
        let p = pattern();
        let mut blocks = Blocks::new(&p, Partition::of(&p).unwrap(), 1);
        blocks.jacobian.copy_from_slice(&[1.0, 4.0, 3.0, 2.0, 5.0]);
        blocks.factor(0.5);
        let mut x = [1.0, 2.0, 3.0, 4.0];
        blocks.solve(&mut x);
        // Block {0, 2}: [[0.5, -1], [-2, -1.5]] y = (1, 3), det = -2.75, by Cramer's rule.
        let det = 0.5 * -1.5 - 2.0;
        let y0 = (-1.5 + 3.0) / det;
        let y2 = (0.5 * 3.0 - (-2.0 * 1.0)) / det;
        let expected = [y0, 2.0 / -0.5, y2, 4.0];
        for (x, e) in x.iter().zip(expected) {
            assert!((x - e).abs() < 1e-15, "{x} vs {e}");
        }
    }

    #[test]
    fn blocks_of_one_pattern_share_groups_when_others_come_between() {
        // Three copies of a 2 x 2 block, each followed by a state of its own (a 1 x 1
        // block, no entries): two groups, one per pattern, not six of one block each.
        // J = [[1, 2], [3, 4]] in each copy, c = 0.5: each copy solves
        // [[0.5, -1], [-1.5, -1]] y = b (Cramer's rule), and each lone state is itself.
        let (mut col_ptr, mut row_idx) = (vec![0], Vec::new());
        for copy in 0..3 {
            for _ in 0..2 {
                row_idx.extend([3 * copy, 3 * copy + 1]);
                col_ptr.push(row_idx.len());
            }
            col_ptr.push(row_idx.len());
        }
        let p = SparsityPattern {
            n: 9,
            col_ptr,
            row_idx,
        };
        let mut blocks = Blocks::new(&p, Partition::of(&p).unwrap(), 1);
        assert_eq!(blocks.groups.len(), 2);
        let values: Vec<f64> = (0..3).flat_map(|_| [1.0, 3.0, 2.0, 4.0]).collect();
        blocks.jacobian.copy_from_slice(&values);
        blocks.factor(0.5);
        let b: Vec<f64> = (1..=9).map(f64::from).collect();
        let mut x = b.clone();
        blocks.solve(&mut x);
        let a = [[0.5, -1.0], [-1.5, -1.0]];
        let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
        for copy in 0..3 {
            let (b0, b1) = (b[3 * copy], b[3 * copy + 1]);
            let expected = [
                (b0 * a[1][1] - a[0][1] * b1) / det,
                (a[0][0] * b1 - a[1][0] * b0) / det,
                b[3 * copy + 2],
            ];
            for (k, e) in expected.into_iter().enumerate() {
                let got = x[3 * copy + k];
                assert!(
                    (got - e).abs() < 1e-14,
                    "copy {copy}, state {k}: {got} vs {e}"
                );
            }
        }
    }

    #[test]
    fn an_arrow_is_eliminated_hub_last_without_fill() {
        // A full first row and column and the diagonal, 6 x 6: eliminated from the hub,
        // every entry fills (36); with the hub last, none does (6 + 2 * 5 = 16). The
        // solve of (I - cJ) x = b then leaves a residual at rounding level.
        let m = 6;
        let mut rows = Vec::new();
        let mut col_ptr = vec![0];
        for j in 0..m {
            let column: Vec<usize> = if j == 0 { (0..m).collect() } else { vec![0, j] };
            rows.extend(column);
            col_ptr.push(rows.len());
        }
        let p = SparsityPattern {
            n: m,
            col_ptr,
            row_idx: rows,
        };
        let mut blocks = Blocks::new(&p, Partition::of(&p).unwrap(), 1);
        assert_eq!(blocks.symbolics[0].nnz, 16);
        // With two states left either order costs one update: the tie goes to the hub.
        assert_eq!(blocks.symbolics[0].position[0], m - 2);
        let values: Vec<f64> = (0..p.row_idx.len()).map(|e| 0.3 + 0.1 * e as f64).collect();
        blocks.jacobian.copy_from_slice(&values);
        let c = 2.0;
        blocks.factor(c);
        assert!(blocks.pivoted[0].is_none());
        let b: Vec<f64> = (0..m).map(|i| 1.0 + i as f64).collect();
        let mut x = b.clone();
        blocks.solve(&mut x);
        // b - (I - cJ) x
        let mut residual: Vec<f64> = b.iter().zip(&x).map(|(b, x)| b - x).collect();
        for (j, xj) in x.iter().enumerate() {
            for e in p.col_ptr[j]..p.col_ptr[j + 1] {
                residual[p.row_idx[e]] += c * values[e] * xj;
            }
        }
        for r in residual {
            assert!(r.abs() < 1e-13, "residual {r}");
        }
    }

    #[test]
    fn a_zero_diagonal_pivot_falls_back_to_row_interchanges() {
        // J = [[2, 1], [1, 0]], c = 0.5: I - cJ = [[0, -0.5], [-0.5, 1]], whose first
        // diagonal pivot is zero. (I - cJ) x = (1, 2): x1 = -2, x0 = -8.
        let p = SparsityPattern {
            n: 2,
            col_ptr: vec![0, 2, 3],
            row_idx: vec![0, 1, 0],
        };
        let mut blocks = Blocks::new(&p, Partition::of(&p).unwrap(), 1);
        blocks.jacobian.copy_from_slice(&[2.0, 1.0, 1.0]);
        blocks.factor(0.5);
        assert!(blocks.pivoted[0].is_some());
        let mut x = [1.0, 2.0];
        blocks.solve(&mut x);
        assert_eq!(x, [-8.0, -2.0]);
    }

    #[test]
    fn random_blocks_solve_to_rounding() {
        // Eleven blocks of five states, interleaved (state i in block i % 11), random
        // values; their patterns random and different (one block a group), or random
        // and shared (groups of LANES, the last one partly empty). The residual
        // |(I - cJ) x - b| of the solution is at rounding level, at small and large c
        // (where diagonal pivots fail and blocks fall back to row interchanges).
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let (blocks_n, m) = (11, 5);
        let n = blocks_n * m;
        let shared: Vec<bool> = (0..m * m).map(|_| rng.random::<f64>() < 0.5).collect();
        for shared_pattern in [false, true] {
            let mut dense = vec![0.0; n * n];
            let (mut col_ptr, mut row_idx, mut values) = (vec![0], Vec::new(), Vec::new());
            for j in 0..n {
                for i in (0..n).filter(|i| i % blocks_n == j % blocks_n) {
                    let present = match shared_pattern {
                        true => shared[(i / blocks_n) * m + j / blocks_n],
                        false => rng.random::<f64>() < 0.5,
                    };
                    if i == j || present {
                        let v = rng.random::<f64>() * 4.0 - 2.0;
                        dense[i * n + j] = v;
                        row_idx.push(i);
                        values.push(v);
                    }
                }
                col_ptr.push(row_idx.len());
            }
            let p = SparsityPattern {
                n,
                col_ptr,
                row_idx,
            };
            let partition = Partition::of(&p).unwrap();
            assert_eq!(partition.len(), blocks_n);
            let mut blocks = Blocks::new(&p, partition.clone(), 1);
            let mut threaded = Blocks::new(&p, partition, 2);
            if shared_pattern {
                assert_eq!(blocks.groups.len(), blocks_n.div_ceil(LANES));
            }
            blocks.jacobian.copy_from_slice(&values);
            threaded.jacobian.copy_from_slice(&values);
            for c in [0.01, 1.0, 30.0] {
                blocks.factor(c);
                threaded.factor(c);
                let b: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
                let mut x = b.clone();
                blocks.solve(&mut x);
                // Two threads give the very same bits.
                let mut y = b.clone();
                threaded.solve(&mut y);
                assert_eq!(x, y);
                for (i, bi) in b.iter().enumerate() {
                    let ax: f64 = (0..n)
                        .map(|j| (if i == j { 1.0 } else { 0.0 } - c * dense[i * n + j]) * x[j])
                        .sum();
                    assert!((ax - bi).abs() < 1e-12 * (1.0 + c), "c = {c}, row {i}");
                }
            }
        }
    }

    #[test]
    fn pivoting_handles_a_zero_leading_entry() {
        // [[0, 1], [1, 0]] needs the row swap: x = (b1, b0).
        let mut a = [0.0, 1.0, 1.0, 0.0];
        let mut pivot = [0; 2];
        assert!(factor_dense(&mut a, 2, &mut pivot));
        let mut x = [3.0, 7.0];
        solve_dense(&a, 2, &pivot, &mut x);
        assert_eq!(x, [7.0, 3.0]);
    }

    #[test]
    fn singular_block_is_reported() {
        let mut a = [1.0, 2.0, 2.0, 4.0];
        let mut pivot = [0; 2];
        assert!(!factor_dense(&mut a, 2, &mut pivot));
    }
}
