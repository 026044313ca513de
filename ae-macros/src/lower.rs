//! Check a declaration and lower its equations into the scalar expression graph.
//! Vector and matrix expressions are expanded element-wise here, so the graph (and
//! every Jacobian pattern) is per scalar. Every error is collected, none stops the pass.

use std::collections::HashMap;

use proc_macro2::Span;
use syn::spanned::Spanned;
use syn::{BinOp, Expr, Ident, Lit, UnOp};

use quote::ToTokens;

use crate::ast::{key, Component, Direction, Equation, Item, RangeKind, Section, Shape};
use crate::graph::{Cmp, Draw, Func, Func2, Graph, Id, Leaf, Node};

/// Lanes of `normal(k)` per instance: enough for any bank of noise streams, few enough
/// that a mistyped index is caught (lane k's seed is the k-th draw of the seeding
/// stream, so a lane costs one draw to reach).
const MAX_LANES: u32 = 4096;

/// A value during lowering: a rows x cols block of scalar nodes (row-major).
#[derive(Clone)]
pub struct Value {
    pub rows: usize,
    pub cols: usize,
    pub ids: Vec<Id>,
    pub boolean: bool,
}

impl Value {
    fn scalar(id: Id) -> Value {
        Value {
            rows: 1,
            cols: 1,
            ids: vec![id],
            boolean: false,
        }
    }

    fn is_scalar(&self) -> bool {
        self.rows == 1 && self.cols == 1
    }

    fn shape(&self) -> String {
        shape_name(self.rows, self.cols)
    }
}

fn shape_name(rows: usize, cols: usize) -> String {
    match (rows, cols) {
        (1, 1) => "a scalar".to_string(),
        (n, 1) => format!("a {n}-vector"),
        (r, c) => format!("a {r}x{c} matrix"),
    }
}

/// A declared item as seen from expressions.
#[derive(Clone, Copy)]
struct Declared {
    section: Section,
    shape: Shape,
    /// Offset in the flat vector of its section (parameters: index of the parameter).
    offset: usize,
}

/// What the code generator needs.
#[derive(Default)]
pub struct Lowered {
    pub graph: Graph,
    pub derivatives: Vec<Id>,
    pub outputs: Vec<Id>,
    pub crossings: Vec<Id>,
    pub updates: Vec<Id>,
    /// The direction of every switch scalar's crossing.
    pub directions: Vec<Direction>,
    /// For each switch scalar (in flat order) that carries resets, the (state scalar,
    /// value) pairs it sets, in state order.
    pub resets: Vec<(usize, Vec<(usize, Id)>)>,
    /// `update(d)` of every sample-state scalar.
    pub sample_updates: Vec<Id>,
    /// Period and offset of the sample clock, with a `samples` section.
    pub clock: Option<[Id; 2]>,
    /// The initial values, when a default of a state, switch or sample state is an
    /// expression of the parameters (`None` when all are numbers).
    pub initial: Option<Initial>,
    /// The `require(condition, "message")`s, in source order.
    pub requirements: Vec<Requirement>,
    pub nx: usize,
    pub nu: usize,
    pub ns: usize,
}

/// A `require(condition, "message")`, with what its message shows.
pub struct Requirement {
    pub condition: Id,
    pub message: String,
    /// The values the condition reads, as the message names them (`tau`, `rms[2]`).
    pub reads: Vec<(String, Id)>,
}

/// The initial value of every state, switch and sample-state scalar, in that order
/// (the order of `x`, then of `s`), when some default is an expression of parameters.
pub struct Initial {
    /// One node per scalar: the expression, or the declared number as a constant.
    pub ids: Vec<Id>,
    /// Their values at the parameters' defaults (all finite): `META`'s literals.
    pub values: Vec<f64>,
    /// Some value depends on a parameter: `initial_values` is generated.
    pub computed: bool,
}

/// Where an expression is being lowered, which decides what its names can be.
#[derive(Clone, PartialEq)]
enum Scope {
    /// The equations (and the sample clock): every declared item, `let`s, `t`.
    Equations,
    /// A default of a state, switch or sample state: parameters and numbers only.
    Initial,
    /// The body of the library function of this name: its arguments only.
    Function(String),
}

/// The functions built into the language, as messages list them.
#[rustfmt::skip]
pub const BUILTINS: &[&str] = &[
    "sin", "cos", "tan", "asin", "acos", "atan", "atan2", "sqrt", "exp", "ln", "abs", "powi",
    "powf", "hypot", "min", "max", "dot", "cross", "norm", "sum", "transpose", "qmul", "det",
    "inv", "solve", "lookup", "lookup2", "normal", "uniform",
];

/// Element `k` of a declared item as messages name it: `x`, `x[2]`, `m[1][0]`.
fn item_element_label(item: &Item, k: usize) -> String {
    match item.shape {
        Shape::Real { rows: 1, cols: 1 } => key(&item.name),
        Shape::Real { cols, .. } => element_label(&key(&item.name), cols, k),
        _ => key(&item.name),
    }
}

/// The default of a state, switch or sample state that is not a number or an array of
/// numbers: an expression of the parameters, computed by `initial_values`.
pub fn is_computed(section: Section, item: &Item) -> bool {
    matches!(
        section,
        Section::States | Section::Switches | Section::Samples
    ) && item
        .default
        .as_ref()
        .is_some_and(|d| constant_array(d).is_err())
}

/// The slots the equations fill, one per scalar.
struct Targets {
    derivatives: Vec<Option<Id>>,
    outputs: Vec<Option<Id>>,
    crossings: Vec<Option<Id>>,
    updates: Vec<Option<Id>>,
    directions: Vec<Direction>,
    /// Per switch scalar: the reset value of every state scalar it resets.
    resets: HashMap<usize, Vec<Option<Id>>>,
    sample_updates: Vec<Option<Id>>,
}

struct Lowering<'a> {
    component: &'a Component,
    graph: Graph,
    errors: Vec<syn::Error>,
    declared: HashMap<String, Declared>,
    locals: HashMap<String, Value>,
    /// Locals whose definition had an error: their uses are not reported again.
    poisoned: std::collections::HashSet<String>,
    /// Names declared twice (reported once): no further errors about them.
    duplicates: std::collections::HashSet<String>,
    /// Integers known at compile time: the sizes of the instance and the indices of
    /// the enclosing `for`s.
    consts: crate::ast::Sizes,
    /// The names of the sizes (the other `consts` are `for` indices).
    size_names: std::collections::HashSet<String>,
    /// What the names of the expression being lowered can be.
    scope: Scope,
    /// How many library function calls are being inlined, one in another.
    depth: usize,
    requirements: Vec<Requirement>,
}

/// The scalars an equation gives values to: a whole declared item or an element.
struct Target {
    declared: Declared,
    /// Indices into the flat slots of the item's section.
    slots: Vec<usize>,
    rows: usize,
    cols: usize,
    /// As messages name it: `y`, `y[2]`, `m[1][0]`.
    label: String,
    whole: bool,
}

pub fn lower(component: &Component) -> Result<Lowered, Vec<syn::Error>> {
    let mut lowering = Lowering {
        component,
        graph: Graph::default(),
        errors: component.parse_errors.clone(),
        declared: HashMap::new(),
        locals: HashMap::new(),
        poisoned: Default::default(),
        duplicates: Default::default(),
        consts: component.size_env(),
        size_names: component.size_env().into_keys().collect(),
        scope: Scope::Equations,
        depth: 0,
        requirements: Vec::new(),
    };
    lowering.declare_all();
    let sizes = |section| -> usize { component.items(section).map(|i| i.shape.len()).sum() };
    let (nx, nu, ny, ns, nd) = (
        sizes(Section::States),
        sizes(Section::Inputs),
        sizes(Section::Outputs),
        sizes(Section::Switches),
        sizes(Section::Samples),
    );
    let mut targets = Targets {
        derivatives: vec![None; nx],
        outputs: vec![None; ny],
        crossings: vec![None; ns],
        updates: vec![None; ns],
        directions: vec![Direction::Either; ns],
        resets: HashMap::new(),
        sample_updates: vec![None; nd],
    };
    for equation in &component.equations {
        lowering.equation(equation, &mut targets);
    }
    // After the equations, so that the clock may use their `let`s.
    let clock = component.clock.as_ref().map(|clock| {
        let tau = lowering.clock_value(&clock.tau, "period");
        let offset = match &clock.offset {
            Some(offset) => lowering.clock_value(offset, "offset"),
            None => lowering.graph.constant(0.0),
        };
        [tau, offset]
    });
    // Last, so that the other nodes are numbered as without computed initial values.
    let initial = lowering.initial_values();
    lowering.require_all(Section::States, &targets.derivatives, "der({})", "");
    lowering.require_all(Section::Outputs, &targets.outputs, "{} = ...", "");
    lowering.require_all(
        Section::Switches,
        &targets.crossings,
        "crossing({})",
        "the zero-crossing function that changes it",
    );
    lowering.require_all(
        Section::Switches,
        &targets.updates,
        "update({})",
        "the value it takes at the crossing",
    );
    lowering.require_all(
        Section::Samples,
        &targets.sample_updates,
        "update({})",
        "the value it takes at each sample",
    );
    if !lowering.errors.is_empty() {
        return Err(lowering.errors);
    }
    let flat = |v: Vec<Option<Id>>| v.into_iter().map(|id| id.unwrap_or(0)).collect();
    let mut resets: Vec<(usize, Vec<(usize, Id)>)> = targets
        .resets
        .into_iter()
        .map(|(switch, slots)| {
            let set = slots
                .into_iter()
                .enumerate()
                .filter_map(|(i, id)| id.map(|id| (i, id)))
                .collect();
            (switch, set)
        })
        .collect();
    resets.sort_by_key(|(switch, _)| *switch);
    Ok(Lowered {
        graph: lowering.graph,
        derivatives: flat(targets.derivatives),
        outputs: flat(targets.outputs),
        crossings: flat(targets.crossings),
        updates: flat(targets.updates),
        directions: targets.directions,
        resets,
        sample_updates: flat(targets.sample_updates),
        clock,
        initial,
        requirements: lowering.requirements,
        nx,
        nu,
        ns,
    })
}

