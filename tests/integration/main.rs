//! The integration tests of the `sea` package, one binary: the `sea` command end to end
//! (check, dynamics, simulate, sweep, identify, analyze, bench), the examples' claims (the
//! paper's 1-DOF rig, the 7-DOF arm, the quadruped landing) as executable inequalities,
//! and the published robots.

mod arm_7dof;
mod cartesian_scenario;
mod cli;
mod common;
mod identify;
mod iiwa14;
mod paper_1dof;
mod paper_sensitivity;
mod published_robots;
mod quadruped_landing;
mod simulate;
