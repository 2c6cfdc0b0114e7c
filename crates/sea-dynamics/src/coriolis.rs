//! The Coriolis matrix C(q, q̇), in the factorization for which Ṁ − 2C is skew-symmetric.
//!
//! With J_k the world Jacobian of body k (columns S_j for j on its path to the base),
//! M = Σ_k J_kᵀ I_k J_k, and İ_k = v_k ×* I_k − I_k v_k×. Choosing
//!
//!   C = Σ_k J_kᵀ (I_k J̇_k + B_k J_k),  B_k = ½ (v_k ×* I_k − I_k v_k× + (I_k v_k) ×̄)
//!
//! (f ×̄ is the matrix of m ↦ m ×* f, which is skew) gives Ṁ − 2C = J̇ᵀ I J − Jᵀ I J̇ −
//! Σ Jᵀ (I v)×̄ J, a sum of skew matrices. Since Ṡ_j = v_j × S_j depends on j alone, the
//! sums collapse onto composite quantities (I^c, B^c over each subtree), as in Echeandia and
//! Wensing, "Numerical methods to compute the Coriolis matrix and Christoffel symbols for
//! rigid-body systems" (J. Comput. Nonlinear Dyn., 2021):
//! for j an ancestor of i (or i itself)
//!   C_ji = S_jᵀ (I^c_i Ṡ_i + B^c_i S_i),   C_ij = Ṡ_jᵀ (I^c_i S_i) + S_jᵀ (B^cᵀ_i S_i).
//! Here i and j run over velocity coordinates (the columns of each joint's S, all
//! body-fixed so that Ṡ = v × S with v the velocity of the joint's body), I^c_i and B^c_i
//! belong to the body of coordinate i, and "ancestor" is in the coordinate tree, where a
//! free-flyer's six coordinates form a chain: the sums over the bodies that both columns
//! move are then still the subtree of the later one.

use crate::crba::update_world_inertias;
use crate::error::DimensionError;
use crate::kinematics::{update_placements, update_world_axes};
use crate::model::Model;
use crate::spatial::{Force, Motion};
use crate::workspace::Workspace;
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, Vector6};

/// The Coriolis matrix C(q, q̇): C q̇ + g = [`crate::nonlinear_effects`] and Ṁ − 2C is
/// skew-symmetric.
pub fn coriolis_matrix<'w>(
    model: &Model,
    ws: &'w mut Workspace,
    q: &DVector<f64>,
    v: &DVector<f64>,
) -> Result<&'w DMatrix<f64>, DimensionError> {
    DimensionError::check("q", model.nq(), q.len())?;
    DimensionError::check("v", model.nv(), v.len())?;
    update_placements(model, ws, q);
    update_world_axes(model, ws);
    update_world_inertias(model, ws);
    let dofs = |i: usize| model.idx_v[i]..model.idx_v[i] + model.joint_models[i].nv();
    for i in 0..model.nbodies() {
        let mut vel = match model.parents[i] {
            Some(p) => ws.velocity[p],
            None => Motion::zero(),
        };
        for k in dofs(i) {
            vel += ws.axes[k] * v[k];
        }
        for k in dofs(i) {
            ws.axis_rates[k] = vel.cross_motion(&ws.axes[k]);
        }
        ws.velocity[i] = vel;
        ws.coriolis_composite[i] = body_coriolis(
            &ws.composite[i].matrix(),
            &vel,
            &ws.composite[i].mul_motion(&vel),
        );
    }
    for i in (0..model.nbodies()).rev() {
        let ic = ws.composite[i];
        let bc = ws.coriolis_composite[i];
        for k in dofs(i) {
            let (s, ds) = (ws.axes[k], ws.axis_rates[k]);
            let f1 = ic.mul_motion(&ds) + force_of(&(bc * vec_of(&s)));
            let f2 = ic.mul_motion(&s);
            let f3 = force_of(&(bc.tr_mul(&vec_of(&s))));
            ws.coriolis[(k, k)] = s.dot(&f1);
            let mut ancestor = model.dof_parent[k];
            while let Some(j) = ancestor {
                ws.coriolis[(j, k)] = ws.axes[j].dot(&f1);
                ws.coriolis[(k, j)] = ws.axis_rates[j].dot(&f2) + ws.axes[j].dot(&f3);
                ancestor = model.dof_parent[j];
            }
        }
        if let Some(p) = model.parents[i] {
            ws.composite[p] += ic;
            ws.coriolis_composite[p] += bc;
        }
    }
    Ok(&ws.coriolis)
}

/// B(I, v) = ½ (v ×* I − I v× + (I v) ×̄), angular-first 6×6.
#[inline]
fn body_coriolis(inertia: &Matrix6<f64>, v: &Motion, momentum: &Force) -> Matrix6<f64> {
    let wx = v.angular.cross_matrix();
    let ux = v.linear.cross_matrix();
    // v×  = [[ω×, 0], [u×, ω×]],  v×* = [[ω×, u×], [0, ω×]]
    let mut vx = Matrix6::zeros();
    vx.fixed_view_mut::<3, 3>(0, 0).copy_from(&wx);
    vx.fixed_view_mut::<3, 3>(3, 3).copy_from(&wx);
    let mut vxs = vx;
    vx.fixed_view_mut::<3, 3>(3, 0).copy_from(&ux);
    vxs.fixed_view_mut::<3, 3>(0, 3).copy_from(&ux);
    // (f ×̄) = [[−n×, −f×], [−f×, 0]] for f = (n, f)
    let nx: Matrix3<f64> = momentum.angular.cross_matrix();
    let fx: Matrix3<f64> = momentum.linear.cross_matrix();
    let mut fbar = Matrix6::zeros();
    fbar.fixed_view_mut::<3, 3>(0, 0).copy_from(&(-nx));
    fbar.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-fx));
    fbar.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-fx));
    (vxs * inertia - inertia * vx + fbar) * 0.5
}

#[inline]
fn vec_of(m: &Motion) -> Vector6<f64> {
    Vector6::new(
        m.angular.x,
        m.angular.y,
        m.angular.z,
        m.linear.x,
        m.linear.y,
        m.linear.z,
    )
}

#[inline]
fn force_of(v: &Vector6<f64>) -> Force {
    Force::new(v.fixed_rows::<3>(0).into(), v.fixed_rows::<3>(3).into())
}
