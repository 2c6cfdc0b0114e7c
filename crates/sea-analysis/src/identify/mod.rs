//! Identification of each joint's SEA parameters from a log (see the crate docs).
//!
//! The model is the simulator's, per joint i (uncoupled actuators):
//!
//! ```text
//! motor side  B θ̈ + τ_j = τ_m + τ_f(θ̇)                                    (25)
//!             τ_f = −[τ_c + (τ_s − τ_c) e^{−(θ̇/ω_s)²}] tanh(θ̇/ω_ε) − b θ̇
//! coupling    τ_j = K_j (θ − q) + D_j (θ̇ − q̇)                             (27)
//! link side   [M(q) q̈ + C(q, q̇) q̇ + g(q)]_i + D_l q̇_i = τ_j              (22)
//! ```
//!
//! For a fixed Stribeck velocity ω_s every equation is linear in the parameters. With τ_j
//! measured, three separate fits per joint:
//! - the coupling: τ_j on (θ − q, θ̇ − q̇) → K_j, D_j;
//! - the motor side: τ_m − τ_j on (θ̈, s, e s, θ̇) with s = tanh(θ̇/ω_ε), e = e^{−(θ̇/ω_s)²}
//!   → B, τ_c, τ_s − τ_c, b;
//! - the link side: τ_j − [M q̈ + C q̇ + g]_i on q̇ → D_l, the rigid-body terms from the URDF
//!   (sea-dynamics' RNEA at the logged q, q̇, q̈).
//!
//! Without τ_j the coupling is eliminated: the motor side τ_m on (θ̈, s, e s, θ̇, θ − q,
//! θ̇ − q̇) and the link side [M q̈ + C q̇ + g]_i on (θ − q, θ̇ − q̇, −q̇) are fitted together
//! (shared K_j, D_j), each equation's rows weighted by the inverse of its residual RMS from
//! a first, unweighted pass.
//!
//! ω_s is found by a one-dimensional search (a logarithmic grid, then golden-section
//! refinement of the motor-side residual); its interval comes from the linearisation
//! (the column ∂(τ_s − τ_c) e s/∂ω_s added to the final regression).
//!
//! **Signals.** Velocities not logged are central differences of the positions, and
//! accelerations central differences of the velocities (second differences of the
//! positions when the velocity is not logged); every term of each equation is then
//! filtered with the same zero-phase low-pass ([`IdentifyOptions::cutoff_hz`]), which
//! changes no parameter (see [`signal`]). The nonlinear terms (friction, rigid-body
//! dynamics) are evaluated on the raw signals — the friction's s and e on the filtered
//! θ̇, since a sign of sensor noise is no friction — and filtered afterwards. Left out of
//! the fits: the first and last [`edge_samples`] (the filter's start-up), and from the
//! motor-side fit the samples where |θ̇| < [`IdentifyOptions::min_motor_speed`] and their
//! neighbours within the filter's reach: at rest friction is anything up to the breakaway
//! torque (stick), a value no sliding law gives.
//!
//! **What is not fitted.** Coupled (matrix) K_j, D_j, B; the motor torque limit and the end
//! stops (the spec's starting guess keeps them); external torques (the log should have no
//! contact) and stick itself (see above).

mod least_squares;
pub mod log;
mod signal;

use crate::error::IdentifyError;
use crate::identify::least_squares::{fit, LinearFit, NotExcited};
use crate::identify::log::JointLog;
use crate::identify::signal::{derivative, second_derivative, ZeroPhaseLowPass};
use nalgebra::DVector;
use sea_dynamics::{rnea, FrictionSpec, Model, SeaSpec, Workspace};
use serde::Serialize;

/// Settings of [`identify`].
#[derive(Clone, Debug, PartialEq)]
pub struct IdentifyOptions {
    /// Cutoff \[Hz\] of the zero-phase low-pass applied to every equation; `None`: a
    /// twentieth of the sample rate (50 Hz at 1 kHz). Must lie above the band the log
    /// excites and below the Nyquist frequency.
    pub cutoff_hz: Option<f64>,
    /// Motor speed [rad/s] below which samples leave the motor-side fit (stick, see the
    /// module docs). Default 0.01 rad/s.
    pub min_motor_speed: f64,
    /// ω_ε of the friction law's tanh [rad/s], as the simulator uses it (default
    /// [`sea_sim::DEFAULT_REGULARIZATION_VELOCITY`]).
    pub friction_regularization: f64,
    /// Fit the Stribeck term (τ_s − τ_c, ω_s); without, τ_s = τ_c and ω_s = 0.
    pub stribeck: bool,
    /// The logged τ_m is the command held over the following sample (a zero-order hold:
    /// run.csv, and most real-time loops, log the command computed at t_k and applied on
    /// [t_k, t_k+1)). The motion differenced about t_k then saw the mean of the commands
    /// of k − 1 and k, which is what the fit uses; regressing on the command of k alone
    /// would shift τ_m by half a sample against θ̈ (a phase error that leaks into the
    /// velocity terms: −11 % on τ_c and +9 % on b on the rig's chirp). Default true.
    pub motor_torque_held: bool,
}

