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
//! ```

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

pub struct Item {
    pub docs: Vec<String>,
    pub name: Ident,
    pub shape: Shape,
    pub shape_span: Span,
    pub unit: String,
    pub default: Option<Expr>,
    /// `#[frozen]`: left out of linear analysis (states and sample states only).
    pub frozen: bool,
    /// Declared `i64` (a scalar parameter): stored as an integer, read as a number.
    pub integer: bool,
    /// `where ...` after the default: the values `set_parameter` accepts.
    pub range: Option<Range>,
}

/// The range of a parameter, `where > a`, `where a..=b`, `where in [1, 2, 3]`, ...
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
    Special {
        kind: Ident,
        arg: Ident,
        value: Expr,
        direction: Direction,
    },
    /// `reset(state, switch) = value`.
    Reset {
        state: Ident,
        switch: Ident,
        value: Expr,
    },
    Output {
        name: Ident,
        value: Expr,
    },
}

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
}

/// `samples(tau)` or `samples(tau, offset)`.
pub struct Clock {
    pub tau: Expr,
    pub offset: Option<Expr>,
}

impl Component {
    pub fn items(&self, section: Section) -> impl Iterator<Item = &Item> {
        self.sections
            .iter()
            .filter(move |(s, _, _)| *s == section)
            .flat_map(|(_, _, items)| items.iter())
    }
}

impl Parse for Component {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let attrs = input.call(Attribute::parse_outer)?;
        let vis: Visibility = input.parse()?;
        input.parse::<Token![struct]>()?;
        let name: Ident = input.parse()?;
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
            parse_errors: Vec::new(),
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
        Ok(component)
    }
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
    let shape = parse_shape(input, section, &mut integer)?;
    if integer && section != Section::Parameters {
        errors.push(syn::Error::new(
            type_span,
            format!(
                "`i64` is for parameters only (options such as an axis number); `{name}` is under `{}`",
                section.keyword()
            ),
        ));
        integer = false;
    } else if integer && shape.len() != 1 {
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
        shape_span,
        unit,
        default,
        frozen,
        integer,
        range,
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
        let inclusive = if input.peek(Token![..=]) {
            input.parse::<Token![..=]>()?;
            true
        } else if input.peek(Token![..]) {
            input.parse::<Token![..]>()?;
            false
        } else {
            return Err(syn::Error::new(
                input.span(),
                format!("expected `..=` or `..` in the range: {RANGES}"),
            ));
        };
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
fn parse_shape(input: ParseStream, section: Section, integer: &mut bool) -> syn::Result<Shape> {
    if input.peek(syn::token::Bracket) {
        let span = input.span();
        let inner;
        bracketed!(inner in input);
        let element = parse_shape(&inner, section, integer)?;
        inner.parse::<Token![;]>()?;
        let len: syn::LitInt = inner.parse()?;
        let len: usize = len.base10_parse()?;
        return match element {
            Shape::Real { rows: 1, cols: 1 } => Ok(Shape::Real { rows: len, cols: 1 }),
            Shape::Real { rows, cols: 1 } => Ok(Shape::Real {
                rows: len,
                cols: rows,
            }),
            _ => Err(syn::Error::new(
                span,
                "only `f64`, `[f64; N]` and `[[f64; C]; R]` are supported",
            )),
        };
    }
    let ty: Ident = input.parse()?;
    match ty.to_string().as_str() {
        "f64" => Ok(Shape::Real { rows: 1, cols: 1 }),
        "i64" => {
            *integer = true;
            Ok(Shape::Real { rows: 1, cols: 1 })
        }
        "Table" if section == Section::Parameters => {
            input.parse::<Token![<]>()?;
            let cols: syn::LitInt = input.parse()?;
            input.parse::<Token![>]>()?;
            Ok(Shape::Table {
                cols: cols.base10_parse()?,
            })
        }
        "Table2" if section == Section::Parameters => {
            input.parse::<Token![<]>()?;
            let functions: syn::LitInt = input.parse()?;
            input.parse::<Token![>]>()?;
            Ok(Shape::Table2 {
                functions: functions.base10_parse()?,
            })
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

fn parse_equations(input: ParseStream, component: &mut Component) -> syn::Result<()> {
    let statements = syn::Block::parse_within(input)?;
    for statement in statements {
        match statement {
            syn::Stmt::Local(local) => {
                let name = match &local.pat {
                    syn::Pat::Ident(p) if plain(p) => p.ident.clone(),
                    syn::Pat::Tuple(pattern) => {
                        let names = tuple_names(pattern, &mut component.parse_errors);
                        match local.init {
                            Some(init) => component.equations.push(Equation::LetTuple {
                                names,
                                pattern: pattern.clone(),
                                value: *init.expr,
                            }),
                            None => component
                                .parse_errors
                                .push(syn::Error::new_spanned(pattern, "`let` needs a value")),
                        }
                        continue;
                    }
                    other => {
                        component.parse_errors.push(syn::Error::new_spanned(
                            other,
                            "expected `let name = ...;` or `let (a, b) = (x, y);`",
                        ));
                        continue;
                    }
                };
                match local.init {
                    Some(init) => component.equations.push(Equation::Let {
                        name,
                        value: *init.expr,
                    }),
                    None => component
                        .parse_errors
                        .push(syn::Error::new_spanned(name, "`let` needs a value")),
                }
            }
            syn::Stmt::Expr(Expr::Assign(assign), _) => match equation(*assign.left, *assign.right)
            {
                Ok(eq) => component.equations.push(eq),
                Err(e) => component.parse_errors.push(e),
            },
            other => component.parse_errors.push(syn::Error::new_spanned(
                other,
                "expected `let name = ...;`, `der(state) = ...;`, `output = ...;`, \
                 `crossing(switch) = ...;`, `update(switch) = ...;`, \
                 `reset(state, switch) = ...;` or `update(sample) = ...;`",
            )),
        }
    }
    Ok(())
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
     `update(switch)`, `reset(state, switch)` or `update(sample)`";

fn equation(left: Expr, value: Expr) -> syn::Result<Equation> {
    match left {
        Expr::Path(path) if path.path.get_ident().is_some() => Ok(Equation::Output {
            name: path
                .path
                .get_ident()
                .cloned()
                .unwrap_or_else(|| Ident::new("_", Span::call_site())),
            value,
        }),
        Expr::Call(call) => {
            let kind = match &*call.func {
                Expr::Path(p) => p.path.get_ident().cloned(),
                _ => None,
            };
            let args: Vec<Option<Ident>> = call
                .args
                .iter()
                .map(|arg| match arg {
                    Expr::Path(p) => p.path.get_ident().cloned(),
                    _ => None,
                })
                .collect();
            match (kind, &args[..]) {
                (Some(kind), [Some(arg)])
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
                        value,
                        direction,
                    })
                }
                (Some(kind), [Some(state), Some(switch)]) if kind == "reset" => {
                    Ok(Equation::Reset {
                        state: state.clone(),
                        switch: switch.clone(),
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
