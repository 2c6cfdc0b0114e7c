//! Resolution of a [`SeaSpec`] against the model's movable joints: the per-joint entries
//! merged with `[defaults]` field by field, the required fields, the scalar checks of each
//! field (finite, signs, friction and end-stop consistency), and the matrices built in
//! model order and checked ([`super::matrices`]).

use std::collections::HashMap;

use nalgebra::{DMatrix, DVector};

use super::format::{EndStopSpec, FrictionSpec, JointSpec, SeaSpec};
use super::joints::{EndStop, MotorFriction, SeaJoints};
use super::matrices::{are_diagonal, definite, matrix_permutation, place_matrix, Definiteness};
use crate::error::SeaSpecError;

impl SeaSpec {
    /// Resolve against the model's movable joints, given in coordinate order (e.g.
    /// `model.joint_names().collect::<Vec<_>>()`): applies defaults, builds `K_j`, `D_j`,
    /// `B` (diagonal from the per-joint entries, or the full matrices permuted into model
    /// order) and validates everything (see the [module docs](super)) before returning.
    pub fn resolve<S: AsRef<str>>(&self, joint_names: &[S]) -> Result<SeaJoints, SeaSpecError> {
        self.resolve_unwrapped(joint_names)
            .map_err(|error| match self.source_path() {
                Some(path) => SeaSpecError::InFile {
                    path: path.to_path_buf(),
                    error: Box::new(error),
                },
                None => error,
            })
    }

    fn resolve_unwrapped<S: AsRef<str>>(
        &self,
        joint_names: &[S],
    ) -> Result<SeaJoints, SeaSpecError> {
        let names: Vec<String> = joint_names.iter().map(|s| s.as_ref().to_owned()).collect();
        let n = names.len();

        // Model joints: unique.
        let mut index: HashMap<&str, usize> = HashMap::with_capacity(n);
        for (i, name) in names.iter().enumerate() {
            if index.insert(name.as_str(), i).is_some() {
                return Err(SeaSpecError::DuplicateModelJoint {
                    joint: name.clone(),
                });
            }
        }

        // Spec joints: known to the model.
        if let Some(unknown) = self.joints.keys().find(|j| !index.contains_key(j.as_str())) {
            return Err(SeaSpecError::UnknownJoint {
                joint: unknown.clone(),
                known: names.clone(),
            });
        }

        // Full matrices, permuted into model order.
        let mut full = FullMatrices::default();
        if let Some(m) = &self.matrices {
            let perm = matrix_permutation(&m.joints, &names, &index)?;
            full.stiffness = m
                .stiffness
                .as_ref()
                .map(|rows| place_matrix("matrices.stiffness", rows, &perm, &names))
                .transpose()?;
            full.damping = m
                .damping
                .as_ref()
                .map(|rows| place_matrix("matrices.damping", rows, &perm, &names))
                .transpose()?;
            full.motor_inertia = m
                .motor_inertia
                .as_ref()
                .map(|rows| place_matrix("matrices.motor_inertia", rows, &perm, &names))
                .transpose()?;
        }

        // Effective per-joint entries (joint over defaults).
        let empty = JointSpec::default();
        let eff: Vec<JointSpec> = names
            .iter()
            .map(|name| merge(self.joints.get(name).unwrap_or(&empty), &self.defaults))
            .collect();

        // Required fields (a full matrix makes its per-joint field optional).
        if full.stiffness.is_none() {
            missing("stiffness", &names, &eff, |j| j.stiffness.is_some())?;
        }
        if full.damping.is_none() {
            missing("damping", &names, &eff, |j| j.damping.is_some())?;
        }
        if full.motor_inertia.is_none() {
            missing("motor_inertia", &names, &eff, |j| j.motor_inertia.is_some())?;
        }
        missing("motor_torque_limit", &names, &eff, |j| {
            j.motor_torque_limit.is_some()
        })?;
        missing("end_stops.lower", &names, &eff, |j| {
            j.end_stops.as_ref().is_none_or(|s| s.lower.is_some())
        })?;
        missing("end_stops.upper", &names, &eff, |j| {
            j.end_stops.as_ref().is_none_or(|s| s.upper.is_some())
        })?;
        missing("end_stops.stiffness", &names, &eff, |j| {
            j.end_stops.as_ref().is_none_or(|s| s.stiffness.is_some())
        })?;

        // Per-joint values, in model order.
        let mut k = DVector::zeros(n);
        let mut d = DVector::zeros(n);
        let mut b = DVector::zeros(n);
        let mut limit = DVector::zeros(n);
        let mut link_damping = DVector::zeros(n);
        let mut friction = Vec::with_capacity(n);
        let mut end_stops = Vec::with_capacity(n);
        for (i, (name, j)) in names.iter().zip(&eff).enumerate() {
            let check = Check { joint: name };
            if full.stiffness.is_none() {
                k[i] = check.positive("stiffness", j.stiffness.unwrap_or_default())?;
            }
            if full.damping.is_none() {
                d[i] = check.non_negative("damping", j.damping.unwrap_or_default())?;
            }
            if full.motor_inertia.is_none() {
                b[i] = check.positive("motor_inertia", j.motor_inertia.unwrap_or_default())?;
            }
            let tau_max = j.motor_torque_limit.unwrap_or_default();
            limit[i] = check.finite("motor_torque_limit", tau_max)?;
            if tau_max <= 0.0 {
                return Err(check.non_positive("motor_torque_limit", tau_max));
            }
            link_damping[i] =
                check.non_negative("link_damping", j.link_damping.unwrap_or_default())?;
            friction.push(match &j.friction {
                Some(f) => check.friction(f)?,
                None => MotorFriction::ZERO,
            });
            end_stops.push(match &j.end_stops {
                Some(s) => Some(check.end_stop(s)?),
                None => None,
            });
        }

        let stiffness = full.stiffness.unwrap_or_else(|| DMatrix::from_diagonal(&k));
        let damping = full.damping.unwrap_or_else(|| DMatrix::from_diagonal(&d));
        let motor_inertia = full
            .motor_inertia
            .unwrap_or_else(|| DMatrix::from_diagonal(&b));

        let stiffness = definite("stiffness", stiffness, &names, Definiteness::Positive)?;
        let damping = definite("damping", damping, &names, Definiteness::SemiPositive)?;
        let motor_inertia = definite(
            "motor_inertia",
            motor_inertia,
            &names,
            Definiteness::Positive,
        )?;

        let uncoupled = are_diagonal(&[&stiffness, &damping, &motor_inertia]);
        Ok(SeaJoints {
            joint_names: names,
            uncoupled,
            stiffness,
            damping,
            motor_inertia,
            motor_torque_limit: limit,
            link_damping,
            friction,
            end_stops,
        })
    }
}

