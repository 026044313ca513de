//! The typed syntax of a `component!` declaration, keeping the syn nodes for spans.
//!
//! ```text
//! /// doc
//! pub struct Name {
//!     code "LL";                                  // optional EASY5 code
//!     parameters { /// doc
//!                  mas: f64 [kg] = 288460.0 where > 0.0, // optional range
//!                  eul: i64 [-] = 6 where 1..=12,        // an integer parameter
//!                  axs: i64 [-] = 3 where in [1, 2, 3], ... }
//!     inputs     { wm: [f64; 3] [m/s] = 0.0, ... }
//!     states     { st: [f64; 4] [-] = 0.0, ... }
//!     switches   { sw: f64 [-] = 0.0, ... }
//!     samples(tau) { d: f64 [-] = 0.0, ... }      // or samples(tau, offset); one at most
//!     outputs    { du: f64 [m/s], ... }
//!     equations  { let a = ...; let (b, c) = (..., ...); der(st) = ...; du = ...;
//!                  crossing(sw) = rising(t - 1.0); // or falling(...), or plain
//!                  update(sw) = ...; reset(st, sw) = ...;
//!                  update(d) = 0.5 * d + 0.1 * normal(); }
//! }
//!
//! /// sizes: one `impl Component` per N in the range (per combination, at most 64)
//! pub struct Name<const N: usize> where N in 1..=12 {
//!     parameters { tau: [f64; N] [s] = 1.0,          // lengths may use the sizes
//!                  fun: Table<{N + 1}> [-], }         // `{...}`: + - * / % of sizes
//!     inputs     { u: [f64; N] [-] = 0.0, }          // `[[f64; 3]; N]`, `[f64; {N + 1}]`
//!     states     { x: [f64; N] [-] = 0.0, }
//!     outputs    { y: [f64; N] [-], }
//!     equations  { for i in 0..N {                    // unrolled; bounds known at compile time
//!                      let e = u[i] - x[i];           // one iteration's `let`
//!                      der(x[i]) = e / tau[i];        // an element: `y[i]`, `update(d[i])`,
//!                      y[i] = lookup(fun, x[i])[i];   // `crossing(sw[i])`, `reset(x[i], sw[i])`
//!                  } }
//! }
//! ```
//!
//! A sized item keeps its declared type in [`Item::spec`]; [`Component::instance`]
//! gives it the shape of one set of sizes, and lowering reads the sizes (and the
//! indices of `for`s) as integer constants.

use proc_macro2::{Span, TokenStream};
use syn::parse::{Parse, ParseStream};
use syn::{braced, bracketed, Attribute, Expr, Ident, LitStr, Token, Visibility};

/// Which section an item was declared in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Section {
    Parameters,
    Inputs,
    States,
    Switches,
    Samples,
    Outputs,
}

impl Section {
    pub fn keyword(self) -> &'static str {
        match self {
            Section::Parameters => "parameters",
            Section::Inputs => "inputs",
            Section::States => "states",
            Section::Switches => "switches",
            Section::Samples => "samples",
            Section::Outputs => "outputs",
        }
    }
}

/// Declared type of an item.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shape {
    /// rows x cols of f64 (1 x 1 scalar, n x 1 vector).
    Real { rows: usize, cols: usize },
    /// A runtime-sized table (rows) with a fixed number of columns, the first being
    /// the independent variable (parameters only).
    Table { cols: usize },
    /// A runtime-sized 2-D grid with a fixed number of functions (parameters only).
    Table2 { functions: usize },
}

impl Shape {
    pub fn len(self) -> usize {
        match self {
            Shape::Real { rows, cols } => rows * cols,
            Shape::Table { .. } | Shape::Table2 { .. } => 0,
        }
    }
}

#[derive(Clone)]
pub struct Item {
    pub docs: Vec<String>,
    pub name: Ident,
    /// The shape; for an item sized by the component's sizes, the shape at the sizes
    /// of an instance (see [`Component::instance`]).
    pub shape: Shape,
    /// The declared type when its lengths use the sizes (`[f64; N]`, `Table<{N + 1}>`).
    pub spec: Option<ShapeSpec>,
    /// How a sized parameter is stored in the (generic) struct.
    pub storage: Storage,
    pub shape_span: Span,
    pub unit: String,
    pub default: Option<Expr>,
    /// `#[frozen]`: left out of linear analysis (states and sample states only).
    pub frozen: bool,
    /// Declared `i64` (a scalar parameter): stored as an integer, read as a number.
    pub integer: bool,
    /// `where ...` after the default: the values `set_parameter` accepts.
    pub range: Option<Range>,
    /// In a flattened model (`crate::flatten`): the item's name as ports show it
    /// (`rb.mass`, `en[2].tmx`), and for a parameter the field of the part holding it
    /// (`rb`, `en[2]`), so that it is read as `self.rb.mass`.
    pub label: Option<String>,
    pub owner: Option<TokenStream>,
}

/// An item of a flattened model fixed at compile time.
#[derive(Clone)]
pub struct FixedItem {
    pub path: String,
    pub values: Vec<f64>,
    /// A parameter (else an input) of its part.
    pub parameter: bool,
}

/// A length in a declared type: a number, or an expression of the sizes (`N`,
/// `{N + 1}`), known once the sizes are.
#[derive(Clone)]
pub enum Dim {
    Known(usize),
    Sized(Expr),
}

/// A declared type whose lengths may use the sizes of the component.
#[derive(Clone)]
pub enum ShapeSpec {
    /// `f64`, `[f64; a]` or `[[f64; b]; a]`: the array lengths, outermost first.
    Real(Vec<Dim>),
    /// `Table<c>`.
    Table(Dim),
    /// `Table2<f>`.
    Table2(Dim),
}

impl ShapeSpec {
    pub fn is_sized(&self) -> bool {
        let dims: &[Dim] = match self {
            ShapeSpec::Real(dims) => dims,
            ShapeSpec::Table(d) | ShapeSpec::Table2(d) => std::slice::from_ref(d),
        };
        dims.iter().any(|d| matches!(d, Dim::Sized(_)))
    }

