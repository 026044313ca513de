//! Reference problems with exact solutions, for the integrators' tests and benchmarks.

use faer::MatMut;

use crate::ode::{OdeSystem, SparsityPattern};

/// Heat conduction on (0, 1) with zero ends, by central differences on `n` interior
/// points: `x_i' = (x_{i-1} - 2 x_i + x_{i+1}) / h^2`, `h = 1/(n + 1)`. Stiff (its
/// eigenvalues reach about `-4/h^2`) and tridiagonal, with the exact solution
/// [`Diffusion::exact`] from [`Diffusion::initial`].
#[derive(Debug, Clone)]
pub struct Diffusion {
    pub n: usize,
}

impl Diffusion {
    fn h(&self) -> f64 {
        1.0 / (self.n + 1) as f64
    }

    /// Eigenvalue of the discrete Laplacian for the mode `sin(k pi x)`.
    fn eigenvalue(&self, k: f64) -> f64 {
        let h = self.h();
        -4.0 / (h * h) * (k * std::f64::consts::PI * h / 2.0).sin().powi(2)
    }

    fn modes(&self, t: f64) -> Vec<f64> {
        let h = self.h();
        let pi = std::f64::consts::PI;
        let (l1, l3) = (self.eigenvalue(1.0), self.eigenvalue(3.0));
        (1..=self.n)
            .map(|i| {
                let x = i as f64 * h;
                (pi * x).sin() * (l1 * t).exp() + 0.5 * (3.0 * pi * x).sin() * (l3 * t).exp()
            })
            .collect()
    }

    /// `sin(pi x) + sin(3 pi x)/2` at the grid points.
    pub fn initial(&self) -> Vec<f64> {
        self.modes(0.0)
    }

    /// The exact solution of the discretised equations at `t`.
    pub fn exact(&self, t: f64) -> Vec<f64> {
        self.modes(t)
    }
}

impl OdeSystem for Diffusion {
    fn len(&self) -> usize {
        self.n
    }

    fn rhs(&mut self, _t: f64, x: &[f64], dx: &mut [f64]) {
        let k = 1.0 / (self.h() * self.h());
        for i in 0..self.n {
            let left = if i > 0 { x[i - 1] } else { 0.0 };
            let right = if i + 1 < self.n { x[i + 1] } else { 0.0 };
            dx[i] = k * (left - 2.0 * x[i] + right);
        }
    }

    fn jacobian(&mut self, _t: f64, _x: &[f64], mut jac: MatMut<'_, f64>) {
        let k = 1.0 / (self.h() * self.h());
        jac.fill(0.0);
        for i in 0..self.n {
            jac[(i, i)] = -2.0 * k;
            if i > 0 {
                jac[(i, i - 1)] = k;
                jac[(i - 1, i)] = k;
            }
        }
    }

    fn jacobian_pattern(&self) -> Option<SparsityPattern> {
        let mut col_ptr = vec![0];
        let mut row_idx = Vec::new();
        for j in 0..self.n {
            row_idx.extend(j.saturating_sub(1)..(j + 2).min(self.n));
            col_ptr.push(row_idx.len());
        }
        Some(SparsityPattern {
            n: self.n,
            col_ptr,
            row_idx,
        })
    }

    fn jacobian_values(&mut self, _t: f64, _x: &[f64], values: &mut [f64]) {
        // In the order of `jacobian_pattern`: column j holds rows j-1, j, j+1.
        let k = 1.0 / (self.h() * self.h());
        let mut e = 0;
        for j in 0..self.n {
            for i in j.saturating_sub(1)..(j + 2).min(self.n) {
                values[e] = if i == j { -2.0 * k } else { k };
                e += 1;
            }
        }
    }
}
