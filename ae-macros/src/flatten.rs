//! `#[flatten]` models: a model whose parts are all components, compiled into one
//! component at compile time.
//!
//! Every `component!` leaves its declaration behind in a hidden macro of the same name
//! as its type (`RigidBody!`), so that wherever the type is in scope the declaration
//! is too. A flattened `model!` emits its struct, then asks each part type's macro for
//! its declaration in turn (each hands it on to `__flatten!` with the ones gathered so
//! far). With all of them, `__flatten!` lowers every part into one expression graph:
//! a part's states, switches and parameters become the model's, offset; a connected
//! input is the node of the output that feeds it; an unconnected one is an input of
//! the model. The graph is then generated as one component would be (`expand.rs`):
//! straight-line code for the outputs and derivatives with the parts' common
//! subexpressions shared, and one symbolic Jacobian through the whole model.

use std::collections::HashMap;

use proc_macro2::{Literal, Span, TokenStream};
use quote::{format_ident, quote};
use syn::parse::{Parse, ParseStream};
use syn::punctuated::Punctuated;
use syn::{braced, bracketed, Ident, Token};

use crate::ast::{key, Component, Item, Section};
use crate::graph::{Graph, Id, Leaf, Node};
use crate::lower::{default_values, item_defaults, Initial, Lowered, Requirement};
use crate::model::{Holding, Index, ModelDecl, Segment};

/// Path of `__flatten!` as the calling crate names it.
fn callback() -> TokenStream {
    use proc_macro_crate::{crate_name, FoundCrate};
    match crate_name("ae") {
        // `ae` names itself `ae` too (`extern crate self as ae`), for its doctests
        // are other crates with its manifest.
        Ok(FoundCrate::Itself) => quote!(::ae::__flatten),
        Ok(FoundCrate::Name(name)) => {
            let root = format_ident!("{}", name.replace('-', "_"));
            quote!(::#root::__flatten)
        }
        Err(_) => quote!(::ae_macros::__flatten),
    }
}

/// The hidden macro a `component!` leaves behind: `Name! { callback; tokens }` expands
/// to `callback! { tokens kind { declaration } Name }`. `library` says the declaration
/// is a whole `library!` holding the component (whose functions it uses).
pub fn carrier(name: &Ident, library: bool, declaration: &TokenStream) -> TokenStream {
    use std::sync::atomic::{AtomicUsize, Ordering};
    // `macro_export` names are crate-wide: a count keeps two same-named components
    // in different modules apart.
    static COUNT: AtomicUsize = AtomicUsize::new(0);
    let n = COUNT.fetch_add(1, Ordering::Relaxed);
    let carrier = format_ident!("__ae_declaration_{}_{}", name, n);
    let kind = if library {
        quote!(library)
    } else {
        quote!(component)
    };
    quote! {
        #[doc(hidden)]
        #[macro_export]
        #[allow(non_local_definitions)]
        macro_rules! #carrier {
            ($callback:path; $($pass:tt)*) => {
                $callback! { $($pass)* #kind { #declaration } #name }
            };
        }
        #[doc(hidden)]
        #[allow(unused_imports)]
        pub use #carrier as #name;
    }
}

/// The macro path of a part type: the type's path without its generic arguments.
fn macro_path(ty: &syn::Type) -> syn::Result<syn::Path> {
    match ty {
        syn::Type::Path(p) if p.qself.is_none() => {
            let mut path = p.path.clone();
            if let Some(last) = path.segments.last_mut() {
                if !last.arguments.is_empty() {
                    return Err(syn::Error::new_spanned(
                        ty,
                        "a flattened model holds components without sizes (for now)",
                    ));
                }
                last.arguments = syn::PathArguments::None;
            }
            Ok(path)
        }
        _ => Err(syn::Error::new_spanned(
            ty,
            "a part of a flattened model is a component type",
        )),
    }
}

/// The length of an array field, `[T; 4]`.
fn array_len(ty: &syn::Type) -> syn::Result<usize> {
    match ty {
        syn::Type::Array(array) => match &array.len {
            syn::Expr::Lit(syn::ExprLit {
                lit: syn::Lit::Int(n),
                ..
            }) => n.base10_parse(),
            other => Err(syn::Error::new_spanned(
                other,
                "the length of an array in a flattened model is a number",
            )),
        },
        _ => Err(syn::Error::new_spanned(
            ty,
            "a flattened model has a fixed number of parts: `[T; N]`, not `Vec<T>`",
        )),
    }
}

/// What `model!` emits for a `#[flatten]` model: its struct and the first request for
/// a declaration (`source` is the model's own tokens, handed on to `__flatten!`).
pub fn start(model: &ModelDecl, source: TokenStream) -> TokenStream {
    let mut tokens = crate::model::declaration(model);
    let mut errors = model.check();
    let mut types: Vec<syn::Path> = Vec::new();
    for field in &model.fields {
        if let Holding::Many = field.holding {
            if let Err(e) = array_len(&field.ty) {
                errors.push(e);
            }
        }
        match macro_path(&field.part) {
            Ok(path) if !types.contains(&path) => types.push(path),
            Ok(_) => {}
            Err(e) => errors.push(e),
        }
    }
    if model.fields.is_empty() {
        errors.push(syn::Error::new(
            model.name.span(),
            "a flattened model needs parts",
        ));
    }
    if !model.exposed.is_empty() {
        errors.push(syn::Error::new(
            model.exposed[0].alias.span(),
            "a flattened model names its ports by path (`rb.q`): `expose` is not needed",
        ));
    }
    if !errors.is_empty() {
        tokens.extend(errors.iter().map(syn::Error::to_compile_error));
        tokens.extend(crate::expand::component_impl(
            &empty(model),
            Lowered::default(),
        ));
        return tokens;
    }
    let callback = callback();
    let (first, rest) = (&types[0], &types[1..]);
    tokens.extend(quote! {
        #first! { #callback; { #source } [ #(#rest);* ] }
    });
    tokens
}

/// One part type's declaration, as its macro handed it on.
pub struct Declaration {
    library: bool,
    tokens: TokenStream,
    name: Ident,
}

/// The input of `__flatten!`: the model, the part types whose declarations are still
/// to be asked for, and those gathered.
pub struct Request {
    model: TokenStream,
    pending: Vec<syn::Path>,
    declarations: Vec<Declaration>,
}

impl Parse for Request {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let content;
        braced!(content in input);
        let model: TokenStream = content.parse()?;
        let list;
        bracketed!(list in input);
        let pending = Punctuated::<syn::Path, Token![;]>::parse_terminated(&list)?
            .into_iter()
            .collect();
        let mut declarations = Vec::new();
        while !input.is_empty() {
            let kind: Ident = input.parse()?;
            let body;
            braced!(body in input);
            let tokens: TokenStream = body.parse()?;
            let name: Ident = input.parse()?;
            declarations.push(Declaration {
                library: kind == "library",
                tokens,
                name,
            });
        }
        Ok(Request {
            model,
            pending,
            declarations,
        })
    }
}

