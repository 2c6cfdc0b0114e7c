//! The plant of one control period, linearised and discretised as the simulator steps it.
//!
//! Continuous, about the initial state (deviations; see [`LoopSetup`]):
//!
//! ```text
//!   B θ̈ = τ_m + τ_f − τ_j − b θ̇                                  (25), viscous friction b
//!   τ_j = K_j (θ − q) + D_j (θ̇ − q̇)                              (27)
//!   q̈   = J_q q + J_v q̇ + M⁻¹ (τ_j + τ_ext − k_stop q − (D_l + d_stop) q̇)   (26)/(22)
//! ```
//!
//! (with the link blocked, q ≡ 0 and the state is θ, θ̇ alone). One physics step of length
//! h = T / N is the implicit midpoint rule, x⁺ = x + h (A x̄ + B u), x̄ = (x + x⁺)/2, which is
//! what sea-sim's `ImplicitMidpoint` step is on a linear plant (its module doc: everything
//! linear in the state is taken at the midpoint exactly, the inputs held over the step).
//! The motor torque is held over the whole control period (zero-order hold); the
//! disturbances τ_ext and τ_f are evaluated at every physics step, as the simulation
//! evaluates its disturbance signals, so each step has its own input matrix.

use super::setup::{LinkCondition, LoopSetup};
use crate::error::AnalyzeError;
use nalgebra::{DMatrix, DVector};

/// x_{k+1} = Φ x_k + Γ τ_m,k + Σ_s Ψ_s d_{k,s} over one control period, and the sensor
/// signals y = (θ, θ̇, q, q̇, τ_j) = C x.
#[derive(Clone, Debug)]
pub(crate) struct DiscretePlant {
    /// Φ.
    pub transition: DMatrix<f64>,
    /// Γ (states × n).
    pub motor: DMatrix<f64>,
    /// Ψ_s for physics step s = 0 … N − 1 (states × 2n: τ_ext, then τ_f).
    pub disturbance_steps: Vec<DMatrix<f64>>,
    /// C (5n × states).
    pub output: DMatrix<f64>,
}