    /// The shape with the sizes given by `env` (and the storage of a sized parameter);
    /// `component` names the component in messages.
    pub fn resolve(&self, env: &Sizes, component: &Ident) -> syn::Result<(Shape, Storage)> {
        let len = |dim: &Dim| -> syn::Result<usize> {
            match dim {
                Dim::Known(n) => Ok(*n),
                Dim::Sized(expr) => match const_int(expr, &|name| env.get(name).copied()) {
                    Ok(n) if n >= 0 => Ok(n as usize),
                    Ok(n) => Err(syn::Error::new_spanned(
                        expr,
                        format!("this length is {n}: a length cannot be negative"),
                    )),
                    Err(ConstError::Unknown(name)) if env.is_empty() => Err(syn::Error::new(
                        name.span(),
                        format!(
                            "`{name}` is not a size of `{component}`: declare it, \
                             `struct {component}<const {name}: usize> where {name} in 1..=12`, \
                             or give a number"
                        ),
                    )),
                    Err(ConstError::Unknown(name)) => {
                        let mut sizes: Vec<String> = env.keys().map(|k| format!("`{k}`")).collect();
                        sizes.sort();
                        Err(syn::Error::new(
                            name.span(),
                            format!(
                                "`{name}` is not a size of `{component}`, whose sizes are {}",
                                sizes.join(", ")
                            ),
                        ))
                    }
                    Err(e) => Err(e.error(
                        env,
                        "a length is an integer literal, a size (`N`) or `{...}` of them with + - * /",
                    )),
                },
            }
        };
        Ok(match self {
            ShapeSpec::Real(dims) => match &dims[..] {
                [] => (Shape::Real { rows: 1, cols: 1 }, Storage::Plain),
                [a] => (
                    Shape::Real {
                        rows: len(a)?,
                        cols: 1,
                    },
                    Storage::Array,
                ),
                [a, b] => {
                    let (rows, cols) = (len(a)?, len(b)?);
                    let shape = if cols == 1 {
                        Shape::Real { rows, cols: 1 }
                    } else {
                        Shape::Real { rows, cols }
                    };
                    (shape, Storage::Nested { cols })
                }
                _ => unreachable!("three dimensions are refused by the parser"),
            },
            ShapeSpec::Table(c) => (Shape::Table { cols: len(c)? }, Storage::Plain),
            ShapeSpec::Table2(f) => (Shape::Table2 { functions: len(f)? }, Storage::Plain),
        })
    }
}

/// How a parameter sized by the component's sizes is stored: as declared (`[f64; N]`
/// stays an array when N is 1), where an unsized `[f64; 1]` is an `f64`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Storage {
    /// As the shape says (every unsized item, and sized tables).
    Plain,
    /// `[f64; n]`: element `k` is `[k]`.
    Array,
    /// `[[f64; cols]; rows]`: element `k` is `[k / cols][k % cols]`.
    Nested { cols: usize },
}

/// The values of the sizes (and of the indices of enclosing `for`s), by name.
pub type Sizes = std::collections::HashMap<String, i64>;

/// Why an integer expression has no value at compile time.
pub enum ConstError {
    /// A name that is not a size (or a `for` index).
    Unknown(Ident),
    /// Something that is not an integer expression.
    Other(Span),
    /// Overflow or division by zero.
    Arithmetic(Span),
}

impl ConstError {
    /// The error, with `what` saying what the expression may be.
    pub fn error(&self, env: &Sizes, what: &str) -> syn::Error {
        match self {
            ConstError::Unknown(name) => {
                let known: Vec<String> = {
                    let mut k: Vec<&String> = env.keys().collect();
                    k.sort();
                    k.iter().map(|n| format!("`{n}`")).collect()
                };
                let known = if known.is_empty() {
                    "there are none here".to_string()
                } else {
                    format!("known here: {}", known.join(", "))
                };
                syn::Error::new(
                    name.span(),
                    format!("`{name}` is not known at compile time: {what} ({known})"),
                )
            }
            ConstError::Other(span) => {
                syn::Error::new(*span, format!("expected an integer: {what}"))
            }
            ConstError::Arithmetic(span) => {
                syn::Error::new(*span, "this overflows or divides by zero")
            }
        }
    }
}

/// The value of an integer expression of literals and the names of `env`, with
/// `+ - * / %` and parentheses (`N`, `{N + 1}`, `i - 1`, `2 * N`).
pub fn const_int(expr: &Expr, env: &dyn Fn(&str) -> Option<i64>) -> Result<i64, ConstError> {
    use syn::spanned::Spanned;
    match expr {
        Expr::Lit(syn::ExprLit {
            lit: syn::Lit::Int(i),
            ..
        }) => i
            .base10_parse::<i64>()
            .map_err(|_| ConstError::Arithmetic(i.span())),
        Expr::Path(p) => match p.path.get_ident() {
            Some(ident) => env(&key(ident)).ok_or_else(|| ConstError::Unknown(ident.clone())),
            None => Err(ConstError::Other(p.span())),
        },
        Expr::Paren(p) => const_int(&p.expr, env),
        Expr::Group(g) => const_int(&g.expr, env),
        Expr::Block(b) if b.block.stmts.len() == 1 => match &b.block.stmts[0] {
            syn::Stmt::Expr(e, None) => const_int(e, env),
            other => Err(ConstError::Other(other.span())),
        },
        Expr::Unary(syn::ExprUnary {
            op: syn::UnOp::Neg(_),
            expr: inner,
            ..
        }) => const_int(inner, env)?
            .checked_neg()
            .ok_or_else(|| ConstError::Arithmetic(expr.span())),
        Expr::Binary(b) => {
            let (l, r) = (const_int(&b.left, env)?, const_int(&b.right, env)?);
            let value = match b.op {
                syn::BinOp::Add(_) => l.checked_add(r),
                syn::BinOp::Sub(_) => l.checked_sub(r),
                syn::BinOp::Mul(_) => l.checked_mul(r),
                syn::BinOp::Div(_) => l.checked_div(r),
                syn::BinOp::Rem(_) => l.checked_rem(r),
                _ => return Err(ConstError::Other(b.op.span())),
            };
            value.ok_or_else(|| ConstError::Arithmetic(expr.span()))
        }
        other => Err(ConstError::Other(other.span())),
    }
}

/// The range of a parameter, `where > a`, `where a..=b`, `where in [1, 2, 3]`, ...
#[derive(Clone)]
pub struct Range {
    pub kind: RangeKind,
    /// The first (`where`) and last tokens, for errors.
    pub spans: (Span, Span),
    /// The spans of the values of a set, for errors on one of them.
    pub value_spans: Vec<Span>,
}

#[derive(Debug, Clone, PartialEq)]
pub enum RangeKind {
    /// `> a` or, `inclusive`, `>= a`.
    Above { bound: f64, inclusive: bool },
    /// `< a` or `<= a`.
    Below { bound: f64, inclusive: bool },
    /// `a..=b` or, not `inclusive`, `a..b`.
    Between {
        low: f64,
        high: f64,
        inclusive: bool,
    },
    /// `in [a, b, c]` (integer parameters).
    OneOf(Vec<f64>),
}