impl Default for IdentifyOptions {
    fn default() -> Self {
        Self {
            cutoff_hz: None,
            min_motor_speed: 0.01,
            friction_regularization: sea_sim::DEFAULT_REGULARIZATION_VELOCITY,
            stribeck: true,
            motor_torque_held: true,
        }
    }
}

/// A fitted value and the half-width of its 95 % confidence interval.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Estimate {
    /// The value (clamped to 0 where a negative estimate lies within its interval of 0).
    pub value: f64,
    /// Half-width of the 95 % interval (value ± half_width).
    pub half_width: f64,
}

/// How well one equation of one joint fits.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FitResidual {
    /// "coupling (27)", "motor side (25)" or "link side (22)" (or the combined fit).
    pub equation: &'static str,
    /// RMS of the residual [N·m], after the low-pass.
    pub residual_rms: f64,
    /// RMS of the fitted torque [N·m]: the residual relative to it is the unexplained part.
    pub target_rms: f64,
    /// Samples used.
    pub samples: usize,
}

/// The parameters of one joint.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JointIdentification {
    /// The joint.
    pub joint: String,
    /// K_j [N·m/rad].
    pub stiffness: Estimate,
    /// D_j [N·m·s/rad].
    pub damping: Estimate,
    /// B [kg·m²].
    pub motor_inertia: Estimate,
    /// D_l [N·m·s/rad].
    pub link_damping: Estimate,
    /// τ_c [N·m].
    pub coulomb: Estimate,
    /// τ_s [N·m].
    pub static_friction: Estimate,
    /// ω_s [rad/s]; `None` without a Stribeck term (not asked for, or not significant).
    pub stribeck_velocity: Option<Estimate>,
    /// b [N·m·s/rad].
    pub viscous: Estimate,
    /// One entry per fitted equation.
    pub residuals: Vec<FitResidual>,
    /// What the fit decided on its own (a clamped value, a dropped term).
    pub notes: Vec<String>,
}

/// The result of [`identify`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Identification {
    /// Per joint, in the log's order.
    pub joints: Vec<JointIdentification>,
    /// The log's sample step \[s\].
    pub sample_step: f64,
    /// The low-pass cutoff used \[Hz\].
    pub cutoff_hz: f64,
    /// Whether τ_j was read from the log (three fits) or eliminated (one combined fit).
    pub joint_torque_measured: bool,
    /// Whether the velocities were read from the log (else differentiated).
    pub velocities_logged: bool,
}

/// Samples left out at each end of the log: ten time constants of the low-pass's
/// start-up transient (its poles decay as e^{−ζ ω_c t}, ζ = 1/√2, ω_c = 2π f_c), after
/// which less than 5·10⁻⁵ of it is left.
pub fn edge_samples(cutoff_hz: f64, step: f64) -> usize {
    let time_constant =
        1.0 / (std::f64::consts::FRAC_1_SQRT_2 * 2.0 * std::f64::consts::PI * cutoff_hz);
    (10.0 * time_constant / step).ceil() as usize
}

/// The smallest RMS of a difference regressor, relative to the signals it is formed from,
/// that counts as signal (double rounding is 1e-16; real excitation is 1e-6 and more).
pub const RESOLUTION: f64 = 1e-9;

/// The fewest samples a fit uses (after the edges and, on the motor side, stick are left
/// out).
pub const MIN_SAMPLES: usize = 200;

