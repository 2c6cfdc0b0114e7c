//! The state of a free-flying base (a legged robot's trunk): its pose and twist in the
//! world, and the conversion to and from the free-flyer's coordinates in sea-dynamics
//! (Pinocchio's `JointModelFreeFlyer`: q = (p, quaternion x y z w), v = (R⊤ ṗ, R⊤ ω), the
//! base's linear and angular velocity in its own frame).

use crate::error::SimError;
use nalgebra::{DVector, Quaternion, UnitQuaternion, Vector3};

/// Pose and twist of a free-flying base, in the world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BaseState {
    /// Position of the base frame's origin \[m\].
    pub position: Vector3<f64>,
    /// Orientation (base frame → world).
    pub orientation: UnitQuaternion<f64>,
    /// Velocity of the base frame's origin [m/s].
    pub linear_velocity: Vector3<f64>,
    /// Angular velocity [rad/s].
    pub angular_velocity: Vector3<f64>,
}

impl Default for BaseState {
    /// At the world origin, aligned with the world, at rest.
    fn default() -> Self {
        Self::at_rest(Vector3::zeros(), UnitQuaternion::identity())
    }
}

impl BaseState {
    /// At `position` with `orientation`, not moving.
    pub fn at_rest(position: Vector3<f64>, orientation: UnitQuaternion<f64>) -> Self {
        Self {
            position,
            orientation,
            linear_velocity: Vector3::zeros(),
            angular_velocity: Vector3::zeros(),
        }
    }

    /// An error naming the first non-finite entry (`field` prefixes the name).
    pub fn check(&self, field: &str) -> Result<(), SimError> {
        let q = self.orientation.as_ref().coords;
        let entries = [
            ("position", self.position.as_slice()),
            ("orientation", q.as_slice()),
            ("linear_velocity", self.linear_velocity.as_slice()),
            ("angular_velocity", self.angular_velocity.as_slice()),
        ];
        for (name, values) in entries {
            if !values.iter().all(|x| x.is_finite()) {
                return Err(SimError::InvalidConfig {
                    field: format!("{field}.{name}"),
                    reason: format!("must be finite, got {values:?}"),
                });
            }
        }
        Ok(())
    }

    /// Writes the free-flyer's seven configuration numbers into `q` and its six velocity
    /// numbers into `v` (both from index 0).
    pub(crate) fn write(&self, q: &mut DVector<f64>, v: &mut DVector<f64>) {
        let quaternion = self.orientation.as_ref().coords;
        q.rows_mut(0, 3).copy_from(&self.position);
        q.rows_mut(3, 4).copy_from(&quaternion);
        let to_base = self.orientation.inverse();
        v.rows_mut(0, 3)
            .copy_from(&(to_base * self.linear_velocity));
        v.rows_mut(3, 3)
            .copy_from(&(to_base * self.angular_velocity));
    }

    /// The base state of the free-flyer coordinates at the start of `q` and `v` (the
    /// quaternion as stored: unit after every step).
    pub(crate) fn read(q: &DVector<f64>, v: &DVector<f64>) -> Self {
        let orientation = UnitQuaternion::new_unchecked(Quaternion::new(q[6], q[3], q[4], q[5]));
        let linear = Vector3::new(v[0], v[1], v[2]);
        let angular = Vector3::new(v[3], v[4], v[5]);
        Self {
            position: Vector3::new(q[0], q[1], q[2]),
            orientation,
            linear_velocity: orientation * linear,
            angular_velocity: orientation * angular,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `read` inverts `write`: the layout (x y z w, velocities in the base frame) is
    /// defined once and read back the same, for a turned, moving base.
    #[test]
    fn write_then_read_round_trips() {
        let base = BaseState {
            position: Vector3::new(0.1, -0.2, 0.6),
            orientation: UnitQuaternion::from_euler_angles(0.3, -0.2, 1.1),
            linear_velocity: Vector3::new(0.5, 0.0, -1.0),
            angular_velocity: Vector3::new(0.0, 2.0, 0.3),
        };
        let (mut q, mut v) = (DVector::zeros(7), DVector::zeros(6));
        base.write(&mut q, &mut v);
        assert_eq!(q[6], base.orientation.w, "w is the last quaternion number");
        let back = BaseState::read(&q, &v);
        assert!((back.position - base.position).norm() < 1e-15);
        assert!(back.orientation.angle_to(&base.orientation) < 1e-12);
        assert!((back.linear_velocity - base.linear_velocity).norm() < 1e-12);
        assert!((back.angular_velocity - base.angular_velocity).norm() < 1e-12);
    }
}
