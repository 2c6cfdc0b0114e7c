//! Cartesian (task-space) compliance of one frame with gravity compensation: the
//! task-space counterpart of (31), as an [`OuterLoop`] for the SEA torque loops.

use crate::error::{check_finite, check_len, ControlError};
use crate::outer_loop::OuterLoop;
use crate::reference_filter::{PoseReference, ReferenceFilter, ReferenceStep};
use crate::state::{AccelerationSource, JointState, TorqueReference};
use crate::torque_loop::check_gains;
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Vector3, Vector6};
use sea_dynamics::dense::{cholesky_in_place, solve_factored};
use sea_dynamics::{gravity, gravity_and_rate, so3, Force, Model, Motion, Placement, Workspace};
use std::sync::Arc;

/// Settings of [`CartesianCompliance`]. 6-vectors and 6×6 matrices are ordered linear
/// first, then angular, like the frame Jacobian.
#[derive(Clone, Debug, PartialEq)]
pub struct CartesianComplianceConfig {
    /// K_x: symmetric positive semi-definite. Translational block [N/m], rotational block
    /// [N·m/rad], coupling blocks [N/rad].
    pub stiffness: Matrix6<f64>,
    /// D_x: symmetric positive semi-definite. [N·s/m], [N·m·s/rad], [N·s/rad].
    pub damping: Matrix6<f64>,
    /// Add g(q) at the measured configuration.
    pub gravity_compensation: bool,
    /// D_n per joint [N·m·s/rad], ≥ 0, damping of the self-motion (all zeros: off).
    pub null_space_damping: DVector<f64>,
    /// λ² > 0 of the regularised projector N = I − Jᵀ (J Jᵀ + λ² I)⁻¹ J, in the units of
    /// J Jᵀ (m² for the linear rows, 1 for the angular ones; the same number is added to
    /// all six). Default 1e-4 (λ = 1 cm): far from singularities N is the exact static
    /// projector to within λ²/σ_min².
    pub null_space_regularization: f64,
    /// What a jump of the target pose does to τ̇_d and τ̈_d.
    pub step: ReferenceStep,
    /// Where q̈ (for τ̇_d and τ̈_d) comes from.
    pub acceleration: AccelerationSource,
}

impl CartesianComplianceConfig {
    /// Diagonal K_x and D_x for an `n`-joint robot, gravity compensation on, no null-space
    /// damping (λ² = 1e-4), [`ReferenceStep::Ignore`], numeric q̈.
    pub fn diagonal(n: usize, stiffness: Vector6<f64>, damping: Vector6<f64>) -> Self {
        Self {
            stiffness: Matrix6::from_diagonal(&stiffness),
            damping: Matrix6::from_diagonal(&damping),
            gravity_compensation: true,
            null_space_damping: DVector::zeros(n),
            null_space_regularization: 1e-4,
            step: ReferenceStep::Ignore,
            acceleration: AccelerationSource::Numeric,
        }
    }
}

