//! Forward kinematics, frame placements and Jacobians.

use crate::error::DimensionError;
use crate::model::Model;
use crate::spatial::Motion;
use crate::workspace::Workspace;
use nalgebra::{DMatrix, DVector};

/// In which coordinates a frame Jacobian maps q̇ to the frame's velocity (rows: linear, then
/// angular), as Pinocchio's `ReferenceFrame`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JacobianFrame {
    /// Spatial velocity in world coordinates: the linear part is the velocity of the body
    /// point at the world origin.
    World,
    /// Velocity of the frame expressed in the frame's own axes.
    Local,
    /// Velocity of the frame origin and angular velocity, in world axes.
    LocalWorldAligned,
}

/// Body placements in the world for configuration `q` (unchecked).
#[inline]
pub(crate) fn update_placements(model: &Model, ws: &mut Workspace, q: &DVector<f64>) {
    let n = model.nbodies();
    let world = &mut ws.world[..n];
    let q = q.as_slice();
    let joints = model.joint_models[..n]
        .iter()
        .zip(&model.joint_placements[..n])
        .zip(&model.parents[..n])
        .zip(&model.idx_q[..n]);
    for (i, (((jm, placement), parent), &iq)) in joints.enumerate() {
        let local = jm.local_placement(placement, &q[iq..]);
        world[i] = match *parent {
            Some(p) => world[p].compose(&local),
            None => local,
        };
    }
}

/// World motion axes (the columns of every S) from the current world placements.
#[inline]
pub(crate) fn update_world_axes(model: &Model, ws: &mut Workspace) {
    for i in 0..model.nbodies() {
        let iv = model.idx_v[i];
        model.joint_models[i].world_axes(&ws.world[i], &mut ws.axes[iv..]);
    }
}

/// Forward kinematics: the world placement of every body, read with
/// [`Workspace::body_placement`]. (Pinocchio's `forwardKinematics`.)
pub fn forward_kinematics(
    model: &Model,
    ws: &mut Workspace,
    q: &DVector<f64>,
) -> Result<(), DimensionError> {
    DimensionError::check("q", model.nq(), q.len())?;
    update_placements(model, ws, q);
    Ok(())
}

/// Forward kinematics of every named frame (links and joints), read with
/// [`Workspace::frame_placement`]. (Pinocchio's `framesForwardKinematics`.)
pub fn frame_placements(
    model: &Model,
    ws: &mut Workspace,
    q: &DVector<f64>,
) -> Result<(), DimensionError> {
    forward_kinematics(model, ws, q)?;
    for (f, frame) in model.frames.iter().enumerate() {
        ws.frames_world[f] = match frame.body {
            Some(b) => ws.world[b].compose(&frame.placement),
            None => frame.placement,
        };
    }
    Ok(())
}

/// The world motion axis of every velocity coordinate, as a 6×nv matrix (rows linear, then
/// angular): column `k` is the world spatial velocity that unit v_k gives the body its
/// joint moves. Together they are every body's world Jacobian (Pinocchio's
/// `computeJointJacobians`).
pub fn joint_jacobians<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &DVector<f64>,
) -> Result<&'w DMatrix<f64>, DimensionError> {
    forward_kinematics(model, ws, q)?;
    update_world_axes(model, ws);
    for i in 0..model.nv() {
        let s = ws.axes[i].linear_first();
        ws.jacobian.column_mut(i).copy_from_slice(&s);
    }
    Ok(&ws.jacobian)
}

/// The 6×nv Jacobian of frame `frame` (an index into [`Model::frames`]) at `q`, in the
/// coordinates `convention` names; rows linear, then angular. Also leaves the frame
/// placements of all frames in the workspace.
///
/// # Panics
/// If `frame` is not an index into `model.frames()` (use [`Model::frame_index`]).
pub fn frame_jacobian<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &DVector<f64>,
    frame: usize,
    convention: JacobianFrame,
) -> Result<&'w DMatrix<f64>, DimensionError> {
    frame_placements(model, ws, q)?;
    update_world_axes(model, ws);
    let world_frame = ws.frames_world[frame];
    ws.jacobian.fill(0.0);
    let mut dof = model.frames[frame]
        .body
        .map(|b| model.idx_v[b] + model.joint_models[b].nv() - 1);
    while let Some(j) = dof {
        let s = &ws.axes[j];
        let column: Motion = match convention {
            JacobianFrame::World => *s,
            JacobianFrame::LocalWorldAligned => Motion::new(
                s.angular,
                s.linear + s.angular.cross(&world_frame.translation),
            ),
            JacobianFrame::Local => world_frame.inverse_act_motion(s),
        };
        ws.jacobian
            .column_mut(j)
            .copy_from_slice(&column.linear_first());
        dof = model.dof_parent[j];
    }
    Ok(&ws.jacobian)
}
