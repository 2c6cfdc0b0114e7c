//! The configuration space: the neutral configuration, moving along a velocity
//! (`integrate`), the velocity between two configurations (`difference`) and random
//! configurations — Pinocchio's `neutral`, `integrate`, `difference` and
//! `randomConfiguration`, with the same layout and conventions.
//!
//! One-coordinate joints add: q + v dt and q₁ − q₀. A free-flyer lives on SE(3): with its
//! placement M = (R(quaternion), p) and ν = v dt in the body frame, integration is
//! M₁ = M₀ exp(ν) and the difference is log(M₀⁻¹ M₁), using the closed forms of the SE(3)
//! exponential and logarithm (e.g. Lynch and Park, *Modern Robotics*, §3.3.3;
//! Sola et al., "A micro Lie theory for state estimation in robotics", 2018, eq. 172–174),
//! built from SO(3)'s log and left Jacobian ([`crate::so3`]).

use crate::error::DimensionError;
use crate::joint::{free_flyer_rotation, JointModel};
use crate::model::Model;
use crate::so3;
use nalgebra::{DVector, Rotation3, UnitQuaternion, Vector3};

impl Model {
    /// The neutral configuration: every joint at 0, a free-flyer at the origin with the
    /// identity quaternion (0, 0, 0, 1).
    pub fn neutral_configuration(&self) -> DVector<f64> {
        let mut q = DVector::zeros(self.nq);
        for (jm, &iq) in self.joint_models.iter().zip(&self.idx_q) {
            if let JointModel::FreeFlyer = jm {
                q[iq + 6] = 1.0;
            }
        }
        q
    }

    /// Normalises every free-flyer quaternion of `q` in place (Pinocchio's `normalize`).
    /// False, with that quaternion left as it is, if one has no direction (zero or not
    /// finite).
    pub fn normalize_configuration(&self, q: &mut DVector<f64>) -> bool {
        let mut ok = true;
        for (jm, &iq) in self.joint_models.iter().zip(&self.idx_q) {
            if let JointModel::FreeFlyer = jm {
                let norm = q.rows(iq + 3, 4).norm();
                if norm > 0.0 && norm.is_finite() {
                    q.rows_mut(iq + 3, 4).unscale_mut(norm);
                } else {
                    ok = false;
                }
            }
        }
        ok
    }

    /// The configuration reached from `q` moving with velocity `v` for `dt`.
    pub fn integrate(
        &self,
        q: &DVector<f64>,
        v: &DVector<f64>,
        dt: f64,
    ) -> Result<DVector<f64>, DimensionError> {
        let mut out = q.clone();
        self.integrate_into(q, v, dt, &mut out)?;
        Ok(out)
    }

    /// [`Model::integrate`] into `out` (nq long), without allocating. A free-flyer's
    /// quaternion is returned normalised, of the sign closest to the one in `q`.
    pub fn integrate_into(
        &self,
        q: &DVector<f64>,
        v: &DVector<f64>,
        dt: f64,
        out: &mut DVector<f64>,
    ) -> Result<(), DimensionError> {
        DimensionError::check("q", self.nq, q.len())?;
        DimensionError::check("v", self.nv(), v.len())?;
        DimensionError::check("q", self.nq, out.len())?;
        for (i, jm) in self.joint_models.iter().enumerate() {
            let (iq, iv) = (self.idx_q[i], self.idx_v[i]);
            match jm {
                JointModel::FreeFlyer => {
                    let rotation = free_flyer_rotation(&q.as_slice()[iq + 3..iq + 7]);
                    let linear = Vector3::new(v[iv], v[iv + 1], v[iv + 2]) * dt;
                    let angular = Vector3::new(v[iv + 3], v[iv + 4], v[iv + 5]) * dt;
                    let position = Vector3::new(q[iq], q[iq + 1], q[iq + 2])
                        + rotation * (so3::left_jacobian(&angular) * linear);
                    let turned =
                        Rotation3::from_matrix_unchecked(rotation) * Rotation3::new(angular);
                    let mut quaternion = UnitQuaternion::from_rotation_matrix(&turned)
                        .into_inner()
                        .coords;
                    let previous =
                        nalgebra::Vector4::new(q[iq + 3], q[iq + 4], q[iq + 5], q[iq + 6]);
                    if quaternion.dot(&previous) < 0.0 {
                        quaternion = -quaternion;
                    }
                    out.as_mut_slice()[iq..iq + 3].copy_from_slice(position.as_slice());
                    out.as_mut_slice()[iq + 3..iq + 7].copy_from_slice(quaternion.as_slice());
                }
                _ => out[iq] = q[iq] + v[iv] * dt,
            }
        }
        Ok(())
    }

