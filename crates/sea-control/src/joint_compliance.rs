//! Joint-space compliance with gravity compensation, the outer loop of the paper's
//! experiments (31).

use crate::error::{check_finite, check_len, ControlError};
use crate::outer_loop::OuterLoop;
use crate::reference_filter::{ReferenceFilter, ReferenceStep, VectorReference};
use crate::state::{AccelerationSource, JointState, TorqueReference};
use crate::torque_loop::check_gains;
use nalgebra::{DVector, Dyn};
use sea_dynamics::{gravity, gravity_and_rate, Model, Workspace};
use std::sync::Arc;

/// Where (31) evaluates the gravity compensation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GravityCompensation {
    /// No gravity term.
    Off,
    /// g(q_d), as in (31): constant while the target is.
    AtTarget,
    /// g(q), the measured configuration.
    AtMeasured,
}

/// Settings of [`JointCompliance`].
#[derive(Clone, Debug, PartialEq)]
pub struct JointComplianceConfig {
    /// K_d per joint [N·m/rad] (Table II: 100).
    pub stiffness: DVector<f64>,
    /// D_d per joint [N·m·s/rad] (Table II: 20; SEA low gain 5).
    pub damping: DVector<f64>,
    /// Where g is evaluated.
    pub gravity: GravityCompensation,
    /// What a jump of the target does to τ̇_d.
    pub step: ReferenceStep,
    /// Where q̈ in τ̇_d = −K_d q̇ − D_d q̈ comes from.
    pub acceleration: AccelerationSource,
}

/// τ_d = K_d (q_d − q) − D_d q̇ + g(·)   (31), with its derivatives for the torque loops:
///
/// - τ̇_d = K_d (q̇_r − q̇) − D_d q̈ + ġ,
/// - τ̈_d = K_d (q̈_r − q̈) − D_d q⃛ + ġ-rate neglected,
///
/// where q_r is the target as [`ReferenceStep`] shapes it (q̇_r = q̈_r = 0 for
/// [`ReferenceStep::Ignore`]) and ġ = (∂g/∂q) q̇ (at the measured configuration) or
/// (∂g/∂q) q̇_r (at the target), computed analytically with g in one pass
/// ([`sea_dynamics::gravity_and_rate`]). The second derivative of g is left out of τ̈_d
/// (gravity changes slowly next to the spring dynamics the SEA loop shapes).
#[derive(Clone, Debug)]
pub struct JointCompliance {
    model: Arc<Model>,
    ws: Workspace,
    joint_names: Vec<String>,
    config: JointComplianceConfig,
    target: DVector<f64>,
    reference_filter: ReferenceFilter<VectorReference<Dyn>>,
    reference: TorqueReference,
    gravity: GravityTerms,
}

impl JointCompliance {
    /// For `model`'s joints, holding `target` (q_d).
    pub fn new(
        model: Arc<Model>,
        config: JointComplianceConfig,
        target: DVector<f64>,
    ) -> Result<Self, ControlError> {
        let joint_names: Vec<String> = model.joint_names().map(String::from).collect();
        let n = joint_names.len();
        check_gains("stiffness K_d", &config.stiffness, &joint_names)?;
        check_gains("damping D_d", &config.damping, &joint_names)?;
        check_len("target", &target, n)?;
        check_finite("target", &target, &joint_names)?;
        Ok(Self {
            ws: Workspace::new(&model),
            model,
            joint_names,
            reference_filter: ReferenceFilter::new(config.step, VectorReference::zeros(Dyn(n)))?,
            config,
            target,
            reference: TorqueReference::zeros(n),
            gravity: GravityTerms::zeros(n),
        })
    }

    /// Sets a new target q_d (takes effect at the next cycle, shaped by [`ReferenceStep`]).
    pub fn set_target(&mut self, target: &DVector<f64>) -> Result<(), ControlError> {
        check_len("target", target, self.joint_names.len())?;
        check_finite("target", target, &self.joint_names)?;
        self.target.copy_from(target);
        Ok(())
    }

    /// The target q_d.
    pub fn target(&self) -> &DVector<f64> {
        &self.target
    }
}

/// Buffers for g and ġ, with g kept for the configuration it was last evaluated at.
#[derive(Clone, Debug)]
struct GravityTerms {
    now: DVector<f64>,
    rate: DVector<f64>,
    /// The configuration `now` is g of, when `evaluated` is set.
    evaluated_at: DVector<f64>,
    evaluated: bool,
}

impl GravityTerms {
    fn zeros(n: usize) -> Self {
        Self {
            now: DVector::zeros(n),
            rate: DVector::zeros(n),
            evaluated_at: DVector::zeros(n),
            evaluated: false,
        }
    }

    /// g at `at` into `now`, and ġ along `rate` into `rate`: one pass of
    /// [`gravity_and_rate`] while `rate` is not zero; otherwise ġ = 0 and g is recomputed
    /// only when `at` differs from the configuration of the last evaluation (for g(q_d)
    /// with a held target: once).
    fn update(
        &mut self,
        model: &Model,
        ws: &mut Workspace,
        at: &DVector<f64>,
        rate: &DVector<f64>,
    ) -> Result<(), ControlError> {
        if rate.iter().any(|v| *v != 0.0) {
            let (g, g_rate) = gravity_and_rate(model, ws, at, rate)?;
            self.now.copy_from(g);
            self.rate.copy_from(g_rate);
        } else {
            self.rate.fill(0.0);
            if self.evaluated && self.evaluated_at == *at {
                return Ok(());
            }
            self.now.copy_from(gravity(model, ws, at)?);
        }
        self.evaluated_at.copy_from(at);
        self.evaluated = true;
        Ok(())
    }

