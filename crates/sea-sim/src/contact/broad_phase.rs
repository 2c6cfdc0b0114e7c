//! The broad phase of the compliant contacts ([`crate::contact::compliant`]): a cheap
//! conservative test of whether a robot shape can touch an obstacle, run before the exact
//! contact query (`compliant_contact::contact_points`). It works on the body placement from sea-dynamics (nalgebra), so that the
//! shape's parry pose (a quaternion built from the rotation matrix) is computed only for the
//! pairs that pass.
//!
//! Two tests, both necessary for a contact: the shape's bounding sphere must reach the
//! obstacle, and the shape's bounding box in the obstacle's frame must overlap the obstacle's
//! own bounding box. For the URDF primitives the box is written out from the shape's
//! rotation R in the obstacle frame (its support function in the directions ±e_i, which is
//! what parry's bounding box is, computed from R once instead of per direction with
//! quaternions):
//!
//! ```text
//!   ball of radius r:                      e_i = r
//!   box of half-extents h:                 e_i = Σ_j |R_ij| h_j
//!   cylinder along y, half-height a, r:    e_i = a |R_i1| + r √(R_i0² + R_i2²)
//!   capsule, segment centre m, half s, r:  centre + R m,  e_i = |(R s)_i| + r
//! ```
//!
//! around the shape's origin (the capsule: its segment's centre); any other shape (convex
//! hulls of meshes) uses parry's own bounding box.

use crate::contact::collision::{ObstacleShape, RobotShape};
use crate::convert;
use nalgebra::Vector3;
use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use sea_dynamics::Placement;

/// How the bounding box of a robot shape follows from its rotation.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Extent {
    Ball {
        radius: f64,
    },
    Cuboid {
        half_extents: Vector3<f64>,
    },
    /// Along the shape frame's y axis (parry's convention).
    Cylinder {
        half_height: f64,
        radius: f64,
    },
    Capsule {
        /// Centre and half of the segment, in the shape frame.
        centre: Vector3<f64>,
        half_segment: Vector3<f64>,
        radius: f64,
    },
    /// Parry's bounding box at the shape's parry pose.
    Other,
}

/// The broad-phase data of one robot shape, in its body's frame.
#[derive(Clone, Debug)]
pub(crate) struct ShapeBound {
    /// The shape's frame in the body frame.
    local: Placement,
    /// Centre (body frame) and radius of the shape's bounding sphere.
    centre: Vector3<f64>,
    radius: f64,
    extent: Extent,
}

impl ShapeBound {
    pub fn new(shape: &RobotShape) -> Self {
        let local = convert::placement(&shape.local);
        let sphere = shape.shape.compute_local_bounding_sphere();
        let extent = if let Some(ball) = shape.shape.as_ball() {
            Extent::Ball {
                radius: ball.radius,
            }
        } else if let Some(cuboid) = shape.shape.as_cuboid() {
            Extent::Cuboid {
                half_extents: convert::vector_from(cuboid.half_extents),
            }
        } else if let Some(cylinder) = shape.shape.as_cylinder() {
            Extent::Cylinder {
                half_height: cylinder.half_height,
                radius: cylinder.radius,
            }
        } else if let Some(capsule) = shape.shape.as_capsule() {
            let (a, b) = (
                convert::vector_from(capsule.segment.a),
                convert::vector_from(capsule.segment.b),
            );
            Extent::Capsule {
                centre: (a + b) * 0.5,
                half_segment: (b - a) * 0.5,
                radius: capsule.radius,
            }
        } else {
            Extent::Other
        };
        Self {
            centre: local.transform_point(&convert::vector_from(sphere.center)),
            radius: sphere.radius,
            local,
            extent,
        }
    }

    /// False when `shape` (this bound's shape) at body placement `body` cannot touch
    /// `obstacle`, whose world placement has the inverse `obstacle_inverse`.
    pub fn may_touch(
        &self,
        shape: &RobotShape,
        body: &Placement,
        obstacle: &ObstacleShape,
        obstacle_inverse: &Placement,
    ) -> bool {
        let centre = convert::vector(&body.transform_point(&self.centre));
        if obstacle
            .shape
            .distance_to_point(&obstacle.pose, centre, true)
            > self.radius
        {
            return false;
        }
        obstacle
            .local_aabb
            .intersects(&self.bounding_box(shape, body, obstacle, obstacle_inverse))
    }

