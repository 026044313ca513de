//! Jacobians of two instances at once (`Component::jacobian_pair`, SIMD lanes): each
//! lane must be, bit for bit, the instance's own `Component::jacobian`, which is itself
//! checked against central differences here. The cases: both instances on the same
//! branches; on different sides of a plain `if` (both branches computed, each lane
//! keeps its own); on different sides of an `if` that holds another (declined, and the
//! model does them one at a time), also where the first entries need no `if` at all
//! (a pair stores each entry as soon as it is computed, so such an `if` must be
//! computed before the first store).

use ae::runtime::check::{component_jacobian, jacobian_values};
use ae::runtime::{Component, JacobianBlocks, OdeSystem};
use ae::{component, model};

component! {
    /// Enough operations for a pair Jacobian (a 3x3 inverse), with a nested `if` in
    /// `g` and a plain one in `h`.
    pub struct Bent {
        parameters {
            k: f64 [-] = 0.0,
        }
        states {
            x: [f64; 6] [-] = [0.3, 0.2, 0.5, 0.7, 1.1, 0.4],
        }
        equations {
            let g = if x[0] > k {
                if x[1] > 0.0 { x[1] * x[2] * sin(x[3]) } else { x[3] * cos(x[2]) }
            } else {
                x[4] * x[4]
            };
            let h = if x[5] > k { x[5] * x[0] } else { -x[5] };
            let m = [[2.0 + x[0], x[1], x[2]], [x[3], 3.0 + x[4], x[5]], [g, h, 4.0 + x[0] * x[1]]];
            let v = inv(m) * [x[3] * x[4], sin(x[5]), g * h];
            der(x) = [v[0], v[1], v[2], v[0] * v[1], v[1] * g - x[4], h * v[2] - x[5]];
        }
    }
}

component! {
    /// Bent with the nested `if` in the last derivative alone: the entries of the
    /// first column (df/dx0) are computed, and stored, without it.
    pub struct Late {
        parameters {
            k: f64 [-] = 0.0,
        }
        states {
            x: [f64; 6] [-] = [0.3, 0.2, 0.5, 0.7, 1.1, 0.4],
        }
        equations {
            let g = if x[0] > k {
                if x[1] > 0.0 { x[1] * x[2] * sin(x[3]) } else { x[3] * cos(x[2]) }
            } else {
                x[4] * x[4]
            };
            let m = [[2.0 + x[0], x[1], x[2]], [x[3], 3.0 + x[4], x[5]], [x[2], x[1], 4.0 + x[0] * x[1]]];
            let v = inv(m) * [x[3] * x[4], sin(x[5]), x[1] * x[2]];
            let w = inv(m * m) * [x[4], x[5] * x[0], cos(x[1])];
            der(x) = [v[0], v[1] * w[0], v[2], v[0] * w[1], w[2] - x[4], g * x[5]];
        }
    }
}

model! {
    pub struct Two { bents: Vec<Bent> }
    connect {}
}

/// The df/dx values of `c` alone at `x`.
fn alone<C: Component>(c: &C, x: &[f64]) -> Vec<f64> {
    let [dfdx, ..] = jacobian_values(c, 0.0, x, &[], &[]);
    dfdx
}

/// `jacobian_pair` of `a` at `xa` and `b` at `xb`: whether it computed them, and each.
fn pair<C: Component>(a: &C, b: &C, xa: &[f64], xb: &[f64]) -> (bool, [Vec<f64>; 2]) {
    let n = C::META.dfdx.len();
    let mut lanes = [vec![f64::NAN; n], vec![f64::NAN; n]];
    let [la, lb] = &mut lanes;
    let blocks = |dfdx| JacobianBlocks {
        dfdx,
        dfdu: &mut [],
        dydx: &mut [],
        dydu: &mut [],
    };
    let done = a.jacobian_pair(
        b,
        0.0,
        [xa, xb],
        [&[], &[]],
        [&[], &[]],
        [blocks(la), blocks(lb)],
    );
    (done, lanes)
}

