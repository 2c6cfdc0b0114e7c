//! The sampled-data loop of one control period as a discrete state space: the plant of
//! [`DiscretePlant`], the sensor delay line, the estimator's filtered differentiators, the
//! outer loop and the torque loop, in the order and with the arithmetic of sea-sim's
//! `Simulation` cycle and sea-control's `ControlCycle`.
//!
//! One cycle k, as the simulation makes it: the sensors read the plant state at t_k
//! (delayed by d whole samples, velocities passed through exactly), the
//! [`sea_control::StateEstimator`] differentiates (backward difference, then the
//! first-order low-pass y ← y + (1 − e^{−ω_c T}) (u − y), [`sea_control::filter`]), the
//! outer loop gives τ_d, τ̇_d, τ̈_d, the torque loop gives τ_m, which is held over the
//! next T while the plant takes its N physics steps. The torque loops, without
//! saturation (a linearisation has none), e_τ = τ_j − τ_d:
//!
//! - [`sea_control::DampedSeaDob`], (20) corrected and (21) in the observer form
//!   (34)–(35): u = τ̇_d − L_nom e_τ, u_dob = L_dob (τ̂_j − τ_j),
//!   τ_m = τ_j + B q̈ + B D_j⁻¹ (u + u_dob − K_j (θ̇ − q̇)), τ̂_j ← τ̂_j + T u;
//! - [`sea_control::SeaPdDob`], (29)–(30): u = τ̈_d − L_nom,v ė_τ − L_nom,p e_τ,
//!   u_dob = L_dob (ŝ − τ̇_j), τ_m = τ_j + B q̈ + B K_j⁻¹ (u + u_dob), ŝ ← ŝ + T u.
//!
//! The map from (state, inputs) to (next state, outputs) is linear; it is written once,
//! as the cycle reads ([`ClosedLoop::cycle`]), and its matrices are that map applied to
//! unit vectors (exact: no finite differences). `tests/response.rs` checks the model
//! against the simulator's own runs sample by sample.

use super::plant::DiscretePlant;
use super::setup::{check_joint_index, LinkCondition, LoopSetup, TorqueLaw};
use crate::error::AnalyzeError;
use nalgebra::{DMatrix, DVector};
use sea_control::filter::low_pass_gain;
use sea_control::{
    AccelerationSource, GravityCompensation, LinkMotionCompensation, VelocitySource,
};

/// The inputs of the loop that act once per control period: the torque reference τ_d and
/// its rates (as a `torque_reference` outer loop gives them: the exact derivatives of its
/// signal), and a torque added to the motor command at the plant input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SampleInput {
    /// τ_d of joint i (added to the outer loop's, when there is one).
    Torque,
    /// τ̇_d.
    TorqueRate,
    /// τ̈_d.
    TorqueAcceleration,
    /// A torque added to τ_m between the controller and the plant.
    MotorCommand,
    /// An error added to the torque sensor's reading of τ_j (sensor noise), before the
    /// delay line.
    TorqueSensorNoise,
}

/// The disturbances the plant sees at every physics step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Disturbance {
    /// τ_ext, a link-side torque (26).
    LinkTorque,
    /// τ_f, a motor-side torque (25) (friction, or any torque on the rotor).
    MotorTorque,
}

/// The outputs, sampled at t_k.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Output {
    /// τ_j, the true joint torque.
    JointTorque,
    /// τ_m, the controller's command.
    MotorCommand,
    /// q, the link position.
    LinkPosition,
}

impl SampleInput {
    const ALL: [SampleInput; 5] = [
        SampleInput::Torque,
        SampleInput::TorqueRate,
        SampleInput::TorqueAcceleration,
        SampleInput::MotorCommand,
        SampleInput::TorqueSensorNoise,
    ];
    fn index(self) -> usize {
        self as usize
    }
}

impl Output {
    fn index(self) -> usize {
        self as usize
    }
}

/// Which parts of the loop are closed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Closure {
    /// The torque loop with τ_d as an input (the outer loop cut): tracking and
    /// disturbance responses of the torque loop.
    TorqueLoop,
    /// The torque loop closed under the joint compliance (31): the rendered impedance.
    WithCompliance,
}

/// A filtered differentiator's two states (previous input, output) and its low-pass gain.
#[derive(Clone, Copy, Debug)]
struct Differentiator {
    previous: usize,
    output: usize,
    gain: f64,
}