    /// g and ġ are zero (no gravity compensation).
    fn clear(&mut self) {
        self.now.fill(0.0);
        self.rate.fill(0.0);
        self.evaluated = false;
    }
}

impl OuterLoop for JointCompliance {
    fn desired_torque(&mut self, state: &JointState) -> Result<&TorqueReference, ControlError> {
        let n = self.joint_names.len();
        for (signal, v) in [
            ("link position", &state.link_position),
            ("link velocity", &state.link_velocity),
            ("link jerk", &state.link_jerk),
        ] {
            check_len(signal, v, n)?;
            check_finite(signal, v, &self.joint_names)?;
        }
        let qdd = state.acceleration(self.config.acceleration, "JointCompliance")?;
        check_finite("link acceleration", qdd, &self.joint_names)?;
        self.reference_filter.update(&self.target, state.period);
        match self.config.gravity {
            GravityCompensation::Off => self.gravity.clear(),
            GravityCompensation::AtTarget => {
                let r = self.reference_filter.reference();
                self.gravity
                    .update(&self.model, &mut self.ws, &r.position, &r.velocity)?
            }
            GravityCompensation::AtMeasured => self.gravity.update(
                &self.model,
                &mut self.ws,
                &state.link_position,
                &state.link_velocity,
            )?,
        }
        // On slices of length n (no bounds checks in the loop).
        let (k, d) = (
            &self.config.stiffness.as_slice()[..n],
            &self.config.damping.as_slice()[..n],
        );
        let r = self.reference_filter.reference();
        let (r_q, r_v, r_a) = (
            &r.position.as_slice()[..n],
            &r.velocity.as_slice()[..n],
            &r.acceleration.as_slice()[..n],
        );
        let (q, v, a, jerk) = (
            &state.link_position.as_slice()[..n],
            &state.link_velocity.as_slice()[..n],
            &qdd.as_slice()[..n],
            &state.link_jerk.as_slice()[..n],
        );
        let (g, g_rate) = (
            &self.gravity.now.as_slice()[..n],
            &self.gravity.rate.as_slice()[..n],
        );
        let out = &mut self.reference;
        let torque = &mut out.torque.as_mut_slice()[..n];
        let torque_rate = &mut out.torque_rate.as_mut_slice()[..n];
        let torque_acceleration = &mut out.torque_acceleration.as_mut_slice()[..n];
        for i in 0..n {
            torque[i] = k[i] * (r_q[i] - q[i]) - d[i] * v[i] + g[i];
            torque_rate[i] = k[i] * (r_v[i] - v[i]) - d[i] * a[i] + g_rate[i];
            torque_acceleration[i] = k[i] * (r_a[i] - a[i]) - d[i] * jerk[i];
        }
        Ok(&self.reference)
    }

    fn reset(&mut self) {
        self.reference_filter.reset();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// g(q_d) is kept between cycles only while q_d stays put: after `set_target` τ_d must
    /// carry g at the new target, as `sea_dynamics::gravity` evaluates it there, and with a
    /// held target (q̇_r = 0) τ̇_d has no ġ part. On the 7-DOF iiwa14, whose g depends on q.
    #[test]
    fn gravity_at_target_follows_a_new_target() {
        let urdf = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../robots/iiwa14/iiwa14.urdf"
        );
        let model = Arc::new(Model::from_urdf_file(urdf).expect("the iiwa14 URDF loads"));
        let n = model.nv();
        let (k, d) = (100.0, 20.0);
        let config = JointComplianceConfig {
            stiffness: DVector::from_element(n, k),
            damping: DVector::from_element(n, d),
            gravity: GravityCompensation::AtTarget,
            step: ReferenceStep::Ignore,
            acceleration: AccelerationSource::Numeric,
        };
        let first = DVector::from_fn(n, |i, _| 0.3 + 0.1 * i as f64);
        let second = DVector::from_fn(n, |i, _| -0.7 + 0.05 * i as f64);
        let mut outer = JointCompliance::new(model.clone(), config, first.clone()).unwrap();
        let mut ws = Workspace::new(&model);
        let mut state = JointState::zeros(n);
        state.period = 1e-3;
        state.link_position.fill(0.1);
        state.link_velocity.fill(0.5);
        state.link_acceleration.fill(-2.0);
        let g_first = gravity(&model, &mut ws, &first).unwrap().clone();
        let g_second = gravity(&model, &mut ws, &second).unwrap().clone();
        assert!(
            (&g_first - &g_second).amax() > 1.0,
            "g must differ between the targets"
        );
        for (target, g) in [(&first, &g_first), (&first, &g_first), (&second, &g_second)] {
            outer.set_target(target).unwrap();
            let r = outer.desired_torque(&state).unwrap();
            for i in 0..n {
                let expected = k * (target[i] - 0.1) - d * 0.5 + g[i];
                assert_eq!(r.torque[i], expected, "τ_d of joint {i} at target {target}");
                assert_eq!(r.torque_rate[i], k * -0.5 - d * -2.0, "τ̇_d of joint {i}");
            }
        }
    }
}