#[derive(Default)]
struct FullMatrices {
    stiffness: Option<DMatrix<f64>>,
    damping: Option<DMatrix<f64>>,
    motor_inertia: Option<DMatrix<f64>>,
}

/// Joint entry with its omitted fields taken from `defaults`, field by field (also inside
/// the friction and end-stop tables).
fn merge(joint: &JointSpec, defaults: &JointSpec) -> JointSpec {
    let friction = match (&joint.friction, &defaults.friction) {
        (None, None) => None,
        (f, g) => {
            let (f, g) = (f.clone().unwrap_or_default(), g.clone().unwrap_or_default());
            Some(FrictionSpec {
                coulomb: f.coulomb.or(g.coulomb),
                static_friction: f.static_friction.or(g.static_friction),
                stribeck_velocity: f.stribeck_velocity.or(g.stribeck_velocity),
                viscous: f.viscous.or(g.viscous),
            })
        }
    };
    let end_stops = match (&joint.end_stops, &defaults.end_stops) {
        (None, None) => None,
        (s, t) => {
            let (s, t) = (s.clone().unwrap_or_default(), t.clone().unwrap_or_default());
            Some(EndStopSpec {
                lower: s.lower.or(t.lower),
                upper: s.upper.or(t.upper),
                stiffness: s.stiffness.or(t.stiffness),
                damping: s.damping.or(t.damping),
            })
        }
    };
    JointSpec {
        stiffness: joint.stiffness.or(defaults.stiffness),
        damping: joint.damping.or(defaults.damping),
        motor_inertia: joint.motor_inertia.or(defaults.motor_inertia),
        motor_torque_limit: joint.motor_torque_limit.or(defaults.motor_torque_limit),
        link_damping: joint.link_damping.or(defaults.link_damping),
        friction,
        end_stops,
    }
}

