//! URDF → [`Model`]: the document is read with roxmltree (module `xml`), then the tree is built,
//! checked and its fixed joints merged into their parent bodies (module `tree`).
//!
//! Coordinates are the movable joints in depth-first order from the root link, children in
//! the order their joints appear in the file. Loading is lenient by default, as urdfdom and
//! Pinocchio are: only what leaves the model undefined is refused (see [`LoadOptions`]);
//! doubtful values are kept as [`Model::warnings`].

mod tree;
mod xml;

use crate::error::UrdfError;
use crate::model::Model;
use std::path::{Path, PathBuf};

const STRING_SOURCE: &str = "<string>";

/// What the URDF's root link is attached to.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum RootJoint {
    /// The root link is the fixed base (the world); nq = nv = the movable joints.
    #[default]
    Fixed,
    /// A free-flyer joint (Pinocchio's `JointModelFreeFlyer`) between the world and the
    /// root link: q starts with the base position x, y, z and its orientation as a unit
    /// quaternion x, y, z, w; v with the base's linear and angular velocity in its own
    /// frame (nq = nv + 1). A URDF whose root joint is `type="floating"` gets this root
    /// whatever the option says.
    FreeFlyer,
}

/// How a URDF is loaded.
///
/// By default (as urdfdom and Pinocchio load it) a robot is refused only for what leaves
/// the model undefined: malformed XML or numbers (NaN, ∞, text), negative mass, a clearly
/// negative principal moment of inertia on a moving link (beyond rounding: 1e-9 of the
/// larger of the moments' sum and the mass times 1 mm²), several roots, loops, unknown joint
/// types, a zero joint axis, a revolute or prismatic joint without `<limit>`. Physically
/// doubtful values — point masses and thin rods, rounding-level negative moments (set to
/// zero), moments that break the triangle inequality, massless moving links, coordinates
/// that move no mass, reversed limits, a `<mimic>` of a missing joint — are accepted and
/// listed in [`Model::warnings`]. Links that no joint moves (the fixed base) are not
/// checked, as they never enter the dynamics.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub struct LoadOptions {
    /// Every warning is the error it names ([`crate::ModelWarning::into_error`]).
    pub strict: bool,
    /// The root joint.
    pub root: RootJoint,
}

impl LoadOptions {
    /// Every doubtful value is an error.
    pub fn strict() -> Self {
        Self {
            strict: true,
            ..Self::default()
        }
    }

    /// A free-flyer base ([`RootJoint::FreeFlyer`]), lenient checks.
    pub fn floating() -> Self {
        Self::default().with_root(RootJoint::FreeFlyer)
    }

    /// These options with another root joint.
    pub fn with_root(mut self, root: RootJoint) -> Self {
        self.root = root;
        self
    }

    /// These options, strict or not.
    pub fn with_strict(mut self, strict: bool) -> Self {
        self.strict = strict;
        self
    }
}

impl Model {
    /// Loads a fixed-base robot from a URDF file, with the default (lenient) checks.
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Model, UrdfError> {
        Self::from_urdf_file_with(path, LoadOptions::default())
    }

    /// Loads a robot from a URDF file.
    pub fn from_urdf_file_with(
        path: impl AsRef<Path>,
        options: LoadOptions,
    ) -> Result<Model, UrdfError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| UrdfError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        build(&text, &path.display().to_string(), options)
    }

    /// Loads a fixed-base robot from URDF text, with the default (lenient) checks.
    pub fn from_urdf_str(xml: &str) -> Result<Model, UrdfError> {
        build(xml, STRING_SOURCE, LoadOptions::default())
    }

    /// Loads a robot from URDF text.
    pub fn from_urdf_str_with(xml: &str, options: LoadOptions) -> Result<Model, UrdfError> {
        build(xml, STRING_SOURCE, options)
    }
}

/// Resolves a mesh file name from a URDF (`package://pkg/path`, `file://path`, absolute or
/// relative) against a search path: for `package://pkg/rest`, each directory `d` is tried
/// as `d/pkg/rest` and as `d/rest` (for `d` the package directory itself); a relative path
/// is tried as `d/path`.
pub fn resolve_package_path(filename: &str, search_path: &[PathBuf]) -> Result<PathBuf, UrdfError> {
    let not_found = || UrdfError::MeshNotFound {
        filename: filename.to_string(),
        searched: search_path.to_vec(),
    };
    let mut candidates: Vec<PathBuf> = Vec::new();
    if let Some(rest) = filename.strip_prefix("package://") {
        let (package, inner) = rest.split_once('/').unwrap_or((rest, ""));
        for dir in search_path {
            candidates.push(dir.join(package).join(inner));
            if dir.file_name().is_some_and(|n| n == package) {
                candidates.push(dir.join(inner));
            }
        }
    } else {
        let path = Path::new(filename.strip_prefix("file://").unwrap_or(filename));
        if path.is_absolute() {
            candidates.push(path.to_path_buf());
        } else {
            candidates.extend(search_path.iter().map(|d| d.join(path)));
        }
    }
    candidates
        .into_iter()
        .find(|p| p.is_file())
        .ok_or_else(not_found)
}

fn build(xml: &str, source_name: &str, options: LoadOptions) -> Result<Model, UrdfError> {
    let robot = xml::read(xml, source_name)?;
    tree::build(&robot, source_name, options)
}