/// `__flatten!`: ask for the next declaration, or, with all of them, generate the
/// model's `impl Component`.
pub fn step(input: TokenStream) -> TokenStream {
    let request = match syn::parse2::<Request>(input) {
        Ok(request) => request,
        Err(e) => return e.to_compile_error(),
    };
    if let Some((next, rest)) = request.pending.split_first() {
        let callback = callback();
        let model = &request.model;
        let declarations = request.declarations.iter().map(|d| {
            let (tokens, name) = (&d.tokens, &d.name);
            let kind = if d.library {
                quote!(library)
            } else {
                quote!(component)
            };
            quote!(#kind { #tokens } #name)
        });
        return quote! {
            #next! { #callback; { #model } [ #(#rest);* ] #(#declarations)* }
        };
    }
    let model = match syn::parse2::<ModelDecl>(request.model) {
        Ok(model) => model,
        Err(e) => return e.to_compile_error(),
    };
    match fuse(&model, &request.declarations) {
        Ok(tokens) => tokens,
        Err(errors) => {
            // With an empty `impl Component`, so that the uses of the model add no
            // errors of their own.
            let mut tokens: TokenStream = errors.iter().map(syn::Error::to_compile_error).collect();
            tokens.extend(crate::expand::component_impl(
                &empty(&model),
                Lowered::default(),
            ));
            tokens
        }
    }
}

/// A part type: its declaration, lowered.
struct Type {
    component: Component,
    lowered: Lowered,
}

/// One part of the model: `rb`, or an element of an array, `en[2]`.
struct Part {
    label: String,
    /// The field holding it, under `self`: `rb`, `en[2]`.
    access: TokenStream,
    ty: usize,
}

/// Where an item lies in its section: `(offset, len)`.
fn find_port(component: &Component, section: Section, name: &str) -> Option<(usize, usize)> {
    let mut offset = 0;
    for item in component.items(section) {
        let len = item.shape.len();
        if key(&item.name).eq_ignore_ascii_case(name) {
            return Some((offset, len));
        }
        offset += len;
    }
    None
}

fn names(component: &Component, section: Section) -> String {
    component
        .items(section)
        .map(|i| format!("`{}`", key(&i.name)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The model's parts and their types, and the connections between them.
struct Wiring {
    types: Vec<Type>,
    parts: Vec<Part>,
    /// The first part of every field, and how many it holds.
    fields: Vec<(usize, usize)>,
    /// `(part, input scalar)` to the `(part, output scalar)` feeding it.
    sources: HashMap<(usize, usize), (usize, usize)>,
}

impl Wiring {
    /// The elements an endpoint's first segment names: each of its field's for
    /// `part[k]` (`Some(k)`), else the one it names (`None`, resolved by `part`).
    fn elements(&self, model: &ModelDecl, segment: &Segment) -> Vec<Option<usize>> {
        let each = match &segment.index {
            Some(Index::Each(_)) => model
                .field(&segment.name)
                .map(|(f, _)| self.fields[f].1)
                .unwrap_or(0),
            _ => 0,
        };
        if each > 0 {
            (0..each).map(Some).collect()
        } else {
            vec![None]
        }
    }

    /// The part named by the first segment of an endpoint (`k`: the element of the
    /// loop of an element-wise link).
    fn part(&self, model: &ModelDecl, segment: &Segment, k: Option<usize>) -> syn::Result<usize> {
        let span = segment.name.span();
        let (f, field) = model
            .field(&segment.name)
            .ok_or_else(|| syn::Error::new(span, "not a field of this model"))?;
        let (first, count) = self.fields[f];
        let element = match (&field.holding, &segment.index) {
            (Holding::One, _) => 0,
            (Holding::Many, Some(Index::Fixed(n))) => n.base10_parse()?,
            (Holding::Many, Some(Index::Each(_))) => k.unwrap_or(0),
            (Holding::Many, None) => {
                return Err(syn::Error::new(
                    span,
                    format!(
                        "`{}` is an array: name one element, `{0}[0]`",
                        key(&segment.name)
                    ),
                ))
            }
        };
        if element >= count {
            return Err(syn::Error::new(
                span,
                format!(
                    "`{}` has {count} elements (counted from 0)",
                    key(&segment.name)
                ),
            ));
        }
        Ok(first + element)
    }

    /// Connect `from` to `to` for one element of the loop, if any.
    fn connect(
        &mut self,
        model: &ModelDecl,
        link: &crate::model::LinkDecl,
        k: Option<usize>,
    ) -> syn::Result<()> {
        for end in [&link.from, &link.to] {
            if end.segments.len() > 2 {
                return Err(syn::Error::new(
                    end.segments[2].name.span(),
                    "the parts of a flattened model are components: `part.port` at most",
                ));
            }
        }
        let from = self.part(model, &link.from.segments[0], k)?;
        let to = self.part(model, &link.to.segments[0], k)?;
        let (from_type, to_type) = (self.parts[from].ty, self.parts[to].ty);
        let port =
            |end: &crate::model::Endpoint| -> syn::Result<Option<(String, Span, Option<usize>)>> {
                let Some(segment) = end.segments.get(1) else {
                    return Ok(None);
                };
                let element = match &segment.index {
                    Some(Index::Fixed(n)) => Some(n.base10_parse()?),
                    Some(Index::Each(k)) => {
                        return Err(syn::Error::new(k.span(), "a port's element is a number"))
                    }
                    None => None,
                };
                Ok(Some((key(&segment.name), segment.name.span(), element)))
            };
        let (from_port, to_port) = (port(&link.from)?, port(&link.to)?);
        let span = link.to.segments[0].name.span();
        let pairs = match (from_port, to_port) {
            (None, None) => {
                let (source, sink) = (
                    &self.types[from_type].component,
                    &self.types[to_type].component,
                );
                let shared: Vec<_> = source
                    .items(Section::Outputs)
                    .map(|i| key(&i.name))
                    .filter(|name| find_port(sink, Section::Inputs, name).is_some())
                    .map(|name| ((name.clone(), span, None), (name, span, None)))
                    .collect();
                if shared.is_empty() {
                    return Err(syn::Error::new(
                        span,
                        format!(
                            "`{}` has no input named as an output of `{}`",
                            self.parts[to].label, self.parts[from].label
                        ),
                    ));
                }
                shared
            }
            (Some(p), None) => vec![(p.clone(), (p.0, p.1, None))],
            (None, Some(q)) => vec![((q.0.clone(), q.1, None), q)],
            (Some(p), Some(q)) => vec![(p, q)],
        };
        for ((out_name, out_span, out_element), (in_name, in_span, in_element)) in pairs {
            let lookup =
                |part: usize, section: Section, name: &str, span: Span, element: Option<usize>| {
                    let part_ref = &self.parts[part];
                    let component = &self.types[part_ref.ty].component;
                    let kind = if section == Section::Outputs {
                        "output"
                    } else {
                        "input"
                    };
                    let (offset, len) = find_port(component, section, name).ok_or_else(|| {
                        syn::Error::new(
                            span,
                            format!(
                                "`{}` ({}) has no {kind} `{name}`; its {kind}s are {}",
                                part_ref.label,
                                key(&component.name),
                                names(component, section)
                            ),
                        )
                    })?;
                    match element {
                        Some(e) if e >= len => Err(syn::Error::new(
                            span,
                            format!(
                                "`{}.{name}` has {len} elements (counted from 0)",
                                part_ref.label
                            ),
                        )),
                        Some(e) => Ok((offset + e, 1)),
                        None => Ok((offset, len)),
                    }
                };
            let (out_offset, out_len) =
                lookup(from, Section::Outputs, &out_name, out_span, out_element)?;
            let (in_offset, in_len) = lookup(to, Section::Inputs, &in_name, in_span, in_element)?;
            if out_len != in_len {
                return Err(syn::Error::new(
                    in_span,
                    format!(
                        "size mismatch: `{}.{out_name}` holds {out_len} values, `{}.{in_name}` {in_len}",
                        self.parts[from].label, self.parts[to].label
                    ),
                ));
            }
            for j in 0..in_len {
                if self
                    .sources
                    .insert((to, in_offset + j), (from, out_offset + j))
                    .is_some()
                {
                    return Err(syn::Error::new(
                        in_span,
                        format!(
                            "`{}.{in_name}` has two sources: a port takes one connection",
                            self.parts[to].label
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// The values of `fixed { .. }`: numbers in the equations, no longer parameters to
/// set or inputs to feed.
#[derive(Default)]
struct Fixed {
    /// By `(part, parameter, element)`.
    params: HashMap<(usize, usize, usize), f64>,
    /// By `(part, input scalar)`.
    inputs: HashMap<(usize, usize), f64>,
    /// Every fixed item, by path (`xf[2].loc`).
    names: Vec<crate::ast::FixedItem>,
}

/// Where a fixed item lies in its part: parameter number `q`, or the inputs from
/// scalar `offset`.
#[derive(Clone, Copy)]
enum Slot {
    Parameter(usize),
    Input(usize),
}

impl Fixed {
    /// Item `path` of part `part`, at `slot`, fixed to `values`.
    fn add(&mut self, part: usize, slot: Slot, path: String, values: Vec<f64>) {
        for (j, &v) in values.iter().enumerate() {
            match slot {
                Slot::Parameter(q) => self.params.insert((part, q, j), v),
                Slot::Input(offset) => self.inputs.insert((part, offset + j), v),
            };
        }
        self.names.push(crate::ast::FixedItem {
            path,
            values,
            parameter: matches!(slot, Slot::Parameter(_)),
        });
    }

    fn has(&self, path: &str) -> bool {
        self.names.iter().any(|f| f.path == path)
    }
}

/// The parameters and inputs of `component`, each with where it lies.
fn slots(component: &Component) -> Vec<(&Item, Slot)> {
    let mut all: Vec<(&Item, Slot)> = component
        .items(Section::Parameters)
        .enumerate()
        .map(|(q, item)| (item, Slot::Parameter(q)))
        .collect();
    let mut offset = 0;
    for item in component.items(Section::Inputs) {
        all.push((item, Slot::Input(offset)));
        offset += item.shape.len();
    }
    all
}

/// The parameter or input of `component` named `name` (parameters first), and where.
fn item_slot<'c>(component: &'c Component, name: &str) -> Option<(&'c Item, Slot)> {
    slots(component)
        .into_iter()
        .find(|(item, _)| key(&item.name).eq_ignore_ascii_case(name))
}

impl Wiring {
    /// `fixed { .. }` resolved and checked: every target a parameter or an
    /// unconnected input of a part, whole, fixed once, to values of its shape and in
    /// its range.
    fn fixed(&self, model: &ModelDecl) -> Result<Fixed, Vec<syn::Error>> {
        let mut fixed = Fixed::default();
        let mut errors = Vec::new();
        for decl in &model.fixed {
            if let Err(e) = self.fix(model, decl, &mut fixed) {
                errors.push(e);
            }
        }
        if let Some(tunable) = &model.fix_rest {
            match self.tunable(model, tunable) {
                Ok(tunable) => self.fix_the_rest(&tunable, &mut fixed),
                Err(e) => errors.push(e),
            }
        }
        if errors.is_empty() {
            Ok(fixed)
        } else {
            Err(errors)
        }
    }

    /// The paths (`gu.tst`, lowercase) `* except ..` leaves to be set at run time, each
    /// checked to be a parameter or input of its part.
    fn tunable(
        &self,
        model: &ModelDecl,
        tunable: &[crate::model::Endpoint],
    ) -> syn::Result<std::collections::HashSet<String>> {
        let mut paths = std::collections::HashSet::new();
        for end in tunable {
            let segments = &end.segments;
            let [first, item] = segments.as_slice() else {
                return Err(syn::Error::new(
                    segments[0].name.span(),
                    "a tunable item is `part.item`",
                ));
            };
            let elements = self.elements(model, first);
            let name = key(&item.name);
            for k in elements {
                let part = self.part(model, first, k)?;
                let component = &self.types[self.parts[part].ty].component;
                if item_slot(component, &name).is_none() {
                    return Err(syn::Error::new(
                        item.name.span(),
                        format!(
                            "`{}` ({}) has no parameter or input `{name}`",
                            self.parts[part].label,
                            key(&component.name)
                        ),
                    ));
                }
                paths.insert(format!("{}.{name}", self.parts[part].label).to_ascii_lowercase());
            }
        }
        Ok(paths)
    }

    /// Whether some of the `len` scalars at `slot` of part `part` are a connected input.
    fn fed(&self, part: usize, slot: Slot, len: usize) -> bool {
        match slot {
            Slot::Input(offset) => {
                (offset..offset + len).any(|j| self.sources.contains_key(&(part, j)))
            }
            Slot::Parameter(_) => false,
        }
    }

    /// `* except ..`: every parameter and unconnected input not fixed yet nor left
    /// tunable, fixed at its default (tables stay settable).
    fn fix_the_rest(&self, tunable: &std::collections::HashSet<String>, fixed: &mut Fixed) {
        for (p, part) in self.parts.iter().enumerate() {
            let component = &self.types[part.ty].component;
            for (item, slot) in slots(component) {
                let path = format!("{}.{}", part.label, key(&item.name));
                let table = !matches!(item.shape, crate::ast::Shape::Real { .. });
                let fed = self.fed(p, slot, item.shape.len());
                let settled = tunable.contains(&path.to_ascii_lowercase()) || fixed.has(&path);
                if table || fed || settled {
                    continue;
                }
                fixed.add(p, slot, path, item_defaults(item));
            }
        }
    }

    fn fix(
        &self,
        model: &ModelDecl,
        decl: &crate::model::FixedDecl,
        fixed: &mut Fixed,
    ) -> syn::Result<()> {
        let segments = &decl.target.segments;
        let span = segments[0].name.span();
        let item_segment =
            match segments.as_slice() {
                [_, item] if item.index.is_none() => item,
                _ => return Err(syn::Error::new(
                    span,
                    "a fixed value is `part.item = value` (a whole parameter or input of a part)",
                )),
            };
        let elements = self.elements(model, &segments[0]);
        let name = key(&item_segment.name);
        let item_span = item_segment.name.span();
        for k in elements {
            let part = self.part(model, &segments[0], k)?;
            let label = &self.parts[part].label;
            let component = &self.types[self.parts[part].ty].component;
            let Some((item, slot)) = item_slot(component, &name) else {
                return Err(syn::Error::new(
                    item_span,
                    format!(
                        "`{label}` ({}) has no parameter or input `{name}`; its parameters \
                         are {}, its inputs {}",
                        key(&component.name),
                        names(component, Section::Parameters),
                        names(component, Section::Inputs)
                    ),
                ));
            };
            if !matches!(item.shape, crate::ast::Shape::Real { .. }) {
                return Err(syn::Error::new(
                    item_span,
                    format!("`{label}.{name}` is a table: tables are set at run time"),
                ));
            }
            let values = default_values(item, &decl.value)?;
            for &v in &values {
                let outside = item.range.as_ref().is_some_and(|r| !r.contains(v));
                if outside || (item.integer && v.fract() != 0.0) {
                    return Err(syn::Error::new_spanned(
                        &decl.value,
                        format!(
                            "{v} is not a value `{label}.{name}` takes{}",
                            crate::expand::range_doc(item)
                                .map(|r| format!(" ({r})"))
                                .unwrap_or_default()
                        ),
                    ));
                }
            }
            let path = format!("{label}.{}", key(&item.name));
            if fixed.has(&path) {
                return Err(syn::Error::new(
                    item_span,
                    format!("`{path}` is fixed twice"),
                ));
            }
            if self.fed(part, slot, values.len()) {
                return Err(syn::Error::new(
                    item_span,
                    format!("`{path}` is connected: a fixed value would never be read"),
                ));
            }
            fixed.add(part, slot, path, values);
        }
        Ok(())
    }
}

/// Lowers the parts into one graph, each node of a part's graph once, on demand: a
/// connected input is the node of its source's output, so the nodes are imported in
/// the order the data flows (a depth-first walk; a cycle is an algebraic loop).
struct Importer<'a> {
    wiring: &'a Wiring,
    fixed: &'a Fixed,
    graph: Graph,
    /// Per part, per node of its graph: the node in the model's graph.
    memo: Vec<Vec<Option<Id>>>,
    open: Vec<Vec<bool>>,
    x_offset: Vec<usize>,
    switch_offset: Vec<usize>,
    param_offset: Vec<usize>,
    /// Per part, per input scalar: the model's input scalar, when unconnected.
    inputs: Vec<Vec<Option<usize>>>,
}

impl Importer<'_> {
    fn lowered(&self, part: usize) -> &Lowered {
        &self.wiring.types[self.wiring.parts[part].ty].lowered
    }

    /// The nodes `(part, node)` depends on.
    fn dependencies(&self, part: usize, node: Id) -> Vec<(usize, Id)> {
        let graph = &self.lowered(part).graph;
        match graph.nodes[node] {
            Node::Leaf(Leaf::Input(k)) => match self.wiring.sources.get(&(part, k)) {
                Some(&(source, m)) => vec![(source, self.lowered(source).outputs[m])],
                None => vec![],
            },
            _ => graph
                .children(node)
                .into_iter()
                .map(|c| (part, c))
                .collect(),
        }
    }

    fn import(&mut self, part: usize, root: Id) -> Result<Id, String> {
        let mut stack = vec![(part, root)];
        while let Some(&(p, n)) = stack.last() {
            if self.memo[p][n].is_some() {
                stack.pop();
                continue;
            }
            if self.open[p][n] {
                let id = self.build(p, n);
                self.memo[p][n] = Some(id);
                self.open[p][n] = false;
                stack.pop();
                continue;
            }
            self.open[p][n] = true;
            for (q, m) in self.dependencies(p, n) {
                if self.open[q][m] {
                    return Err(format!(
                        "an algebraic loop runs through `{}` and `{}`: break it with a state \
                         (a lag) on one of the links",
                        self.wiring.parts[p].label, self.wiring.parts[q].label
                    ));
                }
                if self.memo[q][m].is_none() {
                    stack.push((q, m));
                }
            }
        }
        Ok(self.memo[part][root].unwrap_or(0))
    }

    /// The node of the model's graph for node `n` of part `p`, whose dependencies are
    /// imported.
    fn build(&mut self, p: usize, n: Id) -> Id {
        let node = self.lowered(p).graph.nodes[n];
        let memo = &self.memo[p];
        let m = |id: Id| memo[id].unwrap_or(0);
        let param = |param: usize| self.param_offset[p] + param;
        match node {
            Node::Const(bits) => self.graph.constant(f64::from_bits(bits)),
            Node::Leaf(leaf) => match leaf {
                Leaf::Input(k) => match self.wiring.sources.get(&(p, k)) {
                    Some(&(source, out)) => {
                        let root = self.lowered(source).outputs[out];
                        self.memo[source][root].unwrap_or(0)
                    }
                    None => match self.fixed.inputs.get(&(p, k)) {
                        Some(&value) => self.graph.constant(value),
                        None => {
                            let k = self.inputs[p][k].unwrap_or(0);
                            self.graph.leaf(Leaf::Input(k))
                        }
                    },
                },
                Leaf::State(k) => self.graph.leaf(Leaf::State(self.x_offset[p] + k)),
                Leaf::Switch(k) => self.graph.leaf(Leaf::Switch(self.switch_offset[p] + k)),
                Leaf::Param { param: q, element } => {
                    match self.fixed.params.get(&(p, q, element)) {
                        Some(&value) => self.graph.constant(value),
                        None => self.graph.leaf(Leaf::Param {
                            param: param(q),
                            element,
                        }),
                    }
                }
                // Refused before (`fuse`): no part has sample states.
                // (No part holds values: a part is a component.)
                Leaf::Sample(_) | Leaf::Time | Leaf::Held(_) => self.graph.leaf(leaf),
            },
            node => copy_node(&mut self.graph, node, &m, &param),
        }
    }

    fn all(&mut self, part: usize, roots: &[Id]) -> Result<Vec<Id>, String> {
        roots.iter().map(|&id| self.import(part, id)).collect()
    }
}

/// Node `node` in `graph`, its operands mapped by `m` and its table parameters by
/// `param` (a leaf is the caller's).
fn copy_node(
    graph: &mut Graph,
    node: Node,
    m: &dyn Fn(Id) -> Id,
    param: &dyn Fn(usize) -> usize,
) -> Id {
    match node {
        Node::Const(bits) => graph.constant(f64::from_bits(bits)),
        Node::Leaf(leaf) => graph.leaf(leaf),
        // Refused before (`fuse`): no part draws.
        Node::Draw(..) => graph.constant(f64::NAN),
        Node::Add(a, b) => {
            let (a, b) = (m(a), m(b));
            graph.add(a, b)
        }
        Node::Sub(a, b) => {
            let (a, b) = (m(a), m(b));
            graph.sub(a, b)
        }
        Node::Mul(a, b) => {
            let (a, b) = (m(a), m(b));
            graph.mul(a, b)
        }
        Node::Div(a, b) => {
            let (a, b) = (m(a), m(b));
            graph.div(a, b)
        }
        Node::Neg(a) => {
            let a = m(a);
            graph.neg(a)
        }
        Node::Call(f, a) => {
            let a = m(a);
            graph.call(f, a)
        }
        Node::Call2(f, a, b) => {
            let (a, b) = (m(a), m(b));
            graph.call2(f, a, b)
        }
        Node::Powi(a, k) => {
            let a = m(a);
            graph.powi(a, k)
        }
        Node::Cmp(op, a, b) => {
            let (a, b) = (m(a), m(b));
            graph.cmp(op, a, b)
        }
        Node::And(a, b) => {
            let (a, b) = (m(a), m(b));
            graph.and(a, b)
        }
        Node::Or(a, b) => {
            let (a, b) = (m(a), m(b));
            graph.or(a, b)
        }
        Node::Not(a) => {
            let a = m(a);
            graph.not(a)
        }
        Node::Select(c, a, b) => {
            let (c, a, b) = (m(c), m(a), m(b));
            graph.select(c, a, b)
        }
        Node::Lookup { param: q, col, arg } => {
            let arg = m(arg);
            graph.lookup(param(q), col, arg)
        }
        Node::Slope { param: q, col, arg } => {
            let arg = m(arg);
            graph.slope(param(q), col, arg)
        }
        Node::Lookup2 {
            param: q,
            col,
            a1,
            a2,
        } => {
            let (a1, a2) = (m(a1), m(a2));
            graph.lookup2(param(q), col, a1, a2)
        }
        Node::Slope2 {
            param: q,
            col,
            a1,
            a2,
            wrt,
        } => {
            let (a1, a2) = (m(a1), m(a2));
            graph.slope2(param(q), col, a1, a2, wrt)
        }
    }
}

/// The flattened model as one component's declaration: its items (parameters,
/// inputs, states, switches, outputs) and its parts (`crate::ast::Component::parts`).
fn declared(
    model: &ModelDecl,
    sections: Vec<Vec<Item>>,
    parts: Vec<(String, TokenStream)>,
    fixed: Vec<crate::ast::FixedItem>,
) -> Component {
    let keyword = |section: Section| Ident::new(section.keyword(), Span::call_site());
    let order = [
        Section::Parameters,
        Section::Inputs,
        Section::States,
        Section::Switches,
        Section::Outputs,
    ];
    Component {
        attrs: Vec::new(),
        vis: model.vis.clone(),
        name: model.name.clone(),
        code: None,
        sections: order
            .iter()
            .zip(sections)
            .map(|(&section, items)| (section, keyword(section), items))
            .collect(),
        clock: None,
        equations: Vec::new(),
        parse_errors: Vec::new(),
        sizes: Vec::new(),
        sizes_wrong: false,
        assignment: Vec::new(),
        library: Default::default(),
        parts,
        fixed,
    }
}

/// A model whose flattening failed, as a component of nothing.
fn empty(model: &ModelDecl) -> Component {
    declared(model, vec![Vec::new(); 5], Vec::new(), Vec::new())
}

/// An item of part `part` as the model declares it: named by its path.
fn labelled(item: &Item, part: &Part) -> Item {
    let mut item = item.clone();
    item.label = Some(format!("{}.{}", part.label, key(&item.name)));
    item.owner = Some(part.access.clone());
    item
}

/// The model's `impl Component`, from the declarations of its part types.
fn fuse(model: &ModelDecl, declarations: &[Declaration]) -> Result<TokenStream, Vec<syn::Error>> {
    let here = model.name.span();
    let error = |message: String| vec![syn::Error::new(here, message)];
    let mut types = Vec::new();
    let mut type_index: HashMap<String, usize> = HashMap::new();
    for declaration in declarations {
        let name = key(&declaration.name);
        let component = if declaration.library {
            crate::library::component_in(declaration.tokens.clone(), &name)
        } else {
            syn::parse2::<Component>(declaration.tokens.clone())
        }
        .map_err(|e| error(format!("the declaration of `{name}` does not parse: {e}")))?;
        if !component.sizes.is_empty() {
            return Err(error(format!(
                "`{name}` has sizes, which a flattened model cannot hold yet; leave out \
                 `#[flatten]`"
            )));
        }
        let lowered = crate::lower::lower(&component)
            .map_err(|_| error(format!("the declaration of `{name}` has errors")))?;
        if lowered.clock.is_some() || !lowered.graph.sites.is_empty() {
            return Err(error(format!(
                "`{name}` has sample states or random draws, which a flattened model cannot \
                 hold yet; leave out `#[flatten]`"
            )));
        }
        type_index.insert(name, types.len());
        types.push(Type { component, lowered });
    }
    let mut wiring = Wiring {
        types,
        parts: Vec::new(),
        fields: Vec::new(),
        sources: HashMap::new(),
    };
    for field in &model.fields {
        let type_name = macro_path(&field.part)
            .ok()
            .and_then(|p| p.segments.last().map(|s| key(&s.ident)))
            .unwrap_or_default();
        let ty = *type_index
            .get(&type_name)
            .ok_or_else(|| error(format!("no declaration of `{type_name}` was found")))?;
        let (name, label) = (&field.name, key(&field.name));
        let first = wiring.parts.len();
        match field.holding {
            Holding::One => wiring.parts.push(Part {
                label,
                access: quote!(#name),
                ty,
            }),
            Holding::Many => {
                let len = array_len(&field.ty).map_err(|e| vec![e])?;
                for k in 0..len {
                    let index = Literal::usize_unsuffixed(k);
                    wiring.parts.push(Part {
                        label: format!("{label}[{k}]"),
                        access: quote!(#name[#index]),
                        ty,
                    });
                }
            }
        }
        wiring.fields.push((first, wiring.parts.len() - first));
    }
    let mut errors = Vec::new();
    for link in &model.links {
        let elements = wiring.elements(model, &link.from.segments[0]);
        for k in elements {
            if let Err(e) = wiring.connect(model, link, k) {
                errors.push(e);
                break;
            }
        }
    }
    if !errors.is_empty() {
        return Err(errors);
    }
    let fixed = wiring.fixed(model)?;

    // The model's items, part after part, and where each part's lie among them.
    let mut sections: Vec<Vec<Item>> = vec![Vec::new(); 5];
    let (mut x_offset, mut switch_offset, mut param_offset, mut inputs) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let (mut nx, mut ns, mut np, mut nu) = (0, 0, 0, 0);
    for (p, part) in wiring.parts.iter().enumerate() {
        let component = &wiring.types[part.ty].component;
        x_offset.push(nx);
        switch_offset.push(ns);
        param_offset.push(np);
        let mut map = Vec::new();
        let mut offset = 0;
        for item in component.items(Section::Inputs) {
            let len = item.shape.len();
            let connected = (0..len)
                .filter(|j| wiring.sources.contains_key(&(p, offset + j)))
                .count();
            if fixed.inputs.contains_key(&(p, offset)) {
                // A number in the equations (`Wiring::fixed` checked it is whole).
                map.extend(std::iter::repeat_n(None, len));
            } else if connected == 0 {
                sections[1].push(labelled(item, part));
                map.extend((nu..nu + len).map(Some));
                nu += len;
            } else if connected == len {
                map.extend(std::iter::repeat_n(None, len));
            } else {
                errors.push(syn::Error::new(
                    here,
                    format!(
                        "`{}.{}`: {connected} of its {len} elements are connected; a flattened \
                         model connects an input whole",
                        part.label,
                        key(&item.name)
                    ),
                ));
            }
            offset += len;
        }
        inputs.push(map);
        for (slot, section) in [
            (0, Section::Parameters),
            (2, Section::States),
            (3, Section::Switches),
            (4, Section::Outputs),
        ] {
            sections[slot].extend(component.items(section).map(|i| labelled(i, part)));
        }
        nx += wiring.types[part.ty].lowered.nx;
        ns += wiring.types[part.ty].lowered.ns;
        np += component.items(Section::Parameters).count();
    }
    if !errors.is_empty() {
        return Err(errors);
    }

    let memo = wiring
        .parts
        .iter()
        .map(|part| vec![None; wiring.types[part.ty].lowered.graph.nodes.len()])
        .collect::<Vec<_>>();
    let mut importer = Importer {
        wiring: &wiring,
        fixed: &fixed,
        graph: Graph::default(),
        open: memo.iter().map(|m| vec![false; m.len()]).collect(),
        memo,
        x_offset,
        switch_offset,
        param_offset,
        inputs,
    };
    let mut fused = Lowered {
        graph: Graph::default(),
        derivatives: Vec::new(),
        outputs: Vec::new(),
        crossings: Vec::new(),
        updates: Vec::new(),
        directions: Vec::new(),
        resets: Vec::new(),
        sample_updates: Vec::new(),
        clock: None,
        initial: None,
        requirements: Vec::new(),
        nx,
        nu,
        ns,
    };
    let any_initial = wiring
        .parts
        .iter()
        .any(|p| wiring.types[p.ty].lowered.initial.is_some());
    let (mut initial_x, mut initial_s) = (Vec::new(), Vec::new());
    let (mut values_x, mut values_s) = (Vec::new(), Vec::new());
    let mut computed = false;
    for p in 0..wiring.parts.len() {
        let part = &wiring.parts[p];
        let lowered = &wiring.types[part.ty].lowered;
        let loops = |message: String| vec![syn::Error::new(here, message)];
        fused
            .derivatives
            .extend(importer.all(p, &lowered.derivatives).map_err(loops)?);
        fused
            .outputs
            .extend(importer.all(p, &lowered.outputs).map_err(loops)?);
        fused
            .crossings
            .extend(importer.all(p, &lowered.crossings).map_err(loops)?);
        fused
            .updates
            .extend(importer.all(p, &lowered.updates).map_err(loops)?);
        fused.directions.extend(lowered.directions.iter().copied());
        for (switch, sets) in &lowered.resets {
            let mut set = Vec::new();
            for &(state, id) in sets {
                set.push((
                    importer.x_offset[p] + state,
                    importer.import(p, id).map_err(loops)?,
                ));
            }
            fused.resets.push((importer.switch_offset[p] + switch, set));
        }
        for requirement in &lowered.requirements {
            let condition = importer.import(p, requirement.condition).map_err(loops)?;
            let mut reads = Vec::new();
            for (name, id) in &requirement.reads {
                reads.push((
                    format!("{}.{name}", part.label),
                    importer.import(p, *id).map_err(loops)?,
                ));
            }
            fused.requirements.push(Requirement {
                condition,
                message: format!("{}: {}", part.label, requirement.message),
                reads,
            });
        }
        if any_initial {
            let (px, ps) = (lowered.nx, lowered.ns);
            match &lowered.initial {
                Some(initial) => {
                    computed |= initial.computed;
                    initial_x.extend(importer.all(p, &initial.ids[..px]).map_err(loops)?);
                    initial_s.extend(importer.all(p, &initial.ids[px..px + ps]).map_err(loops)?);
                    values_x.extend_from_slice(&initial.values[..px]);
                    values_s.extend_from_slice(&initial.values[px..px + ps]);
                }
                None => {
                    let component = &wiring.types[part.ty].component;
                    for (section, ids, values) in [
                        (Section::States, &mut initial_x, &mut values_x),
                        (Section::Switches, &mut initial_s, &mut values_s),
                    ] {
                        for item in component.items(section) {
                            for v in item_defaults(item) {
                                ids.push(importer.graph.constant(v));
                                values.push(v);
                            }
                        }
                    }
                }
            }
        }
    }
    if any_initial {
        initial_x.extend(initial_s);
        values_x.extend(values_s);
        fused.initial = Some(Initial {
            ids: initial_x,
            values: values_x,
            computed,
        });
    }
    fused.graph = importer.graph;

    let parts = wiring
        .parts
        .iter()
        .map(|p| (p.label.clone(), p.access.clone()))
        .collect();
    let component = declared(model, sections, parts, fixed.names);
    Ok(crate::expand::component_impl(&component, fused))
}