impl Differentiator {
    /// The block's output for `input` (n entries), writing its next states into `next`.
    fn apply(
        &self,
        x: &DVector<f64>,
        input: &DVector<f64>,
        period: f64,
        next: &mut DVector<f64>,
    ) -> DVector<f64> {
        let n = input.len();
        let previous = x.rows(self.previous, n);
        let output = x.rows(self.output, n);
        let y = output * (1.0 - self.gain) + (input - previous) * (self.gain / period);
        next.rows_mut(self.previous, n).copy_from(input);
        next.rows_mut(self.output, n).copy_from(&y);
        y
    }
}

/// The linear sampled-data loop: x_{k+1} = A x_k + B w_k + Σ_s Ψ_s d_{k,s},
/// y_k = C x_k + D w_k (see the module doc).
#[derive(Clone, Debug)]
pub struct ClosedLoop {
    /// A.
    pub a: DMatrix<f64>,
    /// B: columns (input kind, joint), kind-major ([`SampleInput`]).
    pub b: DMatrix<f64>,
    /// C: rows (output kind, joint), kind-major ([`Output`]).
    pub c: DMatrix<f64>,
    /// D.
    pub d: DMatrix<f64>,
    /// Ψ_s per physics step: columns (disturbance kind, joint), kind-major.
    pub disturbance_steps: Vec<DMatrix<f64>>,
    /// T \[s\].
    pub period: f64,
    /// h = T / N \[s\].
    pub physics_step: f64,
    n: usize,
}

/// The state layout and the constant matrices of the cycle.
struct Cycle<'a> {
    setup: &'a LoopSetup,
    plant: DiscretePlant,
    closure: Closure,
    /// The joint whose command is cut from the plant input (to measure its loop gain).
    broken: Option<usize>,
    delay: usize,
    motor_velocity: Option<Differentiator>,
    link_velocity: Option<Differentiator>,
    acceleration: Differentiator,
    jerk: Differentiator,
    torque_rate: Differentiator,
    observer: usize,
    states: usize,
    /// B D_j⁻¹ (damped) or B K_j⁻¹ (standard).
    command_gain: DMatrix<f64>,
}

impl<'a> Cycle<'a> {
    fn new(
        setup: &'a LoopSetup,
        closure: Closure,
        broken: Option<usize>,
    ) -> Result<Self, AnalyzeError> {
        let n = setup.dof();
        let plant = DiscretePlant::new(setup)?;
        let period = setup.control_period;
        let mut next = plant.states();
        let delay = next;
        next += setup.delay_samples * 5 * n;
        let mut block = |cutoff: Option<f64>| {
            let d = Differentiator {
                previous: next,
                output: next + n,
                gain: low_pass_gain(cutoff, period),
            };
            next += 2 * n;
            d
        };
        let (motor_velocity, link_velocity) = match setup.estimator.velocity {
            VelocitySource::Measured => (None, None),
            VelocitySource::Differentiate { cutoff_hz } => {
                (Some(block(cutoff_hz)), Some(block(cutoff_hz)))
            }
        };
        let acceleration = block(setup.estimator.acceleration_cutoff_hz);
        let jerk = block(setup.estimator.jerk_cutoff_hz);
        let torque_rate = block(setup.estimator.torque_rate_cutoff_hz);
        let observer = next;
        next += n;
        // A scenario's controller checks these in Scenario::build; a hand-built setup may not.
        let (what, inverted, equation) = match setup.law {
            TorqueLaw::DampedDob { .. } => ("the joint damping D_j", &setup.damping, "(20)"),
            TorqueLaw::SeaPdDob { .. } => ("the joint stiffness K_j", &setup.stiffness, "(29)"),
        };
        let inverse = inverted
            .clone()
            .try_inverse()
            .ok_or_else(|| AnalyzeError::Singular {
                what: what.into(),
                reason: format!(
                    "the {} torque loop {equation} multiplies its command by its inverse",
                    setup.law.kind()
                ),
            })?;
        let command_gain = &setup.motor_inertia * inverse;
        Ok(Self {
            setup,
            plant,
            closure,
            broken,
            delay,
            motor_velocity,
            link_velocity,
            acceleration,
            jerk,
            torque_rate,
            observer,
            states: next,
            command_gain,
        })
    }

