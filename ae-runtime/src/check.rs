//! Checks of generated Jacobians against central finite differences, shared by every
//! component's tests and the model tests.

use crate::component::{Component, JacobianBlocks, SampleJacobianBlocks};
use crate::ode::OdeSystem;
use crate::random::Stream;

/// The worst disagreement found, relative to `max(1, |analytic|)`.
#[derive(Debug, Clone, PartialEq)]
pub struct JacobianCheck {
    pub max_error: f64,
    /// Which entry: block and (row, column).
    pub worst: String,
    /// Structurally non-zero entries compared.
    pub entries: usize,
}

/// Central difference step for a value of magnitude |v|.
fn step(v: f64) -> f64 {
    1e-6 * v.abs().max(1.0)
}

/// Central difference of `f` with respect to element `j` of `v`.
fn central_difference(v: &[f64], j: usize, mut f: impl FnMut(&[f64]) -> Vec<f64>) -> Vec<f64> {
    let h = step(v[j]);
    let (mut plus, mut minus) = (v.to_vec(), v.to_vec());
    plus[j] += h;
    minus[j] -= h;
    let (up, down) = (f(&plus), f(&minus));
    up.iter()
        .zip(&down)
        .map(|(a, b)| (a - b) / (2.0 * h))
        .collect()
}

fn dense(pattern: &[(u32, u32)], values: &[f64], rows: usize, cols: usize) -> Vec<f64> {
    let mut m = vec![0.0; rows * cols];
    for (&(i, j), &v) in pattern.iter().zip(values) {
        m[i as usize * cols + j as usize] = v;
    }
    m
}

/// The values of the four generated Jacobian blocks at `(t, x, s, u)`, in the order
/// of the META patterns (NaN where the generated code wrote nothing).
pub fn jacobian_values<C: Component>(
    c: &C,
    t: f64,
    x: &[f64],
    s: &[f64],
    u: &[f64],
) -> [Vec<f64>; 4] {
    let m = C::META;
    let mut values = [
        vec![f64::NAN; m.dfdx.len()],
        vec![f64::NAN; m.dfdu.len()],
        vec![f64::NAN; m.dydx.len()],
        vec![f64::NAN; m.dydu.len()],
    ];
    let [dfdx, dfdu, dydx, dydu] = &mut values;
    c.jacobian(
        t,
        x,
        s,
        u,
        JacobianBlocks {
            dfdx,
            dfdu,
            dydx,
            dydu,
        },
    );
    values
}

/// For a type with a pair Jacobian: where `jacobian_pair` of `c` at `(t, x, s, u)` and
/// at a second state (every state moved by 1e-3 of itself plus 1e-3) differs in a
/// bit from `jacobian` at each (`values` at the first), `None` when it agrees or
/// declined the pair (the two took different branches).
fn pair_mismatch<C: Component>(
    c: &C,
    t: f64,
    x: &[f64],
    s: &[f64],
    u: &[f64],
    values: &[Vec<f64>; 4],
) -> Option<String> {
    let m = C::META;
    if !m.pairs {
        return None;
    }
    let x2: Vec<f64> = x.iter().map(|v| v * 1.001 + 1e-3).collect();
    let single = [values.clone(), jacobian_values(c, t, &x2, s, u)];
    let mut lanes = [0, 1].map(|_| values.clone().map(|block| vec![f64::NAN; block.len()]));
    let [lane0, lane1] = &mut lanes;
    fn blocks(lane: &mut [Vec<f64>; 4]) -> JacobianBlocks<'_> {
        let [dfdx, dfdu, dydx, dydu] = lane;
        JacobianBlocks {
            dfdx,
            dfdu,
            dydx,
            dydu,
        }
    }
    if !c.jacobian_pair(
        c,
        t,
        [x, &x2],
        [s, s],
        [u, u],
        [blocks(lane0), blocks(lane1)],
    ) {
        return None;
    }
    let names = ["df/dx", "df/du", "dy/dx", "dy/du"];
    (0..2).find_map(|lane| {
        (0..4).find_map(|b| {
            let k = (0..single[lane][b].len())
                .find(|&k| lanes[lane][b][k].to_bits() != single[lane][b][k].to_bits())?;
            Some(format!(
                "jacobian_pair lane {lane} differs from jacobian in {} entry {k}: {} vs {}",
                names[b], lanes[lane][b][k], single[lane][b][k]
            ))
        })
    })
}