impl Range {
    /// An error spanning the whole `where ...` clause.
    pub fn error(&self, message: impl std::fmt::Display) -> syn::Error {
        let (first, last) = self.spans;
        let tokens: TokenStream = [
            proc_macro2::TokenTree::Ident(Ident::new("where_", first)),
            proc_macro2::TokenTree::Ident(Ident::new("end_", last)),
        ]
        .into_iter()
        .collect();
        syn::Error::new_spanned(tokens, message)
    }

    /// Whether `value` is in the range.
    pub fn contains(&self, value: f64) -> bool {
        match &self.kind {
            RangeKind::Above { bound, inclusive } => {
                value > *bound || (*inclusive && value == *bound)
            }
            RangeKind::Below { bound, inclusive } => {
                value < *bound || (*inclusive && value == *bound)
            }
            RangeKind::Between {
                low,
                high,
                inclusive,
            } => value >= *low && (value < *high || (*inclusive && value == *high)),
            RangeKind::OneOf(values) => values.contains(&value),
        }
    }

    /// The range as users read it: `> 0`, `1..=12`, `one of 1, 2, 3`.
    pub fn describe(&self) -> String {
        match &self.kind {
            RangeKind::Above { bound, inclusive } => {
                format!("{} {}", if *inclusive { ">=" } else { ">" }, show(*bound))
            }
            RangeKind::Below { bound, inclusive } => {
                format!("{} {}", if *inclusive { "<=" } else { "<" }, show(*bound))
            }
            RangeKind::Between {
                low,
                high,
                inclusive,
            } => format!(
                "{}{}{}",
                show(*low),
                if *inclusive { "..=" } else { ".." },
                show(*high)
            ),
            RangeKind::OneOf(values) => {
                let values: Vec<String> = values.iter().map(|v| show(*v)).collect();
                format!("one of {}", values.join(", "))
            }
        }
    }

    /// Whether the range holds no value at all (`2..1`, `1..1`, `in []`).
    pub fn is_empty(&self) -> bool {
        match &self.kind {
            RangeKind::Between {
                low,
                high,
                inclusive,
            } => low > high || (low == high && !inclusive),
            RangeKind::OneOf(values) => values.is_empty(),
            _ => false,
        }
    }
}

/// What an integer parameter accepts, for a value that is not an integer.
pub fn integer_description(range: Option<&Range>) -> String {
    match range.map(|r| (&r.kind, r.describe())) {
        None => "an integer".to_string(),
        Some((RangeKind::Between { .. }, text)) => format!("an integer in {text}"),
        Some((RangeKind::OneOf(_), text)) => format!("an integer, {text}"),
        Some((_, text)) => format!("an integer {text}"),
    }
}

/// A number as messages show it: `0`, `0.5`, `-12` (no `-0`).
pub fn show(value: f64) -> String {
    format!("{}", if value == 0.0 { 0.0 } else { value })
}

/// Which sign changes of a zero-crossing function fire its switch.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    Either,
    Rising,
    Falling,
}

impl Direction {
    pub fn variant(self) -> &'static str {
        match self {
            Direction::Either => "Either",
            Direction::Rising => "Rising",
            Direction::Falling => "Falling",
        }
    }
}

#[derive(Clone)]
pub enum Equation {
    Let {
        name: Ident,
        value: Expr,
    },
    /// `let (a, b, _) = (x, y, z);`: every value from the values before it, then all
    /// bound (`None` for `_`, and for an element already reported as not a name).
    LetTuple {
        names: Vec<Option<Ident>>,
        pattern: syn::PatTuple,
        value: Expr,
    },
    /// `target(arg) = value` with target in der / crossing / update; `direction` is
    /// that of `crossing(arg) = rising(value)` / `falling(value)` (`Either` otherwise).
    /// `indices` select an element: `der(x[i])` (none: the whole item).
    Special {
        kind: Ident,
        arg: Ident,
        indices: Vec<Expr>,
        value: Expr,
        direction: Direction,
    },
    /// `reset(state, switch) = value`, or of elements, `reset(x[i], sw[i])`.
    Reset {
        state: Ident,
        state_indices: Vec<Expr>,
        switch: Ident,
        switch_indices: Vec<Expr>,
        value: Expr,
    },
    /// `require(condition, "message");`: checked at the start of a run and at every
    /// instant; a run stops when it is false.
    Require {
        condition: Expr,
        message: syn::LitStr,
    },
    /// `y = value`, or of an element, `y[i] = value`.
    Output {
        name: Ident,
        indices: Vec<Expr>,
        value: Expr,
    },
    /// `for i in a..b { ... }` (or `a..=b`): the body once for each `i`, a compile-time
    /// index. `range` is `None` when the header was reported as wrong.
    For {
        var: Ident,
        range: Option<syn::ExprRange>,
        body: Vec<Equation>,
    },
}

/// A size parameter of the component, `const N: usize` with `where N in 1..=12`.
#[derive(Clone)]
pub struct SizeParam {
    pub name: Ident,
    /// The inclusive range of supported sizes, once given.
    pub range: Option<(usize, usize)>,
}

#[derive(Clone)]
pub struct Component {
    pub attrs: Vec<Attribute>,
    pub vis: Visibility,
    pub name: Ident,
    pub code: Option<LitStr>,
    pub sections: Vec<(Section, Ident, Vec<Item>)>,
    /// The clock of the sample states, `samples(tau, offset)`.
    pub clock: Option<Clock>,
    pub equations: Vec<Equation>,
    /// Errors found while parsing equations, reported with the rest.
    pub parse_errors: Vec<syn::Error>,
    /// The size parameters, `<const N: usize, ...>`, in order.
    pub sizes: Vec<SizeParam>,
    /// The declaration of the sizes has an error (reported): no instance is made.
    pub sizes_wrong: bool,
    /// In an instance, the value of every size (empty for an unsized component).
    pub assignment: Vec<usize>,
    /// The functions of the `library!` the component is declared in (none for a
    /// standalone `component!`), inlined where the equations call them.
    pub library: std::rc::Rc<crate::library::Library>,
    /// A flattened model (`crate::flatten`): the labels and fields of its parts, to
    /// which `set_parameter` and `parameter` hand the names under them.
    pub parts: Vec<(String, TokenStream)>,
    /// A flattened model's items fixed at compile time (`fixed { .. }`), by path
    /// (`xf[2].loc`): `set_parameter` refuses them and `parameter` gives the values
    /// of those that are parameters.
    pub fixed: Vec<FixedItem>,
}

/// `samples(tau)` or `samples(tau, offset)`.
#[derive(Clone)]
pub struct Clock {
    pub tau: Expr,
    pub offset: Option<Expr>,
}

