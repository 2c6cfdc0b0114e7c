//! The resolved SEA parameters of a robot's joints ([`SeaJoints`]: `K_j`, `D_j`, `B` and
//! the per-joint vectors in model coordinate order) with the physics every user of them
//! shares: the coupling torque (27), the motor torque saturation, the inverses the torque
//! controllers need, and the checked whole-spec edits.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::matrices::{are_diagonal, block_inverse};
use crate::error::SeaSpecError;

/// Motor-side friction parameters of one joint (harmonic-drive-like), acting on `θ` in (25).
///
/// Only the parameters: the friction law (e.g. Coulomb + Stribeck + viscous, opposing `θ̇`,
/// `τ_f = −f(θ̇)`) belongs to the simulator. All zero means no friction.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotorFriction {
    /// Coulomb friction `τ_c` [N·m], ≥ 0.
    pub coulomb: f64,
    /// Static (Stribeck peak / stiction) friction `τ_s` [N·m], ≥ `coulomb`.
    #[serde(rename = "static")]
    pub static_friction: f64,
    /// Stribeck velocity `ω_s` [rad/s of θ̇], > 0 when `static_friction > coulomb`.
    pub stribeck_velocity: f64,
    /// Viscous friction `b` [N·m·s/rad], ≥ 0.
    pub viscous: f64,
}

impl MotorFriction {
    /// No friction.
    pub const ZERO: MotorFriction = MotorFriction {
        coulomb: 0.0,
        static_friction: 0.0,
        stribeck_velocity: 0.0,
        viscous: 0.0,
    };

    /// True when every parameter is zero.
    pub fn is_zero(&self) -> bool {
        *self == Self::ZERO
    }
}

/// Link-side end stops of one joint, modelled as spring-dampers (Table I: 10000 N·m/rad,
/// 10 N·m·s/rad). Only the parameters: the contact law belongs to the simulator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EndStop {
    /// Lower stop in rad (m for a prismatic joint); `lower < upper`.
    pub lower: f64,
    /// Upper stop in rad (m for a prismatic joint).
    pub upper: f64,
    /// Stop stiffness [N·m/rad], ≥ 0.
    pub stiffness: f64,
    /// Stop damping [N·m·s/rad], ≥ 0.
    pub damping: f64,
}

/// Validated SEA parameters, indexed in model coordinate order (`joint_names()[i]` is
/// coordinate `i`).
///
/// Matrices are n×n, symmetric (symmetrized on resolution), `stiffness` and
/// `motor_inertia` positive definite, `damping` positive semi-definite; torque limits
/// positive, friction and end stops as [`MotorFriction`] and [`EndStop`] require. These
/// invariants are checked once, by [`SeaSpec::resolve`](super::SeaSpec::resolve), and kept: the fields are private
/// and every edit ([`SeaJoints::with_friction_scaled`]) is checked.
#[derive(Debug, Clone, PartialEq)]
pub struct SeaJoints {
    // Set by resolution (`super::resolve`) only; private outside the `sea_spec` module.
    pub(super) joint_names: Vec<String>,
    pub(super) stiffness: DMatrix<f64>,
    pub(super) damping: DMatrix<f64>,
    pub(super) motor_inertia: DMatrix<f64>,
    pub(super) motor_torque_limit: DVector<f64>,
    pub(super) link_damping: DVector<f64>,
    pub(super) friction: Vec<MotorFriction>,
    pub(super) end_stops: Vec<Option<EndStop>>,
    /// `stiffness`, `damping` and `motor_inertia` are diagonal.
    pub(super) uncoupled: bool,
}

impl SeaJoints {
    /// Number of joints (= coordinates).
    pub fn dof(&self) -> usize {
        self.joint_names.len()
    }

    /// Movable joints, in coordinate order.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }

    /// `K_j` [N·m/rad] (27).
    pub fn stiffness(&self) -> &DMatrix<f64> {
        &self.stiffness
    }

    /// `D_j` [N·m·s/rad] (27); zero rows/columns for standard-SEA joints.
    pub fn damping(&self) -> &DMatrix<f64> {
        &self.damping
    }

    /// `B` [kg·m²], reflected through the gear (25).
    pub fn motor_inertia(&self) -> &DMatrix<f64> {
        &self.motor_inertia
    }

    /// Motor torque saturation `±τ_max` [N·m] at the gear output.
    pub fn motor_torque_limit(&self) -> &DVector<f64> {
        &self.motor_torque_limit
    }

    /// Link-side viscous damping `D_l` [N·m·s/rad] (22).
    pub fn link_damping(&self) -> &DVector<f64> {
        &self.link_damping
    }

    /// Motor-side friction per joint ([`MotorFriction::ZERO`] where none is given).
    pub fn friction(&self) -> &[MotorFriction] {
        &self.friction
    }