impl Lowering<'_> {
    fn error(&mut self, span: Span, message: impl std::fmt::Display) {
        self.errors.push(syn::Error::new(span, message));
    }

    fn declare_all(&mut self) {
        let mut first: HashMap<String, Span> = HashMap::new();
        let mut offsets: HashMap<&'static str, usize> = HashMap::new();
        for (section, _, items) in &self.component.sections {
            for item in items {
                let offset = offsets.entry(section.keyword()).or_insert(0);
                let name = key(&item.name);
                if name == "t" {
                    self.error(
                        item.name.span(),
                        "`t` is the simulation time and cannot be declared",
                    );
                } else if self.size_names.contains(&name) {
                    self.error(
                        item.name.span(),
                        format!("`{name}` is a size of the component; every name must be unique in a component"),
                    );
                } else if let Some(&span) = first.get(&name) {
                    let mut error = syn::Error::new(
                        item.name.span(),
                        format!(
                            "`{name}` is declared twice; every name must be unique in a component"
                        ),
                    );
                    error.combine(syn::Error::new(
                        span,
                        format!("`{name}` first declared here"),
                    ));
                    self.errors.push(error);
                    self.duplicates.insert(name);
                    continue;
                } else {
                    first.insert(name.clone(), item.name.span());
                }
                if *section == Section::Outputs && item.default.is_some() {
                    self.error(
                        item.name.span(),
                        format!("output `{name}` takes its value from an equation, not a default"),
                    );
                }
                if let Shape::Table { cols } = item.shape {
                    if cols < 2 {
                        self.error(item.shape_span, "a table needs at least 2 columns: the independent variable and one value");
                    }
                }
                let range_fits = self.check_range(*section, item);
                if let (true, None, Some(range)) = (range_fits, &item.default, &item.range) {
                    if !range.contains(0.0) {
                        self.errors.push(range.error(format!(
                            "`{}` has no default, so it starts at 0, which is out of this range; \
                             give it a default in the range",
                            key(&item.name)
                        )));
                    }
                }
                if let Some(default) = item
                    .default
                    .as_ref()
                    .filter(|_| !is_computed(*section, item))
                {
                    match default_values(item, default) {
                        Err(e) => self.errors.push(e),
                        Ok(values) => {
                            self.check_default(item, default, &values, range_fits);
                            if let Shape::Table { cols } = item.shape {
                                let xs: Vec<f64> =
                                    values.iter().step_by(cols.max(1)).copied().collect();
                                if xs.windows(2).any(|w| w[1] <= w[0]) {
                                    self.errors.push(syn::Error::new_spanned(
                                        default,
                                        "the first column of a table must be strictly increasing",
                                    ));
                                }
                            }
                        }
                    }
                }
                self.declared.insert(
                    name,
                    Declared {
                        section: *section,
                        shape: item.shape,
                        offset: *offset,
                    },
                );
                *offset += if *section == Section::Parameters {
                    1
                } else {
                    item.shape.len()
                };
            }
        }
    }

    /// A range fits its item: a scalar or array parameter, a set only on an `i64`
    /// (of integers), not empty. Whether the item has a range that fits.
    fn check_range(&mut self, section: Section, item: &Item) -> bool {
        let Some(range) = &item.range else {
            return false;
        };
        let errors = self.errors.len();
        let name = key(&item.name);
        if section != Section::Parameters {
            self.errors.push(range.error(format!(
                "a range (`where ...`) is for parameters, checked when they are set; `{name}` is under `{}`",
                section.keyword()
            )));
        } else if !matches!(item.shape, Shape::Real { .. }) {
            self.errors.push(range.error(
                "a table parameter takes no range (`where ...`): its rows are checked as a table",
            ));
        } else if matches!(range.kind, RangeKind::OneOf(_)) && !item.integer {
            self.errors.push(range.error(format!(
                "a set of values (`where in [...]`) is for `i64` parameters; `{name}` is an `f64`: \
                 use `where a..=b` or a bound such as `where >= a`"
            )));
        } else if let RangeKind::OneOf(values) = &range.kind {
            let mut fractional = false;
            for (value, span) in values.iter().zip(&range.value_spans) {
                if value.fract() != 0.0 {
                    self.error(
                        *span,
                        format!("`{name}` is an `i64`: its values are integers"),
                    );
                    fractional = true;
                }
            }
            if !fractional && range.is_empty() {
                self.errors
                    .push(range.error("the set is empty: `where in [...]` needs a value"));
            }
        } else if range.is_empty() {
            self.errors.push(range.error(format!(
                "the range `{}` is empty: no value of `{name}` would be accepted",
                range.describe()
            )));
        }
        self.errors.len() == errors
    }

    /// An `i64` default is an integer, and every default is in its range (if the range
    /// fits the item: one that does not is reported already).
    fn check_default(&mut self, item: &Item, default: &Expr, values: &[f64], range_fits: bool) {
        let name = key(&item.name);
        if item.integer {
            if let Some(&v) = values.iter().find(|v| v.fract() != 0.0) {
                self.errors.push(syn::Error::new_spanned(
                    default,
                    format!("`{name}` is an `i64`: its default must be an integer, not {v}"),
                ));
                return;
            }
            if let Some(&v) = values.iter().find(|v| v.abs() >= 9223372036854775808.0) {
                self.errors.push(syn::Error::new_spanned(
                    default,
                    format!("`{name}` is an `i64`: its default {v:e} does not fit one"),
                ));
                return;
            }
        }
        let Some(range) = item.range.as_ref().filter(|_| range_fits) else {
            return;
        };
        let outside = values
            .iter()
            .enumerate()
            .find(|(_, v)| !range.contains(**v));
        if let Some((k, &v)) = outside {
            let which = if values.len() > 1 && !values.iter().all(|x| *x == v) {
                format!(" (element {k})")
            } else {
                String::new()
            };
            self.errors.push(syn::Error::new_spanned(
                default,
                format!(
                    "the default of `{name}`, {}{which}, is out of its range: {}",
                    crate::ast::show(v),
                    range.describe()
                ),
            ));
        }
    }

    /// A `let` name is not `t` and not a declared item (reported before its value).
    fn check_let_name(&mut self, name: &Ident) {
        if key(name) == "t" {
            self.error(
                name.span(),
                "`t` is the simulation time; a `let` needs another name",
            );
        } else if self.declared.contains_key(&key(name)) {
            self.error(
                name.span(),
                format!("`{name}` is declared above; a `let` needs a new name"),
            );
        } else if self.consts.contains_key(&key(name)) {
            self.error(
                name.span(),
                format!(
                    "`{name}` is {}; a `let` needs another name",
                    self.const_kind(name)
                ),
            );
        }
    }

    /// What a name of `consts` is, for messages.
    fn const_kind(&self, name: &Ident) -> &'static str {
        if self.size_names.contains(&key(name)) {
            "a size of the component"
        } else {
            "the index of an enclosing `for`"
        }
    }

    /// Bind a `let` name to its value, or mark it poisoned when its value had an error.
    fn bind(&mut self, name: &Ident, value: Option<Value>) {
        match value {
            Some(v) => {
                self.poisoned.remove(&key(name));
                self.locals.insert(key(name), v);
            }
            None => {
                self.locals.remove(&key(name));
                self.poisoned.insert(key(name));
            }
        }
    }

    /// `let (a, b) = (x, y);`: every value from the names as they were, then all bound.
    fn let_tuple(&mut self, names: &[Option<Ident>], pattern: &syn::PatTuple, value: &Expr) {
        let arity = names.len();
        let mut seen = std::collections::HashSet::new();
        for name in names.iter().flatten() {
            self.check_let_name(name);
            if !seen.insert(key(name)) {
                self.error(
                    name.span(),
                    format!("`{name}` is bound twice in this `let`"),
                );
            }
        }
        let values: Vec<Option<Value>> = match value {
            Expr::Tuple(tuple) if tuple.elems.len() == arity => {
                tuple.elems.iter().map(|e| self.expr(e)).collect()
            }
            Expr::Tuple(tuple) => {
                self.error(
                    value.span(),
                    format!(
                        "`let {}` binds {arity} names, but the right side has {} values",
                        pattern.to_token_stream(),
                        tuple.elems.len()
                    ),
                );
                vec![None; arity]
            }
            other => {
                self.error(
                    other.span(),
                    format!(
                        "`let {} = ...;` needs a tuple of {arity} values on the right, such as `({})`",
                        pattern.to_token_stream(),
                        vec!["..."; arity].join(", ")
                    ),
                );
                vec![None; arity]
            }
        };
        for (name, value) in names.iter().zip(values) {
            if let Some(name) = name {
                self.bind(name, value);
            }
        }
    }

    fn equation(&mut self, equation: &Equation, targets: &mut Targets) {
        match equation {
            Equation::Let { name, value } => {
                self.check_let_name(name);
                let value = self.expr(value);
                self.bind(name, value);
            }
            Equation::LetTuple {
                names,
                pattern,
                value,
            } => self.let_tuple(names, pattern, value),
            Equation::Output {
                name,
                indices,
                value,
            } => {
                let target = match self.target(
                    name,
                    indices,
                    &[Section::Outputs],
                    "outputs",
                    "; use `let name = ...;` for an intermediate value",
                ) {
                    Ok(target) => target,
                    Err(declared) => {
                        if let Some(declared) = declared {
                            self.attempted(declared, &mut targets.outputs);
                        }
                        return;
                    }
                };
                match self.expr(value) {
                    Some(v) if self.draws_in(value, &v) => {
                        // Reported once: later reads of the output are not reported too.
                        self.locals.remove(&key(name));
                        self.poisoned.insert(key(name));
                        self.attempted_slots(&target.slots, &mut targets.outputs);
                    }
                    Some(v) => {
                        if self.assign(name, &target, value.span(), &v, &mut targets.outputs) {
                            if target.whole {
                                self.locals.insert(key(name), v);
                            } else if let Some(whole) =
                                assigned_value(target.declared, &targets.outputs)
                            {
                                // the last element: the output can be read from here on
                                self.locals.insert(key(name), whole);
                            }
                        }
                    }
                    None => self.attempted_slots(&target.slots, &mut targets.outputs),
                }
            }
            Equation::Special {
                kind,
                arg,
                indices,
                value,
                direction,
            } => {
                let (sections, what): (&[Section], _) = match kind.to_string().as_str() {
                    "der" => (&[Section::States], "states"),
                    "crossing" => (&[Section::Switches], "switches"),
                    _ => (
                        &[Section::Switches, Section::Samples],
                        "switches` or `samples",
                    ),
                };
                let kind = kind.to_string();
                let target = match self.target(arg, indices, sections, what, "") {
                    Ok(target) => target,
                    Err(declared) => {
                        if let Some(declared) = declared {
                            let table = slots_of(targets, &kind, declared.section);
                            self.attempted(declared, table);
                        }
                        return;
                    }
                };
                let table = slots_of(targets, &kind, target.declared.section);
                // Only the update of a sample state may draw random numbers.
                let random = target.declared.section == Section::Samples;
                match self.expr(value) {
                    Some(v) if !random && self.draws_in(value, &v) => {
                        self.attempted_slots(&target.slots, table);
                    }
                    Some(v) => {
                        if self.assign(arg, &target, value.span(), &v, table) && kind == "crossing"
                        {
                            for &slot in &target.slots {
                                targets.directions[slot] = *direction;
                            }
                        }
                    }
                    None => self.attempted_slots(&target.slots, table),
                }
            }
            Equation::Reset {
                state,
                state_indices,
                switch,
                switch_indices,
                value,
            } => self.reset(
                (state, state_indices),
                (switch, switch_indices),
                value,
                targets,
            ),
            Equation::For { var, range, body } => self.for_loop(var, range.as_ref(), body, targets),
            Equation::Require { condition, message } => self.require(condition, message),
        }
    }

    /// `require(condition, "message")`: a condition of one scalar, without draws.
    fn require(&mut self, condition: &Expr, message: &syn::LitStr) {
        let Some(value) = self.expr(condition) else {
            return;
        };
        if self.draws_in(condition, &value) {
            return;
        }
        if !(value.boolean && value.is_scalar()) {
            self.error(
                condition.span(),
                "the first argument of `require` must be one condition (`a <= b`, `a > 0.0 && b > 0.0`)",
            );
            return;
        }
        let reads = self
            .graph
            .cone(&value.ids)
            .into_iter()
            .filter_map(|id| match self.graph.nodes[id] {
                Node::Leaf(leaf) => Some((self.leaf_label(leaf), id)),
                _ => None,
            })
            .collect();
        self.requirements.push(Requirement {
            condition: value.ids[0],
            message: message.value(),
            reads,
        });
    }

    /// How a message names a leaf: `t`, `tau`, `rms[2]`, `m[1][0]`.
    fn leaf_label(&self, leaf: Leaf) -> String {
        let (section, index) = match leaf {
            Leaf::Time => return "t".to_string(),
            Leaf::Held(k) => return format!("held value {k}"),
            Leaf::State(i) => (Section::States, i),
            Leaf::Input(i) => (Section::Inputs, i),
            Leaf::Switch(i) => (Section::Switches, i),
            Leaf::Sample(i) => (Section::Samples, i),
            Leaf::Param { param, element } => {
                return self
                    .component
                    .items(Section::Parameters)
                    .nth(param)
                    .map_or_else(String::new, |item| item_element_label(item, element));
            }
        };
        let mut start = 0;
        for item in self.component.items(section) {
            let len = item.shape.len();
            if index < start + len {
                return item_element_label(item, index - start);
            }
            start += len;
        }
        String::new()
    }

    /// `for var in range { body }`: the body once for every index, each iteration with
    /// its own `let`s. An error of the body is reported once (see `crate::sized::merge`).
    fn for_loop(
        &mut self,
        var: &Ident,
        range: Option<&syn::ExprRange>,
        body: &[Equation],
        targets: &mut Targets,
    ) {
        let bounds = range.and_then(|range| self.loop_bounds(range));
        let Some((start, end)) = bounds.filter(|_| self.check_index_name(var)) else {
            self.skip(body, targets);
            return;
        };
        let mut variants = Vec::new();
        for k in start..end {
            let first = self.errors.len();
            self.consts.insert(key(var), k);
            let (locals, poisoned) = (self.locals.clone(), self.poisoned.clone());
            for equation in body {
                self.equation(equation, targets);
            }
            self.end_scope(locals, poisoned);
            let errors = self.errors.split_off(first);
            variants.push((format!("{} = {k}", key(var)), errors));
        }
        self.consts.remove(&key(var));
        let merged = crate::sized::merge(variants);
        self.errors.extend(merged);
    }

    /// The indices a `for` runs over, `start..end` (reported if not known).
    fn loop_bounds(&mut self, range: &syn::ExprRange) -> Option<(i64, i64)> {
        const WHAT: &str = "the bounds of a `for` are integer literals, sizes (`N`) and \
             indices of enclosing `for`s, with + - * /";
        let (Some(start), Some(end)) = (&range.start, &range.end) else {
            return None;
        };
        let values = [start, end].map(|e| {
            crate::ast::const_int(e, &|name| self.consts.get(name).copied())
                .map_err(|error| error.error(&self.consts, WHAT))
        });
        let [start, end] = values;
        let (start, end) = match (start, end) {
            (Ok(s), Ok(e)) => (s, e),
            (s, e) => {
                self.errors.extend(s.err());
                self.errors.extend(e.err());
                return None;
            }
        };
        let end = match range.limits {
            syn::RangeLimits::Closed(_) => end.saturating_add(1),
            syn::RangeLimits::HalfOpen(_) => end,
        };
        const MAX: i64 = 4096;
        if end.saturating_sub(start) > MAX {
            self.error(
                range.span(),
                format!(
                    "a `for` of equations is unrolled at compile time: {} iterations are too many (at most {MAX})",
                    end.saturating_sub(start)
                ),
            );
            return None;
        }
        Some((start, end))
    }

    /// The index of a `for` is a new name (reported if not).
    fn check_index_name(&mut self, var: &Ident) -> bool {
        let name = key(var);
        let taken = if name == "t" {
            "the simulation time".to_string()
        } else if self.declared.contains_key(&name) {
            "declared above".to_string()
        } else if self.consts.contains_key(&name) {
            self.const_kind(var).to_string()
        } else if self.locals.contains_key(&name) || self.poisoned.contains(&name) {
            "a `let` above".to_string()
        } else {
            return true;
        };
        self.error(
            var.span(),
            format!("`{var}` is {taken}; the index of a `for` needs a new name"),
        );
        false
    }

    /// After one iteration of a `for`: its `let`s end, the outputs it gave stay.
    fn end_scope(
        &mut self,
        mut locals: HashMap<String, Value>,
        mut poisoned: std::collections::HashSet<String>,
    ) {
        let is_output = |declared: &HashMap<String, Declared>, name: &String| {
            declared
                .get(name)
                .is_some_and(|d| d.section == Section::Outputs)
        };
        for (name, value) in std::mem::take(&mut self.locals) {
            if is_output(&self.declared, &name) {
                locals.insert(name, value);
            }
        }
        for name in std::mem::take(&mut self.poisoned) {
            if is_output(&self.declared, &name) {
                poisoned.insert(name);
            }
        }
        self.locals = locals;
        self.poisoned = poisoned;
    }

    /// The equations of a `for` whose header was reported: their items count as
    /// given, so that they are not reported as missing too.
    fn skip(&mut self, body: &[Equation], targets: &mut Targets) {
        for equation in body {
            let (name, kind) = match equation {
                Equation::Output { name, .. } => (name, "output".to_string()),
                Equation::Special { kind, arg, .. } => (arg, kind.to_string()),
                Equation::For { body, .. } => {
                    self.skip(body, targets);
                    continue;
                }
                _ => continue,
            };
            let Some(&declared) = self.declared.get(&key(name)) else {
                continue;
            };
            let kind = kind.as_str();
            let fits = match kind {
                "output" => declared.section == Section::Outputs,
                "der" => declared.section == Section::States,
                "crossing" => declared.section == Section::Switches,
                _ => matches!(declared.section, Section::Switches | Section::Samples),
            };
            if fits {
                let table = slots_of(targets, kind, declared.section);
                self.attempted(declared, table);
            }
        }
    }

    /// `reset(state, switch) = value`: the state (or an element), when the scalar switch
    /// (or element) fires.
    fn reset(
        &mut self,
        (state, state_indices): (&Ident, &[Expr]),
        (switch, switch_indices): (&Ident, &[Expr]),
        value: &Expr,
        targets: &mut Targets,
    ) {
        let target = self.target(state, state_indices, &[Section::States], "states", "");
        let by = self.target(switch, switch_indices, &[Section::Switches], "switches", "");
        let (Ok(target), Ok(by)) = (target, by) else {
            return;
        };
        if by.slots.len() != 1 {
            self.error(
                switch.span(),
                format!(
                    "a reset is carried by one scalar switch, but `{}` is {}",
                    by.label,
                    shape_name(by.rows, by.cols)
                ),
            );
            return;
        }
        let Some(v) = self.expr(value) else {
            return;
        };
        if self.draws_in(value, &v)
            || !self.check_shape(&target.label, value.span(), target.rows, target.cols, &v)
        {
            return;
        }
        let nx = targets.derivatives.len();
        let slots = targets
            .resets
            .entry(by.slots[0])
            .or_insert_with(|| vec![None; nx]);
        let taken: Vec<usize> = target
            .slots
            .iter()
            .copied()
            .filter(|&k| slots[k].is_some())
            .collect();
        if !taken.is_empty() {
            let label = taken_label(&target, &taken, state);
            self.error(
                state.span(),
                format!("`{label}` already has a reset by `{}`", by.label),
            );
            return;
        }
        for (&slot, &id) in target.slots.iter().zip(&v.ids) {
            slots[slot] = Some(id);
        }
    }

    /// The period or offset of the sample clock: a number, no draw.
    fn clock_value(&mut self, expr: &Expr, what: &str) -> Id {
        let fallback = self.graph.constant(0.0);
        let Some(v) = self.expr(expr) else {
            return fallback;
        };
        if self.draws_in(expr, &v) {
            return fallback;
        }
        if v.boolean {
            self.error(
                expr.span(),
                "expected a number, found a condition; use `if cond { a } else { b }`",
            );
            return fallback;
        }
        if !v.is_scalar() {
            self.error(
                expr.span(),
                format!(
                    "the {what} of the sample clock must be a scalar, found {}",
                    v.shape()
                ),
            );
            return fallback;
        }
        v.ids[0]
    }

    /// The initial value of every state, switch and sample-state scalar, when some
    /// default is an expression of the parameters (lowered with the parameters as
    /// leaves), with the values at the parameters' defaults.
    fn initial_values(&mut self) -> Option<Initial> {
        const SECTIONS: [Section; 3] = [Section::States, Section::Switches, Section::Samples];
        let component = self.component;
        let any = SECTIONS.iter().any(|&section| {
            component
                .items(section)
                .any(|item| is_computed(section, item))
        });
        if !any {
            return None;
        }
        // The `let`s and outputs of the equations are not seen from here.
        let locals = std::mem::take(&mut self.locals);
        let poisoned = std::mem::take(&mut self.poisoned);
        let scope = std::mem::replace(&mut self.scope, Scope::Initial);
        let defaults = self.parameter_defaults();
        let (mut ids, mut values) = (Vec::new(), Vec::new());
        for section in SECTIONS {
            for item in component.items(section) {
                let zero = self.graph.constant(0.0);
                let zeros = vec![zero; item.shape.len()];
                let computed = is_computed(section, item);
                let item_ids = match &item.default {
                    Some(default) if computed => self.initial_value(item, default).unwrap_or(zeros),
                    // (a wrong number is reported where it is declared)
                    Some(default) => match default_values(item, default) {
                        Ok(numbers) => numbers.iter().map(|&v| self.graph.constant(v)).collect(),
                        Err(_) => zeros,
                    },
                    None => zeros,
                };
                let item_values = self.graph.evaluate(&item_ids, &|leaf| match leaf {
                    Leaf::Param { param, element } => defaults
                        .get(param)
                        .and_then(|v| v.get(element))
                        .copied()
                        .unwrap_or(f64::NAN),
                    _ => f64::NAN,
                });
                if let (Some(default), true) = (&item.default, computed) {
                    if let Some(k) = item_values.iter().position(|v| !v.is_finite()) {
                        let element = if item_values.len() > 1 {
                            format!(" (element {k})")
                        } else {
                            String::new()
                        };
                        self.errors.push(syn::Error::new_spanned(
                            default,
                            format!(
                                "the initial value of `{}`{element} is {} at the parameters' \
                                 defaults: it must be a finite number",
                                key(&item.name),
                                item_values[k]
                            ),
                        ));
                    }
                }
                ids.extend(item_ids);
                values.extend(item_values);
            }
        }
        self.locals = locals;
        self.poisoned = poisoned;
        self.scope = scope;
        let computed = ids.iter().any(|&id| self.graph.value_of(id).is_none());
        Some(Initial {
            ids,
            values,
            computed,
        })
    }

    /// The scalars of an initial value given by an expression: a scalar is given to
    /// every element, anything else has the item's shape (reported if not).
    fn initial_value(&mut self, item: &Item, default: &Expr) -> Option<Vec<Id>> {
        let value = self.expr(default)?;
        if self.draws_in(default, &value) {
            return None;
        }
        let Shape::Real { rows, cols } = item.shape else {
            return None;
        };
        if value.is_scalar() && !value.boolean {
            return Some(vec![value.ids[0]; rows * cols]);
        }
        let label = key(&item.name);
        if !self.check_shape(&label, default.span(), rows, cols, &value) {
            return None;
        }
        Some(value.ids)
    }

    /// The default values of every parameter, by parameter number (zeros without one,
    /// as in the generated `Default`).
    fn parameter_defaults(&self) -> Vec<Vec<f64>> {
        let mut defaults: Vec<Option<Vec<f64>>> = vec![None; self.declared.len()];
        for item in self.component.items(Section::Parameters) {
            let Some(declared) = self.declared.get(&key(&item.name)) else {
                continue;
            };
            if declared.section != Section::Parameters {
                continue;
            }
            let zeros = || vec![0.0; item.shape.len()];
            let values = match &item.default {
                Some(d) => default_values(item, d).unwrap_or_else(|_| zeros()),
                None => zeros(),
            };
            defaults[declared.offset].get_or_insert(values);
        }
        defaults
            .into_iter()
            .map(Option::unwrap_or_default)
            .collect()
    }

    /// A call of a library function: the arguments' values (in the caller's scope) are
    /// bound to its arguments' names and its body is lowered with them, so that the
    /// call is inlined symbolically. An error in the body is noted at the call too.
    fn inline(
        &mut self,
        name: &Ident,
        function: &crate::library::Function,
        args: &[&Expr],
    ) -> Option<Value> {
        let fname = key(name);
        if args.len() != function.args.len() {
            let message = crate::library::arity_message(function, args.len());
            self.error(name.span(), message);
            return None;
        }
        let values: Vec<Option<Value>> = args.iter().map(|a| self.expr(a)).collect();
        let values: Vec<Value> = values.into_iter().collect::<Option<_>>()?;
        // Reported where it is defined.
        if function.broken {
            return None;
        }
        const MAX_DEPTH: usize = 64;
        if self.depth >= MAX_DEPTH {
            self.error(
                name.span(),
                format!("library functions are nested more than {MAX_DEPTH} deep here"),
            );
            return None;
        }
        let bound: HashMap<String, Value> = function.args.iter().map(key).zip(values).collect();
        let locals = std::mem::replace(&mut self.locals, bound);
        let poisoned = std::mem::take(&mut self.poisoned);
        let consts = std::mem::take(&mut self.consts);
        let scope = std::mem::replace(&mut self.scope, Scope::Function(key(&function.name)));
        self.depth += 1;
        let first = self.errors.len();
        let value = self.expr(&function.body);
        self.depth -= 1;
        self.locals = locals;
        self.poisoned = poisoned;
        self.consts = consts;
        self.scope = scope;
        for error in &mut self.errors[first..] {
            error.combine(syn::Error::new(
                name.span(),
                format!("in this call of `{fname}`"),
            ));
        }
        value
    }

    /// Report a random draw in a value that is not a sample update, on its right side.
    fn draws_in(&mut self, expr: &Expr, value: &Value) -> bool {
        match self.graph.draw_in(&value.ids) {
            Some(draw) => {
                self.error(
                    expr.span(),
                    format!(
                        "`{}` draws a random number and can only be used in `update(...)` of a sample state",
                        draw.call()
                    ),
                );
                true
            }
            None => false,
        }
    }

    fn lookup_declared(
        &mut self,
        name: &Ident,
        sections: &[Section],
        what: &str,
        hint: &str,
    ) -> Option<Declared> {
        if self.duplicates.contains(&key(name)) {
            return None;
        }
        match self.declared.get(&key(name)) {
            Some(d) if sections.contains(&d.section) => Some(*d),
            Some(d) => {
                let d = *d;
                self.error(
                    name.span(),
                    format!(
                        "`{name}` is declared under `{}`, but this needs it under `{what}`",
                        d.section.keyword()
                    ),
                );
                None
            }
            None => {
                self.error(
                    name.span(),
                    format!("`{name}` needs to be declared under `{what}`{hint}"),
                );
                None
            }
        }
    }

    /// The item (or element) an equation gives values to. `Err` when it is wrong
    /// (reported), with the declared item when there is one (to count it as given).
    fn target(
        &mut self,
        name: &Ident,
        indices: &[Expr],
        sections: &[Section],
        what: &str,
        hint: &str,
    ) -> Result<Target, Option<Declared>> {
        let local = self.locals.contains_key(&key(name)) || self.poisoned.contains(&key(name));
        if !indices.is_empty() && local && !self.declared.contains_key(&key(name)) {
            self.error(
                name.span(),
                format!(
                    "`{name}` is a `let` value, not a declared item: only outputs, states, switches \
                     and sample states take equations, whole or element by element"
                ),
            );
            return Err(None);
        }
        let declared = self
            .lookup_declared(name, sections, what, hint)
            .ok_or(None)?;
        let Shape::Real { rows, cols } = declared.shape else {
            return Err(None);
        };
        let mut target = Target {
            declared,
            slots: (declared.offset..declared.offset + rows * cols).collect(),
            rows,
            cols,
            label: name.to_string(),
            whole: indices.is_empty(),
        };
        for index in indices {
            let k = self.index_value(index).ok_or(Some(declared))?;
            if k < 0 || k as usize >= target.rows {
                self.error(
                    index.span(),
                    format!(
                        "index {k} is out of range for `{}`, {} (indices start at 0)",
                        target.label,
                        shape_name(target.rows, target.cols)
                    ),
                );
                return Err(Some(declared));
            }
            let k = k as usize;
            target.slots = target.slots[k * target.cols..(k + 1) * target.cols].to_vec();
            target.rows = target.cols;
            target.cols = 1;
            target.label = format!("{}[{k}]", target.label);
        }
        Ok(target)
    }

    /// An index known at compile time: a literal, or an expression of the sizes and
    /// the indices of the enclosing `for`s (reported if not).
    fn index_value(&mut self, index: &Expr) -> Option<i64> {
        let k = match index {
            Expr::Lit(syn::ExprLit {
                lit: Lit::Int(i), ..
            }) => i.base10_parse::<usize>().ok().map(|k| k as i64),
            other => crate::ast::const_int(other, &|name| self.consts.get(name).copied()).ok(),
        };
        if k.is_none() {
            self.error(
                index.span(),
                "an index must be an integer literal, a size (`N`), the index of a `for`, or \
                 + - * / of them (indices are resolved at compile time)",
            );
        }
        k
    }

    /// The lane of `normal(k)`: an index known at compile time, at most
    /// `random::MAX_LANES - 1`.
    fn lane(&mut self, lane: &Expr) -> Option<u32> {
        let k = self.index_value(lane)?;
        match u32::try_from(k) {
            Ok(k) if k < MAX_LANES => Some(k),
            _ => {
                self.error(
                    lane.span(),
                    format!(
                        "a lane of `normal(k)` or `uniform(k)` is 0 to {}: {k} is not",
                        MAX_LANES - 1
                    ),
                );
                None
            }
        }
    }

    fn assign(
        &mut self,
        name: &Ident,
        target: &Target,
        span: Span,
        value: &Value,
        slots: &mut [Option<Id>],
    ) -> bool {
        if !self.check_shape(&target.label, span, target.rows, target.cols, value) {
            self.attempted_slots(&target.slots, slots);
            return false;
        }
        let taken: Vec<usize> = target
            .slots
            .iter()
            .copied()
            .filter(|&k| slots[k].is_some())
            .collect();
        if !taken.is_empty() {
            let label = taken_label(target, &taken, name);
            self.error(name.span(), format!("`{label}` already has an equation"));
            return false;
        }
        for (&slot, &id) in target.slots.iter().zip(&value.ids) {
            slots[slot] = Some(id);
        }
        true
    }

    /// A value for `label` (rows x cols) is a number of its shape (reported if not).
    fn check_shape(
        &mut self,
        label: &str,
        span: Span,
        rows: usize,
        cols: usize,
        value: &Value,
    ) -> bool {
        if value.boolean {
            self.error(
                span,
                "expected a number, found a condition; use `if cond { a } else { b }`",
            );
            return false;
        }
        if (value.rows, value.cols) != (rows, cols) {
            self.error(
                span,
                format!(
                    "`{label}` is {} but this is {}",
                    shape_name(rows, cols),
                    value.shape()
                ),
            );
            return false;
        }
        true
    }

    /// An equation was written but its right side had errors (already reported):
    /// fill its slots so that it is not reported as missing too.
    fn attempted(&mut self, declared: Declared, slots: &mut [Option<Id>]) {
        let all: Vec<usize> = (declared.offset..declared.offset + declared.shape.len()).collect();
        self.attempted_slots(&all, slots);
    }

    fn attempted_slots(&mut self, which: &[usize], slots: &mut [Option<Id>]) {
        let zero = self.graph.constant(0.0);
        for &k in which {
            if let Some(slot) = slots.get_mut(k) {
                slot.get_or_insert(zero);
            }
        }
    }

    fn require_all(&mut self, section: Section, slots: &[Option<Id>], form: &str, why: &str) {
        let component = self.component;
        for item in component.items(section) {
            if self.duplicates.contains(&key(&item.name)) {
                continue;
            }
            let offset = self.declared[&key(&item.name)].offset;
            let len = item.shape.len();
            let missing: Vec<usize> = (0..len).filter(|&k| slots[offset + k].is_none()).collect();
            if missing.is_empty() {
                continue;
            }
            let why = if why.is_empty() {
                String::new()
            } else {
                format!(" ({why})")
            };
            if missing.len() == len {
                let equation = form.replace("{}", &key(&item.name));
                self.error(
                    item.name.span(),
                    format!(
                        "`{}` has no equation: add `{equation}`{why} under `equations`",
                        item.name
                    ),
                );
                continue;
            }
            // Some elements have equations, these do not.
            let Shape::Real { cols, .. } = item.shape else {
                continue;
            };
            let names: Vec<String> = missing
                .iter()
                .map(|&k| element_label(&key(&item.name), cols, k))
                .collect();
            let equations: Vec<String> = names.iter().map(|n| form.replace("{}", n)).collect();
            let (verb, equations) = if names.len() == 1 {
                ("has", format!("`{}`", equations[0]))
            } else {
                ("have", listed(&equations))
            };
            self.error(
                item.name.span(),
                format!(
                    "{} {verb} no equation: add {equations}{why} under `equations`",
                    listed(&names)
                ),
            );
        }
    }

    fn leaf_value(&mut self, declared: Declared, span: Span, name: &str) -> Option<Value> {
        let Shape::Real { rows, cols } = declared.shape else {
            self.error(
                span,
                format!("table `{name}` can only be read with `lookup({name}, x)`"),
            );
            return None;
        };
        if declared.section == Section::Outputs {
            self.error(span, format!("output `{name}` is read before its equation"));
            return None;
        }
        let ids = (0..rows * cols)
            .map(|k| {
                let leaf = match declared.section {
                    Section::Parameters => Leaf::Param {
                        param: declared.offset,
                        element: k,
                    },
                    Section::Inputs => Leaf::Input(declared.offset + k),
                    Section::States => Leaf::State(declared.offset + k),
                    Section::Switches => Leaf::Switch(declared.offset + k),
                    Section::Samples => Leaf::Sample(declared.offset + k),
                    Section::Outputs => unreachable!("rejected above"),
                };
                self.graph.leaf(leaf)
            })
            .collect();
        Some(Value {
            rows,
            cols,
            ids,
            boolean: false,
        })
    }

    fn expr(&mut self, expr: &Expr) -> Option<Value> {
        match expr {
            Expr::Lit(lit) => match number(&lit.lit) {
                Some(x) => Some(Value::scalar(self.graph.constant(x))),
                None => {
                    self.error(lit.span(), "expected a number");
                    None
                }
            },
            Expr::Path(path) => {
                let Some(ident) = path.path.get_ident() else {
                    self.error(path.span(), "expected a name");
                    return None;
                };
                let name = key(ident);
                if let Some(v) = self.locals.get(&name) {
                    return Some(v.clone());
                }
                if self.poisoned.contains(&name) {
                    return None;
                }
                if let Scope::Function(function) = &self.scope {
                    // (Reported where the function is defined: not reached.)
                    if name == "PI" {
                        return Some(Value::scalar(self.graph.constant(std::f64::consts::PI)));
                    }
                    let message = format!("`{name}` is not an argument of `{function}`");
                    self.error(ident.span(), message);
                    return None;
                }
                let initial = self.scope == Scope::Initial;
                if let Some(&declared) = self.declared.get(&name) {
                    if initial && declared.section != Section::Parameters {
                        self.error(
                            ident.span(),
                            format!(
                                "an initial value can use parameters and numbers only: `{name}` \
                                 is declared under `{}`",
                                declared.section.keyword()
                            ),
                        );
                        return None;
                    }
                    return self.leaf_value(declared, ident.span(), &name);
                }
                // A size or the index of a `for`: a number.
                if let Some(&value) = self.consts.get(&name) {
                    return Some(Value::scalar(self.graph.constant(value as f64)));
                }
                match name.as_str() {
                    "t" if initial => {
                        self.error(
                            ident.span(),
                            "an initial value can use parameters and numbers only: `t` is the \
                             simulation time",
                        );
                        None
                    }
                    "t" => Some(Value::scalar(self.graph.leaf(Leaf::Time))),
                    "PI" => Some(Value::scalar(self.graph.constant(std::f64::consts::PI))),
                    _ if initial => {
                        self.error(
                            ident.span(),
                            format!(
                                "`{name}` is not declared: an initial value can use parameters \
                                 and numbers only"
                            ),
                        );
                        None
                    }
                    _ => {
                        self.error(
                            ident.span(),
                            format!(
                                "`{name}` is not declared: declare it under `parameters`, `inputs`, \
                                 `states`, `switches` or `samples`, or define it with `let {name} = ...;` before this line"
                            ),
                        );
                        None
                    }
                }
            }
            Expr::Paren(p) => self.expr(&p.expr),
            Expr::Group(g) => self.expr(&g.expr),
            Expr::Block(b) if b.block.stmts.len() == 1 => match &b.block.stmts[0] {
                syn::Stmt::Expr(e, None) => self.expr(e),
                other => {
                    self.error(other.span(), "expected an expression");
                    None
                }
            },
            Expr::Unary(u) => {
                let v = self.expr(&u.expr)?;
                match u.op {
                    UnOp::Neg(_) if !v.boolean => Some(self.map(&v, |g, a| g.neg(a))),
                    UnOp::Not(_) if v.boolean => Some(Value {
                        ids: vec![self.graph.not(v.ids[0])],
                        ..v
                    }),
                    _ => {
                        self.error(u.span(), "`-` applies to numbers and `!` to conditions");
                        None
                    }
                }
            }
            Expr::Binary(b) => self.binary(b),
            Expr::Index(index) => self.index(index),
            Expr::Array(array) => self.array(array),
            Expr::If(e) => self.if_expr(e),
            Expr::Call(call) => {
                let name = match &*call.func {
                    Expr::Path(p) => p.path.get_ident().cloned(),
                    _ => None,
                };
                let Some(name) = name else {
                    self.error(call.func.span(), "expected a function name");
                    return None;
                };
                let args: Vec<&Expr> = call.args.iter().collect();
                self.call(&name, &args)
            }
            Expr::MethodCall(m) => {
                let mut args: Vec<&Expr> = vec![&m.receiver];
                args.extend(m.args.iter());
                self.call(&m.method, &args)
            }
            other => {
                self.error(
                    other.span(),
                    "this kind of expression is not supported in equations",
                );
                None
            }
        }
    }

    fn map(&mut self, v: &Value, mut f: impl FnMut(&mut Graph, Id) -> Id) -> Value {
        Value {
            ids: v.ids.iter().map(|&a| f(&mut self.graph, a)).collect(),
            ..v.clone()
        }
    }

    /// Element-wise combination of two values of the same shape (a scalar broadcasts
    /// when `broadcast`).
    fn zip(
        &mut self,
        span: Span,
        a: &Value,
        b: &Value,
        op: &str,
        broadcast: bool,
        mut f: impl FnMut(&mut Graph, Id, Id) -> Id,
    ) -> Option<Value> {
        if a.boolean || b.boolean {
            self.error(span, format!("`{op}` needs numbers, found a condition"));
            return None;
        }
        let same = (a.rows, a.cols) == (b.rows, b.cols);
        if same {
            let ids = a
                .ids
                .iter()
                .zip(&b.ids)
                .map(|(&x, &y)| f(&mut self.graph, x, y))
                .collect();
            return Some(Value { ids, ..a.clone() });
        }
        if broadcast && (a.is_scalar() || b.is_scalar()) {
            let (big, scalar_first) = if a.is_scalar() { (b, true) } else { (a, false) };
            let s = if scalar_first { a.ids[0] } else { b.ids[0] };
            let ids = big
                .ids
                .iter()
                .map(|&x| {
                    if scalar_first {
                        f(&mut self.graph, s, x)
                    } else {
                        f(&mut self.graph, x, s)
                    }
                })
                .collect();
            return Some(Value { ids, ..big.clone() });
        }
        self.error(
            span,
            format!("shape mismatch: {} {op} {}", a.shape(), b.shape()),
        );
        None
    }

    fn binary(&mut self, b: &syn::ExprBinary) -> Option<Value> {
        let (l, r) = (self.expr(&b.left), self.expr(&b.right));
        let (l, r) = (l?, r?);
        let span = b.span();
        match b.op {
            BinOp::Add(_) => self.zip(span, &l, &r, "+", false, |g, x, y| g.add(x, y)),
            BinOp::Sub(_) => self.zip(span, &l, &r, "-", false, |g, x, y| g.sub(x, y)),
            BinOp::Mul(_) => self.multiply(span, &l, &r),
            BinOp::Div(_) => {
                if !r.is_scalar() {
                    self.error(
                        span,
                        format!("can only divide by a scalar, found {}", r.shape()),
                    );
                    return None;
                }
                self.zip(span, &l, &r, "/", true, |g, x, y| g.div(x, y))
            }
            BinOp::Lt(_)
            | BinOp::Le(_)
            | BinOp::Gt(_)
            | BinOp::Ge(_)
            | BinOp::Eq(_)
            | BinOp::Ne(_) => {
                let op = match b.op {
                    BinOp::Lt(_) => Cmp::Lt,
                    BinOp::Le(_) => Cmp::Le,
                    BinOp::Gt(_) => Cmp::Gt,
                    BinOp::Ge(_) => Cmp::Ge,
                    BinOp::Eq(_) => Cmp::Eq,
                    _ => Cmp::Ne,
                };
                if !l.is_scalar() || !r.is_scalar() || l.boolean || r.boolean {
                    self.error(
                        span,
                        format!(
                            "comparisons need two scalars, found {} and {}",
                            l.shape(),
                            r.shape()
                        ),
                    );
                    return None;
                }
                Some(Value {
                    boolean: true,
                    ..Value::scalar(self.graph.cmp(op, l.ids[0], r.ids[0]))
                })
            }
            BinOp::And(_) | BinOp::Or(_) => {
                if !l.boolean || !r.boolean {
                    self.error(span, "`&&` and `||` need conditions on both sides");
                    return None;
                }
                let id = if matches!(b.op, BinOp::And(_)) {
                    self.graph.and(l.ids[0], r.ids[0])
                } else {
                    self.graph.or(l.ids[0], r.ids[0])
                };
                Some(Value {
                    boolean: true,
                    ..Value::scalar(id)
                })
            }
            _ => {
                self.error(
                    b.op.span(),
                    "unsupported operator: use + - * / comparisons && ||",
                );
                None
            }
        }
    }

    /// Scalar times anything, or the matrix product (vectors are columns).
    fn multiply(&mut self, span: Span, a: &Value, b: &Value) -> Option<Value> {
        if a.is_scalar() || b.is_scalar() {
            return self.zip(span, a, b, "*", true, |g, x, y| g.mul(x, y));
        }
        if a.boolean || b.boolean || a.cols != b.rows {
            self.error(
                span,
                format!(
                    "shape mismatch: {} * {} (for the element-wise or dot product of vectors use `dot(a, b)`)",
                    a.shape(),
                    b.shape()
                ),
            );
            return None;
        }
        let mut ids = Vec::with_capacity(a.rows * b.cols);
        for i in 0..a.rows {
            for j in 0..b.cols {
                let mut sum = self.graph.constant(0.0);
                for k in 0..a.cols {
                    let p = self.graph.mul(a.ids[i * a.cols + k], b.ids[k * b.cols + j]);
                    sum = self.graph.add(sum, p);
                }
                ids.push(sum);
            }
        }
        Some(Value {
            rows: a.rows,
            cols: b.cols,
            ids,
            boolean: false,
        })
    }

    fn index(&mut self, index: &syn::ExprIndex) -> Option<Value> {
        let base = self.expr(&index.expr)?;
        if base.boolean {
            self.error(index.expr.span(), "a condition cannot be indexed");
            return None;
        }
        let k = self.index_value(&index.index)?;
        if k < 0 || k as usize >= base.rows {
            self.error(
                index.index.span(),
                format!(
                    "index {k} is out of range for {} (indices start at 0)",
                    base.shape()
                ),
            );
            return None;
        }
        // A matrix row becomes a vector, so `m[i][j]` reads element (i, j).
        let k = k as usize;
        let ids = base.ids[k * base.cols..(k + 1) * base.cols].to_vec();
        Some(Value {
            rows: base.cols,
            cols: 1,
            ids,
            boolean: false,
        })
    }

    fn array(&mut self, array: &syn::ExprArray) -> Option<Value> {
        let elements: Vec<Option<Value>> = array.elems.iter().map(|e| self.expr(e)).collect();
        let elements: Vec<Value> = elements.into_iter().collect::<Option<_>>()?;
        let Some(first) = elements.first() else {
            self.error(array.span(), "an empty array has no shape");
            return None;
        };
        if first.cols != 1
            || elements
                .iter()
                .any(|e| (e.rows, e.cols) != (first.rows, 1) || e.boolean)
        {
            self.error(array.span(), "array elements must all be scalars, or all vectors of one length (the rows of a matrix)");
            return None;
        }
        let (rows, cols) = if first.rows == 1 {
            (elements.len(), 1)
        } else {
            (elements.len(), first.rows)
        };
        Some(Value {
            rows,
            cols,
            ids: elements.into_iter().flat_map(|e| e.ids).collect(),
            boolean: false,
        })
    }

    fn if_expr(&mut self, e: &syn::ExprIf) -> Option<Value> {
        let cond = self.expr(&e.cond);
        let then = self.block_value(&e.then_branch);
        let otherwise = match &e.else_branch {
            Some((_, other)) => self.expr(other),
            None => {
                self.error(e.span(), "an `if` in an equation needs an `else` branch");
                None
            }
        };
        let (cond, then, otherwise) = (cond?, then?, otherwise?);
        if !cond.boolean {
            self.error(e.cond.span(), "expected a condition such as `x > 0.0`");
            return None;
        }
        let c = cond.ids[0];
        self.zip(e.span(), &then, &otherwise, "if/else", false, |g, a, b| {
            g.select(c, a, b)
        })
    }

    fn block_value(&mut self, block: &syn::Block) -> Option<Value> {
        match block.stmts.as_slice() {
            [syn::Stmt::Expr(e, None)] => self.expr(e),
            _ => {
                self.error(block.span(), "a branch must be a single expression");
                None
            }
        }
    }

    fn call(&mut self, name: &Ident, args: &[&Expr]) -> Option<Value> {
        let fname = key(name);
        let component = self.component;
        if let Some(function) = component.library.find(&fname) {
            return self.inline(name, function, args);
        }
        let unary = match fname.as_str() {
            "sin" => Some(Func::Sin),
            "cos" => Some(Func::Cos),
            "tan" => Some(Func::Tan),
            "asin" => Some(Func::Asin),
            "acos" => Some(Func::Acos),
            "atan" => Some(Func::Atan),
            "sqrt" => Some(Func::Sqrt),
            "exp" => Some(Func::Exp),
            "ln" => Some(Func::Ln),
            "abs" => Some(Func::Abs),
            _ => None,
        };
        let binary = match fname.as_str() {
            "atan2" => Some(Func2::Atan2),
            "hypot" => Some(Func2::Hypot),
            "powf" => Some(Func2::Powf),
            "min" => Some(Func2::Min),
            "max" => Some(Func2::Max),
            _ => None,
        };
        let arity = match fname.as_str() {
            // `normal()` draws from the instance's stream, `normal(k)` from its lane k.
            "normal" | "uniform" if args.len() == 1 => 1,
            "normal" | "uniform" => 0,
            "rising" | "falling" => 1,
            _ if unary.is_some() => 1,
            "norm" | "sum" | "transpose" | "det" | "inv" => 1,
            _ if binary.is_some() => 2,
            "powi" | "dot" | "cross" | "qmul" | "lookup" | "solve" => 2,
            "lookup2" => 3,
            _ => {
                let message = crate::library::unknown_function(&fname, &component.library);
                self.error(name.span(), message);
                return None;
            }
        };
        if matches!(fname.as_str(), "normal" | "uniform") && args.len() > 1 {
            self.error(
                name.span(),
                format!(
                    "`{fname}` takes no argument (the instance's stream) or one, a lane \
                     (`{fname}(k)`); {} given",
                    args.len()
                ),
            );
            return None;
        }
        if args.len() != arity {
            self.error(
                name.span(),
                format!("`{fname}` takes {arity} argument(s), {} given", args.len()),
            );
            return None;
        }
        match fname.as_str() {
            "lookup" | "lookup2" => return self.lookup(name, args),
            "normal" | "uniform" => {
                let draw = if fname == "normal" {
                    Draw::Normal
                } else {
                    Draw::Uniform
                };
                let lane = match args.first() {
                    Some(lane) => Some(self.lane(lane)?),
                    None => None,
                };
                return Some(Value::scalar(self.graph.draw(draw, lane)));
            }
            "rising" | "falling" => {
                self.error(
                    name.span(),
                    format!(
                        "`{fname}(...)` gives the direction of a crossing: it can only be the whole \
                         right side of `crossing(switch) = {fname}(...);`"
                    ),
                );
                return None;
            }
            _ => {}
        }
        if fname == "powi" {
            let base = self.expr(args[0])?;
            if base.boolean {
                self.error(args[0].span(), "`powi` needs a number, found a condition");
                return None;
            }
            let n = match args[1] {
                Expr::Lit(syn::ExprLit {
                    lit: Lit::Int(i), ..
                }) => i.base10_parse::<i32>().ok(),
                Expr::Unary(syn::ExprUnary {
                    op: UnOp::Neg(_),
                    expr,
                    ..
                }) => match &**expr {
                    Expr::Lit(syn::ExprLit {
                        lit: Lit::Int(i), ..
                    }) => i.base10_parse::<i32>().ok().map(|n| -n),
                    _ => None,
                },
                _ => None,
            };
            let Some(n) = n else {
                self.error(
                    args[1].span(),
                    "the exponent of `powi` must be an integer literal",
                );
                return None;
            };
            return Some(self.map(&base, |g, a| g.powi(a, n)));
        }
        let values: Vec<Option<Value>> = args.iter().map(|a| self.expr(a)).collect();
        let values: Vec<Value> = values.into_iter().collect::<Option<_>>()?;
        if values.iter().any(|v| v.boolean) {
            self.error(
                name.span(),
                format!("`{fname}` needs numbers, found a condition"),
            );
            return None;
        }
        let span = name.span();
        if let Some(f) = unary {
            return Some(self.map(&values[0], |g, a| g.call(f, a)));
        }
        if let Some(f) = binary {
            return self.zip(span, &values[0], &values[1], &fname, true, |g, a, b| {
                g.call2(f, a, b)
            });
        }
        let vector = |v: &Value, n: Option<usize>| v.cols == 1 && n.is_none_or(|n| v.rows == n);
        match fname.as_str() {
            "sum" => {
                let zero = self.graph.constant(0.0);
                let id = values[0]
                    .ids
                    .iter()
                    .fold(zero, |acc, &x| self.graph.add(acc, x));
                Some(Value::scalar(id))
            }
            "transpose" => {
                let v = &values[0];
                let ids = (0..v.cols)
                    .flat_map(|j| (0..v.rows).map(move |i| v.ids[i * v.cols + j]))
                    .collect();
                Some(Value {
                    rows: v.cols,
                    cols: v.rows,
                    ids,
                    boolean: false,
                })
            }
            "norm" if vector(&values[0], None) => {
                let squares = self.map(&values[0], |g, a| g.powi(a, 2));
                let zero = self.graph.constant(0.0);
                let total = squares
                    .ids
                    .iter()
                    .fold(zero, |acc, &x| self.graph.add(acc, x));
                Some(Value::scalar(self.graph.call(Func::Sqrt, total)))
            }
            "dot" if vector(&values[0], None) && vector(&values[1], Some(values[0].rows)) => {
                let products =
                    self.zip(span, &values[0], &values[1], "dot", false, |g, a, b| {
                        g.mul(a, b)
                    })?;
                let zero = self.graph.constant(0.0);
                let id = products
                    .ids
                    .iter()
                    .fold(zero, |acc, &x| self.graph.add(acc, x));
                Some(Value::scalar(id))
            }
            "cross" if vector(&values[0], Some(3)) && vector(&values[1], Some(3)) => {
                let (a, b) = (&values[0].ids, &values[1].ids);
                let mut component = |i: usize, j: usize| {
                    let p = self.graph.mul(a[i], b[j]);
                    let q = self.graph.mul(a[j], b[i]);
                    self.graph.sub(p, q)
                };
                let ids = vec![component(1, 2), component(2, 0), component(0, 1)];
                Some(Value {
                    rows: 3,
                    cols: 1,
                    ids,
                    boolean: false,
                })
            }
            "qmul" if vector(&values[0], Some(4)) && vector(&values[1], Some(4)) => {
                Some(self.quaternion_product(&values[0].ids, &values[1].ids))
            }
            "det" | "inv" | "solve" => self.small_matrix(&fname, args, &values),
            _ => {
                let shapes: Vec<String> = values.iter().map(Value::shape).collect();
                self.error(
                    span,
                    format!(
                        "`{fname}` does not take {} (norm/dot: vectors; cross: 3-vectors; qmul: 4-vector quaternions)",
                        shapes.join(" and ")
                    ),
                );
                None
            }
        }
    }

    /// `det(m)`, `inv(m)` and `solve(a, b)` of a 1x1, 2x2 or 3x3 matrix, written out
    /// with cofactors: `inv(m) = adj(m) / det(m)`, `solve(a, b) = (adj(a) b) / det(a)`.
    fn small_matrix(&mut self, fname: &str, args: &[&Expr], values: &[Value]) -> Option<Value> {
        let m = &values[0];
        let square = if m.rows != m.cols {
            self.error(
                args[0].span(),
                format!(
                    "`{fname}` needs a square matrix (1x1, 2x2 or 3x3), found {}",
                    m.shape()
                ),
            );
            false
        } else if m.rows > 3 {
            self.error(
                args[0].span(),
                format!(
                    "`{fname}` is written out by cofactors for 1x1, 2x2 and 3x3 matrices, found {}",
                    m.shape()
                ),
            );
            false
        } else {
            true
        };
        let rhs = values.get(1);
        if let Some(b) = rhs {
            // As `inv(a) * b`: a scalar `a` divides any `b`.
            if square && m.rows > 1 && b.rows != m.rows {
                self.error(
                    args[1].span(),
                    format!(
                        "`solve(a, b)` needs b with {} rows, as a is {}, but b is {}",
                        m.rows,
                        m.shape(),
                        b.shape()
                    ),
                );
                return None;
            }
        }
        if !square {
            return None;
        }
        let n = m.rows;
        let (cofactors, det) = self.cofactors(&m.ids, n);
        match (fname, rhs) {
            ("det", _) => Some(Value::scalar(det)),
            ("inv", _) => {
                let ids = (0..n * n)
                    .map(|k| self.graph.div(cofactors[(k % n) * n + k / n], det))
                    .collect();
                Some(Value { ids, ..m.clone() })
            }
            (_, Some(b)) if n == 1 => Some(self.map(b, |g, x| g.div(x, det))),
            (_, Some(b)) => {
                // x[i][c] = sum_j adj[i][j] b[j][c] / det, adj[i][j] = C[j][i]
                let mut ids = Vec::with_capacity(b.ids.len());
                for i in 0..n {
                    for c in 0..b.cols {
                        let mut sum = self.graph.constant(0.0);
                        for j in 0..n {
                            let p = self.graph.mul(cofactors[j * n + i], b.ids[j * b.cols + c]);
                            sum = self.graph.add(sum, p);
                        }
                        ids.push(self.graph.div(sum, det));
                    }
                }
                Some(Value { ids, ..b.clone() })
            }
            _ => unreachable!("solve has two arguments"),
        }
    }

    /// The signed cofactors `C[i][j]` (row-major) of an n x n matrix (n <= 3) and its
    /// determinant, expanded along the first row.
    fn cofactors(&mut self, m: &[Id], n: usize) -> (Vec<Id>, Id) {
        let g = &mut self.graph;
        match n {
            1 => (vec![g.constant(1.0)], m[0]),
            2 => {
                let (a, b, c, d) = (m[0], m[1], m[2], m[3]);
                let (nb, nc) = (g.neg(b), g.neg(c));
                let (ad, bc) = (g.mul(a, d), g.mul(b, c));
                (vec![d, nc, nb, a], g.sub(ad, bc))
            }
            _ => {
                // With cyclic indices the 2x2 minors carry their signs.
                let at = |i: usize, j: usize| m[(i % 3) * 3 + j % 3];
                let mut cofactors = Vec::with_capacity(9);
                for i in 0..3 {
                    for j in 0..3 {
                        let p = g.mul(at(i + 1, j + 1), at(i + 2, j + 2));
                        let q = g.mul(at(i + 1, j + 2), at(i + 2, j + 1));
                        cofactors.push(g.sub(p, q));
                    }
                }
                let mut det = g.constant(0.0);
                for j in 0..3 {
                    let term = g.mul(m[j], cofactors[j]);
                    det = g.add(det, term);
                }
                (cofactors, det)
            }
        }
    }

    /// Hamilton product of scalar-first quaternions.
    fn quaternion_product(&mut self, p: &[Id], q: &[Id]) -> Value {
        // (p0 q0 - pv.qv, p0 qv + q0 pv + pv x qv)
        const SIGNS: [[(usize, usize, f64); 4]; 4] = [
            [(0, 0, 1.0), (1, 1, -1.0), (2, 2, -1.0), (3, 3, -1.0)],
            [(0, 1, 1.0), (1, 0, 1.0), (2, 3, 1.0), (3, 2, -1.0)],
            [(0, 2, 1.0), (2, 0, 1.0), (3, 1, 1.0), (1, 3, -1.0)],
            [(0, 3, 1.0), (3, 0, 1.0), (1, 2, 1.0), (2, 1, -1.0)],
        ];
        let ids = SIGNS
            .iter()
            .map(|terms| {
                let mut sum = self.graph.constant(0.0);
                for &(i, j, sign) in terms {
                    let product = self.graph.mul(p[i], q[j]);
                    sum = if sign > 0.0 {
                        self.graph.add(sum, product)
                    } else {
                        self.graph.sub(sum, product)
                    };
                }
                sum
            })
            .collect();
        Value {
            rows: 4,
            cols: 1,
            ids,
            boolean: false,
        }
    }

    /// `lookup(table, x)` on a `Table<C>`, `lookup2(table, x1, x2)` on a `Table2<N>`:
    /// every function of the table at the point, as a vector.
    fn lookup(&mut self, name: &Ident, args: &[&Expr]) -> Option<Value> {
        let two = key(name) == "lookup2";
        match &self.scope {
            Scope::Equations => {}
            Scope::Initial => {
                self.error(
                    name.span(),
                    format!(
                        "an initial value can use parameters and numbers only: `{name}` reads a \
                         table, whose values are not known at compile time (where the initial \
                         values at the defaults are computed)"
                    ),
                );
                return None;
            }
            // (Reported where the function is defined: not reached.)
            Scope::Function(function) => {
                let message = format!("`{function}` cannot read a table");
                self.error(name.span(), message);
                return None;
            }
        }
        let table = match args[0] {
            Expr::Path(p) => p
                .path
                .get_ident()
                .and_then(|i| self.declared.get(&key(i)).copied()),
            _ => None,
        };
        let (offset, functions) = match (table, two) {
            (
                Some(Declared {
                    shape: Shape::Table { cols },
                    offset,
                    ..
                }),
                false,
            ) => (offset, cols - 1),
            (
                Some(Declared {
                    shape: Shape::Table2 { functions },
                    offset,
                    ..
                }),
                true,
            ) => (offset, functions),
            _ => {
                let expected = if two {
                    "`lookup2` must be a `Table2<N>`"
                } else {
                    "`lookup` must be a `Table<C>`"
                };
                self.error(
                    args[0].span(),
                    format!("the first argument of {expected} parameter"),
                );
                return None;
            }
        };
        let mut points = Vec::new();
        for arg in &args[1..] {
            let v = self.expr(arg)?;
            if !v.is_scalar() || v.boolean {
                self.error(
                    arg.span(),
                    format!(
                        "`{name}` needs scalar independent variables, found {}",
                        v.shape()
                    ),
                );
                return None;
            }
            points.push(v.ids[0]);
        }
        let ids = (1..=functions)
            .map(|col| match points[..] {
                [x] => self.graph.lookup(offset, col, x),
                [x1, x2] => self.graph.lookup2(offset, col, x1, x2),
                _ => unreachable!("arity checked by the caller"),
            })
            .collect();
        Some(Value {
            rows: functions,
            cols: 1,
            ids,
            boolean: false,
        })
    }
}