    /// One control period: (x_k, w_k) → (x_{k+1}, y_k), without the physics-step
    /// disturbances (added by their own matrices).
    fn step(&self, x: &DVector<f64>, w: &DVector<f64>) -> (DVector<f64>, DVector<f64>) {
        let s = self.setup;
        let n = s.dof();
        let period = s.control_period;
        let mut next = DVector::zeros(self.states);
        let np = self.plant.states();
        let xp = x.rows(0, np).into_owned();
        // Sensors: the plant's signals at t_k (τ_j with the sensor's error), through the
        // delay line (slot 0 the newest).
        let input = |kind: SampleInput| w.rows(kind.index() * n, n).into_owned();
        let signals = self.plant.signals(&xp);
        let mut sensed = signals.clone();
        let mut sensed_torque = sensed.rows_mut(4 * n, n);
        sensed_torque += input(SampleInput::TorqueSensorNoise);
        let d = s.delay_samples;
        let measured = if d == 0 {
            sensed.clone()
        } else {
            x.rows(self.delay + (d - 1) * 5 * n, 5 * n).into_owned()
        };
        if d > 0 {
            next.rows_mut(self.delay, 5 * n).copy_from(&sensed);
            for slot in 1..d {
                let older = x.rows(self.delay + (slot - 1) * 5 * n, 5 * n).into_owned();
                next.rows_mut(self.delay + slot * 5 * n, 5 * n)
                    .copy_from(&older);
            }
        }
        let part = |k: usize| measured.rows(k * n, n).into_owned();
        let (theta, omega, q, v, tau) = (part(0), part(1), part(2), part(3), part(4));
        // Estimator.
        let (motor_velocity, link_velocity) = match (&self.motor_velocity, &self.link_velocity) {
            (Some(m), Some(l)) => (
                m.apply(x, &theta, period, &mut next),
                l.apply(x, &q, period, &mut next),
            ),
            _ => (omega, v),
        };
        let acceleration = self
            .acceleration
            .apply(x, &link_velocity, period, &mut next);
        let jerk = self.jerk.apply(x, &acceleration, period, &mut next);
        let torque_rate = self.torque_rate.apply(x, &tau, period, &mut next);
        let link = &s.link;
        let model_acceleration =
            &link.position * &q + &link.velocity * &link_velocity + &link.torque * &tau;
        // Outer loop: τ_d, τ̇_d, τ̈_d.
        let mut torque_d = input(SampleInput::Torque);
        let mut rate_d = input(SampleInput::TorqueRate);
        let mut acceleration_d = input(SampleInput::TorqueAcceleration);
        if let (Closure::WithCompliance, Some(c)) = (self.closure, &s.compliance) {
            let a_used = match c.acceleration {
                AccelerationSource::Numeric => &acceleration,
                AccelerationSource::Model => &model_acceleration,
            };
            torque_d -= c.stiffness.component_mul(&q) + c.damping.component_mul(&link_velocity);
            rate_d -= c.stiffness.component_mul(&link_velocity) + c.damping.component_mul(a_used);
            acceleration_d -= c.stiffness.component_mul(a_used) + c.damping.component_mul(&jerk);
            if c.gravity == GravityCompensation::AtMeasured {
                torque_d += &link.gravity_stiffness * &q;
                rate_d += &link.gravity_stiffness * &link_velocity;
            }
        }
        // Torque loop.
        let compensation = match s.compensation {
            LinkMotionCompensation::Off => DVector::zeros(n),
            LinkMotionCompensation::Numeric => &s.motor_inertia * &acceleration,
            LinkMotionCompensation::Model => &s.motor_inertia * &model_acceleration,
        };
        let estimate = x.rows(self.observer, n).into_owned();
        let error = &tau - &torque_d;
        let (command, nominal) = match &s.law {
            TorqueLaw::DampedDob { nominal, observer } => {
                let u = &rate_d - nominal.component_mul(&error);
                let u_dob = observer.component_mul(&(&estimate - &tau));
                let deflection_rate = &motor_velocity - &link_velocity;
                (&u + u_dob - &s.stiffness * deflection_rate, u)
            }
            TorqueLaw::SeaPdDob {
                nominal_velocity,
                nominal_position,
                observer,
            } => {
                let error_rate = &torque_rate - &rate_d;
                let u = &acceleration_d
                    - nominal_velocity.component_mul(&error_rate)
                    - nominal_position.component_mul(&error);
                let u_dob = observer.component_mul(&(&estimate - &torque_rate));
                (&u + u_dob, u)
            }
        };
        let motor_torque = &tau + compensation + &self.command_gain * command;
        next.rows_mut(self.observer, n)
            .copy_from(&(&estimate + nominal * period));
        // The plant over the period.
        let mut applied = motor_torque.clone();
        if let Some(i) = self.broken {
            applied[i] = 0.0;
        }
        applied += input(SampleInput::MotorCommand);
        let xp_next = &self.plant.transition * &xp + &self.plant.motor * applied;
        next.rows_mut(0, np).copy_from(&xp_next);
        // Outputs.
        let mut y = DVector::zeros(3 * n);
        y.rows_mut(Output::JointTorque.index() * n, n)
            .copy_from(&signals.rows(4 * n, n));
        y.rows_mut(Output::MotorCommand.index() * n, n)
            .copy_from(&motor_torque);
        if s.condition == LinkCondition::Free {
            y.rows_mut(Output::LinkPosition.index() * n, n)
                .copy_from(&signals.rows(2 * n, n));
        }
        (next, y)
    }
}

