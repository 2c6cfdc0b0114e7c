//! The control and physics rates of a run and what they allow: whole physics steps per
//! control period, whole control periods per run, and bounded step counts.

use crate::error::SimError;

/// The highest physics rate accepted \[Hz\] (a step of 0.1 µs): beyond it a run of any
/// useful length takes days, and a typo such as `1e300` would never end.
pub const MAX_PHYSICS_HZ: f64 = 1e7;

/// The most physics steps one run may take (2⁵³: step indices stay exact in f64).
pub const MAX_PHYSICS_STEPS: f64 = 9_007_199_254_740_992.0;

/// Control and physics rates. The physics rate must be a whole multiple of the control
/// rate (defaults 1 kHz and 10 kHz) and at most [`MAX_PHYSICS_HZ`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rates {
    /// Control rate \[Hz\].
    pub control_hz: f64,
    /// Physics rate \[Hz\].
    pub physics_hz: f64,
}

impl Default for Rates {
    fn default() -> Self {
        Self {
            control_hz: 1000.0,
            physics_hz: 10_000.0,
        }
    }
}

fn invalid(field: &str, reason: String) -> SimError {
    SimError::InvalidConfig {
        field: field.into(),
        reason,
    }
}

impl Rates {
    /// Physics steps per control step, checked: both rates positive and finite, the
    /// physics rate at most [`MAX_PHYSICS_HZ`] and a whole multiple (≥ 1) of the control
    /// rate.
    pub fn substeps(&self) -> Result<usize, SimError> {
        let (control, physics) = (self.control_hz, self.physics_hz);
        if !(control.is_finite() && control > 0.0) {
            return Err(invalid(
                "rates.control_hz",
                format!("must be positive and finite, got {control}"),
            ));
        }
        if !(physics.is_finite() && physics > 0.0 && physics <= MAX_PHYSICS_HZ) {
            return Err(invalid(
                "rates.physics_hz",
                format!("must be positive and at most {MAX_PHYSICS_HZ:e} Hz, got {physics}"),
            ));
        }
        let ratio = physics / control;
        let substeps = ratio.round();
        if !(substeps >= 1.0 && (ratio - substeps).abs() < 1e-9 * substeps) {
            return Err(invalid(
                "rates",
                format!(
                    "physics_hz ({physics}) must be a whole multiple (≥ 1) of control_hz \
                     ({control})"
                ),
            ));
        }
        Ok(substeps as usize)
    }

    /// The control period \[s\].
    pub fn control_period(&self) -> f64 {
        1.0 / self.control_hz
    }

    /// The number of control periods in a run of `duration` seconds: the duration must be
    /// a whole number (≥ 1) of control periods (to 1e-9 relative), so that the run ends
    /// exactly at `duration`, and the run must take at most [`MAX_PHYSICS_STEPS`] physics
    /// steps. The run records one row per period boundary, `periods + 1` rows from t = 0
    /// to t = `duration`.
    pub fn periods(&self, duration: f64) -> Result<u64, SimError> {
        let substeps = self.substeps()?;
        if !(duration.is_finite() && duration > 0.0) {
            return Err(invalid(
                "duration",
                format!("must be positive and finite, got {duration} s"),
            ));
        }
        let period = self.control_period();
        let ratio = duration * self.control_hz;
        let periods = ratio.round();
        if ratio < 1.0 - 1e-9 {
            return Err(invalid(
                "duration",
                format!(
                    "{duration} s is shorter than one control period ({period} s at \
                     control_hz = {})",
                    self.control_hz
                ),
            ));
        }
        if (ratio - periods).abs() > 1e-9 * periods {
            let below = ratio.floor() * period;
            let above = ratio.ceil() * period;
            return Err(invalid(
                "duration",
                format!(
                    "{duration} s is not a whole number of control periods ({period} s at \
                     control_hz = {}); the nearest durations that are: {below} s and {above} s",
                    self.control_hz
                ),
            ));
        }
        if periods * substeps as f64 > MAX_PHYSICS_STEPS {
            return Err(invalid(
                "duration",
                format!(
                    "{duration} s at physics_hz = {} is {:e} physics steps, more than the \
                     {MAX_PHYSICS_STEPS:e} a run may take",
                    self.physics_hz,
                    periods * substeps as f64
                ),
            ));
        }
        Ok(periods as u64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field(e: SimError) -> String {
        match e {
            SimError::InvalidConfig { field, reason } => format!("{field}: {reason}"),
            other => panic!("expected InvalidConfig, got {other}"),
        }
    }

    /// The default rates give 10 substeps and 1000 periods per second; durations that are
    /// not whole periods, shorter than one period, or runs with more steps than allowed
    /// are errors naming the setting, as are absurd physics rates (which would hang).
    #[test]
    fn rates_and_durations_are_checked() {
        let r = Rates::default();
        assert_eq!(r.substeps().unwrap(), 10);
        assert_eq!(r.periods(1.0).unwrap(), 1000);
        assert_eq!(r.periods(0.3).unwrap(), 300);
        let half = Rates {
            control_hz: 0.5,
            physics_hz: 5.0,
        };
        let e = field(half.periods(1.0).unwrap_err());
        assert!(e.contains("shorter than one control period"), "{e}");
        let e = field(r.periods(0.0105).unwrap_err());
        assert!(
            e.starts_with("duration") && e.contains("0.01 s and 0.011"),
            "{e}"
        );
        assert!(field(r.periods(1e-9).unwrap_err()).contains("shorter"));
        for hz in [1e300, f64::INFINITY, 0.0, -1.0, f64::NAN] {
            let e = field(
                Rates {
                    control_hz: 1000.0,
                    physics_hz: hz,
                }
                .substeps()
                .unwrap_err(),
            );
            assert!(e.starts_with("rates.physics_hz"), "{e}");
        }
        let fast = Rates {
            control_hz: 1e6,
            physics_hz: 1e7,
        };
        let e = field(fast.periods(1e10).unwrap_err());
        assert!(e.contains("physics steps"), "{e}");
        assert!(field(
            Rates {
                control_hz: 1000.0,
                physics_hz: 1500.0
            }
            .substeps()
            .unwrap_err()
        )
        .contains("whole multiple"));
    }
}