/// The slots an equation of `kind` (`der`, `crossing`, `update`, `output`) fills.
fn slots_of<'t>(targets: &'t mut Targets, kind: &str, section: Section) -> &'t mut Vec<Option<Id>> {
    match (kind, section) {
        ("der", _) => &mut targets.derivatives,
        ("crossing", _) => &mut targets.crossings,
        ("output", _) => &mut targets.outputs,
        (_, Section::Samples) => &mut targets.sample_updates,
        _ => &mut targets.updates,
    }
}

/// The whole value of an item once every element has been given.
fn assigned_value(declared: Declared, slots: &[Option<Id>]) -> Option<Value> {
    let Shape::Real { rows, cols } = declared.shape else {
        return None;
    };
    let ids = slots[declared.offset..declared.offset + rows * cols]
        .iter()
        .copied()
        .collect::<Option<Vec<Id>>>()?;
    Some(Value {
        rows,
        cols,
        ids,
        boolean: false,
    })
}

/// Element `k` (flat, row-major) of an item with `cols` columns: `y[2]`, `m[1][0]`.
fn element_label(name: &str, cols: usize, k: usize) -> String {
    if cols == 1 {
        format!("{name}[{k}]")
    } else {
        format!("{name}[{}][{}]", k / cols, k % cols)
    }
}

