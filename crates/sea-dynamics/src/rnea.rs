//! Inverse dynamics by the recursive Newton–Euler algorithm (Featherstone, RBDA §5.3), in
//! body-local coordinates, and its special cases: gravity g(q) and nonlinear effects
//! C(q, q̇) q̇ + g(q).

use crate::error::DimensionError;
use crate::kinematics::{update_placements, update_world_axes};
use crate::model::Model;
use crate::spatial::{Force, Motion};
use crate::workspace::Workspace;
use nalgebra::DVector;

/// τ = M(q) q̈ + C(q, q̇) q̇ + g(q): the joint forces that produce acceleration `a`
/// at state (`q`, `v`).
pub fn rnea<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &DVector<f64>,
    v: &DVector<f64>,
    a: &DVector<f64>,
) -> Result<&'w DVector<f64>, DimensionError> {
    check(model, q, v)?;
    DimensionError::check("a", model.nv(), a.len())?;
    recursive_newton_euler(model, ws, q, v, Some(a), None);
    Ok(&ws.tau)
}

/// [`rnea`] with an external wrench on every body: `external[i]` acts on body `i` and is
/// expressed in body `i`'s frame (moment about its origin); one per body
/// ([`Model::nbodies`], = nv for a fixed base). Returns
/// τ = M q̈ + C q̇ + g − Σ_i J_iᵀ f_ext,i.
pub fn rnea_with_external_forces<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &DVector<f64>,
    v: &DVector<f64>,
    a: &DVector<f64>,
    external: &[Force],
) -> Result<&'w DVector<f64>, DimensionError> {
    check(model, q, v)?;
    DimensionError::check("a", model.nv(), a.len())?;
    DimensionError::check_bodies("external", model.nbodies(), external.len())?;
    recursive_newton_euler(model, ws, q, v, Some(a), Some(external));
    Ok(&ws.tau)
}

/// C(q, q̇) q̇ + g(q): [`rnea`] with q̈ = 0.
pub fn nonlinear_effects<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &DVector<f64>,
    v: &DVector<f64>,
) -> Result<&'w DVector<f64>, DimensionError> {
    check(model, q, v)?;
    recursive_newton_euler(model, ws, q, v, None, None);
    ws.nle.copy_from(&ws.tau);
    Ok(&ws.nle)
}

/// The generalized gravity g(q): the joint forces that hold the robot still at `q`.
///
/// Computed in world coordinates: g_i = S_iᵀ Σ_{k ∈ subtree(i)} (m_k c_k × (−g₀), −m_k g₀).
/// Leaves the body placements ([`Workspace::body_placement`]) and world joint axes
/// ([`Workspace::joint_axis`]) of `q` in the workspace, so that a caller needing FK,
/// Jacobians and gravity at one configuration pays for one pass.
pub fn gravity<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &DVector<f64>,
) -> Result<&'w DVector<f64>, DimensionError> {
    DimensionError::check("q", model.nq(), q.len())?;
    update_placements(model, ws, q);
    update_world_axes(model, ws);
    let g0 = model.gravity;
    let n = model.nbodies();
    for i in 0..n {
        let inertia = &model.inertias[i];
        let h =
            ws.world[i].rotation * inertia.first_moment + ws.world[i].translation * inertia.mass;
        ws.force[i] = Force::new(-h.cross(&g0), -g0 * inertia.mass);
    }
    for i in (0..n).rev() {
        let f = ws.force[i];
        for k in model.idx_v[i]..model.idx_v[i] + model.joint_models[i].nv() {
            ws.gravity[k] = ws.axes[k].dot(&f);
        }
        if let Some(p) = model.parents[i] {
            ws.force[p] += f;
        }
    }
    Ok(&ws.gravity)
}

fn check(model: &Model, q: &DVector<f64>, v: &DVector<f64>) -> Result<(), DimensionError> {
    DimensionError::check("q", model.nq(), q.len())?;
    DimensionError::check("v", model.nv(), v.len())
}

/// The RNEA in body coordinates, result in `ws.tau`. `a = None` means q̈ = 0.
fn recursive_newton_euler(
    model: &Model,
    ws: &mut Workspace,
    q: &DVector<f64>,
    v: &DVector<f64>,
    a: Option<&DVector<f64>>,
    external: Option<&[Force]>,
) {
    // Base: at rest, accelerating upwards with −g (the gravity trick, RBDA §5.3).
    let base_acceleration = Motion::new(nalgebra::Vector3::zeros(), -model.gravity);
    let (q, v) = (q.as_slice(), v.as_slice());
    for i in 0..model.nbodies() {
        let jm = &model.joint_models[i];
        let iv = model.idx_v[i];
        let local = jm.local_placement(&model.joint_placements[i], &q[model.idx_q[i]..]);
        ws.local[i] = local;
        let vj = jm.motion(&v[iv..]);
        let (parent_velocity, parent_acceleration) = match model.parents[i] {
            Some(p) => (
                local.inverse_act_motion(&ws.velocity[p]),
                local.inverse_act_motion(&ws.acceleration[p]),
            ),
            None => (Motion::zero(), local.inverse_act_motion(&base_acceleration)),
        };
        let vel = parent_velocity + vj;
        let mut acc = parent_acceleration + vel.cross_motion(&vj);
        if let Some(a) = a {
            acc += jm.motion(&a.as_slice()[iv..]);
        }
        let inertia = &model.inertias[i];
        let mut f = inertia.mul_motion(&acc) + vel.cross_force(&inertia.mul_motion(&vel));
        if let Some(ext) = external {
            f -= ext[i];
        }
        ws.velocity[i] = vel;
        ws.acceleration[i] = acc;
        ws.force[i] = f;
    }
    for i in (0..model.nbodies()).rev() {
        let f = ws.force[i];
        let iv = model.idx_v[i];
        model.joint_models[i].project(&f, &mut ws.tau.as_mut_slice()[iv..]);
        if let Some(p) = model.parents[i] {
            let fp = ws.local[i].act_force(&f);
            ws.force[p] += fp;
        }
    }
}
