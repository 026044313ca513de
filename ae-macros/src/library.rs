//! `library!`: functions of the expression language written once and used by many
//! components, with the components that use them.
//!
//! ```text
//! library! {
//!     /// doc
//!     fn sat(x, lo, hi) = min(max(x, lo), hi);    // arguments are names; any shape
//!     fn qbar(rho, v) = 0.5 * rho * v * v;
//!     component! { pub struct A { ... equations { y = sat(u, -1.0, 1.0); } } }
//!     component! { pub struct B { ... } }
//! }
//! ```
//!
//! A function is checked once, where it is defined: its body reads its arguments (and
//! numbers, `PI`) only, calls functions that exist with the right number of
//! arguments, and no function calls itself, directly or through others. A call is
//! lowered by binding the argument values (scalars, vectors, matrices, conditions) to
//! the names and lowering the body with them: the function is inlined into the graph,
//! so its Jacobian is exact and its subexpressions are shared with the rest. Each
//! component expands as a standalone `component!` would, the functions added.

use std::collections::{HashMap, HashSet};
use std::rc::Rc;

use proc_macro2::{Span, TokenStream};
use syn::parse::{Parse, ParseStream};
use syn::{braced, parenthesized, Attribute, Expr, Ident, Token};

use crate::ast::{doc_lines, key, Component};
use crate::lower::BUILTINS;

/// `fn name(a, b) = body;`
pub struct Function {
    pub name: Ident,
    /// The doc comment (for the reader of the library: functions are not items).
    #[allow(dead_code)]
    pub docs: Vec<String>,
    pub args: Vec<Ident>,
    pub body: Expr,
    /// Its definition has an error (reported there): calls of it lower to nothing,
    /// without a report of their own.
    pub broken: bool,
}

/// The functions of a `library!`, shared by its components.
#[derive(Default)]
pub struct Library {
    pub functions: Vec<Function>,
}

impl Library {
    pub fn find(&self, name: &str) -> Option<&Function> {
        self.functions.iter().find(|f| key(&f.name) == name)
    }

    fn names(&self) -> Vec<String> {
        self.functions.iter().map(|f| key(&f.name)).collect()
    }
}

/// Names a library function cannot take: the built-in functions and the forms of the
/// left sides of equations.
const RESERVED: &[&str] = &["rising", "falling", "der", "crossing", "update", "reset"];

/// The message for a call of a function that is neither built in nor in the library.
/// Without a library it is the message of a standalone `component!`.
pub fn unknown_function(name: &str, library: &Library) -> String {
    let builtins = BUILTINS.join(" ");
    let names = library.names();
    if names.is_empty() {
        return format!("unknown function `{name}`: available are {builtins}");
    }
    let candidates = names
        .iter()
        .map(String::as_str)
        .chain(BUILTINS.iter().copied());
    let hint = match closest(name, candidates) {
        Some(close) => format!(" (did you mean `{close}`?)"),
        None => String::new(),
    };
    let quoted: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    let listed = match quoted.split_last() {
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} and {last}", rest.join(", ")),
        None => String::new(),
    };
    let (verb, plural) = if quoted.len() == 1 {
        ("is", "")
    } else {
        ("are", "s")
    };
    format!(
        "unknown function `{name}`{hint}: the library's function{plural} {verb} {listed}; \
         built in are {builtins}"
    )
}

/// The candidate closest to `name` (Damerau-Levenshtein distance at most a third of
/// the name, and at least 1), as the model's names suggest.
fn closest<'c>(name: &str, candidates: impl Iterator<Item = &'c str>) -> Option<&'c str> {
    let limit = (name.len() / 3).max(1);
    candidates
        .map(|c| (strsim::damerau_levenshtein(name, c), c))
        .filter(|&(d, _)| d <= limit)
        .min_by_key(|&(d, _)| d)
        .map(|(_, c)| c)
}

/// `` `sat(x, lo, hi)` takes 3 arguments, 2 given ``.
pub fn arity_message(function: &Function, given: usize) -> String {
    let args: Vec<String> = function.args.iter().map(key).collect();
    let n = args.len();
    format!(
        "`{}({})` takes {n} argument{}, {given} given",
        key(&function.name),
        args.join(", "),
        if n == 1 { "" } else { "s" }
    )
}

/// What a `library!` holds, in order.
enum Entry {
    Function(Box<Function>),
    /// The tokens inside `component! { ... }`.
    Component(TokenStream),
}

struct LibraryDecl {
    entries: Vec<Entry>,
}

const FORMS: &str = "a `library!` holds functions, `fn name(a, b) = expression;`, and \
     components, `component! { ... }`";

