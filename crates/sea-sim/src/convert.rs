//! The one place where rapier's and parry's glam types meet our nalgebra types, and where
//! URDF geometry becomes parry shapes.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use parry3d_f64::glamx::{DQuat, DVec3};
#[cfg(feature = "rapier")]
use parry3d_f64::mass_properties::MassProperties;
use parry3d_f64::math::Pose;
use parry3d_f64::shape::SharedShape;
use sea_dynamics::{Geometry, Placement};

#[inline]
pub(crate) fn vector(v: &Vector3<f64>) -> DVec3 {
    DVec3::new(v.x, v.y, v.z)
}

#[inline]
pub(crate) fn vector_from(v: DVec3) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

pub(crate) fn rotation(m: &Matrix3<f64>) -> DQuat {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*m));
    DQuat::from_xyzw(q.i, q.j, q.k, q.w).normalize()
}

pub(crate) fn rotation_from(q: DQuat) -> Matrix3<f64> {
    orientation(q).to_rotation_matrix().into_inner()
}

pub(crate) fn pose(p: &Placement) -> Pose {
    Pose::from_parts(vector(&p.translation), rotation(&p.rotation))
}

pub(crate) fn placement(p: &Pose) -> Placement {
    Placement::new(rotation_from(p.rotation), vector_from(p.translation))
}

/// The pose at `position` with `orientation`.
#[cfg(feature = "rapier")]
pub(crate) fn pose_from(position: &Vector3<f64>, orientation: &UnitQuaternion<f64>) -> Pose {
    let q = orientation.as_ref().coords;
    Pose::from_parts(vector(position), DQuat::from_xyzw(q.x, q.y, q.z, q.w))
}

/// A rotation as a unit quaternion.
pub(crate) fn orientation(q: DQuat) -> UnitQuaternion<f64> {
    UnitQuaternion::new_normalize(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z))
}

/// A vector given in the body frame `pose`, in world coordinates.
#[cfg(feature = "rapier")]
pub(crate) fn rotate(pose: &Pose, v: &Vector3<f64>) -> Vector3<f64> {
    vector_from(pose.rotation * vector(v))
}

#[cfg(feature = "rapier")]
pub(crate) fn translation(pose: &Pose) -> Vector3<f64> {
    vector_from(pose.translation)
}

#[cfg(feature = "rapier")]
/// Rapier's joint frames for a joint at `placement` in its parent with unit `axis` (in
/// the joint frame): the rotation `R_a` taking x to the axis, frame 1 = placement ∘ R_a on
/// the parent, frame 2 = R_a on the child.
pub(crate) fn joint_frames(placement: &Placement, axis: &Vector3<f64>) -> (Pose, Pose) {
    let r_a = DQuat::from_rotation_arc(DVec3::X, vector(&axis.normalize()));
    let frame1 = pose(placement) * Pose::from_rotation(r_a);
    (frame1, Pose::from_rotation(r_a))
}

#[cfg(feature = "rapier")]
/// URDF mass, centre of mass and inertia about the centre of mass (body frame) as rapier
/// stores them: principal moments and the rotation of the principal axes.
pub(crate) fn mass_properties(
    mass: f64,
    com: &Vector3<f64>,
    inertia_at_com: &Matrix3<f64>,
) -> MassProperties {
    let sym = (inertia_at_com + inertia_at_com.transpose()) * 0.5;
    let eigen = nalgebra::SymmetricEigen::new(sym);
    let mut axes = eigen.eigenvectors;
    let mut moments = eigen.eigenvalues;
    if axes.determinant() < 0.0 {
        axes.swap_columns(1, 2);
        moments.swap_rows(1, 2);
    }
    let frame = rotation(&axes);
    MassProperties::with_principal_inertia_frame(
        vector(com),
        mass,
        DVec3::new(
            moments[0].max(0.0),
            moments[1].max(0.0),
            moments[2].max(0.0),
        ),
        frame,
    )
}

/// A URDF primitive as a parry shape and its pose in the body frame (URDF cylinders and
/// capsules are along z, parry's along y: rotated by +90° about x); `None` for a mesh.
pub(crate) fn primitive(geometry: &Geometry, placement: &Placement) -> Option<(SharedShape, Pose)> {
    let along_z = Pose::from_rotation(DQuat::from_rotation_x(std::f64::consts::FRAC_PI_2));
    Some(match geometry {
        Geometry::Box { size } => (
            SharedShape::cuboid(size.x / 2.0, size.y / 2.0, size.z / 2.0),
            pose(placement),
        ),
        Geometry::Cylinder { radius, length } => (
            SharedShape::cylinder(length / 2.0, *radius),
            pose(placement) * along_z,
        ),
        Geometry::Capsule { radius, length } => (
            SharedShape::capsule_z(length / 2.0, *radius),
            pose(placement),
        ),
        Geometry::Sphere { radius } => (SharedShape::ball(*radius), pose(placement)),
        Geometry::Mesh { .. } => return None,
    })
}

/// The convex hull of a collision mesh's vertices `points` (mesh frame, URDF scale applied)
/// as a parry shape, and its pose in the body frame; `None` if parry finds no hull.
pub(crate) fn convex_hull(
    points: &[Vector3<f64>],
    placement: &Placement,
) -> Option<(SharedShape, Pose)> {
    let points: Vec<DVec3> = points.iter().map(vector).collect();
    SharedShape::convex_hull(&points).map(|hull| (hull, pose(placement)))
}

/// The half-space `normal · x ≤ offset` (unit `normal`) and its pose.
pub(crate) fn halfspace(normal: &Vector3<f64>, offset: f64) -> (SharedShape, Pose) {
    (
        SharedShape::halfspace(vector(normal)),
        Pose::from_translation(vector(&(normal * offset))),
    )
}