/// A number literal, possibly negated or in parentheses.
pub fn is_number(expr: &Expr) -> bool {
    match expr {
        Expr::Lit(syn::ExprLit {
            lit: syn::Lit::Int(_) | syn::Lit::Float(_),
            ..
        }) => true,
        Expr::Unary(syn::ExprUnary {
            op: syn::UnOp::Neg(_),
            expr,
            ..
        }) => is_number(expr),
        Expr::Paren(p) => is_number(&p.expr),
        _ => false,
    }
}

/// The most instances (`impl Component` for one set of sizes) a component makes.
pub const MAX_INSTANCES: usize = 64;

impl Component {
    pub fn items(&self, section: Section) -> impl Iterator<Item = &Item> {
        self.sections
            .iter()
            .filter(move |(s, _, _)| *s == section)
            .flat_map(|(_, _, items)| items.iter())
    }

    /// The sizes of an instance (or none), by name.
    pub fn size_env(&self) -> Sizes {
        self.sizes
            .iter()
            .zip(&self.assignment)
            .map(|(size, &value)| (key(&size.name), value as i64))
            .collect()
    }

    /// `N = 3, M = 1`: the sizes of an instance, for messages.
    pub fn assignment_text(&self) -> String {
        let parts: Vec<String> = self
            .sizes
            .iter()
            .zip(&self.assignment)
            .map(|(size, value)| format!("{} = {value}", key(&size.name)))
            .collect();
        parts.join(", ")
    }

    /// Every combination of sizes in their ranges, the first size outermost.
    pub fn assignments(&self) -> Vec<Vec<usize>> {
        let mut all = vec![Vec::new()];
        for size in &self.sizes {
            let Some((low, high)) = size.range else {
                return Vec::new();
            };
            all = all
                .into_iter()
                .flat_map(|prefix| {
                    (low..=high).map(move |k| {
                        let mut next = prefix.clone();
                        next.push(k);
                        next
                    })
                })
                .collect();
        }
        all
    }

    /// The component at one set of sizes: every sized item gets its shape (errors of a
    /// shape are returned, the item then read as a scalar). The equations are shared:
    /// lowering reads the sizes from `assignment`.
    pub fn instance(&self, assignment: &[usize]) -> (Component, Vec<syn::Error>) {
        let mut instance = self.clone();
        instance.assignment = assignment.to_vec();
        instance.parse_errors.clear();
        let env = instance.size_env();
        let mut errors = Vec::new();
        for (section, _, items) in &mut instance.sections {
            for item in items {
                let Some(spec) = &item.spec else { continue };
                let number = matches!(&item.default, Some(d) if is_number(d));
                // An initial value computed from the parameters is lowered per instance.
                let computed = crate::lower::is_computed(*section, item);
                if !number && !computed {
                    // reported on the declaration (`sized::declaration_errors`)
                    item.default = None;
                }
                match spec.resolve(&env, &self.name) {
                    Ok((shape, storage)) => {
                        item.shape = shape;
                        item.storage = storage;
                    }
                    Err(e) => errors.push(e),
                }
            }
        }
        (instance, errors)
    }
}

impl Parse for Component {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let attrs = input.call(Attribute::parse_outer)?;
        let vis: Visibility = input.parse()?;
        input.parse::<Token![struct]>()?;
        let name: Ident = input.parse()?;
        let mut parse_errors = Vec::new();
        let mut sizes_wrong = false;
        let sizes = parse_sizes(input, &name, &mut parse_errors, &mut sizes_wrong)?;
        let body;
        braced!(body in input);
        let mut component = Component {
            attrs,
            vis,
            name,
            code: None,
            sections: Vec::new(),
            clock: None,
            equations: Vec::new(),
            parse_errors,
            sizes,
            sizes_wrong,
            assignment: Vec::new(),
            library: Default::default(),
            parts: Vec::new(),
            fixed: Vec::new(),
        };
        while !body.is_empty() {
            let keyword: Ident = body.parse()?;
            let section = match keyword.to_string().as_str() {
                "code" => {
                    component.code = Some(body.parse()?);
                    body.parse::<Token![;]>()?;
                    continue;
                }
                "equations" => {
                    let content;
                    braced!(content in body);
                    parse_equations(&content, &mut component)?;
                    continue;
                }
                "parameters" => Section::Parameters,
                "inputs" => Section::Inputs,
                "states" => Section::States,
                "switches" => Section::Switches,
                "samples" => {
                    parse_clock(&body, &keyword, &mut component)?;
                    Section::Samples
                }
                "outputs" => Section::Outputs,
                other => {
                    return Err(syn::Error::new(
                        keyword.span(),
                        format!(
                            "unknown section `{other}`: expected `code`, `parameters`, `inputs`, \
                             `states`, `switches`, `samples`, `outputs` or `equations`"
                        ),
                    ))
                }
            };
            let content;
            braced!(content in body);
            let mut items = Vec::new();
            while !content.is_empty() {
                items.push(parse_item(&content, section, &mut component.parse_errors)?);
                if content.is_empty() {
                    break;
                }
                content.parse::<Token![,]>()?;
            }
            component.sections.push((section, keyword, items));
        }
        // Without sizes, a length that names one is an error here (the item is then a
        // scalar); with sizes, it is resolved for each instance.
        // (After a wrong declaration of the sizes, reported, no more is said.)
        if component.sizes.is_empty() {
            let env = Sizes::new();
            for (_, _, items) in &mut component.sections {
                for item in items {
                    if let Some(spec) = item.spec.take() {
                        match spec.resolve(&env, &component.name) {
                            Err(e) if !component.sizes_wrong => component.parse_errors.push(e),
                            _ => {}
                        }
                    }
                }
            }
        }
        Ok(component)
    }
}