/// What is given twice: the target as written when all of it is, else the first
/// element given before.
fn taken_label(target: &Target, taken: &[usize], name: &Ident) -> String {
    if taken.len() == target.slots.len() {
        return target.label.clone();
    }
    let Shape::Real { cols, .. } = target.declared.shape else {
        return target.label.clone();
    };
    element_label(&name.to_string(), cols, taken[0] - target.declared.offset)
}

/// `` `a` ``, `` `a` and `b` ``, `` `a`, `b` and `c` `` (at most eight, then a count).
fn listed(names: &[String]) -> String {
    let quoted: Vec<String> = names.iter().take(8).map(|n| format!("`{n}`")).collect();
    match (quoted.len(), names.len()) {
        (_, n) if n > 8 => format!("{} and {} more", quoted.join(", "), n - 8),
        (1, _) => quoted[0].clone(),
        (k, _) => format!("{} and {}", quoted[..k - 1].join(", "), quoted[k - 1]),
    }
}

pub fn number(lit: &Lit) -> Option<f64> {
    match lit {
        Lit::Float(f) => f.base10_parse().ok(),
        Lit::Int(i) => i.base10_parse::<i64>().ok().map(|v| v as f64),
        _ => None,
    }
}

/// The flat, row-major default of an item: a number broadcasts, an array literal gives
/// every element; tables take rows `[[x, y1, ...], ...]`.
/// An item's default values, one per scalar: zeros where it has no default (or one
/// that does not parse, which its own component reports).
pub fn item_defaults(item: &Item) -> Vec<f64> {
    let mut values = match &item.default {
        Some(d) => default_values(item, d).unwrap_or_default(),
        None => Vec::new(),
    };
    values.resize(item.shape.len(), 0.0);
    values
}

