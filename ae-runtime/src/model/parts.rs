//! What a model is made of: parts (components and submodels), their instances and
//! routes, the links between them, and the compile-time checks of `model!`.

use crate::component::{
    Component, ComponentMeta, JacobianBlocks, ParameterError, SampleJacobianBlocks,
};
use crate::random::Stream;

/// One component instance of a model, as the model found it: its path from the top
/// (`lon.ll`, `fleet[17].gu`), its type's metadata, and the route to it.
#[derive(Debug, Clone)]
pub struct Instance {
    pub name: String,
    pub meta: &'static ComponentMeta,
    pub route: Vec<Step>,
}

/// One step of a route from a model down to one of its component instances: which
/// field of the model struct (in declaration order), and which element of it when the
/// field is an array (`[T; N]` or `Vec<T>`; 0 otherwise).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Step {
    pub field: u32,
    pub element: u32,
}

/// A connection between two endpoints, each a path from the top of the model: an
/// instance (`lo`, `fleet[3].gu`) connects all its same-named ports, as EASY5 connects
/// them; an instance's port (`gu.wm`), or one element of a vector port (`ap.uvw[2]`,
/// 0-based), connects that port or element only.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Link {
    pub from: String,
    pub to: String,
}

/// Something that can be a field of a model: a component (every [`Component`] is a
/// part) or a model declared with `model!`, which may itself hold
/// submodels and arrays of parts. The model calls a part's instances by their
/// [`Step`] routes, so that dispatch costs one `match` per level of nesting, whatever
/// the number of instances.
pub trait Part: Clone {
    /// The metadata of a part that is one component (`None` for a model), for the
    /// compile-time checks of `model!`.
    const META: Option<&'static ComponentMeta> = None;
    /// Appends the component instances of this part, named under `path`, with their
    /// routes (`route` is the route to this part).
    fn instances(&self, path: &str, route: &mut Vec<Step>, out: &mut Vec<Instance>);
    /// Appends the connections declared in this part and its submodels, with their
    /// endpoints named under `path`.
    fn links(&self, path: &str, out: &mut Vec<Link>);
    /// Appends the ports this part and its submodels expose under names of their own,
    /// as `(alias, target)` paths under `path` (`lon.q` for `lon.ll.q`).
    fn exposed(&self, path: &str, out: &mut Vec<(String, String)>) {
        let _ = (path, out);
    }
    fn outputs(&self, route: &[Step], t: f64, x: &[f64], s: &[f64], u: &[f64], y: &mut [f64]);
    fn derivatives(&self, route: &[Step], t: f64, x: &[f64], s: &[f64], u: &[f64], dx: &mut [f64]);
    #[allow(clippy::too_many_arguments)]
    fn outputs_and_derivatives(
        &self,
        route: &[Step],
        t: f64,
        x: &[f64],
        s: &[f64],
        u: &[f64],
        y: &mut [f64],
        dx: &mut [f64],
    );
    #[allow(clippy::too_many_arguments)]
    fn jacobian(
        &self,
        route: &[Step],
        t: f64,
        x: &[f64],
        s: &[f64],
        u: &[f64],
        jac: JacobianBlocks<'_>,
    );
    /// [`Component::jacobian_pair`] of the instances at `routes[0]` under `self` and
    /// at `routes[1]` under `other`: `false`, having written nothing, unless the two
    /// routes pass through the same fields (so reach one component type) and the
    /// component computed both.
    #[allow(clippy::too_many_arguments)]
    fn jacobian_pair(
        &self,
        other: &Self,
        routes: [&[Step]; 2],
        t: f64,
        x: [&[f64]; 2],
        s: [&[f64]; 2],
        u: [&[f64]; 2],
        jac: [JacobianBlocks<'_>; 2],
    ) -> bool;
    /// [`Component::state_jacobian`] of the instance at `route`.
    #[allow(clippy::too_many_arguments)]
    fn state_jacobian(
        &self,
        route: &[Step],
        t: f64,
        x: &[f64],
        s: &[f64],
        u: &[f64],
        dfdx: &mut [f64],
    ) -> bool;
    /// [`Component::state_jacobian_pair`] of the instances at `routes`, as
    /// [`Part::jacobian_pair`].
    #[allow(clippy::too_many_arguments)]
    fn state_jacobian_pair(
        &self,
        other: &Self,
        routes: [&[Step]; 2],
        t: f64,
        x: [&[f64]; 2],
        s: [&[f64]; 2],
        u: [&[f64]; 2],
        dfdx: [&mut [f64]; 2],
    ) -> bool;
    #[allow(clippy::too_many_arguments)]
    fn zero_crossings(
        &self,
        route: &[Step],
        t: f64,
        x: &[f64],
        s: &[f64],
        u: &[f64],
        z: &mut [f64],
    );
    #[allow(clippy::too_many_arguments)]
    fn switch_updates(
        &self,
        route: &[Step],
        fired: &[bool],
        t: f64,
        x: &[f64],
        s: &[f64],
        u: &[f64],
        s_new: &mut [f64],
        x_new: &mut [f64],
    );
    fn initial_values(&self, route: &[Step], x: &mut [f64], s: &mut [f64]);
    fn sample_clock(&self, route: &[Step], t: f64, x: &[f64], s: &[f64], u: &[f64]) -> [f64; 2];
    fn requirement(
        &self,
        route: &[Step],
        t: f64,
        x: &[f64],
        s: &[f64],
        u: &[f64],
    ) -> Option<String>;
    #[allow(clippy::too_many_arguments)]
    fn sample_update(
        &self,
        route: &[Step],
        t: f64,
        x: &[f64],
        s: &[f64],
        u: &[f64],
        rng: &mut Stream,
        s_new: &mut [f64],
    );
    #[allow(clippy::too_many_arguments)]
    fn sample_jacobian(
        &self,
        route: &[Step],
        t: f64,
        x: &[f64],
        s: &[f64],
        u: &[f64],
        jac: SampleJacobianBlocks<'_>,
    );
    fn set_parameter(
        &mut self,
        route: &[Step],
        name: &str,
        values: &[f64],
    ) -> Result<(), ParameterError>;
    fn parameter(&self, route: &[Step], name: &str) -> Option<Vec<f64>>;
    /// [`Component::hold`] of the instance at `route`, `u` its inputs.
    fn hold(&mut self, route: &[Step], u: &[f64]) {
        let _ = (route, u);
    }
}

/// A component is a part with one instance, itself (its route is empty).
impl<C: Component> Part for C {
    const META: Option<&'static ComponentMeta> = Some(&C::META);
    fn instances(&self, path: &str, route: &mut Vec<Step>, out: &mut Vec<Instance>) {
        out.push(Instance {
            name: path.to_string(),
            meta: &C::META,
            route: route.clone(),
        });
    }
    fn links(&self, _path: &str, _out: &mut Vec<Link>) {}
    #[inline]
    fn outputs(&self, _: &[Step], t: f64, x: &[f64], s: &[f64], u: &[f64], y: &mut [f64]) {
        Component::outputs(self, t, x, s, u, y)
    }
    #[inline]
    fn derivatives(&self, _: &[Step], t: f64, x: &[f64], s: &[f64], u: &[f64], dx: &mut [f64]) {
        Component::derivatives(self, t, x, s, u, dx)
    }
    #[inline]
    fn outputs_and_derivatives(
        &self,
        _: &[Step],
        t: f64,
        x: &[f64],
        s: &[f64],
        u: &[f64],
        y: &mut [f64],
        dx: &mut [f64],
    ) {
        Component::outputs_and_derivatives(self, t, x, s, u, y, dx)
    }
    #[inline]
    fn jacobian(
        &self,
        _: &[Step],
        t: f64,
        x: &[f64],
        s: &[f64],
        u: &[f64],
        jac: JacobianBlocks<'_>,
    ) {
        Component::jacobian(self, t, x, s, u, jac)
    }
    #[inline]
    fn jacobian_pair(
        &self,
        other: &Self,
        _: [&[Step]; 2],
        t: f64,
        x: [&[f64]; 2],
        s: [&[f64]; 2],
        u: [&[f64]; 2],
        jac: [JacobianBlocks<'_>; 2],
    ) -> bool {
        Component::jacobian_pair(self, other, t, x, s, u, jac)
    }
    #[inline]
    fn state_jacobian(
        &self,
        _: &[Step],
        t: f64,
        x: &[f64],
        s: &[f64],
        u: &[f64],
        dfdx: &mut [f64],
    ) -> bool {
        Component::state_jacobian(self, t, x, s, u, dfdx)
    }
    #[inline]
    fn state_jacobian_pair(
        &self,
        other: &Self,
        _: [&[Step]; 2],
        t: f64,
        x: [&[f64]; 2],
        s: [&[f64]; 2],
        u: [&[f64]; 2],
        dfdx: [&mut [f64]; 2],
    ) -> bool {
        Component::state_jacobian_pair(self, other, t, x, s, u, dfdx)
    }
    fn zero_crossings(&self, _: &[Step], t: f64, x: &[f64], s: &[f64], u: &[f64], z: &mut [f64]) {
        Component::zero_crossings(self, t, x, s, u, z)
    }
    fn switch_updates(
        &self,
        _: &[Step],
        fired: &[bool],
        t: f64,
        x: &[f64],
        s: &[f64],
        u: &[f64],
        s_new: &mut [f64],
        x_new: &mut [f64],
    ) {
        Component::switch_updates(self, fired, t, x, s, u, s_new, x_new)
    }
    fn initial_values(&self, _: &[Step], x: &mut [f64], s: &mut [f64]) {
        Component::initial_values(self, x, s)
    }
    fn sample_clock(&self, _: &[Step], t: f64, x: &[f64], s: &[f64], u: &[f64]) -> [f64; 2] {
        Component::sample_clock(self, t, x, s, u)
    }
    fn requirement(&self, _: &[Step], t: f64, x: &[f64], s: &[f64], u: &[f64]) -> Option<String> {
        Component::requirement(self, t, x, s, u)
    }
    fn sample_update(
        &self,
        _: &[Step],
        t: f64,
        x: &[f64],
        s: &[f64],
        u: &[f64],
        rng: &mut Stream,
        s_new: &mut [f64],
    ) {
        Component::sample_update(self, t, x, s, u, rng, s_new)
    }
    fn sample_jacobian(
        &self,
        _: &[Step],
        t: f64,
        x: &[f64],
        s: &[f64],
        u: &[f64],
        jac: SampleJacobianBlocks<'_>,
    ) {
        Component::sample_jacobian(self, t, x, s, u, jac)
    }
    fn set_parameter(
        &mut self,
        _: &[Step],
        name: &str,
        values: &[f64],
    ) -> Result<(), ParameterError> {
        Component::set_parameter(self, name, values)
    }
    fn parameter(&self, _: &[Step], name: &str) -> Option<Vec<f64>> {
        Component::parameter(self, name)
    }
    fn hold(&mut self, _: &[Step], u: &[f64]) {
        Component::hold(self, u)
    }
}

/// Const functions behind the compile-time checks of `model!`.
pub mod checks {
    use crate::component::{ComponentMeta, Port};

