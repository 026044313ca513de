//! The `model!` macro: a struct of parts (components, submodels, arrays of either) and
//! its connections, with an implementation of `ae_runtime::Part` that dispatches by
//! route (one `match` per level of nesting) and compile-time checks of the links whose
//! ends are components.
//!
//! ```text
//! pub struct Name {
//!     lo: LongitudinalDerivatives,    // a component or a submodel
//!     en: [Engine; 4],                // an array of a fixed size
//!     fleet: Vec<Airframe>,           // an array sized at run time
//! }
//! connect {
//!     lo => ll;                       // all same-named ports
//!     gu.wm => ll.wm;                 // one port to one port
//!     ap.uvw[2] => x.w;               // one element of a vector port (0-based)
//!     en[k] => xf[k];                 // element-wise, for every k of `en`
//!     lon.ll.q => lat.ld.q;           // paths through submodels
//! }
//! ```

use proc_macro2::{Span, TokenStream};
use quote::{quote, quote_spanned};
use syn::parse::{Parse, ParseStream};
use syn::{braced, bracketed, Attribute, Ident, Token, Type, Visibility};

use crate::expand::runtime;

/// How a field holds its parts.
pub(crate) enum Holding {
    One,
    /// `[T; N]` or `Vec<T>`: indexed, iterated.
    Many,
}

pub(crate) struct Field {
    pub attrs: Vec<Attribute>,
    pub name: Ident,
    pub ty: Type,
    /// The part type (the element type of an array).
    pub part: Type,
    pub holding: Holding,
}

/// An index in an endpoint: a number, or a loop variable meaning "every k".
pub(crate) enum Index {
    Fixed(syn::LitInt),
    Each(Ident),
}

pub(crate) struct Segment {
    pub name: Ident,
    pub index: Option<Index>,
}

pub(crate) struct Endpoint {
    pub segments: Vec<Segment>,
}

pub(crate) struct LinkDecl {
    pub from: Endpoint,
    pub to: Endpoint,
}

/// `alias = path;` in `expose { .. }`: a port of a part, under a name of the model's.
pub(crate) struct Exposed {
    pub alias: Ident,
    pub target: Endpoint,
}

/// `part.item = value;` in `fixed { .. }` (a `#[flatten]` model): a parameter or an
/// unconnected input of a part fixed when the model is compiled, as a number in its
/// equations (`xf[k].eul = 0.0;` fixes every element's).
pub(crate) struct FixedDecl {
    pub target: Endpoint,
    pub value: syn::Expr,
}

pub struct ModelDecl {
    pub attrs: Vec<Attribute>,
    pub vis: Visibility,
    pub name: Ident,
    pub fields: Vec<Field>,
    pub links: Vec<LinkDecl>,
    pub exposed: Vec<Exposed>,
    pub(crate) fixed: Vec<FixedDecl>,
    /// `* except a.b, c.d;` in `fixed { .. }`: every other parameter and unconnected
    /// input of the parts is fixed at its default too, but those listed.
    pub(crate) fix_rest: Option<Vec<Endpoint>>,
    /// `#[flatten]`: compiled into one component (`crate::flatten`).
    pub flatten: bool,
}

fn key(ident: &Ident) -> String {
    crate::ast::key(ident)
}

impl Parse for Field {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let attrs = input.call(Attribute::parse_outer)?;
        let name: Ident = input.parse()?;
        input.parse::<Token![:]>()?;
        let ty: Type = input.parse()?;
        let (part, holding) = match &ty {
            Type::Array(array) => ((*array.elem).clone(), Holding::Many),
            Type::Path(path) => match path.path.segments.last() {
                Some(last) if last.ident == "Vec" => match &last.arguments {
                    syn::PathArguments::AngleBracketed(args) if args.args.len() == 1 => {
                        match args.args.first() {
                            Some(syn::GenericArgument::Type(inner)) => {
                                (inner.clone(), Holding::Many)
                            }
                            _ => (ty.clone(), Holding::One),
                        }
                    }
                    _ => (ty.clone(), Holding::One),
                },
                _ => (ty.clone(), Holding::One),
            },
            _ => (ty.clone(), Holding::One),
        };
        Ok(Field {
            attrs,
            name,
            ty,
            part,
            holding,
        })
    }
}

