//! General-purpose control blocks: gains, sums, integrators, lags, limiters, sampled
//! filters, sources and logic, each a few lines of the `component!` DSL.
//!
//! Signals are in the user's units: ports that carry an arbitrary signal are marked
//! `[-]`, and the equation in each block's doc says how its units relate (an integrator's
//! output is its input times seconds).

use ae_macros::component;

component! {
    /// Constant: `y = c`. A model-wide setting (the sample interval every sampled block
    /// reads, say) is one `Constant` wired to every input that uses it.
    pub struct Constant {
        parameters {
            /// The value
            c: f64 [-] = 1.0,
        }
        outputs {
            /// The value
            y: f64 [-],
        }
        equations {
            y = c;
        }
    }
}

component! {
    /// Gain: `y = k u`.
    pub struct Gain {
        parameters {
            /// Gain
            k: f64 [-] = 1.0,
        }
        inputs {
            /// Input signal
            u: f64 [-] = 0.0,
        }
        outputs {
            /// Output signal, `k u`
            y: f64 [-],
        }
        equations {
            y = k * u;
        }
    }
}

component! {
    /// Weighted summer: `y = c1 u1 + c2 u2 + c3 u3`. The default weights (1, 1, 0) add
    /// the first two inputs; a weight of -1 subtracts.
    pub struct Summer {
        parameters {
            /// Weight of `u1`
            c1: f64 [-] = 1.0,
            /// Weight of `u2`
            c2: f64 [-] = 1.0,
            /// Weight of `u3`
            c3: f64 [-] = 0.0,
        }
        inputs {
            /// First input
            u1: f64 [-] = 0.0,
            /// Second input
            u2: f64 [-] = 0.0,
            /// Third input
            u3: f64 [-] = 0.0,
        }
        outputs {
            /// Weighted sum
            y: f64 [-],
        }
        equations {
            y = c1 * u1 + c2 * u2 + c3 * u3;
        }
    }
}

component! {
    /// Vector summer: `y = c1 u1 + c2 u2 + c3 u3` for 3-vectors (forces, moments, wind
    /// components); the default weights (1, 1, 0) add the first two.
    pub struct VectorSummer {
        parameters {
            /// Weight of `u1`
            c1: f64 [-] = 1.0,
            /// Weight of `u2`
            c2: f64 [-] = 1.0,
            /// Weight of `u3`
            c3: f64 [-] = 0.0,
        }
        inputs {
            /// First vector
            u1: [f64; 3] [-] = 0.0,
            /// Second vector
            u2: [f64; 3] [-] = 0.0,
            /// Third vector
            u3: [f64; 3] [-] = 0.0,
        }
        outputs {
            /// Weighted sum
            y: [f64; 3] [-],
        }
        equations {
            y = c1 * u1 + c2 * u2 + c3 * u3;
        }
    }
}

component! {
    /// Integrator: `x' = u`, `y = x`, `x(0) = x0` (the state's initial value follows the
    /// parameter `x0` unless the state is set by name).
    pub struct Integrator {
        parameters {
            /// Initial value of the integral
            x0: f64 [-] = 0.0,
        }
        inputs {
            /// Integrand
            u: f64 [-] = 0.0,
        }
        states {
            /// Integral of `u` (units of `u` times seconds)
            x: f64 [-] = x0,
        }
        outputs {
            /// The integral
            y: f64 [-],
        }
        equations {
            der(x) = u;
            y = x;
        }
    }
}

component! {
    /// First-order lag `k/(tau s + 1)`: `x' = (k u - x)/tau`, `y = x`. Its response to a
    /// unit step from rest is `k (1 - e^(-t/tau))`.
    pub struct Lag {
        parameters {
            /// Steady-state gain
            k: f64 [-] = 1.0,
            /// Time constant
            tau: f64 [s] = 1.0 where > 0.0,
        }
        inputs {
            /// Input signal
            u: f64 [-] = 0.0,
        }
        states {
            /// Lagged signal
            x: f64 [-] = 0.0,
        }
        outputs {
            /// Lagged signal
            y: f64 [-],
        }
        equations {
            der(x) = (k * u - x) / tau;
            y = x;
        }
    }
}

component! {
    /// Limiter: `y = min(max(u, lo), hi)`, `u` clamped to `[lo, hi]`. The bounds are
    /// meant to satisfy `lo <= hi`; with `lo > hi` the output is `hi` whatever `u`
    /// (the DSL checks each parameter's range alone, not one against another).
    pub struct Limiter {
        parameters {
            /// Lower bound
            lo: f64 [-] = -1.0,
            /// Upper bound
            hi: f64 [-] = 1.0,
        }
        inputs {
            /// Input signal
            u: f64 [-] = 0.0,
        }
        outputs {
            /// Clamped signal
            y: f64 [-],
        }
        equations {
            y = min(max(u, lo), hi);
        }
    }
}

