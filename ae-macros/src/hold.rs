//! What a flattened model computes from its parameters and free inputs alone, held
//! between calls. A model built of library components computes much that no state
//! changes: an engine's direction cosines from its mounting angles, the Earth's
//! frame from the initial latitude, an inertia's inverse. In a flattened model those
//! values are the graph's nodes that depend on parameters, inputs and numbers only;
//! the ones a state-dependent node reads (the frontier) are computed once by the
//! generated `hold` and kept in the model's `Held` field. The derivatives, outputs
//! and df/dx read them as leaves (`Leaf::Held`), while the inputs they came from
//! still hold the same values (the runtime's `Held::get`); otherwise they compute
//! them afresh, so a missed `hold` costs time and never a wrong value.
//!
//! df/dx may read them because their derivatives with respect to the states are
//! zero. The full `jacobian` (d/du too, for linear analysis) does not: it keeps the
//! whole graph.

use crate::graph::{Graph, Id, Leaf, Node};

/// The graph the hot functions are emitted from, with the held values as leaves.
pub struct Hoist {
    /// A copy of the graph in which held node `k` is `Leaf::Held(k)`.
    pub graph: Graph,
    /// The held nodes, in the original graph: `hold` computes them from there.
    pub held: Vec<Id>,
    /// The inputs the held nodes read, ascending.
    pub inputs: Vec<usize>,
}

/// The values of `roots`' cone that depend on parameters, inputs and numbers alone
/// and that a node depending on more (or a root) reads; `None` when there are none.
/// Truth values are not held (they are cheap and `Held` holds numbers); what they
/// read is.
pub fn hoist(graph: &Graph, roots: &[Id]) -> Option<Hoist> {
    let cone = graph.cone(roots);
    // Ids are topological, so children are classified before their users.
    let mut invariant = vec![false; graph.nodes.len()];
    for &id in &cone {
        invariant[id] = match graph.nodes[id] {
            Node::Const(_) | Node::Leaf(Leaf::Param { .. } | Leaf::Input(_)) => true,
            Node::Leaf(_) | Node::Draw(..) => false,
            _ => graph.children(id).iter().all(|&c| invariant[c]),
        };
    }
    let holdable = |id: Id| {
        invariant[id]
            && !graph.nodes[id].is_bool()
            && !matches!(graph.nodes[id], Node::Const(_) | Node::Leaf(_))
    };
    let mut read_by_others = vec![false; graph.nodes.len()];
    for &id in &cone {
        if !holdable(id) {
            for child in graph.children(id) {
                read_by_others[child] = true;
            }
        }
    }
    for &root in roots {
        read_by_others[root] = true;
    }
    let held: Vec<Id> = cone
        .iter()
        .copied()
        .filter(|&id| holdable(id) && read_by_others[id])
        .collect();
    if held.is_empty() {
        return None;
    }
    let mut inputs: Vec<usize> = graph
        .cone(&held)
        .into_iter()
        .filter_map(|id| match graph.nodes[id] {
            Node::Leaf(Leaf::Input(i)) => Some(i),
            _ => None,
        })
        .collect();
    inputs.sort_unstable();
    let mut hoisted = graph.clone();
    for (k, &id) in held.iter().enumerate() {
        hoisted.nodes[id] = Node::Leaf(Leaf::Held(k));
    }
    Some(Hoist {
        graph: hoisted,
        held,
        inputs,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::graph::Func;

    #[test]
    fn what_no_state_changes_is_held_at_its_frontier() {
        // f = x0 * sin(p) + cos(u0) * p: sin(p) and cos(u0) * p are held (read by
        // nodes that depend on x0), p alone is a leaf and is not; the input read is
        // u0.
        let mut g = Graph::default();
        let x0 = g.leaf(Leaf::State(0));
        let p = g.leaf(Leaf::Param {
            param: 0,
            element: 0,
        });
        let u0 = g.leaf(Leaf::Input(0));
        let sp = g.call(Func::Sin, p);
        let cu = g.call(Func::Cos, u0);
        let cup = g.mul(cu, p);
        let xs = g.mul(x0, sp);
        let f = g.add(xs, cup);
        let hoist = hoist(&g, &[f]).expect("two held values");
        assert_eq!(hoist.held, vec![sp, cup]);
        assert_eq!(hoist.inputs, vec![0]);
        assert_eq!(hoist.graph.nodes[sp], Node::Leaf(Leaf::Held(0)));
        assert_eq!(hoist.graph.nodes[cup], Node::Leaf(Leaf::Held(1)));
        // The held graph's cone of f no longer reaches u0 or cos(u0).
        let cone = hoist.graph.cone(&[f]);
        assert!(!cone.contains(&u0) && !cone.contains(&cu));
    }

    #[test]
    fn a_function_of_the_states_alone_holds_nothing() {
        let mut g = Graph::default();
        let x0 = g.leaf(Leaf::State(0));
        let f = g.call(Func::Sin, x0);
        assert!(hoist(&g, &[f]).is_none());
    }
}
