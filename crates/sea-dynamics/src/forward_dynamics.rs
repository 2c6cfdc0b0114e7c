//! Forward dynamics q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − g(q)).
//!
//! One world-coordinate pass computes placements, axes, body inertias and the bias forces
//! of the velocity-product RNEA; the backward pass accumulates both the bias forces (giving
//! C q̇ + g) and the composite inertias (giving M). M is then factored in place as M = Lᵀ L
//! with the tree-sparse factorization of Featherstone (RBDA §6.5), which fills in nothing
//! outside the ancestor pattern of M (over the coordinate tree, in which a free-flyer's six
//! coordinates are a chain, as RBDA §6.5 expands multi-DOF joints). On the 7-DOF xArm7 this takes about half the time of
//! Pinocchio's articulated-body algorithm in the same run (`sea bench --pinocchio`), so no
//! ABA is kept. (ABA is O(n); CRBA and the factorization grow with n·d and n·d² for tree
//! depth d, so ABA would win for much larger or deeper trees, which this crate has not
//! measured.)

use crate::crba::composite_step;
use crate::error::{DimensionError, DynamicsError};
use crate::kinematics::update_placements;
use crate::model::Model;
use crate::spatial::Motion;
use crate::workspace::Workspace;
use nalgebra::{DMatrix, DVector};

/// The accelerations v̇ produced by joint forces `tau` at state (`q`, `v`). Leaves M(q) and
/// C v + g in the workspace as well. A coordinate that moves no mass makes M singular: then
/// [`DynamicsError::SingularMassMatrix`] names its joint.
pub fn forward_dynamics<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &DVector<f64>,
    v: &DVector<f64>,
    tau: &DVector<f64>,
) -> Result<&'w DVector<f64>, DynamicsError> {
    DimensionError::check("tau", model.nv(), tau.len())?;
    mass_matrix_and_nonlinear_effects(model, ws, q, v)?;
    ws.factor.copy_from(&ws.mass_matrix);
    if let Some(k) = factor_ltl(model, ws) {
        return Err(DynamicsError::SingularMassMatrix {
            joint: model.dof_joint_name(k).to_string(),
        });
    }
    for i in 0..model.nv() {
        ws.ddq[i] = tau[i] - ws.nle[i];
    }
    solve_ltl(model, ws);
    Ok(&ws.ddq)
}

/// M(q) and C(q, q̇) q̇ + g(q) from one shared pass over the tree (cheaper than
/// [`crate::mass_matrix`] and [`crate::nonlinear_effects`] one after the other), for
/// integrators that build their own system matrix from M.
pub fn mass_matrix_and_nonlinear_effects<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &DVector<f64>,
    v: &DVector<f64>,
) -> Result<(&'w DMatrix<f64>, &'w DVector<f64>), DimensionError> {
    DimensionError::check("q", model.nq(), q.len())?;
    DimensionError::check("v", model.nv(), v.len())?;
    update_placements(model, ws, q);
    world_bias_forces(model, ws, v);
    for i in (0..model.nbodies()).rev() {
        let f = ws.force[i];
        for k in model.idx_v[i]..model.idx_v[i] + model.joint_models[i].nv() {
            ws.nle[k] = ws.axes[k].dot(&f);
        }
        if let Some(p) = model.parents[i] {
            ws.force[p] += f;
        }
        composite_step(model, ws, i);
    }
    Ok((&ws.mass_matrix, &ws.nle))
}

/// World motion axes, world body inertias (into `ws.composite`, before it is
/// accumulated), velocities and bias forces f_i = I_i a_i + v_i ×* I_i v_i with v̇ = 0, in
/// one forward pass over the world placements (a_i = a_parent + v_i × S_i v_i: the axes are
/// body-fixed).
#[inline]
fn world_bias_forces(model: &Model, ws: &mut Workspace, v: &DVector<f64>) {
    let base_acceleration = Motion::new(nalgebra::Vector3::zeros(), -model.gravity);
    for i in 0..model.nbodies() {
        let world = &ws.world[i];
        let iv = model.idx_v[i];
        let jm = &model.joint_models[i];
        jm.world_axes(world, &mut ws.axes[iv..]);
        let inertia = model.inertias[i].transformed(world);
        let mut vj = Motion::zero();
        for k in iv..iv + jm.nv() {
            vj += ws.axes[k] * v[k];
        }
        let (vel, acc) = match model.parents[i] {
            Some(p) => {
                let vel = ws.velocity[p] + vj;
                (vel, ws.acceleration[p] + vel.cross_motion(&vj))
            }
            None => (vj, base_acceleration),
        };
        ws.force[i] = inertia.mul_motion(&acc) + vel.cross_force(&inertia.mul_motion(&vel));
        ws.composite[i] = inertia;
        ws.velocity[i] = vel;
        ws.acceleration[i] = acc;
    }
}

/// In place M = Lᵀ L, L lower triangular with the sparsity of the coordinate tree (RBDA
/// Table 6.3). Returns the first coordinate (from the leaves) whose pivot is not positive,
/// i.e. where M is singular (or not positive definite).
#[inline]
fn factor_ltl(model: &Model, ws: &mut Workspace) -> Option<usize> {
    let h = &mut ws.factor;
    let parent = &model.dof_parent;
    for k in (0..model.nv()).rev() {
        let pivot = h[(k, k)];
        // Singular to rounding: the pivot is what is left of M_kk once the coordinates
        // further out are eliminated. (A NaN pivot from a non-finite state is not singular;
        // it propagates to the result.)
        if pivot <= 1e-13 * ws.mass_matrix[(k, k)] {
            return Some(k);
        }
        let d = pivot.sqrt();
        h[(k, k)] = d;
        let mut i = parent[k];
        while let Some(ii) = i {
            h[(k, ii)] /= d;
            i = parent[ii];
        }
        let mut i = parent[k];
        while let Some(ii) = i {
            let hki = h[(k, ii)];
            let mut j = Some(ii);
            while let Some(jj) = j {
                h[(ii, jj)] -= hki * h[(k, jj)];
                j = parent[jj];
            }
            i = parent[ii];
        }
    }
    None
}

/// Solves Lᵀ L x = b in place in `ws.ddq` with the factor from [`factor_ltl`].
#[inline]
fn solve_ltl(model: &Model, ws: &mut Workspace) {
    let (l, x) = (&ws.factor, &mut ws.ddq);
    let n = model.nv();
    let parent = &model.dof_parent;
    // Lᵀ y = b: from the leaves up.
    for i in (0..n).rev() {
        x[i] /= l[(i, i)];
        let yi = x[i];
        let mut j = parent[i];
        while let Some(jj) = j {
            x[jj] -= l[(i, jj)] * yi;
            j = parent[jj];
        }
    }
    // L x = y: from the root down.
    for i in 0..n {
        let mut s = x[i];
        let mut j = parent[i];
        while let Some(jj) = j {
            s -= l[(i, jj)] * x[jj];
            j = parent[jj];
        }
        x[i] = s / l[(i, i)];
    }
}
