//! Running a simulation: the builder, the cycle of sensors, controller and physics steps,
//! the rates, and the time signals that drive references and disturbances.

pub(crate) mod builder;
pub(crate) mod controller;
pub(crate) mod rates;
pub(crate) mod schedule;
pub(crate) mod sensors;
pub(crate) mod signal;
pub(crate) mod simulation;