    const fn same(a: &str, b: &str) -> bool {
        let (a, b) = (a.as_bytes(), b.as_bytes());
        if a.len() != b.len() {
            return false;
        }
        let mut i = 0;
        while i < a.len() {
            if !a[i].eq_ignore_ascii_case(&b[i]) {
                return false;
            }
            i += 1;
        }
        true
    }

    const fn find(ports: &'static [Port], name: &str) -> Option<&'static Port> {
        let mut i = 0;
        while i < ports.len() {
            if same(ports[i].name, name) {
                return Some(&ports[i]);
            }
            i += 1;
        }
        None
    }

    const fn ports(meta: &'static ComponentMeta, kind: &str) -> &'static [Port] {
        if same(kind, "output") {
            meta.outputs
        } else {
            meta.inputs
        }
    }

    /// The part is a submodel (checked at build), or its `kind` port `name` exists.
    pub const fn has_port(meta: Option<&'static ComponentMeta>, kind: &str, name: &str) -> bool {
        match meta {
            Some(meta) => find(ports(meta, kind), name).is_some(),
            None => true,
        }
    }

    /// The number of values of a component's port, if known at compile time.
    pub const fn port_len(
        meta: Option<&'static ComponentMeta>,
        kind: &str,
        name: &str,
    ) -> Option<usize> {
        match meta {
            Some(meta) => match find(ports(meta, kind), name) {
                Some(port) => Some(port.len()),
                None => None,
            },
            None => None,
        }
    }
}

/// `path.name`, or `name` at the top.
pub fn join_path(path: &str, name: &str) -> String {
    if path.is_empty() {
        return name.to_string();
    }
    // By hand, not `format!`: a fleet's build joins a path per instance and link.
    let mut joined = String::with_capacity(path.len() + 1 + name.len());
    joined.push_str(path);
    joined.push('.');
    joined.push_str(name);
    joined
}