impl Parse for Segment {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let name = input.call(<Ident as syn::ext::IdentExt>::parse_any)?;
        let index = if input.peek(syn::token::Bracket) {
            let content;
            bracketed!(content in input);
            if content.peek(syn::LitInt) {
                Some(Index::Fixed(content.parse()?))
            } else {
                Some(Index::Each(content.parse()?))
            }
        } else {
            None
        };
        Ok(Segment { name, index })
    }
}

impl Parse for Endpoint {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let mut segments = vec![input.parse::<Segment>()?];
        while input.peek(Token![.]) {
            input.parse::<Token![.]>()?;
            segments.push(input.parse()?);
        }
        Ok(Endpoint { segments })
    }
}

impl Parse for ModelDecl {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let mut attrs = input.call(Attribute::parse_outer)?;
        let before = attrs.len();
        attrs.retain(|a| !a.path().is_ident("flatten"));
        let flatten = attrs.len() < before;
        let vis: Visibility = input.parse()?;
        input.parse::<Token![struct]>()?;
        let name: Ident = input.parse()?;
        let body;
        braced!(body in input);
        let fields = body
            .parse_terminated(Field::parse, Token![,])?
            .into_iter()
            .collect();
        let keyword: Ident = input.parse()?;
        if keyword != "connect" {
            return Err(syn::Error::new(
                keyword.span(),
                "expected `connect { ... }` after the model's fields",
            ));
        }
        let content;
        braced!(content in input);
        let mut links = Vec::new();
        while !content.is_empty() {
            let from: Endpoint = content.parse()?;
            content.parse::<Token![=>]>()?;
            let to: Endpoint = content.parse()?;
            links.push(LinkDecl { from, to });
            if content.is_empty() {
                break;
            }
            content.parse::<Token![;]>()?;
        }
        // `expose { .. }` and `fixed { .. }`, each at most once, in either order.
        let (mut exposed, mut fixed, mut fix_rest) = (Vec::new(), Vec::new(), None);
        let (mut seen_expose, mut seen_fixed) = (false, false);
        while !input.is_empty() {
            let keyword: Ident = input.parse()?;
            let content;
            match keyword.to_string().as_str() {
                "expose" if !seen_expose => {
                    seen_expose = true;
                    braced!(content in input);
                    while !content.is_empty() {
                        let alias: Ident = content.parse()?;
                        content.parse::<Token![=]>()?;
                        let target: Endpoint = content.parse()?;
                        exposed.push(Exposed { alias, target });
                        if content.is_empty() {
                            break;
                        }
                        content.parse::<Token![;]>()?;
                    }
                }
                "fixed" if !seen_fixed => {
                    seen_fixed = true;
                    braced!(content in input);
                    while !content.is_empty() {
                        if content.peek(Token![*]) {
                            content.parse::<Token![*]>()?;
                            let mut tunable = Vec::new();
                            if !content.is_empty() && !content.peek(Token![;]) {
                                let except: Ident = content.parse()?;
                                if except != "except" {
                                    return Err(syn::Error::new(
                                        except.span(),
                                        "expected `* except part.item, ...;` or `*;`",
                                    ));
                                }
                                loop {
                                    tunable.push(content.parse::<Endpoint>()?);
                                    if !content.peek(Token![,]) {
                                        break;
                                    }
                                    content.parse::<Token![,]>()?;
                                }
                            }
                            fix_rest = Some(tunable);
                            if content.is_empty() {
                                break;
                            }
                            content.parse::<Token![;]>()?;
                            continue;
                        }
                        let target: Endpoint = content.parse()?;
                        content.parse::<Token![=]>()?;
                        let value: syn::Expr = content.parse()?;
                        fixed.push(FixedDecl { target, value });
                        if content.is_empty() {
                            break;
                        }
                        content.parse::<Token![;]>()?;
                    }
                }
                _ => {
                    return Err(syn::Error::new(
                        keyword.span(),
                        "expected `expose { name = part.port; ... }`, `fixed { part.item = \
                         value; ... }` (each once) or the end of the model",
                    ))
                }
            }
        }
        Ok(ModelDecl {
            attrs,
            vis,
            name,
            fields,
            links,
            exposed,
            fixed,
            fix_rest,
            flatten,
        })
    }
}

