//! The typed syntax of a `component!` declaration, keeping the syn nodes for spans.
//!
//! ```text
//! /// doc
//! pub struct Name {
//!     code "LL";                                  // optional EASY5 code
//!     parameters { /// doc
//!                  mas: f64 [kg] = 288460.0, ... }
//!     inputs     { wm: [f64; 3] [m/s] = 0.0, ... }
//!     states     { st: [f64; 4] [-] = 0.0, ... }
//!     switches   { sw: f64 [-] = 0.0, ... }
//!     outputs    { du: f64 [m/s], ... }
//!     equations  { let a = ...; der(st) = ...; du = ...;
//!                  crossing(sw) = ...; update(sw) = ...; }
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
    Outputs,
}

impl Section {
    pub fn keyword(self) -> &'static str {
        match self {
            Section::Parameters => "parameters",
            Section::Inputs => "inputs",
            Section::States => "states",
            Section::Switches => "switches",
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
    /// `#[frozen]`: left out of linear analysis (states only).
    pub frozen: bool,
}

pub enum Equation {
    Let {
        name: Ident,
        value: Expr,
    },
    /// `target(arg) = value` with target in der / crossing / update.
    Special {
        kind: Ident,
        arg: Ident,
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
    pub equations: Vec<Equation>,
    /// Errors found while parsing equations, reported with the rest.
    pub parse_errors: Vec<syn::Error>,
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
                "outputs" => Section::Outputs,
                other => {
                    return Err(syn::Error::new(
                        keyword.span(),
                        format!(
                            "unknown section `{other}`: expected `code`, `parameters`, `inputs`, \
                             `states`, `switches`, `outputs` or `equations`"
                        ),
                    ))
                }
            };
            let content;
            braced!(content in body);
            let mut items = Vec::new();
            while !content.is_empty() {
                items.push(parse_item(&content, section)?);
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

fn parse_item(input: ParseStream, section: Section) -> syn::Result<Item> {
    let attrs = input.call(Attribute::parse_outer)?;
    let docs = doc_lines(&attrs);
    let frozen = attrs.iter().any(|a| a.path().is_ident("frozen"));
    if let Some(other) = attrs
        .iter()
        .find(|a| !a.path().is_ident("doc") && !a.path().is_ident("frozen"))
    {
        return Err(syn::Error::new_spanned(
            other,
            "only doc comments and `#[frozen]` (on states) are allowed here",
        ));
    }
    if let Some(attr) = attrs.iter().find(|a| a.path().is_ident("frozen")) {
        if section != Section::States {
            return Err(syn::Error::new_spanned(
                attr,
                "`#[frozen]` applies to states only",
            ));
        }
    }
    let name: Ident = input.parse()?;
    input.parse::<Token![:]>()?;
    let shape_span = input.span();
    let shape = parse_shape(input, section)?;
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
    Ok(Item {
        docs,
        name,
        shape,
        shape_span,
        unit,
        default,
        frozen,
    })
}

fn parse_shape(input: ParseStream, section: Section) -> syn::Result<Shape> {
    if input.peek(syn::token::Bracket) {
        let span = input.span();
        let inner;
        bracketed!(inner in input);
        let element = parse_shape(&inner, section)?;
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
                "unknown type `{other}`: expected `f64`, `[f64; N]`, `[[f64; C]; R]`, `Table<C>` or `Table2<N>`"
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
                    syn::Pat::Ident(p) => p.ident.clone(),
                    other => {
                        component
                            .parse_errors
                            .push(syn::Error::new_spanned(other, "expected `let name = ...;`"));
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
                 `crossing(switch) = ...;` or `update(switch) = ...;`",
            )),
        }
    }
    Ok(())
}

fn equation(left: Expr, value: Expr) -> syn::Result<Equation> {
    match left {
        Expr::Path(path) if path.path.get_ident().is_some() => Ok(Equation::Output {
            name: path.path.get_ident().cloned().unwrap_or_else(|| Ident::new("_", Span::call_site())),
            value,
        }),
        Expr::Call(call) => {
            let kind = match &*call.func {
                Expr::Path(p) => p.path.get_ident().cloned(),
                _ => None,
            };
            let arg = match call.args.first() {
                Some(Expr::Path(p)) if call.args.len() == 1 => p.path.get_ident().cloned(),
                _ => None,
            };
            match (kind, arg) {
                (Some(kind), Some(arg))
                    if ["der", "crossing", "update"].contains(&kind.to_string().as_str()) =>
                {
                    Ok(Equation::Special { kind, arg, value })
                }
                _ => Err(syn::Error::new_spanned(
                    call,
                    "the left side must be an output name, `der(state)`, `crossing(switch)` or `update(switch)`",
                )),
            }
        }
        other => Err(syn::Error::new_spanned(
            other,
            "the left side must be an output name, `der(state)`, `crossing(switch)` or `update(switch)`",
        )),
    }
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
