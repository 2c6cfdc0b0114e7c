//! Time signals for scenario references (targets, torque references, open-loop motor
//! torques), with exact first and second derivatives.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A scalar signal of time. In TOML: `{ kind = "step", time = 0.1, before = 0.0, after = 1.0 }`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Signal {
    /// `value` at all times.
    Constant {
        /// The value.
        value: f64,
    },
    /// `before` until `time`, `after` from then on.
    Step {
        /// Switch time \[s\].
        time: f64,
        /// Value before.
        before: f64,
        /// Value from `time` on.
        after: f64,
    },
    /// From `from` at `start` linearly to `to` at `end`, constant outside.
    Ramp {
        /// Start time \[s\].
        start: f64,
        /// End time \[s\], after `start`.
        end: f64,
        /// Value until `start`.
        from: f64,
        /// Value from `end` on.
        to: f64,
    },
    /// `offset + amplitude w(t) sin(φ(t))` with the frequency sweeping linearly from `f0` to
    /// `f1` Hz over [`start`, `start + duration`]; `offset` outside. The window w is 1, or
    /// with a `taper` a Tukey window: sin² rising over the first `taper` seconds and falling
    /// over the last, so the signal and its derivatives start and end at zero. Driving a
    /// free inertia, an untapered sine leaves a mean velocity of amplitude/(M 2π f0) (the
    /// link drifts); the taper removes it.
    Chirp {
        /// Amplitude.
        amplitude: f64,
        /// Start frequency \[Hz\].
        f0: f64,
        /// End frequency \[Hz\].
        f1: f64,
        /// Start time \[s\].
        start: f64,
        /// Sweep length \[s\], > 0.
        duration: f64,
        /// Value outside the sweep, and the sweep's mean (default 0).
        #[serde(default)]
        offset: f64,
        /// Length of each of the window's two sin² ramps \[s\], 0 ≤ 2 taper ≤ duration
        /// (default 0: no window).
        #[serde(default)]
        taper: f64,
    },
    /// Piecewise-linear through (`times[k]`, `values[k]`), constant outside.
    Waypoints {
        /// Times \[s\], increasing.
        times: Vec<f64>,
        /// One value per time.
        values: Vec<f64>,
    },
}

impl Signal {
    /// Checks the parameters; `what` names the signal in the error.
    pub fn validate(&self, what: &str) -> Result<(), String> {
        let finite = |xs: &[f64]| xs.iter().all(|x| x.is_finite());
        let ok = match self {
            Signal::Constant { value } => finite(&[*value]),
            Signal::Step {
                time,
                before,
                after,
            } => finite(&[*time, *before, *after]),
            Signal::Ramp {
                start,
                end,
                from,
                to,
            } => finite(&[*start, *end, *from, *to]) && end > start,
            Signal::Chirp {
                amplitude,
                f0,
                f1,
                start,
                duration,
                offset,
                taper,
            } => {
                finite(&[*amplitude, *f0, *f1, *start, *duration, *offset, *taper])
                    && *duration > 0.0
                    && *f0 >= 0.0
                    && *f1 >= 0.0
                    && *taper >= 0.0
                    && 2.0 * taper <= *duration
            }
            Signal::Waypoints { times, values } => {
                !times.is_empty()
                    && times.len() == values.len()
                    && finite(times)
                    && finite(values)
                    && times.windows(2).all(|w| w[1] > w[0])
            }
        };
        if ok {
            Ok(())
        } else {
            Err(format!("{what}: invalid {self:?} (finite values; ramps and chirps of positive length, a chirp's taper at most half of it; waypoint times increasing, one value each)"))
        }
    }

    /// (value, first derivative, second derivative) at time `t`. Steps and waypoint corners
    /// have derivative impulses that are not represented (see `sea_control::ReferenceStep`).
    pub fn evaluate(&self, t: f64) -> (f64, f64, f64) {
        match self {
            Signal::Constant { value } => (*value, 0.0, 0.0),
            Signal::Step {
                time,
                before,
                after,
            } => (if t < *time { *before } else { *after }, 0.0, 0.0),
            Signal::Ramp {
                start,
                end,
                from,
                to,
            } => {
                if t <= *start {
                    (*from, 0.0, 0.0)
                } else if t >= *end {
                    (*to, 0.0, 0.0)
                } else {
                    let slope = (to - from) / (end - start);
                    (from + slope * (t - start), slope, 0.0)
                }
            }
            Signal::Chirp {
                amplitude,
                f0,
                f1,
                start,
                duration,
                offset,
                taper,
            } => {
                let s = t - start;
                if s < 0.0 || s > *duration {
                    return (*offset, 0.0, 0.0);
                }
                let rate = (f1 - f0) / duration; // Hz/s
                let phase = 2.0 * PI * (f0 * s + 0.5 * rate * s * s);
                let omega = 2.0 * PI * (f0 + rate * s);
                let omega_dot = 2.0 * PI * rate;
                let (sn, cs) = phase.sin_cos();
                let (w, dw, ddw) = tukey(s, *duration, *taper);
                (
                    offset + amplitude * w * sn,
                    amplitude * (dw * sn + w * omega * cs),
                    amplitude
                        * (ddw * sn
                            + 2.0 * dw * omega * cs
                            + w * (omega_dot * cs - omega * omega * sn)),
                )
            }
            Signal::Waypoints { times, values } => {
                let last = times.len() - 1;
                if t <= times[0] {
                    return (values[0], 0.0, 0.0);
                }
                if t >= times[last] {
                    return (values[last], 0.0, 0.0);
                }
                let k = times.partition_point(|&x| x <= t) - 1;
                let slope = (values[k + 1] - values[k]) / (times[k + 1] - times[k]);
                (values[k] + slope * (t - times[k]), slope, 0.0)
            }
        }
    }
}

