//! The standard-SEA baseline (29)–(30): PD + disturbance observer on the second-order
//! torque dynamics (4).

use crate::error::ControlError;
use crate::joint_matrix::JointMatrix;
use crate::observer::ObserverIntegrator;
use crate::state::{JointState, TorqueReference};
use crate::torque_loop::{check_gains, Actuators, LinkMotionCompensation, TorqueLoop};
use nalgebra::DVector;
use sea_dynamics::SeaJoints;

/// Per-joint gains of [`SeaPdDob`] (Table II: L_nom,v = 10, L_nom,p = 25, L_dob = 1000
/// (high gain) or 50 (low gain)).
#[derive(Clone, Debug, PartialEq)]
pub struct SeaPdDobGains {
    /// L_nom,v [1/s]: D gain of the nominal torque dynamics.
    pub nominal_velocity: DVector<f64>,
    /// L_nom,p [1/s²]: P gain of the nominal torque dynamics.
    pub nominal_position: DVector<f64>,
    /// L_dob [1/s]: disturbance-observer bandwidth.
    pub observer: DVector<f64>,
}

impl SeaPdDobGains {
    /// The same gains on all `n` joints.
    pub fn uniform(n: usize, nominal_velocity: f64, nominal_position: f64, observer: f64) -> Self {
        Self {
            nominal_velocity: DVector::from_element(n, nominal_velocity),
            nominal_position: DVector::from_element(n, nominal_position),
            observer: DVector::from_element(n, observer),
        }
    }
}

/// Joint torque control of standard SEAs (D_j = 0; relative degree two, (4)).
///
/// Each cycle, with e_τ = τ_j − τ_d and ė_τ = τ̇_j − τ̇_d:
///
/// - nominal input: u = τ̈_d − L_nom,v ė_τ − L_nom,p e_τ (the PD law (7));
/// - observer on the torque rate: u_dob = L_dob (ŝ − τ̇_j), dŝ/dt = u (ŝ(0) = τ̇_j(0));
/// - control law (29): τ_m = B K_j⁻¹ (u + u_dob) + τ_j + B q̈.
///
/// This gives τ̈_j = u + u_dob + K_j B⁻¹ τ_f, and together the PID + feed-forward law (30):
/// u + u_dob = τ̈_d − (L_nom,v + L_dob) ė_τ − (L_dob L_nom,v + L_nom,p) e_τ − L_dob L_nom,p ∫e_τ.
/// The D term needs τ̇_d, which for the compliance law (31) contains D_d q̈: the acceleration
/// feedback the paper blames, amplified by (L_nom,v + L_dob) D_d.
///
/// Saturation and anti-windup as in [`crate::DampedSeaDob`]: dŝ/dt = w_applied − u_dob
/// with w_applied = K_j B⁻¹ (τ_m − τ_j − B q̈).
#[derive(Clone, Debug)]
pub struct SeaPdDob {
    actuators: Actuators,
    gains: SeaPdDobGains,
    /// B K_j⁻¹ and K_j B⁻¹.
    b_stiffness_inv: JointMatrix,
    stiffness_b_inv: JointMatrix,
    /// ŝ, the observer's estimate of τ̇_j.
    observer: ObserverIntegrator,
    disturbance: DVector<f64>,
    command: DVector<f64>,
}

impl SeaPdDob {
    /// For the SEAs of `sea` at nominal control period `period` \[s\].
    pub fn new(
        sea: &SeaJoints,
        gains: SeaPdDobGains,
        compensation: LinkMotionCompensation,
        period: f64,
    ) -> Result<Self, ControlError> {
        let stiffness_inv = sea.stiffness_inverse()?;
        check_gains(
            "nominal gain L_nom,v",
            &gains.nominal_velocity,
            sea.joint_names(),
        )?;
        check_gains(
            "nominal gain L_nom,p",
            &gains.nominal_position,
            sea.joint_names(),
        )?;
        check_gains("observer gain L_dob", &gains.observer, sea.joint_names())?;
        let n = sea.joint_names().len();
        let observer = ObserverIntegrator::new(n, period)?;
        let actuators = Actuators::new(sea, compensation)?;
        Ok(Self {
            b_stiffness_inv: JointMatrix::new(sea.motor_inertia() * stiffness_inv),
            stiffness_b_inv: JointMatrix::new(sea.stiffness() * &actuators.motor_inertia_inverse),
            actuators,
            gains,
            observer,
            disturbance: DVector::zeros(n),
            command: DVector::zeros(n),
        })
    }

    /// The disturbance estimate u_dob of the last cycle (≈ −K_j B⁻¹ τ_f).
    pub fn disturbance_estimate(&self) -> &DVector<f64> {
        &self.disturbance
    }
}

impl TorqueLoop for SeaPdDob {
    fn motor_torque(
        &mut self,
        state: &JointState,
        reference: &TorqueReference,
    ) -> Result<&DVector<f64>, ControlError> {
        self.actuators
            .check_inputs(state, reference, "SeaPdDob", true)?;
        let estimate = self.observer.estimate(&state.joint_torque_rate);
        let g = &self.gains;
        for i in 0..self.actuators.dof() {
            let error = state.joint_torque[i] - reference.torque[i];
            let error_rate = state.joint_torque_rate[i] - reference.torque_rate[i];
            let nominal = reference.torque_acceleration[i]
                - g.nominal_velocity[i] * error_rate
                - g.nominal_position[i] * error;
            self.disturbance[i] = g.observer[i] * (estimate[i] - state.joint_torque_rate[i]);
            self.command[i] = nominal + self.disturbance[i];
        }
        // (29): τ_m = τ_j + B q̈ + B K⁻¹ (u + u_dob); the clamped command back to u + u_dob.
        self.actuators.update_link_compensation(state);
        self.actuators.apply(
            state,
            &self.b_stiffness_inv,
            &self.stiffness_b_inv,
            &mut self.command,
        );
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