impl Endpoint {
    fn span(&self) -> Span {
        self.segments[0].name.span()
    }

    fn loop_variable(&self) -> Option<&Ident> {
        self.segments.iter().find_map(|s| match &s.index {
            Some(Index::Each(k)) => Some(k),
            _ => None,
        })
    }

    /// Code building the endpoint's path under `path`, with the loop variable in scope.
    fn path_code(&self) -> TokenStream {
        let mut format = String::new();
        let mut args = Vec::new();
        for (i, segment) in self.segments.iter().enumerate() {
            if i > 0 {
                format.push('.');
            }
            format.push_str(&key(&segment.name));
            match &segment.index {
                Some(Index::Fixed(n)) => format.push_str(&format!("[{}]", n.base10_digits())),
                Some(Index::Each(k)) => {
                    format.push_str("[{}]");
                    args.push(quote!(#k));
                }
                None => {}
            }
        }
        quote!(::std::format!(#format #(, #args)*))
    }
}

impl ModelDecl {
    pub(crate) fn field(&self, name: &Ident) -> Option<(usize, &Field)> {
        self.fields
            .iter()
            .enumerate()
            .find(|(_, f)| key(&f.name).eq_ignore_ascii_case(&key(name)))
    }

    /// Errors found before any code is generated: unknown fields, loop variables that
    /// do not index a field array, two links into one port.
    pub(crate) fn check(&self) -> Vec<syn::Error> {
        let mut errors = Vec::new();
        let first_fixed = self
            .fixed
            .first()
            .map(|f| f.target.span())
            .or_else(|| self.fix_rest.as_ref().map(|_| self.name.span()));
        if let (false, Some(span)) = (self.flatten, first_fixed) {
            errors.push(syn::Error::new(
                span,
                "`fixed` values are compiled into the equations of a `#[flatten]` model; a \
                 model wired at run time sets them with `set_parameter` and `set_input`",
            ));
        }
        for exposed in &self.exposed {
            let first = &exposed.target.segments[0];
            if self.field(&first.name).is_none() {
                errors.push(syn::Error::new(
                    first.name.span(),
                    format!("`{}` is not a field of this model", key(&first.name)),
                ));
            }
            if exposed.target.segments.len() < 2 || exposed.target.loop_variable().is_some() {
                errors.push(syn::Error::new(
                    exposed.alias.span(),
                    "an exposed name stands for one port: `name = part.port;`",
                ));
            }
        }
        let mut targets: Vec<(String, Span)> = Vec::new();
        for link in &self.links {
            for end in [&link.from, &link.to] {
                let first = &end.segments[0];
                match self.field(&first.name) {
                    None => {
                        let name = key(&first.name);
                        let closest = self
                            .fields
                            .iter()
                            .map(|f| key(&f.name))
                            .map(|f| (strsim::damerau_levenshtein(&name, &f), f))
                            .filter(|(d, _)| *d <= (name.len() / 3).max(1))
                            .min_by_key(|(d, _)| *d)
                            .map(|(_, f)| format!("did you mean `{f}`? "))
                            .unwrap_or_default();
                        errors.push(syn::Error::new(
                            first.name.span(),
                            format!(
                                "`{name}` is not a field of this model; {closest}its fields are {}",
                                self.fields
                                    .iter()
                                    .map(|f| format!("`{}`", key(&f.name)))
                                    .collect::<Vec<_>>()
                                    .join(", ")
                            ),
                        ))
                    }
                    Some((_, field)) => {
                        if first.index.is_some() && matches!(field.holding, Holding::One) {
                            errors.push(syn::Error::new(
                                first.name.span(),
                                format!(
                                    "`{}` is not an array: it takes no index",
                                    key(&first.name)
                                ),
                            ));
                        }
                    }
                }
                for later in &end.segments[1..] {
                    if let Some(Index::Each(k)) = &later.index {
                        if !matches!(end.segments[0].index, Some(Index::Each(ref k0)) if k0 == k) {
                            errors.push(syn::Error::new(
                                k.span(),
                                format!(
                                    "the loop index `{k}` must index the first name of the path \
                                     (an array field of this model), e.g. `en[{k}].port`"
                                ),
                            ));
                        }
                    }
                }
            }
            if let (Some(a), Some(b)) = (link.from.loop_variable(), link.to.loop_variable()) {
                if a != b {
                    errors.push(syn::Error::new(
                        b.span(),
                        format!("both ends of an element-wise link use one index: `{a}` or `{b}`"),
                    ));
                }
            }
            if link.from.loop_variable().is_none() && link.to.loop_variable().is_some() {
                let k = link
                    .to
                    .loop_variable()
                    .map(|k| k.to_string())
                    .unwrap_or_default();
                errors.push(syn::Error::new(
                    link.to.span(),
                    format!("the index `{k}` runs over the array on the left of `=>`; index it there too"),
                ));
            }
            // A port written on the right, the same twice: two sources (same-name links
            // are checked when the model is built, when their ports are known).
            if link.to.segments.len() >= 2 && link.from.loop_variable().is_none() {
                let text = link
                    .to
                    .segments
                    .iter()
                    .map(|s| {
                        let index = match &s.index {
                            Some(Index::Fixed(n)) => format!("[{}]", n.base10_digits()),
                            _ => String::new(),
                        };
                        format!("{}{index}", key(&s.name).to_ascii_lowercase())
                    })
                    .collect::<Vec<_>>()
                    .join(".");
                if let Some((_, first)) = targets.iter().find(|(t, _)| *t == text) {
                    let mut error = syn::Error::new(
                        link.to.span(),
                        format!("`{text}` has two sources: a port takes one connection"),
                    );
                    error.combine(syn::Error::new(
                        *first,
                        format!("`{text}` first connected here"),
                    ));
                    errors.push(error);
                } else {
                    targets.push((text, link.to.span()));
                }
            }
        }
        errors
    }

    /// Const assertions, spanned on the user's tokens, for the ports of links between
    /// two fields that are components (`Part::META` is `None` for a submodel, whose
    /// links are checked when the model is built).
    pub(crate) fn port_checks(&self, rt: &TokenStream) -> TokenStream {
        let mut checks = Vec::new();
        for link in &self.links {
            let side = |end: &Endpoint| -> Option<(Type, Option<PortRef>)> {
                if end.segments.len() > 2 {
                    return None;
                }
                let (_, field) = self.field(&end.segments[0].name)?;
                let port = end.segments.get(1).map(|s| {
                    let element = match &s.index {
                        Some(Index::Fixed(n)) => Some(n.base10_digits().to_string()),
                        _ => None,
                    };
                    (key(&s.name), s.name.span(), element)
                });
                Some((field.part.clone(), port))
            };
            let (Some((from_ty, from_port)), Some((to_ty, to_port))) =
                (side(&link.from), side(&link.to))
            else {
                continue;
            };
            let from_name = key(&link.from.segments[0].name);
            let to_name = key(&link.to.segments[0].name);
            // Only between two components: through a submodel, `a.b` may name an
            // instance inside it rather than a port.
            let both = quote! {
                (<#from_ty as #rt::Part>::META.is_some() && <#to_ty as #rt::Part>::META.is_some())
            };
            let mut length = |ty: &Type,
                              port: &Option<(String, Span, Option<String>)>,
                              kind: &str,
                              owner: &str| {
                let (name, span, element) = port.as_ref()?;
                // The port of the other kind: the link runs the wrong way round.
                let other = if kind == "output" { "input" } else { "output" };
                let reversed = format!(
                    "`{owner}.{name}` is an {other}, not an {kind}: a link runs from an output \
                     (left of `=>`) to an input (right)"
                );
                let message = format!("`{owner}` has no {kind} port `{name}`");
                checks.push(quote_spanned! {*span=>
                    const _: () = ::core::assert!(
                        !#both
                            || #rt::model::checks::has_port(<#ty as #rt::Part>::META, #kind, #name)
                            || !#rt::model::checks::has_port(<#ty as #rt::Part>::META, #other, #name),
                        #reversed
                    );
                    const _: () = ::core::assert!(
                        !#both
                            || #rt::model::checks::has_port(<#ty as #rt::Part>::META, #kind, #name)
                            || #rt::model::checks::has_port(<#ty as #rt::Part>::META, #other, #name),
                        #message
                    );
                });
                if let Some(element) = element {
                    let element: usize = element.parse().unwrap_or(0);
                    let message = format!(
                        "`{owner}.{name}[{element}]`: the port has no element {element} (elements count from 0)"
                    );
                    checks.push(quote_spanned! {*span=>
                        const _: () = ::core::assert!(
                            match #rt::model::checks::port_len(<#ty as #rt::Part>::META, #kind, #name) {
                                ::core::option::Option::Some(len) => #element < len,
                                ::core::option::Option::None => true,
                            },
                            #message
                        );
                    });
                }
                let len = match element {
                    Some(_) => quote!(::core::option::Option::Some(1usize)),
                    None => {
                        quote!(#rt::model::checks::port_len(<#ty as #rt::Part>::META, #kind, #name))
                    }
                };
                Some(len)
            };
            // A port named on one side only is the same-named port on the other.
            let from_port_or = from_port
                .clone()
                .or_else(|| to_port.clone().map(|(n, s, _)| (n, s, None)));
            let to_port_or = to_port
                .clone()
                .or_else(|| from_port.clone().map(|(n, s, _)| (n, s, None)));
            if from_port_or.is_none() {
                continue;
            }
            let from_len = length(&from_ty, &from_port_or, "output", &from_name);
            let to_len = length(&to_ty, &to_port_or, "input", &to_name);
            if let (Some(a), Some(b), Some((_, span, _))) = (from_len, to_len, to_port_or.as_ref())
            {
                let message = format!(
                    "size mismatch: `{}` and `{}` hold different numbers of values",
                    endpoint_text(&link.from),
                    endpoint_text(&link.to)
                );
                checks.push(quote_spanned! {*span=>
                    const _: () = ::core::assert!(
                        match (#a, #b) {
                            (::core::option::Option::Some(a), ::core::option::Option::Some(b)) => a == b,
                            _ => true,
                        },
                        #message
                    );
                });
            }
        }
        quote!(#(#checks)*)
    }
}

/// A port named in a link: its name, where it was written, its element if any.
type PortRef = (String, Span, Option<String>);

fn endpoint_text(end: &Endpoint) -> String {
    end.segments
        .iter()
        .map(|s| {
            let index = match &s.index {
                Some(Index::Fixed(n)) => format!("[{}]", n.base10_digits()),
                Some(Index::Each(k)) => format!("[{k}]"),
                None => String::new(),
            };
            format!("{}{index}", key(&s.name))
        })
        .collect::<Vec<_>>()
        .join(".")
}

/// The model's struct, with `build`.
pub(crate) fn declaration(model: &ModelDecl) -> TokenStream {
    let rt = runtime();
    let ModelDecl {
        attrs,
        vis,
        name,
        fields,
        ..
    } = model;
    let field_defs = fields.iter().map(|f| {
        let (attrs, name, ty) = (&f.attrs, &f.name, &f.ty);
        quote!(#(#attrs)* pub #name: #ty)
    });
    let part_span = name.span();
    // A flattened model keeps what its parameters and free inputs alone give.
    let held = model
        .flatten
        .then(|| quote!(#[doc(hidden)] pub __ae_held: #rt::Held,));
    quote_spanned! {part_span=>
        #(#attrs)*
        #[derive(Debug, Clone, Default)]
        #vis struct #name { #(#field_defs,)* #held }

        #[allow(dead_code)]
        impl #name {
            /// Wire and flatten the model, checking every connection.
            pub fn build(self) -> ::core::result::Result<#rt::Model<#name>, #rt::ModelError> {
                #rt::Model::new(self)
            }
        }
    }
}

pub fn expand(model: &ModelDecl) -> TokenStream {
    let rt = runtime();
    let errors = model.check();
    let ModelDecl {
        name,
        fields,
        links,
        exposed,
        ..
    } = model;
    let structure = declaration(model);
    // On an error the links are left out and everything else is emitted, so that the
    // uses of the model do not add errors of their own.
    let valid = errors.is_empty();
    let links: &[LinkDecl] = if valid { links } else { &[] };
    let errors = errors.iter().map(syn::Error::to_compile_error);

    // For every part of every field (an array's every element): `body`, with `part`
    // the part, `name` its path and `step` its route step in scope; with
    // `submodels_only`, for the fields holding models alone (a component has no
    // links or exposed ports of its own, and a fleet's names cost time to make).
    let each_part_of = |body: TokenStream, submodels_only: bool| {
        let per_field = fields.iter().enumerate().map(|(i, f)| {
            let (field, label, index) = (&f.name, key(&f.name), i as u32);
            let part_type = &f.part;
            let guard = if submodels_only {
                quote!(<#part_type as #rt::Part>::META.is_none())
            } else {
                quote!(true)
            };
            let each = match f.holding {
                Holding::One => quote! {{
                    let (part, step) = (&self.#field, #rt::Step { field: #index, element: 0 });
                    let name = #rt::model::join_path(path, #label);
                    #body
                }},
                Holding::Many => quote! {
                    for (element, part) in self.#field.iter().enumerate() {
                        let step = #rt::Step { field: #index, element: element as u32 };
                        let name = ::std::format!("{}[{}]", #rt::model::join_path(path, #label), element);
                        #body
                    }
                },
            };
            quote!(if #guard { #each })
        });
        quote!(#(#per_field)*)
    };
    let each_part = |body: TokenStream| each_part_of(body, false);
    let instances = each_part(quote! {
        route.push(step);
        #rt::Part::instances(part, &name, route, out);
        route.pop();
    });
    let child_links = each_part_of(quote!(#rt::Part::links(part, &name, out);), true);
    let child_exposed = each_part_of(quote!(#rt::Part::exposed(part, &name, out);), true);
    let own_links = links.iter().map(|link| {
        let (from, to) = (link.from.path_code(), link.to.path_code());
        let push = quote! {
            out.push(#rt::Link {
                from: #rt::model::join_path(path, &#from),
                to: #rt::model::join_path(path, &#to),
            });
        };
        match link.from.loop_variable() {
            Some(k) => {
                let array = &link.from.segments[0].name;
                let array = model
                    .field(array)
                    .map(|(_, f)| f.name.clone())
                    .unwrap_or_else(|| array.clone());
                quote! { for #k in 0..self.#array.len() { #push } }
            }
            None => push,
        }
    });

    let exposed: &[Exposed] = if valid { exposed } else { &[] };
    let own_exposed = exposed.iter().map(|e| {
        let alias = key(&e.alias);
        let target = e.target.path_code();
        quote! {
            out.push((
                #rt::model::join_path(path, #alias),
                #rt::model::join_path(path, &#target),
            ));
        }
    });

    // One match per method: the first step of the route picks the field (and element).
    let dispatch = |call: TokenStream, fallback: TokenStream, mutable: bool| {
        let arms = fields.iter().enumerate().map(|(i, f)| {
            let (field, index) = (&f.name, i as u32);
            let target = match (&f.holding, mutable) {
                (Holding::One, false) => quote!(::core::option::Option::Some(&self.#field)),
                (Holding::One, true) => quote!(::core::option::Option::Some(&mut self.#field)),
                (Holding::Many, false) => quote!(self.#field.get(step.element as usize)),
                (Holding::Many, true) => quote!(self.#field.get_mut(step.element as usize)),
            };
            quote! {
                #index => match #target {
                    ::core::option::Option::Some(part) => #call,
                    ::core::option::Option::None => #fallback,
                },
            }
        });
        quote! {
            let ::core::option::Option::Some((step, rest)) = route.split_first() else {
                return #fallback;
            };
            match step.field {
                #(#arms)*
                _ => #fallback,
            }
        }
    };
    let nothing = quote!(());
    let hold = dispatch(
        quote!(#rt::Part::hold(part, rest, u)),
        nothing.clone(),
        true,
    );
    let outputs = dispatch(
        quote!(#rt::Part::outputs(part, rest, t, x, s, u, y)),
        nothing.clone(),
        false,
    );
    let derivatives = dispatch(
        quote!(#rt::Part::derivatives(part, rest, t, x, s, u, dx)),
        nothing.clone(),
        false,
    );
    let fused = dispatch(
        quote!(#rt::Part::outputs_and_derivatives(part, rest, t, x, s, u, y, dx)),
        nothing.clone(),
        false,
    );
    let jacobian = dispatch(
        quote!(#rt::Part::jacobian(part, rest, t, x, s, u, jac)),
        nothing.clone(),
        false,
    );
    let state_jacobian = dispatch(
        quote!(#rt::Part::state_jacobian(part, rest, t, x, s, u, dfdx)),
        quote!(false),
        false,
    );
    // Two routes at once: both must take the same field, then each its own element.
    let pair = |call: TokenStream| {
        let arms = fields.iter().enumerate().map(|(i, f)| {
            let (field, index) = (&f.name, i as u32);
            let targets = match f.holding {
                Holding::One => quote!((::core::option::Option::Some(&self.#field), ::core::option::Option::Some(&other.#field))),
                Holding::Many => quote!((self.#field.get(a.element as usize), other.#field.get(b.element as usize))),
            };
            quote! {
                #index => match #targets {
                    (::core::option::Option::Some(p), ::core::option::Option::Some(q)) => #call,
                    _ => false,
                },
            }
        });
        quote! {
            let (::core::option::Option::Some((a, ra)), ::core::option::Option::Some((b, rb))) =
                (routes[0].split_first(), routes[1].split_first())
            else {
                return false;
            };
            if a.field != b.field {
                return false;
            }
            match a.field {
                #(#arms)*
                _ => false,
            }
        }
    };
    let state_jacobian_pair =
        pair(quote!(#rt::Part::state_jacobian_pair(p, q, [ra, rb], t, x, s, u, dfdx)));
    let jacobian_pair = pair(quote!(#rt::Part::jacobian_pair(p, q, [ra, rb], t, x, s, u, jac)));
    let crossings = dispatch(
        quote!(#rt::Part::zero_crossings(part, rest, t, x, s, u, z)),
        nothing.clone(),
        false,
    );
    let switch_updates = dispatch(
        quote!(#rt::Part::switch_updates(part, rest, fired, t, x, s, u, s_new, x_new)),
        nothing.clone(),
        false,
    );
    let initial_values = dispatch(
        quote!(#rt::Part::initial_values(part, rest, x, s)),
        nothing.clone(),
        false,
    );
    let clock = dispatch(
        quote!(#rt::Part::sample_clock(part, rest, t, x, s, u)),
        quote!([f64::INFINITY, 0.0]),
        false,
    );
    let requirement = dispatch(
        quote!(#rt::Part::requirement(part, rest, t, x, s, u)),
        quote!(::core::option::Option::None),
        false,
    );
    let sample_update = dispatch(
        quote!(#rt::Part::sample_update(part, rest, t, x, s, u, rng, s_new)),
        nothing.clone(),
        false,
    );
    let sample_jacobian = dispatch(
        quote!(#rt::Part::sample_jacobian(part, rest, t, x, s, u, jac)),
        nothing,
        false,
    );
    let type_name = key(name);
    let set_parameter = dispatch(
        quote!(#rt::Part::set_parameter(part, rest, name, values)),
        quote!(::core::result::Result::Err(#rt::ParameterError::Unknown {
            component: #type_name,
            name: name.to_string(),
        })),
        true,
    );
    let parameter = dispatch(
        quote!(#rt::Part::parameter(part, rest, name)),
        quote!(::core::option::Option::None),
        false,
    );
    let checks = if links.is_empty() {
        quote!()
    } else {
        model.port_checks(&rt)
    };
    quote! {
        #structure
        #(#errors)*

        #[allow(clippy::all, unused_variables)]
        const _: () = {
            #checks
        };

        #[automatically_derived]
        #[allow(clippy::all, unused_variables)]
        impl #rt::Part for #name {
            fn instances(&self, path: &str, route: &mut ::std::vec::Vec<#rt::Step>, out: &mut ::std::vec::Vec<#rt::Instance>) {
                #instances
            }
            fn links(&self, path: &str, out: &mut ::std::vec::Vec<#rt::Link>) {
                #child_links
                #(#own_links)*
            }
            fn exposed(&self, path: &str, out: &mut ::std::vec::Vec<(::std::string::String, ::std::string::String)>) {
                #child_exposed
                #(#own_exposed)*
            }
            #[inline]
            fn outputs(&self, route: &[#rt::Step], t: f64, x: &[f64], s: &[f64], u: &[f64], y: &mut [f64]) { #outputs }
            #[inline]
            fn derivatives(&self, route: &[#rt::Step], t: f64, x: &[f64], s: &[f64], u: &[f64], dx: &mut [f64]) { #derivatives }
            #[inline]
            fn outputs_and_derivatives(&self, route: &[#rt::Step], t: f64, x: &[f64], s: &[f64], u: &[f64], y: &mut [f64], dx: &mut [f64]) { #fused }
            #[inline]
            fn jacobian(&self, route: &[#rt::Step], t: f64, x: &[f64], s: &[f64], u: &[f64], jac: #rt::JacobianBlocks<'_>) { #jacobian }
            fn jacobian_pair(&self, other: &Self, routes: [&[#rt::Step]; 2], t: f64, x: [&[f64]; 2], s: [&[f64]; 2], u: [&[f64]; 2], jac: [#rt::JacobianBlocks<'_>; 2]) -> bool { #jacobian_pair }
            #[inline]
            fn state_jacobian(&self, route: &[#rt::Step], t: f64, x: &[f64], s: &[f64], u: &[f64], dfdx: &mut [f64]) -> bool { #state_jacobian }
            fn state_jacobian_pair(&self, other: &Self, routes: [&[#rt::Step]; 2], t: f64, x: [&[f64]; 2], s: [&[f64]; 2], u: [&[f64]; 2], dfdx: [&mut [f64]; 2]) -> bool { #state_jacobian_pair }
            fn zero_crossings(&self, route: &[#rt::Step], t: f64, x: &[f64], s: &[f64], u: &[f64], z: &mut [f64]) { #crossings }
            fn switch_updates(&self, route: &[#rt::Step], fired: &[bool], t: f64, x: &[f64], s: &[f64], u: &[f64], s_new: &mut [f64], x_new: &mut [f64]) { #switch_updates }
            fn initial_values(&self, route: &[#rt::Step], x: &mut [f64], s: &mut [f64]) { #initial_values }
            fn sample_clock(&self, route: &[#rt::Step], t: f64, x: &[f64], s: &[f64], u: &[f64]) -> [f64; 2] { #clock }
            fn requirement(&self, route: &[#rt::Step], t: f64, x: &[f64], s: &[f64], u: &[f64]) -> ::core::option::Option<::std::string::String> { #requirement }
            fn sample_update(&self, route: &[#rt::Step], t: f64, x: &[f64], s: &[f64], u: &[f64], rng: &mut #rt::random::Stream, s_new: &mut [f64]) { #sample_update }
            fn sample_jacobian(&self, route: &[#rt::Step], t: f64, x: &[f64], s: &[f64], u: &[f64], jac: #rt::SampleJacobianBlocks<'_>) { #sample_jacobian }
            fn set_parameter(&mut self, route: &[#rt::Step], name: &str, values: &[f64]) -> ::core::result::Result<(), #rt::ParameterError> { #set_parameter }
            fn parameter(&self, route: &[#rt::Step], name: &str) -> ::core::option::Option<::std::vec::Vec<f64>> { #parameter }
            fn hold(&mut self, route: &[#rt::Step], u: &[f64]) { #hold }
        }
    }
}
