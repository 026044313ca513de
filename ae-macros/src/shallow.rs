//! Generated bodies with few nested scopes. Every `let` opens a scope that lasts to
//! the end of its block, and rustc builds the debug information of those scopes
//! recursively: a function of some 40,000 `let`s (a flattened model's Jacobian)
//! overflows its stack in a debug build. A long body is therefore cut into blocks
//! of at most [`LETS_PER_BLOCK`] statements, each handing on, as a tuple, the names
//! it binds that later statements read:
//!
//! ```text
//! let (n3, n7) = { let n1 = ..; let n3 = ..; let n7 = ..; out[0] = n1; (n3, n7) };
//! ```
//!
//! The code is the same (an optimised build sees through the tuples); only the
//! nesting changes.

use std::collections::{HashMap, HashSet};

use proc_macro2::{Ident, TokenStream, TokenTree};
use quote::quote;

/// Statements per block of a long body.
pub const LETS_PER_BLOCK: usize = 500;

/// The top-level statements of `body`, each with its `;` (the last may have none).
fn statements(body: TokenStream) -> Vec<Vec<TokenTree>> {
    let mut all = Vec::new();
    let mut current = Vec::new();
    for tree in body {
        let end = matches!(&tree, TokenTree::Punct(p) if p.as_char() == ';');
        current.push(tree);
        if end {
            all.push(std::mem::take(&mut current));
        }
    }
    if !current.is_empty() {
        all.push(current);
    }
    all
}

fn idents(trees: &[TokenTree], out: &mut HashSet<String>) {
    for tree in trees {
        match tree {
            TokenTree::Ident(ident) => {
                out.insert(ident.to_string());
            }
            TokenTree::Group(group) => {
                let inner: Vec<TokenTree> = group.stream().into_iter().collect();
                idents(&inner, out);
            }
            _ => {}
        }
    }
}

/// The names a `let` binds: the identifiers of its pattern (before its `:` or `=`).
fn bound(statement: &[TokenTree]) -> Vec<Ident> {
    let Some(TokenTree::Ident(first)) = statement.first() else {
        return Vec::new();
    };
    if first != "let" {
        return Vec::new();
    }
    let mut names = Vec::new();
    let mut pattern = Vec::new();
    for tree in &statement[1..] {
        if matches!(tree, TokenTree::Punct(p) if p.as_char() == ':' || p.as_char() == '=') {
            break;
        }
        pattern.push(tree.clone());
    }
    collect_bound(&pattern, &mut names);
    names
}

fn collect_bound(trees: &[TokenTree], names: &mut Vec<Ident>) {
    for tree in trees {
        match tree {
            TokenTree::Ident(ident) if ident != "mut" && ident != "ref" => {
                names.push(ident.clone())
            }
            TokenTree::Group(group) => {
                let inner: Vec<TokenTree> = group.stream().into_iter().collect();
                collect_bound(&inner, names);
            }
            _ => {}
        }
    }
}

/// `body` cut into blocks when it holds more than two blocks' worth of statements;
/// as it is otherwise (or when it binds a name mutably, which a tuple would not
/// carry).
pub fn shallow(body: TokenStream) -> TokenStream {
    let statements = statements(body);
    let mutable = |s: &Vec<TokenTree>| matches!((s.first(), s.get(1)), (Some(TokenTree::Ident(a)), Some(TokenTree::Ident(b))) if a == "let" && b == "mut");
    if statements.len() <= 2 * LETS_PER_BLOCK || statements.iter().any(mutable) {
        return statements.into_iter().flatten().collect();
    }
    // The last statement reading each name.
    let mut last_read: HashMap<String, usize> = HashMap::new();
    for (i, statement) in statements.iter().enumerate() {
        let mut read = HashSet::new();
        idents(statement, &mut read);
        for name in read {
            last_read.insert(name, i);
        }
    }
    let mut body = TokenStream::new();
    let n = statements.len();
    for start in (0..n).step_by(LETS_PER_BLOCK) {
        let end = (start + LETS_PER_BLOCK).min(n);
        let block: TokenStream = statements[start..end].iter().flatten().cloned().collect();
        if end == n {
            body.extend(block);
            break;
        }
        let live: Vec<Ident> = statements[start..end]
            .iter()
            .flat_map(|s| bound(s))
            .filter(|name| last_read.get(&name.to_string()).is_some_and(|&i| i >= end))
            .collect();
        body.extend(quote! {
            let (#(#live,)*) = { #block (#(#live,)*) };
        });
    }
    body
}
