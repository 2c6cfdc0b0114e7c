//! Joint models: how a joint's coordinates move its body. Dispatched once per joint and
//! inlined, with axis-aligned revolute joints (the common case) specialised.
//!
//! Every joint's motion subspace S is constant in its own (child body) frame, so a joint is
//! described by its placement X_J(q), its velocity S v and its force projection Sᵀ f; the
//! algorithms use nothing else and so treat one-coordinate joints and the free-flyer alike.
//! The free-flyer follows Pinocchio's `JointModelFreeFlyer`: q = (p, quaternion x y z w)
//! with X_J = (R(quaternion), p), v = (linear, angular) in the body frame, S = 1₆.

use crate::model::{JointInfo, JointKind};
use crate::placement::Placement;
use crate::spatial::{Force, Motion};
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};

#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum JointModel {
    /// Rotation about ±e_axis of the joint frame.
    RevoluteAligned { axis: usize, sign: f64 },
    /// Rotation about a unit axis of the joint frame.
    RevoluteUnaligned { axis: Vector3<f64> },
    /// Translation along a unit axis of the joint frame.
    Prismatic { axis: Vector3<f64> },
    /// Six degrees of freedom: a floating base.
    FreeFlyer,
}

impl JointModel {
    pub(crate) fn from_info(info: &JointInfo) -> Self {
        let a = info.axis;
        match info.kind {
            JointKind::Prismatic => JointModel::Prismatic { axis: a },
            JointKind::Revolute | JointKind::Continuous => {
                for k in 0..3 {
                    let others = (0..3).filter(|&m| m != k).all(|m| a[m] == 0.0);
                    if others && a[k].abs() == 1.0 {
                        return JointModel::RevoluteAligned {
                            axis: k,
                            sign: a[k],
                        };
                    }
                }
                JointModel::RevoluteUnaligned { axis: a }
            }
        }
    }

    /// Number of configuration coordinates.
    #[inline(always)]
    pub(crate) fn nq(&self) -> usize {
        match self {
            JointModel::FreeFlyer => 7,
            _ => 1,
        }
    }

    /// Number of velocity coordinates.
    #[inline(always)]
    pub(crate) fn nv(&self) -> usize {
        match self {
            JointModel::FreeFlyer => 6,
            _ => 1,
        }
    }

    /// A one-coordinate joint's unit axis in its own frame.
    #[inline(always)]
    fn axis(&self) -> Vector3<f64> {
        match *self {
            JointModel::RevoluteAligned { axis, sign } => {
                let mut a = Vector3::zeros();
                a[axis] = sign;
                a
            }
            JointModel::RevoluteUnaligned { axis } | JointModel::Prismatic { axis } => axis,
            JointModel::FreeFlyer => unreachable!("a free-flyer has no single axis"),
        }
    }

    /// Placement of the body frame in its parent body frame: `placement ∘ X_J(q)`, `q` the
    /// joint's own configuration coordinates. A free-flyer's quaternion is normalised
    /// here, so that drift from integration does not scale the body.
    #[inline(always)]
    pub(crate) fn local_placement(&self, placement: &Placement, q: &[f64]) -> Placement {
        if let JointModel::FreeFlyer = self {
            return free_flyer_placement(placement, q);
        }
        let q = q[0];
        match *self {
            JointModel::RevoluteAligned { axis, sign } => {
                let (s, c) = (sign * q).sin_cos();
                let r = &placement.rotation;
                // R · Rot_k(q) mixes the two columns other than k (constant indices, so
                // that each axis compiles to straight-line code).
                let rotation = match axis {
                    0 => rotate_columns::<1, 2>(r, c, s),
                    1 => rotate_columns::<2, 0>(r, c, s),
                    _ => rotate_columns::<0, 1>(r, c, s),
                };
                Placement::new(rotation, placement.translation)
            }
            JointModel::RevoluteUnaligned { axis } => {
                let (s, c) = q.sin_cos();
                let k = axis.cross_matrix();
                let rot = Matrix3::identity() + k * s + (k * k) * (1.0 - c);
                Placement::new(placement.rotation * rot, placement.translation)
            }
            JointModel::Prismatic { axis } => Placement::new(
                placement.rotation,
                placement.translation + placement.rotation * (axis * q),
            ),
            JointModel::FreeFlyer => unreachable!("handled above"),
        }
    }

    /// The joint velocity S v in the joint's own frame, `v` its velocity coordinates (also
    /// S a for accelerations: S is constant in that frame).
    #[inline(always)]
    pub(crate) fn motion(&self, v: &[f64]) -> Motion {
        match self {
            JointModel::FreeFlyer => free_flyer_motion(v),
            JointModel::Prismatic { axis } => Motion::new(Vector3::zeros(), axis * v[0]),
            _ => Motion::new(self.axis() * v[0], Vector3::zeros()),
        }
    }

