//! [`Integrator::ImplicitMidpoint`](super::Integrator::ImplicitMidpoint): the implicit
//! midpoint rule on the coupled motor, spring-damper and link dynamics.
//!
//! With x̄ = (x + x⁺)/2 for every state and θ⁺ = θ + h θ̇̄, q⁺ = q + h q̇̄, one step is
//!
//! ```text
//!   B (θ̇⁺ − θ̇)    = h (τ_m + τ_f(θ̇̄) − τ̄_j)                                    (25)
//!   M(q̃) (q̇⁺ − q̇) = h (τ̄_j − C q̇ − g |(q̃, ṽ) − D_l q̇̄ + τ_stop + τ_contact + τ_ext) (26)
//!   τ̄_j = K_j (θ̄ − q̄) + D_j (θ̇̄ − q̇̄)                                            (27)
//! ```
//!
//! with τ_m and τ_ext held over the step. Everything linear in the state is taken at the
//! midpoint exactly: the coupling, the link damping, the end stops and the compliant
//! contacts (linearised about the predicted midpoint configuration), and the friction
//! linearised about θ̇, τ_f(θ̇̄) ≈ τ_f(θ̇) + F′ (θ̇̄ − θ̇). M, C q̇ + g and the contact geometry
//! are evaluated at a predicted midpoint: ṽ = q̇ + (h/2) a, a the link acceleration of the
//! previous step (zero after a state is set), and q̃ = q + (h/2) ṽ; both are O(h²) off the
//! true midpoint, so their error in q̇⁺ is O(h³) per step and the step is second order
//! (the backend's side: [`crate::ReducedLinks`]).
//!
//! This module eliminates the motors. With G = (h/2) K_j + D_j and e = θ − q, the motor
//! equation reads P θ̇̄ = r + h G q̇̄ with
//!
//! ```text
//!   P = 2B + h G − h F′,   r = 2B θ̇ + h (τ_m + τ_f − F′ θ̇ − K_j e),
//! ```
//!
//! so θ̇̄ = y + X q̇̄ (y = P⁻¹ r, X = h P⁻¹ G), and the coupling torque the links see is affine
//! in their midpoint velocity, τ̄_j = a − R q̇̄ with a = K_j e + G y and R = G − h G P⁻¹ G
//! (a [`MidpointDrive`]). R is symmetric positive semi-definite (the parallel sum of G and
//! (2B − hF′)/h), so the link step stays one symmetric positive-definite solve, and the
//! motors cost one scalar equation per joint when B, K_j and D_j are diagonal (one n × n
//! factorisation and n solves otherwise).
//!
//! Properties (measured in `crates/sea-sim/tests/plant_accuracy.rs`, `docs/integrators.md`):
//! second order in h; an undamped, frictionless linear spring keeps its energy exactly
//! (the midpoint rule conserves quadratic invariants); A-stable, so bounded for any K_j,
//! D_j, B and link inertia, but not L-stable: a mode with h|λ| ≫ 1 (a stiff damper on a
//! light link) decays only by |(1 + hλ/2)/(1 − hλ/2)| per step, alternating in sign (0.96
//! at hλ = −100). Friction keeps the order where τ_f is smooth on the scale of one step;
//! where θ̇ crosses the regularisation band ±ω_ε within a step (stick–slip) the
//! linearisation about θ̇ is off by O(1) in that step, so those steps are first order. The
//! positive slope of the falling Stribeck branch is taken implicitly only up to λ_min(B)/h
//! (which keeps 2B − hF′ positive definite); beyond it, explicitly.

use super::{evaluate_friction, Actuation, SeaPlant};
use crate::error::{check_finite, SimError};
use crate::links::{LinkBackend, MidpointDrive};
use nalgebra::{DMatrix, DVector};
use sea_dynamics::dense::{cholesky_in_place, column_mut, solve_factored};
use sea_dynamics::SeaJoints;