    /// The velocity that moves `q0` to `q1` in unit time (so that
    /// `integrate(q0, difference(q0, q1), 1) = q1`).
    pub fn difference(
        &self,
        q0: &DVector<f64>,
        q1: &DVector<f64>,
    ) -> Result<DVector<f64>, DimensionError> {
        DimensionError::check("q", self.nq, q0.len())?;
        DimensionError::check("q", self.nq, q1.len())?;
        let mut v = DVector::zeros(self.nv());
        for (i, jm) in self.joint_models.iter().enumerate() {
            let (iq, iv) = (self.idx_q[i], self.idx_v[i]);
            match jm {
                JointModel::FreeFlyer => {
                    let r0 = free_flyer_rotation(&q0.as_slice()[iq + 3..iq + 7]);
                    let r1 = free_flyer_rotation(&q1.as_slice()[iq + 3..iq + 7]);
                    let p0 = Vector3::new(q0[iq], q0[iq + 1], q0[iq + 2]);
                    let p1 = Vector3::new(q1[iq], q1[iq + 1], q1[iq + 2]);
                    // M₀⁻¹ M₁ = (R₀ᵀ R₁, R₀ᵀ (p₁ − p₀)).
                    let angular = so3::log(&(r0.transpose() * r1));
                    let linear =
                        so3::left_jacobian_inverse_times(&angular, &(r0.transpose() * (p1 - p0)));
                    v.as_mut_slice()[iv..iv + 3].copy_from_slice(linear.as_slice());
                    v.as_mut_slice()[iv + 3..iv + 6].copy_from_slice(angular.as_slice());
                }
                _ => v[iv] = q1[iq] - q0[iq],
            }
        }
        Ok(v)
    }

    /// A random configuration: each joint uniform between its limits where both are
    /// finite, else in [−π, π] (rotational) or [−1, 1] m (prismatic); a free-flyer's
    /// position uniform in [−1, 1]³ m and its orientation uniform over the rotations
    /// (Shoemake, "Uniform random rotations", Graphics Gems III, 1992).
    pub fn random_configuration<R: rand::Rng + ?Sized>(&self, rng: &mut R) -> DVector<f64> {
        let mut q = self.neutral_configuration();
        let mut uniform = |lower: f64, upper: f64| lower + (upper - lower) * rng.random::<f64>();
        let offset = self.nbodies() - self.joints.len();
        for (i, jm) in self.joint_models.iter().enumerate() {
            let iq = self.idx_q[i];
            if let JointModel::FreeFlyer = jm {
                for k in 0..3 {
                    q[iq + k] = uniform(-1.0, 1.0);
                }
                let (u1, u2, u3) = (uniform(0.0, 1.0), uniform(0.0, 1.0), uniform(0.0, 1.0));
                let tau = std::f64::consts::TAU;
                let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
                q[iq + 3] = a * (tau * u2).sin();
                q[iq + 4] = a * (tau * u2).cos();
                q[iq + 5] = b * (tau * u3).sin();
                q[iq + 6] = b * (tau * u3).cos();
                continue;
            }
            let info = &self.joints[i - offset];
            let (lower, upper) = (info.limits.lower, info.limits.upper);
            q[iq] = if lower.is_finite() && upper.is_finite() && lower <= upper {
                uniform(lower, upper)
            } else if info.kind.is_rotational() {
                uniform(-std::f64::consts::PI, std::f64::consts::PI)
            } else {
                uniform(-1.0, 1.0)
            };
        }
        q
    }
}
