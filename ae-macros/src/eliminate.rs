//! Jacobians by vertex elimination (Griewank and Naumann's "cross-country"
//! accumulation). The equations are a graph from the variables to the roots; each
//! edge carries the local partial derivative of a node with respect to a child. An
//! intermediate node is eliminated by joining each of its predecessors to each of its
//! successors with the product of the two edges (summed into any edge already there);
//! when only variables and roots are left, the edges are the Jacobian's entries.
//!
//! Forward mode (one tangent sweep per variable) is one elimination order and reverse
//! mode another; eliminating first the node that creates the fewest new products
//! (Markowitz's rule) does better than both where many variables funnel through a few
//! intermediates, as a rigid body's states do through its air-relative velocity.
//!
//! A branch's edges are guarded by its condition (`if c { 1 } else { 0 }`) and products
//! and sums keep the guard outside, so a partial of the branch not taken is never
//! multiplied by zero: an infinite slope there cannot turn an entry into NaN.

use std::collections::BTreeMap;

use std::collections::HashMap;

use crate::graph::{Graph, Id, Leaf, Node};

/// The non-zero entries of d roots / d vars, keyed by (root, var) index.
pub fn jacobian(graph: &mut Graph, roots: &[Id], vars: &[Leaf]) -> BTreeMap<(usize, usize), Id> {
    let var_of: HashMap<Leaf, usize> = vars.iter().enumerate().map(|(j, &v)| (v, j)).collect();
    let cone = graph.cone(roots);
    // Vertices: every node of the cone that depends on a variable, then one output
    // vertex per root (a root may also be an intermediate of another root).
    let mut vertex: BTreeMap<Id, usize> = BTreeMap::new();
    let mut node_of: Vec<Id> = Vec::new();
    let mut preds: Vec<BTreeMap<usize, Id>> = Vec::new();
    for &id in &cone {
        let edges: Vec<(usize, Id)> = match graph.nodes[id] {
            Node::Leaf(leaf) if var_of.contains_key(&leaf) => Vec::new(),
            _ => local_partials(graph, id)
                .into_iter()
                .filter_map(|(child, label)| vertex.get(&child).map(|&v| (v, label)))
                .collect(),
        };
        let is_var = matches!(graph.nodes[id], Node::Leaf(leaf) if var_of.contains_key(&leaf));
        if !is_var && edges.is_empty() {
            continue;
        }
        let v = node_of.len();
        vertex.insert(id, v);
        node_of.push(id);
        let mut incoming = BTreeMap::new();
        for (p, label) in edges {
            accumulate(graph, &mut incoming, p, label);
        }
        preds.push(incoming);
    }
    let intermediates = node_of.len();
    let one = graph.constant(1.0);
    for &root in roots {
        let mut incoming = BTreeMap::new();
        if let Some(&v) = vertex.get(&root) {
            incoming.insert(v, one);
        }
        preds.push(incoming);
    }
    let mut succs: Vec<BTreeMap<usize, Id>> = vec![BTreeMap::new(); preds.len()];
    for (s, incoming) in preds.iter().enumerate() {
        for (&p, &label) in incoming {
            succs[p].insert(s, label);
        }
    }

    let mut alive: Vec<bool> = (0..intermediates)
        .map(|v| !matches!(graph.nodes[node_of[v]], Node::Leaf(leaf) if var_of.contains_key(&leaf)))
        .collect();
    // Markowitz: the vertex with the fewest predecessor-successor pairs first (ties
    // by position, so that the generated code is the same at every build).
    while let Some(v) = (0..intermediates)
        .filter(|&v| alive[v])
        .min_by_key(|&v| preds[v].len() * succs[v].len())
    {
        alive[v] = false;
        let incoming = std::mem::take(&mut preds[v]);
        let outgoing = std::mem::take(&mut succs[v]);
        for &p in incoming.keys() {
            succs[p].remove(&v);
        }
        for &s in outgoing.keys() {
            preds[s].remove(&v);
        }
        for (&p, &into) in &incoming {
            for (&s, &out) in &outgoing {
                let product = guarded_mul(graph, into, out);
                accumulate(graph, &mut preds[s], p, product);
                match preds[s].get(&p) {
                    Some(&label) => {
                        succs[p].insert(s, label);
                    }
                    None => {
                        succs[p].remove(&s);
                    }
                }
            }
        }
    }

    let mut entries = BTreeMap::new();
    for (i, incoming) in preds[intermediates..].iter().enumerate() {
        for (&p, &label) in incoming {
            if let Node::Leaf(leaf) = graph.nodes[node_of[p]] {
                entries.insert((i, var_of[&leaf]), label);
            }
        }
    }
    entries
}