/// `<const N: usize, ...> where N in 1..=12, ...` after the name, if any. Errors in
/// them are reported in `errors` and set `wrong`.
fn parse_sizes(
    input: ParseStream,
    name: &Ident,
    errors: &mut Vec<syn::Error>,
    wrong: &mut bool,
) -> syn::Result<Vec<SizeParam>> {
    let generics: syn::Generics = input.parse()?;
    let mut sizes: Vec<SizeParam> = Vec::new();
    fn fail(errors: &mut Vec<syn::Error>, wrong: &mut bool, e: syn::Error) {
        errors.push(e);
        *wrong = true;
    }
    for param in &generics.params {
        match param {
            syn::GenericParam::Const(c) => {
                let usize_type = matches!(&c.ty, syn::Type::Path(p) if p.qself.is_none() && p.path.is_ident("usize"));
                if !usize_type {
                    fail(
                        errors,
                        wrong,
                        syn::Error::new_spanned(
                            &c.ty,
                            format!("a size is a `usize`: `const {}: usize`", c.ident),
                        ),
                    );
                } else if let Some(default) = &c.default {
                    fail(
                        errors,
                        wrong,
                        syn::Error::new_spanned(
                            default,
                            "a size takes no default: its values are given by `where N in a..=b`",
                        ),
                    );
                } else if sizes.iter().any(|s| s.name == c.ident) {
                    fail(
                        errors,
                        wrong,
                        syn::Error::new(c.ident.span(), format!("`{}` is declared twice", c.ident)),
                    );
                } else {
                    sizes.push(SizeParam {
                        name: c.ident.clone(),
                        range: None,
                    });
                }
            }
            other => fail(
                errors,
                wrong,
                syn::Error::new_spanned(
                    other,
                    "the generic parameters of a component are its sizes, `const N: usize`",
                ),
            ),
        }
    }
    const FORM: &str = "`where N in 1..=12` (integer literals; `a..b` excludes b)";
    let mut total_span: Option<(Span, Span)> = None;
    if input.peek(Token![where]) {
        let keyword = input.parse::<Token![where]>()?;
        let mut last = keyword.span;
        while !input.peek(syn::token::Brace) && !input.is_empty() {
            let size: Ident = input.parse()?;
            input.parse::<Token![in]>()?;
            let low: syn::LitInt = input.parse().map_err(|e| {
                syn::Error::new(
                    e.span(),
                    format!("expected the range of sizes of `{size}`: {FORM}"),
                )
            })?;
            let inclusive = range_operator(input, || {
                format!("expected `..=` or `..` in the range of sizes of `{size}`: {FORM}")
            })?;
            let high: syn::LitInt = input.parse().map_err(|e| {
                syn::Error::new(
                    e.span(),
                    format!("expected the range of sizes of `{size}`: {FORM}"),
                )
            })?;
            last = high.span();
            let range_error = |message: String| {
                let tokens: TokenStream = [
                    proc_macro2::TokenTree::Literal(low.token()),
                    proc_macro2::TokenTree::Literal(high.token()),
                ]
                .into_iter()
                .collect();
                syn::Error::new_spanned(tokens, message)
            };
            let (lo, hi) = (low.base10_parse::<usize>()?, high.base10_parse::<usize>()?);
            let hi = if inclusive {
                Some(hi)
            } else {
                hi.checked_sub(1)
            };
            match sizes.iter_mut().find(|s| s.name == size) {
                None => fail(errors, wrong,
                    syn::Error::new(
                        size.span(),
                        format!("`{size}` is not a size of `{name}`: declare it, `struct {name}<const {size}: usize>`"),
                    ),
                ),
                Some(s) if s.range.is_some() => fail(errors, wrong,
                    syn::Error::new(size.span(), format!("the range of `{size}` is given twice")),
                ),
                Some(s) => match hi {
                    Some(hi) if hi >= lo => s.range = Some((lo, hi)),
                    _ => {
                        let op = if inclusive { "..=" } else { ".." };
                        let text = format!("{}{op}{}", low.base10_digits(), high.base10_digits());
                        fail(errors, wrong,
                            range_error(format!(
                                "the range of sizes `{text}` of `{size}` is empty: no `impl Component` would be generated"
                            )),
                        );
                        // reported: no "needs a range" too
                        s.range = Some((0, 0));
                    }
                },
            }
            if input.peek(Token![,]) {
                input.parse::<Token![,]>()?;
            } else {
                break;
            }
        }
        total_span = Some((keyword.span, last));
    }
    for size in &sizes {
        if size.range.is_none() {
            fail(errors, wrong,
                syn::Error::new(
                    size.name.span(),
                    format!(
                        "the size `{0}` needs its range: add `where {0} in 1..=12` (the sizes supported) \
                         before the `{{`; one `impl Component` is generated for each",
                        size.name
                    ),
                ),
            );
        }
    }
    if !*wrong && !sizes.is_empty() {
        let counts: Vec<usize> = sizes
            .iter()
            .map(|s| s.range.map_or(0, |(lo, hi)| hi - lo + 1))
            .collect();
        let total = counts.iter().try_fold(1usize, |acc, &c| acc.checked_mul(c));
        if total.is_none_or(|t| t > MAX_INSTANCES) {
            let shown: Vec<String> = counts.iter().map(|c| c.to_string()).collect();
            let (first, last) = total_span.unwrap_or((name.span(), name.span()));
            let tokens: TokenStream = [
                proc_macro2::TokenTree::Ident(Ident::new("where_", first)),
                proc_macro2::TokenTree::Ident(Ident::new("end_", last)),
            ]
            .into_iter()
            .collect();
            let count = match total {
                Some(t) => t.to_string(),
                None => "too many".to_string(),
            };
            fail(
                errors,
                wrong,
                syn::Error::new_spanned(
                    tokens,
                    format!(
                        "these ranges give {count} sets of sizes ({}), one `impl Component` each; \
                         at most {MAX_INSTANCES} are generated: narrow the ranges",
                        shown.join(" x ")
                    ),
                ),
            );
        }
    }
    Ok(sizes)
}

/// The `(tau)` or `(tau, offset)` after `samples`. A second `samples` section is
/// reported, and its items kept (as more sample states on the first clock) so that
/// their uses are not reported too.
fn parse_clock(input: ParseStream, keyword: &Ident, component: &mut Component) -> syn::Result<()> {
    const FORMS: &str = "`samples(tau) { ... }` or `samples(tau, offset) { ... }`";
    if !input.peek(syn::token::Paren) {
        return Err(syn::Error::new(
            keyword.span(),
            format!("`samples` needs its clock: {FORMS}"),
        ));
    }
    let args;
    let paren = syn::parenthesized!(args in input);
    let args = syn::punctuated::Punctuated::<Expr, Token![,]>::parse_terminated(&args)?;
    let mut args = args.into_iter();
    let clock = match (args.next(), args.next(), args.next()) {
        (Some(tau), offset, None) => Some(Clock { tau, offset }),
        _ => {
            component.parse_errors.push(syn::Error::new(
                paren.span.join(),
                format!(
                    "the clock of the sample states is {FORMS}: a period and an optional offset"
                ),
            ));
            None
        }
    };
    if component
        .sections
        .iter()
        .any(|(s, _, _)| *s == Section::Samples)
    {
        let mut error = syn::Error::new(
            keyword.span(),
            "a component has at most one `samples` section: all its sample states share one clock",
        );
        let first = component
            .sections
            .iter()
            .find(|(s, _, _)| *s == Section::Samples)
            .map(|(_, k, _)| k.span());
        if let Some(first) = first {
            error.combine(syn::Error::new(first, "the first `samples` section"));
        }
        component.parse_errors.push(error);
    } else if clock.is_some() {
        component.clock = clock;
    }
    Ok(())
}