impl Parse for LibraryDecl {
    fn parse(input: ParseStream) -> syn::Result<Self> {
        let mut entries = Vec::new();
        while !input.is_empty() {
            let attrs = input.call(Attribute::parse_outer)?;
            if input.peek(Token![fn]) {
                entries.push(Entry::Function(Box::new(parse_function(input, &attrs)?)));
                continue;
            }
            let path =
                syn::Path::parse_mod_style(input).map_err(|e| syn::Error::new(e.span(), FORMS))?;
            let is_component = path.segments.last().is_some_and(|s| s.ident == "component");
            if !is_component || !input.peek(Token![!]) {
                return Err(syn::Error::new_spanned(&path, FORMS));
            }
            if let Some(attr) = attrs.first() {
                return Err(syn::Error::new_spanned(
                    attr,
                    "attributes and doc comments of a component go inside `component! { ... }`, \
                     before its `struct`",
                ));
            }
            input.parse::<Token![!]>()?;
            let content;
            braced!(content in input);
            entries.push(Entry::Component(content.parse()?));
            if input.peek(Token![;]) {
                input.parse::<Token![;]>()?;
            }
        }
        Ok(LibraryDecl { entries })
    }
}

/// `fn name(a, b) = expression;` (after its doc comments).
fn parse_function(input: ParseStream, attrs: &[Attribute]) -> syn::Result<Function> {
    if let Some(attr) = attrs.iter().find(|a| !a.path().is_ident("doc")) {
        return Err(syn::Error::new_spanned(
            attr,
            "only doc comments are allowed on a library function",
        ));
    }
    input.parse::<Token![fn]>()?;
    let name: Ident = input.parse()?;
    if !input.peek(syn::token::Paren) {
        return Err(syn::Error::new(
            input.span(),
            format!("expected the arguments of `{name}`: `fn {name}(a, b) = expression;`"),
        ));
    }
    let content;
    parenthesized!(content in input);
    let mut args = Vec::new();
    while !content.is_empty() {
        let arg: Ident = content.parse().map_err(|e| {
            syn::Error::new(
                e.span(),
                "an argument of a library function is a name, `fn f(x, y)`",
            )
        })?;
        if content.peek(Token![:]) {
            return Err(syn::Error::new(
                content.span(),
                format!(
                    "an argument of a library function is a name only (`{arg}`): it takes the \
                     shape of the value passed"
                ),
            ));
        }
        args.push(arg);
        if content.is_empty() {
            break;
        }
        content.parse::<Token![,]>()?;
    }
    if !input.peek(Token![=]) {
        return Err(syn::Error::new(
            input.span(),
            format!(
                "a library function is one expression: `fn {name}({}) = expression;`",
                args.iter().map(key).collect::<Vec<_>>().join(", ")
            ),
        ));
    }
    input.parse::<Token![=]>()?;
    let body: Expr = input.parse()?;
    input.parse::<Token![;]>()?;
    Ok(Function {
        name,
        docs: doc_lines(attrs),
        args,
        body,
        broken: false,
    })
}