/// Add `label` to the edge from `p` in `edges`, dropping it if the sum is zero.
fn accumulate(graph: &mut Graph, edges: &mut BTreeMap<usize, Id>, p: usize, label: Id) {
    let sum = match edges.get(&p) {
        Some(&old) => guarded_add(graph, old, label),
        None => label,
    };
    if graph.value_of(sum) == Some(0.0) {
        edges.remove(&p);
    } else {
        edges.insert(p, sum);
    }
}

/// `c ? a : 0` (or `c ? 0 : a`): a label guarded by a branch.
fn guard(graph: &Graph, id: Id) -> Option<(Id, Id, Id)> {
    match graph.nodes[id] {
        Node::Select(c, a, b)
            if graph.value_of(a) == Some(0.0) || graph.value_of(b) == Some(0.0) =>
        {
            Some((c, a, b))
        }
        _ => None,
    }
}

/// `a * b`, with a guard kept outside the product.
fn guarded_mul(graph: &mut Graph, a: Id, b: Id) -> Id {
    if let Some((c, x, y)) = guard(graph, a) {
        let (x, y) = (guarded_mul(graph, x, b), guarded_mul(graph, y, b));
        return graph.select(c, x, y);
    }
    if let Some((c, x, y)) = guard(graph, b) {
        let (x, y) = (guarded_mul(graph, a, x), guarded_mul(graph, a, y));
        return graph.select(c, x, y);
    }
    graph.mul(a, b)
}

/// `a + b`; two labels guarded by the same condition become one guarded sum.
fn guarded_add(graph: &mut Graph, a: Id, b: Id) -> Id {
    if let (Some((c, x, y)), Some((d, u, w))) = (guard(graph, a), guard(graph, b)) {
        if c == d {
            let (x, y) = (guarded_add(graph, x, u), guarded_add(graph, y, w));
            return graph.select(c, x, y);
        }
    }
    graph.add(a, b)
}