/// One declaration. A type that parses but does not fit (`[i64; 3]`, an `i64` input)
/// is reported in `errors` and read as `f64`, so that its uses are not reported too.
fn parse_item(
    input: ParseStream,
    section: Section,
    errors: &mut Vec<syn::Error>,
) -> syn::Result<Item> {
    let attrs = input.call(Attribute::parse_outer)?;
    let docs = doc_lines(&attrs);
    let frozen = attrs.iter().any(|a| a.path().is_ident("frozen"));
    if let Some(other) = attrs
        .iter()
        .find(|a| !a.path().is_ident("doc") && !a.path().is_ident("frozen"))
    {
        return Err(syn::Error::new_spanned(
            other,
            "only doc comments and `#[frozen]` (on states and sample states) are allowed here",
        ));
    }
    if let Some(attr) = attrs.iter().find(|a| a.path().is_ident("frozen")) {
        if section != Section::States && section != Section::Samples {
            return Err(syn::Error::new_spanned(
                attr,
                "`#[frozen]` applies to states and sample states only",
            ));
        }
    }
    let name: Ident = input.parse()?;
    input.parse::<Token![:]>()?;
    let shape_span = input.span();
    // The whole type, `[i64; 3]` as well as `i64`, for errors on it.
    let type_span = input
        .fork()
        .parse::<proc_macro2::TokenTree>()
        .map_or(shape_span, |tree| tree.span());
    let mut integer = false;
    let spec = parse_shape(input, section, &mut integer)?;
    let (shape, spec) = if spec.is_sized() {
        (Shape::Real { rows: 1, cols: 1 }, Some(spec))
    } else {
        (spec.resolve(&Sizes::new(), &name)?.0, None)
    };
    if integer && section != Section::Parameters {
        errors.push(syn::Error::new(
            type_span,
            format!(
                "`i64` is for parameters only (options such as an axis number); `{name}` is under `{}`",
                section.keyword()
            ),
        ));
        integer = false;
    } else if integer && (spec.is_some() || shape.len() != 1) {
        errors.push(syn::Error::new(
            type_span,
            "an `i64` parameter is a scalar: declare one `i64` per option, or use `[f64; N]`",
        ));
        integer = false;
    }
    if !input.peek(syn::token::Bracket) {
        return Err(syn::Error::new(
            input.span(),
            format!("`{name}` needs its unit in brackets after the type, e.g. `[m/s]` or `[-]`"),
        ));
    }
    let unit_tokens;
    bracketed!(unit_tokens in input);
    let unit: TokenStream = unit_tokens.parse()?;
    let unit = unit.to_string().replace(' ', "");
    let default = if input.peek(Token![=]) {
        input.parse::<Token![=]>()?;
        Some(input.parse::<Expr>()?)
    } else {
        None
    };
    let range = if input.peek(Token![where]) {
        Some(parse_range(input)?)
    } else {
        None
    };
    Ok(Item {
        docs,
        name,
        shape,
        spec,
        storage: Storage::Plain,
        shape_span,
        unit,
        default,
        frozen,
        integer,
        range,
        label: None,
        owner: None,
    })
}

const RANGES: &str = "`where > a`, `where >= a`, `where < a`, `where <= a`, `where a..=b`, \
     `where a..b` or (for an `i64`) `where in [a, b, c]`, with numbers a, b, c";

/// `where > a`, `>= a`, `< a`, `<= a`, `a..=b`, `a..b` or `in [a, b, c]`.
fn parse_range(input: ParseStream) -> syn::Result<Range> {
    let keyword = input.parse::<Token![where]>()?;
    let first = keyword.span;
    let mut value_spans = Vec::new();
    let (kind, last) = if input.peek(Token![in]) {
        input.parse::<Token![in]>()?;
        if !input.peek(syn::token::Bracket) {
            return Err(syn::Error::new(
                input.span(),
                "expected the values in brackets: `where in [1, 2, 3]`",
            ));
        }
        let content;
        let brackets = bracketed!(content in input);
        let mut values = Vec::new();
        while !content.is_empty() {
            let (value, span) = parse_bound(&content)?;
            values.push(value);
            value_spans.push(span);
            if content.is_empty() {
                break;
            }
            content.parse::<Token![,]>()?;
        }
        (RangeKind::OneOf(values), brackets.span.close())
    } else if input.peek(Token![>=]) || input.peek(Token![<=]) {
        let above = input.peek(Token![>=]);
        if above {
            input.parse::<Token![>=]>()?;
        } else {
            input.parse::<Token![<=]>()?;
        }
        let (bound, last) = parse_bound(input)?;
        let kind = if above {
            RangeKind::Above {
                bound,
                inclusive: true,
            }
        } else {
            RangeKind::Below {
                bound,
                inclusive: true,
            }
        };
        (kind, last)
    } else if input.peek(Token![>]) || input.peek(Token![<]) {
        let above = input.peek(Token![>]);
        if above {
            input.parse::<Token![>]>()?;
        } else {
            input.parse::<Token![<]>()?;
        }
        let (bound, last) = parse_bound(input)?;
        let kind = if above {
            RangeKind::Above {
                bound,
                inclusive: false,
            }
        } else {
            RangeKind::Below {
                bound,
                inclusive: false,
            }
        };
        (kind, last)
    } else if input.peek(syn::Lit) || input.peek(Token![-]) {
        let (low, _) = parse_bound(input)?;
        let inclusive = range_operator(input, || {
            format!("expected `..=` or `..` in the range: {RANGES}")
        })?;
        let (high, last) = parse_bound(input)?;
        (
            RangeKind::Between {
                low,
                high,
                inclusive,
            },
            last,
        )
    } else {
        return Err(syn::Error::new(
            input.span(),
            format!("expected a range after `where`: {RANGES}"),
        ));
    };
    Ok(Range {
        kind,
        spans: (first, last),
        value_spans,
    })
}

/// A number in a range: an integer or float literal, optionally negated.
fn parse_bound(input: ParseStream) -> syn::Result<(f64, Span)> {
    let negative = input.peek(Token![-]);
    let first = input.span();
    if negative {
        input.parse::<Token![-]>()?;
    }
    let lit: syn::Lit = input.parse().map_err(|e| {
        syn::Error::new(
            e.span(),
            format!("expected a number in the range: {RANGES}"),
        )
    })?;
    let value = match &lit {
        syn::Lit::Float(f) => f.base10_parse::<f64>()?,
        syn::Lit::Int(i) => i.base10_parse::<i64>()? as f64,
        other => {
            return Err(syn::Error::new(
                other.span(),
                format!("expected a number in the range: {RANGES}"),
            ))
        }
    };
    let span = if negative {
        first.join(lit.span()).unwrap_or(lit.span())
    } else {
        lit.span()
    };
    Ok((if negative { -value } else { value }, span))
}