    /// Link-side end stops per joint.
    pub fn end_stops(&self) -> &[Option<EndStop>] {
        &self.end_stops
    }

    /// True when `K_j`, `D_j` and `B` are all diagonal: every joint's actuator (motor and
    /// spring-damper) is independent of the others (every spec without a `[matrices]`
    /// table).
    pub fn is_uncoupled(&self) -> bool {
        self.uncoupled
    }

    /// The torque the spring-damper transmits, (27):
    /// `τ_j = K_j (θ − q) + D_j (θ̇ − q̇)`, into `out`, from the motor position `θ` and
    /// velocity `θ̇` and the link position `q` and velocity `q̇` (slices of n entries).
    /// The one definition of the coupling: the plant, both link backends and the
    /// controllers' models use it. No allocation.
    ///
    /// # Panics
    /// If a slice does not have [`SeaJoints::dof`] entries.
    pub fn coupling_torque(
        &self,
        motor_position: &[f64],
        motor_velocity: &[f64],
        link_position: &[f64],
        link_velocity: &[f64],
        out: &mut [f64],
    ) {
        let n = self.dof();
        let (theta, theta_dot) = (&motor_position[..n], &motor_velocity[..n]);
        let (q, qd, out) = (&link_position[..n], &link_velocity[..n], &mut out[..n]);
        if self.uncoupled {
            for i in 0..n {
                out[i] = self.stiffness[(i, i)] * (theta[i] - q[i])
                    + self.damping[(i, i)] * (theta_dot[i] - qd[i]);
            }
            return;
        }
        out.fill(0.0);
        let (k, d) = (self.stiffness.as_slice(), self.damping.as_slice());
        for j in 0..n {
            let (e, w) = (theta[j] - q[j], theta_dot[j] - qd[j]);
            let (kj, dj) = (&k[j * n..][..n], &d[j * n..][..n]);
            for i in 0..n {
                out[i] += kj[i] * e + dj[i] * w;
            }
        }
    }

    /// Motor torque saturation, the one definition: joint `i` is saturated when
    /// `|τ_m,i| > τ_max,i`, and is then clamped to `±τ_max,i`. Clamps `torque` in place,
    /// sets `saturated[i]`, and returns whether any joint was clamped. No allocation.
    ///
    /// # Panics
    /// If `torque` or `saturated` does not have [`SeaJoints::dof`] entries.
    pub fn saturate_motor_torque(&self, torque: &mut [f64], saturated: &mut [bool]) -> bool {
        let n = self.dof();
        let (torque, saturated) = (&mut torque[..n], &mut saturated[..n]);
        let mut any = false;
        for i in 0..n {
            let limit = self.motor_torque_limit[i];
            saturated[i] = torque[i].abs() > limit;
            if saturated[i] {
                torque[i] = torque[i].clamp(-limit, limit);
                any = true;
            }
        }
        any
    }

    /// The same joints with every motor friction level (Coulomb, static, viscous) scaled by
    /// `factor` ≥ 0, e.g. for a sensitivity study. The Stribeck velocity is kept, so the
    /// friction curve keeps its shape and its invariants (static ≥ Coulomb).
    pub fn with_friction_scaled(mut self, factor: f64) -> Result<Self, SeaSpecError> {
        check_edit_factor("friction scale", factor)?;
        for f in &mut self.friction {
            f.coulomb *= factor;
            f.static_friction *= factor;
            f.viscous *= factor;
        }
        Ok(self)
    }

    /// The same joints with the damper `D_j` (27) scaled by `factor` ≥ 0 (0 makes every
    /// joint a standard SEA, which the damped-SEA controller (20) then refuses by name).
    /// A scaled positive semi-definite matrix stays one.
    pub fn with_damping_scaled(mut self, factor: f64) -> Result<Self, SeaSpecError> {
        check_edit_factor("damping scale", factor)?;
        self.damping *= factor;
        Ok(self)
    }

    /// The same joints with the damper set to `D_j = seconds · K_j` (27), `seconds` ≥ 0: the
    /// time constant of the coupling's zero, K_j + D_j s = K_j (1 + (D_j/K_j) s), the axis
    /// the paper's damper is designed on (Table I: 100 / 500 = 0.2 s). Coupled stiffness
    /// gives coupled damping of the same pattern, positive semi-definite as K_j is definite.
    pub fn with_damping_per_stiffness(mut self, seconds: f64) -> Result<Self, SeaSpecError> {
        check_edit_factor("damping per stiffness", seconds)?;
        self.damping = &self.stiffness * seconds;
        self.uncoupled = are_diagonal(&[&self.stiffness, &self.damping, &self.motor_inertia]);
        Ok(self)
    }

