//! Discrete filters for the estimators: a first-order low-pass and a filtered
//! finite-difference differentiator, per joint, allocation-free after construction.

use nalgebra::DVector;

/// Gain of one step of a first-order low-pass y' = ω_c (u − y) with ω_c = 2π f_c, exact for
/// an input held over the step: y ← y + (1 − e^{−ω_c dt}) (u − y). `None` passes through.
#[inline]
pub fn low_pass_gain(cutoff_hz: Option<f64>, dt: f64) -> f64 {
    match cutoff_hz {
        Some(fc) => 1.0 - (-2.0 * std::f64::consts::PI * fc * dt).exp(),
        None => 1.0,
    }
}

/// d/dt of a sampled vector signal: backward difference, then a first-order low-pass.
/// The first sample gives zero.
#[derive(Clone, Debug)]
pub struct FilteredDerivative {
    cutoff_hz: Option<f64>,
    previous: DVector<f64>,
    output: DVector<f64>,
    primed: bool,
    /// The low-pass gain of the last step length (dt, gain): the period rarely changes, and
    /// the gain costs an exponential.
    gain: (f64, f64),
}

impl FilteredDerivative {
    /// For `n` signals, low-pass cut-off `cutoff_hz` (`None`: raw differences).
    pub fn new(n: usize, cutoff_hz: Option<f64>) -> Self {
        Self {
            cutoff_hz,
            previous: DVector::zeros(n),
            output: DVector::zeros(n),
            primed: false,
            gain: (f64::NAN, 1.0),
        }
    }

    /// Feeds sample `x` taken `dt` after the previous one; returns the filtered derivative.
    pub fn update(&mut self, x: &DVector<f64>, dt: f64) -> &DVector<f64> {
        // The backward difference, the low-pass and the history update in one pass.
        let (x, previous, output) = (
            x.as_slice(),
            self.previous.as_mut_slice(),
            self.output.as_mut_slice(),
        );
        assert_eq!(x.len(), previous.len(), "FilteredDerivative: signal size");
        if self.primed && dt > 0.0 {
            if self.gain.0 != dt {
                self.gain = (dt, low_pass_gain(self.cutoff_hz, dt));
            }
            let alpha = self.gain.1;
            for ((y, p), xi) in output.iter_mut().zip(previous.iter_mut()).zip(x) {
                let raw = (xi - *p) / dt;
                *y += alpha * (raw - *y);
                *p = *xi;
            }
        } else {
            output.fill(0.0);
            previous.copy_from_slice(x);
        }
        self.primed = true;
        &self.output
    }

    /// The last output.
    pub fn output(&self) -> &DVector<f64> {
        &self.output
    }

    /// Forgets the history: the next sample gives zero.
    pub fn reset(&mut self) {
        self.primed = false;
        self.output.fill(0.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A ramp's raw derivative is its slope; the filtered one approaches it as
    /// 1 − e^{−ω_c t} (the step response of the low-pass), checked at one time constant.
    #[test]
    fn ramp_derivative_converges_with_the_filter_time_constant() {
        let dt = 1e-3;
        let fc = 10.0;
        let mut raw = FilteredDerivative::new(1, None);
        let mut filtered = FilteredDerivative::new(1, Some(fc));
        let tau = 1.0 / (2.0 * std::f64::consts::PI * fc);
        let steps = (tau / dt).round() as usize;
        let mut last = 0.0;
        for k in 0..=steps + 1 {
            let x = DVector::from_element(1, 3.0 * k as f64 * dt);
            assert!((raw.update(&x, dt)[0] - if k == 0 { 0.0 } else { 3.0 }).abs() < 1e-9);
            last = filtered.update(&x, dt)[0];
        }
        // steps + 2 samples, the first gives 0: steps + 1 filtered ones, 3 (1 − e^{−ω dt (steps + 1)})
        let expected = 3.0 * (1.0 - (-((steps + 1) as f64) * dt / tau).exp());
        assert!((last - expected).abs() < 1e-9, "{last} vs {expected}");
    }
}
