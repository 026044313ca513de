//! Frequency response between one input and one output of a linear model, and the
//! gain and phase margins of a loop.
//!
//! ```text
//! continuous:  G(jw) = C (jw I - A)^-1 B + D
//! sampled:     G(e^{jw tau}) = C (z I - F)^-1 G + D      (the ZOH-exact model)
//! ```
//!
//! so that the response of a sampled-data model accounts for the sampling (it repeats
//! beyond the Nyquist frequency pi / tau). Phases are unwrapped along the frequency
//! grid, starting in (-180, 180] degrees.

use nalgebra::{Complex, DMatrix, DVector};

use super::{LinearError, LinearModel, SampledLinearModel};

/// `G` at each frequency `omega` (rad/s) of one input-output pair.
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyResponse {
    pub input: String,
    pub output: String,
    pub omega: Vec<f64>,
    pub response: Vec<Complex<f64>>,
}

/// Gain margin (dB, at the phase crossover where the phase is -180 degrees modulo 360)
/// and phase margin (degrees, at the gain crossover where |G| = 1: the angle between
/// `G` and -1 there, so a phase of -100 or of +100 degrees leaves 80) of an open loop,
/// each at the lowest crossing in the range searched; `None` where there is none.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Margins {
    pub gain_margin_db: Option<f64>,
    pub phase_crossover: Option<f64>,
    pub phase_margin_deg: Option<f64>,
    pub gain_crossover: Option<f64>,
}

/// `points` frequencies from `from` to `to` rad/s, evenly spaced in log scale.
pub fn log_frequencies(from: f64, to: f64, points: usize) -> Vec<f64> {
    let (a, b) = (from.log10(), to.log10());
    let last = points.saturating_sub(1).max(1) as f64;
    (0..points)
        .map(|k| 10f64.powf(a + (b - a) * k as f64 / last))
        .collect()
}

impl FrequencyResponse {
    pub fn magnitude_db(&self) -> Vec<f64> {
        self.response
            .iter()
            .map(|g| 20.0 * g.norm().log10())
            .collect()
    }

    /// Phase in degrees, unwrapped along the grid.
    pub fn phase_deg(&self) -> Vec<f64> {
        let mut phases: Vec<f64> = Vec::with_capacity(self.response.len());
        for g in &self.response {
            let mut phase = g.arg().to_degrees();
            if let Some(&previous) = phases.last() {
                phase += 360.0 * ((previous - phase) / 360.0).round();
            }
            phases.push(phase);
        }
        phases
    }
}

/// A state-space model to evaluate at a point `s` (continuous) or `z` (sampled).
struct Pair<'a> {
    a: &'a DMatrix<f64>,
    b: DVector<f64>,
    c: nalgebra::RowDVector<f64>,
    d: f64,
}

impl Pair<'_> {
    /// `c (p I - a)^-1 b + d`; `None` where `p` is an eigenvalue of `a`.
    fn at(&self, p: Complex<f64>) -> Option<Complex<f64>> {
        let n = self.a.nrows();
        let shifted = DMatrix::from_fn(n, n, |i, j| {
            let diagonal = if i == j { p } else { Complex::new(0.0, 0.0) };
            diagonal - Complex::new(self.a[(i, j)], 0.0)
        });
        let b = self.b.map(|v| Complex::new(v, 0.0));
        let x = shifted.lu().solve(&b)?;
        let y = (0..n).fold(Complex::new(self.d, 0.0), |sum, k| sum + x[k] * self.c[k]);
        y.is_finite().then_some(y)
    }
}

fn index_of(names: &[String], name: &str, kind: &'static str) -> Result<usize, LinearError> {
    names
        .iter()
        .position(|n| n.eq_ignore_ascii_case(name))
        .ok_or_else(|| LinearError::UnknownSignal {
            kind,
            name: name.to_string(),
            known: names.join(", "),
        })
}