impl ClosedLoop {
    /// The loop of `setup` with `closure`; `broken`: the joint whose motor command does not
    /// reach the plant (its loop gain is then −τ_m / [`SampleInput::MotorCommand`]).
    /// Errors: a setup that fails [`LoopSetup::check`], `broken` not a joint, or a matrix
    /// the loop inverts (B, I − hA/2 of the physics step, D_j or K_j) singular.
    pub fn new(
        setup: &LoopSetup,
        closure: Closure,
        broken: Option<usize>,
    ) -> Result<Self, AnalyzeError> {
        setup.check()?;
        let n = setup.dof();
        if let Some(i) = broken {
            check_joint_index(i, n)?;
        }
        let cycle = Cycle::new(setup, closure, broken)?;
        let (states, inputs, outputs) = (cycle.states, SampleInput::ALL.len() * n, 3 * n);
        let mut a = DMatrix::zeros(states, states);
        let mut c = DMatrix::zeros(outputs, states);
        let mut b = DMatrix::zeros(states, inputs);
        let mut d = DMatrix::zeros(outputs, inputs);
        let zero_w = DVector::zeros(inputs);
        let zero_x = DVector::zeros(states);
        for j in 0..states {
            let mut e = DVector::zeros(states);
            e[j] = 1.0;
            let (x, y) = cycle.step(&e, &zero_w);
            a.set_column(j, &x);
            c.set_column(j, &y);
        }
        for j in 0..inputs {
            let mut e = DVector::zeros(inputs);
            e[j] = 1.0;
            let (x, y) = cycle.step(&zero_x, &e);
            b.set_column(j, &x);
            d.set_column(j, &y);
        }
        let np = cycle.plant.states();
        let disturbance_steps = cycle
            .plant
            .disturbance_steps
            .iter()
            .map(|psi| {
                let mut full = DMatrix::zeros(states, 2 * n);
                full.view_mut((0, 0), (np, 2 * n)).copy_from(psi);
                full
            })
            .collect();
        Ok(Self {
            a,
            b,
            c,
            d,
            disturbance_steps,
            period: setup.control_period,
            physics_step: setup.control_period / setup.substeps as f64,
            n,
        })
    }

    /// Number of joints.
    pub fn dof(&self) -> usize {
        self.n
    }

    /// Number of states.
    pub fn states(&self) -> usize {
        self.a.nrows()
    }

    /// `Ok` if `joint` is a joint index of the loop, else an error naming it.
    pub fn check_joint(&self, joint: usize) -> Result<(), AnalyzeError> {
        check_joint_index(joint, self.n)
    }

    /// The column of B (and D) of `input` on joint `joint`.
    pub fn input_column(&self, input: SampleInput, joint: usize) -> usize {
        input.index() * self.n + joint
    }

    /// The column of Ψ_s of `disturbance` on joint `joint`.
    pub fn disturbance_column(&self, disturbance: Disturbance, joint: usize) -> usize {
        disturbance as usize * self.n + joint
    }

    /// The row of C (and D) of `output` on joint `joint`.
    pub fn output_row(&self, output: Output, joint: usize) -> usize {
        output.index() * self.n + joint
    }

    /// One period in the time domain: x ← A x + B w + Σ_s Ψ_s d_s; returns y = C x + D w of
    /// the state before the step. `disturbance[s]` is d at physics step s.
    pub fn simulate_step(
        &self,
        x: &mut DVector<f64>,
        w: &DVector<f64>,
        disturbance: &[DVector<f64>],
    ) -> DVector<f64> {
        let y = &self.c * &*x + &self.d * w;
        let mut next = &self.a * &*x + &self.b * w;
        for (psi, d) in self.disturbance_steps.iter().zip(disturbance) {
            next += psi * d;
        }
        *x = next;
        y
    }
}