fn same_bits(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(p, q)| p.to_bits() == q.to_bits())
}

#[test]
fn pairs_are_each_instance_alone_bit_for_bit() {
    const { assert!(Bent::META.pairs, "Bent has a pair Jacobian") };
    let a = Bent { k: 0.1 };
    let b = Bent { k: 0.25 };
    let base = [0.3, 0.2, 0.5, 0.7, 1.1, 0.4];
    // (second instance's state, whether the pair computes it)
    let cases = [
        // the same branches: x0 > k, x1 > 0, x5 > k in both
        ([0.35, 0.3, 0.45, 0.6, 1.0, 0.5], true),
        // h's plain `if` differs (x5 = 0.2 < k = 0.25): both branches, lanes kept apart
        ([0.35, 0.3, 0.45, 0.6, 1.0, 0.2], true),
        // g's outer `if` differs (x0 = 0.2 < k = 0.25) and holds another: declined
        ([0.2, 0.3, 0.45, 0.6, 1.0, 0.5], false),
    ];
    for (xb, computes) in cases {
        // Expected: each instance's own Jacobian, itself within 1e-6 of central
        // differences.
        for (bent, x) in [(&a, &base[..]), (&b, &xb[..])] {
            let check = component_jacobian(bent, 0.0, x, &[], &[]);
            assert!(check.max_error < 1e-6, "{xb:?}: {}", check.worst);
        }
        let (done, [la, lb]) = pair(&a, &b, &base, &xb);
        assert_eq!(done, computes, "{xb:?}");
        if done {
            assert!(same_bits(&la, &alone(&a, &base)), "lane 0 at {xb:?}");
            assert!(same_bits(&lb, &alone(&b, &xb)), "lane 1 at {xb:?}");
        } else {
            assert!(la.iter().chain(&lb).all(|v| v.is_nan()), "nothing written");
        }
        // Through a model of the two: the same bits, paired or declined.
        let mut two = Two {
            bents: vec![a.clone(), b.clone()],
        }
        .build()
        .unwrap();
        let x: Vec<f64> = base.iter().chain(&xb).copied().collect();
        let pattern = two.jacobian_pattern().unwrap();
        let mut values = vec![f64::NAN; pattern.row_idx.len()];
        two.jacobian_values(0.0, &x, &mut values);
        let n = Bent::META.dfdx.len();
        assert!(
            same_bits(&values[..n], &alone(&a, &base)),
            "model, first, {xb:?}"
        );
        assert!(
            same_bits(&values[n..], &alone(&b, &xb)),
            "model, second, {xb:?}"
        );
    }
}

#[test]
fn a_pair_declines_before_it_stores_anything() {
    const { assert!(Late::META.pairs, "Late has a pair Jacobian") };
    let (a, b) = (Late { k: 0.1 }, Late { k: 0.25 });
    let base = [0.3, 0.2, 0.5, 0.7, 1.1, 0.4];
    // g's outer `if` differs (x0 = 0.2 < k = 0.25) and holds another: declined,
    // with every entry as it was (NaN), though df/dx0 needs no `if`.
    let xb = [0.2, 0.3, 0.45, 0.6, 1.0, 0.5];
    let (done, [la, lb]) = pair(&a, &b, &base, &xb);
    assert!(!done);
    assert!(la.iter().chain(&lb).all(|v| v.is_nan()), "nothing written");
    // The same branches: computed, each lane its own instance's (itself within 1e-6
    // of central differences).
    let xb = [0.35, 0.3, 0.45, 0.6, 1.0, 0.5];
    for (late, x) in [(&a, &base[..]), (&b, &xb[..])] {
        let check = component_jacobian(late, 0.0, x, &[], &[]);
        assert!(check.max_error < 1e-6, "{}", check.worst);
    }
    let (done, [la, lb]) = pair(&a, &b, &base, &xb);
    assert!(done);
    assert!(same_bits(&la, &alone(&a, &base)) && same_bits(&lb, &alone(&b, &xb)));
}