/// Compliance of one frame (the end effector) about a target pose:
///
/// τ_d = Jᵀ (K_x e_x − D_x ẋ) + g(q) − N D_n N q̇
///
/// - J: the frame Jacobian in local-world-aligned coordinates (6×n, rows linear then
///   angular): ẋ = J q̇ is the velocity of the frame origin and the angular velocity of the
///   frame, both in world axes;
/// - e_x = (p_r − p, log(R_r Rᵀ)): position error and orientation error, with (p, R) the
///   frame's world placement and (p_r, R_r) the target as [`ReferenceStep`] shapes it. The
///   orientation error is the rotation vector (axis·angle, angle in [0, π]) of
///   R_err = R_r Rᵀ, the rotation that takes the frame to the target, expressed in world
///   axes ([`CartesianCompliance::orientation_error`]; robust up to and at π, where the
///   sign of the axis is arbitrary). With an isotropic rotational stiffness k (and no
///   translation–rotation coupling in K_x) the rotational part k·log(R_r Rᵀ) is the
///   gradient of the potential ½ k θ², so the spring is conservative and, with D_x ⪰ 0,
///   the law passive;
/// - g(q): gravity at the measured configuration (optional);
/// - N = I − Jᵀ (J Jᵀ + λ² I)⁻¹ J: the static (unweighted, Jᵀ-based) null-space
///   projector, regularised so that it stays defined at singularities. It is symmetric
///   with eigenvalues λ²/(σ_i² + λ²) ∈ (0, 1] (σ_i the singular values of J), so
///   q̇ᵀ N D_n N q̇ = |D_n^½ N q̇|² ≥ 0: the null-space term only dissipates, for any
///   diagonal D_n ≥ 0. Projecting q̇ first (N q̇, the self-motion velocity) means it does
///   not damp the task motion, which D_x already does; for a uniform D_n it equals the
///   textbook N D_n q̇ up to O(λ²). J τ_null = λ² (J Jᵀ + λ² I)⁻¹ J D_n N q̇, i.e. the
///   null-space torque produces no end-effector force to within λ²/σ_min²
///   ([`CartesianCompliance::null_space_torque`]).
///
/// **Derivatives.** τ̇_d is analytic, from the same kinematic pass as τ_d: sea-dynamics'
/// [`sea_dynamics::gravity_and_rate`] gives g, ġ = (∂g/∂q) q̇ and the rates Ṡ_j = v_j × S_j
/// of the world joint axes, from which J̇ (column j: (v̇_O + ω̇ × p + ω × ṗ, ω̇)) and
/// ẍ = J̇ q̇ + J q̈ follow; the error moves as ė = (ṗ_r − ṗ, J_l⁻¹(φ) (ω_r − R_err ω)) with
/// J_l the left Jacobian of SO(3) at φ = log(R_err) and ω the frame's angular velocity;
/// then Ḟ = K_x ė − D_x ẍ and τ̇_d = J̇ᵀ F + Jᵀ Ḟ + ġ − d/dt(N D_n N q̇), the last with
/// Ṅ = −J̇ᵀ A⁻¹ J − Jᵀ A⁻¹ (J̇ − Ȧ A⁻¹ J), A = J Jᵀ + λ² I.
///
/// τ̈_d (read only by the standard SEA's loop (30)) is a second central difference of τ_d
/// along the motion: with x = (q, q̇, p_r, R_r), x(t ± h) ≈ x ± h ẋ + ½ h² ẍ,
/// ẋ = (q̇, q̈, ṗ_r, ω_r), ẍ = (q̈, q⃛, p̈_r, ω̇_r), R_r(t ± h) ≈ exp(±h ω_r + ½ h² ω̇_r) R_r,
/// τ̈_d = (τ_+ − 2 τ_0 + τ_−) / h² (error O(h²); it contains every term, J̈ and g̈
/// included, that a hand-written τ̈_d would have to drop), h =
/// [`CartesianCompliance::DERIVATIVE_STEP`] = 1e-4 s. The step balances the truncation
/// error (h²/12 · d⁴τ/dt⁴) against rounding (~4 ε |τ| / h², ~4e-6 N·m/s² for |τ| ~ 50 N·m),
/// both far below the signal. When the torque loop does not read τ̈_d
/// ([`OuterLoop::set_torque_acceleration_needed`], set by [`crate::ControlCycle::new`]) the
/// two probes are skipped and τ̈_d is left zero. On the xArm7 τ̇_d and τ̈_d match finite
/// differences of τ_d along a trajectory (tests/integration/cartesian_compliance.rs). τ_d
/// is affine in q̇, so large q̈ or q⃛ (collisions) are differentiated exactly; q̈ comes from
/// [`CartesianComplianceConfig::acceleration`], q⃛ from the estimator. For
/// [`ReferenceStep::Ignore`] the target is piecewise constant (ṗ_r = ω_r = 0): τ_d jumps
/// when it is set and the impulse in τ̇_d is dropped, as in [`crate::JointCompliance`].
///
/// **Reference filter** ([`ReferenceStep::Filter`], ω = 1/T): the critically damped
/// second-order filter of [`crate::JointCompliance`] on the position,
/// p̈_r = ω² (p_t − p_r) − 2ω ṗ_r, and the same filter on SO(3) driven by the rotation
/// vector from the filtered orientation to the target:
/// ω̇_r = ω² log(R_t R_rᵀ) − 2ω ω_r, R_r ← exp(dt ω_r) R_r (world angular velocity;
/// semi-implicit Euler at the control period, the orientation kept as a unit quaternion).
/// The filter starts at rest at the target on the first cycle and after [`OuterLoop::reset`].
///
/// **Inputs.** A wrong size, or a NaN or infinite entry of q, q̇, q̈ (from
/// [`CartesianComplianceConfig::acceleration`]) or q⃛, is an error naming the signal and
/// the joint ([`ControlError::NotFinite`]), and the controller is left as it was (the
/// reference filter advances only when a cycle succeeds).
///
/// **Cost.** One kinematic pass per cycle for τ_d and τ̇_d ([`gravity_and_rate`] leaves the
/// body placements, world joint axes S_j and their rates Ṡ_j in the workspace), two more
/// when τ̈_d is needed (the probes, [`gravity`] only). J and J̇ are not formed: Jᵀ F and
/// J̇ᵀ F + Jᵀ Ḟ are the world axes and their rates paired with the wrench moved to the
/// world origin, and ẋ, ẍ come from the frame's twist Σ S_j q̇_j and its rate (the columns
/// are formed only for the null-space projector). Allocation-free after construction.
#[derive(Clone, Debug)]
pub struct CartesianCompliance {
    kernel: Kernel,
    joint_names: Vec<String>,
    acceleration: AccelerationSource,
    target: Placement,
    filter: ReferenceFilter<PoseReference>,
    reference: TorqueReference,
    probe_position: DVector<f64>,
    probe_velocity: DVector<f64>,
    torque_plus: DVector<f64>,
    torque_minus: DVector<f64>,
    torque_nominal: DVector<f64>,
    rate_nominal: DVector<f64>,
    /// Compute τ̈_d (by the two probes); off when the torque loop does not use it.
    torque_acceleration: bool,
}

