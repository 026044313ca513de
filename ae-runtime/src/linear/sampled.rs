//! The exact discrete-time model of a sampled-data system: the continuous part
//! discretised with a zero-order hold over the sample interval `tau`, composed with the
//! sample updates as they are.
//!
//! With `x` the continuous states, `d` the sample states (as held just before a
//! sample), `w` the free inputs (held between samples), and the linearisations
//! `x' = A x + A_d d + B w`, `d+ = G_x x + G_d d + G_w w`, `y = C_x x + C_d d + D w`:
//!
//! ```text
//! [Phi  Gam_d  Gam_w]        ( [A  A_d  B] tau )
//! [ 0     I      0  ] = expm ( [0   0   0]     )
//! [ 0     0      I  ]        ( [0   0   0]     )
//!
//! d[k+1] = G_x x[k] + G_d d[k] + G_w w[k]                  (the sample at t_k)
//! x[k+1] = Phi x[k] + Gam_d d[k+1] + Gam_w w[k]            (held over [t_k, t_k+1])
//! y[k]   = C_x x[k] + C_d d[k] + D w[k]                    (just before the sample)
//! ```
//!
//! so that `z[k] = (x[k], d[k])` evolves as `z[k+1] = F z[k] + G w[k]`.

use nalgebra::{Complex, DMatrix};

use super::format::{easy5_number, format_state_space, mode_table_of};
use super::modes::{self, Mode};

/// `z[k+1] = F z[k] + G w[k]`, `y[k] = C z[k] + D w[k]` at sample interval `tau`; the
/// first `continuous_states` entries of `z` are continuous states, the rest sample
/// states.
#[derive(Debug, Clone, PartialEq)]
pub struct SampledLinearModel {
    pub tau: f64,
    pub f: DMatrix<f64>,
    pub g: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
    pub continuous_states: usize,
    pub state_names: Vec<String>,
    pub input_names: Vec<String>,
    pub output_names: Vec<String>,
    /// States left out, with the reason.
    pub frozen_states: Vec<String>,
}

/// The blocks of the linearisation a [`SampledLinearModel`] is made from (see the
/// module documentation for the symbols).
pub struct SampledBlocks {
    pub a: DMatrix<f64>,
    pub a_d: DMatrix<f64>,
    pub b: DMatrix<f64>,
    pub g_x: DMatrix<f64>,
    pub g_d: DMatrix<f64>,
    pub g_w: DMatrix<f64>,
    pub c_x: DMatrix<f64>,
    pub c_d: DMatrix<f64>,
    pub d_w: DMatrix<f64>,
}

/// `Phi`, `Gam_d`, `Gam_w` from the matrix exponential of the augmented matrix.
pub fn zero_order_hold(
    a: &DMatrix<f64>,
    a_d: &DMatrix<f64>,
    b: &DMatrix<f64>,
    tau: f64,
) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
    let (n, nd, m) = (a.nrows(), a_d.ncols(), b.ncols());
    let size = n + nd + m;
    let mut augmented = DMatrix::zeros(size, size);
    augmented.view_mut((0, 0), (n, n)).copy_from(a);
    augmented.view_mut((0, n), (n, nd)).copy_from(a_d);
    augmented.view_mut((0, n + nd), (n, m)).copy_from(b);
    let e = (augmented * tau).exp();
    (
        e.view((0, 0), (n, n)).into_owned(),
        e.view((0, n), (n, nd)).into_owned(),
        e.view((0, n + nd), (n, m)).into_owned(),
    )
}

