//! The joint-space mass matrix M(q) by the composite-rigid-body algorithm (Featherstone,
//! RBDA §6.2), in world coordinates: composite inertias then add without transforms, and
//! M_ji = S_jᵀ (I^c_i S_i) for every velocity coordinate i and every j before it on the
//! path to the root of the coordinate tree (a free-flyer's six coordinates are a chain).

use crate::error::DimensionError;
use crate::kinematics::{update_placements, update_world_axes};
use crate::model::Model;
use crate::workspace::Workspace;
use nalgebra::{DMatrix, DVector};

/// The symmetric positive-definite mass matrix M(q) (both triangles filled).
pub fn mass_matrix<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &DVector<f64>,
) -> Result<&'w DMatrix<f64>, DimensionError> {
    DimensionError::check("q", model.nq(), q.len())?;
    update_placements(model, ws, q);
    update_world_axes(model, ws);
    update_world_inertias(model, ws);
    composite_rigid_body(model, ws);
    Ok(&ws.mass_matrix)
}

/// `ws.composite[i]` ← inertia of body i in world coordinates.
#[inline]
pub(crate) fn update_world_inertias(model: &Model, ws: &mut Workspace) {
    for i in 0..model.nbodies() {
        ws.composite[i] = model.inertias[i].transformed(&ws.world[i]);
    }
}

/// From world body inertias in `ws.composite` and world axes: accumulates the composite
/// inertias in place and fills `ws.mass_matrix`.
#[inline]
fn composite_rigid_body(model: &Model, ws: &mut Workspace) {
    for i in (0..model.nbodies()).rev() {
        composite_step(model, ws, i);
    }
}

/// One step of the backward pass, for bodies in decreasing order: the rows and columns of
/// body i's coordinates in M from its composite inertia (complete once all its
/// descendants have been added), M_jk = S_jᵀ (I^c_i S_k) for each coordinate k of the
/// body, j = k and every coordinate before k on its path to the root; then I^c_i is added
/// to its parent's.
#[inline(always)]
pub(crate) fn composite_step(model: &Model, ws: &mut Workspace, i: usize) {
    let n = model.nv();
    let ic = ws.composite[i];
    let m = ws.mass_matrix.as_mut_slice();
    let iv = model.idx_v[i];
    for k in iv..iv + model.joint_models[i].nv() {
        let f = ic.mul_motion(&ws.axes[k]);
        m[k * n + k] = ws.axes[k].dot(&f);
        let mut ancestor = model.dof_parent[k];
        while let Some(j) = ancestor {
            let mjk = ws.axes[j].dot(&f);
            m[k * n + j] = mjk;
            m[j * n + k] = mjk;
            ancestor = model.dof_parent[j];
        }
    }
    if let Some(p) = model.parents[i] {
        ws.composite[p] += ic;
    }
}