impl CartesianCompliance {
    /// The probe step h (seconds) of the directional derivatives (see the type's docs).
    pub const DERIVATIVE_STEP: f64 = 1e-4;

    /// Compliance of frame `frame` (a link or joint name of `model`, see
    /// [`Model::frame_index`]) about `target` (its desired world placement).
    pub fn new(
        model: Arc<Model>,
        frame: &str,
        config: CartesianComplianceConfig,
        target: Placement,
    ) -> Result<Self, ControlError> {
        let joint_names: Vec<String> = model.joint_names().map(String::from).collect();
        let n = joint_names.len();
        let frame_index = model
            .frame_index(frame)
            .ok_or_else(|| ControlError::InvalidConfig {
                field: "frame",
                joint: None,
                reason: format!(
                    "the model '{}' has no frame named '{frame}' (its frames: {})",
                    model.name(),
                    model
                        .frames()
                        .iter()
                        .map(|f| f.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            })?;
        check_gain_matrix("stiffness K_x", &config.stiffness)?;
        check_gain_matrix("damping D_x", &config.damping)?;
        check_gains(
            "null-space damping D_n",
            &config.null_space_damping,
            &joint_names,
        )?;
        let lambda = config.null_space_regularization;
        if !(lambda.is_finite() && lambda > 0.0) {
            return Err(ControlError::InvalidConfig {
                field: "null_space_regularization",
                joint: None,
                reason: format!("λ² must be positive and finite, got {lambda}"),
            });
        }
        let filter = ReferenceFilter::new(config.step, PoseReference::identity())?;
        let frame_name = frame.to_string();
        check_target(&target, &frame_name)?;
        let f = &model.frames()[frame_index];
        let (body, offset) = (f.body, f.placement);
        let support: Vec<usize> = (0..n)
            .filter(|&j| body.is_some_and(|b| model.is_ancestor(j, b)))
            .collect();
        let kernel = Kernel {
            ws: Workspace::new(&model),
            model,
            frame: frame_index,
            frame_name,
            body,
            offset,
            columns: vec![Vector6::zeros(); support.len()],
            column_rates: vec![Vector6::zeros(); support.len()],
            support,
            stiffness: TaskGain::new(config.stiffness),
            damping: TaskGain::new(config.damping),
            gravity_compensation: config.gravity_compensation,
            null_space_on: config.null_space_damping.iter().any(|&d| d > 0.0),
            null_space_damping: config.null_space_damping,
            regularization: lambda,
            placement: Placement::identity(),
            error: Vector6::zeros(),
            wrench: Vector6::zeros(),
            null_space_torque: DVector::zeros(n),
            projected: DVector::zeros(n),
            null_space_rate: DVector::zeros(n),
        };
        Ok(Self {
            kernel,
            joint_names,
            acceleration: config.acceleration,
            target,
            filter,
            reference: TorqueReference::zeros(n),
            probe_position: DVector::zeros(n),
            probe_velocity: DVector::zeros(n),
            torque_plus: DVector::zeros(n),
            torque_minus: DVector::zeros(n),
            torque_nominal: DVector::zeros(n),
            rate_nominal: DVector::zeros(n),
            torque_acceleration: true,
        })
    }

    /// Sets a new target pose (world placement of the frame), taking effect at the next
    /// cycle, shaped by [`ReferenceStep`]. The rotation must be orthonormal (to 1e-6) with
    /// determinant +1; a rejected target leaves the old one in place.
    pub fn set_target(&mut self, target: Placement) -> Result<(), ControlError> {
        check_target(&target, &self.kernel.frame_name)?;
        self.target = target;
        Ok(())
    }

    /// The target pose as set.
    pub fn target(&self) -> &Placement {
        &self.target
    }

    /// The target as the last cycle used it, (p_r, R_r) (filtered for
    /// [`ReferenceStep::Filter`]).
    pub fn reference_pose(&self) -> Placement {
        let pose = self.filter.reference();
        Placement::new(pose.orientation.rotation, pose.position.position)
    }

    /// The controlled frame's index in [`Model::frames`].
    pub fn frame(&self) -> usize {
        self.kernel.frame
    }

    /// The controlled frame's name.
    pub fn frame_name(&self) -> &str {
        &self.kernel.frame_name
    }

    /// World placement (p, R) of the frame at the last cycle's q.
    pub fn frame_placement(&self) -> &Placement {
        &self.kernel.placement
    }

    /// The local-world-aligned frame Jacobian J (6×n) at the last cycle's q, formed on
    /// request from the kinematics that cycle left (the law itself does not form it; this
    /// allocates).
    pub fn jacobian(&self) -> DMatrix<f64> {
        let k = &self.kernel;
        let mut jacobian = DMatrix::zeros(6, k.null_space_damping.len());
        for &j in &k.support {
            jacobian
                .column_mut(j)
                .copy_from(&lwa_column(k.ws.joint_axis(j), &k.placement.translation));
        }
        jacobian
    }

    /// e_x = (p_r − p, log(R_r Rᵀ)) of the last cycle.
    pub fn pose_error(&self) -> &Vector6<f64> {
        &self.kernel.error
    }

    /// The task-space wrench F = K_x e_x − D_x ẋ of the last cycle (force, then moment
    /// about the frame origin, world axes); τ_d = Jᵀ F + g − N D_n N q̇.
    pub fn wrench(&self) -> &Vector6<f64> {
        &self.kernel.wrench
    }

    /// The null-space damping torque N D_n N q̇ of the last cycle (subtracted in τ_d).
    pub fn null_space_torque(&self) -> &DVector<f64> {
        &self.kernel.null_space_torque
    }

    /// The orientation error of `actual` with respect to `desired` (both world rotations):
    /// the rotation vector of R_err = desired · actualᵀ in world axes, log(R_err), with
    /// angle in [0, π] — the rotation that takes `actual` to `desired`. Accurate to
    /// rounding at every angle ([`sea_dynamics::so3::log`]).
    pub fn orientation_error(desired: &Matrix3<f64>, actual: &Matrix3<f64>) -> Vector3<f64> {
        so3::log(&(desired * actual.transpose()))
    }
}

/// The part of the controller that evaluates τ_d at one (q, q̇, p_r, R_r).
#[derive(Clone, Debug)]
struct Kernel {
    model: Arc<Model>,
    ws: Workspace,
    frame: usize,
    frame_name: String,
    /// The body the frame is attached to, and its placement there.
    body: Option<usize>,
    offset: Placement,
    /// Joints that move the frame (ancestors of its body): the non-zero Jacobian columns.
    support: Vec<usize>,
    /// Those columns of J, and of J̇, for the null-space projector (formed only when it is on).
    columns: Vec<Vector6<f64>>,
    column_rates: Vec<Vector6<f64>>,
    stiffness: TaskGain,
    damping: TaskGain,
    gravity_compensation: bool,
    null_space_on: bool,
    null_space_damping: DVector<f64>,
    regularization: f64,
    // Results of the last evaluation.
    placement: Placement,
    error: Vector6<f64>,
    wrench: Vector6<f64>,
    null_space_torque: DVector<f64>,
    projected: DVector<f64>,
    null_space_rate: DVector<f64>,
}

/// Where the kernel evaluates τ_d: the joint state and the reference pose.
#[derive(Clone, Copy)]
struct KernelInput<'a> {
    q: &'a DVector<f64>,
    v: &'a DVector<f64>,
    p_r: &'a Vector3<f64>,
    r_r: &'a Matrix3<f64>,
}

/// What τ̇_d needs beyond [`KernelInput`] (q̈, the reference's ṗ_r and world ω_r), and
/// where it goes.
struct RateRequest<'a> {
    qdd: &'a DVector<f64>,
    p_r_rate: &'a Vector3<f64>,
    w_r: &'a Vector3<f64>,
    out: &'a mut DVector<f64>,
}