component! {
    /// Sample and hold (zero-order hold): every `tau` seconds from the start,
    /// `d[k] = u(t_k)`; between samples `y = d`.
    pub struct SampleHold {
        inputs {
            /// Signal to sample
            u: f64 [-] = 0.0,
            /// Sample interval (an input, so that one clock can drive every
            /// sampled block of a model, as EASY5 drives TAU from one gain block; a
            /// value that is not positive stops the run with an error naming the block)
            tau: f64 [s] = 0.05,
        }
        samples(tau) {
            /// The held sample
            d: f64 [-] = 0.0,
        }
        outputs {
            /// The held sample
            y: f64 [-],
        }
        equations {
            update(d) = u;
            y = d;
        }
    }
}

component! {
    /// Digital washout, the zero-order-hold equivalent of `s/(s + a)` at the sample
    /// interval `tau`: `H(z) = (z - 1)/(z - e^(-a tau))`, i.e.
    /// `y[k] = e^(-a tau) y[k-1] + u[k] - u[k-1]`, with `u[k] = u(k tau)`; `y` holds
    /// `y[k]` between samples.
    pub struct Washout {
        parameters {
            /// Break frequency
            a: f64 [rad/s] = 1.0 where >= 0.0,
        }
        inputs {
            /// Input signal
            u: f64 [-] = 0.0,
            /// Sample interval (an input, so that one clock can drive every
            /// sampled block of a model, as EASY5 drives TAU from one gain block; a
            /// value that is not positive stops the run with an error naming the block)
            tau: f64 [s] = 0.05,
        }
        samples(tau) {
            /// Previous input sample `u[k-1]`
            up: f64 [-] = 0.0,
            /// Output sample `y[k]`
            yk: f64 [-] = 0.0,
        }
        outputs {
            /// Washed-out signal
            y: f64 [-],
        }
        equations {
            update(yk) = exp(-a * tau) * yk + u - up;
            update(up) = u;
            y = yk;
        }
    }
}

component! {
    /// Trapezoidal (Tustin) digital integrator, `H(z) = tau/2 (z + 1)/(z - 1)`:
    /// `y[k] = y[k-1] + tau/2 (u[k] + u[k-1])`, with `u[k] = u(k tau)` and
    /// `y[-1] = y0`, `u[-1] = 0`.
    pub struct TustinIntegrator {
        parameters {
            /// Initial value of the integral
            y0: f64 [-] = 0.0,
        }
        inputs {
            /// Integrand
            u: f64 [-] = 0.0,
            /// Sample interval (an input, so that one clock can drive every
            /// sampled block of a model, as EASY5 drives TAU from one gain block; a
            /// value that is not positive stops the run with an error naming the block)
            tau: f64 [s] = 0.05,
        }
        samples(tau) {
            /// Previous input sample `u[k-1]`
            up: f64 [-] = 0.0,
            /// Integral `y[k]` (units of `u` times seconds)
            yk: f64 [-] = y0,
        }
        outputs {
            /// The integral
            y: f64 [-],
        }
        equations {
            update(yk) = yk + 0.5 * tau * (u + up);
            update(up) = u;
            y = yk;
        }
    }
}

component! {
    /// Digital PID of the error `u`, sampled every `tau`:
    /// `i[k] = i[k-1] + ki tau/2 (u[k] + u[k-1])` (Tustin),
    /// `y[k] = kp u[k] + i[k] + kd (u[k] - u[k-1])/tau` (backward difference), with
    /// `i[-1] = u[-1] = 0`. `ki = kd = 0` gives the proportional gain `y[k] = kp u[k]`.
    pub struct DigitalPid {
        parameters {
            /// Proportional gain
            kp: f64 [-] = 1.0,
            /// Integral gain
            ki: f64 [1/s] = 0.0,
            /// Derivative gain
            kd: f64 [s] = 0.0,
        }
        inputs {
            /// Error signal
            u: f64 [-] = 0.0,
            /// Sample interval (an input, so that one clock can drive every
            /// sampled block of a model, as EASY5 drives TAU from one gain block; a
            /// value that is not positive stops the run with an error naming the block)
            tau: f64 [s] = 0.05,
        }
        samples(tau) {
            /// Previous error sample `u[k-1]`
            up: f64 [-] = 0.0,
            /// Integral term `i[k]`
            ik: f64 [-] = 0.0,
            /// Command `y[k]`
            yk: f64 [-] = 0.0,
        }
        outputs {
            /// Command
            y: f64 [-],
        }
        equations {
            let integral = ik + 0.5 * ki * tau * (u + up);
            update(ik) = integral;
            update(yk) = kp * u + integral + kd * (u - up) / tau;
            update(up) = u;
            y = yk;
        }
    }
}