fn missing(
    field: &str,
    names: &[String],
    eff: &[JointSpec],
    present: impl Fn(&JointSpec) -> bool,
) -> Result<(), SeaSpecError> {
    let joints: Vec<String> = names
        .iter()
        .zip(eff)
        .filter(|(_, j)| !present(j))
        .map(|(n, _)| n.clone())
        .collect();
    if joints.is_empty() {
        Ok(())
    } else {
        Err(SeaSpecError::MissingJoints {
            joints,
            field: field.into(),
        })
    }
}

/// Scalar checks for one joint.
struct Check<'a> {
    joint: &'a str,
}

impl Check<'_> {
    fn finite(&self, field: &str, value: f64) -> Result<f64, SeaSpecError> {
        if value.is_finite() {
            Ok(value)
        } else {
            Err(SeaSpecError::NotFinite {
                joint: self.joint.into(),
                field: field.into(),
                value,
            })
        }
    }

    fn non_negative(&self, field: &str, value: f64) -> Result<f64, SeaSpecError> {
        self.finite(field, value)?;
        if value < 0.0 {
            return Err(SeaSpecError::Negative {
                joint: self.joint.into(),
                field: field.into(),
                value,
            });
        }
        Ok(value)
    }

    /// Negative is [`SeaSpecError::Negative`], zero is [`SeaSpecError::NonPositive`].
    fn positive(&self, field: &str, value: f64) -> Result<f64, SeaSpecError> {
        self.non_negative(field, value)?;
        if value == 0.0 {
            return Err(self.non_positive(field, value));
        }
        Ok(value)
    }

    fn non_positive(&self, field: &str, value: f64) -> SeaSpecError {
        SeaSpecError::NonPositive {
            joint: self.joint.into(),
            field: field.into(),
            value,
        }
    }

    fn friction(&self, f: &FrictionSpec) -> Result<MotorFriction, SeaSpecError> {
        let coulomb = self.non_negative("friction.coulomb", f.coulomb.unwrap_or_default())?;
        let static_friction =
            self.non_negative("friction.static", f.static_friction.unwrap_or(coulomb))?;
        let stribeck_velocity = self.non_negative(
            "friction.stribeck_velocity",
            f.stribeck_velocity.unwrap_or_default(),
        )?;
        let viscous = self.non_negative("friction.viscous", f.viscous.unwrap_or_default())?;
        if static_friction < coulomb {
            return Err(SeaSpecError::InvalidFriction {
                joint: self.joint.into(),
                reason: format!(
                    "friction.static = {static_friction} is below friction.coulomb = {coulomb} \
                     (the Stribeck peak must be at least the Coulomb level)"
                ),
            });
        }
        if static_friction > coulomb && stribeck_velocity <= 0.0 {
            return Err(SeaSpecError::InvalidFriction {
                joint: self.joint.into(),
                reason: format!(
                    "friction.stribeck_velocity = {stribeck_velocity} must be > 0 when \
                     friction.static ({static_friction}) > friction.coulomb ({coulomb})"
                ),
            });
        }
        Ok(MotorFriction {
            coulomb,
            static_friction,
            stribeck_velocity,
            viscous,
        })
    }

    /// `lower`, `upper`, `stiffness` are known present (checked by `missing`).
    fn end_stop(&self, s: &EndStopSpec) -> Result<EndStop, SeaSpecError> {
        let lower = self.finite("end_stops.lower", s.lower.unwrap_or_default())?;
        let upper = self.finite("end_stops.upper", s.upper.unwrap_or_default())?;
        let stiffness =
            self.non_negative("end_stops.stiffness", s.stiffness.unwrap_or_default())?;
        let damping = self.non_negative("end_stops.damping", s.damping.unwrap_or_default())?;
        if lower >= upper {
            return Err(SeaSpecError::InvalidEndStop {
                joint: self.joint.into(),
                reason: format!(
                    "end_stops.lower = {lower} must be below end_stops.upper = {upper}"
                ),
            });
        }
        Ok(EndStop {
            lower,
            upper,
            stiffness,
            damping,
        })
    }
}