/// The real children of `id` with the partial derivative of `id` with respect to each
/// (a child used twice appears twice). Conditions, comparisons, draws and slopes have
/// no partials: they are constant on each side of a switch.
fn local_partials(graph: &mut Graph, id: Id) -> Vec<(Id, Id)> {
    let one = graph.constant(1.0);
    let zero = graph.constant(0.0);
    match graph.nodes[id] {
        Node::Const(_) | Node::Leaf(_) | Node::Draw(..) => Vec::new(),
        Node::Slope { .. } | Node::Slope2 { .. } => Vec::new(),
        Node::Cmp(..) | Node::And(..) | Node::Or(..) | Node::Not(..) => Vec::new(),
        Node::Add(a, b) => vec![(a, one), (b, one)],
        Node::Sub(a, b) => {
            let minus = graph.constant(-1.0);
            vec![(a, one), (b, minus)]
        }
        Node::Mul(a, b) => vec![(a, b), (b, a)],
        Node::Div(a, b) => {
            let reciprocal = graph.div(one, b);
            let ratio = graph.mul(id, reciprocal);
            vec![(a, reciprocal), (b, graph.neg(ratio))]
        }
        Node::Neg(a) => vec![(a, graph.constant(-1.0))],
        Node::Call(f, a) => vec![(a, graph.func_derivative(f, a, id))],
        Node::Call2(f, a, b) => {
            let by_a = graph.func2_derivative(f, a, b, id, one, zero);
            let by_b = graph.func2_derivative(f, a, b, id, zero, one);
            vec![(a, by_a), (b, by_b)]
        }
        Node::Powi(a, n) => {
            let factor = graph.constant(n as f64);
            let lower = graph.powi(a, n - 1);
            vec![(a, graph.mul(factor, lower))]
        }
        Node::Select(c, a, b) => {
            let (on, off) = (graph.select(c, one, zero), graph.select(c, zero, one));
            vec![(a, on), (b, off)]
        }
        Node::Lookup { param, col, arg } => {
            vec![(arg, graph.slope(param, col, arg))]
        }
        Node::Lookup2 { param, col, a1, a2 } => vec![
            (a1, graph.slope2(param, col, a1, a2, 1)),
            (a2, graph.slope2(param, col, a1, a2, 2)),
        ],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::graph::{Cmp, Func, Func2};

    const X: Leaf = Leaf::State(0);
    const Y: Leaf = Leaf::State(1);
    const U: Leaf = Leaf::Input(0);

    fn at(x: f64, y: f64, u: f64) -> impl Fn(Leaf) -> f64 {
        move |l| match l {
            X => x,
            Y => y,
            U => u,
            _ => 0.0,
        }
    }

    #[test]
    fn entries_are_the_forward_derivatives() {
        // Expected: forward mode (`Graph::derivative`, itself checked against calculus
        // in graph.rs) at three points, for roots that share intermediates, use a
        // root as an intermediate and a variable as a root.
        let mut g = Graph::default();
        let (x, y, u) = (g.leaf(X), g.leaf(Y), g.leaf(U));
        let sx = g.call(Func::Sin, x);
        let y3 = g.powi(y, 3);
        let p = g.mul(sx, y3);
        let a = g.call2(Func2::Atan2, y, x);
        let f = g.add(p, a);
        let xy = g.mul(x, y);
        let s = g.add(x, u);
        let q = g.div(xy, s);
        let h = g.call2(Func2::Hypot, f, q);
        let e = g.call(Func::Exp, u);
        let fe = g.mul(f, e);
        let roots = [f, h, fe, y];
        let vars = [X, Y, U];
        let entries = jacobian(&mut g, &roots, &vars);
        for (i, &root) in roots.iter().enumerate() {
            for (j, &var) in vars.iter().enumerate() {
                let forward = g.derivative(root, var);
                for point in [(0.7, -1.3, 0.4), (-2.0, 0.5, 1.5), (1.1, 2.2, -0.3)] {
                    let leaf = at(point.0, point.1, point.2);
                    let want = g.eval(forward, &leaf);
                    let got = entries.get(&(i, j)).map_or(0.0, |&id| g.eval(id, &leaf));
                    assert!(
                        (got - want).abs() <= 1e-13 * want.abs().max(1.0),
                        "d root {i} / d var {j} at {point:?}: {got} against {want}"
                    );
                }
            }
        }
        // structure: y by y only; f does not depend on u
        assert!(entries.contains_key(&(3, 1)) && !entries.contains_key(&(3, 0)));
        assert!(!entries.contains_key(&(0, 2)));
    }

    #[test]
    fn the_branch_not_taken_never_turns_an_entry_into_nan() {
        // r = if x > 0 { sqrt(x) * y } else { 2 y }: at x = -1 the first branch's slope
        // 1/(2 sqrt(x)) is NaN; the entries must be dr/dx = 0 and dr/dy = 2 (by hand).
        let mut g = Graph::default();
        let (x, y) = (g.leaf(X), g.leaf(Y));
        let zero = g.constant(0.0);
        let two = g.constant(2.0);
        let c = g.cmp(Cmp::Gt, x, zero);
        let root = g.call(Func::Sqrt, x);
        let taken = g.mul(root, y);
        let other = g.mul(two, y);
        let r = g.select(c, taken, other);
        let scaled = g.mul(r, r);
        let entries = jacobian(&mut g, &[r, scaled], &[X, Y]);
        let leaf = at(-1.0, 3.0, 0.0);
        assert_eq!(g.eval(entries[&(0, 0)], &leaf), 0.0);
        assert_eq!(g.eval(entries[&(0, 1)], &leaf), 2.0);
        // d(r^2)/dy = 2 r 2 = 24 at y = 3; d(r^2)/dx = 0
        assert_eq!(g.eval(entries[&(1, 0)], &leaf), 0.0);
        assert_eq!(g.eval(entries[&(1, 1)], &leaf), 24.0);
        // and the branch taken at x = 4: dr/dx = y / (2 sqrt x) = 0.75
        let leaf = at(4.0, 3.0, 0.0);
        assert_eq!(g.eval(entries[&(0, 0)], &leaf), 0.75);
    }

    #[test]
    fn a_funnel_costs_fewer_operations_than_forward_mode() {
        // Eight variables funnel through one sum s into six roots sin(k s) e^s: forward
        // mode differentiates all of the roots' work once per variable, elimination
        // once, then scales by ds/dv = 1 (by hand: 6 x 8 entries, each one product).
        let mut g = Graph::default();
        let vars: Vec<Leaf> = (0..8).map(Leaf::State).collect();
        let mut s = g.constant(0.0);
        for &v in &vars {
            let leaf = g.leaf(v);
            let square = g.mul(leaf, leaf);
            s = g.add(s, square);
        }
        let es = g.call(Func::Exp, s);
        let roots: Vec<Id> = (1..=6)
            .map(|k| {
                let factor = g.constant(k as f64);
                let ks = g.mul(factor, s);
                let sine = g.call(Func::Sin, ks);
                g.mul(sine, es)
            })
            .collect();
        let primal = g.cone(&roots).len();
        let entries = jacobian(&mut g, &roots, &vars);
        let eliminated: Vec<Id> = entries.values().copied().collect();
        let mut forward = Vec::new();
        for &root in &roots {
            for &v in &vars {
                forward.push(g.derivative(root, v));
            }
        }
        let (eliminated, forward) = (g.cone(&eliminated).len(), g.cone(&forward).len());
        assert_eq!(entries.len(), 48);
        assert!(
            eliminated - primal < (forward - primal) / 2,
            "elimination {eliminated}, forward {forward}, primal {primal}"
        );
    }
}