component! {
    /// Step: `y = 0` for `t < t0`, `y = a` from `t0` on. The edge is a located crossing
    /// of `t - t0` (switch `on`: 0 before, 1 after), so it falls exactly at `t0`; a run
    /// starting at or after `t0` starts at `a`.
    pub struct Step {
        parameters {
            /// Time of the step
            t0: f64 [s] = 1.0,
            /// Amplitude
            a: f64 [-] = 1.0,
        }
        switches {
            /// 0 before the step, 1 after
            on: f64 [-] = 0.0,
        }
        outputs {
            /// The step
            y: f64 [-],
        }
        equations {
            crossing(on) = rising(if on == 0.0 { t - t0 } else { -1.0 });
            update(on) = 1.0;
            y = if on == 1.0 { a } else { 0.0 };
        }
    }
}

component! {
    /// Rectangular pulse: `y = a` for `t0 <= t < t0 + width`, 0 otherwise. Both edges
    /// are located crossings (switch `sw`: 0 before, 1 during, 2 after).
    pub struct Pulse {
        parameters {
            /// Start of the pulse
            t0: f64 [s] = 1.0,
            /// Duration of the pulse
            width: f64 [s] = 1.0 where > 0.0,
            /// Amplitude
            a: f64 [-] = 1.0,
        }
        switches {
            /// 0 before, 1 during, 2 after the pulse
            sw: f64 [-] = 0.0,
        }
        outputs {
            /// The pulse
            y: f64 [-],
        }
        equations {
            crossing(sw) = rising(if sw == 0.0 {
                t - t0
            } else {
                if sw == 1.0 { t - t0 - width } else { -1.0 }
            });
            update(sw) = sw + 1.0;
            y = if sw == 1.0 { a } else { 0.0 };
        }
    }
}

component! {
    /// Switch: `y = u1` while `c >= threshold`, `y = u2` while `c < threshold`. The
    /// change is a located crossing of `c - threshold` (switch `up`: 1 when `u1` is
    /// passed), rising to select `u1`, then `threshold - c` rising to select `u2` again;
    /// at the instant `c` returns to `threshold` from above, `u2` is selected.
    pub struct Switch {
        parameters {
            /// Threshold on the control input
            threshold: f64 [-] = 0.0,
        }
        inputs {
            /// Passed while `c >= threshold`
            u1: f64 [-] = 0.0,
            /// Control input
            c: f64 [-] = 0.0,
            /// Passed while `c < threshold`
            u2: f64 [-] = 0.0,
        }
        switches {
            /// 1 while `u1` is passed, 0 while `u2` is
            up: f64 [-] = 0.0,
        }
        outputs {
            /// The selected input
            y: f64 [-],
        }
        equations {
            crossing(up) = rising(if up == 0.0 { c - threshold } else { threshold - c });
            update(up) = 1.0 - up;
            y = if up == 1.0 { u1 } else { u2 };
        }
    }
}

component! {
    /// Pseudo-derivative `s/(tau s + 1)`: `x' = (u - x)/tau`, `y = (u - x)/tau`. For
    /// frequencies well below `1/tau` it differentiates `u`.
    pub struct Differentiator {
        parameters {
            /// Filter time constant
            tau: f64 [s] = 0.01 where > 0.0,
        }
        inputs {
            /// Input signal
            u: f64 [-] = 0.0,
        }
        states {
            /// Filtered input
            x: f64 [-] = 0.0,
        }
        outputs {
            /// Rate of the input (units of `u` per second)
            y: f64 [-],
        }
        equations {
            der(x) = (u - x) / tau;
            y = (u - x) / tau;
        }
    }
}

component! {
    /// Three scalars to a 3-vector: `y = [u1, u2, u3]`.
    pub struct ScalarToVector {
        inputs {
            /// First element
            u1: f64 [-] = 0.0,
            /// Second element
            u2: f64 [-] = 0.0,
            /// Third element
            u3: f64 [-] = 0.0,
        }
        outputs {
            /// The vector
            y: [f64; 3] [-],
        }
        equations {
            y = [u1, u2, u3];
        }
    }
}