/// Identifies every joint of `log` (see the module docs). `model` gives the link-side
/// dynamics; its joints must be the log's, in order.
pub fn identify(
    model: &Model,
    log: &JointLog,
    options: &IdentifyOptions,
) -> Result<Identification, IdentifyError> {
    let model_joints: Vec<&str> = model.joint_names().collect();
    if model.is_floating()
        || model_joints != log.joints.iter().map(String::as_str).collect::<Vec<_>>()
    {
        return Err(IdentifyError::Joint {
            joint: log.joints.join(", "),
            reason: format!(
                "the log's joints must be the fixed-base model's, in order ({})",
                model_joints.join(", ")
            ),
        });
    }
    let h = log.step();
    let cutoff = options.cutoff_hz.unwrap_or(0.05 / h);
    if !(cutoff > 0.0 && cutoff < 0.5 / h) {
        return Err(IdentifyError::InvalidOption {
            option: "cutoff_hz",
            reason: format!(
                "{cutoff} Hz must be positive and below the Nyquist frequency {} Hz",
                0.5 / h
            ),
        });
    }
    for (option, value) in [
        ("min_motor_speed", options.min_motor_speed),
        ("friction_regularization", options.friction_regularization),
    ] {
        if !(value > 0.0 && value.is_finite()) {
            return Err(IdentifyError::InvalidOption {
                option,
                reason: format!("{value} must be positive and finite"),
            });
        }
    }
    let edge = edge_samples(cutoff, h);
    if log.len() < 2 * edge + MIN_SAMPLES {
        return Err(IdentifyError::TooShort {
            rows: log.len(),
            needed: 2 * edge + MIN_SAMPLES,
            detail: format!(" ({edge} at each end are the {cutoff} Hz filter's start-up)"),
        });
    }
    let filter = ZeroPhaseLowPass::new(cutoff, h);
    let signals = Signals::new(log, h);
    let link_torque = link_side_torque(model, &signals)?;
    let joints = (0..log.joints.len())
        .map(|i| {
            JointFit {
                joint: &log.joints[i],
                signals: &signals,
                i,
                link_torque: &link_torque[i],
                joint_torque: log.joint_torque.as_ref().map(|t| t[i].as_slice()),
                filter: &filter,
                edge,
                options,
            }
            .run()
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Identification {
        joints,
        sample_step: h,
        cutoff_hz: cutoff,
        joint_torque_measured: log.joint_torque.is_some(),
        velocities_logged: log.motor_velocity.is_some() && log.link_velocity.is_some(),
    })
}

/// Positions, velocities and accelerations per joint (raw: logged or differentiated).
struct Signals<'a> {
    log: &'a JointLog,
    motor_velocity: Vec<Vec<f64>>,
    link_velocity: Vec<Vec<f64>>,
    motor_acceleration: Vec<Vec<f64>>,
    link_acceleration: Vec<Vec<f64>>,
}

impl<'a> Signals<'a> {
    fn new(log: &'a JointLog, h: f64) -> Self {
        let rates = |position: &[Vec<f64>], velocity: &Option<Vec<Vec<f64>>>| {
            let v = match velocity {
                Some(v) => v.clone(),
                None => position.iter().map(|x| derivative(x, h)).collect(),
            };
            let a = match velocity {
                Some(v) => v.iter().map(|x| derivative(x, h)).collect(),
                None => position.iter().map(|x| second_derivative(x, h)).collect(),
            };
            (v, a)
        };
        let (motor_velocity, motor_acceleration) = rates(&log.motor_position, &log.motor_velocity);
        let (link_velocity, link_acceleration) = rates(&log.link_position, &log.link_velocity);
        Self {
            log,
            motor_velocity,
            link_velocity,
            motor_acceleration,
            link_acceleration,
        }
    }
}

/// [M(q) q̈ + C q̇ + g]_i per joint over the log (RNEA at each sample).
fn link_side_torque(model: &Model, s: &Signals) -> Result<Vec<Vec<f64>>, IdentifyError> {
    let (n, samples) = (s.log.joints.len(), s.log.len());
    let mut ws = Workspace::new(model);
    let mut out = vec![Vec::with_capacity(samples); n];
    let (mut q, mut v, mut a) = (DVector::zeros(n), DVector::zeros(n), DVector::zeros(n));
    for k in 0..samples {
        for i in 0..n {
            q[i] = s.log.link_position[i][k];
            v[i] = s.link_velocity[i][k];
            a[i] = s.link_acceleration[i][k];
        }
        let tau =
            rnea(model, &mut ws, &q, &v, &a).map_err(|e| IdentifyError::Dynamics(e.to_string()))?;
        for (i, column) in out.iter_mut().enumerate() {
            if !tau[i].is_finite() {
                return Err(IdentifyError::Dynamics(format!(
                    "the rigid-body torque of joint '{}' is not finite at row {}",
                    s.log.joints[i],
                    k + 1
                )));
            }
            column.push(tau[i]);
        }
    }
    Ok(out)
}

/// One joint's fits.
struct JointFit<'a> {
    joint: &'a str,
    signals: &'a Signals<'a>,
    i: usize,
    link_torque: &'a [f64],
    joint_torque: Option<&'a [f64]>,
    filter: &'a ZeroPhaseLowPass,
    edge: usize,
    options: &'a IdentifyOptions,
}

/// Regressors of one equation: filtered columns and target, over the rows kept.
struct Equation {
    columns: Vec<Vec<f64>>,
    target: Vec<f64>,
}