/// Compare all four Jacobian blocks of `c` at `(t, x, s, u)` with central differences
/// of its derivatives and outputs, over every entry (so a missing pattern entry is
/// caught as well as a wrong value). Also checked, bit for bit: the fused
/// `outputs_and_derivatives` against the two, and for a type with a pair Jacobian
/// ([`ComponentMeta::pairs`](crate::ComponentMeta)) `jacobian_pair` against
/// `jacobian` at `x` and at a second state; a difference is reported as an infinite
/// error.
pub fn component_jacobian<C: Component>(
    c: &C,
    t: f64,
    x: &[f64],
    s: &[f64],
    u: &[f64],
) -> JacobianCheck {
    let m = C::META;
    let (nx, nu, ny) = (m.nx(), m.nu(), m.ny());
    let values = jacobian_values(c, t, x, s, u);
    let analytic = [
        dense(m.dfdx, &values[0], nx, nx),
        dense(m.dfdu, &values[1], nx, nu),
        dense(m.dydx, &values[2], ny, nx),
        dense(m.dydu, &values[3], ny, nu),
    ];
    // Derivatives then outputs, in one vector.
    let eval = |x: &[f64], u: &[f64]| {
        let mut fy = vec![0.0; nx + ny];
        let (f, y) = fy.split_at_mut(nx);
        c.derivatives(t, x, s, u, f);
        c.outputs(t, x, s, u, y);
        fy
    };
    let mut check = JacobianCheck {
        max_error: 0.0,
        worst: String::new(),
        entries: 0,
    };
    // The fused evaluation the model uses must equal the separate ones, bit for bit.
    let separate = eval(x, u);
    let mut fused = vec![0.0; nx + ny];
    let (f, y) = fused.split_at_mut(nx);
    c.outputs_and_derivatives(t, x, s, u, y, f);
    if let Some(k) = (0..nx + ny).find(|&k| fused[k].to_bits() != separate[k].to_bits()) {
        check.max_error = f64::INFINITY;
        check.worst = format!(
            "outputs_and_derivatives differs at {k}: {} vs {}",
            fused[k], separate[k]
        );
        return check;
    }
    if let Some(mismatch) = pair_mismatch(c, t, x, s, u, &values) {
        check.max_error = f64::INFINITY;
        check.worst = mismatch;
        return check;
    }
    let mut compare =
        |block: usize, name: &str, rows: usize, cols: usize, column: usize, fd: &[f64]| {
            for i in 0..rows {
                let a = analytic[block][i * cols + column];
                let error = (a - fd[i]).abs() / a.abs().max(1.0);
                if a != 0.0 {
                    check.entries += 1;
                }
                if error.is_nan() || error > check.max_error {
                    check.max_error = error;
                    check.worst = format!(
                        "{name}({i},{column}): analytic {a:e}, finite difference {:e}",
                        fd[i]
                    );
                }
            }
        };
    for j in 0..nx {
        let d = central_difference(x, j, |x| eval(x, u));
        compare(0, "df/dx", nx, nx, j, &d[..nx]);
        compare(2, "dy/dx", ny, nx, j, &d[nx..]);
    }
    for j in 0..nu {
        let d = central_difference(u, j, |u| eval(x, u));
        compare(1, "df/du", nx, nu, j, &d[..nx]);
        compare(3, "dy/du", ny, nu, j, &d[nx..]);
    }
    check
}

