//! Robot/world contacts: the collision geometry of the robot and the obstacles
//! ([`collision`]), the broad phase that skips far pairs, and the compliant contact law of
//! the reduced-coordinate backend ([`compliant`]).

pub(crate) mod broad_phase;
pub(crate) mod collision;
pub(crate) mod compliant;
#[cfg(feature = "meshes")]
pub(crate) mod mesh_file;