impl Equation {
    fn new(filter: &ZeroPhaseLowPass, rows: &[usize], columns: &[&[f64]], target: &[f64]) -> Self {
        let take = |x: &[f64]| {
            let y = filter.apply(x);
            rows.iter().map(|&k| y[k]).collect::<Vec<f64>>()
        };
        Self {
            columns: columns.iter().map(|c| take(c)).collect(),
            target: take(target),
        }
    }
}

/// Parameter names of the motor-side regression, in column order.
const MOTOR: [&str; 4] = [
    "B (motor inertia)",
    "τ_c (Coulomb friction)",
    "τ_s − τ_c (Stribeck excess)",
    "b (viscous friction)",
];
const COUPLING: [&str; 2] = ["K_j (stiffness)", "D_j (damping)"];
const LINK: &str = "D_l (link damping)";

impl JointFit<'_> {
    fn run(&self) -> Result<JointIdentification, IdentifyError> {
        let log = self.signals.log;
        let (i, n) = (self.i, log.len());
        let theta = &log.motor_position[i];
        let q = &log.link_position[i];
        let theta_dot = &self.signals.motor_velocity[i];
        let q_dot = &self.signals.link_velocity[i];
        let deflection: Vec<f64> = theta.iter().zip(q).map(|(a, b)| a - b).collect();
        let deflection_rate: Vec<f64> = theta_dot.iter().zip(q_dot).map(|(a, b)| a - b).collect();
        let all: Vec<usize> = (self.edge..n - self.edge).collect();
        let sliding = self.sliding_rows(theta_dot)?;
        let rms =
            |x: &[f64]| (all.iter().map(|&k| x[k] * x[k]).sum::<f64>() / all.len() as f64).sqrt();
        let h = log.step();
        for (parameter, column, reference) in [
            (COUPLING[0], deflection.as_slice(), rms(theta) + rms(q)),
            (
                COUPLING[1],
                deflection_rate.as_slice(),
                rms(theta_dot) + rms(q_dot),
            ),
            (
                MOTOR[0],
                self.signals.motor_acceleration[i].as_slice(),
                rms(theta_dot) / h,
            ),
        ] {
            self.check_resolved(parameter, rms(column), reference)?;
        }
        let speed = self.filter.apply(theta_dot);
        let tau_m = &if self.options.motor_torque_held {
            let logged = &log.motor_torque[i];
            (0..n)
                .map(|k| 0.5 * (logged[k.saturating_sub(1)] + logged[k]))
                .collect()
        } else {
            log.motor_torque[i].clone()
        };
        let mut notes = Vec::new();
        let mut residuals = Vec::new();
        let friction = Friction::new(&speed, self.options.friction_regularization);
        let motor_columns = |stribeck: Option<f64>| -> Vec<Vec<f64>> {
            let mut c = vec![
                self.signals.motor_acceleration[i].clone(),
                friction.sign.clone(),
            ];
            if let Some(ws) = stribeck {
                c.push(friction.stribeck(ws));
            }
            c.push(theta_dot.clone());
            c
        };
        let fitted = match self.joint_torque {
            Some(tau_j) => {
                let coupling =
                    Equation::new(self.filter, &all, &[&deflection, &deflection_rate], tau_j);
                let coupling_fit = self.solve(&coupling, &COUPLING)?;
                residuals.push(residual("coupling (27)", &coupling_fit));
                let motor_target: Vec<f64> = tau_m.iter().zip(tau_j).map(|(m, j)| m - j).collect();
                let (stribeck, motor_fit) =
                    self.motor_fit(&sliding, &motor_target, &motor_columns, &[], &mut notes)?;
                residuals.push(residual("motor side (25)", &motor_fit));
                let link_target: Vec<f64> = tau_j
                    .iter()
                    .zip(self.link_torque)
                    .map(|(j, l)| j - l)
                    .collect();
                let link = Equation::new(self.filter, &all, &[q_dot], &link_target);
                let link_fit = self.solve(&link, &[LINK])?;
                residuals.push(residual("link side (22)", &link_fit));
                Fitted::from_parts(&coupling_fit, &motor_fit, stribeck, &link_fit)
            }
            None => {
                let extra: [&[f64]; 2] = [&deflection, &deflection_rate];
                let (stribeck, fit_all) = self.combined_fit(
                    &all,
                    &sliding,
                    tau_m,
                    &motor_columns,
                    &extra,
                    q_dot,
                    &mut notes,
                    &mut residuals,
                )?;
                Fitted::from_combined(&fit_all, stribeck)
            }
        };
        self.finish(fitted, residuals, notes)
    }

    /// Rows of the motor-side fit: inside the edges, |θ̇| (filtered) at least the minimum
    /// speed, and no slower sample within the filter's reach.
    fn sliding_rows(&self, theta_dot: &[f64]) -> Result<Vec<usize>, IdentifyError> {
        let n = theta_dot.len();
        let speed = self.filter.apply(theta_dot);
        let reach = self.edge / 2;
        // slow[k]: slow samples among the first k (a prefix count), so that a window's
        // count is one subtraction.
        let mut slow = vec![0usize; n + 1];
        for (k, v) in speed.iter().enumerate() {
            slow[k + 1] = slow[k] + usize::from(v.abs() < self.options.min_motor_speed);
        }
        let stick = |k: usize| slow[(k + reach + 1).min(n)] > slow[k.saturating_sub(reach)];
        let rows: Vec<usize> = (self.edge..n - self.edge).filter(|&k| !stick(k)).collect();
        if rows.len() < MIN_SAMPLES {
            return Err(IdentifyError::TooShort {
                rows: rows.len(),
                needed: MIN_SAMPLES,
                detail: format!(
                    " with the motor of joint '{}' moving faster than {} rad/s",
                    self.joint, self.options.min_motor_speed
                ),
            });
        }
        Ok(rows)
    }

    /// A regressor formed by differences (θ − q, θ̇ − q̇, θ̈) whose RMS is below
    /// [`RESOLUTION`] times that of what it is formed from is rounding, not signal: its
    /// parameter is not excited (scaling it to unit RMS in the fit would hide that).
    fn check_resolved(
        &self,
        parameter: &str,
        rms: f64,
        reference: f64,
    ) -> Result<(), IdentifyError> {
        if rms > RESOLUTION * reference {
            return Ok(());
        }
        Err(IdentifyError::NotExcited {
            joint: self.joint.to_string(),
            parameter: parameter.to_string(),
            reason: format!(
                "its regressor's RMS {rms:.1e} is below {RESOLUTION:.0e} of the signals it is formed from ({reference:.1e}): rounding, not signal"
            ),
        })
    }

    fn solve(&self, equation: &Equation, names: &[&str]) -> Result<LinearFit, IdentifyError> {
        fit(&equation.columns, &equation.target).map_err(|e| self.not_excited(e, names))
    }

    fn not_excited(&self, e: NotExcited, names: &[&str]) -> IdentifyError {
        IdentifyError::NotExcited {
            joint: self.joint.to_string(),
            parameter: names.get(e.parameter).unwrap_or(&"a parameter").to_string(),
            reason: e.reason,
        }
    }

    /// The motor side with τ_j known: the ω_s search, then the final fit (with the ω_s
    /// column for its interval).
    fn motor_fit(
        &self,
        rows: &[usize],
        target: &[f64],
        columns: &dyn Fn(Option<f64>) -> Vec<Vec<f64>>,
        extra: &[&[f64]],
        notes: &mut Vec<String>,
    ) -> Result<(Option<(f64, f64)>, LinearFit), IdentifyError> {
        let names: Vec<&str> = MOTOR.iter().copied().chain(COUPLING).collect();
        let build = |stribeck: Option<f64>| {
            let mut c = columns(stribeck);
            c.extend(extra.iter().map(|x| x.to_vec()));
            let refs: Vec<&[f64]> = c.iter().map(Vec::as_slice).collect();
            Equation::new(self.filter, rows, &refs, target)
        };
        let plain_names: Vec<&str> = names.iter().copied().filter(|n| *n != MOTOR[2]).collect();
        if !self.options.stribeck {
            return Ok((None, self.solve(&build(None), &plain_names)?));
        }
        let sse = |ws: f64| -> Option<f64> {
            let equation = build(Some(ws));
            fit(&equation.columns, &equation.target)
                .ok()
                .map(|f| f.residual_sum_of_squares())
        };
        let Some(ws) = self.search_stribeck(rows, &sse) else {
            notes.push("no Stribeck velocity improves the motor-side fit: τ_s = τ_c".into());
            return Ok((None, self.solve(&build(None), &plain_names)?));
        };
        let f = self.solve(&build(Some(ws)), &names)?;
        let excess = (f.coefficients[2], f.half_width(2));
        if excess.0 <= excess.1 {
            notes.push(format!(
                "the Stribeck excess τ_s − τ_c = {:.3e} ± {:.1e} N·m is not significant: τ_s = τ_c",
                excess.0, excess.1
            ));
            return Ok((None, self.solve(&build(None), &plain_names)?));
        }
        // ω_s's interval: the linearised column ∂(Δ e s)/∂ω_s = Δ e s · 2 θ̇²/ω_s³ added.
        let mut with_rate = build(Some(ws));
        let speed = self.filter.apply(&self.signals.motor_velocity[self.i]);
        let friction = Friction::new(&speed, self.options.friction_regularization);
        let stribeck = friction.stribeck(ws);
        let column: Vec<f64> = stribeck
            .iter()
            .zip(&speed)
            .map(|(es, v)| es * excess.0 * 2.0 * v * v / ws.powi(3))
            .collect();
        let filtered = self.filter.apply(&column);
        with_rate
            .columns
            .push(rows.iter().map(|&k| filtered[k]).collect());
        let rate_fit = fit(&with_rate.columns, &with_rate.target).map_err(|e| {
            self.not_excited(
                e,
                &[names.as_slice(), &["ω_s (Stribeck velocity)"]].concat(),
            )
        })?;
        let last = rate_fit.coefficients.len() - 1;
        Ok((Some((ws, rate_fit.half_width(last))), f))
    }

    /// The ω_s minimising the motor-side residual: a 25-point logarithmic grid between the
    /// minimum speed and the largest speed of the rows, then 30 golden-section steps on
    /// log ω_s about the best point. `None` if no ω_s gives a fit.
    fn search_stribeck(&self, rows: &[usize], sse: &dyn Fn(f64) -> Option<f64>) -> Option<f64> {
        let speed = self.filter.apply(&self.signals.motor_velocity[self.i]);
        let top = rows.iter().map(|&k| speed[k].abs()).fold(0.0, f64::max);
        let bottom = self.options.min_motor_speed * 0.5;
        if top <= bottom {
            return None;
        }
        let grid: Vec<f64> = (0..25)
            .map(|j| (bottom.ln() + (top.ln() - bottom.ln()) * j as f64 / 24.0).exp())
            .collect();
        let values: Vec<Option<f64>> = grid.iter().map(|&w| sse(w)).collect();
        let best = (0..grid.len())
            .filter(|&j| values[j].is_some())
            .min_by(|&a, &b| values[a].unwrap().total_cmp(&values[b].unwrap()))?;
        let (mut lo, mut hi) = (
            grid[best.saturating_sub(1)].ln(),
            grid[(best + 1).min(grid.len() - 1)].ln(),
        );
        let ratio = (5f64.sqrt() - 1.0) / 2.0;
        let cost = |x: f64| sse(x.exp()).unwrap_or(f64::INFINITY);
        let (mut a, mut b) = (hi - ratio * (hi - lo), lo + ratio * (hi - lo));
        let (mut fa, mut fb) = (cost(a), cost(b));
        for _ in 0..30 {
            if fa < fb {
                hi = b;
                (b, fb) = (a, fa);
                a = hi - ratio * (hi - lo);
                fa = cost(a);
            } else {
                lo = a;
                (a, fa) = (b, fb);
                b = lo + ratio * (hi - lo);
                fb = cost(b);
            }
        }
        let x = if fa < fb { a } else { b };
        Some(x.exp())
    }

    /// Without τ_j: motor and link sides in one regression with shared K_j, D_j
    /// (columns B, τ_c, [Δ], b, K_j, D_j, D_l), each side's rows weighted by the inverse of
    /// its RMS residual from a first, unweighted pass.
    #[allow(clippy::too_many_arguments)]
    fn combined_fit(
        &self,
        all: &[usize],
        sliding: &[usize],
        tau_m: &[f64],
        motor_columns: &dyn Fn(Option<f64>) -> Vec<Vec<f64>>,
        coupling: &[&[f64]; 2],
        q_dot: &[f64],
        notes: &mut Vec<String>,
        residuals: &mut Vec<FitResidual>,
    ) -> Result<(Option<(f64, f64)>, LinearFit), IdentifyError> {
        let minus_q_dot: Vec<f64> = q_dot.iter().map(|v| -v).collect();
        let link = Equation::new(
            self.filter,
            all,
            &[coupling[0], coupling[1], &minus_q_dot],
            self.link_torque,
        );
        // The link side alone first: K_j, D_j, D_l from the URDF's rigid-body torque.
        let link_names = [COUPLING[0], COUPLING[1], LINK];
        let link_alone = self.solve(&link, &link_names)?;
        // The motor side, its coupling columns known from the link side: the search for ω_s
        // and the excitation of B and friction.
        let known: Vec<f64> = (0..tau_m.len())
            .map(|k| {
                tau_m[k]
                    - link_alone.coefficients[0] * coupling[0][k]
                    - link_alone.coefficients[1] * coupling[1][k]
            })
            .collect();
        let (stribeck, motor_alone) = self.motor_fit(sliding, &known, motor_columns, &[], notes)?;
        // Then both together, weighted.
        let motor_cols = motor_columns(stribeck.map(|s| s.0));
        let m = motor_cols.len();
        let mut refs: Vec<&[f64]> = motor_cols.iter().map(Vec::as_slice).collect();
        refs.push(coupling[0]);
        refs.push(coupling[1]);
        let motor = Equation::new(self.filter, sliding, &refs, tau_m);
        let (w_motor, w_link) = (
            1.0 / motor_alone.residual_rms.max(f64::MIN_POSITIVE),
            1.0 / link_alone.residual_rms.max(f64::MIN_POSITIVE),
        );
        let p = m + 3;
        let mut columns = vec![Vec::with_capacity(motor.target.len() + link.target.len()); p];
        for (j, column) in columns.iter_mut().enumerate() {
            // motor rows: B, τ_c, [Δ], b, K_j, D_j, 0
            match j {
                j if j < m + 2 => column.extend(motor.columns[j].iter().map(|x| x * w_motor)),
                _ => column.extend(std::iter::repeat_n(0.0, motor.target.len())),
            }
            // link rows: 0…, K_j, D_j, D_l
            match j {
                j if j < m => column.extend(std::iter::repeat_n(0.0, link.target.len())),
                j => column.extend(link.columns[j - m].iter().map(|x| x * w_link)),
            }
        }
        let target: Vec<f64> = motor
            .target
            .iter()
            .map(|x| x * w_motor)
            .chain(link.target.iter().map(|x| x * w_link))
            .collect();
        let mut names: Vec<&str> = if stribeck.is_some() {
            MOTOR.to_vec()
        } else {
            vec![MOTOR[0], MOTOR[1], MOTOR[3]]
        };
        names.extend([COUPLING[0], COUPLING[1], LINK]);
        let combined = fit(&columns, &target).map_err(|e| self.not_excited(e, &names))?;
        // Residuals per side, in N·m.
        let side = |eq: &Equation, indices: &[usize], equation: &'static str| {
            let r: f64 = (0..eq.target.len())
                .map(|k| {
                    let fitted: f64 = indices
                        .iter()
                        .zip(&eq.columns)
                        .map(|(&j, c)| combined.coefficients[j] * c[k])
                        .sum();
                    (eq.target[k] - fitted).powi(2)
                })
                .sum();
            let t: f64 = eq.target.iter().map(|x| x * x).sum();
            FitResidual {
                equation,
                residual_rms: (r / eq.target.len() as f64).sqrt(),
                target_rms: (t / eq.target.len() as f64).sqrt(),
                samples: eq.target.len(),
            }
        };
        let motor_indices: Vec<usize> = (0..m + 2).collect();
        residuals.push(side(
            &motor,
            &motor_indices,
            "motor side (25), τ_j eliminated",
        ));
        residuals.push(side(
            &link,
            &[m, m + 1, m + 2],
            "link side (22), τ_j eliminated",
        ));
        Ok((stribeck, combined))
    }

    /// Sign and range checks, the notes for clamped values.
    fn finish(
        &self,
        fitted: Fitted,
        residuals: Vec<FitResidual>,
        mut notes: Vec<String>,
    ) -> Result<JointIdentification, IdentifyError> {
        let joint = self.joint.to_string();
        let positive = |name: &str, e: Estimate| {
            if e.value > 0.0 {
                Ok(e)
            } else {
                Err(IdentifyError::Implausible {
                    joint: joint.clone(),
                    parameter: name.to_string(),
                    value: e.value,
                    half_width: e.half_width,
                })
            }
        };
        // A parameter that may be zero (D_j of a standard SEA, no friction) and came out
        // negative is set to 0 with a note; nothing else of the fit is lost.
        let mut non_negative = |name: &str, e: Estimate| {
            if e.value >= 0.0 {
                return e;
            }
            notes.push(if e.value + e.half_width >= 0.0 {
                format!(
                    "{name} = {:.3e} ± {:.1e} is negative but within its interval of 0: set to 0",
                    e.value, e.half_width
                )
            } else {
                format!(
                    "{name} = {:.3e} ± {:.1e} is negative beyond its interval, set to 0: the log does not fit the model there (an unmodelled torque such as a contact or an end stop?)",
                    e.value, e.half_width
                )
            });
            Estimate {
                value: 0.0,
                half_width: e.half_width,
            }
        };
        let stiffness = positive(COUPLING[0], fitted.stiffness)?;
        let motor_inertia = positive(MOTOR[0], fitted.motor_inertia)?;
        let damping = non_negative(COUPLING[1], fitted.damping);
        let link_damping = non_negative(LINK, fitted.link_damping);
        let coulomb = non_negative(MOTOR[1], fitted.coulomb);
        let viscous = non_negative(MOTOR[3], fitted.viscous);
        let static_friction = Estimate {
            value: coulomb.value + fitted.excess.map_or(0.0, |e| e.value),
            half_width: fitted.static_half_width,
        };
        Ok(JointIdentification {
            joint,
            stiffness,
            damping,
            motor_inertia,
            link_damping,
            coulomb,
            static_friction,
            stribeck_velocity: fitted.stribeck_velocity,
            viscous,
            residuals,
            notes,
        })
    }
}