/// The buffers of the motor elimination (module doc).
#[derive(Clone, Debug)]
pub(super) struct MotorElimination {
    /// G = (h/2) K_j + D_j for the step length `prepared_step` (NaN: none yet).
    coupling_rate: DMatrix<f64>,
    prepared_step: f64,
    /// λ_min(B) (the diagonal of B when uncoupled, per joint): the friction slope taken
    /// implicitly is at most this over h.
    slope_inertia: DVector<f64>,
    /// P, factored (coupled joints only).
    motor_matrix: DMatrix<f64>,
    /// e = θ − q (coupled joints only).
    deflection: DVector<f64>,
    /// y = P⁻¹ r.
    offset: DVector<f64>,
    /// X = h P⁻¹ G (its diagonal when uncoupled).
    gain: DMatrix<f64>,
    /// a and R of the drive.
    torque: DVector<f64>,
    rate: DMatrix<f64>,
    /// θ̇̄, the motor velocity at the midpoint.
    midpoint_velocity: DVector<f64>,
    /// B, K_j and D_j are all diagonal.
    uncoupled: bool,
}

impl MotorElimination {
    pub(super) fn new(sea: &SeaJoints) -> Self {
        let n = sea.dof();
        let b = sea.motor_inertia();
        let slope_inertia = if sea.is_uncoupled() {
            b.diagonal()
        } else {
            // B is symmetric positive definite (checked when the spec was resolved)
            let lambda = b.clone().symmetric_eigenvalues().min();
            DVector::from_element(n, lambda)
        };
        Self {
            coupling_rate: DMatrix::zeros(n, n),
            prepared_step: f64::NAN,
            slope_inertia,
            motor_matrix: DMatrix::zeros(n, n),
            deflection: DVector::zeros(n),
            offset: DVector::zeros(n),
            gain: DMatrix::zeros(n, n),
            torque: DVector::zeros(n),
            rate: DMatrix::zeros(n, n),
            midpoint_velocity: DVector::zeros(n),
            uncoupled: sea.is_uncoupled(),
        }
    }

    /// G for step length `h` (recomputed only when `h` changes).
    fn prepare(&mut self, sea: &SeaJoints, h: f64) {
        if self.prepared_step == h {
            return;
        }
        self.coupling_rate.copy_from(sea.damping());
        self.coupling_rate
            .zip_apply(sea.stiffness(), |g, k| *g += 0.5 * h * k);
        self.prepared_step = h;
    }

    /// a, R, y and X for the step (module doc); false if P is not positive definite (a NaN
    /// in the state).
    #[allow(clippy::too_many_arguments)]
    fn eliminate(
        &mut self,
        sea: &SeaJoints,
        theta: &DVector<f64>,
        omega: &DVector<f64>,
        q: &DVector<f64>,
        motor_torque: &DVector<f64>,
        friction: &DVector<f64>,
        slope: &DVector<f64>,
        h: f64,
    ) -> bool {
        self.prepare(sea, h);
        let n = theta.len();
        let (b, k, g) = (sea.motor_inertia(), sea.stiffness(), &self.coupling_rate);
        if self.uncoupled {
            for i in 0..n {
                let (bi, ki, gi) = (b[(i, i)], k[(i, i)], g[(i, i)]);
                let e = theta[i] - q[i];
                let pivot = 2.0 * bi + h * gi - h * slope[i];
                if pivot.is_nan() || pivot <= 0.0 {
                    return false;
                }
                let r = 2.0 * bi * omega[i]
                    + h * (motor_torque[i] + friction[i] - slope[i] * omega[i] - ki * e);
                let (y, x) = (r / pivot, h * gi / pivot);
                self.offset[i] = y;
                self.gain[(i, i)] = x;
                self.torque[i] = ki * e + gi * y;
                self.rate[(i, i)] = gi * (1.0 - x);
            }
            return true;
        }
        // P = 2B + hG − h F′
        self.motor_matrix.copy_from(b);
        self.motor_matrix
            .zip_apply(g, |p, gij| *p = 2.0 * *p + h * gij);
        for i in 0..n {
            self.motor_matrix[(i, i)] -= h * slope[i];
            self.deflection[i] = theta[i] - q[i];
            self.offset[i] = h * (motor_torque[i] + friction[i] - slope[i] * omega[i]);
        }
        // r = 2B θ̇ + h (τ_m + τ_f − F′ θ̇ − K e), a ← K e
        self.offset.gemv(2.0, b, omega, 1.0);
        self.offset.gemv(-h, k, &self.deflection, 1.0);
        self.torque.gemv(1.0, k, &self.deflection, 0.0);
        if !cholesky_in_place(&mut self.motor_matrix) {
            return false;
        }
        solve_factored(&self.motor_matrix, self.offset.as_mut_slice());
        self.gain.copy_from(g);
        self.gain.scale_mut(h);
        for j in 0..n {
            solve_factored(&self.motor_matrix, column_mut(&mut self.gain, j, n));
        }
        // a = K e + G y, R = G − G X (by columns: nalgebra's gemm allocates here)
        self.torque.gemv(1.0, g, &self.offset, 1.0);
        self.rate.copy_from(g);
        for j in 0..n {
            let mut rate = self.rate.column_mut(j);
            rate.gemv(-1.0, g, &self.gain.column(j), 1.0);
        }
        true
    }