impl Kernel {
    /// τ_d at `input` into `out` and, when asked, τ̇_d into `rate.out` (see the type's docs:
    /// one kinematic pass either way).
    ///
    /// J is not formed (only the null-space projector needs its columns). The LWA column
    /// J_j is the world axis S_j (ω part a_j, linear part the velocity of the body point at
    /// the world origin) seen at the frame origin p, and the wrench W = (f, m) at p is the
    /// world wrench F = (m + p × f, f) about the world origin: the same motion and the same
    /// force, so the same power, (Jᵀ W)_j = S_j · F. Along the motion
    /// (J̇ᵀ W + Jᵀ Ẇ)_j = d/dt (S_j · F) = Ṡ_j · F + S_j · Ḟ with
    /// Ḟ = (ṁ + ṗ × f + p × ḟ, ḟ). The frame's motion comes from the body's world twist
    /// V = Σ_j S_j q̇_j and its rate V̇ = Σ_j (Ṡ_j q̇_j + S_j q̈_j) over the support:
    /// ẋ = J q̇ = (V_O + ω × p, ω) with ω = V_ω, and
    /// ẍ = J̇ q̇ + J q̈ = (V̇_O + ω̇ × p + ω × ṗ, ω̇) with ω̇ = V̇_ω.
    fn evaluate(
        &mut self,
        input: KernelInput<'_>,
        out: &mut DVector<f64>,
        mut rate: Option<RateRequest<'_>>,
    ) -> Result<(), ControlError> {
        let (q, v) = (input.q, input.v);
        // One kinematic pass: g(q) (and ġ) also leave the body placements, the world joint
        // axes S_j (and their rates Ṡ_j) in the workspace (sea-dynamics computes gravity in
        // world coordinates).
        match &mut rate {
            Some(rate) => {
                let (g, g_rate) = gravity_and_rate(&self.model, &mut self.ws, q, v)?;
                if self.gravity_compensation {
                    out.copy_from(g);
                    rate.out.copy_from(g_rate);
                } else {
                    out.fill(0.0);
                    rate.out.fill(0.0);
                }
            }
            None => {
                let g = gravity(&self.model, &mut self.ws, q)?;
                if self.gravity_compensation {
                    out.copy_from(g);
                } else {
                    out.fill(0.0);
                }
            }
        }
        self.placement = match self.body {
            Some(b) => self.ws.body_placement(b).compose(&self.offset),
            None => self.offset,
        };
        let p = self.placement.translation;
        let ws = &self.ws;
        let qd = v.as_slice();
        // ẋ = (ṗ, ω) from the twist V = Σ S_j q̇_j.
        let mut twist = Motion::zero();
        for &j in &self.support {
            twist += *ws.joint_axis(j) * qd[j];
        }
        let w = twist.angular;
        let p_rate = twist.linear + w.cross(&p);
        let position_error = input.p_r - p;
        let error_rotation = input.r_r * self.placement.rotation.transpose();
        let orientation_error = so3::log(&error_rotation);
        self.error = six(&position_error, &orientation_error);
        self.wrench = self.stiffness.apply(&self.error) - self.damping.apply(&six(&p_rate, &w));
        let world_wrench = at_world_origin(&self.wrench, &p);
        let torque = out.as_mut_slice();
        for &j in &self.support {
            torque[j] += ws.joint_axis(j).dot(&world_wrench);
        }
        if let Some(RateRequest {
            qdd,
            p_r_rate,
            w_r,
            out: rate,
        }) = &mut rate
        {
            // ẍ from V̇ = Σ (Ṡ_j q̇_j + S_j q̈_j); ė = (ṗ_r − ṗ, J_l⁻¹(φ) (ω_r − R_err ω)).
            let qdd = qdd.as_slice();
            let mut twist_rate = Motion::zero();
            for &j in &self.support {
                twist_rate += *ws.joint_axis_rate(j) * qd[j] + *ws.joint_axis(j) * qdd[j];
            }
            let w_rate = twist_rate.angular;
            let acceleration = six(
                &(twist_rate.linear + w_rate.cross(&p) + w.cross(&p_rate)),
                &w_rate,
            );
            let error_rate = six(
                &(*p_r_rate - p_rate),
                &so3::left_jacobian_inverse_times(&orientation_error, &(*w_r - error_rotation * w)),
            );
            let wrench_rate = self.stiffness.apply(&error_rate) - self.damping.apply(&acceleration);
            // Ḟ = (ṁ + ṗ × f + p × ḟ, ḟ)
            let force = self.wrench.fixed_rows::<3>(0);
            let mut world_wrench_rate = at_world_origin(&wrench_rate, &p);
            world_wrench_rate.angular += p_rate.cross(&force);
            let torque_rate = rate.as_mut_slice();
            for &j in &self.support {
                torque_rate[j] += ws.joint_axis_rate(j).dot(&world_wrench)
                    + ws.joint_axis(j).dot(&world_wrench_rate);
            }
        }
        if self.null_space_on {
            // The projector needs J's columns (and J̇'s for τ̇_d).
            for (column, &j) in self.columns.iter_mut().zip(&self.support) {
                *column = lwa_column(ws.joint_axis(j), &p);
            }
            if rate.is_some() {
                for (column, &j) in self.column_rates.iter_mut().zip(&self.support) {
                    *column = lwa_column_rate(ws.joint_axis(j), ws.joint_axis_rate(j), &p, &p_rate);
                }
            }
            // A = J Jᵀ + λ² I, lower triangle (all the factorisation reads), factored in place.
            let mut factor = Matrix6::from_diagonal_element(self.regularization);
            for c in &self.columns {
                factor.syger(1.0, c, c, 1.0);
            }
            // λ² > 0 makes J Jᵀ + λ² I positive definite: only non-finite entries fail.
            if !cholesky_in_place(&mut factor) {
                return Err(ControlError::NotFinite {
                    signal: "Jacobian of the controlled frame",
                    joint: self.frame_name.clone(),
                    value: f64::NAN,
                });
            }
            let jacobian = Projector {
                columns: &self.columns,
                rates: &self.column_rates,
                support: &self.support,
                factor: &factor,
            };
            // N D_n N q̇, each N y = y − Jᵀ (J Jᵀ + λ² I)⁻¹ J y.
            self.projected.copy_from(v);
            jacobian.project(&mut self.projected);
            self.projected
                .component_mul_assign(&self.null_space_damping);
            self.null_space_torque.copy_from(&self.projected);
            jacobian.project(&mut self.null_space_torque);
            *out -= &self.null_space_torque;
            if let Some(RateRequest { qdd, out: rate, .. }) = &mut rate {
                // d/dt (N z) = Ṅ z + N ż with z = D_n N q̇, ż = D_n (Ṅ q̇ + N q̈).
                let z = &self.projected;
                self.null_space_rate.copy_from(*qdd);
                jacobian.project(&mut self.null_space_rate);
                jacobian.add_projector_rate(v, &mut self.null_space_rate);
                self.null_space_rate
                    .component_mul_assign(&self.null_space_damping);
                jacobian.project(&mut self.null_space_rate);
                jacobian.add_projector_rate(z, &mut self.null_space_rate);
                **rate -= &self.null_space_rate;
            }
        } else {
            self.null_space_torque.fill(0.0);
        }
        Ok(())
    }
}