fn residual(equation: &'static str, f: &LinearFit) -> FitResidual {
    FitResidual {
        equation,
        residual_rms: f.residual_rms,
        target_rms: f.target_rms,
        samples: f.samples,
    }
}

/// The friction regressors over the log: s = tanh(θ̇/ω_ε) and, per ω_s, e s.
struct Friction<'a> {
    speed: &'a [f64],
    sign: Vec<f64>,
}

impl<'a> Friction<'a> {
    fn new(speed: &'a [f64], regularization: f64) -> Self {
        Self {
            speed,
            sign: speed.iter().map(|v| (v / regularization).tanh()).collect(),
        }
    }

    fn stribeck(&self, ws: f64) -> Vec<f64> {
        self.speed
            .iter()
            .zip(&self.sign)
            .map(|(v, s)| (-(v / ws).powi(2)).exp() * s)
            .collect()
    }
}

/// The raw estimates of one joint, before the sign checks.
struct Fitted {
    stiffness: Estimate,
    damping: Estimate,
    motor_inertia: Estimate,
    link_damping: Estimate,
    coulomb: Estimate,
    excess: Option<Estimate>,
    static_half_width: f64,
    stribeck_velocity: Option<Estimate>,
    viscous: Estimate,
}

fn estimate(f: &LinearFit, j: usize) -> Estimate {
    Estimate {
        value: f.coefficients[j],
        half_width: f.half_width(j),
    }
}

