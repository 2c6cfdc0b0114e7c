//! The paper's controller: the damped-SEA torque loop (20) (as corrected in docs/paper.md) with
//! the disturbance observer (21), in the observer form (34)–(35).

use crate::error::ControlError;
use crate::joint_matrix::JointMatrix;
use crate::observer::ObserverIntegrator;
use crate::state::{JointState, TorqueReference};
use crate::torque_loop::{check_gains, Actuators, LinkMotionCompensation, TorqueLoop};
use nalgebra::DVector;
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
/// - control law (20) corrected (docs/paper.md; the printed K_j D_j⁻¹ u is a typo):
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
    b_damping_inv: JointMatrix,
    damping_b_inv: JointMatrix,
    /// τ̂_j, the observer state (34).
    observer: ObserverIntegrator,
    nominal: DVector<f64>,
    disturbance: DVector<f64>,
    command: DVector<f64>,
    deflection_rate: DVector<f64>,
}

impl DampedSeaDob {
    /// For the SEAs of `sea` (D_j must be invertible), at nominal control period `period`
    /// \[s\] (used on the first cycle; later the measured period is used).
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
            b_damping_inv: JointMatrix::new(sea.motor_inertia() * &damping_inv),
            damping_b_inv: JointMatrix::new(sea.damping() * &actuators.motor_inertia_inverse),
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
        let n = self.actuators.dof();
        let estimate = &self.observer.estimate(&state.joint_torque).as_slice()[..n];
        // On slices of length n (no bounds checks in the loop).
        let (tau_j, tau_d, tau_d_rate) = (
            &state.joint_torque.as_slice()[..n],
            &reference.torque.as_slice()[..n],
            &reference.torque_rate.as_slice()[..n],
        );
        let (motor_velocity, link_velocity) = (
            &state.motor_velocity.as_slice()[..n],
            &state.link_velocity.as_slice()[..n],
        );
        let (l_nom, l_dob) = (
            &self.gains.nominal.as_slice()[..n],
            &self.gains.observer.as_slice()[..n],
        );
        let nominal = &mut self.nominal.as_mut_slice()[..n];
        let disturbance = &mut self.disturbance.as_mut_slice()[..n];
        let command = &mut self.command.as_mut_slice()[..n];
        let deflection_rate = &mut self.deflection_rate.as_mut_slice()[..n];
        for i in 0..n {
            let error = tau_j[i] - tau_d[i];
            nominal[i] = tau_d_rate[i] - l_nom[i] * error;
            disturbance[i] = l_dob[i] * (estimate[i] - tau_j[i]);
            command[i] = nominal[i] + disturbance[i];
            deflection_rate[i] = motor_velocity[i] - link_velocity[i];
        }
        // (20) corrected: τ_m = τ_j + B q̈ + B D⁻¹ (v − K δ̇); the clamped command back to v.
        self.actuators.update_link_compensation(state);
        let a = &mut self.actuators;
        a.stiffness
            .gemv(&mut self.command, -1.0, &self.deflection_rate, 1.0);
        a.apply(
            state,
            &self.b_damping_inv,
            &self.damping_b_inv,
            &mut self.command,
        );
        a.stiffness
            .gemv(&mut self.command, 1.0, &self.deflection_rate, 1.0);
        // (34) with anti-windup: dτ̂/dt = v_applied − u_dob (= u when unsaturated)
        self.observer
            .integrate(state, &self.command, &self.disturbance);
        Ok(&self.actuators.motor_torque)
    }

    fn saturated(&self) -> &[bool] {
        &self.actuators.saturated
    }

    /// (20)–(21) use τ_d and τ̇_d only.
    fn uses_torque_acceleration(&self) -> bool {
        false
    }

    fn reset(&mut self) {
        self.observer.reset();
    }
}