/// A task-space gain K_x or D_x, applied through its diagonal when it is diagonal (the
/// common case: 6 products instead of 36; the same numbers, the off-diagonal zeros add
/// nothing).
#[derive(Clone, Copy, Debug)]
struct TaskGain {
    matrix: Matrix6<f64>,
    diagonal: bool,
}

impl TaskGain {
    fn new(matrix: Matrix6<f64>) -> Self {
        Self {
            diagonal: matrix == Matrix6::from_diagonal(&matrix.diagonal()),
            matrix,
        }
    }

    #[inline]
    fn apply(&self, x: &Vector6<f64>) -> Vector6<f64> {
        if self.diagonal {
            Vector6::from_fn(|i, _| self.matrix[(i, i)] * x[i])
        } else {
            self.matrix * x
        }
    }
}

/// (x, y, z, rx, ry, rz) from a linear and an angular part.
#[inline]
fn six(linear: &Vector3<f64>, angular: &Vector3<f64>) -> Vector6<f64> {
    Vector6::new(
        linear.x, linear.y, linear.z, angular.x, angular.y, angular.z,
    )
}

/// The column of the local-world-aligned frame Jacobian for the world axis `s` (ω part
/// s_ω, linear part s_O at the world origin), the frame origin at `p`: (s_O + s_ω × p, s_ω).
#[inline]
fn lwa_column(s: &Motion, p: &Vector3<f64>) -> Vector6<f64> {
    six(&(s.linear + s.angular.cross(p)), &s.angular)
}