/// Builds the pair (`input`, `output`) of a model's `a, b, c, d`.
fn pair<'a>(
    a: &'a DMatrix<f64>,
    (b, c, d): (&DMatrix<f64>, &DMatrix<f64>, &DMatrix<f64>),
    (inputs, outputs): (&[String], &[String]),
    (input, output): (&str, &str),
) -> Result<Pair<'a>, LinearError> {
    let (j, i) = (
        index_of(inputs, input, "input")?,
        index_of(outputs, output, "output")?,
    );
    Ok(Pair {
        a,
        b: b.column(j).into_owned(),
        c: c.row(i).into_owned(),
        d: d[(i, j)],
    })
}

/// The response at every frequency, `point` mapping a frequency to `s` or `z`.
fn sweep(
    pair: &Pair,
    (input, output): (&str, &str),
    omega: &[f64],
    point: impl Fn(f64) -> Complex<f64>,
) -> Result<FrequencyResponse, LinearError> {
    let response = omega
        .iter()
        .map(|&w| {
            if !w.is_finite() || w < 0.0 {
                return Err(LinearError::BadFrequency { omega: w });
            }
            pair.at(point(w))
                .ok_or(LinearError::PoleOnAxis { omega: w })
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(FrequencyResponse {
        input: input.to_string(),
        output: output.to_string(),
        omega: omega.to_vec(),
        response,
    })
}

/// The lowest crossing of `f` through zero on the grid, bisected to full precision.
fn crossing(grid: &[f64], f: &dyn Fn(f64) -> Option<f64>) -> Option<f64> {
    let values: Vec<Option<f64>> = grid.iter().map(|&w| f(w)).collect();
    for (k, pair) in values.windows(2).enumerate() {
        let (Some(lo_value), Some(hi_value)) = (pair[0], pair[1]) else {
            continue;
        };
        if lo_value == 0.0 {
            return grid.get(k).copied();
        }
        if lo_value.signum() == hi_value.signum() {
            continue;
        }
        let (mut lo, mut hi) = (*grid.get(k)?, *grid.get(k + 1)?);
        for _ in 0..200 {
            let mid = (lo * hi).sqrt();
            if mid <= lo || mid >= hi {
                break;
            }
            match f(mid) {
                Some(v) if v.signum() == lo_value.signum() => lo = mid,
                Some(_) => hi = mid,
                None => break,
            }
        }
        return Some((lo * hi).sqrt());
    }
    None
}

/// Margins of `pair` over `[from, to]` rad/s: crossings found on a log grid of
/// `points` frequencies, then bisected on the exact response.
fn margins_of(pair: &Pair, point: &dyn Fn(f64) -> Complex<f64>, from: f64, to: f64) -> Margins {
    let grid = log_frequencies(from, to, 400);
    let at = |w: f64| pair.at(point(w));
    // Phase unwrapped from the grid's start, so that "-180 modulo 360" is the branch
    // the phase reaches by continuity.
    let response = FrequencyResponse {
        input: String::new(),
        output: String::new(),
        omega: grid.clone(),
        response: grid.iter().filter_map(|&w| at(w)).collect(),
    };
    if response.response.len() != grid.len() {
        return Margins::default();
    }
    let phases = response.phase_deg();
    // The phase at `w` on the branch of the nearest grid point.
    let phase_near = |w: f64| -> Option<f64> {
        let k = grid.partition_point(|&g| g < w).min(grid.len() - 1);
        let raw = at(w)?.arg().to_degrees();
        let reference = *phases.get(k)?;
        Some(raw + 360.0 * ((reference - raw) / 360.0).round())
    };
    let phase_offset = |w: f64| -> Option<f64> {
        let phase = phase_near(w)?;
        // distance above the nearest odd multiple of -180
        let turns = ((phase + 180.0) / 360.0).round();
        Some(phase + 180.0 - 360.0 * turns)
    };
    // A sign change of the offset is a crossing only where the phase passes through
    // -180 (mod 360), not where the offset wraps at +-180.
    let phase_crossover = crossing(&grid, &|w| {
        let offset = phase_offset(w)?;
        (offset.abs() < 90.0).then_some(offset)
    });
    let gain_crossover = crossing(&grid, &|w| at(w).map(|g| g.norm().ln()));
    let gain_margin_db = phase_crossover.and_then(|w| at(w).map(|g| -20.0 * g.norm().log10()));
    // The angle between L and -1 at the gain crossover: 180 + phase for a phase lag,
    // 180 - phase for a lead (a washout loop's +100 degrees leaves 80 to go).
    let phase_margin_deg = gain_crossover.and_then(|w| {
        let phase = phase_near(w)?;
        let wrapped = phase - 360.0 * (phase / 360.0).round();
        Some(180.0 - wrapped.abs())
    });
    Margins {
        gain_margin_db,
        phase_crossover,
        phase_margin_deg,
        gain_crossover,
    }
}

impl LinearModel {
    /// The pair (`input`, `output`), named as in the model.
    fn siso(&self, input: &str, output: &str) -> Result<Pair<'_>, LinearError> {
        self.check()?;
        pair(
            &self.a,
            (&self.b, &self.c, &self.d),
            (&self.input_names, &self.output_names),
            (input, output),
        )
    }

    /// `G(jw)` from `input` to `output` (names as in the model) at each `omega`.
    pub fn frequency_response(
        &self,
        input: &str,
        output: &str,
        omega: &[f64],
    ) -> Result<FrequencyResponse, LinearError> {
        let pair = self.siso(input, output)?;
        sweep(&pair, (input, output), omega, continuous)
    }

    /// Gain and phase margins of the loop from `input` to `output` (the open loop's
    /// response, the loop closed by negative feedback), over `[from, to]` rad/s.
    pub fn margins(
        &self,
        input: &str,
        output: &str,
        from: f64,
        to: f64,
    ) -> Result<Margins, LinearError> {
        Ok(margins_of(
            &self.siso(input, output)?,
            &continuous,
            from,
            to,
        ))
    }
}

/// `s = jw`.
fn continuous(w: f64) -> Complex<f64> {
    Complex::new(0.0, w)
}

impl SampledLinearModel {
    /// The pair (`input`, `output`), named as in the model.
    fn siso(&self, input: &str, output: &str) -> Result<Pair<'_>, LinearError> {
        pair(
            &self.f,
            (&self.g, &self.c, &self.d),
            (&self.input_names, &self.output_names),
            (input, output),
        )
    }

    /// `z = e^{jw tau}`.
    fn point(&self) -> impl Fn(f64) -> Complex<f64> {
        let tau = self.tau;
        move |w| Complex::from_polar(1.0, w * tau)
    }

    /// `G(e^{jw tau})` from `input` to `output` at each `omega`: the response of the
    /// sampled-data system to a sinusoid held between samples.
    pub fn frequency_response(
        &self,
        input: &str,
        output: &str,
        omega: &[f64],
    ) -> Result<FrequencyResponse, LinearError> {
        let pair = self.siso(input, output)?;
        sweep(&pair, (input, output), omega, self.point())
    }

    /// Gain and phase margins of the sampled loop over `[from, to]` rad/s (at most the
    /// Nyquist frequency `pi / tau` is meaningful).
    pub fn margins(
        &self,
        input: &str,
        output: &str,
        from: f64,
        to: f64,
    ) -> Result<Margins, LinearError> {
        Ok(margins_of(
            &self.siso(input, output)?,
            &self.point(),
            from,
            to,
        ))
    }
}