impl SampledLinearModel {
    /// The discrete model of `blocks` at interval `tau` (names are set by the caller).
    pub fn from_blocks(blocks: &SampledBlocks, tau: f64) -> SampledLinearModel {
        let (n, nd, m) = (blocks.a.nrows(), blocks.g_d.nrows(), blocks.b.ncols());
        let (phi, gam_d, gam_w) = zero_order_hold(&blocks.a, &blocks.a_d, &blocks.b, tau);
        let mut f = DMatrix::zeros(n + nd, n + nd);
        f.view_mut((0, 0), (n, n))
            .copy_from(&(&phi + &gam_d * &blocks.g_x));
        f.view_mut((0, n), (n, nd))
            .copy_from(&(&gam_d * &blocks.g_d));
        f.view_mut((n, 0), (nd, n)).copy_from(&blocks.g_x);
        f.view_mut((n, n), (nd, nd)).copy_from(&blocks.g_d);
        let mut g = DMatrix::zeros(n + nd, m);
        g.view_mut((0, 0), (n, m))
            .copy_from(&(&gam_w + &gam_d * &blocks.g_w));
        g.view_mut((n, 0), (nd, m)).copy_from(&blocks.g_w);
        let p = blocks.c_x.nrows();
        let mut c = DMatrix::zeros(p, n + nd);
        c.view_mut((0, 0), (p, n)).copy_from(&blocks.c_x);
        c.view_mut((0, n), (p, nd)).copy_from(&blocks.c_d);
        SampledLinearModel {
            tau,
            f,
            g,
            c,
            d: blocks.d_w.clone(),
            continuous_states: n,
            state_names: Vec::new(),
            input_names: Vec::new(),
            output_names: Vec::new(),
            frozen_states: Vec::new(),
        }
    }

    /// Eigenvalues of F (the z plane), in the order of [`super::LinearModel::eigenvalues`]
    /// applied to F; empty if the decomposition fails. The deadbeat eigenvalues, the
    /// states the samples overwrite (a sampler, a delay behind it), are exactly zero:
    /// as many as the dimension of F's nilpotent part, `n - rank(F^k)` once the rank
    /// stops falling, which are the eigenvalues nearest zero. (A chain of `k` such
    /// states is a Jordan block whose computed eigenvalues scatter to about
    /// `eps^(1/k)`, `1e-8` for two, so a threshold on `|z|` alone would miss them.)
    pub fn z_eigenvalues(&self) -> Vec<Complex<f64>> {
        let mut values = modes::decompose(&self.f)
            .map(|e| e.values)
            .unwrap_or_default();
        let mut by_size: Vec<usize> = (0..values.len()).collect();
        by_size.sort_by(|&a, &b| values[a].norm().total_cmp(&values[b].norm()));
        for &k in by_size.iter().take(self.deadbeat_count()) {
            values[k] = Complex::new(0.0, 0.0);
        }
        values
    }

    /// Which states of `z` carry dynamics of their own: every continuous state, and
    /// the sample states on a cycle of the sample-to-sample map `G_d` (an update that
    /// reads its own state, directly or through others: a filter, an integrator).
    /// The others (samplers, holds, delays) are overwritten from the continuous
    /// states and inputs within a few samples: the deadbeat states. Counting these
    /// per part of a model is what the guide's "sources of the eigenvalues" lists.
    pub fn recurrent(&self) -> Vec<bool> {
        let (n, nc) = (self.f.nrows(), self.continuous_states);
        let nd = n - nc;
        // reach[i][j]: sample state j is reached from i in one or more updates.
        let mut reach: Vec<Vec<bool>> = (0..nd)
            .map(|i| (0..nd).map(|j| self.f[(nc + j, nc + i)] != 0.0).collect())
            .collect();
        // Transitive closure (Warshall): through k, i reaches whatever k reaches.
        for k in 0..nd {
            let through = reach[k].clone();
            for row in reach.iter_mut().filter(|row| row[k]) {
                for (to, &via) in row.iter_mut().zip(&through) {
                    *to |= via;
                }
            }
        }
        (0..n).map(|i| i < nc || reach[i - nc][i - nc]).collect()
    }