/// The type; `integer` is set for `i64` (also inside brackets: the caller reports it).
fn parse_shape(input: ParseStream, section: Section, integer: &mut bool) -> syn::Result<ShapeSpec> {
    if input.peek(syn::token::Bracket) {
        let span = input.span();
        let inner;
        bracketed!(inner in input);
        let element = parse_shape(&inner, section, integer)?;
        inner.parse::<Token![;]>()?;
        let len = array_len(&inner)?;
        // An element `[f64; 1]` is a scalar, `[[f64; 1]; a]` a vector.
        let one = |d: &Dim| matches!(d, Dim::Known(1));
        return match element {
            ShapeSpec::Real(dims) => match &dims[..] {
                [] => Ok(ShapeSpec::Real(vec![len])),
                [d] if one(d) => Ok(ShapeSpec::Real(vec![len])),
                [d] => Ok(ShapeSpec::Real(vec![len, d.clone()])),
                [d, e] if one(e) => Ok(ShapeSpec::Real(vec![len, d.clone()])),
                _ => Err(syn::Error::new(
                    span,
                    "only `f64`, `[f64; N]` and `[[f64; C]; R]` are supported",
                )),
            },
            _ => Err(syn::Error::new(
                span,
                "only `f64`, `[f64; N]` and `[[f64; C]; R]` are supported",
            )),
        };
    }
    let ty: Ident = input.parse()?;
    match ty.to_string().as_str() {
        "f64" => Ok(ShapeSpec::Real(Vec::new())),
        "i64" => {
            *integer = true;
            Ok(ShapeSpec::Real(Vec::new()))
        }
        "Table" if section == Section::Parameters => {
            input.parse::<Token![<]>()?;
            let cols = generic_len(input)?;
            input.parse::<Token![>]>()?;
            Ok(ShapeSpec::Table(cols))
        }
        "Table2" if section == Section::Parameters => {
            input.parse::<Token![<]>()?;
            let functions = generic_len(input)?;
            input.parse::<Token![>]>()?;
            Ok(ShapeSpec::Table2(functions))
        }
        "Table" | "Table2" => Err(syn::Error::new(
            ty.span(),
            "a table can only be declared under `parameters`",
        )),
        other => Err(syn::Error::new(
            ty.span(),
            format!(
                "unknown type `{other}`: expected `f64`, `[f64; N]`, `[[f64; C]; R]`, or for parameters `i64`, `Table<C>` or `Table2<N>`"
            ),
        )),
    }
}

/// The length of an array type: a number, or an expression of the sizes (`N`, `{N + 1}`).
fn array_len(input: ParseStream) -> syn::Result<Dim> {
    let len: Expr = input.parse()?;
    Ok(match &len {
        Expr::Lit(syn::ExprLit {
            lit: syn::Lit::Int(i),
            ..
        }) => Dim::Known(i.base10_parse()?),
        _ => Dim::Sized(len),
    })
}

/// The count of `Table<C>` / `Table2<N>`: a number, a size (`N`) or `{...}` of sizes.
fn generic_len(input: ParseStream) -> syn::Result<Dim> {
    if input.peek(syn::token::Brace) {
        return Ok(Dim::Sized(Expr::Block(input.parse()?)));
    }
    if input.peek(Ident) {
        let name: Ident = input.parse()?;
        return Ok(Dim::Sized(Expr::Path(syn::ExprPath {
            attrs: Vec::new(),
            qself: None,
            path: name.into(),
        })));
    }
    let n: syn::LitInt = input.parse()?;
    Ok(Dim::Known(n.base10_parse()?))
}

fn parse_equations(input: ParseStream, component: &mut Component) -> syn::Result<()> {
    let statements = syn::Block::parse_within(input)?;
    let equations = statements_to_equations(statements, &mut component.parse_errors);
    component.equations.extend(equations);
    Ok(())
}

/// The equations of a list of statements (of the `equations` section or of a `for`).
fn statements_to_equations(
    statements: Vec<syn::Stmt>,
    errors: &mut Vec<syn::Error>,
) -> Vec<Equation> {
    let mut equations = Vec::new();
    for statement in statements {
        match statement {
            syn::Stmt::Local(local) => {
                let name = match &local.pat {
                    syn::Pat::Ident(p) if plain(p) => p.ident.clone(),
                    syn::Pat::Tuple(pattern) => {
                        let names = tuple_names(pattern, errors);
                        match local.init {
                            Some(init) => equations.push(Equation::LetTuple {
                                names,
                                pattern: pattern.clone(),
                                value: *init.expr,
                            }),
                            None => {
                                errors.push(syn::Error::new_spanned(pattern, "`let` needs a value"))
                            }
                        }
                        continue;
                    }
                    other => {
                        errors.push(syn::Error::new_spanned(
                            other,
                            "expected `let name = ...;` or `let (a, b) = (x, y);`",
                        ));
                        continue;
                    }
                };
                match local.init {
                    Some(init) => equations.push(Equation::Let {
                        name,
                        value: *init.expr,
                    }),
                    None => errors.push(syn::Error::new_spanned(name, "`let` needs a value")),
                }
            }
            syn::Stmt::Expr(Expr::Assign(assign), _) => match equation(*assign.left, *assign.right)
            {
                Ok(eq) => equations.push(eq),
                Err(e) => errors.push(e),
            },
            syn::Stmt::Expr(Expr::ForLoop(for_loop), _) => {
                equations.push(parse_for(for_loop, errors));
            }
            syn::Stmt::Expr(Expr::Call(call), Some(_)) if is_require(&call) => {
                match parse_require(call) {
                    Ok(eq) => equations.push(eq),
                    Err(e) => errors.push(e),
                }
            }
            other => errors.push(syn::Error::new_spanned(
                other,
                "expected `let name = ...;`, `der(state) = ...;`, `output = ...;`, \
                 `crossing(switch) = ...;`, `update(switch) = ...;`, \
                 `reset(state, switch) = ...;`, `update(sample) = ...;`, \
                 `require(condition, \"message\");` or `for i in 0..N { ... }`",
            )),
        }
    }
    equations
}