/// The rate of [`lwa_column`] along the motion, from the axis rate ṡ and the frame
/// origin's velocity ṗ: (ṡ_O + ṡ_ω × p + s_ω × ṗ, ṡ_ω).
#[inline]
fn lwa_column_rate(
    s: &Motion,
    rate: &Motion,
    p: &Vector3<f64>,
    p_rate: &Vector3<f64>,
) -> Vector6<f64> {
    six(
        &(rate.linear + rate.angular.cross(p) + s.angular.cross(p_rate)),
        &rate.angular,
    )
}

/// A wrench (f, m) at the point `p` (rows force, then moment, world axes) as the world
/// wrench about the world origin, (m + p × f, f).
#[inline]
fn at_world_origin(w: &Vector6<f64>, p: &Vector3<f64>) -> Force {
    let force = w.fixed_rows::<3>(0).into_owned();
    let moment = w.fixed_rows::<3>(3).into_owned();
    Force::new(moment + p.cross(&force), force)
}

/// The regularised projector N = I − Jᵀ A⁻¹ J (A = J Jᵀ + λ² I) of one cycle, J given by
/// its non-zero columns (and J̇ by theirs), A by its Cholesky factor
/// ([`sea_dynamics::dense::cholesky_in_place`]).
struct Projector<'a> {
    columns: &'a [Vector6<f64>],
    rates: &'a [Vector6<f64>],
    support: &'a [usize],
    factor: &'a Matrix6<f64>,
}

