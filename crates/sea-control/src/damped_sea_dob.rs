//! The paper's controller: the damped-SEA torque loop (20) (as corrected in ERRATA) with
//! the disturbance observer (21), in the observer form (34)–(35).

use crate::error::ControlError;
use crate::observer::ObserverIntegrator;
use crate::state::{JointState, TorqueReference};
use crate::torque_loop::{check_gains, Actuators, LinkMotionCompensation, TorqueLoop};
use nalgebra::{DMatrix, DVector};
use sea_dynamics::SeaJoints;

/// Per-joint gains of [`DampedSeaDob`] [1/s] (Table II: L_nom = 10, L_dob = 1000).
#[derive(Clone, Debug, PartialEq)]
pub struct DampedSeaDobGains {
    /// L_nom: nominal torque-error decay rate, ė_τ + L_nom e_τ = 0 (Remark 1).
    pub nominal: DVector<f64>,
    /// L_dob: disturbance-observer bandwidth, u_dob = −L_dob/(s + L_dob) w (38).
    pub observer: DVector<f64>,
}

impl DampedSeaDobGains {
    /// The same gains on all `n` joints.
    pub fn uniform(n: usize, nominal: f64, observer: f64) -> Self {
        Self {
            nominal: DVector::from_element(n, nominal),
            observer: DVector::from_element(n, observer),
        }
    }
}

/// Joint torque control of SEAs with physical damping D_j (relative degree one, (13)/(28)).
///
/// Each cycle, with e_τ = τ_j − τ_d and δ̇ = θ̇ − q̇:
///
/// - nominal input (33): u = τ̇_d − L_nom e_τ;
/// - observer (34)–(35): u_dob = L_dob (τ̂_j − τ_j), with dτ̂_j/dt = u (τ̂_j(0) = τ_j(0));
/// - control law (20) corrected (ERRATA; the printed K_j D_j⁻¹ u is a typo):
///   τ_m = τ_j + B D_j⁻¹ (v − K_j δ̇) + B q̈,  v = u + u_dob.
///
/// Substituted into (13) this gives τ̇_j = v + D_j B⁻¹ τ_f (32): no D term, so no link
/// acceleration is fed back through a gain. Together u + u_dob is the feed-forward + PI
/// law (39), v = τ̇_d − (L_nom + L_dob) e_τ − L_nom L_dob ∫e_τ.
///
/// Saturation and anti-windup: τ_m is clamped to ±τ_max; the observer then integrates the
/// input that was actually applied, dτ̂_j/dt = v_applied − u_dob with
/// v_applied = D_j B⁻¹ (τ_m − τ_j − B q̈) + K_j δ̇ (equal to u when nothing saturates), so
/// u_dob keeps estimating the disturbance instead of winding up.
#[derive(Clone, Debug)]
pub struct DampedSeaDob {
    actuators: Actuators,
    gains: DampedSeaDobGains,
    /// B D_j⁻¹ and D_j B⁻¹.
    b_damping_inv: DMatrix<f64>,
    damping_b_inv: DMatrix<f64>,
    /// τ̂_j, the observer state (34).
    observer: ObserverIntegrator,
    nominal: DVector<f64>,
    disturbance: DVector<f64>,
    command: DVector<f64>,
    deflection_rate: DVector<f64>,
}

impl DampedSeaDob {
    /// For the SEAs of `sea` (D_j must be invertible), at nominal control period `period`
    /// [s] (used on the first cycle; later the measured period is used).
    pub fn new(
        sea: &SeaJoints,
        gains: DampedSeaDobGains,
        compensation: LinkMotionCompensation,
        period: f64,
    ) -> Result<Self, ControlError> {
        let damping_inv = sea.damping_inverse()?;
        check_gains("nominal gain L_nom", &gains.nominal, sea.joint_names())?;
        check_gains("observer gain L_dob", &gains.observer, sea.joint_names())?;
        let n = sea.joint_names().len();
        let observer = ObserverIntegrator::new(n, period)?;
        let actuators = Actuators::new(sea, compensation)?;
        Ok(Self {
            b_damping_inv: sea.motor_inertia() * &damping_inv,
            damping_b_inv: sea.damping() * &actuators.motor_inertia_inverse,
            actuators,
            gains,
            observer,
            nominal: DVector::zeros(n),
            disturbance: DVector::zeros(n),
            command: DVector::zeros(n),
            deflection_rate: DVector::zeros(n),
        })
    }

    /// The observer state τ̂_j.
    pub fn observer_state(&self) -> &DVector<f64> {
        self.observer.current()
    }

    /// The disturbance estimate u_dob of the last cycle (≈ −D_j B⁻¹ τ_f, (38)).
    pub fn disturbance_estimate(&self) -> &DVector<f64> {
        &self.disturbance
    }
}

impl TorqueLoop for DampedSeaDob {
    fn motor_torque(
        &mut self,
        state: &JointState,
        reference: &TorqueReference,
    ) -> Result<&DVector<f64>, ControlError> {
        self.actuators
            .check_inputs(state, reference, "DampedSeaDob", false)?;
        let estimate = self.observer.estimate(&state.joint_torque);
        for i in 0..self.actuators.dof() {
            let error = state.joint_torque[i] - reference.torque[i];
            self.nominal[i] = reference.torque_rate[i] - self.gains.nominal[i] * error;
            self.disturbance[i] = self.gains.observer[i] * (estimate[i] - state.joint_torque[i]);
            self.command[i] = self.nominal[i] + self.disturbance[i];
            self.deflection_rate[i] = state.motor_velocity[i] - state.link_velocity[i];
        }
        // (20) corrected: τ_m = τ_j + B q̈ + B D⁻¹ (v − K δ̇); the clamped command back to v.
        self.actuators.update_link_compensation(state);
        let a = &mut self.actuators;
        self.command
            .gemv(-1.0, a.sea.stiffness(), &self.deflection_rate, 1.0);
        a.apply(
            state,
            &self.b_damping_inv,
            &self.damping_b_inv,
            &mut self.command,
        );
        self.command
            .gemv(1.0, a.sea.stiffness(), &self.deflection_rate, 1.0);
        // (34) with anti-windup: dτ̂/dt = v_applied − u_dob (= u when unsaturated)
        self.observer
            .integrate(state, &self.command, &self.disturbance);
        Ok(&self.actuators.motor_torque)
    }

    fn saturated(&self) -> &[bool] {
        &self.actuators.saturated
    }

    fn reset(&mut self) {
        self.observer.reset();
    }
}