    /// Coordinate index of a joint.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joint_names.iter().position(|j| j == name)
    }

    /// True when every joint has a damper: all diagonal entries of `D_j` are > 0.
    ///
    /// For a coupled `D_j` this does not imply invertibility; [`Self::damping_inverse`]
    /// is the check the damped-SEA controller needs.
    pub fn is_damped(&self) -> bool {
        self.damping.diagonal().iter().all(|&d| d > 0.0)
    }

    /// `D_j⁻¹`, needed by the damped-SEA controller (20) (corrected, see docs/paper.md):
    /// `τ_m = τ_j + B D_j⁻¹ (v − K_j (θ̇ − q̇)) + B q̈`.
    ///
    /// A singular `D_j` is [`SeaSpecError::SingularDamping`]: for uncoupled joints it names
    /// exactly those with zero damping (standard SEA joints); for a coupled block, the
    /// joints of that block. The inverse is computed block by block, so a diagonal `D_j`
    /// gives exactly `1/d`.
    pub fn damping_inverse(&self) -> Result<DMatrix<f64>, SeaSpecError> {
        self.check_square("damping", &self.damping)?;
        match block_inverse(&self.damping) {
            Ok(inv) => Ok(inv),
            Err(bad) => Err(SeaSpecError::SingularDamping {
                joints: self.names_of(&bad),
            }),
        }
    }

    /// Fails exactly when [`Self::damping_inverse`] would: call it where the damped-SEA
    /// controller (20) is configured, to reject a standard-SEA spec early.
    pub fn require_invertible_damping(&self) -> Result<(), SeaSpecError> {
        self.damping_inverse().map(|_| ())
    }

    /// `K_j⁻¹`, needed by the standard-SEA controller (29):
    /// `τ_m = B K_j⁻¹ (u + u_dob) + τ_j + B q̈`.
    ///
    /// Always succeeds on a freshly resolved spec (`K_j` is positive definite); an edited
    /// singular `stiffness` is [`SeaSpecError::NotSymmetricPositiveDefinite`].
    pub fn stiffness_inverse(&self) -> Result<DMatrix<f64>, SeaSpecError> {
        self.check_square("stiffness", &self.stiffness)?;
        match block_inverse(&self.stiffness) {
            Ok(inv) => Ok(inv),
            Err(bad) => Err(SeaSpecError::NotSymmetricPositiveDefinite {
                field: "stiffness".into(),
                joints: self.names_of(&bad),
                reason: "it is singular, so K_j⁻¹ does not exist".into(),
            }),
        }
    }

    fn check_square(&self, field: &str, m: &DMatrix<f64>) -> Result<(), SeaSpecError> {
        let n = self.dof();
        if m.shape() != (n, n) {
            return Err(SeaSpecError::MatrixShape {
                field: field.into(),
                expected: (n, n),
                got: m.shape(),
            });
        }
        Ok(())
    }

    fn names_of(&self, idx: &[usize]) -> Vec<String> {
        idx.iter()
            .map(|&i| {
                self.joint_names
                    .get(i)
                    .cloned()
                    .unwrap_or_else(|| format!("#{i}"))
            })
            .collect()
    }
}

/// The factor of a whole-spec edit ([`SeaJoints::with_friction_scaled`] and its kin): finite
/// and ≥ 0, or an error naming the edit.
fn check_edit_factor(field: &str, factor: f64) -> Result<(), SeaSpecError> {
    let joint = "(all joints)".to_string();
    let field = field.to_string();
    if !factor.is_finite() {
        return Err(SeaSpecError::NotFinite {
            joint,
            field,
            value: factor,
        });
    }
    if factor < 0.0 {
        return Err(SeaSpecError::Negative {
            joint,
            field,
            value: factor,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::SeaSpec;

    /// Fields edited past resolution's checks (possible only inside this module) make the
    /// inverses fail with errors that name the joints and the field, not panic.
    #[test]
    fn edited_fields_give_errors_not_panics() {
        let text = "[defaults]\nstiffness = 500.0\ndamping = 100.0\nmotor_inertia = 1.62\n\
                    motor_torque_limit = 100.0";
        let mut j = SeaSpec::from_toml_str(text)
            .unwrap()
            .resolve(&["joint1", "joint2"])
            .unwrap();
        let assert_mentions = |e: &SeaSpecError, words: &[&str]| {
            let msg = e.to_string();
            for w in words {
                assert!(msg.contains(w), "message {msg:?} does not mention {w:?}");
            }
        };
        j.damping = DMatrix::zeros(3, 2);
        assert!(matches!(
            j.damping_inverse(),
            Err(SeaSpecError::MatrixShape { .. })
        ));
        j.damping = DMatrix::from_row_slice(2, 2, &[1.0, f64::NAN, f64::NAN, 1.0]);
        let e = j.damping_inverse().unwrap_err();
        assert_mentions(&e, &["joint1", "joint2", "damping"]);
        j.stiffness[(1, 1)] = 0.0;
        let e = j.stiffness_inverse().unwrap_err();
        assert_mentions(&e, &["joint2", "stiffness"]);
    }
}
