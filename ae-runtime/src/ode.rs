//! What an integrator sees of a model: a first-order system with an exact Jacobian and
//! switch (zero-crossing) events.

use faer::MatMut;

/// `dx/dt = f(t, x)`, with its Jacobian and discrete events.
pub trait OdeSystem {
    /// Number of continuous states.
    fn len(&self) -> usize;
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// `dx = f(t, x)`.
    fn rhs(&mut self, t: f64, x: &[f64], dx: &mut [f64]);
    /// `jac = df/dx (t, x)`, dense, every entry written.
    fn jacobian(&mut self, t: f64, x: &[f64], jac: MatMut<'_, f64>);
    /// Number of zero-crossing functions (one per switch state).
    fn n_events(&self) -> usize {
        0
    }
    /// Zero-crossing functions at `(t, x)` under the current switch states.
    fn events(&mut self, _t: f64, _x: &[f64], _g: &mut [f64]) {}
    /// Apply the switch changes for the functions flagged in `crossed` at time `t`.
    /// After it returns the right-hand side may be discontinuous at `t`.
    fn apply_events(&mut self, _t: f64, _x: &[f64], _crossed: &[bool]) {}
    /// Human-readable name of state `i` (component and port), for error messages.
    fn state_name(&self, i: usize) -> String {
        format!("x[{i}]")
    }
}