    /// θ̇̄ = y + X q̇̄ for the links' midpoint velocity `link_velocity`.
    fn recover(&mut self, link_velocity: &DVector<f64>) {
        if self.uncoupled {
            for i in 0..link_velocity.len() {
                self.midpoint_velocity[i] = self.offset[i] + self.gain[(i, i)] * link_velocity[i];
            }
        } else {
            self.midpoint_velocity.copy_from(&self.offset);
            self.midpoint_velocity
                .gemv(1.0, &self.gain, link_velocity, 1.0);
        }
    }
}

impl<L: LinkBackend> SeaPlant<L> {
    /// One step of [`Integrator::ImplicitMidpoint`](super::Integrator::ImplicitMidpoint)
    /// (module doc).
    pub(super) fn step_midpoint(&mut self, h: f64) -> Result<(), SimError> {
        let elimination = &mut self.midpoint;
        match self.actuation {
            Actuation::IdealTorque => {
                self.friction.fill(0.0);
                elimination.torque.copy_from(&self.motor_torque);
                elimination.rate.fill(0.0);
                let drive = MidpointDrive {
                    torque: &elimination.torque,
                    rate: &elimination.rate,
                };
                self.links.step_midpoint(drive, &self.external, h)?;
                self.joint_torque.copy_from(&self.motor_torque);
            }
            Actuation::Sea => {
                let inertia = &elimination.slope_inertia;
                evaluate_friction(
                    &self.sea,
                    self.friction_regularization,
                    &self.motor_velocity,
                    &mut self.friction,
                    &mut self.friction_slope,
                    |i| inertia[i] / h,
                );
                if !elimination.eliminate(
                    &self.sea,
                    &self.motor_position,
                    &self.motor_velocity,
                    self.links.position(),
                    &self.motor_torque,
                    &self.friction,
                    &self.friction_slope,
                    h,
                ) {
                    return Err(SimError::Diverged {
                        time: self.time,
                        joint: self.sea.joint_names().first().cloned().unwrap_or_default(),
                        signal: "motor-side system matrix (not positive definite)",
                        value: f64::NAN,
                    });
                }
                let drive = MidpointDrive {
                    torque: &elimination.torque,
                    rate: &elimination.rate,
                };
                let link_velocity = self.links.step_midpoint(drive, &self.external, h)?;
                elimination.recover(link_velocity);
                check_finite(
                    self.time + h,
                    "motor velocity",
                    &elimination.midpoint_velocity,
                    self.sea.joint_names(),
                )?;
                // θ⁺ = θ + h θ̇̄, θ̇⁺ = 2 θ̇̄ − θ̇
                self.motor_position
                    .axpy(h, &elimination.midpoint_velocity, 1.0);
                self.motor_velocity
                    .axpy(2.0, &elimination.midpoint_velocity, -1.0);
                self.update_joint_torque();
            }
        }
        Ok(())
    }
}