/// `for i in a..b { ... }`: a name, a range with both ends (their values are checked when
/// lowering) and equations. A wrong header is reported and its body kept (so that its
/// equations are not reported missing).
fn parse_for(for_loop: syn::ExprForLoop, errors: &mut Vec<syn::Error>) -> Equation {
    const FORM: &str = "a `for` of equations runs over a range known at compile time, \
         `a..b` or `a..=b` of integer literals and sizes (`for i in 0..N { ... }`)";
    let mut wrong = false;
    if let Some(label) = &for_loop.label {
        errors.push(syn::Error::new_spanned(
            label,
            "a `for` of equations takes no label",
        ));
        wrong = true;
    }
    let var = match *for_loop.pat {
        syn::Pat::Ident(p) if plain(&p) => p.ident,
        other => {
            errors.push(syn::Error::new_spanned(
                &other,
                "the index of a `for` is a name, as in `for i in 0..N`",
            ));
            wrong = true;
            Ident::new("__ae_index", Span::call_site())
        }
    };
    let range = match *for_loop.expr {
        Expr::Range(range) if range.start.is_some() && range.end.is_some() => Some(range),
        other => {
            errors.push(syn::Error::new_spanned(other, FORM));
            None
        }
    };
    let body = statements_to_equations(for_loop.body.stmts, errors);
    Equation::For {
        var,
        range: range.filter(|_| !wrong),
        body,
    }
}

fn is_require(call: &syn::ExprCall) -> bool {
    matches!(&*call.func, Expr::Path(p) if p.path.is_ident("require"))
}

/// `require(condition, "message")`.
fn parse_require(call: syn::ExprCall) -> syn::Result<Equation> {
    let wrong = || {
        syn::Error::new_spanned(
            &call,
            "expected `require(condition, \"message\");`: a condition and a string literal",
        )
    };
    let mut args = call.args.iter();
    let (Some(condition), Some(message), None) = (args.next(), args.next(), args.next()) else {
        return Err(wrong());
    };
    let Expr::Lit(syn::ExprLit {
        lit: syn::Lit::Str(message),
        ..
    }) = message
    else {
        return Err(wrong());
    };
    Ok(Equation::Require {
        condition: condition.clone(),
        message: message.clone(),
    })
}

/// `name`, without `ref`, `mut` or `@ pattern`.
fn plain(pattern: &syn::PatIdent) -> bool {
    pattern.by_ref.is_none() && pattern.mutability.is_none() && pattern.subpat.is_none()
}

/// The names of `let (a, b, _) = ...`: `None` for `_` and for an element that is not a
/// name (reported here, so that the other names are still bound).
fn tuple_names(pattern: &syn::PatTuple, errors: &mut Vec<syn::Error>) -> Vec<Option<Ident>> {
    pattern
        .elems
        .iter()
        .map(|element| match element {
            syn::Pat::Ident(p) if plain(p) => Some(p.ident.clone()),
            syn::Pat::Wild(_) => None,
            other => {
                errors.push(syn::Error::new_spanned(
                    other,
                    "each element of `let (a, b) = (x, y);` is a name (or `_`)",
                ));
                None
            }
        })
        .collect()
}

const LEFT_SIDES: &str = "the left side must be an output name, `der(state)`, `crossing(switch)`, \
     `update(switch)`, `reset(state, switch)` or `update(sample)`, each of a whole item or of \
     an element (`y[i]`, `der(x[i])`)";

/// `name` or `name[i][j]`: the name and the index expressions.
fn target(expr: &Expr) -> Option<(Ident, Vec<Expr>)> {
    match expr {
        Expr::Path(p) => p.path.get_ident().map(|i| (i.clone(), Vec::new())),
        Expr::Index(index) => {
            let (name, mut indices) = target(&index.expr)?;
            indices.push((*index.index).clone());
            Some((name, indices))
        }
        _ => None,
    }
}

fn equation(left: Expr, value: Expr) -> syn::Result<Equation> {
    if let Some((name, indices)) = target(&left) {
        return Ok(Equation::Output {
            name,
            indices,
            value,
        });
    }
    match left {
        Expr::Call(call) => {
            let kind = match &*call.func {
                Expr::Path(p) => p.path.get_ident().cloned(),
                _ => None,
            };
            let args: Vec<Option<(Ident, Vec<Expr>)>> = call.args.iter().map(target).collect();
            match (kind, &args[..]) {
                (Some(kind), [Some((arg, indices))])
                    if ["der", "crossing", "update"].contains(&kind.to_string().as_str()) =>
                {
                    let (direction, value) = if kind == "crossing" {
                        direction(value)
                    } else {
                        (Direction::Either, value)
                    };
                    Ok(Equation::Special {
                        kind,
                        arg: arg.clone(),
                        indices: indices.clone(),
                        value,
                        direction,
                    })
                }
                (Some(kind), [Some((state, state_indices)), Some((switch, switch_indices))])
                    if kind == "reset" =>
                {
                    Ok(Equation::Reset {
                        state: state.clone(),
                        state_indices: state_indices.clone(),
                        switch: switch.clone(),
                        switch_indices: switch_indices.clone(),
                        value,
                    })
                }
                _ => Err(syn::Error::new_spanned(call, LEFT_SIDES)),
            }
        }
        other => Err(syn::Error::new_spanned(other, LEFT_SIDES)),
    }
}

/// The direction of a crossing: `rising(g)` and `falling(g)` wrap a whole right side.
/// Any other use of them is reported where expressions are lowered.
fn direction(value: Expr) -> (Direction, Expr) {
    if let Expr::Call(call) = &value {
        let name = match &*call.func {
            Expr::Path(p) => p.path.get_ident().map(key),
            _ => None,
        };
        let direction = match name.as_deref() {
            Some("rising") => Some(Direction::Rising),
            Some("falling") => Some(Direction::Falling),
            _ => None,
        };
        if let (Some(direction), Some(inner), 1) = (direction, call.args.first(), call.args.len()) {
            return (direction, inner.clone());
        }
    }
    (Direction::Either, value)
}

/// The name of an identifier as users see it (`r#mod` is `mod`).
pub fn key(ident: &Ident) -> String {
    use syn::ext::IdentExt;
    ident.unraw().to_string()
}

pub fn doc_lines(attrs: &[Attribute]) -> Vec<String> {
    attrs
        .iter()
        .filter(|a| a.path().is_ident("doc"))
        .filter_map(|a| match &a.meta {
            syn::Meta::NameValue(nv) => match &nv.value {
                Expr::Lit(syn::ExprLit {
                    lit: syn::Lit::Str(s),
                    ..
                }) => Some(s.value().trim().to_string()),
                _ => None,
            },
            _ => None,
        })
        .collect()
}

/// `..=` (true) or `..` (false), or the error `expected` describes.
fn range_operator(input: ParseStream, expected: impl FnOnce() -> String) -> syn::Result<bool> {
    if input.peek(Token![..=]) {
        input.parse::<Token![..=]>()?;
        Ok(true)
    } else if input.peek(Token![..]) {
        input.parse::<Token![..]>()?;
        Ok(false)
    } else {
        Err(syn::Error::new(input.span(), expected()))
    }
}