    /// The bounding box of `shape` at body placement `body`, in the frame of `obstacle`.
    fn bounding_box(
        &self,
        shape: &RobotShape,
        body: &Placement,
        obstacle: &ObstacleShape,
        obstacle_inverse: &Placement,
    ) -> Aabb {
        let x = obstacle_inverse.compose(&body.compose(&self.local));
        let r = &x.rotation;
        let (centre, half) = match self.extent {
            Extent::Ball { radius } => (x.translation, Vector3::repeat(radius)),
            Extent::Cuboid { half_extents } => (x.translation, r.abs() * half_extents),
            Extent::Cylinder {
                half_height,
                radius,
            } => (
                x.translation,
                Vector3::from_fn(|i, _| {
                    half_height * r[(i, 1)].abs()
                        + radius * (r[(i, 0)] * r[(i, 0)] + r[(i, 2)] * r[(i, 2)]).sqrt()
                }),
            ),
            Extent::Capsule {
                centre,
                half_segment,
                radius,
            } => (
                x.transform_point(&centre),
                (r * half_segment).abs().add_scalar(radius),
            ),
            Extent::Other => {
                let pose = convert::pose(body) * shape.local;
                return shape.shape.compute_aabb(&obstacle.pose.inv_mul(&pose));
            }
        };
        Aabb::new(
            convert::vector(&(centre - half)),
            convert::vector(&(centre + half)),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use parry3d_f64::glamx::{DQuat, DVec3, EulerRot};
    use parry3d_f64::math::Pose;
    use parry3d_f64::shape::SharedShape;

    /// The written-out bounding boxes must equal parry's own (its support-map box for the
    /// cylinder, its closed forms for the others, all through quaternions: an independent
    /// computation) for every primitive and a convex hull (parry's box itself) at several
    /// shape, body and obstacle poses, within rounding.
    #[test]
    fn boxes_equal_parrys() {
        let hull = [
            [0.0, 0.0, 0.0],
            [0.1, 0.0, 0.02],
            [0.0, 0.12, 0.0],
            [0.03, 0.01, 0.09],
        ]
        .map(DVec3::from_array);
        let shapes = [
            SharedShape::ball(0.07),
            SharedShape::cuboid(0.1, 0.05, 0.2),
            SharedShape::cylinder(0.1, 0.04),
            SharedShape::capsule(
                DVec3::new(0.01, -0.1, 0.02),
                DVec3::new(-0.03, 0.1, 0.0),
                0.03,
            ),
            SharedShape::convex_hull(&hull).expect("a tetrahedron"),
        ];
        let rotations = [
            DQuat::IDENTITY,
            DQuat::from_euler(EulerRot::XYZ, 0.3, -1.1, 2.0),
            DQuat::from_euler(EulerRot::XYZ, -2.4, 0.7, 0.2),
        ];
        for shape in &shapes {
            for (k, &rs) in rotations.iter().enumerate() {
                let robot = RobotShape {
                    body: Some(0),
                    shape: shape.clone(),
                    local: Pose::from_parts(DVec3::new(0.01, 0.1, -0.05), rs),
                };
                let bound = ShapeBound::new(&robot);
                let body = Placement::from_xyz_rpy([0.2, -0.3, 0.5], [0.4, 0.5 * k as f64, -0.9]);
                let slab = SharedShape::cuboid(1.0, 1.0, 0.5);
                let obstacle = ObstacleShape {
                    local_aabb: slab.compute_local_aabb(),
                    shape: slab,
                    pose: Pose::from_parts(DVec3::new(0.1, 0.2, -0.1), rotations[(k + 1) % 3]),
                };
                let inverse = convert::placement(&obstacle.pose).inverse();
                let expected = shape
                    .compute_aabb(&obstacle.pose.inv_mul(&(convert::pose(&body) * robot.local)));
                let got = bound.bounding_box(&robot, &body, &obstacle, &inverse);
                let error = (got.mins - expected.mins).abs().max_element()
                    + (got.maxs - expected.maxs).abs().max_element();
                assert!(error < 1e-12, "{:?}: {got:?} vs {expected:?}", bound.extent);
            }
        }
    }
}
