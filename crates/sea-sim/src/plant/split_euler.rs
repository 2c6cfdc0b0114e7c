//! [`Integrator::SplitEuler`](super::Integrator::SplitEuler): the motor half step, then the
//! link half step towards the new motor state.
//!
//! The motor side first, semi-implicit in the motor velocity (coupling and friction
//! linearised at the end of the step, link velocity from the start),
//!
//! ```text
//!   (B + h G − h F′) θ̇⁺ = B θ̇ + h (τ_m + τ_f − F′ θ̇ − K_j (θ − q) + G q̇),  G = h K_j + D_j,
//!   θ⁺ = θ + h θ̇⁺,
//! ```
//!
//! (F′ = min(dτ_f/dθ̇, 0), the dissipative part of the friction slope), then the link side
//! towards (θ⁺, θ̇⁺), implicit in the link velocity ([`JointDrive::Spring`]). Each half is
//! implicit in its own velocity, so the relative velocity across a pure damper decays by
//! 1/((1 + hD/B)(1 + hD/M)) per step whatever the stiffness: the split is stable for any
//! K_j, D_j (L-stable in them) and is first-order accurate; it takes energy out of an
//! undamped spring at a rate of about ½ h ω² of the spring's energy.
//!
//! Cost: G and B + h G are computed once per step length; per step only the friction slope
//! F′ changes the diagonal. With diagonal B, K_j and D_j (every spec without a `[matrices]`
//! table) the motor step is one scalar equation per joint; otherwise it is one dense
//! Cholesky solve (`sea_dynamics::dense`), as is the reduced-coordinate link step.

use super::{evaluate_friction, Actuation, SeaPlant};
use crate::error::{check_finite, SimError};
use crate::links::{JointDrive, LinkBackend};
use nalgebra::{DMatrix, DVector};
use sea_dynamics::dense::{cholesky_solve_in_place, columns};
use sea_dynamics::SeaJoints;

/// The buffers of the motor half step.
#[derive(Clone, Debug)]
pub(super) struct MotorHalfStep {
    system: DMatrix<f64>,
    rhs: DVector<f64>,
    /// G = h K_j + D_j and B + h G for the step length `prepared_step` (NaN: none yet).
    coupling_rate: DMatrix<f64>,
    motor_system: DMatrix<f64>,
    prepared_step: f64,
    /// B, K_j and D_j are all diagonal: the motor half step is one scalar equation per joint.
    uncoupled: bool,
}

impl MotorHalfStep {
    pub(super) fn new(sea: &SeaJoints) -> Self {
        let n = sea.dof();
        Self {
            system: DMatrix::zeros(n, n),
            rhs: DVector::zeros(n),
            coupling_rate: DMatrix::zeros(n, n),
            motor_system: DMatrix::zeros(n, n),
            prepared_step: f64::NAN,
            uncoupled: sea.is_uncoupled(),
        }
    }

    /// G = h K_j + D_j and B + h G for step length `h`: they change only with `h`, so they
    /// are recomputed only when it does (the runner keeps it fixed).
    fn prepare(&mut self, sea: &SeaJoints, h: f64) {
        if self.prepared_step == h {
            return;
        }
        self.coupling_rate.copy_from(sea.damping());
        self.coupling_rate
            .zip_apply(sea.stiffness(), |g, k| *g += h * k);
        self.motor_system.copy_from(sea.motor_inertia());
        self.motor_system
            .zip_apply(&self.coupling_rate, |s, g| *s += h * g);
        self.prepared_step = h;
    }
}

impl<L: LinkBackend> SeaPlant<L> {
    /// One step of [`Integrator::SplitEuler`](super::Integrator::SplitEuler) (module doc).
    pub(super) fn step_split_euler(&mut self, h: f64) -> Result<(), SimError> {
        let torque = match self.actuation {
            Actuation::IdealTorque => {
                self.friction.fill(0.0);
                self.links
                    .step(JointDrive::Torque(&self.motor_torque), &self.external, h)?
            }
            Actuation::Sea => {
                self.step_motors(h)?;
                self.links.step(
                    JointDrive::Spring {
                        sea: &self.sea,
                        motor_position: &self.motor_position,
                        motor_velocity: &self.motor_velocity,
                    },
                    &self.external,
                    h,
                )?
            }
        };
        self.joint_torque.copy_from(torque);
        Ok(())
    }

    /// The motor half step (see the module doc).
    fn step_motors(&mut self, h: f64) -> Result<(), SimError> {
        // only the dissipative part of the slope is taken implicitly; the falling Stribeck
        // branch (slope > 0) stays explicit so the system matrix stays positive definite
        evaluate_friction(
            &self.sea,
            self.friction_regularization,
            &self.motor_velocity,
            &mut self.friction,
            &mut self.friction_slope,
            |_| 0.0,
        );
        let step = &mut self.split;
        step.prepare(&self.sea, h);
        let n = step.rhs.len();
        let (q, qd) = (self.links.position(), self.links.velocity());
        let (b, k, g) = (
            self.sea.motor_inertia(),
            self.sea.stiffness(),
            &step.coupling_rate,
        );
        let uncoupled = step.uncoupled;
        if !uncoupled {
            step.system.copy_from(&step.motor_system);
        }
        let mut singular = false;
        for i in 0..n {
            let (v, slope) = (self.motor_velocity[i], self.friction_slope[i]);
            let rhs = h * (self.motor_torque[i] + self.friction[i] - slope * v);
            if uncoupled {
                // one scalar equation per joint: B, K_j, D_j (so G) are diagonal
                let pivot = step.motor_system[(i, i)] - h * slope;
                let e = self.motor_position[i] - q[i];
                singular |= pivot.is_nan() || pivot <= 0.0;
                step.rhs[i] =
                    (rhs + b[(i, i)] * v + h * (g[(i, i)] * qd[i] - k[(i, i)] * e)) / pivot;
            } else {
                step.system[(i, i)] -= h * slope;
                step.rhs[i] = rhs;
            }
        }
        if !uncoupled {
            // rhs += B θ̇ + h (G q̇ − K (θ − q)), one pass over the columns
            for (j, ((bj, kj), gj)) in columns(b).zip(columns(k)).zip(columns(g)).enumerate() {
                let (v, e, w) = (self.motor_velocity[j], self.motor_position[j] - q[j], qd[j]);
                for (((r, bij), kij), gij) in
                    step.rhs.as_mut_slice().iter_mut().zip(bj).zip(kj).zip(gj)
                {
                    *r += bij * v + h * (gij * w - kij * e);
                }
            }
            singular = !cholesky_solve_in_place(&mut step.system, &mut step.rhs);
        }
        if singular {
            return Err(SimError::Diverged {
                time: self.time,
                joint: self.sea.joint_names().first().cloned().unwrap_or_default(),
                signal: "motor-side system matrix (not positive definite)",
                value: f64::NAN,
            });
        }
        check_finite(
            self.time + h,
            "motor velocity",
            &step.rhs,
            self.sea.joint_names(),
        )?;
        self.motor_velocity.copy_from(&step.rhs);
        self.motor_position.axpy(h, &step.rhs, 1.0);
        Ok(())
    }
}