impl Fitted {
    /// From the three fits with τ_j measured; the motor fit's columns are B, τ_c, [Δ], b.
    fn from_parts(
        coupling: &LinearFit,
        motor: &LinearFit,
        stribeck: Option<(f64, f64)>,
        link: &LinearFit,
    ) -> Self {
        Self::from_motor_columns(
            motor,
            stribeck,
            estimate(coupling, 0),
            estimate(coupling, 1),
            estimate(link, 0),
        )
    }

    /// From the combined fit: B, τ_c, [Δ], b, K_j, D_j, D_l.
    fn from_combined(f: &LinearFit, stribeck: Option<(f64, f64)>) -> Self {
        let m = if stribeck.is_some() { 4 } else { 3 };
        Self::from_motor_columns(
            f,
            stribeck,
            estimate(f, m),
            estimate(f, m + 1),
            estimate(f, m + 2),
        )
    }

    fn from_motor_columns(
        motor: &LinearFit,
        stribeck: Option<(f64, f64)>,
        stiffness: Estimate,
        damping: Estimate,
        link_damping: Estimate,
    ) -> Self {
        let with = stribeck.is_some();
        let viscous = estimate(motor, if with { 3 } else { 2 });
        Self {
            stiffness,
            damping,
            motor_inertia: estimate(motor, 0),
            link_damping,
            coulomb: estimate(motor, 1),
            excess: with.then(|| estimate(motor, 2)),
            static_half_width: if with {
                motor.half_width_of_sum(1, 2)
            } else {
                motor.half_width(1)
            },
            stribeck_velocity: stribeck.map(|(value, half_width)| Estimate { value, half_width }),
            viscous,
        }
    }
}

