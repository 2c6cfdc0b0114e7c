//! The generalized gravity and its rate of change along a motion, g(q) and
//! ġ = (∂g/∂q) q̇, in one pass: what a compliance law with gravity compensation needs for
//! τ_d and τ̇_d (31), without differentiating g numerically.
//!
//! In world coordinates (as [`crate::gravity`]): with h_k = m_k c_k the first mass moment
//! of body k about the world origin (c_k its centre of mass) and g₀ the gravity vector, the
//! wrench that holds body k against its weight is f_k = (−h_k × g₀, −m_k g₀) (moment about
//! the world origin, force), and g_i = S_iᵀ F_i with F_i = Σ_{k ∈ subtree(i)} f_k.
//! Differentiating along the motion:
//!
//! - the joint axis moves with its body, Ṡ_i = v_i × S_i (v_i the world spatial velocity of
//!   body i, v_i = v_λ(i) + S_i q̇_i);
//! - the mass moment moves with the centre of mass, ḣ_k = m_k ċ_k = m_k (v_k,lin + ω_k × c_k),
//!   so ḟ_k = (−ḣ_k × g₀, 0) and Ḟ_i = Σ_{k ∈ subtree(i)} ḟ_k;
//! - ġ_i = Ṡ_iᵀ F_i + S_iᵀ Ḟ_i.
//!
//! One forward pass (placements, axes, velocities) and one backward pass (the two sums).

use crate::error::DimensionError;
use crate::kinematics::update_placements;
use crate::model::Model;
use crate::spatial::{Force, Motion};
use crate::workspace::Workspace;
use nalgebra::{DVector, Vector3};

/// g(q) and ġ = (∂g/∂q) v, the rate of change of the generalized gravity when the robot
/// moves with velocity `v` at `q` (see the module documentation; with a free-flyer, q and v
/// in Pinocchio's layout, ġ = (d/dt) g along the motion that `v` gives). Leaves in the
/// workspace, like [`crate::gravity`], the body placements and world joint axes of `q`,
/// and in addition the world spatial velocity of every body and the rates Ṡ_i of the
/// world joint axes ([`Workspace::body_velocity`], [`Workspace::joint_axis_rate`]), from
/// which frame Jacobians and their derivatives follow without another pass.
pub fn gravity_and_rate<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &DVector<f64>,
    v: &DVector<f64>,
) -> Result<(&'w DVector<f64>, &'w DVector<f64>), DimensionError> {
    DimensionError::check("q", model.nq(), q.len())?;
    DimensionError::check("v", model.nv(), v.len())?;
    update_placements(model, ws, q);
    let g0 = model.gravity;
    // A body's coordinates: one for a one-axis joint, six for a free-flyer, whose axes all
    // move with the body (Ṡ = v × S for each).
    let dofs = |i: usize| model.idx_v[i]..model.idx_v[i] + model.joint_models[i].nv();
    for i in 0..model.nbodies() {
        // The world axes S of body i's joint, in the same pass.
        model.joint_models[i].world_axes(&ws.world[i], &mut ws.axes[model.idx_v[i]..]);
        let mut velocity = match model.parents[i] {
            Some(p) => ws.velocity[p],
            None => Motion::zero(),
        };
        for k in dofs(i) {
            velocity += ws.axes[k] * v[k];
        }
        for k in dofs(i) {
            ws.axis_rates[k] = velocity.cross_motion(&ws.axes[k]);
        }
        ws.velocity[i] = velocity;
        let inertia = &model.inertias[i];
        let world = &ws.world[i];
        let h = world.rotation * inertia.first_moment + world.translation * inertia.mass;
        // ḣ = m (v_lin + ω × c) = m v_lin + ω × h
        let h_rate: Vector3<f64> = velocity.linear * inertia.mass + velocity.angular.cross(&h);
        ws.force[i] = Force::new(-h.cross(&g0), -g0 * inertia.mass);
        // ḟ has no force part (the weight is constant): its moment alone.
        ws.moment_rate[i] = -h_rate.cross(&g0);
    }
    for i in (0..model.nbodies()).rev() {
        let (f, dn) = (ws.force[i], ws.moment_rate[i]);
        for k in dofs(i) {
            ws.gravity[k] = ws.axes[k].dot(&f);
            ws.gravity_rate[k] = ws.axis_rates[k].dot(&f) + ws.axes[k].angular.dot(&dn);
        }
        if let Some(p) = model.parents[i] {
            ws.force[p] += f;
            ws.moment_rate[p] += dn;
        }
    }
    Ok((&ws.gravity, &ws.gravity_rate))
}
