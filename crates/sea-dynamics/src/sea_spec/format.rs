//! The SEA spec file as written: the serde structs of its TOML tables, every field
//! optional, and their parsing (the format is described in the [module docs](super)).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

#[cfg(feature = "toml")]
use crate::error::SeaSpecError;

/// The raw per-robot SEA file, as written (see the [module docs](super) for the format).
///
/// Turn it into matrices in model coordinate order with [`SeaSpec::resolve`].
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeaSpec {
    /// Values used for every joint that omits them.
    #[serde(default, skip_serializing_if = "JointSpec::is_empty")]
    pub defaults: JointSpec,
    /// Per-joint entries, keyed by the model's joint name.
    #[serde(default)]
    pub joints: BTreeMap<String, JointSpec>,
    /// Optional full (coupled) matrices.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub matrices: Option<MatricesSpec>,
    /// The file this spec was read from, named by resolution errors.
    #[serde(skip)]
    source_path: Option<PathBuf>,
}

/// Equality of the contents; the file a spec was read from is not compared.
impl PartialEq for SeaSpec {
    fn eq(&self, other: &Self) -> bool {
        self.defaults == other.defaults
            && self.joints == other.joints
            && self.matrices == other.matrices
    }
}

/// One `[joints.NAME]` table (or `[defaults]`). Every field is optional here; which ones are
/// required after defaults is checked by [`SeaSpec::resolve`].
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    /// `K_j` [N·m/rad] (N/m prismatic), > 0. Required unless `matrices.stiffness`. (27)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness: Option<f64>,
    /// `D_j` [N·m·s/rad], ≥ 0; 0 for a standard SEA. Required unless `matrices.damping`. (27)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<f64>,
    /// `B` [kg·m²], reflected through the gear (`J_rotor N²`), > 0. Required unless
    /// `matrices.motor_inertia`. (25)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motor_inertia: Option<f64>,
    /// Motor torque saturation `±τ_max` [N·m] at the gear output, > 0. Required.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motor_torque_limit: Option<f64>,
    /// Link-side viscous damping `D_l` [N·m·s/rad], ≥ 0, default 0. (22)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub link_damping: Option<f64>,
    /// Motor-side friction parameters; absent means no friction.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<FrictionSpec>,
    /// Link-side end stops; absent means none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub end_stops: Option<EndStopSpec>,
}

impl JointSpec {
    fn is_empty(&self) -> bool {
        self == &JointSpec::default()
    }
}

/// A `friction` table as written: every field optional (see [`MotorFriction`](super::MotorFriction)).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrictionSpec {
    /// Coulomb friction `τ_c` [N·m], ≥ 0, default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coulomb: Option<f64>,
    /// Static (Stribeck peak) friction `τ_s` [N·m], ≥ `coulomb`, default `coulomb`.
    #[serde(rename = "static", default, skip_serializing_if = "Option::is_none")]
    pub static_friction: Option<f64>,
    /// Stribeck velocity `ω_s` [rad/s of θ̇], ≥ 0, > 0 when `static > coulomb`; default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stribeck_velocity: Option<f64>,
    /// Viscous friction `b` [N·m·s/rad], ≥ 0, default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub viscous: Option<f64>,
}

/// An `end_stops` table as written: every field optional here (see [`EndStop`](super::EndStop)).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EndStopSpec {
    /// Lower stop in rad (m for a prismatic joint), required, < `upper`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lower: Option<f64>,
    /// Upper stop in rad (m for a prismatic joint), required.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub upper: Option<f64>,
    /// Stop stiffness [N·m/rad], required, ≥ 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness: Option<f64>,
    /// Stop damping [N·m·s/rad], ≥ 0, default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<f64>,
}

/// The `[matrices]` table: full matrices in the row/column order of `joints`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MatricesSpec {
    /// Row/column order of the matrices; a permutation of the model's movable joints.
    pub joints: Vec<String>,
    /// Full `K_j` [N·m/rad], symmetric positive definite. (27)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiffness: Option<Vec<Vec<f64>>>,
    /// Full `D_j` [N·m·s/rad], symmetric positive semi-definite. (27)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<Vec<Vec<f64>>>,
    /// Full `B` [kg·m²], symmetric positive definite. (25)
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub motor_inertia: Option<Vec<Vec<f64>>>,
}

impl SeaSpec {
    /// Parse a spec from TOML text (feature `toml`). Errors are [`SeaSpecError::Parse`] with toml's message
    /// (line, column, and the unknown field's name for a misspelling).
    #[cfg(feature = "toml")]
    pub fn from_toml_str(text: &str) -> Result<SeaSpec, SeaSpecError> {
        toml::from_str(text).map_err(|e| SeaSpecError::Parse {
            path: None,
            message: e.to_string().trim_end().to_owned(),
        })
    }

    /// Read and parse a spec file (TOML, feature `toml`). Errors name the file; [`SeaSpec::resolve`] errors of the
    /// returned spec are wrapped in [`SeaSpecError::InFile`] naming it too.
    #[cfg(feature = "toml")]
    pub fn from_file(path: &Path) -> Result<SeaSpec, SeaSpecError> {
        let text = std::fs::read_to_string(path).map_err(|source| SeaSpecError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let mut spec: SeaSpec = toml::from_str(&text).map_err(|e| SeaSpecError::Parse {
            path: Some(path.to_path_buf()),
            message: e.to_string().trim_end().to_owned(),
        })?;
        spec.source_path = Some(path.to_path_buf());
        Ok(spec)
    }

    /// The file this spec was read from ([`SeaSpec::from_file`]), if any.
    pub fn source_path(&self) -> Option<&Path> {
        self.source_path.as_deref()
    }
}