impl Projector<'_> {
    /// J y (6).
    fn apply(columns: &[Vector6<f64>], support: &[usize], y: &[f64]) -> Vector6<f64> {
        let mut w = Vector6::zeros();
        for (column, &j) in columns.iter().zip(support) {
            w += column * y[j];
        }
        w
    }

    /// y ← N y = y − Jᵀ A⁻¹ J y.
    fn project(&self, y: &mut DVector<f64>) {
        let y = y.as_mut_slice();
        let mut w = Self::apply(self.columns, self.support, y);
        solve_factored(self.factor, w.as_mut_slice());
        for (column, &j) in self.columns.iter().zip(self.support) {
            y[j] -= column.dot(&w);
        }
    }

    /// out ← out + Ṅ y, with Ṅ y = −J̇ᵀ s − Jᵀ A⁻¹ (J̇ y − Ȧ s), s = A⁻¹ J y and
    /// Ȧ s = J̇ (Jᵀ s) + J (J̇ᵀ s) (Ȧ = J̇ Jᵀ + J J̇ᵀ).
    fn add_projector_rate(&self, y: &DVector<f64>, out: &mut DVector<f64>) {
        let y = y.as_slice();
        let mut s = Self::apply(self.columns, self.support, y);
        solve_factored(self.factor, s.as_mut_slice());
        let mut r = Self::apply(self.rates, self.support, y);
        for (column, rate) in self.columns.iter().zip(self.rates) {
            // the entries (Jᵀ s)_j and (J̇ᵀ s)_j of the support
            r -= rate * column.dot(&s) + column * rate.dot(&s);
        }
        solve_factored(self.factor, r.as_mut_slice());
        let out = out.as_mut_slice();
        for ((column, rate), &j) in self.columns.iter().zip(self.rates).zip(self.support) {
            out[j] -= rate.dot(&s) + column.dot(&r);
        }
    }
}