impl Identification {
    /// The fit as a SEA spec: `guess` (the spec the log's joints were named by) with every
    /// joint's K_j, D_j, B, D_l and friction replaced by the estimates; its torque limits
    /// and end stops are kept (a log cannot tell them). A guess with a `[matrices]` table
    /// (coupled actuators) is refused: the fit is per joint.
    pub fn to_spec(&self, guess: &SeaSpec) -> Result<SeaSpec, IdentifyError> {
        if guess.matrices.is_some() {
            return Err(IdentifyError::Joint {
                joint: "[matrices]".into(),
                reason: "the identification fits uncoupled (per-joint) actuators; the starting guess has full matrices".into(),
            });
        }
        let mut spec = guess.clone();
        for j in &self.joints {
            let entry = spec.joints.entry(j.joint.clone()).or_default();
            entry.stiffness = Some(j.stiffness.value);
            entry.damping = Some(j.damping.value);
            entry.motor_inertia = Some(j.motor_inertia.value);
            entry.link_damping = Some(j.link_damping.value);
            entry.friction = Some(FrictionSpec {
                coulomb: Some(j.coulomb.value),
                static_friction: Some(j.static_friction.value),
                stribeck_velocity: Some(j.stribeck_velocity.map_or(0.0, |e| e.value)),
                viscous: Some(j.viscous.value),
            });
        }
        Ok(spec)
    }
}