/// The checks of the definitions: names, arguments, bodies, recursion. Functions whose
/// name is taken are dropped (reported); those with an error, or calling one, are
/// marked broken.
fn check(functions: Vec<Function>) -> (Vec<Function>, Vec<syn::Error>) {
    let mut errors = Vec::new();
    let mut kept: Vec<Function> = Vec::new();
    for function in functions {
        let name = key(&function.name);
        if BUILTINS.contains(&name.as_str()) || RESERVED.contains(&name.as_str()) {
            errors.push(syn::Error::new(
                function.name.span(),
                format!(
                    "`{name}` is built into the equations; a library function needs another name"
                ),
            ));
        } else if let Some(first) = kept.iter().find(|f| key(&f.name) == name) {
            let mut error = syn::Error::new(
                function.name.span(),
                format!("the function `{name}` is defined twice"),
            );
            error.combine(syn::Error::new(
                first.name.span(),
                format!("`{name}` first defined here"),
            ));
            errors.push(error);
        } else {
            kept.push(function);
        }
    }
    let index: HashMap<String, usize> = kept
        .iter()
        .enumerate()
        .map(|(k, f)| (key(&f.name), k))
        .collect();
    let library = Library { functions: kept };
    let mut calls: Vec<Vec<(usize, Span)>> = Vec::new();
    let mut broken = Vec::new();
    for function in &library.functions {
        let mut seen = HashSet::new();
        let mut wrong = false;
        for arg in &function.args {
            if !seen.insert(key(arg)) {
                errors.push(syn::Error::new(
                    arg.span(),
                    format!("`{arg}` is an argument of `{}` twice", function.name),
                ));
                wrong = true;
            }
        }
        let mut walk = Walk {
            function,
            args: seen,
            library: &library,
            errors: &mut errors,
            calls: Vec::new(),
            broken: false,
        };
        walk.expr(&function.body);
        broken.push(wrong || walk.broken);
        calls.push(
            walk.calls
                .into_iter()
                .map(|(name, span)| (index[&name], span))
                .collect(),
        );
    }
    let mut kept = library.functions;
    for (function, broken) in kept.iter_mut().zip(broken) {
        function.broken = broken;
    }
    // Recursion: a depth-first search reports each call that closes a cycle, once.
    #[derive(Clone, Copy, PartialEq)]
    enum Mark {
        New,
        Open,
        Done,
    }
    fn visit(
        k: usize,
        calls: &[Vec<(usize, Span)>],
        marks: &mut [Mark],
        stack: &mut Vec<usize>,
        kept: &mut [Function],
        errors: &mut Vec<syn::Error>,
    ) {
        marks[k] = Mark::Open;
        stack.push(k);
        for &(j, span) in &calls[k] {
            match marks[j] {
                Mark::New => visit(j, calls, marks, stack, kept, errors),
                Mark::Open => {
                    let at = stack.iter().position(|&s| s == j).unwrap_or(0);
                    let cycle: Vec<usize> = stack[at..].to_vec();
                    let message = if cycle.len() == 1 {
                        format!(
                            "`{}` calls itself: library functions are inlined where they are \
                             called, so they cannot be recursive",
                            kept[j].name
                        )
                    } else {
                        let path: Vec<String> = cycle
                            .iter()
                            .chain(std::iter::once(&j))
                            .map(|&c| format!("`{}`", kept[c].name))
                            .collect();
                        format!(
                            "{} call one another in a cycle: library functions are inlined \
                             where they are called, so they cannot be recursive",
                            path.join(" -> ")
                        )
                    };
                    errors.push(syn::Error::new(span, message));
                    for c in cycle {
                        kept[c].broken = true;
                    }
                }
                Mark::Done => {}
            }
        }
        stack.pop();
        marks[k] = Mark::Done;
    }
    let mut marks = vec![Mark::New; kept.len()];
    for k in 0..kept.len() {
        if marks[k] == Mark::New {
            visit(
                k,
                &calls,
                &mut marks,
                &mut Vec::new(),
                &mut kept,
                &mut errors,
            );
        }
    }
    // A function calling a broken one is broken (its calls would lower to nothing).
    loop {
        let mut changed = false;
        for k in 0..kept.len() {
            if !kept[k].broken && calls[k].iter().any(|&(j, _)| kept[j].broken) {
                kept[k].broken = true;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    (kept, errors)
}

/// The syntactic check of a body: the names it reads, the functions it calls.
struct Walk<'a> {
    function: &'a Function,
    args: HashSet<String>,
    library: &'a Library,
    errors: &'a mut Vec<syn::Error>,
    /// The library functions called, with the span of each call's name.
    calls: Vec<(String, Span)>,
    broken: bool,
}

impl Walk<'_> {
    fn error(&mut self, span: Span, message: impl std::fmt::Display) {
        self.errors.push(syn::Error::new(span, message));
        self.broken = true;
    }

    fn expr(&mut self, expr: &Expr) {
        use syn::spanned::Spanned;
        match expr {
            Expr::Lit(_) => {}
            Expr::Path(path) => match path.path.get_ident() {
                Some(ident) => {
                    let name = key(ident);
                    if !self.args.contains(&name) && name != "PI" {
                        let f = key(&self.function.name);
                        let mut args: Vec<String> = self.function.args.iter().map(key).collect();
                        args.push(name.clone());
                        self.error(
                            ident.span(),
                            format!(
                                "`{name}` is not an argument of `{f}`: a library function reads \
                                 its arguments, numbers and `PI` only (pass it: `fn {f}({})`)",
                                args.join(", ")
                            ),
                        );
                    }
                }
                None => self.error(path.span(), "expected a name"),
            },
            Expr::Paren(p) => self.expr(&p.expr),
            Expr::Group(g) => self.expr(&g.expr),
            Expr::Block(b) if b.block.stmts.len() == 1 => match &b.block.stmts[0] {
                syn::Stmt::Expr(e, None) => self.expr(e),
                other => self.error(other.span(), "expected an expression"),
            },
            Expr::Unary(u) => self.expr(&u.expr),
            Expr::Binary(b) => {
                self.expr(&b.left);
                self.expr(&b.right);
            }
            // (The index is checked at each call, as an integer known at compile time.)
            Expr::Index(index) => self.expr(&index.expr),
            Expr::Array(array) => array.elems.iter().for_each(|e| self.expr(e)),
            Expr::If(e) => {
                self.expr(&e.cond);
                match e.then_branch.stmts.as_slice() {
                    [syn::Stmt::Expr(value, None)] => self.expr(value),
                    _ => self.error(e.then_branch.span(), "a branch must be a single expression"),
                }
                match &e.else_branch {
                    Some((_, other)) => self.expr(other),
                    None => self.error(e.span(), "an `if` in an equation needs an `else` branch"),
                }
            }
            Expr::Call(call) => {
                let name = match &*call.func {
                    Expr::Path(p) => p.path.get_ident().cloned(),
                    _ => None,
                };
                match name {
                    Some(name) => {
                        let args: Vec<&Expr> = call.args.iter().collect();
                        self.call(&name, &args);
                    }
                    None => self.error(call.func.span(), "expected a function name"),
                }
            }
            Expr::MethodCall(m) => {
                let mut args: Vec<&Expr> = vec![&m.receiver];
                args.extend(m.args.iter());
                self.call(&m.method, &args);
            }
            other => self.error(
                other.span(),
                "this kind of expression is not supported in equations",
            ),
        }
    }

    fn call(&mut self, name: &Ident, args: &[&Expr]) {
        let fname = key(name);
        let f = key(&self.function.name);
        if let Some(callee) = self.library.find(&fname) {
            self.calls.push((fname.clone(), name.span()));
            if args.len() != callee.args.len() {
                let message = arity_message(callee, args.len());
                self.error(name.span(), message);
            }
        } else if fname == "lookup" || fname == "lookup2" {
            self.error(
                name.span(),
                format!(
                    "`{fname}` reads a table, a parameter of a component, which `{f}` cannot \
                     see: call `{fname}` in the equations and pass its values to `{f}`"
                ),
            );
            return;
        } else if fname == "rising" || fname == "falling" {
            self.error(
                name.span(),
                format!(
                    "`{fname}(...)` gives the direction of a crossing: it can only be the whole \
                     right side of `crossing(switch) = {fname}(...);`, not in a library function"
                ),
            );
            return;
        } else if !BUILTINS.contains(&fname.as_str()) {
            self.error(name.span(), unknown_function(&fname, self.library));
        }
        for arg in args {
            self.expr(arg);
        }
    }
}

/// The component `name` of a `library!`, with the library's functions (for a
/// flattened model, `crate::flatten`).
pub fn component_in(input: TokenStream, name: &str) -> syn::Result<Component> {
    let decl = syn::parse2::<LibraryDecl>(input)?;
    let mut functions = Vec::new();
    let mut found = None;
    for entry in decl.entries {
        match entry {
            Entry::Function(f) => functions.push(*f),
            Entry::Component(tokens) => {
                let component = syn::parse2::<Component>(tokens)?;
                if key(&component.name) == name {
                    found = Some(component);
                }
            }
        }
    }
    let mut component = found.ok_or_else(|| {
        syn::Error::new(Span::call_site(), format!("the library holds no `{name}`"))
    })?;
    component.library = Rc::new(Library {
        functions: check(functions).0,
    });
    Ok(component)
}

/// The expansion of a `library!`: the errors of its functions, then every component as
/// a standalone `component!` expands, with the functions, each with the macro that
/// hands its declaration to a flattened model (`crate::flatten::carrier`).
pub fn expand(input: TokenStream) -> TokenStream {
    let source = input.clone();
    let decl = match syn::parse2::<LibraryDecl>(input) {
        Ok(decl) => decl,
        Err(e) => return e.to_compile_error(),
    };
    let mut functions = Vec::new();
    let mut components = Vec::new();
    for entry in decl.entries {
        match entry {
            Entry::Function(f) => functions.push(*f),
            Entry::Component(tokens) => components.push(tokens),
        }
    }
    let (functions, errors) = check(functions);
    let library = Rc::new(Library { functions });
    let mut tokens = TokenStream::new();
    for error in errors {
        tokens.extend(error.to_compile_error());
    }
    for content in components {
        match syn::parse2::<Component>(content) {
            Ok(mut component) => {
                component.library = Rc::clone(&library);
                tokens.extend(standalone(&component));
                tokens.extend(crate::flatten::carrier(&component.name, true, &source));
            }
            Err(e) => tokens.extend(e.to_compile_error()),
        }
    }
    tokens
}

/// What `component!` makes of a component (see `crate::component`).
fn standalone(component: &Component) -> TokenStream {
    if !component.sizes.is_empty() || component.sizes_wrong {
        return crate::sized::expand(component);
    }
    match crate::lower::lower(component) {
        Ok(lowered) => crate::expand::expand(component, lowered),
        Err(errors) => {
            let mut tokens = crate::expand::parameter_struct(component);
            for error in errors {
                tokens.extend(error.to_compile_error());
            }
            tokens
        }
    }
}