/// The test loop of the margins and transfer-function tests: an integrator held over
/// `tau` behind one sample of delay, `L(z) = tau / (z (z - 1))`.
#[cfg(test)]
pub(super) fn delayed_integrator(tau: f64) -> SampledLinearModel {
    SampledLinearModel {
        tau,
        f: DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 1.0]),
        g: DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
        c: DMatrix::from_row_slice(1, 2, &[tau, 0.0]),
        d: DMatrix::zeros(1, 1),
        continuous_states: 0,
        state_names: vec!["d1".into(), "d2".into()],
        input_names: vec!["u".into()],
        output_names: vec!["y".into()],
        frozen_states: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(a: &[f64], b: &[f64], c: &[f64], d: f64) -> LinearModel {
        let n = b.len();
        LinearModel {
            a: DMatrix::from_row_slice(n, n, a),
            b: DMatrix::from_row_slice(n, 1, b),
            c: DMatrix::from_row_slice(1, n, c),
            d: DMatrix::from_element(1, 1, d),
            state_names: (0..n).map(|k| format!("x{k}")).collect(),
            input_names: vec!["u".into()],
            output_names: vec!["y".into()],
            frozen_states: Vec::new(),
        }
    }

    /// K / (s (s + 1) (s + 2)) in controllable canonical form.
    fn third_order(k: f64) -> LinearModel {
        model(
            &[0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, -2.0, -3.0],
            &[0.0, 0.0, 1.0],
            &[k, 0.0, 0.0],
            0.0,
        )
    }

    #[test]
    fn a_continuous_response_is_its_transfer_function() {
        // Expected: the analytic transfer functions at 50 frequencies, to 1e-9 relative:
        // a lag 3/(s + 3) with feedthrough 0.5, and the oscillator
        // wn^2 / (s^2 + 2 zeta wn s + wn^2) with wn = 2, zeta = 0.1.
        let omega = log_frequencies(0.01, 100.0, 50);
        let lag = model(&[-3.0], &[3.0], &[1.0], 0.5);
        let oscillator = model(&[0.0, 1.0, -4.0, -0.4], &[0.0, 4.0], &[1.0, 0.0], 0.0);
        for (m, exact) in [
            (
                &lag,
                &(|s: Complex<f64>| 3.0 / (s + 3.0) + 0.5) as &dyn Fn(Complex<f64>) -> Complex<f64>,
            ),
            (&oscillator, &|s: Complex<f64>| {
                4.0 / (s * s + 0.4 * s + 4.0)
            }),
        ] {
            let response = m.frequency_response("u", "y", &omega).unwrap();
            for (&w, g) in omega.iter().zip(&response.response) {
                let want = exact(Complex::new(0.0, w));
                assert!(
                    (g - want).norm() <= 1e-9 * want.norm(),
                    "w = {w}: {g} vs {want}"
                );
            }
        }
        // Magnitude and unwrapped phase of the oscillator: -180 degrees well past wn.
        let response = oscillator
            .frequency_response("u", "y", &[0.01, 2.0, 100.0])
            .unwrap();
        let (db, phase) = (response.magnitude_db(), response.phase_deg());
        assert!((db[1] - 20.0 * (1.0f64 / 0.2).log10()).abs() < 1e-9);
        assert!((phase[1] + 90.0).abs() < 1e-9);
        assert!(phase[2] < -179.0 && phase[2] > -180.0);
    }

    #[test]
    fn a_sampled_response_is_the_zoh_discretised_system() {
        // Expected: x' = -a x + a u held over tau: Phi = e^{-a tau}, Gam = 1 - Phi, and
        // G(z) = Gam / (z - Phi) at z = e^{j w tau}, to 1e-9 relative, up to Nyquist.
        let (a, tau) = (2.0f64, 0.1);
        let phi = (-a * tau).exp();
        let sampled = SampledLinearModel {
            tau,
            f: DMatrix::from_element(1, 1, phi),
            g: DMatrix::from_element(1, 1, 1.0 - phi),
            c: DMatrix::from_element(1, 1, 1.0),
            d: DMatrix::zeros(1, 1),
            continuous_states: 1,
            state_names: vec!["x".into()],
            input_names: vec!["u".into()],
            output_names: vec!["y".into()],
            frozen_states: Vec::new(),
        };
        let omega = log_frequencies(0.01, std::f64::consts::PI / tau, 40);
        let response = sampled.frequency_response("u", "y", &omega).unwrap();
        for (&w, g) in omega.iter().zip(&response.response) {
            let z = Complex::from_polar(1.0, w * tau);
            let want = (1.0 - phi) / (z - phi);
            assert!((g - want).norm() <= 1e-9 * want.norm(), "w = {w}");
        }
    }

    #[test]
    fn margins_of_a_third_order_loop() {
        // Expected (by hand): L = 2 / (s (s + 1) (s + 2)). The phase
        // -90 - atan(w) - atan(w/2) is -180 at w = sqrt(2), where |L| = 2/6: gain
        // margin 20 log10(3) = 9.5424 dB. |L| = 1 where w^2 (w^2 + 1) (w^2 + 4) = 4,
        // solved here by bisection; the phase margin is 180 plus the phase there.
        let margins = third_order(2.0).margins("u", "y", 0.01, 100.0).unwrap();
        let wpc = margins.phase_crossover.unwrap();
        assert!((wpc - 2f64.sqrt()).abs() < 1e-9, "{wpc}");
        assert!((margins.gain_margin_db.unwrap() - 20.0 * 3f64.log10()).abs() < 1e-9);
        let (mut lo, mut hi) = (0.1f64, 2.0f64);
        for _ in 0..200 {
            let w = 0.5 * (lo + hi);
            if w * w * (w * w + 1.0) * (w * w + 4.0) < 4.0 {
                lo = w;
            } else {
                hi = w;
            }
        }
        let wgc = 0.5 * (lo + hi);
        let pm = 180.0 - 90.0 - wgc.atan().to_degrees() - (wgc / 2.0).atan().to_degrees();
        assert!((margins.gain_crossover.unwrap() - wgc).abs() < 1e-9);
        assert!(
            (margins.phase_margin_deg.unwrap() - pm).abs() < 1e-7,
            "{margins:?} vs {pm}"
        );
        // A gain of 6 puts the loop at the edge: margin 0 dB.
        let edge = third_order(6.0).margins("u", "y", 0.01, 100.0).unwrap();
        assert!(edge.gain_margin_db.unwrap().abs() < 1e-9);
    }

    #[test]
    fn margins_of_a_sampled_loop_with_a_delay() {
        // Expected (by hand): an integrator held over tau = 0.1 s behind one sample of
        // delay, L(z) = tau / (z (z - 1)). At z = e^{jw tau}, |L| = tau / (2 sin(w tau/2))
        // and the phase is -90 - 1.5 w tau (degrees of w tau in radians): -180 at
        // w = pi / (3 tau), where |L| = tau, a gain margin of 20 dB; |L| = 1 at
        // w = 2 asin(tau / 2) / tau, with a phase margin of 90 - 1.5 w tau there.
        let tau = 0.1;
        let sampled = delayed_integrator(tau);
        let nyquist = std::f64::consts::PI / tau;
        let margins = sampled.margins("u", "y", 0.01, 0.99 * nyquist).unwrap();
        let wpc = std::f64::consts::PI / (3.0 * tau);
        assert!((margins.phase_crossover.unwrap() - wpc).abs() < 1e-9);
        assert!((margins.gain_margin_db.unwrap() - 20.0).abs() < 1e-9);
        let wgc = 2.0 * (tau / 2.0).asin() / tau;
        assert!((margins.gain_crossover.unwrap() - wgc).abs() < 1e-9);
        let pm = 90.0 - (1.5 * wgc * tau).to_degrees();
        assert!(
            (margins.phase_margin_deg.unwrap() - pm).abs() < 1e-7,
            "{margins:?} vs {pm}"
        );
    }

    #[test]
    fn bad_requests_are_errors() {
        let m = third_order(2.0);
        let e = m.frequency_response("v", "y", &[1.0]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "the linear model has no input named `v` (it has: u)"
        );
        // the integrator's pole at s = 0
        let e = m.frequency_response("u", "y", &[0.0]).unwrap_err();
        assert_eq!(e, LinearError::PoleOnAxis { omega: 0.0 });
        let e = m.frequency_response("u", "y", &[f64::NAN]).unwrap_err();
        assert!(matches!(e, LinearError::BadFrequency { .. }));
    }
}