    /// The dimension of the nilpotent part of F: `n - rank(F^k)` for the first `k`
    /// at which the rank stops falling.
    fn deadbeat_count(&self) -> usize {
        let n = self.f.nrows();
        let tolerance = 1e-10;
        let mut power = self.f.clone();
        let mut rank = super::rank_with_tolerance(&power, tolerance);
        for _ in 1..n {
            let next_power = &power * &self.f;
            let next = super::rank_with_tolerance(&next_power, tolerance);
            if next == rank {
                break;
            }
            (power, rank) = (next_power, next);
        }
        n - rank
    }

    /// The z eigenvalues mapped to the s plane, `ln(z) / tau` (principal logarithm:
    /// imaginary parts within `+-pi/tau`; a zero eigenvalue, deadbeat, maps to `-inf`
    /// and has no mode).
    pub fn s_eigenvalues(&self) -> Vec<Complex<f64>> {
        self.z_eigenvalues()
            .into_iter()
            .map(|z| z.ln() / self.tau)
            .collect()
    }

    /// One mode per real s eigenvalue and per conjugate pair (the one with imaginary
    /// part >= 0), by |real part| ascending.
    pub fn modes(&self) -> Vec<Mode> {
        let mut modes: Vec<Mode> = self
            .s_eigenvalues()
            .into_iter()
            .filter(|s| s.im >= 0.0 && s.re.is_finite())
            .map(Mode::from_eigenvalue)
            .collect();
        modes.sort_by(|a, b| a.real.abs().total_cmp(&b.real.abs()));
        modes
    }

    /// The EASY5 eigenvalue table of the equivalent s-plane modes ([`Self::modes`]),
    /// followed by the count of deadbeat states (z = 0, overwritten at every sample:
    /// samplers, holds, delays), which have no s-plane mode.
    pub fn mode_table(&self) -> String {
        let deadbeat = self
            .z_eigenvalues()
            .iter()
            .filter(|z| z.norm() == 0.0)
            .count();
        format!(
            "{}  and {deadbeat} deadbeat (z = 0: states the samples overwrite)\n",
            super::mode_table_of(&self.modes())
        )
    }

    /// A printout of F, G, C, D, the z eigenvalues and the equivalent s-plane modes.
    pub fn report(&self) -> String {
        let n = self.f.nrows();
        let name = |names: &[String], k: usize, prefix: &str| {
            names
                .get(k)
                .cloned()
                .unwrap_or_else(|| format!("{prefix}{}", k + 1))
        };
        let states: Vec<String> = (0..n).map(|k| name(&self.state_names, k, "z")).collect();
        let inputs: Vec<String> = (0..self.g.ncols())
            .map(|k| name(&self.input_names, k, "u"))
            .collect();
        let outputs: Vec<String> = (0..self.c.nrows())
            .map(|k| name(&self.output_names, k, "y"))
            .collect();
        let mut out = format!(
            "SAMPLED-DATA LINEAR MODEL: {n} states ({} continuous, {} sample), TAU = {}\n",
            self.continuous_states,
            n - self.continuous_states,
            self.tau
        );
        if !self.frozen_states.is_empty() {
            out.push_str(&format!("FROZEN: {}\n", self.frozen_states.join(", ")));
        }
        out.push('\n');
        out.push_str(&format_state_space(
            [
                "TRANSITION MATRIX - F",
                "INPUT MATRIX - G",
                "OUTPUT MATRIX - C",
                "FEEDTHROUGH MATRIX - D",
            ],
            [&self.f, &self.g, &self.c, &self.d],
            &states,
            &inputs,
            &outputs,
        ));
        out.push_str("\nZ-PLANE EIGENVALUES\n           REAL      IMAGINARY            |Z|\n");
        for z in self.z_eigenvalues() {
            let deadbeat = if z.norm() == 0.0 { "  (deadbeat)" } else { "" };
            out.push_str(&format!(
                "  {:>13} {:>14} {:>14}{deadbeat}\n",
                easy5_number(z.re),
                easy5_number(z.im),
                easy5_number(z.norm())
            ));
        }
        out.push_str("\nEQUIVALENT S-PLANE MODES (ln z / TAU)\n");
        out.push_str(&mode_table_of(&self.modes()));
        out
    }
}