    /// Sᵀ f for a force `f` in the joint's own frame, into the joint's entries `out`.
    #[inline(always)]
    pub(crate) fn project(&self, f: &Force, out: &mut [f64]) {
        match self {
            JointModel::FreeFlyer => free_flyer_project(f, out),
            JointModel::Prismatic { axis } => out[0] = axis.dot(&f.linear),
            _ => out[0] = self.axis().dot(&f.angular),
        }
    }

    /// The columns of S in world coordinates, given the body's world placement, into
    /// `out` (one per velocity coordinate).
    #[inline(always)]
    pub(crate) fn world_axes(&self, world: &Placement, out: &mut [Motion]) {
        let revolute = |w: Vector3<f64>| Motion::new(w, world.translation.cross(&w));
        match *self {
            JointModel::RevoluteAligned { axis, sign } => {
                out[0] = revolute(world.rotation.column(axis) * sign)
            }
            JointModel::RevoluteUnaligned { axis } => out[0] = revolute(world.rotation * axis),
            JointModel::Prismatic { axis } => {
                out[0] = Motion::new(Vector3::zeros(), world.rotation * axis)
            }
            JointModel::FreeFlyer => free_flyer_world_axes(world, out),
        }
    }
}

// The free-flyer's cases, out of line: one body of a model has one, and keeping them out
// of the per-joint code keeps that code as small as the one-coordinate joints need.

#[inline(never)]
fn free_flyer_placement(placement: &Placement, q: &[f64]) -> Placement {
    let rotation = free_flyer_rotation(&q[3..7]);
    placement.compose(&Placement::new(rotation, Vector3::new(q[0], q[1], q[2])))
}

#[inline(never)]
fn free_flyer_motion(v: &[f64]) -> Motion {
    Motion::new(
        Vector3::new(v[3], v[4], v[5]),
        Vector3::new(v[0], v[1], v[2]),
    )
}

#[inline(never)]
fn free_flyer_project(f: &Force, out: &mut [f64]) {
    out[..3].copy_from_slice(f.linear.as_slice());
    out[3..6].copy_from_slice(f.angular.as_slice());
}

/// S = 1₆ in the body frame: in the world, translations along the body axes R e_k and
/// rotations about them through the body origin p, (R e_k, p × R e_k).
#[inline(never)]
fn free_flyer_world_axes(world: &Placement, out: &mut [Motion]) {
    for k in 0..3 {
        let e: Vector3<f64> = world.rotation.column(k).into();
        out[k] = Motion::new(Vector3::zeros(), e);
        out[3 + k] = Motion::new(e, world.translation.cross(&e));
    }
}

/// The rotation of a free-flyer's quaternion (x, y, z, w), normalised.
#[inline]
pub(crate) fn free_flyer_rotation(q: &[f64]) -> Matrix3<f64> {
    let quaternion = Quaternion::new(q[3], q[0], q[1], q[2]);
    UnitQuaternion::from_quaternion(quaternion)
        .to_rotation_matrix()
        .into_inner()
}

/// `r · Rot_k(θ)` for the axis k with (k, I, J) cyclic, given c = cos θ and s = sin θ:
/// column I becomes c r_I + s r_J and column J becomes c r_J − s r_I.
#[inline(always)]
fn rotate_columns<const I: usize, const J: usize>(
    r: &Matrix3<f64>,
    c: f64,
    s: f64,
) -> Matrix3<f64> {
    let mut out = *r;
    for row in 0..3 {
        let (ri, rj) = (r[(row, I)], r[(row, J)]);
        out[(row, I)] = ri * c + rj * s;
        out[(row, J)] = rj * c - ri * s;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;

    /// The specialised aligned rotation must equal the generic axis-angle rotation.
    #[test]
    fn aligned_equals_unaligned() {
        let p = Placement::from_xyz_rpy([0.1, 0.2, 0.3], [0.3, -0.5, 1.2]);
        for k in 0..3 {
            for sign in [1.0, -1.0] {
                let mut a = Vector3::zeros();
                a[k] = sign;
                let aligned =
                    JointModel::RevoluteAligned { axis: k, sign }.local_placement(&p, &[0.7]);
                let generic = JointModel::RevoluteUnaligned { axis: a }.local_placement(&p, &[0.7]);
                let direct = p.rotation
                    * Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(a), 0.7)
                        .into_inner();
                assert!((aligned.rotation - generic.rotation).norm() < 1e-14);
                assert!((aligned.rotation - direct).norm() < 1e-14);
            }
        }
    }
}