pub fn default_values(item: &Item, default: &Expr) -> syn::Result<Vec<f64>> {
    let values = constant_array(default)?;
    let expected = match item.shape {
        Shape::Real { rows, cols } => {
            if values.len() == 1 {
                return Ok(vec![values[0]; rows * cols]);
            }
            rows * cols
        }
        Shape::Table2 { .. } => {
            return Err(syn::Error::new_spanned(
                default,
                "a `Table2<N>` takes its data at run time (`set_parameter` or an `.ax` file), not a default",
            ))
        }
        Shape::Table { cols } => {
            if values.len() % cols != 0 || values.is_empty() {
                return Err(syn::Error::new_spanned(
                    default,
                    format!("a `Table<{cols}>` default needs rows of {cols} values"),
                ));
            }
            return Ok(values);
        }
    };
    if values.len() != expected {
        return Err(syn::Error::new_spanned(
            default,
            format!(
                "`{}` has {expected} elements but the default gives {}",
                item.name,
                values.len()
            ),
        ));
    }
    Ok(values)
}

fn constant_array(expr: &Expr) -> syn::Result<Vec<f64>> {
    match expr {
        Expr::Lit(lit) => number(&lit.lit)
            .map(|v| vec![v])
            .ok_or_else(|| syn::Error::new_spanned(expr, "expected a number")),
        Expr::Unary(syn::ExprUnary {
            op: UnOp::Neg(_),
            expr: inner,
            ..
        }) => Ok(constant_array(inner)?.into_iter().map(|v| -v).collect()),
        Expr::Array(array) => {
            let mut values = Vec::new();
            for e in &array.elems {
                values.extend(constant_array(e)?);
            }
            Ok(values)
        }
        Expr::Paren(p) => constant_array(&p.expr),
        _ => Err(syn::Error::new_spanned(
            expr,
            "a default must be a number or an array of numbers",
        )),
    }
}