impl DiscretePlant {
    /// The plant of `setup` (checked by [`LoopSetup::check`] first). Errors: B singular, or
    /// I − hA/2 singular — the implicit midpoint step is undefined when the linearised
    /// plant has a real eigenvalue at exactly 2/h. A passive plant cannot (its eigenvalues
    /// have Re λ ≤ 0, so those of I − hA/2 have real part ≥ 1), but a free link linearised
    /// about an unstable equilibrium (gravity's falling mode) can. Near 2/h the step's
    /// eigenvalue (1 + hλ/2)/(1 − hλ/2) is large and the loop reads as unstable, which it is.
    pub fn new(setup: &LoopSetup) -> Result<Self, AnalyzeError> {
        let n = setup.dof();
        let free = setup.condition == LinkCondition::Free;
        let states = if free { 4 * n } else { 2 * n };
        let (theta, omega, q, v) = (0, n, 2 * n, 3 * n);
        let b_inv =
            setup
                .motor_inertia
                .clone()
                .try_inverse()
                .ok_or_else(|| AnalyzeError::Singular {
                    what: "the motor inertia B".into(),
                    reason: "the motor equation (25) needs B⁻¹".into(),
                })?;
        // τ_j = T x
        let mut torque_map = DMatrix::zeros(n, states);
        torque_map
            .view_mut((0, theta), (n, n))
            .copy_from(&setup.stiffness);
        torque_map
            .view_mut((0, omega), (n, n))
            .copy_from(&setup.damping);
        if free {
            torque_map
                .view_mut((0, q), (n, n))
                .copy_from(&(-&setup.stiffness));
            torque_map
                .view_mut((0, v), (n, n))
                .copy_from(&(-&setup.damping));
        }
        let mut a = DMatrix::zeros(states, states);
        let mut input = DMatrix::zeros(states, 3 * n); // τ_m, τ_ext, τ_f
        for i in 0..n {
            a[(theta + i, omega + i)] = 1.0;
        }
        // motor: θ̈ = B⁻¹ (τ_m + τ_f − τ_j − b θ̇)
        let motor_rows = -&b_inv * &torque_map;
        a.view_mut((omega, 0), (n, states)).copy_from(&motor_rows);
        for i in 0..n {
            for r in 0..n {
                a[(omega + r, omega + i)] -= b_inv[(r, i)] * setup.motor_viscous[i];
            }
        }
        input.view_mut((omega, 0), (n, n)).copy_from(&b_inv);
        input.view_mut((omega, 2 * n), (n, n)).copy_from(&b_inv);
        if free {
            let l = &setup.link;
            for i in 0..n {
                a[(q + i, v + i)] = 1.0;
            }
            // q̈ = J_q q + J_v q̇ + M⁻¹ (τ_j + τ_ext − k_stop q − d q̇)
            let mut link_rows = &l.torque * &torque_map;
            let mut position = l.position.clone();
            let mut velocity = l.velocity.clone();
            for j in 0..n {
                for r in 0..n {
                    position[(r, j)] -= l.torque[(r, j)] * l.stop_stiffness[j];
                    velocity[(r, j)] -= l.torque[(r, j)] * l.damping[j];
                }
            }
            let mut lq = link_rows.view_mut((0, q), (n, n));
            lq += &position;
            let mut lv = link_rows.view_mut((0, v), (n, n));
            lv += &velocity;
            a.view_mut((v, 0), (n, states)).copy_from(&link_rows);
            input.view_mut((v, n), (n, n)).copy_from(&l.torque);
        }
        let h = setup.control_period / setup.substeps as f64;
        let identity = DMatrix::<f64>::identity(states, states);
        let left = (&identity - &a * (0.5 * h)).lu();
        let singular = || {
            AnalyzeError::Singular {
            what: format!("I − hA/2 of the implicit midpoint physics step (h = {h} s)"),
            reason: format!(
                "the linearised plant has a real eigenvalue at 2/h = {} 1/s, where the step is undefined; change rates.physics_hz",
                2.0 / h
            ),
        }
        };
        let step = left
            .solve(&(&identity + &a * (0.5 * h)))
            .ok_or_else(singular)?;
        let step_input = left.solve(&(&input * h)).ok_or_else(singular)?;
        // Φ = Φ_h^N; Γ = Σ_s Φ_h^{N−1−s} Γ_h; Ψ_s = Φ_h^{N−1−s} Ψ_h.
        let steps = setup.substeps;
        let mut powers = vec![identity.clone()];
        for s in 1..=steps {
            let next = &step * &powers[s - 1];
            powers.push(next);
        }
        let motor_step = step_input.columns(0, n).into_owned();
        let disturbance_step = step_input.columns(n, 2 * n).into_owned();
        let mut motor = DMatrix::zeros(states, n);
        let mut disturbance_steps = Vec::with_capacity(steps);
        for s in 0..steps {
            let p = &powers[steps - 1 - s];
            motor += p * &motor_step;
            disturbance_steps.push(p * &disturbance_step);
        }
        let mut output = DMatrix::zeros(5 * n, states);
        for i in 0..n {
            output[(i, theta + i)] = 1.0;
            output[(n + i, omega + i)] = 1.0;
            if free {
                output[(2 * n + i, q + i)] = 1.0;
                output[(3 * n + i, v + i)] = 1.0;
            }
        }
        output
            .view_mut((4 * n, 0), (n, states))
            .copy_from(&torque_map);
        Ok(Self {
            transition: powers.swap_remove(steps),
            motor,
            disturbance_steps,
            output,
        })
    }

    /// Number of states.
    pub fn states(&self) -> usize {
        self.transition.nrows()
    }

    /// The sensor signals (θ, θ̇, q, q̇, τ_j) of state `x`.
    pub fn signals(&self, x: &DVector<f64>) -> DVector<f64> {
        &self.output * x
    }
}