/// Compare the five sample Jacobian blocks of `c` at `(t, x, s, u)` with central
/// differences: `df/dd` and `dy/dd` of the derivatives and outputs with respect to the
/// sample states, `dg/dx`, `dg/dd`, `dg/du` of the sample update with respect to the
/// states, sample states and inputs, every entry of each dense block. The update is
/// differenced with the same random stream at every point, so that its draws are
/// constants, as the Jacobian takes them (at their means: compare a component whose
/// update adds draws, not one that multiplies by them, or expect the difference).
pub fn sample_jacobian<C: Component>(
    c: &C,
    t: f64,
    x: &[f64],
    s: &[f64],
    u: &[f64],
) -> JacobianCheck {
    let m = C::META;
    let (nx, nu, ny, ns, nd) = (m.nx(), m.nu(), m.ny(), m.ns(), m.nd());
    let patterns = [m.dfdd, m.dydd, m.dgdx, m.dgdd, m.dgdu];
    let mut values = patterns.map(|p| vec![f64::NAN; p.len()]);
    {
        let [dfdd, dydd, dgdx, dgdd, dgdu] = &mut values;
        c.sample_jacobian(
            t,
            x,
            s,
            u,
            SampleJacobianBlocks {
                dfdd,
                dydd,
                dgdx,
                dgdd,
                dgdu,
            },
        );
    }
    let shapes = [
        ("df/dd", nx, nd),
        ("dy/dd", ny, nd),
        ("dg/dx", nd, nx),
        ("dg/dd", nd, nd),
        ("dg/du", nd, nu),
    ];
    let analytic: Vec<Vec<f64>> = (0..5)
        .map(|k| dense(patterns[k], &values[k], shapes[k].1, shapes[k].2))
        .collect();
    let eval_fy = |s: &[f64]| {
        let mut fy = vec![0.0; nx + ny];
        let (f, y) = fy.split_at_mut(nx);
        c.derivatives(t, x, s, u, f);
        c.outputs(t, x, s, u, y);
        fy
    };
    let eval_g = |x: &[f64], s: &[f64], u: &[f64]| {
        let mut s_new = s.to_vec();
        c.sample_update(t, x, s, u, &mut Stream::new(7, "check"), &mut s_new);
        s_new[ns..].to_vec()
    };
    let mut check = JacobianCheck {
        max_error: 0.0,
        worst: String::new(),
        entries: 0,
    };
    let mut compare = |k: usize, column: usize, fd: &[f64]| {
        let (name, rows, cols) = shapes[k];
        for (i, &fd) in fd.iter().enumerate().take(rows) {
            let a = analytic[k][i * cols + column];
            check.entries += usize::from(a != 0.0);
            let error = (a - fd).abs() / a.abs().max(1.0);
            if error.is_nan() || error > check.max_error {
                check.max_error = error;
                check.worst = format!(
                    "{} {name}({i},{column}): analytic {a:e}, finite difference {fd:e}",
                    m.type_name
                );
            }
        }
    };
    for j in 0..nd {
        let d = central_difference(s, ns + j, eval_fy);
        compare(0, j, &d[..nx]);
        compare(1, j, &d[nx..]);
        compare(3, j, &central_difference(s, ns + j, |s| eval_g(x, s, u)));
    }
    for j in 0..nx {
        compare(2, j, &central_difference(x, j, |x| eval_g(x, s, u)));
    }
    for j in 0..nu {
        compare(4, j, &central_difference(u, j, |u| eval_g(x, s, u)));
    }
    check
}

/// Compare a system's dense Jacobian with central differences of its right-hand side.
pub fn system_jacobian<S: OdeSystem>(sys: &mut S, t: f64, x: &[f64]) -> JacobianCheck {
    let n = sys.len();
    let mut jac = faer::Mat::<f64>::zeros(n, n);
    sys.jacobian(t, x, jac.as_mut());
    let mut check = JacobianCheck {
        max_error: 0.0,
        worst: String::new(),
        entries: 0,
    };
    for j in 0..n {
        let fd = central_difference(x, j, |x| {
            let mut f = vec![0.0; n];
            sys.rhs(t, x, &mut f);
            f
        });
        for (i, &fd) in fd.iter().enumerate() {
            let a = jac[(i, j)];
            if a != 0.0 {
                check.entries += 1;
            }
            let error = (a - fd).abs() / a.abs().max(1.0);
            if error.is_nan() || error > check.max_error {
                check.max_error = error;
                check.worst = format!(
                    "({}, {}): analytic {a:e}, finite difference {fd:e}",
                    sys.state_name(i),
                    sys.state_name(j)
                );
            }
        }
    }
    check
}
