//! Components with sizes, `struct Fu<const N: usize> where N in 1..=12 { ... }`: one
//! struct, generic over the sizes, and one `impl Component` for every set of sizes in
//! the ranges, each lowered on its own (N := K), so that every impl is the
//! straight-line code of a component written at that size. Also the merging of the
//! errors of such variants (sets of sizes, iterations of a `for`) into one report per
//! place.

use std::collections::{HashMap, HashSet};

use proc_macro2::TokenStream;

use crate::ast::{Component, Dim, Section, ShapeSpec};
use crate::{expand, lower};

/// The struct and one impl per set of sizes, or the struct and every error.
pub fn expand(component: &Component) -> TokenStream {
    let mut errors = component.parse_errors.clone();
    errors.extend(declaration_errors(component));
    let mut instances = Vec::new();
    if !component.sizes_wrong {
        let mut variants = Vec::new();
        for assignment in component.assignments() {
            let (instance, mut instance_errors) = component.instance(&assignment);
            let label = instance.assignment_text();
            match lower::lower(&instance) {
                Ok(lowered) if instance_errors.is_empty() => instances.push((instance, lowered)),
                Ok(_) => {}
                Err(e) => instance_errors.extend(e),
            }
            variants.push((label, instance_errors));
        }
        errors.extend(merge(variants));
    }
    let mut tokens = expand::parameter_struct(component);
    if errors.is_empty() {
        for (instance, lowered) in instances {
            tokens.extend(expand::component_impl(&instance, lowered));
        }
    } else {
        for error in errors {
            tokens.extend(error.to_compile_error());
        }
    }
    tokens
}

/// What is checked once, on the declaration rather than on each instance: a sized
/// item's default is one number (the generic `Default` gives it to every element), a
/// sized table has none, and the length of a parameter's array is a number or a size
/// (it is the type of a field of the generic struct).
fn declaration_errors(component: &Component) -> Vec<syn::Error> {
    let mut errors = Vec::new();
    for (section, _, items) in &component.sections {
        for item in items {
            let Some(spec) = &item.spec else { continue };
            let name = crate::ast::key(&item.name);
            match (spec, &item.default) {
                (ShapeSpec::Table(_) | ShapeSpec::Table2(_), Some(default)) => {
                    errors.push(syn::Error::new_spanned(
                        default,
                        format!(
                            "`{name}` is sized by the component's sizes: it takes no default \
                             (it starts as one row of zeros; set it at run time)"
                        ),
                    ))
                }
                (ShapeSpec::Real(_), Some(default))
                    if !crate::ast::is_number(default)
                        && !crate::lower::is_computed(*section, item) =>
                {
                    errors.push(syn::Error::new_spanned(
                        default,
                        format!(
                            "`{name}` is sized by the component's sizes: its default is one \
                             number, given to every element"
                        ),
                    ))
                }
                _ => {}
            }
            if *section != Section::Parameters {
                continue;
            }
            if let ShapeSpec::Real(dims) = spec {
                for dim in dims {
                    if let Dim::Sized(expr) = dim {
                        if size_name(component, expr).is_none() && !is_unknown_name(expr) {
                            errors.push(syn::Error::new_spanned(
                                expr,
                                "the length of a parameter's array is a number or a size \
                                 (`[f64; N]`): it is a field of the generic struct, where Rust \
                                 allows no expression of the sizes (an input, state or output \
                                 may have one)",
                            ));
                        }
                    }
                }
            }
        }
    }
    errors
}

/// A lone name (reported when resolved if it is not a size).
fn is_unknown_name(expr: &syn::Expr) -> bool {
    matches!(expr, syn::Expr::Path(p) if p.path.get_ident().is_some())
}

/// The size a length names, `N`, if it is one of the component's.
pub fn size_name<'c>(component: &'c Component, expr: &syn::Expr) -> Option<&'c syn::Ident> {
    let syn::Expr::Path(p) = expr else {
        return None;
    };
    let ident = p.path.get_ident()?;
    component
        .sizes
        .iter()
        .map(|s| &s.name)
        .find(|name| *name == ident)
}

/// The errors of several variants of one declaration (sets of sizes, iterations of a
/// `for`), each labelled (`N = 3`, `i = 2`): one report per place. An error that every
/// variant gives alike is reported as it is; any other once, as the first variant to
/// give it does, with that variant named: `... (with N = 1)`, `... (with N = 1, i = 0)`.
/// Places are the spans of the errors' first messages (with, for several errors at one
/// place in one variant, their order).
pub fn merge(variants: Vec<(String, Vec<syn::Error>)>) -> Vec<syn::Error> {
    struct Group {
        label: String,
        error: syn::Error,
        text: String,
        alike: HashSet<usize>,
    }
    let count = variants.len();
    let mut groups: Vec<Group> = Vec::new();
    let mut index: HashMap<(String, usize), usize> = HashMap::new();
    for (v, (label, errors)) in variants.into_iter().enumerate() {
        let mut ordinal: HashMap<String, usize> = HashMap::new();
        for error in errors {
            let place = format!("{:?}", error.span());
            let nth = ordinal.entry(place.clone()).or_insert(0);
            let key = (place, *nth);
            *nth += 1;
            let text = error
                .clone()
                .into_iter()
                .map(|e| format!("{:?} {e}", e.span()))
                .collect::<Vec<_>>()
                .join("\n");
            match index.get(&key) {
                None => {
                    index.insert(key, groups.len());
                    groups.push(Group {
                        label: label.clone(),
                        error,
                        text,
                        alike: HashSet::from([v]),
                    });
                }
                Some(&g) => {
                    if groups[g].text == text {
                        groups[g].alike.insert(v);
                    }
                }
            }
        }
    }
    groups
        .into_iter()
        .map(|g| {
            if g.alike.len() == count {
                g.error
            } else {
                with_context(g.error, &g.label)
            }
        })
        .collect()
}

/// The error with `label` added to its first message: `(with N = 1)`, or into the
/// `(with ...)` it has.
fn with_context(error: syn::Error, label: &str) -> syn::Error {
    let mut parts = error.into_iter();
    let Some(first) = parts.next() else {
        return syn::Error::new(proc_macro2::Span::call_site(), label);
    };
    let message = first.to_string();
    let message = match message.rfind(" (with ") {
        Some(at) if message.ends_with(')') => {
            format!("{} (with {label}, {}", &message[..at], &message[at + 7..])
        }
        _ => format!("{message} (with {label})"),
    };
    let mut out = syn::Error::new(first.span(), message);
    for rest in parts {
        out.combine(rest);
    }
    out
}
