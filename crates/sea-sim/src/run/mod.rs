//! Running a simulation: the sensors, the controller, the control/physics schedule and
//! the time signals that drive references and disturbances.

pub(crate) mod schedule;
pub(crate) mod sensors;
pub(crate) mod signal;
pub(crate) mod simulation;
