//! Code generation: the parameter struct, its metadata, and straight-line evaluation
//! code for outputs, derivatives, zero crossings, switch updates and resets, the sample
//! clock and update, the four Jacobian blocks and the five sample Jacobian blocks.

use proc_macro2::{Literal, TokenStream};
use quote::{format_ident, quote, ToTokens};

use crate::ast::{
    integer_description, key, Component, Dim, Item, Range, RangeKind, Section, Shape, ShapeSpec,
    Storage,
};
use crate::graph::{Cmp, Draw, Func, Func2, Graph, Id, Leaf, Node};
use crate::lower::{default_values, Lowered};
use proc_macro2::Ident;

/// Path of the runtime crate as the calling crate names it: `::ae_runtime` when it
/// depends on `ae-runtime`, `::ae::runtime` when it depends on the facade `ae`.
pub(crate) fn runtime() -> TokenStream {
    use proc_macro_crate::{crate_name, FoundCrate};
    let named = |name: &str| {
        let ident = format_ident!("{}", name.replace('-', "_"));
        quote!(::#ident)
    };
    match crate_name("ae-runtime") {
        Ok(FoundCrate::Itself) => quote!(crate),
        Ok(FoundCrate::Name(name)) => named(&name),
        Err(_) => match crate_name("ae") {
            Ok(FoundCrate::Name(name)) => {
                let root = named(&name);
                quote!(#root::runtime)
            }
            _ => quote!(::ae_runtime),
        },
    }
}

pub fn expand(component: &Component, lowered: Lowered) -> TokenStream {
    let structure = parameter_struct(component);
    let implementation = component_impl(component, lowered);
    quote! {
        #structure

        #implementation
    }
}

/// `impl Component` for the component, or for an instance of a sized one
/// (`impl Component for Fu<3>`).
pub fn component_impl(component: &Component, mut lowered: Lowered) -> TokenStream {
    let rt = runtime();
    let name = &component.name;
    let params: Vec<&Item> = component.items(Section::Parameters).collect();

    // Jacobian blocks: differentiate every root with respect to every state and input,
    // then the sample blocks (last, so that the others, and the graph's node numbers,
    // are the same as without sample states).
    let states: Vec<Leaf> = (0..lowered.nx).map(Leaf::State).collect();
    let inputs: Vec<Leaf> = (0..lowered.nu).map(Leaf::Input).collect();
    let [dfdx, dfdu, dydx, dydu] = jacobian_blocks(&mut lowered, &states, &inputs);
    let samples: Vec<Leaf> = (0..lowered.sample_updates.len())
        .map(Leaf::Sample)
        .collect();
    let dfdd = jacobian_block(&mut lowered.graph, &lowered.derivatives, &samples);
    let dydd = jacobian_block(&mut lowered.graph, &lowered.outputs, &samples);
    let dgdx = jacobian_block(&mut lowered.graph, &lowered.sample_updates, &states);
    let dgdd = jacobian_block(&mut lowered.graph, &lowered.sample_updates, &samples);
    let dgdu = jacobian_block(&mut lowered.graph, &lowered.sample_updates, &inputs);

    let g = &lowered.graph;
    let ns = lowered.ns;
    let values = |block: &[(u32, u32, Id)]| block.iter().map(|e| e.2).collect::<Vec<_>>();
    // Random draws read the draws of the call (sample update) or take their means
    // (sample Jacobian); no other function has any.
    let emit = Emit {
        rt: &rt,
        params: &params,
        ns,
        drawn: false,
        lanes: false,
    };
    // A flattened model's hot functions read what parameters and free inputs alone
    // give from its held values (`crate::hold`); the full Jacobian computes all.
    let hot: Vec<Id> = [&lowered.outputs, &lowered.derivatives, &values(&dfdx)]
        .into_iter()
        .flatten()
        .copied()
        .collect();
    let hoist = if component.parts.is_empty() {
        None
    } else {
        crate::hold::hoist(g, &hot)
    };
    let (h, held) = match &hoist {
        Some(hoist) => (&hoist.graph, held_functions(component, g, &emit, hoist)),
        None => (g, HeldFunctions::default()),
    };
    let HeldFunctions {
        inherent,
        hold,
        prelude,
        pair_prelude,
    } = held;
    let outputs_body = assignments(
        h,
        &emit,
        &[(quote!(y), &lowered.outputs, 0)],
        Storing::AtEnd,
    );
    let derivatives_body = assignments(
        h,
        &emit,
        &[(quote!(dx), &lowered.derivatives, 0)],
        Storing::AtEnd,
    );
    let fused_body = assignments(
        h,
        &emit,
        &[
            (quote!(y), &lowered.outputs, 0),
            (quote!(dx), &lowered.derivatives, 0),
        ],
        Storing::AtEnd,
    );
    let crossings_body = assignments(
        g,
        &emit,
        &[(quote!(z), &lowered.crossings, 0)],
        Storing::AtEnd,
    );
    let (vfx, vfu, vyx, vyu) = (values(&dfdx), values(&dfdu), values(&dydx), values(&dydu));
    let jacobian_body = assignments(
        g,
        &emit,
        &[
            (quote!(jac.dfdx), &vfx, 0),
            (quote!(jac.dfdu), &vfu, 0),
            (quote!(jac.dydx), &vyx, 0),
            (quote!(jac.dydu), &vyu, 0),
        ],
        Storing::AsComputed,
    );
    // A flattened model pairs df/dx alone: its full blocks (every part's outputs)
    // serve linear analysis, one instance at a time.
    let jacobian_pair = if component.parts.is_empty() {
        pair_jacobian(g, &emit, [&vfx, &vfu, &vyx, &vyu])
    } else {
        quote!()
    };
    // df/dx alone: all a model's integration needs of an instance with no input
    // connected and no output read by a state derivative (a flattened copy).
    let state_jacobian_body =
        assignments(h, &emit, &[(quote!(dfdx), &vfx, 0)], Storing::AsComputed);
    let state_jacobian_pair = pair_state_jacobian(h, &emit, &vfx, &pair_prelude);
    let pairs = !jacobian_pair.is_empty() || !state_jacobian_pair.is_empty();
    let switch_updates_body = switch_updates(g, &emit, &lowered);
    let sample_functions = lowered.clock.map(|[tau, offset]| {
        let clock_lets = lets(g, &emit, &[tau, offset]);
        let (tau, offset) = (node_name(tau), node_name(offset));
        let draws = g.sites.iter().zip(&g.lanes).map(|(draw, lane)| match (draw, lane) {
            (Draw::Normal, None) => quote!(rng.normal()),
            (Draw::Uniform, None) => quote!(rng.uniform()),
            (Draw::Normal, Some(k)) => quote!(rng.lane(#k).normal()),
            (Draw::Uniform, Some(k)) => quote!(rng.lane(#k).uniform()),
        });
        let sites = g.sites.len();
        // Every site drawn once, in site order, before anything is evaluated: the draws
        // do not depend on the branches taken.
        let draws = if sites == 0 {
            quote!()
        } else {
            quote!(let __ae_r: [f64; #sites] = [#(#draws),*];)
        };
        let drawn = Emit {
            drawn: true,
            ..emit
        };
        let update_body = assignments(
            g,
            &drawn,
            &[(quote!(s_new), &lowered.sample_updates, ns)],
            Storing::AtEnd,
        );
        let (vfd, vyd, vgx, vgd, vgu) = (
            values(&dfdd),
            values(&dydd),
            values(&dgdx),
            values(&dgdd),
            values(&dgdu),
        );
        let sample_jacobian_body = assignments(
            g,
            &emit,
            &[
                (quote!(jac.dfdd), &vfd, 0),
                (quote!(jac.dydd), &vyd, 0),
                (quote!(jac.dgdx), &vgx, 0),
                (quote!(jac.dgdd), &vgd, 0),
                (quote!(jac.dgdu), &vgu, 0),
            ],
            Storing::AsComputed,
        );
        quote! {
            fn sample_clock(&self, t: f64, x: &[f64], s: &[f64], u: &[f64]) -> [f64; 2] {
                #clock_lets
                [#tau, #offset]
            }

            fn sample_update(&self, t: f64, x: &[f64], s: &[f64], u: &[f64], rng: &mut #rt::random::Stream, s_new: &mut [f64]) {
                #draws
                #update_body
            }

            fn sample_jacobian(&self, t: f64, x: &[f64], s: &[f64], u: &[f64], jac: #rt::SampleJacobianBlocks<'_>) {
                #sample_jacobian_body
            }
        }
    });

    let requirement_function = requirement_function(g, &emit, &lowered);
    let requirement_messages = lowered.requirements.iter().map(|r| &r.message);
    let fixed_paths = component.fixed.iter().map(|f| &f.path);

    let pattern = |block: &[(u32, u32, Id)]| {
        let pairs = block.iter().map(|(i, j, _)| quote!((#i, #j)));
        quote!(&[#(#pairs),*])
    };
    let (pfx, pfu, pyx, pyu) = (
        pattern(&dfdx),
        pattern(&dfdu),
        pattern(&dydx),
        pattern(&dydu),
    );
    let (pfd, pyd, pgx, pgd, pgu) = (
        pattern(&dfdd),
        pattern(&dydd),
        pattern(&dgdx),
        pattern(&dgdd),
        pattern(&dgdu),
    );
    let directions = lowered.directions.iter().map(|d| {
        let variant = format_ident!("{}", d.variant());
        quote!(#rt::Direction::#variant)
    });
    let ports = |section| ports(component, section);
    let (p_params, p_inputs, p_states, p_switches, p_samples, p_outputs) = (
        ports(Section::Parameters),
        ports(Section::Inputs),
        ports(Section::States),
        ports(Section::Switches),
        ports(Section::Samples),
        ports(Section::Outputs),
    );
    let flat_defaults = |section| -> Vec<Literal> {
        component
            .items(section)
            .flat_map(|item| match &item.default {
                Some(d) => default_values(item, d).unwrap_or_default(),
                None => vec![0.0; item.shape.len()],
            })
            .map(Literal::f64_suffixed)
            .collect()
    };
    let (input_defaults, state_initial, switch_initial, sample_initial) = match &lowered.initial {
        None => (
            flat_defaults(Section::Inputs),
            flat_defaults(Section::States),
            flat_defaults(Section::Switches),
            flat_defaults(Section::Samples),
        ),
        // Computed initial values: META holds them at the parameters' defaults.
        Some(initial) => {
            let (nx, ns) = (lowered.nx, lowered.ns);
            let literals = |values: &[f64]| -> Vec<Literal> {
                values.iter().map(|&v| Literal::f64_suffixed(v)).collect()
            };
            (
                flat_defaults(Section::Inputs),
                literals(&initial.values[..nx]),
                literals(&initial.values[nx..nx + ns]),
                literals(&initial.values[nx + ns..]),
            )
        }
    };
    // `initial_values` when some initial value depends on the parameters: every state,
    // then every switch and sample state, under the current parameters.
    let initial_function = lowered
        .initial
        .as_ref()
        .filter(|initial| initial.computed)
        .map(|initial| {
            let nx = lowered.nx;
            let (xs, ss) = (initial.ids[..nx].to_vec(), initial.ids[nx..].to_vec());
            let body = assignments(
                g,
                &emit,
                &[(quote!(x), &xs, 0), (quote!(s), &ss, 0)],
                Storing::AtEnd,
            );
            quote! {
                fn initial_values(&self, x: &mut [f64], s: &mut [f64]) {
                    #body
                }
            }
        });
    let (type_name, type_args) = if component.assignment.is_empty() {
        (key(name), quote!())
    } else {
        let values: Vec<String> = component.assignment.iter().map(|k| k.to_string()).collect();
        let args = component
            .assignment
            .iter()
            .map(|&k| Literal::usize_unsuffixed(k));
        (
            format!("{}<{}>", key(name), values.join(", ")),
            quote!(<#(#args),*>),
        )
    };
    let code = component
        .code
        .as_ref()
        .map(|c| c.value())
        .unwrap_or_default();
    let parameter_functions = if component.parts.is_empty() {
        let set_arms = params.iter().map(|item| set_arm(item, &type_name));
        let get_arms = params.iter().map(|item| get_arm(item));
        quote! {
            fn set_parameter(&mut self, name: &str, values: &[f64]) -> ::core::result::Result<(), #rt::ParameterError> {
                match name.to_ascii_lowercase().as_str() {
                    #(#set_arms)*
                    _ => ::core::result::Result::Err(#rt::ParameterError::Unknown {
                        component: #type_name,
                        name: name.to_string(),
                    }),
                }
            }

            fn parameter(&self, name: &str) -> ::core::option::Option<::std::vec::Vec<f64>> {
                match name.to_ascii_lowercase().as_str() {
                    #(#get_arms)*
                    _ => ::core::option::Option::None,
                }
            }
        }
    } else {
        delegated_parameters(&component.parts, &component.fixed, &type_name)
    };

    quote! {
        #[automatically_derived]
        #[allow(unused_variables, clippy::all)]
        impl #rt::Component for #name #type_args {
            const META: #rt::ComponentMeta = #rt::ComponentMeta {
                type_name: #type_name,
                code: #code,
                parameters: #p_params,
                inputs: #p_inputs,
                states: #p_states,
                switches: #p_switches,
                samples: #p_samples,
                outputs: #p_outputs,
                input_defaults: &[#(#input_defaults),*],
                state_initial: &[#(#state_initial),*],
                switch_initial: &[#(#switch_initial),*],
                sample_initial: &[#(#sample_initial),*],
                directions: &[#(#directions),*],
                dfdx: #pfx,
                dfdu: #pfu,
                dydx: #pyx,
                dydu: #pyu,
                dfdd: #pfd,
                dydd: #pyd,
                dgdx: #pgx,
                dgdd: #pgd,
                dgdu: #pgu,
                requirements: &[#(#requirement_messages),*],
                fixed: &[#(#fixed_paths),*],
                pairs: #pairs,
            };

            #[inline]
            fn outputs(&self, t: f64, x: &[f64], s: &[f64], u: &[f64], y: &mut [f64]) {
                #prelude
                #outputs_body
            }

            #[inline]
            fn derivatives(&self, t: f64, x: &[f64], s: &[f64], u: &[f64], dx: &mut [f64]) {
                #prelude
                #derivatives_body
            }

            #[inline]
            fn outputs_and_derivatives(&self, t: f64, x: &[f64], s: &[f64], u: &[f64], y: &mut [f64], dx: &mut [f64]) {
                #prelude
                #fused_body
            }

            #[inline]
            fn jacobian(&self, t: f64, x: &[f64], s: &[f64], u: &[f64], jac: #rt::JacobianBlocks<'_>) {
                #jacobian_body
            }

            #jacobian_pair

            #[inline]
            fn state_jacobian(&self, t: f64, x: &[f64], s: &[f64], u: &[f64], dfdx: &mut [f64]) -> bool {
                #prelude
                #state_jacobian_body
                true
            }

            #state_jacobian_pair

            fn zero_crossings(&self, t: f64, x: &[f64], s: &[f64], u: &[f64], z: &mut [f64]) {
                #crossings_body
            }

            fn switch_updates(&self, fired: &[bool], t: f64, x: &[f64], s: &[f64], u: &[f64], s_new: &mut [f64], x_new: &mut [f64]) {
                #switch_updates_body
            }

            #initial_function

            #sample_functions

            #requirement_function

            #parameter_functions

            #hold
        }

        #inherent
    }
}

/// The code of a flattened model's held values (`crate::hold`).
#[derive(Default)]
struct HeldFunctions {
    /// `__ae_hoist`, computing them, and the inputs they read.
    inherent: TokenStream,
    /// `Component::hold`.
    hold: TokenStream,
    /// The start of a hot function: `__ae_h`, the held values or fresh ones.
    prelude: TokenStream,
    /// The same for two instances, `__ae_h0` of `self` and `__ae_h1` of `other`.
    pair_prelude: TokenStream,
}

fn held_functions(
    component: &Component,
    graph: &Graph,
    emit: &Emit,
    hoist: &crate::hold::Hoist,
) -> HeldFunctions {
    let (rt, name) = (emit.rt, &component.name);
    let n = hoist.held.len();
    let inputs = &hoist.inputs;
    let body = crate::shallow::shallow({
        let cuts = cuts(graph, emit, &hoist.held);
        let lets = lets(graph, emit, &hoist.held);
        quote!(#cuts #lets)
    });
    let values = hoist.held.iter().map(|&id| node_name(id));
    let (m, len) = (inputs.len(), inputs.last().map_or(0, |&i| i + 1));
    // The held values while every input they read is bit for bit what it was: one
    // branch-free test (a fleet's copy reads a hundred inputs).
    let tests: Vec<TokenStream> = inputs
        .iter()
        .enumerate()
        .map(|(k, &i)| quote!((__ae_u[#i].to_bits() ^ __ae_from[#k].to_bits())))
        .collect();
    let held = |receiver: TokenStream, u: TokenStream, h: &proc_macro2::Ident| {
        let fresh = format_ident!("{}_fresh", h);
        let same = quote!({ let __ae_u = &#u[..#len]; (0u64 #(| #tests)*) == 0 });
        quote! {
            let #fresh: [f64; #n];
            let #h: &[f64; #n] = match #receiver.__ae_held.get::<#m, #n>() {
                ::core::option::Option::Some((__ae_from, h)) if #same => h,
                _ => {
                    #fresh = #receiver.__ae_hoist(#u);
                    &#fresh
                }
            };
        }
    };
    let (h, h0, h1) = (
        format_ident!("__ae_h"),
        format_ident!("__ae_h0"),
        format_ident!("__ae_h1"),
    );
    let prelude = held(quote!(self), quote!(u), &h);
    let (first, second) = (
        held(quote!(self), quote!(u[0]), &h0),
        held(quote!(other), quote!(u[1]), &h1),
    );
    HeldFunctions {
        inherent: quote! {
            #[automatically_derived]
            #[allow(unused_variables, clippy::all)]
            impl #name {
                #[doc(hidden)]
                const __AE_HELD_INPUTS: &'static [usize] = &[#(#inputs),*];

                #[doc(hidden)]
                #[inline(never)]
                fn __ae_hoist(&self, u: &[f64]) -> [f64; #n] {
                    #body
                    [#(#values),*]
                }
            }
        },
        hold: quote! {
            fn hold(&mut self, u: &[f64]) {
                let values = self.__ae_hoist(u);
                self.__ae_held = #rt::Held::new(u, #name::__AE_HELD_INPUTS, &values);
            }
        },
        prelude,
        pair_prelude: quote!(#first #second),
    }
}

/// `set_parameter` and `parameter` of a flattened model: `rb.mass` is the part `rb`'s
/// parameter `mass` (the part's own functions check it).
fn delegated_parameters(
    parts: &[(String, TokenStream)],
    fixed: &[crate::ast::FixedItem],
    type_name: &str,
) -> TokenStream {
    let rt = runtime();
    let labels: Vec<String> = parts.iter().map(|(l, _)| l.to_ascii_lowercase()).collect();
    let fields: Vec<&TokenStream> = parts.iter().map(|(_, f)| f).collect();
    let fixed_parameters: Vec<&crate::ast::FixedItem> =
        fixed.iter().filter(|f| f.parameter).collect();
    let refused = fixed_parameters.iter().map(|f| f.path.to_ascii_lowercase());
    let refuse = if fixed_parameters.is_empty() {
        quote!()
    } else {
        quote! {
            if let #(#refused)|* = lower.as_str() {
                return ::core::result::Result::Err(#rt::ParameterError::Fixed {
                    component: #type_name,
                    name: name.to_string(),
                });
            }
        }
    };
    let fixed_arms = fixed_parameters.iter().map(|f| {
        let (path, values) = (
            f.path.to_ascii_lowercase(),
            f.values.iter().map(|&v| Literal::f64_suffixed(v)),
        );
        quote!(#path => return ::core::option::Option::Some(::std::vec![#(#values),*]),)
    });
    quote! {
        fn set_parameter(&mut self, name: &str, values: &[f64]) -> ::core::result::Result<(), #rt::ParameterError> {
            let lower = name.to_ascii_lowercase();
            #refuse
            if let ::core::option::Option::Some((part, rest)) = lower.split_once('.') {
                match part {
                    #(#labels => {
                        // What the held values came from may have changed.
                        self.__ae_held = ::core::default::Default::default();
                        return #rt::Component::set_parameter(&mut self.#fields, rest, values);
                    })*
                    _ => {}
                }
            }
            ::core::result::Result::Err(#rt::ParameterError::Unknown {
                component: #type_name,
                name: name.to_string(),
            })
        }

        fn parameter(&self, name: &str) -> ::core::option::Option<::std::vec::Vec<f64>> {
            let lower = name.to_ascii_lowercase();
            match lower.as_str() {
                #(#fixed_arms)*
                _ => {}
            }
            let (part, rest) = lower.split_once('.')?;
            match part {
                #(#labels => #rt::Component::parameter(&self.#fields, rest),)*
                _ => ::core::option::Option::None,
            }
        }
    }
}

/// The struct of parameters with its `Default`; emitted even when the equations have
/// errors, so that one mistake does not cascade into errors at every use of the type.
pub fn parameter_struct(component: &Component) -> TokenStream {
    let name = &component.name;
    let vis = &component.vis;
    let attrs = &component.attrs;
    let tables = doc_tables(component);
    // One field per name, even when a name is (wrongly) declared twice.
    let mut seen = std::collections::HashSet::new();
    let params: Vec<&Item> = component
        .items(Section::Parameters)
        .filter(|item| seen.insert(key(&item.name)))
        .collect();
    let fields = params.iter().map(|item| {
        let field = &item.name;
        let ty = match &item.spec {
            Some(spec) => sized_type(component, item, spec),
            None => rust_type(item),
        };
        let doc = item_doc(item);
        quote!(#[doc = #doc] pub #field: #ty,)
    });
    let defaults = params.iter().map(|item| {
        let field = &item.name;
        let value = match &item.spec {
            Some(spec) => sized_default(component, item, spec),
            None => default_expr(item),
        };
        quote!(#field: #value,)
    });
    // `<const N: usize, ...>` of a sized component, and `<N, ...>`.
    let (generics, arguments) = if component.sizes.is_empty() {
        (quote!(), quote!())
    } else {
        let names: Vec<&Ident> = component.sizes.iter().map(|s| &s.name).collect();
        (quote!(<#(const #names: usize),*>), quote!(<#(#names),*>))
    };
    quote! {
        #(#attrs)*
        #[doc = ""]
        #[doc = #tables]
        #[derive(Debug, Clone, PartialEq)]
        #vis struct #name #generics {
            #(#fields)*
        }

        #[automatically_derived]
        #[allow(clippy::all)]
        impl #generics ::core::default::Default for #name #arguments {
            fn default() -> Self {
                #name { #(#defaults)* }
            }
        }
    }
}

fn rust_type(item: &Item) -> TokenStream {
    let rt = runtime();
    if item.integer {
        return quote!(i64);
    }
    match item.shape {
        Shape::Real { rows: 1, cols: 1 } => quote!(f64),
        Shape::Real { rows, cols: 1 } => quote!([f64; #rows]),
        Shape::Real { rows, cols } => quote!([[f64; #cols]; #rows]),
        Shape::Table { .. } => quote!(#rt::Table1),
        Shape::Table2 { .. } => quote!(#rt::Table2),
    }
}

/// A length of a sized item's type in the generic struct: a number or a size (any other
/// expression is reported, and stands as 0 here).
fn dim_tokens(component: &Component, dim: &Dim) -> TokenStream {
    match dim {
        Dim::Known(n) => quote!(#n),
        Dim::Sized(expr) => match crate::sized::size_name(component, expr) {
            Some(name) => quote!(#name),
            None => quote!(0usize),
        },
    }
}

/// The field type of a sized parameter: `[f64; N]`, `[[f64; 3]; N]`, a table.
fn sized_type(component: &Component, item: &Item, spec: &ShapeSpec) -> TokenStream {
    let rt = runtime();
    match spec {
        ShapeSpec::Real(dims) => match &dims[..] {
            [a] => {
                let a = dim_tokens(component, a);
                quote!([f64; #a])
            }
            [a, b] => {
                let (a, b) = (dim_tokens(component, a), dim_tokens(component, b));
                quote!([[f64; #b]; #a])
            }
            _ => rust_type(item),
        },
        ShapeSpec::Table(_) => quote!(#rt::Table1),
        ShapeSpec::Table2(_) => quote!(#rt::Table2),
    }
}

/// The default of a sized parameter for every size: its number in every element, a
/// table of one row of zeros with the columns the sizes give.
fn sized_default(component: &Component, item: &Item, spec: &ShapeSpec) -> TokenStream {
    let rt = runtime();
    // The count of a table as a run-time expression of the sizes (`N + 1`).
    let count = |dim: &Dim| match dim {
        Dim::Known(n) => quote!(#n),
        Dim::Sized(syn::Expr::Block(block)) if block.block.stmts.len() == 1 => {
            let inner = &block.block.stmts[0];
            quote!(#inner)
        }
        Dim::Sized(expr) => quote!(#expr),
    };
    match spec {
        ShapeSpec::Real(dims) => {
            let value = item
                .default
                .as_ref()
                .and_then(|d| crate::lower::default_values(item, d).ok())
                .and_then(|v| v.first().copied())
                .unwrap_or(0.0);
            let v = Literal::f64_suffixed(value);
            match &dims[..] {
                [a] => {
                    let a = dim_tokens(component, a);
                    quote!([#v; #a])
                }
                [a, b] => {
                    let (a, b) = (dim_tokens(component, a), dim_tokens(component, b));
                    quote!([[#v; #b]; #a])
                }
                _ => quote!(#v),
            }
        }
        ShapeSpec::Table(cols) => {
            let cols = count(cols);
            quote!(#rt::Table1::zeros(#cols))
        }
        ShapeSpec::Table2(functions) => {
            let functions = count(functions);
            quote!(#rt::Table2::zeros(#functions))
        }
    }
}

fn default_expr(item: &Item) -> TokenStream {
    let rt = runtime();
    let values = item
        .default
        .as_ref()
        .and_then(|d| default_values(item, d).ok())
        .unwrap_or_else(|| vec![0.0; item.shape.len().max(1)]);
    let lit = |v: &f64| Literal::f64_suffixed(*v);
    if item.integer {
        let v = Literal::i64_suffixed(values[0] as i64);
        return quote!(#v);
    }
    match item.shape {
        Shape::Real { rows: 1, cols: 1 } => {
            let v = lit(&values[0]);
            quote!(#v)
        }
        Shape::Real { cols: 1, .. } => {
            let vs = values.iter().map(lit);
            quote!([#(#vs),*])
        }
        Shape::Real { cols, .. } => {
            let rows = values.chunks(cols).map(|row| {
                let vs = row.iter().map(lit);
                quote!([#(#vs),*])
            });
            quote!([#(#rows),*])
        }
        Shape::Table2 { functions } => quote!(#rt::Table2::zeros(#functions)),
        Shape::Table { cols } => {
            if item.default.is_none() {
                return quote!(#rt::Table1::zeros(#cols));
            }
            let vs = values.iter().map(lit);
            quote!(#rt::Table1::new(#cols, ::std::vec![#(#vs),*])
                .unwrap_or_else(|_| #rt::Table1::zeros(#cols)))
        }
    }
}

fn item_doc(item: &Item) -> String {
    let text = item.docs.join(" ");
    match range_doc(item) {
        Some(range) => format!(" {text} [{}] ({range})", item.unit),
        None => format!(" {text} [{}]", item.unit),
    }
}

/// What an item's values may be, for rustdoc: `> 0`, `integer in 1..=12`,
/// `integer, one of 1, 2, 3`, `integer` (`None` for a plain `f64` item).
pub(crate) fn range_doc(item: &Item) -> Option<String> {
    match (&item.range, item.integer) {
        (None, false) => None,
        (Some(range), false) => Some(range.describe()),
        (range, true) => Some(integer_description(range.as_ref()).replacen("an ", "", 1)),
    }
}

fn ports(component: &Component, section: Section) -> TokenStream {
    let rt = runtime();
    let mut offset = 0usize;
    let ports: Vec<TokenStream> = component
        .items(section)
        .map(|item| {
            let name = item.label.clone().unwrap_or_else(|| key(&item.name));
            let (rows, cols) = match item.shape {
                Shape::Real { rows, cols } => (rows, cols),
                Shape::Table { cols } => (0, cols),
                Shape::Table2 { functions } => (0, functions),
            };
            let unit = &item.unit;
            let doc = item.docs.join(" ");
            let required = section == Section::Inputs && item.default.is_none();
            let frozen = item.frozen;
            let port = quote!(#rt::Port {
                name: #name, rows: #rows, cols: #cols, offset: #offset, unit: #unit, doc: #doc,
                required: #required, frozen: #frozen,
            });
            offset += item.shape.len();
            port
        })
        .collect();
    quote!(&[#(#ports),*])
}

/// Markdown tables of the declaration for rustdoc.
fn doc_tables(component: &Component) -> String {
    let mut text = String::new();
    if let Some(code) = &component.code {
        text.push_str(&format!("EASY5 code: **{}**\n\n", code.value()));
    }
    if !component.sizes.is_empty() {
        text.push_str(&sizes_doc(component));
    }
    for (section, _, items) in &component.sections {
        if items.is_empty() {
            continue;
        }
        let mut title = match section {
            Section::Samples => "sample states".to_string(),
            _ => section.keyword().to_string(),
        };
        title[..1].make_ascii_uppercase();
        let clock = match (&component.clock, section) {
            (Some(clock), Section::Samples) => {
                let tau = clock.tau.to_token_stream().to_string();
                match &clock.offset {
                    Some(offset) => format!(
                        "Sampled every `{tau}`, first at `{}` after the start.\n\n",
                        offset.to_token_stream()
                    ),
                    None => format!("Sampled every `{tau}`, first at the start.\n\n"),
                }
            }
            _ => String::new(),
        };
        // A column of ranges only where an item has one (or is an integer).
        let ranged = items.iter().any(|item| range_doc(item).is_some());
        let (range_head, range_rule) = if ranged {
            (" range |", "---|")
        } else {
            ("", "")
        };
        text.push_str(&format!(
            "# {title}\n\n{clock}| name | size | unit | default |{range_head} description |\n|---|---|---|---|{range_rule}---|\n"
        ));
        for item in items {
            let size = match (&item.spec, item.shape) {
                (Some(spec), _) => spec_text(spec),
                (None, Shape::Table { cols }) if !component.sizes.is_empty() => {
                    format!("rows x {cols}")
                }
                (None, shape) => shape_text(shape),
            };
            let default = match &item.default {
                Some(d) if crate::lower::is_computed(*section, item) => {
                    let text = d.to_token_stream().to_string();
                    if text.len() <= 40 && !text.contains('|') {
                        format!("`{text}`")
                    } else {
                        "from the parameters (see source)".to_string()
                    }
                }
                Some(d) => match default_values(item, d) {
                    Ok(v) if v.len() == 1 || v.iter().all(|x| *x == v[0]) => format!("{}", v[0]),
                    Ok(_) => "see source".to_string(),
                    Err(_) => String::new(),
                },
                None if *section == Section::Outputs => String::new(),
                None if *section == Section::Inputs => "(must be connected)".to_string(),
                None => "0".to_string(),
            };
            let range = if ranged {
                format!(" {} |", range_doc(item).unwrap_or_default())
            } else {
                String::new()
            };
            // A `|` between SI and U.S. units (`m|ft`) would end the table cell, and
            // the raw-identifier prefix of a keyword name (`r#fn`) is not the port's name.
            text.push_str(&format!(
                "| `{}` | {size} | {} | {default} |{range} {} |\n",
                item.name.to_string().trim_start_matches("r#"),
                item.unit.to_string().replace('|', "\\|"),
                item.docs.join(" ").replace('|', "\\|")
            ));
        }
        text.push('\n');
    }
    text
}

/// The size column of an unsized item: `1`, `3`, `3x3`, `Nx18` (N rows).
fn shape_text(shape: Shape) -> String {
    match shape {
        Shape::Real { rows: 1, cols: 1 } => "1".to_string(),
        Shape::Real { rows, cols: 1 } => rows.to_string(),
        Shape::Real { rows, cols } => format!("{rows}x{cols}"),
        Shape::Table { cols } => format!("Nx{cols}"),
        Shape::Table2 { functions } => format!("N1xN2, {functions} functions"),
    }
}

/// The size column of a sized item: `N`, `Nx3`, `rows x (N + 1)`.
fn spec_text(spec: &ShapeSpec) -> String {
    let dim = |d: &Dim, alone: bool| match d {
        Dim::Known(n) => n.to_string(),
        Dim::Sized(expr) => {
            let inner = match expr {
                syn::Expr::Block(b) if b.block.stmts.len() == 1 => {
                    b.block.stmts[0].to_token_stream().to_string()
                }
                other => other.to_token_stream().to_string(),
            };
            if alone || !inner.contains(' ') {
                inner
            } else {
                format!("({inner})")
            }
        }
    };
    match spec {
        ShapeSpec::Real(dims) => match &dims[..] {
            [a] => dim(a, true),
            [a, b] => format!("{}x{}", dim(a, false), dim(b, false)),
            _ => "1".to_string(),
        },
        ShapeSpec::Table(cols) => format!("rows x {}", dim(cols, false)),
        ShapeSpec::Table2(f) => format!("N1xN2, {} functions", dim(f, false)),
    }
}

/// `Sizes: N in 1..=12 ...`: the sizes and the impls of `Component`, for rustdoc.
fn sizes_doc(component: &Component) -> String {
    let name = key(&component.name);
    let ranges: Vec<String> = component
        .sizes
        .iter()
        .map(|s| match s.range {
            Some((low, high)) => format!("`{}` in {low}..={high}", key(&s.name)),
            None => format!("`{}`", key(&s.name)),
        })
        .collect();
    let all = component.assignments();
    let show = |a: &Vec<usize>| {
        let values: Vec<String> = a.iter().map(|k| k.to_string()).collect();
        format!("`{name}<{}>`", values.join(", "))
    };
    let impls = match (all.first(), all.last(), all.len()) {
        (Some(first), _, 1) => format!("`Component` is implemented for {}", show(first)),
        (Some(first), Some(last), n) => format!(
            "`Component` is implemented for each of these {n}, {} to {}",
            show(first),
            show(last)
        ),
        _ => "no `Component` is implemented".to_string(),
    };
    format!("Sizes: {} ({impls}).\n\n", ranges.join(", "))
}

fn set_arm(item: &Item, type_name: &str) -> TokenStream {
    let rt = runtime();
    let field = &item.name;
    let key = key(&item.name).to_ascii_lowercase();
    match item.shape {
        Shape::Table { cols } => quote! {
            #key => {
                self.#field = #rt::Table1::new(#cols, values.to_vec()).map_err(|source| {
                    #rt::ParameterError::Table { component: #type_name, name: name.to_string(), source }
                })?;
                ::core::result::Result::Ok(())
            }
        },
        Shape::Table2 { functions } => quote! {
            #key => {
                self.#field = #rt::Table2::from_flat(#functions, values).map_err(|source| {
                    #rt::ParameterError::Table { component: #type_name, name: name.to_string(), source }
                })?;
                ::core::result::Result::Ok(())
            }
        },
        Shape::Real { rows, cols } => {
            let len = rows * cols;
            let range = item.range.as_ref().map(|range| {
                let allowed = range.describe();
                let test = range_test(range, quote!(value));
                quote! {
                    for &value in values {
                        if !(#test) {
                            return ::core::result::Result::Err(#rt::ParameterError::OutOfRange {
                                component: #type_name, name: name.to_string(), value, allowed: #allowed,
                            });
                        }
                    }
                }
            });
            if item.integer {
                let allowed = integer_description(item.range.as_ref());
                return quote! {
                    #key => {
                        #rt::component::check_values(#type_name, name, values, 1)?;
                        let value = values[0];
                        if value.fract() != 0.0 || !(value.abs() < 9223372036854775808.0) {
                            return ::core::result::Result::Err(#rt::ParameterError::OutOfRange {
                                component: #type_name, name: name.to_string(), value, allowed: #allowed,
                            });
                        }
                        #range
                        self.#field = value as i64;
                        ::core::result::Result::Ok(())
                    }
                };
            }
            let store = match (item.storage, rows, cols) {
                (Storage::Array, _, _) => quote!(self.#field.copy_from_slice(values);),
                (Storage::Nested { cols }, _, _) => quote! {
                    for (row, chunk) in self.#field.iter_mut().zip(values.chunks(#cols)) {
                        row.copy_from_slice(chunk);
                    }
                },
                (_, 1, 1) => quote!(self.#field = values[0];),
                (_, _, 1) => quote!(self.#field.copy_from_slice(values);),
                _ => quote! {
                    for (row, chunk) in self.#field.iter_mut().zip(values.chunks(#cols)) {
                        row.copy_from_slice(chunk);
                    }
                },
            };
            quote! {
                #key => {
                    #rt::component::check_values(#type_name, name, values, #len)?;
                    #range
                    #store
                    ::core::result::Result::Ok(())
                }
            }
        }
    }
}

/// `value` (an f64) is in the range.
fn range_test(range: &Range, value: TokenStream) -> TokenStream {
    let lit = |v: f64| Literal::f64_suffixed(if v == 0.0 { 0.0 } else { v });
    match &range.kind {
        RangeKind::Above { bound, inclusive } => {
            let b = lit(*bound);
            if *inclusive {
                quote!(#value >= #b)
            } else {
                quote!(#value > #b)
            }
        }
        RangeKind::Below { bound, inclusive } => {
            let b = lit(*bound);
            if *inclusive {
                quote!(#value <= #b)
            } else {
                quote!(#value < #b)
            }
        }
        RangeKind::Between {
            low,
            high,
            inclusive,
        } => {
            let (l, h) = (lit(*low), lit(*high));
            if *inclusive {
                quote!(#value >= #l && #value <= #h)
            } else {
                quote!(#value >= #l && #value < #h)
            }
        }
        RangeKind::OneOf(values) if values.is_empty() => quote!(false),
        RangeKind::OneOf(values) => {
            let tests = values.iter().map(|v| {
                let v = lit(*v);
                quote!(#value == #v)
            });
            quote!(#(#tests)||*)
        }
    }
}

fn get_arm(item: &Item) -> TokenStream {
    let field = &item.name;
    let key = key(&item.name).to_ascii_lowercase();
    if item.integer {
        return quote!(#key => ::core::option::Option::Some(::std::vec![self.#field as f64]),);
    }
    let value = match (item.storage, item.shape) {
        (Storage::Array, _) => quote!(self.#field.to_vec()),
        (Storage::Nested { .. }, _) => quote!(self.#field.iter().flatten().copied().collect()),
        (_, shape) => get_value(field, shape),
    };
    quote!(#key => ::core::option::Option::Some(#value),)
}

fn get_value(field: &Ident, shape: Shape) -> TokenStream {
    match shape {
        Shape::Table { .. } => quote!(self.#field.data().to_vec()),
        Shape::Table2 { .. } => quote!(self.#field.to_flat()),
        Shape::Real { rows: 1, cols: 1 } => quote!(::std::vec![self.#field]),
        Shape::Real { cols: 1, .. } => quote!(self.#field.to_vec()),
        Shape::Real { .. } => quote!(self.#field.iter().flatten().copied().collect()),
    }
}

/// Structurally non-zero entries (row, column, node) of d roots / d vars, by column
/// then row: the order of a compressed-column matrix, so that an instance's own block
/// of the model's df/dx is one run of its local entries.
fn jacobian_block(graph: &mut Graph, roots: &[Id], vars: &[Leaf]) -> Vec<(u32, u32, Id)> {
    let mut entries = Vec::new();
    for (j, &var) in vars.iter().enumerate() {
        for (i, &root) in roots.iter().enumerate() {
            let d = graph.derivative(root, var);
            if graph.value_of(d) != Some(0.0) {
                entries.push((i as u32, j as u32, d));
            }
        }
    }
    entries
}

/// The four continuous blocks `df/dx, df/du, dy/dx, dy/du`, accumulated together by
/// vertex elimination (see [`crate::eliminate`]), each by column then row.
fn jacobian_blocks(
    lowered: &mut Lowered,
    states: &[Leaf],
    inputs: &[Leaf],
) -> [Vec<(u32, u32, Id)>; 4] {
    let nf = lowered.derivatives.len();
    let roots: Vec<Id> = lowered
        .derivatives
        .iter()
        .chain(&lowered.outputs)
        .copied()
        .collect();
    let vars: Vec<Leaf> = states.iter().chain(inputs).copied().collect();
    let entries = crate::eliminate::jacobian(&mut lowered.graph, &roots, &vars);
    let nx = states.len();
    let block = |rows: std::ops::Range<usize>, cols: std::ops::Range<usize>| {
        let mut block: Vec<(u32, u32, Id)> = entries
            .iter()
            .filter(|((i, j), _)| rows.contains(i) && cols.contains(j))
            .map(|(&(i, j), &id)| ((i - rows.start) as u32, (j - cols.start) as u32, id))
            .collect();
        block.sort_by_key(|&(i, j, _)| (j, i));
        block
    };
    let (f, y) = (0..nf, nf..roots.len());
    let (x, u) = (0..nx, nx..vars.len());
    [
        block(f.clone(), x.clone()),
        block(f, u.clone()),
        block(y.clone(), x),
        block(y, u),
    ]
}

fn node_name(id: Id) -> proc_macro2::Ident {
    format_ident!("__ae_n{}", id)
}

/// What the emitted code of a node depends on besides the graph.
#[derive(Clone, Copy)]
struct Emit<'a> {
    /// The runtime crate's path ([`runtime`]), found once per component.
    rt: &'a TokenStream,
    params: &'a [&'a Item],
    /// Number of switch scalars: sample state `i` is `s[ns + i]`.
    ns: usize,
    /// Draws read `__ae_r` (the sample update) rather than take their means.
    drawn: bool,
    /// Two instances at once (`jacobian_pair`): values are `lanes::L2` (truth values
    /// `M2`), reads take lane 0 from `self`, `x[0]`, ... and lane 1 from `other`,
    /// `x[1]`, ... (an `if` whose lanes differ: see [`pair_jacobian`]).
    lanes: bool,
}

/// `requirement`: the first `require` whose condition is false, as its message with
/// the values the condition read.
fn requirement_function(graph: &Graph, emit: &Emit, lowered: &Lowered) -> TokenStream {
    if lowered.requirements.is_empty() {
        return quote!();
    }
    // The values a message shows are read after the lets: computed at the top.
    let roots: Vec<Id> = lowered
        .requirements
        .iter()
        .flat_map(|r| std::iter::once(r.condition).chain(r.reads.iter().map(|&(_, id)| id)))
        .collect();
    let lets = lets(graph, emit, &roots);
    let checks = lowered.requirements.iter().map(|r| {
        let condition = node_name(r.condition);
        let message = &r.message;
        let format = r
            .reads
            .iter()
            .map(|(label, _)| format!("{label} = {{}}"))
            .collect::<Vec<_>>()
            .join(", ");
        let values = r.reads.iter().map(|&(_, id)| node_name(id));
        quote! {
            if !#condition {
                return ::core::option::Option::Some(::std::format!(
                    ::core::concat!(#message, " (", #format, ")"), #(#values),*
                ));
            }
        }
    });
    quote! {
        fn requirement(&self, t: f64, x: &[f64], s: &[f64], u: &[f64]) -> ::core::option::Option<::std::string::String> {
            #lets
            #(#checks)*
            ::core::option::Option::None
        }
    }
}

/// `switch_updates`: every value from the values before the event, then, for each
/// fired switch in flat order, its new value and the resets it carries.
fn switch_updates(graph: &Graph, emit: &Emit, lowered: &Lowered) -> TokenStream {
    let mut roots = lowered.updates.clone();
    for (_, set) in &lowered.resets {
        roots.extend(set.iter().map(|&(_, id)| id));
    }
    let lets = lets(graph, emit, &roots);
    let blocks = lowered.updates.iter().enumerate().map(|(k, &id)| {
        let value = node_name(id);
        let resets = lowered
            .resets
            .iter()
            .filter(|(switch, _)| *switch == k)
            .flat_map(|(_, set)| set.iter())
            .map(|&(i, id)| {
                let value = node_name(id);
                quote!(x_new[#i] = #value;)
            });
        quote!(if fired[#k] { s_new[#k] = #value; #(#resets)* })
    });
    quote!(#lets #(#blocks)*)
}

/// One `let` per live node of the roots, in topological order, except that what only
/// one branch of an `if` needs is computed inside that branch ([`Scopes`]): a branch
/// not taken costs nothing. Lookups in one table at one argument share the search for
/// the segment, emitted before the first in each block.
fn lets(graph: &Graph, emit: &Emit, roots: &[Id]) -> TokenStream {
    let scopes = Scopes::of(graph, roots, false);
    let mut located = std::collections::HashSet::new();
    scope_lets(
        graph,
        emit,
        &scopes,
        Scopes::TOP,
        &mut located,
        &Default::default(),
    )
}

/// The lets of `stores`' values with the stores: [`Storing`] says where.
fn storing_lets(graph: &Graph, emit: &Emit, stores: Stores, storing: Storing) -> TokenStream {
    let roots: Vec<Id> = stores.stores.iter().map(|&(id, _)| id).collect();
    let cuts = stores.cuts;
    if storing == Storing::AtEnd {
        let lets = lets(graph, emit, &roots);
        let stores = stores.stores.into_iter().map(|(_, store)| store);
        return quote!(#(#cuts)* #lets #(#stores)*);
    }
    let mut after: std::collections::HashMap<Id, Vec<TokenStream>> = Default::default();
    for (id, store) in stores.stores {
        after.entry(id).or_default().push(store);
    }
    let scopes = Scopes::of(graph, &roots, true);
    let mut located = std::collections::HashSet::new();
    let lets = scope_lets(graph, emit, &scopes, Scopes::TOP, &mut located, &after);
    quote!(#(#cuts)* #lets)
}

/// Where each node of a cone is computed: at the top of the function, or inside the
/// branch of an `if` (a `Node::Select`) that alone uses it. A node used in several
/// places goes to the innermost block that holds them all; roots, numbers and reads of
/// the arguments stay at the top.
struct Scopes {
    /// The nodes of each block, ascending (so topological).
    members: Vec<Vec<Id>>,
    /// The enclosing block of each block (the top encloses itself).
    parent: Vec<usize>,
    depth: Vec<usize>,
    /// The blocks of a select's two branches, by the select.
    branches: std::collections::HashMap<Id, [usize; 2]>,
}

impl Scopes {
    const TOP: usize = 0;

    /// The blocks of `roots`' cone, the top block's nodes in id order or, with
    /// `depth_first`, depth first from the roots (each root just after its cone).
    fn of(graph: &Graph, roots: &[Id], depth_first: bool) -> Scopes {
        let cone = graph.cone(roots);
        let mut users: std::collections::HashMap<Id, Vec<Id>> = Default::default();
        for &id in &cone {
            for child in graph.children(id) {
                users.entry(child).or_default().push(id);
            }
        }
        let mut scopes = Scopes {
            members: vec![Vec::new()],
            parent: vec![Self::TOP],
            depth: vec![0],
            branches: Default::default(),
        };
        let mut scope_of: std::collections::HashMap<Id, usize> = Default::default();
        // Users before the nodes they use: ids are topological.
        for &id in cone.iter().rev() {
            let pinned = roots.contains(&id)
                || matches!(
                    graph.nodes[id],
                    Node::Const(_) | Node::Leaf(_) | Node::Draw(..)
                );
            let scope = if pinned {
                Self::TOP
            } else {
                let mut uses = users[&id].iter().map(|&user| match graph.nodes[user] {
                    Node::Select(_, a, _) if a == id => scopes.branches[&user][0],
                    Node::Select(_, _, b) if b == id => scopes.branches[&user][1],
                    _ => scope_of[&user],
                });
                let first = uses.next().unwrap_or(Self::TOP);
                uses.fold(first, |a, b| scopes.common(a, b))
            };
            scope_of.insert(id, scope);
            if let Node::Select(..) = graph.nodes[id] {
                let open = |scopes: &mut Scopes| {
                    scopes.members.push(Vec::new());
                    scopes.parent.push(scope);
                    scopes.depth.push(scopes.depth[scope] + 1);
                    scopes.members.len() - 1
                };
                let then = open(&mut scopes);
                let otherwise = open(&mut scopes);
                scopes.branches.insert(id, [then, otherwise]);
            }
        }
        for &id in &cone {
            if !depth_first || scope_of[&id] != Self::TOP {
                scopes.members[scope_of[&id]].push(id);
            }
        }
        if !depth_first {
            return scopes;
        }
        // The `if`s holding another first (where a pair may return `false`), so that
        // a pair declines before it stores anything; then each root after its cone.
        let mut start: Vec<Id> = scopes
            .branches
            .iter()
            .filter(|&(id, _)| scope_of[id] == Self::TOP && scopes.holds_an_if(*id))
            .map(|(&id, _)| id)
            .collect();
        start.sort_unstable();
        start.extend(roots);
        let mut seen = std::collections::HashSet::new();
        for &root in &start {
            let mut stack = vec![(root, false)];
            while let Some((id, expanded)) = stack.pop() {
                if expanded {
                    if scope_of[&id] == Self::TOP {
                        scopes.members[Self::TOP].push(id);
                    }
                    continue;
                }
                if !seen.insert(id) {
                    continue;
                }
                stack.push((id, true));
                for child in graph.children(id).into_iter().rev() {
                    if !seen.contains(&child) {
                        stack.push((child, false));
                    }
                }
            }
        }
        scopes
    }

    /// Whether a branch of `select`'s `if` holds an `if` of its own.
    fn holds_an_if(&self, select: Id) -> bool {
        self.branches[&select].iter().any(|&block| {
            self.members[block]
                .iter()
                .any(|id| self.branches.contains_key(id))
        })
    }

    /// The innermost block enclosing blocks `a` and `b`.
    fn common(&self, mut a: usize, mut b: usize) -> usize {
        while a != b {
            if self.depth[a] >= self.depth[b] {
                a = self.parent[a];
            } else {
                b = self.parent[b];
            }
        }
        a
    }
}

/// Whether block `scope` must search the table for `key` (a parameter and its
/// arguments): no block around it has, and it had not yet. Sibling branches each
/// search their own.
fn first_locate(
    scopes: &Scopes,
    located: &mut std::collections::HashSet<(usize, usize, Id, Id)>,
    scope: usize,
    (param, a1, a2): (usize, Id, Id),
) -> bool {
    let mut around = scope;
    loop {
        if located.contains(&(around, param, a1, a2)) {
            return false;
        }
        if around == Scopes::TOP {
            return located.insert((scope, param, a1, a2));
        }
        around = scopes.parent[around];
    }
}

/// The lets of block `scope`, a select's branches as blocks inside its `if`.
fn scope_lets(
    graph: &Graph,
    emit: &Emit,
    scopes: &Scopes,
    scope: usize,
    located: &mut std::collections::HashSet<(usize, usize, Id, Id)>,
    after: &std::collections::HashMap<Id, Vec<TokenStream>>,
) -> TokenStream {
    let params = emit.params;
    let none = Default::default();
    let mut statements = Vec::new();
    for &id in &scopes.members[scope] {
        let name = node_name(id);
        let value = match (graph.nodes[id], scopes.branches.get(&id)) {
            (Node::Select(c, a, b), Some(&[then, otherwise])) => {
                let (c, a, b) = (node_name(c), node_name(a), node_name(b));
                let before = located.clone();
                let then_lets = scope_lets(graph, emit, scopes, then, located, &none);
                let otherwise_lets = scope_lets(graph, emit, scopes, otherwise, located, &none);
                if emit.lanes {
                    // Lanes that differ: both branches in both lanes, each lane's
                    // value kept, when the branches hold no `if` of their own (so
                    // the code stays linear in the nesting); otherwise one at a time.
                    let differ = if scopes.holds_an_if(id) {
                        quote!(return false)
                    } else {
                        let mut again = before;
                        let then_lets = scope_lets(graph, emit, scopes, then, &mut again, &none);
                        let otherwise_lets =
                            scope_lets(graph, emit, scopes, otherwise, &mut again, &none);
                        let rt = emit.rt;
                        quote!({ #then_lets #otherwise_lets #rt::lanes::L2::select(#c, #a, #b) })
                    };
                    quote! {
                        match #c.uniform() {
                            ::core::option::Option::Some(true) => { #then_lets #a }
                            ::core::option::Option::Some(false) => { #otherwise_lets #b }
                            ::core::option::Option::None => #differ,
                        }
                    }
                } else {
                    quote!(if #c { #then_lets #a } else { #otherwise_lets #b })
                }
            }
            _ => node_code(graph, emit, id),
        };
        // A table search: the table's parameter and the arguments searched for.
        let search = match graph.nodes[id] {
            Node::Lookup { param, arg, .. } | Node::Slope { param, arg, .. } => {
                Some((param, vec![arg]))
            }
            Node::Lookup2 { param, a1, a2, .. } | Node::Slope2 { param, a1, a2, .. } => {
                Some((param, vec![a1, a2]))
            }
            _ => None,
        };
        let segment = match search {
            Some((param, args))
                if first_locate(
                    scopes,
                    located,
                    scope,
                    (param, args[0], args[args.len() - 1]),
                ) =>
            {
                let field = field_path(params[param]);
                let seg = segment_name(param, args[0], args[args.len() - 1]);
                let args: Vec<_> = args.into_iter().map(node_name).collect();
                if emit.lanes {
                    quote!(let #seg = [
                        self.#field.locate(#(#args.lanes()[0]),*),
                        other.#field.locate(#(#args.lanes()[1]),*),
                    ];)
                } else {
                    quote!(let #seg = self.#field.locate(#(#args),*);)
                }
            }
            _ => quote!(),
        };
        let rt = emit.rt;
        statements.push(match (graph.nodes[id].is_bool(), emit.lanes) {
            (true, false) => quote!(#segment let #name: bool = #value;),
            (false, false) => quote!(#segment let #name: f64 = #value;),
            (true, true) => quote!(#segment let #name: #rt::lanes::M2 = #value;),
            (false, true) => quote!(#segment let #name: #rt::lanes::L2 = #value;),
        });
        statements.extend(after.get(&id).into_iter().flatten().cloned());
    }
    quote!(#(#statements)*)
}

fn segment_name(param: usize, a1: Id, a2: Id) -> proc_macro2::Ident {
    format_ident!("__ae_segment_{}_{}_{}", param, a1, a2)
}

/// When generated code stores the values it computes.
#[derive(Clone, Copy, PartialEq)]
enum Storing {
    /// Every store after every let, the lets in id order: what a derivative or its
    /// outputs do (measured faster there).
    AtEnd,
    /// Each value stored right after its let, the lets depth first from the stored
    /// values, so that few are live at once: what Jacobians do, whose many entries
    /// would otherwise wait in spilled registers (B1's pairs: 8 % fewer
    /// instructions and 2-3 % faster; its derivative: 6 % fewer instructions but
    /// 5 % slower, so derivatives store at the end).
    AsComputed,
}

/// The lets for all roots of all targets and `target[offset + k] = node` for each.
fn assignments(
    graph: &Graph,
    emit: &Emit,
    targets: &[(TokenStream, &Vec<Id>, usize)],
    storing: Storing,
) -> TokenStream {
    let all: Vec<Id> = targets
        .iter()
        .flat_map(|(_, ids, _)| ids.iter().copied())
        .collect();
    let cuts = cuts(graph, emit, &all);
    let mut stores = Stores::default();
    for (j, (target, ids, offset)) in targets.iter().enumerate() {
        let out = format_ident!("__ae_out{}", j);
        stores.add(&out, target, ids, *offset, |name| quote!(#name));
    }
    let lets = storing_lets(graph, emit, stores, storing);
    crate::shallow::shallow(quote!(#cuts #lets))
}

/// Stores of node values into slices: each slice cut once to the length stored (one
/// bounds check), then `out[k] = value`, by the node whose value it stores.
#[derive(Default)]
struct Stores {
    cuts: Vec<TokenStream>,
    stores: Vec<(Id, TokenStream)>,
}

impl Stores {
    /// `target[offset + k] = value(node k)` for each of `ids`, through `out`.
    fn add(
        &mut self,
        out: &proc_macro2::Ident,
        target: &TokenStream,
        ids: &[Id],
        offset: usize,
        value: impl Fn(proc_macro2::Ident) -> TokenStream,
    ) {
        if ids.is_empty() {
            return;
        }
        let len = offset + ids.len();
        self.cuts.push(quote!(let #out = &mut #target[..#len];));
        for (k, &id) in ids.iter().enumerate() {
            let (k, value) = (offset + k, value(node_name(id)));
            self.stores.push((id, quote!(#out[#k] = #value;)));
        }
    }
}

/// Every slice cut once to the length the code uses, so that the compiler drops the
/// bounds check of each element read (one check per slice); in lanes, each of the two.
fn cuts(graph: &Graph, emit: &Emit, all: &[Id]) -> TokenStream {
    let mut used = [0usize; 3]; // x, u, s
    for id in graph.cone(all) {
        let (slice, index) = match graph.nodes[id] {
            Node::Leaf(Leaf::State(i)) => (0, i),
            Node::Leaf(Leaf::Input(i)) => (1, i),
            Node::Leaf(Leaf::Switch(i)) => (2, i),
            Node::Leaf(Leaf::Sample(i)) => (2, emit.ns + i),
            _ => continue,
        };
        used[slice] = used[slice].max(index + 1);
    }
    let cuts = [quote!(x), quote!(u), quote!(s)]
        .into_iter()
        .zip(used)
        .filter(|&(_, len)| len > 0)
        .map(|(slice, len)| {
            if emit.lanes {
                quote!(let #slice = [&#slice[0][..#len], &#slice[1][..#len]];)
            } else {
                quote!(let #slice = &#slice[..#len];)
            }
        });
    quote!(#(#cuts)*)
}

/// Below this many arithmetic operations a Jacobian is left to one instance at a
/// time: the pair's gathers, scatters and per-lane library calls cost what its lanes
/// save (measured: B1's airframe, 802 operations, takes 0.88 of the time alone; a
/// 168-operation rigid body with a `solve`, 1.0).
const PAIR_MIN_ARITHMETIC: usize = 400;

/// `jacobian_pair` for a component whose Jacobian is large enough to pay for lanes:
/// the four blocks' entries of two instances, computed in the two lanes of `L2`
/// values and stored to `jac[0]` and `jac[1]`. An `if` the two take differently
/// computes both branches and keeps each lane's own; one with an `if` inside a
/// branch returns `false` instead, having stored nothing (such `if`s are computed
/// before the first store, [`Scopes::of`]).
fn pair_jacobian(graph: &Graph, emit: &Emit, blocks: [&Vec<Id>; 4]) -> TokenStream {
    let rt = emit.rt;
    let names = [quote!(dfdx), quote!(dfdu), quote!(dydx), quote!(dydu)];
    let targets: Vec<(&Vec<Id>, [TokenStream; 2])> = blocks
        .iter()
        .zip(&names)
        .map(|(&ids, block)| (ids, [quote!(jac0.#block), quote!(jac1.#block)]))
        .collect();
    let Some(body) = pair_body(graph, emit, &targets) else {
        return quote!();
    };
    quote! {
        fn jacobian_pair(&self, other: &Self, t: f64, x: [&[f64]; 2], s: [&[f64]; 2], u: [&[f64]; 2], jac: [#rt::JacobianBlocks<'_>; 2]) -> bool {
            let [jac0, jac1] = jac;
            #body
            true
        }
    }
}

/// `state_jacobian_pair`: df/dx of two instances in SIMD lanes (see `pair_jacobian`).
fn pair_state_jacobian(
    graph: &Graph,
    emit: &Emit,
    dfdx: &Vec<Id>,
    prelude: &TokenStream,
) -> TokenStream {
    let targets = [(dfdx, [quote!(dfdx0), quote!(dfdx1)])];
    let Some(body) = pair_body(graph, emit, &targets) else {
        return quote!();
    };
    quote! {
        fn state_jacobian_pair(&self, other: &Self, t: f64, x: [&[f64]; 2], s: [&[f64]; 2], u: [&[f64]; 2], dfdx: [&mut [f64]; 2]) -> bool {
            let [dfdx0, dfdx1] = dfdx;
            #prelude
            #body
            true
        }
    }
}

/// The code computing `blocks` of two instances in the two lanes, each block stored
/// into its two targets; `None` below [`PAIR_MIN_ARITHMETIC`].
fn pair_body(
    graph: &Graph,
    emit: &Emit,
    blocks: &[(&Vec<Id>, [TokenStream; 2])],
) -> Option<TokenStream> {
    let all: Vec<Id> = blocks
        .iter()
        .flat_map(|(ids, _)| ids.iter().copied())
        .collect();
    let arithmetic = graph
        .cone(&all)
        .into_iter()
        .filter(|&id| {
            matches!(
                graph.nodes[id],
                Node::Add(..) | Node::Sub(..) | Node::Mul(..) | Node::Div(..) | Node::Neg(..)
            )
        })
        .count();
    if arithmetic < PAIR_MIN_ARITHMETIC {
        return None;
    }
    let emit = Emit {
        lanes: true,
        ..*emit
    };
    let cuts = cuts(graph, &emit, &all);
    let mut stores = Stores::default();
    for (b, (ids, targets)) in blocks.iter().enumerate() {
        for (lane, target) in targets.iter().enumerate() {
            let out = format_ident!("__ae_out_{}_{}", b, lane);
            stores.add(&out, target, ids, 0, |n| quote!(#n.lanes()[#lane]));
        }
    }
    let lets = storing_lets(graph, &emit, stores, Storing::AsComputed);
    Some(crate::shallow::shallow(quote! {
        #cuts
        #lets
    }))
}

fn node_code(graph: &Graph, emit: &Emit, id: Id) -> TokenStream {
    if emit.lanes {
        if let Some(code) = lane_code(graph, emit, id) {
            return code;
        }
    }
    let n = node_name;
    let params = emit.params;
    match graph.nodes[id] {
        Node::Const(bits) => {
            let v = f64::from_bits(bits);
            if v.is_finite() {
                let lit = Literal::f64_suffixed(v);
                quote!(#lit)
            } else if v.is_nan() {
                quote!(f64::NAN)
            } else if v > 0.0 {
                quote!(f64::INFINITY)
            } else {
                quote!(f64::NEG_INFINITY)
            }
        }
        Node::Leaf(leaf) => match leaf {
            Leaf::Time => quote!(t),
            Leaf::State(i) => quote!(x[#i]),
            Leaf::Input(i) => quote!(u[#i]),
            Leaf::Switch(i) => quote!(s[#i]),
            Leaf::Sample(i) => {
                let i = emit.ns + i;
                quote!(s[#i])
            }
            Leaf::Param { param, element } => param_read(params[param], element, quote!(self)),
            Leaf::Held(k) => quote!(__ae_h[#k]),
        },
        Node::Draw(draw, site) => {
            if emit.drawn {
                quote!(__ae_r[#site])
            } else {
                let mean = Literal::f64_suffixed(draw.mean());
                quote!(#mean)
            }
        }
        Node::Add(a, b) => {
            let (a, b) = (n(a), n(b));
            quote!(#a + #b)
        }
        Node::Sub(a, b) => {
            let (a, b) = (n(a), n(b));
            quote!(#a - #b)
        }
        Node::Mul(a, b) => {
            let (a, b) = (n(a), n(b));
            quote!(#a * #b)
        }
        Node::Div(a, b) => {
            let (a, b) = (n(a), n(b));
            quote!(#a / #b)
        }
        Node::Neg(a) => {
            let a = n(a);
            quote!(-#a)
        }
        Node::Call(f, a) => {
            let a = n(a);
            match f {
                Func::Sin => quote!(#a.sin()),
                Func::Cos => quote!(#a.cos()),
                Func::Tan => quote!(#a.tan()),
                Func::Asin => quote!(#a.asin()),
                Func::Acos => quote!(#a.acos()),
                Func::Atan => quote!(#a.atan()),
                Func::Sqrt => quote!(#a.sqrt()),
                Func::Exp => quote!(#a.exp()),
                Func::Ln => quote!(#a.ln()),
                Func::Abs => quote!(#a.abs()),
                Func::Sign => quote!(if #a >= 0.0 { 1.0 } else { -1.0 }),
            }
        }
        Node::Call2(f, a, b) => {
            let (a, b) = (n(a), n(b));
            match f {
                Func2::Atan2 => quote!(#a.atan2(#b)),
                Func2::Hypot => quote!(#a.hypot(#b)),
                Func2::Powf => quote!(#a.powf(#b)),
                Func2::Min => quote!(#a.min(#b)),
                Func2::Max => quote!(#a.max(#b)),
            }
        }
        Node::Powi(a, k) => {
            let a = n(a);
            quote!(#a.powi(#k))
        }
        Node::Cmp(op, a, b) => {
            let (a, b, operator) = (n(a), n(b), comparison(op).0);
            quote!(#a #operator #b)
        }
        Node::And(a, b) => {
            let (a, b) = (n(a), n(b));
            quote!(#a && #b)
        }
        Node::Or(a, b) => {
            let (a, b) = (n(a), n(b));
            quote!(#a || #b)
        }
        Node::Not(a) => {
            let a = n(a);
            quote!(!#a)
        }
        Node::Select(c, a, b) => {
            let (c, a, b) = (n(c), n(a), n(b));
            quote!(if #c { #a } else { #b })
        }
        Node::Lookup { .. } | Node::Slope { .. } | Node::Lookup2 { .. } | Node::Slope2 { .. } => {
            let (field, segment, method, col) = table_read(params, graph.nodes[id]);
            quote!(self.#field.#method(#segment, #col))
        }
    }
}

/// A table read: the parameter holding the table, the segment its search left, the
/// method reading it and the column.
fn table_read(
    params: &[&Item],
    node: Node,
) -> (TokenStream, proc_macro2::Ident, proc_macro2::Ident, usize) {
    let (param, col, segment, method) = match node {
        Node::Lookup { param, col, arg } => (param, col, segment_name(param, arg, arg), "value_at"),
        Node::Slope { param, col, arg } => (param, col, segment_name(param, arg, arg), "slope_at"),
        Node::Lookup2 { param, col, a1, a2 } => {
            (param, col, segment_name(param, a1, a2), "value_at")
        }
        Node::Slope2 {
            param,
            col,
            a1,
            a2,
            wrt,
        } => {
            let method = if wrt == 1 { "slope1_at" } else { "slope2_at" };
            (param, col, segment_name(param, a1, a2), method)
        }
        _ => unreachable!("table_read of a node that reads no table"),
    };
    (
        field_path(params[param]),
        segment,
        format_ident!("{}", method),
        col,
    )
}

/// A comparison's operator (scalar code) and the `lanes::L2` method doing it lane by
/// lane.
fn comparison(op: Cmp) -> (TokenStream, proc_macro2::Ident) {
    let (operator, method) = match op {
        Cmp::Lt => (quote!(<), "lt"),
        Cmp::Le => (quote!(<=), "le"),
        Cmp::Gt => (quote!(>), "gt"),
        Cmp::Ge => (quote!(>=), "ge"),
        Cmp::Eq => (quote!(==), "eq"),
        Cmp::Ne => (quote!(!=), "ne"),
    };
    (operator, format_ident!("{}", method))
}

/// The field holding parameter `item` under `self`: its name, or in a flattened
/// model the part's field, then the name (`rb.mass`, `en[2].tmx`).
fn field_path(item: &Item) -> TokenStream {
    let field = &item.name;
    match &item.owner {
        Some(owner) => quote!(#owner.#field),
        None => quote!(#field),
    }
}

/// Element `element` (flat) of parameter `item` of `receiver` (`self` or `other`).
fn param_read(item: &Item, element: usize, receiver: TokenStream) -> TokenStream {
    let field = field_path(item);
    if item.integer {
        return quote!(#receiver.#field as f64);
    }
    match item.storage {
        Storage::Array => return quote!(#receiver.#field[#element]),
        Storage::Nested { cols } => {
            let (r, c) = (element / cols, element % cols);
            return quote!(#receiver.#field[#r][#c]);
        }
        Storage::Plain => {}
    }
    match item.shape {
        Shape::Real { rows: 1, cols: 1 } => quote!(#receiver.#field),
        Shape::Real { cols: 1, .. } => quote!(#receiver.#field[#element]),
        Shape::Real { cols, .. } => {
            let (r, c) = (element / cols, element % cols);
            quote!(#receiver.#field[#r][#c])
        }
        Shape::Table { .. } | Shape::Table2 { .. } => quote!(f64::NAN),
    }
}

/// The code of a node in lanes where it differs from the scalar code: reads of the
/// two instances, constants in both lanes, comparisons and `sign` as lane-wise
/// methods, table reads per lane (`None`: the scalar code, whose operators and
/// methods `L2` has too).
fn lane_code(graph: &Graph, emit: &Emit, id: Id) -> Option<TokenStream> {
    let rt = emit.rt;
    let l2 = quote!(#rt::lanes::L2);
    let n = node_name;
    let params = emit.params;
    let splat = |v: TokenStream| quote!(#l2::splat(#v));
    let code = match graph.nodes[id] {
        Node::Const(_) => {
            let scalar = Emit {
                lanes: false,
                ..*emit
            };
            splat(node_code(graph, &scalar, id))
        }
        Node::Leaf(leaf) => match leaf {
            Leaf::Time => splat(quote!(t)),
            Leaf::State(i) => quote!(#l2::new(x[0][#i], x[1][#i])),
            Leaf::Input(i) => quote!(#l2::new(u[0][#i], u[1][#i])),
            Leaf::Switch(i) => quote!(#l2::new(s[0][#i], s[1][#i])),
            Leaf::Sample(i) => {
                let i = emit.ns + i;
                quote!(#l2::new(s[0][#i], s[1][#i]))
            }
            Leaf::Param { param, element } => {
                let (a, b) = (
                    param_read(params[param], element, quote!(self)),
                    param_read(params[param], element, quote!(other)),
                );
                quote!(#l2::new(#a, #b))
            }
            Leaf::Held(k) => quote!(#l2::new(__ae_h0[#k], __ae_h1[#k])),
        },
        Node::Draw(draw, _) => {
            let mean = Literal::f64_suffixed(draw.mean());
            splat(quote!(#mean))
        }
        Node::Call(Func::Sign, a) => {
            let a = n(a);
            quote!(#a.sign())
        }
        Node::Cmp(op, a, b) => {
            let (a, b, method) = (n(a), n(b), comparison(op).1);
            quote!(#a.#method(#b))
        }
        Node::And(a, b) => {
            let (a, b) = (n(a), n(b));
            quote!(#a & #b)
        }
        Node::Or(a, b) => {
            let (a, b) = (n(a), n(b));
            quote!(#a | #b)
        }
        Node::Select(c, a, b) => {
            let (c, a, b) = (n(c), n(a), n(b));
            quote!(#l2::select(#c, #a, #b))
        }
        Node::Lookup { .. } | Node::Slope { .. } | Node::Lookup2 { .. } | Node::Slope2 { .. } => {
            let (field, seg, method, col) = table_read(params, graph.nodes[id]);
            quote!(#l2::new(self.#field.#method(#seg[0], #col), other.#field.#method(#seg[1], #col)))
        }
        _ => return None,
    };
    Some(code)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn what_one_branch_alone_uses_is_computed_in_that_branch() {
        // r = if x0 > 0 { sin(x0) x1 + x0 x1 } else { cos(x1) + x0 x1 }, and q = r * 2:
        // by hand, sin(x0), its product and the sum go into the first branch, cos(x1)
        // and its sum into the second; x0 x1 (both branches), the condition, the
        // select and q stay at the top, and so do the leaves and numbers.
        let mut g = Graph::default();
        let (x0, x1) = (g.leaf(Leaf::State(0)), g.leaf(Leaf::State(1)));
        let (zero, two) = (g.constant(0.0), g.constant(2.0));
        let positive = g.cmp(Cmp::Gt, x0, zero);
        let shared = g.mul(x0, x1);
        let sine = g.call(Func::Sin, x0);
        let product = g.mul(sine, x1);
        let then = g.add(product, shared);
        let cosine = g.call(Func::Cos, x1);
        let otherwise = g.add(cosine, shared);
        let r = g.select(positive, then, otherwise);
        let q = g.mul(r, two);
        let scopes = Scopes::of(&g, &[q], false);
        let [first, second] = scopes.branches[&r];
        assert_eq!(scopes.members[first], vec![sine, product, then]);
        assert_eq!(scopes.members[second], vec![cosine, otherwise]);
        let mut top = vec![x0, x1, zero, two, positive, shared, r, q];
        top.sort();
        assert_eq!(scopes.members[Scopes::TOP], top);
    }

    #[test]
    fn depth_first_computes_each_root_after_its_own_cone_and_nested_ifs_first() {
        // Roots a = x0 x1, b = x0 + x1 and c = if x0 > 0 { if x1 > 0 { x1 } else
        // { x0 } } else { x1 }: by hand, depth first from a, then b, then c would put c
        // last, but c's `if` holds another (where a pair may decline), so it comes
        // first with what it reads; then a and b, each just after what it alone needs.
        let mut g = Graph::default();
        let (x0, x1) = (g.leaf(Leaf::State(0)), g.leaf(Leaf::State(1)));
        let zero = g.constant(0.0);
        let a = g.mul(x0, x1);
        let b = g.add(x0, x1);
        let outer = g.cmp(Cmp::Gt, x0, zero);
        let inner = g.cmp(Cmp::Gt, x1, zero);
        let nested = g.select(inner, x1, x0);
        let c = g.select(outer, nested, x1);
        let scopes = Scopes::of(&g, &[a, b, c], true);
        assert_eq!(
            scopes.members[Scopes::TOP],
            vec![x0, zero, outer, x1, c, a, b]
        );
        let [then, _] = scopes.branches[&c];
        assert_eq!(scopes.members[then], vec![inner, nested]);
    }
}