impl OuterLoop for CartesianCompliance {
    fn desired_torque(&mut self, state: &JointState) -> Result<&TorqueReference, ControlError> {
        let names = &self.joint_names;
        check_signal("link position", &state.link_position, names)?;
        check_signal("link velocity", &state.link_velocity, names)?;
        if self.torque_acceleration {
            // Only the probes of τ̈_d read the jerk.
            check_signal("link jerk", &state.link_jerk, names)?;
        }
        let qdd = state.acceleration(self.acceleration, "CartesianCompliance")?;
        check_signal("link acceleration", qdd, names)?;
        if self.filter.moving() && !(state.period.is_finite() && state.period >= 0.0) {
            return Err(ControlError::NotFinite {
                signal: "control period",
                joint: "(all)".into(),
                value: state.period,
            });
        }
        // Work on a copy of the filter: it is committed only once the cycle succeeded.
        let mut filter = self.filter;
        filter.update(&self.target, state.period);
        let pose = filter.reference();
        let h = Self::DERIVATIVE_STEP;
        let (q, v, jerk) = (&state.link_position, &state.link_velocity, &state.link_jerk);
        if self.torque_acceleration {
            for (sign, out) in [(1.0, &mut self.torque_plus), (-1.0, &mut self.torque_minus)] {
                let hs = sign * h;
                let h2 = 0.5 * h * h;
                // q(t ± h) ≈ q ± h q̇ + ½h² q̈,  q̇(t ± h) ≈ q̇ ± h q̈ + ½h² q⃛
                // (on slices: nalgebra's element iterators cost several times more here)
                let (q, v, a, j) = (q.as_slice(), v.as_slice(), qdd.as_slice(), jerk.as_slice());
                let pq = self.probe_position.as_mut_slice();
                let pv = self.probe_velocity.as_mut_slice();
                for i in 0..pq.len() {
                    pq[i] = q[i] + hs * v[i] + h2 * a[i];
                    pv[i] = v[i] + hs * a[i] + h2 * j[i];
                }
                let (p_r, r_r) = if filter.moving() {
                    pose.probe(hs)
                } else {
                    (pose.position.position, pose.orientation.rotation)
                };
                let probe = KernelInput {
                    q: &self.probe_position,
                    v: &self.probe_velocity,
                    p_r: &p_r,
                    r_r: &r_r,
                };
                self.kernel.evaluate(probe, out, None)?;
            }
        }
        // The nominal evaluation last, so that the diagnostics describe this state.
        let (p_r_rate, w_r) = if filter.moving() {
            (pose.position.velocity, pose.orientation.angular_velocity)
        } else {
            (Vector3::zeros(), Vector3::zeros())
        };
        let nominal = KernelInput {
            q,
            v,
            p_r: &pose.position.position,
            r_r: &pose.orientation.rotation,
        };
        let rate = RateRequest {
            qdd,
            p_r_rate: &p_r_rate,
            w_r: &w_r,
            out: &mut self.rate_nominal,
        };
        self.kernel
            .evaluate(nominal, &mut self.torque_nominal, Some(rate))?;
        self.filter = filter;
        let r = &mut self.reference;
        r.torque.copy_from(&self.torque_nominal);
        r.torque_rate.copy_from(&self.rate_nominal);
        if self.torque_acceleration {
            let (plus, minus) = (self.torque_plus.as_slice(), self.torque_minus.as_slice());
            let nominal = self.torque_nominal.as_slice();
            let acceleration = r.torque_acceleration.as_mut_slice();
            for i in 0..acceleration.len() {
                acceleration[i] = (plus[i] - 2.0 * nominal[i] + minus[i]) / (h * h);
            }
        } else {
            r.torque_acceleration.fill(0.0);
        }
        Ok(&self.reference)
    }

    fn reset(&mut self) {
        self.filter.reset();
    }

    /// τ̈_d takes two more kinematic passes (the probes): skipped, and left zero, when the
    /// torque loop does not read it.
    fn set_torque_acceleration_needed(&mut self, needed: bool) {
        self.torque_acceleration = needed;
    }
}

/// Size and finiteness of one input signal (the error names signal and joint).
#[inline]
fn check_signal(
    signal: &'static str,
    v: &DVector<f64>,
    names: &[String],
) -> Result<(), ControlError> {
    check_len(signal, v, names.len())?;
    check_finite(signal, v, names)
}

/// Gain matrix check: finite, symmetric, positive semi-definite.
fn check_gain_matrix(field: &'static str, m: &Matrix6<f64>) -> Result<(), ControlError> {
    let invalid = |reason: String| ControlError::InvalidConfig {
        field,
        joint: None,
        reason,
    };
    if let Some(x) = m.iter().find(|x| !x.is_finite()) {
        return Err(invalid(format!("every entry must be finite, got {x}")));
    }
    let scale = m.amax().max(1.0);
    let asymmetry = (m - m.transpose()).amax();
    if asymmetry > 1e-9 * scale {
        return Err(invalid(format!(
            "must be symmetric, but differs from its transpose by {asymmetry}"
        )));
    }
    let smallest = m.symmetric_eigenvalues().min();
    if smallest < -1e-9 * scale {
        return Err(invalid(format!(
            "must be positive semi-definite, but has eigenvalue {smallest}"
        )));
    }
    Ok(())
}

/// A target pose: finite, with an orthonormal right-handed rotation.
fn check_target(target: &Placement, frame: &str) -> Result<(), ControlError> {
    let invalid = |reason: String| ControlError::InvalidConfig {
        field: "target",
        joint: None,
        reason: format!("{reason} (target of frame '{frame}')"),
    };
    for (i, x) in target.translation.iter().enumerate() {
        if !x.is_finite() {
            return Err(invalid(format!(
                "translation entry {} is not finite ({x})",
                ["x", "y", "z"][i]
            )));
        }
    }
    if let Some(x) = target.rotation.iter().find(|x| !x.is_finite()) {
        return Err(invalid(format!("rotation entry is not finite ({x})")));
    }
    let r = &target.rotation;
    let orthogonality = (r.transpose() * r - Matrix3::identity()).amax();
    if orthogonality > 1e-6 || r.determinant() < 0.0 {
        return Err(invalid(format!(
            "rotation is not a rotation matrix (|RᵀR − I| = {orthogonality:e}, det R = {})",
            r.determinant()
        )));
    }
    Ok(())
}