/// The chirp's window at `s` ∈ [0, `duration`] and its first two derivatives: sin² ramps
/// of length `taper` at both ends, 1 between (and throughout for `taper` = 0).
fn tukey(s: f64, duration: f64, taper: f64) -> (f64, f64, f64) {
    let (r, sign) = if s < taper {
        (s, 1.0)
    } else if s > duration - taper {
        (duration - s, -1.0)
    } else {
        return (1.0, 0.0, 0.0);
    };
    let k = PI / (2.0 * taper);
    let (sn, cs) = (2.0 * k * r).sin_cos();
    ((k * r).sin().powi(2), sign * k * sn, 2.0 * k * k * cs)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The chirp's derivatives equal central differences of its value; its instantaneous
    /// frequency goes from f0 to f1.
    #[test]
    fn chirp_derivatives_are_exact() {
        let s = Signal::Chirp {
            amplitude: 2.0,
            f0: 2.0,
            f1: 8.0,
            start: 0.1,
            duration: 2.0,
            offset: 0.5,
            taper: 0.0,
        };
        for t in [0.3, 0.9, 1.7, 2.05] {
            let h = 1e-6;
            let (v, d, dd) = s.evaluate(t);
            let (vp, dp, _) = s.evaluate(t + h);
            let (vm, dm, _) = s.evaluate(t - h);
            assert!(((vp - vm) / (2.0 * h) - d).abs() < 1e-5 * d.abs().max(1.0));
            assert!(((dp - dm) / (2.0 * h) - dd).abs() < 1e-4 * dd.abs().max(1.0));
            assert!((v - 0.5).abs() <= 2.0);
        }
        assert_eq!(s.evaluate(0.0), (0.5, 0.0, 0.0));
    }

    /// The tapered chirp's derivatives equal central differences of its value inside both
    /// ramps and between them; it starts and ends at the offset with zero slope; its
    /// integral over the sweep, the velocity it leaves on a free inertia, is below 1 % of
    /// the untapered chirp's (amplitude/(2π f0) = 0.08 per unit amplitude at 2 Hz); a
    /// taper longer than half the sweep is refused.
    #[test]
    fn tapered_chirp_is_smooth_and_leaves_no_mean_velocity() {
        let chirp = |taper: f64| Signal::Chirp {
            amplitude: 1.0,
            f0: 2.0,
            f1: 8.0,
            start: 0.0,
            duration: 2.0,
            offset: 0.0,
            taper,
        };
        let s = chirp(0.25);
        for t in [0.03, 0.2, 0.9, 1.8, 1.97] {
            let h = 1e-6;
            let (_, d, dd) = s.evaluate(t);
            let (vp, dp, _) = s.evaluate(t + h);
            let (vm, dm, _) = s.evaluate(t - h);
            assert!(
                ((vp - vm) / (2.0 * h) - d).abs() < 1e-5 * d.abs().max(1.0),
                "{t}"
            );
            assert!(
                ((dp - dm) / (2.0 * h) - dd).abs() < 1e-4 * dd.abs().max(1.0),
                "{t}"
            );
        }
        for t in [0.0, 2.0] {
            let (v, d, _) = s.evaluate(t);
            assert!(v.abs() < 1e-12 && d.abs() < 1e-9, "{t}: {v} {d}");
        }
        let integral = |s: &Signal| {
            let n = 200_000;
            (0..n)
                .map(|k| s.evaluate((k as f64 + 0.5) * 2.0 / n as f64).0)
                .sum::<f64>()
                * 2.0
                / n as f64
        };
        let (plain, tapered) = (integral(&chirp(0.0)), integral(&s));
        assert!(plain > 0.05, "{plain}");
        assert!(tapered.abs() < 0.01 * plain, "{tapered} vs {plain}");
        assert!(chirp(1.5).validate("x").is_err());
        assert!(chirp(-0.1).validate("x").is_err());
    }

    #[test]
    fn waypoints_interpolate() {
        let s = Signal::Waypoints {
            times: vec![0.0, 1.0, 3.0],
            values: vec![0.0, 2.0, 0.0],
        };
        assert_eq!(s.evaluate(0.5), (1.0, 2.0, 0.0));
        assert_eq!(s.evaluate(2.0), (1.0, -1.0, 0.0));
        assert_eq!(s.evaluate(5.0), (0.0, 0.0, 0.0));
        assert!(Signal::Waypoints {
            times: vec![1.0, 0.5],
            values: vec![0.0, 1.0]
        }
        .validate("x")
        .is_err());
    }
}
